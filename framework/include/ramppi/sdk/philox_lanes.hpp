// ramppi SDK: Philox4x32-10 for many counters at once (host only).
//
// The same blocks as philox4x32_10() in philox.hpp, bit for bit, but for `n` counters held as
// structure of arrays, one lane per counter: the loop has no branches and the rounds unroll, so
// a compiler maps it onto SIMD registers (SSE2: 4 counters per instruction, AVX2: 8; the 32 x 32
// -> 64-bit products become pmuludq). The CPU backend draws its exploration noise with it and the
// noise plugins' batch entry point (noise_plugin.hpp) the first block of each rollout's stream.
#pragma once
#include "hd.hpp"

#if !defined(__CUDACC_RTC__)
#include <stdint.h>

namespace ramppi {

// The counters of the lanes: c0 = step << 8 | block, c1 = rollout, c2 = sample, c3 = iteration
// (RngStream's layout); out[w][i] is word w of lane i's block.
struct PhiloxLanes {
  static constexpr int kWidth = 64;  // lanes per call: 4 x 64 x 4 bytes of counters on the stack
  uint32_t c[4][kWidth];
  uint32_t out[4][kWidth];
};

// The key of RngStream(seed, purpose, ...).
inline void philox_stream_key(unsigned long long seed, unsigned int purpose, uint32_t& k0,
                              uint32_t& k1) {
  k0 = static_cast<uint32_t>(seed);
  k1 = static_cast<uint32_t>(seed >> 32) ^ (purpose * 0x85EBCA6Bu);
}

// out = philox4x32_10(c, k0, k1) for lanes i < n (n <= kWidth).
inline void philox_lanes(PhiloxLanes& L, int n, uint32_t k0, uint32_t k1) {
  uint32_t* __restrict o0 = L.out[0];
  uint32_t* __restrict o1 = L.out[1];
  uint32_t* __restrict o2 = L.out[2];
  uint32_t* __restrict o3 = L.out[3];
  const uint32_t* __restrict c0 = L.c[0];
  const uint32_t* __restrict c1 = L.c[1];
  const uint32_t* __restrict c2 = L.c[2];
  const uint32_t* __restrict c3 = L.c[3];
#if defined(__clang__)
#pragma clang loop vectorize(enable)
#elif defined(__GNUC__)
#pragma GCC ivdep
#endif
  for (int i = 0; i < n; ++i) {
    uint32_t v0 = c0[i], v1 = c1[i], v2 = c2[i], v3 = c3[i];
    uint32_t a = k0, b = k1;
    for (int round = 0; round < 10; ++round) {
      if (round > 0) {
        a += 0x9E3779B9u;
        b += 0xBB67AE85u;
      }
      const uint64_t p0 = static_cast<uint64_t>(0xD2511F53u) * v0;
      const uint64_t p1 = static_cast<uint64_t>(0xCD9E8D57u) * v2;
      const uint32_t n0 = static_cast<uint32_t>(p1 >> 32) ^ v1 ^ a;
      const uint32_t n2 = static_cast<uint32_t>(p0 >> 32) ^ v3 ^ b;
      v1 = static_cast<uint32_t>(p1);
      v3 = static_cast<uint32_t>(p0);
      v0 = n0;
      v2 = n2;
    }
    o0[i] = v0;
    o1[i] = v1;
    o2[i] = v2;
    o3[i] = v3;
  }
}

// philox_lanes compiled twice, for AVX2 and for baseline x86-64 (SSE2), one picked when the
// library loads (GCC's target_clones; a template, so that every library that uses it may hold a
// copy): the binary runs on any x86-64, and both give the same bits (integer operations only).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__CUDACC__)
#define RAMPPI_LANES_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define RAMPPI_LANES_CLONES
#endif
template <int = 0>
RAMPPI_LANES_CLONES void philox_lanes_dispatch(PhiloxLanes& L, int n, uint32_t k0, uint32_t k1) {
  philox_lanes(L, n, k0, k1);
}

}  // namespace ramppi

#endif
