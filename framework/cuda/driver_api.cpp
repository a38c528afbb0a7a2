#include "driver_api.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <mutex>

#include "ramppi/error.hpp"

#define RAMPPI_STR2(x) #x
#define RAMPPI_STR(x) RAMPPI_STR2(x)

namespace ramppi::cuda {

const Driver& driver() {
  static Driver d;
  static std::string error;
  static std::once_flag once;
  std::call_once(once, [] {
    void* h = dlopen("libcuda.so.1", RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      error = fmt::format("no CUDA driver on this machine (libcuda.so.1: {})", dlerror());
      return;
    }
#define RAMPPI_DRIVER_FN(name)                                                     \
    d.name = reinterpret_cast<decltype(&::name)>(dlsym(h, RAMPPI_STR(name)));      \
    if (!d.name && error.empty())                                                   \
      error = fmt::format("the CUDA driver lacks {}: update the NVIDIA driver", RAMPPI_STR(name));
#include "driver_functions.inc"
#undef RAMPPI_DRIVER_FN
    if (error.empty()) {
      const CUresult r = d.cuInit(0);
      if (r != CUDA_SUCCESS) {
        const char* name = nullptr;
        d.cuGetErrorName(r, &name);
        error = fmt::format("cuInit failed ({}): no usable GPU", name ? name : "?");
      }
    }
    if (error.empty()) {
      int n = 0;
      d.cuDeviceGetCount(&n);
      if (n == 0) error = "the CUDA driver reports no GPU";
    }
  });
  if (!error.empty()) throw BackendError(error);
  return d;
}

void check(CUresult r, const char* expr, const char* file, int line) {
  if (r == CUDA_SUCCESS) return;
  const char *name = "?", *text = "?";
  const Driver& d = driver();
  d.cuGetErrorName(r, &name);
  d.cuGetErrorString(r, &text);
  throw BackendError(fmt::format("cuda call `{}` failed at {}:{}: {}: {}", expr, file, line, name, text));
}

}  // namespace ramppi::cuda
