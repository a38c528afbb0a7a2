// A controller as a config file describes it: settings, and the plugins with their values.
//
// The TOML layout (docs/config.md has every key with its unit, range and default):
//   plugin_path = ["..."]            # extra plugin folders, relative to the config file
//   [controller]  samples (M), rollouts (N), horizon (K), dt_s, lambda, gamma, eta, seed,
//                 control_std | control_cov, u_min, u_max, u_init, shift, backend, threads
//   [controller.risk]  plugin, bound (C_u), penalty (A), variance_scale (B), <plugin keys>
//   [dynamics]         plugin, <plugin keys>
//   [[cost]]           plugin, weight, <plugin keys>     running cost q = sum weight * cost
//   [[terminal_cost]]  plugin, weight, <plugin keys>     phi
//   [[risk_cost]]      plugin, weight, <plugin keys>     l (default: the [[cost]] list, as in
//                                                        the paper, l = q)
//   [disturbance]      plugin, scale (g), <plugin keys>  w_k of the risk rollouts
//   [world]            the world the costs see: read by a ConfigExtensions::read_world (the
//                      simulation library's reads track files and obstacles, ramppi/sim/world.hpp)
//   [plant], [run]     the closed-loop simulation (ramppi/sim/simulator.hpp), read there
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "plugin_host.hpp"
#include "world_data.hpp"

namespace ramppi {

// Algorithm 1's parameters; each field's comment: meaning, unit, range, default's origin.
struct ControllerSettings {
  std::string backend = "cpu";  // "cpu" or "cuda"
  int threads = 0;              // CPU worker threads; 0 = all hardware threads
  int samples = 1024;           // M, sampled control sequences, >= 1 (paper: 1024)
  int rollouts = 0;             // N, disturbed rollouts per sample, >= 0; 0 = plain MPPI
  int horizon = 30;             // K, steps, >= 1 (paper: 30)
  float dt_s = 0.02f;           // DT, controller step, s, > 0 (paper: 0.02)
  float lambda = 0.35f;         // inverse temperature of the weights, > 0 (paper: 0.35)
  float gamma = 0.0f;           // control-cost weight, in [0, lambda]
  float eta = 0.2f;             // fraction of zero-mean samples, in [0, 1) (paper: 0.2)
  unsigned long long seed = 1;  // seed of every random number of the controller
  bool shift = true;            // warm start: shift the mean sequence one step after use
  // How eps^m_k is drawn. "white" (the paper): eps_k ~ N(0, Sigma_eps) independently per
  // step. "integrated" (the authors' platform): eps_k = eps_{k-1} + xi_k dt_s with
  // xi_k ~ N(0, Sigma_eps), i.e. Sigma_eps is the covariance of the control *rate* (1/s);
  // perturbations then persist along the horizon, which finds sustained manoeuvres.
  std::string exploration = "white";
  // CUDA backend: compile the fused kernels with --use_fast_math (faster special functions,
  // less accurate: results move further from the CPU backend's; docs/benchmarks.md).
  bool cuda_fast_math = false;
  std::vector<float> control_cov;  // Sigma_eps, nu x nu row-major, symmetric positive definite
  std::vector<float> u_min, u_max;  // control limits, nu each, u_min < u_max
  std::vector<float> u_init;        // initial mean control, nu (default 0, clamped)
};

// The risk stage (Algorithm 1 lines 16-21).
struct RiskSettings {
  bool enabled = false;       // a risk plugin is named and rollouts > 0
  float bound = 0.5f;         // C_u: the penalty applies when rho_m > C_u
  float penalty = 10.0f;      // A >= 0 (paper: 10)
  float variance_scale = 1.f; // B >= 0: L_a = B (L - mean L) + mean L, the paper's (18)
};

struct CostTerm {
  PluginInstance plugin;
  float weight = 1.f;
};

struct DisturbanceSettings {
  PluginInstance noise;       // w_k
  std::vector<float> scale;   // g, per state component (the authors: DT)
};

struct ControllerConfig {
  std::filesystem::path source;  // the config file, or "<text>"
  std::shared_ptr<PluginHost> host;
  ControllerSettings settings;
  RiskSettings risk;
  PluginInstance dynamics;
  std::vector<CostTerm> running, terminal, risk_costs;
  PluginInstance risk_metric;    // valid when risk.enabled
  DisturbanceSettings disturbance;
  std::shared_ptr<WorldData> world;

  int state_dim() const { return dynamics.descriptor().dynamics->state_dim; }
  int control_dim() const { return dynamics.descriptor().dynamics->control_dim; }
};

// What a program adds to the config file beyond the controller: how to read [world] into the
// world the costs see, and the top-level tables it reads itself (e.g. "plant", "run"). Without
// read_world a [world] table is refused with a message saying what reads it.
struct ConfigExtensions {
  std::function<WorldData(const toml::table& world, const std::string& source,
                          const std::filesystem::path& base_dir)>
      read_world;
  std::vector<std::string> other_tables;
};

// Reads and validates a whole config file; throws ConfigError or PluginError with a message
// that names file:line:column and says what to do.
ControllerConfig load_controller_config(const std::filesystem::path& file,
                                        const ConfigExtensions& extensions = {});
ControllerConfig parse_controller_config(std::string_view toml_text,
                                         const std::string& source_name = "<text>",
                                         const std::filesystem::path& base_dir = ".",
                                         const ConfigExtensions& extensions = {});

// `--set key=value` on a config file (`ramppi run`, `ramppi bench`; keys and values as in a
// study's --set, docs/studies.md). Returns the config file to load: `config` itself without
// overrides; else a copy of it with each override applied in order and relative world.track and
// plugin_path entries made absolute, written to `out_file` (its folder created; empty: a new
// file in the system's temp folder, which the caller removes). Throws ConfigError naming the
// --set that is wrong.
std::filesystem::path config_with_overrides(const std::filesystem::path& config,
                                            const std::vector<std::string>& sets,
                                            const std::filesystem::path& out_file = {});
// The message of a ConfigError from loading that copy, said of the --set it is about where it
// names the line of one ("--set controller.risk.alpha=1.5: cvar.alpha = 1.5: must be (0, 1)");
// otherwise `message` as it is.
std::string override_error_message(const std::string& message, const std::filesystem::path& written,
                                   const std::vector<std::string>& sets);

}  // namespace ramppi
