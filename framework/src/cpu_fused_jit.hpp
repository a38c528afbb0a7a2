// Finds the CPU backend's fused lane kernels (cpu_fused_source.cpp) for a generated source and
// loads them, from the first place that has them:
//   1. built in: compiled when ramppi was built, for the shipped configs' plugin sets, one
//      library per source and lane width (x86-64-v4 = AVX-512, x86-64-v3 = AVX2), picked from
//      what this CPU has (cpuid); no compiler needed. Looked up in <libdir>/ramppi/fused-kernels
//      (install tree) and <libdir>/../fused-kernels (build tree). Not used with extra_flags.
//   2. the cache: <cache>/cpu-<key>.so (cache = $RAMPPI_CACHE_DIR, else
//      $XDG_CACHE_HOME/ramppi, else ~/.cache/ramppi), key = hash of the source, the flags, the
//      compiler's identity and the CPU's;
//   3. the compiler (controller.cpu.compiler), run without a shell under a time limit, into the
//      cache. With GCC the source's fixed prelude (the SDK and lane headers, the same text for
//      every config) is precompiled once into the cache (<cache>/prelude-<key>/: prelude.hpp
//      and its sealed prelude.hpp.gch, key = hash of the prelude, the flags, the compiler's
//      and CPU's identity) and the rest compiled against it: the same kernel, in about 0.6x
//      the CPU time. Built only when the cache already holds a kernel (from the second
//      compile in a cache on): the first compile in an empty cache is the source whole, as
//      the prelude's build would make it slower. Before the cache's, the one built with
//      ramppi is looked for beside the built-in kernels (build_fused_prelude): with it the
//      first compile in an empty (or read-only) cache uses it too. A compiler without it, a prelude that cannot
//      be built or is not taken: the source whole. A cache folder that cannot be written: compiled in a temporary
//      folder, not kept.
// Every library is checked before dlopen (loadable_library.hpp: complete ELF, sealed size and
// hash): a damaged or foreign cache entry is discarded and rebuilt, with a warning.
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cpu_fused_abi.hpp"
#include "ramppi/config.hpp"

namespace ramppi::detail {

enum class FusedOrigin { built_in, cache, compiled, not_yet_compiled };

struct FusedKernels {
  FusedNominalFn nominal = nullptr;
  FusedRiskFn risk = nullptr;
  bool noise = false;             // the noise plugin's math runs in the lanes too
  int lanes = 8;                  // rollouts per call (ramppi_fused_lanes: 16 with AVX-512)
  std::shared_ptr<void> library;  // the dlopen handle
  std::string file;               // the library
  FusedOrigin origin = FusedOrigin::compiled;
  double compile_ms = 0;
  bool prelude_precompiled = false;  // compiled with a precompiled prelude (GCC)
  bool prelude_built_in = false;     // ... the one built with ramppi (build_fused_prelude)
};

struct FusedCompileResult {
  FusedKernels kernels;               // valid when error is empty
  std::string error;                  // why there are none: the compiler's or loader's message
  std::vector<std::string> warnings;  // e.g. a damaged cache entry discarded
};

// compile = false: only look (built in, cache); a kernel that would be compiled is reported
// with origin not_yet_compiled and nothing loaded (for `ramppi validate`).
FusedCompileResult find_fused_kernels(const std::string& source, const CpuSettings& settings,
                                      bool compile = true);

// The flags the kernels are compiled with at run time (without extra_flags): part of the
// cache key.
const char* fused_compile_flags();

// The built-in kernels' file name for a source and lane-width level ("x86-64-v4", "x86-64-v3").
std::string built_in_kernel_name(const std::string& source, const std::string& level);
// The levels this CPU runs, best first.
std::vector<std::string> cpu_levels();
// The flags a built-in kernel is compiled with for a level (beside -march=<level>).
const char* built_in_compile_flags();

// ramppi's build (ramppi_fused_aot): the precompiled prelude of a run-time compile with the
// default compiler and flags (controller.cpu.compiler, no extra_flags), for this machine's
// compiler and CPU, into dir/<name> (prelude-<key>: prelude.hpp, its .gch and the seal), where
// a run-time compile finds it beside the built-in kernels and includes it from the first
// compile on, also in an empty or read-only cache. A compiler upgraded since, another CPU or
// other flags: another key, not found, the cache's prelude as before.
struct BuiltPrelude {
  std::string name;  // the folder's name in dir
  bool up_to_date = false;
  std::string why_not;  // "" when built or up to date
};
BuiltPrelude build_fused_prelude(const std::string& source, const std::filesystem::path& dir);

// "built in", "from the cache", "compiled in 3612 ms", "to be compiled at first use"
std::string describe(const FusedKernels& k);

}  // namespace ramppi::detail
