#!/usr/bin/env python3
"""The advantage of RA-MPPI over MPPI as a distribution over tracks: the summary of a study
over generated tracks (configs/studies/generated_tracks.toml), from its results.csv.

  tools/generated_tracks_summary.py DIR [--track-key KEY] [--out PREFIX]

Per track and disturbance, each controller's collisions per lap are pooled over its seeds
(scored obstacle entries + track exits over scored laps driven) and its lap time is the mean
over its valid laps (weighted by laps). The per-track ratios RA-MPPI / MPPI are summarised per
disturbance and over all: median and quartiles, the tracks where RA-MPPI has fewer collisions
per lap (better), more (worse) or as many (ties, e.g. none for both), the two-sided sign test
(exact binomial, ties left out), the 95 % Clopper-Pearson interval of the fraction of untied
tracks where RA-MPPI is better, and a distribution-free 95 % interval of the median ratio
(order statistics, binomial). A ratio with MPPI at 0 collisions and RA-MPPI above is +inf
(counted as worse); both at 0 is a tie with no ratio. The events (collisions) behind each row
are counted. Writes PREFIX.md (the tables), PREFIX.csv (one row per track and disturbance)
and, with matplotlib, PREFIX.png (the distributions) and PREFIX_tracks.png (the tracks and
their obstacles). PREFIX defaults to DIR/generated_tracks_summary.
"""
import argparse
import csv
import json
import math
import os
import sys


def fnum(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def binom_cdf(k, n, p=0.5):
    return sum(math.comb(n, i) * p**i * (1 - p) ** (n - i) for i in range(0, k + 1))


def sign_test_p(better, worse):
    """Two-sided exact sign test: P(a split at least as uneven) under p = 1/2."""
    n = better + worse
    if n == 0:
        return float("nan")
    k = min(better, worse)
    return min(1.0, 2 * binom_cdf(k, n))


def beta_quantile(q, a, b):
    """Quantile of Beta(a, b) by bisection on the regularised incomplete beta (integers a, b:
    the binomial sum), for Clopper-Pearson."""
    n = a + b - 1

    def cdf(x):  # I_x(a, b) = P(Bin(n, x) >= a)
        return 1 - binom_cdf(a - 1, n, x)

    lo, hi = 0.0, 1.0
    for _ in range(100):
        mid = (lo + hi) / 2
        if cdf(mid) < q:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def clopper_pearson(k, n, level=0.95):
    if n == 0:
        return (float("nan"), float("nan"))
    a = (1 - level) / 2
    lo = 0.0 if k == 0 else beta_quantile(a, k, n - k + 1)
    hi = 1.0 if k == n else beta_quantile(1 - a, k + 1, n - k)
    return (lo, hi)


def quantile(xs, q):
    """Linear interpolation between order statistics (numpy's default); inf allowed."""
    s = sorted(xs)
    if not s:
        return float("nan")
    pos = q * (len(s) - 1)
    i = int(math.floor(pos))
    j = min(i + 1, len(s) - 1)
    if s[i] == s[j]:
        return s[i]
    if math.isinf(s[j]):
        return s[j] if pos > i else s[i]
    return s[i] + (pos - i) * (s[j] - s[i])


def median_interval(xs, level=0.95):
    """Distribution-free interval of the median: order statistics (l, u) with
    P(Bin(n, 1/2) in [l, u - 1]) >= level; None when n is too small for the level."""
    s = sorted(xs)
    n = len(s)
    for l in range(n // 2 - 1, -1, -1):
        # [x_(l+1), x_(n-l)] (1-based) covers the median unless at most l, or at least n - l,
        # of the n values lie below it: coverage P(l + 1 <= Bin(n, 1/2) <= n - l - 1).
        cover = sum(math.comb(n, i) for i in range(l + 1, n - l)) * 0.5**n
        if cover >= level:
            return (s[l], s[n - l - 1])
    return None


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if math.isinf(x):
        return "inf"
    return f"{x:.{digits}f}"


def load(d, track_key):
    rows = list(csv.DictReader(open(os.path.join(d, "results.csv"), newline="")))
    if not rows:
        raise SystemExit(f"error: {d}/results.csv has no rows")
    if track_key not in rows[0]:
        raise SystemExit(f"error: {d}/results.csv has no column {track_key} (use --track-key)")
    cells = {}  # (track, disturbance, risk) -> pooled figures
    for r in rows:
        if r.get("failure", "").startswith("error:"):
            continue
        key = (r[track_key], r.get("disturbance", "-"), r["risk"] == "true")
        c = cells.setdefault(key, dict(events=0, driven=0, valid=0, lap_sum=0.0, runs=0, failed=0, ids=[]))
        laps, invalid = int(fnum(r["laps"]) or 0), int(fnum(r["invalid_laps"]) or 0)
        c["events"] += int(fnum(r["scored_obstacle_collisions"])) + int(fnum(r["scored_boundary_violations"]))
        c["driven"] += laps + invalid
        c["valid"] += laps
        if laps > 0:
            c["lap_sum"] += laps * fnum(r["lap_time_mean_s"])
        c["runs"] += 1
        c["failed"] += r["failed"] == "true"
        c["ids"].append(r["id"])
    return cells


def pairs(cells):
    out = []
    for (track, dist, risk), ra in sorted(cells.items(), key=lambda kv: (kv[0][1], fnum(kv[0][0]), kv[0][0])):
        if not risk:
            continue
        mp = cells.get((track, dist, False))
        if mp is None:
            continue
        p = dict(track=track, disturbance=dist, ra=ra, mppi=mp)
        if ra["driven"] == 0 or mp["driven"] == 0:
            p["outcome"] = "no laps"
            p["coll_ratio"] = float("nan")
        else:
            a, b = ra["events"] / ra["driven"], mp["events"] / mp["driven"]
            p["ra_cpl"], p["mppi_cpl"] = a, b
            p["outcome"] = "better" if a < b else "worse" if a > b else "tie"
            p["coll_ratio"] = a / b if b > 0 else (float("inf") if a > 0 else float("nan"))
        p["lap_ratio"] = ((ra["lap_sum"] / ra["valid"]) / (mp["lap_sum"] / mp["valid"])
                          if ra["valid"] and mp["valid"] else float("nan"))
        out.append(p)
    return out


def summarise(ps):
    cr = [p["coll_ratio"] for p in ps if not math.isnan(p["coll_ratio"])]
    lr = [p["lap_ratio"] for p in ps if not math.isnan(p["lap_ratio"])]
    better = sum(p["outcome"] == "better" for p in ps)
    worse = sum(p["outcome"] == "worse" for p in ps)
    ties = sum(p["outcome"] == "tie" for p in ps)
    none = sum(p["outcome"] == "no laps" for p in ps)
    return dict(
        tracks=len(ps), better=better, worse=worse, ties=ties, none=none,
        cr=cr, lr=lr,
        cr_q=(quantile(cr, 0.25), quantile(cr, 0.5), quantile(cr, 0.75)),
        lr_q=(quantile(lr, 0.25), quantile(lr, 0.5), quantile(lr, 0.75)),
        cr_ci=median_interval(cr), lr_ci=median_interval(lr),
        p=sign_test_p(better, worse), cp=clopper_pearson(better, better + worse),
        ra_events=sum(p["ra"]["events"] for p in ps), mppi_events=sum(p["mppi"]["events"] for p in ps),
        ra_laps=sum(p["ra"]["driven"] for p in ps), mppi_laps=sum(p["mppi"]["driven"] for p in ps),
        ra_failed=sum(p["ra"]["failed"] for p in ps), mppi_failed=sum(p["mppi"]["failed"] for p in ps),
        lap_better=sum(1 for x in lr if x < 1), lap_n=len(lr))


def table(ps_by):
    head = ("| disturbance | tracks | coll ratio median [Q1, Q3] | 95 % CI of median | RA-MPPI better / worse / tie | "
            "sign test p | P(better) 95 % CI | lap ratio median [Q1, Q3] | 95 % CI of median | RA-MPPI faster | "
            "collisions RA / MPPI (laps) | failed runs RA / MPPI |")
    lines = [head, "|" + "|".join(["---"] * (head.count("|") - 1)) + "|"]
    for name, ps in ps_by:
        s = summarise(ps)
        ci = lambda c: f"[{fmt(c[0])}, {fmt(c[1])}]" if c else "-"
        none_note = f" ({s['none']} without laps)" if s["none"] else ""
        lines.append(
            f"| {name} | {s['tracks']}{none_note} | "
            f"{fmt(s['cr_q'][1])} [{fmt(s['cr_q'][0])}, {fmt(s['cr_q'][2])}] | {ci(s['cr_ci'])} | "
            f"{s['better']} / {s['worse']} / {s['ties']} | {fmt(s['p'], 4)} | [{fmt(s['cp'][0], 2)}, {fmt(s['cp'][1], 2)}] | "
            f"{fmt(s['lr_q'][1])} [{fmt(s['lr_q'][0])}, {fmt(s['lr_q'][2])}] | {ci(s['lr_ci'])} | "
            f"{s['lap_better']} of {s['lap_n']} | {s['ra_events']} / {s['mppi_events']} ({s['ra_laps']} / {s['mppi_laps']}) | "
            f"{s['ra_failed']} / {s['mppi_failed']} |")
    return "\n".join(lines)


def figure(ps_by, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, (name, ps) in enumerate(ps_by):
        cr = [p["coll_ratio"] for p in ps if not math.isnan(p["coll_ratio"])]
        finite = [max(x, 1e-2) for x in cr if not math.isinf(x)]
        infs = sum(1 for x in cr if math.isinf(x))
        zero = sum(1 for x in cr if x == 0)
        xs = [k + 0.18 * math.sin(7.3 * i) for i in range(len(finite))]
        axes[0].scatter(xs, finite, s=14, color="tab:red", alpha=0.7)
        if finite:
            axes[0].plot([k - 0.3, k + 0.3], [quantile(cr, 0.5)] * 2 if not math.isinf(quantile(cr, 0.5)) else [1, 1],
                         color="black", lw=2)
        note = []
        if zero:
            note.append(f"{zero} at 0")
        if infs:
            note.append(f"{infs} inf")
        if note:
            axes[0].annotate(", ".join(note), (k, 1.2e-2), ha="center", fontsize=7)
        lr = [p["lap_ratio"] for p in ps if not math.isnan(p["lap_ratio"])]
        axes[1].scatter([k + 0.18 * math.sin(7.3 * i) for i in range(len(lr))], lr, s=14, color="tab:blue", alpha=0.7)
        if lr:
            axes[1].plot([k - 0.3, k + 0.3], [quantile(lr, 0.5)] * 2, color="black", lw=2)
    for ax, title in ((axes[0], "collisions per lap, RA-MPPI / MPPI (per track)"),
                      (axes[1], "lap time, RA-MPPI / MPPI (per track)")):
        ax.axhline(1.0, color="0.5", ls="--", lw=0.8)
        ax.set_xticks(range(len(ps_by)))
        ax.set_xticklabels([n.replace(" (track x disturbance)", "\n(track x dist.)") for n, _ in ps_by], fontsize=8)
        ax.set_title(title, fontsize=9)
    axes[0].set_yscale("log")
    axes[0].set_ylim(8e-3, None)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print("wrote " + out)


def tracks_figure(d, ps, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from plot import draw_world
    seen = {}
    for p in ps:
        if p["track"] not in seen:
            seen[p["track"]] = p["ra"]["ids"][0]
    n = len(seen)
    cols = min(5, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3 * cols, 3 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, (track, pid) in zip(axes.flat, seen.items()):
        wp = os.path.join(d, "points", pid, "world.json")
        if not os.path.exists(wp):
            continue
        draw_world(ax, json.load(open(wp)))
        ax.set_title(f"track {track}", fontsize=8)
        ax.set_xlabel("")
        ax.set_ylabel("")
        ax.tick_params(labelsize=6)
        ax.axis("on")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("wrote " + out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--track-key", default="world.track.generated.seed")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    prefix = a.out or os.path.join(a.dir, "generated_tracks_summary")
    ps = pairs(load(a.dir, a.track_key))
    if not ps:
        raise SystemExit("error: no track has both an RA-MPPI and an MPPI result")
    order = ["gaussian", "uniform", "impulse", "student_t"]  # the study's; others after, by name
    dists = sorted(dict.fromkeys(p["disturbance"] for p in ps),
                   key=lambda dn: (order.index(dn) if dn in order else len(order), dn))
    ps_by = [(dn, [p for p in ps if p["disturbance"] == dn]) for dn in dists]
    if len(dists) > 1:
        ps_by.append(("all (track x disturbance)", ps))
    md = table(ps_by)
    print(md)
    with open(prefix + ".md", "w") as f:
        f.write(md + "\n")
    with open(prefix + ".csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["track", "disturbance", "ra_collisions", "ra_laps_driven", "mppi_collisions", "mppi_laps_driven",
                    "ra_per_lap", "mppi_per_lap", "collision_ratio", "outcome", "lap_time_ratio",
                    "ra_failed_runs", "mppi_failed_runs"])
        for p in ps:
            w.writerow([p["track"], p["disturbance"], p["ra"]["events"], p["ra"]["driven"], p["mppi"]["events"],
                        p["mppi"]["driven"], fmt(p.get("ra_cpl", float("nan")), 4), fmt(p.get("mppi_cpl", float("nan")), 4),
                        fmt(p["coll_ratio"], 4), p["outcome"], fmt(p["lap_ratio"], 4), p["ra"]["failed"], p["mppi"]["failed"]])
    print(f"wrote {prefix}.md, {prefix}.csv")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("note: no matplotlib: no figures")
        return 0
    figure(ps_by, prefix + ".png")
    tracks_figure(a.dir, ps_by[0][1], prefix + "_tracks.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
