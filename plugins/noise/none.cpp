// No disturbance: w = 0, so the risk rollouts repeat the nominal trajectory (a baseline and a
// check: every risk metric then sees N equal costs).
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(NoNoise,
struct NoNoise {
  struct Params {};
  RAMPPI_HD static void sample(const Params&, ramppi::RngStream&, int dim, float* w) {
    for (int i = 0; i < dim; ++i) w[i] = 0.f;
  }
};
)

RAMPPI_PARAMS(NoNoise);

RAMPPI_NOISE_PLUGIN(NoNoise, "none",
  "No disturbance: w = 0 and no random numbers are drawn. With it the N risk rollouts of a "
  "sample are identical, so every risk metric returns that one cost (chance: 0 or 1).");
