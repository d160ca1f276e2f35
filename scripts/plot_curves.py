#!/usr/bin/env python3
"""Learning curves of `salsa train` runs.

usage: plot_curves.py OUT.png LABEL=DIR [LABEL=DIR ...]
reads DIR/curve.csv of each run and draws the mean return and the success
rate of every update's batch against training episodes (raw, and a moving
average over 10 updates), with the curriculum stages shaded. Also writes OUT.svg.
Run it with the interpreter scripts/find_python.sh prints.
"""
import csv
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as e:
    sys.exit(f"plot_curves: {e}; run with the Python that scripts/find_python.sh prints")


def read_curve(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_curves: {path} has no rows")
    col = lambda name: np.array([float(r[name]) for r in rows])
    return col("episodes"), col("mean_return"), col("success_rate"), [r["stage"] for r in rows]


def smooth(y, n=10):
    if len(y) < n:
        return y
    c = np.convolve(y, np.ones(n) / n, mode="valid")
    return np.concatenate([np.full(n - 1, np.nan), c])


def main():
    if len(sys.argv) < 3 or any("=" not in a for a in sys.argv[2:]):
        sys.exit(__doc__)
    out = sys.argv[1]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for i, spec in enumerate(sys.argv[2:]):
        label, d = spec.split("=", 1)
        path = os.path.join(d, "curve.csv")
        if not os.path.exists(path):
            sys.exit(f"plot_curves: {path} not found")
        ep, ret, succ, stages = read_curve(path)
        colour = f"C{i}"
        for ax, y in ((axes[0], ret), (axes[1], succ)):
            ax.plot(ep, y, color=colour, alpha=0.25, lw=0.6)
            ax.plot(ep, smooth(y), color=colour, lw=1.6, label=label)
        if i == 0:  # shade the curriculum stages of the first run
            for stage, shade in (("none", "0.92"), ("stationary", "0.85")):
                xs = [e for e, s in zip(ep, stages) if s == stage]
                if xs:
                    for ax in axes:
                        ax.axvspan(min(xs) - 20, max(xs), color=shade, zorder=0)
                    axes[0].text(np.mean(xs), 0.02, stage, transform=axes[0].get_xaxis_transform(),
                                 ha="center", fontsize=8)
    axes[0].set_ylabel("mean return of the batch [-]")
    axes[1].set_ylabel("success rate of the batch [-]")
    axes[1].set_xlabel("training episodes")
    axes[1].set_ylim(-0.05, 1.05)
    axes[0].legend(loc="lower right")
    axes[0].set_title("REINFORCE learning curves (thin: per update, thick: 10-update mean)")
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    fig.savefig(os.path.splitext(out)[0] + ".svg")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
