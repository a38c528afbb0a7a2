// Many GPUs on one host: which device each run of a local study goes to.
//
// `ramppi study STUDY --out DIR --gpus 0,1,2,3` (or `--gpus all`) runs the points on those CUDA
// devices: each run is given the device with the fewest runs on it at that moment (the first
// of the list among equals), as controller.cuda.device of that run only; the point's
// config.toml does not name it, so a point's results do not depend on where it ran. The runs
// of one device share that device's primary CUDA context (one per device in the process).
#pragma once
#include <mutex>
#include <string>
#include <vector>

namespace ramppi {

// "0,1,3" -> {0, 1, 3}; "all" -> 0 .. visible - 1. Throws std::invalid_argument saying what is
// wrong: not a whole number, a repeated device, one not below `visible` (when visible >= 0), or
// "all" with no device visible. visible < 0: not known (the indices are not checked).
std::vector<int> parse_gpu_list(const std::string& spec, int visible);

// The CUDA devices this process sees (libcuda's cuDeviceGetCount, so CUDA_VISIBLE_DEVICES and
// a Slurm allocation apply); 0 where there is no driver or no device.
int visible_cuda_devices();

// The devices' current load. acquire() picks the device with the fewest runs on it (among
// equals the first in the list) and counts the run; release() uncounts it. Thread-safe.
class DevicePool {
 public:
  explicit DevicePool(std::vector<int> devices);
  int acquire();
  void release(int device);
  const std::vector<int>& devices() const { return devices_; }
  std::vector<int> load() const;  // runs on each device, in the order of devices()

 private:
  std::vector<int> devices_;
  std::vector<int> load_;
  mutable std::mutex mu_;
};

}  // namespace ramppi
