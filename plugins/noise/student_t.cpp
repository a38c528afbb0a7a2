// Student-t disturbance (heavy tails): w_i = sigma_i z_i / sqrt(chi2_i / nu), independent per
// component, z_i ~ N(0, 1) and chi2_i ~ chi-square(nu) = 2 Gamma(nu / 2) for any real nu > 0.
#include <ramppi/plugin.hpp>

// The device code keeps the layout of docs/writing-plugins.md.
// clang-format off
RAMPPI_DEVICE_CODE(StudentTNoise,
struct StudentTNoise {
  struct Params {
    float nu = 4.f;
    float sigma[ramppi::kMaxStateDim] = {1.f};
    int n_sigma = 1;
  };
  RAMPPI_HD static void sample(const Params& p, ramppi::RngStream& rng, int dim, float* w) {
    // ramppi::student_t_draw: z, then log Gamma(nu / 2) by Marsaglia-Tsang (distributions.hpp)
    for (int i = 0; i < dim; ++i)
      w[i] = ramppi::per_component(p.sigma, p.n_sigma, i) * ramppi::student_t_draw(rng, p.nu);
  }
};
)
// clang-format on

RAMPPI_PARAMS(StudentTNoise,
  RAMPPI_PARAM(nu, "1", "degrees of freedom (real): smaller is heavier-tailed; the variance "
               "sigma^2 nu / (nu - 2) is finite only for nu > 2", ramppi::greater_than(0.0)),
  RAMPPI_PARAM_LIST(sigma, n_sigma, 0, "state units", "scale of the t per state component (its "
                    "std is sigma sqrt(nu / (nu - 2))): 1 entry (all components) or state_dim "
                    "entries. Not `scale`: that key of [disturbance] is the framework's g",
                    ramppi::at_least(0.0)));

RAMPPI_VALIDATE(StudentTNoise, p, ctx) {
  return ramppi::check_per_component_count("sigma", p.n_sigma, ctx.state_dim);
}

RAMPPI_NOISE_PLUGIN(StudentTNoise, "student_t",
  "Student-t disturbance with nu degrees of freedom (any real nu > 0), independent per "
  "component: w_i = sigma_i z / sqrt(X / nu), z ~ N(0, 1), X = 2 G, G ~ Gamma(nu / 2) by "
  "Marsaglia-Tsang (with the U^(1/shape) boost for nu < 2). Mean 0 for nu > 1, variance "
  "sigma^2 nu / (nu - 2) for nu > 2; nu = 1 is Cauchy; nu -> infinity is Gaussian. "
  "|w_i| is capped at 5.5e34 sigma_i |z| (reached only for nu << 1). Default nu = 4, "
  "sigma = [1].");
