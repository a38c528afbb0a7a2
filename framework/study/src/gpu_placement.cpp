// Device lists and the least-loaded placement of runs on them (gpu_placement.hpp).
#include "ramppi/study/gpu_placement.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <stdexcept>

namespace ramppi {

std::vector<int> parse_gpu_list(const std::string& spec, int visible) {
  std::vector<int> out;
  if (spec == "all") {
    if (visible == 0)
      throw std::invalid_argument("--gpus all: no CUDA device is visible (no driver, or "
                                  "CUDA_VISIBLE_DEVICES is empty)");
    for (int i = 0; i < visible; ++i) out.push_back(i);
    return out;
  }
  size_t at = 0;
  while (at <= spec.size()) {
    const size_t comma = std::min(spec.find(',', at), spec.size());
    const std::string item = spec.substr(at, comma - at);
    int v = -1;
    const auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || p != item.data() + item.size() || v < 0)
      throw std::invalid_argument(fmt::format(
          "--gpus {}: '{}' is not a device index (write whole numbers separated by commas, "
          "e.g. 0,1,2,3, or all)", spec, item));
    if (std::find(out.begin(), out.end(), v) != out.end())
      throw std::invalid_argument(fmt::format("--gpus {}: device {} is named twice", spec, v));
    if (visible >= 0 && v >= visible)
      throw std::invalid_argument(fmt::format("--gpus {}: device {} is not visible ({} device{} "
                                              "visible: 0 to {})",
                                              spec, v, visible, visible == 1 ? "" : "s", visible - 1));
    out.push_back(v);
    at = comma + 1;
  }
  return out;
}

int visible_cuda_devices() {
  void* lib = dlopen("libcuda.so.1", RTLD_NOW | RTLD_LOCAL);
  if (!lib) return 0;
  using Init = int (*)(unsigned);
  using Count = int (*)(int*);
  auto init = reinterpret_cast<Init>(dlsym(lib, "cuInit"));
  auto count = reinterpret_cast<Count>(dlsym(lib, "cuDeviceGetCount"));
  int n = 0;
  if (!init || !count || init(0) != 0 || count(&n) != 0) n = 0;
  // libcuda stays loaded: the CUDA backend opens it again in this process.
  return n;
}

DevicePool::DevicePool(std::vector<int> devices) : devices_(std::move(devices)), load_(devices_.size(), 0) {
  if (devices_.empty()) throw std::invalid_argument("DevicePool: no devices");
}

int DevicePool::acquire() {
  std::lock_guard lk(mu_);
  const size_t i = static_cast<size_t>(std::min_element(load_.begin(), load_.end()) - load_.begin());
  ++load_[i];
  return devices_[i];
}

void DevicePool::release(int device) {
  std::lock_guard lk(mu_);
  const auto it = std::find(devices_.begin(), devices_.end(), device);
  if (it == devices_.end() || load_[it - devices_.begin()] == 0)
    throw std::logic_error(fmt::format("DevicePool: device {} released but not acquired", device));
  --load_[it - devices_.begin()];
}

std::vector<int> DevicePool::load() const {
  std::lock_guard lk(mu_);
  return load_;
}

}  // namespace ramppi
