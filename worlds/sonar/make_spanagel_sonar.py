#!/usr/bin/env python3
"""Write a sonar-like wall map of the Spanagel 5th-floor hall (corridor and
elevator lobby) as `world from-sonar` reads it: spanagel-hall.csv.

An independent peer of modelsight's own test sampler (tests/common/sonar.rs):
it reads the hand-made model's numbers straight from worlds/spanagel-5th.ron,
turns the hallway's boundary into the robot frame the file declares
(robot = (y, 98 in - x), inches to metres), and cuts every wall into short
noisy pieces as a sonar line fitter would give them: 0.2-1.5 m long,
1-3 cm off the wall, up to 0.5 deg misaligned, overlapping, some dropped,
corners poorly seen, nothing across doorways. Deterministic (seeded).

    python3 worlds/sonar/make_spanagel_sonar.py
"""
import math
import pathlib
import random
import re

HERE = pathlib.Path(__file__).resolve().parent
WORLD = HERE.parent / "spanagel-5th.ron"
IN = 0.0254


def polygon(text, pid):
    m = re.search(r'Polygon\(id: "%s",.*?vertices: \[(.*?)\]\)' % pid, text, re.S)
    return [(float(a), float(b)) for a, b in re.findall(r"\((-?[\d.]+), (-?[\d.]+), \"", m.group(1))]


def rect(text, pid):
    p = polygon(text, pid)
    xs, ys = [q[0] for q in p], [q[1] for q in p]
    return (min(xs), min(ys)), (max(xs), max(ys))


def main():
    text = WORLD.read_text()
    (c0, c1), (l0, l1) = rect(text, "H1P2"), rect(text, "H1P3")
    ring = [(c0[0], c0[1]), (c0[0], c1[1]), (c1[0], c1[1]), (c1[0], l1[1]),
            (l1[0], l1[1]), (l1[0], l0[1]), (c1[0], l0[1]), (c1[0], c0[1])]
    floor = polygon(text, "H1P1")
    rng = random.Random(1993)
    out = []
    for i, a in enumerate(ring):
        b = ring[(i + 1) % len(ring)]
        length = math.dist(a, b)
        d = ((b[0] - a[0]) / length, (b[1] - a[1]) / length)
        # Stretches of this boundary edge that the floor polygon's edges cover are wall.
        cov = []
        for k, p in enumerate(floor):
            q = floor[(k + 1) % len(floor)]
            off = lambda x: abs((x[0] - a[0]) * d[1] - (x[1] - a[1]) * d[0])
            if off(p) < 0.01 and off(q) < 0.01:
                tp = (p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]
                tq = (q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1]
                t0, t1 = max(min(tp, tq), 0), min(max(tp, tq), length)
                if t1 > t0:
                    cov.append((t0 * IN, t1 * IN))
        cov.sort()
        walls, t = [], None
        for s0, s1 in cov:
            if t is not None and s0 <= t + 0.0003:
                walls[-1] = (walls[-1][0], max(walls[-1][1], s1))
            else:
                walls.append((s0, s1))
            t = walls[-1][1]
        # Corners are poorly seen.
        walls[0] = (walls[0][0] + rng.uniform(0, 0.15), walls[0][1])
        walls[-1] = (walls[-1][0], walls[-1][1] - rng.uniform(0, 0.15))
        A = to_robot(a)
        B = to_robot(b)
        for s0, s1 in walls:
            pieces, p = [], s0
            while p < s1 - 1e-6:
                q = min(p + rng.uniform(0.2, 1.5), s1)
                pieces.append((p, q))
                if q >= s1:
                    break
                p = max(q - rng.uniform(0.0, 0.3), p + 0.05)
            # Drop some inner pieces, but never leave a hole wider than
            # 0.3 m: a wider one is a doorway by definition, which no
            # method could tell from a real one.
            kept = []
            for k, (p, q) in enumerate(pieces):
                inner = 0 < k < len(pieces) - 1
                reach = kept[-1][1] if kept else s0
                if inner and rng.random() < 0.1 and pieces[k + 1][0] - reach <= 0.3:
                    continue
                kept.append((p, q))
            for p, q in kept:
                out.append(piece(A, B, length * IN, p, q, rng))
    rng.shuffle(out)
    lines = ["# Sonar-like wall segments of the Spanagel 5th-floor hall (corridor and elevator lobby),",
             "# robot frame (REP 103), metres; written by make_spanagel_sonar.py from worlds/spanagel-5th.ron.",
             "x1,y1,x2,y2,weight"]
    lines += ["%.4f,%.4f,%.4f,%.4f,%.2f" % s for s in out]
    (HERE / "spanagel-hall.csv").write_text("\n".join(lines) + "\n")


def to_robot(p):
    return (p[1] * IN, (98.0 - p[0]) * IN)


def piece(A, B, length, p, q, rng):
    d = ((B[0] - A[0]) / length, (B[1] - A[1]) / length)
    n = (-d[1], d[0])
    off = max(-0.03, min(0.03, rng.gauss(0, 0.015)))
    ang = math.radians(rng.uniform(-0.5, 0.5))
    m = (p + q) / 2
    c = (A[0] + d[0] * m + n[0] * off, A[1] + d[1] * m + n[1] * off)
    e = (d[0] * math.cos(ang) - n[0] * math.sin(ang), d[1] * math.cos(ang) - n[1] * math.sin(ang))
    h = (q - p) / 2
    w = round(rng.uniform(0.5, 1.0), 2)
    return (c[0] - e[0] * h, c[1] - e[1] * h, c[0] + e[0] * h, c[1] + e[1] * h, w)


if __name__ == "__main__":
    main()
