// Student-t disturbance (heavy tails): w_i = sigma_i z_i / sqrt(chi2_i / nu), independent per
// component, z_i ~ N(0, 1) and chi2_i ~ chi-square(nu) = 2 Gamma(nu / 2) for any real nu > 0.
#include <cstdio>

#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(StudentTNoise,
struct StudentTNoise {
  struct Params {
    float nu = 4.f;
    float sigma[ramppi::kMaxStateDim] = {1.f};
    int n_sigma = 1;
  };
  // log of a Gamma(shape, 1) draw by Marsaglia and Tsang (2000), shape > 0; for shape < 1
  // Gamma(shape) = Gamma(shape + 1) U^(1 / shape), kept in logs so it cannot underflow. The
  // rejection loop accepts with probability > 0.95; after 16 rejections (probability
  // < 1e-20) it returns d = shape - 1/3 (about the median), so the draws of one component
  // stay below ~40 uniforms and a step within its 1024.
  RAMPPI_HD static float log_gamma_draw(float shape, ramppi::RngStream& rng) {
    float log_boost = 0.f;
    if (shape < 1.f) {
      log_boost = logf(rng.uniform()) / shape;
      shape += 1.f;
    }
    const float d = shape - 1.f / 3.f;
    const float c = 1.f / sqrtf(9.f * d);
    float result = logf(d);
    for (int tries = 0; tries < 16; ++tries) {
      const float x = rng.normal();
      const float t = 1.f + c * x;
      if (t <= 0.f) continue;
      const float v = t * t * t;
      const float u = rng.uniform();
      if (u < 1.f - 0.0331f * x * x * x * x ||
          logf(u) < 0.5f * x * x + d * (1.f - v + logf(v))) {
        result = logf(d * v);
        break;
      }
    }
    return result + log_boost;
  }
  RAMPPI_HD static float draw(float nu, ramppi::RngStream& rng) {
    const float z = rng.normal();
    const float log_chi2 = 0.69314718f + log_gamma_draw(0.5f * nu, rng);  // chi2 = 2 Gamma
    // z sqrt(nu / chi2); the exponent is capped at 80 (e^80 = 5.5e34) to stay finite.
    return z * expf(fminf(0.5f * (logf(nu) - log_chi2), 80.f));
  }
  RAMPPI_HD static void sample(const Params& p, ramppi::RngStream& rng, int dim, float* w) {
    for (int i = 0; i < dim; ++i)
      w[i] = (p.n_sigma == 1 ? p.sigma[0] : p.sigma[i]) * draw(p.nu, rng);
  }
};
)

RAMPPI_PARAMS(StudentTNoise,
  RAMPPI_PARAM(nu, "1", "degrees of freedom (real): smaller is heavier-tailed; the variance "
               "sigma^2 nu / (nu - 2) is finite only for nu > 2", ramppi::greater_than(0.0)),
  RAMPPI_PARAM_LIST(sigma, n_sigma, 0, "state units", "scale of the t per state component (its "
                    "std is sigma sqrt(nu / (nu - 2))): 1 entry (all components) or state_dim "
                    "entries. Not `scale`: that key of [disturbance] is the framework's g",
                    ramppi::at_least(0.0)));

RAMPPI_VALIDATE(StudentTNoise, p, ctx) {
  thread_local char msg[200];
  if (p.n_sigma != 1 && (ctx.state_dim <= 0 || p.n_sigma != ctx.state_dim)) {
    std::snprintf(msg, sizeof msg, "sigma has %d entries: give 1 (all components) or "
                  "state_dim = %d", p.n_sigma, ctx.state_dim);
    return msg;
  }
  return nullptr;
}

RAMPPI_NOISE_PLUGIN(StudentTNoise, "student_t",
  "Student-t disturbance with nu degrees of freedom (any real nu > 0), independent per "
  "component: w_i = sigma_i z / sqrt(X / nu), z ~ N(0, 1), X = 2 G, G ~ Gamma(nu / 2) by "
  "Marsaglia-Tsang (with the U^(1/shape) boost for nu < 2). Mean 0 for nu > 1, variance "
  "sigma^2 nu / (nu - 2) for nu > 2; nu = 1 is Cauchy; nu -> infinity is Gaussian. "
  "|w_i| is capped at 5.5e34 sigma_i |z| (reached only for nu << 1). Default nu = 4, "
  "sigma = [1].");
