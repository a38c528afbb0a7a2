// ramppi SDK: the dynamics plugin contract.
//
// A dynamics plugin's math struct (inside RAMPPI_DEVICE_CODE, at global scope) has:
//   static constexpr int kStateDim, kControlDim;
//   struct Params { ... };                       // plain data with defaults
//   RAMPPI_HD static void step(const Params&, const float* x, const float* u, float dt,
//                              float* x_next);  // x_{k+1} = F(x_k, u_k), the paper's (1)
// and optionally, to replace the default disturbed step x~' = F(x~, u) + g .* w:
//   static constexpr bool kCustomDisturbedStep = true;
//   RAMPPI_HD static void disturbed_step(const Params&, const float* x, const float* u,
//                                        const float* w, const float* g, float dt,
//                                        float* x_next);
// Register with RAMPPI_DYNAMICS_PLUGIN(Math, "name", "state names", "control names", "doc").
#pragma once
#include "integrators.hpp"
#include "params.hpp"

namespace ramppi {

template <class M, class = void>
struct has_custom_disturbed_step : std::false_type {};
template <class M>
struct has_custom_disturbed_step<M, std::void_t<decltype(M::kCustomDisturbedStep)>>
    : std::bool_constant<M::kCustomDisturbedStep> {};

// The default disturbed step, used by the CPU backend and the CUDA code generator alike.
template <class M>
RAMPPI_HD inline void disturbed_step(const typename M::Params& p, const float* x,
                                     const float* u, const float* w, const float* g, float dt,
                                     float* x_next) {
  if constexpr (has_custom_disturbed_step<M>::value) {
    M::disturbed_step(p, x, u, w, g, dt, x_next);
  } else {
    additive_disturbed_step<M>(p, x, u, w, g, dt, x_next);
  }
}

namespace detail {
template <class M>
PluginStatus dynamics_step_batch(const void* params, int count, const float* x, const float* u,
                                 int u_stride, float dt, float* x_next) noexcept {
  return guarded([&] {
    const auto& p = *static_cast<const typename M::Params*>(params);
    for (int i = 0; i < count; ++i)
      M::step(p, x + i * M::kStateDim, u + i * u_stride, dt, x_next + i * M::kStateDim);
  });
}
template <class M>
PluginStatus dynamics_disturbed_batch(const void* params, int count, const float* x,
                                      const float* u, int u_stride, const float* w,
                                      const float* g, float dt, float* x_next) noexcept {
  return guarded([&] {
    const auto& p = *static_cast<const typename M::Params*>(params);
    for (int i = 0; i < count; ++i)
      disturbed_step<M>(p, x + i * M::kStateDim, u + i * u_stride, w + i * M::kStateDim, g, dt,
                        x_next + i * M::kStateDim);
  });
}
}  // namespace detail

}  // namespace ramppi

#define RAMPPI_DYNAMICS_PLUGIN(Math, NAME, STATE_NAMES, CONTROL_NAMES, DOC)                 \
  static_assert(Math::kStateDim <= ::ramppi::kMaxStateDim, "state too large");             \
  static_assert(Math::kControlDim <= ::ramppi::kMaxControlDim, "control too large");       \
  static const ::ramppi::DynamicsOps ramppi_dynamics_ops_ = {                               \
      Math::kStateDim, Math::kControlDim, STATE_NAMES, CONTROL_NAMES,                       \
      &::ramppi::detail::dynamics_step_batch<Math>,                                         \
      &::ramppi::detail::dynamics_disturbed_batch<Math>,                                    \
      ::ramppi::has_custom_disturbed_step<Math>::value};                                    \
  RAMPPI_EXPORT const ::ramppi::PluginDescriptor ramppi_plugin_descriptor;                  \
  const ::ramppi::PluginDescriptor ramppi_plugin_descriptor = {                             \
      RAMPPI_DESCRIPTOR_HEAD(Math, ::ramppi::PluginKind::Dynamics, NAME, DOC),              \
      &ramppi_dynamics_ops_, nullptr, nullptr, nullptr}
