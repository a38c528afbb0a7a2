"""Rank statistics for the experiments' analysis scripts (risk_filter_noise.py, risk_probe.py), in
plain python (the device machine and some hosts have no numpy)."""
import math


def ranks(x):
    """Ranks from 0, ties sharing the mean of their positions."""
    order = sorted(range(len(x)), key=lambda i: x[i])
    r = [0.0] * len(x)
    i = 0
    while i < len(x):
        j = i
        while j + 1 < len(x) and x[order[j + 1]] == x[order[i]]:
            j += 1
        for k in order[i:j + 1]:
            r[k] = (i + j) / 2.0
        i = j + 1
    return r


def pearson(a, b):
    """Pearson correlation; nan where either side is constant."""
    n = len(a)
    ma, mb = sum(a) / n, sum(b) / n
    sa = math.sqrt(sum((x - ma) ** 2 for x in a))
    sb = math.sqrt(sum((y - mb) ** 2 for y in b))
    return sum((x - ma) * (y - mb) for x, y in zip(a, b)) / (sa * sb) if sa > 0 and sb > 0 else float("nan")


def spearman(a, b):
    """Spearman rank correlation."""
    return pearson(ranks(a), ranks(b))
