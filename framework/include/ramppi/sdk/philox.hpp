// Philox4x32-10 (Salmon et al., "Parallel random numbers: as easy as 1, 2, 3", SC'11):
// the counter-based generator behind every random number in ramppi. The same
// (key, counter) gives the same bits on the CPU and the GPU, whatever the thread count.
// Rounds and constants match Random123 and cuRAND (checked against Random123's
// known-answer vectors in tests/sdk/test_philox.cpp).
#pragma once
#include "hd.hpp"

namespace ramppi {

struct Philox4x32 {
  unsigned int v[4];
};

RAMPPI_HD inline void philox_mulhilo(unsigned int a, unsigned int b, unsigned int& hi,
                                     unsigned int& lo) {
#if defined(__CUDA_ARCH__)
  hi = __umulhi(a, b);
  lo = a * b;
#else
  const unsigned long long p = static_cast<unsigned long long>(a) * b;
  hi = static_cast<unsigned int>(p >> 32);
  lo = static_cast<unsigned int>(p);
#endif
}

// One Philox4x32-10 block: 10 rounds over counter `c` with key (k0, k1).
RAMPPI_HD inline Philox4x32 philox4x32_10(Philox4x32 c, unsigned int k0, unsigned int k1) {
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k0 += 0x9E3779B9u;
      k1 += 0xBB67AE85u;
    }
    unsigned int hi0, lo0, hi1, lo1;
    philox_mulhilo(0xD2511F53u, c.v[0], hi0, lo0);
    philox_mulhilo(0xCD9E8D57u, c.v[2], hi1, lo1);
    Philox4x32 n;
    n.v[0] = hi1 ^ c.v[1] ^ k0;
    n.v[1] = lo1;
    n.v[2] = hi0 ^ c.v[3] ^ k1;
    n.v[3] = lo0;
    c = n;
  }
  return c;
}

// What a stream of random numbers is used for; part of the key, so streams never overlap.
enum RngPurpose : unsigned int {
  kRngExploration = 1,  // control noise eps^m_k of the sampled sequences
  kRngDisturbance = 2,  // w^{m,n}_k of the risk rollouts
  kRngPlant = 3,        // the simulated plant's disturbance
  kRngScenario = 4,     // random obstacles and other scenario draws
};

// A stream of draws for one (seed, purpose, iteration, sample, rollout, step) tuple.
// Counter layout: c0 = step << 8 | block, c1 = rollout, c2 = sample, c3 = iteration,
// so one step may consume up to 256 blocks of 4 words (1024 uniforms).
struct RngStream {
  unsigned int k0, k1;
  Philox4x32 ctr;
  Philox4x32 buf;
  int pos;
  int has_spare;
  float spare;
#if !defined(RAMPPI_DEVICE_COMPILE)
  // Host only: the stream's next n_ahead blocks, already computed for many streams at once
  // (philox_lanes.hpp), word w of block b at ahead[(4 b + w) * ahead_stride]; taken before any
  // block is computed here. The same bits either way.
  const unsigned int* ahead = nullptr;
  int ahead_stride = 0;
  int n_ahead = 0;
#endif

  RAMPPI_HD RngStream(unsigned long long seed, unsigned int purpose, unsigned int iteration,
                      unsigned int sample, unsigned int rollout, unsigned int step)
      : k0(static_cast<unsigned int>(seed)),
        k1(static_cast<unsigned int>(seed >> 32) ^ (purpose * 0x85EBCA6Bu)),
        pos(4),
        has_spare(0),
        spare(0.f) {
    ctr.v[0] = step << 8;
    ctr.v[1] = rollout;
    ctr.v[2] = sample;
    ctr.v[3] = iteration;
    buf.v[0] = buf.v[1] = buf.v[2] = buf.v[3] = 0u;
  }

  RAMPPI_HD unsigned int next_u32() {
    if (pos == 4) {
#if !defined(RAMPPI_DEVICE_COMPILE)
      if (n_ahead > 0) {
        buf.v[0] = ahead[0];
        buf.v[1] = ahead[ahead_stride];
        buf.v[2] = ahead[2 * ahead_stride];
        buf.v[3] = ahead[3 * ahead_stride];
        ahead += 4 * ahead_stride;
        --n_ahead;
      } else
#endif
        buf = philox4x32_10(ctr, k0, k1);
      ctr.v[0] += 1u;
      pos = 0;
    }
    // Select by comparisons, not buf.v[pos]: a run-time index would put the buffer in
    // local memory on the GPU.
    const int p = pos++;
    return p == 0 ? buf.v[0] : (p == 1 ? buf.v[1] : (p == 2 ? buf.v[2] : buf.v[3]));
  }

  // Uniform on the open interval (0, 1), 24 bits of resolution.
  RAMPPI_HD float uniform() {
    return (static_cast<float>(next_u32() >> 8) + 0.5f) * (1.0f / 16777216.0f);
  }

  // Standard normal by Box-Muller; draws come in pairs, the second is kept for the next call.
  RAMPPI_HD float normal() {
    if (has_spare) {
      has_spare = 0;
      return spare;
    }
    const float u1 = uniform();
    const float u2 = uniform();
    const float r = sqrtf(-2.0f * logf(u1));
    float st, ct;
    sincos_pi(2.0f * u2, &st, &ct);  // the angle 2 pi u2 in half-turns: 2 u2, exact
    spare = r * st;
    has_spare = 1;
    return r * ct;
  }

  // Masked draws (the form a noise plugin's math takes where a drawn value decides what is
  // drawn next, so that it also runs in the CPU's SIMD lanes, lane_random.hpp): the draw where
  // m holds, nothing drawn where it does not (the value is then 0.5 or 0 and must not be used;
  // ramppi::choose(m, drawn, other) keeps it out).
  RAMPPI_HD float uniform(bool m) { return m ? uniform() : 0.5f; }
  RAMPPI_HD float normal(bool m) { return m ? normal() : 0.f; }
};

}  // namespace ramppi

// The distributions drawn from a stream (gamma, Student-t, sphere points, ...). Included here
// because the CUDA backend's generated source includes philox.hpp.
#include "distributions.hpp"
