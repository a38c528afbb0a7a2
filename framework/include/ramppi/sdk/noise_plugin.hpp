// ramppi SDK: the disturbance (noise) plugin contract.
//
// A noise plugin's math struct (inside RAMPPI_DEVICE_CODE, at global scope) has:
//   struct Params { ... };
//   RAMPPI_HD static void sample(const Params&, ramppi::RngStream& rng, int dim, float* w);
// It draws one disturbance vector w_k (dim = the state dimension) from `rng`, whose
// counter is already positioned at (iteration, sample, rollout, step). The framework
// scales it per state by g (the config's `scale`) in the default disturbed step. Shared
// draws (uniform on [lo, hi], gamma, Student-t, sphere points) are in distributions.hpp.
// The default parameters should give a zero-mean, sign-symmetric w (the paper assumes
// E[w] = 0); tests/plugins/test_contract.cpp checks this for every plugin it finds.
// Register with RAMPPI_NOISE_PLUGIN(Math, "name", "doc").
#pragma once
#include "distributions.hpp"
#include "params.hpp"
#include "philox.hpp"
#include "philox_lanes.hpp"

namespace ramppi::detail {
// The streams' first blocks (one per 4 state components, at most 2: a Gaussian's uniforms) are
// computed for 64 rollouts at once in SIMD lanes; draws beyond them are computed one at a time.
// The same bits as computing every block in the stream.
template <class M>
PluginStatus noise_sample(const void* params, int dim, int count, unsigned long long seed,
                          unsigned int purpose, unsigned int iteration, unsigned int sample,
                          unsigned int rollout0, unsigned int step, float* w) noexcept {
  return guarded([&] {
    const auto& p = *static_cast<const typename M::Params*>(params);
    constexpr int W = PhiloxLanes::kWidth;
    const int blocks = dim <= 4 ? 1 : 2;
    uint32_t k0, k1;
    philox_stream_key(seed, purpose, k0, k1);
    PhiloxLanes L;
    uint32_t words[8][W];
    for (int i0 = 0; i0 < count; i0 += W) {
      const int n = count - i0 < W ? count - i0 : W;
      for (int b = 0; b < blocks; ++b) {
        for (int i = 0; i < n; ++i) {
          L.c[0][i] = (step << 8) + static_cast<unsigned>(b);
          L.c[1][i] = rollout0 + static_cast<unsigned>(i0 + i);
          L.c[2][i] = sample;
          L.c[3][i] = iteration;
        }
        philox_lanes_dispatch(L, n, k0, k1);
        for (int v = 0; v < 4; ++v)
          for (int i = 0; i < n; ++i) words[4 * b + v][i] = L.out[v][i];
      }
      for (int i = 0; i < n; ++i) {
        RngStream rng(seed, purpose, iteration, sample, rollout0 + static_cast<unsigned>(i0 + i),
                      step);
        rng.ahead = &words[0][i];
        rng.ahead_stride = W;
        rng.n_ahead = blocks;
        M::sample(p, rng, dim, w + (i0 + i) * dim);
      }
    }
  });
}
}  // namespace ramppi::detail

#define RAMPPI_NOISE_PLUGIN(Math, NAME, DOC)                                                   \
  static const ::ramppi::NoiseOps ramppi_noise_ops_ = {&::ramppi::detail::noise_sample<Math>}; \
  RAMPPI_EXPORT const ::ramppi::PluginDescriptor ramppi_plugin_descriptor;                     \
  const ::ramppi::PluginDescriptor ramppi_plugin_descriptor = {                                \
      RAMPPI_DESCRIPTOR_HEAD(Math, ::ramppi::PluginKind::Noise, NAME, DOC), nullptr, nullptr,  \
      &ramppi_noise_ops_, nullptr}
