// ramppi SDK: the binary contract between the host and a plugin shared library (ABI v2).
//
// A plugin library exports exactly one symbol, `ramppi_plugin_descriptor`, of type
// PluginDescriptor (extern "C", default visibility). The host checks `magic` and
// `abi_version` before it reads anything else. Plugins do not write this by hand: the
// RAMPPI_*_PLUGIN macros of dynamics_plugin.hpp, cost_plugin.hpp, noise_plugin.hpp and
// risk_plugin.hpp fill it from the plugin's math struct and parameter table.
//
// Everything that crosses the boundary is plain data or a C function pointer, and no exception
// crosses it: every operation returns a PluginStatus, nullptr when it succeeded, else the
// message of what the plugin's code threw (the macros catch everything in every operation).
// The host turns a message into a PluginError naming the plugin and the operation.
//
// ABI history: v1 operations returned void (risk: the float); v2 returns PluginStatus from
// every operation (risk: rho through an out parameter; validate: the problem through one).
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "world.hpp"

namespace ramppi {

constexpr uint32_t kPluginMagic = 0x49504D52u;  // "RMPI"
constexpr uint32_t kPluginAbiVersion = 2;
#define RAMPPI_DESCRIPTOR_SYMBOL "ramppi_plugin_descriptor"

// nullptr: the operation succeeded. Otherwise a message (what the plugin threw), in the plugin's
// thread-local storage until its next operation on the same thread: copy it before calling again.
using PluginStatus = const char*;

enum class PluginKind : int32_t { Dynamics = 1, Cost = 2, Noise = 3, Risk = 4 };

inline const char* to_string(PluginKind k) {
  switch (k) {
    case PluginKind::Dynamics: return "dynamics";
    case PluginKind::Cost: return "cost";
    case PluginKind::Noise: return "noise";
    case PluginKind::Risk: return "risk";
  }
  return "unknown";
}

// ---- parameters -------------------------------------------------------------------------

enum class ParamType : int32_t {
  Float = 1,      // float field;              TOML float (or integer, converted exactly)
  Int = 2,        // int field;                TOML integer
  Bool = 3,       // bool field;               TOML boolean
  Enum = 4,       // int field: index into `choices`; TOML string
  FloatList = 5,  // float[capacity] field + int count field; TOML array of numbers
                  // (nested arrays are flattened row by row: [[x, y, r], ...])
};

inline const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::Float: return "float";
    case ParamType::Int: return "int";
    case ParamType::Bool: return "bool";
    case ParamType::Enum: return "enum";
    case ParamType::FloatList: return "float list";
  }
  return "unknown";
}

// Admissible range of a numeric parameter (for lists: of each element).
struct ParamRange {
  double lo, hi;
  uint8_t has_lo, has_hi;
  uint8_t lo_open, hi_open;
};

struct ParamSpec {
  const char* name;      // TOML key, snake_case, same as the C++ field
  ParamType type;
  size_t offset;         // offsetof(Params, field)
  size_t capacity;       // FloatList: elements the field holds
  size_t count_offset;   // FloatList: offsetof the int element count
  size_t row;            // FloatList: elements per row when given as nested arrays (0: flat)
  const char* choices;   // Enum: comma-separated names, index = stored value
  const char* unit;      // SI unit, "1" for dimensionless
  const char* doc;       // one line: meaning (and where the default comes from)
  ParamRange range;
};

// ---- kind-specific operations (CPU backend: one call per batch) --------------------------

struct DynamicsOps {
  int32_t state_dim;
  int32_t control_dim;
  const char* state_names;    // comma-separated, e.g. "X,Y,psi,vx,vy,omega"
  const char* control_names;  // comma-separated
  // x_next[i] = F(x[i], u[i]) for i < count; x, x_next: [count][state_dim];
  // u: element i at u + i * u_stride (stride 0: one control for all).
  PluginStatus (*step)(const void* params, int count, const float* x, const float* u,
                       int u_stride, float dt, float* x_next);
  // Disturbed step x~_{k+1} = F~(x~_k, u_k, w_k); w: [count][state_dim]; g: per-state scale.
  // The default is F(x, u) + g .* w; a plugin may define its own.
  PluginStatus (*disturbed_step)(const void* params, int count, const float* x, const float* u,
                                 int u_stride, const float* w, const float* g, float dt,
                                 float* x_next);
  int32_t has_custom_disturbed_step;
};

struct CostOps {
  // out[i] += weight * cost(x[i], u[i]) for i < count; u == nullptr at the terminal state.
  PluginStatus (*accumulate)(const void* params, const CostContext* ctx, int count,
                             const float* x, const float* u, int u_stride, int step, float weight,
                             float* out);
};

struct NoiseOps {
  // w[i][0..dim) for i < count, each from its own stream
  // RngStream(seed, purpose, iteration, sample, rollout0 + i, step).
  PluginStatus (*sample)(const void* params, int dim, int count, unsigned long long seed,
                         unsigned int purpose, unsigned int iteration, unsigned int sample,
                         unsigned int rollout0, unsigned int step, float* w);
};

struct RiskSamplesView;  // risk_samples.hpp
struct RiskOps {
  // *rho = risk of the N (already B-scaled) risk costs of one sample.
  PluginStatus (*evaluate)(const void* params, const RiskSamplesView* samples, float* rho);
};

// What validate() may check parameters against.
struct ValidateContext {
  int32_t state_dim;
  int32_t control_dim;
};

// ---- the descriptor ---------------------------------------------------------------------

struct PluginDescriptor {
  uint32_t magic;        // kPluginMagic
  uint32_t abi_version;  // kPluginAbiVersion the plugin was built against
  PluginKind kind;
  const char* name;      // the name configs use
  const char* doc;       // one paragraph: the math, with the paper's equation where there is one
  const char* version;   // the plugin's own version string

  const ParamSpec* params;
  int32_t n_params;
  size_t params_size;    // sizeof(Params)
  size_t params_align;
  PluginStatus (*init_params)(void* params);  // placement-new the defaults
  // *problem = nullptr when the values are admissible together, else a message naming the
  // fields (in thread-local storage until the next call). The status says whether the check
  // itself threw.
  PluginStatus (*validate_params)(const void* params, const ValidateContext* ctx,
                                  const char** problem);

  // Device code for the CUDA backend: the math struct's source text and its type name.
  const char* device_source;
  const char* device_type;

  const DynamicsOps* dynamics;  // exactly one of these is non-null, matching `kind`
  const CostOps* cost;
  const NoiseOps* noise;
  const RiskOps* risk;
};

}  // namespace ramppi
