// The calls between the CPU backend and its fused lane kernels (cpu_fused_source.cpp generates
// them, cpu_fused_jit.cpp compiles and loads them). Plain data: this header is also pasted into
// the generated source. One call rolls out up to the library's lane width (lane_types.hpp's
// kLanes, exported as ramppi_fused_lanes: 16 with AVX-512, 8 otherwise) rollouts, one per SIMD
// lane; lanes past n repeat the last rollout and are not written back.
#pragma once
#include "ramppi/sdk/world.hpp"

namespace ramppi {

constexpr int kFusedMaxLanes = 16;  // the widest lane_types.hpp's kLanes can be

// Samples sample0 .. sample0 + n - 1 (Algorithm 1, lines 4-9: eps = chol(Sigma) z, integrated
// or white, u = clamp(v + eps) for the first with_mean samples, clamp(eps) after) written to U,
// and their nominal rollouts (lines 10-13): S = phi(x_K) + sum_k q(x_k) + gamma v_k' Sigma^-1 u_k,
// from x0 = ctx->x0.
struct FusedNominalArgs {
  const void* const* params;  // each fused plugin instance's Params, in the generator's order
  const float* weights;       // each cost term's weight, likewise
  const CostContext* ctx;
  int n;     // rollouts in this call, 1..kLanes
  float* U;  // out: sample 0's controls [K][nu]; sample i at U + i * u_stride
  int u_stride;
  unsigned long long seed;
  unsigned iteration;
  int sample0;
  int with_mean;           // samples below it are centred on V
  int integrated;          // exploration: eps_k = eps_{k-1} + e dt (1) or e (0)
  const float* chol;       // [nu][nu], lower triangle
  const float* u_min;      // [nu]
  const float* u_max;      // [nu]
  const float* V;          // mean sequence [K][nu], for the gamma term
  const float* sigma_inv;  // [nu][nu]
  float gamma;
  int K;
  float dt;
  float* S;  // out: [n]
};

// Disturbed rollouts under the samples' controls U (lines 14-17): L = sum_k l(x~_k),
// peak = max_k l(x~_k); the disturbances drawn in the lanes by the noise plugin's math, or (when
// the noise plugin does not compile in lanes, FusedKernels::noise false) beforehand into w. The
// rollouts of samples sample, sample + 1, ... counted on from rollout0 (f = rollout0 + i for
// lane i): rollout f % per_sample of sample sample + f / per_sample, per_sample = N. Without
// the noise fused, every call stays within one sample (rollout0 + n <= N).
struct FusedRiskArgs {
  const void* const* params;
  const float* weights;
  const CostContext* ctx;
  int n;           // rollouts in this call, 1..kLanes
  int per_sample;  // N, the rollouts of each sample
  const float* U;  // the first sample's controls [K][nu]; sample i's at U + i * u_stride
  int u_stride;
  unsigned long long seed;  // with the noise fused: the disturbance streams of
  unsigned iteration;       //   (iteration, sample + f / N, f % N, k)
  int sample;
  int rollout0;
  const float* w;     // rollout 0's w at step 0 [nx]; rollout i, step k at
  int w_step_stride;  //   w + k * w_step_stride + i * nx
  const float* g;     // disturbance scale [nx]
  int K;
  float dt;
  float* L;     // out: [n]
  float* peak;  // out: [n]
};

using FusedNominalFn = void (*)(const FusedNominalArgs*);
using FusedRiskFn = void (*)(const FusedRiskArgs*);

}  // namespace ramppi
