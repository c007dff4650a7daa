#!/usr/bin/env python3
"""Rewrite a recorded run with the official pure-Python MCAP writer (and
mcap-ros2-support's CDR serializer), damaged or reordered as a careless
recorder or a lossy link would leave it, for tests/hostile.rs and
tests/run.rs. The tests run this at test time into a temporary directory
(nothing it writes is committed).

    pip install mcap==1.6.0 mcap-ros2-support==0.6.0
    python3 tests/data/mcap/make_hostile_logs.py SOURCE.mcap OUT.mcap KIND [ARG...]

KIND:
  cut-jpeg FRACTION   every sensor_msgs/msg/CompressedImage keeps only the
                      first FRACTION of its JPEG bytes (a half-received frame)
  shuffle SEED        every message, in a random order (seeded); log times kept
  poses-reversed      the images and other messages in log-time order, then
                      every pose, latest first
  chunked COMPRESSION CHUNK_BYTES
                      the same messages in log-time order, in chunks of
                      CHUNK_BYTES compressed with zstd, lz4 or none
  first N             the first N images, with the messages around them, in
                      one chunk (zstd); with CHUNK_BYTES as an optional
                      second argument, chunks of that size

The copy keeps the source's schemas, channels, topics and log times.
"""
import random
import sys

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from mcap_ros2._dynamic import serialize_dynamic
from mcap_ros2.decoder import DecoderFactory

COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}


def read(path):
    """Schemas, channels and messages (schema, channel, message) in file order."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        return list(reader.iter_messages(log_time_order=False))


def write(out, messages, compression=CompressionType.ZSTD, chunk_size=1 << 20, transform=None):
    with open(out, "wb") as f:
        w = Writer(f, compression=compression, chunk_size=chunk_size)
        w.start(profile="ros2", library="make_hostile_logs")
        schemas, channels = {}, {}
        for schema, channel, message in messages:
            if schema is not None and schema.id not in schemas:
                schemas[schema.id] = w.register_schema(name=schema.name, encoding=schema.encoding, data=schema.data)
            if channel.id not in channels:
                channels[channel.id] = w.register_channel(
                    topic=channel.topic,
                    message_encoding=channel.message_encoding,
                    schema_id=schemas.get(schema.id, 0) if schema is not None else 0,
                    metadata=dict(channel.metadata),
                )
            data = message.data if transform is None else transform(schema, channel, message)
            w.add_message(channel_id=channels[channel.id], log_time=message.log_time,
                          publish_time=message.publish_time, data=data, sequence=message.sequence)
        w.finish()


def is_pose(schema):
    return schema is not None and schema.name in (
        "geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PoseWithCovarianceStamped", "nav_msgs/msg/Odometry")


def main():
    source, out, kind, args = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    messages = read(source)
    by_time = sorted(messages, key=lambda m: m[2].log_time)
    if kind == "cut-jpeg":
        fraction = float(args[0])
        decoders = DecoderFactory()
        encoders = {}

        def cut(schema, channel, message):
            if schema is None or schema.name != "sensor_msgs/msg/CompressedImage":
                return message.data
            msg = decoders.decoder_for("cdr", schema)(message.data)
            if schema.id not in encoders:
                encoders[schema.id] = serialize_dynamic(schema.name, schema.data.decode())[schema.name]
            data = bytes(msg.data)
            return encoders[schema.id]({
                "header": {"stamp": {"sec": msg.header.stamp.sec, "nanosec": msg.header.stamp.nanosec},
                           "frame_id": msg.header.frame_id},
                "format": msg.format,
                "data": data[: int(len(data) * fraction)],
            })

        write(out, by_time, transform=cut)
    elif kind == "shuffle":
        rng = random.Random(int(args[0]))
        shuffled = list(by_time)
        rng.shuffle(shuffled)
        write(out, shuffled)
    elif kind == "poses-reversed":
        rest = [m for m in by_time if not is_pose(m[0])]
        poses = [m for m in by_time if is_pose(m[0])]
        write(out, rest + poses[::-1])
    elif kind == "chunked":
        write(out, by_time, compression=COMPRESSIONS[args[0]], chunk_size=int(args[1]))
    elif kind == "first":
        n = int(args[0])
        chunk = int(args[1]) if len(args) > 1 else 1 << 30
        images = [m[2].log_time for m in by_time if m[0] is not None and "Image" in m[0].name]
        last = images[n - 1] if n <= len(images) else images[-1]
        write(out, [m for m in by_time if m[2].log_time <= last], chunk_size=chunk)
    else:
        sys.exit(f"unknown kind {kind}")


if __name__ == "__main__":
    main()
