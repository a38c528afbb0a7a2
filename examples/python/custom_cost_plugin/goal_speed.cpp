// The cost of examples/python/custom_cost.py, moved from Python to C++ once it worked:
//   c(x, u) = |p - goal|^2 + w_speed max(0, |v| - v_max)^2 + r |u|^2   (r |u|^2 on running steps)
// for a planar point mass x = (px, py, vx, vy), e.g. the double_integrator dynamics.
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(GoalSpeedCost,
struct GoalSpeedCost {
  struct Params {
    float goal[2] = {2.f, 0.f};
    int n_goal = 2;
    float v_max = 0.5f;
    float w_speed = 10.f;
    float r = 0.01f;
  };
  RAMPPI_HD static float cost(const Params& p, const ramppi::CostContext&, const float* x,
                              const float* u, int) {
    const float ex = x[0] - p.goal[0], ey = x[1] - p.goal[1];
    const float speed = sqrtf(x[2] * x[2] + x[3] * x[3]);
    const float over = speed > p.v_max ? speed - p.v_max : 0.f;
    float c = ex * ex + ey * ey + p.w_speed * over * over;
    if (u != nullptr) c += p.r * (u[0] * u[0] + u[1] * u[1]);
    return c;
  }
};
)

RAMPPI_PARAMS(GoalSpeedCost,
  RAMPPI_PARAM_LIST(goal, n_goal, 0, "m", "goal position [x, y]", ramppi::any()),
  RAMPPI_PARAM(v_max, "m/s", "speed above which the speed term starts", ramppi::at_least(0.0)),
  RAMPPI_PARAM(w_speed, "s^2/m^2", "weight of the speed term", ramppi::at_least(0.0)),
  RAMPPI_PARAM(r, "1/control unit^2", "control weight", ramppi::at_least(0.0)));

RAMPPI_VALIDATE(GoalSpeedCost, p, ctx) {
  if (p.n_goal != 2) return "goal needs 2 values [x, y]";
  if (ctx.state_dim > 0 && ctx.state_dim < 4) return "needs a state (px, py, vx, vy, ...)";
  return nullptr;
}

RAMPPI_COST_PLUGIN(GoalSpeedCost, "goal_speed",
  "Goal distance squared plus a soft speed limit and a control penalty, for a planar point "
  "mass (examples/python/custom_cost.py).");
