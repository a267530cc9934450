#!/usr/bin/env bash
# The README's real-map table: greedy and fare on every map under a folder (one map.yaml per
# subfolder), release build, one explore per map and planner; prints a Markdown table.
#   scripts/real-maps-table.sh [MAPS_DIR (maps/real)] [PLANNERS (greedy,fare)]
set -euo pipefail
cd "$(dirname "$0")/.."
maps=${1:-maps/real}
planners=${2:-greedy,fare}
target=${CARGO_TARGET_DIR:-target}
cargo build --release -p fare-robot-agent --bin robot-agent
out=$(mktemp -d)
for yaml in "$maps"/*/map.yaml; do
  name=$(basename "$(dirname "$yaml")")
  for p in ${planners//,/ }; do
    "$target/release/robot-agent" --log warn explore --quiet --world "$yaml" --planner "$p" \
      --out "$out/$name-$p" >/dev/null
  done
done
python3 - "$out" "$maps" "$planners" <<'PY'
import json, re, sys, pathlib
out, maps, planners = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), sys.argv[3].split(",")
print("| map | size (m) | m/px | observable m² | planner | done | coverage | distance (m) | steps | decision ms mean | p95 |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for yaml in sorted(maps.glob("*/map.yaml")):
    name = yaml.parent.name
    res = re.search(r"^resolution:\s*([0-9.eE+-]+)", yaml.read_text(), re.M).group(1)
    for p in planners:
        m = json.loads((out / f"{name}-{p}" / "metrics.json").read_text())
        w, h = m["map_size_m"]
        print(f"| {name} | {w:.1f} × {h:.1f} | {float(res):g} | {m['observable_m2']:.0f} | {p} | "
              f"{m['done_reason']} | {100 * m['coverage']:.1f} % | {m['distance_m']:.0f} | {m['steps']} | "
              f"{m['decision_ms_mean']:.2f} | {m['decision_ms_p95']:.2f} |")
PY
rm -rf "$out"
