#!/usr/bin/env bash
# Formats every C++ source of the tree with .clang-format (Debian's clang-format).
#   usage: bash scripts/format.sh          rewrite the files in place
#          bash scripts/format.sh --check  list the files that differ; exit 1 if any does
set -euo pipefail
cd "$(dirname "$0")/.."
cf=$(command -v clang-format || true)
[ -n "$cf" ] || { echo "format: clang-format is not installed (apt-get install clang-format)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' 2>/dev/null || find include src tests benchmarks examples -name '*.[ch]pp')
if [ "${1:-}" = "--check" ]; then
  bad=0
  for f in "${files[@]}"; do
    if ! "$cf" --style=file "$f" | cmp -s - "$f"; then echo "format: $f differs from .clang-format (run bash scripts/format.sh)"; bad=1; fi
  done
  [ $bad = 0 ] && echo "format: ${#files[@]} files match .clang-format"
  exit $bad
fi
"$cf" --style=file -i "${files[@]}"
