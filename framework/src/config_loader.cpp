// [controller], [dynamics], cost lists, [disturbance] -> ControllerConfig.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "ramppi/config.hpp"
#include "ramppi/config_reader.hpp"
#include "ramppi/settings.hpp"

namespace fs = std::filesystem;

namespace ramppi {

using detail::TableReader;

namespace {

const std::vector<std::string> kTopLevelKeys = {"plugin_path", "controller",    "dynamics",
                                                "cost",        "terminal_cost", "risk_cost",
                                                "disturbance", "world"};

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

void read_controller(TableReader& r, ControllerConfig& c) {
  const ValidateContext ctx{c.state_dim(), c.control_dim()};
  controller_settings().read(r, c.settings, ctx);
  finalize_settings(c.settings, c.control_dim());
  if (const toml::table* t = r.get_table("cuda")) {
    TableReader cr(*t, r.file(), "controller.cuda");
    cuda_settings().read(cr, c.settings.cuda, ctx);
    cr.finish();
  }
  if (const toml::table* t = r.get_table("cpu")) {
    TableReader cr(*t, r.file(), "controller.cpu");
    cpu_settings().read(cr, c.settings.cpu, ctx);
    cr.finish();
  }
  if (const toml::table* rt = r.get_table("risk")) {
    TableReader rr(*rt, r.file(), "controller.risk");
    auto name = rr.get_string("plugin");
    if (!name)
      rr.fail_here("[controller.risk] needs plugin = \"<risk plugin name>\" (e.g. \"cvar\")");
    risk_settings().read(rr, c.risk, ctx);
    std::vector<std::string> skip = risk_settings().keys();
    skip.push_back("plugin");
    try {
      c.risk_metric = c.host->instantiate(*name, PluginKind::Risk, *rt, skip, r.file(), ctx);
    } catch (const PluginError& e) {
      rr.fail("plugin", e.what());
    }
    c.risk.enabled = c.settings.rollouts > 0;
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
  c.host = extensions.plugin_search_path.empty()
               ? std::make_shared<PluginHost>()
               : std::make_shared<PluginHost>(extensions.plugin_search_path);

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
      top.fail("world",
               "this program reads no [world] table: load the config with "
               "ramppi::load_world_config (the simulation library, ramppi/sim/world.hpp), "
               "or give the controller its world in C++ (ControllerConfig::world)");
    *c.world = extensions.read_world(*w, source, base_dir);
  }

  const toml::table* ct = top.get_table("controller");
  if (!ct)
    top.fail_here(
        "the config needs a [controller] table (samples, horizon, control_std, u_min, u_max, ...)");
  TableReader cr(*ct, source, "controller");
  read_controller(cr, c);
  cr.finish();

  c.running = read_cost_list(top, "cost", *c.host, ctx);
  c.terminal = read_cost_list(top, "terminal_cost", *c.host, ctx);
  if (top.has("risk_cost")) c.risk_costs = read_cost_list(top, "risk_cost", *c.host, ctx);
  else
    c.risk_costs = c.running;  // the paper: l = q

  if (const toml::table* dt = top.get_table("disturbance")) {
    c.disturbance = detail::read_disturbance(*dt, source, "disturbance", *c.host, ctx);
  } else if (c.risk.enabled) {
    top.fail_here(
        "a risk-aware controller ([controller.risk] with rollouts > 0) needs a "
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
  // A regular file within the input size cap (input_files.hpp), else a ConfigError saying what
  // it is: /dev/zero is refused instead of read forever.
  const std::string text = detail::read_input_file(file.string(), "config");
  fs::path base = file.parent_path();
  if (base.empty()) base = ".";
  return parse_controller_config(text, file.string(), base, extensions);
}

}  // namespace ramppi
