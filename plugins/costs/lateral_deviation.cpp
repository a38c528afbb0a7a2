// Lateral deviation cost, the paper's q_dev(x) = e(x)^2 (in its running cost (20) of the
// source, \label{state_dependent_cost}): e the signed lateral offset of the position
// (x[x_index], x[y_index]) from the track centreline, from ramppi::track_query. Off the grid
// track_query reports e = 1 m. Without a track the cost is 0.
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(LateralDeviationCost,
struct LateralDeviationCost {
  struct Params {
    int x_index = 0;
    int y_index = 1;
  };
  RAMPPI_HD static float cost(const Params& p, const ramppi::CostContext& ctx, const float* x,
                              const float*, int) {
    if (ctx.world.track.grid == nullptr) return 0.f;
    const float e = ramppi::track_query(ctx.world.track, x[p.x_index], x[p.y_index]).e;
    return e * e;
  }
};
)

RAMPPI_PARAMS(LateralDeviationCost,
  RAMPPI_PARAM(x_index, "1", "state index of the world x position", ramppi::at_least(0)),
  RAMPPI_PARAM(y_index, "1", "state index of the world y position", ramppi::at_least(0)));

RAMPPI_VALIDATE(LateralDeviationCost, p, ctx) {
  if (ctx.state_dim > 0 && (p.x_index >= ctx.state_dim || p.y_index >= ctx.state_dim))
    return "x_index and y_index must be smaller than the state dimension";
  return nullptr;
}

RAMPPI_COST_PLUGIN(LateralDeviationCost, "lateral_deviation",
  "Squared lateral offset from the track centreline, e(x)^2 (the paper's q_dev); 0 without a "
  "track.");
