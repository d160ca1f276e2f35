#!/usr/bin/env bash
# docs/replay.png, the README's screenshot of `salsa replay` (docs/replay.md):
# the sidewalk salsa of symmetric episode 7 (seed 1: 4 and 3 strategy switches)
# beside social-forces evaluation episode 0, at step 95. Needs build/salsa and chromium.
#   usage: bash scripts/replay_screenshot.sh [OUT.png]
set -euo pipefail
cd "$(dirname "$0")/.."
png="${1:-docs/replay.png}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
build/salsa simulate --scenario symmetric --episodes 8 --seed 1 --trace-detail 7-7 --no-traces \
  --out "$tmp/symmetric" >/dev/null
build/salsa evaluate --robot social-forces --episodes 1 --seed 1 --trace-detail 1 --no-traces \
  --out "$tmp/social-forces" >/dev/null
build/salsa replay "$tmp/symmetric" "$tmp/social-forces" --out "$tmp/page.html" \
  --title "salsa replay: a sidewalk salsa (two CEI pedestrians) and the social forces robot" >/dev/null
chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1400,820 \
  --screenshot="$(realpath -m "$png")" "file://$tmp/page.html#frame=${SALSA_SHOT_FRAME:-95}&size=40" 2>/dev/null
echo "wrote $png"
