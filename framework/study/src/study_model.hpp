// Internal to the studies library: a study as read from its file, its points, the rows of
// results.csv and their aggregation. The public API is study.hpp.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "ramppi/config_overrides.hpp"
#include "ramppi/sim/simulator.hpp"
#include "ramppi/sim/statistics.hpp"
#include "ramppi/study/bootstrap.hpp"
#include "ramppi/study/intervals.hpp"
#include "ramppi/study/study.hpp"

namespace ramppi::detail {

namespace fs = std::filesystem;

// ---- the study file (study_file.cpp)

// The columns of results.csv after id, the axes, seed and risk.
extern const std::vector<std::string> kMetricColumns;

struct Level {
  std::string label;
  std::vector<Override> overrides;
};

struct Axis {
  std::string name;  // the column name: the dotted key, or the variant axis name
  std::string short_name;
  std::vector<Level> levels;
  bool risk_only =
      false;  // every override is a risk-stage key (is_risk_stage_key): not applied to MPPI
};

struct Point {
  std::string id;
  std::vector<std::string> labels;  // per axis ("-" where not applied)
  long long seed = 0;
  bool risk = true;
  long long samples = 0, rollouts = 0;
  std::string config_text;    // as make_points gives it (empty where read from a manifest)
  std::string config_sha256;  // of DIR/points/<id>/config.toml's bytes, as fixed in the manifest
  bool cuda = false;          // controller.backend = "cuda"
};

struct Study {
  fs::path file, dir, base;
  std::vector<long long> seeds{1};
  std::vector<std::string> seed_keys{"plant.seed", "controller.seed"};
  int laps = -1;
  double max_lap_s = 20;
  int workers = 0;
  int threads = 0;  // controller.threads of every point; 0 = hardware threads / workers
  bool baseline_total = true;
  std::vector<Override> sets;
  std::vector<Axis> axes;
};

Study load_study(const StudyOptions& o);
// A label for a value in a column or folder name ("0.5", "[1 2]", "cvar").
std::string node_label(const toml::node& n);
// A folder-name-safe form of a label.
std::string slug(const std::string& s);
// A column name for a dotted key ("random_obstacles.seed", "1.weight", "alpha").
std::string short_name(const std::string& path);
long long int_at(toml::table& doc, const std::string& path, long long def);

// ---- points (points.cpp)

bool is_risk_stage_key(const std::string& path);
bool touches_risk(const Override& o);
// What makes a finished point the same point (see points.cpp).
std::string resume_identity(const std::string& config_text);
std::vector<Point> make_points(const Study& st);

// ---- rows of results.csv (results_csv.cpp)

std::string csv_field(const std::string& v);
std::string csv_line(const std::vector<std::string>& f);
std::vector<std::vector<std::string>> csv_parse(const std::string& text);
std::string num(double v, int digits = 4);
std::vector<std::string> metrics_of(const Point& p, const RunSummary& s, double wall_s);
std::vector<std::string> header_of(const Study& st);
std::vector<std::string> row_of(const Point& p, const std::vector<std::string>& metrics);

// ---- aggregation over seeds (aggregate.cpp; the table and aggregate.csv: aggregate_table.cpp)

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

// One group of points (the same labels and controller) pooled over its seeds. Collision
// counts are summed over the runs that drove a scored lap, lap times over the valid laps;
// the intervals are exact for counts (intervals.hpp) and bootstrapped over laps for lap times
// (bootstrap.hpp).
struct Group {
  std::vector<std::string> labels;
  bool risk = true;
  std::vector<int> rows;
  int baseline = -1;
  int failed = 0;
  long long scored_laps = 0;  // laps driven after the warm-up, valid + invalid (coll/lap's laps)
  long long valid_laps = 0;   // the laps with a lap time
  long long events = 0, obstacle_events = 0, boundary_events = 0;  // of those runs
  double collision_time_s = 0;  // time in collision over those laps
  double distance_laps = 0;     // scored distance of every run that drove a metre, in laps
  long long distance_events = 0;
  Strata lap_times;             // per run, its valid laps
  bool lap_times_known = true;  // results.csv has lap_times_s (older ones do not)
  double lap_time_sum_s = 0;    // from the runs' means x laps, where lap_times_s is missing
  double iteration_ms_median = 0;
  Interval collisions_per_lap, obstacle_per_lap, boundary_per_lap, per_distance, lap_time;
  // Against the baseline (NaN without one).
  Interval collision_ratio, distance_ratio, lap_time_ratio;
};

struct Aggregate {
  std::vector<std::string> axes;
  std::vector<bool> risk_axis;  // the axis decides risk (e.g. a controller variant)
  std::vector<Group> groups;
};

Aggregate aggregate(const Table& t);
std::string format_table(const Aggregate& ag);
void write_aggregate(const fs::path& dir, const Aggregate& ag);
Table read_table(const fs::path& file);

}  // namespace ramppi::detail
