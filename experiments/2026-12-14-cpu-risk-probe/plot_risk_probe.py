#!/usr/bin/env python3
"""Figure of risk_probe.sh outputs: per state, the safest sample's collision probability
(x) against how much riskier alpha 0.9's weights pick than alpha 0.5's, E_w[p] at 0.9 minus at
0.5 (y), one colour per output section ("## ..." headers of the text files; the legend shows a header
up to its first comma).

  experiments/2026-12-14-cpu-risk-probe/plot_risk_probe.py OUT.png RESULT.txt [RESULT.txt ...]
"""
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROW = re.compile(r"^\s*(\d+)\s+([\d.]+)\s+([\d.]+)\s+\|\s+([\d.]+)\s+([\d.]+)\s+\|")


def sections(files):
    """(title, [(p_min, dE)]) per '## ' section of the files, rows of risk_probe.py's table."""
    out = []
    for f in files:
        title = None
        for line in open(f):
            if line.startswith("## "):
                title = line[3:].strip()
                out.append((title, []))
                continue
            m = ROW.match(line)
            if m and out:
                p_min, e5, e9 = float(m.group(2)), float(m.group(4)), float(m.group(5))
                out[-1][1].append((p_min, e9 - e5))
    return [(t, pts) for t, pts in out if pts]


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for title, pts in sections(argv[2:]):
        short = title.split(",")[0]  # the header up to its first comma
        ax.scatter([p for p, _ in pts], [d for _, d in pts], label=f"{short} ({len(pts)})", s=28)
    ax.axhline(0.0, color="grey", lw=0.8)
    ax.set_xlabel("collision probability of the safest sample at the state")
    ax.set_ylabel("E_w[p], alpha 0.9 minus alpha 0.5")
    ax.set_title("What CVaR alpha 0.9 picks against 0.5, same samples (above 0: riskier)")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(argv[1], dpi=130)
    print(f"wrote {argv[1]}")


if __name__ == "__main__":
    main(sys.argv)
