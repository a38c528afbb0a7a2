// Entropic risk: rho = (1/theta) log((1/N) sum_n exp(theta L_n)), theta > 0. Between the mean
// (theta -> 0) and the worst case (theta -> infinity); for L ~ N(mu, sigma^2) it is
// mu + theta sigma^2 / 2.
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(EntropicRisk,
struct EntropicRisk {
  struct Params {
    float theta = 1.f;
  };
  // exp(theta (x - max)) - 1, in (-1, 0]: no overflow, and no loss of the small terms
  // that matter when theta is small.
  struct ShiftedExpm1 {
    float theta, max;
    RAMPPI_HD float operator()(float x) const { return expm1f(theta * (x - max)); }
  };
  template <class Samples>
  RAMPPI_HD static float evaluate(const Params& p, const Samples& s) {
    const int n = s.size();
    if (n == 0) return 0.f;
    const float m = s.max();
    ShiftedExpm1 f;
    f.theta = p.theta;
    f.max = m;
    // mean of exp(theta (L - max)) = 1 + q with q in (-1 + 1/N, 0]: log1p keeps q exact.
    const float q = s.sum_of(f) / static_cast<float>(n);
    return m + log1pf(fmaxf(q, -1.f + 1.f / static_cast<float>(n))) / p.theta;
  }
};
)

RAMPPI_PARAMS(EntropicRisk,
  RAMPPI_PARAM(theta, "1/cost", "risk aversion: small theta approaches the mean, large theta "
               "the worst case", ramppi::greater_than(0.0)));

RAMPPI_RISK_PLUGIN(EntropicRisk, "entropic",
  "Entropic risk (1/theta) log((1/N) sum_n exp(theta L_n)), theta > 0, computed as "
  "M + log1p(mean(expm1(theta (L_n - M)))) / theta with M = max_n L_n, so it neither "
  "overflows nor loses precision for small theta. Lies in [mean, max]; N = 1 gives L_1, "
  "N = 0 gives 0. Monotone, translation-equivariant, convex; not positively homogeneous "
  "(rho_theta(c L) = c rho_{c theta}(L)). For L ~ N(mu, sigma^2): mu + theta sigma^2 / 2.");
