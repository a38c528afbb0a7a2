// ramppi CUDA backend (device code, compiled by NVRTC together with the plugins a config
// names): Algorithm 1 as four kernels. The generated prelude defines RAMPPI_NX, RAMPPI_NU,
// the constant-memory `ramppi_settings` and `ramppi_params`, and the hooks
//   hook_running, hook_terminal, hook_risk_cost, hook_step, hook_disturbed_step,
//   hook_noise, hook_risk
// that call the plugins' math, and RAMPPI_KERNEL_MPPI, _MPPI_PRESAMPLED, _RISK_BLOCK and
// _RISK_SPLIT (1 for the entry points the backend launches; the update's three kernels are
// always there). Layouts: U is [K * NU][M] (sample-minor, coalesced).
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

// eps_k = e_k (white) or eps_{k-1} + e_k dt (integrated), one component.
__device__ __forceinline__ float next_eps(float eps, float e) {
  return RS.integrated ? eps + e * RS.dt : e;
}

// eps_k of sample m from its raw noise, every component.
__device__ __forceinline__ void exploration_step(int m, int k, unsigned iteration,
                                                 float* eps) {
  float e[RAMPPI_NU];
  exploration_raw(m, k, iteration, e);
  for (int i = 0; i < RAMPPI_NU; ++i) eps[i] = next_eps(eps[i], e[i]);
}

// u^m_k, component j (lines 6-9): v_k + eps for m < with_mean, eps alone otherwise, clamped.
__device__ __forceinline__ float sampled_control(const float* __restrict__ V, int m, int k, int j,
                                                 float eps) {
  const float mean = m < RS.with_mean ? __ldg(V + k * RAMPPI_NU + j) : 0.f;
  return clampf(mean + eps, RS.u_min[j], RS.u_max[j]);
}

__device__ __forceinline__ float control_cost(const float* v, const float* u) {
  float acc = 0.f;
  for (int a = 0; a < RAMPPI_NU; ++a)
    for (int b = 0; b < RAMPPI_NU; ++b) acc += v[a] * RS.sigma_inv[a * kMaxControlDim + b] * u[b];
  return RS.gamma * acc;
}

}  // namespace ramppi

#if RAMPPI_KERNEL_MPPI_PRESAMPLED
// Lines 4-9 for all samples and steps at once, one thread per (m, k): the raw exploration
// noise e = chol(Sigma) z into E ([K * NU][M]). Used when M is too small to fill the chip:
// the rollouts then read their noise instead of drawing it inside their serial chain.
extern "C" __global__ void ramppi_noise_kernel(const ramppi::IterationInput* __restrict__ in,
                                               float* __restrict__ E) {
  using namespace ramppi;
  const int t = blockIdx.x * blockDim.x + threadIdx.x;
  if (t >= RS.M * RS.K) return;
  const int m = t % RS.M, k = t / RS.M;
  float e[RAMPPI_NU];
  exploration_raw(m, k, in->iteration, e);
  for (int j = 0; j < RAMPPI_NU; ++j) E[(k * RAMPPI_NU + j) * RS.M + m] = e[j];
}

#endif  // RAMPPI_KERNEL_MPPI_PRESAMPLED

namespace ramppi {
// Plain MPPI (N = 0): one thread per sample draws its controls (lines 4-9; or reads the raw
// noise of ramppi_noise_kernel from E) and rolls them out (lines 10-13) in the same loop, so
// the rollout never reads U back from memory.
template <bool kPresampled>
__device__ __forceinline__ void mppi_rollout(const IterationInput* __restrict__ in,
                                             const float* __restrict__ V,
                                             const float* __restrict__ E, float* __restrict__ U,
                                             float* __restrict__ S, float* __restrict__ St) {
  const unsigned iteration = in->iteration;
  const CostContext& c = in->ctx;
  const int m = blockIdx.x * blockDim.x + threadIdx.x;
  if (m >= RS.M) return;
  float eps[RAMPPI_NU], x[RAMPPI_NX], xn[RAMPPI_NX], e_next[RAMPPI_NU];
  for (int j = 0; j < RAMPPI_NU; ++j) eps[j] = 0.f;
  for (int i = 0; i < RAMPPI_NX; ++i) x[i] = c.x0[i];
  if (kPresampled)
    for (int j = 0; j < RAMPPI_NU; ++j) e_next[j] = E[j * RS.M + m];
  float cost = 0.f;
  for (int k = 0; k < RS.K; ++k) {
    if (kPresampled) {  // the same sums as exploration_step; the next step's noise is loaded ahead
      float e[RAMPPI_NU];
      for (int j = 0; j < RAMPPI_NU; ++j) e[j] = e_next[j];
      if (k + 1 < RS.K)
        for (int j = 0; j < RAMPPI_NU; ++j) e_next[j] = E[((k + 1) * RAMPPI_NU + j) * RS.M + m];
      for (int j = 0; j < RAMPPI_NU; ++j) eps[j] = next_eps(eps[j], e[j]);
    } else {
      exploration_step(m, k, iteration, eps);
    }
    float uk[RAMPPI_NU];
    for (int j = 0; j < RAMPPI_NU; ++j) {
      uk[j] = sampled_control(V, m, k, j, eps[j]);
      U[(k * RAMPPI_NU + j) * RS.M + m] = uk[j];
    }
    cost += hook_running(c, x, uk, k);
    if (RS.gamma != 0.f) cost += control_cost(V + k * RAMPPI_NU, uk);
    hook_step(x, uk, RS.dt, xn);
    for (int i = 0; i < RAMPPI_NX; ++i) x[i] = xn[i];
  }
  cost += hook_terminal(c, x, RS.K);
  S[m] = cost;
  St[m] = finite_or_inf(cost);
}
}  // namespace ramppi

#if RAMPPI_KERNEL_MPPI
extern "C" __global__ void __launch_bounds__(128) ramppi_mppi_kernel(
    const ramppi::IterationInput* __restrict__ in, const float* __restrict__ V,
    float* __restrict__ U, float* __restrict__ S, float* __restrict__ St) {
  ramppi::mppi_rollout<false>(in, V, nullptr, U, S, St);
}

#endif  // RAMPPI_KERNEL_MPPI

#if RAMPPI_KERNEL_MPPI_PRESAMPLED
extern "C" __global__ void __launch_bounds__(128) ramppi_mppi_presampled_kernel(
    const ramppi::IterationInput* __restrict__ in, const float* __restrict__ V,
    const float* __restrict__ E, float* __restrict__ U, float* __restrict__ S,
    float* __restrict__ St) {
  ramppi::mppi_rollout<true>(in, V, E, U, S, St);
}

#endif  // RAMPPI_KERNEL_MPPI_PRESAMPLED

namespace ramppi {
// Lines 4-9 for the samples m0 .. m0 + count - 1, by the whole block, into su ([count][K * NU]
// in shared memory): one thread per (sample, step) draws the raw noise, then one thread per
// (sample, component) runs the sums of exploration_step along k. Ends with a barrier.
__device__ __forceinline__ void draw_controls(int m0, int count, unsigned iteration,
                                              const float* __restrict__ V, float* su) {
  const int K = RS.K, KU = RS.K * RAMPPI_NU;
  for (int i = threadIdx.x; i < count * K; i += blockDim.x)
    exploration_raw(m0 + i / K, i % K, iteration, su + (i / K) * KU + (i % K) * RAMPPI_NU);
  __syncthreads();
  for (int i = threadIdx.x; i < count * RAMPPI_NU; i += blockDim.x) {
    const int s = i / RAMPPI_NU, j = i % RAMPPI_NU;
    float* u = su + s * KU + j;
    float eps = 0.f;
#pragma unroll 4
    for (int k = 0; k < K; ++k) {
      eps = next_eps(eps, u[k * RAMPPI_NU]);
      u[k * RAMPPI_NU] = sampled_control(V, m0 + s, k, j, eps);
    }
  }
  __syncthreads();
}

// One rollout of sample m under its controls u ([K * NU], shared memory), lines 10-13 and
// 14-18: the nominal one (cost q + control cost + terminal) or the disturbed rollout n (risk
// cost l summed into L, its per-step peak). The
// nominal rollout runs through the same loop with w = 0 (for an additive disturbance
// x+ = f(x, u) + g w that is f(x, u) exactly), so a warp that holds it does not run the
// dynamics twice: only the cost plugins differ between its threads.
__device__ __forceinline__ void rollout(const CostContext& c, const float* __restrict__ V,
                                        const float* u, int m, int n, bool nominal,
                                        unsigned iteration, float& L, float& peak) {
  float x[RAMPPI_NX], xn[RAMPPI_NX], w[RAMPPI_NX];
  for (int i = 0; i < RAMPPI_NX; ++i) x[i] = c.x0[i];
  L = 0.f;
  peak = -__int_as_float(0x7f800000);
  for (int k = 0; k < RS.K; ++k) {
    float uk[RAMPPI_NU];
    for (int j = 0; j < RAMPPI_NU; ++j) uk[j] = u[k * RAMPPI_NU + j];
    if (nominal) {
      L += hook_running(c, x, uk, k);
      if (RS.gamma != 0.f) L += control_cost(V + k * RAMPPI_NU, uk);
    } else {
      const float l = hook_risk_cost(c, x, uk, k);
      L += l;
      peak = fmaxf(peak, l);
    }
#if RAMPPI_ADDITIVE_DISTURBANCE
    if (nominal) {
      for (int i = 0; i < RAMPPI_NX; ++i) w[i] = 0.f;
    } else {
      RngStream rng(RS.seed, kRngDisturbance, iteration, m, n, k);
      hook_noise(rng, w);
    }
    hook_disturbed_step(x, uk, w, RS.g, RS.dt, xn);
#else
    if (nominal) {
      hook_step(x, uk, RS.dt, xn);
    } else {
      RngStream rng(RS.seed, kRngDisturbance, iteration, m, n, k);
      hook_noise(rng, w);
      hook_disturbed_step(x, uk, w, RS.g, RS.dt, xn);
    }
#endif
    for (int i = 0; i < RAMPPI_NX; ++i) x[i] = xn[i];
  }
  if (nominal) L += hook_terminal(c, x, RS.K);
}

// Lines 19-21 for sample m, by the whole block: the risk plugin on the B-scaled costs sL (and
// peaks sP) in shared memory, then rho_m and S~_m. `red` holds 36 floats, `keys` N 8-byte keys.
__device__ __forceinline__ void risk_stage(int m, float Sm, float* sL, const float* sP,
                                           unsigned long long* keys,
                                           float* red, float* __restrict__ S,
                                           float* __restrict__ rho, float* __restrict__ St) {
  BlockSamples s{sL, sP, keys, red, RS.N, false};
  const float mean = s.mean();
  for (int i = threadIdx.x; i < RS.N; i += blockDim.x) sL[i] = variance_scaled(sL[i], mean, RS.variance_scale);
  __syncthreads();
  const float r = hook_risk(s);
  if (threadIdx.x == 0) {
    S[m] = Sm;
    rho[m] = r;
    St[m] = finite_or_inf(penalised_cost(Sm, r, RS.bound, RS.penalty));
  }
}
}  // namespace ramppi

#if RAMPPI_KERNEL_RISK_BLOCK
// RA-MPPI (N > 0), block layout (the default): one block per sample m. Threads draw the
// controls, run the N disturbed rollouts and the nominal one (rollout index N), then the block
// evaluates the risk plugin cooperatively in shared memory.
extern "C" __global__ void __launch_bounds__(512, 2) ramppi_risk_kernel(
    const ramppi::IterationInput* __restrict__ in, const float* __restrict__ V,
    float* __restrict__ U, float* __restrict__ S, float* __restrict__ rho,
    float* __restrict__ St) {
  using namespace ramppi;
  const unsigned iteration = in->iteration;
  const CostContext& c = in->ctx;
  extern __shared__ float sh[];
  const int K = RS.K, N = RS.N, m = blockIdx.x;
  auto* keys = reinterpret_cast<unsigned long long*>(sh);  // [N], first: 8-byte aligned
  float* su = sh + 2 * N;              // [K * NU]
  float* sL = su + K * RAMPPI_NU;      // [N]
  float* sP = sL + N;                  // [N]
  float* red = sP + N;                 // [34] + S_m
  draw_controls(m, 1, iteration, V, su);
  for (int i = threadIdx.x; i < K * RAMPPI_NU; i += blockDim.x) U[i * RS.M + m] = su[i];
  for (int n = threadIdx.x; n <= N; n += blockDim.x) {
    float L, peak;
    rollout(c, V, su, m, n, n == N, iteration, L, peak);
    if (n == N) {
      red[35] = L;
    } else {
      sL[n] = L;
      sP[n] = peak;
    }
  }
  __syncthreads();
  risk_stage(m, red[35], sL, sP, keys, red, S, rho, St);
}

#endif  // RAMPPI_KERNEL_RISK_BLOCK

#if RAMPPI_KERNEL_RISK_SPLIT
// RA-MPPI, split layout (controller.cuda.risk_layout = "split"): two kernels instead of one, so the
// rollouts are a flat grid of M (N + 1) threads with no barrier inside the rollouts and no
// idle lanes.
// 1. every rollout, thread t = m (N + 1) + n (n = N the nominal one), into S and L, P [M][N].
// A block first draws the controls of the samples its threads roll out (at most two for
// N + 1 >= blockDim) into shared memory, as the block layout does; the block that holds
// sample m's nominal rollout writes them to U.
extern "C" __global__ void __launch_bounds__(128) ramppi_rollouts_kernel(
    const ramppi::IterationInput* __restrict__ in, const float* __restrict__ V,
    float* __restrict__ U, float* __restrict__ S, float* __restrict__ Lbuf,
    float* __restrict__ Pbuf) {
  using namespace ramppi;
  extern __shared__ float su[];  // [samples of this block][K * NU]
  const int N = RS.N, KU = RS.K * RAMPPI_NU;
  const long long total = static_cast<long long>(RS.M) * (N + 1);
  const long long t0 = static_cast<long long>(blockIdx.x) * blockDim.x;
  const long long t_end = min(total, t0 + blockDim.x);
  const int m0 = static_cast<int>(t0 / (N + 1));
  const int count = static_cast<int>((t_end - 1) / (N + 1)) - m0 + 1;
  draw_controls(m0, count, in->iteration, V, su);
  for (int s = 0; s < count; ++s) {
    const long long nominal = static_cast<long long>(m0 + s) * (N + 1) + N;
    if (nominal >= t0 && nominal < t_end)
      for (int i = threadIdx.x; i < KU; i += blockDim.x) U[i * RS.M + m0 + s] = su[s * KU + i];
  }
  const long long t = t0 + threadIdx.x;
  if (t >= total) return;
  const int m = static_cast<int>(t / (N + 1)), n = static_cast<int>(t % (N + 1));
  float L, peak;
  rollout(in->ctx, V, su + (m - m0) * KU, m, n, n == N, in->iteration, L, peak);
  if (n == N) {
    S[m] = L;
  } else {
    Lbuf[static_cast<size_t>(m) * N + n] = L;
    Pbuf[static_cast<size_t>(m) * N + n] = peak;
  }
}

// 2. the risk stage, one block per sample.
extern "C" __global__ void __launch_bounds__(512) ramppi_risk_stage_kernel(
    const float* __restrict__ Lbuf, const float* __restrict__ Pbuf, float* __restrict__ S,
    float* __restrict__ rho, float* __restrict__ St) {
  using namespace ramppi;
  extern __shared__ float sh[];
  const int N = RS.N, m = blockIdx.x;
  auto* keys = reinterpret_cast<unsigned long long*>(sh);  // [N]
  float* sL = sh + 2 * N;                        // [N]
  float* sP = sL + N;                            // [N]
  float* red = sP + N;                           // [36]
  for (int i = threadIdx.x; i < N; i += blockDim.x) {
    sL[i] = Lbuf[static_cast<size_t>(m) * N + i];
    sP[i] = Pbuf[static_cast<size_t>(m) * N + i];
  }
  __syncthreads();
  risk_stage(m, S[m], sL, sP, keys, red, S, rho, St);
}

#endif  // RAMPPI_KERNEL_RISK_SPLIT

// Lines 22-23, pass 1: per-block minimum of S~.
extern "C" __global__ void ramppi_min_kernel(const float* __restrict__ St,
                                             float* __restrict__ partial_min) {
  using namespace ramppi;
  __shared__ float red[33];
  const int m0 = blockIdx.x * RS.chunk, m1 = min(RS.M, m0 + RS.chunk);
  float v = MinOp::identity();
  for (int m = m0 + threadIdx.x; m < m1; m += blockDim.x) v = fminf(v, St[m]);
  v = block_reduce<MinOp>(v, red);
  if (threadIdx.x == 0) partial_min[blockIdx.x] = v;
}

namespace ramppi {
// beta = min over all samples of S~, from the per-block minima; every thread gets it.
__device__ __forceinline__ float global_min(const float* __restrict__ partial_min, float* red) {
  float v = MinOp::identity();
  for (int g = threadIdx.x; g < RS.blocks; g += blockDim.x) v = fminf(v, partial_min[g]);
  return block_reduce<MinOp>(v, red);
}
}  // namespace ramppi

// Pass 2: weights w_m = exp(-(S~_m - beta) / lambda) and per-block partial sums of w and
// w U (one warp per output component, lanes over samples: coalesced, no atomics).
extern "C" __global__ void ramppi_weights_kernel(const float* __restrict__ St,
                                                 const float* __restrict__ U,
                                                 const float* __restrict__ partial_min,
                                                 float* __restrict__ w,
                                                 float* __restrict__ partial_w,
                                                 float* __restrict__ partial_wu) {
  using namespace ramppi;
  extern __shared__ float sw[];  // [chunk]
  __shared__ float red[33];
  const float beta = global_min(partial_min, red);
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
  local = block_reduce<SumOp>(local, red);  // its barriers also publish sw
  if (threadIdx.x == 0) partial_w[blockIdx.x] = local;
  const int lane = threadIdx.x & 31, warp = threadIdx.x >> 5, warps = blockDim.x >> 5;
  const int outputs = RS.K * RAMPPI_NU;
  for (int o = warp; o < outputs; o += warps) {
    const float* u = U + static_cast<size_t>(o) * RS.M + m0;
    float acc = 0.f;
    for (int i = lane; i < n; i += 32) acc += sw[i] * u[i];
    acc = warp_reduce<SumOp>(acc);
    if (lane == 0) partial_wu[blockIdx.x * outputs + o] = acc;
  }
}

// Pass 3 (one block): V+ = sum w U / sum w, the control v0+, the warm-start shift of V.
// One warp per output sums the per-block partials (a fixed order: deterministic).
// out[0] = beta, out[1] = sum w, out[2..2+NU) = u0.
extern "C" __global__ void ramppi_finalize_kernel(const float* __restrict__ partial_min,
                                                  const float* __restrict__ partial_w,
                                                  const float* __restrict__ partial_wu,
                                                  float* __restrict__ V, float* __restrict__ Vplus,
                                                  float* __restrict__ out) {
  using namespace ramppi;
  __shared__ float red[33];
  const float beta = global_min(partial_min, red);
  float t = 0.f;
  for (int g = threadIdx.x; g < RS.blocks; g += blockDim.x) t += partial_w[g];
  const float total = block_reduce<SumOp>(t, red);
  const int outputs = RS.K * RAMPPI_NU;
  const bool degenerate = !(beta - beta == 0.f) || !(total > 0.f);
  const int lane = threadIdx.x & 31, warp = threadIdx.x >> 5, warps = blockDim.x >> 5;
  for (int o = warp; o < outputs; o += warps) {
    float acc = 0.f;
    for (int g = lane; g < RS.blocks; g += 32) acc += partial_wu[g * outputs + o];
    acc = warp_reduce<SumOp>(acc);
    if (lane == 0) Vplus[o] = degenerate ? V[o] : acc / total;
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
