#!/usr/bin/env bash
# ThreadSanitizer on the rollout and trainer tests (issue 10): the parallel
# episode loop, the parallel REINFORCE update and the search trainers' rollouts.
#
#   bash scripts/tsan.sh            # clang + LLVM libomp + Archer (the supported way)
#   bash scripts/tsan.sh --gcc      # GCC + libgomp, for the record: libgomp is not
#                                   # instrumented, so TSan misses its barriers
#
# Builds into build-tsan (build-tsan-gcc with --gcc) at -O1 and runs the
# `rl:` and `train:` ctest entries with halt_on_error; any report fails a test.
# Needs clang and libomp-dev (scripts/setup.sh does not install them: this is
# not part of CI, see docs/CONVENTIONS.md, "Sanitizers").
#   env: SALSA_JOBS (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${SALSA_JOBS:-2}"
compiler=clang
[ "${1:-}" = --gcc ] && compiler=gcc
[ $# -le 1 ] || { echo "tsan.sh: at most one option, --gcc (see the header)" >&2; exit 2; }
if [ "$compiler" = clang ]; then
  dir=build-tsan
  cxx=$(command -v clang++ || true)
  archer=$(ls /usr/lib/llvm-*/lib/libarcher.so 2>/dev/null | tail -1 || true)
  [ -n "$cxx" ] || { echo "tsan.sh: clang++ is missing (apt-get install clang libomp-dev)" >&2; exit 2; }
  [ -n "$archer" ] || { echo "tsan.sh: libarcher.so is missing (apt-get install libomp-dev)" >&2; exit 2; }
  export OMP_TOOL_LIBRARIES="$archer"  # Archer: OpenMP's happens-before edges for TSan
  export TSAN_OPTIONS="halt_on_error=1:ignore_noninstrumented_modules=1"
else
  dir=build-tsan-gcc
  cxx=g++
  export TSAN_OPTIONS="halt_on_error=1"
fi
launcher=$(sed -n 's/^CMAKE_CXX_COMPILER_LAUNCHER:[A-Z]*=//p' build/CMakeCache.txt 2>/dev/null || true)
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSALSA_TSAN=ON -DCMAKE_CXX_COMPILER="$cxx" \
  -DSALSA_MPI=OFF ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"} >/dev/null
cmake --build "$dir" -j"$jobs" --target salsa_rl_tests salsa_train_tests
ctest --test-dir "$dir" -j"$jobs" -R '^(rl|train):' --no-tests=error --output-on-failure
