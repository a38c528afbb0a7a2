#include "ramppi/study/intervals.hpp"

#include <boost/math/special_functions/beta.hpp>
#include <boost/math/special_functions/gamma.hpp>

#include <cmath>
#include <limits>

namespace ramppi {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool valid_confidence(double c) { return std::isfinite(c) && c > 0 && c < 1; }
}  // namespace

int excludes(const Interval& i, double value) {
  if (std::isnan(i.lo) || std::isnan(i.hi)) return 0;
  if (i.hi < value) return -1;
  if (i.lo > value) return 1;
  return 0;
}

Interval poisson_rate_interval(long long events, double exposure, double confidence) {
  if (events < 0 || !(exposure > 0) || !std::isfinite(exposure) || !valid_confidence(confidence))
    return {kNaN, kNaN, kNaN};
  const double tail = (1 - confidence) / 2;
  const double k = static_cast<double>(events);
  // chi2_q(2k) / 2 is the q-quantile of Gamma(k, 1): boost's gamma_p_inv(k, q).
  const double lo = events == 0 ? 0.0 : boost::math::gamma_p_inv(k, tail);
  const double hi = boost::math::gamma_p_inv(k + 1, 1 - tail);
  return {k / exposure, lo / exposure, hi / exposure};
}

Interval binomial_interval(long long successes, long long trials, double confidence) {
  if (trials <= 0 || successes < 0 || successes > trials || !valid_confidence(confidence))
    return {kNaN, kNaN, kNaN};
  const double tail = (1 - confidence) / 2;
  const double k = static_cast<double>(successes), n = static_cast<double>(trials);
  const double lo = successes == 0 ? 0.0 : boost::math::ibeta_inv(k, n - k + 1, tail);
  const double hi = successes == trials ? 1.0 : boost::math::ibeta_inv(k + 1, n - k, 1 - tail);
  return {k / n, lo, hi};
}

Interval rate_ratio_interval(long long events_1, double exposure_1, long long events_2,
                             double exposure_2, double confidence) {
  if (events_1 < 0 || events_2 < 0 || !(exposure_1 > 0) || !(exposure_2 > 0) ||
      !std::isfinite(exposure_1) || !std::isfinite(exposure_2))
    return {kNaN, kNaN, kNaN};
  const Interval p = binomial_interval(events_1, events_1 + events_2, confidence);
  if (std::isnan(p.estimate)) return {kNaN, kNaN, kNaN};
  const double scale = exposure_2 / exposure_1;
  auto ratio = [&](double q) { return q >= 1 ? kInf : q / (1 - q) * scale; };
  return {ratio(p.estimate), ratio(p.lo), ratio(p.hi)};
}

}  // namespace ramppi
