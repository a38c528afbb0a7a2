// Every output write is checked (issue 20, point 3): a full disk or an unwritable path is an
// error naming the file with the system's reason and a non-zero exit, never "wrote ..." and
// exit 0; no half-written file is left under a real name, so the folder resumes cleanly.
// The full-disk cases use /dev/full, and a small tmpfs where this process may mount one (root
// on a Linux VM, as in CI); elsewhere those cases say that they were skipped.
#include <doctest/doctest.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ramppi/sim/text_files.hpp"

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

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / fmt::format("ramppi_test_out_{}_{}", name, getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Files whose name ends in .tmp anywhere under dir (what a failed write must not leave).
std::vector<std::string> temp_files(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); ++it)
    if (it->path().extension() == ".tmp") out.push_back(it->path().string());
  return out;
}

// A tmpfs of `kib` KiB at dir, unmounted at the end of the scope; mounted() is false where
// this process may not mount (not root, or a container without the capability).
struct SmallDisk {
  fs::path dir;
  bool ok = false;
  SmallDisk(const fs::path& d, int kib) : dir(d) {
    fs::create_directories(dir);
    ok = geteuid() == 0 &&
         std::system(fmt::format("mount -t tmpfs -o size={}k tmpfs {} 2>/dev/null", kib, dir.string()).c_str()) == 0;
  }
  bool resize(int kib) const {
    return std::system(fmt::format("mount -o remount,size={}k {} 2>/dev/null", kib, dir.string()).c_str()) == 0;
  }
  ~SmallDisk() {
    if (ok) (void)std::system(fmt::format("umount {} 2>/dev/null", dir.string()).c_str());
  }
  bool mounted() const { return ok; }
};

// A unicycle on the oval (the one of test_study.cpp), logging every plant step: about 60 bytes
// a step, 40 steps a second.
std::string oval_config(const std::string& extra = "") {
  return fmt::format(R"(
[controller]
samples = 32
rollouts = 0
horizon = 10
dt_s = 0.05
seed = 1
threads = 1
control_std = [0.5, 1.5]
u_min = [0.0, -3.0]
u_max = [2.0, 3.0]
u_init = [1.0, 0.0]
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
[world]
track = "{}/configs/tracks/oval.toml"
[plant]
dt_s = 0.025
seed = 3
initial_state = [1.5, 0.0, 1.5708]
{}
)",
                     RAMPPI_SOURCE_DIR, extra);
}

const char* kStudy = R"(
[study]
base = "base.toml"
seeds = [1, 2, 3]
workers = 1
[variants.controller]
a = { }
b = { "controller.lambda" = 0.5 }
)";

// results.csv without the columns that measure the machine.
std::string results_without_timing(const fs::path& csv) {
  std::istringstream in(slurp(csv));
  std::string line, out;
  std::vector<size_t> drop;
  bool head = true;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (head) {
      for (size_t i = 0; i < f.size(); ++i)
        if (f[i] == "wall_s" || f[i].rfind("iteration_ms", 0) == 0) drop.push_back(i);
      head = false;
    }
    for (size_t i = 0; i < f.size(); ++i)
      if (std::find(drop.begin(), drop.end(), i) == drop.end()) out += f[i] + ",";
    out += "\n";
  }
  return out;
}

}  // namespace

TEST_CASE("OutputFile: a write error names the file and the reason; nothing is left behind") {
  const fs::path d = scratch("writer");
  std::ofstream(d / "a_file") << "x";
  try {
    ramppi::write_text(d / "a_file" / "summary.json", "{}\n");
    FAIL("expected an OutputError");
  } catch (const ramppi::OutputError& e) {
    const std::string m = e.what();
    CAPTURE(m);
    CHECK(m.find("cannot write " + (d / "a_file" / "summary.json").string()) != std::string::npos);
    CHECK(m.find("Not a directory") != std::string::npos);
    CHECK(m.find("a part of the path is a file") != std::string::npos);
  }
  // A device is written in place (never renamed over): /dev/full reports ENOSPC at the write.
  try {
    ramppi::OutputFile f("/dev/full");
    f.write(std::string(100000, 'x'));
    f.commit();
    FAIL("expected an OutputError");
  } catch (const ramppi::OutputError& e) {
    CHECK(std::string(e.what()).find("cannot write /dev/full: No space left on device: the disk is full") !=
          std::string::npos);
  }
  CHECK(fs::is_character_file("/dev/full"));
  CHECK(!fs::exists("/dev/full.tmp"));
  // Not committed (an exception on the way): the temp file goes, the old file stays whole.
  ramppi::write_text(d / "kept.txt", "old\n");
  {
    ramppi::OutputFile f(d / "kept.txt");
    f.write("new, but never committed\n");
  }
  CHECK(slurp(d / "kept.txt") == "old\n");
  CHECK(temp_files(d).empty());
  fs::remove_all(d);
}

TEST_CASE("ramppi bench --json and --samples-csv to a full disk (/dev/full): non-zero exit naming the file") {
  const fs::path d = scratch("bench_full");
  std::ofstream(d / "b.toml") << oval_config();
  for (const char* opt : {"--json", "--samples-csv"}) {
    CAPTURE(opt);
    const Result r = sh(fmt::format("{} bench {} --iterations 2 --warmup 0 {} /dev/full", RAMPPI_CLI,
                                    (d / "b.toml").string(), opt));
    CAPTURE(r.out);
    CHECK(r.code == 1);
    CHECK(r.out.find("error: cannot write /dev/full: No space left on device") != std::string::npos);
  }
  // An unwritable path: a folder that does not exist.
  const Result r = sh(fmt::format("{} bench {} --iterations 2 --warmup 0 --json {}/no/such/folder/b.json",
                                  RAMPPI_CLI, (d / "b.toml").string(), d.string()));
  CAPTURE(r.out);
  CHECK(r.code == 1);
  CHECK(r.out.find("cannot write " + d.string() + "/no/such/folder/b.json: No such file or directory") !=
        std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("ramppi run into an unwritable --out: an error naming the folder, not a crash or exit 0") {
  const fs::path d = scratch("run_unwritable");
  std::ofstream(d / "r.toml") << oval_config("[run]\nduration_s = 0.5\n");
  std::ofstream(d / "plain_file") << "x";
  const Result r = sh(fmt::format("{} run {} --out {}/plain_file/out --quiet", RAMPPI_CLI,
                                  (d / "r.toml").string(), d.string()));
  CAPTURE(r.out);
  CHECK(r.code == 1);
  CHECK(r.out.find("error: cannot create the folder " + d.string() + "/plain_file/out: Not a directory") !=
        std::string::npos);
  CHECK(r.out.find("wrote") == std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("ramppi run on a full disk (64 KiB tmpfs): exit 1 naming log.csv, no partial files; then it runs") {
  const fs::path d = scratch("run_full");
  std::ofstream(d / "r.toml") << oval_config("[run]\nduration_s = 60.0\nstall_timeout_s = 100.0\nmax_off_track_m = 100.0\n");
  SmallDisk disk(d / "disk", 64);
  if (!disk.mounted()) {
    MESSAGE("SKIPPED: cannot mount a tmpfs here (needs root on Linux); /dev/full covers single files");
    return;
  }
  const std::string cmd = fmt::format("{} run {} --out {} --quiet", RAMPPI_CLI, (d / "r.toml").string(),
                                      (disk.dir / "out").string());
  Result r = sh(cmd);
  CAPTURE(r.out);
  CHECK(r.code == 1);
  CHECK(r.out.find("error: cannot write " + (disk.dir / "out" / "log.csv").string() +
                   ": No space left on device: the disk is full") != std::string::npos);
  CHECK(r.out.find("wrote") == std::string::npos);
  CHECK(!fs::exists(disk.dir / "out" / "log.csv"));
  CHECK(!fs::exists(disk.dir / "out" / "summary.json"));
  CHECK(temp_files(disk.dir).empty());
  // With room, the same command in the same folder succeeds.
  REQUIRE(disk.resize(8192));
  r = sh(cmd);
  CHECK(r.code == 0);
  CHECK(slurp(disk.dir / "out" / "summary.json").find("\"failed\": false") != std::string::npos);
  CHECK(slurp(disk.dir / "out" / "log.csv").rfind("t,x,y,theta,v,omega", 0) == 0);
}

TEST_CASE("ramppi study on a disk that fills up: exit 1, and the same command resumes it to the full results") {
  const fs::path d = scratch("study_full");
  std::ofstream(d / "base.toml") << oval_config("[run]\nduration_s = 4.0\n");
  std::ofstream(d / "s.toml") << kStudy;
  // The reference: the study on an ordinary disk.
  const Result ref = sh(fmt::format("{} study {} --out {} --quiet --no-plot", RAMPPI_CLI, (d / "s.toml").string(),
                                    (d / "ref").string()));
  CAPTURE(ref.out);
  REQUIRE(ref.code == 0);
  SmallDisk disk(d / "disk", 96);  // room for about two of the six points (log.csv ~ 10 KiB each)
  if (!disk.mounted()) {
    MESSAGE("SKIPPED: cannot mount a tmpfs here (needs root on Linux)");
    return;
  }
  const std::string cmd = fmt::format("{} study {} --out {} --quiet --no-plot", RAMPPI_CLI,
                                      (d / "s.toml").string(), (disk.dir / "out").string());
  Result r = sh(cmd);
  CAPTURE(r.out);
  CHECK(r.code == 1);
  CHECK(r.out.find("No space left on device: the disk is full") != std::string::npos);
  CHECK(r.out.find("the same command resumes it") != std::string::npos);
  CHECK(r.out.find("wrote") == std::string::npos);
  CHECK(temp_files(disk.dir).empty());
  // Every row.csv left is whole (header + one row), so a resume can trust it.
  int rows_left = 0;
  for (const auto& e : fs::directory_iterator(disk.dir / "out" / "points"))
    if (fs::exists(e.path() / "row.csv")) {
      const std::string row = slurp(e.path() / "row.csv");
      CHECK(std::count(row.begin(), row.end(), '\n') == 2);
      ++rows_left;
    }
  CHECK(rows_left < 6);
  REQUIRE(disk.resize(16384));
  r = sh(cmd);
  CAPTURE(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.find(fmt::format("{} done before", rows_left)) != std::string::npos);
  CHECK(results_without_timing(disk.dir / "out" / "results.csv") == results_without_timing(d / "ref" / "results.csv"));
}

TEST_CASE("a study folder with a damaged row.csv (empty, cut short) resumes: that point runs again") {
  const fs::path d = scratch("study_damaged");
  std::ofstream(d / "base.toml") << oval_config("[run]\nduration_s = 1.0\n");
  std::ofstream(d / "s.toml") << kStudy;
  const std::string cmd = fmt::format("{} study {} --out {} --quiet --no-plot", RAMPPI_CLI,
                                      (d / "s.toml").string(), (d / "out").string());
  REQUIRE(sh(cmd).code == 0);
  const std::string before = results_without_timing(d / "out" / "results.csv");
  std::ofstream(d / "out" / "points" / "controller-a_seed-1" / "row.csv", std::ios::trunc);  // empty
  const std::string row = slurp(d / "out" / "points" / "controller-b_seed-2" / "row.csv");
  std::ofstream(d / "out" / "points" / "controller-b_seed-2" / "row.csv", std::ios::trunc) << row.substr(0, row.size() / 2 + 20);
  const Result r = sh(cmd);
  CAPTURE(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.find("4 done before, 2 to run") != std::string::npos);
  CHECK(results_without_timing(d / "out" / "results.csv") == before);
  fs::remove_all(d);
}

TEST_CASE("tools/partial_runs.py scores a point cut short from its log.csv.tmp, a cut last line dropped") {
  const fs::path d = scratch("partial");
  std::ofstream(d / "r.toml") << oval_config("[run]\nduration_s = 20.0\nlaps = 0\n");
  REQUIRE(sh(fmt::format("{} run {} --out {} --quiet", RAMPPI_CLI, (d / "r.toml").string(), (d / "run").string()))
              .code == 0);
  const std::string log = slurp(d / "run" / "log.csv");
  // A study folder whose one point was killed mid-run: the log under its temp name, cut mid-line.
  const fs::path p = d / "study" / "points" / "killed";
  fs::create_directories(p);
  std::ofstream(p / "log.csv.tmp") << log.substr(0, log.size() - 7);
  fs::copy_file(d / "r.toml", p / "config.toml");
  const Result r = sh(fmt::format("python3 {}/tools/partial_runs.py {}", RAMPPI_SOURCE_DIR, (d / "study").string()));
  CAPTURE(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.find("killed") != std::string::npos);
  CHECK(r.out.find("Traceback") == std::string::npos);
  fs::remove_all(d);
}
