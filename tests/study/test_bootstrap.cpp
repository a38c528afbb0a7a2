// The seeded bootstrap (ramppi/study/bootstrap.hpp): deterministic, inside the data's range,
// centred on the pooled mean, and covering a known mean at about the nominal rate.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>

#include "ramppi/study/bootstrap.hpp"
#include "splitmix64.hpp"

using namespace ramppi;

namespace {

// Normal draws (Box-Muller on splitmix64) for simulated lap times, the same on every library.
struct NormalDraws {
  std::uint64_t state;
  double uniform() {
    return (static_cast<double>(test::splitmix64_next(state) >> 11) + 0.5) * 0x1.0p-53;
  }
  double draw(double mean, double sd) {
    return mean + sd * std::sqrt(-2 * std::log(uniform())) * std::cos(2 * M_PI * uniform());
  }
};

Strata laps(NormalDraws& g, int runs, int laps_per_run, double mean, double sd) {
  Strata s(runs);
  for (auto& run : s)
    for (int i = 0; i < laps_per_run; ++i) run.push_back(g.draw(mean, sd));
  return s;
}

}  // namespace

TEST_CASE("bootstrap_mean_interval: the same data and seed give the same interval") {
  const Strata s = {{7.9, 8.1, 8.0, 7.7}, {8.4, 8.3, 8.6}};
  const Interval a = bootstrap_mean_interval(s), b = bootstrap_mean_interval(s);
  CHECK(a.lo == b.lo);
  CHECK(a.hi == b.hi);
  // The estimate is the pooled mean over every lap (not a mean of the runs' means).
  CHECK(a.estimate == doctest::Approx((7.9 + 8.1 + 8.0 + 7.7 + 8.4 + 8.3 + 8.6) / 7));
  CHECK(a.lo < a.estimate);
  CHECK(a.hi > a.estimate);
  CHECK(a.lo >= 7.7);  // a mean of resampled laps never leaves their range
  CHECK(a.hi <= 8.6);
  // Another seed moves the ends a little (on laps with many distinct means), not the estimate.
  const Strata many = {{7.91, 8.13, 8.02, 7.74, 8.31, 7.86, 8.07, 7.95, 8.22, 7.81},
                       {8.43, 8.29, 8.61, 8.17, 8.38, 8.52, 8.24, 8.47}};
  BootstrapOptions other;
  other.seed = 7;
  const Interval m = bootstrap_mean_interval(many), c = bootstrap_mean_interval(many, other);
  CHECK(c.estimate == m.estimate);
  CHECK(c.lo != m.lo);
  CHECK(std::abs(c.lo - m.lo) < 0.02);
  CHECK(std::abs(c.hi - m.hi) < 0.02);
}

TEST_CASE("bootstrap: constant data, too few laps, NaN laps") {
  const Interval flat = bootstrap_mean_interval({{8.0, 8.0}, {8.0}});
  CHECK(flat.lo == 8.0);
  CHECK(flat.hi == 8.0);
  const Interval one = bootstrap_mean_interval({{8.0}, {}});
  CHECK(one.estimate == 8.0);
  CHECK(std::isnan(one.lo));
  CHECK(std::isnan(bootstrap_mean_interval({}).estimate));
  const Interval with_nan = bootstrap_mean_interval({{8.0, NAN, 9.0}});
  CHECK(with_nan.estimate == doctest::Approx(8.5));
  CHECK(std::isnan(bootstrap_ratio_interval({{8.0}}, {{7.0, 7.5}}).lo));
  // Runs of one lap each: resampled together, not each alone (which would give width 0).
  const Interval singles = bootstrap_mean_interval({{7.13}, {6.87}});
  CHECK(singles.estimate == doctest::Approx(7.0));
  CHECK(singles.lo == doctest::Approx(6.87));
  CHECK(singles.hi == doctest::Approx(7.13));
}

TEST_CASE("bootstrap_ratio_interval: the ratio of pooled means, ends around it, deterministic") {
  const Strata ra = {{8.6, 8.8, 8.7}, {8.9, 8.5}}, mppi = {{8.0, 8.1, 7.9}, {8.2, 8.0, 8.1}};
  const Interval r = bootstrap_ratio_interval(ra, mppi);
  CHECK(r.estimate == doctest::Approx((8.6 + 8.8 + 8.7 + 8.9 + 8.5) / 5 /
                                      ((8.0 + 8.1 + 7.9 + 8.2 + 8.0 + 8.1) / 6)));
  CHECK(r.lo < r.estimate);
  CHECK(r.hi > r.estimate);
  CHECK(r.lo > 1.0);  // every RA-MPPI lap is longer than every MPPI lap
  CHECK(excludes(r, 1.0) == 1);
  const Interval again = bootstrap_ratio_interval(ra, mppi);
  CHECK(again.lo == r.lo);
  CHECK(again.hi == r.hi);
}

TEST_CASE("bootstrap coverage of a known mean (fixed seed): near the nominal 95 %") {
  // 3 runs x 15 laps of N(8, 0.3^2). The percentile bootstrap of a mean runs a little below its
  // nominal level at small n (about 0.93 here: it ignores the t correction); 400 replications
  // have sd ~0.012, so the bound is 0.90.
  constexpr int kReplications = 400;
  NormalDraws g{42};
  BootstrapOptions o;
  o.resamples = 1000;
  int covered = 0, ratio_covered = 0;
  for (int i = 0; i < kReplications; ++i) {
    const Strata a = laps(g, 3, 15, 8.0, 0.3), b = laps(g, 3, 15, 7.5, 0.3);
    const Interval m = bootstrap_mean_interval(a, o);
    covered += m.lo <= 8.0 && 8.0 <= m.hi;
    const Interval r = bootstrap_ratio_interval(a, b, o);
    ratio_covered += r.lo <= 8.0 / 7.5 && 8.0 / 7.5 <= r.hi;
  }
  CHECK(covered >= 0.90 * kReplications);
  CHECK(covered <= 0.99 * kReplications);
  CHECK(ratio_covered >= 0.90 * kReplications);
  CHECK(ratio_covered <= 0.99 * kReplications);
}
