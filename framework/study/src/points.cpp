// The points of a study: the base config with each combination of levels, per seed.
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
  toml::table base = detail::parse_toml(detail::read_input_file(st.base.string(), "config"), st.base.string());
  absolutize(base, fs::absolute(st.base).parent_path());
  const int hw = std::max(1u, std::thread::hardware_concurrency());
  const int workers = st.workers > 0 ? st.workers : hw;
  const int threads = st.threads > 0 ? st.threads : std::max(1, hw / workers);
  std::vector<Point> points;
  std::set<std::string> seen;
  std::vector<size_t> idx(st.axes.size(), 0);
  const std::string where = st.file.string();
  // Where an override was written: its line and column in the study file, else --set.
  auto where_of = [&](const Override& o) {
    const toml::source_region& r = o.source;
    if (r.path && r.begin.line > 0) return detail::where(*r.path, r);
    return fmt::format("--set {}", o.path);
  };
  while (true) {
    for (long long seed : st.seeds) {
      toml::table doc = base;
      set_path(doc, "controller.threads", toml::value<int64_t>(threads), where);
      // The study's laps first: [set], the axes and --set may still override run.*.
      if (st.laps > 0) {
        set_path(doc, "run.laps", toml::value<int64_t>(st.laps), where);
        const long long warm = int_at(doc, "run.warmup_laps", 1);
        set_path(doc, "run.duration_s", toml::value<double>((st.laps + warm) * st.max_lap_s), where);
      }
      for (const auto& o : st.sets)
        if (o.path != "risk") set_path(doc, o.path, o.value(), where_of(o));
      // The risk flag first: MPPI points skip the axes under controller.risk.
      bool risk = true;
      auto apply_risk = [&](const Override& o) {
        if (o.path != "risk") return false;
        auto b = o.value().as_boolean();
        if (!b) throw ConfigError(fmt::format("{}: risk = {}: must be true or false", where_of(o), node_label(o.value())));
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
          if (o.path != "risk" && (risk || !touches_risk(o))) set_path(doc, o.path, o.value(), where_of(o));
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
      if (auto* b = get_path(doc, "controller.backend"); b && b->as_string()) p.cuda = b->as_string()->get() == "cuda";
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


}  // namespace ramppi::detail
