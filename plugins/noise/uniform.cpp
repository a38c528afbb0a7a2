// Uniform disturbance: w_i ~ U(lo_i, hi_i) independently per state component.
#include <cstdio>

#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(UniformNoise,
struct UniformNoise {
  struct Params {
    float lo[ramppi::kMaxStateDim] = {-1.f};
    int n_lo = 1;
    float hi[ramppi::kMaxStateDim] = {1.f};
    int n_hi = 1;
  };
  RAMPPI_HD static void sample(const Params& p, ramppi::RngStream& rng, int dim, float* w) {
    for (int i = 0; i < dim; ++i) {
      const float lo = p.n_lo == 1 ? p.lo[0] : p.lo[i];
      const float hi = p.n_hi == 1 ? p.hi[0] : p.hi[i];
      w[i] = fminf(fmaxf(lo + (hi - lo) * rng.uniform(), lo), hi);  // no rounding past hi
    }
  }
};
)

RAMPPI_PARAMS(UniformNoise,
  RAMPPI_PARAM_LIST(lo, n_lo, 0, "state units", "lower bound per state component: 1 entry "
                    "(all components) or state_dim entries", ramppi::any()),
  RAMPPI_PARAM_LIST(hi, n_hi, 0, "state units", "upper bound per state component: 1 entry "
                    "(all components) or state_dim entries; hi >= lo", ramppi::any()));

RAMPPI_VALIDATE(UniformNoise, p, ctx) {
  thread_local char msg[200];
  const int d = ctx.state_dim;
  const char* names[2] = {"lo", "hi"};
  const int counts[2] = {p.n_lo, p.n_hi};
  for (int k = 0; k < 2; ++k)
    if (counts[k] != 1 && (d <= 0 || counts[k] != d)) {
      std::snprintf(msg, sizeof msg, "%s has %d entries: give 1 (all components) or "
                    "state_dim = %d", names[k], counts[k], d);
      return msg;
    }
  const int n = p.n_lo > p.n_hi ? p.n_lo : p.n_hi;
  for (int i = 0; i < n; ++i) {
    const float lo = p.n_lo == 1 ? p.lo[0] : p.lo[i];
    const float hi = p.n_hi == 1 ? p.hi[0] : p.hi[i];
    if (!(hi >= lo)) {
      std::snprintf(msg, sizeof msg, "component %d: lo = %g > hi = %g: need lo <= hi", i, lo, hi);
      return msg;
    }
  }
  return nullptr;
}

RAMPPI_NOISE_PLUGIN(UniformNoise, "uniform",
  "Uniform disturbance, w_i = lo_i + (hi_i - lo_i) u_i with u_i uniform on (0, 1), "
  "independent per component: mean (lo + hi) / 2, variance (hi - lo)^2 / 12. Default "
  "[-1, 1] (the authors' U[-1, 1], scaled by the framework's g = sqrt(0.2) DT). lo_i = hi_i "
  "gives the constant lo_i; lo != -hi gives a biased disturbance (the paper assumes E[w] = 0).");
