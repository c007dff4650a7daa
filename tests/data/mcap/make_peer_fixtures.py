#!/usr/bin/env python3
"""Write the second pair of MCAP fixtures of tests/record.rs with writers
independent of modelsight and of make_fixtures.py's ROS 2 writer:
Foxglove protobuf messages (mcap-protobuf-support, Google's protobuf
serializer), and ROS 2 CDR messages from rosbags (its own CDR serializer and
its own rosbag2 MCAP writer).

    pip install mcap==1.6.0 mcap-protobuf-support==0.6.0 \
        foxglove-schemas-protobuf==0.4.0 protobuf==7.37.0 \
        rosbags==0.11.9 numpy==2.4.6 pillow==13.0.0
    python3 tests/data/mcap/make_peer_fixtures.py

Every image is 8 x 6 and, unless said otherwise, shows make_fixtures.py's
pattern: pixel (x, y) is (10 x + y, 100 + y, 200 - x) in RGB (mono8: its
red, 10 x + y). Header stamps are 20 ms before the log time, so a reader
that gives the log time for the stamp is caught. T0 = 1.7e18 ns.

foxglove_small.mcap (mcap-protobuf-support, uncompressed chunks of at most
1 KiB, so there are several, each with its CRC):
  /camera/raw foxglove.RawImage, log times T0 + k * 100 ms, k = 0..4:
      rgb8 (step 24), bgr8 (step 24), rgba8 (step 32, alpha 255),
      bgra8 (step 36: four bytes of padding a row), mono8 (step 8);
  /camera/png foxglove.CompressedImage at T0 + 500 ms: a PNG of the pattern
      (format "png");
  /camera/jpeg foxglove.CompressedImage at T0 + 600 ms: a JPEG (Pillow,
      quality 100, no chroma subsampling) of the uniform colour
      (200, 100, 50), format "jpeg";
  /pose foxglove.PoseInFrame at T0 + k * 100 ms + 50 ms, k = 0..3: position
      (2 + 0.25 k, -1 + 0.5 k, 0.3), yaw -30, 15, 100, 170 degrees.

rosbags_small.mcap (rosbags rosbag2 writer, storage plugin mcap, no
compression; its chunks carry no CRC):
  /camera/image_raw sensor_msgs/msg/Image at T0 + k * 100 ms, k = 0..2:
      rgb8 (step 24, little endian), bgra8 (step 34, big-endian CDR),
      mono8 (step 8);
  /camera/image_raw/compressed sensor_msgs/msg/CompressedImage at
      T0 + 300 ms: the PNG of the pattern;
  /amcl_pose geometry_msgs/msg/PoseWithCovarianceStamped (big-endian CDR),
  /pose geometry_msgs/msg/PoseStamped and /odom nav_msgs/msg/Odometry
      (little endian), each at T0 + k * 100 ms + 50 ms, k = 0..2: position
      (-3 + k, 4 - 0.5 k, 0), yaw 45, -120, 180 degrees.
"""
import io
import math
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp
from mcap.writer import CompressionType
from mcap_protobuf.writer import Writer as ProtobufWriter
from PIL import Image as PilImage
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer
from rosbags.typesys import Stores, get_typestore

# make_fixtures.py beside this script; no __pycache__ left in the tests.
sys.dont_write_bytecode = True
from make_fixtures import png, rgb  # noqa: E402

HERE = Path(__file__).parent
W, H = 8, 6
T0 = 1_700_000_000_000_000_000
MS = 1_000_000
# Header stamps lag the log time by this much.
STAMP_LAG = 20 * MS


def rows(channels, pad=0):
    """The pattern as rows of `channels` bytes a pixel (3 RGB, 4 RGBA with
    alpha 255, -3 BGR, -4 BGRA, 1 mono), each row followed by `pad` zeros."""
    out = b""
    for y in range(H):
        row = []
        for x in range(W):
            r, g, b = rgb(x, y)
            row += {3: [r, g, b], 4: [r, g, b, 255], -3: [b, g, r], -4: [b, g, r, 255], 1: [r]}[channels]
        out += bytes(row) + bytes(pad)
    return out


def pattern_png():
    return png(W, H, [[v for x in range(W) for v in rgb(x, y)] for y in range(H)])


def uniform_jpeg():
    img = PilImage.new("RGB", (W, H), (200, 100, 50))
    buf = io.BytesIO()
    img.save(buf, format="JPEG", quality=100, subsampling=0)
    return buf.getvalue()


def yaw_quat(yaw_deg):
    half = math.radians(yaw_deg) / 2
    return (0.0, 0.0, math.sin(half), math.cos(half))


def foxglove_small():
    out = HERE / "foxglove_small.mcap"

    def stamp(t):
        return Timestamp(seconds=t // 1_000_000_000, nanos=t % 1_000_000_000)

    with open(out, "wb") as f:
        w = ProtobufWriter(f, chunk_size=1024, compression=CompressionType.NONE)
        raws = [("rgb8", 3, 0), ("bgr8", -3, 0), ("rgba8", 4, 0), ("bgra8", -4, 4), ("mono8", 1, 0)]
        for k, (enc, channels, pad) in enumerate(raws):
            t = T0 + k * 100 * MS
            msg = RawImage(
                timestamp=stamp(t - STAMP_LAG), frame_id="camera", width=W, height=H,
                encoding=enc, step=W * abs(channels) + pad, data=rows(channels, pad),
            )
            w.write_message("/camera/raw", msg, log_time=t, publish_time=t)
        t = T0 + 500 * MS
        msg = CompressedImage(timestamp=stamp(t - STAMP_LAG), frame_id="camera", data=pattern_png(), format="png")
        w.write_message("/camera/png", msg, log_time=t, publish_time=t)
        t = T0 + 600 * MS
        msg = CompressedImage(timestamp=stamp(t - STAMP_LAG), frame_id="camera", data=uniform_jpeg(), format="jpeg")
        w.write_message("/camera/jpeg", msg, log_time=t, publish_time=t)
        for k, yaw in enumerate([-30.0, 15.0, 100.0, 170.0]):
            t = T0 + k * 100 * MS + 50 * MS
            qx, qy, qz, qw = yaw_quat(yaw)
            msg = PoseInFrame(
                timestamp=stamp(t - STAMP_LAG), frame_id="map",
                pose=Pose(position=Vector3(x=2.0 + 0.25 * k, y=-1.0 + 0.5 * k, z=0.3),
                          orientation=Quaternion(x=qx, y=qy, z=qz, w=qw)),
            )
            w.write_message("/pose", msg, log_time=t, publish_time=t)
        w.finish()
    print(f"wrote {out} ({out.stat().st_size} bytes)")


def rosbags_small():
    out = HERE / "rosbags_small.mcap"
    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    Image, Compressed = T["sensor_msgs/msg/Image"], T["sensor_msgs/msg/CompressedImage"]
    Point, Quat, RosPose = T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/Quaternion"], T["geometry_msgs/msg/Pose"]
    PoseStamped = T["geometry_msgs/msg/PoseStamped"]
    PoseWithCov, PoseWithCovStamped = T["geometry_msgs/msg/PoseWithCovariance"], T["geometry_msgs/msg/PoseWithCovarianceStamped"]
    Odometry = T["nav_msgs/msg/Odometry"]
    Twist, TwistWithCov, Vector3Ros = T["geometry_msgs/msg/Twist"], T["geometry_msgs/msg/TwistWithCovariance"], T["geometry_msgs/msg/Vector3"]

    def header(t, frame):
        s = t - STAMP_LAG
        return Header(stamp=Time(sec=s // 1_000_000_000, nanosec=s % 1_000_000_000), frame_id=frame)

    def u8(b):
        return np.frombuffer(b, dtype=np.uint8).copy()

    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "rosbags_small"
        with Rosbag2Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
            c_img = w.add_connection("/camera/image_raw", Image.__msgtype__, typestore=ts)
            c_cmp = w.add_connection("/camera/image_raw/compressed", Compressed.__msgtype__, typestore=ts)
            c_amcl = w.add_connection("/amcl_pose", PoseWithCovStamped.__msgtype__, typestore=ts)
            c_pose = w.add_connection("/pose", PoseStamped.__msgtype__, typestore=ts)
            c_odom = w.add_connection("/odom", Odometry.__msgtype__, typestore=ts)
            images = [("rgb8", 3, 0, True), ("bgra8", -4, 2, False), ("mono8", 1, 0, True)]
            for k, (enc, channels, pad, little) in enumerate(images):
                t = T0 + k * 100 * MS
                msg = Image(header=header(t, "camera"), height=H, width=W, encoding=enc, is_bigendian=0,
                            step=W * abs(channels) + pad, data=u8(rows(channels, pad)))
                w.write(c_img, t, bytes(ts.serialize_cdr(msg, Image.__msgtype__, little_endian=little)))
            t = T0 + 300 * MS
            msg = Compressed(header=header(t, "camera"), format="png", data=u8(pattern_png()))
            w.write(c_cmp, t, bytes(ts.serialize_cdr(msg, Compressed.__msgtype__)))
            for k, yaw in enumerate([45.0, -120.0, 180.0]):
                t = T0 + k * 100 * MS + 50 * MS
                qx, qy, qz, qw = yaw_quat(yaw)
                p = RosPose(position=Point(x=-3.0 + k, y=4.0 - 0.5 * k, z=0.0), orientation=Quat(x=qx, y=qy, z=qz, w=qw))
                cov = np.zeros(36, dtype=np.float64)
                cov[0] = cov[7] = 0.05 * (k + 1)
                amcl = PoseWithCovStamped(header=header(t, "map"), pose=PoseWithCov(pose=p, covariance=cov))
                w.write(c_amcl, t, bytes(ts.serialize_cdr(amcl, amcl.__msgtype__, little_endian=False)))
                w.write(c_pose, t, bytes(ts.serialize_cdr(PoseStamped(header=header(t, "map"), pose=p), PoseStamped.__msgtype__)))
                twist = Twist(linear=Vector3Ros(x=0.3, y=0.0, z=0.0), angular=Vector3Ros(x=0.0, y=0.0, z=-0.2))
                odom = Odometry(header=header(t, "odom"), child_frame_id="base_link",
                                pose=PoseWithCov(pose=p, covariance=cov),
                                twist=TwistWithCov(twist=twist, covariance=np.zeros(36, dtype=np.float64)))
                w.write(c_odom, t, bytes(ts.serialize_cdr(odom, Odometry.__msgtype__)))
        # The bag is a directory (metadata.yaml beside the .mcap); the
        # .mcap alone is what modelsight reads.
        shutil.copyfile(bag / "rosbags_small.mcap", out)
    print(f"wrote {out} ({out.stat().st_size} bytes)")


def main():
    foxglove_small()
    rosbags_small()


if __name__ == "__main__":
    main()
