// Helpers of the executor tests (test_study_executors.cpp): the ramppi command, files, a tiny
// oval config (a unicycle, M, N, K small), results.csv compared without its wall-clock columns.
#pragma once
#include <doctest/doctest.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace study_test {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out;
};

inline Result sh(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  REQUIRE(p != nullptr);
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void spit(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

inline fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / fmt::format("ramppi_test_exec_{}_{}", name, getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The oval with a unicycle: progress reward, boundary cost, CVaR on 4 rollouts of 48 samples.
inline std::string oval_base(double duration_s) {
  return fmt::format(R"(
[controller]
samples = 48
rollouts = 4
horizon = 15
dt_s = 0.05
lambda = 0.5
eta = 0.1
seed = 1
threads = 1
control_std = [0.5, 1.5]
u_min = [0.0, -3.0]
u_max = [2.0, 3.0]
u_init = [1.0, 0.0]
[controller.risk]
plugin = "cvar"
alpha = 0.5
bound = 0.5
penalty = 10.0
[dynamics]
plugin = "unicycle"
[[cost]]
plugin = "track_boundary"
weight = 2.0
[[terminal_cost]]
plugin = "progress"
c4 = 0.0
c5 = 2.0
max_speed_mps = 3.0
[disturbance]
plugin = "gaussian"
std = [0.5]
scale = [0.05]
[world]
track = "{}/configs/tracks/oval.toml"
[plant]
dt_s = 0.025
seed = 3
initial_state = [1.5, 0.0, 1.5708]
[plant.disturbance]
plugin = "gaussian"
std = [0.5]
scale = [0.025]
[run]
duration_s = {}
log_every = 2
)",
                     RAMPPI_SOURCE_DIR, duration_s);
}

// CSV lines split at commas (the fields compared here hold none).
inline std::vector<std::vector<std::string>> csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string x;
    while (std::getline(ls, x, ',')) f.push_back(x);
    rows.push_back(f);
  }
  return rows;
}

// results.csv with the columns that measure time on the wall (wall_s, iteration_ms_*) blanked:
// everything else is a function of the point's config and seed.
inline std::string without_wall_clock(const std::string& text) {
  auto rows = csv(text);
  if (rows.empty()) return "";
  std::vector<size_t> wall;
  for (size_t c = 0; c < rows[0].size(); ++c)
    if (rows[0][c] == "wall_s" || rows[0][c].rfind("iteration_ms", 0) == 0) wall.push_back(c);
  std::string o;
  for (auto& r : rows) {
    for (size_t c : wall)
      if (c < r.size() && &r != &rows[0]) r[c] = "*";
    for (size_t c = 0; c < r.size(); ++c) o += (c ? "," : "") + r[c];
    o += "\n";
  }
  return o;
}

}  // namespace study_test
