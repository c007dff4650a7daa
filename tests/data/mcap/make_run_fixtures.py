#!/usr/bin/env python3
"""Write the recorded-run fixtures of tests/run.rs with the official
pure-Python MCAP writer and the ROS 2 CDR serializer of mcap-ros2-support,
an independent peer of modelsight's reader. Frames, reported poses and
ground truth are taken from the dev set's photoreal JPEG log.

    pip install mcap==1.6.0 mcap-ros2-support==0.6.0 pillow \
        mcap-protobuf-support==0.6.0 foxglove-schemas-protobuf==0.4.0
    python3 tests/data/mcap/make_run_fixtures.py [PATH/TO/dev_jpeg.mcap]

run_dev8.mcap (lz4 chunks of 64 KiB, two or three frames each): the dev set's frames 0-7 (646 x 486 JPEG,
sensor_msgs/msg/CompressedImage on /camera/image_raw/compressed), their
ground truth on /ground_truth, and on /robot/pose (PoseStamped, frame map)
two poses per frame, 20 ms before and 30 ms after it, moving at 0.3 m/s
along the heading and turning at 0.01 rad/s, so that interpolating them at
the frame's log time gives the pose the dev set reports (to 1e-9).

run_broken.mcap (unchunked, no summary): on the same topics, frame A (the
dev set's frame 1) with poses around it; frame B, a 320 x 240 JPEG (wrong
size); frame C (frame 2) 5 s after any pose; poses written out of time order
and one pose time written twice; /bad_pose whose poses all have a NaN
quaternion; /thing of schema my_msgs/msg/Thing (unknown); /ros1_image, a
sensor_msgs/Image in message encoding ros1 (foreign).

run_grouped.mcap: written topic by topic, not in log-time order: 300
frames (16 x 12 JPEG, 10 Hz) on /camera/image_raw/compressed first, then a
pose at each frame's time on /robot/pose. More frames than a run holds
while waiting for their poses.

run_foxglove.mcap (mcap-protobuf-support): the dev set's frames 0-3 as
foxglove.CompressedImage on /camera/compressed, their reported poses as
foxglove.PoseInFrame on /robot/pose at the frames' log times (frame map),
and their ground truth on /ground_truth (json).

run_split_a.mcap, run_split_b.mcap: run_dev8.mcap's frames 0-3 split in
two files as a recorder splits a log: file a ends with frame 1's image, so
the pose 30 ms after it is the first message of file b.

run_two_cameras.mcap: two image topics (/left/image_raw/compressed and
/right/image_raw/compressed, one frame each) and one pose topic.
"""
import io
import json
import math
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap.writer import CompressionType, IndexType, Writer
from mcap_ros2._dynamic import serialize_dynamic

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))
from make_fixtures import COMPRESSED, IMAGE, POSE_STAMPED, header, pose  # noqa: E402

GT_SCHEMA = json.dumps({
    "$schema": "https://json-schema.org/draft/2020-12/schema", "title": "modelsight.GroundTruth", "type": "object",
    "required": ["stamp_ns", "boxes"],
})
V, OMEGA = 0.3, 0.01


def dev_messages(path):
    """(topic, log_time, data) of the dev log, decoded where needed."""
    frames, poses, truth = {}, {}, {}
    from mcap_ros2.decoder import DecoderFactory
    dec = DecoderFactory()
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if channel.message_encoding == "cdr":
                decoded = dec.decoder_for("cdr", schema)(message.data)
            if channel.topic == "/camera/image_raw/compressed":
                frames[message.log_time] = bytes(decoded.data)
            elif channel.topic == "/robot/pose":
                p = decoded.pose
                q = p.orientation
                yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
                poses[message.log_time] = (p.position.x, p.position.y, yaw)
            elif channel.topic == "/ground_truth":
                truth[message.log_time] = message.data
    return frames, poses, truth


class Log:
    """A raw mcap Writer with ROS 2 CDR channels serialized by mcap-ros2-support."""

    def __init__(self, f, **kw):
        self.w = Writer(f, **kw)
        self.w.start(profile="ros2", library="make_run_fixtures")
        self.schemas, self.channels, self.encoders = {}, {}, {}

    def ros2(self, topic, name, text, encoding="cdr"):
        if name not in self.schemas:
            self.schemas[name] = self.w.register_schema(name=name, encoding="ros2msg", data=text.encode())
            self.encoders[name] = serialize_dynamic(name, text)[name]
        self.channels[topic] = (self.w.register_channel(topic=topic, message_encoding=encoding, schema_id=self.schemas[name]), name)

    def json(self, topic, name, schema):
        sid = self.w.register_schema(name=name, encoding="jsonschema", data=schema.encode())
        self.channels[topic] = (self.w.register_channel(topic=topic, message_encoding="json", schema_id=sid), None)

    def write(self, topic, t, msg):
        cid, name = self.channels[topic]
        data = msg if name is None else self.encoders[name](msg)
        self.w.add_message(channel_id=cid, log_time=t, publish_time=t, data=data)

    def finish(self):
        self.w.finish()


def jpeg_of_size(w, h):
    from PIL import Image
    b = io.BytesIO()
    Image.new("RGB", (w, h), (120, 110, 100)).save(b, format="JPEG", quality=85)
    return b.getvalue()



def poses_around(t, p, before_ns=20_000_000, after_ns=30_000_000):
    """Two poses that interpolate to p at t."""
    x, y, yaw = p
    out = []
    for dt in (-before_ns, after_ns):
        s = dt * 1e-9
        out.append((t + dt, (x + V * s * math.cos(yaw), y + V * s * math.sin(yaw), yaw + OMEGA * s)))
    return out


def main():
    dev = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "../../../../shared/dev-set/dev_jpeg.mcap"
    frames, poses, truth = dev_messages(dev)
    times = sorted(frames)
    img, pos = "/camera/image_raw/compressed", "/robot/pose"

    out = HERE / "run_dev8.mcap"
    with open(out, "wb") as f:
        log = Log(f, compression=CompressionType.LZ4, chunk_size=64 << 10)
        log.ros2(img, "sensor_msgs/msg/CompressedImage", COMPRESSED)
        log.ros2(pos, "geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        log.json("/ground_truth", "modelsight.GroundTruth", GT_SCHEMA)
        for t in times[:8]:
            (ta, pa), (tb, pb) = poses_around(t, poses[t])
            log.write(pos, ta, {"header": header(ta, "map"), "pose": pose(*pa)})
            log.write(img, t, {"header": header(t), "format": "jpeg", "data": frames[t]})
            log.write("/ground_truth", t, truth[t])
            log.write(pos, tb, {"header": header(tb, "map"), "pose": pose(*pb)})
        log.finish()
    print(f"wrote {out} ({out.stat().st_size} bytes)")

    for name, part in (("run_split_a.mcap", 0), ("run_split_b.mcap", 1)):
        out = HERE / name
        with open(out, "wb") as f:
            log = Log(f, compression=CompressionType.LZ4)
            log.ros2(img, "sensor_msgs/msg/CompressedImage", COMPRESSED)
            log.ros2(pos, "geometry_msgs/msg/PoseStamped", POSE_STAMPED)
            log.json("/ground_truth", "modelsight.GroundTruth", GT_SCHEMA)
            messages = []
            for t in times[:4]:
                (ta, pa), (tb, pb) = poses_around(t, poses[t])
                messages += [(pos, ta, {"header": header(ta, "map"), "pose": pose(*pa)}),
                             (img, t, {"header": header(t), "format": "jpeg", "data": frames[t]}),
                             ("/ground_truth", t, truth[t]),
                             (pos, tb, {"header": header(tb, "map"), "pose": pose(*pb)})]
            # Cut after frame 1's truth (messages 0-6 in file a).
            for topic, t, msg in (messages[:7] if part == 0 else messages[7:]):
                log.write(topic, t, msg)
            log.finish()
        print(f"wrote {out} ({out.stat().st_size} bytes)")

    out = HERE / "run_broken.mcap"
    with open(out, "wb") as f:
        log = Log(f, use_chunking=False, use_summary_offsets=False, use_statistics=False, index_types=IndexType.NONE)
        log.ros2(img, "sensor_msgs/msg/CompressedImage", COMPRESSED)
        log.ros2(pos, "geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        log.ros2("/bad_pose", "geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        log.ros2("/ros1_image", "sensor_msgs/msg/Image", IMAGE, encoding="ros1")
        log.ros2("/thing", "my_msgs/msg/Thing", "int32 value\n")
        ta, tb, tc = times[1], times[1] + 100_000_000, times[1] + 6_000_000_000
        around = poses_around(ta, poses[ta])
        # Out of order (the later pose first), and the later one twice.
        for tp, p in [around[1], around[0], around[1]]:
            log.write(pos, tp, {"header": header(tp, "map"), "pose": pose(*p)})
        nan = {"position": {"x": 1.0, "y": 1.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": float("nan"), "w": 1.0}}
        for t in (ta, tb, tc):
            log.write("/bad_pose", t, {"header": header(t, "map"), "pose": nan})
        log.write(img, ta, {"header": header(ta), "format": "jpeg", "data": frames[ta]})
        log.write(img, tb, {"header": header(tb), "format": "jpeg", "data": jpeg_of_size(320, 240)})
        log.write(img, tc, {"header": header(tc), "format": "jpeg", "data": frames[times[2]]})
        log.write("/thing", tc, {"value": 7})
        log.write("/ros1_image", tc, {"header": header(tc), "height": 1, "width": 1, "encoding": "rgb8", "is_bigendian": 0, "step": 3, "data": b"\x01\x02\x03"})
        log.finish()
    print(f"wrote {out} ({out.stat().st_size} bytes)")

    out = HERE / "run_grouped.mcap"
    with open(out, "wb") as f:
        log = Log(f, compression=CompressionType.ZSTD)
        log.ros2(img, "sensor_msgs/msg/CompressedImage", COMPRESSED)
        log.ros2(pos, "geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        small = jpeg_of_size(16, 12)
        t0 = times[0]
        for k in range(300):
            t = t0 + k * 100_000_000
            log.write(img, t, {"header": header(t), "format": "jpeg", "data": small})
        for k in range(300):
            t = t0 + k * 100_000_000
            log.write(pos, t, {"header": header(t, "map"), "pose": pose(*poses[times[1]])})
        log.finish()
    print(f"wrote {out} ({out.stat().st_size} bytes)")

    out = HERE / "run_foxglove.mcap"
    from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
    from foxglove_schemas_protobuf.Pose_pb2 import Pose
    from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
    from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
    from google.protobuf.timestamp_pb2 import Timestamp
    from mcap_protobuf.writer import Writer as ProtobufWriter

    def stamp(t):
        return Timestamp(seconds=t // 1_000_000_000, nanos=t % 1_000_000_000)

    with open(out, "wb") as f:
        w = ProtobufWriter(f, compression=CompressionType.ZSTD)
        gt_schema = w._writer.register_schema(name="modelsight.GroundTruth", encoding="jsonschema", data=GT_SCHEMA.encode())
        gt = w._writer.register_channel(topic="/ground_truth", message_encoding="json", schema_id=gt_schema)
        for t in times[:4]:
            x, y, yaw = poses[t]
            q = Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
            w.write_message("/robot/pose", PoseInFrame(timestamp=stamp(t), frame_id="map",
                            pose=Pose(position=Vector3(x=x, y=y, z=0.0), orientation=q)), log_time=t, publish_time=t)
            w.write_message("/camera/compressed", CompressedImage(timestamp=stamp(t), frame_id="camera",
                            data=frames[t], format="jpeg"), log_time=t, publish_time=t)
            w._writer.add_message(channel_id=gt, log_time=t, publish_time=t, data=truth[t])
        w.finish()
    print(f"wrote {out} ({out.stat().st_size} bytes)")

    out = HERE / "run_two_cameras.mcap"
    with open(out, "wb") as f:
        log = Log(f)
        small = jpeg_of_size(16, 12)
        for cam in ("/left/image_raw/compressed", "/right/image_raw/compressed"):
            log.ros2(cam, "sensor_msgs/msg/CompressedImage", COMPRESSED)
            log.write(cam, times[0], {"header": header(times[0]), "format": "jpeg", "data": small})
        log.ros2(pos, "geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        log.write(pos, times[0], {"header": header(times[0], "map"), "pose": pose(*poses[times[0]])})
        log.finish()
    print(f"wrote {out} ({out.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
