#!/usr/bin/env python3
"""Where an exploration's distance goes, from the run folders `robot-agent explore --out DIR`
leaves behind (coverage.csv with x_m,y_m, and metrics.json).

For each folder, and as means per (world, planner):
  - tail90 / tail95: the share of the distance driven after the robot had seen 90 % / 95 % of
    what it saw in the end (the clean-up of what was left behind);
  - revisit: the share of the distance spent on moves that end where the robot already stood
    (within 0.5 m of an earlier stop) — backtracking counted by place, which, unlike
    `retraced_m` (the same viewpoint-graph edge again), also counts a return along a
    different edge of a dense graph;
  - retraced: `retraced_m` / distance from metrics.json, for comparison.

usage: where-distance-goes.py RUN_DIR [RUN_DIR ...]
"""

import csv
import json
import math
import statistics
import sys
from collections import defaultdict
from pathlib import Path

SAME_PLACE_M = 0.5


def analyse(run: Path) -> dict:
    try:
        rows = list(csv.DictReader(open(run / "coverage.csv")))
        metrics = json.load(open(run / "metrics.json"))
    except (OSError, ValueError) as e:
        raise SystemExit(f"{run}: not a finished `explore --out` folder ({e})")
    if not rows or "x_m" not in rows[0]:
        raise SystemExit(f"{run}: coverage.csv has no x_m,y_m columns (an older robot-agent?)")
    try:
        dist = [float(r["distance_m"]) for r in rows]
        cov = [float(r["coverage"]) for r in rows]
        pts = [(float(r["x_m"]), float(r["y_m"])) for r in rows]
        world, planner, seed = metrics["world"], metrics["planner"], metrics["seed"]
        retraced_m = float(metrics["retraced_m"])
    except (KeyError, TypeError, ValueError) as e:
        raise SystemExit(f"{run}: malformed coverage.csv or metrics.json ({e!r})")
    total, final = dist[-1], cov[-1]
    share = lambda m: m / total if total > 0 else 0.0  # noqa: E731

    def after(part: float) -> float:
        """Share of the distance driven after `part` of the final coverage was reached."""
        reached = next(d for d, c in zip(dist, cov) if c >= part * final)
        return share(total - reached)

    # Earlier stops bucketed on a 0.5 m grid: a move's end is checked against the stops in
    # its bucket and the eight around it.
    cells = defaultdict(list)
    revisit = 0.0
    for i, (x, y) in enumerate(pts):
        cx, cy = math.floor(x / SAME_PLACE_M), math.floor(y / SAME_PLACE_M)
        near = (
            (px, py)
            for ox in (-1, 0, 1)
            for oy in (-1, 0, 1)
            for (px, py) in cells[(cx + ox, cy + oy)]
        )
        if i > 0 and any(math.hypot(x - px, y - py) < SAME_PLACE_M for px, py in near):
            revisit += dist[i] - dist[i - 1]
        cells[(cx, cy)].append((x, y))
    return {
        "world": world,
        "planner": planner,
        "seed": seed,
        "distance_m": total,
        "tail90": after(0.90),
        "tail95": after(0.95),
        "revisit": share(revisit),
        "retraced": share(retraced_m),
    }


def main() -> None:
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    runs = [analyse(Path(d)) for d in sys.argv[1:]]
    groups = defaultdict(list)
    for r in runs:
        groups[(r["world"], r["planner"])].append(r)
    print("| world | planner | runs | distance (m) | after 90 % | after 95 % | revisit | retraced |")
    print("|---|---|---|---|---|---|---|---|")
    for (world, planner), rs in sorted(groups.items()):
        mean = lambda k: statistics.mean(r[k] for r in rs)  # noqa: E731
        print(
            f"| {world} | {planner} | {len(rs)} | {mean('distance_m'):.1f} | "
            f"{100 * mean('tail90'):.1f} % | {100 * mean('tail95'):.1f} % | "
            f"{100 * mean('revisit'):.1f} % | {100 * mean('retraced'):.1f} % |"
        )


if __name__ == "__main__":
    main()
