// Plain quadratic cost for simple problems (any state and control dimension):
//   c(x, u) = sum_i q_i (x_i - target_i)^2 + sum_j r_j u_j^2
// the control term only when u is given (not at the terminal state). Entries missing from a
// list count as 0 (so q = [1, 1] weighs only the first two states).
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(QuadraticCost,
struct QuadraticCost {
  struct Params {
    float target[ramppi::kMaxStateDim] = {};
    int n_target = 0;
    float q[ramppi::kMaxStateDim] = {};
    int n_q = 0;
    float r[ramppi::kMaxControlDim] = {};
    int n_r = 0;
  };
  RAMPPI_HD static float cost(const Params& p, const ramppi::CostContext&, const float* x,
                              const float* u, int) {
    // Loops over the fixed maximum with a guard: a constant trip count unrolls on the GPU, so
    // the parameter arrays stay in registers instead of local memory.
    float c = 0.f;
    for (int i = 0; i < ramppi::kMaxStateDim; ++i) {
      if (i >= p.n_q) break;
      const float e = x[i] - (i < p.n_target ? p.target[i] : 0.f);
      c += p.q[i] * e * e;
    }
    if (u != nullptr)
      for (int j = 0; j < ramppi::kMaxControlDim; ++j) {
        if (j >= p.n_r) break;
        c += p.r[j] * u[j] * u[j];
      }
    return c;
  }
};
)

RAMPPI_PARAMS(QuadraticCost,
  RAMPPI_PARAM_LIST(target, n_target, 0, "state units", "target state (missing entries: 0)",
                    ramppi::any()),
  RAMPPI_PARAM_LIST(q, n_q, 0, "1/state unit^2", "state weights q_i >= 0 (missing entries: 0)",
                    ramppi::at_least(0.0)),
  RAMPPI_PARAM_LIST(r, n_r, 0, "1/control unit^2", "control weights r_j >= 0 (missing: 0)",
                    ramppi::at_least(0.0)));

RAMPPI_VALIDATE(QuadraticCost, p, ctx) {
  if (ctx.state_dim > 0 && p.n_target > ctx.state_dim)
    return "target has more entries than the state has components";
  if (ctx.state_dim > 0 && p.n_q > ctx.state_dim)
    return "q has more entries than the state has components";
  if (ctx.control_dim > 0 && p.n_r > ctx.control_dim)
    return "r has more entries than the control has components";
  return nullptr;
}

RAMPPI_COST_PLUGIN(QuadraticCost, "quadratic",
  "Quadratic cost sum_i q_i (x_i - target_i)^2 + sum_j r_j u_j^2 (control term only on running "
  "steps); list entries left out count as 0.");
