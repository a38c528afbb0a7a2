// ramppi CUDA backend (device code, compiled by NVRTC): the block-cooperative twin of
// HostSamples (sdk/risk_samples.hpp). One thread block holds the N risk costs of one sample
// in shared memory; every member function is called by all threads of the block and returns
// the same value to all of them. Order statistics sort the N costs in shared memory on the
// first order-statistic query (a bitonic network, all comparators ascending so that
// the padding to a power of two stays virtual), by the 64-bit key (value as an order-preserving
// unsigned, index): the order of L by value, ties by index. No global sort.
#pragma once
#include "block_reduce.cuh"
#include "hd.hpp"

namespace ramppi {

struct BlockSamples {
  const float* values;  // shared, [n]
  const float* peaks;   // shared, [n]
  unsigned long long* keys;  // shared, [n], 8-byte aligned: the sorted (value, index) keys
  float* red;                // shared, [34]
  int n;
  mutable bool sorted;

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

  // Float bits as an unsigned with the same order (negative values flipped), and back.
  __device__ static unsigned orderable(float v) {
    const unsigned u = __float_as_uint(v);
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
  }
  __device__ static float from_orderable(unsigned long long key) {
    const unsigned k = static_cast<unsigned>(key >> 32);
    return __uint_as_float((k & 0x80000000u) ? (k & 0x7fffffffu) : ~k);
  }
  __device__ void ensure_sorted() const {
    if (sorted) return;
    for (int i = threadIdx.x; i < n; i += blockDim.x)
      keys[i] = (static_cast<unsigned long long>(orderable(values[i])) << 32) | static_cast<unsigned>(i);
    __syncthreads();
    int log_p = 0;
    while ((1 << log_p) < n) ++log_p;
    const int pairs = (1 << log_p) >> 1;
    // Keys at n .. 2^log_p - 1 are +infinity and never move: a comparator (i, l), i < l, with
    // l >= n leaves key i in place. Every stride is a power of two: shifts and masks only.
    auto order = [&](int i, int l) {
      if (l >= n) return;
      const unsigned long long a = keys[i], b = keys[l];
      if (b < a) {
        keys[i] = b;
        keys[l] = a;
      }
    };
    // Stage lj of merge level lh: lj = lh the mirror comparators (key i of a run of 2^(lh + 1)
    // against its mirror image), then half-cleaners of stride 2^lj. A stage of level <= 5
    // stays inside 64 keys that one warp alone owns (keys [64 w, 64 w + 64) for the threads
    // [32 w, 32 w + 32) of each blockDim pass): between two such stages the warp need not wait
    // for the block.
    for (int lh = 0; lh < log_p; ++lh) {
      for (int lj = lh; lj >= 0; --lj) {
        for (int t = threadIdx.x; t < pairs; t += blockDim.x) {
          const int i = ((t >> lj) << (lj + 1)) | (t & ((1 << lj) - 1));
          order(i, lj == lh ? (i | ((2 << lh) - 1)) - (t & ((1 << lh) - 1)) : i + (1 << lj));
        }
        const int next = lj > 0 ? lj - 1 : lh + 1;
        if (lj <= 5 && next <= 5 && next < log_p)
          __syncwarp();
        else
          __syncthreads();
      }
    }
    sorted = true;
  }
  __device__ float kth_smallest(int k) const {
    ensure_sorted();
    k = k < 1 ? 1 : (k > n ? n : k);
    return from_orderable(keys[k - 1]);
  }
  __device__ float sum_largest(int k) const {
    ensure_sorted();
    k = k < 0 ? 0 : (k > n ? n : k);
    float s = 0.f;
    for (int p = n - k + threadIdx.x; p < n; p += blockDim.x) s += from_orderable(keys[p]);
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
