#!/usr/bin/env bash
# The whole test suite (the README's test command runs it after setup.sh):
#   1. the Release suite in build/ (built by setup.sh), format check and
#      install check included;
#   2. with SALSA_SANITIZE_SUITE=1, the sanitizer suite: the same tests built
#      with ASan + UBSan (-DSALSA_SANITIZE=ON, any report fails the test) in
#      build-sanitize/. It is off by default until a full run of it has been
#      verified to pass within CI's time limit (docs/CONVENTIONS.md).
#   env: SALSA_BUILD_DIR (default build), SALSA_JOBS (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${SALSA_BUILD_DIR:-build}"
jobs="${SALSA_JOBS:-2}"
ctest --test-dir "$build_dir" -j"$jobs" --output-on-failure
[ "${SALSA_SANITIZE_SUITE:-0}" = 1 ] || exit 0

echo "test: building the sanitizer suite (ASan + UBSan) in build-sanitize" >&2
launcher=$(sed -n 's/^CMAKE_CXX_COMPILER_LAUNCHER:[A-Z]*=//p' "$build_dir/CMakeCache.txt" 2>/dev/null || true)
# CMakeLists.txt builds SALSA_SANITIZE at -O1 without -g (docs/CONVENTIONS.md).
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSALSA_SANITIZE=ON \
  ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"} >/dev/null
cmake --build build-sanitize -j"$jobs"
# halt_on_error: the first report fails the test; detect_leaks: leaks are reports too.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
ctest --test-dir build-sanitize -j"$jobs" --output-on-failure
