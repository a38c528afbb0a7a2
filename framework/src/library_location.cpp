#include "library_location.hpp"

#include <dlfcn.h>

namespace ramppi::detail {

std::filesystem::path framework_library_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&framework_library_dir), &info) && info.dli_fname)
    return std::filesystem::absolute(info.dli_fname).parent_path();
  return {};
}

}  // namespace ramppi::detail
