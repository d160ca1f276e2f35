#!/usr/bin/env bash
# The pedestrian-pedestrian validation of the CEI port: the scenarios (MODEL 4,
# 100 episodes each, seed 1) with their figures, into results/scenarios/, and
# one replay page per scenario (salsa replay, docs/replay.md): its episodes 0
# and 1 and its first sidewalk salsa (both pedestrians switch twice or more),
# rerun with --trace-detail into replay/SCENARIO/ (an episode is a function of
# (seed, index), so the rerun is the same episode).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results/scenarios}"
build/salsa simulate --scenario all --episodes 100 --seed 1 --out "$out"
"$(bash scripts/find_python.sh)" scripts/plot_scenarios.py "$out"

for sc in symmetric different_belief_bias same_belief_bias different_sides different_risk_thresholds; do
  salsa_episode=$(awk -F, -v sc="$sc" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    $col["scenario"] == sc && $col["switches_0"] + 0 >= 2 && $col["switches_1"] + 0 >= 2 { print $col["episode"]; exit }
  ' "$out/episodes.csv")
  list="0,1"
  note="no sidewalk salsa in 100 episodes"
  if [ -n "$salsa_episode" ]; then
    [ "$salsa_episode" -gt 1 ] && list="$list,$salsa_episode"
    note="episode $salsa_episode is the first sidewalk salsa"
  fi
  count=$(( ${salsa_episode:-1} + 1 > 2 ? ${salsa_episode:-1} + 1 : 2 ))
  build/salsa simulate --scenario "$sc" --episodes "$count" --seed 1 --trace-detail "$list" --no-traces \
    --out "$out/replay/$sc" >/dev/null
  title="salsa simulate, $sc: episodes ${list//,/, } ($note)"
  build/salsa replay "$out/replay/$sc" --title "$title" --out "$out/replay-$sc.html"
done
