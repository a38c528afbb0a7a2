// Progress terminal cost, the paper's phi(x) = c4 - c5 s(x) (eq. (23) of the source,
// \label{terminal_cost}): s(x) the distance travelled along the track centreline from the
// iteration's start state ctx.x0 to x, ramppi::track_progress(track, s(x0), s(x)), wrap-safe
// across the start/finish line (|s| < length / 2). The paper uses c4 = 0.6, c5 = 2; c4 does not
// change the MPPI weights. Without a track s = 0 and the cost is c4.
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(ProgressCost,
struct ProgressCost {
  struct Params {
    float c4 = 0.6f;
    float c5 = 2.f;
    int x_index = 0;
    int y_index = 1;
  };
  RAMPPI_HD static float cost(const Params& p, const ramppi::CostContext& ctx, const float* x,
                              const float*, int) {
    const ramppi::TrackView& t = ctx.world.track;
    if (t.grid == nullptr) return p.c4;
    const float s0 = ramppi::track_query(t, ctx.x0[p.x_index], ctx.x0[p.y_index]).s;
    const float s1 = ramppi::track_query(t, x[p.x_index], x[p.y_index]).s;
    return p.c4 - p.c5 * ramppi::track_progress(t, s0, s1);
  }
};
)

RAMPPI_PARAMS(ProgressCost,
  RAMPPI_PARAM(c4, "1", "constant term (the paper's 0.6, keeps phi >= 0 there)", ramppi::any()),
  RAMPPI_PARAM(c5, "1/m", "weight per metre of progress along the centreline (the paper's 2)",
               ramppi::any()),
  RAMPPI_PARAM(x_index, "1", "state index of the world x position", ramppi::at_least(0)),
  RAMPPI_PARAM(y_index, "1", "state index of the world y position", ramppi::at_least(0)));

RAMPPI_VALIDATE(ProgressCost, p, ctx) {
  if (ctx.state_dim > 0 && (p.x_index >= ctx.state_dim || p.y_index >= ctx.state_dim))
    return "x_index and y_index must be smaller than the state dimension";
  return nullptr;
}

RAMPPI_COST_PLUGIN(ProgressCost, "progress",
  "Terminal progress reward c4 - c5 s, s the centreline progress from the iteration's start "
  "state (the paper's phi); wrap-safe at the start/finish line.");
