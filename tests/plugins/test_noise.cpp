// Disturbance (noise) plugins: moments, bounds, rates and shapes on large fixed-seed batches,
// parameter validation. What every noise plugin must do (determinism, keys, zero mean) is
// checked over all of them in test_contract.cpp.
//
// Statistical tolerances are 5 standard errors (SE) of the sample statistic at the batch
// size used (stated per check). The draws are Philox streams keyed by (seed, purpose,
// iteration, sample, rollout, step), so every run sees the same numbers; for a random seed a
// 5-SE check would fail with probability 5.7e-7.
#include <doctest/doctest.h>

#include <ramppi/error.hpp>
#include <ramppi/plugin_host.hpp>
#include <ramppi/sdk/philox.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace {

constexpr int kDraws = 100000;
constexpr double kSigmas = 5.0;
constexpr double kPiD = 3.14159265358979323846;

ramppi::PluginHost& host() {
  static ramppi::PluginHost h;
  return h;
}

ramppi::PluginInstance noise(const std::string& name, const std::string& params, int dim) {
  return host().instantiate(name, ramppi::PluginKind::Noise, params,
                            ramppi::ValidateContext{dim, 2});
}

// count draws of dimension dim; draw i uses rollout index rollout0 + i.
std::vector<float> draws(const ramppi::PluginInstance& p, int dim, int count = kDraws,
                         unsigned long long seed = 7, unsigned iteration = 0, unsigned sample = 0,
                         unsigned rollout0 = 0, unsigned step = 0,
                         unsigned purpose = ramppi::kRngDisturbance) {
  std::vector<float> w(static_cast<size_t>(count) * dim);
  p.sample_noise(dim, count, seed, purpose, iteration, sample, rollout0, step, w.data());
  return w;
}

struct Moments {
  std::vector<double> mean, var;  // per component, population variance
  double cov(const std::vector<float>& w, int dim, int i, int j) const {
    const int n = static_cast<int>(w.size()) / dim;
    double s = 0;
    for (int k = 0; k < n; ++k) s += (w[k * dim + i] - mean[i]) * (w[k * dim + j] - mean[j]);
    return s / n;
  }
};

Moments moments(const std::vector<float>& w, int dim) {
  const int n = static_cast<int>(w.size()) / dim;
  Moments m{std::vector<double>(dim, 0.0), std::vector<double>(dim, 0.0)};
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < dim; ++i) m.mean[i] += w[k * dim + i];
  for (int i = 0; i < dim; ++i) m.mean[i] /= n;
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < dim; ++i) m.var[i] += std::pow(w[k * dim + i] - m.mean[i], 2);
  for (int i = 0; i < dim; ++i) m.var[i] /= n;
  return m;
}

// SE of a sample variance: sqrt((E x^4 - sigma^4) / n) for a zero-mean x.
double se_var(double fourth_moment, double variance, int n) {
  return std::sqrt((fourth_moment - variance * variance) / n);
}

double norm2(const float* w, int dim) {
  double s = 0;
  for (int i = 0; i < dim; ++i) s += static_cast<double>(w[i]) * w[i];
  return std::sqrt(s);
}

// P(|T| < 1) for Student-t with nu degrees of freedom, by Simpson's rule on [-1, 1].
double t_within_one(double nu) {
  const double c = std::exp(std::lgamma((nu + 1) / 2) - std::lgamma(nu / 2)) / std::sqrt(nu * kPiD);
  auto f = [&](double t) { return c * std::pow(1 + t * t / nu, -(nu + 1) / 2); };
  const int m = 2000;
  double s = f(-1) + f(1);
  for (int k = 1; k < m; ++k) s += (k % 2 ? 4 : 2) * f(-1 + 2.0 * k / m);
  return s * (2.0 / m) / 3;
}

double fraction_within_one(const std::vector<float>& w) {
  int c = 0;
  for (float x : w) c += std::abs(x) < 1.f;
  return static_cast<double>(c) / w.size();
}

}  // namespace

TEST_CASE("test helper: Simpson's P(|T| < 1) matches the closed forms for nu = 1, 2, 3") {
  CHECK(t_within_one(1) == doctest::Approx(0.5).epsilon(1e-10));
  CHECK(t_within_one(2) == doctest::Approx(1 / std::sqrt(3.0)).epsilon(1e-10));
  CHECK(t_within_one(3) ==
        doctest::Approx((2 / kPiD) * (std::sqrt(3.0) / 4 + kPiD / 6)).epsilon(1e-10));
}

// ---- gaussian ------------------------------------------------------------------------------

TEST_CASE("gaussian: per-component std, mean 0, and the normal shape") {
  // SE(mean) = sigma / sqrt(n); SE(var) = sigma^2 sqrt(2 / n) (E x^4 = 3 sigma^4);
  // SE(cov_ij) = sigma_i sigma_j / sqrt(n); SE of the fraction within 1 sigma: binomial.
  const int dim = 6;
  const std::vector<double> sd = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const auto w = draws(noise("gaussian", "std = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]", dim), dim);
  const Moments m = moments(w, dim);
  for (int i = 0; i < dim; ++i) {
    CAPTURE(i);
    CHECK(std::abs(m.mean[i]) <= kSigmas * sd[i] / std::sqrt(kDraws));
    CHECK(std::abs(m.var[i] - sd[i] * sd[i]) <= kSigmas * sd[i] * sd[i] * std::sqrt(2.0 / kDraws));
    for (int j = 0; j < i; ++j)
      CHECK(std::abs(m.cov(w, dim, i, j)) <= kSigmas * sd[i] * sd[j] / std::sqrt(kDraws));
  }
  const auto z = draws(noise("gaussian", "", 1), 1);  // default std = [1]
  const double p = std::erf(1 / std::sqrt(2.0));      // 0.6827
  CHECK(std::abs(fraction_within_one(z) - p) <= kSigmas * std::sqrt(p * (1 - p) / kDraws));
  const Moments m1 = moments(z, 1);
  CHECK(std::abs(m1.var[0] - 1) <= kSigmas * std::sqrt(2.0 / kDraws));
}

TEST_CASE("gaussian: chol gives cov = diag(std) C C^T diag(std)") {
  // Wishart: SE(cov_ij) = sqrt((S_ii S_jj + S_ij^2) / n).
  const int dim = 2;
  struct Case {
    std::string params;
    double s[2][2];
  };
  const Case cases[] = {
      {"chol = [[1.0, 0.0], [0.5, 2.0]]", {{1, 0.5}, {0.5, 4.25}}},
      {"chol = [1.0, 0.0, 0.5, 2.0]\nstd = [2.0, 1.0]", {{4, 1}, {1, 4.25}}},
  };
  for (const Case& c : cases) {
    CAPTURE(c.params);
    const auto w = draws(noise("gaussian", c.params, dim), dim);
    const Moments m = moments(w, dim);
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j <= i; ++j) {
        const double se = std::sqrt((c.s[i][i] * c.s[j][j] + c.s[i][j] * c.s[i][j]) / kDraws);
        CHECK(std::abs(m.cov(w, dim, i, j) - c.s[i][j]) <= kSigmas * se);
      }
  }
}

TEST_CASE("gaussian: bad std or chol is rejected, naming the field") {
  using ramppi::ConfigError;
  CHECK_THROWS_WITH_AS(noise("gaussian", "std = [1.0, 2.0, 3.0]", 6), doctest::Contains("std"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(noise("gaussian", "std = [-1.0]", 6), doctest::Contains("std"), ConfigError);
  CHECK_THROWS_WITH_AS(noise("gaussian", "chol = [1.0, 0.3, 0.0, 1.0]", 2),
                       doctest::Contains("lower-triangular"), ConfigError);
  CHECK_THROWS_WITH_AS(noise("gaussian", "chol = [1.0, 0.0, 1.0]", 2), doctest::Contains("chol"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(noise("gaussian", "chol = [-1.0, 0.0, 0.0, 1.0]", 2),
                       doctest::Contains("diagonal"), ConfigError);
}

// ---- uniform -------------------------------------------------------------------------------

TEST_CASE("uniform: bounds, mean (lo + hi) / 2, variance (hi - lo)^2 / 12") {
  // For U(lo, hi), h = hi - lo: SE(mean) = h / sqrt(12 n); E (x - mu)^4 = h^4 / 80, so
  // SE(var) = h^2 sqrt((1/80 - 1/144) / n).
  const int dim = 3;
  const double lo[] = {0, -2, 5}, hi[] = {1, 2, 5};
  const auto w = draws(noise("uniform", "lo = [0.0, -2.0, 5.0]\nhi = [1.0, 2.0, 5.0]", dim), dim);
  const Moments m = moments(w, dim);
  for (int i = 0; i < dim; ++i) {
    CAPTURE(i);
    const double h = hi[i] - lo[i];
    float mn = 1e30f, mx = -1e30f;
    for (int k = 0; k < kDraws; ++k) {
      mn = std::min(mn, w[k * dim + i]);
      mx = std::max(mx, w[k * dim + i]);
    }
    CHECK(mn >= lo[i]);
    CHECK(mx <= hi[i]);
    // the extremes come close: P(min - lo > 1e-3 h) = (1 - 1e-3)^n = e^-100
    CHECK(mn - lo[i] <= 1e-3 * h);
    CHECK(hi[i] - mx <= 1e-3 * h);
    CHECK(std::abs(m.mean[i] - (lo[i] + hi[i]) / 2) <=
          kSigmas * h / std::sqrt(12.0 * kDraws) + 1e-7);
    CHECK(std::abs(m.var[i] - h * h / 12) <=
          kSigmas * h * h * std::sqrt((1.0 / 80 - 1.0 / 144) / kDraws) + 1e-7);
  }
  const auto d = draws(noise("uniform", "", 4), 4);  // default [-1, 1]
  for (float x : d) REQUIRE((x >= -1.f && x <= 1.f));
  CHECK(std::abs(moments(d, 4).var[2] - 1.0 / 3) <=
        kSigmas * 4 * std::sqrt((1.0 / 80 - 1.0 / 144) / kDraws));
}

TEST_CASE("uniform: bad bounds are rejected") {
  using ramppi::ConfigError;
  CHECK_THROWS_WITH_AS(noise("uniform", "lo = [1.0]\nhi = [0.0]", 3), doctest::Contains("lo"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(noise("uniform", "lo = [0.0, 0.0]", 3), doctest::Contains("lo has 2"),
                       ConfigError);
}

// ---- impulse -------------------------------------------------------------------------------

TEST_CASE("impulse: jump rate p, jump norm a, zero otherwise") {
  // SE of the jump fraction: sqrt(p (1 - p) / n).
  const int dim = 6;
  const auto w = draws(noise("impulse", "", dim), dim);  // p = 0.02, a = 0.45
  int jumps = 0;
  for (int k = 0; k < kDraws; ++k) {
    const double r = norm2(&w[k * dim], dim);
    if (r > 0) {
      ++jumps;
      CHECK(r == doctest::Approx(0.45).epsilon(1e-5));
    }
  }
  const double p = 0.02;
  CHECK(std::abs(static_cast<double>(jumps) / kDraws - p) <=
        kSigmas * std::sqrt(p * (1 - p) / kDraws));
  for (float x : draws(noise("impulse", "p = 0.0", dim), dim, 1000)) REQUIRE(x == 0.f);
}

TEST_CASE("impulse: directions are uniform on the sphere of the chosen components") {
  // For u uniform on the unit sphere in d dims: E u_i = 0, Var u_i = 1/d; E u_i^2 = 1/d with
  // Var u_i^2 = 2 (d - 1) / (d^2 (d + 2)); E u_i u_j = 0 with Var = 1 / (d (d + 2)). Those
  // hold for any sign-symmetric exchangeable direction (a normalised cube draw too), so also
  // E u_i^4 = 3 / (d (d + 2)) with Var u_i^4 = 105 / (d (d + 2)(d + 4)(d + 6)) - (E u_i^4)^2.
  for (int d : {2, 6}) {
    CAPTURE(d);
    const int dim = 6;
    const std::string params = d == 2 ? "p = 1.0\na = 2.0\ncomponents = [3, 1]"
                                      : "p = 1.0\na = 2.0";
    const auto w = draws(noise("impulse", params, dim), dim);
    std::vector<int> comps = d == 2 ? std::vector<int>{3, 1} : std::vector<int>{0, 1, 2, 3, 4, 5};
    std::vector<float> u(static_cast<size_t>(kDraws) * d);
    for (int k = 0; k < kDraws; ++k) {
      REQUIRE(norm2(&w[k * dim], dim) == doctest::Approx(2.0).epsilon(1e-5));
      for (int i = 0; i < dim; ++i)
        if (std::find(comps.begin(), comps.end(), i) == comps.end()) REQUIRE(w[k * dim + i] == 0.f);
      for (int c = 0; c < d; ++c) u[k * d + c] = w[k * dim + comps[c]] / 2.f;
    }
    const Moments m = moments(u, d);
    for (int i = 0; i < d; ++i) {
      CAPTURE(i);
      CHECK(std::abs(m.mean[i]) <= kSigmas * std::sqrt(1.0 / (d * kDraws)));
      CHECK(std::abs(m.var[i] - 1.0 / d) <=
            kSigmas * std::sqrt(2.0 * (d - 1) / (d * d * (d + 2.0)) / kDraws) + 1e-4);
      for (int j = 0; j < i; ++j)
        CHECK(std::abs(m.cov(u, d, i, j)) <= kSigmas * std::sqrt(1.0 / (d * (d + 2.0) * kDraws)));
      double m4 = 0;
      for (int k = 0; k < kDraws; ++k) m4 += std::pow(u[k * d + i], 4);
      m4 /= kDraws;
      const double e4 = 3.0 / (d * (d + 2.0)), e8 = 105.0 / (d * (d + 2.0) * (d + 4.0) * (d + 6.0));
      CHECK(std::abs(m4 - e4) <= kSigmas * std::sqrt((e8 - e4 * e4) / kDraws));
    }
  }
}

TEST_CASE("impulse: the direction does not depend on p (common random numbers)") {
  const int dim = 4;
  const auto always = draws(noise("impulse", "p = 1.0", dim), dim, 5000);
  const auto rare = draws(noise("impulse", "p = 0.1", dim), dim, 5000);
  int jumps = 0;
  for (int k = 0; k < 5000; ++k)
    if (norm2(&rare[k * dim], dim) > 0) {
      ++jumps;
      CHECK(std::memcmp(&rare[k * dim], &always[k * dim], dim * sizeof(float)) == 0);
    }
  CHECK(jumps > 300);
}

TEST_CASE("impulse: bad components are rejected") {
  using ramppi::ConfigError;
  CHECK_THROWS_WITH_AS(noise("impulse", "components = [6]", 6), doctest::Contains("components"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(noise("impulse", "components = [0.5]", 6), doctest::Contains("integer"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(noise("impulse", "components = [1, 1]", 6), doctest::Contains("twice"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(noise("impulse", "p = 1.5", 6), doctest::Contains("p"), ConfigError);
}

// ---- none ------------------------------------------------------------------------------------

TEST_CASE("none: always zero") {
  for (int dim : {1, 6, 16})
    for (float x : draws(noise("none", "", dim), dim, 1000)) REQUIRE(x == 0.f);
}

// ---- student_t -------------------------------------------------------------------------------

TEST_CASE("student_t: variance sigma^2 nu / (nu - 2) for nu > 2, real nu") {
  // E t^4 = 3 nu^2 / ((nu - 2)(nu - 4)) for nu > 4, so SE(var) = sqrt((E t^4 - var^2) / n)
  // (times sigma^4); SE(mean) = sqrt(var / n).
  struct Case {
    double nu, scale;
  };
  for (const Case c : {Case{10, 1}, Case{6.5, 1}, Case{10, 2}, Case{200, 0.5}}) {
    CAPTURE(c.nu);
    CAPTURE(c.scale);
    const int dim = 3;
    const auto w =
        draws(noise("student_t",
                    "nu = " + std::to_string(c.nu) + "\nsigma = [" + std::to_string(c.scale) + "]",
                    dim),
              dim);
    const Moments m = moments(w, dim);
    const double s2 = c.scale * c.scale;
    const double var = s2 * c.nu / (c.nu - 2);
    const double m4 = s2 * s2 * 3 * c.nu * c.nu / ((c.nu - 2) * (c.nu - 4));
    for (int i = 0; i < dim; ++i) {
      CAPTURE(i);
      CHECK(std::abs(m.mean[i]) <= kSigmas * std::sqrt(var / kDraws));
      CHECK(std::abs(m.var[i] - var) <= kSigmas * se_var(m4, var, kDraws));
    }
  }
}

TEST_CASE("student_t: P(|T| < 1) matches the t distribution, including nu < 2") {
  // nu < 2 uses the Gamma(shape < 1) boost path; SE of a fraction: binomial.
  for (double nu : {0.5, 1.0, 1.5, 2.0, 3.0, 6.5}) {
    CAPTURE(nu);
    const auto w = draws(noise("student_t", "nu = " + std::to_string(nu), 1), 1);
    const double p = t_within_one(nu);
    CHECK(std::abs(fraction_within_one(w) - p) <= kSigmas * std::sqrt(p * (1 - p) / kDraws));
  }
  for (float x : draws(noise("student_t", "nu = 0.05", 4), 4, 20000)) REQUIRE(std::isfinite(x));
}

TEST_CASE("student_t: bad parameters are rejected") {
  using ramppi::ConfigError;
  CHECK_THROWS_WITH_AS(noise("student_t", "nu = 0.0", 6), doctest::Contains("nu"), ConfigError);
  CHECK_THROWS_WITH_AS(noise("student_t", "sigma = [1.0, 2.0]", 6), doctest::Contains("sigma"),
                       ConfigError);
}

// ---- mixture ---------------------------------------------------------------------------------

TEST_CASE("mixture: moments are the weighted moments of the components") {
  // var = sum_c pi_c var_c, E x^4 = sum_c pi_c m4_c for zero-mean components;
  // SE(var) = sqrt((E x^4 - var^2) / n).
  struct Case {
    std::string params;
    double var, m4;
  };
  const Case cases[] = {
      {"", 1.0, 3.0},  // default: N(0, 1)
      {"gaussian_weight = 0.9\ngaussian_std = [0.1]\nuniform_weight = 0.1", 0.9 * 0.01 + 0.1 / 3,
       0.9 * 3e-4 + 0.1 / 5},
      {"gaussian_weight = 9.0\ngaussian_std = [0.1]\nuniform_weight = 1.0",  // unnormalised
       0.9 * 0.01 + 0.1 / 3, 0.9 * 3e-4 + 0.1 / 5},
      {"gaussian_weight = 0.5\ngaussian_std = [2.0]\nstudent_t_weight = 0.5\nstudent_t_nu = 10.0",
       0.5 * 4 + 0.5 * 1.25, 0.5 * 48 + 0.5 * 6.25},
      {"gaussian_weight = 0.0\nnone_weight = 0.75\nuniform_weight = 0.25\nuniform_lo = [-3.0]\n"
       "uniform_hi = [3.0]",
       0.25 * 3, 0.25 * 81 / 5},
  };
  for (const Case& c : cases) {
    CAPTURE(c.params);
    const int dim = 3;
    const auto w = draws(noise("mixture", c.params, dim), dim);
    const Moments m = moments(w, dim);
    for (int i = 0; i < dim; ++i) {
      CAPTURE(i);
      CHECK(std::abs(m.mean[i]) <= kSigmas * std::sqrt(c.var / kDraws));
      CHECK(std::abs(m.var[i] - c.var) <= kSigmas * se_var(c.m4, c.var, kDraws));
    }
  }
}

TEST_CASE("mixture: component choice by weight; impulses keep their norm and components") {
  // SE of the fraction of impulse draws: binomial with p = 0.3.
  const int dim = 4;
  const auto w = draws(noise("mixture",
                             "gaussian_weight = 0.0\nnone_weight = 0.7\nimpulse_weight = 0.3\n"
                             "impulse_a = 0.45\nimpulse_components = [0, 2]",
                             dim),
                       dim);
  int jumps = 0;
  for (int k = 0; k < kDraws; ++k) {
    const double r = norm2(&w[k * dim], dim);
    REQUIRE(w[k * dim + 1] == 0.f);
    REQUIRE(w[k * dim + 3] == 0.f);
    if (r > 0) {
      ++jumps;
      CHECK(r == doctest::Approx(0.45).epsilon(1e-5));
    }
  }
  CHECK(std::abs(jumps / double(kDraws) - 0.3) <= kSigmas * std::sqrt(0.3 * 0.7 / kDraws));
}

TEST_CASE("mixture: bad parameters are rejected") {
  using ramppi::ConfigError;
  CHECK_THROWS_WITH_AS(noise("mixture", "gaussian_weight = 0.0", 3), doctest::Contains("weights"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(noise("mixture", "uniform_weight = -1.0", 3),
                       doctest::Contains("uniform_weight"), ConfigError);
  CHECK_THROWS_WITH_AS(noise("mixture", "uniform_lo = [2.0]", 3), doctest::Contains("uniform_lo"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(noise("mixture", "gaussian_std = [1.0, 1.0]", 3),
                       doctest::Contains("gaussian_std"), ConfigError);
  CHECK_THROWS_WITH_AS(noise("mixture", "impulse_components = [3]", 3),
                       doctest::Contains("impulse_components"), ConfigError);
}
