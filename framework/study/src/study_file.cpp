// The study file (study.hpp): [study], [set], [grid], [variants] -> Study.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <thread>

#include "ramppi/config_reader.hpp"
#include "ramppi/sim/text_files.hpp"
#include "study_model.hpp"

namespace ramppi::detail {

// The columns of results.csv after id, the axes, seed and risk.
extern const std::vector<std::string> kMetricColumns;
// clang-format off
const std::vector<std::string> kMetricColumns = {
    "samples", "rollouts", "laps", "invalid_laps", "lap_time_mean_s", "lap_time_std_s",
    "lap_times_s", "collisions_per_lap", "obstacle_per_lap", "boundary_per_lap", "collision_time_per_lap_s",
    "scored_distance_laps", "collisions_per_lap_distance",
    "scored_obstacle_collisions", "scored_boundary_violations", "obstacle_collisions",
    "boundary_violations", "obstacle_time_s", "boundary_time_s", "progress_jumps",
    "min_obstacle_clearance_m", "sim_time_s", "iterations", "iteration_ms_median",
    "iteration_ms_mean", "wall_s", "failed", "failure"};
// clang-format on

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
  else if (auto a = n.as_array())
    os << *a;
  else
    n.visit([&](auto&& v) { os << v; });
  std::string o = os.str();
  std::replace(o.begin(), o.end(), '\n', ' ');
  return o;
}

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

// Keys of a table in file order.
std::vector<std::pair<std::string, const toml::node*>> ordered(const toml::table& t) {
  std::vector<std::pair<std::string, const toml::node*>> out;
  for (auto&& [k, v] : t) out.emplace_back(std::string(k.str()), &v);
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return line_of(*a.second) < line_of(*b.second);
  });
  return out;
}

// Flattens nested tables into dotted paths, until a key that contains a dot or a non-table.
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (auto& [k, v] : ordered(t)) {
    const std::string path = prefix.empty() ? k : prefix + "." + k;
    if (v->is_table() && k.find('.') == std::string::npos) flatten(*v->as_table(), path, out);
    else
      out.emplace_back(path, v);
  }
}

// A column name for a dotted key: its last part, or the last two where the last says too
// little ("random_obstacles.seed", "disturbance.plugin", "cost.1.weight" -> "1.weight").
std::string short_name(const std::string& path) {
  const auto parts = split_path(path);
  static const std::set<std::string> generic{"seed", "plugin", "scale", "std", "weight",
                                             "p",    "a",      "lo",    "hi"};
  if (parts.size() > 1 && generic.count(parts.back()))
    return parts[parts.size() - 2] + "." + parts.back();
  return parts.back();
}

std::string slug(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') o += c;
    else if (!o.empty() && o.back() != '_')
      o += '_';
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

Study load_study(const StudyOptions& o) {
  Study st;
  st.file = o.file;
  st.dir = fs::absolute(o.file).parent_path();
  const std::string source = o.file.string();
  toml::table doc = detail::parse_toml(detail::read_input_file(source, "study"), source);
  TableReader top(doc, source, "");
  const toml::table* s = top.get_table("study");
  if (!s) top.fail_here("a study file needs a [study] table with base = \"<config file>\"");
  TableReader r(*s, source, "study");
  if (!r.has("base"))
    r.fail_here("[study] needs base = \"<config file>\" (relative to the study file)");
  StudySettings ss;
  study_settings().read(r, ss, ValidateContext{0, 0});
  st.base = fs::path(ss.base).is_absolute() ? fs::path(ss.base) : st.dir / ss.base;
  {
    // Checked here, at the key: a missing file, a device (/dev/zero), a path too long.
    std::error_code ec;
    const fs::file_status fst = fs::status(st.base, ec);
    if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
      r.fail("base", fmt::format("{}: {}{}", st.base.string(), ec.message(),
                                 ec == std::errc::filename_too_long ? ": use a shorter path" : ""));
    if (!fs::exists(fst)) r.fail("base", fmt::format("{} does not exist", st.base.string()));
    if (!fs::is_regular_file(fst))
      r.fail("base",
             fmt::format("{} is not a regular file (a folder or a device): give a config file",
                         st.base.string()));
    try {
      detail::check_input_file(st.base.string(), "config");
    } catch (const ConfigError& e) {
      r.fail("base", e.what());
    }
  }
  st.seeds = ss.seeds;
  st.seed_keys = ss.seed_keys;
  st.laps = ss.laps;
  st.max_lap_s = ss.max_lap_s;
  st.workers = ss.workers;
  st.baseline_total = ss.baseline_total_trajectories;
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
        throw ConfigError(fmt::format("{}: grid.\"{}\": write the values as a non-empty list",
                                      detail::where(source, v->source()), p));
      Axis ax;
      ax.name = p;
      ax.short_name = short_name(p);
      ax.risk_only = is_risk_stage_key(p);
      for (auto& n : *a) ax.levels.push_back(Level{node_label(n), {make_override(p, n)}});
      axes.emplace_back(line_of(*v), std::move(ax));
    }
  }
  if (const toml::table* vs = top.get_table("variants")) {
    for (auto& [name, node] : ordered(*vs)) {
      auto t = node->as_table();
      if (!t || t->empty())
        throw ConfigError(
            fmt::format("{}: [variants.{}] needs named variants: name = {{ \"key\" = value }}",
                        detail::where(source, node->source()), name));
      // The axis name becomes a column of results.csv beside the study's own columns.
      if (name == "id" || name == "seed" || name == "risk" ||
          std::find(kMetricColumns.begin(), kMetricColumns.end(), name) != kMetricColumns.end())
        throw ConfigError(
            fmt::format("{}: [variants.{}]: '{}' is a column of results.csv "
                        "already (the study's own); name the axis otherwise, "
                        "e.g. [variants.setting]",
                        detail::where(source, node->source()), name, name));
      Axis ax;
      ax.name = name;
      ax.short_name = name;
      ax.risk_only = true;
      for (auto& [vname, vnode] : ordered(*t)) {
        auto vt = vnode->as_table();
        if (!vt)
          throw ConfigError(
              fmt::format("{}: variants.{}.{}: write the variant as a table of "
                          "overrides, {{ \"key\" = value, ... }}",
                          detail::where(source, vnode->source()), name, vname));
        // Each entry of a variant is one override, its value as it stands (a table replaces
        // the whole table there: "disturbance" = { plugin = "uniform", ... }).
        Level lv{vname, {}};
        for (auto& [p, v] : ordered(*vt)) {
          lv.overrides.push_back(make_override(p, *v));
          if (!is_risk_stage_key(p)) ax.risk_only = false;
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

}  // namespace ramppi::detail

namespace ramppi {

const Settings<StudySettings>& study_settings() {
  using S = StudySettings;
  static const Settings<S> table =
      Settings<S>("study",
                  "a study: points = the base config with each combination of the axes, per seed")
          .text("base", &S::base, "the config every point starts from, relative to the study file")
          .default_is("required")
          .integers("seeds", &S::seeds, "each point runs once per seed", at_least(0))
          .strings("seed_keys", &S::seed_keys, "the config keys a seed sets")
          .integer("laps", &S::laps, "", "run.laps of every point; -1 = the base config's",
                   closed(-1, 1000000))
          .rule([](const S& s, const ValidateContext&) -> std::optional<SettingIssue> {
            if (s.laps == 0) return SettingIssue{"laps", "must be >= 1 (or -1: the base config's)"};
            return std::nullopt;
          })
          .number("max_lap_s", &S::max_lap_s, "s", "time allowed per lap: sets run.duration_s",
                  greater_than(0))
          .integer("workers", &S::workers, "",
                   "points run at once; 0 = hardware threads (each point's controller gets "
                   "hardware threads / workers unless [set] sets controller.threads)",
                   closed(0, 4096))
          .flag(
              "baseline_total_trajectories", &S::baseline_total_trajectories,
              "plain-MPPI points (risk = false) get M x N samples, the total of the RA-MPPI points");
  return table;
}

}  // namespace ramppi
