#!/usr/bin/env python3
"""Tables of a training study over seeds (issue 12 items 2 and 5), as markdown.

usage: seed_study.py sweep RUNS_CSV [RUNS_CSV ...]
       seed_study.py reproduce SEEDS_CSV
       seed_study.py points SWEEP_OUT [EVAL_SUBDIR]
       seed_study.py draw EVAL_DIR [EVAL_DIR ...]
       seed_study.py pair A_DIR [A_DIR ...] -- B_DIR [B_DIR ...]

`points` reads a sweep's output folder itself (SWEEP_OUT/points/<point>/seed-<s>/eval/episodes.csv),
so that a sweep still running, or interrupted, is counted over the seeds it has evaluated.
EVAL_SUBDIR (default eval) reads another evaluation of each seed instead, such as the eval-best/
that `salsa evaluate --policy-choice best` wrote for the run's policy_best.bin.

A policy "holds" when it finishes at least 95 % of its MODEL 7 evaluation
episodes with no collision (issue 12's target). For each point of a sweep
(runs.csv of `salsa sweep`: one row per point and seed) or each agent of
`salsa reproduce --seeds` (seeds.csv: one row per seed and robot), the table
gives the seeds that hold, k/n, with the Wilson 95 % interval, and the median
over seeds of the success rate, the collision rate and the normalised max
risk. Standard library only: any python3 runs it.

`draw` separates the evaluation's luck from the training's: each EVAL_DIR holds
the episodes.csv of one policy on a large draw (scripts/large_draw.sh). From
its collision rate p_c and its other failure rate p_o it gives the chance that
the policy holds on a fresh draw of 200 episodes,
P(no collision) P(at most 10 other failures | no collision)
= (1 - p_c)^200 P(Binomial(200, p_o / (1 - p_c)) <= 10),
and for each group of policies (the folder name without its trailing -N) the
expected number that hold and the chance that at least 9 of 10 do (the
Poisson-binomial distribution of the count).

`pair` compares two settings trained on the same seeds, each folder a large
draw as for `draw`, matched by the seed that ends its name (-N): per seed the
collisions of A and of B, then the seeds where A has fewer, more, the same,
and the two-sided exact sign test over the seeds that differ.
"""
import csv
import glob
import math
import os
import statistics
import sys
from collections import OrderedDict

Z = 1.959963984540054


def wilson(k, n):
    p = k / n
    d = 1 + Z * Z / n
    c = (p + Z * Z / (2 * n)) / d
    h = Z * math.sqrt(p * (1 - p) / n + Z * Z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def row(label, held, success, collision, risk):
    n = len(held)
    lo, hi = wilson(sum(held), n)
    med = lambda v: f"{statistics.median(v):.3f}" if v else ""
    return (f"| {label} | {sum(held)}/{n} | [{100 * lo:.0f} %, {100 * hi:.0f} %] | {med(success)} | "
            f"{med(collision)} | {med(risk)} |")


HEADER = ("| {what} | seeds that hold | 95 % interval (Wilson) | median success | median collision rate | "
          "median normalised max risk |\n|---|---|---|---|---|---|")


def sweep(paths):
    print(HEADER.format(what="point"))
    for path in paths:
        groups = OrderedDict()
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                groups.setdefault(r["point"], []).append(r)
        for point, rows in groups.items():
            ok = lambda r: r["success_rate"] and float(r["success_rate"]) >= 0.95 and float(r["collision_rate"]) == 0
            print(row(point, [bool(ok(r)) for r in rows], [float(r["success_rate"]) for r in rows],
                      [float(r["collision_rate"]) for r in rows],
                      [float(r["max_norm_risk"]) for r in rows if r["max_norm_risk"]]))


def points(folder, sub="eval"):
    print(HEADER.format(what="point"))
    for point in sorted(glob.glob(os.path.join(folder, "points", "*"))):
        seeds = sorted(glob.glob(os.path.join(point, "seed-*", sub, "episodes.csv")),
                       key=lambda p: int(p.split(os.sep)[-3].split("-")[1]))
        fin, col, risk = [], [], []
        for path in seeds:
            with open(path, newline="") as f:
                rows = list(csv.DictReader(f))
            fin.append(sum(r["end_state"] == "finished" for r in rows) / len(rows))
            col.append(sum(r["end_state"] == "collision" for r in rows) / len(rows))
            risk.append(statistics.median(float(r["max_norm_risk_0"]) for r in rows))
        if seeds:
            print(row(os.path.basename(point), [f >= 0.95 and c == 0 for f, c in zip(fin, col)], fin, col, risk))


def reproduce(path):
    print(HEADER.format(what="agent"))
    groups = OrderedDict()
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            groups.setdefault(r["robot"], []).append(r)
    for robot, rows in groups.items():
        if robot == "social-forces":  # not trained: no seed to hold
            continue
        n = [int(r["episodes"]) for r in rows]
        fin = [int(r["finished"]) / e for r, e in zip(rows, n)]
        col = [int(r["collision"]) / e for r, e in zip(rows, n)]
        print(row(robot, [f >= 0.95 and c == 0 for f, c in zip(fin, col)], fin, col,
                  [float(r["max_norm_risk_median"]) for r in rows]))


EVAL_EPISODES = 200  # MODEL 7's evaluation
MAX_FAILURES = 10    # at most 5 % of them not finished


def binomial_cdf(k, n, p):
    return sum(math.comb(n, i) * p ** i * (1 - p) ** (n - i) for i in range(k + 1))


def hold_probability(p_collision, p_other, n=EVAL_EPISODES, max_failures=MAX_FAILURES):
    """P(a fresh draw of n episodes has no collision and at most max_failures other failures)."""
    if p_collision >= 1:
        return 0.0
    return (1 - p_collision) ** n * binomial_cdf(max_failures, n, min(1.0, p_other / (1 - p_collision)))


def at_least(k, probabilities):
    """P(at least k of independent events with these probabilities), the Poisson-binomial tail."""
    dist = [1.0]  # dist[j] = P(j events so far)
    for p in probabilities:
        dist = [(dist[j] if j < len(dist) else 0) * (1 - p) + (dist[j - 1] * p if j > 0 else 0)
                for j in range(len(dist) + 1)]
    return sum(dist[k:])


def end_counts(folder):
    """(collisions, other failures, episodes) of FOLDER/episodes.csv; ValueError when it has none."""
    with open(os.path.join(folder, "episodes.csv"), newline="") as f:
        states = [r["end_state"] for r in csv.DictReader(f)]
    if not states:
        raise ValueError(f"{folder}/episodes.csv has no episode")
    col = states.count("collision")
    return col, len(states) - states.count("finished") - col, len(states)


def draw(folders):
    groups, lines = OrderedDict(), []
    for folder in folders:  # read them all first: a bad folder prints no partial table
        col, other, n = end_counts(folder)
        p = hold_probability(col / n, other / n)
        lo, hi = wilson(col, n)
        name = os.path.basename(os.path.normpath(folder))
        lines.append(f"| {name} | {n} | {col} | {other} | {100 * col / n:.2f} % [{100 * lo:.2f}, {100 * hi:.2f}] | "
                     f"{p:.3f} |")
        stem, _, number = name.rpartition("-")
        groups.setdefault(stem if stem and number.isdigit() else name, []).append(p)
    print("| policy | episodes | collisions | other failures | collision rate (Wilson 95 %) | "
          f"P(holds on {EVAL_EPISODES}) |\n|---|---|---|---|---|---|")
    print("\n".join(lines) + "\n")
    for group, ps in groups.items():
        need = math.ceil(0.9 * len(ps))
        print(f"- {group}: expected {sum(ps):.2f} of {len(ps)} hold on a fresh {EVAL_EPISODES}-episode draw; "
              f"P(at least {need} of {len(ps)}) = {at_least(need, ps):.3f}")


def sign_test(fewer, more):
    """Two-sided exact sign test: P(a split at least this uneven | each side 1/2)."""
    n, k = fewer + more, min(fewer, more)
    if n == 0:
        return 1.0
    return min(1.0, 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n)


def by_seed(folders):
    out = OrderedDict()
    for folder in folders:
        number = os.path.basename(os.path.normpath(folder)).rpartition("-")[2]
        if not number.isdigit():
            raise ValueError(f"{folder}: the name does not end in -SEED")
        col, _, n = end_counts(folder)
        out[int(number)] = col, n
    return out


def pair(args):
    if "--" not in args:
        raise ValueError("pair: give A_DIR ... -- B_DIR ...")
    cut = args.index("--")
    a, b = by_seed(args[:cut]), by_seed(args[cut + 1:])
    if sorted(a) != sorted(b) or not a:
        raise ValueError(f"pair: the seeds differ: A has {sorted(a)}, B has {sorted(b)}")
    print("| seed | collisions A | collisions B |\n|---|---|---|")
    fewer = more = same = 0
    for seed in sorted(a):
        (ca, na), (cb, nb) = a[seed], b[seed]
        print(f"| {seed} | {ca} of {na} | {cb} of {nb} |")
        fewer += ca / na < cb / nb
        more += ca / na > cb / nb
        same += ca / na == cb / nb
    print(f"\nA has fewer collisions in {fewer} seeds, more in {more}, as many in {same}; "
          f"sign test over the {fewer + more} that differ: p = {sign_test(fewer, more):.3g}")


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("sweep", "reproduce", "points", "draw", "pair"):
        sys.exit(__doc__.strip().splitlines()[2])
    try:
        {"sweep": lambda: sweep(sys.argv[2:]), "reproduce": lambda: reproduce(sys.argv[2]),
         "points": lambda: points(*sys.argv[2:4]), "draw": lambda: draw(sys.argv[2:]), "pair": lambda: pair(sys.argv[2:])}[sys.argv[1]]()
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"seed_study: {e}")
