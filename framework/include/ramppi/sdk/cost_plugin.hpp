// ramppi SDK: the cost plugin contract.
//
// A cost plugin's math struct (inside RAMPPI_DEVICE_CODE, at global scope) has:
//   struct Params { ... };
//   RAMPPI_HD static float cost(const Params&, const ramppi::CostContext& ctx,
//                               const float* x, const float* u, int k);
// `u` is the control applied at step k, or nullptr when the cost is evaluated as the
// terminal cost phi(x_K). The same plugin may be listed as a running cost q, a terminal
// cost phi or a risk cost l; the config gives each use its weight.
// Register with RAMPPI_COST_PLUGIN(Math, "name", "doc").
#pragma once
#include "params.hpp"

namespace ramppi::detail {
template <class M>
PluginStatus cost_accumulate(const void* params, const CostContext* ctx, int count,
                             const float* x, const float* u, int u_stride, int step, float weight,
                             float* out) noexcept {
  return guarded([&] {
    const auto& p = *static_cast<const typename M::Params*>(params);
    const int nx = ctx->state_dim;
    for (int i = 0; i < count; ++i)
      out[i] += weight * M::cost(p, *ctx, x + i * nx, u ? u + i * u_stride : nullptr, step);
  });
}
}  // namespace ramppi::detail

#define RAMPPI_COST_PLUGIN(Math, NAME, DOC)                                            \
  static const ::ramppi::CostOps ramppi_cost_ops_ = {&::ramppi::detail::cost_accumulate<Math>}; \
  RAMPPI_EXPORT const ::ramppi::PluginDescriptor ramppi_plugin_descriptor;             \
  const ::ramppi::PluginDescriptor ramppi_plugin_descriptor = {                        \
      RAMPPI_DESCRIPTOR_HEAD(Math, ::ramppi::PluginKind::Cost, NAME, DOC), nullptr,     \
      &ramppi_cost_ops_, nullptr, nullptr}
