// The CPU backend's SIMD-lane helpers: work that the framework owns (not a plugin's math), done
// for many random streams at once with the same bits as the one-stream-at-a-time reference.
#pragma once

namespace ramppi::detail {

// z[k * dim + j], k < steps, j < dim: the first dim normals of
// RngStream(seed, purpose, iteration, sample, rollout, k), bit for bit as RngStream::normal()
// draws them (Box-Muller pairs of glibc's logf and hd.hpp's sincos_pi; the Philox blocks of all steps in
// SIMD lanes, philox_lanes.hpp). dim <= 512.
void stream_normals(unsigned long long seed, unsigned purpose, unsigned iteration, unsigned sample,
                    unsigned rollout, int steps, int dim, float* z);

// The instruction set the lane code dispatched to on this machine: "avx2" or "sse2".
const char* lanes_target();

}  // namespace ramppi::detail
