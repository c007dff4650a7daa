#!/usr/bin/env python3
"""Write the MCAP fixtures of tests/record.rs with the official pure-Python
writers (mcap, mcap-ros2-support), an independent peer of modelsight's reader.

    pip install mcap==1.6.0 mcap-ros2-support==0.6.0
    python3 tests/data/mcap/make_fixtures.py

ros2_small.mcap (zstd chunks): on /camera/image_raw, three 8 x 6
sensor_msgs/msg/Image frames (rgb8, bgr8 with a padded step, mono8) whose
pixel (x, y) is (10 x + y, 100 + y, 200 - x) in RGB (mono8: 10 x + y); on
/camera/image_raw/compressed one sensor_msgs/msg/CompressedImage (a PNG of
the same 8 x 6 RGB pattern); on /amcl_pose geometry_msgs/msg/
PoseWithCovarianceStamped and on /pose geometry_msgs/msg/PoseStamped, poses
whose yaw is known; on /odom nav_msgs/msg/Odometry. Log times in ns are
listed in EXPECTED below and in the test.
"""
import math
import struct
import zlib
from pathlib import Path

from mcap.writer import CompressionType
from mcap_ros2.writer import Writer

HERE = Path(__file__).parent
W, H = 8, 6

# The std_msgs/Header definitions every message below ends with.
HEADER_DEFS = """================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
"""

IMAGE = """std_msgs/Header header
uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data
""" + HEADER_DEFS

COMPRESSED = """std_msgs/Header header
string format
uint8[] data
""" + HEADER_DEFS

POSE_TAIL = """================================================================================
MSG: geometry_msgs/Pose
Point position
Quaternion orientation
================================================================================
MSG: geometry_msgs/Point
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x 0
float64 y 0
float64 z 0
float64 w 1
""" + HEADER_DEFS

POSE_STAMPED = "std_msgs/Header header\nPose pose\n" + POSE_TAIL
POSE_COV = (
    "std_msgs/Header header\nPoseWithCovariance pose\n"
    "================================================================================\n"
    "MSG: geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n" + POSE_TAIL
)
ODOM = (
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
    "geometry_msgs/TwistWithCovariance twist\n"
    "================================================================================\n"
    "MSG: geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n"
    "================================================================================\n"
    "MSG: geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Twist\nVector3 linear\nVector3 angular\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n" + POSE_TAIL
)


def rgb(x, y):
    return (10 * x + y, 100 + y, 200 - x)


def header(t_ns, frame="camera"):
    return {"stamp": {"sec": t_ns // 1_000_000_000, "nanosec": t_ns % 1_000_000_000}, "frame_id": frame}


def png(width, height, rows):
    def chunk(kind, data):
        c = struct.pack(">I", len(data)) + kind + data
        return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def quat(yaw):
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}


def pose(x, y, yaw):
    return {"position": {"x": x, "y": y, "z": 0.0}, "orientation": quat(yaw)}


def main():
    out = HERE / "ros2_small.mcap"
    with open(out, "wb") as f:
        w = Writer(f, compression=CompressionType.ZSTD)
        s_img = w.register_msgdef("sensor_msgs/msg/Image", IMAGE)
        s_cmp = w.register_msgdef("sensor_msgs/msg/CompressedImage", COMPRESSED)
        s_ps = w.register_msgdef("geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        s_pc = w.register_msgdef("geometry_msgs/msg/PoseWithCovarianceStamped", POSE_COV)
        s_od = w.register_msgdef("nav_msgs/msg/Odometry", ODOM)
        t0 = 1_700_000_000_000_000_000
        rgb8 = bytes(v for y in range(H) for x in range(W) for v in rgb(x, y))
        # bgr8 with two bytes of padding per row (step 26).
        bgr8 = b"".join(bytes(v for x in range(W) for v in rgb(x, y)[::-1]) + b"\x00\x00" for y in range(H))
        mono8 = bytes(rgb(x, y)[0] for y in range(H) for x in range(W))
        for k, (enc, step, data) in enumerate([("rgb8", 3 * W, rgb8), ("bgr8", 3 * W + 2, bgr8), ("mono8", W, mono8)]):
            t = t0 + k * 100_000_000
            msg = {"header": header(t), "height": H, "width": W, "encoding": enc, "is_bigendian": 0, "step": step, "data": data}
            w.write_message("/camera/image_raw", s_img, msg, log_time=t, publish_time=t)
        t = t0 + 300_000_000
        rows = [[v for x in range(W) for v in rgb(x, y)] for y in range(H)]
        w.write_message("/camera/image_raw/compressed", s_cmp, {"header": header(t), "format": "png", "data": png(W, H, rows)}, log_time=t, publish_time=t)
        for k in range(4):
            t = t0 + k * 100_000_000 + 50_000_000
            p = pose(1.0 + 0.1 * k, -0.5, math.radians(10.0 * k))
            cov = [0.0] * 36
            cov[0] = 0.01 * (k + 1)
            w.write_message("/amcl_pose", s_pc, {"header": header(t, "map"), "pose": {"pose": p, "covariance": cov}}, log_time=t, publish_time=t)
            w.write_message("/pose", s_ps, {"header": header(t, "map"), "pose": p}, log_time=t, publish_time=t)
            tw = {"linear": {"x": 0.2, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": 0.1}}
            w.write_message("/odom", s_od, {"header": header(t, "odom"), "child_frame_id": "base_link", "pose": {"pose": p, "covariance": cov}, "twist": {"twist": tw, "covariance": [0.0] * 36}}, log_time=t, publish_time=t)
        w.finish()
    print(f"wrote {out} ({out.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
