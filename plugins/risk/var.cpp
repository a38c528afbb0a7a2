// VaR_alpha: the empirical value at risk, the paper's (11) applied to the N risk costs of one
// sample. With the sorted costs L_(1) <= ... <= L_(N), min{t : #{n : L_n <= t} >= alpha N}
// is the order statistic L_(k) with k = ceil(alpha N), clamped to [1, N].
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(ValueAtRisk,
struct ValueAtRisk {
  struct Params {
    float alpha = 0.5f;
  };
  // k = ceil(alpha N) clamped to [1, N], tolerant of float round-off (alpha = 0.3, N = 10:
  // k = 3).
  RAMPPI_HD static int rank(float alpha, int n) { return ramppi::fraction_count(alpha, n); }
  template <class Samples>
  RAMPPI_HD static float evaluate(const Params& p, const Samples& s) {
    const int n = s.size();
    if (n == 0) return 0.f;
    return s.kth_smallest(rank(p.alpha, n));
  }
};
)

RAMPPI_PARAMS(ValueAtRisk,
  RAMPPI_PARAM(alpha, "1", "confidence level: the ceil(alpha N)-th smallest risk cost is "
               "returned (0.5: the median; the paper's cvar experiments used 0.5)",
               ramppi::open(0.0, 1.0)));

RAMPPI_RISK_PLUGIN(ValueAtRisk, "var",
  "Value at risk, the paper's (11) on the empirical distribution: VaR_alpha = L_(k), the k-th "
  "smallest of the N risk costs, k = ceil(alpha N) clamped to [1, N] (products within "
  "1e-6 + 2e-7 N of an integer count as that integer, against float rounding of alpha). Ties "
  "need no rule: L_(k) is a value, whichever tied sample holds it. N = 1 gives L_1; N = 0 "
  "gives 0. Monotone, translation-equivariant, positively homogeneous; not subadditive.");
