#!/usr/bin/env bash
# The pedestrian-pedestrian validation of the CEI port: the scenarios (MODEL 4,
# 100 episodes each, seed 1) with their figures, into results/scenarios/.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results/scenarios}"
build/salsa simulate --scenario all --episodes 100 --seed 1 --out "$out"
"$(bash scripts/find_python.sh)" scripts/plot_scenarios.py "$out"
