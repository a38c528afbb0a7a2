#include "ramppi/sim/statistics.hpp"

#include <algorithm>
#include <cmath>

namespace ramppi {

namespace {
template <class T>
T nearest_rank(std::vector<T> v, double q) {
  if (v.empty()) return T(0);
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}
}  // namespace

double quantile(std::vector<double> v, double q) { return nearest_rank(std::move(v), q); }
float quantile(std::vector<float> v, double q) { return nearest_rank(std::move(v), q); }

double t975(int df) {
  static const double t[] = {0,     12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                             2.262, 2.228,  2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110,
                             2.101, 2.093,  2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
                             2.052, 2.048,  2.045, 2.042};
  if (df <= 0) return NAN;
  return df <= 30 ? t[df] : 1.96;
}

Stat stat_of(const std::vector<double>& v) {
  Stat s{NAN, NAN, 0};
  std::vector<double> x;
  for (double d : v)
    if (std::isfinite(d)) x.push_back(d);
  s.n = static_cast<int>(x.size());
  if (x.empty()) return s;
  double m = 0;
  for (double d : x) m += d;
  m /= x.size();
  s.mean = m;
  if (x.size() > 1) {
    double var = 0;
    for (double d : x) var += (d - m) * (d - m);
    var /= (x.size() - 1);
    s.ci = t975(static_cast<int>(x.size()) - 1) * std::sqrt(var / x.size());
  }
  return s;
}

}  // namespace ramppi
