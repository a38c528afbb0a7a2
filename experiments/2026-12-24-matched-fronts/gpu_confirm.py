#!/usr/bin/env python3
"""The GPU confirmation of this folder's fronts: every front point of the six searches re-run at
the paper's size (RA-MPPI M 1024 x N 300, MPPI the same 307 200 trajectories, CUDA, fast math)
on seeds 21-24, which no search or CPU evaluation saw (gpu_run.sh, one H100,
2026-12-25). Writes matched_gpu.md (per point and the matched-lap-time ratios) and
fronts_gpu.png.

  experiments/2026-12-24-matched-fronts/gpu_confirm.py [TARBALL...]

With tarballs (the device's matched_fronts_gpu*.tar.gz) their studies' results.csv rows are
first collected into gpu_results.csv (one row per run; the column `call` names the tarball);
without, gpu_results.csv is read as it is.

The three device calls: a (seeds 21-22, 20 laps asked, but the study files' 150 s run cap left
in place: 18-20 laps were driven and every run short of 20 is flagged failed only by that cap),
b (seeds 23-24, 16 laps, cap 15 s a lap + 20 s), c (seeds 21-22, 18 laps, the same cap, the four
MPPI points the resumed searches added). Failed runs are counted from b and c only; the laps of
every run count (events over scored laps, invalid laps included, as the study library scores).

The matching rule is matched.py's, fixed before any evaluation: for each MPPI front point of
tuning lap time T, the RA-MPPI front point with the fewest tuning collisions per lap among
those with tuning lap time <= T (and <= 1.05 T); only its numbers on seeds 21-24 are reported.
"""
import csv
import io
import math
import sys
import tarfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from matched import DISTURBANCES, HERE, SHORT, matched_point, ratio_interval, rows  # noqa: E402

from scipy.stats import chi2  # noqa: E402

RESULTS = HERE / "gpu_results.csv"
KEEP = ("id", "controller", "seed", "samples", "rollouts", "laps", "invalid_laps",
        "lap_time_mean_s", "lap_times_s", "collisions_per_lap", "scored_obstacle_collisions",
        "scored_boundary_violations", "sim_time_s", "iteration_ms_median", "wall_s", "failed",
        "failure")


def collect(tarballs):
    out = []
    for t in tarballs:
        call = {"matched_fronts_gpu": "a", "matched_fronts_gpu_b": "b",
                "matched_fronts_gpu_c": "c"}[Path(t).name.split(".")[0]]
        with tarfile.open(t) as tf:
            for m in tf.getmembers():
                if m.name.endswith("/results.csv") and m.name.count("/") == 2:
                    point = m.name.split("/")[1]
                    text = tf.extractfile(m).read().decode()
                    for r in csv.DictReader(io.StringIO(text)):
                        out.append(dict(call=call, point=point, **{k: r[k] for k in KEEP}))
    out.sort(key=lambda r: (r["point"], r["call"], int(r["seed"])))
    with open(RESULTS, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["call", "point", *KEEP])
        w.writeheader()
        w.writerows(out)
    print(f"wrote {RESULTS} ({len(out)} runs)")


def garwood(k, n, level=0.95):
    a = 1 - level
    lo = 0.0 if k == 0 else chi2.ppf(a / 2, 2 * k) / 2
    hi = chi2.ppf(1 - a / 2, 2 * k + 2) / 2
    return lo / n, hi / n


def bootstrap_mean(x, seed=0, n=4000):
    if not x:
        return math.nan, math.nan, math.nan
    x = np.asarray(x)
    rng = np.random.default_rng(seed)
    m = rng.choice(x, size=(n, len(x))).mean(axis=1)
    return float(x.mean()), float(np.quantile(m, 0.025)), float(np.quantile(m, 0.975))


def gpu_points(runs, controller, disturbance):
    f = HERE / f"out_{controller}_{disturbance}" / "front.csv"
    out = []
    for r in rows(f):
        name = f"{controller}_{disturbance}-trial{r['trial']}"
        rs = [x for x in runs if x["point"] == name]
        if not rs:
            continue
        laps = sum(int(x["laps"]) + int(x["invalid_laps"]) for x in rs)
        events = sum(int(x["scored_obstacle_collisions"]) + int(x["scored_boundary_violations"])
                     for x in rs)
        times = [float(t) for x in rs for t in x["lap_times_s"].split()]
        capped = [x for x in rs if x["call"] in "bc"]
        out.append(dict(
            name=f"{'MPPI' if controller == 'mppi' else 'RA'} {r['trial']}", row=r,
            sel_lap=float(r["tuning_lap_time_mean_s"]),
            sel_rate=float(r["tuning_collisions_per_lap"]),
            cpu_rate=float(r["collisions_per_lap"]), cpu_lap=float(r["lap_time_mean_s"] or "nan"),
            runs=len(rs), laps=laps, events=events,
            invalid=sum(int(x["invalid_laps"]) for x in rs), lap=bootstrap_mean(times),
            failed=sum(x["failed"] == "true" for x in capped), capped=len(capped),
            seeds=sorted({int(x["seed"]) for x in rs})))
    return out


def report(runs, d, out):
    mppi, ra = gpu_points(runs, "mppi", d), gpu_points(runs, "ra_mppi", d)
    print(f"\n## {d}\n", file=out)
    if not mppi or not ra:
        print("(no GPU runs of this disturbance's fronts)", file=out)
        return mppi, ra
    keys = [k for k in ra[0]["row"] if "." in k]
    print("| point | values | coll/lap [95 %] (events / laps) | invalid laps | lap s [95 %] | "
          "failed (b, c) | CPU eval coll/lap, lap s |", file=out)
    print("|---|---|---|---|---|---|---|", file=out)
    for p in sorted(mppi + ra, key=lambda p: p["lap"][0]):
        r = p["row"]
        vals = " ".join(f"{SHORT.get(k, k)}={float(r[k]):.3g}" for k in keys if r.get(k, "") != "")
        lo, hi = garwood(p["events"], p["laps"])
        print(f"| {p['name']} | {vals} | {p['events'] / p['laps']:.3f} [{lo:.3f}, {hi:.3f}] "
              f"({p['events']} / {p['laps']}) | {p['invalid']} | {p['lap'][0]:.3f} "
              f"[{p['lap'][1]:.2f}, {p['lap'][2]:.2f}] | {p['failed']} / {p['capped']} | "
              f"{p['cpu_rate']:.3f}, {p['cpu_lap']:.2f} |", file=out)
    print("\nRA-MPPI at MPPI's lap time (chosen on the tuning seeds, reported on seeds 21-24 at "
          "the paper's size):\n", file=out)
    print("| MPPI point | MPPI lap s | MPPI events / laps | slack | RA-MPPI point | RA lap s | "
          "RA events / laps | lap ratio | collision ratio [95 %] |", file=out)
    print("|---|---|---|---|---|---|---|---|---|", file=out)
    for m in sorted(mppi, key=lambda p: p["sel_lap"]):
        for slack in (0.0, 0.05):
            r = matched_point(m, ra, slack)
            if r is None:
                print(f"| {m['name']} | {m['lap'][0]:.3f} | {m['events']} / {m['laps']} | "
                      f"+{slack:.0%} | none as fast | | | | |", file=out)
                continue
            v, lo, hi = ratio_interval(r["events"], r["laps"], m["events"], m["laps"])
            print(f"| {m['name']} | {m['lap'][0]:.3f} | {m['events']} / {m['laps']} | "
                  f"+{slack:.0%} | {r['name']} | {r['lap'][0]:.3f} | {r['events']} / {r['laps']} | "
                  f"{r['lap'][0] / m['lap'][0]:.3f} | {v:.3f} [{lo:.3f}, {hi:.3f}] |", file=out)
    return mppi, ra


def figure(fronts, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    for ax, d in zip(axes, DISTURBANCES):
        for label, ps in zip(("MPPI", "RA-MPPI"), fronts[d]):
            ps = sorted(ps, key=lambda p: p["lap"][0])
            x = [p["lap"][0] for p in ps]
            y = [p["events"] / p["laps"] for p in ps]
            ci = [garwood(p["events"], p["laps"]) for p in ps]
            ax.errorbar(x, y, xerr=[[p["lap"][0] - p["lap"][1] for p in ps],
                                    [p["lap"][2] - p["lap"][0] for p in ps]],
                        yerr=[[b - c[0] for b, c in zip(y, ci)], [c[1] - b for b, c in zip(y, ci)]],
                        fmt="o", ms=4, capsize=2, label=label)
            for p, a, b in zip(ps, x, y):
                if p["invalid"] > 0.1 * p["laps"]:
                    ax.annotate(f"{p['invalid']} inv.", (a, b), fontsize=7,
                                textcoords="offset points", xytext=(4, 4))
        ax.set_title(d, fontsize=10)
        ax.set_xlabel("lap time (s), seeds 21-24")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("collisions per lap [95 %]")
    axes[0].legend()
    fig.suptitle("The CPU-size front points at the paper's size (RA-MPPI 1024 x 300, MPPI "
                 "307 200; CUDA, one H100), seeds 21-24; 'inv.': invalid laps", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    if sys.argv[1:]:
        collect(sys.argv[1:])
    runs = rows(RESULTS)
    buf = io.StringIO()
    print("# The fronts' points at the paper's size on the GPU (seeds 21-24)", file=buf)
    print(__doc__.split("\n\n")[3].replace("\n", " ").strip(), file=buf)
    fronts = {d: report(runs, d, buf) for d in DISTURBANCES}
    (HERE / "matched_gpu.md").write_text(buf.getvalue())
    print(buf.getvalue())
    figure(fronts, HERE / "fronts_gpu.png")
