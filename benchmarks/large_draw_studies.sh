#!/usr/bin/env bash
# The large-draw tables of results/reinforce/report.md (issue 12 item 2): each
# REINFORCE policy of the seed studies on 2000 MODEL 7 episodes of run seed 1000
# (scripts/large_draw.sh), to tell a training that ends collision-prone from
# one that drew a rare episode, and the sign tests between settings.
#   usage: bash benchmarks/large_draw_studies.sh [OUT]   (default results/reinforce/large-draw)
# Needs the policies of results/paper-seeds (committed) and of the sweeps named
# below; those without committed policies are rebuilt by their sweep commands
# (results/reinforce/report.md). Writes OUT/<study>.md; the episodes go to a
# temporary folder. About 6 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/reinforce/large-draw}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
r=results/reinforce
ra() {  # ra SEED FILE: FILE (policy.bin, policy_best.bin) of the risk-averse default's training of SEED
  if [ "$1" -le 10 ]; then echo "results/paper-seeds/seed-$1/train-risk-averse/$2"
  else echo "$r/best-latest-risk-averse-seeds11-30/points/01_best-tie-break=latest/seed-$1/train/$2"; fi
}
final_ra() { ra "$1" policy.bin; }
best_ra() { ra "$1" policy_best.bin; }
for f in $(for s in $(seq 1 30); do final_ra "$s"; best_ra "$s"; done) \
  $r/{clip-risk-averse,linear-risk-averse,batch40-risk-averse}/points/*/seed-1/train/policy.bin \
  $r/clip-risk-averse-seeds11-20/points/02_max-grad-norm=1/seed-20/train/policy.bin \
  $r/clip-risk-averse-seeds21-30/points/02_max-grad-norm=1/seed-21/train/policy.bin; do
  [ -f "$f" ] || { echo "large_draw_studies: $f is missing; run the sweep that makes it (results/reinforce/report.md)" >&2; exit 2; }
done
mkdir -p "$out"
draw() {  # draw NAME LABEL=POLICY...
  local name=$1
  shift
  bash scripts/large_draw.sh --out "$tmp/$name" --threads 0 "$@" > "$out/$name.md.partial"
  mv "$out/$name.md.partial" "$out/$name.md"
}
# 1. The risk-averse default over seeds 1-30: final policy against the best checkpoint of reproduce.
draw risk-averse-final $(for s in $(seq 1 30); do echo "final-$s=$(final_ra "$s")"; done)
draw risk-averse-best $(for s in $(seq 1 30); do echo "best-$s=$(best_ra "$s")"; done)
python3 scripts/seed_study.py pair $(for s in $(seq 1 30); do echo "$tmp/risk-averse-best/best-$s"; done) -- \
  $(for s in $(seq 1 30); do echo "$tmp/risk-averse-final/final-$s"; done) > "$out/risk-averse-best-vs-final.md"
# 2. The basic default, seeds 1-10.
draw basic $(for s in $(seq 1 10); do
  echo "final-$s=results/paper-seeds/seed-$s/train-basic/policy.bin best-$s=results/paper-seeds/seed-$s/train-basic/policy_best.bin"
done)
# 3. The training settings tried on the final policy (risk-averse, seeds 1-10; clipping also 11-30).
draw risk-averse-settings $(for s in $(seq 1 10); do
  echo "clip-$s=$r/clip-risk-averse/points/02_max-grad-norm=1/seed-$s/train/policy.bin"
  echo "linear1e-4-$s=$r/linear-risk-averse/points/01_lr=1e-04/seed-$s/train/policy.bin"
  echo "linear2e-4-$s=$r/linear-risk-averse/points/02_lr=2e-04/seed-$s/train/policy.bin"
  echo "batch40-$s=$r/batch40-risk-averse/points/01_batch=40/seed-$s/train/policy.bin"
done; for s in $(seq 11 20); do echo "clip-$s=$r/clip-risk-averse-seeds11-20/points/02_max-grad-norm=1/seed-$s/train/policy.bin"; done
for s in $(seq 21 30); do echo "clip-$s=$r/clip-risk-averse-seeds21-30/points/02_max-grad-norm=1/seed-$s/train/policy.bin"; done)
python3 scripts/seed_study.py pair $(for s in $(seq 1 30); do echo "$tmp/risk-averse-settings/clip-$s"; done) -- \
  $(for s in $(seq 1 30); do echo "$tmp/risk-averse-final/final-$s"; done) > "$out/risk-averse-clip-vs-final.md"
echo "large_draw_studies: wrote $out/*.md" >&2
