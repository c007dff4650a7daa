#!/usr/bin/env python3
"""Which frames of a set two modelsight binaries report differently.

Usage (from the project root): python3 scripts/eval/same.py OLD_BIN NEW_BIN DIR [--jpeg] [--camera C.ron]
Runs `detect` with each binary on every frame (the reported pose) and prints the frames whose
JSON reports differ, with the obstacles each found. Standard library only; test tooling.
"""
import json, os, subprocess, sys, tempfile, concurrent.futures as cf

def main():
    a = sys.argv[1:]
    old, new, root = a[0], a[1], os.path.abspath(a[2])
    jpeg = "--jpeg" in a
    cam = a[a.index("--camera") + 1] if "--camera" in a else "cameras/yamabico-jvc.ron"
    truth = json.load(open(os.path.join(root, "truth.json")))
    frames = [f for f in truth["frames"] if os.path.exists(os.path.join(root, f["file"]))]
    tmp = tempfile.mkdtemp()
    def run(args):
        b, tag, fr = args
        p = fr["reported_pose_vision"]
        img = os.path.join(root, fr["file"])
        if jpeg:
            img = img.replace("frames/", "frames-jpeg/").replace(".png", ".jpg")
        out = os.path.join(tmp, "%s_%03d.json" % (tag, fr["index"]))
        subprocess.run([b, "detect", img, "--world", "worlds/spanagel-5th.ron", "--camera", cam, "--pose",
                        "%s,%s,%s" % (p["x_in"], p["y_in"], p["theta_deg"]), "--frame", "vision", "--json", out],
                       capture_output=True)
        return open(out).read() if os.path.exists(out) else ""
    jobs = [(b, t, f) for f in frames for b, t in ((old, "old"), (new, "new"))]
    with cf.ThreadPoolExecutor(os.cpu_count() or 2) as ex:
        res = list(ex.map(run, jobs))
    diff = 0
    for i, fr in enumerate(frames):
        o, n = res[2 * i], res[2 * i + 1]
        if o != n:
            diff += 1
            show = lambda s: [("%.2f" % x["range_m"], "%.2f" % x["lateral_left_m"], "%.2f" % x["lateral_right_m"])
                              for x in json.loads(s)["obstacles"]] if s else "failed"
            print("frame %03d [%s]: old %s -> new %s" % (fr["index"], fr.get("condition", "-"), show(o), show(n)))
    print("%d of %d frames differ" % (diff, len(frames)))

if __name__ == "__main__":
    main()
