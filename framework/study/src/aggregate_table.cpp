// The aggregate as the table `ramppi study` prints and as aggregate.csv (one row per group).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ramppi/sim/text_files.hpp"
#include "study_model.hpp"

namespace ramppi::detail {

namespace {

// A number as the table and aggregate.csv write it: "inf" for an unbounded interval end,
// "nan" where there is none.
std::string value(double v, int digits = 4) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return num(v, digits);
}

// "0.417 [0.215, 0.728]"; the estimate alone where there is no interval; "-" for nothing.
std::string with_interval(const Interval& i, int digits) {
  if (std::isnan(i.estimate)) return "-";
  if (std::isnan(i.lo) || std::isnan(i.hi)) return value(i.estimate, digits);
  return fmt::format("{} [{}, {}]", value(i.estimate, digits), value(i.lo, digits),
                     value(i.hi, digits));
}

// Whether a ratio's interval excludes 1, for the table ("yes", "no", "-" without an interval).
std::string significance(const Interval& ratio) {
  if (std::isnan(ratio.lo) || std::isnan(ratio.hi)) return "-";
  return excludes(ratio, 1.0) != 0 ? "yes" : "no";
}

// The same for aggregate.csv ("true", "false", "").
std::string significant_csv(const Interval& ratio) {
  if (std::isnan(ratio.lo) || std::isnan(ratio.hi)) return "";
  return excludes(ratio, 1.0) != 0 ? "true" : "false";
}

void add(std::vector<std::string>& row, const Interval& i) {
  row.push_back(value(i.estimate));
  row.push_back(value(i.lo));
  row.push_back(value(i.hi));
}

}  // namespace

std::string format_table(const Aggregate& ag) {
  std::vector<std::vector<std::string>> cells;
  std::vector<std::string> head;
  for (auto& a : ag.axes) head.push_back(short_name(a));
  for (const char* h :
       {"ctrl", "runs", "fail", "laps", "events", "coll/lap [95% CI]", "obst/lap", "bnd/lap",
        "coll s/lap", "dist laps", "coll/dist-lap [95% CI]", "valid", "lap s [95% CI]", "iter ms",
        "coll ratio [95% CI]", "sig", "lap ratio [95% CI]", "sig", "dist ratio [95% CI]"})
    head.push_back(h);
  cells.push_back(head);
  bool lap_times_missing = false;
  for (const auto& g : ag.groups) {
    lap_times_missing |= !g.lap_times_known;
    std::vector<std::string> r = g.labels;
    r.push_back(g.risk ? "RA-MPPI" : "MPPI");
    r.push_back(std::to_string(g.rows.size()));
    r.push_back(std::to_string(g.failed));
    r.push_back(std::to_string(g.scored_laps));
    r.push_back(std::to_string(g.events));
    r.push_back(with_interval(g.collisions_per_lap, 3));
    r.push_back(value(g.obstacle_per_lap.estimate, 3));
    r.push_back(value(g.boundary_per_lap.estimate, 3));
    r.push_back(g.scored_laps > 0 ? value(g.collision_time_s / g.scored_laps, 3) : "-");
    r.push_back(num(g.distance_laps, 1));
    r.push_back(with_interval(g.per_distance, 3));
    r.push_back(std::to_string(g.valid_laps));
    r.push_back(with_interval(g.lap_time, 3));
    r.push_back(num(g.iteration_ms_median, 2));
    if (g.baseline >= 0) {
      r.push_back(with_interval(g.collision_ratio, 3));
      r.push_back(significance(g.collision_ratio));
      r.push_back(with_interval(g.lap_time_ratio, 3));
      r.push_back(significance(g.lap_time_ratio));
      r.push_back(with_interval(g.distance_ratio, 3));
    } else {
      r.insert(r.end(), 5, "");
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
  o += "laps: scored laps driven (valid + invalid), all seeds; events: the scored collision "
       "events (obstacle entries + track exits)\n"
       "  on them; coll/lap = events / laps with its exact Poisson (Garwood) 95% interval; dist "
       "laps: scored distance in track\n"
       "  lengths; coll/dist-lap: events per track length (partial laps of failed runs "
       "included); valid: the laps with a lap time;\n"
       "  lap s: their mean with a 95% bootstrap interval over laps (seeded). Ratios: RA-MPPI / "
       "the matching MPPI baseline; coll and\n"
       "  dist ratio exact (conditional binomial, Clopper-Pearson), lap ratio bootstrap; sig: "
       "the ratio's 95% interval excludes 1\n"
       "  (each ratio one comparison, no correction for many).\n";
  if (lap_times_missing)
    o += "lap s and lap ratio without intervals: results.csv has no lap_times_s column (written "
         "by an older ramppi).\n";
  return o;
}

void write_aggregate(const fs::path& dir, const Aggregate& ag) {
  std::vector<std::string> h{"group"};
  for (auto& a : ag.axes) h.push_back(a);
  h.insert(h.end(), {"risk", "runs", "failed", "baseline", "scored_laps", "valid_laps",
                     "collision_events", "obstacle_events", "boundary_events"});
  for (const char* m : {"collisions_per_lap", "obstacle_per_lap", "boundary_per_lap"})
    h.insert(h.end(), {m, std::string(m) + "_lo", std::string(m) + "_hi"});
  h.insert(h.end(), {"collision_time_per_lap_s", "scored_distance_laps", "distance_events",
                     "collisions_per_lap_distance", "collisions_per_lap_distance_lo",
                     "collisions_per_lap_distance_hi", "lap_time_mean_s", "lap_time_mean_s_lo",
                     "lap_time_mean_s_hi", "iteration_ms_median"});
  for (const char* m : {"collision_ratio", "collision_distance_ratio", "lap_time_ratio"})
    h.insert(h.end(),
             {m, std::string(m) + "_lo", std::string(m) + "_hi", std::string(m) + "_significant"});
  std::string o = csv_line(h);
  for (size_t i = 0; i < ag.groups.size(); ++i) {
    const Group& g = ag.groups[i];
    std::vector<std::string> r{std::to_string(i)};
    r.insert(r.end(), g.labels.begin(), g.labels.end());
    r.push_back(g.risk ? "true" : "false");
    r.push_back(std::to_string(g.rows.size()));
    r.push_back(std::to_string(g.failed));
    r.push_back(std::to_string(g.baseline));
    for (long long c :
         {g.scored_laps, g.valid_laps, g.events, g.obstacle_events, g.boundary_events})
      r.push_back(std::to_string(c));
    add(r, g.collisions_per_lap);
    add(r, g.obstacle_per_lap);
    add(r, g.boundary_per_lap);
    r.push_back(g.scored_laps > 0 ? value(g.collision_time_s / g.scored_laps) : "nan");
    r.push_back(value(g.distance_laps));
    r.push_back(std::to_string(g.distance_events));
    add(r, g.per_distance);
    add(r, g.lap_time);
    r.push_back(value(g.iteration_ms_median));
    for (const Interval* ratio : {&g.collision_ratio, &g.distance_ratio, &g.lap_time_ratio}) {
      if (g.baseline >= 0) {
        add(r, *ratio);
        r.push_back(significant_csv(*ratio));
      } else {
        r.insert(r.end(), 4, "");
      }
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
    if (ag.risk_axis[a])
      j += fmt::format("{}\"{}\"", first ? "" : ", ", json_escape(ag.axes[a])), first = false;
  j += "]\n}\n";
  write_text(dir / "study.json", j);
}

}  // namespace ramppi::detail
