// ramppi CUDA backend (device code, compiled by NVRTC together with the plugins a config
// names): Algorithm 1 as four kernels. The generated prelude defines RAMPPI_NX, RAMPPI_NU,
// the constant-memory `ramppi_settings` and `ramppi_params`, and the hooks
//   hook_running, hook_terminal, hook_risk_cost, hook_step, hook_disturbed_step,
//   hook_noise, hook_risk
// that call the plugins' math. Layouts: U is [K * NU][M] (sample-minor, coalesced).
#pragma once
#include "block_samples.cuh"
#include "philox.hpp"
#include "pipeline_settings.hpp"
#include "risk_stage.hpp"
#include "world.hpp"

#define RS ramppi_settings

namespace ramppi {

// Lines 4-9 of Algorithm 1 for one step k: e = chol(Sigma) z for sample m, step k.
__device__ __forceinline__ void exploration_raw(int m, int k, unsigned iteration, float* e) {
  RngStream rng(RS.seed, kRngExploration, iteration, m, 0, k);
  float z[RAMPPI_NU];
  for (int j = 0; j < RAMPPI_NU; ++j) z[j] = rng.normal();
  for (int i = 0; i < RAMPPI_NU; ++i) {
    float acc = 0.f;
    for (int j = 0; j <= i; ++j) acc += RS.chol[i * kMaxControlDim + j] * z[j];
    e[i] = acc;
  }
}

// eps_k = e_k (white) or eps_{k-1} + e_k dt (integrated), shared by both rollout kernels.
__device__ __forceinline__ void exploration_step(int m, int k, unsigned iteration,
                                                 float* eps) {
  float e[RAMPPI_NU];
  exploration_raw(m, k, iteration, e);
  for (int i = 0; i < RAMPPI_NU; ++i) eps[i] = RS.integrated ? eps[i] + e[i] * RS.dt : e[i];
}

__device__ __forceinline__ float control_cost(const float* v, const float* u) {
  float acc = 0.f;
  for (int a = 0; a < RAMPPI_NU; ++a)
    for (int b = 0; b < RAMPPI_NU; ++b) acc += v[a] * RS.sigma_inv[a * kMaxControlDim + b] * u[b];
  return RS.gamma * acc;
}

// Lines 10-13: S_m of the nominal rollout under the controls u[k * NU + j].
__device__ __forceinline__ float nominal_cost(const CostContext& ctx, const float* V,
                                              const float* u, int ustride) {
  float x[RAMPPI_NX], xn[RAMPPI_NX];
  for (int i = 0; i < RAMPPI_NX; ++i) x[i] = ctx.x0[i];
  float cost = 0.f;
  for (int k = 0; k < RS.K; ++k) {
    float uk[RAMPPI_NU];
    for (int j = 0; j < RAMPPI_NU; ++j) uk[j] = u[(k * RAMPPI_NU + j) * ustride];
    cost += hook_running(ctx, x, uk, k);
    if (RS.gamma != 0.f) cost += control_cost(V + k * RAMPPI_NU, uk);
    hook_step(x, uk, RS.dt, xn);
    for (int i = 0; i < RAMPPI_NX; ++i) x[i] = xn[i];
  }
  return cost + hook_terminal(ctx, x, RS.K);
}

}  // namespace ramppi

// Plain MPPI (N = 0): one thread per sample.
extern "C" __global__ void __launch_bounds__(128) ramppi_mppi_kernel(
    const ramppi::IterationInput* in, const float* V, float* U, float* S, float* St) {
  using namespace ramppi;
  const unsigned iteration = in->iteration;
  const CostContext* ctx = &in->ctx;
  const int m = blockIdx.x * blockDim.x + threadIdx.x;
  if (m >= RS.M) return;
  float eps[RAMPPI_NU];
  for (int j = 0; j < RAMPPI_NU; ++j) eps[j] = 0.f;
  for (int k = 0; k < RS.K; ++k) {
    exploration_step(m, k, iteration, eps);
    for (int j = 0; j < RAMPPI_NU; ++j) {
      const float mean = m < RS.with_mean ? V[k * RAMPPI_NU + j] : 0.f;
      U[(k * RAMPPI_NU + j) * RS.M + m] = clampf(mean + eps[j], RS.u_min[j], RS.u_max[j]);
    }
  }
  const float cost = nominal_cost(*ctx, V, U + m, RS.M);
  S[m] = cost;
  St[m] = finite_or_inf(cost);
}

// RA-MPPI (N > 0): one block per sample m. Threads draw the controls, run the N disturbed
// rollouts (rollout index N is the nominal one), then the block evaluates the risk plugin
// cooperatively on the B-scaled costs in shared memory (lines 14-21).
extern "C" __global__ void __launch_bounds__(512, 2) ramppi_risk_kernel(
    const ramppi::IterationInput* in, const float* V, float* U, float* S, float* rho, float* St) {
  using namespace ramppi;
  const unsigned iteration = in->iteration;
  const CostContext* ctx = &in->ctx;
  extern __shared__ float sh[];
  const int K = RS.K, N = RS.N, m = blockIdx.x;
  float* su = sh;                      // [K * NU]
  float* sL = su + K * RAMPPI_NU;      // [N]
  float* sP = sL + N;                  // [N]
  float* red = sP + N;                 // [34] + S_m
  int* rank = reinterpret_cast<int*>(red + 36);  // [N]
  for (int k = threadIdx.x; k < K; k += blockDim.x) exploration_raw(m, k, iteration, su + k * RAMPPI_NU);
  __syncthreads();
  if (threadIdx.x == 0) {
    float acc[RAMPPI_NU];
    for (int j = 0; j < RAMPPI_NU; ++j) acc[j] = 0.f;
    for (int k = 0; k < K; ++k)
      for (int j = 0; j < RAMPPI_NU; ++j) {
        float e = su[k * RAMPPI_NU + j];
        if (RS.integrated) e = acc[j] = acc[j] + e * RS.dt;
        const float mean = m < RS.with_mean ? V[k * RAMPPI_NU + j] : 0.f;
        su[k * RAMPPI_NU + j] = clampf(mean + e, RS.u_min[j], RS.u_max[j]);
      }
  }
  __syncthreads();
  for (int i = threadIdx.x; i < K * RAMPPI_NU; i += blockDim.x) U[i * RS.M + m] = su[i];

  const CostContext& c = *ctx;
  for (int n = threadIdx.x; n <= N; n += blockDim.x) {
    if (n == N) {
      red[35] = nominal_cost(c, V, su, 1);
      continue;
    }
    float x[RAMPPI_NX], xn[RAMPPI_NX], w[RAMPPI_NX];
    for (int i = 0; i < RAMPPI_NX; ++i) x[i] = c.x0[i];
    float L = 0.f, peak = -__int_as_float(0x7f800000);
    for (int k = 0; k < K; ++k) {
      const float* uk = su + k * RAMPPI_NU;
      const float l = hook_risk_cost(c, x, uk, k);
      L += l;
      peak = fmaxf(peak, l);
      RngStream rng(RS.seed, kRngDisturbance, iteration, m, n, k);
      hook_noise(rng, w);
      hook_disturbed_step(x, uk, w, RS.g, RS.dt, xn);
      for (int i = 0; i < RAMPPI_NX; ++i) x[i] = xn[i];
    }
    sL[n] = L;
    sP[n] = peak;
  }
  __syncthreads();
  BlockSamples s{sL, sP, rank, red, N, false};
  const float mean = s.mean();
  for (int i = threadIdx.x; i < N; i += blockDim.x) sL[i] = variance_scaled(sL[i], mean, RS.variance_scale);
  __syncthreads();
  const float r = hook_risk(s);
  if (threadIdx.x == 0) {
    const float Sm = red[35];
    S[m] = Sm;
    rho[m] = r;
    St[m] = finite_or_inf(penalised_cost(Sm, r, RS.bound, RS.penalty));
  }
}

// Lines 22-23, pass 1: per-block minimum of S~.
extern "C" __global__ void ramppi_min_kernel(const float* St, float* partial_min) {
  __shared__ float red[32];
  const int m0 = blockIdx.x * RS.chunk, m1 = min(RS.M, m0 + RS.chunk);
  float v = __int_as_float(0x7f800000);
  for (int m = m0 + threadIdx.x; m < m1; m += blockDim.x) v = fminf(v, St[m]);
  for (int o = 16; o > 0; o >>= 1) v = fminf(v, __shfl_down_sync(0xffffffffu, v, o));
  if ((threadIdx.x & 31) == 0) red[threadIdx.x >> 5] = v;
  __syncthreads();
  if (threadIdx.x < 32) {
    v = threadIdx.x < (blockDim.x >> 5) ? red[threadIdx.x] : __int_as_float(0x7f800000);
    for (int o = 16; o > 0; o >>= 1) v = fminf(v, __shfl_down_sync(0xffffffffu, v, o));
    if (threadIdx.x == 0) partial_min[blockIdx.x] = v;
  }
}

__device__ __forceinline__ float ramppi_global_min(const float* partial_min, float* red) {
  float v = __int_as_float(0x7f800000);
  for (int g = threadIdx.x; g < RS.blocks; g += blockDim.x) v = fminf(v, partial_min[g]);
  for (int o = 16; o > 0; o >>= 1) v = fminf(v, __shfl_down_sync(0xffffffffu, v, o));
  if ((threadIdx.x & 31) == 0) red[threadIdx.x >> 5] = v;
  __syncthreads();
  if (threadIdx.x < 32) {
    v = threadIdx.x < (blockDim.x >> 5) ? red[threadIdx.x] : __int_as_float(0x7f800000);
    for (int o = 16; o > 0; o >>= 1) v = fminf(v, __shfl_down_sync(0xffffffffu, v, o));
    if (threadIdx.x == 0) red[32] = v;
  }
  __syncthreads();
  return red[32];
}

// Pass 2: weights w_m = exp(-(S~_m - beta) / lambda) and per-block partial sums of w and
// w U (one warp per output component, lanes over samples: coalesced, no atomics).
extern "C" __global__ void ramppi_weights_kernel(const float* St, const float* U,
                                                 const float* partial_min, float* w,
                                                 float* partial_w, float* partial_wu) {
  extern __shared__ float sw[];  // [chunk]
  __shared__ float red[33];
  const float beta = ramppi_global_min(partial_min, red);
  const int m0 = blockIdx.x * RS.chunk, m1 = min(RS.M, m0 + RS.chunk), n = m1 - m0;
  const bool finite_beta = beta - beta == 0.f;
  const float inv_lambda = 1.f / RS.lambda;
  float local = 0.f;
  for (int i = threadIdx.x; i < n; i += blockDim.x) {
    const float s = St[m0 + i];
    const float wi = (finite_beta && s - s == 0.f) ? expf(-(s - beta) * inv_lambda) : 0.f;
    sw[i] = wi;
    w[m0 + i] = wi;
    local += wi;
  }
  __syncthreads();
  for (int o = 16; o > 0; o >>= 1) local += __shfl_down_sync(0xffffffffu, local, o);
  if ((threadIdx.x & 31) == 0) red[threadIdx.x >> 5] = local;
  __syncthreads();
  if (threadIdx.x == 0) {
    float t = 0.f;
    for (int i = 0; i < (blockDim.x >> 5); ++i) t += red[i];
    partial_w[blockIdx.x] = t;
  }
  const int lane = threadIdx.x & 31, warp = threadIdx.x >> 5, warps = blockDim.x >> 5;
  const int outputs = RS.K * RAMPPI_NU;
  for (int o = warp; o < outputs; o += warps) {
    const float* u = U + static_cast<size_t>(o) * RS.M + m0;
    float acc = 0.f;
    for (int i = lane; i < n; i += 32) acc += sw[i] * u[i];
    for (int d = 16; d > 0; d >>= 1) acc += __shfl_down_sync(0xffffffffu, acc, d);
    if (lane == 0) partial_wu[blockIdx.x * outputs + o] = acc;
  }
}

// Pass 3 (one block): V+ = sum w U / sum w, the control v0+, the warm-start shift of V.
// out[0] = beta, out[1] = sum w, out[2..2+NU) = u0.
extern "C" __global__ void ramppi_finalize_kernel(const float* partial_min,
                                                  const float* partial_w,
                                                  const float* partial_wu, float* V,
                                                  float* Vplus, float* out) {
  using namespace ramppi;
  __shared__ float red[33];
  const float beta = ramppi_global_min(partial_min, red);
  float total = 0.f;
  for (int g = 0; g < RS.blocks; ++g) total += partial_w[g];  // same order on every thread
  const int outputs = RS.K * RAMPPI_NU;
  const bool degenerate = !(beta - beta == 0.f) || !(total > 0.f);
  for (int o = threadIdx.x; o < outputs; o += blockDim.x) {
    float acc = 0.f;
    for (int g = 0; g < RS.blocks; ++g) acc += partial_wu[g * outputs + o];
    Vplus[o] = degenerate ? V[o] : acc / total;
  }
  __syncthreads();
  if (threadIdx.x < RAMPPI_NU) out[2 + threadIdx.x] = clampf(Vplus[threadIdx.x], RS.u_min[threadIdx.x], RS.u_max[threadIdx.x]);
  if (threadIdx.x == 0) {
    out[0] = beta;
    out[1] = degenerate ? 0.f : total;
  }
  for (int o = threadIdx.x; o < outputs; o += blockDim.x) {
    const int k = o / RAMPPI_NU;
    V[o] = RS.shift ? Vplus[k + 1 < RS.K ? o + RAMPPI_NU : o] : Vplus[o];
  }
}

#undef RS
