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
DIR/figures/learning_curves.svg and .png. Run it with the interpreter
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
    os.makedirs(os.path.join(d, "figures"), exist_ok=True)
    for ext in ("svg", "png"):
        out = os.path.join(d, "figures", f"learning_curves.{ext}")
        fig.savefig(out, dpi=150)
        print(f"wrote {out}")


if __name__ == "__main__":
    main()
