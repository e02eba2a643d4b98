#!/usr/bin/env python3
"""Read what `softplan export` wrote with tools softplan did not write, print it as JSON.

    interop.py bag  BAG_DIR     rosbags (AnyReader) + the standard ROS 2 Humble types
    interop.py yaml FILE [goal] PyYAML, built into rosbags' JointTrajectory type
    interop.py npz  FILE        numpy.load
    interop.py record BAG_DIR JSON  write a sensor_msgs/JointState bag with rosbags (as a
                                    robot's recording would be), from {"t", "names", "q", "qd"}

Exit 3 with a note on stderr when a package is missing (the Rust test decides what that
means). Any other failure is a non-zero exit with Python's traceback.
"""

import json
import sys


def need(modules):
    try:
        return [__import__(m) for m in modules]
    except ImportError as e:
        print(f"missing Python package: {e.name}", file=sys.stderr)
        sys.exit(3)


def floats(xs):
    return [float(x) for x in xs]


def point_json(p):
    return {
        "positions": floats(p.positions),
        "velocities": floats(p.velocities),
        "accelerations": floats(p.accelerations),
        "effort": floats(p.effort),
        "time_from_start": {"sec": int(p.time_from_start.sec), "nanosec": int(p.time_from_start.nanosec)},
    }


def msg_json(msgtype, m):
    if msgtype == "trajectory_msgs/msg/JointTrajectory":
        return {
            "stamp": {"sec": int(m.header.stamp.sec), "nanosec": int(m.header.stamp.nanosec)},
            "frame_id": m.header.frame_id,
            "joint_names": list(m.joint_names),
            "points": [point_json(p) for p in m.points],
        }
    if msgtype == "sensor_msgs/msg/JointState":
        return {
            "stamp": {"sec": int(m.header.stamp.sec), "nanosec": int(m.header.stamp.nanosec)},
            "frame_id": m.header.frame_id,
            "name": list(m.name),
            "position": floats(m.position),
            "velocity": floats(m.velocity),
            "effort": floats(m.effort),
        }
    if msgtype == "std_msgs/msg/Float64MultiArray":
        return {
            "dim": [{"label": d.label, "size": int(d.size), "stride": int(d.stride)} for d in m.layout.dim],
            "data_offset": int(m.layout.data_offset),
            "data": floats(m.data),
        }
    raise SystemExit(f"unexpected message type {msgtype}")


def read_bag(path):
    need(["rosbags"])
    from pathlib import Path

    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    standard = get_typestore(Stores.ROS2_HUMBLE)
    out = {"topics": {}, "messages": {}}
    with AnyReader([Path(path)], default_typestore=standard) as reader:
        out["message_count"] = reader.message_count
        out["start_time_ns"] = reader.start_time
        for c in reader.connections:
            out["topics"][c.topic] = {"type": c.msgtype, "count": c.msgcount}
            out["messages"][c.topic] = []
        for c, timestamp, raw in reader.messages(connections=reader.connections):
            # Decoded with the standard Humble definitions (not the bag's own schema) ...
            m = standard.deserialize_cdr(raw, c.msgtype)
            # ... and with the definitions stored in the bag: both must agree.
            own = reader.deserialize(raw, c.msgtype)
            j = msg_json(c.msgtype, m)
            if msg_json(c.msgtype, own) != j:
                raise SystemExit(f"{c.topic}: the bag's schema decodes differently from the standard type")
            # Re-encoding with rosbags gives the same bytes.
            if bytes(standard.serialize_cdr(m, c.msgtype)) != bytes(raw):
                raise SystemExit(f"{c.topic}: rosbags re-encodes the message to other bytes")
            j["log_time_ns"] = timestamp
            out["messages"][c.topic].append(j)
    return out


def read_yaml(path, goal):
    (yaml,) = need(["yaml"])
    need(["rosbags", "numpy"])
    import numpy as np
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    with open(path) as f:
        doc = yaml.safe_load(f)
    if goal:
        if set(doc) != {"trajectory"}:
            raise SystemExit(f"goal keys {sorted(doc)}, expected ['trajectory']")
        doc = doc["trajectory"]

    def exact_keys(d, keys, what):
        if set(d) != set(keys):
            raise SystemExit(f"{what}: keys {sorted(d)}, expected {sorted(keys)}")

    def time(d, cls, what):
        exact_keys(d, ["sec", "nanosec"], what)
        if not all(type(d[k]) is int for k in d):
            raise SystemExit(f"{what}: sec/nanosec must be integers: {d}")
        return T[cls](sec=d["sec"], nanosec=d["nanosec"])

    def f64s(xs, what):
        if not all(type(x) is float for x in xs):
            raise SystemExit(f"{what}: every value must be a float: {xs}")
        return np.array(xs, dtype=np.float64)

    exact_keys(doc, ["header", "joint_names", "points"], "message")
    exact_keys(doc["header"], ["stamp", "frame_id"], "header")
    header = T["std_msgs/msg/Header"](
        stamp=time(doc["header"]["stamp"], "builtin_interfaces/msg/Time", "stamp"),
        frame_id=doc["header"]["frame_id"],
    )
    points = []
    for k, p in enumerate(doc["points"]):
        exact_keys(p, ["positions", "velocities", "accelerations", "effort", "time_from_start"], f"point {k}")
        points.append(
            T["trajectory_msgs/msg/JointTrajectoryPoint"](
                positions=f64s(p["positions"], f"point {k} positions"),
                velocities=f64s(p["velocities"], f"point {k} velocities"),
                accelerations=f64s(p["accelerations"], f"point {k} accelerations"),
                effort=f64s(p["effort"], f"point {k} effort"),
                time_from_start=time(p["time_from_start"], "builtin_interfaces/msg/Duration", f"point {k} time"),
            )
        )
    msg = T["trajectory_msgs/msg/JointTrajectory"](header=header, joint_names=list(doc["joint_names"]), points=points)
    # A valid message of the standard type: it serializes and reads back the same.
    raw = ts.serialize_cdr(msg, "trajectory_msgs/msg/JointTrajectory")
    back = ts.deserialize_cdr(raw, "trajectory_msgs/msg/JointTrajectory")
    j = msg_json("trajectory_msgs/msg/JointTrajectory", back)
    if j != msg_json("trajectory_msgs/msg/JointTrajectory", msg):
        raise SystemExit("the message does not survive a CDR round trip")
    return j


def read_npz(path):
    (np,) = need(["numpy"])
    out = {}
    with np.load(path) as z:
        for name in z.files:
            a = z[name]
            out[name] = {"dtype": a.dtype.str, "shape": list(a.shape), "data": a.tolist()}
    return out


def record(path, spec_path):
    """A JointState bag written by rosbags: one message per sample, stamped at t."""
    need(["rosbags", "numpy"])
    import numpy as np
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    with open(spec_path) as f:
        spec = json.load(f)
    msgtype = "sensor_msgs/msg/JointState"
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/joint_states", msgtype, typestore=ts)
        other = w.add_connection("/chatter", "std_msgs/msg/String", typestore=ts)
        for k, t in enumerate(spec["t"]):
            ns = spec["start_ns"] + round(t * 1e9)
            stamp = T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
            m = T[msgtype](
                header=T["std_msgs/msg/Header"](stamp=stamp, frame_id="base"),
                name=spec["names"],
                position=np.array(spec["q"][k], dtype=np.float64),
                velocity=np.array(spec["qd"][k], dtype=np.float64),
                effort=np.array([], dtype=np.float64),
            )
            w.write(conn, ns + 12345, ts.serialize_cdr(m, msgtype))
            if k == 0:
                s = T["std_msgs/msg/String"](data="hello")
                w.write(other, ns, ts.serialize_cdr(s, "std_msgs/msg/String"))
    return {"written": len(spec["t"])}


def main():
    kind, path = sys.argv[1], sys.argv[2]
    if kind == "bag":
        res = read_bag(path)
    elif kind == "yaml":
        res = read_yaml(path, len(sys.argv) > 3 and sys.argv[3] == "goal")
    elif kind == "npz":
        res = read_npz(path)
    elif kind == "record":
        res = record(path, sys.argv[3])
    else:
        raise SystemExit(f"unknown kind {kind}")
    # repr-exact floats: json writes the shortest round-trip form.
    json.dump(res, sys.stdout)


if __name__ == "__main__":
    main()
