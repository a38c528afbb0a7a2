// The exact intervals for counts (ramppi/study/intervals.hpp) against tabulated Garwood limits,
// hand-computed Clopper-Pearson cases, the binomial tail at the returned ends, and coverage on
// simulated Poisson counts with a fixed seed.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>

#include "ramppi/study/intervals.hpp"
#include "splitmix64.hpp"

using namespace ramppi;

namespace {

// The Garwood limits for a Poisson mean (95 %): chi2_0.025(2k) / 2 and chi2_0.975(2k + 2) / 2 from
// a table of chi-square quantiles (e.g. chi2_0.975(22) = 36.781: 18.390 for 10 events), 4 digits.
struct GarwoodRow {
  long long events;
  double lo, hi;
};
constexpr GarwoodRow kGarwood95[] = {{0, 0.0, 3.6889},      {1, 0.0253, 5.5716},
                                     {2, 0.2422, 7.2247},   {5, 1.6235, 11.6683},
                                     {10, 4.7954, 18.3904}, {20, 12.2165, 30.8884}};
constexpr double kTableTolerance = 1e-4;

// P(X <= k) for X ~ Binomial(n, p), summed term by term (independent of the interval's code).
double binomial_cdf(int k, int n, double p) {
  double sum = 0, term = std::pow(1 - p, n);  // P(X = 0)
  for (int i = 0; i <= k; ++i) {
    sum += term;
    term *= (n - i) / (i + 1.0) * p / (1 - p);
  }
  return sum;
}

// A Poisson draw by inversion from a fixed generator (splitmix64), so the coverage check sees
// the same counts with every standard library.
struct PoissonDraws {
  std::uint64_t state;
  double uniform() { return static_cast<double>(test::splitmix64_next(state) >> 11) * 0x1.0p-53; }
  long long draw(double mean) {
    const double u = uniform();
    double p = std::exp(-mean), cdf = p;
    long long k = 0;
    while (u > cdf && k < 100000) p *= mean / ++k, cdf += p;
    return k;
  }
};

}  // namespace

TEST_CASE("poisson_rate_interval: the tabulated Garwood limits, divided by the exposure") {
  for (const auto& row : kGarwood95) {
    CAPTURE(row.events);
    const Interval unit = poisson_rate_interval(row.events, 1.0);
    CHECK(unit.estimate == doctest::Approx(row.events));
    CHECK(std::abs(unit.lo - row.lo) < kTableTolerance);
    CHECK(std::abs(unit.hi - row.hi) < kTableTolerance);
    // Over 40 laps: the same limits per lap.
    const Interval per_lap = poisson_rate_interval(row.events, 40.0);
    CHECK(std::abs(per_lap.hi - row.hi / 40) < kTableTolerance / 40);
    CHECK(per_lap.lo >= 0);
  }
}

TEST_CASE("poisson_rate_interval: the issue's 2-seed case, 1 + 4 events in 3 + 3 laps") {
  // The mean over seeds +- t was 0.833 +- 6.353 (down to -5.5); pooled, 5 events in 6 laps.
  const Interval i = poisson_rate_interval(5, 6.0);
  CHECK(i.estimate == doctest::Approx(5.0 / 6));
  CHECK(i.lo == doctest::Approx(1.6235 / 6).epsilon(1e-3));
  CHECK(i.hi == doctest::Approx(11.6683 / 6).epsilon(1e-3));
  CHECK(i.lo > 0);
}

TEST_CASE("poisson_rate_interval: no exposure or a bad confidence determine nothing") {
  CHECK(std::isnan(poisson_rate_interval(3, 0.0).estimate));
  CHECK(std::isnan(poisson_rate_interval(3, -1.0).hi));
  CHECK(std::isnan(poisson_rate_interval(-1, 5.0).lo));
  CHECK(std::isnan(poisson_rate_interval(3, 5.0, 1.0).lo));
  CHECK(std::isnan(poisson_rate_interval(3, std::numeric_limits<double>::infinity()).lo));
}

TEST_CASE("binomial_interval: hand-computed Clopper-Pearson cases") {
  // k = 0 of n = 10: hi solves (1 - p)^10 = 0.025, p = 1 - 0.025^(1/10) = 0.30850.
  const Interval zero = binomial_interval(0, 10);
  CHECK(zero.lo == 0.0);
  CHECK(zero.hi == doctest::Approx(1 - std::pow(0.025, 0.1)).epsilon(1e-9));
  CHECK(zero.hi == doctest::Approx(0.30850).epsilon(1e-4));
  // k = n = 10: the mirror image.
  const Interval all = binomial_interval(10, 10);
  CHECK(all.hi == 1.0);
  CHECK(all.lo == doctest::Approx(std::pow(0.025, 0.1)).epsilon(1e-9));
  // k = 1 of 10: lo = 1 - 0.975^(1/10) = 0.0025285; hi 0.44502 (tabulated).
  const Interval one = binomial_interval(1, 10);
  CHECK(one.lo == doctest::Approx(1 - std::pow(0.975, 0.1)).epsilon(1e-9));
  CHECK(one.hi == doctest::Approx(0.44502).epsilon(1e-4));
  // k = 2 of 10: 0.02521 and 0.55610 (tabulated); the ends leave 2.5 % in each binomial tail.
  const Interval two = binomial_interval(2, 10);
  CHECK(two.lo == doctest::Approx(0.02521).epsilon(1e-3));
  CHECK(two.hi == doctest::Approx(0.55610).epsilon(1e-4));
  CHECK(1 - binomial_cdf(1, 10, two.lo) == doctest::Approx(0.025).epsilon(1e-8));
  CHECK(binomial_cdf(2, 10, two.hi) == doctest::Approx(0.025).epsilon(1e-8));
  CHECK(std::isnan(binomial_interval(0, 0).estimate));
  CHECK(std::isnan(binomial_interval(11, 10).estimate));
}

TEST_CASE("rate_ratio_interval: the conditional binomial method by hand") {
  // 2 events in 10 laps against 8 in 10: given n = 10, k = 2; p in [0.02521, 0.55610];
  // R = p / (1 - p) x 10 / 10: [0.02586, 1.2528], estimate 0.25: not significant.
  const Interval r = rate_ratio_interval(2, 10.0, 8, 10.0);
  CHECK(r.estimate == doctest::Approx(0.25));
  CHECK(r.lo == doctest::Approx(0.02521 / (1 - 0.02521)).epsilon(1e-3));
  CHECK(r.hi == doctest::Approx(0.55610 / (1 - 0.55610)).epsilon(1e-3));
  CHECK(excludes(r, 1.0) == 0);
  // Unequal exposures: 0 events in 50 laps against 5 in 25. n = 5, p_hi = 1 - 0.025^(1/5)
  // = 0.52182; R_hi = p_hi / (1 - p_hi) x 25 / 50 = 0.54562. Lower end 0, upper finite.
  const Interval z = rate_ratio_interval(0, 50.0, 5, 25.0);
  const double p_hi = 1 - std::pow(0.025, 0.2);
  CHECK(z.estimate == 0.0);
  CHECK(z.lo == 0.0);
  CHECK(z.hi == doctest::Approx(p_hi / (1 - p_hi) * 0.5).epsilon(1e-9));
  CHECK(z.hi == doctest::Approx(0.54562).epsilon(1e-4));
  CHECK(excludes(z, 1.0) == -1);  // significant: fewer
  // 30 against 10 events in equal laps: significantly more.
  CHECK(excludes(rate_ratio_interval(30, 10.0, 10, 10.0), 1.0) == 1);
  // MPPI without events: the ratio is unbounded above.
  const Interval inf = rate_ratio_interval(4, 10.0, 0, 10.0);
  CHECK(std::isinf(inf.hi));
  CHECK(std::isinf(inf.estimate));
  CHECK(inf.lo > 0);
  // No events at all: nothing to compare.
  const Interval none = rate_ratio_interval(0, 10.0, 0, 10.0);
  CHECK(std::isnan(none.estimate));
  CHECK(excludes(none, 1.0) == 0);
}

TEST_CASE("coverage on simulated Poisson counts (fixed seed): at least the nominal 95 %") {
  // 2000 replications; the exact intervals are conservative, so their coverage is >= 0.95 up to
  // the simulation's own spread (sd sqrt(0.95 x 0.05 / 2000) = 0.0049): the bound is 3 sd below.
  constexpr int kReplications = 2000;
  constexpr double kBound = 0.95 - 3 * 0.0049;
  PoissonDraws g{20261217};
  for (double mean_events : {0.7, 3.0, 12.0}) {
    CAPTURE(mean_events);
    const double laps = 20, rate = mean_events / laps;
    int covered = 0;
    for (int i = 0; i < kReplications; ++i) {
      const Interval c = poisson_rate_interval(g.draw(mean_events), laps);
      covered += c.lo <= rate && rate <= c.hi;
    }
    CHECK(covered >= kBound * kReplications);
  }
  // The ratio: RA-MPPI at 0.4 x MPPI's rate, 30 and 24 laps.
  for (double mppi_rate : {0.1, 0.5, 2.0}) {
    CAPTURE(mppi_rate);
    const double ratio = 0.4, t1 = 30, t2 = 24;
    int covered = 0, defined = 0;
    for (int i = 0; i < kReplications; ++i) {
      const Interval c = rate_ratio_interval(g.draw(ratio * mppi_rate * t1), t1,
                                             g.draw(mppi_rate * t2), t2);
      if (std::isnan(c.lo)) continue;  // no events in either: no interval is claimed
      ++defined;
      covered += c.lo <= ratio && ratio <= c.hi;
    }
    CHECK(covered >= kBound * defined);
  }
}
