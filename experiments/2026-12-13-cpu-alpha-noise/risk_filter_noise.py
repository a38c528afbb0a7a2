"""Compare `ramppi bench --samples-csv` files of the same samples with N and 10 N rollouts
(risk_filter_noise.sh): how well rho is estimated, and how much its error moves the
weights. Usage: risk_filter_noise.py DIR N"""
import csv
import glob
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from rank_stats import spearman  # noqa: E402


def load(path):
    rows = list(csv.DictReader(open(path)))
    return ([float(r["cost"]) for r in rows], [float(r["risk"]) for r in rows],
            [float(r["weight"]) for r in rows])


def main(folder, n):
    big = 10 * int(n)
    print(f"state alpha | rank corr rho (N {n} vs {big}) | rms error of rho, % of mean | "
          f"weights TV distance | ESS N {n} | ESS N {big}")
    for small in sorted(glob.glob(os.path.join(folder, f"*_n{n}.csv"))):
        S1, r1, w1 = load(small)
        S2, r2, w2 = load(small.replace(f"_n{n}.csv", f"_n{big}.csv"))
        if max(abs(a - b) for a, b in zip(S1, S2)) > 1e-4 * max(1.0, max(map(abs, S1))):
            sys.exit(f"{small}: S differs between N = {n} and {big}: not the same samples")
        mean = sum(r2) / len(r2)
        rms = math.sqrt(sum((a - b) ** 2 for a, b in zip(r1, r2)) / len(r1))
        tv = 0.5 * sum(abs(a - b) for a, b in zip(w1, w2))
        ess = lambda w: 1.0 / sum(x * x for x in w)
        name = os.path.basename(small)[: -len(f"_n{n}.csv")].replace("_", " ")
        print(f"{name} | {spearman(r1, r2):.4f} | {100 * rms / mean:.2f} % (rms {rms:.3g}, "
              f"mean {mean:.3g}) | {tv:.3f} | {ess(w1):.2f} | {ess(w2):.2f}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
