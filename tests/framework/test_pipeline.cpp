// Algorithm 1 on the CPU backend, checked against independent references.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <numeric>

#include "ramppi/controller.hpp"

using ramppi::Controller;

namespace {

// A planar double integrator with quadratic costs: the LQR problem.
std::string lq_config(int samples, float lambda, const std::string& extra = "", float std_dev = 0.5f) {
  return fmt::format(R"(
[dynamics]
plugin = "double_integrator"
[controller]
samples = {}
horizon = 20
dt_s = 0.1
lambda = {}
eta = 0.0
seed = 3
shift = false
control_std = [{}, {}]
u_min = [-10.0, -10.0]
u_max = [10.0, 10.0]
threads = 2
{}
[[cost]]
plugin = "quadratic"
q = [1.0, 1.0, 0.1, 0.1]
r = [0.1, 0.1]
[[terminal_cost]]
plugin = "quadratic"
q = [10.0, 10.0, 1.0, 1.0]
)",
                     samples, lambda, std_dev, std_dev, extra);
}

// Finite-horizon LQR by the backward Riccati recursion, J = sum x'Qx + u'Ru + x_K' Qf x_K.
Eigen::Vector2d lqr_first_control(const Eigen::Vector4d& x0, double dt, int K) {
  Eigen::Matrix4d A = Eigen::Matrix4d::Identity();
  A(0, 2) = A(1, 3) = dt;
  Eigen::Matrix<double, 4, 2> B = Eigen::Matrix<double, 4, 2>::Zero();
  B(0, 0) = B(1, 1) = 0.5 * dt * dt;
  B(2, 0) = B(3, 1) = dt;
  const Eigen::Matrix4d Q = Eigen::Vector4d(1, 1, 0.1, 0.1).asDiagonal();
  const Eigen::Matrix2d R = Eigen::Vector2d(0.1, 0.1).asDiagonal();
  Eigen::Matrix4d P = Eigen::Vector4d(10, 10, 1, 1).asDiagonal();
  Eigen::Matrix<double, 2, 4> Kg;
  for (int k = K - 1; k >= 0; --k) {
    Kg = (R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);
    P = Q + A.transpose() * P * (A - B * Kg);
  }
  return -Kg * x0;
}

}  // namespace

TEST_CASE("MPPI on a linear system with quadratic cost approaches the LQR control") {
  // For a quadratic cost and Gaussian sampling, the MPPI update's fixed point (same x0,
  // no shift) is the minimiser of J, i.e. the LQR sequence: the posterior mean of
  // N(V, Sigma) exp(-J / lambda) equals V only at V = argmin J. Directions of low curvature
  // h contract by 1 / (1 + h sigma^2 / lambda) per iteration, hence 300 iterations at a
  // small lambda. Tolerance: 0.05 absolute on a first control of magnitude ~2.7 (2 %),
  // the Monte-Carlo error of M = 4096 samples left after convergence.
  Controller c = Controller::from_toml(lq_config(4096, 0.05f, "", 0.1f));
  const std::vector<float> x0 = {1.0f, -0.5f, 0.0f, 0.2f};
  std::vector<float> u;
  for (int it = 0; it < 300; ++it) u = c.compute(x0);
  const Eigen::Vector2d ref = lqr_first_control(Eigen::Vector4d(1.0, -0.5, 0.0, 0.2), 0.1, 20);
  CAPTURE(ref.transpose());
  CAPTURE(u[0]);
  CAPTURE(u[1]);
  CHECK(std::abs(u[0] - ref[0]) < 0.05);
  CHECK(std::abs(u[1] - ref[1]) < 0.05);
}

TEST_CASE("weights: beta = min, normalised, softmax of the costs") {
  Controller c = Controller::from_toml(lq_config(256, 0.5f));
  c.compute(std::vector<float>{1, 0, 0, 0});
  const auto& d = c.diagnostics();
  const float beta = *std::min_element(d.total_cost.begin(), d.total_cost.end());
  CHECK(d.min_cost == beta);
  const double sum = std::accumulate(d.weights.begin(), d.weights.end(), 0.0);
  CHECK(sum == doctest::Approx(1.0).epsilon(1e-5));
  double z = 0;
  for (float s : d.total_cost) z += std::exp(-(s - beta) / 0.5);
  for (size_t m = 0; m < d.weights.size(); m += 17)
    CHECK(d.weights[m] == doctest::Approx(std::exp(-(d.total_cost[m] - beta) / 0.5) / z).epsilon(1e-4));
  const size_t best = std::min_element(d.total_cost.begin(), d.total_cost.end()) - d.total_cost.begin();
  CHECK(*std::max_element(d.weights.begin(), d.weights.end()) == d.weights[best]);
  // V+ is the weighted average of the sampled sequences.
  const int K = 20, nu = 2;
  for (int i = 0; i < K * nu; i += 7) {
    double v = 0;
    for (size_t m = 0; m < d.weights.size(); ++m) v += d.weights[m] * d.controls[m * K * nu + i];
    CHECK(d.mean_sequence[i] == doctest::Approx(v).epsilon(1e-4));
  }
}

TEST_CASE("lambda limits: large lambda averages uniformly, small lambda picks the best sample") {
  Controller hot = Controller::from_toml(lq_config(256, 1e6f));
  hot.compute(std::vector<float>{1, 0, 0, 0});
  for (float w : hot.diagnostics().weights) CHECK(w == doctest::Approx(1.0 / 256).epsilon(1e-3));
  Controller cold = Controller::from_toml(lq_config(256, 1e-6f));
  cold.compute(std::vector<float>{1, 0, 0, 0});
  const auto& d = cold.diagnostics();
  CHECK(*std::max_element(d.weights.begin(), d.weights.end()) == doctest::Approx(1.0));
}

TEST_CASE("the eta fraction samples around zero, the rest around the mean sequence") {
  // u_init = 0.8 with tiny exploration noise: the first ceil((1 - eta) M) = 6 samples stay
  // near 0.8, the last 2 near 0 (Algorithm 1 lines 6-9).
  std::string cfg = lq_config(8, 1.0f, "u_init = [0.8, -0.8]", 0.001f);
  cfg.replace(cfg.find("eta = 0.0"), 9, "eta = 0.25");
  Controller c = Controller::from_toml(cfg);
  c.compute(std::vector<float>{0, 0, 0, 0});
  const auto& U = c.diagnostics().controls;
  const int K = 20, nu = 2;
  for (int m = 0; m < 8; ++m)
    for (int k = 0; k < K; ++k) {
      const float expect0 = m < 6 ? 0.8f : 0.f;
      CHECK(U[(m * K + k) * nu] == doctest::Approx(expect0).epsilon(0.01).scale(1.0));
      CHECK(U[(m * K + k) * nu + 1] == doctest::Approx(-expect0).epsilon(0.01).scale(1.0));
    }
}

TEST_CASE("control limits clamp every sample and the control") {
  std::string cfg = lq_config(512, 0.5f);
  cfg.replace(cfg.find("u_min = [-10.0, -10.0]"), 22, "u_min = [-0.1, -0.2]");
  cfg.replace(cfg.find("u_max = [10.0, 10.0]"), 20, "u_max = [0.1, 0.3]");
  Controller c = Controller::from_toml(cfg);
  auto u = c.compute(std::vector<float>{5, -5, 0, 0});
  const auto& U = c.diagnostics().controls;
  int at_limit = 0;
  for (size_t i = 0; i < U.size(); i += 2) {
    CHECK(U[i] >= -0.1f);
    CHECK(U[i] <= 0.1f);
    CHECK(U[i + 1] >= -0.2f);
    CHECK(U[i + 1] <= 0.3f);
    at_limit += U[i] == -0.1f || U[i] == 0.1f;
  }
  CHECK(at_limit > 0);  // std 0.5 >> limits: many samples saturate
  CHECK(u[0] >= -0.1f);
  CHECK(u[0] <= 0.1f);
}

namespace {
// Risk rollouts with closed-form costs: the double integrator at rest, the fixture noise
// moves rollout n to x = floor(n / divisor) at step 0, l(x) = x^2, K = 3, so
// L_n = l(x~_0) + l(x~_1) + l(x~_2) = 0 + 2 floor(n / divisor)^2.
std::string risk_config(int N, int divisor, float alpha, float B, float bound, float A) {
  return fmt::format(R"(
plugin_path = ["{}"]
[dynamics]
plugin = "double_integrator"
[controller]
samples = 3
rollouts = {}
horizon = 3
dt_s = 0.1
control_std = [1e-6, 1e-6]
u_min = [-1e-6, -1e-6]
u_max = [1e-6, 1e-6]
[controller.risk]
plugin = "cvar"
alpha = {}
variance_scale = {}
bound = {}
penalty = {}
[[cost]]
plugin = "quadratic"
q = [1.0, 0.0, 0.0, 0.0]
[disturbance]
plugin = "rollout_index"
divisor = {}
)",
                     RAMPPI_FIXTURE_DIR, N, alpha, B, bound, A, divisor);
}
float rho_of(const std::string& cfg) {
  Controller c = Controller::from_toml(cfg);
  c.compute(std::vector<float>{0, 0, 0, 0});
  const auto& d = c.diagnostics();
  for (float r : d.risk) CHECK(r == d.risk[0]);  // every sample sees the same rollouts
  return d.risk[0];
}
}  // namespace

TEST_CASE("the risk stage on hand-computed cases") {
  // N = 4: L = {0, 2, 8, 18}; alpha = 0.5 -> top 2 -> (8 + 18) / 2 = 13.
  CHECK(rho_of(risk_config(4, 1, 0.5f, 1.f, 100.f, 10.f)) == doctest::Approx(13.0));
  // B = 2 about the mean 7: L_a = {-7, -3, 9, 29} -> (9 + 29) / 2 = 19.
  CHECK(rho_of(risk_config(4, 1, 0.5f, 2.f, 100.f, 10.f)) == doctest::Approx(19.0));
  // B = 0: every L_a is the mean, CVaR = mean = 7.
  CHECK(rho_of(risk_config(4, 1, 0.5f, 0.f, 100.f, 10.f)) == doctest::Approx(7.0));
  // alpha = 0.75 -> ceil(0.25 * 4) = 1 value: the max 18.
  CHECK(rho_of(risk_config(4, 1, 0.75f, 1.f, 100.f, 10.f)) == doctest::Approx(18.0));
  // Ties: divisor 2, N = 5 -> floor(n/2) = {0, 0, 1, 1, 2} -> L = {0, 0, 2, 2, 8}.
  // alpha = 0.6 -> ceil(2) = 2 -> (8 + 2) / 2 = 5; alpha = 0.4 -> 3 -> (8 + 2 + 2) / 3 = 4.
  CHECK(rho_of(risk_config(5, 2, 0.6f, 1.f, 100.f, 10.f)) == doctest::Approx(5.0));
  CHECK(rho_of(risk_config(5, 2, 0.4f, 1.f, 100.f, 10.f)) == doctest::Approx(4.0));
}

TEST_CASE("the penalty A rho applies exactly when rho > C_u") {
  for (float bound : {12.9f, 13.0f, 13.1f}) {
    Controller c = Controller::from_toml(risk_config(4, 1, 0.5f, 1.f, bound, 10.f));
    c.compute(std::vector<float>{0, 0, 0, 0});
    const auto& d = c.diagnostics();
    for (size_t m = 0; m < d.cost.size(); ++m) {
      const float expect = 13.0f > bound ? d.cost[m] + 10.f * 13.f : d.cost[m];
      CHECK(d.total_cost[m] == doctest::Approx(expect));
    }
    CHECK(d.penalised == (13.0f > bound ? 3 : 0));
  }
}

TEST_CASE("no risk plugin, or N = 0, is plain MPPI: S~ = S") {
  std::string cfg = risk_config(4, 1, 0.5f, 1.f, 0.f, 10.f);
  cfg.replace(cfg.find("rollouts = 4"), 12, "rollouts = 0");
  Controller c = Controller::from_toml(cfg);
  c.compute(std::vector<float>{0, 0, 0, 0});
  CHECK(c.diagnostics().total_cost == c.diagnostics().cost);
}

namespace {
std::string bicycle_config(int threads) {
  return fmt::format(R"(
[dynamics]
plugin = "dynamic_bicycle"
[controller]
samples = 64
rollouts = 16
horizon = 15
threads = {}
seed = 11
control_std = [0.3, 0.2]
u_min = [-1.0, -0.47]
u_max = [1.0, 0.47]
[controller.risk]
plugin = "cvar"
alpha = 0.8
bound = 0.1
[[cost]]
plugin = "quadratic"
target = [2.0, 0.5]
q = [1.0, 1.0]
[disturbance]
plugin = "gaussian"
std = [0.447]
scale = [0.02]
)",
                     threads);
}
}  // namespace

TEST_CASE("determinism: same seed, same controls bit for bit with 1 and with 2 threads") {
  Controller a = Controller::from_toml(bicycle_config(1));
  Controller b = Controller::from_toml(bicycle_config(2));
  std::vector<float> x = {0, 0, 0, 1.0f, 0, 0};
  for (int it = 0; it < 5; ++it) {
    const auto ua = a.compute(x);
    const auto ub = b.compute(x);
    REQUIRE(ua == ub);
    CHECK(a.diagnostics().risk == b.diagnostics().risk);
    CHECK(a.diagnostics().cost == b.diagnostics().cost);
    x[0] += 0.02f;
  }
  // reset() replays the same random numbers.
  a.reset();
  Controller fresh = Controller::from_toml(bicycle_config(1));
  CHECK(a.compute(std::vector<float>{0, 0, 0, 1.0f, 0, 0}) ==
        fresh.compute(std::vector<float>{0, 0, 0, 1.0f, 0, 0}));
}

TEST_CASE("restart(V, i) goes on from V with iteration i's random numbers") {
  const std::vector<float> x = {0, 0, 0, 1.0f, 0, 0};
  Controller a = Controller::from_toml(bicycle_config(1));
  for (int it = 0; it < 3; ++it) a.compute(x);
  const unsigned next = a.iteration();
  // V for the next iteration: V+ of the last one, shifted by a step, its last control repeated;
  // mean_sequence() reports it.
  std::vector<float> V = a.diagnostics().mean_sequence;
  const size_t nu = static_cast<size_t>(a.control_dim());
  for (size_t k = 0; k + 1 < V.size() / nu; ++k)
    for (size_t j = 0; j < nu; ++j) V[k * nu + j] = V[(k + 1) * nu + j];
  CHECK(a.mean_sequence() == V);
  const auto u_next = a.compute(x);
  const std::vector<float> S_next = a.diagnostics().cost;
  // A fresh controller restarted there repeats that iteration exactly.
  Controller b = Controller::from_toml(bicycle_config(1));
  b.restart(V, next);
  CHECK(b.iteration() == next);
  CHECK(b.compute(x) == u_next);
  CHECK(b.diagnostics().cost == S_next);
  // The iteration number picks the random numbers: the same V at iteration 0 samples others.
  b.restart(V, 0);
  b.compute(x);
  CHECK(b.diagnostics().cost != S_next);
  CHECK_THROWS_AS(b.restart(std::vector<float>(V.size() + 1, 0.f), 0), std::invalid_argument);
}

TEST_CASE("a non-finite state is refused; diverging samples never produce a NaN control") {
  Controller c = Controller::from_toml(lq_config(64, 0.5f));
  CHECK_THROWS_WITH_AS(c.compute(std::vector<float>{NAN, 0, 0, 0}),
                       doctest::Contains("state component 0 is nan"), std::invalid_argument);
  CHECK_THROWS_AS(c.compute(std::vector<float>{0, 0, 0}), std::invalid_argument);
  // Huge state: costs overflow to inf for every sample; the control stays finite.
  auto u = c.compute(std::vector<float>{1e30f, 1e30f, 0, 0});
  CHECK(std::isfinite(u[0]));
  CHECK(std::isfinite(u[1]));
}

TEST_CASE("a dynamics plugin's own disturbed step replaces x' = F(x, u) + g w") {
  // x~_{k+1} = x~_k + u dt (1 + w_k) with w_0 = n (rollout index), w_k = 0 after; u = 1 (the
  // limits pin it), dt = 0.5, l(x) = x^2, K = 3:
  // x~_1 = 0.5 (1 + n), x~_2 = x~_1 + 0.5, L_n = 0 + x~_1^2 + x~_2^2.
  // N = 2: L_0 = 0.25 + 1 = 1.25, L_1 = 1 + 2.25 = 3.25; the mean risk is 2.25.
  // (The default additive step would give x~_1 = 0.5 + n g instead.)
  const std::string cfg = fmt::format(R"(
plugin_path = ["{}"]
[dynamics]
plugin = "multiplicative"
[controller]
samples = 2
rollouts = 2
horizon = 3
dt_s = 0.5
control_std = [1e-6]
u_min = [0.999999]
u_max = [1.0]
u_init = [1.0]
[controller.risk]
plugin = "mean"
bound = 100.0
[[cost]]
plugin = "quadratic"
q = [1.0]
[disturbance]
plugin = "rollout_index"
scale = [7.0]
)",
                                      RAMPPI_FIXTURE_DIR);
  Controller c = Controller::from_toml(cfg);
  c.compute(std::vector<float>{0.f});
  CHECK(c.diagnostics().risk[0] == doctest::Approx(2.25).epsilon(1e-4));
}
