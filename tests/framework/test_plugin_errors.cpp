// Every plugin-load failure has its own message and reason (issue 2, point 2).
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "ramppi/sim/world.hpp"
#include "ramppi/config.hpp"
#include "ramppi/plugin_host.hpp"

namespace fs = std::filesystem;
using ramppi::PluginError;
using ramppi::PluginHost;
using ramppi::PluginKind;

static PluginError::Reason reason_of(PluginHost& host, const char* name, PluginKind kind,
                                     std::string& msg) {
  try {
    host.load(name, kind);
  } catch (const PluginError& e) {
    msg = e.what();
    return e.reason();
  }
  FAIL("expected a PluginError");
  return PluginError::Reason::NotFound;
}

TEST_CASE("plugin not found lists every folder searched") {
  PluginHost host({"/nonexistent/a", "/nonexistent/b"});
  std::string msg;
  CHECK(reason_of(host, "cvar", PluginKind::Risk, msg) == PluginError::Reason::NotFound);
  CHECK(msg.find("risk plugin 'cvar' not found") != std::string::npos);
  CHECK(msg.find("ramppi_cvar.so") != std::string::npos);
  CHECK(msg.find("/nonexistent/a") != std::string::npos);
  CHECK(msg.find("/nonexistent/b") != std::string::npos);
  CHECK(msg.find("RAMPPI_PLUGIN_PATH") != std::string::npos);
}

TEST_CASE("a file that is not a shared library: the loader's own message is shown") {
  const fs::path dir = fs::temp_directory_path() / "ramppi_test_broken";
  fs::create_directories(dir);
  std::ofstream(dir / "ramppi_broken.so") << "this is not an ELF file";
  PluginHost host({dir});
  std::string msg;
  CHECK(reason_of(host, "broken", PluginKind::Risk, msg) == PluginError::Reason::LoadFailed);
  CHECK(msg.find("could not be loaded") != std::string::npos);
  CHECK(msg.find("dlerror") != std::string::npos);  // Boost.DLL quotes dlerror()
  CHECK(msg.find("ramppi_broken.so") != std::string::npos);
}

TEST_CASE("a shared library without a descriptor") {
  PluginHost host({RAMPPI_FIXTURE_DIR});
  std::string msg;
  CHECK(reason_of(host, "nodescriptor", PluginKind::Risk, msg) == PluginError::Reason::NoDescriptor);
  CHECK(msg.find("not a ramppi plugin") != std::string::npos);
  CHECK(msg.find("ramppi_plugin_descriptor") != std::string::npos);
}

TEST_CASE("an ABI version mismatch") {
  PluginHost host({RAMPPI_FIXTURE_DIR});
  std::string msg;
  CHECK(reason_of(host, "badabi", PluginKind::Risk, msg) == PluginError::Reason::AbiMismatch);
  CHECK(msg.find("ABI version 999") != std::string::npos);
  CHECK(msg.find("speaks version 2") != std::string::npos);
  CHECK(msg.find("rebuild") != std::string::npos);
}

TEST_CASE("a plugin of the wrong kind") {
  PluginHost host;
  std::string msg;
  CHECK(reason_of(host, "gaussian", PluginKind::Risk, msg) == PluginError::Reason::WrongKind);
  CHECK(msg.find("'gaussian'") != std::string::npos);
  CHECK(msg.find("is a noise plugin, but a risk plugin is needed") != std::string::npos);
}

TEST_CASE("load errors in a config carry the config position") {
  const char* cfg = R"(
[dynamics]
plugin = "double_integrator"
[controller]
samples = 8
control_std = [1.0, 1.0]
u_min = [-1.0, -1.0]
u_max = [1.0, 1.0]
rollouts = 4
[controller.risk]
plugin = "gaussian"
)";
  try {
    ramppi::parse_world_config(cfg, "cfg.toml");
    FAIL("expected an error");
  } catch (const ramppi::ConfigError& e) {
    const std::string m = e.what();
    CHECK(m.find("cfg.toml:11:10: controller.risk.plugin = \"gaussian\"") != std::string::npos);
    CHECK(m.find("is a noise plugin, but a risk plugin is needed") != std::string::npos);
  }
}

TEST_CASE("the framework library links neither a plugin nor the simulation or the studies") {
  const fs::path out = fs::temp_directory_path() / "ramppi_needed_framework.txt";
  const std::string cmd = std::string("readelf -d " RAMPPI_BINARY_DIR "/framework/libramppi.so > ") + out.string();
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream in(out);
  std::string line, needed;
  while (std::getline(in, line))
    if (line.find("NEEDED") != std::string::npos) needed += line + "\n";
  CAPTURE(needed);
  CHECK(needed.find("libc.so") != std::string::npos);
  CHECK(needed.find("ramppi_") == std::string::npos);  // no libramppi_sim, libramppi_study, plugin
}

TEST_CASE("neither the ramppi executable nor the framework library links a plugin") {
  for (const char* bin : {RAMPPI_CLI, RAMPPI_BINARY_DIR "/framework/libramppi.so"}) {
    const fs::path out = fs::temp_directory_path() / "ramppi_needed.txt";
    const std::string cmd = std::string("readelf -d ") + bin + " > " + out.string();
    REQUIRE(std::system(cmd.c_str()) == 0);
    std::ifstream in(out);
    std::string line, needed;
    while (std::getline(in, line))
      if (line.find("NEEDED") != std::string::npos) needed += line + "\n";
    CAPTURE(needed);
    CHECK(needed.find("libc.so") != std::string::npos);  // readelf did list dependencies
    CHECK(needed.find("[ramppi_") == std::string::npos);  // no plugin library (ramppi_<name>.so)
    CHECK(needed.find("cuda") == std::string::npos);     // CUDA comes in at run time only
  }
}
