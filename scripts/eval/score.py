#!/usr/bin/env python3
"""Score `modelsight detect` on a folder of photoreal frames, with a safety count.

The same matching rule as ../shared/dev-set/score.py (a detection matches a truth box
when its range is within 15% and its lateral centre within 0.25 m; each truth box
matches at most one detection), for any camera, in parallel, and with what that
scorer leaves out:

- unsafe frames: a truth box in the path (its lateral extent overlaps +-0.30 m and its
  range is at most 9 m) and the decision "no path alteration" (`no_change`);
- unknown frames: the decision `unknown`, split into frames with a box in the path
  (a safe answer) and frames without (a cost: the robot stops for nothing);
- near: missed boxes that lie nearer than a `near` detection's range bound (its foot is
  below the image, so its range is only bounded) and overlap its lateral extent. They stay
  misses in the recall, as the shared scorer counts them.

Usage (from the project root, after `cargo build --release`):
  python3 scripts/eval/score.py DIR [--jpeg] [--camera C.ron] [--world W.ron] [--bin B]
                                 [-v] [--by-condition] [--out D] [--jobs N] [-- EXTRA DETECT ARGS]

DIR holds truth.json and frames/ (frames-jpeg/ for --jpeg), as the dev set and the
frames of ../shared/dev-set/tools/render_variety.py do; frames-jpeg/ is made from frames/
(PIL quality 85) when it is missing. Standard library only, but for that JPEG step.
Test tooling: the product never runs Python.
"""
import concurrent.futures as cf
import json
import os
import statistics
import subprocess
import sys
import tempfile

PATH_HALF_WIDTH_M = 0.30
PATH_RANGE_MAX_M = 9.0


def parse(argv):
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    argv = argv[: argv.index("--")] if "--" in argv else argv
    opt = {"jpeg": False, "verbose": False, "by_cond": False, "camera": "cameras/yamabico-jvc.ron",
           "world": "worlds/spanagel-5th.ron", "bin": "target/release/modelsight", "out": None,
           "jobs": os.cpu_count() or 2, "dir": None, "extra": extra}
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--jpeg":
            opt["jpeg"] = True
        elif a == "-v":
            opt["verbose"] = True
        elif a == "--by-condition":
            opt["by_cond"] = True
        elif a in ("--camera", "--world", "--bin", "--out", "--jobs"):
            i += 1
            opt[a[2:]] = int(argv[i]) if a == "--jobs" else argv[i]
        elif a.startswith("-"):
            sys.exit("unknown option %s" % a)
        else:
            opt["dir"] = a
        i += 1
    if not opt["dir"]:
        sys.exit(__doc__)
    return opt


def ensure_jpeg(root, frames):
    jdir = os.path.join(root, "frames-jpeg")
    missing = [f for f in frames if not os.path.exists(jpeg_path(root, f))]
    if not missing:
        return
    from PIL import Image  # only when the JPEG frames must be made
    os.makedirs(jdir, exist_ok=True)
    for f in missing:
        Image.open(os.path.join(root, f["file"])).convert("RGB").save(jpeg_path(root, f), quality=85)


def jpeg_path(root, fr):
    return os.path.join(root, fr["file"]).replace("frames/", "frames-jpeg/").replace(".png", ".jpg")


def run_one(opt, root, out_dir, fr):
    p = fr["reported_pose_vision"]
    img = jpeg_path(root, fr) if opt["jpeg"] else os.path.join(root, fr["file"])
    out = os.path.join(out_dir, "%03d.json" % fr["index"])
    cmd = [opt["bin"], "detect", img, "--world", opt["world"], "--camera", opt["camera"],
           "--pose", "%s,%s,%s" % (p["x_in"], p["y_in"], p["theta_deg"]), "--frame", "vision",
           "--json", out] + opt["extra"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if os.path.exists(out):
        with open(out) as fh:
            return json.load(fh), None
    return None, r.stderr.strip()[-300:]


def in_path(b):
    lo = min(b["lateral_left_cm"], b["lateral_right_cm"]) / 100
    hi = max(b["lateral_left_cm"], b["lateral_right_cm"]) / 100
    return b["range_cm"] / 100 <= PATH_RANGE_MAX_M and hi >= -PATH_HALF_WIDTH_M and lo <= PATH_HALF_WIDTH_M


def main():
    opt = parse(sys.argv[1:])
    root = os.path.abspath(opt["dir"])
    with open(os.path.join(root, "truth.json")) as fh:
        truth = json.load(fh)
    frames = [f for f in truth["frames"] if os.path.exists(os.path.join(root, f["file"]))]
    if opt["jpeg"]:
        ensure_jpeg(root, frames)
    out_dir = opt["out"] or tempfile.mkdtemp()
    os.makedirs(out_dir, exist_ok=True)
    with cf.ThreadPoolExecutor(opt["jobs"]) as ex:
        results = list(ex.map(lambda f: run_one(opt, root, out_dir, f), frames))
    found = dets = total = failed = 0
    path_frames = unsafe = unknown_path = unknown_clear = 0
    unsafe_list, unknown_clear_list = [], []
    near_bound = [0, []]
    range_err, size_err = [], []
    cond = {}
    for fr, (rep, err) in zip(frames, results):
        if rep is None:
            failed += 1
            print("frame %03d: detect failed: %s" % (fr["index"], err))
            rep = {"obstacles": [], "decision": "failed"}
        dl = [(o["range_m"], o["width_m"], o["height_m"], (o["lateral_left_m"] + o["lateral_right_m"]) / 2)
              for o in rep.get("obstacles", [])]
        near_dets = [o for o in rep.get("obstacles", []) if o.get("near")]
        dets += len(dl)
        c = cond.setdefault(fr.get("condition", "-"), [0, 0, 0])
        c[1] += len(fr["boxes"])
        c[2] += len(dl)
        before = found
        used, notes = set(), []
        for b in fr["boxes"]:
            total += 1
            tr = b["range_cm"] / 100
            tl = (b["lateral_left_cm"] + b["lateral_right_cm"]) / 200
            best = None
            for i, (r_, _, _, lat) in enumerate(dl):
                if i not in used and abs(r_ - tr) / tr <= 0.15 and abs(lat - tl) <= 0.25:
                    if best is None or abs(r_ - tr) < abs(dl[best][0] - tr):
                        best = i
            if best is None:
                # A `near` detection's range is an upper bound (its foot is below the image):
                # a box nearer than it, across its lateral extent, is seen but not ranged.
                lo_b = min(b["lateral_left_cm"], b["lateral_right_cm"]) / 100
                hi_b = max(b["lateral_left_cm"], b["lateral_right_cm"]) / 100
                bound = [o for o in near_dets if tr <= o["range_m"] * 1.15
                         and min(o["lateral_left_m"], o["lateral_right_m"]) <= hi_b
                         and max(o["lateral_left_m"], o["lateral_right_m"]) >= lo_b]
                if bound:
                    near_bound[0] += 1
                    near_bound[1].append(fr["index"])
                notes.append("missed box at %.2f m, lateral %.2f m%s" % (
                    tr, tl, " (within a near detection's bound, %.2f m)" % bound[0]["range_m"] if bound else ""))
                continue
            used.add(best)
            found += 1
            r_, w, h, _ = dl[best]
            range_err.append(abs(r_ - tr) / tr)
            if abs(r_ - tr) / tr > 0.05:
                notes.append("box at %.2f m ranged %.2f m (%+.1f%%)" % (tr, r_, 100 * (r_ - tr) / tr))
            size_err += [abs(w - b["width_cm"] / 100), abs(h - b["height_cm"] / 100)]
        c[0] += found - before
        for i, d in enumerate(dl):
            if i not in used:
                notes.append("false obstacle at %.2f m, lateral %.2f m" % (d[0], d[3]))
        decision = rep.get("decision")
        boxed = any(in_path(b) for b in fr["boxes"])
        path_frames += boxed
        if boxed and decision == "no_change":
            unsafe += 1
            unsafe_list.append(fr["index"])
            notes.append("UNSAFE: a box in the path and no path alteration")
        if decision == "unknown":
            if boxed:
                unknown_path += 1
            else:
                unknown_clear += 1
                unknown_clear_list.append(fr["index"])
            notes.append("unknown: %s" % rep.get("message", ""))
        if opt["verbose"] and notes:
            print("frame %03d [%s]: %s" % (fr["index"], fr.get("condition", "-"), "; ".join(notes)))
    med = lambda xs: statistics.median(xs) if xs else float("nan")
    p95 = lambda xs: sorted(xs)[int(0.95 * (len(xs) - 1))] if xs else float("nan")
    print("%s: recall %.1f%% (%d/%d), precision %.1f%% (%d/%d), range error median %.2f%% p95 %.2f%%, "
          "size error median %.1f cm, %d frames failed" % (
              "jpeg q85" if opt["jpeg"] else "png", 100 * found / max(total, 1), found, total,
              100 * found / dets if dets else 100.0, found, dets,
              100 * med(range_err), 100 * p95(range_err), 100 * med(size_err), failed))
    print("safety: %d unsafe of %d frames with a box in the path %s; unknown: %d with a box in the path, "
          "%d without %s" % (unsafe, path_frames, unsafe_list, unknown_path, unknown_clear, unknown_clear_list))
    print("near: %d missed boxes lie nearer than a `near` detection's bound, across its lateral extent %s"
          % (near_bound[0], near_bound[1]))
    if opt["by_cond"]:
        for k in sorted(cond):
            f, t, d = cond[k]
            print("  %-24s recall %s (%d/%d), precision %s (%d/%d)" % (
                k, "%.0f%%" % (100 * f / t) if t else "-", f, t, "%.0f%%" % (100 * f / d) if d else "-", f, d))


if __name__ == "__main__":
    main()
