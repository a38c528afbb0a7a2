#include "ramppi/simulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "ramppi/sdk/philox.hpp"
#include "ramppi/track.hpp"

namespace ramppi {

Simulator::Simulator(Controller& controller, SimulationConfig config)
    : controller_(controller), config_(std::move(config)) {}

namespace {
float percentile(std::vector<float> v, float q) {
  if (v.empty()) return 0.f;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5f));
  return v[i];
}
}  // namespace

RunSummary Simulator::run(const std::function<void(const StepRecord&)>& log,
                          const std::function<void(const RunSummary&)>& progress) {
  using clock = std::chrono::steady_clock;
  const ControllerConfig& cc = controller_.config();
  const PlantSettings& p = config_.plant;
  const RunSettings& r = config_.run;
  const WorldData& world = *cc.world;
  const Track* track = world.track.get();
  const int nx = controller_.state_dim(), nu = controller_.control_dim();
  const auto& dyn = *p.dynamics.descriptor().dynamics;

  RunSummary s;
  s.min_obstacle_clearance_m = std::numeric_limits<float>::infinity();
  std::vector<float> x = p.initial_state, xn(nx), w(nx, 0.f), u(nu, 0.f);
  const float period = r.control_period_s > 0 ? r.control_period_s : cc.settings.dt_s;
  const long long steps_per_control = std::max(1LL, std::llround(period / p.dt_s));
  const long long max_steps = std::llround(r.duration_s / p.dt_s);

  std::vector<float> iter_ms;
  bool in_obs = false, off = false;
  float s_prev = track ? track->exact(x[0], x[1]).s : 0.f;
  double progress_total = 0;     // metres along the centreline since the start
  int line_crossings = 0;        // completed laps, warm-up included
  float last_cross_t = -1e9f;
  float lap_start_t = 0;
  int scored_obstacle = 0, scored_boundary = 0;
  float scored_obs_time = 0, scored_bnd_time = 0;
  std::vector<std::pair<float, double>> progress_hist;  // (t, progress_total), for stalls
  auto last_report = clock::now();

  for (long long step = 0; step < max_steps; ++step) {
    const float t = step * p.dt_s;
    if (step % steps_per_control == 0) {
      const auto t0 = clock::now();
      u = controller_.compute(x);
      iter_ms.push_back(std::chrono::duration<float, std::milli>(clock::now() - t0).count());
      ++s.iterations;
    }
    if (p.disturbed)
      p.disturbance.noise.sample_noise(nx, 1, p.seed, kRngPlant, static_cast<unsigned>(step), 0,
                                       0, 0, w.data());
    if (p.disturbed)
      dyn.disturbed_step(p.dynamics.params(), 1, x.data(), u.data(), 0, w.data(),
                         p.disturbance.scale.data(), p.dt_s, xn.data());
    else
      dyn.step(p.dynamics.params(), 1, x.data(), u.data(), 0, p.dt_s, xn.data());
    x.swap(xn);
    const float tn = t + p.dt_s;
    if (!std::all_of(x.begin(), x.end(), [](float v) { return std::isfinite(v); })) {
      s.failed = true;
      s.failure = fmt::format("the plant state became non-finite at t = {:.2f} s", tn);
      break;
    }

    // Collisions: entries (rising edges) and time inside, per 0.01 s plant step.
    bool now_obs = false;
    for (int i = 0; i < world.n_obstacles(); ++i) {
      const float* o = &world.obstacles[3 * i];
      const float d = std::hypot(x[0] - o[0], x[1] - o[1]) - o[2];
      s.min_obstacle_clearance_m = std::min(s.min_obstacle_clearance_m, d);
      now_obs |= d < 0;
    }
    bool now_off = false;
    if (track) {
      const TrackPoint tp = track->exact(x[0], x[1]);
      now_off = tp.d < 0;
      float ds = tp.s - s_prev;
      if (ds > 0.5f * track->length) ds -= track->length;
      if (ds < -0.5f * track->length) ds += track->length;
      progress_total += ds;
      s_prev = tp.s;
      const int laps_done = static_cast<int>(std::floor(progress_total / track->length));
      if (laps_done > line_crossings && tn - last_cross_t >= r.lap_lockout_s) {
        line_crossings = laps_done;
        last_cross_t = tn;
        if (line_crossings > r.warmup_laps) {
          s.lap_times_s.push_back(tn - lap_start_t);
          s.laps = static_cast<int>(s.lap_times_s.size());
        }
        lap_start_t = tn;
      }
    }
    const bool scoring = !track || line_crossings >= r.warmup_laps;
    if (now_obs && !in_obs) ++s.obstacle_collisions, scored_obstacle += scoring;
    if (now_off && !off) ++s.boundary_violations, scored_boundary += scoring;
    if (now_obs) s.obstacle_time_s += p.dt_s, scored_obs_time += scoring * p.dt_s;
    if (now_off) s.boundary_time_s += p.dt_s, scored_bnd_time += scoring * p.dt_s;
    in_obs = now_obs;
    off = now_off;

    if (log && step % r.log_every == 0)
      log(StepRecord{tn, x, u, now_obs, now_off, line_crossings});

    if (r.goal.size() == 2 && std::hypot(x[0] - r.goal[0], x[1] - r.goal[1]) < r.goal_radius_m) {
      s.goal_reached = true;
      s.goal_time_s = tn;
      s.sim_time_s = tn;
      break;
    }
    if (r.laps > 0 && s.laps >= r.laps) {
      s.sim_time_s = tn;
      break;
    }
    // Stall: too little progress (along the track, or towards nowhere: speed) in the window.
    const double here = track ? progress_total : 0.0;
    progress_hist.emplace_back(tn, track ? here : static_cast<double>(s.iterations));
    if (track && tn > r.stall_timeout_s) {
      while (progress_hist.size() > 1 && progress_hist.front().first < tn - r.stall_timeout_s)
        progress_hist.erase(progress_hist.begin());
      if (here - progress_hist.front().second < r.stall_min_progress_m) {
        s.failed = true;
        s.failure = fmt::format("no progress: less than {} m along the track in {} s (t = {:.2f} s)",
                                r.stall_min_progress_m, r.stall_timeout_s, tn);
        s.sim_time_s = tn;
        break;
      }
    }
    s.sim_time_s = tn;
    if (progress && clock::now() - last_report > std::chrono::milliseconds(500)) {
      last_report = clock::now();
      s.iteration_ms_median = percentile(iter_ms, 0.5f);
      progress(s);
    }
  }
  if (r.laps > 0 && track && s.laps < r.laps && !s.failed) {
    s.failed = true;
    s.failure = fmt::format("only {} of {} laps in {} s", s.laps, r.laps, r.duration_s);
  }
  if (!s.lap_times_s.empty()) {
    const double mean = std::accumulate(s.lap_times_s.begin(), s.lap_times_s.end(), 0.0) /
                        s.lap_times_s.size();
    double var = 0;
    for (float l : s.lap_times_s) var += (l - mean) * (l - mean);
    s.lap_time_mean_s = static_cast<float>(mean);
    s.lap_time_std_s = s.lap_times_s.size() > 1
                           ? static_cast<float>(std::sqrt(var / (s.lap_times_s.size() - 1)))
                           : 0.f;
  }
  if (track && s.laps > 0) {
    s.collisions_per_lap = static_cast<float>(scored_obstacle + scored_boundary) / s.laps;
    s.collision_time_per_lap_s = (scored_obs_time + scored_bnd_time) / s.laps;
  } else if (!track) {
    s.collisions_per_lap = static_cast<float>(s.obstacle_collisions + s.boundary_violations);
  }
  if (!std::isfinite(s.min_obstacle_clearance_m)) s.min_obstacle_clearance_m = 0;
  s.iteration_ms_median = percentile(iter_ms, 0.5f);
  s.iteration_ms_p90 = percentile(iter_ms, 0.9f);
  return s;
}

std::string summary_json(const RunSummary& s, const std::string& config_file) {
  std::string laps;
  for (size_t i = 0; i < s.lap_times_s.size(); ++i)
    laps += fmt::format("{}{:.4f}", i ? ", " : "", s.lap_times_s[i]);
  auto esc = [](std::string v) {
    std::string o;
    for (char c : v) {
      if (c == '"' || c == '\\') o += '\\';
      o += c;
    }
    return o;
  };
  return fmt::format(
      "{{\n  \"config\": \"{}\",\n  \"laps\": {},\n  \"lap_times_s\": [{}],\n"
      "  \"lap_time_mean_s\": {:.4f},\n  \"lap_time_std_s\": {:.4f},\n"
      "  \"collisions_per_lap\": {:.4f},\n  \"collision_time_per_lap_s\": {:.4f},\n"
      "  \"obstacle_collisions\": {},\n  \"boundary_violations\": {},\n"
      "  \"obstacle_time_s\": {:.3f},\n  \"boundary_time_s\": {:.3f},\n"
      "  \"min_obstacle_clearance_m\": {:.4f},\n"
      "  \"goal_reached\": {},\n  \"goal_time_s\": {:.3f},\n  \"failed\": {},\n"
      "  \"failure\": \"{}\",\n  \"sim_time_s\": {:.3f},\n  \"iterations\": {},\n"
      "  \"iteration_ms_median\": {:.4f},\n  \"iteration_ms_p90\": {:.4f}\n}}\n",
      esc(config_file), s.laps, laps, s.lap_time_mean_s, s.lap_time_std_s, s.collisions_per_lap,
      s.collision_time_per_lap_s, s.obstacle_collisions, s.boundary_violations, s.obstacle_time_s,
      s.boundary_time_s, s.min_obstacle_clearance_m, s.goal_reached, s.goal_time_s, s.failed,
      esc(s.failure), s.sim_time_s, s.iterations, s.iteration_ms_median, s.iteration_ms_p90);
}

}  // namespace ramppi
