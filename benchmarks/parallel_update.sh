#!/usr/bin/env bash
# Issue 12 item 6: REINFORCE's training wall time at 2 threads with the
# gradient chunk of 2048 steps (until 2026-12-22) and with today's default of
# 512, and, with --baseline BIN, a salsa built before the parallel update
# (e.g. from commit 0c7aa77, the parent of 245398f), run without
# --gradient-chunk. Each setting trains the default agent (basic reward,
# 12,000 episodes, seed 1, lr 1e-4 given explicitly because the baseline's
# default was 3e-4) REPEATS times; the table gives medians of the wall
# time per episode and per environment step (the settings' policies differ in
# their last bits, so their episodes differ in length), and their ratios to
# the first row's (the baseline's when given).
#
#   bash benchmarks/parallel_update.sh                       # 3 repeats, about 4 minutes on 2 cores
#   bash benchmarks/parallel_update.sh --baseline /tmp/old/build/salsa
#
# The baseline of results/reinforce/parallel_update.md: `git worktree add /tmp/old 0c7aa77`,
# its CMakeLists.txt's Release flags set to today's (-O3 -march=x86-64-v3 -mtune=znver3
# -DNDEBUG; it had -march=native, whose vector width would make it another program), then
# `cmake -S /tmp/old -B /tmp/old/build && cmake --build /tmp/old/build -j2 --target salsa`.
#   bash benchmarks/parallel_update.sh --episodes 2000 --repeats 1 --out /tmp/pu   # a check
#
# Run it on an idle machine. Writes OUT/parallel_update.md and OUT/parallel_update.csv
# (default OUT: results/reinforce) and prints the table.
set -euo pipefail
cd "$(dirname "$0")/.."
cmdline="bash benchmarks/parallel_update.sh${*:+ $*}"

episodes=12000
repeats=3
threads=2
out=results/reinforce
bin=build/salsa
baseline=""
while [ $# -gt 0 ]; do
  case "$1" in
    --episodes) episodes="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --baseline) baseline="$2"; shift 2 ;;
    -h|--help) sed -n '2,23p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "parallel_update.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
python="$(bash scripts/find_python.sh)"
[ -x "$bin" ] || { echo "parallel_update.sh: $bin not found; build first (cmake --build build -j2)" >&2; exit 2; }
[ -z "$baseline" ] || [ -x "$baseline" ] || { echo "parallel_update.sh: --baseline $baseline is not an executable" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"

# label:chunk; "baseline" runs the --baseline binary with its own chunking.
settings="chunk-2048:2048 chunk-512:512"
[ -z "$baseline" ] || settings="baseline:- $settings"
echo "setting,chunk,repeat,episodes,env_steps,wall_s,rollout_s,update_s" > "$work/runs.csv"
for r in $(seq 1 "$repeats"); do
  for s in $settings; do
    label="${s%%:*}" chunk="${s##*:}"
    rm -rf "$work/run"
    if [ "$label" = baseline ]; then exe="$baseline" chunk_arg=(); else exe="$bin" chunk_arg=(--gradient-chunk "$chunk"); fi
    line="$("$exe" train --trainer reinforce --reward basic --episodes "$episodes" --lr 1e-4 --seed 1 --threads "$threads" \
      "${chunk_arg[@]}" --out "$work/run" 2>/dev/null | grep '^REINFORCE:')"
    # "... (12000 episodes, 2392241 env steps this session; ...) in 35.5 s on 2 threads (rollouts 14.8 s, updates 20.25 s); ..."
    steps="$(echo "$line" | sed -E 's/.* ([0-9]+) env steps this session.*/\1/')"
    wall="$(echo "$line" | sed -E 's/.* in ([0-9.]+) s on .*/\1/')"
    roll="$(echo "$line" | sed -E 's/.*rollouts ([0-9.]+) s.*/\1/')"
    upd="$(echo "$line" | sed -E 's/.*updates ([0-9.]+) s.*/\1/')"
    echo "$label,$chunk,$r,$episodes,$steps,$wall,$roll,$upd" >> "$work/runs.csv"
    echo "parallel_update.sh: repeat $r/$repeats, $label: $wall s" >&2
  done
done

"$python" - "$work/runs.csv" "$out" "$threads" "$cmdline" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
out, threads, cmdline = sys.argv[2], sys.argv[3], sys.argv[4]
labels = []
for r in rows:
    if r["setting"] not in labels:
        labels.append(r["setting"])
med = {}
for l in labels:
    rs = [r for r in rows if r["setting"] == l]
    f = lambda k: statistics.median(float(r[k]) for r in rs)
    med[l] = dict(chunk=rs[0]["chunk"], n=len(rs), wall=f("wall_s"), roll=f("rollout_s"), upd=f("update_s"),
                  ms_ep=statistics.median(1e3 * float(r["wall_s"]) / float(r["episodes"]) for r in rs),
                  us_step=statistics.median(1e6 * float(r["wall_s"]) / float(r["env_steps"]) for r in rs),
                  steps=f("env_steps"))
base = med[labels[0]]
lines = [f"| setting | gradient chunk | runs | median wall s | rollouts s | updates s | ms per episode | "
         f"µs per env step | ratio per episode | ratio per env step |", "|---|---|---|---|---|---|---|---|---|---|"]
for l in labels:
    m = med[l]
    chunk = "its own" if l == "baseline" else m["chunk"]
    lines.append(f"| {l} | {chunk} | {m['n']} | {m['wall']:.1f} | {m['roll']:.1f} | {m['upd']:.1f} | "
                 f"{m['ms_ep']:.2f} | {m['us_step']:.2f} | {m['ms_ep'] / base['ms_ep']:.2f} | "
                 f"{m['us_step'] / base['us_step']:.2f} |")
table = "\n".join(lines)
eps = rows[0]["episodes"]
md = (f"# REINFORCE's parallel update (issue 12 item 6)\n\n"
      f"Made by `{cmdline}` (training the basic agent, {eps} episodes, seed 1, "
      f"{threads} threads, medians over the runs); the ratios are against the first row."
      + (" \"baseline\" is a salsa built before the parallel update (the script's header says how): "
           "its gradient ran on one thread."
         if labels[0] == "baseline" else "") + f"\n\n{table}\n")
with open(f"{out}/parallel_update.md.tmp", "w") as fh:
    fh.write(md)
with open(f"{out}/parallel_update.csv.tmp", "w") as fh:
    fh.write(open(sys.argv[1]).read())
import os
os.replace(f"{out}/parallel_update.md.tmp", f"{out}/parallel_update.md")
os.replace(f"{out}/parallel_update.csv.tmp", f"{out}/parallel_update.csv")
print(table)
EOF
