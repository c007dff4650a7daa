"""Check a run's annotated.mcap with readers independent of modelsight.

    python3 check_annotated.py ANNOTATED.mcap INPUT.mcap REPORT.json [FORWARD,LATERAL,HEIGHT,TILT_DEG]

Reads the file with the official `mcap` reader and decodes every
annotation message with `mcap-protobuf-support` against the schemas the
file carries, builds the expected protobuf classes from
`foxglove-schemas-protobuf` to check the schemas' names, then compares
what it finds with the report (the JSON modelsight wrote beside it) and
the input log:

- each annotation topic has its Foxglove schema (protobuf), one message per
  frame (two transforms), at the frame's log time, whose `timestamp` is that
  log time;
- the images are the input's messages byte for byte, with the same schema
  (name, encoding, data) and message encoding;
- every obstacle's box is a closed polyline whose corners are within 0.5 px
  of the report's `left`, `right`, `top`, `bottom`, with its range in a text;
- every obstacle's cube in base_link sits at the camera's forward offset plus
  the range (plus half the slab's depth), between the lateral edges, as tall
  as the obstacle; the shifted path lies at `shift_m`;
- with the camera's mounting given (metres, degrees down), the
  base_link -> camera transform puts the camera there, its optical axis
  (z) forward and tilted down by the tilt, its x axis to the right;
- the pose is the refined robot pose when accepted (else the logged one), in
  `map`, and the map -> base_link transform is that pose.

Prints a JSON summary and exits 0, or prints what failed and exits 1.
"""

import json
import math
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.ImageAnnotations_pb2 import ImageAnnotations
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

TOPICS = {
    "/modelsight/annotations": ImageAnnotations.DESCRIPTOR.full_name,
    "/modelsight/scene": SceneUpdate.DESCRIPTOR.full_name,
    "/modelsight/pose": PoseInFrame.DESCRIPTOR.full_name,
    "/modelsight/transforms": FrameTransform.DESCRIPTOR.full_name,
}
LINE_LOOP = 2  # foxglove.PointsAnnotation.Type.LINE_LOOP
DEPTH_M = 0.05  # the slab modelsight draws behind an obstacle's front face
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
    return ok


def ns(ts):
    return ts.seconds * 1_000_000_000 + ts.nanos


def read_report(path):
    text = open(path).read()
    report = json.loads(text)
    return report, report["frames"]


def rotate(q, v):
    """v rotated by the unit quaternion q (x, y, z, w)."""
    x, y, z, w = q.x, q.y, q.z, q.w
    vx, vy, vz = v
    # t = 2 q_vec x v; v' = v + w t + q_vec x t
    tx, ty, tz = 2 * (y * vz - z * vy), 2 * (z * vx - x * vz), 2 * (x * vy - y * vx)
    return (vx + w * tx + (y * tz - z * ty), vy + w * ty + (z * tx - x * tz), vz + w * tz + (x * ty - y * tx))


def main(annotated, input_path, report_path, mounting=None):
    report, frames = read_report(report_path)
    by_time = {f["stamp_ns"]: f for f in frames}
    image_topic = report["settings"]["image_topic"]

    with open(annotated, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        header = reader.get_header()
        check(header.library == "modelsight", f"library {header.library!r}")
        schema_of = {}
        for c in summary.channels.values():
            s = summary.schemas.get(c.schema_id)
            schema_of[c.topic] = (s.name, s.encoding, bytes(s.data), c.message_encoding)
        for topic, name in TOPICS.items():
            check(topic in schema_of, f"no channel {topic}")
            if topic in schema_of:
                n, enc, _, menc = schema_of[topic]
                check((n, enc, menc) == (name, "protobuf", "protobuf"),
                      f"{topic}: schema {n} {enc} {menc}, expected {name}")
        decoded = {t: [] for t in TOPICS}
        for schema, channel, message, proto in reader.iter_decoded_messages(
                topics=list(TOPICS)):
            check(proto.DESCRIPTOR.full_name == TOPICS[channel.topic],
                  f"{channel.topic}: decoded as {proto.DESCRIPTOR.full_name}")
            decoded[channel.topic].append((message.log_time, message.publish_time, proto))
        f.seek(0)
        images = [(m.log_time, bytes(m.data)) for _, c, m in
                  make_reader(f).iter_messages(topics=[image_topic])]

    with open(input_path, "rb") as f:
        reader = make_reader(f)
        logged = [(m.log_time, bytes(m.data), (s.name, s.encoding, bytes(s.data), c.message_encoding))
                  for s, c, m in reader.iter_messages(topics=[image_topic])
                  if m.log_time in by_time]
    check([(t, d) for t, d, _ in logged] == images,
          f"images: {len(images)} written, {len(logged)} in the input at the report's times, or bytes differ")
    if logged:
        check(schema_of.get(image_topic) == logged[0][2], "image schema or encoding differs from the input's")

    # One message per frame (two transforms), at its log time.
    for topic, got in decoded.items():
        per = 2 if topic.endswith("transforms") else 1
        times = sorted(t for t, _, _ in got)
        check(times == sorted(list(by_time) * per), f"{topic}: log times {times[:3]}... differ from the frames'")
        for t, p, proto in got:
            check(t == p, f"{topic}: publish time {p} != log time {t}")
            stamped = [proto] + list(getattr(proto, "points", [])) + list(getattr(proto, "texts", [])) \
                + list(getattr(proto, "entities", []))
            for m in stamped:
                if "timestamp" in m.DESCRIPTOR.fields_by_name:
                    check(m.HasField("timestamp") and ns(m.timestamp) == t,
                          f"{topic}: {m.DESCRIPTOR.name} timestamp is not the log time {t}")

    ann = {t: m for t, _, m in decoded["/modelsight/annotations"]}
    scene = {t: m for t, _, m in decoded["/modelsight/scene"]}
    pose = {t: m for t, _, m in decoded["/modelsight/pose"]}
    tf = {}
    for t, _, m in decoded["/modelsight/transforms"]:
        tf[(t, m.parent_frame_id, m.child_frame_id)] = m

    boxes = cubes = paths = 0
    for t, fr in by_time.items():
        if "skipped" in fr:
            continue
        obstacles = fr["obstacles"] + fr["not_avoided"]
        a = ann.get(t)
        if not check(a is not None, f"frame {fr['index']}: no annotations"):
            continue
        loops = [[(p.x, p.y) for p in pa.points] for pa in a.points if pa.type == LINE_LOOP]
        texts = [x.text for x in a.texts]
        for o in obstacles:
            want = [(o["left"], o["top"]), (o["right"], o["top"]),
                    (o["right"], o["bottom"]), (o["left"], o["bottom"])]
            found = any(len(l) == 4 and all(abs(x - wx) <= 0.5 and abs(y - wy) <= 0.5
                                            for (x, y), (wx, wy) in zip(l, want)) for l in loops)
            check(found, f"frame {fr['index']}: no box within 0.5 px of {want}")
            check(any(f"{o['range_m']:.2f} m" in s for s in texts),
                  f"frame {fr['index']}: no text with range {o['range_m']:.2f} m")
            boxes += found

        mount = tf.get((t, "base_link", "camera"))
        robot = tf.get((t, "map", "base_link"))
        if not check(mount is not None and robot is not None, f"frame {fr['index']}: transforms missing"):
            continue
        if mounting:
            fwd, lat, height, tilt = (float(v) for v in mounting.split(","))
            tr = mount.translation
            check(abs(tr.x - fwd) < 1e-9 and abs(tr.y - lat) < 1e-9 and abs(tr.z - height) < 1e-9,
                  f"camera at {tr}, expected {mounting}")
            zc = rotate(mount.rotation, (0, 0, 1))
            xc = rotate(mount.rotation, (1, 0, 0))
            tz = math.radians(tilt)
            check(all(abs(a - b) < 1e-9 for a, b in zip(zc, (math.cos(tz), 0, -math.sin(tz)))),
                  f"optical axis {zc} is not forward, {tilt} deg down")
            check(all(abs(a - b) < 1e-9 for a, b in zip(xc, (0, -1, 0))), f"optical x {xc} is not to the right")
        entities = {e.id: e for e in scene[t].entities}
        check(len(scene[t].deletions) == 1 and scene[t].deletions[0].type == 1,
              f"frame {fr['index']}: the scene update does not first delete all")
        for k, o in enumerate(obstacles):
            e = entities.get(f"obstacle/{k}")
            if not check(e is not None and e.frame_id == "base_link" and len(e.cubes) == 1,
                         f"frame {fr['index']}: no cube obstacle/{k} in base_link"):
                continue
            c = e.cubes[0]
            x = mount.translation.x + o["range_m"] + DEPTH_M / 2
            y = (o["lateral_left_m"] + o["lateral_right_m"]) / 2
            ok = (abs(c.pose.position.x - x) < 1e-9 and abs(c.pose.position.y - y) < 1e-9
                  and abs(c.pose.position.z - o["height_m"] / 2) < 1e-9
                  and abs(c.size.y - abs(o["lateral_left_m"] - o["lateral_right_m"])) < 1e-9
                  and abs(c.size.z - o["height_m"]) < 1e-9)
            check(ok, f"frame {fr['index']}: cube {k} at {c.pose.position} size {c.size}, expected x {x} y {y}")
            cubes += ok
        if fr["decision"] == "shift":
            e = entities.get("path")
            ok = e is not None and len(e.lines) == 1 and all(
                abs(p.y - fr["shift_m"]) < 1e-9 for p in e.lines[0].points)
            check(ok, f"frame {fr['index']}: no path at shift {fr['shift_m']}")
            paths += ok
        else:
            check("path" not in entities, f"frame {fr['index']}: a path without a shift")

        r = fr["pose_refinement"]
        used = r["robot_pose"] if r and r["accepted"] else fr["robot_pose"]
        p = pose[t]
        q = p.pose.orientation
        yaw = math.degrees(math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y ** 2 + q.z ** 2)))
        check(p.frame_id == "map" and abs(p.pose.position.x - used["x"]) < 1e-9
              and abs(p.pose.position.y - used["y"]) < 1e-9 and abs(yaw - used["theta_deg"]) < 1e-6,
              f"frame {fr['index']}: pose {p.pose} is not {used}")
        check(abs(robot.translation.x - used["x"]) < 1e-9 and abs(robot.translation.y - used["y"]) < 1e-9
              and all(abs(getattr(robot.rotation, k) - getattr(q, k)) < 1e-12 for k in "xyzw"),
              f"frame {fr['index']}: map -> base_link is not the pose")

    print(json.dumps({"frames": len(by_time), "images": len(images), "boxes": boxes,
                      "cubes": cubes, "paths": paths, "failures": failures}))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:5]))
