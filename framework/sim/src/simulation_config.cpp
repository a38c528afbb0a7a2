// [plant] and [run] -> SimulationConfig.
#include <fmt/format.h>

#include <cmath>

#include "ramppi/sim/simulator.hpp"
#include "ramppi/sim/world.hpp"
#include "ramppi/config_reader.hpp"

namespace ramppi {

using detail::TableReader;

SimulationConfig load_simulation_config(const std::filesystem::path& file,
                                        const ControllerConfig& cc) {
  const std::string source = file.string();
  toml::table doc = detail::parse_toml_file(source);
  SimulationConfig sc;
  PlantSettings& p = sc.plant;
  RunSettings& r = sc.run;
  const int nx = cc.state_dim();
  const ValidateContext ctx{nx, cc.control_dim()};

  const toml::table empty;
  const toml::table* pt = doc["plant"].as_table();
  TableReader pr(pt ? *pt : empty, source, "plant");
  plant_settings().read(pr, p, ctx);
  if (p.initial_state.empty()) p.initial_state.assign(nx, 0.f);
  if (const toml::table* dt = pr.get_table("dynamics")) {
    TableReader r2(*dt, source, "plant.dynamics");
    auto name = r2.get_string("plugin").value_or(cc.dynamics.name());
    try {
      p.dynamics = cc.host->instantiate(name, PluginKind::Dynamics, *dt, {"plugin"}, source, ctx);
    } catch (const PluginError& e) {
      r2.fail("plugin", e.what());
    }
    if (p.dynamics.descriptor().dynamics->state_dim != nx ||
        p.dynamics.descriptor().dynamics->control_dim != cc.control_dim())
      r2.fail_here("the plant's dynamics must have the controller's state and control dimensions");
  } else {
    p.dynamics = cc.dynamics;
  }
  if (const toml::table* dt = pr.get_table("disturbance")) {
    p.disturbance = detail::read_disturbance(*dt, source, "plant.disturbance", *cc.host, ctx);
    p.disturbed = true;
  }
  pr.finish();

  const toml::table* rt = doc["run"].as_table();
  TableReader rr(rt ? *rt : empty, source, "run");
  run_settings().read(rr, r, ctx);
  if (r.laps > 0 && !track_of(*cc.world)) rr.fail("laps", "counting laps needs a track: set world.track");
  if (r.control_period_s > 0 && r.control_period_s < p.dt_s)
    rr.fail("control_period_s", fmt::format("must be >= plant.dt_s = {}", p.dt_s));
  if (static_cast<double>(r.duration_s) / p.dt_s > 2e9)
    rr.fail("duration_s", fmt::format("is more than 2e9 plant steps of plant.dt_s = {} s", p.dt_s));
  rr.finish();
  return sc;
}

}  // namespace ramppi
