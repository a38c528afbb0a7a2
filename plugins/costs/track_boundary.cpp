// Track boundary cost, the paper's mu_bdry (eq. (21) of the source, \label{BoundaryCost}):
//   mu = max(0, atan(-slope (d(x) - margin)) / pi + 1/2)
// a smooth unit step in d, the signed distance from the position (x[x_index], x[y_index]) to
// the nearest track boundary (positive inside, ramppi::track_query). The authors keep the car's
// half-width inside: margin = 0.05 m. It is 1/2 at d = margin and tends to 1 off the track
// (track_query reports points off the grid as 1 m outside). Without a track the cost is 0.
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(TrackBoundaryCost,
struct TrackBoundaryCost {
  struct Params {
    float slope = 100.f;
    float margin = 0.05f;
    int x_index = 0;
    int y_index = 1;
  };
  RAMPPI_HD static float cost(const Params& p, const ramppi::CostContext& ctx, const float* x,
                              const float*, int) {
    if (ctx.world.track.grid == nullptr) return 0.f;
    const float d = ramppi::track_query(ctx.world.track, x[p.x_index], x[p.y_index]).d;
    return fmaxf(0.f, atanf(-p.slope * (d - p.margin)) / ramppi::kPi + 0.5f);
  }
};
)

RAMPPI_PARAMS(TrackBoundaryCost,
  RAMPPI_PARAM(slope, "1/m", "steepness of the step (the paper's 100)", ramppi::greater_than(0.0)),
  RAMPPI_PARAM(margin, "m",
               "distance inside the boundary where the cost is 1/2 (car half-width, 0.05)",
               ramppi::any()),
  RAMPPI_PARAM(x_index, "1", "state index of the world x position", ramppi::at_least(0)),
  RAMPPI_PARAM(y_index, "1", "state index of the world y position", ramppi::at_least(0)));

RAMPPI_VALIDATE(TrackBoundaryCost, p, ctx) {
  if (ctx.state_dim > 0 && (p.x_index >= ctx.state_dim || p.y_index >= ctx.state_dim))
    return "x_index and y_index must be smaller than the state dimension";
  return nullptr;
}

RAMPPI_COST_PLUGIN(TrackBoundaryCost, "track_boundary",
  "Smooth boundary step max(0, atan(-slope (d - margin)) / pi + 1/2), d the signed distance to "
  "the nearest track boundary (positive inside); the paper's mu_bdry. 0 without a track.");
