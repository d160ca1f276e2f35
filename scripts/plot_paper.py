#!/usr/bin/env python3
"""The three figures of the paper's evaluation (MODEL 7), from `salsa reproduce`.

usage: plot_paper.py DIR

Reads DIR/stats.json (from `salsa stats` or `salsa reproduce`: the robots, their
episodes.csv and the test results) and the traces.csv next to each episodes.csv,
and writes DIR/figures/{traces,risk,effort}.{png,svg}:
  traces  position traces per robot (one panel each): the CEI pedestrian and the
          robot, coloured until they pass, grey after;
  risk    the CEI pedestrian's normalised max risk per robot: every episode a dot
          (with jitter), the interquartile range dashed, the median solid, the
          threshold at 1.0; Kruskal-Wallis H and p in the caption;
  effort  the CEI pedestrian's cumulative steering and sidestepping input per
          robot, in the same style.
A robot has the same colour in every figure. Run it with the interpreter that
scripts/find_python.sh prints.
"""
import csv
import json
import os
import sys
from collections import defaultdict

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as e:  # the interpreter without Debian's packages
    sys.exit(f"plot_paper: {e}; run with the Python that scripts/find_python.sh prints")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_scenarios import LENGTH, WIDTH, passing_step  # noqa: E402  (the same sidewalk and passing rule)
ROBOT_COLOURS = {"social-forces": "#d62728", "basic": "#1f77b4", "risk-averse": "#2ca02c"}
FALLBACK_COLOURS = ["#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22"]
PEDESTRIAN_COLOUR = "#9467bd"      # the CEI pedestrian (agent 0)
AFTER_PASS_COLOUR = "0.72"


def colour_of(label, index):
    return ROBOT_COLOURS.get(label, FALLBACK_COLOURS[index % len(FALLBACK_COLOURS)])


def read_episode_column(path, column):
    values = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if column not in (reader.fieldnames or []):
            sys.exit(f"plot_paper: {path}: no column '{column}'")
        for line, row in enumerate(reader, start=2):
            if row[column] == "":
                continue
            try:
                values.append(float(row[column]))
            except ValueError:
                sys.exit(f"plot_paper: {path}:{line}: column '{column}': '{row[column]}' is not a number")
    return np.array(values)


def read_traces(path):
    """{episode: {agent: array of (step, x, y)}} of one evaluation."""
    rows = defaultdict(lambda: defaultdict(list))
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows[int(r["episode"])][int(r["agent"])].append((int(r["step"]), float(r["x"]), float(r["y"])))
    return {ep: {a: np.array(sorted(v)) for a, v in agents.items()} for ep, agents in rows.items()}


def kw_caption(metric):
    kw = metric["kruskal_wallis"]
    if not kw["defined"]:
        return f"Kruskal-Wallis undefined: {kw['message']}"
    p = kw["p"]
    p_text = "< 1e-300" if p == 0 else f"= {p:.3g}"
    pairs = ", ".join(
        f"{d['a']} vs {d['b']} p {'< 1e-300' if d['p_bonferroni'] == 0 else '= %.3g' % d['p_bonferroni']}"
        for d in metric["dunn"]["pairs"])
    return f"Kruskal-Wallis H({kw['df']}) = {kw['H']:.2f}, p {p_text}; Dunn (Bonferroni): {pairs}"


def wrap(text, width=95):
    words, lines, line = text.split(), [], ""
    for w in words:
        if len(line) + len(w) + 1 > width:
            lines.append(line)
            line = w
        else:
            line = f"{line} {w}".strip()
    lines.append(line)
    return "\n".join(lines)


def save(fig, out_dir, stem):
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out_dir, f"{stem}.{ext}"), dpi=150, bbox_inches="tight")
    plt.close(fig)
    print(f"wrote {out_dir}/{stem}.png and .svg")


def plot_traces(robots, out_dir):
    fig, axes = plt.subplots(len(robots), 1, figsize=(10, 1.7 * len(robots) + 0.5), sharex=True, squeeze=False)
    for ax, (index, robot) in zip(axes[:, 0], enumerate(robots)):
        traces_path = os.path.join(os.path.dirname(robot["source"]), "traces.csv")
        if not os.path.exists(traces_path):
            sys.exit(f"plot_paper: {traces_path} not found; evaluate without --no-traces")
        episodes = read_traces(traces_path)
        colours = {0: PEDESTRIAN_COLOUR, 1: colour_of(robot["label"], index)}
        for agents in episodes.values():
            k = passing_step(agents)
            for agent, tr in agents.items():
                steps, x, y = tr[:, 0], tr[:, 1], tr[:, 2]
                before = steps <= k if k is not None else np.ones_like(steps, dtype=bool)
                ax.plot(y[before], x[before], color=colours[agent], lw=0.6, alpha=0.45)
                if k is not None:
                    ax.plot(y[steps >= k], x[steps >= k], color=AFTER_PASS_COLOUR, lw=0.5, alpha=0.45)
        for edge in (-WIDTH / 2, WIDTH / 2):
            ax.axhline(edge, color="k", lw=1.5)
        ax.plot([], [], color=PEDESTRIAN_COLOUR, label="CEI pedestrian (walks +y)")
        ax.plot([], [], color=colours[1], label=f"robot: {robot['label']} (walks -y)")
        ax.plot([], [], color=AFTER_PASS_COLOUR, label="after passing")
        ax.set_xlim(0, LENGTH)
        ax.set_ylim(-WIDTH / 2 - 0.1, WIDTH / 2 + 0.1)
        ax.set_aspect("equal")
        ax.set_ylabel("lateral x [m]")
        ax.set_title(f"{robot['label']}: {len(episodes)} episodes", fontsize=10)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    axes[-1, 0].set_xlabel("position along the sidewalk y [m]")
    fig.tight_layout()
    save(fig, out_dir, "traces")


def dot_panel(ax, robots, values, metric, ylabel, rng, threshold=None):
    for index, (robot, v) in enumerate(zip(robots, values)):
        colour = colour_of(robot["label"], index)
        jitter = rng.uniform(-0.18, 0.18, size=len(v))
        ax.scatter(index + jitter, v, s=9, color=colour, alpha=0.55, edgecolors="none")
        if len(v):
            q25, q50, q75 = np.percentile(v, [25, 50, 75])  # numpy's linear rule, as salsa stats
            ax.hlines([q25, q75], index - 0.3, index + 0.3, colors="k", linestyles="dashed", lw=1.2)
            ax.hlines(q50, index - 0.3, index + 0.3, colors="k", lw=1.8)
    if threshold is not None:
        ax.axhline(threshold, color="0.3", lw=1.0, ls=":")
    ax.set_xticks(range(len(robots)))
    ax.set_xticklabels([r["label"] for r in robots])
    ax.set_xlabel("robot")
    ax.set_ylabel(ylabel)
    ax.set_xlim(-0.6, len(robots) - 0.4)
    legend = [plt.Line2D([], [], color="k", lw=1.8, label="median"),
              plt.Line2D([], [], color="k", lw=1.2, ls="dashed", label="interquartile range")]
    if threshold is not None:
        legend.append(plt.Line2D([], [], color="0.3", lw=1.0, ls=":", label="CEI threshold (1.0)"))
    ax.legend(handles=legend, fontsize=8, loc="best")
    ax.set_title(wrap(kw_caption(metric), 70), fontsize=8)


def metric_of(stats, column):
    for m in stats["metrics"]:
        if m["column"] == column:
            return m
    sys.exit(f"plot_paper: stats.json has no metric '{column}'; rerun salsa stats")


def plot_risk(stats, robots, out_dir, rng):
    values = [read_episode_column(r["source"], "max_norm_risk_0") for r in robots]
    fig, ax = plt.subplots(figsize=(6.5, 4.6))
    dot_panel(ax, robots, values, metric_of(stats, "max_norm_risk_0"),
              "normalised max risk max_t risk / theta [-]", rng, threshold=1.0)
    fig.tight_layout()
    save(fig, out_dir, "risk")


def plot_effort(stats, robots, out_dir, rng):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    for ax, column, label in ((axes[0], "steer_input_0", "CEI steering input sum |u_omega| dt [s]"),
                              (axes[1], "sidestep_input_0", "CEI sidestepping input sum |u_lat| dt [s]")):
        values = [read_episode_column(r["source"], column) for r in robots]
        dot_panel(ax, robots, values, metric_of(stats, column), label, rng)
    fig.tight_layout()
    save(fig, out_dir, "effort")


def main():
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        sys.exit(__doc__)
    stats_path = os.path.join(sys.argv[1], "stats.json")
    if not os.path.exists(stats_path):
        sys.exit(f"plot_paper: {stats_path} not found; run `salsa stats DIR... --out {sys.argv[1]}` first")
    with open(stats_path) as f:
        stats = json.load(f)
    robots = stats["robots"]
    for r in robots:
        if not os.path.exists(r["source"]):  # a relative path from another working folder
            beside = os.path.join(sys.argv[1], os.path.basename(os.path.dirname(r["source"])), "episodes.csv")
            if not os.path.exists(beside):
                sys.exit(f"plot_paper: {r['source']} (robot {r['label']}, from {stats_path}) not found")
            r["source"] = beside
    out_dir = os.path.join(sys.argv[1], "figures")
    os.makedirs(out_dir, exist_ok=True)
    rng = np.random.default_rng(1)  # the jitter: the same figure on every run
    plot_traces(robots, out_dir)
    plot_risk(stats, robots, out_dir, rng)
    plot_effort(stats, robots, out_dir, rng)


if __name__ == "__main__":
    main()
