#!/usr/bin/env bash
# ctest's install check: installs the build into a temporary prefix, then
# configures and builds one examples/NAME/ project against it through
# find_package(salsa), and runs its program NAME (each example builds one
# program named after its folder, which exits 0 only when its own checks pass).
#   usage: bash scripts/test_example.sh BUILD_DIR EXAMPLE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
example=$(cd "$2" && pwd)
name=$(basename "$example")
work="$build/test_tmp/install-$name"
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
launcher=$(sed -n 's/^CMAKE_CXX_COMPILER_LAUNCHER:[A-Z]*=//p' "$build/CMakeCache.txt")
cmake -S "$example" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"} >/dev/null
cmake --build "$work/build" -j2 >/dev/null
"$work/build/$name" "$work/out"
echo "install: examples/$name built against $work/prefix and passed"
rm -rf "$work"
