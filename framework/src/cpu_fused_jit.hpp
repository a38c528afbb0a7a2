// Compiles the CPU backend's fused lane kernels (cpu_fused_source.cpp) with the system C++
// compiler into a shared library, cached on disk like the CUDA backend's cubins
// (<cache>/cpu-<key>.so; cache = $RAMPPI_CACHE_DIR, else $XDG_CACHE_HOME/ramppi, else
// ~/.cache/ramppi), and loads it.
#pragma once
#include <memory>
#include <string>

#include "cpu_fused_abi.hpp"

namespace ramppi::detail {

struct FusedKernels {
  FusedNominalFn nominal = nullptr;
  FusedRiskFn risk = nullptr;
  bool noise = false;             // the noise plugin's math runs in the lanes too
  int lanes = 8;                  // rollouts per call (ramppi_fused_lanes: 16 with AVX-512)
  std::shared_ptr<void> library;  // the dlopen handle
  std::string file;               // the cached library
  bool from_cache = false;
  double compile_ms = 0;
};

struct FusedCompileResult {
  FusedKernels kernels;  // valid when error is empty
  std::string error;     // the compiler's or loader's message
};

// The compiler command (e.g. "g++") and extra flags come from [controller.cpu].
FusedCompileResult compile_fused_kernels(const std::string& source, const std::string& compiler,
                                         const std::string& extra_flags);

// The flags the kernels are compiled with (without extra_flags): part of the cache key.
const char* fused_compile_flags();

}  // namespace ramppi::detail
