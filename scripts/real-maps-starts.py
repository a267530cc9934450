#!/usr/bin/env python3
"""Held-out check of the real maps: `explore` from random starts instead of the automatic one.

    scripts/real-maps-starts.py ROBOT_AGENT [MAPS_DIR (maps/real)] [STARTS (5)] [SEED (1000)] [PLANNERS (greedy,fare)]

Starts are drawn uniformly in each map's extent (from its YAML and image size) with the given
seed; the ones `explore` rejects (in a wall, in unknown space, a pocket under 4 m²) are
redrawn, up to 200 draws per map. Prints one Markdown row per map, start and planner.
"""
import json, random, re, struct, subprocess, sys, tempfile, math, pathlib

def image_size(path):
    data = path.read_bytes()
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return struct.unpack(">II", data[16:24])
    tokens, i = [], 0
    while len(tokens) < 3:  # P5/P2 header: magic, width, height (comments allowed)
        while data[i:i + 1].isspace():
            i += 1
        if data[i:i + 1] == b"#":
            i = data.index(b"\n", i)
            continue
        j = i
        while not data[j:j + 1].isspace():
            j += 1
        tokens.append(data[i:j]); i = j
    return int(tokens[1]), int(tokens[2])

def main():
    exe = sys.argv[1]
    maps = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else "maps/real")
    n = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    seed = int(sys.argv[4]) if len(sys.argv) > 4 else 1000
    planners = (sys.argv[5] if len(sys.argv) > 5 else "greedy,fare").split(",")
    rng = random.Random(seed)
    out = pathlib.Path(tempfile.mkdtemp())
    print("| map | start | planner | done | coverage | observable m² | distance (m) | steps | decision ms mean | p95 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for yaml in sorted(maps.glob("*/map.yaml")):
        text = yaml.read_text()
        res = float(re.search(r"^resolution:\s*([0-9.eE+-]+)", text, re.M).group(1))
        ox, oy, yaw = (float(v) for v in re.search(r"^origin:\s*\[([^\]]*)\]", text, re.M).group(1).split(","))
        image = re.search(r"^image:\s*(\S+)", text, re.M).group(1)
        w, h = image_size(yaml.parent / image)
        found, draws = 0, 0
        while found < n and draws < 200:
            draws += 1
            u, v = rng.uniform(0, w * res), rng.uniform(0, h * res)
            x = ox + u * math.cos(yaw) - v * math.sin(yaw)
            y = oy + u * math.sin(yaw) + v * math.cos(yaw)
            rows = []
            for p in planners:
                d = out / f"{yaml.parent.name}-{draws}-{p}"
                r = subprocess.run([exe, "--log", "warn", "explore", "--quiet", "--world", str(yaml),
                                    "--planner", p, "--start", f"{x:.2f},{y:.2f}", "--out", str(d)],
                                   capture_output=True, text=True)
                if r.returncode != 0:
                    if "start" in r.stderr:
                        break  # not a valid start: draw another
                    sys.exit(f"{yaml}: {p} from {x:.2f},{y:.2f} failed: {r.stderr.strip()}")
                m = json.loads((d / "metrics.json").read_text())
                rows.append(f"| {yaml.parent.name} | {x:.1f}, {y:.1f} | {p} | {m['done_reason']} | "
                            f"{100 * m['coverage']:.1f} % | {m['observable_m2']:.0f} | {m['distance_m']:.0f} | "
                            f"{m['steps']} | {m['decision_ms_mean']:.2f} | {m['decision_ms_p95']:.2f} |")
            if len(rows) == len(planners):
                found += 1
                print("\n".join(rows), flush=True)

main()
