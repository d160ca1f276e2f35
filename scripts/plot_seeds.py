#!/usr/bin/env python3
"""Per-seed medians of `salsa reproduce --seeds N` (issue: claims over seeds).

usage: plot_seeds.py DIR

Reads DIR/seeds.csv (one row per seed and robot: max_norm_risk_median,
cei_effort_median) and writes DIR/figures/seeds.{png,svg}: two panels, the
normalised max risk and the CEI effort, the robots on the x axis, one grey
line per seed through its three medians and each robot's median of the
per-seed medians as a bar. Run it with the interpreter that
scripts/find_python.sh prints.
"""
import csv
import os
import sys
from collections import defaultdict

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as e:  # the interpreter without Debian's packages
    sys.exit(f"plot_seeds: {e}; run with the Python that scripts/find_python.sh prints")

ROBOT_COLOURS = {"social-forces": "#d62728", "basic": "#1f77b4", "risk-averse": "#2ca02c"}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip().splitlines()[2])
    out = sys.argv[1]
    path = os.path.join(out, "seeds.csv")
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"plot_seeds: cannot read {path}: {e.strerror}")
    if not rows:
        sys.exit(f"plot_seeds: {path} has no row")
    robots = list(dict.fromkeys(r["robot"] for r in rows))
    by_seed = defaultdict(dict)
    for r in rows:
        by_seed[r["seed"]][r["robot"]] = r
    panels = [("max_norm_risk_median", "normalised max risk (median per seed)", 1.0),
              ("cei_effort_median", "CEI steering + sidestepping input [s] (median per seed)", None)]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    x = np.arange(len(robots))
    for ax, (column, title, line) in zip(axes, panels):
        for seed, of_robot in by_seed.items():
            y = [float(of_robot[r][column]) if of_robot.get(r, {}).get(column) else np.nan for r in robots]
            ax.plot(x, y, color="0.6", lw=0.8, marker="o", ms=3, zorder=1)
        for i, r in enumerate(robots):
            values = [float(s[r][column]) for s in by_seed.values() if r in s and s[r][column]]
            if values:
                ax.bar(i, np.median(values), width=0.5, color=ROBOT_COLOURS.get(r, "#ff7f0e"), alpha=0.35,
                       zorder=0)
        if line is not None:
            ax.axhline(line, color="k", ls=":", lw=0.8)
        ax.set_xticks(x, robots)
        ax.set_title(title, fontsize=10)
    fig.suptitle(f"{len(by_seed)} training seeds: one line per seed, bars at the median over seeds")
    fig.tight_layout()
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, "figures", f"seeds.{ext}"), dpi=120)


if __name__ == "__main__":
    main()
