// [plant] and [run] -> SimulationConfig.
#include <fmt/format.h>

#include <cmath>

#include "ramppi/sim/simulator.hpp"
#include "ramppi/sim/world.hpp"
#include "ramppi/config_reader.hpp"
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
  p.dt_s = static_cast<float>(pr.float_or("dt_s", p.dt_s));
  pr.require(p.dt_s > 0 && std::isfinite(p.dt_s), "dt_s", "must be > 0");
  auto seed = pr.int_or("seed", static_cast<long long>(p.seed));
  pr.require(seed >= 0, "seed", "must be >= 0");
  p.seed = static_cast<unsigned long long>(seed);
  if (auto x0 = pr.get_float_list("initial_state")) {
    if (x0->size() != static_cast<size_t>(nx))
      pr.fail("initial_state", fmt::format("needs {} numbers ({}), got {}", nx,
                                           cc.dynamics.descriptor().dynamics->state_names,
                                           x0->size()));
    p.initial_state.assign(x0->begin(), x0->end());
    for (float v : p.initial_state) pr.require(std::isfinite(v), "initial_state", "must be finite");
  } else {
    p.initial_state.assign(nx, 0.f);
  }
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
  r.duration_s = static_cast<float>(rr.float_or("duration_s", r.duration_s));
  rr.require(r.duration_s > 0 && std::isfinite(r.duration_s), "duration_s", "must be > 0");
  r.laps = static_cast<int>(rr.int_or("laps", r.laps));
  rr.require(r.laps >= 0, "laps", "must be >= 0");
  if (r.laps > 0 && !track_of(*cc.world)) rr.fail("laps", "counting laps needs a track: set world.track");
  r.warmup_laps = static_cast<int>(rr.int_or("warmup_laps", r.warmup_laps));
  rr.require(r.warmup_laps >= 0, "warmup_laps", "must be >= 0");
  r.control_period_s = static_cast<float>(rr.float_or("control_period_s", r.control_period_s));
  rr.require(r.control_period_s >= 0, "control_period_s", "must be >= 0 (0 = the controller's dt_s)");
  if (r.control_period_s > 0 && r.control_period_s < p.dt_s)
    rr.fail("control_period_s", fmt::format("must be >= plant.dt_s = {}", p.dt_s));
  if (auto g = rr.get_float_list("goal")) {
    if (g->size() != 2) rr.fail("goal", "needs [x, y] in metres");
    r.goal.assign(g->begin(), g->end());
  }
  r.goal_radius_m = static_cast<float>(rr.float_or("goal_radius_m", r.goal_radius_m));
  rr.require(r.goal_radius_m > 0, "goal_radius_m", "must be > 0");
  r.stall_timeout_s = static_cast<float>(rr.float_or("stall_timeout_s", r.stall_timeout_s));
  rr.require(r.stall_timeout_s > 0, "stall_timeout_s", "must be > 0");
  r.stall_min_progress_m = static_cast<float>(rr.float_or("stall_min_progress_m", r.stall_min_progress_m));
  rr.require(r.stall_min_progress_m >= 0, "stall_min_progress_m", "must be >= 0");
  r.lap_lockout_s = static_cast<float>(rr.float_or("lap_lockout_s", r.lap_lockout_s));
  rr.require(r.lap_lockout_s >= 0, "lap_lockout_s", "must be >= 0");
  r.max_progress_speed_mps =
      static_cast<float>(rr.float_or("max_progress_speed_mps", r.max_progress_speed_mps));
  rr.require(r.max_progress_speed_mps > 0, "max_progress_speed_mps",
             "must be > 0 (m/s: a larger centreline progress per plant step is a jump)");
  r.lap_tolerance = static_cast<float>(rr.float_or("lap_tolerance", r.lap_tolerance));
  rr.require(r.lap_tolerance >= 0 && r.lap_tolerance < 0.5f, "lap_tolerance",
             "must be in [0, 0.5) (a fraction of the track length)");
  r.line_margin_m = static_cast<float>(rr.float_or("line_margin_m", r.line_margin_m));
  rr.require(r.line_margin_m >= 0, "line_margin_m", "must be >= 0");
  r.max_off_track_m = static_cast<float>(rr.float_or("max_off_track_m", r.max_off_track_m));
  rr.require(r.max_off_track_m > 0, "max_off_track_m", "must be > 0");
  r.log_every = static_cast<int>(rr.int_or("log_every", r.log_every));
  rr.require(r.log_every >= 1, "log_every", "must be >= 1");
  rr.finish();
  return sc;
}

}  // namespace ramppi
