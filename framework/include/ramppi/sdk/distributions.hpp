// ramppi SDK: distributions drawn from an RngStream, for noise plugins (host and device).
//
// One definition of each draw that several plugins make, so that a plugin and a mixture
// component with the same parameters use the same operations in the same order. Plain
// RAMPPI_HD functions over floats: the CUDA backend's generated source gets them through
// philox.hpp, which includes this header. Standard normals are RngStream::normal()
// (Box-Muller pairs, philox.hpp).
#pragma once
#include "philox.hpp"

namespace ramppi {

// Entry i of a per-component list given as 1 entry (every component) or one per component.
RAMPPI_HD inline float per_component(const float* v, int n, int i) { return n == 1 ? v[0] : v[i]; }

// U(lo, hi): lo + (hi - lo) u with u = rng.uniform(), clamped so that rounding never leaves
// [lo, hi]. One uniform.
RAMPPI_HD inline float uniform_draw(RngStream& rng, float lo, float hi) {
  return fminf(fmaxf(lo + (hi - lo) * rng.uniform(), lo), hi);
}

// uniform_draw where m holds; nothing drawn where it does not (RngStream::uniform(m)).
RAMPPI_HD inline float uniform_draw(RngStream& rng, float lo, float hi, bool m) {
  return fminf(fmaxf(lo + (hi - lo) * rng.uniform(m), lo), hi);
}

// log G for G ~ Gamma(shape, 1), shape > 0, by Marsaglia and Tsang (2000), as two terms:
// log G = core + boost. For shape < 1, Gamma(shape) = Gamma(shape + 1) U^(1 / shape):
// boost = log(U) / shape (one uniform, drawn first) and core is the log of a
// Gamma(shape + 1) draw; else boost = 0. Kept in logs so that it cannot underflow. The
// rejection loop (one normal and, when 1 + c x > 0, one uniform per try) accepts with
// probability > 0.95; after 16 rejections (probability < 1e-20) core = log(d),
// d = shape - 1/3 (about the median), so one draw stays below ~40 uniforms.
struct LogGammaTerms {
  float core;
  float boost;
};
RAMPPI_HD inline LogGammaTerms log_gamma_terms(RngStream& rng, float shape) {
  LogGammaTerms r;
  r.boost = 0.f;
  if (shape < 1.f) {
    r.boost = logf(rng.uniform()) / shape;
    shape += 1.f;
  }
  const float d = shape - 1.f / 3.f;
  const float c = 1.f / sqrtf(9.f * d);
  r.core = logf(d);
  for (int tries = 0; tries < 16; ++tries) {
    const float x = rng.normal();
    const float t = 1.f + c * x;
    if (t <= 0.f) continue;
    const float v = t * t * t;
    const float u = rng.uniform();
    if (u < 1.f - 0.0331f * x * x * x * x || logf(u) < 0.5f * x * x + d * (1.f - v + logf(v))) {
      r.core = logf(d * v);
      break;
    }
  }
  return r;
}

// log_gamma_terms where m holds; nothing drawn (and core = boost = 0) where it does not.
RAMPPI_HD inline LogGammaTerms log_gamma_terms(RngStream& rng, float shape, bool m) {
  if (!m) return LogGammaTerms{0.f, 0.f};
  return log_gamma_terms(rng, shape);
}

// log G, G ~ Gamma(shape, 1): core + boost of log_gamma_terms.
RAMPPI_HD inline float log_gamma_draw(RngStream& rng, float shape) {
  const LogGammaTerms g = log_gamma_terms(rng, shape);
  return g.core + g.boost;
}

// The Student-t factor sqrt(nu / X) from log X, X ~ chi-square(nu); the exponent is capped
// at 80 (e^80 = 5.5e34) so that the factor stays finite.
RAMPPI_HD inline float student_t_factor(float nu, float log_chi2) {
  return expf(fminf(0.5f * (logf(nu) - log_chi2), 80.f));
}

// Student-t with nu > 0 degrees of freedom (any real nu): z sqrt(nu / X), z = rng.normal()
// drawn first, then X = 2 G, G ~ Gamma(nu / 2) (log X = ln 2 + log G).
RAMPPI_HD inline float student_t_draw(RngStream& rng, float nu) {
  const float z = rng.normal();
  const float log_chi2 = 0.69314718f + log_gamma_draw(rng, 0.5f * nu);  // chi2 = 2 Gamma
  return z * student_t_factor(nu, log_chi2);
}

// A direction uniform on the unit sphere of R^m, m <= kMaxStateDim: writes n ~ N(0, I_m) to
// z[0 .. m) (exactly m normals) and returns radius / |n|, so that the point
// (radius / |n|) n lies on the sphere of that radius (scatter_components applies the factor).
// Returns 0 for m = 0. (|n| = 0 cannot happen with RngStream's normals, each of which is
// non-zero; it would give the point radius e_0.)
RAMPPI_HD inline float sphere_normals(RngStream& rng, int m, float radius, float* z) {
  float norm2 = 0.f;
  for (int c = 0; c < m; ++c) {
    z[c] = rng.normal();
    norm2 += z[c] * z[c];
  }
  if (m == 0) return 0.f;
  if (!(norm2 > 0.f)) {
    z[0] = 1.f;
    norm2 = 1.f;
  }
  return radius / sqrtf(norm2);
}

// sphere_normals where `mask` holds; nothing drawn (z = 0, the factor 0) where it does not.
RAMPPI_HD inline float sphere_normals(RngStream& rng, int m, float radius, float* z, bool mask) {
  if (!mask) {
    for (int c = 0; c < m; ++c) z[c] = 0.f;
    return 0.f;
  }
  return sphere_normals(rng, m, radius, z);
}

// How many components a list of state indices selects: its length, or all dim when empty.
RAMPPI_HD inline int selected_count(int n_components, int dim) {
  return n_components > 0 ? n_components : dim;
}

// w[components[c]] = scale * v[c] for c < selected_count(n_components, dim), the indices
// given as floats (a config list, checked by check_state_indices in params.hpp); with no
// list, w[c] = scale * v[c]. Indices >= dim are skipped; other entries of w are left as they
// are.
RAMPPI_HD inline void scatter_components(const float* v, float scale, const float* components,
                                         int n_components, int dim, float* w) {
  const int m = selected_count(n_components, dim);
  for (int c = 0; c < m; ++c) {
    const int i = n_components > 0 ? static_cast<int>(components[c]) : c;
    if (i < dim) w[i] = scale * v[c];
  }
}

}  // namespace ramppi
