"""One state on the paper's track, the same samples, every shipped risk metric: which samples
each penalises and the control each returns, as one figure.

Each panel colours the samples' nominal trajectories by the penalty the metric gives them,
A rho_m [rho_m > C_u] (the paper's (16)); the last panel has the steering each metric
returns. With this config's risk cost (boundary + obstacle indicator) the boundary term alone
keeps rho above C_u = 0.5 for most samples of the cost-valued metrics, so what differs is how
much each sample pays, not whether.

The state is where the car is after --time seconds of a closed-loop run of
configs/ra_mppi_race.toml (RA-MPPI, CVaR). The base controller iterates at that state; its
last iteration (mean sequence V, iteration number i) is then repeated by one controller per
risk metric with restart(V, i): the same M sampled control sequences and the same N
disturbed rollouts each (the S_m agree bit for bit), only rho_m, the penalty and so the
weights and the control differ (what `ramppi bench --probe` does).

    PYTHONPATH=build/python python3 examples/python/compare_risk_metrics.py --out out/risk_metrics.png

(about a minute on 2 cores at the config's M = 256, N = 8).
"""

import argparse
import sys
from pathlib import Path

import numpy as np

import ramppi

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "configs" / "ra_mppi_race.toml"

# Each shipped metric with its parameters and its bound C_u, in the metric's own units (a
# cost for all but chance, whose rho is a probability); A = 10 for all.
METRICS = {
    "mean": {"bound": 0.5},
    "var": {"alpha": 0.5, "bound": 0.5},
    "cvar": {"alpha": 0.5, "bound": 0.5},
    "worst_case": {"bound": 0.5},
    "entropic": {"theta": 1.0, "bound": 0.5},
    "mean_variance": {"kappa": 1.0, "bound": 0.5},
    "chance": {"threshold": 0.5, "bound": 0.2},
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--time", type=float, default=3.5, help="seconds of closed loop before the state")
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--rollouts", type=int, default=8)
    ap.add_argument("--warmup", type=int, default=10, help="iterations at the state before the comparison")
    ap.add_argument("--out", default="risk_metrics.png")
    a = ap.parse_args()
    size = {"controller.samples": a.samples, "controller.rollouts": a.rollouts}

    # The state: the plant after --time s of the base controller in closed loop.
    _, log = ramppi.run(CONFIG, overrides=size, duration_s=a.time, progress=False)
    base = ramppi.Controller.from_file(CONFIG, overrides=size)
    x = log[base.state_names].to_numpy(dtype=np.float64)[-1]
    for _ in range(a.warmup):
        base.compute(x)
    V, it = base.mean_sequence, base.iteration

    results = {}
    for name, params in METRICS.items():
        risk = {"plugin": name, "penalty": 10.0, "variance_scale": 1.0, **params}
        c = ramppi.Controller.from_file(CONFIG, overrides={**size, "controller.risk": risk})
        c.restart(V, it)
        u = c.compute(x)
        d = c.diagnostics(controls=True, trajectories=True)
        results[name] = (u, d, params["bound"])
    S0 = results["cvar"][1].S
    for name, (u, d, bound) in results.items():
        assert np.array_equal(d.S, S0), f"{name}: not the same samples"
        print(f"{name:>13}: {d.penalised:3d} of {len(d.S)} penalised (rho > {bound}), rho median "
              f"{np.median(d.rho):.3g} max {d.rho.max():.3g}, effective samples "
              f"{1 / np.sum(d.weights.astype(np.float64) ** 2):6.1f}, u = ({u[0]:.3f}, {u[1]:+.3f})")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    world = base.world()
    fig, axes = plt.subplots(2, 4, figsize=(18, 8.5))
    span = 1.2
    for ax, (name, (u, d, bound)) in zip(axes.flat, results.items()):
        t = world["track"]
        for side in ("left", "right"):
            p = np.array(t[side]).reshape(-1, 2)
            ax.plot(p[:, 0], p[:, 1], color="0.3", lw=1)
        for ox, oy, r in world["obstacles"]:
            ax.add_patch(plt.Circle((ox, oy), r, color="tab:orange", alpha=0.6))
        # The penalty each sample pays, A rho_m [rho_m > C_u] = S~_m - S_m: grey where none,
        # else from yellow (least) to red (most) within this metric.
        pen = d.S_tilde - d.S
        tr = d.trajectories[:, :, :2]
        free = pen <= 0
        ax.add_collection(LineCollection(tr[free], colors="0.6", lw=0.5, alpha=0.4))
        if (~free).any():
            order = np.argsort(pen[~free])
            lc = LineCollection(tr[~free][order], cmap="YlOrRd", lw=0.6, alpha=0.6)
            lc.set_array(pen[~free][order])
            ax.add_collection(lc)
        ax.plot(d.mean_trajectory[:, 0], d.mean_trajectory[:, 1], color="k", lw=2)
        ax.plot(x[0], x[1], "ko", ms=5)
        ax.set_xlim(x[0] - span, x[0] + span)
        ax.set_ylim(x[1] - span, x[1] + span)
        ax.set_aspect("equal")
        ax.set_title(f"{name}: {d.penalised}/{len(d.S)} penalised\nu = ({u[0]:.3f}, {u[1]:+.3f})", fontsize=10)
        ax.set_xticks([])
        ax.set_yticks([])
    ax = axes.flat[-1]
    for n, (u, d, bound) in results.items():
        ax.plot(u[0], u[1], "o", ms=7)
        ax.annotate(n, (u[0], u[1]), textcoords="offset points", xytext=(6, 3), fontsize=9)
    ax.set_xlabel("throttle u_0")
    ax.set_ylabel("steering u_1 (rad)")
    ax.set_title("the control each metric returns")
    ax.grid(alpha=0.3)
    fig.suptitle(f"The same {len(S0)} samples x {a.rollouts} rollouts at t = {a.time} s on the paper's "
                 f"track: each sample's penalty A rho_m [rho_m > C_u] (grey: none; yellow to red: "
                 f"least to most, per metric), black: the new mean sequence", fontsize=12)
    fig.tight_layout()
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
