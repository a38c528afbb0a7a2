// Every plugin-load failure has its own message and reason (issue 2, point 2).
#include <doctest/doctest.h>

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>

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

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("ramppi_test_{}_{}", name, getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string load_error(const fs::path& file) {
  PluginHost host({file.parent_path()});
  try {
    host.load_file(file);
  } catch (const PluginError& e) {
    CHECK(e.reason() == PluginError::Reason::LoadFailed);
    return e.what();
  }
  FAIL("expected a PluginError for ", file.string());
  return {};
}

// What a message about a file that is not a usable plugin must not say: the hint for a plugin
// built against another ramppi, and the stale errno text Boost.DLL appends.
void check_no_misleading_hint(const std::string& m) {
  CHECK(m.find("Rebuild the plugin against") == std::string::npos);
  CHECK(m.find("Bad file descriptor") == std::string::npos);
  CHECK(m.find("file too short") == std::string::npos);
}

std::string copy_of_cvar(const fs::path& dir, uintmax_t bytes, const std::string& name) {
  const fs::path src = fs::path(RAMPPI_BINARY_DIR) / "plugins" / "ramppi_cvar.so";
  std::ifstream in(src, std::ios::binary);
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(data.size() > 1000);
  std::ofstream(dir / name, std::ios::binary) << data.substr(0, std::min<uintmax_t>(bytes, data.size()));
  return data;
}

}  // namespace

TEST_CASE("a file that is not an ELF file: what it is, without the loader's noise") {
  const fs::path dir = fresh_dir("broken");
  std::ofstream(dir / "ramppi_broken.so") << "this is not an ELF file";
  PluginHost host({dir});
  std::string msg;
  CHECK(reason_of(host, "broken", PluginKind::Risk, msg) == PluginError::Reason::LoadFailed);
  CAPTURE(msg);
  CHECK(msg.find("ramppi_broken.so is not a shared library: not an ELF file (23 bytes, starting \"this is \")") != std::string::npos);
  check_no_misleading_hint(msg);
  fs::remove_all(dir);
}

TEST_CASE("a zero-byte plugin file is 'empty', not 'file too short'") {
  const fs::path dir = fresh_dir("empty");
  std::ofstream(dir / "ramppi_empty.so");
  const std::string m = load_error(dir / "ramppi_empty.so");
  CAPTURE(m);
  CHECK(m.find("ramppi_empty.so is empty (0 bytes)") != std::string::npos);
  check_no_misleading_hint(m);
  fs::remove_all(dir);
}

TEST_CASE("a plugin cut short at any offset is a located error, not a SIGBUS in dlopen") {
  const fs::path dir = fresh_dir("truncated");
  const std::string whole = copy_of_cvar(dir, UINTMAX_MAX, "whole.so");
  const uintmax_t size = whole.size();
  std::vector<uintmax_t> cuts = {1, 3, 4, 16, 52, 63, 64, 65, 200, 1000, size - 1, size - 64, size / 2};
  for (int i = 1; i < 64; ++i) cuts.push_back(size * i / 64);
  for (uintmax_t cut : cuts) {
    CAPTURE(cut);
    const std::string name = fmt::format("ramppi_cut{}.so", cut);
    std::ofstream(dir / name, std::ios::binary) << whole.substr(0, cut);
    const std::string m = load_error(dir / name);
    CAPTURE(m);
    CHECK(m.find(name) != std::string::npos);
    const bool said = m.find("is truncated: " + std::to_string(cut) + " bytes") != std::string::npos ||
                      (cut < 4 && m.find("not an ELF file") != std::string::npos);
    CHECK(said);
    check_no_misleading_hint(m);
  }
  // The whole file loads: the check does not refuse complete plugins.
  PluginHost host({dir});
  CHECK_NOTHROW(host.load_file(dir / "whole.so"));
  fs::remove_all(dir);
}

TEST_CASE("an unreadable plugin file says so, once (run as another user when root)") {
  const fs::path dir = fresh_dir("unreadable");
  copy_of_cvar(dir, UINTMAX_MAX, "ramppi_locked.so");
  fs::permissions(dir / "ramppi_locked.so", fs::perms::none);
  fs::permissions(dir, fs::perms::all);
  fs::permissions(dir.parent_path(), fs::perms::others_exec, fs::perm_options::add);
  // Root reads any file: check in a child that drops to nobody first.
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(10);
    PluginHost host({dir});
    try {
      host.load_file(dir / "ramppi_locked.so");
    } catch (const PluginError& e) {
      const std::string m = e.what();
      const bool ok = m.find("ramppi_locked.so cannot be read: Permission denied (check its permissions)") !=
                          std::string::npos &&
                      m.find("Bad file descriptor") == std::string::npos &&
                      m.find("Rebuild the plugin against") == std::string::npos;
      if (!ok) std::fprintf(stderr, "unexpected message: %s\n", m.c_str());
      _exit(ok ? 0 : 11);
    }
    _exit(12);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  fs::remove_all(dir);
}

TEST_CASE("an object file and an executable are named as such") {
  const fs::path dir = fresh_dir("elftypes");
  fs::copy_file(RAMPPI_CLI, dir / "ramppi_exe.so");
  std::string m = load_error(dir / "ramppi_exe.so");
  CAPTURE(m);
  CHECK(m.find("is an executable") != std::string::npos);
  check_no_misleading_hint(m);
  const std::string obj = (dir / "obj.cpp").string();
  std::ofstream(obj) << "int f() { return 1; }\n";
  if (std::system(fmt::format("c++ -c -o {}/ramppi_obj.so {}", dir.string(), obj).c_str()) == 0) {
    m = load_error(dir / "ramppi_obj.so");
    CHECK(m.find("is an ELF object file, not a shared library") != std::string::npos);
  } else {
    MESSAGE("no c++ compiler on the PATH: the object-file case is not checked");
  }
  fs::remove_all(dir);
}

TEST_CASE("a complete library that dlopen refuses: the loader's text, not Boost's stale errno") {
  const std::string m = load_error(fs::path(RAMPPI_FIXTURE_DIR) / "ramppi_undefined.so");
  CAPTURE(m);
  CHECK(m.find("could not be loaded: the dynamic loader says:") != std::string::npos);
  CHECK(m.find("undefined symbol: ramppi_fixture_missing_symbol") != std::string::npos);
  CHECK(m.find("Bad file descriptor") == std::string::npos);
  CHECK(m.find("ldd") != std::string::npos);
}

TEST_CASE("ramppi plugins NAME --path DIR reports DIR's broken plugin instead of showing the next folder's") {
  const fs::path dir = fresh_dir("plugins_path");
  copy_of_cvar(dir, 5000, "ramppi_cvar.so");
  const fs::path out = dir / "out.txt";
  const std::string cmd = fmt::format("{} plugins cvar --path {} > {} 2>&1", RAMPPI_CLI, dir.string(), out.string());
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CAPTURE(text);
  REQUIRE(WIFEXITED(rc));
  CHECK(WEXITSTATUS(rc) == 3);
  CHECK(text.find((dir / "ramppi_cvar.so").string() + " is truncated") != std::string::npos);
  CHECK(text.find("Conditional value at risk") == std::string::npos);  // not the build's cvar
  // The whole listing warns, and says the broken file shadows the good one.
  const std::string all = fmt::format("{} plugins --path {} > {} 2>&1", RAMPPI_CLI, dir.string(), out.string());
  CHECK(std::system(all.c_str()) == 0);
  std::ifstream in2(out);
  const std::string listing((std::istreambuf_iterator<char>(in2)), std::istreambuf_iterator<char>());
  CAPTURE(listing);
  CHECK(listing.find("warning: skipped " + (dir / "ramppi_cvar.so").string()) != std::string::npos);
  CHECK(listing.find("configs naming 'cvar' get this error") != std::string::npos);
  fs::remove_all(dir);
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
