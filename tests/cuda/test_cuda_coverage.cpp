// Every shipped plugin is in the CUDA test configs (cuda_test_configs.hpp), so that the
// NVRTC compile test (test_cuda_compile.cpp, no GPU needed) and the CPU/GPU parity test
// (test_cuda_parity.cpp, on a GPU) cover it. Runs without a GPU and without the CUDA
// toolkit: it only parses the configs.
#include <doctest/doctest.h>

#include <filesystem>
#include <set>
#include <string>

#include "ramppi/sim/world.hpp"
#include "cuda_test_configs.hpp"
#include "ramppi/config.hpp"

namespace fs = std::filesystem;

TEST_CASE("every shipped plugin is in a CUDA parity config") {
  // The shipped plugins: the files the build put in its plugin folder.
  std::set<std::string> shipped;
  for (const auto& e : fs::directory_iterator(RAMPPI_BINARY_DIR "/plugins")) {
    const std::string stem = e.path().stem().string();
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".so" || ext == ".dylib" || ext == ".dll") &&
        stem.rfind("ramppi_", 0) == 0)
      shipped.insert(stem.substr(7));
  }
  REQUIRE(shipped.size() >= 4);

  // What the fused kernels of the configs contain: the noise and risk plugins only where the
  // risk stage is on (kernel_source.cpp leaves them out otherwise).
  std::set<std::string> covered;
  for (const auto& [name, text] : ramppi::test::cuda_configs()) {
    CAPTURE(name);
    const auto c = ramppi::parse_world_config(text, name, RAMPPI_SOURCE_DIR "/configs");
    covered.insert(c.dynamics.descriptor().name);
    for (const auto* list : {&c.running, &c.terminal, &c.risk_costs})
      for (const auto& t : *list) covered.insert(t.plugin.descriptor().name);
    if (c.risk.enabled) {
      covered.insert(c.disturbance.noise.descriptor().name);
      covered.insert(c.risk_metric.descriptor().name);
    }
  }
  for (const std::string& p : shipped) {
    CAPTURE(p);
    CHECK_MESSAGE(
        covered.count(p) == 1,
        "shipped plugin '"
            << p
            << "' is in no config of tests/cuda/cuda_test_configs.hpp "
               "(with the risk stage on, for noise and risk plugins): add one, so that its device "
               "code is compiled (test_cuda_compile) and compared with the CPU (test_cuda_parity)");
  }
}
