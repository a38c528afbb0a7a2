// Uniform disturbance: w_i ~ U(lo_i, hi_i) independently per state component.
#include <cstdio>

#include <ramppi/plugin.hpp>

// The device code keeps the layout of docs/writing-plugins.md.
// clang-format off
RAMPPI_DEVICE_CODE(UniformNoise,
struct UniformNoise {
  struct Params {
    float lo[ramppi::kMaxStateDim] = {-1.f};
    int n_lo = 1;
    float hi[ramppi::kMaxStateDim] = {1.f};
    int n_hi = 1;
  };
  RAMPPI_HD static void sample(const Params& p, ramppi::RngStream& rng, int dim, float* w) {
    for (int i = 0; i < dim; ++i)  // clamped: no rounding past hi
      w[i] = ramppi::uniform_draw(rng, ramppi::per_component(p.lo, p.n_lo, i),
                                  ramppi::per_component(p.hi, p.n_hi, i));
  }
};
)
// clang-format on

RAMPPI_PARAMS(UniformNoise,
  RAMPPI_PARAM_LIST(lo, n_lo, 0, "state units", "lower bound per state component: 1 entry "
                    "(all components) or state_dim entries", ramppi::any()),
  RAMPPI_PARAM_LIST(hi, n_hi, 0, "state units", "upper bound per state component: 1 entry "
                    "(all components) or state_dim entries; hi >= lo", ramppi::any()));

RAMPPI_VALIDATE(UniformNoise, p, ctx) {
  thread_local char msg[200];
  if (const char* e = ramppi::check_per_component_count("lo", p.n_lo, ctx.state_dim)) return e;
  if (const char* e = ramppi::check_per_component_count("hi", p.n_hi, ctx.state_dim)) return e;
  const int n = p.n_lo > p.n_hi ? p.n_lo : p.n_hi;
  for (int i = 0; i < n; ++i) {
    const float lo = ramppi::per_component(p.lo, p.n_lo, i);
    const float hi = ramppi::per_component(p.hi, p.n_hi, i);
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
