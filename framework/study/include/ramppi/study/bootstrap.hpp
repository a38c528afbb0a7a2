// A seeded, stratified percentile bootstrap of a pooled mean and of the ratio of two pooled
// means: lap times per lap, the laps of each run (seed) a stratum. Deterministic: the same
// data and seed give the same interval on every machine and standard library (its own
// generator, splitmix64, and its own index mapping; no std:: distributions).
#pragma once
#include <cstdint>
#include <vector>

#include "ramppi/study/intervals.hpp"

namespace ramppi {

// The values of one group, by stratum (one inner vector per run); NaN values are left out.
using Strata = std::vector<std::vector<double>>;

struct BootstrapOptions {
  int resamples = 4000;  // replicates; the percentile ends move by ~1/sqrt(resamples) of the spread
  std::uint64_t seed = 19;   // the generator's seed: fixed, so pinned outputs stay reproducible
  double confidence = 0.95;  // in (0, 1)
};

// The mean over every value of every stratum. Each replicate draws, within each stratum, as many
// values as it holds, with replacement, and takes the pooled mean; the interval is the
// replicates' (1-c)/2 and (1+c)/2 quantiles (percentile bootstrap). Laps are treated as
// independent within a run; the runs keep their lap counts. Runs of a single value are
// resampled together as one stratum (one lap carries no spread of its own). Fewer than 2
// values in all: the estimate (or NaN) with NaN ends.
Interval bootstrap_mean_interval(const Strata& values, const BootstrapOptions& o = {});

// The ratio of the pooled means mean(numerator) / mean(denominator), the two groups resampled
// independently as above in each replicate (e.g. RA-MPPI's lap time over MPPI's). NaN ends
// where either group has fewer than 2 values.
Interval bootstrap_ratio_interval(const Strata& numerator, const Strata& denominator,
                                  const BootstrapOptions& o = {});

}  // namespace ramppi
