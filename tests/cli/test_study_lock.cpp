// One study per --out folder (issue 20, point 4): a second `ramppi study` into a folder that a
// running study holds is refused with a message naming the holder's pid, and the first one's
// results are not touched; the lock goes with the process (kill -9 included).
#include <doctest/doctest.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace fs = std::filesystem;

namespace {

struct Result {
  int code;
  std::string out;
};

Result sh(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  REQUIRE(p != nullptr);
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `ramppi study STUDY --out OUT --quiet --no-plot` as a child process, output to LOG.
pid_t start_study(const fs::path& study, const fs::path& out, const fs::path& log) {
  std::fflush(nullptr);  // the child must not repeat this process's buffered output
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (!f || dup2(fileno(stdout), STDERR_FILENO) < 0) _exit(120);
    execl(RAMPPI_CLI, RAMPPI_CLI, "study", study.c_str(), "--out", out.c_str(), "--quiet",
          "--no-plot", static_cast<char*>(nullptr));
    _exit(121);
  }
  return pid;
}

// Waits until the study has started its points (its first line is printed after the lock).
bool wait_for(const fs::path& log, const std::string& text, int seconds) {
  for (int i = 0; i < seconds * 20; ++i) {
    if (slurp(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace

TEST_CASE("a second study into a running study's --out is refused, naming the holder's pid") {
  const fs::path d = fs::temp_directory_path() / fmt::format("ramppi_test_lock_{}", getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  // Long points (one worker, 60 s each): the first study is still running when the second starts.
  std::ofstream(d / "base.toml") << fmt::format(R"(
[controller]
samples = 32
horizon = 10
dt_s = 0.05
threads = 1
control_std = [0.5, 1.5]
u_min = [0.0, -3.0]
u_max = [2.0, 3.0]
u_init = [1.0, 0.0]
[dynamics]
plugin = "unicycle"
[[cost]]
plugin = "track_boundary"
[world]
track = "{}/configs/tracks/oval.toml"
[plant]
initial_state = [1.5, 0.0, 1.5708]
[run]
duration_s = 600.0
stall_timeout_s = 1000.0
max_off_track_m = 1000.0
)",
                                                RAMPPI_SOURCE_DIR);
  std::ofstream(d / "s.toml") << "[study]\nbase = \"base.toml\"\nseeds = [1, 2]\nworkers = 1\n";
  const pid_t first = start_study(d / "s.toml", d / "out", d / "first.log");
  REQUIRE(wait_for(d / "first.log", "to run", 60));

  // (bounded: without the lock it would run its 600 s points)
  const Result second = sh(fmt::format("timeout 30 {} study {} --out {} --quiet --no-plot",
                                       RAMPPI_CLI, (d / "s.toml").string(), (d / "out").string()));
  CAPTURE(second.out);
  CHECK(second.code == 1);
  CHECK(second.out.find(fmt::format("another study is running into {} (pid {};",
                                    (d / "out").string(), first)) != std::string::npos);
  // The refused study wrote nothing: the running one's results.csv is its own (header only).
  CHECK(slurp(d / "out" / "results.csv").find('\n') == slurp(d / "out" / "results.csv").size() - 1);
  // A dry run only reads: allowed beside the running study, and says so.
  const Result dry = sh(fmt::format("{} study {} --out {} --dry-run", RAMPPI_CLI,
                                    (d / "s.toml").string(), (d / "out").string()));
  CAPTURE(dry.out);
  CHECK(dry.code == 0);
  CHECK(dry.out.find(fmt::format("a study is running into {} (pid {})", (d / "out").string(),
                                 first)) != std::string::npos);

  // kill -9: the kernel drops the lock with the process; the folder can be used again.
  kill(first, SIGKILL);
  int status = 0;
  waitpid(first, &status, 0);
  CHECK(WIFSIGNALED(status));
  std::ofstream(d / "short.toml")
      << "[study]\nbase = \"base.toml\"\nseeds = [1]\nworkers = 1\n[set]\n\"run.duration_s\" = 0.5\n";
  const Result again = sh(fmt::format("{} study {} --out {} --quiet --no-plot", RAMPPI_CLI,
                                      (d / "short.toml").string(), (d / "out").string()) +
                          " --allow-changed");
  CAPTURE(again.out);
  CHECK(again.code == 0);
  fs::remove_all(d);
}
