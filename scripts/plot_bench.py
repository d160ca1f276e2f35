#!/usr/bin/env python3
"""Learning curves of a salsa-bench comparison.

usage: plot_bench.py DIR [--window EPISODES]
reads DIR/curves.csv (columns trainer, seed, episodes, wall_s, mean_return,
success_rate, ...) and draws, per trainer (one colour each), the median across
seeds and the interquartile band of the mean return and of the success rate
against training episodes and against training wall seconds. Each seed's curve
is first smoothed by a moving average over the rows of the last EPISODES
training episodes (default: 1/50 of the longest run; 0: none), so that a
trainer with one row per candidate and one with a row per 20-episode batch are
smoothed alike, then interpolated onto a common grid up to the shortest seed's end. Writes
DIR/figures/learning_curves.svg and .png. When salsa-bench wrote them, it also
draws DIR/aggregate.csv's performance profiles (fraction of runs above each
success threshold and below each risk threshold, Wilson 95 % band) as
figures/performance_profiles.svg|png, and DIR/aggregate_curves.csv's IQM
curves with their bootstrap band against env steps and wall seconds as
figures/learning_curves_ci.svg|png. Run it with the interpreter
scripts/find_python.sh prints.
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
    sys.exit(f"plot_bench: {e}; run it with the Python that scripts/find_python.sh prints "
             "(Debian: apt-get install python3-matplotlib python3-numpy)")


def read_curves(path):
    """{trainer: {seed: {column: np.array}}}, trainers in file order."""
    if not os.path.exists(path):
        sys.exit(f"plot_bench: {path} not found; run salsa-bench first")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_bench: {path} has no rows")
    for col in ("trainer", "seed", "episodes", "wall_s", "mean_return", "success_rate"):
        if col not in rows[0]:
            sys.exit(f"plot_bench: {path} has no column '{col}'")
    runs = {}
    for r in rows:
        runs.setdefault(r["trainer"], {}).setdefault(r["seed"], []).append(r)
    out = {}
    for trainer, seeds in runs.items():
        out[trainer] = {}
        for seed, rs in seeds.items():
            num = lambda c: np.array([float(x[c]) if x[c] != "" else np.nan for x in rs])
            out[trainer][seed] = {c: num(c) for c in ("episodes", "wall_s", "mean_return", "success_rate")}
    return out


def smooth(episodes, y, window):
    """Mean of y over the rows whose episodes lie in (episodes_i - window, episodes_i]:
    the same smoothing in training episodes whatever a trainer's rows per episode."""
    if window <= 0 or len(y) < 2:
        return y
    c = np.cumsum(np.insert(y, 0, 0.0))
    hi = np.arange(len(y)) + 1
    lo = np.searchsorted(episodes, episodes - window, side="right")
    lo = np.minimum(lo, hi - 1)
    return (c[hi] - c[lo]) / (hi - lo)


def band(curves, xkey, ykey, window):
    """Common grid and the 25/50/75 % curves across seeds; None if no usable seed."""
    xs, ys = [], []
    for c in curves.values():
        ep, x, y = c["episodes"], c[xkey], c[ykey]
        ok = np.isfinite(ep) & np.isfinite(x) & np.isfinite(y)
        if ok.sum() >= 1:
            xs.append(x[ok])
            ys.append(smooth(ep[ok], y[ok], window))
    if not xs:
        return None
    end = min(x[-1] for x in xs)
    start = max(x[0] for x in xs)
    grid = np.array([end]) if end <= start else np.linspace(start, end, 200)
    stack = np.array([np.interp(grid, x, y) for x, y in zip(xs, ys)])
    q25, q50, q75 = np.percentile(stack, [25, 50, 75], axis=0)
    return grid, q25, q50, q75, len(xs)


def read_rows(path):
    """The rows of a CSV as dicts; None when the file is absent."""
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(text):
    return float(text) if text != "" else np.nan


def save(fig, d, stem):
    os.makedirs(os.path.join(d, "figures"), exist_ok=True)
    for ext in ("svg", "png"):
        out = os.path.join(d, "figures", f"{stem}.{ext}")
        fig.savefig(out, dpi=150)
        print(f"wrote {out}")


def plot_profiles(d):
    """figures/performance_profiles: fraction of runs above each success / below each risk threshold."""
    rows = read_rows(os.path.join(d, "aggregate.csv"))
    if not rows:
        return
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    panels = [(0, "success_rate", "profile_above", "evaluation success rate threshold tau",
               "fraction of runs with success > tau"),
              (1, "max_norm_risk", "profile_below", "normalised max risk threshold tau",
               "fraction of runs with risk < tau")]
    trainers = list(dict.fromkeys(r["trainer"] for r in rows))
    for i, trainer in enumerate(trainers):
        for a, metric, stat, xlabel, ylabel in panels:
            pts = [r for r in rows if r["trainer"] == trainer and r["metric"] == metric and r["statistic"] == stat]
            if not pts:
                continue
            x = np.array([num(r["threshold"]) for r in pts])
            y, lo, hi = (np.array([num(r[c]) for r in pts]) for c in ("estimate", "lower", "upper"))
            ax = axes[a]
            ax.fill_between(x, lo, hi, color=f"C{i % 10}", alpha=0.08, lw=0, step="post")
            ax.step(x, y, where="post", color=f"C{i % 10}", lw=1.6,
                    label=f"{trainer} ({pts[0]['runs']} runs)" if a == 0 else None)
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.set_ylim(-0.02, 1.02)
    axes[0].legend(loc="best", fontsize=8)
    fig.suptitle("salsa-bench performance profiles (Wilson 95 % band)")
    fig.tight_layout()
    save(fig, d, "performance_profiles")


def plot_curve_bands(d):
    """figures/learning_curves_ci: IQM across seeds and its bootstrap band, vs env steps and wall seconds."""
    rows = read_rows(os.path.join(d, "aggregate_curves.csv"))
    if not rows:
        return
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharey="row")
    cells = {("env_steps", "mean_return"): (0, 0), ("wall_s", "mean_return"): (0, 1),
             ("env_steps", "success_rate"): (1, 0), ("wall_s", "success_rate"): (1, 1)}
    trainers = list(dict.fromkeys(r["trainer"] for r in rows))
    for i, trainer in enumerate(trainers):
        for (axis, metric), (r, c) in cells.items():
            pts = [x for x in rows if x["trainer"] == trainer and x["axis"] == axis and x["metric"] == metric]
            if not pts:
                continue
            x = np.array([num(p["x"]) for p in pts])
            y, lo, hi = (np.array([num(p[k]) for p in pts]) for k in ("iqm", "lower", "upper"))
            ax = axes[r][c]
            ax.fill_between(x, lo, hi, color=f"C{i % 10}", alpha=0.2, lw=0)
            ax.plot(x, y, color=f"C{i % 10}", lw=1.6, label=trainer if (r, c) == (0, 0) else None)
    axes[0][0].set_ylabel("mean return per batch / generation [-]")
    axes[1][0].set_ylabel("success rate per batch / generation [-]")
    axes[1][0].set_xlabel("environment steps")
    axes[1][1].set_xlabel("training wall time [s]")
    axes[1][0].set_ylim(-0.05, 1.05)
    axes[0][0].legend(loc="best", fontsize=8)
    fig.suptitle("salsa-bench learning curves: IQM across seeds and its 95 % bootstrap band")
    fig.tight_layout()
    save(fig, d, "learning_curves_ci")


def main():
    args = sys.argv[1:]
    window = None
    if "--window" in args:
        i = args.index("--window")
        try:
            window = float(args[i + 1])
        except (IndexError, ValueError):
            sys.exit("plot_bench: --window needs a number of training episodes")
        del args[i:i + 2]
    if len(args) != 1 or args[0] in ("-h", "--help"):
        sys.exit(__doc__)
    d = args[0]
    runs = read_curves(os.path.join(d, "curves.csv"))
    if window is None:
        last = max(np.nanmax(c["episodes"]) for seeds in runs.values() for c in seeds.values())
        window = last / 50.0
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharey="row")
    panels = [(0, 0, "episodes", "mean_return"), (0, 1, "wall_s", "mean_return"),
              (1, 0, "episodes", "success_rate"), (1, 1, "wall_s", "success_rate")]
    medians = []      # every median return drawn, for the axis range
    lowest = {}       # trainer -> its lowest median return
    for i, (trainer, curves) in enumerate(runs.items()):
        colour = f"C{i % 10}"
        for r, c, xkey, ykey in panels:
            b = band(curves, xkey, ykey, window)
            if b is None:
                continue
            grid, q25, q50, q75, seeds = b
            if ykey == "mean_return":
                medians.extend(v for v in q50 if np.isfinite(v))
                lowest[trainer] = min(lowest.get(trainer, np.inf), np.nanmin(q50))
            ax = axes[r][c]
            ax.fill_between(grid, q25, q75, color=colour, alpha=0.2, lw=0)
            ax.plot(grid, q50, color=colour, lw=1.6,
                    label=f"{trainer} ({seeds} seed{'s' if seeds != 1 else ''})" if (r, c) == (0, 0) else None)
    axes[0][0].set_ylabel("mean return per batch / generation [-]")
    axes[1][0].set_ylabel("success rate per batch / generation [-]")
    axes[1][0].set_xlabel("training episodes")
    axes[1][1].set_xlabel("training wall time [s]")
    axes[1][0].set_ylim(-0.05, 1.05)
    if medians:
        # A global search's wild candidates can score -1e4 and flatten every other
        # curve: clip the return axis at the 2nd percentile of the medians and say who is cut.
        lo, hi = np.percentile(medians, 2), max(medians)
        span = max(hi - lo, 1.0)
        axes[0][0].set_ylim(lo - 0.1 * span, hi + 0.05 * span)
        cut = [f"{t} (down to {v:.3g})" for t, v in lowest.items() if v < lo - 0.1 * span]
        if cut:
            axes[0][1].text(0.99, 0.02, "axis clipped: " + ", ".join(cut), transform=axes[0][1].transAxes,
                            ha="right", va="bottom", fontsize=7)
    axes[0][0].legend(loc="best", fontsize=8)
    fig.suptitle(f"salsa-bench learning curves: median and interquartile band across seeds "
                 f"(moving average over {window:g} training episodes)")
    fig.tight_layout()
    save(fig, d, "learning_curves")
    plot_profiles(d)
    plot_curve_bands(d)


if __name__ == "__main__":
    main()
