// The worst case: rho = max_n L_n, the limit of CVaR_alpha as alpha -> 1 (the robust view).
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(WorstCaseRisk,
struct WorstCaseRisk {
  struct Params {};
  template <class Samples>
  RAMPPI_HD static float evaluate(const Params&, const Samples& s) {
    return s.max();
  }
};
)

RAMPPI_PARAMS(WorstCaseRisk);

RAMPPI_RISK_PLUGIN(WorstCaseRisk, "worst_case",
  "Worst case, max_n L_n over the N risk costs (0 when N = 0): the limit of cvar as "
  "alpha -> 1. Monotone, translation-equivariant, positively homogeneous; as the sample "
  "maximum it grows with N for unbounded costs, so C_u must be chosen for the N in use.");
