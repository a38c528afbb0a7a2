// results.csv: one row per point, CSV written and read back.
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
      else if (c == '"')
        quoted = false;
      else
        cur += c;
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

std::string num(double v, int digits) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : std::string("nan");
}

std::vector<std::string> metrics_of(const Point& p, const RunSummary& s, double wall_s) {
  const int driven = s.laps + s.invalid_laps;
  auto per_lap = [&](int n) { return driven > 0 ? num(static_cast<double>(n) / driven) : "nan"; };
  // Every valid lap's time, space-separated: the table's bootstrap over laps resamples them.
  std::string lap_times;
  for (size_t i = 0; i < s.lap_times_s.size(); ++i) {
    if (i) lap_times += ' ';
    lap_times += num(s.lap_times_s[i]);
  }
  return {std::to_string(p.samples),
          std::to_string(p.rollouts),
          std::to_string(s.laps),
          std::to_string(s.invalid_laps),
          num(s.lap_time_mean_s),
          num(s.lap_time_std_s),
          lap_times,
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

}  // namespace ramppi::detail
