#!/usr/bin/env python3
"""Where a study's collisions happen: scored obstacle entries per obstacle, per study point.

  tools/obstacle_collisions.py STUDY_DIR [STUDY_DIR ...]

Reads points/<id>/log.csv and world.json of each study folder (`ramppi study --out DIR`). An
entry is a logged step with in_obstacle = 1 after one with 0, in a scored lap (lap >= 1); it is
put on the obstacle whose centre is nearest to the logged position (the log's 2nd and 3rd
columns, the plant's x and y for every dynamics plugin). Seeds of a point are summed (the id
without its "_seed-N"; "(all)" for a study without axes). The log holds every
run.log_every-th plant step: with log_every = 1 the counts add up to summary.json's
scored_obstacle_collisions; with log_every > 1 entries shorter than that many steps are missed,
and the counts are for comparing points of one study, not for scoring.
"""
import csv
import json
import math
import os
import re
import sys
from collections import OrderedDict


def entries(point_dir):
    """Scored obstacle entries of one run, per obstacle index."""
    with open(os.path.join(point_dir, "world.json")) as f:
        obstacles = json.load(f).get("obstacles", [])
    counts = [0] * len(obstacles)
    inside = False
    with open(os.path.join(point_dir, "log.csv"), newline="") as f:
        for row in csv.DictReader(f):
            now = float(row["in_obstacle"]) != 0
            if now and not inside and int(float(row["lap"])) >= 1 and obstacles:
                values = list(row.values())  # t, then the position (x, y), whatever the dynamics
                x, y = float(values[1]), float(values[2])
                k = min(range(len(obstacles)),
                        key=lambda i: math.hypot(x - obstacles[i][0], y - obstacles[i][1]))
                counts[k] += 1
            inside = now
    return counts, obstacles


def main(argv):
    if len(argv) < 2:
        sys.stderr.write(__doc__)
        return 2
    for study in argv[1:]:
        points = os.path.join(study, "points")
        if not os.path.isdir(points):
            sys.stderr.write(f"{study}: no points/ folder; pass a `ramppi study --out` folder\n")
            return 2
        groups, runs, layout = OrderedDict(), {}, None
        for pid in sorted(os.listdir(points)):
            d = os.path.join(points, pid)
            if not (os.path.isfile(os.path.join(d, "log.csv")) and os.path.isfile(os.path.join(d, "world.json"))):
                continue
            counts, obstacles = entries(d)
            name = re.sub(r"(^|_)seed-\d+$", "", pid) or "(all)"  # a study without axes: "seed-N"
            total = groups.setdefault(name, [0] * len(counts))
            if len(total) != len(counts):
                sys.stderr.write(f"{d}: {len(counts)} obstacles, other points of {name} have {len(total)}\n")
                return 2
            groups[name] = [a + b for a, b in zip(total, counts)]
            runs[name] = runs.get(name, 0) + 1
            layout = layout or obstacles
        if not groups:
            sys.stderr.write(f"{study}: no point has log.csv and world.json\n")
            return 2
        n = max(len(v) for v in groups.values())
        width = max(len(k) for k in groups) + 2
        print(f"{study}: scored obstacle entries per obstacle (summed over seeds)")
        print("point".ljust(width) + "runs " + " ".join(f"{i:>4d}" for i in range(n)) + "   all")
        for name, v in groups.items():
            print(name.ljust(width) + f"{runs[name]:>4d} " + " ".join(f"{c:>4d}" for c in v) + f" {sum(v):>5d}")
        if layout:
            print("obstacles (x, y, r): " + "; ".join(f"{i}: ({o[0]:.2f}, {o[1]:.2f}, {o[2]:.2f})"
                                                     for i, o in enumerate(layout)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
