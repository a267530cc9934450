#!/usr/bin/env bash
# Our Louvain against networkx's on the same ~130 m x 100 m viewpoint graph, in one run.
#   scripts/bench-communities.sh [REPEAT]
set -euo pipefail
cd "$(dirname "$0")/.."
repeat=${1:-5}
target=${CARGO_TARGET_DIR:-target}
[ -x .venv/bin/python ] || { python3 -m venv .venv; .venv/bin/pip install --quiet networkx==3.6.1; }
cargo build --release -p fare-robot-agent --bin robot-agent
out=$(mktemp -d)
for world in indoor forest warehouse; do
  "$target/release/robot-agent" --log warn graph --world "$world" --size large --steps 100000 --out "$out/$world"
  .venv/bin/python tests/python/nx_check.py bench "$target/release/robot-agent" "$out/$world/graph.json" "$repeat"
done
rm -rf "$out"
