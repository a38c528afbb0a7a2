// The lane types of the CPU backend's fused kernels (cpu_fused_source.cpp): plugin math compiled
// with `float` read as LaneF runs kLanes rollouts at once, one per SIMD lane (16 in one AVX-512
// register, 8 in one AVX2 register).
//
// Compiled only into the generated kernel source, after <math.h> and the scalar SDK headers and
// before `#define float ramppi::LaneF`. What a plugin's math may use on lane values:
//   a pointer to data that is the same for every rollout (ctx.world's arrays) declared
//   `const auto*` (`const float*` would read as a LaneF pointer);
//   arithmetic + - * / (also with float operands), comparisons (giving a LaneM),
//   masks combined with && || ! (both sides evaluated), ramppi::choose(mask, a, b) for a
//   varying condition (an `if` or `?:` on a LaneM does not compile: the plugin then runs on the
//   per-call path), `if (ramppi::any_true(mask))` for a block computed only where a lane needs
//   it, sinf cosf sincosf atanf tanf expf logf sqrtf fabsf fmaxf fminf
//   floorf copysignf, clampf, ramppi::sincos_pi and sin_pi (half-turns), ramppi::gather and
//   gather_run (reads of shared tables at a per-lane index); uniform control flow
//   (on Params, loop counters, k) as written.
// sqrtf, fabsf, floorf, arithmetic and comparisons give the same bits as the scalar functions;
// sin, cos, atan, tan, exp and log are this file's own polynomials (Cephes' single-precision
// coefficients; a few ulp from glibc's, docs/benchmarks.md gives the measured agreement).
#pragma once
#include "ramppi/sdk/hd.hpp"  // sincos_of_reduced: one piece of code for a float and for lanes
#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace ramppi {

// 16 rollouts per register where the compiler targets AVX-512 (a zmm register), else 8 (AVX2's
// ymm, or two SSE registers). Every operation is per lane, so the width changes no result.
#if defined(__AVX512F__)
constexpr int kLanes = 16;
#else
constexpr int kLanes = 8;
#endif
typedef float LaneVf __attribute__((vector_size(4 * kLanes)));
typedef int LaneVi __attribute__((vector_size(4 * kLanes)));

struct LaneM;
struct LaneI;

// Eight floats.
struct LaneF {
  LaneVf v;
  LaneF() = default;
  LaneF(float s) : v(LaneVf{} + s) {}                       // NOLINT: a literal broadcasts
  LaneF(double s) : v(LaneVf{} + static_cast<float>(s)) {}  // NOLINT
  LaneF(int s) : v(LaneVf{} + static_cast<float>(s)) {}     // NOLINT
  explicit LaneF(LaneVf x) : v(x) {}
  LaneF& operator+=(LaneF o) {
    v += o.v;
    return *this;
  }
  LaneF& operator-=(LaneF o) {
    v -= o.v;
    return *this;
  }
  LaneF& operator*=(LaneF o) {
    v *= o.v;
    return *this;
  }
  LaneF& operator/=(LaneF o) {
    v /= o.v;
    return *this;
  }
  float operator[](int i) const { return v[i]; }
};

// Eight lane conditions (all bits set = true).
struct LaneM {
  LaneVi v;
};

// Eight ints (grid indices).
struct LaneI {
  LaneVi v;
  LaneI() = default;
  explicit LaneI(int s) : v(LaneVi{} + s) {}
  explicit LaneI(LaneVi x) : v(x) {}
  int operator[](int i) const { return v[i]; }
};

inline LaneF operator+(LaneF a, LaneF b) { return LaneF(a.v + b.v); }
inline LaneF operator-(LaneF a, LaneF b) { return LaneF(a.v - b.v); }
inline LaneF operator*(LaneF a, LaneF b) { return LaneF(a.v * b.v); }
inline LaneF operator/(LaneF a, LaneF b) { return LaneF(a.v / b.v); }
inline LaneF operator-(LaneF a) { return LaneF(-a.v); }
inline LaneF operator+(LaneF a) { return a; }
inline LaneM operator<(LaneF a, LaneF b) { return {a.v < b.v}; }
inline LaneM operator<=(LaneF a, LaneF b) { return {a.v <= b.v}; }
inline LaneM operator>(LaneF a, LaneF b) { return {a.v > b.v}; }
inline LaneM operator>=(LaneF a, LaneF b) { return {a.v >= b.v}; }
inline LaneM operator==(LaneF a, LaneF b) { return {a.v == b.v}; }
inline LaneM operator!=(LaneF a, LaneF b) { return {a.v != b.v}; }
inline LaneM operator&&(LaneM a, LaneM b) { return {a.v & b.v}; }
inline LaneM operator||(LaneM a, LaneM b) { return {a.v | b.v}; }
inline LaneM operator&&(bool a, LaneM b) { return {b.v & (a ? -1 : 0)}; }
inline LaneM operator&&(LaneM a, bool b) { return {a.v & (b ? -1 : 0)}; }
inline LaneM operator||(bool a, LaneM b) { return {b.v | (a ? -1 : 0)}; }
inline LaneM operator||(LaneM a, bool b) { return {a.v | (b ? -1 : 0)}; }
inline LaneM operator!(LaneM a) { return {~a.v}; }

inline LaneI operator+(LaneI a, LaneI b) { return LaneI(a.v + b.v); }
inline LaneI operator-(LaneI a, LaneI b) { return LaneI(a.v - b.v); }
inline LaneI operator*(LaneI a, LaneI b) { return LaneI(a.v * b.v); }
inline LaneI operator+(LaneI a, int b) { return LaneI(a.v + b); }
inline LaneI operator+(int a, LaneI b) { return LaneI(a + b.v); }
inline LaneI operator*(LaneI a, int b) { return LaneI(a.v * b); }
inline LaneI operator*(int a, LaneI b) { return LaneI(a * b.v); }
inline LaneI operator&(LaneI a, int b) { return LaneI(a.v & b); }
inline LaneM operator!=(LaneI a, int b) { return {a.v != b}; }

// Whether c holds in any lane (hd.hpp's any_true for scalars).
inline bool any_true(LaneM c) {
#if defined(__AVX512F__)
  const __m512i m = reinterpret_cast<__m512i>(c.v);
  return _mm512_test_epi32_mask(m, m) != 0;  // one vptestmd and a mask test
#elif defined(__AVX2__)
  const __m256i m = reinterpret_cast<__m256i>(c.v);
  return !_mm256_testz_si256(m, m);
#else
  int r = 0;
  for (int l = 0; l < kLanes; ++l) r |= c.v[l];
  return r != 0;
#endif
}

// The lane form of `c ? a : b` (hd.hpp's choose for scalars).
inline LaneF choose(LaneM c, LaneF a, LaneF b) { return LaneF(c.v ? a.v : b.v); }
inline LaneI choose(LaneM c, LaneI a, LaneI b) { return LaneI(c.v ? a.v : b.v); }
inline LaneM choose(LaneM c, LaneM a, LaneM b) { return {c.v ? a.v : b.v}; }

// Truncation towards zero, as static_cast<int>; and back.
inline LaneI trunc_to_int(LaneF x) { return LaneI(__builtin_convertvector(x.v, LaneVi)); }
inline LaneF to_float(LaneI i) { return LaneF(__builtin_convertvector(i.v, LaneVf)); }

// p[i] for each lane's i (read-only data: the track grid).
inline LaneF gather(const float* p, LaneI i) {
#if defined(__AVX512F__)
  return LaneF(reinterpret_cast<LaneVf>(_mm512_i32gather_ps(reinterpret_cast<__m512i>(i.v), p, 4)));
#elif defined(__AVX2__)
  return LaneF(reinterpret_cast<LaneVf>(_mm256_i32gather_ps(p, reinterpret_cast<__m256i>(i.v), 4)));
#else
  LaneVf r;
  for (int l = 0; l < kLanes; ++l) r[l] = p[i.v[l]];
  return LaneF(r);
#endif
}

// hd.hpp's gather_run: v[j] = p[i + j] for j < N (N <= 8) in each lane. With AVX2 or AVX-512,
// each lane's 8 floats from p + i[l] by one masked load (the N first: nothing read beyond them)
// and an 8 x 8 transpose per 8 lanes, where N gathers would each load 16 (or 8) scattered
// floats; the same values.
template <int N>
inline void gather_run(const float* p, LaneI i, LaneF* v) {
  static_assert(N >= 1 && N <= 8, "runs of 1 to 8 floats");
#if defined(__AVX512F__) || defined(__AVX2__)
  constexpr int kGroups = kLanes / 8;
  __m256 c[kGroups][8];  // c[g][j]: float j of lanes 8 g .. 8 g + 7
  for (int g = 0; g < kGroups; ++g) {
    __m256 r[8];
    for (int l = 0; l < 8; ++l) {
#if defined(__AVX512VL__)
      r[l] = _mm256_maskz_loadu_ps(static_cast<__mmask8>((1u << N) - 1u), p + i.v[8 * g + l]);
#else
      const __m256i m = _mm256_setr_epi32(0 < N ? -1 : 0, 1 < N ? -1 : 0, 2 < N ? -1 : 0,
                                          3 < N ? -1 : 0, 4 < N ? -1 : 0, 5 < N ? -1 : 0,
                                          6 < N ? -1 : 0, 7 < N ? -1 : 0);
      r[l] = _mm256_maskload_ps(p + i.v[8 * g + l], m);
#endif
    }
    // The 8 x 8 transpose: pairs, then quadruples within each 128-bit half, then the halves.
    __m256 t[8], u[8];
    for (int k = 0; k < 4; ++k) {
      t[2 * k] = _mm256_unpacklo_ps(r[2 * k], r[2 * k + 1]);
      t[2 * k + 1] = _mm256_unpackhi_ps(r[2 * k], r[2 * k + 1]);
    }
    for (int k = 0; k < 2; ++k) {
      u[4 * k + 0] = _mm256_shuffle_ps(t[4 * k], t[4 * k + 2], 0x44);
      u[4 * k + 1] = _mm256_shuffle_ps(t[4 * k], t[4 * k + 2], 0xEE);
      u[4 * k + 2] = _mm256_shuffle_ps(t[4 * k + 1], t[4 * k + 3], 0x44);
      u[4 * k + 3] = _mm256_shuffle_ps(t[4 * k + 1], t[4 * k + 3], 0xEE);
    }
    for (int j = 0; j < 4; ++j) {
      c[g][j] = _mm256_permute2f128_ps(u[j], u[j + 4], 0x20);
      c[g][j + 4] = _mm256_permute2f128_ps(u[j], u[j + 4], 0x31);
    }
  }
  for (int j = 0; j < N; ++j) {
#if defined(__AVX512F__)
    v[j] = LaneF(reinterpret_cast<LaneVf>(
        _mm512_castpd_ps(_mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_castps_pd(c[0][j])),
                                            _mm256_castps_pd(c[1][j]), 1))));
#else
    v[j] = LaneF(reinterpret_cast<LaneVf>(c[0][j]));
#endif
  }
#else
  for (int j = 0; j < N; ++j) {
    LaneVf r;
    for (int l = 0; l < kLanes; ++l) r[l] = p[i.v[l] + j];
    v[j] = LaneF(r);
  }
#endif
}

inline LaneF fabsf(LaneF x) {
  return LaneF(reinterpret_cast<LaneVf>(reinterpret_cast<LaneVi>(x.v) & 0x7fffffff));
}
inline LaneF copysignf(LaneF a, LaneF b) {
  const LaneVi m = reinterpret_cast<LaneVi>(a.v) & 0x7fffffff;
  const LaneVi s = reinterpret_cast<LaneVi>(b.v) & static_cast<int>(0x80000000u);
  return LaneF(reinterpret_cast<LaneVf>(m | s));
}
// C's fmaxf / fminf: a NaN operand gives the other one.
inline LaneF fmaxf(LaneF a, LaneF b) { return LaneF(b.v != b.v ? a.v : (a.v > b.v ? a.v : b.v)); }
inline LaneF fminf(LaneF a, LaneF b) { return LaneF(b.v != b.v ? a.v : (a.v < b.v ? a.v : b.v)); }
inline LaneF clampf(LaneF v, LaneF lo, LaneF hi) { return fminf(fmaxf(v, lo), hi); }
inline LaneF sqrtf(LaneF x) {
  LaneVf r;
  for (int l = 0; l < kLanes; ++l) r[l] = __builtin_sqrtf(x.v[l]);
  return LaneF(r);
}
inline LaneF floorf(LaneF x) {
  LaneVf r;
  for (int l = 0; l < kLanes; ++l) r[l] = __builtin_floorf(x.v[l]);
  return LaneF(r);
}
inline LaneF rint_lanes(LaneF x) {
  LaneVf r;
  for (int l = 0; l < kLanes; ++l) r[l] = __builtin_rintf(x.v[l]);
  return LaneF(r);
}

// sin and cos after a three-part Cody-Waite reduction by pi/2 (accurate for |x| < ~8000 rad).
inline void sincosf(LaneF x, LaneF* s_out, LaneF* c_out) {
  const LaneF j = rint_lanes(x * 0.636619772367581343f);
  LaneF r = x - j * 1.5703125f;
  r = r - j * 4.837512969970703125e-4f;
  r = r - j * 7.54978995489188216e-8f;
  sincos_of_reduced(r, LaneI(__builtin_convertvector(j.v, LaneVi)), s_out, c_out);
}
// sin(pi x) and cos(pi x) of an angle in half-turns: hd.hpp's exact reduction and polynomials
// (the host's sincos_pi), in lanes.
inline void sincos_pi(LaneF x, LaneF* s_out, LaneF* c_out) {
  const LaneF j = rint_lanes(x * 2.0f);
  sincos_pi_of_rounded(x, j, LaneI(__builtin_convertvector(j.v, LaneVi)), s_out, c_out);
}
inline LaneF sin_pi(LaneF x) {
  LaneF s, c;
  sincos_pi(x, &s, &c);
  return s;
}
inline LaneF sinf(LaneF x) {
  LaneF s, c;
  sincosf(x, &s, &c);
  return s;
}
inline LaneF cosf(LaneF x) {
  LaneF s, c;
  sincosf(x, &s, &c);
  return c;
}
inline LaneF tanf(LaneF x) {
  LaneF s, c;
  sincosf(x, &s, &c);
  return s / c;
}
inline LaneF atanf(LaneF x) {
  const LaneF ax = fabsf(x);
  const LaneVi big = ax.v > 2.414213562373095f, mid = ax.v > 0.4142135623730950f;
  const LaneVf y0 = big ? (LaneVf{} + 1.5707963267948966f)
                        : (mid ? (LaneVf{} + 0.7853981633974483f) : LaneVf{});
  // -1 / ax, (ax - 1) / (ax + 1) or ax / 1 (exact): one division for the three ranges
  const LaneVf num = big ? (LaneVf{} - 1.f) : (mid ? ax.v - 1.f : ax.v);
  const LaneVf den = big ? ax.v : (mid ? ax.v + 1.f : (LaneVf{} + 1.f));
  const LaneVf xr = num / den;
  const LaneF t(xr);
  const LaneF z = t * t;
  const LaneF r = (((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
                   3.33329491539e-1f) *
                      z * t +
                  t + LaneF(y0);
  return copysignf(r, x);
}
// exp: 2^n e^r, |r| <= ln2 / 2; under/overflow saturate to 0 / inf.
inline LaneF expf(LaneF x) {
  const LaneF xc = fminf(fmaxf(x, -103.97f), 88.73f);
  const LaneF n = rint_lanes(xc * 1.44269504088896341f);
  LaneF r = xc - n * 0.693359375f;
  r = r - n * -2.12194440e-4f;
  const LaneF z = r * r;
  const LaneF p =
      ((((1.9875691500e-4f * r + 1.3981999507e-3f) * r + 8.3334519073e-3f) * r + 4.1665795894e-2f) *
           r +
       1.6666665459e-1f) *
          r +
      5.0000001201e-1f;
  const LaneF e = p * z + r + 1.f;
  const LaneVi ni = __builtin_convertvector(n.v, LaneVi);
  // 2^n in two factors, so n down to -150 stays representable
  const LaneVi n1 = ni / 2, n2 = ni - n1;
  const LaneF f1(reinterpret_cast<LaneVf>((n1 + 127) << 23));
  const LaneF f2(reinterpret_cast<LaneVf>((n2 + 127) << 23));
  LaneF out = e * f1 * f2;
  out = choose(x > 88.73f, LaneF(__builtin_inff()), out);
  out = choose(x < -103.97f, LaneF(0.f), out);
  return choose(x != x, x, out);
}
// log: frexp, then Cephes' polynomial on [sqrt(1/2), sqrt(2)); log(0) = -inf, log(<0) = NaN.
inline LaneF logf(LaneF x) {
  const LaneVi bits = reinterpret_cast<LaneVi>(x.v);
  LaneVi e = ((bits >> 23) & 0xff) - 126;
  LaneF m(reinterpret_cast<LaneVf>((bits & 0x007fffff) | 0x3f000000));  // [0.5, 1)
  const LaneVi small = m.v < 0.707106781186547524f;
  e = e - (small & 1);
  m = LaneF(small ? m.v + m.v - 1.f : m.v - 1.f);
  const LaneF z = m * m;
  LaneF y = ((((((((7.0376836292e-2f * m - 1.1514610310e-1f) * m + 1.1676998740e-1f) * m -
                  1.2420140846e-1f) *
                     m +
                 1.4249322787e-1f) *
                    m -
                1.6668057665e-1f) *
                   m +
               2.0000714765e-1f) *
                  m -
              2.4999993993e-1f) *
                 m +
             3.3333331174e-1f) *
            m * z;
  const LaneF fe(__builtin_convertvector(e, LaneVf));
  y = y + fe * -2.12194440e-4f;
  y = y - 0.5f * z;
  LaneF r = m + y + fe * 0.693359375f;
  r = choose(x == 0.f, LaneF(-__builtin_inff()), r);
  r = choose(x < 0.f || x != x, LaneF(__builtin_nanf("")), r);
  return choose(x == LaneF(__builtin_inff()), x, r);
}

}  // namespace ramppi
