// `ramppi study STUDY.toml --out DIR` and `ramppi plot DIR`.
#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "ramppi/sim/world.hpp"
#include "commands.hpp"
#include "ramppi/config.hpp"
#include "ramppi/study/study.hpp"

namespace fs = std::filesystem;

namespace ramppi::cli {

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

fs::path self_dir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

// tools/plot.py: $RAMPPI_PLOT_SCRIPT, an installation's share/ramppi/tools, the source tree
// of the build the executable is in (CMakeCache.txt), or ../tools beside the executable.
fs::path find_plot_script() {
  if (const char* e = std::getenv("RAMPPI_PLOT_SCRIPT")) return e;
  const fs::path d = self_dir();
  std::vector<fs::path> candidates{d / ".." / "share" / "ramppi" / "tools" / "plot.py"};
  const std::string cache = slurp(d / "CMakeCache.txt");
  std::smatch m;
  if (std::regex_search(cache, m, std::regex("ramppi_SOURCE_DIR:STATIC=([^\n]*)")))
    candidates.push_back(fs::path(m[1].str()) / "tools" / "plot.py");
  candidates.push_back(d / ".." / "tools" / "plot.py");
  for (const auto& c : candidates)
    if (fs::exists(c)) return fs::weakly_canonical(c);
  return {};
}

}  // namespace

// A python3 that has matplotlib: $RAMPPI_PYTHON, python3 on the PATH, /usr/bin/python3.
std::string find_python() {
  std::vector<std::string> candidates;
  if (const char* e = std::getenv("RAMPPI_PYTHON")) candidates.push_back(e);
  candidates.push_back("python3");
  candidates.push_back("/usr/bin/python3");
  for (const auto& c : candidates) {
    const std::string cmd = quote(c) + " -c 'import matplotlib' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return c;
  }
  return {};
}

int cmd_plot(const std::string& dir) {
  const fs::path d(dir);
  if (!fs::exists(d / "results.csv") && !fs::exists(d / "log.csv"))
    throw std::runtime_error(fmt::format(
        "{} has neither results.csv (a study) nor log.csv (a run): give the --out folder of "
        "`ramppi study` or `ramppi run`", dir));
  const fs::path script = find_plot_script();
  if (script.empty())
    throw std::runtime_error("cannot find tools/plot.py: set RAMPPI_PLOT_SCRIPT to its path");
  const std::string py = find_python();
  if (py.empty()) {
    fmt::print(stderr, "error: no python3 with matplotlib found (install Debian's "
                       "python3-matplotlib, or set RAMPPI_PYTHON)\n");
    return 6;
  }
  const std::string cmd = quote(py) + " " + quote(script.string()) + " " + quote(dir);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    // plot.py prints its own one-line error and exits 2 or 3; say more only when it did not.
    const int code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    if (code != 2 && code != 3) fmt::print(stderr, "error: {} failed (exit {})\n", cmd, code);
    return 6;
  }
  return 0;
}

int cmd_study(const StudyCliOptions& o) {
  StudyOptions so;
  so.file = o.file;
  so.out = o.out;
  so.workers = o.workers;
  so.laps = o.laps;
  so.sets = o.sets;
  so.seeds = o.seeds;
  so.dry_run = o.dry_run;
  so.quiet = o.quiet;
  const int errors = run_study(so);
  if (o.dry_run) return 0;
  if (!o.no_plot) {
    if (find_python().empty())
      fmt::print("no plots: no python3 with matplotlib (Debian's python3-matplotlib)\n");
    else if (cmd_plot(o.out) != 0)
      fmt::print(stderr, "warning: the plots failed; the results are in {}\n", o.out);
  }
  return errors ? 1 : 0;
}

}  // namespace ramppi::cli
