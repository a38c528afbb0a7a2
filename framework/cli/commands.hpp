// The `ramppi` subcommands; each returns the process exit code.
#pragma once
#include <string>
#include <vector>

namespace ramppi::cli {

int cmd_plugins(const std::vector<std::string>& extra_dirs, const std::string& only);
int cmd_validate(const std::string& config);
struct RunOptions {
  std::string config, out, backend;
  std::vector<std::string> sets;  // --set key=value, applied before the options below
  bool quiet = false;
  double duration_s = 0;
  int laps = -1;
};
int cmd_run(const RunOptions& o);
struct BenchOptions {
  std::string config, backend, json, samples_csv;
  std::vector<std::string> sets;  // --set key=value, applied before the options below
  int iterations = 200, warmup = 20;
  int samples = 0, rollouts = -1;
  bool fast_math = false, diagnostics = false;
  std::vector<float> state;
};
int cmd_bench(const BenchOptions& o);
struct StudyCliOptions {
  std::string file, out;
  int workers = -1, laps = -1;
  std::vector<std::string> sets;
  std::vector<long long> seeds;
  bool dry_run = false, quiet = false, no_plot = false;
};
int cmd_study(const StudyCliOptions& o);
int cmd_plot(const std::string& dir);
std::string find_python();  // a python3 with matplotlib, or ""

}  // namespace ramppi::cli
