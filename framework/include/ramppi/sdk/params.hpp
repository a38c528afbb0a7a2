// ramppi SDK: declaring a plugin's parameters.
//
//   struct Params { float alpha = 0.5f; int n = 3; float xyr[192]; int n_xyr = 0; };
//   RAMPPI_PARAMS(MyPlugin,
//     RAMPPI_PARAM(alpha, "1", "confidence level", ramppi::open(0, 1)),
//     RAMPPI_PARAM_LIST(xyr, n_xyr, 3, "m", "circles as [x, y, r] rows", ramppi::any()));
//
// Defaults are the in-class initialisers of Params; the table only adds what a config
// loader and `ramppi plugins` need: key, type, unit, doc, range.
#pragma once
#include <stddef.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <new>
#include <type_traits>

#include "plugin_abi.hpp"

namespace ramppi {

constexpr ParamRange any() { return ParamRange{0, 0, 0, 0, 0, 0}; }
constexpr ParamRange open(double lo, double hi) { return ParamRange{lo, hi, 1, 1, 1, 1}; }
constexpr ParamRange closed(double lo, double hi) { return ParamRange{lo, hi, 1, 1, 0, 0}; }
constexpr ParamRange at_least(double lo) { return ParamRange{lo, 0, 1, 0, 0, 0}; }
constexpr ParamRange greater_than(double lo) { return ParamRange{lo, 0, 1, 0, 1, 0}; }

template <class Field>
constexpr ParamType param_type_of() {
  if constexpr (std::is_same_v<Field, float>) return ParamType::Float;
  else if constexpr (std::is_same_v<Field, int>)
    return ParamType::Int;
  else if constexpr (std::is_same_v<Field, bool>)
    return ParamType::Bool;
  else
    static_assert(sizeof(Field) == 0, "a parameter field must be float, int or bool");
  return ParamType::Float;
}

// Per-plugin hook for checks across fields; specialise Validator<Math>::check.
template <class Math>
struct Validator {
  static const char* check(const typename Math::Params&, const ValidateContext&) { return nullptr; }
};

// Checks that several plugins' RAMPPI_VALIDATE bodies share (host code). Each returns nullptr
// or a message naming `name`, kept in a thread-local buffer until the next call.

// A per-component list: 1 entry (every component) or state_dim entries. state_dim = 0
// (unknown) accepts only 1 entry.
inline const char* check_per_component_count(const char* name, int n, int state_dim) {
  thread_local char msg[200];
  if (n == 1 || (state_dim > 0 && n == state_dim)) return nullptr;
  std::snprintf(msg, sizeof msg, "%s has %d entries: give 1 (all components) or state_dim = %d",
                name, n, state_dim);
  return msg;
}

// A list of 0-based state indices (config numbers, so floats): integers in [0, state_dim)
// (the upper bound only when state_dim > 0), none listed twice.
inline const char* check_state_indices(const char* name, const float* v, int n, int state_dim) {
  thread_local char msg[200];
  for (int c = 0; c < n; ++c) {
    if (v[c] != std::floor(v[c]) || v[c] < 0.f || (state_dim > 0 && v[c] >= state_dim)) {
      std::snprintf(msg, sizeof msg,
                    "%s[%d] = %g: must be an integer state index in [0, state_dim = %d)", name, c,
                    v[c], state_dim);
      return msg;
    }
    for (int e = 0; e < c; ++e)
      if (v[e] == v[c]) {
        std::snprintf(msg, sizeof msg, "%s lists index %g twice (positions %d and %d)", name, v[c],
                      e, c);
        return msg;
      }
  }
  return nullptr;
}

namespace detail {

// Inside a catch handler: the message of the exception being handled, copied into this
// thread's buffer (no allocation, so it cannot throw itself). Never empty.
inline PluginStatus caught_status() noexcept {
  static thread_local char buf[1024];
  const char* what = "an exception that is not a std::exception";
  try {
    throw;
  } catch (const std::bad_alloc&) {
    what = "out of memory (std::bad_alloc)";
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
  }
  if (!what || !*what) what = "an exception with an empty message";
  size_t n = 0;
  for (; what[n] && n + 1 < sizeof(buf); ++n) buf[n] = what[n];
  buf[n] = '\0';
  return buf;
}

// Runs f(); an exception becomes the status message instead of crossing the plugin ABI.
template <class F>
PluginStatus guarded(F&& f) noexcept {
  try {
    f();
    return nullptr;
  } catch (...) {
    return caught_status();
  }
}

template <class Math>
PluginStatus init_params(void* p) noexcept {
  return guarded([&] { new (p) typename Math::Params{}; });
}
template <class Math>
PluginStatus validate_params(const void* p, const ValidateContext* ctx,
                             const char** problem) noexcept {
  *problem = nullptr;
  return guarded([&] {
    *problem = Validator<Math>::check(*static_cast<const typename Math::Params*>(p), *ctx);
  });
}
template <class Math>
struct ParamTable;  // defined by RAMPPI_PARAMS
}  // namespace detail

}  // namespace ramppi

// The macros below are laid out by hand (clang-format breaks `#field` at a line start).
// clang-format off
// The table's first entry is a sentinel, so a plugin without parameters is RAMPPI_PARAMS(T).
#define RAMPPI_PARAMS(Math, ...)                                                    \
  namespace ramppi::detail {                                                        \
  template <>                                                                       \
  struct ParamTable<Math> {                                                         \
    using P = Math::Params;                                                         \
    static_assert(std::is_standard_layout_v<P> && std::is_trivially_copyable_v<P>,  \
                  "Params must be plain data: it is copied byte for byte to the GPU"); \
    static inline const ::ramppi::ParamSpec specs[] = {::ramppi::ParamSpec{}, __VA_ARGS__}; \
    static constexpr int count = sizeof(specs) / sizeof(specs[0]) - 1;              \
  };                                                                                \
  }

#define RAMPPI_PARAM(field, unit, doc, range)                                           \
  ::ramppi::ParamSpec {                                                                 \
    #field, ::ramppi::param_type_of<decltype(P::field)>(), offsetof(P, field), 0, 0, 0, \
        nullptr, unit, doc, range                                                       \
  }

// An int field holding the index of one of `choices` ("euler,midpoint,rk4").
#define RAMPPI_PARAM_ENUM(field, choices, doc)                                         \
  ::ramppi::ParamSpec {                                                                \
    #field, ::ramppi::ParamType::Enum, offsetof(P, field), 0, 0, 0, choices, "", doc,  \
        ::ramppi::any()                                                                \
  }

// A float array field with an int count field; `row` > 0 allows nested rows of that length.
#define RAMPPI_PARAM_LIST(field, count_field, row, unit, doc, range)                   \
  ::ramppi::ParamSpec {                                                                \
    #field, ::ramppi::ParamType::FloatList, offsetof(P, field),                        \
        sizeof(P::field) / sizeof(float), offsetof(P, count_field), row, nullptr, unit, \
        doc, range                                                                     \
  }

// Cross-field validation: RAMPPI_VALIDATE(Math, p, ctx) { ...; return nullptr; }
#define RAMPPI_VALIDATE(Math, p, ctx)                       \
  template <>                                               \
  inline const char* ::ramppi::Validator<Math>::check(      \
      const Math::Params& p, [[maybe_unused]] const ::ramppi::ValidateContext& ctx)

// Shared by the kind-specific registration macros.
#define RAMPPI_DESCRIPTOR_HEAD(Math, KIND, NAME, DOC)                                    \
  ::ramppi::kPluginMagic, ::ramppi::kPluginAbiVersion, KIND, NAME, DOC, "1.0",          \
      ::ramppi::detail::ParamTable<Math>::specs + 1,                                     \
      ::ramppi::detail::ParamTable<Math>::count, sizeof(Math::Params),                  \
      alignof(Math::Params), &::ramppi::detail::init_params<Math>,                       \
      &::ramppi::detail::validate_params<Math>, ::ramppi_source::Math##_source(), #Math

#if defined(_WIN32)
#define RAMPPI_EXPORT extern "C" __declspec(dllexport)
#else
#define RAMPPI_EXPORT extern "C" __attribute__((visibility("default")))
#endif
// clang-format on
