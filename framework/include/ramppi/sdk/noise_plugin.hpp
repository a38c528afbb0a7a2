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

namespace ramppi::detail {
template <class M>
PluginStatus noise_sample(const void* params, int dim, int count, unsigned long long seed,
                          unsigned int purpose, unsigned int iteration, unsigned int sample,
                          unsigned int rollout0, unsigned int step, float* w) noexcept {
  return guarded([&] {
    const auto& p = *static_cast<const typename M::Params*>(params);
    for (int i = 0; i < count; ++i) {
      RngStream rng(seed, purpose, iteration, sample, rollout0 + static_cast<unsigned>(i), step);
      M::sample(p, rng, dim, w + i * dim);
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
