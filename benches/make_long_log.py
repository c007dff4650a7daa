#!/usr/bin/env python3
"""Write a long recorded run for the throughput and memory benchmark of
`modelsight run` (BENCHMARKS.md): the dev set's 40 photoreal frames over and
over, N frames at 10 Hz, each with its reported pose logged 20 ms before and
30 ms after it (tests/data/mcap/make_run_fixtures.py's scheme) and its
ground truth. Written by the official Python mcap writer (zstd chunks).

    pip install mcap==1.6.0 mcap-ros2-support==0.6.0 pillow numpy
    python3 benches/make_long_log.py N OUT.mcap (--jpeg | --raw | --raw-zstd | --empty) [dev_jpeg.mcap]

--jpeg:     sensor_msgs/msg/CompressedImage as the dev log has them (quality 85), zstd chunks.
--raw:      sensor_msgs/msg/Image rgb8, the JPEG decoded (646 x 486 x 3 bytes a frame),
            in uncompressed chunks (what rosbag2's MCAP storage writes by default).
--raw-zstd: the same in zstd chunks.
--empty:    sensor_msgs/msg/CompressedImage with no bytes (every frame skipped as `image`), its two
            poses and no ground truth, zstd chunks: the memory bound of issue 25 (3,000,000 frames
            make a 20 MB log whose run once took 2.24 GB); needs no dev log.
"""
import io
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests/data/mcap"))
from make_fixtures import COMPRESSED, IMAGE, POSE_STAMPED, header, pose  # noqa: E402
from make_run_fixtures import GT_SCHEMA, Log, dev_messages, poses_around  # noqa: E402
from mcap.writer import CompressionType  # noqa: E402


def empty(n, out):
    """N empty frames at 10 Hz on a straight path, each with its two poses."""
    with open(out, "wb") as f:
        log = Log(f, compression=CompressionType.ZSTD, chunk_size=4 << 20)
        img = "/camera/image_raw/compressed"
        log.ros2(img, "sensor_msgs/msg/CompressedImage", COMPRESSED)
        log.ros2("/robot/pose", "geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        t0 = 1_700_000_000_000_000_000
        for k in range(n):
            t = t0 + k * 100_000_000
            (ta, pa), (tb, pb) = poses_around(t, (2.0 + 0.04 * (k % 200), 1.25, 0.0))
            log.write("/robot/pose", ta, {"header": header(ta, "map"), "pose": pose(*pa)})
            log.write(img, t, {"header": header(t), "format": "jpeg", "data": b""})
            log.write("/robot/pose", tb, {"header": header(tb, "map"), "pose": pose(*pb)})
        log.finish()
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB)")


def main():
    n, out, mode = int(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]
    if mode == "--empty":
        return empty(n, out)
    dev = Path(sys.argv[4]) if len(sys.argv) > 4 else Path(__file__).resolve().parents[2] / "shared/dev-set/dev_jpeg.mcap"
    frames, poses, truth = dev_messages(dev)
    times = sorted(frames)
    raw = {}
    is_raw = mode in ("--raw", "--raw-zstd")
    if is_raw:
        from PIL import Image
        for t in times:
            raw[t] = Image.open(io.BytesIO(frames[t])).convert("RGB").tobytes()
    img = "/camera/image_raw" if is_raw else "/camera/image_raw/compressed"
    compression = CompressionType.NONE if mode == "--raw" else CompressionType.ZSTD
    with open(out, "wb") as f:
        log = Log(f, compression=compression, chunk_size=4 << 20)
        if is_raw:
            log.ros2(img, "sensor_msgs/msg/Image", IMAGE)
        else:
            log.ros2(img, "sensor_msgs/msg/CompressedImage", COMPRESSED)
        log.ros2("/robot/pose", "geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        log.json("/ground_truth", "modelsight.GroundTruth", GT_SCHEMA)
        t0 = times[0]
        for k in range(n):
            src = times[k % len(times)]
            t = t0 + k * 100_000_000
            (ta, pa), (tb, pb) = poses_around(t, poses[src])
            log.write("/robot/pose", ta, {"header": header(ta, "map"), "pose": pose(*pa)})
            if is_raw:
                msg = {"header": header(t), "height": 486, "width": 646, "encoding": "rgb8", "is_bigendian": 0,
                       "step": 646 * 3, "data": raw[src]}
            else:
                msg = {"header": header(t), "format": "jpeg", "data": frames[src]}
            log.write(img, t, msg)
            g = truth[src].replace(str(src).encode(), str(t).encode())
            log.write("/ground_truth", t, g)
            log.write("/robot/pose", tb, {"header": header(tb, "map"), "pose": pose(*pb)})
        log.finish()
    print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB)")


if __name__ == "__main__":
    main()
