#!/usr/bin/env python3
"""Reads a recording of `robot-agent explore|run --record FILE.mcap` with the Python `mcap` +
`mcap-ros2-support` readers (independent of our writer): profile `ros2`, every channel a
`ros2msg` schema with `cdr` messages, every message decoded, the channels a run must have
present with at least one message each, and values that make sense (grids of width × height
cells, goals and markers in frame `map`, JSON status lines).

Optionally renders the last frame to a PNG (numpy + zlib, no plotting library): the recorded
belief (unknown grey, free white, occupied black), the robot's track from /tf (a dark red line), the
global graph's viewpoints in their community colours and the last goal (red).

Usage: mcap_run.py FILE.mcap [--png OUT.png]
Prints {"messages": {topic: count}} and exits 1 on the first failed check.
"""
import json
import struct
import sys
import zlib

import numpy as np
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

REQUIRED = {
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/goal_pose": "geometry_msgs/msg/PoseStamped",
    "/fare/global_graph": "visualization_msgs/msg/MarkerArray",
    "/fare/plan": "nav_msgs/msg/Path",
    "/fare/status": "std_msgs/msg/String",
}


def fail(msg):
    print("FAIL:", msg, file=sys.stderr)
    sys.exit(1)


def write_png(path, rgb):
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    open(path, "wb").write(png)


def render(path, grid, track, markers, goal):
    w, h = grid.info.width, grid.info.height
    res, ox, oy = grid.info.resolution, grid.info.origin.position.x, grid.info.origin.position.y
    cells = np.frombuffer(bytes(np.array(grid.data, dtype=np.int8).tobytes()), dtype=np.int8).reshape(h, w)
    img = np.full((h, w, 3), 160, dtype=np.uint8)
    img[cells == 0] = 255
    img[cells == 100] = 0
    scale = max(2, 1000 // max(w, h))
    img = img.repeat(scale, 0).repeat(scale, 1)

    def dot(x, y, colour, r):
        i = int((x - ox) / res * scale)
        j = int((y - oy) / res * scale)
        img[max(0, j - r):j + r + 1, max(0, i - r):i + r + 1] = colour

    for m in markers:
        if m.ns == "fare/viewpoints":
            for p, c in zip(m.points, m.colors):
                dot(p.x, p.y, (int(c.r * 255), int(c.g * 255), int(c.b * 255)), max(1, scale))
    for (xa, ya), (xb, yb) in zip(track, track[1:]):  # the track as a dark red line
        n = max(1, int(max(abs(xb - xa), abs(yb - ya)) / res))
        for k in range(n + 1):
            dot(xa + (xb - xa) * k / n, ya + (yb - ya) * k / n, (110, 0, 0), 0)
    if goal is not None:
        dot(goal[0], goal[1], (255, 0, 0), 2 * scale + 1)
    write_png(path, img[::-1].copy())  # row 0 of the grid is the bottom


def main(argv):
    if len(argv) not in (2, 4) or (len(argv) == 4 and argv[2] != "--png"):
        print(__doc__, file=sys.stderr)
        return 2
    counts, last = {}, {}
    track = []
    with open(argv[1], "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        if reader.get_header().profile != "ros2":
            fail(f"profile {reader.get_header().profile!r}")
        channels = {c.topic: c for c in reader.get_summary().channels.values()}
        for topic in REQUIRED:
            if topic not in channels:
                fail(f"no channel {topic}; channels: {sorted(channels)}")
        for schema, channel, message, m in reader.iter_decoded_messages():
            t = channel.topic
            if schema.encoding != "ros2msg" or channel.message_encoding != "cdr":
                fail(f"{t}: schema encoding {schema.encoding}, message encoding {channel.message_encoding}")
            if t in REQUIRED and schema.name != REQUIRED[t]:
                fail(f"{t}: schema {schema.name}, want {REQUIRED[t]}")
            counts[t] = counts.get(t, 0) + 1
            last[t] = m
            if t == "/map":
                if len(m.data) != m.info.width * m.info.height or m.header.frame_id != "map":
                    fail(f"/map: {len(m.data)} cells for {m.info.width} x {m.info.height}, frame {m.header.frame_id!r}")
            elif t == "/tf":
                for tr in m.transforms:
                    if tr.child_frame_id == "base_link":
                        track.append((tr.transform.translation.x, tr.transform.translation.y))
            elif t == "/goal_pose" and m.header.frame_id != "map":
                fail(f"/goal_pose in frame {m.header.frame_id!r}")
            elif t == "/fare/global_graph":
                for mk in m.markers:
                    if mk.action == 0 and (mk.header.frame_id != "map" or (mk.colors and len(mk.colors) != len(mk.points))):
                        fail(f"marker {mk.ns}: frame {mk.header.frame_id!r}, {len(mk.points)} points, {len(mk.colors)} colours")
            elif t in ("/fare/status", "/fare/guidance_events"):
                json.loads(m.data)
    for topic in REQUIRED:
        if counts.get(topic, 0) == 0:
            fail(f"{topic}: no messages")
    if len(argv) == 4:
        g = last["/goal_pose"].pose.position
        render(argv[3], last["/map"], track, last["/fare/global_graph"].markers, (g.x, g.y))
    print(json.dumps({"messages": counts}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
