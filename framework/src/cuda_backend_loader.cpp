// The CUDA backend lives in its own shared library (libramppi_cuda.so), loaded only when a
// config asks for backend = "cuda": a machine without a GPU driver runs the CPU backend
// without ever touching CUDA libraries.
#include <dlfcn.h>
#include <fmt/format.h>

#include <filesystem>

#include "ramppi/controller.hpp"

namespace ramppi {

using CudaFactory = Backend* (*)(const ControllerConfig*, char* err, size_t err_len);

std::unique_ptr<Backend> make_cuda_backend(const ControllerConfig& config) {
  static void* handle = nullptr;
  static std::string load_error;
  if (!handle) {
    std::string tried;
    for (const char* dir : {RAMPPI_BUILD_BACKEND_DIR, RAMPPI_INSTALL_BACKEND_DIR}) {
      const std::string f = std::string(dir) + "/libramppi_cuda.so";
      if (!std::filesystem::exists(f)) {
        tried += fmt::format("\n  {} (not there)", f);
        continue;
      }
      handle = dlopen(f.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle) break;
      tried += fmt::format("\n  {}: {}", f, dlerror());
    }
    if (!handle)
      throw BackendError(fmt::format(
          "backend = \"cuda\" is not available: the CUDA backend library could not be loaded:{}"
          "\nBuild with the CUDA toolkit (cmake -DRAMPPI_CUDA=ON) on a machine with an NVIDIA "
          "driver, or use backend = \"cpu\"",
          tried));
  }
  auto factory = reinterpret_cast<CudaFactory>(dlsym(handle, "ramppi_make_cuda_backend"));
  if (!factory)
    throw BackendError("libramppi_cuda.so has no ramppi_make_cuda_backend entry: rebuild ramppi");
  char err[4096] = {0};
  Backend* b = factory(&config, err, sizeof err);
  if (!b) throw BackendError(err);
  return std::unique_ptr<Backend>(b);
}

}  // namespace ramppi
