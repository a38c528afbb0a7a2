// Circular obstacle indicator, the paper's mu_obs (eq. (22) of the source,
// \label{ObstacleCostDiscontinuous}): mu_i = 1 if d_i(x) < r_i + margin, else 0, with d_i the
// distance from the position (x[x_index], x[y_index]) to the centre of obstacle i of
// ctx.world.obstacles (x, y, r rows). combine = "any" (default, as the authors count: 1 when
// inside at least one obstacle) or "sum" (the number of obstacles the position is inside).
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(ObstacleIndicatorCost,
struct ObstacleIndicatorCost {
  struct Params {
    int combine = 0;  // any
    float margin = 0.f;
    int x_index = 0;
    int y_index = 1;
  };
  RAMPPI_HD static float cost(const Params& p, const ramppi::CostContext& ctx, const float* x,
                              const float*, int) {
    const float px = x[p.x_index], py = x[p.y_index];
    const auto* o = ctx.world.obstacles;  // auto: plain floats also in SIMD lanes
    float hits = 0.f;
    for (int i = 0; i < ctx.world.n_obstacles; ++i) {
      const float dx = px - ramppi::read_only(o + 3 * i), dy = py - ramppi::read_only(o + 3 * i + 1);
      const float r = ramppi::read_only(o + 3 * i + 2) + p.margin;
      hits += ramppi::choose(r > 0.f && dx * dx + dy * dy < r * r, 1.f, 0.f);
    }
    return p.combine == 0 ? fminf(hits, 1.f) : hits;  // any: 1 inside at least one
  }
};
)

RAMPPI_PARAMS(ObstacleIndicatorCost,
  RAMPPI_PARAM_ENUM(combine, "any,sum",
                    "any: 1 inside at least one obstacle (authors); sum: number of obstacles hit"),
  RAMPPI_PARAM(margin, "m", "added to every obstacle radius (0: the paper's d_i < r_i)",
               ramppi::any()),
  RAMPPI_PARAM(x_index, "1", "state index of the world x position", ramppi::at_least(0)),
  RAMPPI_PARAM(y_index, "1", "state index of the world y position", ramppi::at_least(0)));

RAMPPI_VALIDATE(ObstacleIndicatorCost, p, ctx) {
  if (ctx.state_dim > 0 && (p.x_index >= ctx.state_dim || p.y_index >= ctx.state_dim))
    return "x_index and y_index must be smaller than the state dimension";
  return nullptr;
}

RAMPPI_COST_PLUGIN(ObstacleIndicatorCost, "obstacles",
  "Indicator of the position inside a circular obstacle, d_i < r_i + margin (the paper's "
  "mu_obs); combine any (0/1) or sum (count) over the world's obstacles.");
