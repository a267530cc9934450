#!/usr/bin/env python3
"""Independent checks of fare-ros2's bytes, run by the crate's Rust tests.

The oracles are implementations that share no code with ours:
- rosbags (pure Python CDR, RIHS01 hashes) for byte-exact serialisation, big-endian bytes and
  TFMessage (which has no PyPI wheel);
- the ROS 2 Kilted wheels (rclpy + rmw_fastrtps_cpp: the real rosidl typesupport, Fast-CDR)
  for decoding our bytes, producing bytes with uninitialised padding, and the type-description
  JSON files that carry the official type hashes;
- eclipse-zenoh's z_serialize for the attachment;
- mcap + mcap-ros2-support for reading recordings.

Subcommands (each reads a JSON file written by the Rust test, may write one back, prints what
failed and exits 1 on any failure):
  cdr FIXTURES OUT     fixtures: [{"type", "value", "cdr": hex}]
  hashes TYPES         types: {"pkg/msg/T": "RIHS01_..."}
  attachment CASES     cases: [{"seq", "ts", "gid": hex, "bytes": hex}]
  mcap FILE EXPECTED   expected: {"topic": {"type": T, "values": [value, ...]}}

Values are the JSON that serde_json makes of the Rust structs: ROS field names, int8[] as
bytes 0..255 (serde_bytes), uint8[] as numbers.
"""
import json
import os
import sys

from ros_env import reexec_with_ros_env

reexec_with_ros_env()

import importlib  # noqa: E402

import numpy as np  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402
from rosbags.typesys.store import Nodetype  # noqa: E402

TS = get_typestore(Stores.ROS2_KILTED)
NO_WHEEL = {"tf2_msgs/msg/TFMessage"}
SIZES = {"bool": 1, "byte": 1, "char": 1, "int8": 1, "uint8": 1, "int16": 2, "uint16": 2,
         "int32": 4, "uint32": 4, "float32": 4, "int64": 8, "uint64": 8, "float64": 8}
DTYPES = {"bool": np.bool_, "byte": np.uint8, "char": np.uint8, "int8": np.int8,
          "uint8": np.uint8, "int16": np.int16, "uint16": np.uint16, "int32": np.int32,
          "uint32": np.uint32, "float32": np.float32, "int64": np.int64, "uint64": np.uint64,
          "float64": np.float64}

errors = []


def fail(msg):
    errors.append(msg)
    print("FAIL:", msg, file=sys.stderr)


def fields(typename):
    return TS.fielddefs[typename][1]


# ---- values: JSON <-> rosbags / rclpy, and a normal form to compare them ------------------

def norm_prim(prim, v):
    if prim == "float32":
        return float(np.float32(v))
    if prim in ("float64",):
        return float(v)
    if prim == "bool":
        return bool(v)
    if prim == "string":
        return str(v)
    if prim == "int8":
        v = int(v)
        return v - 256 if v > 127 else v
    return int(v)


def normalise(typename, value):
    """A nested dict/list form of `value` (JSON, rosbags, rclpy or mcap-ros2 message)."""
    def get(obj, name):
        return obj[name] if isinstance(obj, dict) else getattr(obj, name)

    out = {}
    for name, (nt, desc) in fields(typename):
        v = get(value, name)
        out[name] = norm_field(nt, desc, v)
    return out


def norm_field(nt, desc, v):
    if nt == Nodetype.BASE:
        return norm_prim(desc[0], v)
    if nt == Nodetype.NAME:
        return normalise(desc, v)
    (ent, edesc), _n = desc
    items = list(v)
    if ent == Nodetype.BASE:
        if edesc[0] in ("uint8", "byte") and isinstance(v, (bytes, bytearray)):
            items = list(v)
        return [norm_prim(edesc[0], x) for x in items]
    return [normalise(edesc, x) for x in items]


def to_rosbags(typename, value):
    kwargs = {}
    for name, (nt, desc) in fields(typename):
        v = value[name]
        kwargs[name] = rosbags_field(nt, desc, v)
    return TS.types[typename](**kwargs)


def rosbags_field(nt, desc, v):
    if nt == Nodetype.BASE:
        return norm_prim(desc[0], v)
    if nt == Nodetype.NAME:
        return to_rosbags(desc, v)
    (ent, edesc), _n = desc
    if ent == Nodetype.BASE:
        if edesc[0] == "string":
            return [str(x) for x in v]
        return np.array([norm_prim(edesc[0], x) for x in v], dtype=DTYPES[edesc[0]])
    return [to_rosbags(edesc, x) for x in v]


def rclpy_class(typename):
    pkg, _, name = typename.split("/")
    return getattr(importlib.import_module(pkg + ".msg"), name)


def to_rclpy(typename, value):
    msg = rclpy_class(typename)()
    for name, (nt, desc) in fields(typename):
        v = value[name]
        if nt == Nodetype.BASE:
            setattr(msg, name, norm_prim(desc[0], v))
        elif nt == Nodetype.NAME:
            setattr(msg, name, to_rclpy(desc, v))
        else:
            (ent, edesc), _n = desc
            if ent == Nodetype.BASE:
                vals = [norm_prim(edesc[0], x) for x in v]
                if nt == Nodetype.ARRAY:
                    setattr(msg, name, np.array(vals, dtype=DTYPES[edesc[0]]))
                elif edesc[0] in ("uint8", "byte"):
                    setattr(msg, name, bytes(vals))
                else:
                    setattr(msg, name, vals)
            else:
                setattr(msg, name, [to_rclpy(edesc, x) for x in v])
    return msg


# ---- CDR layout: where the alignment padding is ------------------------------------------

def layout(typename, value, pos, pads):
    for name, (nt, desc) in fields(typename):
        pos = layout_field(nt, desc, value[name], pos, pads)
    return pos


def align(pos, n, pads):
    while pos % n:
        pads.append(pos)
        pos += 1
    return pos


def layout_prim(prim, v, pos, pads):
    if prim == "string":
        pos = align(pos, 4, pads)
        return pos + 4 + len(str(v).encode()) + 1
    size = SIZES[prim]
    return align(pos, size, pads) + size


def layout_field(nt, desc, v, pos, pads):
    if nt == Nodetype.BASE:
        return layout_prim(desc[0], v, pos, pads)
    if nt == Nodetype.NAME:
        return layout(desc, v, pos, pads)
    (ent, edesc), _n = desc
    if nt == Nodetype.SEQUENCE:
        pos = align(pos, 4, pads) + 4
    for x in v:
        pos = layout_prim(edesc[0], x, pos, pads) if ent == Nodetype.BASE else layout(edesc, x, pos, pads)
    return pos


# ---- subcommands ---------------------------------------------------------------------------

def cmd_cdr(fixtures_path, out_path):
    from rclpy.serialization import deserialize_message, serialize_message

    fixtures = json.load(open(fixtures_path))
    results = []
    for i, fx in enumerate(fixtures):
        t, value, ours = fx["type"], fx["value"], bytes.fromhex(fx["cdr"])
        tag = f"#{i} {t}"
        want = normalise(t, value)
        res = {"type": t}
        # 1. rosbags writes the same bytes (both zero the padding)
        theirs = bytes(TS.serialize_cdr(to_rosbags(t, value), t))
        if theirs != ours:
            diff = [j for j in range(max(len(theirs), len(ours))) if theirs[j:j + 1] != ours[j:j + 1]]
            fail(f"{tag}: rosbags bytes differ ({len(theirs)} vs our {len(ours)}), first at {diff[:8]}")
        # 2. rosbags reads our bytes back to the same values
        if normalise(t, TS.deserialize_cdr(ours, t)) != want:
            fail(f"{tag}: rosbags decodes our bytes to other values")
        # 3. our reading of the layout: every padding byte of ours is zero, the length adds up
        pads = []
        end = layout(t, value, 0, pads)
        if end != len(ours) - 4:
            fail(f"{tag}: layout walk ends at {end}, payload body is {len(ours) - 4} bytes")
        if any(ours[4 + p] != 0 for p in pads):
            fail(f"{tag}: a padding byte of ours is not zero")
        res["padding"] = len(pads)
        # 4./5. the real ROS 2 typesupport decodes ours; its own bytes differ only in padding
        if t not in NO_WHEEL:
            cls = rclpy_class(t)
            if normalise(t, deserialize_message(ours, cls)) != want:
                fail(f"{tag}: rclpy decodes our bytes to other values")
            rb = bytes(serialize_message(to_rclpy(t, value)))
            if len(rb) != len(ours):
                fail(f"{tag}: rclpy bytes are {len(rb)} long, ours {len(ours)}")
            else:
                pad_set = {4 + p for p in pads}
                off = [j for j in range(len(rb)) if rb[j] != ours[j] and j not in pad_set]
                if off:
                    fail(f"{tag}: rclpy bytes differ from ours outside padding at {off[:8]}")
            res["rclpy"] = rb.hex()
            res["rclpy_nonzero_padding"] = sum(1 for p in pads if 4 + p < len(rb) and rb[4 + p] != 0)
        # 6. garbage in every padding byte
        g = bytearray(ours)
        for p in pads:
            g[4 + p] = 0xA5
        res["garbage"] = bytes(g).hex()
        # 7. big-endian
        res["big_endian"] = bytes(TS.serialize_cdr(to_rosbags(t, value), t, little_endian=False)).hex()
        results.append(res)
    json.dump(results, open(out_path, "w"))
    return len(fixtures)


def cmd_hashes(types_path):
    ours = json.load(open(types_path))
    # Humble has no hashes on the wire, but equal hashes mean equal definitions (same layout).
    stores = {"humble": get_typestore(Stores.ROS2_HUMBLE), "jazzy": get_typestore(Stores.ROS2_JAZZY), "kilted": TS}
    share = os.path.join(sys.prefix, "share")
    by_wheel = 0
    for t, h in ours.items():
        for name, store in stores.items():
            theirs = store.hash_rihs01(t)
            if theirs != h:
                fail(f"{t}: rosbags {name} hash {theirs}, ours {h}")
        pkg, _, short = t.split("/")
        path = os.path.join(share, pkg, "msg", short + ".json")
        if not os.path.exists(path):
            if t not in NO_WHEEL:
                fail(f"{t}: no type description {path} in the wheels")
            continue
        desc = json.load(open(path))
        wheel = {e["type_name"]: e["hash_string"] for e in desc["type_hashes"]}
        if wheel.get(t) != h:
            fail(f"{t}: wheel type description has {wheel.get(t)}, ours {h}")
        by_wheel += 1
    print(json.dumps({"types": len(ours), "checked_against_wheel_json": by_wheel}))
    return len(ours)


def cmd_attachment(cases_path):
    import zenoh.ext as ze
    cases = json.load(open(cases_path))
    for c in cases:
        want = ze.z_serialize((ze.Int64(c["seq"]), ze.Int64(c["ts"]), bytes.fromhex(c["gid"])))
        if want.to_bytes().hex() != c["bytes"]:
            fail(f"attachment {c}: z_serialize gives {want.to_bytes().hex()}")
        seq, ts, gid = ze.z_deserialize(tuple[ze.Int64, ze.Int64, bytes], want)
        if (int(seq), int(ts), bytes(gid).hex()) != (c["seq"], c["ts"], c["gid"]):
            fail(f"attachment {c}: z_deserialize round trip gives {(seq, ts, gid)}")
    return len(cases)


def cmd_mcap(path, expected_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    expected = json.load(open(expected_path))
    seen = {topic: 0 for topic in expected}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        if header.profile != "ros2":
            fail(f"profile {header.profile!r}, want 'ros2'")
        summary = reader.get_summary()
        topics = {c.topic for c in summary.channels.values()}
        if topics != set(expected):
            fail(f"channels {sorted(topics)}, want {sorted(expected)}")
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            exp = expected.get(channel.topic)
            if exp is None:
                continue
            if schema.name != exp["type"] or schema.encoding != "ros2msg" or channel.message_encoding != "cdr":
                fail(f"{channel.topic}: schema {schema.name}/{schema.encoding}, encoding {channel.message_encoding}")
            i = seen[channel.topic]
            if i >= len(exp["values"]):
                fail(f"{channel.topic}: more messages than written")
                continue
            if normalise(exp["type"], decoded) != normalise(exp["type"], exp["values"][i]):
                fail(f"{channel.topic} message {i}: decoded values differ")
            seen[channel.topic] = i + 1
    for topic, exp in expected.items():
        if seen[topic] != len(exp["values"]):
            fail(f"{topic}: read {seen[topic]} messages, wrote {len(exp['values'])}")
    print(json.dumps({"channels": len(seen), "messages": sum(seen.values())}))
    return sum(seen.values())


def main(argv):
    cmds = {"cdr": cmd_cdr, "hashes": cmd_hashes, "attachment": cmd_attachment, "mcap": cmd_mcap}
    if len(argv) < 2 or argv[1] not in cmds:
        print(__doc__, file=sys.stderr)
        return 2
    n = cmds[argv[1]](*argv[2:])
    if errors:
        print(f"{len(errors)} check(s) failed", file=sys.stderr)
        return 1
    print(f"ok: {n} checked", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
