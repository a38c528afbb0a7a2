// The expected risk cost: (1/N) sum_n L_n (risk-neutral; with it RA-MPPI penalises the mean).
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(MeanRisk,
struct MeanRisk {
  struct Params {};
  template <class Samples>
  RAMPPI_HD static float evaluate(const Params&, const Samples& s) {
    return s.mean();
  }
};
)

RAMPPI_PARAMS(MeanRisk);

RAMPPI_RISK_PLUGIN(MeanRisk, "mean",
  "Expected risk cost, (1/N) sum_n L_n (0 when N = 0): risk-neutral, the limit of cvar as "
  "alpha -> 0. Note that the framework's variance scaling with B (the paper's (18)) leaves "
  "the mean unchanged, so B has no effect with this metric.");
