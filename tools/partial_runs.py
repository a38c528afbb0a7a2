#!/usr/bin/env python3
"""Score the runs of a study folder from their logs, finished or not.

A study point that was stopped before its laps were done (a device call's time limit, a kill)
leaves no summary.json, but its log (log.csv.tmp until the run is over, then log.csv) holds every
logged step so far. This counts, per point,
the scored laps completed (warm-up laps and the unfinished last lap left out), the obstacle
entries and track exits in them, and the mean lap time. Entries and exits are seen only at the
logged steps (run.log_every), so with log_every > 1 they undercount the run's own
scored_obstacle_collisions (about 75 % at log_every = 4); compare points logged alike.

  tools/partial_runs.py STUDY_DIR [STUDY_DIR ...]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_logs  # noqa: E402


def score(run_dir):
    steps = list(run_logs.log_steps(run_dir))
    if not steps:
        return 0, 0, 0, float("nan")
    last = steps[-1].lap  # the lap in progress when the log ends: not complete
    done = [s for s in steps if s.scored and s.lap < last]
    laps = len({s.lap for s in done})
    entries = sum(s.entered for s in done)
    exits = sum(s.exited for s in done)
    t_last = next(s.t for s in steps if s.lap == last)
    lap_s = (t_last - done[0].t) / laps if laps > 0 else float("nan")
    return laps, entries, exits, lap_s


def main(dirs):
    for study in dirs:
        points = os.path.join(study, "points")
        if not os.path.isdir(points):
            sys.exit(f"{study}: no points/ folder; pass a `ramppi study --out` folder")
        print(f"{study}: scored laps completed, obstacle entries and track exits in them (logged steps)")
        print(f"{'point':<62} {'done':>4} {'laps':>5} {'entries':>7} {'per lap':>7} {'exits':>5} {'lap s':>6}")
        for p in sorted(os.listdir(points)):
            d = os.path.join(points, p)
            if run_logs.log_file(d) is None:
                continue
            laps, entries, exits, lap_s = score(d)
            done = "yes" if os.path.isfile(os.path.join(d, "summary.json")) else "no"
            per = entries / laps if laps else float("nan")
            print(f"{p:<62} {done:>4} {laps:>5} {entries:>7} {per:>7.3f} {exits:>5} {lap_s:>6.3f}")


if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        sys.exit(__doc__)
    main(sys.argv[1:])
