#!/usr/bin/env python3
"""Two runs' scored laps over one window of the track, with their obstacle entries marked:
how two settings pass the same obstacles (experiments/2026-12-14-h100-alpha-reversal).

  experiments/2026-12-14-h100-alpha-reversal/plot_passes.py RUN_A LABEL_A RUN_B LABEL_B OUT.png X0 X1 Y0 Y1

RUN_* are run folders (a study's points/<id>/: log.csv, world.json, config.toml).
"""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from plot import draw_world, plt  # noqa: E402
from run_logs import log_steps  # noqa: E402


def laps_and_entries(run):
    """Per scored lap, its (xs, ys); and the positions where the car entered an obstacle."""
    laps, entries = {}, []
    for s in log_steps(run):
        if s.scored:
            xs, ys = laps.setdefault(s.lap, ([], []))
            xs.append(s.x)
            ys.append(s.y)
            if s.entered:
                entries.append((s.x, s.y))
    return laps, entries


def main(argv):
    if len(argv) != 10:
        sys.stderr.write(__doc__)
        return 2
    run_a, label_a, run_b, label_b, out = argv[1:6]
    x0, x1, y0, y1 = map(float, argv[6:10])
    with open(os.path.join(run_a, "world.json")) as f:
        world = json.load(f)
    fig, axs = plt.subplots(1, 2, figsize=(11, 5.5), sharey=True)
    for ax, run, label, colour in ((axs[0], run_a, label_a, "tab:blue"), (axs[1], run_b, label_b, "tab:red")):
        draw_world(ax, world)
        laps, entries = laps_and_entries(run)
        for xs, ys in laps.values():
            ax.plot(xs, ys, color=colour, lw=0.4, alpha=0.25)
        if entries:
            ax.scatter([e[0] for e in entries], [e[1] for e in entries], s=14, marker="x",
                       color="black", zorder=4, label=f"obstacle entries ({len(entries)} logged)")
            ax.legend(loc="lower right", fontsize=8)
        for i, (ox, oy, r) in enumerate(world.get("obstacles", [])):
            if x0 <= ox <= x1 and y0 <= oy <= y1:
                ax.annotate(str(i), (ox, oy), color="white", ha="center", va="center", fontsize=8, zorder=5)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_title(f"{label}: {len(laps)} scored laps", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
