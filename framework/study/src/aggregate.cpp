// The table over seeds: per group of points, means with 95 % t intervals, ratios to MPPI.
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



const std::vector<std::string> kAggregated = {
    "collisions_per_lap", "obstacle_per_lap", "boundary_per_lap", "collision_time_per_lap_s",
    "collisions_per_lap_distance", "scored_distance_laps", "lap_time_mean_s", "laps",
    "iteration_ms_median"};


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


}  // namespace ramppi::detail
