// Degenerate iterations (issue 20, point 5): when no sample's cost is finite, Diagnostics says
// so and how many samples were not finite, the controller follows its previous plan (V+ = V,
// the shifted previous mean sequence), the run's summary counts such iterations and the run
// fails past RunSettings::max_degenerate_fraction. The NaN comes from the fixture nan_cost.
#include <doctest/doctest.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "ramppi/controller.hpp"
#include "ramppi/sim/simulator.hpp"
#include "ramppi/sim/world.hpp"

namespace fs = std::filesystem;
using ramppi::Controller;

namespace {

// A planar double integrator (x, y, vx, vy; controls ax, ay) with the nan_cost fixture as its
// running cost, starting at x = 0 with vx = 1 m/s, plant dt = controller dt (one iteration per
// plant step).
std::string nan_config(const std::string& cost_keys, const std::string& run = "duration_s = 2.0") {
  return fmt::format(R"(
plugin_path = ["{}"]
[dynamics]
plugin = "double_integrator"
[controller]
samples = 64
horizon = 10
dt_s = 0.05
threads = 2
shift = true
control_std = [0.5, 0.5]
u_min = [-2.0, -2.0]
u_max = [2.0, 2.0]
[[cost]]
plugin = "nan_cost"
target = 3.0
{}
[plant]
dt_s = 0.05
initial_state = [0.0, 0.0, 1.0, 0.0]
[run]
{}
)",
                     RAMPPI_FIXTURE_DIR, cost_keys, run);
}

fs::path write_config(const std::string& name, const std::string& text) {
  const fs::path d = fs::temp_directory_path() / fmt::format("ramppi_test_degenerate_{}", getpid());
  fs::create_directories(d);
  std::ofstream(d / name) << text;
  return d / name;
}

struct Run {
  ramppi::RunSummary summary;
  std::vector<std::vector<float>> x0;  // the state at each controller iteration
};

Run simulate(const fs::path& file, float max_fraction = -1) {
  ramppi::ControllerConfig cc = ramppi::load_world_config(file);
  ramppi::SimulationConfig sc = ramppi::load_simulation_config(file, cc);
  if (max_fraction >= 0) sc.run.max_degenerate_fraction = max_fraction;
  const std::vector<float> initial = sc.plant.initial_state;
  Controller c(std::move(cc));
  ramppi::Simulator sim(c, sc);
  Run r;
  r.x0.push_back(initial);
  r.summary = sim.run([&](const ramppi::StepRecord& s) { r.x0.push_back(s.x); });
  r.x0.resize(r.summary.iterations);  // one iteration per plant step, from the state before it
  return r;
}

}  // namespace

TEST_CASE("no finite sample: Diagnostics says degenerate, and the controller follows the shifted previous plan") {
  Controller c(ramppi::parse_world_config(nan_config(""), "nan.toml"));
  const int K = c.config().settings.horizon, nu = c.control_dim();
  // A known previous plan: V[k] = (0.3 + 0.1 k, -0.2 - 0.05 k), inside the control limits.
  std::vector<float> V(static_cast<size_t>(K) * nu);
  for (int k = 0; k < K; ++k) V[k * nu] = 0.3f + 0.1f * k, V[k * nu + 1] = -0.2f - 0.05f * k;
  c.restart(V, 7);
  const std::vector<float> u = c.compute(std::vector<float>{0.f, 0.f, 1.f, 0.f});
  CHECK(c.degenerate());
  const ramppi::Diagnostics& d = c.diagnostics();
  CHECK(d.degenerate);
  CHECK(d.nonfinite == 64);
  CHECK(std::accumulate(d.weights.begin(), d.weights.end(), 0.f) == 0.f);
  // The fallback, by hand: u0 = V[0], V+ = V, and the next V is V shifted by one step with
  // the last control repeated.
  CHECK(u[0] == V[0]);
  CHECK(u[1] == V[1]);
  CHECK(d.mean_sequence == V);
  std::vector<float> shifted(V.begin() + nu, V.end());
  shifted.insert(shifted.end(), V.end() - nu, V.end());
  CHECK(c.mean_sequence() == shifted);
}

TEST_CASE("some samples not finite: counted, weight 0, the iteration is not degenerate") {
  // NaN for every sample whose control sequence has u_0 > 1 somewhere (std 0.5 about 0, 10
  // steps: about a fifth of the 64 samples).
  Controller c(ramppi::parse_world_config(nan_config("nan_from = 1e29\nnan_above = 1.0"), "nan.toml"));
  c.compute(std::vector<float>{0.f, 0.f, 1.f, 0.f});
  CHECK(!c.degenerate());
  const ramppi::Diagnostics& d = c.diagnostics();
  int nonfinite = 0;
  double wsum = 0;
  for (size_t m = 0; m < d.total_cost.size(); ++m) {
    if (!std::isfinite(d.cost[m])) {
      ++nonfinite;
      CHECK(d.weights[m] == 0.f);
    }
    wsum += d.weights[m];
  }
  CAPTURE(nonfinite);
  CHECK(nonfinite > 0);
  CHECK(nonfinite < 64);
  CHECK(d.nonfinite == nonfinite);
  CHECK(!d.degenerate);
  CHECK(wsum == doctest::Approx(1.0));
}

TEST_CASE("a run whose every iteration is degenerate fails early and says why") {
  const fs::path f = write_config("all.toml", nan_config("", "duration_s = 20.0"));
  const Run r = simulate(f);
  CAPTURE(r.summary.failure);
  CHECK(r.summary.failed);
  CHECK(r.summary.failure.find("controller iterations were degenerate") != std::string::npos);
  CHECK(r.summary.degenerate_iterations == r.summary.iterations);
  // 20 s at 0.05 s = 400 iterations at most; it stops once more than 5 % of them (20) failed.
  CHECK(r.summary.iterations == 21);
  CHECK(ramppi::summary_json(r.summary, "all.toml").find("\"degenerate_iterations\": 21") != std::string::npos);
  // With the fraction at 1 the run goes to its end, counting every iteration.
  const Run all = simulate(f, 1.f);
  CHECK(!all.summary.failed);
  CHECK(all.summary.iterations == 400);
  CHECK(all.summary.degenerate_iterations == 400);
}

TEST_CASE("degenerate iterations in a band of states: counted exactly, and the fraction decides") {
  // NaN while the iteration's start state has 0.5 <= x < 0.6: the car (vx = 1 m/s, dt 0.05)
  // crosses the band in about two iterations; the fallback follows the previous plan through it.
  const fs::path f = write_config("band.toml", nan_config("nan_from = 0.5\nnan_to = 0.6", "duration_s = 2.0"));
  const Run r = simulate(f, 1.f);
  int expected = 0;
  for (const auto& x : r.x0) expected += x[0] >= 0.5f && x[0] < 0.6f;
  CAPTURE(expected);
  CHECK(expected > 0);
  CHECK(r.summary.degenerate_iterations == expected);
  CHECK(r.summary.iterations == 40);
  // expected / 40 is about 5 %: the run fails exactly when that exceeds the allowed fraction.
  const float f_ok = static_cast<float>(expected) / 40.f + 0.001f;
  const float f_bad = static_cast<float>(expected) / 40.f - 0.001f;
  CHECK(!simulate(f, f_ok).summary.failed);
  const Run bad = simulate(f, f_bad);
  CHECK(bad.summary.failed);
  CHECK(bad.summary.degenerate_iterations == expected);
  CHECK(bad.summary.failure.find(fmt::format("{} of {} controller iterations were degenerate", expected,
                                             bad.summary.iterations)) != std::string::npos);
}

TEST_CASE("ramppi run with an all-NaN cost: exit 5, summary.json counts the degenerate iterations") {
  const fs::path f = write_config("cli.toml", nan_config("", "duration_s = 2.0"));
  const fs::path out = f.parent_path() / "cli_out";
  const std::string cmd = fmt::format("{} run {} --out {} --quiet > {}/cli.txt 2>&1", RAMPPI_CLI, f.string(),
                                      out.string(), f.parent_path().string());
  const int rc = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(rc));
  CHECK(WEXITSTATUS(rc) == 5);
  std::ifstream in(out / "summary.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  CAPTURE(s);
  CHECK(s.find("\"failed\": true") != std::string::npos);
  CHECK(s.find("\"degenerate_iterations\": 3,") != std::string::npos);  // > 5 % of 40 iterations
  CHECK(s.find("were degenerate") != std::string::npos);
  fs::remove_all(f.parent_path());
}
