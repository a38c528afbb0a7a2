#!/usr/bin/env python3
"""The headline's selection rule, fixed before the tuning runs (docs/reproduction.md).

Reads the tuning study's results.csv (seeds 1-2, Gaussian), pools every setting's events and
laps over the seeds, and prints: each setting's collision ratio (RA-MPPI / MPPI per lap) and
lap-time ratio, the Pareto front over the two, and the chosen setting as `--set` arguments for
evaluate.toml. The rule:
  1. candidates: settings none of whose runs failed (stall, off track);
  2. among them with lap ratio <= 1.05, the lowest collision ratio;
  3. if there is none, among those with lap ratio <= 1.10, the lowest collision ratio;
  4. else the lowest lap ratio.
    choose.py RESULTS_CSV TUNING_TOML [--sets]
"""
import csv
import sys
import tomllib
from collections import defaultdict


def pooled(rows):
    events = sum(int(r["scored_obstacle_collisions"]) + int(r["scored_boundary_violations"]) for r in rows)
    laps = sum(int(r["laps"]) for r in rows)
    lap_s = sum(float(r["lap_time_mean_s"]) * int(r["laps"]) for r in rows) / max(laps, 1)
    failed = any(r["failed"] == "true" for r in rows)
    return events, laps, lap_s, failed


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    study = tomllib.load(open(sys.argv[2], "rb"))
    settings = study["variants"]["setting"]
    groups = defaultdict(list)
    for r in rows:
        groups[(r["controller"], r.get("setting", "-"))].append(r)
    base = [r for (c, _), rs in groups.items() if c == "mppi" for r in rs]
    me, ml, mlap, mfail = pooled(base)
    table = []
    for name in settings:
        e, l, lap, fail = pooled(groups[("ra_mppi", name)])
        ratio = (e / l) / (me / ml) if l and me else float("nan")
        table.append((name, e, l, ratio, lap / mlap, fail))
    print(f"MPPI: {me} events in {ml} laps ({me / ml:.3f} per lap), {mlap:.3f} s laps, failed {mfail}")
    print(f"{'setting':12} {'events':>6} {'laps':>5} {'coll ratio':>10} {'lap ratio':>9} failed pareto")
    front = {n for n, _, _, r, q, f in table
             if not any(r2 <= r and q2 <= q and (r2 < r or q2 < q) for _, _, _, r2, q2, _ in table)}
    for n, e, l, r, q, f in table:
        print(f"{n:12} {e:6d} {l:5d} {r:10.3f} {q:9.3f} {str(f):6} {'*' if n in front else ''}")
    ok = [t for t in table if not t[5]]
    pick = (min([t for t in ok if t[4] <= 1.05], key=lambda t: t[3], default=None)
            or min([t for t in ok if t[4] <= 1.10], key=lambda t: t[3], default=None)
            or min(table, key=lambda t: t[4]))
    print(f"chosen: {pick[0]}")
    sets = " ".join(f"--set {k}={v}" for k, v in settings[pick[0]].items())
    print(f"sets: {sets}")
    if "--sets" in sys.argv:
        sys.stderr.write(sets + "\n")


if __name__ == "__main__":
    main()
