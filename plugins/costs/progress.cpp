// Progress terminal cost, the paper's phi(x) = c4 - c5 s(x) (eq. (23) of the source,
// \label{terminal_cost}): s(x) the distance travelled along the track centreline from the
// iteration's start state ctx.x0 to x, ramppi::track_progress(track, s(x0), s(x)), wrap-safe
// across the start/finish line (|s| < length / 2). The paper uses c4 = 0.6, c5 = 2; c4 does not
// change the MPPI weights. Without a track s = 0 and the cost is c4.
//
// Progress cap (ramppi's, not the paper's; off by default: max_speed_mps = 0). s is the
// nearest centreline point's progress, so a trajectory that crosses a wall into another part
// of the track (or jumps a hairpin) sees s jump by metres: the paper's phi then rewards cutting
// through walls. With max_speed_mps > 0, a progress |s| larger than the car could drive in
// the k steps to x (max_speed_mps * k * dt, the terminal call gets k = K) is not progress but
// a jump, and earns none: s = 0, phi = c4. Pick max_speed_mps above the car's speed on the
// track (honest trajectories stay below the cap) and well below speed + jump / (K dt).
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(ProgressCost,
struct ProgressCost {
  struct Params {
    float c4 = 0.6f;
    float c5 = 2.f;
    float max_speed_mps = 0.f;
    int x_index = 0;
    int y_index = 1;
  };
  RAMPPI_HD static float cost(const Params& p, const ramppi::CostContext& ctx, const float* x,
                              const float*, int k) {
    const ramppi::TrackView& t = ctx.world.track;
    if (t.grid == nullptr) return p.c4;
    const float s0 = ramppi::track_query(t, ctx.x0[p.x_index], ctx.x0[p.y_index]).s;
    const float s1 = ramppi::track_query(t, x[p.x_index], x[p.y_index]).s;
    float ds = ramppi::track_progress(t, s0, s1);
    // farther than the car can drive in k steps: a jump through a wall
    const float reach = p.max_speed_mps * static_cast<float>(k) * ctx.dt;
    ds = ramppi::choose(p.max_speed_mps > 0.f && fabsf(ds) > reach, 0.f, ds);
    return p.c4 - p.c5 * ds;
  }
};
)

RAMPPI_PARAMS(ProgressCost,
  RAMPPI_PARAM(c4, "1", "constant term (the paper's 0.6, keeps phi >= 0 there)", ramppi::any()),
  RAMPPI_PARAM(c5, "1/m", "weight per metre of progress along the centreline (the paper's 2)",
               ramppi::any()),
  RAMPPI_PARAM(max_speed_mps, "m/s",
               "progress cap: |s| > max_speed_mps * k * dt is a jump through a wall and earns no "
               "progress (0 = off, the paper's phi)", ramppi::at_least(0.0)),
  RAMPPI_PARAM(x_index, "1", "state index of the world x position", ramppi::at_least(0)),
  RAMPPI_PARAM(y_index, "1", "state index of the world y position", ramppi::at_least(0)));

RAMPPI_VALIDATE(ProgressCost, p, ctx) {
  if (ctx.state_dim > 0 && (p.x_index >= ctx.state_dim || p.y_index >= ctx.state_dim))
    return "x_index and y_index must be smaller than the state dimension";
  return nullptr;
}

RAMPPI_COST_PLUGIN(ProgressCost, "progress",
  "Terminal progress reward c4 - c5 s, s the centreline progress from the iteration's start "
  "state (the paper's phi); wrap-safe at the start/finish line; optional cap against jumps "
  "through walls (max_speed_mps).");
