// Where libramppi.so itself lives, so the build and install trees can be moved: plugins are
// looked up in <libdir>/../plugins (build tree) and <libdir>/ramppi/plugins (install tree),
// the CUDA backend beside the library.
#pragma once
#include <filesystem>

namespace ramppi::detail {
std::filesystem::path framework_library_dir();
}
