// Mixture disturbance: at each step of each rollout one component is picked with probability
// weight / (sum of weights) and w is drawn from it. Components (Params must be plain data, so
// each kind has its own prefixed keys instead of nested plugins):
//   gaussian_weight,  gaussian_std            w = std .* z (diagonal; no chol here)
//   uniform_weight,   uniform_lo, uniform_hi  w_i ~ U(lo_i, hi_i)
//   impulse_weight,   impulse_a, impulse_components   a jump of norm a, uniform direction
//   student_t_weight, student_t_nu, student_t_sigma   independent t_nu per component
//   none_weight                               w = 0
#include <cmath>
#include <cstdio>

#include <ramppi/plugin.hpp>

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
  RAMPPI_HD static float at(const float* v, int n, int i) { return n == 1 ? v[0] : v[i]; }
  // The same draw as the student_t plugin (Marsaglia-Tsang in logs, at most 16 rejections).
  RAMPPI_HD static float student_t(float nu, ramppi::RngStream& rng) {
    const float z = rng.normal();
    float shape = 0.5f * nu, log_boost = 0.f;
    if (shape < 1.f) {
      log_boost = logf(rng.uniform()) / shape;
      shape += 1.f;
    }
    const float d = shape - 1.f / 3.f, c = 1.f / sqrtf(9.f * d);
    float log_g = logf(d);
    for (int tries = 0; tries < 16; ++tries) {
      const float x = rng.normal(), t = 1.f + c * x;
      if (t <= 0.f) continue;
      const float v = t * t * t, u = rng.uniform();
      if (u < 1.f - 0.0331f * x * x * x * x ||
          logf(u) < 0.5f * x * x + d * (1.f - v + logf(v))) {
        log_g = logf(d * v);
        break;
      }
    }
    const float log_chi2 = 0.69314718f + log_g + log_boost;
    return z * expf(fminf(0.5f * (logf(nu) - log_chi2), 80.f));
  }
  RAMPPI_HD static void sample(const Params& p, ramppi::RngStream& rng, int dim, float* w) {
    for (int i = 0; i < dim; ++i) w[i] = 0.f;
    const float wt[5] = {p.gaussian_weight, p.uniform_weight, p.impulse_weight,
                         p.student_t_weight, p.none_weight};
    const float u = rng.uniform() * (wt[0] + wt[1] + wt[2] + wt[3] + wt[4]);
    // The first component whose cumulative weight exceeds u; the last one of positive weight
    // if u rounded up to the total.
    int kind = 0;
    float acc = 0.f;
    for (int k = 0; k < 5; ++k)
      if (wt[k] > 0.f) {
        kind = k;
        acc += wt[k];
        if (u < acc) break;
      }
    if (kind == 0) {
      for (int i = 0; i < dim; ++i) w[i] = at(p.gaussian_std, p.n_gaussian_std, i) * rng.normal();
    } else if (kind == 1) {
      for (int i = 0; i < dim; ++i) {
        const float lo = at(p.uniform_lo, p.n_uniform_lo, i);
        const float hi = at(p.uniform_hi, p.n_uniform_hi, i);
        w[i] = fminf(fmaxf(lo + (hi - lo) * rng.uniform(), lo), hi);
      }
    } else if (kind == 2) {
      const int m = p.n_impulse_components > 0 ? p.n_impulse_components : dim;
      float z[ramppi::kMaxStateDim];
      float norm2 = 0.f;
      for (int c = 0; c < m; ++c) {
        z[c] = rng.normal();
        norm2 += z[c] * z[c];
      }
      const float scale = norm2 > 0.f ? p.impulse_a / sqrtf(norm2) : 0.f;
      for (int c = 0; c < m; ++c) {
        const int i = p.n_impulse_components > 0 ? static_cast<int>(p.impulse_components[c]) : c;
        if (i < dim) w[i] = scale * z[c];
      }
    } else if (kind == 3) {
      for (int i = 0; i < dim; ++i)
        w[i] = at(p.student_t_sigma, p.n_student_t_sigma, i) * student_t(p.student_t_nu, rng);
    }
  }
};
)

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
    if (counts[k] != 1 && (d <= 0 || counts[k] != d))
      return std::snprintf(msg, sizeof msg, "%s has %d entries: give 1 (all components) or "
                           "state_dim = %d", names[k], counts[k], d), msg;
  const int n = d > 0 ? d : 1;
  for (int i = 0; i < n; ++i) {
    const float lo = MixtureNoise::at(p.uniform_lo, p.n_uniform_lo, i);
    const float hi = MixtureNoise::at(p.uniform_hi, p.n_uniform_hi, i);
    if (!(hi >= lo))
      return std::snprintf(msg, sizeof msg, "component %d: uniform_lo = %g > uniform_hi = %g: "
                           "need lo <= hi", i, lo, hi), msg;
    if (MixtureNoise::at(p.gaussian_std, p.n_gaussian_std, i) < 0.f ||
        MixtureNoise::at(p.student_t_sigma, p.n_student_t_sigma, i) < 0.f)
      return std::snprintf(msg, sizeof msg, "component %d: gaussian_std and student_t_sigma "
                           "must be >= 0", i), msg;
  }
  for (int c = 0; c < p.n_impulse_components; ++c) {
    const float v = p.impulse_components[c];
    bool repeated = false;
    for (int e = 0; e < c; ++e) repeated = repeated || p.impulse_components[e] == v;
    if (v != std::floor(v) || (d > 0 && v >= d) || repeated)
      return std::snprintf(msg, sizeof msg, "impulse_components[%d] = %g: must be a distinct "
                           "integer state index in [0, state_dim = %d)", c, v, d), msg;
  }
  if (!(p.gaussian_weight + p.uniform_weight + p.impulse_weight + p.student_t_weight +
        p.none_weight > 0.f))
    return "all weights are 0: give at least one component a positive weight";
  return nullptr;
}

RAMPPI_NOISE_PLUGIN(MixtureNoise, "mixture",
  "Mixture w ~ sum_c pi_c P_c, pi_c = <c>_weight / (sum of weights), one component picked "
  "per step and rollout from gaussian (diagonal std), uniform (lo, hi), impulse (norm "
  "impulse_a, uniform direction over impulse_components, always a jump), student_t (nu, "
  "sigma) and none (0). Default: gaussian_weight = 1, others 0 (w ~ N(0, I)). E.g. "
  "gaussian_weight = 0, none_weight = 0.98, impulse_weight = 0.02 has the impulse plugin's "
  "distribution; gaussian_weight = 0.9, impulse_weight = 0.1 is Gaussian noise with jumps.");
