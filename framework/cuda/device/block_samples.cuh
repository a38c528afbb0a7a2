// ramppi CUDA backend (device code, compiled by NVRTC): the block-cooperative twin of
// HostSamples (sdk/risk_samples.hpp). One thread block holds the N risk costs of one sample
// in shared memory; every member function is called by all threads of the block and returns
// the same value to all of them. Order statistics use in-block ranking (rank of L_i =
// #{j : L_j < L_i} + #{j < i : L_j == L_i}, a permutation of 0..N-1), computed once on the
// first order-statistic query: no global sort.
#pragma once
#include "block_reduce.cuh"
#include "hd.hpp"

namespace ramppi {

struct BlockSamples {
  const float* values;  // shared, [n]
  const float* peaks;   // shared, [n]
  int* rank;            // shared, [n]
  float* red;           // shared, [34]
  int n;
  mutable bool ranked;

  __device__ int size() const { return n; }

  __device__ float block_sum(float v) const { return block_reduce<SumOp>(v, red); }
  __device__ float block_max(float v) const { return block_reduce<MaxOp>(v, red); }

  __device__ float mean() const {
    float s = 0.f;
    for (int i = threadIdx.x; i < n; i += blockDim.x) s += values[i];
    return n ? block_sum(s) / n : 0.f;
  }
  __device__ float max() const {
    float m = -__int_as_float(0x7f800000);
    for (int i = threadIdx.x; i < n; i += blockDim.x) m = fmaxf(m, values[i]);
    return n ? block_max(m) : 0.f;
  }
  __device__ float min() const {
    float m = -__int_as_float(0x7f800000);
    for (int i = threadIdx.x; i < n; i += blockDim.x) m = fmaxf(m, -values[i]);
    return n ? -block_max(m) : 0.f;
  }

  __device__ void ensure_ranks() const {
    if (ranked) return;
    for (int i = threadIdx.x; i < n; i += blockDim.x) {
      const float v = values[i];
      int r = 0;
      for (int j = 0; j < n; ++j) {
        const float w = values[j];
        r += (w < v) | ((w == v) & (j < i));
      }
      rank[i] = r;
    }
    __syncthreads();
    ranked = true;
  }
  __device__ float kth_smallest(int k) const {
    ensure_ranks();
    k = k < 1 ? 1 : (k > n ? n : k);
    __syncthreads();
    for (int i = threadIdx.x; i < n; i += blockDim.x)
      if (rank[i] == k - 1) red[33] = values[i];
    __syncthreads();
    return red[33];
  }
  __device__ float sum_largest(int k) const {
    ensure_ranks();
    k = k < 0 ? 0 : (k > n ? n : k);
    float s = 0.f;
    for (int i = threadIdx.x; i < n; i += blockDim.x)
      if (rank[i] >= n - k) s += values[i];
    return block_sum(s);
  }
  __device__ int count_greater(float t) const {
    float c = 0.f;
    for (int i = threadIdx.x; i < n; i += blockDim.x) c += values[i] > t ? 1.f : 0.f;
    return static_cast<int>(block_sum(c) + 0.5f);
  }
  __device__ int count_peak_greater(float t) const {
    float c = 0.f;
    for (int i = threadIdx.x; i < n; i += blockDim.x) c += peaks[i] > t ? 1.f : 0.f;
    return static_cast<int>(block_sum(c) + 0.5f);
  }
  template <class F>
  __device__ float sum_of(F f) const {
    float s = 0.f;
    for (int i = threadIdx.x; i < n; i += blockDim.x) s += f(values[i]);
    return block_sum(s);
  }
};

}  // namespace ramppi
