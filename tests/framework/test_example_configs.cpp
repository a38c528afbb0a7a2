// Every shipped config validates; every example (one per risk metric, one per disturbance)
// runs a few controller iterations and returns finite controls within the limits (issue 3).
#include <doctest/doctest.h>

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <set>

#include "ramppi/sim/world.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/sim/simulator.hpp"

namespace fs = std::filesystem;

static std::vector<fs::path> tomls(const fs::path& dir) {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".toml") v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

TEST_CASE("every controller config under configs/ validates") {
  const fs::path root = RAMPPI_SOURCE_DIR "/configs";
  int n = 0;
  for (const char* sub : {"", "examples", "bench"})
    for (const auto& f : tomls(root / sub)) {
      CAPTURE(f);
      CHECK_NOTHROW({
        auto c = ramppi::load_world_config(f);
        ramppi::load_simulation_config(f, c);
      });
      ++n;
    }
  CHECK(n >= 15);
}

TEST_CASE("one example per risk metric and per disturbance runs") {
  const fs::path dir = RAMPPI_SOURCE_DIR "/configs/examples";
  std::set<std::string> risks, noises;
  for (const auto& f : tomls(dir)) {
    CAPTURE(f);
    auto cfg = ramppi::load_world_config(f);
    cfg.settings.threads = 2;
    risks.insert(cfg.risk_metric.name());
    noises.insert(cfg.disturbance.noise.name());
    const auto umin = cfg.settings.u_min, umax = cfg.settings.u_max;
    ramppi::Controller c(std::move(cfg));
    std::vector<float> x(c.state_dim(), 0.f);
    for (int it = 0; it < 3; ++it) {
      const auto u = c.compute(x);
      for (size_t j = 0; j < u.size(); ++j) {
        CHECK(std::isfinite(u[j]));
        CHECK(u[j] >= umin[j]);
        CHECK(u[j] <= umax[j]);
      }
    }
    CHECK(c.diagnostics().risk.size() == c.diagnostics().cost.size());
  }
  for (const char* r : {"cvar", "var", "chance", "mean", "worst_case", "entropic", "mean_variance"})
    CHECK_MESSAGE(risks.count(r), "no example config for risk plugin " << r);
  for (const char* n : {"gaussian", "uniform", "impulse", "student_t", "mixture", "none"})
    CHECK_MESSAGE(noises.count(n), "no example config for noise plugin " << n);
}
