// The risk stage's penalty (sdk/risk_stage.hpp), the paper's (14)-(16), and what it does with a
// risk plugin's non-finite rho: docs/writing-plugins.md says such a sample's S~ is non-finite,
// so it gets weight 0 (as a diverged rollout does), not that it "adds no penalty" (issue 20,
// point 8).
#include <doctest/doctest.h>

#include <cmath>
#include <initializer_list>
#include <limits>

#include "ramppi/sdk/risk_stage.hpp"

using ramppi::penalised_cost;

TEST_CASE("S~ = S + A rho when rho > C_u, else S (hand-computed)") {
  CHECK(penalised_cost(2.f, 0.5f, 1.f, 10.f) == 2.f);    // below the bound
  CHECK(penalised_cost(2.f, 1.f, 1.f, 10.f) == 2.f);     // at the bound: not above it
  CHECK(penalised_cost(2.f, 1.5f, 1.f, 10.f) == 17.f);   // 2 + 10 * 1.5
  CHECK(penalised_cost(-3.f, 4.f, 0.f, 0.25f) == -2.f);  // -3 + 0.25 * 4
}

TEST_CASE("a non-finite rho makes S~ non-finite (weight 0), whatever the bound") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (float rho : {nan, inf, -inf}) {
    for (float bound : {-inf, 0.f, 1e30f}) {
      CAPTURE(rho);
      CAPTURE(bound);
      CHECK(!std::isfinite(penalised_cost(2.f, rho, bound, 10.f)));
      CHECK(!std::isfinite(penalised_cost(2.f, rho, bound, 0.f)));  // no penalty weight: still out
    }
  }
}
