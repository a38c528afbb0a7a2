#include "cpu_fused_source.hpp"

#include <fmt/format.h>

#include <map>
#include <sstream>

namespace ramppi::detail {

namespace {

std::string header(const std::string& name) {
  for (const auto& [n, text] : fused_headers())
    if (n == name) {
      // Pasted in dependency order: drop the include guards' pragma and the local includes.
      std::istringstream in(text);
      std::string line, out = fmt::format("#line 1 \"{}\"\n", name);
      while (std::getline(in, line)) {
        if (line.rfind("#pragma once", 0) == 0 || line.rfind("#include \"", 0) == 0) line.clear();
        out += line + "\n";
      }
      return out;
    }
  throw BackendError("the CPU backend's embedded header " + name + " is missing (a build error)");
}

// The `struct Params { ... };` of a math struct's source: [begin, end) or npos.
std::pair<size_t, size_t> params_block(const std::string& s) {
  const size_t b = s.find("struct Params");
  if (b == std::string::npos) return {b, b};
  size_t i = s.find('{', b);
  if (i == std::string::npos) return {std::string::npos, std::string::npos};
  int depth = 0;
  for (; i < s.size(); ++i) {
    if (s[i] == '{') ++depth;
    if (s[i] == '}' && --depth == 0) break;
  }
  const size_t semi = s.find(';', i);
  if (i >= s.size() || semi == std::string::npos) return {std::string::npos, std::string::npos};
  return {b, semi + 1};
}

}  // namespace

FusedCpuSource generate_fused_cpu_source(const ControllerConfig& c, bool fuse_noise) {
  FusedCpuSource out;
  const bool risk = c.risk.enabled && c.settings.rollouts > 0;
  std::vector<const PluginInstance*> all = {&c.dynamics};
  for (const auto* list : {&c.running, &c.terminal})
    for (const CostTerm& t : *list) all.push_back(&t.plugin);
  if (risk)
    for (const CostTerm& t : c.risk_costs) all.push_back(&t.plugin);
  fuse_noise = fuse_noise && risk;
  if (fuse_noise) all.push_back(&c.disturbance.noise);

  std::string scalar_params, lane_math;
  std::map<std::string, std::string> seen;  // math type -> plugin name
  for (const PluginInstance* p : all) {
    const PluginDescriptor& d = p->descriptor();
    if (d.device_source == nullptr || d.device_type == nullptr || *d.device_source == 0) {
      out.why_not = fmt::format("plugin '{}' ({}) has no device source (RAMPPI_DEVICE_CODE)",
                                p->name(), p->file().string());
      return out;
    }
    if (auto it = seen.find(d.device_type); it != seen.end()) {
      if (it->second != d.name) {
        out.why_not = fmt::format("plugins '{}' and '{}' both define the math type '{}'",
                                  it->second, d.name, d.device_type);
        return out;
      }
      continue;
    }
    seen[d.device_type] = d.name;
    if (!out.plugins.empty()) out.plugins += ", ";
    out.plugins += d.name;
    std::string text = d.device_source;
    const auto [b, e] = params_block(text);
    if (b == std::string::npos && e != std::string::npos) {
      out.why_not = fmt::format("plugin '{}': its Params struct could not be found in its source",
                                d.name);
      return out;
    }
    if (b != std::string::npos) {
      scalar_params += fmt::format(
          "#line 1 \"plugin {} (Params)\"\nnamespace ramppi_scalar {{ struct {} {{\n{}\n}}; }}\n",
          d.name, d.device_type, text.substr(b, e - b));
      text = text.substr(0, b) +
             fmt::format("using Params = ::ramppi_scalar::{}::Params;", d.device_type) +
             text.substr(e);
    }
    lane_math += fmt::format("#line 1 \"plugin {} ({})\"\n{}\n", d.name,
                             p->file().filename().string(), text);
  }

  const auto& dyn = *c.dynamics.descriptor().dynamics;
  const int nx = dyn.state_dim, nu = dyn.control_dim;
  // Nothing of the config's values is in the source (parameters and weights are passed at run
  // time), so configs that differ only in values share one compiled library.
  std::string s = "// ramppi CPU fused lane kernels\n";
  s += header("hd.hpp") + header("world.hpp") + header("lane_types.hpp") +
       header("lane_random.hpp");
  s += "#define RAMPPI_LANE_KERNELS 1\n#define float ramppi::LaneF\n" + header("integrators.hpp") +
       "#undef float\n";
  s += scalar_params;
  s += "#define float ramppi::LaneF\n" + lane_math + "#undef float\n";
  s += header("cpu_fused_abi.hpp");
  s += "#line 1 \"ramppi generated lane kernels\"\n";
  s += fmt::format("constexpr int NX = {}, NU = {};\n", nx, nu);
  s += "static_assert(ramppi::kLanes <= ramppi::kFusedMaxLanes, \"lane width\");\n";
  // The random draws of kDrawSteps steps at a time, before those steps: they do not depend on
  // the state, so the draws of consecutive steps (Philox rounds, Box-Muller's log and sine
  // polynomials: long dependent chains) are close together in the instruction stream and run
  // side by side; drawn inside each step they wait behind its dynamics. The same draws.
  s += "constexpr int kDrawSteps = 8;\n";
  s += R"(namespace {
using ramppi::LaneF;
inline LaneF load_lanes(const float* p, int stride, int n) {
  ramppi::LaneVf r;
  for (int l = 0; l < ramppi::kLanes; ++l) r[l] = p[(l < n ? l : n - 1) * stride];
  return LaneF(r);
}
inline void store_lanes(LaneF v, float* p, int n) {
  for (int l = 0; l < n; ++l) p[l] = v[l];
}
// p[l * stride] = v[l] for the first n lanes (one scatter where AVX-512 has it).
inline void store_strided(LaneF v, float* p, int stride, int n) {
#if defined(__AVX512F__)
  if (n == ramppi::kLanes) {
    const __m512i idx = _mm512_mullo_epi32(
        _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
        _mm512_set1_epi32(stride));
    _mm512_i32scatter_ps(p, idx, reinterpret_cast<__m512>(v.v), 4);
    return;
  }
#endif
  for (int l = 0; l < n; ++l) p[l * stride] = v[l];
}
}  // namespace
)";
  // Cost weights, in the order of out.weights.
  auto weight_index = [&](float w) {
    out.weights.push_back(w);
    return out.weights.size() - 1;
  };
  // Parameter references, in the order of out.params.
  auto param = [&](const PluginInstance& p) {
    const int i = static_cast<int>(out.params.size());
    out.params.push_back(p.params());
    return fmt::format("(*static_cast<const ::ramppi_scalar::{}::Params*>(a->params[{}]))",
                       p.descriptor().device_type, i);
  };
  const std::string dtype = c.dynamics.descriptor().device_type;
  const std::string pd = param(c.dynamics);
  auto cost_terms = [&](const std::vector<CostTerm>& terms, const char* acc, const char* u) {
    std::string b;
    for (const CostTerm& t : terms)
      b += fmt::format("    {} += a->weights[{}] * {}::cost({}, ctx, x, {}, k);\n", acc,
                       weight_index(t.weight), t.plugin.descriptor().device_type, param(t.plugin),
                       u);
    return b;
  };
  // Nominal rollouts: the same order of operations as the per-call path (cpu_backend.cpp).
  s +=
      "extern \"C\" __attribute__((flatten)) void ramppi_fused_nominal(const ramppi::FusedNominalArgs* a) {\n"
      "  const ramppi::CostContext& ctx = *a->ctx;\n"
      "  LaneF x[NX], xn[NX], u[NU];\n"
      "  for (int j = 0; j < NX; ++j) x[j] = ctx.x0[j];\n"
      "  LaneF cost = 0.f, eps[NU], zb[kDrawSteps][NU];\n"
      "  for (int j = 0; j < NU; ++j) eps[j] = 0.f;\n"
      "  unsigned k0, k1;\n"
      "  ramppi::lane_stream_key(a->seed, 1u /* kRngExploration */, k0, k1);\n"
      "  ramppi::LaneVu sample, zero{};\n"
      "  for (int l = 0; l < ramppi::kLanes; ++l) sample[l] = static_cast<unsigned>(a->sample0 + (l < a->n ? l : a->n - 1));\n"
      "  const ramppi::LaneM centred{reinterpret_cast<ramppi::LaneVi>(sample) < a->with_mean};\n"
      "  for (int k = 0; k < a->K; ++k) {\n"
      "    if (k % kDrawSteps == 0)  // the next block's normals, independent of the state\n"
      "      ramppi::lane_steps_normals(k0, k1, a->iteration, sample, zero, static_cast<unsigned>(k),\n"
      "                                 a->K - k < kDrawSteps ? a->K - k : kDrawSteps, NU, zb[0], NU);\n"
      "    const LaneF* z = zb[k % kDrawSteps];\n"
      "    for (int i = 0; i < NU; ++i) {\n"
      "      LaneF e = 0.f;\n"
      "      for (int j = 0; j <= i; ++j) e += a->chol[i * NU + j] * z[j];\n"
      "      eps[i] = a->integrated ? eps[i] + e * a->dt : e;\n"
      "      const LaneF mean = ramppi::choose(centred, LaneF(a->V[k * NU + i]), LaneF(0.f));\n"
      "      u[i] = ramppi::clampf(mean + eps[i], a->u_min[i], a->u_max[i]);\n"
      "      store_strided(u[i], a->U + k * NU + i, a->u_stride, a->n);\n"
      "    }\n";
  s += cost_terms(c.running, "cost", "u");
  s += "    if (a->gamma != 0.f) {\n"
       "      const float* v = a->V + k * NU;\n"
       "      LaneF acc = 0.f;\n"
       "      for (int i = 0; i < NU; ++i)\n"
       "        for (int j = 0; j < NU; ++j) acc += v[i] * a->sigma_inv[i * NU + j] * u[j];\n"
       "      cost += a->gamma * acc;\n"
       "    }\n";
  s += fmt::format("    {}::step({}, x, u, a->dt, xn);\n", dtype, pd);
  s += "    for (int j = 0; j < NX; ++j) x[j] = xn[j];\n  }\n  {\n    const int k = a->K;\n";
  s += cost_terms(c.terminal, "cost", "nullptr");
  s += "  }\n  store_lanes(cost, a->S, a->n);\n}\n";

  // Disturbed rollouts of one sample.
  s +=
      "extern \"C\" __attribute__((flatten)) void ramppi_fused_risk(const ramppi::FusedRiskArgs* a) {\n";
  if (risk) {
    s += "  const ramppi::CostContext& ctx = *a->ctx;\n"
         "  LaneF x[NX], xn[NX], u[NU], w[NX], g[NX];\n"
         "  for (int j = 0; j < NX; ++j) { x[j] = ctx.x0[j]; g[j] = a->g[j]; }\n";
    if (fuse_noise)
      s += "  // The disturbance streams' first blocks (one per 4 state components, at most 2: a\n"
           "  // Gaussian's words) of 4 steps at a time, by lane_philox4; later blocks as drawn.\n"
           "  constexpr int kNoiseBlocks = NX <= 4 ? 1 : 2;\n"
           "  ramppi::LaneVu ahead[4][kNoiseBlocks][4];\n"
           "  unsigned nk0, nk1;\n"
           "  ramppi::lane_stream_key(a->seed, 2u /* kRngDisturbance */, nk0, nk1);\n";
    s += "  LaneF L = 0.f, peak = -__builtin_inff();\n"
         "  ramppi::LaneVu sample, rollout;\n"
         "  ramppi::LaneVi u_offset;\n"
         "  for (int l = 0; l < ramppi::kLanes; ++l) {\n"
         "    const int f = a->rollout0 + (l < a->n ? l : a->n - 1), s = f / a->per_sample;\n"
         "    sample[l] = static_cast<unsigned>(a->sample + s);\n"
         "    rollout[l] = static_cast<unsigned>(f - s * a->per_sample);\n"
         "    u_offset[l] = s * a->u_stride;\n"
         "  }\n"
         "  (void)sample;\n"
         "  const bool one_sample = a->rollout0 + a->n <= a->per_sample;\n"
         "  for (int k = 0; k < a->K; ++k) {\n"
         "    for (int j = 0; j < NU; ++j)\n"
         "      u[j] = one_sample ? LaneF(a->U[k * NU + j])\n"
         "                        : ramppi::gather(a->U + k * NU + j, ramppi::LaneI(u_offset));\n"
         "    LaneF l = 0.f;\n";
    s += cost_terms(c.risk_costs, "l", "u");
    s += "    L += l;\n"
         "    peak = ramppi::choose(peak < l, l, peak);\n";
    if (fuse_noise)
      s += fmt::format(
          "    if (k % 4 == 0)  // the first blocks of the next 4 steps' streams, at once\n"
          "      ramppi::lane_first_blocks4<kNoiseBlocks>(nk0, nk1, a->iteration, sample, rollout,\n"
          "                                               static_cast<unsigned>(k), ahead);\n"
          "    ramppi::RngStream rng(a->seed, 2u /* kRngDisturbance */, a->iteration, sample, "
          "rollout, static_cast<unsigned>(k));\n"
          "    rng.ahead = ahead[k % 4];\n"
          "    rng.n_ahead = kNoiseBlocks;\n"
          "    {}::sample({}, rng, NX, w);\n",
          c.disturbance.noise.descriptor().device_type, param(c.disturbance.noise));
    else
      s += "    const float* wk = a->w + k * a->w_step_stride;\n"
           "    for (int j = 0; j < NX; ++j) w[j] = load_lanes(wk + j, NX, a->n);\n";
    if (dyn.has_custom_disturbed_step)
      s += fmt::format("    {}::disturbed_step({}, x, u, w, g, a->dt, xn);\n", dtype, pd);
    else
      s += fmt::format("    ramppi::additive_disturbed_step<{}>({}, x, u, w, g, a->dt, xn);\n",
                       dtype, pd);
    s += "    for (int j = 0; j < NX; ++j) x[j] = xn[j];\n  }\n"
         "  store_lanes(L, a->L, a->n);\n  store_lanes(peak, a->peak, a->n);\n";
  }
  s += "}\n";
  s += fmt::format("extern \"C\" const int ramppi_fused_noise = {};\n", fuse_noise ? 1 : 0);
  s += "extern \"C\" const int ramppi_fused_lanes = ramppi::kLanes;\n";
  out.source = std::move(s);
  return out;
}

}  // namespace ramppi::detail
