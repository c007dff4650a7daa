#!/usr/bin/env python3
"""Render the photoreal variety frames of ../shared/dev-set/tools/render_variety.py for any
modelsight camera file (cameras/*.ron): its image size, focal lengths, principal point,
lens distortion (Brown-Conrady, as modelsight and OpenCV define it), mounting height and tilt.

Usage (from the project root; a Python with bpy, numpy, shapely, pillow, opencv, e.g. /work/venv):
    python scripts/eval/render_camera.py CAMERA.ron DIR --seed N [--frames 0-19] [--samples S]
        [--plan-only] [--check | --check-only] [--tools T] [--bin B] [--model-world W]

DIR/tools is a copy of the tools folder (made when absent); the renderer writes its truth.json and
frames/ there (DIR/truth.json and DIR/frames link to them, so scripts/eval/score.py DIR --camera
CAMERA.ron works). EVAL_TMP is set to DIR/tmp. truth.json always holds the plan of all 40 frames;
--frames renders a subset (render_variety adds render statistics to truth.json only for all 40).
--check (after rendering) or --check-only measures the rendered frames against modelsight's model
lines and the truth's bboxes against mask renders: DIR/camera_check.json (see scripts/eval/README.md).

How: render_variety is imported from the copy as a module and its module-level camera constants
(IMG_W, IMG_H, F_PX, CX, CY, CAM_H_IN, PITCH_DEG, and cam_axes's pitch default, bound at def time)
are patched before anything is planned or rendered; render_variety does not import render_eval,
so nothing else holds the camera. The truth's image projections (bbox_px, bbox_px_clipped,
front_face_px, base_row_px, ...) go through `project`, replaced by fx/fy/cx/cy plus the lens: they
are positions in the *observed* (distorted) frame, bboxes taken over densely sampled edges
(straight edges bow under distortion); each obstacle and distractor also gets "image_ideal", the
same numbers in the ideal pinhole image (what modelsight works in after undistorting its lines).
World quantities (range_cm, lateral_*_cm, poses) do not depend on the camera's intrinsics.

With a lens (or fx != fy) Blender renders the ideal pinhole image over a larger field (everything
the sensor sees plus a margin, on the output's pixel grid shifted by whole pixels), and
`Scene.render_linear` resamples it into the distorted frame (per output pixel centre: undistort by
Newton's method, bilinear sample) before render_variety's post-processing (gain, vignetting,
motion blur, optics blur, noise, 8 bit), so the sensor effects apply to the final image. A camera
without distortion and with fx == fy is rendered directly. The principal point is the Blender
camera's shift in both cases.

The planner's border-cut boxes (bottom cut: 270..340 cm; side cut: 380..470 cm, 40..170 cm off
the centre line) fit only the thesis camera's 30 deg field; for another camera the windows are
searched with render_variety's own acceptance test (Patched.search_windows) and written into a
copy of make_plan. The thesis camera keeps render_variety's make_plan untouched.
"""
import argparse
import importlib
import json
import math
import os
import re
import shutil
import sys

import numpy as np

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DEFAULT_TOOLS = os.path.normpath(os.path.join(REPO, "..", "shared", "dev-set", "tools"))
UNIT_M = {"inch": 0.0254, "in": 0.0254, "cm": 0.01, "m": 1.0}


# --------------------------------------------------------------------------
# camera file (RON), read with regular expressions
# --------------------------------------------------------------------------

def _strip_comments(text):
    out = []
    for line in text.splitlines():
        # no camera field holds "//" inside a string but the name; keep quoted text intact
        m = re.match(r'^((?:[^"/]|"[^"]*"|/(?!/))*)//', line)
        out.append(m.group(1) if m else line)
    return "\n".join(out)


def _block(text, key):
    """The parenthesised value of `key: ( ... )` (nested parentheses allowed), or None."""
    m = re.search(r"\b%s\s*:\s*" % re.escape(key), text)
    if not m:
        return None
    i = m.end()
    if text[i:i + 4] == "None":
        return "None"
    if text[i:i + 5] == "Some(":
        i += 5
    if text[i] != "(":
        raise ValueError("camera file: %s: expected ( ... )" % key)
    depth = 0
    for j in range(i, len(text)):
        if text[j] == "(":
            depth += 1
        elif text[j] == ")":
            depth -= 1
            if depth == 0:
                return text[i + 1:j]
    raise ValueError("camera file: %s: unbalanced parentheses" % key)


def _num(block, key, default=None):
    m = re.search(r"\b%s\s*:\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)" % re.escape(key), block or "")
    if not m:
        if default is None:
            raise ValueError("camera file: missing %s" % key)
        return default
    return float(m.group(1))


def read_camera(path):
    raw = open(path).read()
    t = _strip_comments(raw)
    name = re.search(r'\bname\s*:\s*"([^"]*)"', t)
    units = re.search(r"\bunits\s*:\s*([A-Za-z]+)", t)
    unit = (units.group(1).lower() if units else "m")
    if unit not in UNIT_M:
        raise ValueError("camera file: unknown units %r" % unit)
    if re.search(r"\burdf\s*:", t) and _block(t, "mounting") is None:
        raise ValueError("camera file: a URDF mounting is not supported here; write mounting: (...)")
    img, fl, pp, mo = (_block(t, k) for k in ("image", "focal_length_px", "principal_point_px", "mounting"))
    dist = _block(t, "distortion")
    cam = {
        "name": name.group(1) if name else os.path.basename(path),
        "file": os.path.abspath(path),
        "units": unit,
        "width": int(_num(img, "width")), "height": int(_num(img, "height")),
        "fx": _num(fl, "fx"), "fy": _num(fl, "fy"),
        "cx": _num(pp, "x"), "cy": _num(pp, "y"),
        "height_in": _num(mo, "height") * UNIT_M[unit] / 0.0254,
        "tilt_down_deg": _num(mo, "tilt_down_deg"),
        "forward": _num(mo, "forward", 0.0), "lateral": _num(mo, "lateral", 0.0),
        "roll_deg": _num(mo, "roll_deg", 0.0), "yaw_deg": _num(mo, "yaw_deg", 0.0),
        "distortion": None,
    }
    if dist not in (None, "None"):
        d = {k: _num(dist, k, 0.0) for k in ("k1", "k2", "p1", "p2", "k3")}
        if any(d.values()):
            cam["distortion"] = d
    for k in ("forward", "lateral", "roll_deg", "yaw_deg"):
        if cam[k] != 0.0:
            raise ValueError("camera file: mounting %s = %g: the renderer puts the optical centre on the robot's "
                             "(x, y) with only a downward tilt; offsets, roll and yaw are not supported" % (k, cam[k]))
    return cam


# --------------------------------------------------------------------------
# lens model: modelsight's src/camera.rs (OpenCV's Brown-Conrady on x' = (u - cx) / fx)
# --------------------------------------------------------------------------

def distort_norm(d, x, y):
    r2 = x * x + y * y
    rad = 1.0 + r2 * (d["k1"] + r2 * (d["k2"] + r2 * d["k3"]))
    return (x * rad + 2.0 * d["p1"] * x * y + d["p2"] * (r2 + 2.0 * x * x),
            y * rad + d["p1"] * (r2 + 2.0 * y * y) + 2.0 * d["p2"] * x * y)


def undistort_norm(d, tx, ty, iters=20):
    """Newton's method on the 2x2 Jacobian from the observed point (as Camera::undistort)."""
    tx, ty = np.asarray(tx, float), np.asarray(ty, float)
    x, y = tx.copy(), ty.copy()
    for _ in range(iters):
        dx, dy = distort_norm(d, x, y)
        ex, ey = dx - tx, dy - ty
        r2 = x * x + y * y
        rad = 1.0 + r2 * (d["k1"] + r2 * (d["k2"] + r2 * d["k3"]))
        dr = d["k1"] + r2 * (2.0 * d["k2"] + 3.0 * d["k3"] * r2)
        cross = 2.0 * x * y * dr + 2.0 * d["p1"] * x + 2.0 * d["p2"] * y
        a = rad + 2.0 * x * x * dr + 2.0 * d["p1"] * y + 6.0 * d["p2"] * x
        b = cross
        c = cross
        e = rad + 2.0 * y * y * dr + 6.0 * d["p1"] * y + 2.0 * d["p2"] * x
        det = a * e - b * c
        x = x - (e * ex - b * ey) / det
        y = y - (a * ey - c * ex) / det
        if max(float(np.abs(ex).max(initial=0)), float(np.abs(ey).max(initial=0))) < 1e-13:
            break
    return x, y


# --------------------------------------------------------------------------
# patching render_variety
# --------------------------------------------------------------------------

class Patched:
    def __init__(self, rv, cam):
        self.rv, self.cam = rv, cam
        self.dist = cam["distortion"]
        self.resample = self.dist is not None or cam["fx"] != cam["fy"]
        self.orig = {k: getattr(rv, k) for k in ("project", "box_image_info", "cylinder_image_info",
                                                 "_flat_image_info", "truth_json", "obstacle_entry",
                                                 "distractor_entry", "poster_entry", "make_plan")}
        self.orig_scene_init = rv.Scene.__init__
        self.orig_render_linear = rv.Scene.render_linear

    # ---- projections
    def project_ideal(self, P_in, pose):
        rv, c = self.rv, self.cam
        x, y, th = pose
        _, _, xc, yc, zc = rv.cam_axes(th)
        C = np.array([x, y, rv.CAM_H_IN])
        rel = np.asarray(P_in, float).reshape(-1, 3) - C
        Xc, Yc, Zc = rel @ xc, rel @ yc, rel @ zc
        return c["cx"] + c["fx"] * Xc / Zc, c["cy"] + c["fy"] * Yc / Zc, Zc

    def project_observed(self, P_in, pose):
        u, v, Z = self.project_ideal(P_in, pose)
        if self.dist is None:
            return u, v, Z
        c = self.cam
        with np.errstate(all="ignore"):
            xd, yd = distort_norm(self.dist, (u - c["cx"]) / c["fx"], (v - c["cy"]) / c["fy"])
        ok = Z > 0
        return np.where(ok, c["cx"] + c["fx"] * xd, u), np.where(ok, c["cy"] + c["fy"] * yd, v), Z

    def _dense_bbox(self, pose, pts, n=48):
        """bbox of the observed image of the convex hull of pts: every segment between two of the points
        (the hull's edges among them), densely sampled and distorted."""
        P = np.asarray(pts, float).reshape(-1, 3)
        i, j = np.triu_indices(len(P), 1)
        t = np.linspace(0.0, 1.0, n)[None, :, None]
        S = (P[i][:, None, :] * (1 - t) + P[j][:, None, :] * t).reshape(-1, 3)
        u, v, Z = self.project_observed(S, pose)
        if (Z <= 0).any():
            return None
        return [float(u.min()), float(v.min()), float(u.max()), float(v.max())]

    def _with_project(self, fn, proj, *a):
        rv = self.rv
        saved = rv.project
        rv.project = proj
        try:
            return fn(*a)
        finally:
            rv.project = saved

    def box_image_info(self, pose, corners, size_cm):
        f = self.orig["box_image_info"]
        ideal = self._with_project(f, self.project_ideal, pose, corners, size_cm)
        info = self._with_project(f, self.project_observed, pose, corners, size_cm)
        if self.dist is not None:
            bb = self._dense_bbox(pose, list(corners.values()))
            if bb is not None:
                info["bbox_px"] = bb
        info["_ideal"] = ideal
        return info

    def cylinder_image_info(self, pose, ctr_in, R_in, H_in, n=1440):
        f = self.orig["cylinder_image_info"]
        ideal = self._with_project(f, self.project_ideal, pose, ctr_in, R_in, H_in, n)
        info = self._with_project(f, self.project_observed, pose, ctr_in, R_in, H_in, n)
        if self.dist is not None:
            # the silhouette's vertical generator lines bow under distortion: sample the whole side
            t = np.linspace(0, 2 * math.pi, 360, endpoint=False)
            z = np.linspace(0.0, H_in, 25)
            T, Zs = np.meshgrid(t, z)
            P = np.column_stack([ctr_in[0] + R_in * np.cos(T.ravel()), ctr_in[1] + R_in * np.sin(T.ravel()),
                                 Zs.ravel()])
            u, v, Z = self.project_observed(P, pose)
            if (Z > 0).all():
                b = info["bbox_px"]
                info["bbox_px"] = [min(b[0], float(u.min())), min(b[1], float(v.min())),
                                   max(b[2], float(u.max())), max(b[3], float(v.max()))]
        info["_ideal"] = ideal
        return info

    def _flat_image_info(self, pose, corners):
        f = self.orig["_flat_image_info"]
        ideal = self._with_project(f, self.project_ideal, pose, corners)
        info = self._with_project(f, self.project_observed, pose, corners)
        if self.dist is not None:
            bb = self._dense_bbox(pose, list(corners.values()))
            if bb is not None:
                info["bbox_px"] = bb
                info["bbox_px_clipped"], info["visible_fraction"] = self.rv._clip_info(bb)
        info["_ideal"] = ideal
        return info

    @staticmethod
    def _finish_image(e):
        """Move the ideal projections out of e["image"] into e["image_ideal"] (with the clipped box)."""
        ideal = e["image"].pop("_ideal", None)
        if ideal is not None:
            if "bbox_px_clipped" not in ideal:
                ideal["bbox_px_clipped"], ideal["visible_fraction"] = Patched._clip_ideal(ideal["bbox_px"])
            e["image_ideal"] = ideal
        return e

    _img_wh = (0, 0)

    @staticmethod
    def _clip_ideal(bb):
        W, H = Patched._img_wh
        u0, v0, u1, v1 = bb
        cl = [max(u0, 0.0), max(v0, 0.0), min(u1, float(W)), min(v1, float(H))]
        area = max(u1 - u0, 1e-9) * max(v1 - v0, 1e-9)
        vis = max(cl[2] - cl[0], 0.0) * max(cl[3] - cl[1], 0.0) / area
        return cl, round(float(vis), 4)

    def obstacle_entry(self, *a, **k):
        return self._finish_image(self.orig["obstacle_entry"](*a, **k))

    def distractor_entry(self, *a, **k):
        return self._finish_image(self.orig["distractor_entry"](*a, **k))

    def poster_entry(self, *a, **k):
        return self._finish_image(self.orig["poster_entry"](*a, **k))

    # ---- truth.json
    def truth_json(self, frames, world_path):
        out = self.orig["truth_json"](frames, world_path)
        c, rv = self.cam, self.rv
        d = c["distortion"]
        out["camera"] = {
            "width": c["width"], "height": c["height"], "fx": c["fx"], "fy": c["fy"], "cx": c["cx"], "cy": c["cy"],
            "principal_point_note": "cx,cy in continuous pixel coordinates with the origin at the top-left corner "
                                    "of the top-left pixel (pixel (i,j) spans [i,i+1]x[j,j+1], centre (i+0.5,j+0.5)),"
                                    " as modelsight's camera files; in the pixel-centre (OpenCV) convention this is "
                                    "(%g, %g)" % (c["cx"] - 0.5, c["cy"] - 0.5),
            "distortion": "none" if d is None else dict(d, model="Brown-Conrady as OpenCV and modelsight "
                                                                  "(src/camera.rs) define it, on x' = (u - cx) / fx, "
                                                                  "y' = (v - cy) / fy"),
            "height_in": rv.CAM_H_IN, "height_cm": rv.CAM_H_IN * rv.IN2CM,
            "pitch_down_deg": rv.PITCH_DEG, "roll_deg": 0.0,
            "mount": "optical centre on the robot centre line at the robot's (x_v, y_v)",
            "camera_file": c["file"], "camera_name": c["name"],
            "rendered_by": "scripts/eval/render_camera.py (render_variety.py with the camera patched in)",
            "plan_border_cut_windows": self.windows}
        if self.resample:
            out["camera"]["render_note"] = (
                "Blender rendered the ideal pinhole image over a larger field (%dx%d px, focal %.4f px, principal "
                "point (%.3f, %.3f)); each output pixel centre was undistorted and the ideal image sampled "
                "bilinearly, before the post-processing" % (self.canvas["w"], self.canvas["h"], self.canvas["f"],
                                                              self.canvas["cx"], self.canvas["cy"]))
        conv = out["frames_conventions"]
        if d is not None:
            conv["image_px"] = ("projections into the OBSERVED (distorted) frame, continuous pixel coordinates "
                                "(see camera): front_face_px are distorted corners, base_row_px the mean row of "
                                "the two distorted front-bottom corners, front_width_px_at_base / front_height_px "
                                "differences of distorted corners, bbox_px the bounds of the distorted silhouette "
                                "(densely sampled edges, which bow under the lens), bbox_px_clipped / "
                                "visible_fraction against the frame. 'image_ideal' holds the same numbers in the "
                                "ideal pinhole image (modelsight undistorts its image lines into it).")
        else:
            conv["image_px"] = "predicted pinhole projections, continuous pixel coordinates (see camera); " \
                               "'image_ideal' holds the same numbers (no lens)"
        return out

    # ---- Blender scene
    def canvas_geometry(self):
        """The ideal render: focal f (px), size, principal point (continuous coords), covering the ideal
        points of every output pixel plus a margin."""
        c = self.cam
        W, H = c["width"], c["height"]
        f = max(c["fx"], c["fy"])
        n = 256
        s = np.linspace(0.0, 1.0, n + 1)
        bu = np.concatenate([s * W, s * W, np.zeros(n + 1), np.full(n + 1, W)])
        bv = np.concatenate([np.zeros(n + 1), np.full(n + 1, H), s * H, s * H])
        tx, ty = (bu - c["cx"]) / c["fx"], (bv - c["cy"]) / c["fy"]
        if self.dist is not None:
            xn, yn = undistort_norm(self.dist, tx, ty)
            ex, ey = distort_norm(self.dist, xn, yn)
            if not (np.abs(ex - tx).max() * c["fx"] < 1e-6 and np.abs(ey - ty).max() * c["fy"] < 1e-6):
                raise ValueError("the lens does not invert on the image border (too strong a distortion)")
        else:
            xn, yn = tx, ty
        m = 4   # margin: bilinear support + pixel filter
        x0 = math.floor(f * xn.min()) - m
        x1 = math.ceil(f * xn.max()) + m
        y0 = math.floor(f * yn.min()) - m
        y1 = math.ceil(f * yn.max()) + m
        # fx == fy: canvas principal point = output principal point minus whole pixels (the canvas grid is the
        # output grid shifted, so near the centre, where the lens barely moves a point, resampling stays sharp)
        if c["fx"] == c["fy"]:
            ox = math.floor(c["cx"] + f * xn.min() - m)
            oy = math.floor(c["cy"] + f * yn.min() - m)
            cxr, cyr = c["cx"] - ox, c["cy"] - oy
            w = int(math.ceil(cxr + f * xn.max() + m))
            h = int(math.ceil(cyr + f * yn.max() + m))
        else:
            cxr, cyr = float(-x0), float(-y0)
            w, h = int(x1 - x0), int(y1 - y0)
        return {"f": f, "w": w, "h": h, "cx": cxr, "cy": cyr}

    def install_scene(self):
        rv, P = self.rv, self
        c = self.cam
        if self.resample:
            self.canvas = self.canvas_geometry()
        else:
            self.canvas = {"f": c["fx"], "w": c["width"], "h": c["height"], "cx": c["cx"], "cy": c["cy"]}
        g = self.canvas
        # Blender (sensor fit horizontal): shift is in units of the image width; +shift_x moves the view
        # window right, so the principal point sits at W/2 - shift_x W from the left; +shift_y moves it up
        # (Blender's y is up), so it sits at H/2 + shift_y W from the top.
        shift_x = (g["w"] / 2.0 - g["cx"]) / g["w"]
        shift_y = (g["cy"] - g["h"] / 2.0) / g["w"]
        self.shift = (shift_x, shift_y)
        orig_init, orig_render = self.orig_scene_init, self.orig_render_linear

        def __init__(self_, surfaces, *a, **k):
            orig_init(self_, surfaces, *a, **k)
            sc, cam = self_.sc, self_.cam.data
            sc.render.resolution_x = g["w"]
            sc.render.resolution_y = g["h"]
            cam.sensor_fit = "HORIZONTAL"
            cam.lens = g["f"] * cam.sensor_width / g["w"]
            cam.shift_x = shift_x
            cam.shift_y = shift_y

        def render_linear(self_, path_exr, seed=0):
            lin = orig_render(self_, path_exr, seed)
            if not P.resample:
                return lin
            return P.resample_image(lin)

        rv.Scene.__init__ = __init__
        rv.Scene.render_linear = render_linear

    def resample_map(self):
        if getattr(self, "_map", None) is not None:
            return self._map
        c, g = self.cam, self.canvas
        v, u = np.mgrid[0:c["height"], 0:c["width"]].astype(float)
        tx, ty = (u + 0.5 - c["cx"]) / c["fx"], (v + 0.5 - c["cy"]) / c["fy"]
        if self.dist is not None:
            xn, yn = undistort_norm(self.dist, tx.ravel(), ty.ravel())
            xn, yn = xn.reshape(tx.shape), yn.reshape(ty.shape)
        else:
            xn, yn = tx, ty
        # continuous canvas coords -> array index space (pixel centres at k + 0.5)
        self._map = (g["cx"] + g["f"] * xn - 0.5, g["cy"] + g["f"] * yn - 0.5)
        return self._map

    def resample_image(self, lin):
        mx, my = self.resample_map()
        h, w = lin.shape[:2]
        x0 = np.floor(mx).astype(int)
        y0 = np.floor(my).astype(int)
        if x0.min() < 0 or y0.min() < 0 or x0.max() + 1 >= w or y0.max() + 1 >= h:
            raise RuntimeError("resampling map leaves the ideal render (%dx%d)" % (w, h))
        fx_, fy_ = (mx - x0)[..., None], (my - y0)[..., None]
        a = lin[y0, x0]
        b = lin[y0, x0 + 1]
        cc = lin[y0 + 1, x0]
        d = lin[y0 + 1, x0 + 1]
        out = (a * (1 - fx_) + b * fx_) * (1 - fy_) + (cc * (1 - fx_) + d * fx_) * fy_
        return out.astype(np.float32)

    # ---- planner: the border-cut windows
    def install_plan(self):
        """make_plan draws border-cut boxes in fixed windows (bottom cut: range 270..340 cm, lateral -30..30;
        side cut: range 380..470 cm, lateral 40..170 cm), which fit the thesis camera's 30 deg field only.
        For another camera the windows are searched (search_windows) and written into a copy of make_plan's
        source (otherwise the same code); the thesis camera keeps the original function."""
        rv = self.rv
        self.windows = None
        if is_thesis_camera(self.cam):
            self.windows = {"bottom_r": [270, 340], "bottom_l": [-30, 30], "side_r": [380, 470],
                            "side_l": [40, 170], "side_bottom_cut_allowed": False,
                            "note": "the thesis camera: render_variety's own windows and make_plan"}
            return
        import inspect
        src = inspect.getsource(self.orig["make_plan"])
        reps = [
            ("r, l = float(rng.uniform(270, 340)), float(rng.uniform(-30, 30))",
             "r, l = float(rng.uniform(*_RC_WIN['bottom_r'])), float(rng.uniform(*_RC_WIN['bottom_l']))"),
            ("r = float(rng.uniform(380, 470))\n"
             "                        l = float(rng.uniform(40, 170)) * (1 if cut == \"left\" else -1)",
             "pose, r, l = _rc_side_draw(pose, ospecs[0], cut, rng)"),
        ]
        for old, new in reps:
            if src.count(old) != 1:
                raise RuntimeError("render_variety.make_plan changed: cannot find %r" % old)
            src = src.replace(old, new)
        src = src.replace("def make_plan(", "def _rc_make_plan(", 1)
        ns = rv.__dict__
        exec(compile(src, rv.__file__ + " (make_plan, windows patched)", "exec"), ns)
        inner = ns.pop("_rc_make_plan")
        P = self

        def make_plan(hall, footprints, seed=rv.SEED):
            if P.windows is None:
                P.windows = P.search_windows(hall, footprints)
            rv._RC_WIN = P.windows
            return inner(hall, footprints, seed)

        def side_draw(pose, spec, cut, rng):
            """A side-cut box: robot x, range and lateral offset drawn in the windows found for its size;
            a size that cannot be cut by that side in this frame is swapped for the one that fits most often."""
            w = P.windows["side"][cut]
            si = spec["size_index"]
            if str(si) not in w["by_size"]:
                si = int(w["best_size"])
                spec.update(size_index=si, size_cm=rv.BOX_SIZES[si], size_name="box%d" % si)
            ws = w["by_size"][str(si)]
            x = round(float(rng.uniform(*ws["x"])), 2)
            r = float(rng.uniform(*ws["r"]))
            l = float(rng.uniform(*ws["l"])) * (1 if cut == "left" else -1)
            return (x, pose[1], pose[2]), r, l

        rv._rc_side_draw = side_draw
        rv.make_plan = make_plan
        orig_ok = rv.obstacle_ok

        def obstacle_ok(ctx, e, others):
            # a side-cut box may also be cut by the bottom when the frame's side sees no floor in the corridor
            if P.windows and P.windows.get("side_bottom_cut_allowed") and e["partial_cut"] in ("left", "right"):
                saved = rv.IMG_H
                rv.IMG_H = 10 ** 9
                try:
                    return orig_ok(ctx, e, others)
                finally:
                    rv.IMG_H = saved
            return orig_ok(ctx, e, others)

        rv.obstacle_ok = obstacle_ok

    def search_windows(self, hall, footprints, log=print, n=1500):
        """Where a border-cut box passes render_variety's own obstacle_ok for this camera: n random draws
        per case (robot x 39..59 in, y 100..1500 in, heading -2..2 deg as the planner draws them; range
        log-uniform 30..900 cm; lateral offset -30..30 cm for a bottom cut, 0..250 cm for a side cut; side cuts
        for every box size). Each window is the span of the passing draws (robot x too, for side cuts).
        When no side-cut box can keep its base in the frame (a wide field in this 2.5 m corridor: the frame's
        sides see wall, not floor), side-cut boxes may also be cut by the bottom (side_bottom_cut_allowed)."""
        rv = self.rv
        ctx = rv.PlanCtx(hall, footprints)
        rng = np.random.default_rng(12345)

        def spec(cut, si):
            return {"kind": "box", "yaw_rel_deg": 0.0, "cut": cut, "decals": [], "tape": False,
                    "material": {"type": "cardboard", "rough": 0.85, "noise_amp": 0.07}, "size_index": si,
                    "size_cm": rv.BOX_SIZES[si], "size_name": "box%d" % si, "albedo": [0.4, 0.25, 0.1],
                    "description": ""}

        def draws(cut, si, lat_range):
            """-> list of (range, |lateral|, robot x, strict pass, pass with the bottom also cut)"""
            out = []
            sp = spec(cut, si)
            sgn = -1.0 if cut == "right" else 1.0
            for _ in range(n):
                pose = (float(rng.uniform(39.0, 59.0)), float(rng.uniform(100.0, 1500.0)),
                        float(rng.uniform(-2.0, 2.0)))
                r, l = float(math.exp(rng.uniform(math.log(30.0), math.log(900.0)))), float(rng.uniform(*lat_range))
                e = rv.obstacle_entry(pose, sp, r, sgn * l)
                self.windows = {"side_bottom_cut_allowed": False}
                strict = rv.obstacle_ok(ctx, e, [])
                self.windows = {"side_bottom_cut_allowed": True}
                relaxed = strict or (cut != "bottom" and rv.obstacle_ok(ctx, e, []))
                if relaxed:
                    out.append((r, abs(l), pose[0], strict, relaxed))
            return out

        def span(v, pad=0.02):
            lo, hi = min(v), max(v)
            d = (hi - lo) * pad
            return [round(lo - d, 2), round(hi + d, 2)]

        out = {}
        hits = draws("bottom", 3, (-30.0, 30.0))
        if not hits:
            raise RuntimeError("no bottom-cut box fits this camera's frame")
        out["bottom_r"] = span([h[0] for h in hits])
        out["bottom_l"] = [-30.0, 30.0]
        out["bottom_hits"] = len(hits)
        side_hits = {cut: {si: draws(cut, si, (0.0, 250.0)) for si in range(5)} for cut in ("left", "right")}
        strict_ok = all(any(h[3] for hs in side_hits[cut].values() for h in hs) for cut in side_hits)
        relax = not strict_ok
        out["side_bottom_cut_allowed"] = relax
        out["side"] = {}
        for cut, by in side_hits.items():
            w = {"by_size": {}}
            for si, hs in by.items():
                hs = [h for h in hs if (h[4] if relax else h[3])]
                if not hs:
                    continue
                x = span([h[2] for h in hs])
                x = [max(39.0, x[0]), 59.0] if cut == "left" else [39.0, min(59.0, x[1])]
                w["by_size"][str(si)] = {"r": span([h[0] for h in hs]), "l": span([h[1] for h in hs]), "x": x,
                                         "hits": len(hs)}
            if not w["by_size"]:
                raise RuntimeError("no %s-cut box fits this camera's frame" % cut)
            w["best_size"] = max(w["by_size"], key=lambda k: w["by_size"][k]["hits"])
            out["side"][cut] = w
        out["note"] = ("searched by scripts/eval/render_camera.py: the spans of range, lateral offset and robot x "
                       "over which render_variety's obstacle_ok passed a border-cut box for this camera, among "
                       "%d random draws per case and box size; a side-cut frame whose box size never fitted gets "
                       "best_size%s" % (n, "; no side-cut box keeps its base in this frame, so side-cut boxes may "
                                           "also be cut by the bottom border" if relax else ""))
        self.windows = out
        log("border-cut windows for %s: %s" % (self.cam["name"], json.dumps({k: v for k, v in out.items()
                                                                             if k != "note"})))
        return out

    def install(self):
        rv, c = self.rv, self.cam
        rv.IMG_W, rv.IMG_H = c["width"], c["height"]
        # F_PX: Scene's lens (overridden below) and brief_prediction (check command only)
        rv.F_PX = c["fx"]
        rv.CX, rv.CY = c["cx"], c["cy"]
        rv.CAM_H_IN = c["height_in"]
        rv.PITCH_DEG = c["tilt_down_deg"]
        rv.cam_axes.__defaults__ = (c["tilt_down_deg"],)
        Patched._img_wh = (c["width"], c["height"])
        rv.project = self.project_observed
        rv.box_image_info = self.box_image_info
        rv.cylinder_image_info = self.cylinder_image_info
        rv._flat_image_info = self._flat_image_info
        rv.obstacle_entry = self.obstacle_entry
        rv.distractor_entry = self.distractor_entry
        rv.poster_entry = self.poster_entry
        rv.truth_json = self.truth_json
        self.install_plan()
        self.install_scene()


def is_thesis_camera(c):
    """The camera render_variety was written for (its module constants)."""
    return (c["width"] == 646 and c["height"] == 486 and abs(c["fx"] - 1205.0) <= 1.0 and c["fx"] == c["fy"]
            and c["cx"] == 323.0 and c["cy"] == 243.0 and c["distortion"] is None
            and abs(c["height_in"] - 34.0) < 1e-9 and abs(c["tilt_down_deg"] - 1.83) < 1e-9)


# --------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------

def parse_frames(s):
    out = set()
    for part in s.split(","):
        part = part.strip()
        if not part:
            continue
        if "-" in part:
            a, b = part.split("-")
            out.update(range(int(a), int(b) + 1))
        else:
            out.add(int(part))
    return sorted(out)


def setup(camera_path, outdir, seed, tools=DEFAULT_TOOLS):
    """Copy the tools, import render_variety from the copy, patch it. Returns (module, Patched)."""
    cam = read_camera(camera_path)
    outdir = os.path.abspath(outdir)
    tdir = os.path.join(outdir, "tools")
    if not os.path.isdir(tdir):
        os.makedirs(outdir, exist_ok=True)
        shutil.copytree(tools, tdir)
        for root, dirs, files in os.walk(tdir):
            for n in dirs + files:
                os.chmod(os.path.join(root, n), 0o755 if n in dirs else 0o644)
        os.chmod(tdir, 0o755)
    os.environ["VARIETY_SEED"] = str(int(seed))
    os.environ["EVAL_TMP"] = os.path.join(outdir, "tmp")   # the renderer's scratch (EXRs, textures), per DIR
    if tdir not in sys.path:
        sys.path.insert(0, tdir)
    if "render_variety" in sys.modules:
        del sys.modules["render_variety"]
    rv = importlib.import_module("render_variety")
    if os.path.dirname(os.path.abspath(rv.__file__)) != tdir:
        raise RuntimeError("imported %s, not the copy in %s" % (rv.__file__, tdir))
    assert rv.SEED == int(seed)
    p = Patched(rv, cam)
    p.install()
    for name in ("truth.json", "frames"):
        link = os.path.join(outdir, name)
        if not os.path.lexists(link):
            os.symlink(os.path.join("tools", name), link)
    return rv, p


# --------------------------------------------------------------------------
# checks: rendered edges vs modelsight's model lines; truth bboxes vs mask renders
# --------------------------------------------------------------------------

def edge_offsets(cam, view, png, search=3.0, min_grad=8.0, excl=5.0, end_skip=5.0, step=2.0, far_m=15.0,
                 lens=True):
    """Sample modelsight's model lines (`view --json`: the ideal image) every `step` px, distort each sample
    (and the line's local direction) through the camera's lens, and find the strongest grey-level gradient
    along the normal within +-search px of the final PNG (cubic interpolation, 0.1 px steps, parabola
    peak). Skipped: samples within excl px of another model line, within 8 px of the frame border, weak
    or ambiguous peaks (< min_grad grey levels / px or < 3x the window's median), line ends, lines beyond
    far_m ahead, and light panels (render_variety hangs them 0.25 in below the ceiling the model puts them
    on). Returns rows (x, y, normal x, normal y, signed offset px, peak, radius from the principal point,
    line index)."""
    import cv2
    W, H = cam["width"], cam["height"]
    d = cam["distortion"] if lens else None

    def D(x, y):
        x, y = np.asarray(x, float), np.asarray(y, float)
        if d is None:
            return x, y
        xd, yd = distort_norm(d, (x - cam["cx"]) / cam["fx"], (y - cam["cy"]) / cam["fy"])
        return cam["cx"] + cam["fx"] * xd, cam["cy"] + cam["fy"] * yd

    img = cv2.imread(png, cv2.IMREAD_COLOR).astype(np.float32).mean(axis=2)
    lines = view["vertical"] + view["horizontal"]
    cover = np.zeros((H, W), np.int32)
    segs = []
    for L in lines:
        a = np.array([L["p1"]["x"], L["p1"]["y"]])
        b = np.array([L["p2"]["x"], L["p2"]["y"]])
        t = np.linspace(0, 1, max(2, int(np.hypot(*(b - a))) + 1))
        qx, qy = D(a[0] * (1 - t) + b[0] * t, a[1] * (1 - t) + b[1] * t)
        m = np.zeros((H, W), np.uint8)
        cv2.polylines(m, [np.round(np.stack([qx, qy], 1) * 16).astype(np.int32)], False, 1,
                      thickness=int(2 * excl + 1), shift=4)
        cover += m
        segs.append((a, b))
    sg = np.arange(-search - 1.0, search + 1.0 + 1e-9, 0.1)
    core = np.abs(sg) <= search
    rows = []
    for li, (a, b) in enumerate(segs):
        L = lines[li]
        if "light" in str(L["source"].get("class", "")).lower():
            continue
        if max(L["p1_robot"][0], L["p2_robot"][0]) > far_m:
            continue
        n_id = np.hypot(*(b - a))
        if n_id < 2 * end_skip + step:
            continue
        u = (b - a) / n_id
        for s in np.arange(end_skip, n_id - end_skip + 1e-9, step):
            p = a + u * s
            x0, y0 = (float(v) for v in D(*p))
            if not (8 <= x0 <= W - 8 and 8 <= y0 <= H - 8) or cover[int(y0), int(x0)] > 1:
                continue
            xa, ya = D(*(p - 0.5 * u))
            xb, yb = D(*(p + 0.5 * u))
            tx, ty = float(xb - xa), float(yb - ya)
            tn = math.hypot(tx, ty)
            nx, ny = -ty / tn, tx / tn
            X = (x0 + sg * nx - 0.5).astype(np.float32)[None]
            Y = (y0 + sg * ny - 0.5).astype(np.float32)[None]
            g = np.abs(np.gradient(cv2.remap(img, X, Y, cv2.INTER_CUBIC)[0], 0.1))
            k = int(np.argmax(np.where(core, g, -1.0)))
            if g[k] < min_grad or g[k] < 3.0 * float(np.median(g)):
                continue
            den = g[k - 1] - 2 * g[k] + g[k + 1]
            off = sg[k] + (0.05 * (g[k - 1] - g[k + 1]) / den if den != 0 else 0.0)
            rows.append((x0, y0, nx, ny, off, g[k], math.hypot(x0 - cam["cx"], y0 - cam["cy"]), li))
    return np.array(rows).reshape(-1, 8)


def offset_summary(cam, R):
    W, H = cam["width"], cam["height"]
    rmax = max(math.hypot(x - cam["cx"], y - cam["cy"]) for x in (0, W) for y in (0, H))

    def st(sel):
        a = np.abs(R[sel, 4])
        if not len(a):
            return {"n": 0}
        return {"n": int(len(a)), "median_abs_px": round(float(np.median(a)), 3),
                "p90_abs_px": round(float(np.percentile(a, 90)), 3), "within_1px": round(float((a <= 1).mean()), 3)}
    allp = np.ones(len(R), bool)
    out = st(allp)
    out["outer_r_gt_0.7"] = st(R[:, 6] > 0.7 * rmax)
    for name, col in (("x", 2), ("y", 3)):   # signed offset along image x (near-vertical lines) / y
        sel = np.abs(R[:, col]) > 0.9
        out["signed_median_%s_px" % name] = round(float(np.median(R[sel, 4] * R[sel, col])), 3) if sel.any() else None
        out["signed_n_%s" % name] = int(sel.sum())
    return out


def check_geometry(rv, p, frames, bin_, world, work, log=print):
    import subprocess
    t = json.load(open(os.path.join(rv.HERE, "truth.json")))
    cam = p.cam
    res = {"method": edge_offsets.__doc__.split("\n\n")[0].replace("\n", " "), "frames": []}
    rows_all = []
    for i in frames:
        fr = t["frames"][i]
        png = os.path.join(rv.HERE, fr["file"])
        if not os.path.exists(png):
            continue
        key = "true_pose_vision" if fr["pose_error"] else "reported_pose_vision"
        q = fr[key]
        pose = "%r,%r,%r" % (q["x_in"], q["y_in"], q["theta_deg"])
        vj = os.path.join(work, "view_%03d.json" % i)
        subprocess.run([bin_, "view", "--world", world, "--camera", cam["file"], "--pose", pose, "--frame", "vision",
                        "--json", vj], check=True, capture_output=True)
        view = json.load(open(vj))
        R = edge_offsets(cam, view, png)
        s = offset_summary(cam, R)
        s.update(frame=i, pose=pose, pose_from=key)
        if cam["distortion"] is not None:
            s["without_lens"] = offset_summary(cam, edge_offsets(cam, view, png, lens=False))
        res["frames"].append(s)
        rows_all.append(R)
        log("geometry frame %03d: %s" % (i, json.dumps(s)))
    if rows_all:
        res["all"] = offset_summary(cam, np.vstack(rows_all))
        log("geometry all: %s" % json.dumps(res["all"]))
    return res


def check_masks(rv, frames, samples=16, log=print):
    """Each obstacle emissive in its own channel, rendered (and resampled through the lens) like the frames;
    the mask's bbox (50 % crossings of the column / row maxima, render_variety.measure_mask_bbox) against
    the truth's bbox_px_clipped; edges on the frame border are skipped. Border-cut boxes are reported apart:
    bbox_px_clipped is bbox_px cut to the frame (render_variety's definition), not the bbox of the part in
    view, which differs when the silhouette's extreme point lies outside the frame."""
    t = json.load(open(os.path.join(rv.HERE, "truth.json")))
    world, hall, surfaces, footprints = rv.build_world_v(rv.DEFAULT_WORLD, log=lambda *a: None)
    os.makedirs(rv.TMP_DIR, exist_ok=True)
    sc = rv.Scene(surfaces, samples=samples, mask=True, log=lambda *a: None)
    rows = []
    for i in frames:
        fr = t["frames"][i]
        if not fr["boxes"]:
            continue
        q = fr["true_pose_vision"]
        sc.set_pose((q["x_in"], q["y_in"], q["theta_deg"]))
        sc.set_objects(fr["boxes"], fr["distractors"], mask_style="whole")
        lin = sc.render_linear(os.path.join(rv.TMP_DIR, "check_mask.exr"), seed=3)
        for bi, b in enumerate(fr["boxes"]):
            meas = rv.measure_mask_bbox(lin[:, :, bi])
            tb = b["image"]["bbox_px_clipped"]
            err = [None if tb[k] in (0.0, float(rv.IMG_W), float(rv.IMG_H)) else round(meas[k] - tb[k], 3)
                   for k in range(4)]
            rows.append({"frame": i, "box": bi, "kind": b["kind"], "range_cm": b["range_cm"], "partial": b["partial"],
                         "bbox_truth": [round(v, 2) for v in tb], "bbox_measured": [round(v, 2) for v in meas],
                         "edge_err_px": err})
            log("masks frame %03d box %d %-8s range %6.1f cm  truth %s  measured %s  err %s" % (
                i, bi, b["kind"], b["range_cm"], rows[-1]["bbox_truth"], rows[-1]["bbox_measured"], err))
    out = {"method": check_masks.__doc__.replace("\n", " "), "samples": samples, "boxes": rows}
    for name, sel in (("uncut", False), ("border_cut", True)):
        e = np.array([abs(v) for r in rows if r["partial"] == sel for v in r["edge_err_px"] if v is not None])
        if len(e):
            out[name] = {"n_edges": int(len(e)), "max_abs_err_px": round(float(e.max()), 3),
                         "mean_abs_err_px": round(float(e.mean()), 3),
                         "median_abs_err_px": round(float(np.median(e)), 3)}
            log("masks %s: %s" % (name, out[name]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("camera")
    ap.add_argument("dir")
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--frames", default="0-39", help="e.g. 0-19 or 0,5,7 (default all 40)")
    ap.add_argument("--samples", type=int, default=32)
    ap.add_argument("--tools", default=DEFAULT_TOOLS)
    ap.add_argument("--world", default="")
    ap.add_argument("--plan-only", action="store_true", help="write truth.json, render nothing")
    ap.add_argument("--check", action="store_true",
                    help="after rendering, check the frames: edges vs modelsight's model lines, truth bboxes vs "
                         "mask renders (DIR/camera_check.json)")
    ap.add_argument("--check-only", action="store_true", help="check already rendered frames, render nothing")
    ap.add_argument("--bin", default=os.path.join(REPO, "target", "release", "modelsight"))
    ap.add_argument("--model-world", default=os.path.join(REPO, "worlds", "spanagel-5th.ron"),
                    help="modelsight world for the check")
    ap.add_argument("--mask-samples", type=int, default=16)
    args = ap.parse_args()
    rv, p = setup(args.camera, args.dir, args.seed, args.tools)
    c = p.cam
    print("camera %s: %dx%d fx %.2f fy %.2f c (%.2f, %.2f) h %.2f in tilt %.2f deg distortion %s" % (
        c["name"], c["width"], c["height"], c["fx"], c["fy"], c["cx"], c["cy"], c["height_in"], c["tilt_down_deg"],
        c["distortion"]))
    print("blender canvas %s, shift %s; border-cut windows %s" % (p.canvas, p.shift, p.windows))
    frames = parse_frames(args.frames)
    ns = argparse.Namespace(world=args.world or rv.DEFAULT_WORLD, samples=args.samples, outdir="", pose="49,300,0",
                            box=None, gain="", out="", only="")
    if not args.check_only:
        # the plan (truth.json) always; render writes truth.json itself only for a full render
        rv.cmd_plan(ns)
        if args.plan_only:
            return
        full = frames == list(range(rv.N_FRAMES))
        ns.only = "" if full else ",".join(str(i) for i in frames)
        rv.cmd_render(ns)
    if args.check or args.check_only:
        out = {"camera": c["file"], "frames": frames}
        out["geometry"] = check_geometry(rv, p, frames, args.bin, args.model_world, rv.TMP_DIR)
        out["masks"] = check_masks(rv, frames, samples=args.mask_samples)
        path = os.path.join(os.path.abspath(args.dir), "camera_check.json")
        with open(path, "w") as f:
            json.dump(out, f, indent=1)
        print("wrote %s" % path)


if __name__ == "__main__":
    main()
