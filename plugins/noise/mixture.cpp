// Mixture disturbance: at each step of each rollout one component is picked with probability
// weight / (sum of weights) and w is drawn from it, with the same SDK draws
// (distributions.hpp) as the gaussian, uniform, impulse and student_t plugins. Components
// have prefixed keys, not nested plugins (docs/writing-plugins.md, "Composing noise plugins
// is not in the ABI yet", says why):
//   gaussian_weight,  gaussian_std            w = std .* z (diagonal; no chol here)
//   uniform_weight,   uniform_lo, uniform_hi  w_i ~ U(lo_i, hi_i)
//   impulse_weight,   impulse_a, impulse_components   a jump of norm a, uniform direction
//   student_t_weight, student_t_nu, student_t_sigma   independent t_nu per component
//   none_weight                               w = 0
#include <cstdio>

#include <ramppi/plugin.hpp>

// The device code keeps the layout of docs/writing-plugins.md.
// clang-format off
RAMPPI_DEVICE_CODE(MixtureNoise,
struct MixtureNoise {
  struct Params {
    float gaussian_weight = 1.f, uniform_weight = 0.f, impulse_weight = 0.f,
          student_t_weight = 0.f, none_weight = 0.f;
    float gaussian_std[ramppi::kMaxStateDim] = {1.f};
    int n_gaussian_std = 1;
    float uniform_lo[ramppi::kMaxStateDim] = {-1.f};
    int n_uniform_lo = 1;
    float uniform_hi[ramppi::kMaxStateDim] = {1.f};
    int n_uniform_hi = 1;
    float impulse_a = 0.45f;
    float impulse_components[ramppi::kMaxStateDim] = {};
    int n_impulse_components = 0;
    float student_t_nu = 4.f;
    float student_t_sigma[ramppi::kMaxStateDim] = {1.f};
    int n_student_t_sigma = 1;
  };
  // Component k's weight (a Params value: the same for every rollout).
  RAMPPI_HD static auto weight(const Params& p, int k) {
    return k == 0 ? p.gaussian_weight
                  : k == 1 ? p.uniform_weight
                           : k == 2 ? p.impulse_weight : k == 3 ? p.student_t_weight : p.none_weight;
  }
  // The student_t plugin's draw (ramppi::student_t_draw) but for one rounding: log chi2 is
  // summed as (ln 2 + core) + boost here, as ln 2 + (core + boost) there. They differ only
  // for nu < 2 (boost != 0), in the last bit of about one draw in five; kept so that this
  // plugin's numbers stay as they were. Drawn where m holds (masked draws).
  template <class Mask>
  RAMPPI_HD static auto student_t(const Params& p, ramppi::RngStream& rng, Mask m) {
    const auto z = rng.normal(m);
    const ramppi::LogGammaTerms g = ramppi::log_gamma_terms(rng, 0.5f * p.student_t_nu, m);
    return z * ramppi::student_t_factor(p.student_t_nu, 0.69314718f + g.core + g.boost);
  }
  // One component per rollout, chosen by a drawn value: written with masks (pick[k]: this
  // rollout's component is k) and masked draws rather than an `if` on the choice, so that the
  // same math runs per rollout (CPU scalar, CUDA: the masks are bools and only the picked
  // component draws) and in the CPU's SIMD lanes (each lane draws its own component's words).
  RAMPPI_HD static void sample(const Params& p, ramppi::RngStream& rng, int dim, float* w) {
    for (int i = 0; i < dim; ++i) w[i] = 0.f;
    auto total = 0.f;
    int last = 0;  // the last component of positive weight
    for (int k = 0; k < 5; ++k) {
      total += weight(p, k);
      if (weight(p, k) > 0.f) last = k;
    }
    const auto u = rng.uniform() * total;
    // The first component whose cumulative weight exceeds u; the last one of positive weight
    // if u rounded up to the total.
    const auto never = u < 0.f;  // false (u > 0)
    auto none_yet = !never;
    decltype(none_yet) pick[5];
    auto acc = 0.f;
    for (int k = 0; k < 5; ++k) {
      pick[k] = never;
      if (weight(p, k) > 0.f) {
        acc += weight(p, k);
        pick[k] = k == last ? none_yet : none_yet && u < acc;
        none_yet = none_yet && !pick[k];
      }
    }
    for (int i = 0; i < dim; ++i)
      w[i] = ramppi::choose(
          pick[0], ramppi::per_component(p.gaussian_std, p.n_gaussian_std, i) * rng.normal(pick[0]),
          w[i]);
    for (int i = 0; i < dim; ++i)
      w[i] = ramppi::choose(
          pick[1],
          ramppi::uniform_draw(rng, ramppi::per_component(p.uniform_lo, p.n_uniform_lo, i),
                               ramppi::per_component(p.uniform_hi, p.n_uniform_hi, i), pick[1]),
          w[i]);
    {
      float z[ramppi::kMaxStateDim], jump[ramppi::kMaxStateDim];
      const int m = ramppi::selected_count(p.n_impulse_components, dim);
      const auto scale = ramppi::sphere_normals(rng, m, p.impulse_a, z, pick[2]);
      for (int i = 0; i < dim; ++i) jump[i] = w[i];
      ramppi::scatter_components(z, scale, p.impulse_components, p.n_impulse_components, dim, jump);
      for (int i = 0; i < dim; ++i) w[i] = ramppi::choose(pick[2], jump[i], w[i]);
    }
    for (int i = 0; i < dim; ++i)
      w[i] = ramppi::choose(pick[3],
                            ramppi::per_component(p.student_t_sigma, p.n_student_t_sigma, i) *
                                student_t(p, rng, pick[3]),
                            w[i]);
  }
};
)
// clang-format on

#define RAMPPI_MIX_LIST(f, doc) \
  RAMPPI_PARAM_LIST(f, n_##f, 0, "state units", doc ": 1 entry or state_dim entries", \
                    ramppi::any())
RAMPPI_PARAMS(MixtureNoise,
  RAMPPI_PARAM(gaussian_weight, "1", "weight of the Gaussian component", ramppi::at_least(0.0)),
  RAMPPI_PARAM(uniform_weight, "1", "weight of the uniform component", ramppi::at_least(0.0)),
  RAMPPI_PARAM(impulse_weight, "1", "weight of the impulse component (it always jumps: its "
               "probability plays the impulse plugin's p)", ramppi::at_least(0.0)),
  RAMPPI_PARAM(student_t_weight, "1", "weight of the Student-t component", ramppi::at_least(0.0)),
  RAMPPI_PARAM(none_weight, "1", "weight of the zero component", ramppi::at_least(0.0)),
  RAMPPI_MIX_LIST(gaussian_std, "Gaussian standard deviation per component, >= 0"),
  RAMPPI_MIX_LIST(uniform_lo, "uniform lower bound per component"),
  RAMPPI_MIX_LIST(uniform_hi, "uniform upper bound per component, >= uniform_lo"),
  RAMPPI_PARAM(impulse_a, "state units", "norm of an impulse jump", ramppi::at_least(0.0)),
  RAMPPI_PARAM_LIST(impulse_components, n_impulse_components, 0, "1", "0-based state indices "
                    "an impulse acts on; empty: all", ramppi::at_least(0.0)),
  RAMPPI_PARAM(student_t_nu, "1", "Student-t degrees of freedom", ramppi::greater_than(0.0)),
  RAMPPI_MIX_LIST(student_t_sigma, "Student-t sigma per component, >= 0"));
#undef RAMPPI_MIX_LIST

RAMPPI_VALIDATE(MixtureNoise, p, ctx) {
  thread_local char msg[220];
  const int d = ctx.state_dim;
  const char* names[4] = {"gaussian_std", "uniform_lo", "uniform_hi", "student_t_sigma"};
  const int counts[4] = {p.n_gaussian_std, p.n_uniform_lo, p.n_uniform_hi, p.n_student_t_sigma};
  for (int k = 0; k < 4; ++k)
    if (const char* e = ramppi::check_per_component_count(names[k], counts[k], d)) return e;
  const int n = d > 0 ? d : 1;
  for (int i = 0; i < n; ++i) {
    const float lo = ramppi::per_component(p.uniform_lo, p.n_uniform_lo, i);
    const float hi = ramppi::per_component(p.uniform_hi, p.n_uniform_hi, i);
    if (!(hi >= lo)) {
      std::snprintf(msg, sizeof msg,
                    "component %d: uniform_lo = %g > uniform_hi = %g: need lo <= hi", i, lo, hi);
      return msg;
    }
    if (ramppi::per_component(p.gaussian_std, p.n_gaussian_std, i) < 0.f ||
        ramppi::per_component(p.student_t_sigma, p.n_student_t_sigma, i) < 0.f) {
      std::snprintf(msg, sizeof msg, "component %d: gaussian_std and student_t_sigma must be >= 0",
                    i);
      return msg;
    }
  }
  if (const char* e = ramppi::check_state_indices("impulse_components", p.impulse_components,
                                                  p.n_impulse_components, d))
    return e;
  const float total = p.gaussian_weight + p.uniform_weight + p.impulse_weight + p.student_t_weight +
                      p.none_weight;
  if (!(total > 0.f)) return "all weights are 0: give at least one component a positive weight";
  return nullptr;
}

RAMPPI_NOISE_PLUGIN(MixtureNoise, "mixture",
  "Mixture w ~ sum_c pi_c P_c, pi_c = <c>_weight / (sum of weights), one component picked "
  "per step and rollout from gaussian (diagonal std), uniform (lo, hi), impulse (norm "
  "impulse_a, uniform direction over impulse_components, always a jump), student_t (nu, "
  "sigma) and none (0). Default: gaussian_weight = 1, others 0 (w ~ N(0, I)). E.g. "
  "gaussian_weight = 0, none_weight = 0.98, impulse_weight = 0.02 has the impulse plugin's "
  "distribution; gaussian_weight = 0.9, impulse_weight = 0.1 is Gaussian noise with jumps.");
