// Studies (study.hpp): points = base config + overrides, run in parallel, resumable;
// results.csv, aggregate.csv, study.json and the printed table.
#include "ramppi/study.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "ramppi/controller.hpp"
#include "ramppi/error.hpp"
#include "ramppi/track.hpp"
#include "config_overrides.hpp"
#include "toml_reader.hpp"

namespace fs = std::filesystem;

namespace ramppi {

// ---------------------------------------------------------------- world.json, run_config

namespace {

std::string json_floats(const std::vector<float>& v) {
  std::string o = "[";
  for (size_t i = 0; i < v.size(); ++i) o += fmt::format("{}{:.5g}", i ? ", " : "", v[i]);
  return o + "]";
}

std::string json_escape(const std::string& v) {
  std::string o;
  for (char c : v) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      o += fmt::format("\\u{:04x}", static_cast<int>(c));
      continue;
    }
    o += c;
  }
  return o;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", p.string()));
    out << text;
  }
  fs::rename(tmp, p);
}

}  // namespace

std::string world_json(const WorldData& world) {
  std::string o = "{\n";
  if (const Track* t = world.track.get()) {
    o += fmt::format("  \"track\": {{\n    \"name\": \"{}\",\n    \"length_m\": {:.4f},\n",
                     json_escape(t->name), t->length);
    o += fmt::format("    \"centreline\": {},\n", json_floats(t->xy));
    o += fmt::format("    \"left\": {},\n", json_floats(t->boundary(true)));
    o += fmt::format("    \"right\": {},\n", json_floats(t->boundary(false)));
    // The start/finish line: across the track at s = 0, to the walls on both sides.
    const Track::Pose p = t->pose_at(0.f);
    const float nx = -std::sin(p.heading), ny = std::cos(p.heading);
    float wl = 0.3f, wr = 0.3f;
    if (!t->left_width.empty()) wl = t->left_width[0], wr = t->right_width[0];
    o += fmt::format("    \"start_line\": [{:.5g}, {:.5g}, {:.5g}, {:.5g}],\n", p.x + wl * nx,
                     p.y + wl * ny, p.x - wr * nx, p.y - wr * ny);
    o += fmt::format("    \"start_heading_rad\": {:.5g}\n  }},\n", p.heading);
  } else {
    o += "  \"track\": null,\n";
  }
  o += "  \"obstacles\": [";
  for (int i = 0; i < world.n_obstacles(); ++i)
    o += fmt::format("{}[{:.5g}, {:.5g}, {:.5g}]", i ? ", " : "", world.obstacles[3 * i],
                     world.obstacles[3 * i + 1], world.obstacles[3 * i + 2]);
  return o + "]\n}\n";
}

RunSummary run_config(const fs::path& config, const fs::path& out, const RunFiles& files,
                      const std::function<void(const RunSummary&)>& progress) {
  ControllerConfig cc = load_controller_config(config);
  if (files.threads >= 0) cc.settings.threads = files.threads;
  SimulationConfig sc = load_simulation_config(config, cc);
  fs::create_directories(out);
  write_text(out / "world.json", world_json(*cc.world));
  Controller controller(std::move(cc));
  const auto& dyn = *controller.config().dynamics.descriptor().dynamics;
  std::ofstream log;
  const fs::path log_path = out / "log.csv";
  if (files.write_log) {
    log.open(log_path);
    if (!log) throw std::runtime_error(fmt::format("cannot write {}", log_path.string()));
    log << "t," << dyn.state_names << ',' << dyn.control_names << ",in_obstacle,off_track,lap\n";
  }
  Simulator sim(controller, sc);
  std::string line;
  RunSummary s = sim.run(
      [&](const StepRecord& r) {
        if (!files.write_log) return;
        line = fmt::format("{:.3f}", r.t);
        for (float v : r.x) line += fmt::format(",{:.6g}", v);
        for (float v : r.u) line += fmt::format(",{:.6g}", v);
        line += fmt::format(",{},{},{}\n", r.in_obstacle, r.off_track, r.lap);
        log << line;
      },
      progress);
  if (files.write_log) log.close();
  write_text(out / "summary.json", summary_json(s, config.string()));
  return s;
}

// ---------------------------------------------------------------- study definition

// The columns of results.csv after id, the axes, seed and risk.
const std::vector<std::string> kMetricColumns = {
    "samples", "rollouts", "laps", "invalid_laps", "lap_time_mean_s", "lap_time_std_s",
    "collisions_per_lap", "obstacle_per_lap", "boundary_per_lap", "collision_time_per_lap_s",
    "scored_distance_laps", "collisions_per_lap_distance",
    "scored_obstacle_collisions", "scored_boundary_violations", "obstacle_collisions",
    "boundary_violations", "obstacle_time_s", "boundary_time_s", "progress_jumps",
    "min_obstacle_clearance_m", "sim_time_s", "iterations", "iteration_ms_median",
    "iteration_ms_mean", "wall_s", "failed", "failure"};


namespace {

using detail::absolutize;
using detail::erase_path;
using detail::get_path;
using detail::make_override;
using detail::Override;
using detail::set_path;
using detail::split_path;
using detail::TableReader;

struct Level {
  std::string label;
  std::vector<Override> overrides;
};

struct Axis {
  std::string name;    // the column name: the dotted key, or the variant axis name
  std::string short_name;
  std::vector<Level> levels;
  bool risk_only = false;  // every override is under controller.risk: not applied to MPPI
};

std::string node_label(const toml::node& n) {
  if (auto s = n.as_string()) return s->get();
  if (auto f = n.as_floating_point()) return fmt::format("{}", f->get());
  if (auto i = n.as_integer()) return fmt::format("{}", i->get());
  if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
  if (auto a = n.as_array()) {
    std::string o = "[";
    for (size_t i = 0; i < a->size(); ++i) {
      if (i) o += ' ';
      o += node_label(*a->get(i));
    }
    return o + "]";
  }
  std::ostringstream os;
  if (auto t = n.as_table()) os << toml::toml_formatter(*t, toml::format_flags::none);
  else if (auto a = n.as_array()) os << *a;
  else n.visit([&](auto&& v) { os << v; });
  std::string o = os.str();
  std::replace(o.begin(), o.end(), '\n', ' ');
  return o;
}

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

// Keys of a table in file order.
std::vector<std::pair<std::string, const toml::node*>> ordered(const toml::table& t) {
  std::vector<std::pair<std::string, const toml::node*>> out;
  for (auto&& [k, v] : t) out.emplace_back(std::string(k.str()), &v);
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return line_of(*a.second) < line_of(*b.second); });
  return out;
}

// Flattens nested tables into dotted paths, until a key that contains a dot or a non-table.
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (auto& [k, v] : ordered(t)) {
    const std::string path = prefix.empty() ? k : prefix + "." + k;
    if (v->is_table() && k.find('.') == std::string::npos)
      flatten(*v->as_table(), path, out);
    else
      out.emplace_back(path, v);
  }
}

// A column name for a dotted key: its last part, or the last two where the last says too
// little ("random_obstacles.seed", "disturbance.plugin", "cost.1.weight" -> "1.weight").
std::string short_name(const std::string& path) {
  const auto parts = split_path(path);
  static const std::set<std::string> generic{"seed", "plugin", "scale", "std", "weight", "p", "a",
                                             "lo", "hi"};
  if (parts.size() > 1 && generic.count(parts.back()))
    return parts[parts.size() - 2] + "." + parts.back();
  return parts.back();
}

std::string slug(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') o += c;
    else if (!o.empty() && o.back() != '_') o += '_';
  }
  while (!o.empty() && o.back() == '_') o.pop_back();
  return o.empty() ? "x" : o.substr(0, 40);
}

long long int_at(toml::table& doc, const std::string& path, long long def) {
  toml::node* n = get_path(doc, path);
  if (!n) return def;
  if (auto v = n->as_integer()) return v->get();
  return def;
}

struct Point {
  std::string id;
  std::vector<std::string> labels;  // per axis ("-" where not applied)
  long long seed = 0;
  bool risk = true;
  long long samples = 0, rollouts = 0;
  std::string config_text;
};

struct Study {
  fs::path file, dir, base;
  std::vector<long long> seeds{1};
  std::vector<std::string> seed_keys{"plant.seed", "controller.seed"};
  int laps = -1;
  double max_lap_s = 20;
  int workers = 0;
  bool baseline_total = true;
  std::vector<Override> sets;
  std::vector<Axis> axes;
};

Study load_study(const StudyOptions& o) {
  Study st;
  st.file = o.file;
  st.dir = fs::absolute(o.file).parent_path();
  const std::string source = o.file.string();
  toml::table doc = detail::parse_toml_file(source);
  TableReader top(doc, source, "");
  const toml::table* s = top.get_table("study");
  if (!s) top.fail_here("a study file needs a [study] table with base = \"<config file>\"");
  TableReader r(*s, source, "study");
  auto base = r.get_string("base");
  if (!base) r.fail_here("[study] needs base = \"<config file>\" (relative to the study file)");
  st.base = fs::path(*base).is_absolute() ? fs::path(*base) : st.dir / *base;
  if (!fs::exists(st.base)) r.fail("base", fmt::format("{} does not exist", st.base.string()));
  if (auto a = r.get_array("seeds")) {
    st.seeds.clear();
    for (auto& n : *a) {
      auto v = n.as_integer();
      if (!v || v->get() < 0) r.fail("seeds", "must be a list of integers >= 0");
      st.seeds.push_back(v->get());
    }
    if (st.seeds.empty()) r.fail("seeds", "needs at least one seed");
  }
  if (auto a = r.get_array("seed_keys")) {
    st.seed_keys.clear();
    for (auto& n : *a) {
      auto v = n.as_string();
      if (!v) r.fail("seed_keys", "must be a list of dotted keys (strings)");
      st.seed_keys.push_back(v->get());
    }
  }
  st.laps = static_cast<int>(r.int_or("laps", -1));
  r.require(st.laps == -1 || st.laps >= 1, "laps", "must be >= 1");
  st.max_lap_s = r.float_or("max_lap_s", st.max_lap_s);
  r.require(st.max_lap_s > 0, "max_lap_s", "must be > 0");
  st.workers = static_cast<int>(r.int_or("workers", 0));
  r.require(st.workers >= 0, "workers", "must be >= 0 (0 = hardware threads)");
  st.baseline_total = r.bool_or("baseline_total_trajectories", true);
  r.finish();

  if (const toml::table* t = top.get_table("set")) {
    std::vector<std::pair<std::string, const toml::node*>> flat;
    flatten(*t, "", flat);
    for (auto& [p, v] : flat) st.sets.push_back(make_override(p, *v));
  }
  // Axes in file order: [grid] keys, then [variants.*] in their order.
  std::vector<std::pair<int, Axis>> axes;
  if (const toml::table* g = top.get_table("grid")) {
    std::vector<std::pair<std::string, const toml::node*>> flat;
    flatten(*g, "", flat);
    for (auto& [p, v] : flat) {
      auto a = v->as_array();
      if (!a || a->empty())
        throw ConfigError(fmt::format("{}:{}: grid.\"{}\": write the values as a non-empty list",
                                      source, line_of(*v), p));
      Axis ax;
      ax.name = p;
      ax.short_name = short_name(p);
      ax.risk_only = p.rfind("controller.risk", 0) == 0;
      for (auto& n : *a) ax.levels.push_back(Level{node_label(n), {make_override(p, n)}});
      axes.emplace_back(line_of(*v), std::move(ax));
    }
  }
  if (const toml::table* vs = top.get_table("variants")) {
    for (auto& [name, node] : ordered(*vs)) {
      auto t = node->as_table();
      if (!t || t->empty())
        throw ConfigError(fmt::format("{}:{}: [variants.{}] needs named variants: name = {{ \"key\" = value }}",
                                      source, line_of(*node), name));
      // The axis name becomes a column of results.csv beside the study's own columns.
      if (name == "id" || name == "seed" || name == "risk" ||
          std::find(kMetricColumns.begin(), kMetricColumns.end(), name) != kMetricColumns.end())
        throw ConfigError(fmt::format("{}:{}: [variants.{}]: '{}' is a column of results.csv "
                                      "already (the study's own); name the axis otherwise, "
                                      "e.g. [variants.setting]",
                                      source, line_of(*node), name, name));
      Axis ax;
      ax.name = name;
      ax.short_name = name;
      ax.risk_only = true;
      for (auto& [vname, vnode] : ordered(*t)) {
        auto vt = vnode->as_table();
        if (!vt)
          throw ConfigError(fmt::format("{}:{}: variants.{}.{}: write the variant as a table of "
                                        "overrides, {{ \"key\" = value, ... }}",
                                        source, line_of(*vnode), name, vname));
        // Each entry of a variant is one override, its value as it stands (a table replaces
        // the whole table there: "disturbance" = { plugin = "uniform", ... }).
        Level lv{vname, {}};
        for (auto& [p, v] : ordered(*vt)) {
          lv.overrides.push_back(make_override(p, *v));
          if (p.rfind("controller.risk", 0) != 0) ax.risk_only = false;
        }
        ax.levels.push_back(std::move(lv));
      }
      axes.emplace_back(line_of(*node), std::move(ax));
    }
  }
  std::stable_sort(axes.begin(), axes.end(), [](auto& a, auto& b) { return a.first < b.first; });
  for (auto& [l, a] : axes) st.axes.push_back(std::move(a));
  top.allow({"study", "set", "grid", "variants"});
  top.finish();

  for (const std::string& kv : o.sets) st.sets.push_back(detail::parse_override(kv));
  if (o.laps > 0) st.laps = o.laps;
  if (o.workers >= 0) st.workers = o.workers;
  if (!o.seeds.empty()) st.seeds = o.seeds;
  return st;
}

bool touches_risk(const Override& o) { return o.path.rfind("controller.risk", 0) == 0; }

// What makes a finished point the same point: its config as TOML, without the comment line (it
// names the study file's absolute path) and without controller.threads (set from this machine's
// cores and the worker count; the CPU backend's numbers do not depend on it). So a study
// resumes on a machine with other cores or with another --workers (finished points merged from
// a GPU machine, say).
std::string resume_identity(const std::string& config_text) {
  try {
    toml::table doc = toml::parse(config_text);
    erase_path(doc, "controller.threads");
    std::ostringstream os;
    os << doc;
    return os.str();
  } catch (const toml::parse_error&) {
    return {};  // an unreadable config.toml: never the same point
  }
}

std::vector<Point> make_points(const Study& st) {
  toml::table base = detail::parse_toml_file(st.base.string());
  absolutize(base, fs::absolute(st.base).parent_path());
  const int hw = std::max(1u, std::thread::hardware_concurrency());
  const int workers = st.workers > 0 ? st.workers : hw;
  std::vector<Point> points;
  std::set<std::string> seen;
  std::vector<size_t> idx(st.axes.size(), 0);
  const std::string where = st.file.string();
  while (true) {
    for (long long seed : st.seeds) {
      toml::table doc = base;
      set_path(doc, "controller.threads", toml::value<int64_t>(std::max(1, hw / workers)), where);
      // The study's laps first: [set], the axes and --set may still override run.*.
      if (st.laps > 0) {
        set_path(doc, "run.laps", toml::value<int64_t>(st.laps), where);
        const long long warm = int_at(doc, "run.warmup_laps", 1);
        set_path(doc, "run.duration_s", toml::value<double>((st.laps + warm) * st.max_lap_s), where);
      }
      for (const auto& o : st.sets)
        if (o.path != "risk") set_path(doc, o.path, o.value(), where);
      // The risk flag first: MPPI points skip the axes under controller.risk.
      bool risk = true;
      auto apply_risk = [&](const Override& o) {
        if (o.path != "risk") return false;
        auto b = o.value().as_boolean();
        if (!b) throw ConfigError(fmt::format("{}: risk = {}: must be true or false", where, node_label(o.value())));
        risk = b->get();
        return true;
      };
      for (const auto& o : st.sets) apply_risk(o);
      for (size_t a = 0; a < st.axes.size(); ++a)
        for (const auto& o : st.axes[a].levels[idx[a]].overrides) apply_risk(o);
      Point p;
      p.seed = seed;
      p.risk = risk;
      for (size_t a = 0; a < st.axes.size(); ++a) {
        const Axis& ax = st.axes[a];
        const Level& lv = ax.levels[idx[a]];
        if (!risk && ax.risk_only) {
          p.labels.push_back("-");
          continue;
        }
        p.labels.push_back(lv.label);
        for (const auto& o : lv.overrides)
          if (o.path != "risk" && (risk || !touches_risk(o))) set_path(doc, o.path, o.value(), where);
      }
      for (const auto& k : st.seed_keys) set_path(doc, k, toml::value<int64_t>(seed), where);
      absolutize(doc, st.dir);
      const long long M = int_at(doc, "controller.samples", 1024);
      const long long N = int_at(doc, "controller.rollouts", 0);
      if (!risk) {
        const long long total = st.baseline_total ? M * std::max(1LL, N) : M;
        set_path(doc, "controller.samples", toml::value<int64_t>(total), where);
        set_path(doc, "controller.rollouts", toml::value<int64_t>(0), where);
        erase_path(doc, "controller.risk");
        p.samples = total;
        p.rollouts = 0;
      } else {
        p.samples = M;
        p.rollouts = N;
        // A base (or override) without the risk stage is plain MPPI as it stands.
        auto* rt = get_path(doc, "controller.risk");
        p.risk = N > 0 && rt && rt->is_table() && rt->as_table()->contains("plugin");
      }
      std::string id;
      for (size_t a = 0; a < st.axes.size(); ++a) {
        if (p.labels[a] == "-") continue;
        id += fmt::format("{}{}-{}", id.empty() ? "" : "_", slug(st.axes[a].short_name), slug(p.labels[a]));
      }
      id += fmt::format("{}seed-{}", id.empty() ? "" : "_", seed);
      if (!seen.insert(id).second) continue;  // an MPPI point shared by several risk settings
      p.id = id;
      std::ostringstream os;
      os << "# ramppi study point " << id << " (from " << fs::absolute(st.file).string() << ")\n"
         << doc << "\n";
      p.config_text = os.str();
      points.push_back(std::move(p));
    }
    // Next combination (the last axis fastest).
    int a = static_cast<int>(st.axes.size()) - 1;
    while (a >= 0 && ++idx[a] == st.axes[a].levels.size()) idx[a--] = 0;
    if (a < 0) break;
  }
  return points;
}

// ---------------------------------------------------------------- rows and CSV

std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\n") == std::string::npos) return v;
  std::string o = "\"";
  for (char c : v) {
    if (c == '"') o += '"';
    o += c == '\n' ? ' ' : c;
  }
  return o + "\"";
}

std::string csv_line(const std::vector<std::string>& f) {
  std::string o;
  for (size_t i = 0; i < f.size(); ++i) {
    if (i) o += ',';
    o += csv_field(f[i]);
  }
  return o + "\n";
}

std::vector<std::vector<std::string>> csv_parse(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cur;
  bool quoted = false, any = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') cur += '"', ++i;
      else if (c == '"') quoted = false;
      else cur += c;
    } else if (c == '"') {
      quoted = any = true;
    } else if (c == ',') {
      row.push_back(cur), cur.clear(), any = true;
    } else if (c == '\n') {
      row.push_back(cur), cur.clear();
      rows.push_back(std::move(row)), row.clear();
      any = false;
    } else if (c != '\r') {
      cur += c, any = true;
    }
  }
  if (any || !cur.empty()) row.push_back(cur), rows.push_back(row);
  return rows;
}

std::string num(double v, int digits = 4) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : std::string("nan");
}

std::vector<std::string> metrics_of(const Point& p, const RunSummary& s, double wall_s) {
  const int driven = s.laps + s.invalid_laps;
  auto per_lap = [&](int n) { return driven > 0 ? num(static_cast<double>(n) / driven) : "nan"; };
  return {std::to_string(p.samples),
          std::to_string(p.rollouts),
          std::to_string(s.laps),
          std::to_string(s.invalid_laps),
          num(s.lap_time_mean_s),
          num(s.lap_time_std_s),
          driven > 0 ? num(s.collisions_per_lap) : "nan",
          per_lap(s.scored_obstacle_collisions),
          per_lap(s.scored_boundary_violations),
          driven > 0 ? num(s.collision_time_per_lap_s) : "nan",
          num(s.scored_distance_laps),
          s.scored_distance_laps > 0 ? num(s.collisions_per_lap_distance) : "nan",
          std::to_string(s.scored_obstacle_collisions),
          std::to_string(s.scored_boundary_violations),
          std::to_string(s.obstacle_collisions),
          std::to_string(s.boundary_violations),
          num(s.obstacle_time_s, 3),
          num(s.boundary_time_s, 3),
          std::to_string(s.progress_jumps),
          num(s.min_obstacle_clearance_m),
          num(s.sim_time_s, 3),
          std::to_string(s.iterations),
          num(s.iteration_ms_median),
          num(s.iteration_ms_mean),
          num(wall_s, 1),
          s.failed ? "true" : "false",
          s.failure};
}

std::vector<std::string> header_of(const Study& st) {
  std::vector<std::string> h{"id"};
  for (const auto& a : st.axes) h.push_back(a.name);
  h.push_back("seed");
  h.push_back("risk");
  h.insert(h.end(), kMetricColumns.begin(), kMetricColumns.end());
  return h;
}

std::vector<std::string> row_of(const Point& p, const std::vector<std::string>& metrics) {
  std::vector<std::string> r{p.id};
  r.insert(r.end(), p.labels.begin(), p.labels.end());
  r.push_back(std::to_string(p.seed));
  r.push_back(p.risk ? "true" : "false");
  r.insert(r.end(), metrics.begin(), metrics.end());
  return r;
}

// ---------------------------------------------------------------- aggregation

double t975(int df) {
  static const double t[] = {0,     12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                             2.262, 2.228,  2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110,
                             2.101, 2.093,  2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
                             2.052, 2.048,  2.045, 2.042};
  if (df <= 0) return NAN;
  return df <= 30 ? t[df] : 1.96;
}

struct Stat {
  double mean = NAN, ci = NAN;
  int n = 0;
};

Stat stat_of(const std::vector<double>& v) {
  Stat s;
  std::vector<double> x;
  for (double d : v)
    if (std::isfinite(d)) x.push_back(d);
  s.n = static_cast<int>(x.size());
  if (x.empty()) return s;
  double m = 0;
  for (double d : x) m += d;
  m /= x.size();
  s.mean = m;
  if (x.size() > 1) {
    double var = 0;
    for (double d : x) var += (d - m) * (d - m);
    var /= (x.size() - 1);
    s.ci = t975(static_cast<int>(x.size()) - 1) * std::sqrt(var / x.size());
  }
  return s;
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

struct Group {
  std::vector<std::string> labels;
  bool risk = true;
  std::vector<int> rows;
  int baseline = -1;
  std::map<std::string, Stat> stats;
  int failed = 0;
};

const std::vector<std::string> kAggregated = {
    "collisions_per_lap", "obstacle_per_lap", "boundary_per_lap", "collision_time_per_lap_s",
    "collisions_per_lap_distance", "scored_distance_laps", "lap_time_mean_s", "laps",
    "iteration_ms_median"};

struct Aggregate {
  std::vector<std::string> axes;
  std::vector<bool> risk_axis;  // the axis decides risk (e.g. a controller variant)
  std::vector<Group> groups;
};

Aggregate aggregate(const Table& t) {
  Aggregate ag;
  const int seed_col = t.col("seed"), risk_col = t.col("risk");
  if (seed_col < 0 || risk_col < 0) throw std::runtime_error("results.csv has no seed/risk columns");
  for (int c = 1; c < seed_col; ++c) ag.axes.push_back(t.header[c]);
  // An axis decides risk when its label always maps to one risk value and both values occur.
  for (size_t a = 0; a < ag.axes.size(); ++a) {
    std::map<std::string, std::set<std::string>> m;
    std::set<std::string> values;
    for (auto& r : t.rows) m[r[1 + a]].insert(r[risk_col]), values.insert(r[risk_col]);
    // ("-": an axis MPPI points leave out, such as alpha, decides nothing.)
    bool decides = values.size() == 2 && !m.count("-");
    for (auto& [l, s] : m) decides &= s.size() == 1;
    ag.risk_axis.push_back(decides);
  }
  std::map<std::vector<std::string>, int> index;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const auto& r = t.rows[i];
    std::vector<std::string> key(r.begin() + 1, r.begin() + seed_col);
    key.push_back(r[risk_col]);
    auto [it, fresh] = index.emplace(key, static_cast<int>(ag.groups.size()));
    if (fresh) {
      Group g;
      g.labels.assign(r.begin() + 1, r.begin() + seed_col);
      g.risk = r[risk_col] == "true";
      ag.groups.push_back(g);
    }
    ag.groups[it->second].rows.push_back(static_cast<int>(i));
  }
  const int laps_col = t.col("laps"), inv_col = t.col("invalid_laps"), fail_col = t.col("failed");
  for (auto& g : ag.groups) {
    for (const auto& m : kAggregated) {
      std::vector<double> v;
      const int c = t.col(m), dist_col = t.col("scored_distance_laps");
      if (c < 0 || dist_col < 0) {
        g.stats[m] = Stat{};
        continue;
      }
      for (int i : g.rows) {
        const auto& r = t.rows[i];
        const bool drove = std::atoi(r[laps_col].c_str()) + std::atoi(r[inv_col].c_str()) > 0;
        const bool per_lap = m != "laps" && m != "iteration_ms_median" && m != "scored_distance_laps";
        if (m == "collisions_per_lap_distance") {
          // Per distance: every run that drove a scored metre counts, failed or not.
          const double dist = std::atof(r[dist_col].c_str());
          if (dist > 0) v.push_back(std::atof(r[c].c_str()));
          continue;
        }
        if (m == "lap_time_mean_s" && std::atoi(r[laps_col].c_str()) == 0) continue;  // no valid lap
        if (drove || !per_lap) v.push_back(std::atof(r[c].c_str()));
      }
      g.stats[m] = stat_of(v);
    }
    for (int i : g.rows) g.failed += t.rows[i][fail_col] == "true";
  }
  // Baselines: the MPPI group that agrees on every axis that is not a risk axis and that MPPI
  // points do not leave out ("-").
  for (auto& g : ag.groups) {
    if (!g.risk) continue;
    for (size_t j = 0; j < ag.groups.size(); ++j) {
      const Group& h = ag.groups[j];
      if (h.risk) continue;
      bool match = true;
      for (size_t a = 0; a < ag.axes.size() && match; ++a)
        if (!ag.risk_axis[a] && h.labels[a] != "-") match = h.labels[a] == g.labels[a];
      if (match) {
        g.baseline = static_cast<int>(j);
        break;
      }
    }
  }
  return ag;
}

std::string pm(const Stat& s, int digits) {
  if (!std::isfinite(s.mean)) return "-";
  if (!std::isfinite(s.ci)) return num(s.mean, digits);
  return num(s.mean, digits) + " +- " + num(s.ci, digits);
}

std::string format_table(const Aggregate& ag) {
  std::vector<std::vector<std::string>> cells;
  std::vector<std::string> head;
  for (auto& a : ag.axes) head.push_back(short_name(a));
  for (const char* h : {"ctrl", "runs", "fail", "laps", "coll/lap (95% CI)", "obst/lap", "bnd/lap",
                        "coll s/lap", "dist laps", "coll/dist-lap", "lap s (95% CI)", "iter ms",
                        "coll ratio", "dist ratio", "lap ratio"})
    head.push_back(h);
  cells.push_back(head);
  for (const auto& g : ag.groups) {
    std::vector<std::string> r = g.labels;
    r.push_back(g.risk ? "RA-MPPI" : "MPPI");
    r.push_back(std::to_string(g.rows.size()));
    r.push_back(std::to_string(g.failed));
    r.push_back(num(g.stats.at("laps").mean, 1));
    r.push_back(pm(g.stats.at("collisions_per_lap"), 3));
    r.push_back(num(g.stats.at("obstacle_per_lap").mean, 3));
    r.push_back(num(g.stats.at("boundary_per_lap").mean, 3));
    r.push_back(num(g.stats.at("collision_time_per_lap_s").mean, 3));
    // Total scored distance over the seeds, in laps.
    r.push_back(num(g.stats.at("scored_distance_laps").mean * g.stats.at("scored_distance_laps").n, 1));
    r.push_back(pm(g.stats.at("collisions_per_lap_distance"), 3));
    r.push_back(pm(g.stats.at("lap_time_mean_s"), 3));
    r.push_back(num(g.stats.at("iteration_ms_median").mean, 2));
    if (g.baseline >= 0) {
      const Group& b = ag.groups[g.baseline];
      auto ratio = [&](const char* m) { return num(g.stats.at(m).mean / b.stats.at(m).mean, 3); };
      r.push_back(ratio("collisions_per_lap"));
      r.push_back(ratio("collisions_per_lap_distance"));
      r.push_back(ratio("lap_time_mean_s"));
    } else {
      r.push_back("");
      r.push_back("");
      r.push_back("");
    }
    cells.push_back(r);
  }
  std::vector<size_t> w(head.size(), 0);
  for (auto& r : cells)
    for (size_t i = 0; i < r.size(); ++i) w[i] = std::max(w[i], r[i].size());
  std::string o;
  for (size_t k = 0; k < cells.size(); ++k) {
    for (size_t i = 0; i < cells[k].size(); ++i)
      o += fmt::format("{}{:<{}}", i ? "  " : "", cells[k][i], w[i]);
    while (!o.empty() && o.back() == ' ') o.pop_back();
    o += "\n";
    if (k == 0) {
      size_t total = 0;
      for (size_t x : w) total += x + 2;
      o += std::string(total - 2, '-') + "\n";
    }
  }
  o += "coll/lap: scored collision events (obstacle entries + track exits) per scored lap, mean "
       "over seeds +- 95% CI (t); dist laps: scored distance driven, in track lengths, all seeds; "
       "coll/dist-lap: collisions per track length driven (partial laps of failed runs "
       "included); ratios: RA-MPPI / the matching MPPI baseline.\n";
  return o;
}

void write_aggregate(const fs::path& dir, const Aggregate& ag) {
  std::vector<std::string> h{"group"};
  for (auto& a : ag.axes) h.push_back(a);
  h.insert(h.end(), {"risk", "runs", "failed", "baseline"});
  for (auto& m : kAggregated) h.push_back(m + "_mean"), h.push_back(m + "_ci");
  h.push_back("collision_ratio");
  h.push_back("collision_distance_ratio");
  h.push_back("lap_time_ratio");
  std::string o = csv_line(h);
  for (size_t i = 0; i < ag.groups.size(); ++i) {
    const Group& g = ag.groups[i];
    std::vector<std::string> r{std::to_string(i)};
    r.insert(r.end(), g.labels.begin(), g.labels.end());
    r.push_back(g.risk ? "true" : "false");
    r.push_back(std::to_string(g.rows.size()));
    r.push_back(std::to_string(g.failed));
    r.push_back(std::to_string(g.baseline));
    for (auto& m : kAggregated) r.push_back(num(g.stats.at(m).mean)), r.push_back(num(g.stats.at(m).ci));
    if (g.baseline >= 0) {
      const Group& b = ag.groups[g.baseline];
      for (const char* m : {"collisions_per_lap", "collisions_per_lap_distance", "lap_time_mean_s"})
        r.push_back(num(g.stats.at(m).mean / b.stats.at(m).mean));
    } else {
      r.insert(r.end(), {"", "", ""});
    }
    o += csv_line(r);
  }
  write_text(dir / "aggregate.csv", o);
  // study.json: what the plots need to know about the axes.
  std::string j = "{\n  \"axes\": [";
  for (size_t a = 0; a < ag.axes.size(); ++a)
    j += fmt::format("{}\"{}\"", a ? ", " : "", json_escape(ag.axes[a]));
  j += "],\n  \"risk_axes\": [";
  bool first = true;
  for (size_t a = 0; a < ag.axes.size(); ++a)
    if (ag.risk_axis[a]) j += fmt::format("{}\"{}\"", first ? "" : ", ", json_escape(ag.axes[a])), first = false;
  j += "]\n}\n";
  write_text(dir / "study.json", j);
}

Table read_table(const fs::path& file) {
  auto rows = csv_parse(read_text(file));
  if (rows.empty()) throw std::runtime_error(fmt::format("{} is empty", file.string()));
  Table t;
  t.header = rows.front();
  for (size_t i = 1; i < rows.size(); ++i)
    if (rows[i].size() == t.header.size()) t.rows.push_back(rows[i]);
  return t;
}

}  // namespace

std::string study_table(const fs::path& dir) {
  Table t = read_table(dir / "results.csv");
  Aggregate ag = aggregate(t);
  write_aggregate(dir, ag);
  return format_table(ag);
}

// ---------------------------------------------------------------- running

int run_study(const StudyOptions& o) {
  using clock = std::chrono::steady_clock;
  Study st = load_study(o);
  std::vector<Point> points = make_points(st);
  const int hw = std::max(1u, std::thread::hardware_concurrency());
  const int workers = std::max(1, std::min<int>(st.workers > 0 ? st.workers : hw,
                                                static_cast<int>(points.size())));
  const fs::path out = o.out;
  fs::create_directories(out / "points");
  write_text(out / "study.toml", read_text(st.file));
  const auto header = header_of(st);

  // Resume: a point is done when its row.csv exists and its config.toml is the same config
  // (resume_identity: the comment line and controller.threads do not count).
  std::vector<std::vector<std::string>> rows(points.size());
  std::vector<size_t> todo;
  int reused = 0, changed = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const fs::path pd = out / "points" / points[i].id;
    if (fs::exists(pd / "row.csv") && fs::exists(pd / "config.toml")) {
      const std::string identity = resume_identity(read_text(pd / "config.toml"));
      if (!identity.empty() && identity == resume_identity(points[i].config_text)) {
        Table t = read_table(pd / "row.csv");
        // A point that could not run (an error) is run again.
        if (t.header == header && t.rows.size() == 1 && t.rows[0].back().rfind("error: ", 0) != 0) {
          rows[i] = t.rows[0];
          ++reused;
          continue;
        }
      } else {
        ++changed;
      }
    }
    todo.push_back(i);
  }
  fmt::print("study {}: {} points ({} axes x {} seeds), {} done before, {} to run{}, {} workers\n",
             st.file.string(), points.size(), st.axes.size(), st.seeds.size(), reused, todo.size(),
             changed ? fmt::format(" ({} with a changed config)", changed) : "", workers);
  std::fflush(stdout);
  if (o.dry_run) {
    // Each point's config is loaded as a run would load it (plugins, parameters, world), once
    // per point of the first seed: the seeds change nothing else.
    const fs::path tmp = fs::temp_directory_path() / fmt::format("ramppi-dry-run-{}", ::getpid());
    fs::create_directories(tmp);
    int bad = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      std::string status = rows[i].empty() ? "run " : "done", why;
      if (points[i].seed == st.seeds.front()) {
        const fs::path f = tmp / (points[i].id + ".toml");
        write_text(f, points[i].config_text);
        try {
          ControllerConfig cc = load_controller_config(f);
          (void)load_simulation_config(f, cc);
        } catch (const std::exception& e) {
          status = "bad ";
          why = e.what();
          for (size_t at; (at = why.find(f.string())) != std::string::npos;)
            why.replace(at, f.string().size(), "the point's config");
          why = ": " + why;
          ++bad;
        }
      }
      fmt::print("  {} {}  M {} N {}{}\n", status, points[i].id, points[i].samples, points[i].rollouts, why);
    }
    fs::remove_all(tmp);
    if (bad > 0)
      throw ConfigError(fmt::format("{}: {} of the study's points have a config that does not load "
                                    "(marked bad above)", st.file.string(), bad));
    return 0;
  }

  std::mutex mu;
  auto write_results = [&] {  // under mu
    std::string text = csv_line(header);
    for (auto& r : rows)
      if (!r.empty()) text += csv_line(r);
    write_text(out / "results.csv", text);
  };
  {
    std::lock_guard lk(mu);
    write_results();
  }
  struct Live {
    std::string id;
    RunSummary s;
    bool active = false;
  };
  std::vector<Live> live(workers);
  std::atomic<size_t> next{0};
  std::atomic<int> done{0}, failed{0};
  const auto t_start = clock::now();
  const bool bar = !o.quiet && isatty(STDERR_FILENO);
  std::vector<std::string> errors;

  auto worker = [&](int w) {
    while (true) {
      const size_t k = next++;
      if (k >= todo.size()) return;
      const size_t i = todo[k];
      const Point& p = points[i];
      const fs::path pd = out / "points" / p.id;
      fs::create_directories(pd);
      fs::remove(pd / "row.csv");
      write_text(pd / "config.toml", p.config_text);
      {
        std::lock_guard lk(mu);
        live[w] = Live{p.id, {}, true};
      }
      const auto t0 = clock::now();
      RunSummary s;
      try {
        s = run_config(pd / "config.toml", pd, {}, [&](const RunSummary& r) {
          std::lock_guard lk(mu);
          live[w].s = r;
        });
      } catch (const std::exception& e) {
        s = RunSummary{};
        s.failed = true;
        s.failure = fmt::format("error: {}", e.what());
        std::lock_guard lk(mu);
        errors.push_back(fmt::format("{}: {}", p.id, e.what()));
      }
      const double wall = std::chrono::duration<double>(clock::now() - t0).count();
      auto row = row_of(p, metrics_of(p, s, wall));
      const bool error = s.failure.rfind("error: ", 0) == 0;
      write_text(pd / "row.csv", csv_line(header) + csv_line(row));
      std::lock_guard lk(mu);
      rows[i] = row;
      live[w].active = false;
      write_results();
      const int n = ++done;
      failed += error;
      if (bar) fmt::print(stderr, "\r\033[K");
      fmt::print("[{}/{}] {}: {} laps, {} collisions/lap, lap {} s, {:.1f} ms/iteration, {:.0f} s{}\n",
                 n, todo.size(), p.id, s.laps, num(s.collisions_per_lap, 3), num(s.lap_time_mean_s, 3),
                 s.iteration_ms_median, wall, s.failed ? fmt::format(", FAILED: {}", s.failure) : std::string());
      std::fflush(stdout);
    }
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) threads.emplace_back(worker, w);
  if (bar) {
    while (done < static_cast<int>(todo.size())) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      std::lock_guard lk(mu);
      if (done >= static_cast<int>(todo.size())) break;
      std::string run;
      int laps = 0, coll = 0;
      double rate = 0;
      for (auto& l : live)
        if (l.active) {
          laps += l.s.laps;
          coll += l.s.obstacle_collisions + l.s.boundary_violations;
          if (l.s.iteration_ms_median > 0) rate += 1000.0 / l.s.iteration_ms_median;
        }
      const double el = std::chrono::duration<double>(clock::now() - t_start).count();
      const int filled = static_cast<int>(30.0 * done / std::max<size_t>(1, todo.size()));
      fmt::print(stderr, "\r\033[K[{:<30}] {}/{} points  running: {} laps, {} collisions  {:.0f} it/s  {:.0f} s",
                 std::string(filled, '#'), done.load(), todo.size(), laps, coll, rate, el);
    }
    fmt::print(stderr, "\r\033[K");
  }
  for (auto& t : threads) t.join();
  for (auto& e : errors) fmt::print(stderr, "error in {}\n", e);

  int failures = 0;
  for (auto& r : rows)
    if (!r.empty() && r[header.size() - 2] == "true") ++failures;
  if (failures)
    fmt::print("{} of {} runs failed (see the failure column of results.csv)\n", failures, rows.size());
  Table t;
  t.header = header;
  for (auto& r : rows)
    if (!r.empty()) t.rows.push_back(r);
  Aggregate ag = aggregate(t);
  write_aggregate(out, ag);
  fmt::print("\n{}", format_table(ag));
  fmt::print("wrote {}/results.csv ({} rows), aggregate.csv, points/<id>/ (config.toml, summary.json, "
             "log.csv)\n",
             out.string(), t.rows.size());
  return failed.load();
}

}  // namespace ramppi
