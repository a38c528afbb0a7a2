// The CUDA backend lives in its own shared library (libramppi_cuda.so), loaded only when a
// config asks for backend = "cuda": a machine without a GPU driver runs the CPU backend
// without ever touching CUDA libraries.
#include <dlfcn.h>
#include <fmt/format.h>

#include <filesystem>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "library_location.hpp"
#include "ramppi/controller.hpp"

namespace ramppi {

namespace {

void* cuda_library() {
  static void* handle = nullptr;
  static std::string error;
  static std::once_flag once;
  std::call_once(once, [] {
    std::string tried;
    const std::string here = detail::framework_library_dir().string();
    const char* env = std::getenv("RAMPPI_BACKEND_DIR");
    for (const std::string& dir : {std::string(env ? env : ""), here, std::string(RAMPPI_BUILD_BACKEND_DIR),
                                  std::string(RAMPPI_INSTALL_BACKEND_DIR)}) {
      if (dir.empty()) continue;
      const std::string f = dir + "/libramppi_cuda.so";
      if (!std::filesystem::exists(f)) {
        tried += fmt::format("\n  {} (not there)", f);
        continue;
      }
      handle = dlopen(f.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle) return;
      tried += fmt::format("\n  {}: {}", f, dlerror());
    }
    error = fmt::format(
        "backend = \"cuda\" is not available: the CUDA backend library could not be loaded:{}"
        "\nBuild with the CUDA toolkit (cmake -DRAMPPI_CUDA=ON), or use backend = \"cpu\"",
        tried);
  });
  if (!handle) throw BackendError(error);
  return handle;
}

template <class F>
F entry(const char* name) {
  auto f = reinterpret_cast<F>(dlsym(cuda_library(), name));
  if (!f) throw BackendError(fmt::format("libramppi_cuda.so has no {} entry: rebuild ramppi", name));
  return f;
}

}  // namespace

std::unique_ptr<Backend> make_cuda_backend(const ControllerConfig& config) {
  using Factory = Backend* (*)(const ControllerConfig*, char*, size_t);
  std::string err(16384, '\0');
  Backend* b = entry<Factory>("ramppi_make_cuda_backend")(&config, err.data(), err.size());
  if (!b) throw BackendError(err.c_str());
  return std::unique_ptr<Backend>(b);
}

std::string cuda_compile_check(const ControllerConfig& config, const std::string& arch) {
  using Check = int (*)(const ControllerConfig*, const char*, char*, size_t);
  std::string log(65536, '\0');
  const int ok = entry<Check>("ramppi_cuda_compile_check")(&config, arch.c_str(), log.data(), log.size());
  log.resize(std::strlen(log.c_str()));
  if (!ok) throw BackendError(log);
  return log;
}

}  // namespace ramppi
