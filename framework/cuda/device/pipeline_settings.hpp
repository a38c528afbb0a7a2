// ramppi CUDA backend: the per-controller constants the fused kernels read from constant
// memory. Shared by the host code (which fills it) and NVRTC (which reads it): plain data.
#pragma once
#include "hd.hpp"
#include "world.hpp"

namespace ramppi {

struct PipelineSettings {
  int M, N, K;            // samples, rollouts per sample, horizon
  int with_mean;          // samples m < with_mean use v + eps, the rest eps (Algorithm 1 l. 6)
  int integrated;         // exploration "integrated": eps_k = eps_{k-1} + xi_k dt
  int shift;              // warm start: shift V after use
  float dt, lambda, gamma;
  float bound, penalty, variance_scale;  // C_u, A, B
  unsigned long long seed;
  float chol[kMaxControlDim * kMaxControlDim];       // lower Cholesky factor of Sigma_eps
  float sigma_inv[kMaxControlDim * kMaxControlDim];  // Sigma_eps^-1
  float u_min[kMaxControlDim], u_max[kMaxControlDim];
  float g[kMaxStateDim];  // per-state disturbance scale
  int chunk, blocks;      // the update's work split: `blocks` blocks of `chunk` samples
};

// What changes every iteration: uploaded in one copy (part of the captured graph).
struct IterationInput {
  CostContext ctx;
  unsigned int iteration;
};

}  // namespace ramppi
