#!/usr/bin/env bash
# Each policy on a large MODEL 7 draw, to tell the evaluation's luck from the
# training's (issue 12 item 2): is a policy that fails the 200-episode target
# one with a real collision rate, or one that drew a rare episode? Runs
# `salsa evaluate` on EPISODES episodes of run seed SEED (default 2000, seed
# 1000: a stream that no 200-episode evaluation of the project uses) into
# OUT/LABEL, then prints `seed_study.py draw` of them.
#   usage: bash scripts/large_draw.sh [--episodes N] [--seed S] [--threads T] [--build DIR]
#                                     --out OUT LABEL=POLICY_BIN [LABEL=POLICY_BIN ...]
#   e.g.   bash scripts/large_draw.sh --out /tmp/draw \
#            $(for s in $(seq 1 10); do echo risk-averse-$s=results/paper-seeds/seed-$s/train-risk-averse/policy.bin; done)
# A label ending in -N groups with the others of its stem (risk-averse-1 ... -10).
set -euo pipefail
cd "$(dirname "$0")/.."
episodes=2000 seed=1000 threads=0 build=build out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --episodes) episodes=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --*) echo "large_draw: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) break ;;
  esac
done
[ -n "$out" ] || { echo "large_draw: give --out OUT" >&2; exit 2; }
[ $# -gt 0 ] || { echo "large_draw: give at least one LABEL=POLICY_BIN" >&2; exit 2; }
for arg in "$@"; do
  case "$arg" in
    *=*) [ -f "${arg#*=}" ] || { echo "large_draw: ${arg#*=}: no such policy file" >&2; exit 2; } ;;
    *) echo "large_draw: '$arg' is not LABEL=POLICY_BIN" >&2; exit 2 ;;
  esac
done
dirs=()
for arg in "$@"; do
  label=${arg%%=*}
  echo "large_draw: $label ($episodes episodes, seed $seed)" >&2
  "$build/salsa" evaluate --robot policy --policy "${arg#*=}" --episodes "$episodes" --seed "$seed" \
    --threads "$threads" --no-traces --no-wall-time --out "$out/$label" >/dev/null
  dirs+=("$out/$label")
done
python3 scripts/seed_study.py draw "${dirs[@]}"
