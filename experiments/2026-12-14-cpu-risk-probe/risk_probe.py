#!/usr/bin/env python3
"""Summarise risk_probe.sh's CSVs: per state, how the weights of CVaR alpha 0.5 and 0.9
(probes 1 and 2) relate to each sample's collision probability p (probe 3, the chance metric),
all on the same samples and rollouts.

  p of samples      the spread of p over the M samples (min, median)
  E_w[p]            sum_m w_m p_m: the collision probability of the samples the weights pick
  p(best)           p of the sample with the largest weight
  rank corr         Spearman correlation of rho_alpha with p over the samples
  ESS               effective sample size 1 / sum w^2
"""
import csv
import os
import re
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from rank_stats import spearman  # noqa: E402


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def main(files):
    print(f"{'state':>5} {'p min':>6} {'p med':>6} | {'E_w[p] a0.5':>11} {'a0.9':>6} | "
          f"{'p(best) a0.5':>12} {'a0.9':>6} | {'rank corr(rho, p) a0.5':>22} {'a0.9':>6} | "
          f"{'ESS a0.5':>8} {'a0.9':>6}")
    totals = {0.5: [], 0.9: []}
    # stateI.csv: in the order of I (the line of the states file), whatever order they came in
    def number(f):
        m = re.search(r"(\d+)\.csv$", f)
        return int(m.group(1)) if m else 0
    for f in sorted(files, key=number):
        i = number(f)
        rows = list(csv.DictReader(open(f)))
        col = lambda k: [float(r[k]) for r in rows]
        p = col("risk_p3")
        out = {}
        for a, k in ((0.5, "1"), (0.9, "2")):
            w, rho = col("weight_p" + k), col("risk_p" + k)
            best = max(range(len(w)), key=lambda m: w[m])
            out[a] = (dot(w, p), p[best], spearman(rho, p), 1.0 / dot(w, w))
            totals[a].append(out[a][0])
        print(f"{i:>5} {min(p):>6.3f} {statistics.median(p):>6.3f} | {out[0.5][0]:>11.3f} {out[0.9][0]:>6.3f} | "
              f"{out[0.5][1]:>12.3f} {out[0.9][1]:>6.3f} | {out[0.5][2]:>22.3f} {out[0.9][2]:>6.3f} | "
              f"{out[0.5][3]:>8.1f} {out[0.9][3]:>6.1f}")
    a5, a9 = totals[0.5], totals[0.9]
    print(f"E_w[p]: mean over states {statistics.fmean(a5):.3f} (alpha 0.5) vs {statistics.fmean(a9):.3f} "
          f"(alpha 0.9); alpha 0.9 picks riskier samples at {sum(y > x for x, y in zip(a5, a9))} of "
          f"{len(a5)} states")


if __name__ == "__main__":
    main(sys.argv[1:])
