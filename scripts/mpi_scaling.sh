#!/usr/bin/env bash
# The measurements of docs/scale-out.md: the MPI traffic each rank counts
# (SALSA_MPI_TRAFFIC=1) per generation / update at the default network
# (13-[256,256,256]-2, d = 137,732), and 1 rank x 2 threads against 2 ranks x
# 1 thread (median of 3 wall times) for simulate, REINFORCE and OpenAI-ES.
# Small runs only: a few CPU-minutes in all.
#   usage: bash scripts/mpi_scaling.sh [BUILD_DIR]   (default build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
salsa="$build/salsa"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mpi=(mpirun --allow-run-as-root --oversubscribe -x SALSA_MPI_TRAFFIC)

reinforce=(train --trainer reinforce --no-wall-time --seed 1)
es=(train --trainer openai-es --space full --no-wall-time --seed 1)

# Sent and received bytes of rank K (the SALSA_MPI_TRAFFIC line) of `mpirun -np R ARGS...`.
traffic() {
  local r=$1 k=$2
  shift 2
  rm -rf "$tmp/out"
  SALSA_MPI_TRAFFIC=1 "${mpi[@]}" -np "$r" "$salsa" "$@" --threads 1 --out "$tmp/out" 2>&1 >/dev/null |
    sed -n "s/.*salsa \[rank $k of $r\]: MPI traffic: sent \([0-9]*\) B, received \([0-9]*\) B.*/\1 \2/p"
}

# Bytes per step: the traffic of a run of 2 steps minus that of 1 step (the set-up cancels).
per_step() {
  local r=$1 k=$2 one=$3 two=$4
  shift 4
  read -r s1 r1 < <(traffic "$r" "$k" "$@" --episodes "$one")
  read -r s2 r2 < <(traffic "$r" "$k" "$@" --episodes "$two")
  echo "$((s2 - s1)) $((r2 - r1))"
}

echo "## traffic per step, counted (bytes; R ranks, rank k)"
echo
echo "| run | R | rank | sent | received |"
echo "|---|---|---|---|---|"
for r in 2 3; do
  for k in 0 1; do
    read -r s rcv < <(per_step "$r" "$k" 20 40 "${reinforce[@]}")
    echo "| REINFORCE update (batch 20) | $r | $k | $s | $rcv |"
    read -r s rcv < <(per_step "$r" "$k" 400 800 "${es[@]}")
    echo "| OpenAI-ES generation (population 40 x 10 episodes) | $r | $k | $s | $rcv |"
  done
done
read -r s1 r1 < <(traffic 2 1 simulate --scenario symmetric --episodes 10 --no-traces --no-wall-time)
read -r s2 r2 < <(traffic 2 1 simulate --scenario symmetric --episodes 20 --no-traces --no-wall-time)
echo "| simulate, 10 episodes (no traces) | 2 | 1 | $((s2 - s1)) | $((r2 - r1)) |"
echo

# Median of three wall times of a command.
median3() {
  local times=()
  for _ in 1 2 3; do
    rm -rf "$tmp/out"
    local t0 t1
    t0=$(date +%s.%N)
    "$@" --out "$tmp/out" >/dev/null 2>&1
    t1=$(date +%s.%N)
    times+=("$(printf '%.2f' "$(echo "$t1 - $t0" | bc)")")
  done
  printf '%s\n' "${times[@]}" | sort -n | sed -n 2p
}

echo "## wall time, median of 3 (s)"
echo
echo "| run | 1 rank x 2 threads | 2 ranks x 1 thread |"
echo "|---|---|---|"
row() {
  local label=$1
  shift
  local a b
  a=$(median3 "$salsa" "$@" --threads 2)
  b=$(median3 mpirun --allow-run-as-root --oversubscribe -np 2 "$salsa" "$@" --threads 1)
  echo "| $label | $a | $b |"
}
row "mpirun start-up alone (salsa --version)" --version
row "simulate, 5 scenarios x 20 episodes" simulate --episodes 20 --no-traces --no-wall-time
row "REINFORCE, 20 updates of 20 episodes" "${reinforce[@]}" --episodes 400
row "OpenAI-ES, 3 generations of 40 x 10 episodes" "${es[@]}" --episodes 1200
