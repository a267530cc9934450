#!/usr/bin/env python3
"""A stand-in for the ROS 2 side of an rmw_zenoh system, for fare-ros2's wire test.

It plays slam_toolbox + a TF broadcaster + Nav2's goal subscriber the way rmw_zenoh does
(keys, 33-byte attachments, @ros2_lv tokens, AdvancedPublisher for the transient-local map),
using only eclipse-zenoh 1.10.2, rosbags and the rclpy wheels (for decoding goals):

1. listens on tcp/127.0.0.1:PORT (peer, no multicast), publishes a real 0.05 m map as a
   TRANSIENT_LOCAL OccupancyGrid *before* the agent exists, writes its cells to
   OUT/map_cells.bin, and prints `READY {json}`;
2. once the agent's subscription token for /tf appears (as slam_toolbox waits for a
   subscriber), publishes on /tf, every 0.2 s: a sample without attachment, one with an
   unknown encapsulation, then a good map→odom + odom→base_link;
3. collects the goals on /goal_pose and, after GOALS of them (or TIMEOUT seconds), checks their
   attachments, sequence numbers, payloads and the agent's graph tokens, writes
   OUT/standin_report.json and exits 0 if every check passed.

Usage: rmw_standin.py PORT MAP_YAML OUT GOALS TIMEOUT [MODE]

MODE `node` (default: fare-ros2's wire test, whose node sends goal i at the robot pose + i m
in x) or `agent` (`robot-agent run --io ros2` plans its own goals: the map shows only the
cells within 3 m of the robot, as SLAM's first map does; each goal must lie inside the map,
in frame `map`, with a unit quaternion; the agent's marker publisher token must exist).
"""
import json
import math
import os
import sys
import time

from ros_env import reexec_with_ros_env

reexec_with_ros_env()

import numpy as np  # noqa: E402
import zenoh  # noqa: E402
import zenoh.ext as ze  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

TS = get_typestore(Stores.ROS2_JAZZY)
DOMAIN = 0
HASH = {t: TS.hash_rihs01(t) for t in
        ["nav_msgs/msg/OccupancyGrid", "tf2_msgs/msg/TFMessage", "geometry_msgs/msg/PoseStamped",
         "visualization_msgs/msg/MarkerArray"]}
# what the agent publishes the robot pose through (the Rust test resolves the same chain)
MAP_ODOM = (1.0, 2.0, math.pi / 2)
ODOM_BASE = (3.0, 0.5, 0.0)


def robot_xy():
    """Where map → odom → base_link puts the robot."""
    x = MAP_ODOM[0] + math.cos(MAP_ODOM[2]) * ODOM_BASE[0] - math.sin(MAP_ODOM[2]) * ODOM_BASE[1]
    y = MAP_ODOM[1] + math.sin(MAP_ODOM[2]) * ODOM_BASE[0] + math.cos(MAP_ODOM[2]) * ODOM_BASE[1]
    return x, y


def dds(t):
    pkg, _, name = t.split("/")
    return f"{pkg}::msg::dds_::{name}_"


def key(topic, t):
    return f"{DOMAIN}/{topic}/{dds(t)}/{HASH[t]}"


def load_map(yaml_path):
    """map_server's trinary rule: p = (255 - v) / 255 (negate 0); > occupied → 100,
    < free → 0, else -1; image row 0 is the top, grid row 0 the bottom."""
    conf = {}
    for line in open(yaml_path):
        line = line.split("#", 1)[0].strip()
        if ":" in line:
            k, v = line.split(":", 1)
            conf[k.strip()] = v.strip()
    img_path = os.path.join(os.path.dirname(yaml_path), conf["image"])
    raw = open(img_path, "rb").read()
    tokens, pos = [], 0
    while len(tokens) < 4:  # P5, width, height, maxval; comments start with '#'
        while raw[pos:pos + 1].isspace():
            pos += 1
        if raw[pos:pos + 1] == b"#":
            pos = raw.index(b"\n", pos) + 1
            continue
        end = pos
        while not raw[end:end + 1].isspace():
            end += 1
        tokens.append(raw[pos:end].decode())
        pos = end
    pos += 1
    assert tokens[0] == "P5" and tokens[3] == "255", tokens
    w, h = int(tokens[1]), int(tokens[2])
    pix = np.frombuffer(raw[pos:pos + w * h], dtype=np.uint8).reshape(h, w)[::-1]
    p = (255.0 - pix) / 255.0
    data = np.full((h, w), -1, dtype=np.int8)
    data[p > float(conf["occupied_thresh"])] = 100
    data[p < float(conf["free_thresh"])] = 0
    origin = [float(x) for x in conf["origin"].strip("[]").split(",")]
    return w, h, float(conf["resolution"]), origin, data.reshape(-1)


def quat_yaw(yaw):
    Q = TS.types["geometry_msgs/msg/Quaternion"]
    return Q(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def main(port, map_yaml, out, n_goals, timeout, mode="node"):
    n_goals, timeout = int(n_goals), float(timeout)
    t_end = time.monotonic() + timeout
    T = TS.types
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("timestamping/enabled", "true")
    session = zenoh.open(conf)
    zid = str(session.zid())
    gid = bytes(range(16))
    tokens = []

    def token(k):
        tokens.append(session.liveliness().declare_token(k))

    node = f"@ros2_lv/{DOMAIN}/{zid}/0/0/NN/%/%/slam_toolbox"
    token(node)
    ep = lambda eid, kind, topic, t, qos: token(  # noqa: E731
        f"@ros2_lv/{DOMAIN}/{zid}/0/{eid}/{kind}/%/%/slam_toolbox/%{topic}/{dds(t)}/{HASH[t]}/{qos}")

    # 1. the map, latched, before the agent starts (rmw_zenoh's TRANSIENT_LOCAL + RELIABLE)
    w, h, res, origin, cells = load_map(map_yaml)
    if mode == "agent":
        # SLAM's map early on: only what the robot has seen, within 3 m of where TF puts it
        x0, y0 = robot_xy()
        gx = origin[0] + (np.arange(w) + 0.5) * res
        gy = origin[1] + (np.arange(h) + 0.5) * res
        near = (gx[None, :] - x0) ** 2 + (gy[:, None] - y0) ** 2 <= 9.0
        cells = np.where(near.reshape(-1), cells, -1).astype(np.int8)
    open(os.path.join(out, "map_cells.bin"), "wb").write(cells.astype(np.int8).tobytes())
    grid = T["nav_msgs/msg/OccupancyGrid"](
        header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=100, nanosec=0), frame_id="map"),
        info=T["nav_msgs/msg/MapMetaData"](
            map_load_time=T["builtin_interfaces/msg/Time"](sec=100, nanosec=0), resolution=res, width=w, height=h,
            origin=T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=origin[0], y=origin[1], z=0.0), orientation=quat_yaw(origin[2]))),
        data=cells)
    map_pub = ze.declare_advanced_publisher(
        session, key("map", "nav_msgs/msg/OccupancyGrid"),
        cache=ze.CacheConfig(max_samples=1),
        sample_miss_detection=ze.MissDetectionConfig(sporadic_heartbeat=0.5),
        publisher_detection=True, reliability=zenoh.Reliability.RELIABLE)
    ep(1, "MP", "map", "nav_msgs/msg/OccupancyGrid", ":1:,1:,:,:,,")
    att = lambda seq: ze.z_serialize((ze.Int64(seq), ze.Int64(time.time_ns()), gid))  # noqa: E731
    map_pub.put(bytes(TS.serialize_cdr(grid, "nav_msgs/msg/OccupancyGrid")), attachment=att(1))

    # the graph as the agent shows it, and its goals
    graph = set()

    def on_token(sample):
        k = str(sample.key_expr)
        if sample.kind == zenoh.SampleKind.PUT:
            graph.add(k)
        else:
            graph.discard(k)

    lv = session.liveliness().declare_subscriber(f"@ros2_lv/{DOMAIN}/**", on_token, history=True)
    goals = []
    goal_sub = session.declare_subscriber(
        key("goal_pose", "geometry_msgs/msg/PoseStamped"),
        lambda s: goals.append((s.payload.to_bytes(), None if s.attachment is None else s.attachment.to_bytes(), time.time_ns())))
    ep(2, "MS", "goal_pose", "geometry_msgs/msg/PoseStamped", "::,10:,:,:,,")
    tf_pub = session.declare_publisher(key("tf", "tf2_msgs/msg/TFMessage"))
    ep(3, "MP", "tf", "tf2_msgs/msg/TFMessage", "::,100:,:,:,,")
    print("READY " + json.dumps({"zid": zid, "width": w, "height": h, "resolution": res, "origin": origin}), flush=True)

    # 2. /tf once the agent subscribes (its MS token on %tf)
    def agent(kind, topic):
        mangled = topic.replace("/", "%")
        return [k for k in graph if f"/{kind}/" in k and "/fare_agent/" in k and f"/%{mangled}/" in k]

    while not agent("MS", "tf") and time.monotonic() < t_end:
        time.sleep(0.05)

    def tf(parent, child, xyyaw):
        x, y, yaw = xyyaw
        return T["geometry_msgs/msg/TransformStamped"](
            header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=101, nanosec=0), frame_id=parent),
            child_frame_id=child,
            transform=T["geometry_msgs/msg/Transform"](
                translation=T["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0), rotation=quat_yaw(yaw)))

    tf_msg = T["tf2_msgs/msg/TFMessage"](transforms=[tf("map", "odom", MAP_ODOM), tf("odom", "base_link", ODOM_BASE)])
    tf_bytes = bytes(TS.serialize_cdr(tf_msg, "tf2_msgs/msg/TFMessage"))
    seq = 0
    while len(goals) < n_goals and time.monotonic() < t_end:
        tf_pub.put(tf_bytes)  # no attachment: must be refused
        seq += 1
        tf_pub.put(b"\x00\x07\x00\x00" + tf_bytes[4:], attachment=att(seq))  # unknown encapsulation
        seq += 1
        tf_pub.put(tf_bytes, attachment=att(seq))
        time.sleep(0.2)

    # 3. checks
    from rclpy.serialization import deserialize_message
    from geometry_msgs.msg import PoseStamped

    failures = []
    bx = MAP_ODOM[0] + math.cos(MAP_ODOM[2]) * ODOM_BASE[0] - math.sin(MAP_ODOM[2]) * ODOM_BASE[1]
    by = MAP_ODOM[1] + math.sin(MAP_ODOM[2]) * ODOM_BASE[0] + math.cos(MAP_ODOM[2]) * ODOM_BASE[1]
    byaw = MAP_ODOM[2] + ODOM_BASE[2]
    seqs, gids = [], set()
    for i, (payload, attachment, t_rx) in enumerate(goals[:n_goals]):
        if attachment is None or len(attachment) != 33:
            failures.append(f"goal {i}: attachment {attachment!r}")
            continue
        s, ts, g = ze.z_deserialize(tuple[ze.Int64, ze.Int64, bytes], zenoh.ZBytes(attachment))
        seqs.append(int(s))
        gids.add(bytes(g))
        if abs(int(ts) - t_rx) > 60e9:
            failures.append(f"goal {i}: source timestamp {int(ts)} is {abs(int(ts) - t_rx) / 1e9:.1f} s from now")
        a = TS.deserialize_cdr(payload, "geometry_msgs/msg/PoseStamped")
        b = deserialize_message(payload, PoseStamped)
        for m, who in ((a, "rosbags"), (b, "rclpy")):
            p, q = m.pose.position, m.pose.orientation
            yaw = 2 * math.atan2(q.z, q.w)
            if mode == "agent":
                inside = origin[0] <= p.x <= origin[0] + w * res and origin[1] <= p.y <= origin[1] + h * res
                unit = abs(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1.0) < 1e-9
                if m.header.frame_id != "map" or not inside or not unit:
                    failures.append(f"goal {i} ({who}): frame {m.header.frame_id!r} at ({p.x}, {p.y}), "
                                    f"quaternion {q}: want inside the map, frame map, unit quaternion")
            elif m.header.frame_id != "map" or abs(p.x - (bx + i)) > 1e-9 or abs(p.y - by) > 1e-9 or abs(yaw - byaw) > 1e-9:
                failures.append(f"goal {i} ({who}): frame {m.header.frame_id!r} at ({p.x}, {p.y}, yaw {yaw}), "
                                f"want map ({bx + i}, {by}, yaw {byaw})")
    if len(goals) < n_goals:
        failures.append(f"received {len(goals)} goals, want {n_goals}")
    if seqs != list(range(1, len(seqs) + 1)):
        failures.append(f"sequence numbers {seqs}, want 1, 2, 3, …")
    if len(gids) > 1:
        failures.append(f"{len(gids)} different GIDs from one publisher")

    def parts_ok(k, n):
        p = k.split("/")
        return len(p) == n and all(p)

    nodes = [k for k in graph if k.endswith("/NN/%/%/fare_agent")]
    want_eps = {("MS", "map", "nav_msgs/msg/OccupancyGrid"), ("MS", "tf", "tf2_msgs/msg/TFMessage"),
                ("MP", "goal_pose", "geometry_msgs/msg/PoseStamped")}
    if mode == "agent":
        want_eps.add(("MP", "fare/global_graph", "visualization_msgs/msg/MarkerArray"))
    found = {}
    for kind, topic, t in want_eps:
        ks = agent(kind, topic)
        good = [k for k in ks if parts_ok(k, 13) and k.split("/")[10] == dds(t) and k.split("/")[11] == HASH[t]
                and len(k.split("/")[12].split(":")) == 6]
        found[f"{kind} /{topic}"] = good
        if len(good) != 1:
            failures.append(f"agent token {kind} /{topic}: {ks}")
    if len(nodes) != 1 or not parts_ok(nodes[0], 9):
        failures.append(f"agent node token: {nodes}")
    agent_zids = {k.split("/")[2] for k in nodes + sum(found.values(), [])}
    if len(agent_zids) != 1:
        failures.append(f"agent tokens from {len(agent_zids)} sessions")
    map_qos = (found.get("MS /map") or ["////////////"])[0].split("/")[12]
    if map_qos.split(":")[1] != "1":
        failures.append(f"agent's /map subscription is not transient-local: {map_qos}")

    report = {"goals": len(goals), "sequence_numbers": seqs, "tf_batches": seq // 2,
              "graph_tokens": sorted(graph), "failures": failures}
    json.dump(report, open(os.path.join(out, "standin_report.json"), "w"), indent=1)
    print("DONE " + json.dumps({"goals": len(goals), "failures": len(failures)}), flush=True)
    for f in failures:
        print("FAIL:", f, file=sys.stderr)
    lv.undeclare()
    goal_sub.undeclare()
    session.close()
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) not in (6, 7):
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:]))
