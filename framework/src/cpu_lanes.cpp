// Philox blocks for many streams at once (philox_lanes.hpp: AVX2 or SSE2, picked at load time;
// integer operations only, so both give the same bits); the floating-point part (Box-Muller) is
// the scalar reference's, operation for operation.
#include "cpu_lanes.hpp"

#include <math.h>

#include <algorithm>
#include <cstdint>

#include "ramppi/sdk/philox.hpp"
#include "ramppi/sdk/philox_lanes.hpp"

namespace ramppi::detail {

namespace {

// RngStream::uniform() of one word.
inline float uniform_of(uint32_t w) {
  return (static_cast<float>(w >> 8) + 0.5f) * (1.0f / 16777216.0f);
}

}  // namespace

void stream_normals(unsigned long long seed, unsigned purpose, unsigned iteration, unsigned sample,
                    unsigned rollout, int steps, int dim, float* z) {
  constexpr int W = PhiloxLanes::kWidth;
  uint32_t k0, k1;
  philox_stream_key(seed, purpose, k0, k1);
  const int pairs = (dim + 1) / 2;
  const int blocks = (2 * pairs + 3) / 4;
  PhiloxLanes L;
  // words[b * 4 + w][i]: word w of block b of lane i; up to 2 blocks held (dim <= 8), more in
  // rounds of two.
  uint32_t words[8][W];
  for (int k0_step = 0; k0_step < steps; k0_step += W) {
    const int n = std::min(W, steps - k0_step);
    for (int b0 = 0; b0 < blocks; b0 += 2) {
      const int nb = std::min(2, blocks - b0);
      for (int b = 0; b < nb; ++b) {
        for (int i = 0; i < n; ++i) {
          L.c[0][i] = (static_cast<uint32_t>(k0_step + i) << 8) + static_cast<uint32_t>(b0 + b);
          L.c[1][i] = rollout;
          L.c[2][i] = sample;
          L.c[3][i] = iteration;
        }
        philox_lanes_dispatch(L, n, k0, k1);
        for (int w = 0; w < 4; ++w) std::copy(L.out[w], L.out[w] + n, words[b * 4 + w]);
      }
      // Pairs whose two words lie in blocks b0, b0 + 1: pair p uses words 2p, 2p + 1.
      const int p0 = b0 * 2, p1 = std::min(pairs, (b0 + nb) * 2);
      for (int i = 0; i < n; ++i) {
        float* zi = z + static_cast<size_t>(k0_step + i) * dim;
        for (int p = p0; p < p1; ++p) {
          const int w = 2 * p - b0 * 4;
          const float u1 = uniform_of(words[w][i]);
          const float u2 = uniform_of(words[w + 1][i]);
          const float r = sqrtf(-2.0f * logf(u1));
          float st, ct;
          sincos_pi(2.0f * u2, &st, &ct);  // RngStream::normal()'s angle, in half-turns
          zi[2 * p] = r * ct;
          if (2 * p + 1 < dim) zi[2 * p + 1] = r * st;
        }
      }
    }
  }
}

const char* lanes_target() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx2") ? "avx2" : "sse2";
#else
  return "scalar";
#endif
}

}  // namespace ramppi::detail
