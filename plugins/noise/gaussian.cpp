// Gaussian disturbance: w = D C z with z ~ N(0, I), D = diag(std) and C the lower-triangular
// Cholesky factor `chol` (identity when not given), so cov(w) = D C C^T D.
#include <cstdio>

#include <ramppi/plugin.hpp>

// The device code keeps the layout of docs/writing-plugins.md.
// clang-format off
RAMPPI_DEVICE_CODE(GaussianNoise,
struct GaussianNoise {
  struct Params {
    float std[ramppi::kMaxStateDim] = {1.f};
    int n_std = 1;
    float chol[ramppi::kMaxStateDim * ramppi::kMaxStateDim] = {};
    int n_chol = 0;
  };
  RAMPPI_HD static void sample(const Params& p, ramppi::RngStream& rng, int dim, float* w) {
    float z[ramppi::kMaxStateDim];
    for (int i = 0; i < dim; ++i) z[i] = rng.normal();
    for (int i = 0; i < dim; ++i) {
      float v = z[i];
      if (p.n_chol > 0) {
        v = 0.f;
        for (int j = 0; j <= i; ++j) v += p.chol[i * dim + j] * z[j];
      }
      w[i] = ramppi::per_component(p.std, p.n_std, i) * v;
    }
  }
};
)
// clang-format on

RAMPPI_PARAMS(GaussianNoise,
  RAMPPI_PARAM_LIST(std, n_std, 0, "state units", "standard deviation per state component: "
                    "1 entry (all components) or state_dim entries", ramppi::at_least(0.0)),
  RAMPPI_PARAM_LIST(chol, n_chol, 0, "1", "optional lower-triangular Cholesky factor C of the "
                    "correlation (row-major state_dim x state_dim, [[..], ..] rows allowed); "
                    "cov(w) = D C C^T D with D = diag(std)", ramppi::any()));

RAMPPI_VALIDATE(GaussianNoise, p, ctx) {
  thread_local char msg[200];
  const int d = ctx.state_dim;
  if (const char* e = ramppi::check_per_component_count("std", p.n_std, d)) return e;
  if (p.n_chol == 0) return nullptr;
  if (d <= 0 || p.n_chol != d * d) {
    std::snprintf(msg, sizeof msg, "chol has %d entries: must be state_dim^2 = %d (row-major)",
                  p.n_chol, d * d);
    return msg;
  }
  for (int i = 0; i < d; ++i) {
    if (!(p.chol[i * d + i] >= 0.f)) {
      std::snprintf(msg, sizeof msg,
                    "chol[%d][%d] = %g: the diagonal of a Cholesky factor must be >= 0", i, i,
                    p.chol[i * d + i]);
      return msg;
    }
    for (int j = i + 1; j < d; ++j)
      if (p.chol[i * d + j] != 0.f) {
        std::snprintf(msg, sizeof msg,
                      "chol[%d][%d] = %g: chol must be lower-triangular (entries "
                      "above the diagonal 0); give the factor C, not the covariance",
                      i, j, p.chol[i * d + j]);
        return msg;
      }
  }
  return nullptr;
}

RAMPPI_NOISE_PLUGIN(GaussianNoise, "gaussian",
  "Gaussian disturbance w = diag(std) C z, z ~ N(0, I) from Box-Muller normals; C = chol "
  "(lower-triangular, row-major) or the identity when chol is empty, so cov(w) = "
  "diag(std) C C^T diag(std). Default std = [1], chol = []: w ~ N(0, I). The authors used "
  "N(0, 0.2 I) scaled by DT: std = [1] with the framework's scale g = sqrt(0.2) DT. A "
  "covariance is not accepted directly: factor it first (numpy.linalg.cholesky).");
