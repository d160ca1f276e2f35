#!/usr/bin/env bash
# The whole test suite (the README's test command runs it after setup.sh):
#   1. the Release suite in build/ (built by setup.sh), format check and
#      install check included;
#   2. the sanitizer suite: the tests built with ASan + UBSan
#      (-DSALSA_SANITIZE=ON, any report fails the test) in build-sanitize/.
#      SALSA_SANITIZE_SUITE picks how much of it:
#        units (default): the unit tests of the seven library layers (core,
#                 world, agents, nn, rl, train, eval), the part that fits CI's
#                 30 minutes beside the Release suite (docs/CONVENTIONS.md);
#        full:    every entry, cli end-to-end, MPI and install included;
#        0:       none.
#   env: SALSA_BUILD_DIR (default build), SALSA_JOBS (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${SALSA_BUILD_DIR:-build}"
jobs="${SALSA_JOBS:-2}"
ctest --test-dir "$build_dir" -j"$jobs" --output-on-failure --no-tests=error
suite="${SALSA_SANITIZE_SUITE:-units}"
unit_targets=(salsa_core_tests salsa_world_tests salsa_agents_tests salsa_nn_tests salsa_rl_tests
              salsa_train_tests salsa_eval_tests)
case "$suite" in
  0) exit 0 ;;
  units) targets=(--target "${unit_targets[@]}")
         filter=(-R '^(core|world|agents|nn|rl|train|eval):') ;;
  full) targets=(--target salsa salsa-bench "${unit_targets[@]}" salsa_cli_tests)  # all but the micro benchmarks
        filter=() ;;
  *) echo "test: SALSA_SANITIZE_SUITE must be units, full or 0 (got '$suite')" >&2; exit 2 ;;
esac

echo "test: building the sanitizer suite ($suite; ASan + UBSan) in build-sanitize" >&2
launcher=$(sed -n 's/^CMAKE_CXX_COMPILER_LAUNCHER:[A-Z]*=//p' "$build_dir/CMakeCache.txt" 2>/dev/null || true)
# CMakeLists.txt builds SALSA_SANITIZE at -O1 without -g (docs/CONVENTIONS.md).
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSALSA_SANITIZE=ON \
  ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"} >/dev/null
cmake --build build-sanitize -j"$jobs" "${targets[@]}"
# halt_on_error: the first report fails the test; detect_leaks: leaks are reports too.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
ctest --test-dir build-sanitize -j"$jobs" --output-on-failure --no-tests=error "${filter[@]}"
