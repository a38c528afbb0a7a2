#include "kernel_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <map>

namespace ramppi::cuda {

namespace {

// Each plugin instance's parameters reach the kernels one of two ways:
//  - constant (default): every float (and float list entry) and every cost weight is read
//    from the constant-memory blob `ramppi_params` at run time, so a new value compiles
//    nothing (the source, and so the cached cubin, stays the same); int, enum and bool
//    parameters (indices, counts, the integrator: what selects code paths and registers) stay
//    literals, so an index such as x_index still selects a register instead of forcing the
//    state into local memory;
//  - baked (controller.cuda.params = "baked"): every value a literal, which the compiler folds;
//    a new value compiles a new kernel (cached per source).
struct Blob {
  bool baked = false;
  std::vector<unsigned char> bytes;
  std::string defs;
  int count = 0;
  // The expression of a float: a literal (baked) or its constant-memory word.
  std::string value(float v, size_t at) const {
    if (baked) return fmt::format("{:#.9g}f", v);
    return fmt::format("ramppi_param({})", at);
  }
  size_t reserve(const void* data, size_t size) {
    const size_t off = (bytes.size() + 15) / 16 * 16;
    bytes.resize(off + std::max<size_t>(size, 1));
    std::copy_n(static_cast<const unsigned char*>(data), size, bytes.data() + off);
    return off;
  }
  // A cost weight.
  std::string weight(float w) { return value(w, reserve(&w, sizeof w)); }
  // Appends one instance; returns the C++ expression of its Params.
  std::string add(const PluginInstance& p) {
    const size_t off = reserve(p.params(), p.params_size());
    const PluginDescriptor& d = p.descriptor();
    const std::string fn = fmt::format("ramppi_p{}", count++);
    const auto* base = static_cast<const unsigned char*>(p.params());
    std::string body =
        fmt::format("__device__ __forceinline__ {0}::Params {1}() {{\n  {0}::Params p{{}};\n",
                    d.device_type, fn);
    for (int i = 0; i < d.n_params; ++i) {
      const ParamSpec& sp = d.params[i];
      const unsigned char* at = base + sp.offset;
      switch (sp.type) {
        case ParamType::Float:
          body += fmt::format("  p.{} = {};\n", sp.name,
                              value(*reinterpret_cast<const float*>(at), off + sp.offset));
          break;
        case ParamType::Int:
        case ParamType::Enum:
          body += fmt::format("  p.{} = {};\n", sp.name, *reinterpret_cast<const int*>(at));
          break;
        case ParamType::Bool:
          body += fmt::format("  p.{} = {};\n", sp.name,
                              *reinterpret_cast<const bool*>(at) ? "true" : "false");
          break;
        case ParamType::FloatList: {
          const int n = *reinterpret_cast<const int*>(base + sp.count_offset);
          for (int j = 0; j < n; ++j)
            body += fmt::format("  p.{}[{}] = {};\n", sp.name, j,
                                value(reinterpret_cast<const float*>(at)[j],
                                      off + sp.offset + 4 * j));
          body += fmt::format(
              "  *reinterpret_cast<int*>(reinterpret_cast<unsigned char*>(&p) + {}) = {};\n",
              sp.count_offset, n);
          break;
        }
      }
    }
    defs += body + "  return p;\n}\n";
    return fn + "()";
  }
};

std::string cost_sum(const std::vector<CostTerm>& terms, Blob& blob, bool terminal) {
  std::string body = "  float q = 0.f;\n";
  for (const CostTerm& t : terms) {
    const std::string weight = blob.weight(t.weight);
    const std::string params = blob.add(t.plugin);
    body += fmt::format("  q += {} * {}::cost({}, ctx, x, {}, k);\n", weight,
                        t.plugin.descriptor().device_type, params, terminal ? "nullptr" : "u");
  }
  return body + "  return q;\n";
}

}  // namespace

FusedSource generate_fused_source(const ControllerConfig& c, FusedKernels kernels) {
  FusedSource out;
  Blob blob;
  blob.baked = c.settings.cuda.params == CudaParams::baked;
  const auto& dyn = *c.dynamics.descriptor().dynamics;
  std::string s;
  // Nothing of the config file itself (its path, float values unless baked) is in the text:
  // configs that differ only there share one cached cubin.
  s += "// ramppi fused pipeline\n";
  // Only the entry points the backend launches (pipeline.cuh): each RA-MPPI or MPPI rollout
  // kernel inlines every plugin, and compiling the ones a layout does not use cost most of
  // the compile (docs/benchmarks.md).
  const bool every = kernels == FusedKernels::all;
  s += fmt::format(
      "#define RAMPPI_KERNEL_MPPI {}\n#define RAMPPI_KERNEL_MPPI_PRESAMPLED {}\n"
      "#define RAMPPI_KERNEL_RISK_BLOCK {}\n#define RAMPPI_KERNEL_RISK_SPLIT {}\n",
      int(every || kernels == FusedKernels::mppi),
      int(every || kernels == FusedKernels::mppi_presampled),
      int(every || kernels == FusedKernels::risk_block),
      int(every || kernels == FusedKernels::risk_split));
  s += fmt::format("#define RAMPPI_NX {}\n#define RAMPPI_NU {}\n", dyn.state_dim, dyn.control_dim);
  // x+ = f(x, u) + g w: the nominal rollout can share the disturbed rollouts' loop (w = 0).
  s += fmt::format("#define RAMPPI_ADDITIVE_DISTURBANCE {}\n",
                   dyn.has_custom_disturbed_step ? 0 : 1);
  s += "#include \"hd.hpp\"\n#include \"philox.hpp\"\n#include \"world.hpp\"\n"
       "#include \"integrators.hpp\"\n#include \"risk_stage.hpp\"\n#include \"block_samples.cuh\"\n"
       "#include \"pipeline_settings.hpp\"\n";

  // Each plugin's math, once per type.
  std::map<std::string, std::string> seen;  // math type -> plugin name
  std::vector<const PluginInstance*> all = {&c.dynamics};
  for (const auto* list : {&c.running, &c.terminal, &c.risk_costs})
    for (const CostTerm& t : *list) all.push_back(&t.plugin);
  const bool risk = c.risk.enabled;
  if (risk) {
    all.push_back(&c.disturbance.noise);
    all.push_back(&c.risk_metric);
  }
  for (const PluginInstance* p : all) {
    const PluginDescriptor& d = p->descriptor();
    if (auto it = seen.find(d.device_type); it != seen.end()) {
      if (it->second != d.name)
        throw BackendError(fmt::format(
            "plugins '{}' and '{}' both define the device type '{}': the fused kernel needs "
            "unique math struct names; rename one of them",
            it->second, d.name, d.device_type));
      continue;
    }
    seen[d.device_type] = d.name;
    if (!out.plugins.empty()) out.plugins += ", ";
    out.plugins += d.name;
    s += fmt::format("#line 1 \"plugin {} ({})\"\n{}\n", d.name, p->file().filename().string(),
                     d.device_source);
  }
  s += "#line 1 \"ramppi generated hooks\"\n";

  const std::string dyn_params = blob.add(c.dynamics);
  std::string hooks;
  hooks += fmt::format(
      "__device__ __forceinline__ void hook_step(const float* x, const float* u, float dt, float* xn) {{\n"
      "  {}::step({}, x, u, dt, xn);\n}}\n",
      c.dynamics.descriptor().device_type, dyn_params);
  if (dyn.has_custom_disturbed_step)
    hooks += fmt::format(
        "__device__ __forceinline__ void hook_disturbed_step(const float* x, const float* u, const float* w, "
        "const float* g, float dt, float* xn) {{\n  {}::disturbed_step({}, x, u, w, g, dt, xn);\n}}\n",
        c.dynamics.descriptor().device_type, dyn_params);
  else
    hooks += fmt::format(
        "__device__ __forceinline__ void hook_disturbed_step(const float* x, const float* u, const float* w, "
        "const float* g, float dt, float* xn) {{\n  ramppi::additive_disturbed_step<{}>({}, x, u, w, g, dt, xn);\n}}\n",
        c.dynamics.descriptor().device_type, dyn_params);
  hooks +=
      "__device__ __forceinline__ float hook_running(const ramppi::CostContext& ctx, const float* x, "
      "const float* u, int k) {\n" +
      cost_sum(c.running, blob, false) + "}\n";
  hooks +=
      "__device__ __forceinline__ float hook_terminal(const ramppi::CostContext& ctx, const float* x, "
      "int k) {\n" +
      cost_sum(c.terminal, blob, true) + "}\n";
  if (risk) {
    hooks +=
        "__device__ __forceinline__ float hook_risk_cost(const ramppi::CostContext& ctx, const float* x, "
        "const float* u, int k) {\n" +
        cost_sum(c.risk_costs, blob, false) + "}\n";
    hooks += fmt::format(
        "__device__ __forceinline__ void hook_noise(ramppi::RngStream& rng, float* w) {{\n"
        "  {}::sample({}, rng, RAMPPI_NX, w);\n}}\n",
        c.disturbance.noise.descriptor().device_type, blob.add(c.disturbance.noise));
    hooks += fmt::format(
        "__device__ __forceinline__ float hook_risk(const ramppi::BlockSamples& s) {{\n"
        "  return {}::evaluate({}, s);\n}}\n",
        c.risk_metric.descriptor().device_type, blob.add(c.risk_metric));
  } else {
    hooks +=
        "__device__ __forceinline__ float hook_risk_cost(const ramppi::CostContext&, const float*, "
        "const float*, int) { return 0.f; }\n"
        "__device__ __forceinline__ void hook_noise(ramppi::RngStream&, float* w) {\n"
        "  for (int i = 0; i < RAMPPI_NX; ++i) w[i] = 0.f;\n}\n"
        "__device__ __forceinline__ float hook_risk(const ramppi::BlockSamples&) { return 0.f; }\n";
  }
  const size_t blob_size = std::max<size_t>((blob.bytes.size() + 15) / 16 * 16, 16);
  s += fmt::format("__constant__ __align__(16) unsigned char ramppi_params[{}];\n", blob_size);
  s += "__device__ __forceinline__ float ramppi_param(int at) {\n"
       "  return *reinterpret_cast<const float*>(ramppi_params + at);\n}\n";
  s += "__constant__ ramppi::PipelineSettings ramppi_settings;\n";
  s += blob.defs;
  s += hooks;
  s += "#include \"pipeline.cuh\"\n";
  blob.bytes.resize(blob_size);
  out.source = std::move(s);
  out.params = std::move(blob.bytes);
  return out;
}

}  // namespace ramppi::cuda
