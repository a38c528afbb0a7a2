// run_study, run_study_points, collect_study and study_table (study.hpp): the points fixed in
// DIR, run by an executor (local or Slurm), gathered into results.csv and the aggregate.
#include <fmt/format.h>

#include <algorithm>

#include "ramppi/error.hpp"
#include "ramppi/sim/text_files.hpp"
#include "folder_lock.hpp"
#include "study_dir.hpp"

namespace ramppi {

namespace fs = std::filesystem;
using namespace detail;

std::string study_table(const fs::path& dir) {
  Table t = read_table(dir / "results.csv");
  Aggregate ag = aggregate(t);
  write_aggregate(dir, ag);
  return format_table(ag);
}

int run_study(const StudyOptions& o) {
  // One study command per folder: a second is refused while this one holds the lock; a dry run
  // only reads the folder and may go on beside a running study.
  create_folder(o.out);
  const FolderLock lock(o.out, o.dry_run);
  if (!lock.held())
    fmt::print("note: a study is running into {} ({}); this dry run only reads it\n",
               o.out.string(), lock.holder());
  std::unique_ptr<Executor> ex =
      o.executor == ExecutorKind::slurm ? make_slurm_executor() : make_local_executor();
  if (!o.dry_run) ex->check_folder(o);
  Prepared pr = prepare_study(o, *ex, !o.dry_run);
  const int errors = ex->execute(pr, o);
  if (o.dry_run || o.executor != ExecutorKind::local) return errors;
  (void)collect_study(o.out);
  return errors;
}

int run_study_points(const fs::path& dir, const std::vector<std::string>& ids, bool quiet) {
  const FixedStudy f = read_manifest(dir);
  std::vector<size_t> which;
  for (const auto& id : ids) {
    const int i = f.index_of(id);
    if (i < 0)
      throw ConfigError(fmt::format("{}: no point {} (the points are those of {}/manifest.toml)",
                                    dir.string(), id, dir.string()));
    which.push_back(static_cast<size_t>(i));
  }
  int errors = 0;
  for (size_t i : which) {
    // A point that cannot start (its config edited, its folder unwritable) does not stop the
    // others of the task.
    PointRun run;
    try {
      run = run_point(f, i);
    } catch (const std::exception& e) {
      run.ran = run.error = true;
      run.message = e.what();
    }
    const RunSummary& s = run.summary;
    if (!run.ran) {
      if (!quiet) fmt::print("{}: finished already, left as it is\n", f.points[i].id);
    } else if (run.error) {
      ++errors;
      fmt::print(stderr, "error in {}: {}\n", f.points[i].id, run.message);
    } else if (!quiet) {
      fmt::print("{}: {} laps, {} collisions/lap, lap {} s, {:.1f} ms/iteration, {:.0f} s{}\n",
                 f.points[i].id, s.laps, num(s.collisions_per_lap, 3), num(s.lap_time_mean_s, 3),
                 s.iteration_ms_median, run.wall_s,
                 s.failed ? fmt::format(", FAILED: {}", s.failure) : std::string());
    }
    std::fflush(stdout);
  }
  return errors;
}

int collect_study(const fs::path& dir) {
  const FixedStudy f = read_manifest(dir);
  Table t;
  t.header = f.header;
  int missing = 0, errors = 0, edited = 0;
  for (size_t i = 0; i < f.points.size(); ++i) {
    const RowFile r = read_row(f, i);
    if (r.present && !r.config_ok) ++edited;
    if (!r.present || !r.config_ok) {
      ++missing;
      continue;
    }
    errors += r.error;
    t.rows.push_back(r.row);
  }
  write_text(dir / "results.csv", results_text(t.header, t.rows));
  int failures = 0;
  const size_t failed_col = t.header.size() - 2;
  for (auto& r : t.rows)
    if (r[failed_col] == "true") ++failures;
  if (failures)
    fmt::print("{} of {} runs failed (see the failure column of results.csv)\n", failures, t.rows.size());
  Aggregate ag = aggregate(t);
  write_aggregate(dir, ag);
  fmt::print("\n{}", format_table(ag));
  fmt::print("wrote {}/results.csv ({} rows), aggregate.csv, points/<id>/ (config.toml, summary.json, "
             "log.csv)\n",
             dir.string(), t.rows.size());
  if (edited)
    fmt::print("{} point{} left out: config.toml is not the config fixed in manifest.toml\n", edited,
               edited == 1 ? "" : "s");
  if (missing)
    fmt::print("{} of {} points have no result yet (ramppi study --status {})\n", missing,
               f.points.size(), dir.string());
  return missing + errors;
}

}  // namespace ramppi
