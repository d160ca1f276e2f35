#!/usr/bin/env bash
# The MPI entries of ctest (docs/scale-out.md): one command under
# `mpirun -np 2` and `-np 3` against one process, byte for byte, and the
# fault switch. Exits 77 (ctest: skipped) when the build has no MPI.
#   usage: tests/mpi/mpi_runs.sh BUILD_DIR SALSA_BINARY CASE
#   CASE:  simulate | evaluate | reinforce | openai-es | search-all | sweep | ablate | bench | resume | fault | refusals | shim
set -euo pipefail
build=$1
salsa=$2
case_name=$3
src="$(cd "$(dirname "$0")/../.." && pwd)"

if ! grep -q '^SALSA_MPI:BOOL=ON' "$build/CMakeCache.txt"; then
  echo "skipped: this build has no MPI (SALSA_MPI=OFF); install libopenmpi-dev and reconfigure"
  exit 77
fi
command -v mpirun >/dev/null || { echo "FAIL: SALSA_MPI=ON but no mpirun on PATH (openmpi-bin)"; exit 1; }

tmp="$build/test_tmp/mpi_$case_name"
rm -rf "$tmp"
mkdir -p "$tmp"
mpi=(mpirun --allow-run-as-root --oversubscribe --mca btl self,vader,tcp)
export OMPI_MCA_rmaps_base_oversubscribe=1

# Compares every file of two output folders byte for byte, the lock files aside and train_state.bin
# (it keeps the wall time of the run, so two runs in one process differ there too; the resume cases
# show that what it holds continues a run to the same bytes).
# A third argument names one more file to leave out (config.json of a resumed run records "resume": true).
same_files() {
  local a=$1 b=$2
  local skip=(-x .salsa-lock -x train_state.bin -x run.json -x "${3:-.salsa-lock}")
  diff -r "${skip[@]}" "$a" "$b" >/dev/null || { echo "FAIL: $a and $b differ:"; diff -r -q "${skip[@]}" "$a" "$b" | head; exit 1; }
  local n
  n=$(find "$a" -type f ! -name .salsa-lock ! -name train_state.bin ! -name run.json | wc -l)
  [ "$n" -gt 0 ] || { echo "FAIL: $a holds no files"; exit 1; }
  echo "same bytes: $b = $a ($n files)"
}

# Like same_files, with the wall times aside (a sweep's evaluations have no --no-wall-time): CSV
# columns named *wall_s or episodes_per_s and rows whose axis is wall_s; in Markdown tables the
# columns headed "... wall ..." or ".../s" and the wall_s rows. Every other byte is compared.
same_files_wall_aside() {
  python3 - "$1" "$2" <<'PY' || exit 1
import csv, io, os, sys
a, b = sys.argv[1], sys.argv[2]
skip = {".salsa-lock", "train_state.bin", "run.json"}
def files(root):
    return sorted(os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs if f not in skip)
def timing(name):
    return name.endswith("wall_s") or name == "episodes_per_s"
def csv_text(data):
    rows = list(csv.reader(io.StringIO(data.decode())))
    if not rows:
        return ""
    keep = [i for i, n in enumerate(rows[0]) if not timing(n)]
    axis = rows[0].index("axis") if "axis" in rows[0] else -1
    rows = [r for r in rows if axis < 0 or len(r) <= axis or r[axis] != "wall_s"]
    return "\n".join(",".join(r[i] for i in keep if i < len(r)) for r in rows)
def md_text(data):
    out, drop = [], []
    for line in data.decode().split("\n"):
        if not line.startswith("|"):
            drop = []
            out.append(line)
            continue
        cells = line.split("|")
        if not out or not out[-1].startswith("|"):  # a table's first line: its header
            drop = [i for i, c in enumerate(cells) if "wall" in c or "/s" in c]
        if cells[1].strip().startswith("wall_s"):
            continue
        out.append("|".join(c for i, c in enumerate(cells) if i not in drop))
    return "\n".join(out)
def text(path):
    data = open(path, "rb").read()
    if path.endswith(".csv"):
        return csv_text(data)
    if path.endswith(".md"):
        return md_text(data)
    return data
fa, fb = files(a), files(b)
if fa != fb or not fa:
    sys.exit(f"FAIL: {a} and {b} hold other files: {sorted(set(fa) ^ set(fb))}")
bad = [f for f in fa if text(os.path.join(a, f)) != text(os.path.join(b, f))]
if bad:
    sys.exit(f"FAIL: {a} and {b} differ beyond wall times in {bad[:5]}")
print(f"same bytes, wall times aside: {b} = {a} ({len(fa)} files)")
PY
}

# Runs PROGRAM ARGS... --threads T --out DIR in one process and on 2 and 3 ranks (T threads each); compares.
# MPI_EXPORT=VAR passes the environment variable VAR to the ranks (mpirun -x VAR).
# config.json records --threads, so both sides use the same T; other tests show T does not matter.
# Every run writes into the same --out (then moved aside), since files record their own paths.
compare_ranks() {
  local name=$1 threads=$2 program=$3
  shift 3
  local compare=${COMPARE:-same_files}
  local out="$tmp/out"
  rm -rf "$out"
  "$program" "$@" --threads "$threads" --out "$out" >"$tmp/$name-1.log" 2>&1 || { cat "$tmp/$name-1.log"; exit 1; }
  mv "$out" "$tmp/$name-1"
  for r in 2 3; do
    "${mpi[@]}" ${MPI_EXPORT:+-x "$MPI_EXPORT"} -np $r "$program" "$@" --threads "$threads" --out "$out" \
      >"$tmp/$name-np$r.log" 2>&1 ||
      { cat "$tmp/$name-np$r.log"; exit 1; }
    mv "$out" "$tmp/$name-np$r"
    $compare "$tmp/$name-1" "$tmp/$name-np$r"
  done
}

tiny_reinforce=(train --trainer reinforce --reward basic --hidden 16,16 --no-wall-time --seed 3 --batch 10)
tiny_search=(train --reward basic --hidden 8 --no-wall-time --seed 3 --eval-episodes 2)

case "$case_name" in
  simulate)
    compare_ranks simulate 1 "$salsa" simulate --episodes 3 --no-wall-time --seed 5
    # In chunks of 2 (15 slots, 8 chunks; on 3 ranks a chunk leaves a rank without an episode): the
    # bytes of one chunk in one process.
    export SALSA_EPISODE_CHUNK=2
    MPI_EXPORT=SALSA_EPISODE_CHUNK compare_ranks simulate-chunks 1 "$salsa" simulate --episodes 3 --no-wall-time --seed 5
    unset SALSA_EPISODE_CHUNK
    same_files "$tmp/simulate-1" "$tmp/simulate-chunks-1" ;;
  evaluate)
    compare_ranks evaluate 1 "$salsa" evaluate --robot social-forces --episodes 7 --no-wall-time --seed 5
    export SALSA_EPISODE_CHUNK=3  # chunks of 3, 3 and 1
    MPI_EXPORT=SALSA_EPISODE_CHUNK compare_ranks evaluate-chunks 1 "$salsa" evaluate --robot social-forces \
      --episodes 7 --no-wall-time --seed 5
    unset SALSA_EPISODE_CHUNK
    same_files "$tmp/evaluate-1" "$tmp/evaluate-chunks-1" ;;
  reinforce)
    compare_ranks reinforce 1 "$salsa" "${tiny_reinforce[@]}" --episodes 30
    compare_ranks reinforce-2threads 2 "$salsa" "${tiny_reinforce[@]}" --episodes 30 ;;
  openai-es)
    compare_ranks openai-es 1 "$salsa" "${tiny_search[@]}" --trainer openai-es --population 4 --space layers:head \
      --lr 0.02 --episodes 40 ;;
  search-all)
    compare_ranks cmaes 1 "$salsa" "${tiny_search[@]}" --trainer cmaes --space subspace:5 --episodes 40
    compare_ranks sep-cmaes 1 "$salsa" "${tiny_search[@]}" --trainer sep-cmaes --population 4 --episodes 40
    compare_ranks ars 1 "$salsa" "${tiny_search[@]}" --trainer ars --population 4 --top-directions 1 --step-size 0.05 \
      --obs-norm on --episodes 40
    compare_ranks snes 1 "$salsa" "${tiny_search[@]}" --trainer snes --population 4 --eta-sigma 0.1 --episodes 40
    compare_ranks nlopt 1 "$salsa" "${tiny_search[@]}" --trainer nlopt:LN_SBPLX --space subspace:4 --episodes 40 ;;
  sweep)
    COMPARE=same_files_wall_aside compare_ranks sweep 1 "$salsa" sweep --config "$src/benchmarks/configs/sweep_tiny.json" ;;
  ablate)
    COMPARE=same_files_wall_aside compare_ranks ablate 1 "$salsa" ablate --config "$src/benchmarks/configs/ablate_tiny.json" ;;
  shim)
    # The shim's own multi-rank case (tests/core/mpi_test.cpp), on 2 and 3 ranks.
    for r in 2 3; do
      timeout 120 "${mpi[@]}" -np $r "$build/salsa_core_tests" -tc='mpi ranks*' --no-colors >"$tmp/shim-$r.log" 2>&1 ||
        { cat "$tmp/shim-$r.log"; echo "FAIL: the shim's case on $r ranks"; exit 1; }
      [ "$(grep -c 'Status: SUCCESS' "$tmp/shim-$r.log")" -eq 1 ] ||
        { cat "$tmp/shim-$r.log"; echo "FAIL: rank 0 did not report success"; exit 1; }
      echo "the shim's case passes on $r ranks"
    done ;;
  refusals)
    # What does not run on ranks says so, with the exit code of a usage error (2) or a failure (1).
    set +e
    timeout 60 "${mpi[@]}" -np 2 "$salsa" stats --out "$tmp/stats" >"$tmp/stats.log" 2>&1
    code=$?
    set -e
    [ "$code" -eq 2 ] || { cat "$tmp/stats.log"; echo "FAIL: stats on 2 ranks exited $code, not 2"; exit 1; }
    grep -q "salsa stats: error: this command runs in one process, not on 2 MPI ranks" "$tmp/stats.log" ||
      { cat "$tmp/stats.log"; echo "FAIL: no refusal message"; exit 1; }
    set +e
    timeout 60 "${mpi[@]}" -np 2 "$salsa" simulate --episodes 2 --trace-detail 1 --out "$tmp/detail" \
      >"$tmp/detail.log" 2>&1
    code=$?
    set -e
    [ "$code" -eq 1 ] || { cat "$tmp/detail.log"; echo "FAIL: --trace-detail on 2 ranks exited $code, not 1"; exit 1; }
    grep -q "detailed traces (--trace-detail) is not supported under mpirun with more than one rank yet" \
      "$tmp/detail.log" || { cat "$tmp/detail.log"; echo "FAIL: no --trace-detail refusal"; exit 1; }
    [ ! -e "$tmp/detail/episodes.csv" ] || { echo "FAIL: the refused run wrote files"; exit 1; }
    echo "stats and --trace-detail refuse 2 ranks with a message" ;;
  bench)
    COMPARE=same_files_wall_aside compare_ranks bench 1 "$(dirname "$salsa")/salsa-bench" --budget-episodes 40 \
      --seeds 2 --hidden 8 --eval-episodes 2 --no-plot --trainers reinforce,openai-es@layers:head \
      --train-arg 'all=--curriculum-none 20 --curriculum-stationary 10' --train-arg 'search=--eval-episodes 2' \
      --train-arg 'openai-es=--population 4' ;;
  resume)
    # 20 episodes on 2 ranks, then --resume to 40 on 3 ranks (and on 1): the bytes of 40 straight.
    "$salsa" "${tiny_reinforce[@]}" --episodes 40 --threads 1 --out "$tmp/straight" >"$tmp/straight.log" 2>&1
    "${mpi[@]}" -np 2 "$salsa" "${tiny_reinforce[@]}" --episodes 20 --threads 1 --out "$tmp/split" >"$tmp/a.log" 2>&1 ||
      { cat "$tmp/a.log"; exit 1; }
    cp -r "$tmp/split" "$tmp/split1"
    "${mpi[@]}" -np 3 "$salsa" "${tiny_reinforce[@]}" --episodes 40 --threads 1 --resume --out "$tmp/split" \
      >"$tmp/b.log" 2>&1 || { cat "$tmp/b.log"; exit 1; }
    same_files "$tmp/straight" "$tmp/split" config.json
    "$salsa" "${tiny_reinforce[@]}" --episodes 40 --threads 1 --resume --out "$tmp/split1" >"$tmp/c.log" 2>&1
    same_files "$tmp/straight" "$tmp/split1" config.json ;;
  fault)
    # Rank 1 throws in its third distributed loop (after the first checkpoint): the job ends within
    # seconds, the message names rank 1 and the error, and the checkpoint resumes to the bytes of a
    # straight run.
    "$salsa" "${tiny_reinforce[@]}" --episodes 40 --threads 1 --checkpoint-every 1 --out "$tmp/straight" \
      >"$tmp/straight.log" 2>&1
    start=$(date +%s)
    set +e
    SALSA_MPI_FAIL_RANK=1 SALSA_MPI_FAIL_AT=3 timeout 60 "${mpi[@]}" -np 2 -x SALSA_MPI_FAIL_RANK -x SALSA_MPI_FAIL_AT \
      "$salsa" "${tiny_reinforce[@]}" --episodes 40 --threads 1 --checkpoint-every 1 --out "$tmp/failed" \
      >"$tmp/fault.log" 2>&1
    code=$?
    set -e
    took=$(( $(date +%s) - start ))
    cat "$tmp/fault.log"
    [ "$code" -ne 0 ] && [ "$code" -ne 124 ] || { echo "FAIL: exit code $code (124: timed out, a hang)"; exit 1; }
    grep -q "salsa: rank 1 of 2 failed: SALSA_MPI_FAIL_RANK=1: rank 1 fails on purpose in distributed loop 3" \
      "$tmp/fault.log" || { echo "FAIL: no message naming rank 1 and its error"; exit 1; }
    [ "$took" -le 30 ] || { echo "FAIL: took $took s"; exit 1; }
    echo "rank 1 failed; the job ended with code $code after $took s"
    # A rank that dies without a word: mpirun ends the job.
    set +e
    SALSA_MPI_FAIL_RANK=1 SALSA_MPI_FAIL_MODE=exit timeout 60 "${mpi[@]}" -np 2 -x SALSA_MPI_FAIL_RANK \
      -x SALSA_MPI_FAIL_MODE "$salsa" "${tiny_reinforce[@]}" --episodes 40 --threads 1 --out "$tmp/died" \
      >"$tmp/died.log" 2>&1
    code=$?
    set -e
    [ "$code" -ne 0 ] && [ "$code" -ne 124 ] || { cat "$tmp/died.log"; echo "FAIL: exit code $code after a rank died"; exit 1; }
    echo "a rank that died ended the job with code $code"
    [ -f "$tmp/failed/train_state.bin" ] || { echo "FAIL: no checkpoint kept"; exit 1; }
    "${mpi[@]}" -np 2 "$salsa" "${tiny_reinforce[@]}" --episodes 40 --threads 1 --checkpoint-every 1 --resume \
      --out "$tmp/failed" >"$tmp/resume.log" 2>&1 || { cat "$tmp/resume.log"; exit 1; }
    same_files "$tmp/straight" "$tmp/failed" config.json ;;
  *)
    echo "unknown case $case_name"; exit 2 ;;
esac
