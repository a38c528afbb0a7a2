// The authors' dynamic bicycle with a simplified Pacejka tyre (the paper's F in (1), the
// car of its Section V). State (X, Y, psi, vx, vy, omega), control (throttle, delta):
//   f(a) = D sin(C atan(B a)),   L = lf + lr
//   a_f = delta - atan((omega lf + vy) / vx),   a_r = atan((omega lr - vy) / vx)
//   Ffy = kf f(a_f) m g lr / L,   Fry = kr f(a_r) m g lf / L
//   dX = vx cos psi - vy sin psi,   dY = vx sin psi + vy cos psi,   dpsi = omega
//   dvx = km (throttle - vx / vm - c0)                       (fitted motor model)
//   dvy = (Fry + Ffy cos delta) / m - vx omega,   domega = (Ffy lf cos delta - Fry lr) / Iz
// Below vx = v_kin the slip angles are undefined (they divide by vx): vy and omega then relax
// with time constant tau' = max(tau, dt / substeps) to the kinematic bicycle's values
// vy = vx lr tan(delta) / L, omega = vx tan(delta) / L (the low-speed limit of the tyre model,
// a_f = a_r = 0), so the fallback is stable for every integrator and step and never NaN.
// vx itself follows the motor model in both regimes, so the regime cannot chatter.
// Integrated with `substeps` sub-steps of euler / midpoint / rk4 per controller step. Over
// 2 s at DT 0.02 s against rk4 x 200 (max error in omega): the authors' euler x 1 0.9 rad/s,
// rk4 x 1 5e-4 at speed but 0.4 when starting from 0.1 m/s (stiff tyres), rk4 x 4 1.2e-3.
// The authors' figures (one Euler step per 0.02 s: vy 0.97 m/s, yaw rate -0.11 rad/s after 2 s;
// converged: 0.69 m/s, 0.77 rad/s) are reproduced with throttle 0.6 and steering 0.3 sin(10 t)
// from 1 m/s (tests/plugins/test_dynamics.cpp).
#include <ramppi/plugin.hpp>

// clang-format off
RAMPPI_DEVICE_CODE(DynamicBicycle,
struct DynamicBicycle {
  static constexpr int kStateDim = 6;
  static constexpr int kControlDim = 2;
  struct Params {
    float lf = 0.04824f;
    float lr = 0.04176f;
    float m = 0.1667f;
    float iz = 4.17757e-4f;
    float g = 9.8f;
    float tyre_b = 2.3f;
    float tyre_c = 1.6f;
    float tyre_d = 1.1f;
    float front_force_factor = 0.9f;
    float rear_force_factor = 1.0f;
    float motor_gain = 6.17f;
    float motor_speed_scale = 15.2f;
    float motor_offset = 0.333f;
    float kinematic_speed = 0.05f;
    float kinematic_tau = 0.02f;
    int integrator = ramppi::kRk4;
    int substeps = 4;
  };
  RAMPPI_HD static float tyre(const Params& p, float a) {
    // sin(C t) as sin_pi((C / pi) t): no range reduction (hd.hpp)
    return p.tyre_d * ramppi::sin_pi(p.tyre_c * ramppi::kInvPi * atanf(p.tyre_b * a));
  }
  // cd, tan_d: cos and the guarded tan of the steering angle u[1], constant over a step
  // (computed once per step in step(), not once per derivative evaluation).
  RAMPPI_HD static void deriv(const Params& p, float tau, float tan_d, float cd, const float* s,
                              const float* u, float* d) {
    const float psi = s[2], vx = s[3], vy = s[4], om = s[5], delta = u[1];
    float cp, sp;
    ramppi::sincos_pi(psi * ramppi::kInvPi, &sp, &cp);  // one exact reduction for both (hd.hpp)
    const float len = p.lf + p.lr;
    d[0] = vx * cp - vy * sp;
    d[1] = vx * sp + vy * cp;
    d[2] = om;
    d[3] = p.motor_gain * (u[0] - vx / p.motor_speed_scale - p.motor_offset);
    // Each regime is computed where some rollout is in it (any_true: for one rollout, whether
    // it is; in SIMD lanes, whether any lane is) and chosen per rollout: the values of an
    // if/else, in a form that also runs in lanes; an unused regime's values may be inf or NaN.
    const auto tyre_model = vx >= p.kinematic_speed;
    float tyre_dvy = 0.f, tyre_dom = 0.f, kin_dvy = 0.f, kin_dom = 0.f;
    if (ramppi::any_true(tyre_model)) {
      const float af = delta - atanf((om * p.lf + vy) / vx);
      const float ar = atanf((om * p.lr - vy) / vx);
      const float ffy = p.front_force_factor * tyre(p, af) * p.m * p.g * p.lr / len;
      const float fry = p.rear_force_factor * tyre(p, ar) * p.m * p.g * p.lf / len;
      tyre_dvy = (fry + ffy * cd) / p.m - vx * om;
      tyre_dom = (ffy * p.lf * cd - fry * p.lr) / p.iz;
    }
    if (ramppi::any_true(!tyre_model)) {
      const float om_kin = vx * tan_d / len;
      kin_dvy = (om_kin * p.lr - vy) / tau;
      kin_dom = (om_kin - om) / tau;
    }
    d[4] = ramppi::choose(tyre_model, tyre_dvy, kin_dvy);
    d[5] = ramppi::choose(tyre_model, tyre_dom, kin_dom);
  }
  struct Deriv {
    const Params& p;
    float tau, tan_d, cd;
    RAMPPI_HD void operator()(const float* s, const float* u, float* d) const {
      DynamicBicycle::deriv(p, tau, tan_d, cd, s, u, d);
    }
  };
  RAMPPI_HD static void step(const Params& p, const float* x, const float* u, float dt,
                             float* xn) {
    const int n = p.substeps < 1 ? 1 : p.substeps;
    float sd, cd;
    ramppi::sincos_pi(u[1] * ramppi::kInvPi, &sd, &cd);
    const float c = ramppi::choose(cd >= 0.f, fmaxf(cd, 1e-2f), fminf(cd, -1e-2f));  // tan finite
    const Deriv f{p, fmaxf(p.kinematic_tau, dt / n), sd / c, cd};
    ramppi::integrate<6>(p.integrator, n, dt, x, u, xn, f);
  }
};
)
// clang-format on

RAMPPI_PARAMS(DynamicBicycle,
  RAMPPI_PARAM(lf, "m", "CoM to front axle (authors' car 0.04824)", ramppi::greater_than(0.0)),
  RAMPPI_PARAM(lr, "m", "CoM to rear axle (authors' car 0.04176)", ramppi::greater_than(0.0)),
  RAMPPI_PARAM(m, "kg", "mass (authors' car 0.1667)", ramppi::greater_than(0.0)),
  RAMPPI_PARAM(iz, "kg m^2", "yaw moment of inertia (authors' car 4.17757e-4)",
               ramppi::greater_than(0.0)),
  RAMPPI_PARAM(g, "m/s^2", "gravity, for the tyre normal loads", ramppi::greater_than(0.0)),
  RAMPPI_PARAM(tyre_b, "1", "Pacejka stiffness factor B in D sin(C atan(B a)), > 0",
               ramppi::greater_than(0.0)),
  RAMPPI_PARAM(tyre_c, "1", "Pacejka shape factor C, > 0", ramppi::greater_than(0.0)),
  RAMPPI_PARAM(tyre_d, "1", "Pacejka peak factor D (friction coefficient), >= 0",
               ramppi::at_least(0.0)),
  RAMPPI_PARAM(front_force_factor, "1",
               "scale of the front lateral force: 0.9 in the authors' controller, 1.0 in their "
               "simulator", ramppi::at_least(0.0)),
  RAMPPI_PARAM(rear_force_factor, "1",
               "scale of the rear lateral force: 1.0 in the controller, 1.15 in their simulator",
               ramppi::at_least(0.0)),
  RAMPPI_PARAM(motor_gain, "1/s", "km in dvx = km (throttle - vx / vm - c0), fit 6.17",
               ramppi::at_least(0.0)),
  RAMPPI_PARAM(motor_speed_scale, "m/s", "vm in the motor model, fit 15.2",
               ramppi::greater_than(0.0)),
  RAMPPI_PARAM(motor_offset, "1", "c0 in the motor model (throttle that holds vx = 0), fit 0.333",
               ramppi::any()),
  RAMPPI_PARAM(kinematic_speed, "m/s",
               "below this vx the kinematic bicycle replaces the tyre model (authors: 0.05)",
               ramppi::greater_than(0.0)),
  RAMPPI_PARAM(kinematic_tau, "s",
               "time constant of vy, omega towards the kinematic values below kinematic_speed "
               "(raised to dt / substeps when larger)", ramppi::greater_than(0.0)),
  RAMPPI_PARAM_ENUM(integrator, RAMPPI_INTEGRATOR_CHOICES,
                    "integration method (authors: euler with 1 substep, far from converged)"),
  RAMPPI_PARAM(substeps, "1",
               "sub-steps per step, 1..1000; rk4 x 4 at dt 0.02 s: within 1.2e-3 rad/s, 1e-4 m/s "
               "of rk4 x 200 over 2 s from vx 0.1 m/s (float round-off, 2e-5, above 0.5 m/s)",
               ramppi::closed(1, 1000)));

RAMPPI_DYNAMICS_PLUGIN(DynamicBicycle, "dynamic_bicycle", "X,Y,psi,vx,vy,omega", "throttle,steer",
  "Dynamic bicycle with simplified Pacejka tyres D sin(C atan(B a)) and a fitted motor model "
  "dvx = km (throttle - vx / vm - c0), the authors' 1/28-scale car; kinematic-bicycle fallback "
  "below kinematic_speed; euler / midpoint / rk4 with sub-steps (default rk4 x 4).");
