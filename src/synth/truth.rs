//! Ground truth of a synthetic frame: the boxes the camera sees from the
//! *true* pose, measured as the dev set's `render_eval.py` measures them.
//!
//! A box's *front face* is the side that faces the robot most squarely
//! (its outward normal the most opposed to the true heading); for a box
//! square to the heading it is the face `render_eval.py` calls the front.
//! Then, with `f` the true heading's unit vector and `l` the robot's left:
//!
//! - `range_m`: `(p - camera) . f` of the front face's nearer bottom
//!   corner, the camera being the optical centre on the floor plane. Square
//!   to the heading both corners give the same value, `render_eval.py`'s
//!   range; turned, the nearer corner is the one the lowest base row shows,
//!   which is what detection measures range from.
//! - `lateral_left_m`, `lateral_right_m`: `(p - robot) . l` of the front
//!   face's two vertical edges (robot-local y, left positive), the left the
//!   larger; the robot's centre is the origin, as in detection's lateral.
//! - `width_m`: the front face's width; `height_m`: the box's height.
//! - `id`: the box's name (`name@k` at the k-th place a `jump` motion puts
//!   it); `position_m`: the front face's centre on the floor in the map
//!   frame; `moving`: a `walk` motion moves it now.
//!
//! A box is listed when it is wholly in front of the camera and not hidden:
//! at least half of a grid of points on its front face must be inside the
//! image and show the box in the renderer's z-buffer (not a wall, a door or
//! another box in front, nor the image's border). A box the border cuts
//! (some corner outside the image, through the lens's distortion) is listed
//! `partial`: a box nearer than the bottom row's floor is still in the robot's
//! way, and detection reports it as near, so the truth must hold it too.

use nalgebra::Point3;

use super::scenario::PlacedBox;
use crate::camera::Camera;
use crate::frames::{Pose2, VisionFrame};
use crate::record::{TruthBox, Xy};
use crate::view::project::CameraView;
use crate::view::render::{FaceBuffer, ObstaclesFile, rasterize};
use crate::view::scene::Scene;

/// Share of the front face's sample points that must show the box.
const MIN_VISIBLE_SHARE: f64 = 0.5;
/// Sample points per side of the front face's grid.
const GRID: usize = 5;

/// One box's geometry in the vision frame's own axes, metres.
struct Placed {
    centre: [f64; 2],
    /// Unit vectors of the length and width axes.
    along: [f64; 2],
    across: [f64; 2],
    half_length: f64,
    half_width: f64,
    height: f64,
}

impl Placed {
    fn corners(&self) -> [[f64; 2]; 4] {
        let (c, a, b) = (self.centre, self.along, self.across);
        let (hl, hw) = (self.half_length, self.half_width);
        [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)].map(|(u, v)| {
            [
                c[0] + u * hl * a[0] + v * hw * b[0],
                c[1] + u * hl * a[1] + v * hw * b[1],
            ]
        })
    }

    /// The face most opposed to `heading`: its two bottom corners and width.
    fn front_face(&self, heading: [f64; 2]) -> ([[f64; 2]; 2], f64) {
        let dot = |u: [f64; 2], v: [f64; 2]| u[0] * v[0] + u[1] * v[1];
        // (outward normal, its half-extent, the face's tangent, the face's half-width)
        let sides = [
            (self.along, self.half_length, self.across, self.half_width),
            (self.across, self.half_width, self.along, self.half_length),
        ];
        let mut best: Option<(f64, [[f64; 2]; 2], f64)> = None;
        for (n, d, t, w) in sides {
            for sign in [1.0, -1.0] {
                let n = [sign * n[0], sign * n[1]];
                let score = dot(n, heading);
                let fc = [self.centre[0] + n[0] * d, self.centre[1] + n[1] * d];
                let ends = [
                    [fc[0] + t[0] * w, fc[1] + t[1] * w],
                    [fc[0] - t[0] * w, fc[1] - t[1] * w],
                ];
                if best.as_ref().is_none_or(|b| score < b.0) {
                    best = Some((score, ends, 2.0 * w));
                }
            }
        }
        best.map_or(([[0.0; 2]; 2], 0.0), |(_, ends, w)| (ends, w))
    }
}

/// The boxes of `obstacles` the camera sees from the true pose `body`
/// (vision frame's own axes, metres, radians), nearest first. `scene` holds
/// the world and the boxes, box `k` being the scene's instance
/// `first_box_instance + k`, whose identity is `ids[k]`; the z-buffer is
/// computed only when some box passes the geometric tests. `frame` puts
/// the front faces' centres in the map frame.
pub(crate) fn visible_boxes(
    scene: &Scene,
    first_box_instance: usize,
    obstacles: &ObstaclesFile,
    ids: &[PlacedBox],
    camera: &Camera,
    frame: &VisionFrame,
    body: Pose2,
) -> Vec<TruthBox> {
    let view = CameraView::new(camera, body);
    let m = obstacles.units.metres();
    let (s, c) = body.theta.sin_cos();
    let (heading, left) = ([c, s], [-s, c]);
    let cam = [view.centre.x, view.centre.y];
    let mut buffer: Option<FaceBuffer> = None;
    let mut out = Vec::new();
    for (k, b) in obstacles.boxes.iter().enumerate() {
        let (sy, cy) = b.yaw_deg.to_radians().sin_cos();
        let placed = Placed {
            centre: [b.centre.0 * m, b.centre.1 * m],
            along: [cy, sy],
            across: [-sy, cy],
            half_length: b.size.0 * m / 2.0,
            half_width: b.size.1 * m / 2.0,
            height: b.size.2 * m,
        };
        if !in_front(&view, &placed) {
            continue;
        }
        let partial = !wholly_in_view(&view, camera, &placed);
        let (ends, width) = placed.front_face(heading);
        let buf = buffer.get_or_insert_with(|| rasterize(scene, &view));
        if visible_share(
            scene,
            &view,
            camera,
            buf,
            first_box_instance + k,
            ends,
            placed.height,
        ) < MIN_VISIBLE_SHARE
        {
            continue;
        }
        let along =
            |p: [f64; 2], o: [f64; 2], d: [f64; 2]| (p[0] - o[0]) * d[0] + (p[1] - o[1]) * d[1];
        let robot = [body.x, body.y];
        let lat = ends.map(|p| along(p, robot, left));
        let range = ends
            .iter()
            .map(|&p| along(p, cam, heading))
            .fold(f64::INFINITY, f64::min);
        let mid = frame.vision_local_to_robot(Pose2::new(
            0.5 * (ends[0][0] + ends[1][0]),
            0.5 * (ends[0][1] + ends[1][1]),
            0.0,
        ));
        let id = ids.get(k);
        out.push(TruthBox {
            range_m: range,
            lateral_left_m: lat[0].max(lat[1]),
            lateral_right_m: lat[0].min(lat[1]),
            width_m: width,
            height_m: placed.height,
            partial,
            id: Some(id.map_or_else(|| b.name.clone(), |p| p.id.clone())),
            position_m: Some(Xy { x: mid.x, y: mid.y }),
            moving: id.is_some_and(|p| p.moving),
            footprint_m: Some(
                placed
                    .corners()
                    .iter()
                    .map(|&[x, y]| {
                        let q = frame.vision_local_to_robot(Pose2::new(x, y, 0.0));
                        Xy { x: q.x, y: q.y }
                    })
                    .collect(),
            ),
        });
    }
    out.sort_by(|a, b| a.range_m.total_cmp(&b.range_m));
    out
}

/// Every corner in front of the near plane.
fn in_front(view: &CameraView, p: &Placed) -> bool {
    p.corners().iter().all(|&[x, y]| {
        [0.0, p.height].iter().all(|&z| {
            let o = view.to_optical(&Point3::new(x, y, z));
            !o.z.is_nan() && o.z > view.near
        })
    })
}

/// Every corner in front of the near plane and inside the (observed) image.
fn wholly_in_view(view: &CameraView, camera: &Camera, p: &Placed) -> bool {
    p.corners().iter().all(|&[x, y]| {
        [0.0, p.height].iter().all(|&z| {
            let o = view.to_optical(&Point3::new(x, y, z));
            if o.z.is_nan() || o.z <= view.near {
                return false;
            }
            let (u, v) = view.project(&o);
            let (u, v) = camera.distort(u, v);
            (0.0..=view.width).contains(&u) && (0.0..=view.height).contains(&v)
        })
    })
}

/// Share of a grid of points inside the front face (bottom corners `ends`,
/// `height` tall) that are inside the observed image (through the lens) and
/// at which the z-buffer shows the box's instance.
fn visible_share(
    scene: &Scene,
    view: &CameraView,
    camera: &Camera,
    buf: &FaceBuffer,
    instance: usize,
    ends: [[f64; 2]; 2],
    height: f64,
) -> f64 {
    let mut seen = 0usize;
    for i in 0..GRID {
        // Points inset from the face's edges, where the box is not shared
        // with what borders it in the image.
        let u = (i as f64 + 0.5) / GRID as f64;
        for j in 0..GRID {
            let w = (j as f64 + 0.5) / GRID as f64;
            let p = Point3::new(
                ends[0][0] + u * (ends[1][0] - ends[0][0]),
                ends[0][1] + u * (ends[1][1] - ends[0][1]),
                w * height,
            );
            let o = view.to_optical(&p);
            if o.z.is_nan() || o.z <= 0.0 {
                continue;
            }
            let (x, y) = view.project(&o);
            if !(x >= 0.0 && y >= 0.0 && x < view.width && y < view.height) {
                continue;
            }
            let (u, v) = camera.distort(x, y);
            if !(u >= 0.0 && v >= 0.0 && u < view.width && v < view.height) {
                continue;
            }
            let at = y as usize * buf.width + x as usize;
            let shows_box = buf
                .face
                .get(at)
                .and_then(|&f| scene.faces.get(f as usize))
                .is_some_and(|f| f.instance == instance);
            seen += usize::from(shows_box);
        }
    }
    seen as f64 / (GRID * GRID) as f64
}
