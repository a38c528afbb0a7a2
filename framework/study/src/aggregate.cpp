// The groups of a study's runs (points that differ only in the seed), their pooled counts and
// lap times with honest intervals, and each RA-MPPI group's MPPI baseline.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ramppi/sim/text_files.hpp"
#include "study_model.hpp"

namespace ramppi::detail {

namespace {

double number(const std::string& s) {
  if (s.empty()) return NAN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() ? NAN : v;
}

long long count_of(const std::string& s) {
  const double v = number(s);
  return std::isfinite(v) && v > 0 ? static_cast<long long>(std::llround(v)) : 0;
}

std::vector<double> lap_times_of(const std::string& field) {
  std::vector<double> v;
  std::istringstream in(field);
  for (std::string w; in >> w;) v.push_back(number(w));
  return v;
}

// The group's counts and lap times, summed over its runs (failed ones too: see docs/studies.md,
// "Statistics").
void pool(const Table& t, Group& g) {
  const int laps_col = t.col("laps"), inv_col = t.col("invalid_laps"), fail_col = t.col("failed"),
            obs_col = t.col("scored_obstacle_collisions"),
            bnd_col = t.col("scored_boundary_violations"),
            time_col = t.col("collision_time_per_lap_s"), dist_col = t.col("scored_distance_laps"),
            mean_col = t.col("lap_time_mean_s"), times_col = t.col("lap_times_s"),
            iter_col = t.col("iteration_ms_median");
  for (int c :
       {laps_col, inv_col, fail_col, obs_col, bnd_col, time_col, dist_col, mean_col, iter_col})
    if (c < 0)
      throw std::runtime_error(
          "results.csv lacks a column the table needs (laps, invalid_laps, failed, "
          "scored_obstacle_collisions, scored_boundary_violations, collision_time_per_lap_s, "
          "scored_distance_laps, lap_time_mean_s or iteration_ms_median): it is not a study's");
  g.lap_times_known = times_col >= 0;
  std::vector<double> iter;
  for (int i : g.rows) {
    const auto& r = t.rows[i];
    g.failed += r[fail_col] == "true";
    const long long valid = count_of(r[laps_col]), driven = valid + count_of(r[inv_col]);
    const long long obstacle = count_of(r[obs_col]), boundary = count_of(r[bnd_col]);
    if (driven > 0) {
      g.scored_laps += driven;
      g.obstacle_events += obstacle;
      g.boundary_events += boundary;
      const double time = number(r[time_col]);
      if (std::isfinite(time)) g.collision_time_s += time * static_cast<double>(driven);
    }
    // Per distance: every run that drove a scored metre, failed or not.
    const double dist = number(r[dist_col]);
    if (std::isfinite(dist) && dist > 0)
      g.distance_laps += dist, g.distance_events += obstacle + boundary;
    if (valid > 0) {
      g.valid_laps += valid;
      if (g.lap_times_known) g.lap_times.push_back(lap_times_of(r[times_col]));
      const double mean = number(r[mean_col]);
      if (std::isfinite(mean)) g.lap_time_sum_s += mean * static_cast<double>(valid);
    }
    const double ms = number(r[iter_col]);
    if (std::isfinite(ms)) iter.push_back(ms);
  }
  g.events = g.obstacle_events + g.boundary_events;
  g.iteration_ms_median = stat_of(iter).mean;
  const double laps = static_cast<double>(g.scored_laps);
  g.collisions_per_lap = poisson_rate_interval(g.events, laps);
  g.obstacle_per_lap = poisson_rate_interval(g.obstacle_events, laps);
  g.boundary_per_lap = poisson_rate_interval(g.boundary_events, laps);
  g.per_distance = poisson_rate_interval(g.distance_events, g.distance_laps);
  if (g.lap_times_known) {
    g.lap_time = bootstrap_mean_interval(g.lap_times);
  } else if (g.valid_laps > 0) {
    g.lap_time.estimate = g.lap_time_sum_s / static_cast<double>(g.valid_laps);  // no interval
  }
}

void compare(Group& g, const Group& b) {
  g.collision_ratio = rate_ratio_interval(g.events, static_cast<double>(g.scored_laps), b.events,
                                          static_cast<double>(b.scored_laps));
  g.distance_ratio = rate_ratio_interval(g.distance_events, g.distance_laps, b.distance_events,
                                         b.distance_laps);
  if (g.lap_times_known && b.lap_times_known) {
    g.lap_time_ratio = bootstrap_ratio_interval(g.lap_times, b.lap_times);
  } else {
    g.lap_time_ratio.estimate = g.lap_time.estimate / b.lap_time.estimate;  // no interval
  }
}

}  // namespace

Aggregate aggregate(const Table& t) {
  Aggregate ag;
  const int seed_col = t.col("seed"), risk_col = t.col("risk");
  if (seed_col < 0 || risk_col < 0)
    throw std::runtime_error("results.csv has no seed/risk columns");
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
  for (auto& g : ag.groups) pool(t, g);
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
    if (g.baseline >= 0) compare(g, ag.groups[g.baseline]);
  }
  return ag;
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
