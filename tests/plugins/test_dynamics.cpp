// Dynamics plugins (dynamic_bicycle, unicycle, double_integrator) against independent
// references: the anchors' Euler-vs-converged numbers, closed-form solutions, convergence to
// a finely integrated solution, finite-difference smoothness, and finiteness at vx <= 0.
#include <doctest/doctest.h>

#include <ramppi/error.hpp>
#include <ramppi/plugin_host.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace {

ramppi::PluginHost& host() {
  static ramppi::PluginHost h;
  return h;
}

ramppi::PluginInstance dyn(const char* name, const std::string& toml = "") {
  return host().instantiate(name, ramppi::PluginKind::Dynamics, toml);
}

using State = std::array<float, 6>;

// The anchors' manoeuvre: from rest at (0, 0, 0) with vx = 1 m/s, throttle 0.6 and steering
// 0.3 sin(10 t) rad held over each 0.02 s step (t = k DT); returns the state after `steps`.
State anchor_run(const ramppi::PluginInstance& bike, int steps = 100, float vx0 = 1.f) {
  State x{0, 0, 0, vx0, 0, 0}, xn{};
  for (int k = 0; k < steps; ++k) {
    const float u[2] = {0.6f, 0.3f * std::sin(10.f * 0.02f * k)};
    bike.step(x.data(), u, 0.02f, xn.data());
    x = xn;
  }
  return x;
}

// Deterministic control sequences: 0 = the anchors' sine, 1 = uniform random (throttle in
// [0.2, 1], steering in +-0.47 rad, new values every step, like MPPI samples).
std::vector<State> trajectory(const ramppi::PluginInstance& bike, float vx0, int kind) {
  State x{0, 0, 0, vx0, 0, 0}, xn{};
  uint32_t seed = 12345;
  auto rnd = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) * (1.f / 16777216.f) * 2.f - 1.f;
  };
  std::vector<State> out;
  for (int k = 0; k < 100; ++k) {
    float u[2];
    if (kind == 0) {
      u[0] = 0.6f;
      u[1] = 0.3f * std::sin(10.f * 0.02f * k);
    } else {
      u[0] = 0.6f + 0.4f * rnd();
      u[1] = 0.47f * rnd();
    }
    bike.step(x.data(), u, 0.02f, xn.data());
    x = xn;
    out.push_back(x);
  }
  return out;
}

const ramppi::ParamSpec* spec(const ramppi::PluginInstance& inst, const char* name) {
  const auto& d = inst.descriptor();
  for (int i = 0; i < d.n_params; ++i)
    if (std::strcmp(d.params[i].name, name) == 0) return &d.params[i];
  return nullptr;
}
template <class T>
T field(const ramppi::PluginInstance& inst, const char* name) {
  const ramppi::ParamSpec* s = spec(inst, name);
  REQUIRE_MESSAGE(s != nullptr, name);
  T v;
  std::memcpy(&v, static_cast<const unsigned char*>(inst.params()) + s->offset, sizeof(T));
  return v;
}

bool finite(const float* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

}  // namespace

TEST_CASE("dynamic_bicycle: descriptor and the authors' parameter values as defaults") {
  auto bike = dyn("dynamic_bicycle");
  const auto& d = bike.descriptor();
  REQUIRE(d.dynamics != nullptr);
  CHECK(d.dynamics->state_dim == 6);
  CHECK(d.dynamics->control_dim == 2);
  CHECK(std::string(d.dynamics->state_names) == "X,Y,psi,vx,vy,omega");
  CHECK(std::string(d.dynamics->control_names) == "throttle,steer");
  const std::pair<const char*, float> expected[] = {
      {"lf", 0.04824f}, {"lr", 0.04176f}, {"m", 0.1667f}, {"iz", 4.17757e-4f}, {"g", 9.8f},
      {"tyre_b", 2.3f}, {"tyre_c", 1.6f}, {"tyre_d", 1.1f}, {"front_force_factor", 0.9f},
      {"rear_force_factor", 1.0f}, {"motor_gain", 6.17f}, {"motor_speed_scale", 15.2f},
      {"motor_offset", 0.333f}, {"kinematic_speed", 0.05f}};
  for (const auto& [name, value] : expected) {
    INFO(name);
    CHECK(field<float>(bike, name) == value);
  }
  CHECK(field<int>(bike, "integrator") == 2);  // "euler,midpoint,rk4": rk4
  CHECK(field<int>(bike, "substeps") == 4);
  for (int i = 0; i < d.n_params; ++i) {
    INFO(d.params[i].name);
    CHECK(std::strlen(d.params[i].doc) > 10);
  }
}

TEST_CASE("dynamic_bicycle: every parameter is settable from TOML") {
  auto bike = dyn("dynamic_bicycle",
                  "lf = 0.05\nlr = 0.04\nm = 0.2\niz = 5e-4\ng = 9.81\ntyre_b = 2.0\n"
                  "tyre_c = 1.5\ntyre_d = 1.0\nfront_force_factor = 1.0\nrear_force_factor = 1.15\n"
                  "motor_gain = 6.0\nmotor_speed_scale = 15.0\nmotor_offset = 0.3\n"
                  "kinematic_speed = 0.1\nkinematic_tau = 0.05\nintegrator = \"midpoint\"\n"
                  "substeps = 7");
  CHECK(field<float>(bike, "rear_force_factor") == 1.15f);
  CHECK(field<float>(bike, "kinematic_tau") == 0.05f);
  CHECK(field<int>(bike, "integrator") == 1);
  CHECK(field<int>(bike, "substeps") == 7);
  CHECK_THROWS_AS(dyn("dynamic_bicycle", "substeps = 0"), ramppi::ConfigError);
  CHECK_THROWS_AS(dyn("dynamic_bicycle", "integrator = \"rk5\""), ramppi::ConfigError);
  CHECK_THROWS_AS(dyn("dynamic_bicycle", "m = 0.0"), ramppi::ConfigError);
}

// The authors' platform, as measured for ramppi: "one Euler step per 0.02 s gave vy 0.97 m/s and yaw rate -0.11 rad/s after 2 s,
// where the converged solution (50 sub-steps) gives 0.69 m/s and 0.77 rad/s". The steering
// sine that reproduces both pairs is 0.3 sin(10 t) rad (found by a search over amplitude,
// frequency and phase; front_force_factor 0.9). Those "converged" 50 sub-steps are
// Euler sub-steps: rk4 x 50 gives vy 0.685, omega 0.785 (Euler x 50 is 0.017 rad/s off).
TEST_CASE("dynamic_bicycle: reproduces the anchors' Euler and 50-sub-step numbers") {
  const State e1 = anchor_run(dyn("dynamic_bicycle", "integrator = \"euler\"\nsubsteps = 1"));
  CHECK(std::fabs(e1[4] - 0.97f) < 0.01f);
  CHECK(std::fabs(e1[5] + 0.11f) < 0.01f);
  const State e50 = anchor_run(dyn("dynamic_bicycle", "integrator = \"euler\"\nsubsteps = 50"));
  CHECK(std::fabs(e50[4] - 0.69f) < 0.01f);
  CHECK(std::fabs(e50[5] - 0.77f) < 0.01f);
  const State r50 = anchor_run(dyn("dynamic_bicycle", "substeps = 50"));
  CHECK(std::fabs(r50[4] - 0.685f) < 2e-3f);
  CHECK(std::fabs(r50[5] - 0.785f) < 2e-3f);
  // vx is independent of steering: the motor ODE's closed form at t = 2 s.
  const double vss = 15.2 * (0.6 - 0.333), a = 6.17 / 15.2;
  CHECK(r50[3] == doctest::Approx(vss + (1.0 - vss) * std::exp(-a * 2.0)).epsilon(1e-5));
  // The front force factor is wired: the simulator's 1.0 gives a different car.
  const State f1 = anchor_run(dyn("dynamic_bicycle", "substeps = 50\nfront_force_factor = 1.0"));
  CHECK(std::fabs(f1[4] - 0.892f) < 2e-3f);
  CHECK(std::fabs(f1[5] + 0.496f) < 2e-3f);
}

// The default (rk4 x 4) against rk4 x 200 over 2 s, max over the trajectory. Measured:
// within 1.2e-3 rad/s in omega, 1e-4 m/s in velocity, 5e-5 m in position when starting at
// 0.1 m/s (stiff tyres at low speed), and at the float round-off floor (~2e-5) at speed.
TEST_CASE("dynamic_bicycle: default sub-steps are near converged at DT 0.02 s") {
  auto def = dyn("dynamic_bicycle");
  auto ref = dyn("dynamic_bicycle", "integrator = \"rk4\"\nsubsteps = 200");
  for (float vx0 : {0.1f, 1.f, 3.f})
    for (int kind : {0, 1}) {
      CAPTURE(vx0);
      CAPTURE(kind);
      const auto a = trajectory(def, vx0, kind), b = trajectory(ref, vx0, kind);
      float epos = 0, epsi = 0, ev = 0, eom = 0;
      for (size_t k = 0; k < a.size(); ++k) {
        epos = std::fmax(epos, std::hypot(a[k][0] - b[k][0], a[k][1] - b[k][1]));
        epsi = std::fmax(epsi, std::fabs(a[k][2] - b[k][2]));
        ev = std::fmax(ev, std::fmax(std::fabs(a[k][3] - b[k][3]), std::fabs(a[k][4] - b[k][4])));
        eom = std::fmax(eom, std::fabs(a[k][5] - b[k][5]));
      }
      CHECK(epos < 2e-4f);
      CHECK(epsi < 2e-4f);
      CHECK(ev < 5e-4f);
      CHECK(eom < 3e-3f);
    }
  // The authors' single Euler step is far from it (the anchors' point).
  auto euler = dyn("dynamic_bicycle", "integrator = \"euler\"\nsubsteps = 1");
  CHECK(std::fabs(trajectory(euler, 1.f, 0).back()[5] - trajectory(ref, 1.f, 0).back()[5]) > 0.5f);
}

// Steering 0 from vy = omega = 0: the slip angles are 0, the car runs straight along its
// heading and vx follows dvx/dt = km (th - vx / vm - c0), whose solution is
// vx(t) = v* + (vx0 - v*) e^{-a t}, s(t) = v* t + (vx0 - v*)(1 - e^{-a t}) / a, a = km / vm,
// v* = vm (th - c0). Throttle 0.2 drives vx through 0 (the kinematic fallback) to reverse.
TEST_CASE("dynamic_bicycle: straight line at zero steering matches the closed form") {
  auto bike = dyn("dynamic_bicycle");
  for (float th : {0.9f, 0.6f, 0.2f}) {
    CAPTURE(th);
    const float psi0 = 0.7f, vx0 = 1.f;
    State x{0.3f, -0.2f, psi0, vx0, 0, 0}, xn{};
    const float u[2] = {th, 0.f};
    for (int k = 0; k < 150; ++k) {
      bike.step(x.data(), u, 0.02f, xn.data());
      x = xn;
    }
    const double t = 3.0, a = 6.17 / 15.2, vs = 15.2 * (th - 0.333);
    const double vx = vs + (vx0 - vs) * std::exp(-a * t);
    const double s = vs * t + (vx0 - vs) * (1 - std::exp(-a * t)) / a;
    CHECK(x[3] == doctest::Approx(vx).epsilon(1e-5).scale(1));
    CHECK(std::fabs(x[0] - (0.3 + s * std::cos(psi0))) < 2e-4);
    CHECK(std::fabs(x[1] - (-0.2 + s * std::sin(psi0))) < 2e-4);
    CHECK(std::fabs(x[2] - psi0) < 1e-6f);
    CHECK(std::fabs(x[4]) < 1e-6f);
    CHECK(std::fabs(x[5]) < 1e-6f);
  }
}

TEST_CASE("dynamic_bicycle: finite for vx = 0, negative vx and extreme inputs") {
  const char* configs[] = {"", "integrator = \"euler\"\nsubsteps = 1",
                           "integrator = \"midpoint\"\nsubsteps = 1", "substeps = 1"};
  const float vxs[] = {0.f, -0.f, 1e-30f, -1e-30f, 0.0499f, 0.05f, 0.0501f, -1.f, -20.f, 30.f};
  const float steers[] = {0.f, 0.47f, -1.5707964f, 1.5707964f, 3.f, -100.f};
  const float dts[] = {0.02f, 0.1f, 1.f};
  for (const char* c : configs) {
    auto bike = dyn("dynamic_bicycle", c);
    for (float vx : vxs)
      for (float st : steers)
        for (float dt : dts)
          for (float th : {-1.f, 1.f, 10.f}) {
            const State x{1.f, 2.f, 3.f, vx, 0.5f, -4.f};
            const float u[2] = {th, st};
            State xn{};
            bike.step(x.data(), u, dt, xn.data());
            INFO(c << " vx " << vx << " steer " << st << " dt " << dt << " th " << th);
            CHECK(finite(xn.data(), 6));
          }
    // A long drive from standstill with random controls, through reverse and back.
    State x{0, 0, 0, 0, 0, 0}, xn{};
    uint32_t seed = 7;
    bool ok = true;
    for (int k = 0; k < 2000; ++k) {
      seed = seed * 1664525u + 1013904223u;
      const float r1 = (seed >> 8) * (1.f / 16777216.f);
      seed = seed * 1664525u + 1013904223u;
      const float r2 = (seed >> 8) * (1.f / 16777216.f);
      const float u[2] = {2.f * r1 - 1.f, 0.94f * r2 - 0.47f};
      bike.step(x.data(), u, 0.02f, xn.data());
      x = xn;
      ok = ok && finite(x.data(), 6) && std::fabs(x[4]) < 50.f && std::fabs(x[5]) < 500.f;
    }
    INFO(c);
    CHECK(ok);
  }
}

// Below kinematic_speed vy and omega relax to the kinematic bicycle: omega = vx tan(delta) / L,
// vy = lr omega; and the step is continuous across the switch at vx = 0.05 m/s.
TEST_CASE("dynamic_bicycle: kinematic fallback at low speed") {
  auto bike = dyn("dynamic_bicycle");
  const float L = 0.09f, lr = 0.04176f, delta = 0.3f, vx = 0.04f;
  // throttle 0.333 + vx / 15.2 holds vx constant.
  const float u[2] = {0.333f + vx / 15.2f, delta};
  State x{0, 0, 0, vx, 0, 0}, xn{};
  for (int k = 0; k < 50; ++k) {  // 1 s = 50 time constants
    bike.step(x.data(), u, 0.02f, xn.data());
    x = xn;
  }
  const float om = vx * std::tan(delta) / L;
  CHECK(x[3] == doctest::Approx(vx).epsilon(1e-4));
  CHECK(x[5] == doctest::Approx(om).epsilon(1e-3));
  CHECK(x[4] == doctest::Approx(lr * om).epsilon(1e-3));
  // Stable for any step length (the relaxation time is raised to dt / substeps): 200 Euler
  // steps of 0.5 s stay at the kinematic values instead of growing like (1 - 0.5 / tau)^k.
  for (const char* c : {"integrator = \"euler\"\nsubsteps = 1", "substeps = 1",
                        "integrator = \"midpoint\"\nsubsteps = 1"}) {
    INFO(c);
    auto coarse = dyn("dynamic_bicycle", c);
    State y{0, 0, 0, vx, 0.3f, -2.f};
    for (int k = 0; k < 200; ++k) {
      coarse.step(y.data(), u, 0.5f, xn.data());
      y = xn;
    }
    REQUIRE(finite(y.data(), 6));
    CHECK(y[5] == doctest::Approx(om).epsilon(1e-3));
    CHECK(y[4] == doctest::Approx(lr * om).epsilon(1e-3));
  }
  // Continuity across the switch, from the kinematic steady state.
  State lo{0, 0, 0, 0.05f - 1e-5f, 0, 0}, hi = lo, nlo{}, nhi{};
  hi[3] = 0.05f + 1e-5f;
  for (State* s : {&lo, &hi}) {
    (*s)[5] = (*s)[3] * std::tan(delta) / L;
    (*s)[4] = lr * (*s)[5];
  }
  const float u2[2] = {0.6f, delta};
  bike.step(lo.data(), u2, 0.02f, nlo.data());
  bike.step(hi.data(), u2, 0.02f, nhi.data());
  for (int i = 0; i < 6; ++i) {
    CAPTURE(i);
    CHECK(std::fabs(nlo[i] - nhi[i]) < 1e-3f);
  }
}

// Smoothness in the dynamic regime: central differences with h and h / 2 agree (the step is
// differentiable there), and a small input change gives a proportionally small output change.
TEST_CASE("dynamic_bicycle: finite differences are consistent") {
  auto bike = dyn("dynamic_bicycle");
  const float x0[6] = {0.5f, -0.3f, 0.4f, 2.f, 0.1f, 0.5f};
  const float u0[2] = {0.7f, 0.1f};
  auto f = [&](int j, float d, float* out) {
    float x[6], u[2];
    std::memcpy(x, x0, sizeof x);
    std::memcpy(u, u0, sizeof u);
    if (j < 6) x[j] += d; else u[j - 6] += d;
    bike.step(x, u, 0.02f, out);
  };
  for (int j = 0; j < 8; ++j) {
    CAPTURE(j);
    float p1[6], m1[6], p2[6], m2[6];
    const float h = 2e-3f;
    f(j, h, p1); f(j, -h, m1); f(j, h / 2, p2); f(j, -h / 2, m2);
    for (int i = 0; i < 6; ++i) {
      CAPTURE(i);
      const float d1 = (p1[i] - m1[i]) / (2 * h), d2 = (p2[i] - m2[i]) / h;
      CHECK(std::fabs(d1 - d2) < 2e-2f + 1e-2f * std::fabs(d1));
      CHECK(std::fabs(d1) < 100.f);
    }
  }
}

// Constant (v, omega) from (x0, y0, theta0): a circle of radius R = v / omega about
// c = (x0 - R sin theta0, y0 + R cos theta0); position c + R (sin theta, -cos theta).
TEST_CASE("unicycle: circle closed form, straight line and integrators") {
  auto exact = dyn("unicycle");
  const auto& d = exact.descriptor();
  CHECK(d.dynamics->state_dim == 3);
  CHECK(d.dynamics->control_dim == 2);
  CHECK(std::string(d.dynamics->state_names) == "x,y,theta");
  CHECK(std::string(d.dynamics->control_names) == "v,omega");
  const float v = 1.5f, w = 0.8f, th0 = 0.3f, dt = 0.02f;
  const int n = 200;
  auto run = [&](const ramppi::PluginInstance& p, float vv, float ww) {
    std::array<float, 3> x{1.f, -2.f, th0}, xn{};
    const float u[2] = {vv, ww};
    for (int k = 0; k < n; ++k) {
      p.step(x.data(), u, dt, xn.data());
      x = xn;
    }
    return x;
  };
  const double R = v / w, t = n * dt, th = th0 + w * t;
  const double cx = 1.0 - R * std::sin(th0), cy = -2.0 + R * std::cos(th0);
  const double ex = cx + R * std::sin(th), ey = cy - R * std::cos(th);
  auto circle_err = [&](const std::array<float, 3>& x) { return std::hypot(x[0] - ex, x[1] - ey); };
  const auto xe = run(exact, v, w);
  CHECK(circle_err(xe) < 1e-4);
  CHECK(xe[2] == doctest::Approx(th).epsilon(1e-5));
  const auto xr = run(dyn("unicycle", "integrator = \"rk4\""), v, w);
  CHECK(circle_err(xr) < 1e-4);
  const auto xm = run(dyn("unicycle", "integrator = \"midpoint\"\nsubsteps = 4"), v, w);
  CHECK(circle_err(xm) < 1e-3);
  const double ee = circle_err(run(dyn("unicycle", "integrator = \"euler\""), v, w));
  CHECK(ee > 1e-3);  // first order: visibly off, but close
  CHECK(ee < 0.1);
  // omega = 0: a straight line; omega -> 0 is continuous with it.
  const auto xs = run(exact, v, 0.f);
  CHECK(std::fabs(xs[0] - (1.0 + v * t * std::cos(th0))) < 1e-4);
  CHECK(std::fabs(xs[1] - (-2.0 + v * t * std::sin(th0))) < 1e-4);
  const auto xt = run(exact, v, 1e-7f);
  CHECK(std::hypot(xt[0] - xs[0], xt[1] - xs[1]) < 1e-4);
  CHECK_THROWS_AS(dyn("unicycle", "integrator = \"rk45\""), ramppi::ConfigError);
}

// p' = p + v dt + a dt^2 / 2, v' = v + a dt is exact for a constant acceleration (drag 0):
// after n steps p = p0 + v0 t + a t^2 / 2.
TEST_CASE("double_integrator: exact discretisation for constant acceleration") {
  auto di = dyn("double_integrator");
  std::array<float, 4> x{1.f, 2.f, 0.5f, -1.f}, xn{};
  const float u[2] = {0.3f, -0.7f};
  const int n = 100;
  const float dt = 0.05f;
  for (int k = 0; k < n; ++k) {
    di.step(x.data(), u, dt, xn.data());
    x = xn;
  }
  const double t = n * dt;
  CHECK(x[0] == doctest::Approx(1.0 + 0.5 * t + 0.5 * 0.3 * t * t).epsilon(1e-5));
  CHECK(x[1] == doctest::Approx(2.0 - 1.0 * t - 0.5 * 0.7 * t * t).epsilon(1e-5));
  CHECK(x[2] == doctest::Approx(0.5 + 0.3 * t).epsilon(1e-5));
  CHECK(x[3] == doctest::Approx(-1.0 - 0.7 * t).epsilon(1e-5));
  // One step of any length is exact, too.
  std::array<float, 4> y{0, 0, 1, 0};
  di.step(y.data(), u, 2.f, xn.data());
  CHECK(xn[0] == doctest::Approx(2.0 + 0.5 * 0.3 * 4.0));
  CHECK(xn[2] == doctest::Approx(1.0 + 0.6));
}
