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

// Who runs the points: this process (local), or a Slurm job array (slurm).
enum class ExecutorKind { local, slurm };

// --executor slurm: the sbatch job array (docs/studies.md, "On a cluster").
struct SlurmOptions {
  std::string partition;                 // --partition ("" = the cluster's default)
  std::string time;                      // --time of each array task ("" = the partition's)
  int gpus_per_run = -1;                 // --gres=gpu:N per task; -1 = 1 when a point uses CUDA
  int cpus_per_run = 1;                  // --cpus-per-task, and each point's controller.threads
  int max_parallel = 0;                  // tasks at once (--array=...%K); 0 = no limit
  int points_per_task = 1;               // points one array task runs, one after the other
  std::vector<std::string> sbatch_args;  // more #SBATCH lines, e.g. --account=abc
  std::string ramppi;                    // the command the tasks run ("" = this executable)
};

struct StudyOptions {
  std::filesystem::path file, out;
  int workers = -1;                // -1 = the study's
  int laps = -1;                   // -1 = the study's
  std::vector<std::string> sets;   // "key=value" (value TOML, or a bare string)
  std::vector<long long> seeds;    // empty = the study's
  bool dry_run = false;            // list the points (slurm: print the scripts), run nothing
  bool quiet = false;              // no progress line
  bool allow_changed = false;      // the study gives other points than DIR fixed: fix them again
  ExecutorKind executor = ExecutorKind::local;
  std::string gpus;                // local: "0,1,2,3" or "all" (one run per GPU at a time)
  SlurmOptions slurm;
};

// Fixes the study's points in DIR (DIR/manifest.toml and DIR/points/<id>/config.toml; refused
// when DIR holds other points, unless allow_changed) and runs the points not finished: local,
// in this process, then results.csv and the aggregate as collect_study writes them; slurm,
// submitted as a job array with a dependent collect job. Returns the number of points that
// could not run (local: an error, e.g. a bad config; runs that failed in closed loop, stalled
// or off the track, are results, in the failed column); slurm: 0 once submitted.
int run_study(const StudyOptions& options);

// `ramppi study --run-point DIR ID...`: runs the points (as fixed in DIR), each into a temporary
// folder whose files are renamed into DIR/points/<id>/ when it is complete, row.csv last; a
// point already finished is left as it is. Returns the number of points that could not run.
int run_study_points(const std::filesystem::path& dir, const std::vector<std::string>& ids,
                     bool quiet = false);

// `ramppi study --collect DIR`: results.csv (the rows of the finished points, in the study's
// order), aggregate.csv, study.json and the table, exactly as a local study writes them.
// Returns the number of points without a result or that could not run.
int collect_study(const std::filesystem::path& dir);

// `ramppi study --status DIR`: done / running / failed / pending per point, from the files
// and, where Slurm's commands are found, squeue and sacct.
int print_study_status(const std::filesystem::path& dir);

// Re-aggregates DIR/results.csv (the table run_study prints at the end).
std::string study_table(const std::filesystem::path& dir);

}  // namespace ramppi
