// ramppi SDK: the framework's part of the risk stage, shared by the CPU and GPU backends.
#pragma once
#include "hd.hpp"

namespace ramppi {

// The paper's (18): L_a = B (L - mean) + mean (with the mean, not the paper's sum: its (19)
// omits the 1/N; see docs/paper-notes.md).
RAMPPI_HD inline float variance_scaled(float L, float mean, float B) { return B * (L - mean) + mean; }

// The paper's (14)-(16): S~ = S + A rho when rho > C_u, else S.
// A non-finite rho (a risk plugin's NaN) makes S~ non-finite, so the sample gets no weight.
RAMPPI_HD inline float penalised_cost(float S, float rho, float bound, float penalty) {
  if (!(rho - rho == 0.f)) return rho + S;
  return rho > bound ? S + penalty * rho : S;
}

// ceil(f n) clamped to [1, n]: how many of n samples a fraction f of them is, for an order
// statistic or a tail (VaR's rank alpha N, CVaR's tail (1 - alpha) N). f is a float
// (0.3f = 0.30000001, 1 - 0.9f = 0.10000002), so a product within 1e-6 + 2e-7 n of an integer
// counts as that integer: f = 0.3, n = 10 gives 3; f = 1 - 0.9, n = 1e5 gives 10000.
RAMPPI_HD inline int fraction_count(float f, int n) {
  const float x = f * static_cast<float>(n);
  int k = static_cast<int>(ceilf(x - (1e-6f + 2e-7f * static_cast<float>(n))));
  if (k < 1) k = 1;
  if (k > n) k = n;
  return k;
}

// Non-finite costs (a diverged rollout) get zero weight: they count as +infinity.
RAMPPI_HD inline float finite_or_inf(float S) {
#if defined(__CUDA_ARCH__)
  return (S - S == 0.f) ? S : __int_as_float(0x7f800000);
#else
  return (S - S == 0.f) ? S : HUGE_VALF;
#endif
}

}  // namespace ramppi
