#!/usr/bin/env python3
"""Per-replan tally of a bench-fidelity --shadow run made with SALSA_SHADOW_DUMP=1
(docs/experiments/issue11_verdicts_and_restarts.patch): which backend succeeds where, and,
when the shadow is the SQP, how the backend in use fares by the penalty the SQP ended at.

    python3 docs/experiments/issue11_replan_tally.py DUMP_STDERR_FILE
"""
import collections
import re
import sys


def ok(termination):
    return termination in ("converged", "accepted")


def main(path):
    rows = [line.rstrip("\n").split("\t") for line in open(path) if line.startswith("DUMP")]
    names = {(True, True): "both", (True, False): "in use only", (False, True): "shadow only",
             (False, False): "neither"}
    outcome = collections.Counter()
    by_rho = collections.defaultdict(collections.Counter)
    for r in rows:
        key = names[(ok(r[10]), ok(r[12]))]
        outcome[key] += 1
        m = re.search(r"rho ([0-9.e+]+)", r[13])
        if m:
            by_rho[float(m.group(1))][key] += 1
    print(f"{len(rows)} replans: " + ", ".join(f"{k} {outcome[k]}" for k in names.values()))
    if by_rho:
        print("| SQP (shadow) final rho | both | shadow only | in use only | neither |")
        print("|---|---|---|---|---|")
        for rho in sorted(by_rho):
            c = by_rho[rho]
            print(f"| {rho:g} | {c['both']} | {c['shadow only']} | {c['in use only']} | {c['neither']} |")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
