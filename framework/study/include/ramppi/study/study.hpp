// Studies: a grid of closed-loop runs over config keys, run in parallel, resumable, with
// one results.csv row per run and a table aggregated over seeds (docs/studies.md).
//
// A study file (TOML):
//   [study]
//   base = "../race.toml"       # the config every point starts from (relative to this file)
//   seeds = [1, 2, 3]           # each point runs once per seed
//   seed_keys = ["plant.seed", "controller.seed"]   # the keys a seed sets (default these two)
//   laps = 20                   # run.laps of every point (optional)
//   workers = 0                 # points run at once (0 = hardware threads); each point's
//                               # controller gets max(1, hardware threads / workers) threads
//                               # unless [set] sets controller.threads
//   max_lap_s = 20              # time allowed per lap: sets run.duration_s (optional)
//   baseline_total_trajectories = true   # plain-MPPI points (risk = false) get M x N samples
//   [set]                       # overrides applied to every point: "controller.backend" = "cuda"
//   [grid]                      # axes: dotted key = [values]; the cartesian product is run
//   "controller.risk.alpha" = [0.3, 0.5, 0.7]
//   risk = [true, false]        # the study's own key: false = plain MPPI (the risk stage off)
//   [variants.<axis>]           # named override sets, one axis: name = { "key" = value, ... }
//   mppi = { risk = false }
//
// Keys are dotted paths into the config ("cost.1.weight" indexes [[cost]]); the value replaces
// what is there (a table value replaces the whole table). Each entry of a variant is one
// override as written; in [grid] and [set] nested tables are flattened to dotted paths until a
// key that itself contains a dot. A point that could not run (an error) is run again.
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ramppi/settings.hpp"
#include "ramppi/sim/simulator.hpp"

namespace ramppi {

// [study] (declared in study_file.cpp; docs/config.md and `ramppi config --schema` are made from it).
struct StudySettings {
  std::string base;
  std::vector<long long> seeds{1};
  std::vector<std::string> seed_keys{"plant.seed", "controller.seed"};
  int laps = -1;
  double max_lap_s = 20;
  int workers = 0;
  bool baseline_total_trajectories = true;
};
const Settings<StudySettings>& study_settings();

struct StudyOptions {
  std::filesystem::path file, out;
  int workers = -1;                // -1 = the study's
  int laps = -1;                   // -1 = the study's
  std::vector<std::string> sets;   // "key=value" (value TOML, or a bare string)
  std::vector<long long> seeds;    // empty = the study's
  bool dry_run = false;            // list the points, run nothing
  bool quiet = false;              // no progress line
};

// Runs (or resumes) a study; prints one line per finished point and the aggregated table.
// Returns the number of points that could not run (an error, e.g. a bad config); runs that
// failed in closed loop (stalled, left the track) are results, in the failed column.
int run_study(const StudyOptions& options);

// Re-aggregates DIR/results.csv (the table run_study prints at the end).
std::string study_table(const std::filesystem::path& dir);

}  // namespace ramppi
