// ramppi CUDA backend (device code): reductions over a warp and over a thread block, shared
// by the risk stage (block_samples.cuh) and the update kernels (pipeline.cuh).
#pragma once

namespace ramppi {

struct SumOp {
  __device__ static float identity() { return 0.f; }
  __device__ static float apply(float a, float b) { return a + b; }
};
struct MaxOp {
  __device__ static float identity() { return -__int_as_float(0x7f800000); }
  __device__ static float apply(float a, float b) { return fmaxf(a, b); }
};
struct MinOp {
  __device__ static float identity() { return __int_as_float(0x7f800000); }
  __device__ static float apply(float a, float b) { return fminf(a, b); }
};

// All 32 lanes of a warp call it; lane 0 gets the result.
template <class Op>
__device__ __forceinline__ float warp_reduce(float v) {
  for (int o = 16; o > 0; o >>= 1) v = Op::apply(v, __shfl_down_sync(0xffffffffu, v, o));
  return v;
}

// All threads of the block call it (blockDim.x a multiple of 32) and get the result; `red`
// is shared scratch of 33 floats. Starts with a barrier, so `red` may be reused at once.
template <class Op>
__device__ __forceinline__ float block_reduce(float v, float* red) {
  v = warp_reduce<Op>(v);
  const int lane = threadIdx.x & 31, warp = threadIdx.x >> 5;
  __syncthreads();
  if (lane == 0) red[warp] = v;
  __syncthreads();
  if (warp == 0) {
    float t = lane < static_cast<int>(blockDim.x >> 5) ? red[lane] : Op::identity();
    t = warp_reduce<Op>(t);
    if (lane == 0) red[32] = t;
  }
  __syncthreads();
  return red[32];
}

}  // namespace ramppi
