// Impulse disturbance (the paper's third noise): with probability p per step a jump of
// magnitude a in a direction uniform on the unit sphere of the chosen components, else 0.
#include <cmath>
#include <cstdio>

#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(ImpulseNoise,
struct ImpulseNoise {
  struct Params {
    float p = 0.02f;
    float a = 0.45f;
    float components[ramppi::kMaxStateDim] = {};
    int n_components = 0;
  };
  RAMPPI_HD static void sample(const Params& p, ramppi::RngStream& rng, int dim, float* w) {
    for (int i = 0; i < dim; ++i) w[i] = 0.f;
    const int m = p.n_components > 0 ? p.n_components : dim;
    // The direction is drawn whether or not the jump happens: the same stream then gives the
    // same directions for every p (common random numbers when comparing rates).
    const bool jump = rng.uniform() < p.p;
    float z[ramppi::kMaxStateDim];
    float norm2 = 0.f;
    for (int c = 0; c < m; ++c) {
      z[c] = rng.normal();
      norm2 += z[c] * z[c];
    }
    if (!jump || m == 0) return;
    if (!(norm2 > 0.f)) {  // probability ~0; keep the magnitude exact anyway
      z[0] = 1.f;
      norm2 = 1.f;
    }
    const float scale = p.a / sqrtf(norm2);
    for (int c = 0; c < m; ++c) {
      const int i = p.n_components > 0 ? static_cast<int>(p.components[c]) : c;
      if (i < dim) w[i] = scale * z[c];
    }
  }
};
)

RAMPPI_PARAMS(ImpulseNoise,
  RAMPPI_PARAM(p, "1", "probability of a jump at each step of each rollout (the paper: 2%)",
               ramppi::closed(0.0, 1.0)),
  RAMPPI_PARAM(a, "state units", "magnitude (Euclidean norm over the chosen components) of a "
               "jump, before the framework's scale g (the paper: 0.45)", ramppi::at_least(0.0)),
  RAMPPI_PARAM_LIST(components, n_components, 0, "1", "0-based state indices the jump acts on, "
                    "e.g. [0, 1] for the position only; empty (default): all components",
                    ramppi::at_least(0.0)));

RAMPPI_VALIDATE(ImpulseNoise, p, ctx) {
  thread_local char msg[200];
  for (int c = 0; c < p.n_components; ++c) {
    const float v = p.components[c];
    if (v != std::floor(v) || (ctx.state_dim > 0 && v >= ctx.state_dim)) {
      std::snprintf(msg, sizeof msg, "components[%d] = %g: must be an integer state index in "
                    "[0, state_dim = %d)", c, v, ctx.state_dim);
      return msg;
    }
    for (int e = 0; e < c; ++e)
      if (p.components[e] == v) {
        std::snprintf(msg, sizeof msg, "components lists index %g twice (positions %d and %d)",
                      v, e, c);
        return msg;
      }
  }
  return nullptr;
}

RAMPPI_NOISE_PLUGIN(ImpulseNoise, "impulse",
  "Impulse disturbance: with probability p (default 0.02) per step, w = a z / |z| on the "
  "listed components (z standard normal there, so the direction is uniform on their unit "
  "sphere; a default 0.45), 0 elsewhere; with probability 1 - p, w = 0. Mean 0, "
  "E[w_i w_j] = p a^2 / d delta_ij over the d chosen components. Uses 1 + d draws per step "
  "whatever p is.");
