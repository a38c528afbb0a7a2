// run_study and study_table (study.hpp): the points run in parallel, resumable.
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "ramppi/sim/world.hpp"
#include "ramppi/config_reader.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/error.hpp"
#include "ramppi/sim/text_files.hpp"
#include "ramppi/study/run_writer.hpp"
#include "study_model.hpp"

namespace ramppi {

namespace fs = std::filesystem;
using namespace detail;

std::string study_table(const fs::path& dir) {
  Table t = read_table(dir / "results.csv");
  Aggregate ag = aggregate(t);
  write_aggregate(dir, ag);
  return format_table(ag);
}



namespace {

// One study per folder: an exclusive flock on <out>/study.lock, held while the study runs and
// released by the kernel when the process ends (a kill -9 included). The file holds the
// holder's pid, for the message of a study that is refused.
class FolderLock {
 public:
  // Throws std::runtime_error when another process holds the lock (unless `try_only`: then
  // held() says whether this process got it).
  FolderLock(const fs::path& dir, bool try_only) : file_(dir / "study.lock") {
    fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutputError(file_, errno, "create the lock file");
    if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) {
      held_ = true;
      const std::string pid = fmt::format("{}\n", ::getpid());
      if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
        throw OutputError(file_, errno);
      return;
    }
    if (errno != EWOULDBLOCK) throw OutputError(file_, errno, "lock");
    if (try_only) return;
    throw std::runtime_error(fmt::format(
        "another study is running into {} ({}; lock file {}): wait for it to finish or stop it, "
        "or give this one another --out folder",
        dir.string(), holder(), file_.string()));
  }
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  bool held() const { return held_; }
  // "pid N" of the holder, as written in the lock file (it writes it right after locking).
  std::string holder() const {
    for (int attempt = 0; attempt < 20; ++attempt) {
      char buf[32] = {};
      const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
      const long pid = n > 0 ? std::strtol(buf, nullptr, 10) : 0;
      if (pid > 0) return fmt::format("pid {}", pid);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return "pid unknown";
  }

 private:
  fs::path file_;
  int fd_ = -1;
  bool held_ = false;
};

}  // namespace

int run_study(const StudyOptions& o) {
  using clock = std::chrono::steady_clock;
  Study st = load_study(o);
  std::vector<Point> points = make_points(st);
  const int hw = std::max(1u, std::thread::hardware_concurrency());
  const int workers = std::max(1, std::min<int>(st.workers > 0 ? st.workers : hw,
                                                static_cast<int>(points.size())));
  const fs::path out = o.out;
  create_folder(out / "points");
  // A dry run only reads the folder: it goes on beside a running study, and then leaves
  // study.toml alone.
  const FolderLock lock(out, o.dry_run);
  if (lock.held()) write_text(out / "study.toml", read_text(st.file));
  else fmt::print("note: a study is running into {} ({}); this dry run only reads it\n", out.string(), lock.holder());
  const auto header = header_of(st);

  // Resume: a point is done when its row.csv exists and its config.toml is the same config
  // (resume_identity: the comment line and controller.threads do not count).
  std::vector<std::vector<std::string>> rows(points.size());
  std::vector<size_t> todo;
  int reused = 0, changed = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const fs::path pd = out / "points" / points[i].id;
    std::error_code ec;
    if (fs::exists(pd / "row.csv", ec) && fs::exists(pd / "config.toml", ec)) {
      const std::string identity = resume_identity(read_text(pd / "config.toml"));
      if (!identity.empty() && identity == resume_identity(points[i].config_text)) {
        // A point that could not run (an error), or whose row is damaged (empty, cut short,
        // another header: e.g. left by an older ramppi or a failed write), is run again.
        Table t;
        try {
          t = read_table(pd / "row.csv");
        } catch (const std::exception&) {
        }
        if (t.header == header && t.rows.size() == 1 && t.rows[0].back().rfind("error: ", 0) != 0) {
          rows[i] = t.rows[0];
          ++reused;
          continue;
        }
      } else {
        ++changed;
      }
    }
    todo.push_back(i);
  }
  fmt::print("study {}: {} points ({} axes x {} seeds), {} done before, {} to run{}, {} workers\n",
             st.file.string(), points.size(), st.axes.size(), st.seeds.size(), reused, todo.size(),
             changed ? fmt::format(" ({} with a changed config)", changed) : "", workers);
  std::fflush(stdout);
  if (o.dry_run) {
    // Each point's config is loaded as a run would load it (plugins, parameters, world), once
    // per point of the first seed: the seeds change nothing else.
    const fs::path tmp = fs::temp_directory_path() / fmt::format("ramppi-dry-run-{}", ::getpid());
    create_folder(tmp);
    int bad = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      std::string status = rows[i].empty() ? "run " : "done", why;
      if (points[i].seed == st.seeds.front()) {
        const fs::path f = tmp / (points[i].id + ".toml");
        write_text(f, points[i].config_text, false);
        try {
          ControllerConfig cc = load_world_config(f);
          (void)load_simulation_config(f, cc);
        } catch (const std::exception& e) {
          status = "bad ";
          why = e.what();
          for (size_t at; (at = why.find(f.string())) != std::string::npos;)
            why.replace(at, f.string().size(), "the point's config");
          why = ": " + why;
          ++bad;
        }
      }
      fmt::print("  {} {}  M {} N {}{}\n", status, points[i].id, points[i].samples, points[i].rollouts, why);
    }
    std::error_code ec;
    fs::remove_all(tmp, ec);
    if (bad > 0)
      throw ConfigError(fmt::format("{}: {} of the study's points have a config that does not load "
                                    "(marked bad above)", st.file.string(), bad));
    return 0;
  }

  std::mutex mu;
  auto write_results = [&] {  // under mu
    std::string text = csv_line(header);
    for (auto& r : rows)
      if (!r.empty()) text += csv_line(r);
    write_text(out / "results.csv", text);
  };
  {
    std::lock_guard lk(mu);
    write_results();
  }
  struct Live {
    std::string id;
    RunSummary s;
    bool active = false;
  };
  std::vector<Live> live(workers);
  std::atomic<size_t> next{0};
  std::atomic<int> done{0}, failed{0}, running{workers};
  const auto t_start = clock::now();
  const bool bar = !o.quiet && isatty(STDERR_FILENO);
  std::vector<std::string> errors;
  // A file of the study that cannot be written (a full disk, a folder that went away) stops the
  // study: no more points start, the running ones finish, and the first such error is thrown
  // once every worker has stopped. Points whose config or plugin fails are error rows instead.
  std::exception_ptr fatal;

  auto run_point = [&](int w, size_t i) {
    const Point& p = points[i];
    const fs::path pd = out / "points" / p.id;
    create_folder(pd);
    std::error_code ec;
    fs::remove(pd / "row.csv", ec);
    if (ec) throw OutputError(pd / "row.csv", ec.value(), "remove the old");
    write_text(pd / "config.toml", p.config_text);
    {
      std::lock_guard lk(mu);
      live[w] = Live{p.id, {}, true};
    }
    const auto t0 = clock::now();
    RunSummary s;
    try {
      s = run_config(pd / "config.toml", pd, {}, [&](const RunSummary& r) {
        std::lock_guard lk(mu);
        live[w].s = r;
      });
    } catch (const OutputError&) {
      throw;
    } catch (const std::exception& e) {
      s = RunSummary{};
      s.failed = true;
      s.failure = fmt::format("error: {}", e.what());
      std::lock_guard lk(mu);
      errors.push_back(fmt::format("{}: {}", p.id, e.what()));
    }
    const double wall = std::chrono::duration<double>(clock::now() - t0).count();
    auto row = row_of(p, metrics_of(p, s, wall));
    const bool error = s.failure.rfind("error: ", 0) == 0;
    write_text(pd / "row.csv", csv_line(header) + csv_line(row));
    std::lock_guard lk(mu);
    rows[i] = row;
    live[w].active = false;
    write_results();
    const int n = ++done;
    failed += error;
    if (bar) fmt::print(stderr, "\r\033[K");
    fmt::print("[{}/{}] {}: {} laps, {} collisions/lap, lap {} s, {:.1f} ms/iteration, {:.0f} s{}\n",
               n, todo.size(), p.id, s.laps, num(s.collisions_per_lap, 3), num(s.lap_time_mean_s, 3),
               s.iteration_ms_median, wall, s.failed ? fmt::format(", FAILED: {}", s.failure) : std::string());
    std::fflush(stdout);
  };
  auto worker = [&](int w) {
    while (true) {
      const size_t k = next++;
      if (k >= todo.size()) break;
      try {
        run_point(w, todo[k]);
      } catch (...) {
        next = todo.size();  // start no more points
        std::lock_guard lk(mu);
        live[w].active = false;
        if (!fatal) fatal = std::current_exception();
      }
    }
    --running;
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) threads.emplace_back(worker, w);
  if (bar) {
    while (running > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      std::lock_guard lk(mu);
      if (running == 0) break;
      std::string run;
      int laps = 0, coll = 0;
      double rate = 0;
      for (auto& l : live)
        if (l.active) {
          laps += l.s.laps;
          coll += l.s.obstacle_collisions + l.s.boundary_violations;
          if (l.s.iteration_ms_median > 0) rate += 1000.0 / l.s.iteration_ms_median;
        }
      const double el = std::chrono::duration<double>(clock::now() - t_start).count();
      const int filled = static_cast<int>(30.0 * done / std::max<size_t>(1, todo.size()));
      fmt::print(stderr, "\r\033[K[{:<30}] {}/{} points  running: {} laps, {} collisions  {:.0f} it/s  {:.0f} s",
                 std::string(filled, '#'), done.load(), todo.size(), laps, coll, rate, el);
    }
    fmt::print(stderr, "\r\033[K");
  }
  for (auto& t : threads) t.join();
  for (auto& e : errors) fmt::print(stderr, "error in {}\n", e);
  if (fatal) {
    fmt::print(stderr, "the study stopped after {} of {} points: a file could not be written; the "
                       "finished points are kept, and the same command resumes it\n",
               done.load(), todo.size());
    std::rethrow_exception(fatal);
  }

  int failures = 0;
  for (auto& r : rows)
    if (!r.empty() && r[header.size() - 2] == "true") ++failures;
  if (failures)
    fmt::print("{} of {} runs failed (see the failure column of results.csv)\n", failures, rows.size());
  Table t;
  t.header = header;
  for (auto& r : rows)
    if (!r.empty()) t.rows.push_back(r);
  Aggregate ag = aggregate(t);
  write_aggregate(out, ag);
  fmt::print("\n{}", format_table(ag));
  fmt::print("wrote {}/results.csv ({} rows), aggregate.csv, points/<id>/ (config.toml, summary.json, "
             "log.csv)\n",
             out.string(), t.rows.size());
  return failed.load();
}

}  // namespace ramppi
