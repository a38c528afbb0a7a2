// [controller], [dynamics], cost lists, [disturbance] -> ControllerConfig.
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <fstream>
#include <sstream>

#include "ramppi/config.hpp"
#include "ramppi/config_reader.hpp"
#include "ramppi/config_reader.hpp"

namespace fs = std::filesystem;

namespace ramppi {

using detail::TableReader;

namespace {

const std::vector<std::string> kTopLevelKeys = {
    "plugin_path", "controller", "dynamics",   "cost", "terminal_cost",
    "risk_cost",   "disturbance", "world"};

// One [[cost]]-style entry: plugin name, weight, then the plugin's own keys.
CostTerm read_cost(const toml::table& t, const std::string& file, const std::string& path,
                   PluginHost& host, const ValidateContext& ctx) {
  TableReader r(t, file, path);
  auto name = r.get_string("plugin");
  if (!name) r.fail_here(fmt::format("[{}] needs plugin = \"<cost plugin name>\"", path));
  CostTerm term;
  term.weight = static_cast<float>(r.float_or("weight", 1.0));
  r.require(std::isfinite(term.weight), "weight", "must be finite");
  try {
    term.plugin = host.instantiate(*name, PluginKind::Cost, t, {"plugin", "weight"}, file, ctx);
  } catch (const PluginError& e) {
    r.fail("plugin", e.what());
  }
  return term;
}

std::vector<CostTerm> read_cost_list(TableReader& top, const std::string& key, PluginHost& host,
                                     const ValidateContext& ctx) {
  std::vector<CostTerm> out;
  const toml::array* a = top.get_array(key);
  if (!a) return out;
  int i = 0;
  for (const toml::node& n : *a) {
    const toml::table* t = n.as_table();
    if (!t) top.fail(key, fmt::format("write each entry as a [[{}]] table", key));
    out.push_back(read_cost(*t, top.file(), fmt::format("{}[{}]", key, i++), host, ctx));
  }
  return out;
}

std::vector<float> read_vector(TableReader& r, std::string_view key, size_t n,
                               std::vector<float> def) {
  auto v = r.get_float_list(key);
  if (!v) return def;
  if (v->size() != n)
    r.fail(key, fmt::format("needs {} numbers (one per control component), got {}", n, v->size()));
  std::vector<float> out(v->begin(), v->end());
  for (float x : out) r.require(std::isfinite(x), key, "every element must be finite");
  return out;
}

void read_controller(TableReader& r, ControllerConfig& c) {
  ControllerSettings& s = c.settings;
  const int nu = c.control_dim();
  s.backend = r.string_or("backend", s.backend);
  r.require(s.backend == "cpu" || s.backend == "cuda", "backend", "must be \"cpu\" or \"cuda\"");
  s.threads = static_cast<int>(r.int_or("threads", s.threads));
  r.require(s.threads >= 0 && s.threads <= 1024, "threads", "must be in [0, 1024] (0 = all cores)");
  auto M = r.int_or("samples", s.samples);
  r.require(M >= 1 && M <= (1 << 24), "samples", "must be >= 1 (and at most 2^24)");
  s.samples = static_cast<int>(M);
  auto N = r.int_or("rollouts", s.rollouts);
  r.require(N >= 0 && N <= 65536, "rollouts", "must be >= 0 (0 = plain MPPI) and at most 65536");
  s.rollouts = static_cast<int>(N);
  auto K = r.int_or("horizon", s.horizon);
  r.require(K >= 1 && K <= 100000, "horizon", "must be in [1, 100000]");
  s.horizon = static_cast<int>(K);
  s.dt_s = static_cast<float>(r.float_or("dt_s", s.dt_s));
  r.require(s.dt_s > 0 && std::isfinite(s.dt_s), "dt_s", "must be > 0");
  s.lambda = static_cast<float>(r.float_or("lambda", s.lambda));
  r.require(s.lambda > 0 && std::isfinite(s.lambda), "lambda", "must be > 0");
  s.gamma = static_cast<float>(r.float_or("gamma", s.gamma));
  r.require(s.gamma >= 0 && s.gamma <= s.lambda, "gamma",
            fmt::format("must be in [0, lambda] = [0, {}] (the paper's (3))", s.lambda));
  s.eta = static_cast<float>(r.float_or("eta", s.eta));
  r.require(s.eta >= 0 && s.eta < 1, "eta", "must be in [0, 1)");
  auto seed = r.int_or("seed", static_cast<long long>(s.seed));
  r.require(seed >= 0, "seed", "must be >= 0");
  s.seed = static_cast<unsigned long long>(seed);
  s.shift = r.bool_or("shift", s.shift);
  s.cuda_fast_math = r.bool_or("cuda_fast_math", s.cuda_fast_math);
  s.exploration = r.string_or("exploration", s.exploration);
  r.require(s.exploration == "white" || s.exploration == "integrated", "exploration",
            "must be \"white\" (eps_k ~ N(0, Sigma), the paper) or \"integrated\" (Sigma is the "
            "covariance of the control rate, the authors' platform)");

  // Sigma_eps: control_std (diagonal) or control_cov (full); exactly one.
  if (r.has("control_std") && r.has("control_cov"))
    r.fail("control_cov", "give either control_std or control_cov, not both");
  if (auto sd = r.get_float_list("control_std")) {
    if (sd->size() != static_cast<size_t>(nu))
      r.fail("control_std", fmt::format("needs {} numbers (one per control), got {}", nu, sd->size()));
    s.control_cov.assign(nu * nu, 0.f);
    for (int j = 0; j < nu; ++j) {
      r.require((*sd)[j] > 0 && std::isfinite((*sd)[j]), "control_std", "every element must be > 0");
      s.control_cov[j * nu + j] = static_cast<float>((*sd)[j] * (*sd)[j]);
    }
  } else if (auto cov = r.get_float_list("control_cov")) {
    if (cov->size() != static_cast<size_t>(nu * nu))
      r.fail("control_cov", fmt::format("needs {} x {} numbers, got {}", nu, nu, cov->size()));
    Eigen::MatrixXd S(nu, nu);
    for (int i = 0; i < nu * nu; ++i) S(i / nu, i % nu) = (*cov)[i];
    if (!S.isApprox(S.transpose(), 1e-9)) r.fail("control_cov", "must be symmetric");
    Eigen::LLT<Eigen::MatrixXd> llt(S);
    if (llt.info() != Eigen::Success) r.fail("control_cov", "must be positive definite");
    s.control_cov.assign(cov->begin(), cov->end());
  } else {
    r.fail_here("[controller] needs control_std = [...] or control_cov = [[...], ...] (Sigma_eps)");
  }

  if (!r.has("u_min") || !r.has("u_max"))
    r.fail_here("[controller] needs u_min and u_max (control limits, one number per control)");
  s.u_min = read_vector(r, "u_min", nu, {});
  s.u_max = read_vector(r, "u_max", nu, {});
  for (int j = 0; j < nu; ++j)
    if (!(s.u_min[j] < s.u_max[j]))
      r.fail("u_max", fmt::format("u_max[{}] = {} must be > u_min[{}] = {}", j, s.u_max[j], j,
                                  s.u_min[j]));
  // Default: 0 moved into the limits.
  std::vector<float> init0(nu);
  for (int j = 0; j < nu; ++j) init0[j] = std::min(std::max(0.f, s.u_min[j]), s.u_max[j]);
  s.u_init = read_vector(r, "u_init", nu, init0);
  for (int j = 0; j < nu; ++j)
    r.require(s.u_init[j] >= s.u_min[j] && s.u_init[j] <= s.u_max[j], "u_init",
              "must lie within [u_min, u_max]");

  if (const toml::table* rt = r.get_table("risk")) {
    TableReader rr(*rt, r.file(), "controller.risk");
    auto name = rr.get_string("plugin");
    if (!name) rr.fail_here("[controller.risk] needs plugin = \"<risk plugin name>\" (e.g. \"cvar\")");
    c.risk.bound = static_cast<float>(rr.float_or("bound", c.risk.bound));
    rr.require(std::isfinite(c.risk.bound), "bound", "must be finite");
    c.risk.penalty = static_cast<float>(rr.float_or("penalty", c.risk.penalty));
    rr.require(c.risk.penalty >= 0 && std::isfinite(c.risk.penalty), "penalty", "must be >= 0");
    c.risk.variance_scale = static_cast<float>(rr.float_or("variance_scale", c.risk.variance_scale));
    rr.require(c.risk.variance_scale >= 0 && std::isfinite(c.risk.variance_scale),
               "variance_scale", "must be >= 0");
    try {
      c.risk_metric = c.host->instantiate(*name, PluginKind::Risk, *rt,
                                          {"plugin", "bound", "penalty", "variance_scale"},
                                          r.file(), {c.state_dim(), nu});
    } catch (const PluginError& e) {
      rr.fail("plugin", e.what());
    }
    c.risk.enabled = s.rollouts > 0;
  }
}

}  // namespace

ControllerConfig parse_controller_config(std::string_view text, const std::string& source,
                                         const fs::path& base_dir,
                                         const ConfigExtensions& extensions) {
  toml::table doc = detail::parse_toml(text, source);
  TableReader top(doc, source, "");
  ControllerConfig c;
  c.source = source;
  c.host = std::make_shared<PluginHost>();

  if (auto paths = top.get_array("plugin_path")) {
    std::vector<fs::path> dirs;
    for (const toml::node& n : *paths) {
      auto s = n.as_string();
      if (!s) top.fail("plugin_path", "must be an array of folder names (strings)");
      fs::path p(s->get());
      dirs.push_back(p.is_absolute() ? p : base_dir / p);
    }
    c.host->prepend_search_path(dirs);
  }

  // Dynamics first: its dimensions are needed to check everything else.
  const toml::table* dyn = top.get_table("dynamics");
  if (!dyn) top.fail_here("the config needs a [dynamics] table with plugin = \"<name>\"");
  {
    TableReader r(*dyn, source, "dynamics");
    auto name = r.get_string("plugin");
    if (!name) r.fail_here("[dynamics] needs plugin = \"<dynamics plugin name>\"");
    try {
      c.dynamics = c.host->instantiate(*name, PluginKind::Dynamics, *dyn, {"plugin"}, source,
                                       {0, 0});
    } catch (const PluginError& e) {
      r.fail("plugin", e.what());
    }
  }
  const ValidateContext ctx{c.state_dim(), c.control_dim()};

  c.world = std::make_shared<WorldData>();
  if (const toml::table* w = top.get_table("world")) {
    if (!extensions.read_world)
      top.fail("world", "this program reads no [world] table: load the config with "
                        "ramppi::load_world_config (the simulation library, ramppi/sim/world.hpp), "
                        "or give the controller its world in C++ (ControllerConfig::world)");
    *c.world = extensions.read_world(*w, source, base_dir);
  }

  const toml::table* ct = top.get_table("controller");
  if (!ct) top.fail_here("the config needs a [controller] table (samples, horizon, control_std, u_min, u_max, ...)");
  TableReader cr(*ct, source, "controller");
  read_controller(cr, c);
  cr.finish();

  c.running = read_cost_list(top, "cost", *c.host, ctx);
  c.terminal = read_cost_list(top, "terminal_cost", *c.host, ctx);
  if (top.has("risk_cost"))
    c.risk_costs = read_cost_list(top, "risk_cost", *c.host, ctx);
  else
    c.risk_costs = c.running;  // the paper: l = q

  if (const toml::table* dt = top.get_table("disturbance")) {
    c.disturbance = detail::read_disturbance(*dt, source, "disturbance", *c.host, ctx);
  } else if (c.risk.enabled) {
    top.fail_here("a risk-aware controller ([controller.risk] with rollouts > 0) needs a "
                  "[disturbance] table naming the noise plugin of the risk rollouts");
  }
  if (c.risk.enabled && c.risk_costs.empty())
    top.fail_here("a risk-aware controller needs risk costs: [[cost]] entries or [[risk_cost]]");

  top.allow(kTopLevelKeys);
  top.allow(extensions.other_tables);
  top.finish();
  return c;
}

ControllerConfig load_controller_config(const fs::path& file, const ConfigExtensions& extensions) {
  std::ifstream in(file);
  if (!in)
    throw ConfigError(fmt::format("{}: cannot open the config file: check the path", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  fs::path base = file.parent_path();
  if (base.empty()) base = ".";
  return parse_controller_config(ss.str(), file.string(), base, extensions);
}

}  // namespace ramppi
