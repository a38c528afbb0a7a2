#include "ramppi/study/bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ramppi {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// splitmix64 (Steele, Lea, Flood 2014): a small generator whose sequence is fixed by its seed.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // An index in [0, n): the high 64 bits of a 64 x 64-bit product (Lemire); bias < n / 2^64.
  size_t below(size_t n) {
    return static_cast<size_t>((static_cast<unsigned __int128>(next()) * n) >> 64);
  }
};

// The finite values by stratum; strata of one value are merged into one stratum, since a run
// of one lap says nothing about its own spread (resampled alone it would add none, and a group
// of one-lap runs would get an interval of width 0).
Strata usable_strata(const Strata& in) {
  Strata out;
  std::vector<double> singles;
  for (const auto& s : in) {
    std::vector<double> f;
    for (double v : s)
      if (std::isfinite(v)) f.push_back(v);
    if (f.size() == 1) singles.push_back(f.front());
    if (f.size() > 1) out.push_back(std::move(f));
  }
  if (!singles.empty()) out.push_back(std::move(singles));
  return out;
}

size_t count(const Strata& s) {
  size_t n = 0;
  for (const auto& v : s) n += v.size();
  return n;
}

double pooled_mean(const Strata& s) {
  double sum = 0;
  for (const auto& v : s)
    for (double x : v) sum += x;
  const size_t n = count(s);
  return n ? sum / static_cast<double>(n) : kNaN;
}

double resampled_mean(const Strata& s, SplitMix64& g) {
  double sum = 0;
  for (const auto& v : s)
    for (size_t i = 0; i < v.size(); ++i) sum += v[g.below(v.size())];
  return sum / static_cast<double>(count(s));
}

// The q-quantile of sorted replicates, linear between order statistics (type 7).
double quantile_sorted(const std::vector<double>& r, double q) {
  const double at = q * static_cast<double>(r.size() - 1);
  const size_t i = static_cast<size_t>(at);
  if (i + 1 >= r.size()) return r.back();
  return r[i] + (at - static_cast<double>(i)) * (r[i + 1] - r[i]);
}

bool usable(const BootstrapOptions& o) {
  return o.resamples >= 2 && std::isfinite(o.confidence) && o.confidence > 0 && o.confidence < 1;
}

Interval percentile(std::vector<double> replicates, double estimate, double confidence) {
  std::sort(replicates.begin(), replicates.end());
  const double tail = (1 - confidence) / 2;
  return {estimate, quantile_sorted(replicates, tail), quantile_sorted(replicates, 1 - tail)};
}
}  // namespace

Interval bootstrap_mean_interval(const Strata& values, const BootstrapOptions& o) {
  const Strata s = usable_strata(values);
  const double estimate = pooled_mean(s);
  if (count(s) < 2 || !usable(o)) return {estimate, kNaN, kNaN};
  SplitMix64 g{o.seed};
  std::vector<double> r(static_cast<size_t>(o.resamples));
  for (double& x : r) x = resampled_mean(s, g);
  return percentile(std::move(r), estimate, o.confidence);
}

Interval bootstrap_ratio_interval(const Strata& numerator, const Strata& denominator,
                                  const BootstrapOptions& o) {
  const Strata a = usable_strata(numerator), b = usable_strata(denominator);
  const double estimate = pooled_mean(a) / pooled_mean(b);
  if (count(a) < 2 || count(b) < 2 || !usable(o)) return {estimate, kNaN, kNaN};
  SplitMix64 g{o.seed};
  std::vector<double> r(static_cast<size_t>(o.resamples));
  for (double& x : r) {
    const double num = resampled_mean(a, g);
    x = num / resampled_mean(b, g);
  }
  return percentile(std::move(r), estimate, o.confidence);
}

}  // namespace ramppi
