// Exact confidence intervals for counts: the rate of events over an exposure (Garwood), a
// binomial proportion (Clopper-Pearson) and the ratio of two rates (conditional binomial).
// Collision counts in a study are counts: these intervals never go below zero, are finite
// where the counts allow, and hold their coverage at small counts (0, 1, 2 events), where a
// mean +- t x standard error over seeds does not.
#pragma once
#include <limits>

namespace ramppi {

// An estimate with the ends of its confidence interval. lo or hi may be +infinity (a ratio
// over zero events); all three are NaN where the data determine nothing (no exposure), and
// by default.
struct Interval {
  double estimate = std::numeric_limits<double>::quiet_NaN();
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
};

// Whether the interval lies wholly below (-1) or above (+1) `value`, or contains it (0); 0 too
// where it is undefined (NaN). "The ratio's interval excludes 1": excludes(ratio, 1) != 0.
int excludes(const Interval& i, double value);

// Events counted over an exposure (laps, track lengths), modelled as Poisson with mean
// rate x exposure. Garwood's exact central interval:
//   lo = chi2_{(1-c)/2}(2 events) / (2 exposure),  hi = chi2_{(1+c)/2}(2 events + 2) / (2 exposure)
// (lo = 0 for 0 events). `confidence` c in (0, 1); events >= 0; exposure > 0, else all NaN.
Interval poisson_rate_interval(long long events, double exposure, double confidence = 0.95);

// `successes` of `trials` Bernoulli trials: Clopper-Pearson's exact central interval on p,
//   lo = Beta_{(1-c)/2}(k, n - k + 1),  hi = Beta_{(1+c)/2}(k + 1, n - k)
// (lo = 0 for k = 0, hi = 1 for k = n). trials = 0: all NaN.
Interval binomial_interval(long long successes, long long trials, double confidence = 0.95);

// The ratio of two Poisson rates, (events_1 / exposure_1) / (events_2 / exposure_2), e.g.
// RA-MPPI's collisions per lap over MPPI's. Conditional on the total n = events_1 + events_2,
// events_1 ~ Binomial(n, p) with p = r1 t1 / (r1 t1 + r2 t2); Clopper-Pearson on p mapped to
// the ratio by R = p / (1 - p) x t2 / t1. Exact (conservative) at every count: events_1 = 0
// gives lo = 0 and a finite hi, events_2 = 0 gives hi = +infinity (estimate too); n = 0 or an
// exposure <= 0 gives NaN (no events: nothing to compare).
Interval rate_ratio_interval(long long events_1, double exposure_1, long long events_2,
                             double exposure_2, double confidence = 0.95);

}  // namespace ramppi
