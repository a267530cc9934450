#!/usr/bin/env bash
# Explores the first N DungeonMaps in a folder with each planner and fails unless every run
# ends "complete". Used by CI with the benchmark maps; the product itself ships no maps.
#   scripts/dungeon-check.sh DIR [N]
set -euo pipefail
cd "$(dirname "$0")/.."
dir=$1
n=${2:-5}
target=${CARGO_TARGET_DIR:-target}
bin="$target/debug/robot-agent"
[ -x "$bin" ] || cargo build -p fare-robot-agent --bin robot-agent
out=$(mktemp -d)
fail=0
for map in $(ls "$dir"/*.png | sort | head -n "$n"); do
  for planner in nearest greedy tare dsvp; do
    run="$out/$(basename "$map" .png)-$planner"
    line=$("$bin" --log warn explore --quiet --world "$map" --planner "$planner" --out "$run")
    echo "$line"
    grep -q '"done_reason": "complete"' "$run/metrics.json" || fail=1
  done
done
rm -rf "$out"
exit $fail
