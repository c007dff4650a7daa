#!/usr/bin/env python3
"""OpenCV's LSD (line segment detector) on the frames of benches/vision.rs.

Not part of the product or its tests: a side-by-side reference for
BENCHMARKS.md. Needs `pip install opencv-python-headless`. Usage:

    MODELSIGHT_BENCH_FRAMES=target/bench-frames cargo bench --bench vision
    python3 benches/lsd_compare.py target/bench-frames/*.png

Prints, per frame, the median time of grey conversion + LSD over many runs
on one thread, and the number of segments (all, and those >= 20 px, the
length modelsight's C5 keeps).
"""
import statistics
import sys
import time

import cv2
import numpy as np


def main(paths):
    cv2.setNumThreads(1)
    lsd = cv2.createLineSegmentDetector(cv2.LSD_REFINE_STD)
    print(f"OpenCV {cv2.__version__}, numpy {np.__version__}, threads {cv2.getNumThreads()}")
    for p in paths:
        bgr = cv2.imread(p, cv2.IMREAD_COLOR)
        if bgr is None:
            print(f"{p}: cannot read")
            continue
        times = []
        lines = None
        for _ in range(200):
            t0 = time.perf_counter()
            grey = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)  # NTSC weights, as modelsight
            lines = lsd.detect(grey)[0]
            times.append(time.perf_counter() - t0)
        n = 0 if lines is None else len(lines)
        long = 0
        if lines is not None:
            seg = np.asarray(lines).reshape(-1, 4)
            d = seg[:, 2:4] - seg[:, 0:2]
            long = int((np.hypot(d[:, 0], d[:, 1]) >= 20.0).sum())
        med = statistics.median(times) * 1e3
        print(f"{p}: {bgr.shape[1]}x{bgr.shape[0]}  LSD median {med:.2f} ms  (min {min(times) * 1e3:.2f})  segments {n}, >= 20 px: {long}")


if __name__ == "__main__":
    main(sys.argv[1:])
