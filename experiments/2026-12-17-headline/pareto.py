#!/usr/bin/env python3
"""The collision-ratio / lap-time-ratio front over every RA-MPPI setting run at the paper's size
on the paper's track with the racing config (brakes + speed cost), against MPPI of the same
study, disturbance and seeds (docs/reproduction.md, "The headline").

For each setting: RA-MPPI's and MPPI's scored collision events and laps pooled over seeds; the
rate ratio (RA / MPPI per lap) with an exact 95 % interval by the conditional binomial method
(given the total n = x1 + x2, x1 ~ Binomial(n, p), p = r t1 / (r t1 + t2); Clopper-Pearson on
p mapped to r), and the lap-time ratio of the pooled means. Marks the settings that no other
setting beats in both ratios (the front) and draws the front with the paper's point (about 80 %
fewer collisions at about the same lap time: ratio 0.2, lap ratio 1.0).
    pareto.py OUT_PNG LABEL=RESULTS_CSV ...
"""
import csv
import math
import sys
from collections import defaultdict

OWN = {"id", "controller", "seed", "risk", "samples", "rollouts"}


def binom_cdf(k, n, p):
    """P(X <= k), X ~ Binomial(n, p), by a log-space sum (n up to a few thousand)."""
    if p <= 0: return 1.0
    if p >= 1: return 1.0 if k >= n else 0.0
    lp, lq = math.log(p), math.log1p(-p)
    terms = [math.lgamma(n + 1) - math.lgamma(i + 1) - math.lgamma(n - i + 1) + i * lp + (n - i) * lq
             for i in range(0, k + 1)]
    m = max(terms)
    return min(1.0, math.exp(m) * sum(math.exp(t - m) for t in terms))


def clopper_pearson(x, n, level=0.95):
    a = (1 - level) / 2
    def solve(f):  # f increasing in p: the p with f(p) = 0 by bisection
        lo, hi = 0.0, 1.0
        for _ in range(100):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
        return (lo + hi) / 2
    lower = 0.0 if x == 0 else solve(lambda p: (1 - binom_cdf(x - 1, n, p)) - a)
    upper = 1.0 if x == n else solve(lambda p: a - binom_cdf(x, n, p))
    return lower, upper


def rate_ratio(x1, t1, x2, t2):
    n = x1 + x2
    if n == 0: return float("nan"), 0.0, float("inf")
    lo, hi = clopper_pearson(x1, n)
    to_r = lambda p: (p / (1 - p)) * (t2 / t1) if p < 1 else float("inf")
    return (x1 / t1) / (x2 / t2) if x2 else float("inf"), to_r(lo), to_r(hi)


def pooled(rows):
    ev = sum(int(r["scored_obstacle_collisions"]) + int(r["scored_boundary_violations"]) for r in rows)
    laps = sum(int(r["laps"]) for r in rows)
    lap = sum(float(r["lap_time_mean_s"]) * int(r["laps"]) for r in rows) / max(laps, 1)
    return ev, laps, lap, any(r["failed"] == "true" for r in rows)


def main():
    out, points = sys.argv[1], []
    for arg in sys.argv[2:]:
        label, path = arg.split("=", 1)
        rows = list(csv.DictReader(open(path)))
        axes = [c for c in rows[0] if c not in OWN and c in rows[0] and not c[0].isdigit()]
        axes = axes[:axes.index("laps")] if "laps" in axes else axes
        dist_key = "disturbance" if "disturbance" in axes else None
        groups = defaultdict(list)
        for r in rows:
            setting = tuple((a, r[a]) for a in axes if a != dist_key)
            groups[(r["controller"], r[dist_key] if dist_key else "gaussian", setting)].append(r)
        for (ctrl, dist, setting), rs in groups.items():
            if ctrl != "ra_mppi": continue
            base = [r for (c, d, s), q in groups.items() if c == "mppi" and d == dist for r in q]
            x1, t1, l1, f1 = pooled(rs)
            x2, t2, l2, f2 = pooled(base)
            r, lo, hi = rate_ratio(x1, t1, x2, t2)
            name = label + ":" + ",".join(f"{a.split('.')[-1]}={v}" for a, v in setting if v != "-")
            points.append(dict(name=name, dist=dist, ratio=r, lo=lo, hi=hi, lap=l1 / l2, events=x1,
                               laps=t1, base_events=x2, base_laps=t2, failed=f1 or f2))
    for dist in sorted({p["dist"] for p in points}):
        ps = [p for p in points if p["dist"] == dist]
        for p in ps:
            p["front"] = not p["failed"] and not any(q["ratio"] <= p["ratio"] and q["lap"] <= p["lap"] and
                                 (q["ratio"] < p["ratio"] or q["lap"] < p["lap"]) for q in ps if not q["failed"])
        print(f"\n{dist}: setting | RA events/laps | MPPI events/laps | collision ratio [95 %] | lap ratio | front")
        for p in sorted(ps, key=lambda p: p["ratio"]):
            print(f"  {p['name']:38} {p['events']:4d}/{p['laps']:3d}  {p['base_events']:4d}/{p['base_laps']:3d}  "
                  f"{p['ratio']:.3f} [{p['lo']:.3f}, {p['hi']:.3f}]  {p['lap']:.3f}  "
                  f"{'front' if p['front'] else ''}{' FAILED' if p['failed'] else ''}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("no matplotlib: no figure"); return
    dists = sorted({p["dist"] for p in points})
    fig, axs = plt.subplots(1, len(dists), figsize=(4.2 * len(dists), 3.8), squeeze=False)
    for ax, dist in zip(axs[0], dists):
        ps = [p for p in points if p["dist"] == dist]
        for p in ps:
            ax.errorbar(p["lap"], p["ratio"], yerr=[[p["ratio"] - p["lo"]], [p["hi"] - p["ratio"]]],
                        fmt="x" if p["failed"] else "o", color="C3" if p["front"] else "C0", ms=4, lw=0.8)
        f = sorted((p for p in ps if p["front"]), key=lambda p: p["lap"])
        ax.plot([p["lap"] for p in f], [p["ratio"] for p in f], "-", color="C3", lw=1, label="front")
        ax.plot([1.0], [0.2], "*", color="k", ms=10, label="paper (~0.2 at ~1.0)")
        ax.axhline(0.2 if dist == "gaussian" else 0.4, ls=":", color="gray", lw=0.8)
        ax.axvline(1.05, ls=":", color="gray", lw=0.8)
        ax.set_title(dist); ax.set_xlabel("lap-time ratio RA-MPPI / MPPI"); ax.set_ylim(bottom=0)
    axs[0][0].set_ylabel("collisions per lap, ratio (95 % exact)"); axs[0][0].legend(fontsize=7)
    fig.tight_layout(); fig.savefig(out, dpi=130)
    print("wrote", out)


if __name__ == "__main__":
    main()
