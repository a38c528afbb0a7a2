// ramppi SDK: host/device portability layer.
//
// Everything under ramppi/sdk/ that plugin math uses compiles three ways: by the host
// compiler (CPU backend), by nvcc (a compile check in CI), and by NVRTC (the CUDA backend
// fuses plugin source at run time). So: no Eigen, no std containers, no virtual calls, no
// #include of host-only headers when __CUDACC_RTC__ is defined; plain floats and ints.
#pragma once

#if defined(__CUDACC__) || defined(__CUDACC_RTC__)
#define RAMPPI_HD __host__ __device__
#define RAMPPI_DEVICE_COMPILE 1
#else
#define RAMPPI_HD
#endif

#if !defined(__CUDACC_RTC__)
#include <math.h>
#include <stddef.h>
#endif

namespace ramppi {

// Compile-time capacities for per-thread scratch arrays in device code.
constexpr int kMaxStateDim = 16;
constexpr int kMaxControlDim = 8;

RAMPPI_HD inline float clampf(float v, float lo, float hi) { return fminf(fmaxf(v, lo), hi); }

// `c ? a : b`, written so that plugin math with a condition that varies between rollouts also
// compiles in the CPU backend's SIMD lanes (where c is a lane mask and both sides are computed;
// framework/src/lane_types.hpp). Scalar code gets exactly c ? a : b.
RAMPPI_HD inline float choose(bool c, float a, float b) { return c ? a : b; }
RAMPPI_HD inline int choose(bool c, int a, int b) { return c ? a : b; }
// Whether c holds: for a rollout, c itself; in the SIMD lanes (lane_types.hpp), whether it
// holds for any lane. `if (ramppi::any_true(c)) { ... }` computes a block only where some
// rollout needs it (the scalar path and the GPU skip it for a rollout where c is false, the
// lanes where it is false in every lane); its results must then go through choose(c, ...),
// which keeps the values of the rollouts that took the block, so the results are the same as
// computing it everywhere.
RAMPPI_HD inline bool any_true(bool c) { return c; }
// static_cast<int>(x) and back, and p[i]: the scalar forms of the lane operations the SDK's
// templates (world.hpp's track_query) use.
RAMPPI_HD inline int trunc_to_int(float x) { return static_cast<int>(x); }
RAMPPI_HD inline float to_float(int i) { return static_cast<float>(i); }

// A read of data that stays constant while a kernel runs (the track grid, obstacles): on the
// device through the read-only data cache (a global, non-coherent load instead of a generic
// one); a plain read on the host. -DRAMPPI_NO_LDG (controller.cuda.extra_flags) turns it off.
RAMPPI_HD inline float read_only(const float* p) {
#if defined(__CUDA_ARCH__) && !defined(RAMPPI_NO_LDG)
  return __ldg(p);
#else
  return *p;
#endif
}
RAMPPI_HD inline float gather(const float* p, int i) { return read_only(p + i); }
// v[j] = p[i + j] for j < N (N <= 8): a run of consecutive floats at an index (the track
// grid's two adjacent cells of one row). In the SIMD lanes, where each lane has its own i, one
// load per lane and a transpose instead of N gathers (lane_types.hpp); the same values.
template <int N>
RAMPPI_HD inline void gather_run(const float* p, int i, float* v) {
  for (int j = 0; j < N; ++j) v[j] = read_only(p + i + j);
}

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 0.318309886183790671538f;  // 1 / pi

// The polynomials of sin and cos on [-pi/4, pi/4] and the quadrant turn, written once for a
// float and for the CPU fused kernels' lanes (T = LaneF, I = LaneI of lane_types.hpp, whose
// choose and operators are found by argument-dependent lookup): Cephes' single-precision
// coefficients. s_out, c_out: sin and cos of r + q pi / 2.
template <class T, class I>
RAMPPI_HD inline void sincos_of_reduced(T r, I q, T* s_out, T* c_out) {
  const T z = r * r;
  const T s = r + r * z * (-1.6666654611e-1f + z * (8.3321608736e-3f + z * -1.9515295891e-4f));
  const T c =
      1.f - 0.5f * z +
      z * z * (4.166664568298827e-2f + z * (-1.388731625493765e-3f + z * 2.443315711809948e-5f));
  const auto odd = (q & 1) != 0;
  const T sv = choose(odd, c, s), cv = choose(odd, s, c);
  *s_out = choose((q & 2) != 0, -sv, sv);
  *c_out = choose(((q + 1) & 2) != 0, -cv, cv);
}
// sin(pi x) and cos(pi x) from j = rint(2 x) (as T): the reduction r = x - j / 2 is exact for
// every float x (no Cody-Waite constants, no Payne-Hanek branch), then the polynomials on pi r
// in [-pi/4, pi/4] (one more rounding, of pi r). q: j as an integer, modulo 4 what matters.
template <class T, class I>
RAMPPI_HD inline void sincos_pi_of_rounded(T x, T j, I q, T* s_out, T* c_out) {
  sincos_of_reduced((x - j * 0.5f) * 3.14159265358979323846f, q, s_out, c_out);
}

// sin(pi x) and cos(pi x): an angle in half-turns. On the device CUDA's sincospif / sinpif,
// whose range reduction is exact (x - round(2 x) / 2) for every x, so they need neither the
// three-constant reduction of sinf / cosf nor its branch to the Payne-Hanek reduction (local
// memory, registers) for large arguments; 1 ulp (CUDA Math API). On the host the same exact
// reduction and the polynomials above in single precision, operation for operation those of the
// fused CPU kernels' lanes (lane_types.hpp), so the per-call and the fused paths share one
// piece of code; within 2 ulp of sin(pi x) away from its zeros (tests/sdk/test_hd.cpp). An angle
// a in radians goes in as a * kInvPi: one more rounding of a (relative 2^-24), no more than the
// resolution of a itself as a float. With fast maths (controller.cuda.fast_math, which has no
// fast sinpif) the SFU's __sincosf / __sinf of pi x, as sinf and cosf are then.
#if defined(__CUDA_ARCH__)
#if __USE_FAST_MATH__
#define RAMPPI_SFU_TRIG 1
#endif
#endif
#if !defined(__CUDA_ARCH__)
// The quadrant from a 64-bit conversion of rint(2 x) (GCC inlines rintf even without SSE4.1),
// with NaN and |2 x| > 2^62 (multiples of 4 there) read as 0.
inline void sincos_pi_host(float x, float* s, float* c) {
  const float j = rintf(2.0f * x);
  const long long q = fabsf(j) <= 4.611686018427388e18f ? static_cast<long long>(j) : 0;
  sincos_pi_of_rounded(x, j, q, s, c);
}
#endif
RAMPPI_HD inline void sincos_pi(float x, float* s, float* c) {
#if defined(RAMPPI_SFU_TRIG)
  __sincosf(kPi * x, s, c);
#elif defined(__CUDA_ARCH__)
  sincospif(x, s, c);
#else
  sincos_pi_host(x, s, c);
#endif
}
RAMPPI_HD inline float sin_pi(float x) {
#if defined(RAMPPI_SFU_TRIG)
  return __sinf(kPi * x);
#elif defined(__CUDA_ARCH__)
  return sinpif(x);
#else
  float s, c;
  sincos_pi_host(x, &s, &c);
  return s;
#endif
}

}  // namespace ramppi

// Wraps plugin math so that it is compiled here *and* kept as source text for the CUDA
// backend's run-time compiler. The text is stringified before macro expansion, so macros
// such as RAMPPI_HD inside it reach NVRTC unexpanded and are defined there by the SDK
// prelude. No preprocessor directives are allowed inside (they cannot be stringified).
#define RAMPPI_DEVICE_CODE(Name, ...)                         \
  __VA_ARGS__                                                 \
  namespace ramppi_source {                                   \
  inline const char* Name##_source() { return #__VA_ARGS__; } \
  }
