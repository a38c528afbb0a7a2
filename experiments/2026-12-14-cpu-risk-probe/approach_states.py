#!/usr/bin/env python3
"""States of a run where the car approaches an obstacle, for `ramppi bench --state` studies
(risk_probe.sh here, ../2026-12-13-cpu-risk-filter/filter_diagnostics.sh): one comma-separated state per line.

For each obstacle given, up to N logged steps of RUN_DIR's log.csv at which the car is
0.30-0.45 m from the obstacle's centre and getting closer, at most one per lap, from laps
>= 5 with lap = obstacle index (mod 7), so that the picks spread over the run and two obstacles
do not take the same laps. The state is the log's columns 2-7 (the plant state of a 6-state
dynamics plugin, e.g. X, Y, psi, vx, vy, omega of dynamic_bicycle).

  experiments/2026-12-14-cpu-risk-probe/approach_states.py RUN_DIR OBSTACLE[,OBSTACLE...] N > states.txt
"""
import csv
import json
import math
import os
import sys


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    run, ids, n = argv[1], [int(x) for x in argv[2].split(",")], int(argv[3])
    with open(os.path.join(run, "world.json")) as f:
        obstacles = json.load(f)["obstacles"]
    with open(os.path.join(run, "log.csv"), newline="") as f:
        reader = csv.reader(f)
        next(reader)
        rows = [r for r in reader]
    lap_col = -1  # log.csv ends with in_obstacle, off_track, lap
    for i in ids:
        if not 0 <= i < len(obstacles):
            sys.exit(f"obstacle {i}: the run has obstacles 0-{len(obstacles) - 1}")
        ox, oy = obstacles[i][0], obstacles[i][1]
        picked, laps, prev = 0, set(), None
        for r in rows:
            lap = int(float(r[lap_col]))
            d = math.hypot(float(r[1]) - ox, float(r[2]) - oy)
            if (lap >= 5 and lap % 7 == i % 7 and lap not in laps and prev is not None
                    and 0.30 <= d <= 0.45 and d < prev):
                print(",".join(r[1:7]))
                laps.add(lap)
                picked += 1
                if picked == n:
                    break
            prev = d


if __name__ == "__main__":
    main(sys.argv)
