#!/usr/bin/env python3
"""The OpenCV peer of `modelsight run` (BENCHMARKS.md, issue 27): decode
every JPEG frame of an MCAP log and find its lines with LSD, in P
processes, and print frames/s (and the CPU seconds the processes spent on
the frames, which a loaded machine disturbs less than wall time).

Not part of the product or its tests. It does less than `run` (no poses,
no model, no detection, no report): a floor for what a tool built on
OpenCV would take. The frames are read from the log first (not timed),
then decoded and handed to LSD by a pool of P processes, one OpenCV thread
each, as `modelsight run --jobs P` uses P workers.

    /work/venv/bin/python benches/opencv_peer.py LOG.mcap [P]   (P = 2)
"""
import sys
import time
from multiprocessing import Pool

import cv2
import numpy as np
from mcap.reader import make_reader

_lsd = None


def _start():
    global _lsd
    cv2.setNumThreads(1)
    _lsd = cv2.createLineSegmentDetector(cv2.LSD_REFINE_STD)


def _lines(jpeg):
    """The frame's segment count and the CPU seconds its worker spent on it."""
    cpu = time.process_time()
    bgr = cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_COLOR)
    grey = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
    lines = _lsd.detect(grey)[0]
    return (0 if lines is None else len(lines)), time.process_time() - cpu


def jpegs(path):
    """The `data` field of every sensor_msgs/msg/CompressedImage message."""
    from mcap_ros2.decoder import DecoderFactory

    out = []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        topics = [
            c.topic
            for c in reader.get_summary().channels.values()
            if reader.get_summary().schemas[c.schema_id].name == "sensor_msgs/msg/CompressedImage"
        ]
        for _, _, _, msg in reader.iter_decoded_messages(topics=topics):
            out.append(bytes(msg.data))
    return out


def main(path, processes):
    frames = jpegs(path)
    with Pool(processes, initializer=_start) as pool:
        pool.map(_lines, frames[: processes * 2])  # warm the workers
        t0 = time.perf_counter()
        found = pool.map(_lines, frames, chunksize=4)
        wall = time.perf_counter() - t0
    cpu = sum(c for _, c in found)
    print(
        f"opencv {cv2.__version__} decode+LSD: {len(frames)} frames, {processes} processes, "
        f"{wall:.3f} s, {len(frames) / wall:.1f} frames/s, {sum(n for n, _ in found)} segments, "
        f"cpu {cpu:.3f} s"
    )


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 2)
