// ramppi SDK: the N risk costs of one sample, as the CPU backend hands them to a risk
// plugin. (The CUDA backend has a block-cooperative twin with the same member functions,
// generated into the fused kernel.)
#pragma once
#include <algorithm>
#include <cmath>

namespace ramppi {

// Plain view that crosses the plugin boundary.
struct RiskSamplesView {
  const float* values;  // L_a(X~^{m,n}), n < count
  const float* peaks;   // max over steps k of l(x~^{m,n}_k), n < count
  float* scratch;       // count floats the evaluation may use
  int count;
};

class HostSamples {
 public:
  explicit HostSamples(const RiskSamplesView& v) : v_(v) {}

  int size() const { return v_.count; }
  float mean() const {
    return v_.count ? static_cast<float>(sum_double([](float x) { return x; }) / v_.count) : 0.f;
  }
  float min() const { return v_.count ? *std::min_element(v_.values, v_.values + v_.count) : 0.f; }
  float max() const { return v_.count ? *std::max_element(v_.values, v_.values + v_.count) : 0.f; }

  float kth_smallest(int k) const {
    sort();
    k = std::clamp(k, 1, v_.count);
    return v_.scratch[k - 1];
  }
  float sum_largest(int k) const {
    sort();
    k = std::clamp(k, 0, v_.count);
    double s = 0;
    for (int i = v_.count - k; i < v_.count; ++i) s += v_.scratch[i];
    return static_cast<float>(s);
  }
  int count_greater(float t) const {
    int c = 0;
    for (int i = 0; i < v_.count; ++i) c += v_.values[i] > t;
    return c;
  }
  int count_peak_greater(float t) const {
    int c = 0;
    for (int i = 0; i < v_.count; ++i) c += v_.peaks[i] > t;
    return c;
  }
  template <class F>
  float sum_of(F f) const {
    return static_cast<float>(sum_double(f));
  }

 private:
  template <class F>
  double sum_double(F f) const {
    double s = 0;
    for (int i = 0; i < v_.count; ++i) s += f(v_.values[i]);
    return s;
  }
  void sort() const {
    if (sorted_) return;
    std::copy(v_.values, v_.values + v_.count, v_.scratch);
    std::sort(v_.scratch, v_.scratch + v_.count);
    sorted_ = true;
  }
  RiskSamplesView v_;
  mutable bool sorted_ = false;
};

}  // namespace ramppi
