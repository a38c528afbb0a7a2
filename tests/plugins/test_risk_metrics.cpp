// Risk-metric plugins: exact small cases, closed forms on large fixed-seed samples, and the
// properties each shipped metric declares. What every risk plugin must do is checked over
// all of them in test_contract.cpp. Definitions: docs/risk-metrics.md.
//
// Statistical tolerances are 5 asymptotic standard errors (SE) of the estimator at the
// sample size used; samples come from std::mt19937_64 (its output is fixed by the standard)
// through inverse CDFs, so every run sees the same numbers. For a random seed a 5-SE check
// would fail with probability 5.7e-7.
#include <doctest/doctest.h>

#include <ramppi/error.hpp>
#include <ramppi/plugin_host.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace {

using Values = std::vector<float>;

ramppi::PluginHost& host() {
  static ramppi::PluginHost h;
  return h;
}

ramppi::PluginInstance risk_plugin(const std::string& name, const std::string& params = "") {
  return host().instantiate(name, ramppi::PluginKind::Risk, params);
}

float rho(const ramppi::PluginInstance& p, const Values& v, const Values& peaks = {}) {
  return p.risk(v.data(), peaks.empty() ? nullptr : peaks.data(), static_cast<int>(v.size()));
}

float rho(const std::string& name, const std::string& params, const Values& v,
          const Values& peaks = {}) {
  return rho(risk_plugin(name, params), v, peaks);
}

std::string alpha_param(double alpha) { return "alpha = " + std::to_string(alpha); }

constexpr double kPiD = 3.14159265358979323846;
constexpr int kBigN = 100000;
constexpr double kSigmas = 5.0;  // statistical tolerance in standard errors

// Uniform on (0, 1) from the top 53 bits.
double u01(std::mt19937_64& g) { return (static_cast<double>(g() >> 11) + 0.5) * 0x1.0p-53; }

double norm_pdf(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2 * kPiD); }
double norm_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
// Acklam's rational approximation refined by two Newton steps (checked below).
double norm_quantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p > 1 - 0.02425) {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }
  for (int i = 0; i < 2; ++i) x -= (norm_cdf(x) - p) / norm_pdf(x);
  return x;
}

// A distribution with closed-form VaR and CVaR (upper tail).
struct Dist {
  std::string name;
  std::function<double(double)> quantile;
  std::function<double(double)> pdf;
  std::function<double(double)> cvar;      // E[L | L >= VaR_alpha]
  std::function<double(double)> tail_var;  // Var[L | L >= VaR_alpha]
};

std::vector<Dist> distributions() {
  const double mu = 1.0, sigma = 2.0, lo = -1.0, hi = 3.0, lambda = 0.5;
  auto z = [](double a) { return norm_quantile(a); };
  return {
      {"normal(1, 2^2)", [=](double a) { return mu + sigma * z(a); },
       [=](double x) { return norm_pdf((x - mu) / sigma) / sigma; },
       [=](double a) { return mu + sigma * norm_pdf(z(a)) / (1 - a); },
       [=](double a) {
         const double h = norm_pdf(z(a)) / (1 - a);  // inverse Mills ratio
         return sigma * sigma * (1 + z(a) * h - h * h);
       }},
      {"uniform(-1, 3)", [=](double a) { return lo + a * (hi - lo); },
       [=](double) { return 1 / (hi - lo); },
       [=](double a) { return lo + 0.5 * (1 + a) * (hi - lo); },
       [=](double a) { return std::pow((1 - a) * (hi - lo), 2) / 12; }},
      {"exponential(0.5)", [=](double a) { return -std::log(1 - a) / lambda; },
       [=](double x) { return lambda * std::exp(-lambda * x); },
       [=](double a) { return -std::log(1 - a) / lambda + 1 / lambda; },
       [=](double) { return 1 / (lambda * lambda); }},
  };
}

Values draw(const Dist& d, int n, unsigned long long seed) {
  std::mt19937_64 g(seed);
  Values v(n);
  for (auto& x : v) x = static_cast<float>(d.quantile(u01(g)));
  return v;
}

Values normal_sample(double mu, double sigma, int n, unsigned long long seed) {
  std::mt19937_64 g(seed);
  Values v(n);
  for (auto& x : v) x = static_cast<float>(mu + sigma * norm_quantile(u01(g)));
  return v;
}

// Rockafellar-Uryasev CVaR of the empirical distribution, in double:
// VaR + 1 / ((1 - alpha) N) sum_n (L_n - VaR)+, VaR = L_(ceil(alpha N)).
double ru_cvar(Values v, double alpha) {
  std::sort(v.begin(), v.end());
  const int n = static_cast<int>(v.size());
  const int k = std::clamp(static_cast<int>(std::ceil(alpha * n - 1e-9)), 1, n);
  const double var = v[k - 1];
  double s = 0;
  for (float x : v) s += std::max(0.0, x - var);
  return var + s / ((1 - alpha) * n);
}

}  // namespace

TEST_CASE("test helper: the normal quantile inverts the CDF") {
  for (double p : {1e-6, 0.01, 0.3, 0.5, 0.9, 0.99, 1 - 1e-6})
    CHECK(std::abs(norm_cdf(norm_quantile(p)) - p) <= 1e-12 * std::max(1.0, p / (1 - p)));
}

// ---- exact small cases -------------------------------------------------------------------

TEST_CASE("var: the ceil(alpha N)-th smallest value, k clamped to [1, N]") {
  const Values v = {3, 1, 2, 5, 4};
  CHECK(rho("var", "alpha = 0.5", v) == 3.f);       // k = ceil(2.5) = 3
  CHECK(rho("var", "alpha = 0.4", v) == 2.f);       // k = 2 exactly, despite 0.4f * 5 rounding
  CHECK(rho("var", "alpha = 0.6", v) == 3.f);       // 0.6f * 5 = 3.0000001: still k = 3
  CHECK(rho("var", "alpha = 0.61", v) == 4.f);      // k = ceil(3.05) = 4
  CHECK(rho("var", "alpha = 1e-6", v) == 1.f);      // alpha -> 0: the minimum
  CHECK(rho("var", "alpha = 0.999999", v) == 5.f);  // alpha -> 1: the maximum
  CHECK(rho("var", "alpha = 0.3", Values{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}) == 3.f);
  CHECK(rho("var", "alpha = 0.9", Values{7.5f}) == 7.5f);          // N = 1
  CHECK(rho("var", "alpha = 0.5", Values{1, 2, 2, 2, 3}) == 2.f);  // ties
  CHECK(rho("var", "alpha = 0.9", Values(7, -2.25f)) == -2.25f);   // all equal
  CHECK(rho("var", "alpha = 0.9", Values{}) == 0.f);               // N = 0
  Values big(kBigN);
  std::iota(big.begin(), big.end(), 1.f);
  CHECK(rho("var", "alpha = 0.9", big) == 90000.f);
  CHECK(rho("var", "alpha = 0.95", big) == 95000.f);
}

TEST_CASE("cvar: the mean of the ceil((1 - alpha) N) largest values") {
  Values ten(10);
  std::iota(ten.begin(), ten.end(), 1.f);
  CHECK(rho("cvar", "alpha = 0.7", ten) == doctest::Approx(9.0));   // {8, 9, 10}
  CHECK(rho("cvar", "alpha = 0.75", ten) == doctest::Approx(9.0));  // k = ceil(2.5) = 3
  CHECK(rho("cvar", "alpha = 0.9", ten) == 10.f);                   // k = 1
  CHECK(rho("cvar", "alpha = 0.3", ten) == doctest::Approx(7.0));   // mean of 4..10
  CHECK(rho("cvar", "alpha = 1e-6", ten) == doctest::Approx(5.5));  // alpha -> 0: the mean
  CHECK(rho("cvar", "alpha = 0.999999", ten) == 10.f);              // alpha -> 1: the max
  CHECK(rho("cvar", "alpha = 0.9", Values{-4.f}) == -4.f);          // N = 1
  CHECK(rho("cvar", "alpha = 0.5", Values(9, 3.5f)) == 3.5f);       // all equal
  CHECK(rho("cvar", "alpha = 0.5", Values{}) == 0.f);               // N = 0
  // Ties are by value: exactly k = 3 values. (The paper's (15) averages all L >= VaR = 0,
  // giving 0.2; Rockafellar-Uryasev gives 0.4.)
  CHECK(rho("cvar", "alpha = 0.5", Values{0, 0, 1, 0, 0}) == doctest::Approx(1.0 / 3));
  CHECK(ru_cvar({0, 0, 1, 0, 0}, 0.5) == doctest::Approx(0.4));
  // Large N: 1 - 0.9f = 0.10000002, so (1 - alpha) N = 10000.002 must still give k = 10000.
  Values big(kBigN);
  std::iota(big.begin(), big.end(), 1.f);
  CHECK(rho("cvar", "alpha = 0.9", big) == doctest::Approx(95000.5).epsilon(1e-7));
}

TEST_CASE("cvar vs Rockafellar-Uryasev: equal when (1 - alpha) N is an integer, else below") {
  std::mt19937_64 g(11);
  for (int n : {10, 37, 300}) {
    Values v(n);
    for (auto& x : v) x = static_cast<float>(std::floor(8 * u01(g)));  // many ties
    for (double alpha : {0.1, 0.5, 0.7, 0.9, 0.95, 0.99}) {
      CAPTURE(n);
      CAPTURE(alpha);
      const double x = (1 - alpha) * n;
      const int j = static_cast<int>(std::floor(x + 1e-9));
      const double f = x - j;
      const double c = rho("cvar", alpha_param(alpha), v), ru = ru_cvar(v, alpha);
      if (f < 1e-9 || j == 0) {  // j = 0: both are the maximum
        CHECK(c == doctest::Approx(ru).epsilon(1e-6));
      } else {
        // RU - cvar = j (m - V)(1 - f) / ((j + f)(j + 1)), m = mean of the top j, V = VaR.
        Values s = v;
        std::sort(s.begin(), s.end());
        const double var = s[n - j - 1];
        const double m = std::accumulate(s.end() - j, s.end(), 0.0) / j;
        CHECK(
            ru - c ==
            doctest::Approx(j * (m - var) * (1 - f) / ((j + f) * (j + 1))).epsilon(1e-5).scale(1));
        CHECK(c <= ru + 1e-5);
      }
    }
  }
}

TEST_CASE("worst_case, mean, mean_variance, entropic, chance: exact small cases") {
  CHECK(rho("worst_case", "", Values{-3, -1, -2}) == -1.f);
  CHECK(rho("worst_case", "", Values{}) == 0.f);
  CHECK(rho("mean", "", Values{1, 2, 3, 6}) == 3.f);

  // population std of {1, 2, 3, 4} is sqrt(1.25)
  CHECK(rho("mean_variance", "kappa = 2", Values{1, 2, 3, 4}) ==
        doctest::Approx(2.5 + 2 * std::sqrt(1.25)));
  CHECK(rho("mean_variance", "kappa = 0", Values{1, 2, 3, 4}) == doctest::Approx(2.5));
  CHECK(rho("mean_variance", "kappa = 3", Values{4.25f}) == 4.25f);     // N = 1
  CHECK(rho("mean_variance", "kappa = 3", Values(5, -1.5f)) == -1.5f);  // all equal
  // documented: monotone only for kappa <= 1 / sqrt(N - 1)
  CHECK(rho("mean_variance", "kappa = 2", Values{0, 1}) == doctest::Approx(1.5));
  CHECK(rho("mean_variance", "kappa = 2", Values{1, 1}) == 1.f);

  CHECK(rho("entropic", "theta = 1", Values{0, 1}) ==
        doctest::Approx(std::log((1 + std::exp(1.0)) / 2)));
  CHECK(rho("entropic", "theta = 1", Values{1000, 0}) ==
        doctest::Approx(1000 - std::log(2.0)));  // exp(1000) would overflow
  CHECK(rho("entropic", "theta = 1000", Values{0, 1, 2}) ==
        doctest::Approx(2 - std::log(3.0) / 1000).epsilon(1e-6));
  Values ten(10);
  std::iota(ten.begin(), ten.end(), 1.f);
  // theta -> 0: mean + theta var / 2 (population var of 1..10 is 8.25)
  CHECK(rho("entropic", "theta = 1e-4", ten) ==
        doctest::Approx(5.5 + 1e-4 * 8.25 / 2).epsilon(1e-6));
  CHECK(rho("entropic", "theta = 3", Values{2.5f}) == 2.5f);     // N = 1
  CHECK(rho("entropic", "theta = 0.1", Values(6, 7.f)) == 7.f);  // all equal

  const Values v = {0.1f, 0.6f, 0.4f, 0.9f, 0.5f};
  const Values peaks = {0.7f, 0.1f, 0.6f, 0.2f, 0.5f};
  CHECK(rho("chance", "mode = \"total\"\nthreshold = 0.5", v, peaks) == doctest::Approx(0.4));
  CHECK(rho("chance", "mode = \"any_step\"\nthreshold = 0.5", v, peaks) == doctest::Approx(0.4));
  CHECK(rho("chance", "mode = \"any_step\"\nthreshold = 0.65", v, peaks) == doctest::Approx(0.2));
  CHECK(rho("chance", "mode = \"total\"\nthreshold = 0.65", v, peaks) == doctest::Approx(0.2));
  CHECK(rho("chance", "mode = \"total\"\nthreshold = 2", v, peaks) == 0.f);
  CHECK(rho("chance", "mode = \"total\"\nthreshold = -1", v, peaks) == 1.f);
  CHECK(rho("chance", "", Values{}) == 0.f);
}

TEST_CASE("risk parameters out of range are rejected with the key named") {
  using ramppi::ConfigError;
  CHECK_THROWS_WITH_AS(risk_plugin("cvar", "alpha = 1.0"), doctest::Contains("alpha"), ConfigError);
  CHECK_THROWS_WITH_AS(risk_plugin("var", "alpha = 0.0"), doctest::Contains("alpha"), ConfigError);
  CHECK_THROWS_WITH_AS(risk_plugin("entropic", "theta = 0.0"), doctest::Contains("theta"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(risk_plugin("mean_variance", "kappa = -1.0"), doctest::Contains("kappa"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(risk_plugin("chance", "mode = \"sometimes\""), doctest::Contains("mode"),
                       ConfigError);
}

// ---- closed forms on large samples ---------------------------------------------------------

TEST_CASE("var and cvar of normal, uniform and exponential samples match the closed forms") {
  // SE(VaR) = sqrt(alpha (1 - alpha) / N) / f(VaR) (sample quantile);
  // SE(CVaR) = sqrt((Var_tail + alpha (CVaR - VaR)^2) / ((1 - alpha) N)) (influence function
  // of VaR + E[(L - VaR)+] / (1 - alpha)).
  unsigned long long seed = 20240601;
  for (const Dist& d : distributions()) {
    const Values v = draw(d, kBigN, seed++);
    for (double alpha : {0.5, 0.9, 0.99}) {
      CAPTURE(d.name);
      CAPTURE(alpha);
      const double q = d.quantile(alpha), cv = d.cvar(alpha);
      const double se_var = std::sqrt(alpha * (1 - alpha) / kBigN) / d.pdf(q);
      const double se_cvar = std::sqrt((d.tail_var(alpha) + alpha * (cv - q) * (cv - q)) /
                                       ((1 - alpha) * kBigN));
      CHECK(std::abs(rho("var", alpha_param(alpha), v) - q) <= kSigmas * se_var);
      CHECK(std::abs(rho("cvar", alpha_param(alpha), v) - cv) <= kSigmas * se_cvar);
    }
  }
}

TEST_CASE("chance: the fraction of unsafe rollouts estimates P(unsafe)") {
  // SE = sqrt(p (1 - p) / N) for a binomial fraction.
  auto se = [](double p) { return std::sqrt(p * (1 - p) / kBigN); };
  const Values z = normal_sample(0, 1, kBigN, 5);
  const double p_total = 1 - norm_cdf(1.5);
  CHECK(std::abs(rho("chance", "mode = \"total\"\nthreshold = 1.5", z) - p_total) <=
        kSigmas * se(p_total));
  // any_step: 5 steps with per-step risk cost ~ U(0, 1); P(max > 0.8) = 1 - 0.8^5, and the
  // total L = sum of the 5 costs has P(L > 2.5) = 1/2 by symmetry.
  std::mt19937_64 g(6);
  Values total(kBigN), peak(kBigN);
  for (int n = 0; n < kBigN; ++n) {
    double s = 0, m = 0;
    for (int k = 0; k < 5; ++k) {
      const double l = u01(g);
      s += l;
      m = std::max(m, l);
    }
    total[n] = static_cast<float>(s);
    peak[n] = static_cast<float>(m);
  }
  const double p_any = 1 - std::pow(0.8, 5);
  CHECK(std::abs(rho("chance", "mode = \"any_step\"\nthreshold = 0.8", total, peak) - p_any) <=
        kSigmas * se(p_any));
  CHECK(std::abs(rho("chance", "mode = \"total\"\nthreshold = 2.5", total, peak) - 0.5) <=
        kSigmas * se(0.5));
}

TEST_CASE("entropic of a normal sample is mu + theta sigma^2 / 2") {
  // Delta method: SE = sqrt(exp(theta^2 sigma^2) - 1) / (theta sqrt(N)).
  const double mu = 2, sigma = 1;
  const Values v = normal_sample(mu, sigma, kBigN, 7);
  for (double theta : {0.5, 1.0}) {
    CAPTURE(theta);
    const double se = std::sqrt(std::exp(theta * theta * sigma * sigma) - 1) /
                      (theta * std::sqrt(kBigN));
    CHECK(std::abs(rho("entropic", "theta = " + std::to_string(theta), v) -
                   (mu + theta * sigma * sigma / 2)) <= kSigmas * se);
  }
}

TEST_CASE("mean_variance of a normal sample is mu + kappa sigma") {
  // SE = sigma sqrt((1 + kappa^2 / 2) / N): the sample mean and std are independent for a
  // normal, with variances sigma^2 / N and sigma^2 / (2N).
  const double mu = -1, sigma = 2, kappa = 2;
  const Values v = normal_sample(mu, sigma, kBigN, 8);
  CHECK(std::abs(rho("mean_variance", "kappa = 2", v) - (mu + kappa * sigma)) <=
        kSigmas * sigma * std::sqrt((1 + kappa * kappa / 2) / kBigN));
}

TEST_CASE("cvar at alpha -> 0 is the mean; worst_case >= cvar >= var, cvar >= mean") {
  std::mt19937_64 g(9);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + static_cast<int>(u01(g) * 500);
    Values v(n);
    for (auto& x : v) x = static_cast<float>(std::exp(2 * u01(g)) - 3);
    CAPTURE(n);
    const float mean = rho("mean", "", v);
    CHECK(rho("cvar", "alpha = 1e-6", v) == doctest::Approx(mean).epsilon(1e-5));
    for (double alpha : {0.05, 0.5, 0.9, 0.97}) {
      CAPTURE(alpha);
      const float c = rho("cvar", alpha_param(alpha), v);
      CHECK(rho("worst_case", "", v) >= c);
      CHECK(c >= rho("var", alpha_param(alpha), v));
      CHECK(c >= mean - 1e-5f * (1 + std::abs(mean)));
    }
    const float e = rho("entropic", "theta = 0.7", v);
    CHECK(e >= mean - 1e-5f);
    CHECK(e <= rho("worst_case", "", v) + 1e-5f);
  }
}

// ---- declared properties of the shipped metrics -------------------------------------------
// What every risk plugin must do is checked over all of them in test_contract.cpp; these are
// the further properties each shipped metric's doc claims (docs/risk-metrics.md).

namespace {
struct RiskProperties {
  bool translation;  // rho(L + c) = rho(L) + c
  bool homogeneous;  // rho(c L) = c rho(L), c > 0
  bool monotone;     // L <= L' elementwise => rho(L) <= rho(L')
  bool location;     // min L <= rho <= max L (so N = 1 and all-equal inputs return that value)
};
const std::map<std::string, RiskProperties> kRiskContract = {
    {"cvar", {true, true, true, true}},
    {"var", {true, true, true, true}},
    {"mean", {true, true, true, true}},
    {"worst_case", {true, true, true, true}},
    {"entropic", {true, false, true, true}},
    {"mean_variance", {true, true, false, false}},  // documented: not monotone
    {"chance", {false, false, true, false}},        // a probability in [0, 1]
};
}  // namespace

TEST_CASE("declared properties of every shipped risk metric") {
  std::mt19937_64 g(12);
  auto random_costs = [&](int n) {
    Values v(n);
    for (auto& x : v) x = static_cast<float>(0.5 + norm_quantile(u01(g)));
    return v;
  };
  for (const auto& [name, props] : kRiskContract) {
    CAPTURE(name);
    const auto inst = risk_plugin(name);
    for (int trial = 0; trial < 10; ++trial) {
      const int n = trial == 0 ? 1 : 1 + static_cast<int>(u01(g) * 400);
      CAPTURE(n);
      const Values v = random_costs(n);
      const float r = rho(inst, v, v);
      const float scale = 1 + std::abs(r);
      REQUIRE(std::isfinite(r));
      const float lo = *std::min_element(v.begin(), v.end());
      const float hi = *std::max_element(v.begin(), v.end());
      if (props.location) {
        CHECK(r >= lo - 1e-5f * scale);
        CHECK(r <= hi + 1e-5f * scale);
        CHECK(rho(inst, Values(n, lo), Values(n, lo)) == doctest::Approx(lo).epsilon(1e-6));
      }
      if (props.translation)
        for (float c : {-3.5f, 10.f}) {
          Values s = v;
          for (auto& x : s) x += c;
          CHECK(rho(inst, s, s) == doctest::Approx(r + c).epsilon(2e-6).scale(scale + std::abs(c)));
        }
      if (props.homogeneous)
        for (float c : {0.5f, 3.f}) {
          Values s = v;
          for (auto& x : s) x *= c;
          CHECK(rho(inst, s, s) == doctest::Approx(c * r).epsilon(2e-6).scale(c * scale));
        }
      if (props.monotone) {
        Values s = v;
        for (auto& x : s) x += u01(g) < 0.5 ? 0.f : static_cast<float>(u01(g));
        CHECK(rho(inst, s, s) >= r - 1e-6f * scale);
      }
    }
  }
}
