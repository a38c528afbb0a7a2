// Mean-variance (mean + kappa std): rho = mean(L) + kappa * sqrt((1/N) sum_n (L_n - mean)^2),
// the population (1/N, not 1/(N-1)) standard deviation of the N risk costs.
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(MeanVarianceRisk,
struct MeanVarianceRisk {
  struct Params {
    float kappa = 1.f;
  };
  struct SquaredDeviation {
    float mean;
    RAMPPI_HD float operator()(float x) const { return (x - mean) * (x - mean); }
  };
  template <class Samples>
  RAMPPI_HD static float evaluate(const Params& p, const Samples& s) {
    const int n = s.size();
    if (n == 0) return 0.f;
    const float mean = s.mean();
    SquaredDeviation dev;  // two passes: no cancellation of E[L^2] - E[L]^2
    dev.mean = mean;
    const float var = s.sum_of(dev) / static_cast<float>(n);
    return mean + p.kappa * sqrtf(fmaxf(var, 0.f));
  }
};
)

RAMPPI_PARAMS(MeanVarianceRisk,
  RAMPPI_PARAM(kappa, "1", "weight of the standard deviation; 0 gives the mean",
               ramppi::at_least(0.0)));

RAMPPI_RISK_PLUGIN(MeanVarianceRisk, "mean_variance",
  "Mean plus kappa standard deviations of the N risk costs: mean + kappa sqrt((1/N) "
  "sum_n (L_n - mean)^2) (population std, computed in two passes; N = 1 gives L_1, N = 0 "
  "gives 0). Translation-equivariant and positively homogeneous, but monotone for every "
  "input only if kappa <= 1 / sqrt(N - 1): raising a low cost can lower the std by more than "
  "it raises the mean (kappa = 2: {0, 1} gives 1.5, {1, 1} gives 1).");
