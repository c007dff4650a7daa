//! The model view (thesis IV.A.2, modelgraphics.h / modelvisibility.h): the
//! world projected into the camera from a pose, with hidden lines removed.
//!
//! Pipeline, one pure function per step:
//! [`scene::Scene::build`] (the world's surfaces and edges, once per world) ->
//! [`project::CameraView::new`] (the camera at a pose) ->
//! [`visibility`] (exact 3-D clipping to the view volume and exact
//! object-space hidden-line removal) -> `postprocess` (the thesis's
//! filtering, merging and horizon) -> [`ModelView`].
//! [`render`] shades the same surfaces into a synthetic camera frame.
//!
//! The model view is in the ideal pinhole image: its lines are straight.
//! The pipeline undistorts the image lines instead (two endpoints each,
//! [`crate::vision::undistort_lines`]; why, in [`crate::camera`]), and
//! [`render`] distorts whole synthetic frames. The lens decides what the
//! view covers, though: with distortion it spans everything the frame
//! shows ([`visible_lines`]), which is more than the ideal image with a
//! barrel lens; drawings of it go through the lens
//! ([`Camera::observed_polyline`]). The mounting's roll and yaw enter
//! through [`Camera::robot_to_optical`].
//!
//! Pixels: origin at the top-left corner of the image, x right, y down;
//! pixel `(i, j)` covers `[i, i + 1) x [j, j + 1)`, so its centre is
//! `(i + 0.5, j + 0.5)` and the image spans `[0, width] x [0, height]`.

pub mod draw;
pub mod floor;
pub(crate) mod postprocess;
pub mod project;
pub mod render;
pub mod scene;
pub mod visibility;

use std::sync::Arc;

use nalgebra::{Matrix3, Point3};
use serde::Serialize;

use crate::camera::Camera;
use crate::frames::{FramedPose, Pose2, PoseError};
pub use crate::pixel::Pixel;
use crate::thresholds::ModelLineThresholds;
use crate::world::World;
use project::CameraView;
use scene::Scene;

/// Where a model line came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineSource {
    /// Instance name. The names are shared (`Arc`), not copied: a model
    /// view makes hundreds of lines per frame, each copied into reports.
    pub instance: Arc<str>,
    /// Polyhedron class.
    pub(crate) class: Arc<str>,
    /// Polygon id and vertex index of the edge's first end (for a polygon edge
    /// from vertex i to i + 1, or the lower end of a vertical edge).
    pub polygon: Arc<str>,
    /// The vertex index (in `polygon`) of the edge's first end.
    pub vertex: usize,
    /// A wall edge between floor and ceiling cells, rather than a polygon edge.
    pub(crate) kind: EdgeKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum EdgeKind {
    /// An edge of a horizontal polygon.
    Horizontal,
    /// A vertical edge.
    Vertical,
}

/// One visible (part of a) model edge in the image. `p1` is the top end of a
/// vertical line and the left end of any other.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelLine {
    /// One end in the ideal image, pixels (top-left origin, y down): the top end of a vertical
    /// line, the left end of any other.
    pub p1: Pixel,
    /// The other end, pixels.
    pub p2: Pixel,
    /// Vertical in the world (a vertical edge), whatever its image slope.
    pub vertical: bool,
    /// Image length, pixels.
    pub length_px: f64,
    /// Which instance, polygon and vertex of the world the edge comes from.
    pub source: LineSource,
    /// The visible part's 3-D endpoints in the robot's body frame, metres
    /// (x forward, y left, z up; origin on the floor below the robot's origin).
    pub p1_robot: Point3<f64>,
    /// The other end, robot body frame, metres.
    pub p2_robot: Point3<f64>,
}

/// Why a view could not be made.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum ViewError {
    /// The pose cannot be used (not finite).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Pose(#[from] PoseError),
}

/// The expected view from one pose: the thesis's vmodlist and hmodlist, and
/// the floor-wall horizon row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelView {
    pub(crate) width: u32,
    pub(crate) height: u32,
    /// Lines of vertical model edges.
    pub vertical: Vec<ModelLine>,
    /// Every other line (the thesis's "horizontal" model lines, hmodlist).
    pub horizontal: Vec<ModelLine>,
    /// The floor-wall horizon row, pixels, top origin.
    pub horizon_row: f64,
    /// Whether a model line gave the horizon (else the thresholds' default row).
    pub horizon_from_model: bool,
}

/// The model view of `world` from `pose`, post-processed with `thresholds`.
pub fn model_view(
    world: &World,
    camera: &Camera,
    pose: FramedPose,
    thresholds: &ModelLineThresholds,
) -> Result<ModelView, ViewError> {
    let scene = Scene::build(world);
    view_scene(&scene, world, camera, pose, thresholds)
}

/// [`model_view`] over a scene built once (many poses of one world).
pub fn view_scene(
    scene: &Scene,
    world: &World,
    camera: &Camera,
    pose: FramedPose,
    thresholds: &ModelLineThresholds,
) -> Result<ModelView, ViewError> {
    Ok(view_at(
        scene,
        camera,
        pose.body_in(&world.frame)?,
        thresholds,
    ))
}

/// [`view_scene`] from the robot's pose in the vision frame's own axes
/// (metres, radians; [`FramedPose::body_in`]), for a caller that holds it.
pub(crate) fn view_at(
    scene: &Scene,
    camera: &Camera,
    body: Pose2,
    thresholds: &ModelLineThresholds,
) -> ModelView {
    finish(visible_lines(scene, camera, body), camera, thresholds)
}

/// Post-process raw visible lines into a [`ModelView`].
pub(crate) fn finish(
    raw: Vec<ModelLine>,
    camera: &Camera,
    thresholds: &ModelLineThresholds,
) -> ModelView {
    let lines = postprocess::filter_lines(raw, camera.ideal_bounds(), thresholds);
    let (vertical, horizontal): (Vec<ModelLine>, Vec<ModelLine>) =
        lines.into_iter().partition(|l| l.vertical);
    let horizontal = postprocess::combine_horizontal(horizontal, thresholds);
    let (horizon_row, horizon_from_model) =
        postprocess::horizon_row(&horizontal, camera.cx, thresholds);
    ModelView {
        width: camera.width,
        height: camera.height,
        vertical,
        horizontal,
        horizon_row,
        horizon_from_model,
    }
}

/// Every visible part of every model edge, before post-processing. `body` is
/// the robot's pose in the vision frame's own axes (see [`FramedPose::body_in_world`]).
///
/// With a distorting lens the view covers what the sensor sees: the view
/// volume spans `Camera::ideal_bounds`, and each visible part is cut to
/// the exact footprint of the frame (`Camera::sees_ideal`), so a model
/// line runs as far as the frame shows it, past the ideal image's corners
/// with a barrel lens.
pub fn visible_lines(scene: &Scene, camera: &Camera, body: Pose2) -> Vec<ModelLine> {
    let lens = camera.distortion.is_some();
    let view = if lens {
        CameraView::through_lens(camera, body)
    } else {
        CameraView::new(camera, body)
    };
    let mut occluders = visibility::Occluders::new(scene, &view);
    // Vision frame -> robot body frame (x forward, y left, z up, origin on the floor under the robot).
    let (s, c) = body.theta.sin_cos();
    let to_body = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    let origin = Point3::new(body.x, body.y, 0.0);
    let mut out = Vec::new();
    let mut ranges = Vec::new();
    let mut seen = Vec::new();
    for e in &scene.edges {
        let a = view.to_optical(&e.a);
        let b = view.to_optical(&e.b);
        occluders.visible_ranges_into(&view, &a, &b, &mut ranges);
        if lens {
            seen.clear();
            for &r in &ranges {
                footprint_ranges(camera, &view, &a, &b, r, &mut seen);
            }
            std::mem::swap(&mut ranges, &mut seen);
        }
        for &(t0, t1) in &ranges {
            let pa = a + (b - a) * t0;
            let pb = a + (b - a) * t1;
            let (xa, ya) = view.project(&pa);
            let (xb, yb) = view.project(&pb);
            let wa = e.a + (e.b - e.a) * t0;
            let wb = e.a + (e.b - e.a) * t1;
            let ra = Point3::from(to_body * (wa - origin));
            let rb = Point3::from(to_body * (wb - origin));
            let (mut p1, mut p2) = ((Pixel { x: xa, y: ya }, ra), (Pixel { x: xb, y: yb }, rb));
            // p1 is the top end of a vertical line and the left end of any other.
            let swap = if e.vertical {
                p2.0.y < p1.0.y
            } else {
                p2.0.x < p1.0.x
            };
            if swap {
                std::mem::swap(&mut p1, &mut p2);
            }
            let length_px = (p2.0.x - p1.0.x).hypot(p2.0.y - p1.0.y);
            if length_px <= 0.0 {
                continue;
            }
            out.push(ModelLine {
                p1: p1.0,
                p2: p2.0,
                vertical: e.vertical,
                length_px,
                source: e.source.clone(),
                p1_robot: p1.1,
                p2_robot: p2.1,
            });
        }
    }
    out
}

/// Samples along a visible part when it is cut to the lens's footprint:
/// the footprint's border bends by at most a few pixels between samples
/// this close, so a part leaves and re-enters it only between two samples
/// at a real crossing.
const FOOTPRINT_SAMPLES: usize = 32;

/// The parts of `a + t (b - a)`, `t` in `range`, whose ideal pixels the
/// sensor sees ([`Camera::sees_ideal`]), appended to `out`. The crossings
/// are found by bisection to 1e-6 of the part.
fn footprint_ranges(
    camera: &Camera,
    view: &CameraView,
    a: &nalgebra::Vector3<f64>,
    b: &nalgebra::Vector3<f64>,
    (t0, t1): (f64, f64),
    out: &mut Vec<(f64, f64)>,
) {
    let seen = |t: f64| {
        let (x, y) = view.project(&(a + (b - a) * t));
        camera.sees_ideal(x, y, 0.0)
    };
    // The crossing between t_in (seen) and t_out (not seen).
    let crossing = |mut t_in: f64, mut t_out: f64| {
        for _ in 0..24 {
            let m = 0.5 * (t_in + t_out);
            if seen(m) {
                t_in = m;
            } else {
                t_out = m;
            }
        }
        t_in
    };
    let at = |k: usize| t0 + (t1 - t0) * k as f64 / FOOTPRINT_SAMPLES as f64;
    let mut start = seen(t0).then_some(t0);
    for k in 1..=FOOTPRINT_SAMPLES {
        let (prev, t) = (at(k - 1), at(k));
        match (start, seen(t)) {
            (None, true) => start = Some(crossing(t, prev)),
            (Some(s), false) => {
                out.push((s, crossing(prev, t)));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, t1));
    }
}
