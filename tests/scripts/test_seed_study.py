#!/usr/bin/env python3
"""scripts/seed_study.py's `draw` arithmetic against hand-worked values (ctest)."""
import contextlib
import importlib.util
import io
import math
import os
import sys
import tempfile

spec = importlib.util.spec_from_file_location(
    "seed_study", os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "seed_study.py"))
seed_study = importlib.util.module_from_spec(spec)
spec.loader.exec_module(seed_study)

failures = []


def episodes_folder(parent, name, states):
    """PARENT/NAME/episodes.csv with one episode per end state; returns the folder."""
    os.makedirs(os.path.join(parent, name))
    with open(os.path.join(parent, name, "episodes.csv"), "w") as f:
        f.write("episode,end_state\n" + "".join(f"{i},{s}\n" for i, s in enumerate(states)))
    return os.path.join(parent, name)


def check(what, got, want, tol=1e-12):
    if not math.isclose(got, want, rel_tol=tol, abs_tol=tol):
        failures.append(f"{what}: got {got!r}, want {want!r}")


# No failure of any kind: every draw holds.
check("hold(0, 0)", seed_study.hold_probability(0.0, 0.0), 1.0)
# A 0.5 % collision rate, nothing else: 0.995^200 = exp(200 ln 0.995).
check("hold(0.005, 0)", seed_study.hold_probability(0.005, 0.0), math.exp(200 * math.log(0.995)))
check("0.995^200 to 6 places", round(seed_study.hold_probability(0.005, 0.0), 6), 0.366958)
# Two episodes, at most one other failure, p_o = 0.5: 1 - 0.5^2.
check("hold(0, 0.5; n 2, max 1)", seed_study.hold_probability(0.0, 0.5, n=2, max_failures=1), 0.75)
# Two episodes, none may fail: (1 - 0.5 - 0.25)^2, written both ways.
check("hold(0.5, 0.25; n 2, max 0)", seed_study.hold_probability(0.5, 0.25, n=2, max_failures=0), 0.0625)
check("hold(1, 0)", seed_study.hold_probability(1.0, 0.0), 0.0)
# The Poisson-binomial tail.
check("at_least(2, [1, 1, .5])", seed_study.at_least(2, [1.0, 1.0, 0.5]), 1.0)
check("at_least(3, [1, 1, .5])", seed_study.at_least(3, [1.0, 1.0, 0.5]), 0.5)
check("at_least(1, [.5, .5])", seed_study.at_least(1, [0.5, 0.5]), 0.75)
check("at_least(2, [.5, .5])", seed_study.at_least(2, [0.5, 0.5]), 0.25)
check("at_least(2, [.9, .8, .5])", seed_study.at_least(2, [0.9, 0.8, 0.5]), 0.9 * 0.8 + 0.9 * 0.2 * 0.5 + 0.1 * 0.8 * 0.5)

# draw() over two folders of one group: 1 collision in 4, and 4 finished.
with tempfile.TemporaryDirectory() as tmp:
    agents = [episodes_folder(tmp, "agent-1", ["finished", "collision", "finished", "finished"]),
              episodes_folder(tmp, "agent-2", ["finished"] * 4)]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        seed_study.draw(agents)
    text = out.getvalue()
    p1 = 0.75 ** 200
    for want in ("| agent-1 | 4 | 1 | 0 | 25.00 % [", f"| {p1:.3f} |", "| agent-2 | 4 | 0 | 0 | 0.00 % [",
                 f"- agent: expected {p1 + 1:.2f} of 2 hold", f"P(at least 2 of 2) = {p1:.3f}"):
        if want not in text:
            failures.append(f"draw output lacks {want!r}:\n{text}")
    try:
        seed_study.draw([episodes_folder(tmp, "empty", [])])
        failures.append("draw of an empty episodes.csv did not raise")
    except ValueError as e:
        if "has no episode" not in str(e):
            failures.append(f"draw of an empty episodes.csv: {e}")

# The sign test: 7 against 3 is 2 (1 + 10 + 45 + 120) / 2^10; 0 against 5 is 2 / 2^5.
check("sign_test(7, 3)", seed_study.sign_test(7, 3), 2 * 176 / 1024)
check("sign_test(3, 7)", seed_study.sign_test(3, 7), 2 * 176 / 1024)
check("sign_test(0, 5)", seed_study.sign_test(0, 5), 0.0625)
check("sign_test(5, 5)", seed_study.sign_test(5, 5), 1.0)
check("sign_test(0, 0)", seed_study.sign_test(0, 0), 1.0)

# pair(): seeds 1 and 2 of A against B, matched by the trailing -N.
with tempfile.TemporaryDirectory() as tmp:
    a = [episodes_folder(tmp, "a-1", ["finished", "finished"]), episodes_folder(tmp, "a-2", ["collision", "finished"])]
    b = [episodes_folder(tmp, "b-2", ["collision", "collision"]), episodes_folder(tmp, "b-1", ["finished", "collision"])]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        seed_study.pair(a + ["--"] + b)
    text = out.getvalue()
    for want in ("| 1 | 0 of 2 | 1 of 2 |", "| 2 | 1 of 2 | 2 of 2 |",
                 "fewer collisions in 2 seeds, more in 0, as many in 0", "p = 0.5"):
        if want not in text:
            failures.append(f"pair output lacks {want!r}:\n{text}")
    try:
        seed_study.pair(a + ["--"] + b[:1])
        failures.append("pair over other seeds did not raise")
    except ValueError as e:
        if "the seeds differ" not in str(e):
            failures.append(f"pair over other seeds: {e}")

if failures:
    sys.exit("\n".join(failures))
print("seed_study: all checks passed")
