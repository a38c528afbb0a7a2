// The CUDA backend's fused kernels compile (NVRTC, sm_90) for every shipped plugin, on any
// machine with the toolkit: no GPU is needed to compile. This is what CI checks of the GPU
// code; tests/cuda/test_cuda_parity.cpp runs it on a device.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include "cuda_test_configs.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/sim/world.hpp"

#ifdef RAMPPI_HAVE_CUDA
TEST_CASE("every shipped plugin's device code compiles into a fused kernel (NVRTC, sm_90)") {
  for (const auto& [name, cfg] : ramppi::test::cuda_configs()) {
    CAPTURE(name);
    const auto config = ramppi::parse_world_config(cfg, name, RAMPPI_SOURCE_DIR "/configs");
    std::string log;
    CHECK_NOTHROW(log = ramppi::cuda_compile_check(config, "sm_90"));
  }
}

TEST_CASE("the fused kernels compile with every parameter value baked in as a literal") {
  auto config = ramppi::parse_world_config(ramppi::test::cuda_configs().front().second,
                                           "baked.toml", RAMPPI_SOURCE_DIR "/configs");
  config.settings.cuda.params = ramppi::CudaParams::baked;
  CHECK_NOTHROW(ramppi::cuda_compile_check(config, "sm_90"));
}

TEST_CASE("a JIT compile error names the plugin and shows the compiler's log") {
  std::string cfg = ramppi::test::cuda_configs().front().second;
  cfg = fmt::format("plugin_path = [\"{}\"]\n", RAMPPI_FIXTURE_DIR) + cfg;
  const auto p = cfg.find("plugin = \"cvar\"");
  REQUIRE(p != std::string::npos);
  cfg.replace(p, 15, "plugin = \"hostonly\"");
  cfg.replace(cfg.find("alpha = 0.7"), 11, "");
  const auto config = ramppi::parse_world_config(cfg, "hostonly.toml");
  try {
    ramppi::cuda_compile_check(config, "sm_90");
    FAIL("expected a compile error");
  } catch (const ramppi::BackendError& e) {
    const std::string m = e.what();
    CAPTURE(m);
    CHECK(m.find("JIT compile of the fused kernel failed") != std::string::npos);
    CHECK(m.find("plugin hostonly") != std::string::npos);  // the #line tag in the log
    CHECK(m.find("std") != std::string::npos);
  }
}
#else
TEST_CASE("CUDA backend not built") {
  MESSAGE("SKIPPED: ramppi was built without the CUDA toolkit (RAMPPI_CUDA=OFF or no toolkit)");
}
#endif
