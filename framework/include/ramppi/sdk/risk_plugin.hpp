// ramppi SDK: the risk-metric plugin contract.
//
// A risk plugin's math struct (inside RAMPPI_DEVICE_CODE, at global scope) has:
//   struct Params { ... };
//   template <class Samples>
//   RAMPPI_HD static float evaluate(const Params&, const Samples& s);
// returning rho_m from the N risk costs of one sample m (after the framework's variance
// scaling with B, the paper's (16)). `Samples` offers order statistics and reductions:
//   s.size()                  N
//   s.mean(), s.min(), s.max()
//   s.kth_smallest(k)         the k-th smallest value, 1 <= k <= N
//   s.sum_largest(k)          sum of the k largest values, 0 <= k <= N (ties: by value,
//                             so the result does not depend on which tied value is taken)
//   s.count_greater(t)        #{n : L_n > t}
//   s.count_peak_greater(t)   #{n : max_k l(x~^{m,n}_k) > t}  (per-step information)
//   s.sum_of(f)               sum over n of f(L_n), f a callable float -> float
// On the CPU these run serially over the sample's values; on the GPU every thread of a
// block runs evaluate() together and each call is a block-wide cooperative operation, so
// call them unconditionally (branching on their results is fine: all threads agree).
// The framework applies the penalty A rho_m when rho_m > C_u (the paper's (14)-(15)).
// Register with RAMPPI_RISK_PLUGIN(Math, "name", "doc").
#pragma once
#include "params.hpp"
#include "risk_samples.hpp"
#include "risk_stage.hpp"

namespace ramppi::detail {
template <class M>
PluginStatus risk_evaluate(const void* params, const RiskSamplesView* view, float* rho) noexcept {
  return guarded([&] {
    const auto& p = *static_cast<const typename M::Params*>(params);
    HostSamples s(*view);
    *rho = M::evaluate(p, s);
  });
}
}  // namespace ramppi::detail

#define RAMPPI_RISK_PLUGIN(Math, NAME, DOC)                                              \
  static const ::ramppi::RiskOps ramppi_risk_ops_ = {&::ramppi::detail::risk_evaluate<Math>}; \
  RAMPPI_EXPORT const ::ramppi::PluginDescriptor ramppi_plugin_descriptor;               \
  const ::ramppi::PluginDescriptor ramppi_plugin_descriptor = {                          \
      RAMPPI_DESCRIPTOR_HEAD(Math, ::ramppi::PluginKind::Risk, NAME, DOC), nullptr,       \
      nullptr, nullptr, &ramppi_risk_ops_}
