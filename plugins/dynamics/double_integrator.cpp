// A point mass in the plane driven by acceleration: the small linear model for tests and
// examples. State (x, y, vx, vy), control (ax, ay); exact zero-order-hold discretisation:
//   p' = p + v dt + a dt^2 / 2,   v' = v + a dt   (optionally with linear drag).
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(DoubleIntegrator,
struct DoubleIntegrator {
  static constexpr int kStateDim = 4;
  static constexpr int kControlDim = 2;
  struct Params {
    float drag = 0.f;  // linear drag coefficient, 1/s
  };
  RAMPPI_HD static void step(const Params& p, const float* x, const float* u, float dt,
                             float* xn) {
    const float ax = u[0] - p.drag * x[2];
    const float ay = u[1] - p.drag * x[3];
    xn[0] = x[0] + x[2] * dt + 0.5f * ax * dt * dt;
    xn[1] = x[1] + x[3] * dt + 0.5f * ay * dt * dt;
    xn[2] = x[2] + ax * dt;
    xn[3] = x[3] + ay * dt;
  }
};
)

RAMPPI_PARAMS(DoubleIntegrator,
  RAMPPI_PARAM(drag, "1/s", "linear drag on the velocity", ramppi::at_least(0.0)));

RAMPPI_DYNAMICS_PLUGIN(DoubleIntegrator, "double_integrator", "x,y,vx,vy", "ax,ay",
  "Planar point mass, exact discretisation of p'' = a - drag v under zero-order hold.");
