// The risk stage really filters (issue 3): a point mass goes from (0, 0) to (2, 0). A small
// obstacle sits just beside the straight line, so the cheapest path grazes it; going around
// costs a little more. Plain MPPI (the obstacle is in its running cost too, but the nominal
// path never touches it) grazes the obstacle; RA-MPPI with CVaR over disturbed rollouts
// keeps its distance. Same seeds for both; noise-free plant, so the difference is the
// controller's choice alone.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>

#include "ramppi/controller.hpp"
#include "ramppi/sim/world.hpp"

namespace {

std::string scene(bool risk) {
  return fmt::format(R"(
[dynamics]
plugin = "double_integrator"
drag = 1.0
[controller]
samples = 512
rollouts = {}
horizon = 25
dt_s = 0.1
lambda = 0.1
eta = 0.1
seed = 4
control_std = [0.6, 0.6]
u_min = [-1.5, -1.5]
u_max = [1.5, 1.5]
[controller.risk]
plugin = "cvar"
alpha = 0.8
bound = 0.05
penalty = 20.0
[[cost]]
plugin = "quadratic"
target = [2.0, 0.0]
q = [1.0, 1.0, 0.0, 0.0]
r = [0.01, 0.01]
[[cost]]
plugin = "obstacles"
weight = 10.0
[[risk_cost]]
plugin = "obstacles"
[disturbance]
plugin = "gaussian"
std = [0.05, 0.05, 0.0, 0.0]
[world]
obstacles = [[1.0, 0.14, 0.1]]
)",
                     risk ? 64 : 0);
}

// Closed loop for 4 s: returns the smallest distance from the obstacle's edge.
float min_clearance(bool risk) {
  ramppi::Controller c = ramppi::Controller::from_toml(scene(risk), risk ? "ra_mppi" : "mppi",
                                                       ramppi::world_config_extensions());
  const auto& dyn = c.config().dynamics;
  std::vector<float> x = {0, 0, 0, 0}, xn(4);
  float clearance = 1e9f;
  for (int k = 0; k < 40; ++k) {
    const auto u = c.compute(x);
    dyn.step(x.data(), u.data(), 0.1f, xn.data());
    x = xn;
    clearance = std::min(clearance, std::hypot(x[0] - 1.0f, x[1] - 0.14f) - 0.1f);
  }
  CHECK(std::hypot(x[0] - 2.f, x[1]) < 0.25f);  // both reach the goal
  return clearance;
}

}  // namespace

TEST_CASE("plain MPPI grazes the obstacle; CVaR-filtered MPPI keeps its distance") {
  const float mppi = min_clearance(false);
  const float ra = min_clearance(true);
  MESSAGE("min clearance: MPPI " << mppi << " m, RA-MPPI " << ra << " m");
  CHECK(mppi < 0.1f);           // near the straight line, which passes 4 cm from the edge
  // (seeds 1, 2, 3, 4, 7 gave MPPI 0.04-0.09 m, RA-MPPI 0.21-0.24 m)
  CHECK(ra > mppi + 0.1f);      // the risk-aware one at least 10 cm further away
}
