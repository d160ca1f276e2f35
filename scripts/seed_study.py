#!/usr/bin/env python3
"""Tables of a training study over seeds (issue 12 items 2 and 5), as markdown.

usage: seed_study.py sweep RUNS_CSV [RUNS_CSV ...]
       seed_study.py reproduce SEEDS_CSV
       seed_study.py points SWEEP_OUT

`points` reads a sweep's output folder itself (SWEEP_OUT/points/<point>/seed-<s>/eval/episodes.csv),
so that a sweep still running, or interrupted, is counted over the seeds it has evaluated.

A policy "holds" when it finishes at least 95 % of its MODEL 7 evaluation
episodes with no collision (issue 12's target). For each point of a sweep
(runs.csv of `salsa sweep`: one row per point and seed) or each agent of
`salsa reproduce --seeds` (seeds.csv: one row per seed and robot), the table
gives the seeds that hold, k/n, with the Wilson 95 % interval, and the median
over seeds of the success rate, the collision rate and the normalised max
risk. Standard library only: any python3 runs it.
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


def points(folder):
    print(HEADER.format(what="point"))
    for point in sorted(glob.glob(os.path.join(folder, "points", "*"))):
        seeds = sorted(glob.glob(os.path.join(point, "seed-*", "eval", "episodes.csv")),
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


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("sweep", "reproduce", "points"):
        sys.exit(__doc__.strip().splitlines()[2])
    try:
        {"sweep": lambda: sweep(sys.argv[2:]), "reproduce": lambda: reproduce(sys.argv[2]),
         "points": lambda: points(sys.argv[2])}[sys.argv[1]]()
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"seed_study: {e}")
