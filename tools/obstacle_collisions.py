#!/usr/bin/env python3
"""Where a study's collisions happen: scored obstacle entries per obstacle, per study point,
and (--sides) on which side of each obstacle the car passed and hit it.

  tools/obstacle_collisions.py [--sides] STUDY_DIR [STUDY_DIR ...]

Reads points/<id>/log.csv, world.json and config.toml of each study folder (`ramppi study
--out DIR`). An entry is a logged step with in_obstacle = 1 after one with 0, in a scored lap
(lap >= run.warmup_laps); it is put on the obstacle whose edge is nearest to the logged
position, the one the car is most inside (tools/run_logs.log_steps reads the steps). Seeds
of a point are summed (the id without its "_seed-N"; "(all)" for a study without axes). The log
holds every run.log_every-th plant step: with log_every = 1 the counts add up to summary.json's
scored_obstacle_collisions; with log_every > 1 entries shorter than that many steps are missed,
and the counts are for comparing points of one study, not for scoring.

--sides: for each obstacle, its place on the track (s along the centreline, e its lateral
offset, + to the left of the driving direction) and per point: of the scored laps that came
within 0.25 m of its edge, how many passed it on the left and on the right (the side at the
closest approach), and how many of its entries came from the left and from the right.
"""
import json
import math
import os
import re
import sys
from collections import OrderedDict

from run_logs import log_steps

NEAR_M = 0.25  # a lap "passes" an obstacle where it comes this close to its edge


class Track:
    """The centreline of world.json: s (arc length) and the unit tangent at each point."""

    def __init__(self, world):
        c = world["track"]["centreline"]
        self.pts = list(zip(c[0::2], c[1::2]))
        self.s = [0.0]
        for a, b in zip(self.pts, self.pts[1:]):
            self.s.append(self.s[-1] + math.hypot(b[0] - a[0], b[1] - a[1]))

    def frame(self, x, y):
        """(s, e, tangent) at the centreline point nearest (x, y); e > 0 left of the tangent."""
        n = len(self.pts)
        i = min(range(n), key=lambda j: (self.pts[j][0] - x) ** 2 + (self.pts[j][1] - y) ** 2)
        a, b = self.pts[i - 1], self.pts[(i + 1) % n]
        tx, ty = b[0] - a[0], b[1] - a[1]
        norm = math.hypot(tx, ty) or 1.0
        tx, ty = tx / norm, ty / norm
        e = -(x - self.pts[i][0]) * ty + (y - self.pts[i][1]) * tx
        return self.s[i], e, (tx, ty)


def side_of(obstacle, tangent, x, y):
    """'left' or 'right' of the obstacle's centre, seen along the track."""
    tx, ty = tangent
    return "left" if -(x - obstacle[0]) * ty + (y - obstacle[1]) * tx > 0 else "right"


def analyse(point_dir, sides):
    """One run: entries per obstacle; with `sides`, passes and entries per side as well."""
    with open(os.path.join(point_dir, "world.json")) as f:
        world = json.load(f)
    obstacles = world.get("obstacles", [])
    n = len(obstacles)
    track = Track(world) if sides and world.get("track") else None
    tangents = [track.frame(o[0], o[1])[2] for o in obstacles] if track else []
    counts = [0] * n
    hit_side = [{"left": 0, "right": 0} for _ in range(n)]
    closest = {}  # (lap, obstacle) -> (distance to the edge, side)
    for s in log_steps(point_dir):
        if not (s.scored and n):
            continue
        x, y, lap = s.x, s.y, s.lap
        gaps = [math.hypot(x - o[0], y - o[1]) - o[2] for o in obstacles]
        k = min(range(n), key=lambda i: gaps[i])
        if s.entered:
            counts[k] += 1
            if track:
                hit_side[k][side_of(obstacles[k], tangents[k], x, y)] += 1
        if track:
            for i, gap in enumerate(gaps):
                if gap < NEAR_M and ((lap, i) not in closest or gap < closest[(lap, i)][0]):
                    closest[(lap, i)] = (gap, side_of(obstacles[i], tangents[i], x, y))
    passed = [{"left": 0, "right": 0} for _ in range(n)]
    for (lap, i), (gap, side) in closest.items():
        passed[i][side] += 1
    places = [track.frame(o[0], o[1])[:2] for o in obstacles] if track else []
    return counts, passed, hit_side, obstacles, places


def add(total, part):
    """Sums per-obstacle lists of ints or of {'left', 'right'} counts."""
    if not total:
        return part
    if isinstance(part[0], dict):
        return [{k: a[k] + b[k] for k in a} for a, b in zip(total, part)]
    return [a + b for a, b in zip(total, part)]


def main(argv):
    args = argv[1:]
    sides = "--sides" in args
    studies = [a for a in args if a != "--sides"]
    if not studies:
        sys.stderr.write(__doc__)
        return 2
    for study in studies:
        points = os.path.join(study, "points")
        if not os.path.isdir(points):
            sys.stderr.write(f"{study}: no points/ folder; pass a `ramppi study --out` folder\n")
            return 2
        groups, runs = OrderedDict(), {}
        for pid in sorted(os.listdir(points)):
            d = os.path.join(points, pid)
            if not (os.path.isfile(os.path.join(d, "log.csv")) and os.path.isfile(os.path.join(d, "world.json"))):
                continue
            counts, passed, hit_side, obstacles, where = analyse(d, sides)
            name = re.sub(r"(^|_)seed-\d+$", "", pid) or "(all)"  # a study without axes: "seed-N"
            g = groups.setdefault(name, {"counts": [], "passed": [], "hit": []})
            if g["counts"] and len(g["counts"]) != len(counts):
                sys.stderr.write(f"{d}: {len(counts)} obstacles, other points of {name} have {len(g['counts'])}\n")
                return 2
            g["counts"], g["passed"], g["hit"] = add(g["counts"], counts), add(g["passed"], passed), add(g["hit"], hit_side)
            g.setdefault("layout", obstacles)
            g.setdefault("places", where)
            runs[name] = runs.get(name, 0) + 1
        if not groups:
            sys.stderr.write(f"{study}: no point has log.csv and world.json\n")
            return 2
        n = max(len(g["counts"]) for g in groups.values())
        width = max(len(k) for k in groups) + 2
        print(f"{study}: scored obstacle entries per obstacle (summed over seeds)")
        print("point".ljust(width) + "runs " + " ".join(f"{i:>4d}" for i in range(n)) + "   all")
        for name, g in groups.items():
            v = g["counts"]
            print(name.ljust(width) + f"{runs[name]:>4d} " + " ".join(f"{c:>4d}" for c in v) + f" {sum(v):>5d}")
        # One layout for the whole study, or (a study over world.random_obstacles.seed) one per
        # point, each printed with the points that drove it.
        layouts = OrderedDict()
        for name, g in groups.items():
            layouts.setdefault(json.dumps(g["layout"]), []).append(name)
        for key, names in layouts.items():
            g0 = groups[names[0]]
            head = "obstacles (x, y, r)" if len(layouts) == 1 else f"obstacles (x, y, r) of {', '.join(names)}"
            if g0["layout"]:
                print(f"{head}: " + "; ".join(f"{i}: ({o[0]:.2f}, {o[1]:.2f}, {o[2]:.2f})"
                                             for i, o in enumerate(g0["layout"])))
            if sides and g0["places"]:
                print(f"passes (laps within {NEAR_M} m of the edge) and entries, left / right, per obstacle:")
                for i, (s, e) in enumerate(g0["places"]):
                    print(f"  obstacle {i} at s = {s:.2f} m, e = {e:+.2f} m")
                    for name in names:
                        g = groups[name]
                        p, h = g["passed"][i], g["hit"][i]
                        print(f"    {name.ljust(width)} passed {p['left']:>4d} / {p['right']:<4d}"
                              f"  entries {h['left']:>4d} / {h['right']:<4d}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
