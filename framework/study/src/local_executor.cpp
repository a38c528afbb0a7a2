// The local executor: the points run in this process, `workers` at once, each on a device of
// --gpus where given (the least loaded at its start), each through run_point.
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <thread>

#include "ramppi/error.hpp"
#include "ramppi/sim/text_files.hpp"
#include "ramppi/study/gpu_placement.hpp"
#include "study_dir.hpp"

namespace ramppi::detail {

namespace {

int hardware_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

class LocalExecutor final : public Executor {
 public:
  // Points at once: --workers, else one per GPU of --gpus, else the study's, else all cores;
  // each controller gets the cores / that.
  int threads_per_point(const StudyOptions& o, const Study& st) const override {
    return std::max(1, hardware_threads() / workers(o, st, gpus(o)));
  }

  static std::vector<int> gpus(const StudyOptions& o) {
    if (o.gpus.empty()) return {};
    try {
      return parse_gpu_list(o.gpus, o.gpus == "all" ? visible_cuda_devices() : -1);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
  }

  static int workers(const StudyOptions& o, const Study& st, const std::vector<int>& gpus) {
    return o.workers > 0    ? o.workers
           : !gpus.empty()  ? static_cast<int>(gpus.size())
           : st.workers > 0 ? st.workers
                            : hardware_threads();
  }

  int execute(Prepared& pr, const StudyOptions& o) override {
    using clock = std::chrono::steady_clock;
    const FixedStudy& f = pr.fixed;
    const std::vector<int> gpus = LocalExecutor::gpus(o);
    const int workers =
        std::max(1, std::min<int>(LocalExecutor::workers(o, pr.study, gpus),
                                  static_cast<int>(std::max<size_t>(1, pr.todo.size()))));
    fmt::print(
        "study {}: {} points ({} axes x {} seeds), {} done before, {} to run{}, {} workers{}\n",
        pr.study.file.string(), f.points.size(), pr.study.axes.size(), pr.study.seeds.size(),
        pr.reused, pr.todo.size(),
        pr.changed ? fmt::format(" ({} with a changed config)", pr.changed) : "", workers,
        gpus.empty()
            ? ""
            : fmt::format(" on GPU{} {}", gpus.size() == 1 ? "" : "s", fmt::join(gpus, ",")));
    if (!gpus.empty() && !pr.uses_cuda)
      fmt::print(
          "note: no point runs on the CUDA backend (controller.backend = \"cuda\"): --gpus "
          "places the runs but they do not use the devices\n");
    std::fflush(stdout);
    if (o.dry_run) {
      check_points(pr);
      return 0;
    }
    std::optional<DevicePool> pool;
    if (!gpus.empty()) pool.emplace(gpus);

    std::mutex mu;
    std::vector<std::vector<std::string>> rows(f.points.size());
    for (size_t i = 0; i < f.points.size(); ++i) {
      const RowFile r = read_row(f, i);
      if (finished(r)) rows[i] = r.row;
    }
    // results.csv as the points finish (collect writes the final one from the points' files).
    auto write_results = [&] { write_text(f.dir / "results.csv", results_text(f.header, rows)); };
    {
      std::lock_guard lk(mu);
      write_results();
    }
    struct Live {
      RunSummary s;
      bool active = false;
    };
    std::vector<Live> live(workers);
    std::atomic<size_t> next{0};
    std::atomic<int> done{0}, errors{0};
    const auto t_start = clock::now();
    const bool bar = !o.quiet && isatty(STDERR_FILENO);
    std::vector<std::string> messages;
    const size_t total = pr.todo.size();

    // A file that cannot be written (a full disk) stops the study: the running points finish,
    // no new one starts, and the error is thrown once every worker has stopped.
    std::exception_ptr fatal;
    std::atomic<bool> stopped{false};
    auto worker = [&](int w) {
      try {
        while (true) {
          const size_t k = next++;
          if (k >= total || stopped) return;
          const size_t i = pr.todo[k];
          const Point& p = f.points[i];
          {
            std::lock_guard lk(mu);
            live[w] = Live{{}, true};
          }
          PointRunOptions ro;
          if (pool) ro.cuda_device = pool->acquire();
          ro.progress = [&](const RunSummary& r) {
            std::lock_guard lk(mu);
            live[w].s = r;
          };
          PointRun run;
          try {
            run = run_point(f, i, ro);
          } catch (const OutputError&) {
            if (pool) pool->release(ro.cuda_device);
            throw;
          } catch (const std::exception& e) {  // the point could not run
            run.ran = run.error = true;
            run.message = e.what();
            run.summary.failed = true;
            run.summary.failure = fmt::format("error: {}", e.what());
          }
          if (pool) pool->release(ro.cuda_device);
          const RowFile r = read_row(f, i);
          std::lock_guard lk(mu);
          if (r.present) rows[i] = r.row;
          if (run.error) messages.push_back(fmt::format("{}: {}", p.id, run.message));
          live[w].active = false;
          write_results();
          const int n = ++done;
          errors += run.error;
          const RunSummary& s = run.summary;
          if (bar) fmt::print(stderr, "\r\033[K");
          fmt::print(
              "[{}/{}] {}{}: {} laps, {} collisions/lap, lap {} s, {:.1f} ms/iteration, {:.0f} s{}\n",
              n, total, p.id, pool ? fmt::format(" (GPU {})", ro.cuda_device) : "", s.laps,
              num(s.collisions_per_lap, 3), num(s.lap_time_mean_s, 3), s.iteration_ms_median,
              run.wall_s, s.failed ? fmt::format(", FAILED: {}", s.failure) : std::string());
          std::fflush(stdout);
        }
      } catch (...) {
        stopped = true;
        std::lock_guard lk(mu);
        live[w].active = false;
        if (!fatal) fatal = std::current_exception();
      }
    };
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) threads.emplace_back(worker, w);
    if (bar) {
      while (done < static_cast<int>(total) && !stopped) {
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        std::lock_guard lk(mu);
        if (done >= static_cast<int>(total)) break;
        int laps = 0, coll = 0;
        double rate = 0;
        for (auto& l : live)
          if (l.active) {
            laps += l.s.laps;
            coll += l.s.obstacle_collisions + l.s.boundary_violations;
            if (l.s.iteration_ms_median > 0) rate += 1000.0 / l.s.iteration_ms_median;
          }
        const double el = std::chrono::duration<double>(clock::now() - t_start).count();
        const int filled = static_cast<int>(30.0 * done / std::max<size_t>(1, total));
        fmt::print(
            stderr,
            "\r\033[K[{:<30}] {}/{} points  running: {} laps, {} collisions  {:.0f} it/s  {:.0f} s",
            std::string(filled, '#'), done.load(), total, laps, coll, rate, el);
      }
      fmt::print(stderr, "\r\033[K");
    }
    for (auto& t : threads) t.join();
    for (auto& e : messages) fmt::print(stderr, "error in {}\n", e);
    if (fatal) {
      fmt::print(stderr,
                 "the study stopped after {} of {} points: a file could not be written; the "
                 "finished points are kept, and the same command resumes it\n",
                 done.load(), total);
      std::rethrow_exception(fatal);
    }
    return errors.load();
  }
};

}  // namespace

std::unique_ptr<Executor> make_local_executor() { return std::make_unique<LocalExecutor>(); }

}  // namespace ramppi::detail
