// Speed tracking cost (not in the paper; the authors' racing kernel adds 0.6 (vx - v_ref)^2 to
// its running cost): c(x) = (x[v_index] - v_ref)^2, optionally one-sided. With it, a car that
// may brake is not rewarded for standing still, which the paper's q (boundary, obstacles,
// lateral deviation) and phi (progress) alone do not prevent over a short horizon.
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(SpeedCost,
struct SpeedCost {
  struct Params {
    float v_ref = 1.f;
    int v_index = 3;
    bool below_only = false;
  };
  RAMPPI_HD static float cost(const Params& p, const ramppi::CostContext&, const float* x,
                              const float*, int) {
    const float dv = x[p.v_index] - p.v_ref;
    return ramppi::choose(p.below_only && dv > 0.f, 0.f, dv * dv);
  }
};
)

RAMPPI_PARAMS(SpeedCost,
  RAMPPI_PARAM(v_ref, "m/s", "reference speed (the authors' kernel: a set forward speed)",
               ramppi::any()),
  RAMPPI_PARAM(v_index, "1", "state index of the speed (dynamic_bicycle: 3, vx)",
               ramppi::at_least(0)),
  RAMPPI_PARAM(below_only, "", "penalise only speeds below v_ref", ramppi::any()));

RAMPPI_VALIDATE(SpeedCost, p, ctx) {
  if (ctx.state_dim > 0 && p.v_index >= ctx.state_dim)
    return "v_index must be smaller than the state dimension";
  return nullptr;
}

RAMPPI_COST_PLUGIN(SpeedCost, "speed",
  "Speed tracking (x[v_index] - v_ref)^2, or only below v_ref (below_only); the authors' "
  "racing kernel's speed term, not in the paper.");
