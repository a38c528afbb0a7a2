// The run-time compile of the fused CPU kernels with the cache's precompiled prelude
// (framework/src/cpu_fused_jit.hpp): built only when the cache already holds a kernel (the
// first compile in an empty cache is the source whole); the same bits as the source compiled
// whole; a damaged, cut-short, foreign or unsealed .gch is discarded and built again, never
// used; and a cache folder that cannot be written still compiles (without the prelude) and
// runs. A case that needs the prelude first compiles another config's kernel into its cache.
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "cpu_fused_jit.hpp"
#include "cpu_fused_source.hpp"
#include "fused_test_util.hpp"
#include "loadable_library.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/sim/world.hpp"

namespace fs = std::filesystem;
using ramppi::detail::FusedOrigin;

namespace {

using fused_test::same_bits;
using fused_test::ScopedEnv;
using fused_test::source_of;

fs::path scratch(const std::string& name) { return fused_test::scratch("prelude", name); }

// A config none of whose sources is built in (the test configs are not shipped), fused.
ramppi::ControllerConfig test_config(int which) {
  auto c = fused_test::test_config(which);
  c.settings.cpu.kernels = ramppi::CpuKernels::fused;
  return c;
}

// g++ behind a name that does not say so: no precompiled prelude (the source compiled whole).
std::string plain_compiler(const fs::path& d) {
  const fs::path f = d / "bin" / "plain-c++";
  fs::create_directories(f.parent_path());
  std::ofstream(f) << "#!/bin/sh\nif [ \"$1\" = --version ]; then echo 'plain 1.0'; exit 0; fi\n"
                      "exec g++ \"$@\"\n";
  fs::permissions(f, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                         fs::perms::others_read | fs::perms::others_exec);
  return f.string();
}

// The cases below test the cache's own prelude, so they compile with a g++ that ramppi's build
// did not precompile a prelude for: `g++` on PATH in front of the real one, a GCC of another
// version line (another key), so that the prelude built with ramppi (build_fused_prelude,
// tested at the end) is not found. For a scope, the children of forks included.
struct CacheOnlyGcc {
  ScopedEnv path;
  explicit CacheOnlyGcc(const fs::path& d) : path("PATH", install(d) + ":" + std::getenv("PATH")) {}
  static std::string install(const fs::path& d) {
    const fs::path f = d / "gcc-bin" / "g++";
    fs::create_directories(f.parent_path());
    std::ofstream(f) << "#!/bin/sh\n"
                        "if [ \"$1\" = --version ]; then echo 'g++ (ramppi test, cache prelude "
                        "only) 0'; exit 0; fi\n"
                        "exec /usr/bin/g++ \"$@\"\n";
    fs::permissions(f, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                           fs::perms::others_read | fs::perms::others_exec);
    return f.parent_path().string();
  }
};

std::vector<fs::path> files_named(const fs::path& d, const std::string& prefix,
                                  const std::string& suffix) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(d)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) == 0 && n.size() >= suffix.size() &&
        n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(e.path());
  }
  return out;
}

// <cache>/prelude-<key>/prelude.hpp.gch, each there is.
std::vector<fs::path> prelude_gchs(const fs::path& cache) {
  std::vector<fs::path> out;
  for (const fs::path& f : files_named(cache, "prelude-", ""))
    if (fs::exists(f / "prelude.hpp.gch")) out.push_back(f / "prelude.hpp.gch");
  return out;
}

// Two iterations: u and the per-sample S and rho, concatenated.
std::vector<float> results(ramppi::Controller& c) {
  std::vector<float> x(c.state_dim(), 0.f), out;
  for (int it = 0; it < 2; ++it) {
    for (float v : c.compute(x)) out.push_back(v);
    for (float v : c.diagnostics().cost) out.push_back(v);
    for (float v : c.diagnostics().risk) out.push_back(v);
  }
  return out;
}

std::vector<float> results_of(ramppi::ControllerConfig c, const std::string& expect_info) {
  ramppi::Controller ctl(std::move(c));
  const std::string info = ctl.backend().info();
  CAPTURE(info);
  CHECK(info.find(expect_info) != std::string::npos);
  return results(ctl);
}

// A folder every user may read and enter, and none but root write.
void make_read_only(const fs::path& dir) {
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                           fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
}

// Runs `child` in a forked process that first drops to nobody when root (root writes to any
// folder, so a read-only one is read-only only to another user). `child` returns an exit status
// (0 when its checks held, else it says why on stderr) and fills the results it computed, which
// come back through out/results.bin (out writable by all); n of them are expected.
std::vector<float> results_as_nobody(const fs::path& out, size_t n,
                                     const std::function<int(std::vector<float>&)>& child) {
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(10);
    std::vector<float> v;
    if (const int code = child(v); code != 0) _exit(code);
    std::ofstream(out / "results.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(v.data()),
               static_cast<std::streamsize>(v.size() * sizeof(float)));
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  std::vector<float> got(n);
  std::ifstream in(out / "results.bin", std::ios::binary);
  in.read(reinterpret_cast<char*>(got.data()),
          static_cast<std::streamsize>(got.size() * sizeof(float)));
  CHECK(in.gcount() == static_cast<std::streamsize>(got.size() * sizeof(float)));
  return got;
}

// Compiles config `which`'s kernel (its source with `extra` after it) with g++ into the cache
// (whole when the cache is empty): from then on the cache holds a kernel, and a compile builds
// the prelude when it is missing.
fs::path compile_other_kernel(int which, const std::string& extra = "") {
  ramppi::CpuSettings s;
  auto r = ramppi::detail::find_fused_kernels(source_of(test_config(which)) + extra, s);
  CAPTURE(r.error);
  REQUIRE(r.error.empty());
  REQUIRE(r.kernels.origin == FusedOrigin::compiled);
  return r.kernels.file;
}

// `src` compiled with the default settings: no error, no warning, compiled (not found).
ramppi::detail::FusedCompileResult compiled_cleanly(const std::string& src) {
  auto r = ramppi::detail::find_fused_kernels(src, ramppi::CpuSettings{});
  CAPTURE(r.error);
  REQUIRE(r.error.empty());
  CHECK(r.warnings.empty());
  CHECK(r.kernels.origin == FusedOrigin::compiled);
  return r;
}

}  // namespace

TEST_CASE("an empty cache's first compile is the source whole; the second builds the prelude") {
  const fs::path d = scratch("first");
  const CacheOnlyGcc own_gcc(d);
  const fs::path cache_dir = d / "cache";
  ScopedEnv cache("RAMPPI_CACHE_DIR", cache_dir.string());
  const auto config = test_config(0);
  const std::string src = source_of(config);
  ramppi::CpuSettings s;
  auto r = compiled_cleanly(src);
  CHECK(!r.kernels.prelude_precompiled);
  CHECK(files_named(cache_dir, "prelude-", "").empty());  // not built
  const fs::path first_lib = r.kernels.file;
  r = {};
  const std::vector<float> whole = results_of(config, "kernels from the cache");
  // Another plugin set: the cache holds a kernel now, so the prelude is built and used.
  r = compiled_cleanly(source_of(test_config(8)));
  CHECK(r.kernels.prelude_precompiled);
  CHECK(prelude_gchs(cache_dir).size() == 1);
  r = {};
  // The first config compiled again with it (its library removed): the bits of the whole one.
  REQUIRE(fs::remove(first_lib));
  r = ramppi::detail::find_fused_kernels(src, s);
  REQUIRE(r.error.empty());
  CHECK(r.warnings.empty());
  CHECK(r.kernels.prelude_precompiled);
  r = {};
  CHECK(same_bits(results_of(config, "kernels from the cache"), whole));
  CHECK(prelude_gchs(cache_dir).size() == 1);
  fs::remove_all(d);
}

TEST_CASE("a run-time compile with the precompiled prelude gives the bits of the whole source") {
  const fs::path d = scratch("bits");
  const CacheOnlyGcc own_gcc(d);
  ScopedEnv cache("RAMPPI_CACHE_DIR", (d / "cache").string());
  const std::string plain = plain_compiler(d);
  compile_other_kernel(10);   // whole, and the cache holds a kernel
  for (int which : {0, 8}) {  // the first builds the prelude, the second finds it
    CAPTURE(which);
    const auto config = test_config(which);
    ramppi::CpuSettings s;
    auto r = ramppi::detail::find_fused_kernels(source_of(config), s);
    CAPTURE(r.error);
    REQUIRE(r.error.empty());
    CHECK(r.warnings.empty());
    CHECK(r.kernels.origin == FusedOrigin::compiled);
    CHECK(r.kernels.prelude_precompiled);
    CHECK(prelude_gchs(d / "cache").size() == 1);
    r = {};
    auto whole = config;
    whole.settings.cpu.compiler = plain;
    CHECK(same_bits(results_of(config, "kernels from the cache"),
                    results_of(whole, "kernels compiled in")));
  }
  // Only the GCC compile made a prelude; the cache keeps the whole source of each kernel.
  CHECK(prelude_gchs(d / "cache").size() == 1);
  CHECK(files_named(d / "cache", "cpu-", ".cpp").size() == 5);
  for (const fs::path& f : files_named(d / "cache", "cpu-", ".cpp")) {
    std::ifstream in(f);
    std::string first;
    std::getline(in, first);
    CHECK(first == "// ramppi CPU fused lane kernels");
  }
  fs::remove_all(d);
}

TEST_CASE("a damaged, foreign or unsealed precompiled prelude is built again, not used") {
  const fs::path d = scratch("damaged");
  const CacheOnlyGcc own_gcc(d);
  const fs::path cache_dir = d / "cache";
  ScopedEnv cache("RAMPPI_CACHE_DIR", cache_dir.string());
  const auto config = test_config(0);
  const std::string src = source_of(config);
  ramppi::CpuSettings s;
  compile_other_kernel(8);  // stays in the cache throughout: the prelude is built when missing
  auto first = ramppi::detail::find_fused_kernels(src, s);
  REQUIRE(first.error.empty());
  REQUIRE(first.kernels.prelude_precompiled);
  const fs::path lib = first.kernels.file;
  first = {};
  const auto gchs = prelude_gchs(cache_dir);
  REQUIRE(gchs.size() == 1);
  const fs::path gch = gchs[0];
  const fs::path hpp = fs::path(gch).replace_extension();  // prelude-<key>/prelude.hpp
  REQUIRE(fs::exists(hpp));
  const auto size = fs::file_size(gch);
  const fs::path good = d / "good.gch";
  fs::copy_file(gch, good);
  // A valid .gch of the same prelude for other flags (GCC refuses it: -fexceptions differs).
  const fs::path foreign = d / "foreign" / hpp.filename();
  fs::create_directories(foreign.parent_path());
  fs::copy_file(hpp, foreign);
  const std::string cmd = std::string("g++ ") + ramppi::detail::fused_compile_flags() +
                          " -fexceptions -x c++-header " + foreign.string() + " -o " +
                          foreign.string() + ".gch";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const std::vector<float> expected = results_of(config, "kernels from the cache");

  struct Damage {
    const char* what;
    const char* warning;
    std::function<void()> apply;
  };
  const char* rebuilt = "discarded, building it again";
  const std::vector<Damage> damages = {
      {"cut short", rebuilt, [&] { fs::resize_file(gch, size / 2); }},
      {"bit flips", rebuilt,
       [&] {
         std::fstream f(gch, std::ios::in | std::ios::out | std::ios::binary);
         for (std::streamoff at = 4096; at < static_cast<std::streamoff>(size); at += 99991) {
           f.seekg(at);
           const char c = static_cast<char>(f.get() ^ 0x5a);
           f.seekp(at);
           f.put(c);
         }
       }},
      {"a .gch for other flags in its place", rebuilt,
       [&] {
         fs::copy_file(foreign.string() + ".gch", gch, fs::copy_options::overwrite_existing);
       }},
      {"its seal gone", rebuilt, [&] { fs::remove(ramppi::detail::seal_of(gch)); }},
      {"its header changed", rebuilt, [&] { std::ofstream(hpp, std::ios::app) << "int x;\n"; }},
      {"a .gch for other flags in its place, sealed (GCC does not take it)", "was not used by",
       [&] {
         fs::copy_file(foreign.string() + ".gch", gch, fs::copy_options::overwrite_existing);
         REQUIRE(ramppi::detail::seal_library(gch).empty());
       }},
  };
  for (const Damage& dm : damages) {
    CAPTURE(dm.what);
    // Each time from the good prelude, and without the kernel (so that it is compiled again).
    fs::copy_file(good, gch, fs::copy_options::overwrite_existing);
    REQUIRE(ramppi::detail::seal_library(gch).empty());
    REQUIRE(fs::remove(lib));
    dm.apply();
    auto r = ramppi::detail::find_fused_kernels(src, s);
    CAPTURE(r.error);
    REQUIRE(r.error.empty());
    REQUIRE(r.warnings.size() == 1);
    CHECK(r.warnings[0].find(dm.warning) != std::string::npos);
    CHECK(r.warnings[0].find(gch.filename().string()) != std::string::npos);
    CHECK(r.kernels.origin == FusedOrigin::compiled);
    CHECK(r.kernels.prelude_precompiled != (std::string(dm.warning) == "was not used by"));
    r = {};
    CHECK(same_bits(results_of(config, "kernels from the cache"), expected));
  }
  // The last round discarded the refused one: the next compile builds it again and uses it.
  CHECK(!fs::exists(gch));
  REQUIRE(fs::remove(lib));
  auto r = ramppi::detail::find_fused_kernels(src, s);
  REQUIRE(r.error.empty());
  CHECK(r.warnings.empty());
  CHECK(r.kernels.prelude_precompiled);
  CHECK(fs::exists(gch));
  fs::remove_all(d);
}

TEST_CASE(
    "a cache folder that cannot be written: compiled without the prelude, run, not kept "
    "(as another user when root)") {
  const fs::path d = scratch("readonly");
  const CacheOnlyGcc own_gcc(d);
  fs::permissions(d, fs::perms::all);
  const fs::path cache_dir = d / "cache", out = d / "out";
  fs::create_directories(cache_dir);
  fs::create_directories(out);
  fs::permissions(out, fs::perms::all);
  make_read_only(cache_dir);
  const auto config = test_config(0);
  // The same kernel from a writable cache, here.
  std::vector<float> expected;
  {
    ScopedEnv cache("RAMPPI_CACHE_DIR", (d / "writable").string());
    expected = results_of(config, "kernels compiled in");
  }
  const std::vector<float> got =
      results_as_nobody(out, expected.size(), [&](std::vector<float>& v) {
        setenv("RAMPPI_CACHE_DIR", cache_dir.c_str(), 1);
        ramppi::CpuSettings s;
        auto r = ramppi::detail::find_fused_kernels(source_of(config), s);
        if (!r.error.empty() || r.warnings.size() != 1 ||
            r.warnings[0].find("cannot be written") == std::string::npos ||
            r.kernels.prelude_precompiled) {
          std::fprintf(stderr, "error: %s\nwarnings: %zu %s\n", r.error.c_str(), r.warnings.size(),
                       r.warnings.empty() ? "" : r.warnings[0].c_str());
          return 11;
        }
        r = {};
        ramppi::Controller ctl(config);
        const std::string info = ctl.backend().info();
        if (info.find("kernels compiled in") == std::string::npos) {
          std::fprintf(stderr, "info: %s\n", info.c_str());
          return 12;
        }
        v = results(ctl);
        return 0;
      });
  CHECK(same_bits(got, expected));
  CHECK(fs::is_empty(cache_dir));
  fs::remove_all(d);
}

TEST_CASE("a plugin that does not compile: the same message with the precompiled prelude") {
  const fs::path d = scratch("error");
  const CacheOnlyGcc own_gcc(d);
  ScopedEnv cache("RAMPPI_CACHE_DIR", (d / "cache").string());
  const std::string src = source_of(test_config(0)) +
                          "#line 7 \"plugin broken (ramppi_broken.so)\"\n"
                          "int ramppi_broken = no_such_name;\n";
  // The error after the compiler's name and how it ended; the kept source; the log.
  auto error_of = [&](const ramppi::CpuSettings& s) {
    const auto r = ramppi::detail::find_fused_kernels(src, s);
    CAPTURE(r.error);
    REQUIRE(!r.error.empty());
    const size_t b = r.error.find("exited with status");
    REQUIRE(b != std::string::npos);
    return r.error.substr(b);
  };
  ramppi::CpuSettings gcc, plain;
  plain.compiler = plain_compiler(d);
  compile_other_kernel(8);  // so that the prelude is built
  const std::string with_pch = error_of(gcc);
  CAPTURE(with_pch);
  CHECK(prelude_gchs(d / "cache").size() == 1);  // built, and used
  CHECK(with_pch.find("plugin broken (ramppi_broken.so):7:") != std::string::npos);
  CHECK(with_pch.find("no_such_name") != std::string::npos);
  CHECK(with_pch.find(".gch") == std::string::npos);  // the -H lines are not in it
  const std::string whole = error_of(plain);
  // The first line (the first error) is the same; the kept source is the whole one.
  const std::string kept_at = " (source kept in ";
  CHECK(with_pch.substr(0, with_pch.find(kept_at)) == whole.substr(0, whole.find(kept_at)));
  CHECK(with_pch.find("error: ") < with_pch.find(kept_at));
  const auto kept = files_named(d / "cache", "cpu-", "-failed.cpp");
  REQUIRE(kept.size() == 2);
  for (const fs::path& f : kept) {
    std::ifstream in(f);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(text == src);
  }
  fs::remove_all(d);
}

TEST_CASE("clang: the source compiled whole, no precompiled prelude, the same bits") {
  if (std::system("clang++ --version >/dev/null 2>&1") != 0) {
    MESSAGE("no clang++ on PATH: not tested here");
    return;
  }
  const fs::path d = scratch("clang");
  const CacheOnlyGcc own_gcc(d);
  ScopedEnv cache("RAMPPI_CACHE_DIR", (d / "cache").string());
  const auto config = test_config(0);
  ramppi::CpuSettings s;
  s.compiler = "clang++";
  auto r = ramppi::detail::find_fused_kernels(source_of(config), s);
  CAPTURE(r.error);
  REQUIRE(r.error.empty());
  CHECK(r.warnings.empty());
  CHECK(!r.kernels.prelude_precompiled);
  CHECK(files_named(d / "cache", "prelude-", "").empty());
  r = {};
  auto with_clang = config;
  with_clang.settings.cpu.compiler = "clang++";
  const auto a = results_of(with_clang, "kernels from the cache");
  CHECK(std::all_of(a.begin(), a.end(), [](float v) { return std::isfinite(v); }));
  // g++, with the prelude (built: the cache holds clang's kernel).
  CHECK(same_bits(a, results_of(config, "kernels compiled in")));
  CHECK(prelude_gchs(d / "cache").size() == 1);
  fs::remove_all(d);
}

TEST_CASE("processes that build the prelude at once: each gets a whole one, one stays") {
  const fs::path d = scratch("concurrent");
  const CacheOnlyGcc own_gcc(d);
  const fs::path cache_dir = d / "cache";
  ScopedEnv cache("RAMPPI_CACHE_DIR", cache_dir.string());
  // Three configs of different sources, compiled at once into a cache that holds one other
  // kernel (compiled whole) and no prelude.
  compile_other_kernel(0, "int ramppi_test_other_kernel = 1;\n");  // a source of its own
  REQUIRE(files_named(cache_dir, "prelude-", "").empty());
  std::vector<std::string> sources;
  for (int which : {0, 8, 10}) sources.push_back(source_of(test_config(which)));
  std::vector<pid_t> pids;
  for (const std::string& src : sources) {
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      ramppi::CpuSettings s;
      const auto r = ramppi::detail::find_fused_kernels(src, s);
      if (!r.error.empty() || !r.warnings.empty() || !r.kernels.prelude_precompiled) {
        std::fprintf(stderr, "error: %s\nwarnings: %zu %s\n", r.error.c_str(), r.warnings.size(),
                     r.warnings.empty() ? "" : r.warnings[0].c_str());
        _exit(11);
      }
      _exit(0);
    }
    pids.push_back(pid);
  }
  for (const pid_t pid : pids) {
    int status = 0;
    waitpid(pid, &status, 0);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
  }
  CHECK(prelude_gchs(cache_dir).size() == 1);
  CHECK(files_named(cache_dir, "cpu-", ".so").size() == 4);
  CHECK(files_named(cache_dir, "tmp-", "").empty());
  // The one that stayed is whole: a later compile takes it without a warning (also with no
  // kernel in the cache: an existing valid prelude is always used).
  for (const fs::path& f : files_named(cache_dir, "cpu-", ".so")) fs::remove(f);
  ramppi::CpuSettings s;
  const auto r = ramppi::detail::find_fused_kernels(sources[0], s);
  CHECK(r.error.empty());
  CHECK(r.warnings.empty());
  CHECK(r.kernels.prelude_precompiled);
  fs::remove_all(d);
}

// The prelude built with ramppi (build_fused_prelude, run by ramppi_fused_aot at build time).
TEST_CASE("build_fused_prelude: built once, up to date after, a damaged one built again") {
  const fs::path d = scratch("aot");
  const std::string src = source_of(test_config(0));
  auto p = ramppi::detail::build_fused_prelude(src, d);
  CAPTURE(p.why_not);
  REQUIRE(p.why_not.empty());
  CHECK(!p.up_to_date);
  CHECK(p.name.rfind("prelude-", 0) == 0);
  const fs::path gch = d / p.name / "prelude.hpp.gch";
  CHECK_NOTHROW(ramppi::detail::check_seal(gch));
  // The header is the source's text up to the first plugin's code.
  std::ifstream in(d / p.name / "prelude.hpp");
  const std::string hpp((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(!hpp.empty());
  CHECK(src.compare(0, hpp.size(), hpp) == 0);
  const std::string next = "#line 1 \"plugin ";
  CHECK(src.compare(hpp.size(), next.size(), next) == 0);
  // The same source (or another config's: the prelude is every config's) again: up to date.
  const auto again = ramppi::detail::build_fused_prelude(source_of(test_config(8)), d);
  CHECK(again.why_not.empty());
  CHECK(again.up_to_date);
  CHECK(again.name == p.name);
  fs::resize_file(gch, fs::file_size(gch) / 2);
  const auto rebuilt = ramppi::detail::build_fused_prelude(src, d);
  CHECK(rebuilt.why_not.empty());
  CHECK(!rebuilt.up_to_date);
  CHECK_NOTHROW(ramppi::detail::check_seal(gch));
  CHECK(files_named(d, "tmp-", "").empty());
  fs::remove_all(d);
}

TEST_CASE(
    "the build's prelude: the first compile in an empty or read-only cache includes it, the "
    "bits of the whole source") {
  const fs::path built = fs::path(RAMPPI_BINARY_DIR) / "fused-kernels";
  if (!fs::exists(built / "stamp")) {
    MESSAGE("this build compiled no built-in kernels (RAMPPI_BUILD_FUSED_KERNELS off): not tested");
    return;
  }
  // The build ran ramppi_fused_aot with g++ on PATH (tools/install_deps.sh installs it).
  REQUIRE(files_named(built, "prelude-", "").size() == 1);
  const fs::path d = scratch("built");
  fs::permissions(d, fs::perms::all);
  const fs::path cache_dir = d / "cache", out = d / "out";
  fs::create_directories(out);
  fs::permissions(out, fs::perms::all);
  const auto config = test_config(0);
  const std::string src = source_of(config);
  std::vector<float> whole;
  {
    auto plain = config;
    plain.settings.cpu.compiler = plain_compiler(d);
    ScopedEnv cache("RAMPPI_CACHE_DIR", (d / "whole").string());
    whole = results_of(plain, "kernels compiled in");
  }
  {
    ScopedEnv cache("RAMPPI_CACHE_DIR", cache_dir.string());
    auto r = compiled_cleanly(src);
    CHECK(r.kernels.prelude_precompiled);
    CHECK(r.kernels.prelude_built_in);
    CHECK(files_named(cache_dir, "prelude-", "").empty());  // none of the cache's built
    r = {};
    CHECK(same_bits(results_of(config, "kernels from the cache"), whole));
  }
  // A cache folder that cannot be written (a read-only home): compiled in a temporary folder,
  // with the build's prelude still; as nobody when root.
  const fs::path ro = d / "readonly";
  fs::create_directories(ro);
  make_read_only(ro);
  const std::vector<float> got = results_as_nobody(out, whole.size(), [&](std::vector<float>& v) {
    setenv("RAMPPI_CACHE_DIR", ro.c_str(), 1);
    ramppi::CpuSettings s;
    auto r = ramppi::detail::find_fused_kernels(src, s);
    if (!r.error.empty() || r.warnings.size() != 1 || !r.kernels.prelude_built_in) {
      std::fprintf(stderr, "error: %s\nwarnings: %zu %s\nbuilt-in prelude: %d\n", r.error.c_str(),
                   r.warnings.size(), r.warnings.empty() ? "" : r.warnings[0].c_str(),
                   int(r.kernels.prelude_built_in));
      return 11;
    }
    r = {};
    ramppi::Controller ctl(config);
    v = results(ctl);
    return 0;
  });
  CHECK(same_bits(got, whole));
  CHECK(fs::is_empty(ro));
  fs::remove_all(d);
}
