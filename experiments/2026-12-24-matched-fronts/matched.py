#!/usr/bin/env python3
"""RA-MPPI's collision ratio at MPPI's lap time (and at +5 %), read off the two fronts of each
disturbance, and the fronts as one figure (fronts.png).

  experiments/2026-12-24-matched-fronts/matched.py     # after run.sh: out_<controller>_<dist>/

The rule, fixed before any evaluation run: for each point of MPPI's front with lap time T on
the tuning seeds, the RA-MPPI front point with the fewest collisions per lap on the tuning
seeds among those whose tuning lap time is <= T (and <= 1.05 T) is chosen (ties: the faster);
its ratio is then reported on the evaluation seeds only (events over laps against MPPI's point
there), with the exact conditional-binomial 95 % interval (Clopper-Pearson on
E_RA / (E_RA + E_MPPI), mapped to the rate ratio), as the study library computes it. Where no
RA-MPPI point is as fast on the tuning seeds the row says so.
"""
import csv
import math
import sys
from pathlib import Path

from scipy.stats import beta

HERE = Path(__file__).resolve().parent
DISTURBANCES = ("gaussian", "uniform", "impulse")


def ratio_interval(e1, l1, e2, l2, level=0.95):
    n = e1 + e2
    if n == 0 or l1 == 0 or l2 == 0:
        return math.nan, math.nan, math.nan
    a = (1 - level) / 2
    lo = 0.0 if e1 == 0 else beta.ppf(a, e1, n - e1 + 1)
    hi = 1.0 if e1 == n else beta.ppf(1 - a, e1 + 1, n - e1)
    m = lambda p: math.inf if p >= 1 else p / (1 - p) * l2 / l1
    return (e1 / l1) / (e2 / l2) if e2 else math.inf, m(lo), m(hi)


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def points(controller, disturbance):
    f = HERE / f"out_{controller}_{disturbance}" / "front.csv"
    if not f.is_file():
        return None
    out = []
    for r in rows(f):
        agg = rows(f.parent / r["folder"].strip() / "aggregate.csv")[0]
        out.append(dict(name=f"{'MPPI' if controller == 'mppi' else 'RA'} {r['trial']}",
                        valid=int(agg["valid_laps"]),
                        row=r, sel_lap=float(r["tuning_lap_time_mean_s"]),
                        sel_rate=float(r["tuning_collisions_per_lap"]),
                        lap=float(r["lap_time_mean_s"] or "nan"),
                        events=int(r["collision_events"]), laps=int(r["scored_laps"]),
                        failed=int(r["failed"])))
    return out


def trial_failures(controller, disturbance):
    """Distinct trials (a repeated proposal is answered from its folder), their tuning runs,
    the failed ones, and the failures by kind (from the runs' summary.json)."""
    import json
    f = HERE / f"out_{controller}_{disturbance}" / "trials.csv"
    if not f.is_file():
        return 0, 0, 0, {}
    t = {r["folder"]: r for r in rows(f)}
    runs = failed = 0
    kinds = {}
    for folder in t:
        for s in (f.parent / folder / "points").glob("*/summary.json"):
            d = json.loads(s.read_text())
            runs += 1
            if d["failed"]:
                failed += 1
                k = ("invalid laps (cut walls)" if "invalid laps" in d["failure"] else
                     "stalled" if d["failure"].startswith("no progress") else
                     "left the track" if d["failure"].startswith("left the track") else
                     d["failure"][:40])
                kinds[k] = kinds.get(k, 0) + 1
    return len(t), runs, failed, kinds


def matched_point(m, ra, slack):
    """The rule: the RA-MPPI front point with the fewest collisions per lap on the tuning seeds
    among those whose tuning lap time is at most (1 + slack) times MPPI point m's (ties: the
    faster); None where none is as fast."""
    ok = [r for r in ra if r["sel_lap"] <= m["sel_lap"] * (1 + slack)]
    return min(ok, key=lambda p: (p["sel_rate"], p["sel_lap"])) if ok else None


SHORT = {"cost.3.v_ref": "v_ref", "cost.1.weight": "w_obs", "cost.0.weight": "w_bnd",
         "controller.lambda": "lambda", "controller.risk.penalty": "A",
         "controller.risk.bound": "C_u", "controller.risk.alpha": "alpha"}


def fmt_point(p, keys):
    return " ".join(f"{SHORT.get(k, k)}={float(p['row'][k]):.3g}" for k in keys)


def report(d):
    mppi, ra = points("mppi", d), points("ra_mppi", d)
    print(f"\n## {d}\n")
    for c in ("mppi", "ra_mppi"):
        n, runs, failed, kinds = trial_failures(c, d)
        why = ", ".join(f"{v} {k}" for k, v in sorted(kinds.items()))
        print(f"- {c}: {n} distinct trials, {runs} tuning runs, {failed} failed"
              + (f" ({why})" if why else ""))
    if not mppi or not ra:
        print("\n(no front yet)")
        return []
    keys = [k for k in ra[0]["row"] if "." in k]
    print("\nFront points (evaluation seeds; tuning numbers in brackets):\n")
    print("| point | values | coll/lap [95 %] (events / laps) | invalid laps | lap s [95 %] | "
          "tuning coll/lap, lap s | failed |")
    print("|---|---|---|---|---|---|---|")
    for p in sorted(mppi + ra, key=lambda p: p["lap"]):
        r = p["row"]
        print(f"| {p['name']} | {fmt_point(p, [k for k in keys if k in r and r[k] != ''])} | "
              f"{float(r['collisions_per_lap']):.3f} [{float(r['collisions_per_lap_lo']):.3f}, "
              f"{float(r['collisions_per_lap_hi']):.3f}] ({p['events']} / {p['laps']}) | "
              f"{p['laps'] - p['valid']} | {p['lap']:.3f} [{float(r['lap_time_mean_s_lo'] or 'nan'):.2f}, "
              f"{float(r['lap_time_mean_s_hi'] or 'nan'):.2f}] | {p['sel_rate']:.3f}, "
              f"{p['sel_lap']:.2f} | {p['failed']} |")
    print("\nRA-MPPI at MPPI's lap time (chosen on the tuning seeds, reported on the evaluation "
          "seeds):\n")
    print("| MPPI point | MPPI lap s | MPPI events / laps | slack | RA-MPPI point | RA lap s | "
          "RA events / laps | lap ratio | collision ratio [95 %] |")
    print("|---|---|---|---|---|---|---|---|---|")
    out = []
    for m in sorted(mppi, key=lambda p: p["sel_lap"]):
        for slack in (0.0, 0.05):
            r = matched_point(m, ra, slack)
            if r is None:
                print(f"| {m['name']} | {m['lap']:.3f} | {m['events']} / {m['laps']} | "
                      f"+{slack:.0%} | none as fast | | | | |")
                continue
            v, lo, hi = ratio_interval(r["events"], r["laps"], m["events"], m["laps"])
            print(f"| {m['name']} | {m['lap']:.3f} | {m['events']} / {m['laps']} | +{slack:.0%} | "
                  f"{r['name']} | {r['lap']:.3f} | {r['events']} / {r['laps']} | "
                  f"{r['lap'] / m['lap']:.3f} | {v:.3f} [{lo:.3f}, {hi:.3f}] |")
            out.append((d, m, slack, r, v, lo, hi))
    return out


def figure(path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), sharey=False)
    for ax, d in zip(axes, DISTURBANCES):
        for c, label in (("mppi", "MPPI"), ("ra_mppi", "RA-MPPI")):
            f = HERE / f"out_{c}_{d}" / "front.csv"
            if not f.is_file():
                continue
            rs = sorted(rows(f), key=lambda r: float(r["lap_time_mean_s"] or "nan"))
            x = [float(r["lap_time_mean_s"]) for r in rs]
            y = [float(r["collisions_per_lap"]) for r in rs]
            xe = [[a - float(r["lap_time_mean_s_lo"]) for a, r in zip(x, rs)],
                  [float(r["lap_time_mean_s_hi"]) - a for a, r in zip(x, rs)]]
            ye = [[b - float(r["collisions_per_lap_lo"]) for b, r in zip(y, rs)],
                  [float(r["collisions_per_lap_hi"]) - b for b, r in zip(y, rs)]]
            ax.errorbar(x, y, xerr=xe, yerr=ye, fmt="o-", ms=4, capsize=2, label=label)
        ax.set_title(f"{d}", fontsize=10)
        ax.set_xlabel("lap time (s), evaluation seeds 11-14")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("collisions per lap [95 %]")
    axes[0].legend()
    fig.suptitle("Fronts found by ramppi tune on seeds 1-2 (CPU size: RA-MPPI 256 x 8, "
                 "MPPI 2048), re-run on seeds 11-14", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def headline_pairs(matches):
    """Per disturbance, the pair the generated-track check re-runs, by a rule fixed before any
    evaluation was looked at: MPPI's front point of median tuning lap time (the lower of two),
    with its RA-MPPI match at +0 % (else at +5 %)."""
    out = {}
    for d in DISTURBANCES:
        ms = sorted({id(m[1]): m[1] for m in matches if m[0] == d}.values(),
                    key=lambda p: p["sel_lap"])
        if not ms:
            continue
        m = ms[(len(ms) - 1) // 2]
        for slack in (0.0, 0.05):
            hit = [x for x in matches if x[0] == d and x[1] is m and x[2] == slack]
            if hit:
                r = hit[0][3]
                vals = lambda p: {k: float(v) for k, v in p["row"].items() if "." in k and v != ""}
                out[d] = dict(mppi=m["name"], mppi_values=vals(m), ra_mppi=r["name"],
                              ra_mppi_values=vals(r), slack=slack)
                break
    return out


if __name__ == "__main__":
    import json
    print("# RA-MPPI and MPPI fronts, the paper's track with 10 obstacles, CPU size")
    matches = []
    for d in DISTURBANCES:
        matches += report(d)
    figure(HERE / "fronts.png")
    (HERE / "headline_pairs.json").write_text(json.dumps(headline_pairs(matches), indent=1) + "\n")
