#!/usr/bin/env python3
"""Position traces of episodes: the pedestrian-pedestrian scenarios (MODEL 4)
and robot evaluations (MODEL 7).

usage: plot_scenarios.py DIR   reads DIR/traces.csv (from `salsa simulate` or
`salsa evaluate`) and writes DIR/figures/<scenario>.png and .svg (for a robot
evaluation: <robot>.png): every episode's two paths, lateral position against
position along the sidewalk (both axes to scale), coloured until the agents
pass each other and grey after, with the sidewalk edges drawn.
Run it with the interpreter scripts/find_python.sh prints.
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
    sys.exit(f"plot_scenarios: {e}; run with the Python that scripts/find_python.sh prints")

WIDTH, LENGTH = 2.5, 15.0
COLOURS = {0: "#1f77b4", 1: "#d62728"}  # agent 0 walks +y, agent 1 walks -y


def read_traces(path):
    """{(robot, scenario): {episode: {agent: array of (step, x, y)}}}"""
    rows = defaultdict(lambda: defaultdict(lambda: defaultdict(list)))
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows[(r["robot"], r["scenario"])][int(r["episode"])][int(r["agent"])].append(
                (int(r["step"]), float(r["x"]), float(r["y"])))
    out = {}
    for sc, eps in rows.items():
        out[sc] = {}
        for ep, agents in eps.items():
            out[sc][ep] = {a: np.array(sorted(v)) for a, v in agents.items()}
    return out


def passing_step(agents):
    """First step at which y0 > y1, or None."""
    if 0 not in agents or 1 not in agents:
        return None
    a, b = agents[0], agents[1]
    n = min(len(a), len(b))
    passed = np.nonzero(a[:n, 2] > b[:n, 2])[0]
    return int(a[passed[0], 0]) if len(passed) else None


def plot_scenario(robot, name, episodes, out_dir):
    fig, ax = plt.subplots(figsize=(10, 2.6))
    for agents in episodes.values():
        k = passing_step(agents)
        for agent, tr in agents.items():
            steps, x, y = tr[:, 0], tr[:, 1], tr[:, 2]
            before = steps <= k if k is not None else np.ones_like(steps, dtype=bool)
            ax.plot(y[before], x[before], color=COLOURS[agent], lw=0.6, alpha=0.5)
            if k is not None:
                ax.plot(y[steps >= k], x[steps >= k], color="0.7", lw=0.5, alpha=0.5)
    for edge in (-WIDTH / 2, WIDTH / 2):
        ax.axhline(edge, color="k", lw=1.5)
    ax.plot([], [], color=COLOURS[0], label="pedestrian 0 (walks +y)")
    other = "pedestrian 1" if robot == "cei" else f"robot: {robot}"
    ax.plot([], [], color=COLOURS[1], label=f"{other} (walks -y)")
    ax.plot([], [], color="0.7", label="after passing")
    ax.set_xlim(0, LENGTH)
    ax.set_ylim(-WIDTH / 2 - 0.1, WIDTH / 2 + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("position along the sidewalk y [m]")
    ax.set_ylabel("lateral x [m]")
    title = name if robot == "cei" else f"{robot} vs the CEI pedestrian"
    ax.set_title(f"{title}: {len(episodes)} episodes")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.35), ncol=3, fontsize=8, frameon=False)
    fig.tight_layout()
    stem = name if robot == "cei" else robot
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out_dir, f"{stem}.{ext}"), dpi=150, bbox_inches="tight")
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    src = os.path.join(sys.argv[1], "traces.csv")
    if not os.path.exists(src):
        sys.exit(f"plot_scenarios: {src} not found; run `salsa simulate --out {sys.argv[1]}` first")
    out_dir = os.path.join(sys.argv[1], "figures")
    os.makedirs(out_dir, exist_ok=True)
    for (robot, name), episodes in read_traces(src).items():
        plot_scenario(robot, name, episodes, out_dir)
        print(f"wrote {out_dir}/{name if robot == 'cei' else robot}.png")


if __name__ == "__main__":
    main()
