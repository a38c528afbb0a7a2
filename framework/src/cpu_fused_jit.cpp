#include "cpu_fused_jit.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "child_process.hpp"
#include "library_location.hpp"
#include "loadable_library.hpp"

namespace ramppi::detail {

namespace fs = std::filesystem;

namespace {

constexpr size_t kMessageLog = 4000;  // compiler output shown in a message, at most

fs::path cache_root() {
  if (const char* d = std::getenv("RAMPPI_CACHE_DIR")) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME")) return fs::path(d) / "ramppi";
  if (const char* d = std::getenv("HOME")) return fs::path(d) / ".cache" / "ramppi";
  return fs::temp_directory_path() / "ramppi-cache";
}

// What the machine's vector units are: -march=native code is valid only on the same kind.
std::string cpu_identity() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, id;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0 || line.rfind("flags", 0) == 0) {
      id += line + "\n";
      if (line.rfind("flags", 0) == 0) break;
    }
  return id;
}

std::string capped(const std::string& log, size_t total) {
  if (log.size() <= kMessageLog && total <= log.size()) return log;
  return fmt::format("{}\n... ({} bytes of output in all, the first {} shown)",
                     log.substr(0, kMessageLog), total, kMessageLog);
}

// The compiler's identity (its version line), once per compiler, PATH and process; empty and *why
// set when it does not run.
std::string compiler_identity(const CpuSettings& s, std::string* why) {
  // Keyed by the compiler and PATH (where a name is looked up); under compile_mutex.
  static std::map<std::string, std::string> known;
  const char* path = std::getenv("PATH");
  const std::string where = s.compiler + '\n' + (path ? path : "");
  if (auto it = known.find(where); it != known.end()) return it->second;
  const ChildResult r = run_child({s.compiler, "--version"}, s.compile_time_limit_s);
  if (!r.ok()) {
    *why = fmt::format("the C++ compiler '{}' (controller.cpu.compiler) {}{}", s.compiler,
                       r.started ? "--version " : "", r.how_it_ended(s.compile_time_limit_s));
    return {};
  }
  const std::string id = r.output.substr(0, r.output.find('\n'));
  known[where] = id;
  return id;
}

// Writes text to file, all of it or nothing (a partial file is removed); "" or why not.
std::string write_whole(const fs::path& file, const std::string& text) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fmt::format("cannot write {}: {}", file.string(), std::strerror(errno));
  size_t done = 0;
  int err = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      err = w < 0 ? errno : ENOSPC;
      break;
    }
    done += static_cast<size_t>(w);
  }
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err == 0) return {};
  std::error_code ec;
  fs::remove(file, ec);
  return fmt::format("cannot write {}: {}", file.string(), std::strerror(err));
}

// dlopen after the check; "" or why not.
std::string load(const fs::path& lib, bool sealed, FusedKernels& k) {
  try {
    if (sealed) check_sealed_library(lib);
    else
      check_library_file(lib);
  } catch (const LibraryFileError& e) {
    return fmt::format("{} {}", lib.string(), e.what());
  }
  void* h = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) return fmt::format("cannot load {}: {}", lib.string(), dlerror());
  std::shared_ptr<void> library(h, [](void* p) { dlclose(p); });
  const auto nominal = reinterpret_cast<FusedNominalFn>(dlsym(h, "ramppi_fused_nominal"));
  const auto risk = reinterpret_cast<FusedRiskFn>(dlsym(h, "ramppi_fused_risk"));
  const auto* noise = static_cast<const int*>(dlsym(h, "ramppi_fused_noise"));
  const auto* lanes = static_cast<const int*>(dlsym(h, "ramppi_fused_lanes"));
  if (!nominal || !risk || !noise || !lanes || *lanes < 1 || *lanes > kFusedMaxLanes)
    return fmt::format("{} lacks the kernel entry points", lib.string());
  k.nominal = nominal;
  k.risk = risk;
  k.noise = *noise == 1;
  k.lanes = *lanes;
  k.library = std::move(library);
  k.file = lib.string();
  return {};
}

// Where the fixed prelude of a generated source ends: the SDK and lane headers, the same text
// for every config (cpu_fused_source.cpp), up to the first plugin's code. 0: none found.
size_t prelude_end(const std::string& source) {
  const size_t p = source.find("\n#line 1 \"plugin ");
  return p == std::string::npos ? 0 : p + 1;
}

// GCC's precompiled headers (a .gch found beside the header it stands for); clang's work
// otherwise, and the unit is then compiled whole.
bool is_gcc(const std::string& id) {
  return id.find("clang") == std::string::npos &&
         (id.find("g++") != std::string::npos || id.find("gcc") != std::string::npos ||
          id.find("GCC") != std::string::npos);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// Whether the cache folder holds a kernel compiled before (a cpu-<key>.so with its seal): the
// prelude is built only from the second compile in a cache on. A first compile in an empty
// cache compiles whole, as the prelude's build costs more than it saves on one compile (a
// cold start must not get slower); a cache that already holds one is likely to get more.
bool holds_a_kernel(const fs::path& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    std::error_code e;
    if (n.rfind("cpu-", 0) == 0 && n.size() > 7 && n.compare(n.size() - 3, 3, ".so") == 0 &&
        fs::is_regular_file(seal_of(it->path()), e))
      return true;
  }
  return false;
}

struct PreludeHeader {
  fs::path header;   // <folder>/prelude-<key>/prelude.hpp (absolute), its sealed .gch beside it
  size_t split = 0;  // where the source goes on after the prelude
  bool built_in = false;  // built with ramppi (build_fused_prelude), not the cache's
};

std::vector<fs::path> built_in_dirs();

// The run-time compile's flags: fused_compile_flags() and controller.cpu.extra_flags.
std::string run_time_flags(const CpuSettings& s) {
  return std::string(fused_compile_flags()) + " " + s.extra_flags;
}

// The compiler and its flags as the run-time compile runs them; a path (not a name on PATH)
// made absolute, as the compiler runs in a work folder.
std::vector<std::string> compiler_argv(const CpuSettings& s) {
  std::vector<std::string> argv = {
      s.compiler.find('/') == std::string::npos ? s.compiler : fs::absolute(s.compiler).string()};
  for (auto& w : split_words(run_time_flags(s))) argv.push_back(std::move(w));
  return argv;
}

// What a compiled file is valid for besides its source: the flags, the compiler, the CPU.
std::string cache_key_text(const CpuSettings& s, const std::string& cc_id) {
  return run_time_flags(s) + '\n' + cc_id + '\n' + cpu_identity();
}

std::string prelude_folder_name(const std::string& prelude, const std::string& key_text) {
  return fmt::format("prelude-{:016x}", hash_bytes(prelude, hash_bytes(key_text)));
}

// Why the prelude folder's files are not the prelude's (its .gch unsealed, damaged or cut
// short; its header another text), or "" when they are.
std::string prelude_folder_fault(const fs::path& folder, const std::string& prelude) {
  try {
    check_seal(folder / "prelude.hpp.gch");
  } catch (const LibraryFileError& e) {
    return e.what();
  }
  if (read_text(folder / "prelude.hpp") != prelude)
    return "has not its header prelude.hpp beside it";
  return {};
}

// Compiles the prelude into mine/ (prelude.hpp, its .gch and the seal): "" or why not.
std::string build_prelude_in(const fs::path& mine, const std::string& prelude,
                             const std::vector<std::string>& argv, double time_limit_s) {
  std::error_code ec;
  fs::create_directory(mine, ec);
  if (ec) return fmt::format("cannot create {}: {}", mine.string(), ec.message());
  if (std::string e = write_whole(mine / "prelude.hpp", prelude); !e.empty()) return e;
  std::vector<std::string> a = argv;
  for (const char* x : {"-x", "c++-header", "prelude.hpp", "-o", "prelude.hpp.gch"})
    a.emplace_back(x);
  const ChildResult c = run_child(a, time_limit_s, 64 * 1024, mine);
  if (!c.ok())
    return fmt::format("{} {}: {}", argv[0], c.how_it_ended(time_limit_s),
                       capped(c.output, c.output_bytes));
  return seal_library(mine / "prelude.hpp.gch");
}

// The precompiled prelude of a source: first the one built with ramppi (the fused kernels'
// folder of the build or install tree: build_fused_prelude, for the default compiler and
// flags), then the one of the cache, the folder <cache>/prelude-<key> with the header, its
// .gch and the seal, key = hash of the prelude's text, the flags, the compiler's identity and
// the CPU's. Built in work when missing and renamed into place as one folder: a reader sees
// all three or none, and of two processes that build it at once the first one's stays (GCC's
// .gch bytes differ from build to build, so the seal and the .gch must come together). A
// valid one there is always used; a missing one is built only when the cache already holds a
// kernel (holds_a_kernel); with a cache that cannot be written only the built-in one is
// looked for. Empty when there is none to be had (not GCC, not built, not built
// yet): the unit is then compiled whole.
PreludeHeader precompiled_prelude(const std::string& source, const fs::path& dir,
                                  const fs::path& work, const std::vector<std::string>& argv,
                                  const std::string& cc_id, const std::string& key_text,
                                  const CpuSettings& s, bool cache_writable,
                                  std::vector<std::string>& warnings) {
  const size_t split = prelude_end(source);
  if (split == 0 || !is_gcc(cc_id)) return {};
  const std::string prelude = source.substr(0, split);
  const std::string name = prelude_folder_name(prelude, key_text);
  std::error_code ec;
  // Named in an #include "...": a folder name with a quote or backslash is not tried.
  auto includable = [](const fs::path& p) {
    return p.string().find_first_of("\"\\\n") == std::string::npos;
  };
  for (const fs::path& d : built_in_dirs()) {
    const fs::path folder = fs::absolute(d, ec) / name;
    if (ec || !includable(folder) || !fs::exists(folder, ec)) continue;
    if (std::string why = prelude_folder_fault(folder, prelude); why.empty())
      return {folder / "prelude.hpp", split, true};
    else  // left as it is (not ours to repair): the cache's is used or built
      warnings.push_back(fmt::format("the built-in precompiled prelude {} {} (reinstall ramppi)",
                                     (folder / "prelude.hpp.gch").string(), why));
  }
  const fs::path abs_dir = fs::absolute(dir, ec);
  if (!cache_writable || ec || !includable(abs_dir)) return {};
  const fs::path folder = abs_dir / name, hpp = folder / "prelude.hpp",
                 gch = folder / "prelude.hpp.gch";
  bool build = false;
  if (fs::exists(folder, ec)) {
    const std::string why = prelude_folder_fault(folder, prelude);
    if (why.empty()) return {hpp, split, false};
    build = holds_a_kernel(abs_dir);
    // Damaged, cut short or another file in its place: discarded (and built again).
    warnings.push_back(fmt::format("the precompiled prelude {} {}: discarded{}", gch.string(), why,
                                   build ? ", building it again" : ""));
    fs::remove_all(folder, ec);
  } else {
    build = holds_a_kernel(abs_dir);
  }
  if (!build) return {};
  const fs::path mine = work / "prelude";
  if (!build_prelude_in(mine, prelude, argv, s.compile_time_limit_s).empty()) return {};
  fs::rename(mine, folder, ec);
  // Refused when the folder is there (another process's, whole): that one is used.
  if (ec && !fs::exists(gch)) return {};
  return {hpp, split, false};
}

std::vector<fs::path> built_in_dirs() {
  std::vector<fs::path> out;
  const fs::path lib = framework_library_dir();
  std::vector<fs::path> candidates;
  if (!lib.empty()) candidates = {lib / "ramppi" / "fused-kernels", lib / ".." / "fused-kernels"};
  candidates.emplace_back(RAMPPI_BUILD_FUSED_DIR);
  candidates.emplace_back(RAMPPI_INSTALL_FUSED_DIR);
  for (const fs::path& p : candidates) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) out.push_back(p.lexically_normal());
  }
  return out;
}

std::mutex compile_mutex;  // one compile at a time in this process

}  // namespace

const char* fused_compile_flags() {
  // -ffp-contract=off: no fused multiply-adds, so the arithmetic rounds as the scalar path's
  // does and the lanes differ from it only in the special functions (lane_types.hpp).
  return "-std=c++17 -O3 -march=native -fPIC -shared -fno-math-errno -ffp-contract=off "
         "-fno-exceptions -w";
}

const char* built_in_compile_flags() {
  return "-std=c++17 -O3 -fPIC -shared -fno-math-errno -ffp-contract=off -fno-exceptions -w";
}

std::vector<std::string> cpu_levels() {
  std::vector<std::string> out;
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
#if defined(__clang__)
  // clang (14: the fuzz build) knows the features, not GCC's level names: each level's
  // defining ones (v3: AVX2, FMA, BMI1/2; v4: AVX-512 F, BW, CD, DQ, VL on top).
  const bool v3 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                  __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2");
  const bool v4 = v3 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                  __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
                  __builtin_cpu_supports("avx512vl");
#else
  const bool v4 = __builtin_cpu_supports("x86-64-v4"), v3 = __builtin_cpu_supports("x86-64-v3");
#endif
  if (v4) out.emplace_back("x86-64-v4");
  if (v3) out.emplace_back("x86-64-v3");
#endif
  return out;
}

std::string built_in_kernel_name(const std::string& source, const std::string& level) {
  return fmt::format("fused-{:016x}-{}.so", hash_bytes(source), level);
}

std::string describe(const FusedKernels& k) {
  switch (k.origin) {
    case FusedOrigin::built_in: return "built in";
    case FusedOrigin::cache: return "from the cache";
    case FusedOrigin::compiled:
      return fmt::format("compiled in {:.0f} ms{}", k.compile_ms,
                         !k.prelude_precompiled ? ""
                         : k.prelude_built_in   ? " (the prelude precompiled with ramppi)"
                                                : " (the prelude precompiled in the cache)");
    case FusedOrigin::not_yet_compiled: return "to be compiled at first use";
  }
  return {};
}

FusedCompileResult find_fused_kernels(const std::string& source, const CpuSettings& s,
                                      bool compile) {
  FusedCompileResult r;
  // 1. Built in (not with extra flags: those ask for a build of their own).
  if (s.extra_flags.empty())
    for (const std::string& level : cpu_levels())
      for (const fs::path& dir : built_in_dirs()) {
        const fs::path lib = dir / built_in_kernel_name(source, level);
        std::error_code ec;
        // Known at build time not to compile (a noise plugin whose math does not run in lanes):
        // said so without a compile; the backend goes on to the source without the noise.
        const fs::path marker = fs::path(lib).replace_extension(".nofuse");
        if (fs::exists(marker, ec)) {
          std::string first;
          std::getline(std::ifstream(marker) >> std::ws, first);
          r.error =
              fmt::format("its lanes source does not compile (found when ramppi was built: {})",
                          first);
          return r;
        }
        if (!fs::exists(lib, ec)) continue;
        r.kernels.origin = FusedOrigin::built_in;
        if (!compile) {
          r.kernels.file = lib.string();
          return r;
        }
        const std::string why = load(lib, true, r.kernels);
        if (why.empty()) return r;
        r.warnings.push_back(fmt::format("the built-in fused kernels {} (reinstall ramppi)", why));
      }

  // 2. The cache, 3. the compiler.
  std::lock_guard<std::mutex> lock(compile_mutex);
  std::string why;
  const std::string cc_id = compiler_identity(s, &why);
  if (cc_id.empty()) {
    r.error = why;
    return r;
  }
  const std::string flags = run_time_flags(s);
  const std::string key_text = cache_key_text(s, cc_id);
  const unsigned long long key =
      hash_bytes(source, hash_bytes(flags, hash_bytes(cc_id, hash_bytes(cpu_identity()))));
  const fs::path dir = cache_root();
  const std::string stem = fmt::format("cpu-{:016x}", key);
  const fs::path lib = dir / (stem + ".so");
  std::error_code ec;
  if (fs::exists(lib, ec)) {
    r.kernels.origin = FusedOrigin::cache;
    if (!compile) {
      r.kernels.file = lib.string();
      return r;
    }
    why = load(lib, true, r.kernels);
    if (why.empty()) return r;
    // Damaged, cut short or another library in its place: discarded, and compiled again.
    r.warnings.push_back(
        fmt::format("the cached fused kernels {}: discarded, compiling them again", why));
    r.kernels = FusedKernels{};
    fs::remove(lib, ec);
    fs::remove(seal_of(lib), ec);
  }
  r.kernels.origin = FusedOrigin::compiled;
  if (!compile) {
    r.kernels.origin = FusedOrigin::not_yet_compiled;
    r.kernels.file = lib.string();
    return r;
  }
  // Compiled in a folder of this process's own under the final names, so that every process
  // writes the same bytes (the file names enter the library) and a reader sees a whole library
  // or none (renamed into place, its seal first). A cache that cannot be written: compiled in a
  // temporary folder, loaded from there and not kept.
  static std::atomic<unsigned> serial{0};
  const std::string work_name = fmt::format("tmp-{}-{}-{}", stem, static_cast<long>(getpid()),
                                            serial.fetch_add(1));
  fs::path work = dir / work_name;
  bool cached = true;
  fs::create_directories(dir, ec);
  if (!ec) fs::create_directory(work, ec);
  if (ec) {
    r.warnings.push_back(fmt::format(
        "the kernel cache folder {} cannot be written ({}): the kernels are compiled in a "
        "temporary folder and not kept (set RAMPPI_CACHE_DIR or XDG_CACHE_HOME to a writable "
        "folder)",
        dir.string(), ec.message()));
    cached = false;
    work = fs::temp_directory_path(ec) / ("ramppi-" + work_name);
    if (!ec) fs::create_directory(work, ec);
    if (ec) {
      r.error =
          fmt::format("cannot create the kernel cache folder {} nor a temporary folder {}: {}",
                      dir.string(), work.string(), ec.message());
      return r;
    }
  }
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(p, e);
    }
  } cleanup{work};
  const std::string src_name = stem + ".cpp", lib_name = stem + ".so";
  const std::vector<std::string> argv = compiler_argv(s);
  const auto t0 = std::chrono::steady_clock::now();
  std::string write_error;
  auto run_compiler = [&](const std::string& unit, bool show_headers) {
    write_error = write_whole(work / src_name, unit);
    if (!write_error.empty()) return ChildResult{};
    std::vector<std::string> a = argv;
    if (show_headers) a.emplace_back("-H");
    for (const std::string& x : {std::string("-o"), lib_name, src_name}) a.push_back(x);
    return run_child(a, s.compile_time_limit_s, 64 * 1024, work);
  };
  // 1. With the precompiled prelude (GCC), 2. the whole source as it is (the same kernel).
  ChildResult c;
  bool done = false;
  const PreludeHeader pch = precompiled_prelude(source, dir, work, argv, cc_id, key_text, s, cached,
                                                r.warnings);
  if (!pch.header.empty()) {
    c = run_compiler(fmt::format("#include \"{}\"\n{}", pch.header.string(),
                                 source.substr(pch.split)),
                     true);
    const std::string used = "! " + fs::path(pch.header.string() + ".gch").string() + "\n";
    const size_t at = c.output.find(used);
    if (at != std::string::npos) {
      // The -H lines (the .gch, then the unit's name); no other header is read.
      c.output.erase(at, used.size());
      const std::string unit_line = " " + src_name + "\n";
      if (c.output.compare(at, unit_line.size(), unit_line) == 0)
        c.output.erase(at, unit_line.size());
      done = true;
      r.kernels.prelude_precompiled = true;
      r.kernels.prelude_built_in = pch.built_in;
    } else if (write_error.empty()) {
      // Not taken by the compiler (GCC silently reads the header's text instead when it finds
      // the .gch invalid: the prelude's text, checked above, so the same kernel): discarded,
      // built again at the next compile.
      done = c.ok();
      std::error_code e;
      if (!pch.built_in) fs::remove_all(pch.header.parent_path(), e);
      r.warnings.push_back(fmt::format("the precompiled prelude {}.gch was not used by {}: {}",
                                       pch.header.string(), s.compiler,
                                       pch.built_in ? "reinstall ramppi" : "discarded"));
    }
  }
  if (!done) c = run_compiler(source, false);
  r.kernels.compile_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!write_error.empty()) {
    r.error = write_error;
    return r;
  }
  const fs::path keep_dir = cached ? dir : fs::temp_directory_path(ec);
  if (!c.ok()) {
    // The whole source stays beside the cache for the user to look at.
    const fs::path kept = keep_dir / (stem + "-failed.cpp");
    (void)write_whole(kept, source);
    // The first error first (the message's first line), then the log.
    const size_t e = c.output.find("error:");
    const size_t b = e == std::string::npos ? 0 : c.output.rfind('\n', e) + 1;
    const std::string first = c.output.substr(b, c.output.find('\n', b) - b);
    r.error = fmt::format("{} {}{}{} (source kept in {}){}", s.compiler,
                          c.how_it_ended(s.compile_time_limit_s), first.empty() ? "" : ": ",
                          first.substr(0, 400), kept.string(),
                          c.output.empty() ? "" : ":\n" + capped(c.output, c.output_bytes));
    return r;
  }
  if (std::string e = seal_library(work / lib_name); !e.empty()) {
    r.error = e;
    return r;
  }
  if (!cached) {
    if (std::string e = load(work / lib_name, true, r.kernels); !e.empty()) r.error = e;
    return r;  // the folder goes, the loaded library stays mapped
  }
  // Kept: what was compiled (the whole source, also when its prelude came precompiled).
  if (write_whole(work / src_name, source).empty()) fs::rename(work / src_name, dir / src_name, ec);
  fs::rename(seal_of(work / lib_name), seal_of(lib), ec);
  if (!ec) fs::rename(work / lib_name, lib, ec);
  if (ec) {
    r.error = fmt::format("cannot move the compiled kernels to {}: {}", lib.string(), ec.message());
    fs::remove(seal_of(lib), ec);
    return r;
  }
  if (std::string e = load(lib, true, r.kernels); !e.empty()) r.error = e;
  return r;
}

BuiltPrelude build_fused_prelude(const std::string& source, const fs::path& dir) {
  BuiltPrelude out;
  const CpuSettings s;  // the compiler and flags a config gets when it names none
  std::string why;
  const std::string cc_id = compiler_identity(s, &why);
  if (cc_id.empty()) {
    out.why_not = why;
    return out;
  }
  if (!is_gcc(cc_id)) {
    out.why_not = fmt::format("'{}' is not GCC ({}): only GCC's precompiled headers are used",
                              s.compiler, cc_id);
    return out;
  }
  const size_t split = prelude_end(source);
  if (split == 0) {
    out.why_not = "the source has no prelude (no plugin code after the headers)";
    return out;
  }
  const std::string prelude = source.substr(0, split);
  out.name = prelude_folder_name(prelude, cache_key_text(s, cc_id));
  const fs::path folder = dir / out.name, mine = dir / ("tmp-" + out.name);
  std::error_code ec;
  if (fs::exists(folder, ec) && prelude_folder_fault(folder, prelude).empty()) {
    out.up_to_date = true;
    return out;
  }
  fs::remove_all(folder, ec);
  fs::remove_all(mine, ec);
  out.why_not = build_prelude_in(mine, prelude, compiler_argv(s), s.compile_time_limit_s);
  if (out.why_not.empty()) fs::rename(mine, folder, ec);
  if (out.why_not.empty() && ec)
    out.why_not = fmt::format("cannot move it to {}: {}", folder.string(), ec.message());
  fs::remove_all(mine, ec);
  return out;
}

}  // namespace ramppi::detail
