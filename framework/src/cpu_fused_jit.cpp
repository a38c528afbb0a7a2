#include "cpu_fused_jit.hpp"

#include <dlfcn.h>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

namespace ramppi::detail {

namespace fs = std::filesystem;

namespace {

fs::path cache_root() {
  if (const char* d = std::getenv("RAMPPI_CACHE_DIR")) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME")) return fs::path(d) / "ramppi";
  if (const char* d = std::getenv("HOME")) return fs::path(d) / ".cache" / "ramppi";
  return fs::temp_directory_path() / "ramppi-cache";
}

// 64-bit FNV-1a.
unsigned long long fnv(const std::string& s, unsigned long long h = 1469598103934665603ull) {
  for (unsigned char ch : s) h = (h ^ ch) * 1099511628211ull;
  return h;
}

std::string run_capture(const std::string& cmd, int* status) {
  std::string out;
  FILE* f = popen((cmd + " 2>&1").c_str(), "r");
  if (!f) {
    *status = -1;
    return "could not start: " + cmd;
  }
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  *status = pclose(f);
  return out;
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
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

// The compiler's own identity (its version line), once per compiler and process.
std::string compiler_identity(const std::string& compiler) {
  int status = 0;
  const std::string v = run_capture(compiler + " --version", &status);
  return status == 0 ? v.substr(0, v.find('\n')) : std::string();
}

}  // namespace

const char* fused_compile_flags() {
  // -ffp-contract=off: no fused multiply-adds, so the arithmetic rounds as the scalar path's
  // does and the lanes differ from it only in the special functions (lane_types.hpp).
  return "-std=c++17 -O3 -march=native -fPIC -shared -fno-math-errno -ffp-contract=off "
         "-fno-exceptions -w";
}

FusedCompileResult compile_fused_kernels(const std::string& source, const std::string& compiler,
                                         const std::string& extra_flags) {
  FusedCompileResult r;
  const std::string cc_id = compiler_identity(compiler);
  if (cc_id.empty()) {
    r.error = fmt::format("the C++ compiler '{}' (controller.cpu.compiler) did not run", compiler);
    return r;
  }
  const std::string flags = std::string(fused_compile_flags()) + " " + extra_flags;
  const unsigned long long key = fnv(source, fnv(flags, fnv(cc_id, fnv(cpu_identity()))));
  const fs::path dir = cache_root();
  const fs::path lib = dir / fmt::format("cpu-{:016x}.so", key);
  r.kernels.file = lib.string();
  std::error_code ec;
  // One compile at a time in this process (study workers load the same kernels at once: the
  // second then finds the first's library); other processes compile under names of their own
  // and rename, so a reader sees a whole library or none.
  static std::mutex compile_mutex;
  std::lock_guard<std::mutex> lock(compile_mutex);
  if (!fs::exists(lib, ec)) {
    fs::create_directories(dir, ec);
    if (ec) {
      r.error = fmt::format("cannot create the kernel cache folder {}: {}", dir.string(),
                            ec.message());
      return r;
    }
    static std::atomic<unsigned> serial{0};
    const std::string tag = fmt::format("{:016x}-{}-{}", key, static_cast<long>(getpid()),
                                        serial.fetch_add(1));
    const fs::path src = dir / fmt::format("cpu-{}.cpp", tag),
                   tmp = dir / fmt::format("cpu-{}.so", tag);
    {
      std::ofstream f(src);
      f << source;
      if (!f) {
        r.error = "cannot write " + src.string();
        return r;
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    int status = 0;
    const std::string cmd = fmt::format("{} {} -o {} {}", compiler, flags, quoted(tmp.string()),
                                        quoted(src.string()));
    const std::string log = run_capture(cmd, &status);
    r.kernels.compile_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (status != 0) {
      // The source stays beside the cache for the user to look at.
      const fs::path kept = dir / fmt::format("cpu-{:016x}-failed.cpp", key);
      fs::rename(src, kept, ec);
      // The first error first (the message's first line), then the log.
      const size_t e = log.find("error:");
      const size_t b = e == std::string::npos ? 0 : log.rfind('\n', e) + 1;
      const std::string first = log.substr(b, log.find('\n', b) - b);
      r.error = fmt::format("{} failed: {} (source kept in {}):\n{}", compiler, first,
                            kept.string(), log.substr(0, 4000));
      fs::remove(tmp, ec);
      return r;
    }
    fs::rename(src, fs::path(lib).replace_extension(".cpp"), ec);  // kept: what was compiled
    fs::rename(tmp, lib, ec);  // atomic: a concurrent compile of the same key gives the same file
    if (ec) {
      r.error = fmt::format("cannot move the compiled kernels to {}: {}", lib.string(),
                            ec.message());
      return r;
    }
  } else {
    r.kernels.from_cache = true;
  }
  void* h = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    r.error = fmt::format("cannot load {}: {}", lib.string(), dlerror());
    return r;
  }
  r.kernels.library = std::shared_ptr<void>(h, [](void* p) { dlclose(p); });
  r.kernels.nominal = reinterpret_cast<FusedNominalFn>(dlsym(h, "ramppi_fused_nominal"));
  r.kernels.risk = reinterpret_cast<FusedRiskFn>(dlsym(h, "ramppi_fused_risk"));
  const auto* noise = static_cast<const int*>(dlsym(h, "ramppi_fused_noise"));
  r.kernels.noise = noise && *noise == 1;
  const auto* lanes = static_cast<const int*>(dlsym(h, "ramppi_fused_lanes"));
  const bool lanes_ok = lanes && *lanes >= 1 && *lanes <= kFusedMaxLanes;
  if (lanes_ok) r.kernels.lanes = *lanes;
  if (!r.kernels.nominal || !r.kernels.risk || !noise || !lanes_ok)
    r.error = fmt::format("{} lacks the kernel entry points (delete it to recompile)",
                          lib.string());
  return r;
}

}  // namespace ramppi::detail
