// CVaR_alpha: the mean of the worst (1 - alpha) fraction of the N risk costs, the paper's
// (10)-(13) and Algorithm 1 lines 17-18 (the set P of the top ceil((1 - alpha) N) values).
// Relation to Rockafellar-Uryasev and to the paper's N_o (12): docs/risk-metrics.md.
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(Cvar,
struct Cvar {
  struct Params {
    float alpha = 0.5f;
  };
  // k = ceil((1 - alpha) N) clamped to [1, N], tolerant of float round-off (N = 1e5,
  // alpha = 0.9: k = 10000, not 10001).
  RAMPPI_HD static int tail_count(float alpha, int n) { return ramppi::fraction_count(1.f - alpha, n); }
  template <class Samples>
  RAMPPI_HD static float evaluate(const Params& p, const Samples& s) {
    const int n = s.size();
    if (n == 0) return 0.f;
    const int k = tail_count(p.alpha, n);
    return s.sum_largest(k) / static_cast<float>(k);
  }
};
)

RAMPPI_PARAMS(Cvar,
  RAMPPI_PARAM(alpha, "1", "confidence level: the worst 1 - alpha of the rollouts are averaged "
               "(the authors' runs used 0.5)", ramppi::open(0.0, 1.0)));

RAMPPI_RISK_PLUGIN(Cvar, "cvar",
  "Conditional value at risk: the mean of the k = ceil((1 - alpha) N) largest of the N risk "
  "costs (k clamped to [1, N]; products within 1e-6 + 2e-7 N of an integer count as that "
  "integer), the paper's set P of Algorithm 1 lines 17-18. Ties are by value: exactly k "
  "values are averaged, however many equal the k-th largest (the paper's (12) instead "
  "averages every L_n >= VaR). Equals the Rockafellar-Uryasev CVaR of the empirical "
  "distribution when (1 - alpha) N is an integer, and is at most it otherwise. N = 1 gives "
  "L_1, N = 0 gives 0; alpha -> 0 gives the mean, alpha -> 1 the maximum. Coherent: "
  "monotone, translation-equivariant, positively homogeneous, subadditive.");
