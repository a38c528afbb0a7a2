// The CPU backend's fused lane kernels (controller.cpu.kernels = "fused": dynamics and costs of 8
// or 16 rollouts at once in SIMD lanes, compiled at run time) against the scalar reference, on configs
// that together use every shipped dynamics and cost plugin (tests/cuda/cuda_test_configs.hpp,
// also the CUDA parity test's) and an out-of-tree plugin with its own disturbed step; the fused
// results for 1 and 2 threads and for 8 and 16 lanes; and the fallback of a plugin without source text.
//
// Tolerances (stated in docs/benchmarks.md): the random bits are the same; the lanes round
// arithmetic as the scalar code does (no contraction to FMA) and differ only in sin, cos, atan
// and log (lane_types.hpp's polynomials, a few ulp from glibc's), which enter the exploration
// normals, the disturbances and the dynamics. Measured on these configs: sampled controls within
// 1e-6, per-sample costs S and risk values rho within 6e-7 relative. Asserted: controls within
// 1e-5; S and rho within 1e-5 relative (1e-5 absolute below 1) for at least 99 % of the samples
// (a sample on a discontinuity of a cost, the obstacle indicator, may flip), the control u0
// within 1e-4.
#include <doctest/doctest.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "../cuda/cuda_test_configs.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/plugin_host.hpp"
#include "ramppi/sim/world.hpp"

namespace {

ramppi::ControllerConfig make(const std::string& text, const std::string& name,
                              ramppi::CpuKernels kernels, int threads) {
  auto c = ramppi::parse_world_config(text, name, RAMPPI_SOURCE_DIR "/configs");
  c.settings.cpu.kernels = kernels;
  c.settings.threads = threads;
  return c;
}

float rel(float a, float b) {
  if (std::isinf(a) || std::isinf(b)) return a == b ? 0.f : 1.f;
  return std::abs(a - b) / std::max({1.f, std::abs(a), std::abs(b)});
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Fraction of entries further apart than 1e-5 (relative, 1e-5 absolute); the largest difference.
std::pair<double, float> spread(const std::vector<float>& a, const std::vector<float>& b) {
  int far = 0;
  float worst = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const float r = rel(a[i], b[i]);
    worst = std::max(worst, r);
    far += r > 1e-5f;
  }
  return {a.empty() ? 0.0 : static_cast<double>(far) / a.size(), worst};
}

// The fused path against the scalar reference, to the tolerances above: S and rho within 1e-5
// for at least 99 % of the samples, the control u0 within 1e-4; the spreads are printed.
void check_close_to_scalar(const std::string& label, const ramppi::Diagnostics& fused,
                           const ramppi::Diagnostics& ref, const std::vector<float>& u,
                           const std::vector<float>& u_ref) {
  const auto [far_s, worst_s] = spread(fused.cost, ref.cost);
  const auto [far_r, worst_r] = spread(fused.risk, ref.risk);
  MESSAGE(label << ": S beyond 1e-5 " << far_s << " (max rel " << worst_s << "), rho beyond 1e-5 "
                << far_r << " (max rel " << worst_r << ")");
  CHECK(far_s <= 0.01);
  CHECK(far_r <= 0.01);
  REQUIRE(u.size() == u_ref.size());
  for (size_t j = 0; j < u_ref.size(); ++j) CHECK(std::abs(u[j] - u_ref[j]) <= 1e-4f);
}

}  // namespace

TEST_CASE("fused lane kernels agree with the scalar path on every shipped plugin") {
  // The bicycle configs a second time from fresh controllers at vx = kinematic_speed (0.05
  // m/s): the sampled throttle puts some rollouts of each 16-lane group above and some below it
  // from the first step, so the tyre and the kinematic blocks (each under ramppi::any_true) both
  // run in the lanes and each lane must keep its own regime's values; on the scalar path each
  // rollout computes only its own.
  for (const auto& [name, text] : ramppi::test::cuda_configs()) {
    for (const bool at_switch : {false, true}) {
      const std::string label = at_switch ? name + " at the regime switch" : name;
      CAPTURE(label);
      ramppi::Controller ref(make(text, name, ramppi::CpuKernels::scalar, 1));
      if (at_switch && ref.state_dim() != 6) break;
      ramppi::Controller one(make(text, name, ramppi::CpuKernels::fused, 1));
      ramppi::Controller two(make(text, name, ramppi::CpuKernels::fused, 2));
      const std::string info = one.backend().info();
      CAPTURE(info);
      REQUIRE(info.find("lane kernels") != std::string::npos);  // fused, not the fallback
      // The noise in the lanes too, every shipped noise plugin's (the Student-t's Gamma rejection
      // loop and the mixture's choice of component as masks on per-lane stream positions).
      CHECK(info.find("called per batch") == std::string::npos);
      std::vector<float> x(ref.state_dim(), 0.f);
      if (ref.state_dim() == 6)  // on the paper's track
        x = {2.0f, 0.6f, 0.3f, at_switch ? 0.05f : 1.0f, 0.0f, 0.0f};
      const std::vector<float> u_ref = ref.compute(x);
      const std::vector<float> u1 = one.compute(x);
      const std::vector<float> u2 = two.compute(x);
      const auto& dr = ref.diagnostics();
      const auto& d1 = one.diagnostics();
      const auto& d2 = two.diagnostics();
      // Thread count: the same bits.
      CHECK(same_bits(d1.cost, d2.cost));
      CHECK(same_bits(d1.risk, d2.risk));
      CHECK(same_bits(u1, u2));
      // Scalar reference: the samples, S and rho within the tolerances.
      REQUIRE(d1.controls.size() == dr.controls.size());
      float worst_u = 0;
      for (size_t i = 0; i < dr.controls.size(); ++i)
        worst_u = std::max(worst_u, std::abs(d1.controls[i] - dr.controls[i]));
      CHECK(worst_u <= 1e-5f);
      MESSAGE(label << ": controls max diff " << worst_u);
      check_close_to_scalar(label, d1, dr, u1, u_ref);
    }
  }
}

TEST_CASE("fused: Student-t noise in the lanes draws each rollout's own words (nu 0.5 to 30)") {
  // The Gamma draw's rejection loop takes a different number of tries per rollout, so after it
  // the lanes' streams are at different positions; a lane that drew another lane's words (or
  // the words of its last try again) would give a disturbance of another distribution and rho
  // far from the scalar path's. nu < 2 also takes the boost's uniform first (log_gamma_terms).
  const auto configs = ramppi::test::cuda_configs();
  std::string base;
  for (const auto& [name, text] : configs)
    if (name == "student_t") base = text;
  REQUIRE(!base.empty());
  const std::string key = "nu = 5.0";
  REQUIRE(base.find(key) != std::string::npos);
  for (const char* nu : {"0.5", "1.5", "3.0", "30.0"}) {
    CAPTURE(nu);
    std::string text = base;
    text.replace(text.find(key), key.size(), std::string("nu = ") + nu);
    ramppi::Controller ref(make(text, "student_t", ramppi::CpuKernels::scalar, 1));
    ramppi::Controller one(make(text, "student_t", ramppi::CpuKernels::fused, 1));
    const std::string info = one.backend().info();
    CAPTURE(info);
    REQUIRE(info.find("lane kernels") != std::string::npos);
    REQUIRE(info.find("called per batch") == std::string::npos);
    std::vector<float> x(ref.state_dim(), 0.f);
    for (int it = 0; it < 2; ++it) {
      const std::vector<float> u_ref = ref.compute(x), u1 = one.compute(x);
      check_close_to_scalar(std::string("nu ") + nu, one.diagnostics(), ref.diagnostics(), u1,
                            u_ref);
    }
  }
}

TEST_CASE("fused: the lane width (16 with AVX-512, 8 without) changes no bit") {
  // Every lane operation is per lane, so the kernels compiled for 8 lanes (-mno-avx512f) and
  // for this machine's width give the same S, rho and controls. Where the machine has no
  // AVX-512 both are 8 wide and the test says so.
  for (const auto& [name, text] : ramppi::test::cuda_configs()) {
    CAPTURE(name);
    ramppi::Controller native(make(text, name, ramppi::CpuKernels::fused, 1));
    auto narrow_config = make(text, name, ramppi::CpuKernels::fused, 1);
    narrow_config.settings.cpu.extra_flags = "-mno-avx512f";
    ramppi::Controller narrow(std::move(narrow_config));
    const std::string wide_info = native.backend().info(), narrow_info = narrow.backend().info();
    CAPTURE(wide_info);
    CAPTURE(narrow_info);
    REQUIRE(narrow_info.find("(8-lane kernels") != std::string::npos);
    if (wide_info.find("(8-lane kernels") != std::string::npos)
      MESSAGE(name << ": this machine has no AVX-512: both builds are 8 lanes wide");
    std::vector<float> x(native.state_dim(), 0.f);
    if (native.state_dim() == 6) x = {2.0f, 0.6f, 0.3f, 1.0f, 0.0f, 0.0f};
    for (int it = 0; it < 2; ++it) {
      CHECK(same_bits(native.compute(x), narrow.compute(x)));
      CHECK(same_bits(native.diagnostics().cost, narrow.diagnostics().cost));
      CHECK(same_bits(native.diagnostics().risk, narrow.diagnostics().risk));
    }
  }
}

TEST_CASE("fused: risk rollouts of several samples in one call give the same bits") {
  // With the noise in the lanes a chunk's N rollouts per sample run as one list, lanes at a
  // time across sample boundaries; 8 and 16 lanes cut that list differently (N 5: a call holds
  // parts of 2 or of 4 samples), so between them the cut must change no bit; against the
  // scalar reference the usual tolerances (a rollout given another sample's controls or
  // stream is far outside them: checked by breaking the kernel's rollout index).
  const auto configs = ramppi::test::cuda_configs();
  const std::string text = configs.front().second;  // cvar, Gaussian noise (fused)
  for (int N : {1, 5, 8, 40}) {
    CAPTURE(N);
    auto with_n = [&](ramppi::CpuKernels k, const char* flags) {
      auto c = make(text, "cvar", k, 1);
      c.settings.rollouts = N;
      c.settings.cpu.extra_flags = flags;
      return c;
    };
    ramppi::Controller wide(with_n(ramppi::CpuKernels::fused, ""));
    ramppi::Controller narrow(with_n(ramppi::CpuKernels::fused, "-mno-avx512f"));
    ramppi::Controller ref(with_n(ramppi::CpuKernels::scalar, ""));
    const std::string info = wide.backend().info();
    CAPTURE(info);
    REQUIRE(info.find("called per batch") == std::string::npos);
    if (info.find("(8-lane kernels") != std::string::npos)
      MESSAGE("this machine has no AVX-512: both builds are 8 lanes wide");
    std::vector<float> x(wide.state_dim(), 0.f);
    for (int it = 0; it < 2; ++it) {
      const auto u_wide = wide.compute(x), u_narrow = narrow.compute(x), u_ref = ref.compute(x);
      CHECK(same_bits(u_wide, u_narrow));
      CHECK(same_bits(wide.diagnostics().risk, narrow.diagnostics().risk));
      CHECK(same_bits(wide.diagnostics().cost, narrow.diagnostics().cost));
      const auto [far_r, worst_r] = spread(wide.diagnostics().risk, ref.diagnostics().risk);
      CAPTURE(worst_r);
      CHECK(far_r <= 0.01);
      for (size_t j = 0; j < u_ref.size(); ++j) CHECK(std::abs(u_wide[j] - u_ref[j]) <= 1e-4f);
    }
  }
}

TEST_CASE("fused: controllers built at once in threads share one compile, none falls back") {
  // A study's workers build their controllers at the same moment with an empty kernel cache:
  // each must get the fused kernels with the noise in the lanes (before, two threads wrote one
  // temporary name and the loser fell back to the per-batch noise, a slower path whose
  // disturbances round differently).
  const auto dir = std::filesystem::temp_directory_path() /
                   ("ramppi-fused-race-" + std::to_string(static_cast<long>(getpid())));
  std::filesystem::remove_all(dir);
  const char* saved = std::getenv("RAMPPI_CACHE_DIR");
  const std::string before = saved ? saved : "";
  setenv("RAMPPI_CACHE_DIR", dir.c_str(), 1);
  const auto configs = ramppi::test::cuda_configs();
  const auto& [name, text] = configs.front();
  std::vector<std::string> infos(4);
  std::vector<std::vector<float>> us(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      ramppi::Controller c(make(text, name, ramppi::CpuKernels::fused, 1));
      infos[t] = c.backend().info();
      std::vector<float> x(c.state_dim(), 0.f);
      us[t] = c.compute(x);
    });
  for (auto& th : threads) th.join();
  if (saved) setenv("RAMPPI_CACHE_DIR", before.c_str(), 1);
  else
    unsetenv("RAMPPI_CACHE_DIR");
  for (int t = 0; t < 4; ++t) {
    CAPTURE(infos[t]);
    CHECK(infos[t].find("lane kernels") != std::string::npos);
    CHECK(same_bits(us[t], us[0]));
  }
  int libraries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    libraries += e.path().extension() == ".so";
  CHECK(libraries >= 1);
  CHECK(libraries <= 2);  // the nominal-only and the noise-fused variants at most, no temporaries
  std::filesystem::remove_all(dir);
}

TEST_CASE("fused: an out-of-tree dynamics plugin with its own disturbed step") {
  // tests/framework/fixtures/multiplicative.cpp, built against the SDK only and loaded from its
  // own folder: its math (and the Gaussian noise's) runs in the lanes; 3 iterations against the
  // scalar path.
  for (const auto& [name, text] : ramppi::test::cuda_configs()) {
    if (name != "custom_disturbed_step") continue;
    ramppi::Controller ref(make(text, name, ramppi::CpuKernels::scalar, 1));
    ramppi::Controller fused(make(text, name, ramppi::CpuKernels::fused, 2));
    REQUIRE(fused.backend().info().find("lane kernels") != std::string::npos);
    std::vector<float> x = {0.1f};
    for (int it = 0; it < 3; ++it) {
      const auto u_ref = ref.compute(x);
      const auto u = fused.compute(x);
      CHECK(std::abs(u[0] - u_ref[0]) <= 1e-4f);
      CHECK(spread(fused.diagnostics().cost, ref.diagnostics().cost).second <= 1e-5f);
      CHECK(spread(fused.diagnostics().risk, ref.diagnostics().risk).second <= 1e-5f);
      x[0] += 0.05f;
    }
  }
}

TEST_CASE("fused: a noise plugin that branches on a drawn value is drawn per batch") {
  // tests/framework/fixtures/branchy_noise.cpp: an `if` on rng.uniform() does not compile in
  // the lanes, so the kernels run the rest fused with the noise drawn per batch beforehand
  // (said in the backend's line), and the results stay within the fused tolerances of scalar.
  std::string text;
  for (const auto& [name, t] : ramppi::test::cuda_configs())
    if (name == "cvar") text = t;
  REQUIRE(!text.empty());
  const std::string gauss = "[disturbance]\nplugin = \"gaussian\"\nstd = [1.0]";
  const auto at = text.find(gauss);
  REQUIRE(at != std::string::npos);
  text.replace(at, gauss.size(), "[disturbance]\nplugin = \"branchy_noise\"\np = 0.3");
  text = fmt::format("plugin_path = [\"{}\"]\n", RAMPPI_FIXTURE_DIR) + text;
  ramppi::Controller ref(make(text, "branchy", ramppi::CpuKernels::scalar, 1));
  ramppi::Controller fused(make(text, "branchy", ramppi::CpuKernels::fused, 2));
  const std::string info = fused.backend().info();
  CAPTURE(info);
  REQUIRE(info.find("lane kernels") != std::string::npos);
  CHECK(info.find("'branchy_noise' called per batch") != std::string::npos);
  std::vector<float> x(ref.state_dim(), 0.f);
  for (int it = 0; it < 2; ++it) {
    const auto u_ref = ref.compute(x), u = fused.compute(x);
    check_close_to_scalar("branchy_noise", fused.diagnostics(), ref.diagnostics(), u, u_ref);
  }
}

namespace {
// A cost registered in-process with no source text: it cannot be fused.
ramppi::PluginStatus x_squared(const void*, const ramppi::CostContext* ctx, int count,
                               const float* x, const float*, int, int, float weight, float* out) {
  for (int i = 0; i < count; ++i) out[i] += weight * x[i * ctx->state_dim] * x[i * ctx->state_dim];
  return nullptr;
}
ramppi::PluginStatus no_params(void*) { return nullptr; }
ramppi::PluginStatus valid(const void*, const ramppi::ValidateContext*, const char** problem) {
  *problem = nullptr;
  return nullptr;
}
const ramppi::CostOps kCostOps{&x_squared};
}  // namespace

TEST_CASE("fused: a plugin without source text runs the per-call path, with the same results") {
  ramppi::PluginDescriptor d{};
  d.magic = ramppi::kPluginMagic;
  d.abi_version = ramppi::kPluginAbiVersion;
  d.kind = ramppi::PluginKind::Cost;
  d.name = "fused_test_x_squared";
  d.doc = "x0^2, registered in-process without source text";
  d.version = "test";
  d.params_align = 1;
  d.init_params = &no_params;
  d.validate_params = &valid;
  d.cost = &kCostOps;
  ramppi::register_plugin(d, "<test>");
  const std::string text = R"(
[dynamics]
plugin = "double_integrator"
[controller]
samples = 40
horizon = 10
control_std = [0.5, 0.5]
u_min = [-1.0, -1.0]
u_max = [1.0, 1.0]
[[cost]]
plugin = "fused_test_x_squared"
)";
  ramppi::Controller lanes(make(text, "x_squared", ramppi::CpuKernels::lanes, 1));
  ramppi::Controller fused(make(text, "x_squared", ramppi::CpuKernels::fused, 1));
  CHECK(fused.backend().info().find("not fused") != std::string::npos);
  const std::vector<float> x = {0.3f, -0.2f, 0.f, 0.f};
  CHECK(same_bits(fused.compute(x), lanes.compute(x)));
  CHECK(same_bits(fused.diagnostics().cost, lanes.diagnostics().cost));
  ramppi::unregister_plugin("fused_test_x_squared");
}
