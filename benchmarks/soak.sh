#!/usr/bin/env bash
# The audit's soak (issue 16): many pedestrian-pedestrian scenario episodes and
# many social-forces evaluations in one go. Checks every row of episodes.csv
# (a valid end state, no NaN or inf in any field, the episode count), and
# reports peak memory (/usr/bin/time -v) and the solver-failure rate.
#
#   bash benchmarks/soak.sh                    # the full soak: 5 x 2000 scenario episodes, 5000 social forces
#   bash benchmarks/soak.sh --scenario-episodes 20 --sf-episodes 50 --out /tmp/soak   # a check (100 + 50)
#
# Writes OUT/soak.md and OUT/soak.csv (default OUT: results/soak) and prints
# the table. Exits 1 when a check fails. The full soak took 5:37 for the
# scenarios and 0:19 for social forces on 2 cores (results/soak, 2026-12-17):
# about 0.07 s of CPU per scenario episode with the SQP.
set -euo pipefail
cd "$(dirname "$0")/.."

scenario_episodes=2000  # per scenario; 5 scenarios
sf_episodes=5000
threads=0
seed=1
out=results/soak
bin=build/salsa
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario-episodes) scenario_episodes="$2"; shift 2 ;;
    --sf-episodes) sf_episodes="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "soak.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$bin" ] || { echo "soak.sh: $bin is missing; build first (cmake --build build)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "soak.sh: /usr/bin/time is missing (apt-get install time)" >&2; exit 2; }
PY="$(bash scripts/find_python.sh)"
command="bash benchmarks/soak.sh --scenario-episodes $scenario_episodes --sf-episodes $sf_episodes --seed $seed"
mkdir -p "$out"

# run NAME ARGS...: salsa ARGS --out OUT/NAME under /usr/bin/time -v (its report in OUT/NAME.time).
run() {
  local name="$1"
  shift
  echo "[soak] salsa $* --out $out/$name" >&2
  /usr/bin/time -v -o "$out/$name.time" "$bin" "$@" --seed "$seed" --threads "$threads" --no-traces \
    --out "$out/$name" >"$out/$name.log"
}
run scenarios simulate --scenario all --episodes "$scenario_episodes"
run social-forces evaluate --robot social-forces --episodes "$sf_episodes"

"$PY" - "$out" "$((5 * scenario_episodes))" "$sf_episodes" "$command" <<'EOF'
import csv, math, re, sys
out, expected = sys.argv[1], {"scenarios": int(sys.argv[2]), "social-forces": int(sys.argv[3])}
valid_ends = {"finished", "collision", "out_of_bounds", "timeout"}
rows, failed = [], False
for name, count in expected.items():
    with open(f"{out}/{name}/episodes.csv", newline="") as f:
        episodes = list(csv.DictReader(f))
    bad_end = sum(r["end_state"] not in valid_ends for r in episodes)
    non_finite = 0
    for r in episodes:
        for k, v in r.items():
            if v == "":
                continue
            try:
                non_finite += not math.isfinite(float(v))
            except ValueError:
                non_finite += v.lower() in ("nan", "inf", "-inf")
    agents = [a for a in ("0", "1") if any(r[f"replans_{a}"] != "" for r in episodes)]
    solves = sum(int(r[f"replans_{a}"]) + 1 for r in episodes for a in agents if r[f"replans_{a}"] != "")
    failures = sum(int(r[f"solver_failures_{a}"]) for r in episodes for a in agents if r[f"solver_failures_{a}"] != "")
    ends = {e: sum(r["end_state"] == e for r in episodes) for e in sorted(valid_ends)}
    time_report = open(f"{out}/{name}.time").read()
    peak_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", time_report).group(1))
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", time_report).group(1)
    ok = len(episodes) == count and bad_end == 0 and non_finite == 0
    failed |= not ok
    rows.append({"run": name, "episodes": len(episodes), "expected": count, "invalid_end_states": bad_end,
                 "non_finite_fields": non_finite, **ends, "solves": solves, "solver_failures": failures,
                 "solver_failure_rate": f"{failures / max(solves, 1):.6f}", "peak_rss_mb": f"{peak_kb / 1024:.1f}",
                 "wall": wall, "ok": "yes" if ok else "NO"})
with open(f"{out}/soak.csv", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
cols = list(rows[0])
md = "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n"
md += "".join("| " + " | ".join(str(r[c]) for c in cols) + " |\n" for r in rows)
with open(f"{out}/soak.md", "w") as f:
    f.write("# Soak (benchmarks/soak.sh)\n\nMade by `" + sys.argv[4] + "`.\n\nEvery end state valid, no NaN or inf in any field of episodes.csv; "
            "peak memory from /usr/bin/time -v; solver failures per solve (replans + the first plan, per CEI agent)."
            "\n\n" + md)
print(md, end="")
sys.exit(1 if failed else 0)
EOF
