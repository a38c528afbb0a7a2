// Unicycle / differential drive: state (x, y, theta), control (v, omega):
//   dx/dt = v cos theta,   dy/dt = v sin theta,   dtheta/dt = omega   (the paper's F in (1)).
// `exact` integrates a constant control exactly (an arc of the circle of radius v / omega):
//   theta' = theta + omega dt,
//   (x', y') = (x, y) + v dt sinc(omega dt / 2) (cos, sin)(theta + omega dt / 2)
// with sinc(a) = sin(a) / a, continuous through omega = 0 (a straight line). `euler`, `midpoint`
// and `rk4` use `substeps` sub-steps instead (MPPI-Generic's diff-drive benchmark uses euler).
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(Unicycle,
struct Unicycle {
  static constexpr int kStateDim = 3;
  static constexpr int kControlDim = 2;
  struct Params {
    int integrator = 0;  // "exact" (choices: exact, then ramppi::Integrator + 1)
    int substeps = 1;
  };
  struct Deriv {
    RAMPPI_HD void operator()(const float* s, const float* u, float* d) const {
      d[0] = u[0] * cosf(s[2]);
      d[1] = u[0] * sinf(s[2]);
      d[2] = u[1];
    }
  };
  RAMPPI_HD static void step(const Params& p, const float* x, const float* u, float dt,
                             float* xn) {
    if (p.integrator > 0) {
      ramppi::integrate<3>(p.integrator - 1, p.substeps, dt, x, u, xn, Deriv{});
      return;
    }
    const float a = 0.5f * u[1] * dt;
    const float sinc = ramppi::choose(fabsf(a) < 1e-3f, 1.f - a * a / 6.f, sinf(a) / a);
    const float chord = u[0] * dt * sinc;
    const float mid = x[2] + a;
    xn[0] = x[0] + chord * cosf(mid);
    xn[1] = x[1] + chord * sinf(mid);
    xn[2] = x[2] + u[1] * dt;
  }
};
)

RAMPPI_PARAMS(Unicycle,
  RAMPPI_PARAM_ENUM(integrator, "exact,euler,midpoint,rk4",
                    "exact arc for a constant control over the step, or a numerical method"),
  RAMPPI_PARAM(substeps, "1",
               "sub-steps per step of euler / midpoint / rk4, 1..1000 (exact: unused)",
               ramppi::closed(1, 1000)));

RAMPPI_DYNAMICS_PLUGIN(Unicycle, "unicycle", "x,y,theta", "v,omega",
  "Unicycle / differential drive x' = v cos theta, y' = v sin theta, theta' = omega; exact "
  "arc integration under zero-order hold (default) or euler / midpoint / rk4 with sub-steps.");
