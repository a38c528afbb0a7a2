// The CPU backend's lane kernels (controller.cpu.kernels = "lanes") against the scalar reference
// ("scalar"): the same bits, for every shipped dynamics, noise and risk plugin in use below, for
// either exploration, and for 1 and 2 threads.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cstring>
#include <vector>

#include "cpu_lanes.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/sdk/philox.hpp"

using ramppi::Controller;

TEST_CASE("stream_normals equals RngStream::normal() bit for bit") {
  for (int dim = 1; dim <= 12; ++dim)
    for (int steps : {1, 7, 64, 65, 130}) {
      std::vector<float> z(static_cast<size_t>(steps) * dim);
      ramppi::detail::stream_normals(0xABCDEF0123ull, ramppi::kRngExploration, 5, 77, 0, steps,
                                     dim, z.data());
      for (int k = 0; k < steps; ++k) {
        ramppi::RngStream rng(0xABCDEF0123ull, ramppi::kRngExploration, 5, 77, 0, k);
        for (int j = 0; j < dim; ++j) {
          const float v = rng.normal();
          REQUIRE(std::memcmp(&v, &z[static_cast<size_t>(k) * dim + j], sizeof v) == 0);
        }
      }
    }
  const std::string t = ramppi::detail::lanes_target();
  CHECK((t == "avx2" || t == "sse2" || t == "scalar"));
}

namespace {
std::string config(const std::string& dynamics, const std::string& noise, const std::string& risk,
                   const std::string& exploration, int threads) {
  return fmt::format(R"(
[dynamics]
plugin = "{}"
[controller]
samples = 70
rollouts = 9
horizon = 12
threads = {}
seed = 5
exploration = "{}"
control_std = [0.4, 0.3]
u_min = [-1.0, -0.47]
u_max = [1.0, 0.47]
[controller.risk]
plugin = "{}"
[[cost]]
plugin = "quadratic"
target = [1.0, 0.5]
q = [1.0, 1.0]
r = [0.1, 0.1]
[[terminal_cost]]
plugin = "quadratic"
q = [5.0, 5.0]
[disturbance]
plugin = "{}"
scale = [0.02]
)",
                     dynamics, threads, exploration, risk, noise);
}

// The scalar reference at 1 thread against the lane kernels at 1 and 2 threads, 3 iterations.
void same_runs(const std::string& dynamics, const std::string& noise, const std::string& risk,
               const std::string& exploration, const std::vector<float>& x0) {
  Controller ref = Controller::from_toml(config(dynamics, noise, risk, exploration, 1) +
                                         "[controller.cpu]\nkernels = \"scalar\"\n");
  std::vector<std::vector<float>> u_ref, S_ref, rho_ref;
  std::vector<float> x = x0;
  for (int it = 0; it < 3; ++it) {
    u_ref.push_back(ref.compute(x));
    S_ref.push_back(ref.diagnostics().cost);
    rho_ref.push_back(ref.diagnostics().risk);
    x[0] += 0.01f;
  }
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    Controller got = Controller::from_toml(config(dynamics, noise, risk, exploration, threads) +
                                           "[controller.cpu]\nkernels = \"lanes\"\n");
    x = x0;
    for (int it = 0; it < 3; ++it) {
      REQUIRE(got.compute(x) == u_ref[it]);
      REQUIRE(got.diagnostics().cost == S_ref[it]);
      REQUIRE(got.diagnostics().risk == rho_ref[it]);
      x[0] += 0.01f;
    }
  }
}
}  // namespace

TEST_CASE("lanes and scalar kernels give the same bits (shipped plugins, 1 and 2 threads)") {
  const std::vector<float> bicycle_x0 = {0, 0, 0, 1.0f, 0, 0};
  for (const char* noise : {"gaussian", "uniform", "student_t", "impulse", "mixture", "none"})
    for (const char* exploration : {"white", "integrated"}) {
      CAPTURE(noise);
      CAPTURE(exploration);
      same_runs("dynamic_bicycle", noise, "cvar", exploration, bicycle_x0);
    }
  for (const char* risk : {"mean", "var", "chance", "entropic", "mean_variance", "worst_case"}) {
    CAPTURE(risk);
    same_runs("dynamic_bicycle", "gaussian", risk, "white", bicycle_x0);
  }
  same_runs("unicycle", "gaussian", "cvar", "white", {0, 0, 0});
  same_runs("double_integrator", "gaussian", "cvar", "integrated", {0, 0, 0, 0});
}
