// Impulse disturbance (the paper's third noise): with probability p per step a jump of
// magnitude a in a direction uniform on the unit sphere of the chosen components, else 0.
#include <ramppi/plugin.hpp>

// The device code keeps the layout of docs/writing-plugins.md.
// clang-format off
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
    const int m = ramppi::selected_count(p.n_components, dim);
    // The direction is drawn whether or not the jump happens: the same stream then gives the
    // same directions for every p (common random numbers when comparing rates).
    // No branch on the jump (a mask in SIMD lanes): without one the direction is zeroed, so
    // w stays +0.
    const auto jump = rng.uniform() < p.p;
    float z[ramppi::kMaxStateDim];
    const float scale = ramppi::sphere_normals(rng, m, p.a, z);
    for (int c = 0; c < m; ++c) z[c] = ramppi::choose(jump, z[c], 0.f);
    ramppi::scatter_components(z, scale, p.components, p.n_components, dim, w);
  }
};
)
// clang-format on

RAMPPI_PARAMS(ImpulseNoise,
  RAMPPI_PARAM(p, "1", "probability of a jump at each step of each rollout (the paper: 2%)",
               ramppi::closed(0.0, 1.0)),
  RAMPPI_PARAM(a, "state units", "magnitude (Euclidean norm over the chosen components) of a "
               "jump, before the framework's scale g (the paper: 0.45)", ramppi::at_least(0.0)),
  RAMPPI_PARAM_LIST(components, n_components, 0, "1", "0-based state indices the jump acts on, "
                    "e.g. [0, 1] for the position only; empty (default): all components",
                    ramppi::at_least(0.0)));

RAMPPI_VALIDATE(ImpulseNoise, p, ctx) {
  return ramppi::check_state_indices("components", p.components, p.n_components, ctx.state_dim);
}

RAMPPI_NOISE_PLUGIN(ImpulseNoise, "impulse",
  "Impulse disturbance: with probability p (default 0.02) per step, w = a z / |z| on the "
  "listed components (z standard normal there, so the direction is uniform on their unit "
  "sphere; a default 0.45), 0 elsewhere; with probability 1 - p, w = 0. Mean 0, "
  "E[w_i w_j] = p a^2 / d delta_ij over the d chosen components. Uses 1 + d draws per step "
  "whatever p is.");
