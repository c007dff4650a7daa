//! Detection (thesis V and VI, `locateimagesupport.h` / `locateobjectsupport.h`):
//! image lines the model does not explain become obstacle outlines, which are
//! ranged, sized and avoided.
//!
//! Stages, each a pure function over owned data:
//! 1. [`classify`](fn@classify): drop image lines above the floor-wall horizon, in the
//!    side or bottom margins, or explained by a model line; mark survivors
//!    above the robot's height as "not an obstacle" (kept for reports).
//! 2. [`isolate`](fn@isolate): pair vertical lines with horizontal ones into obstacle
//!    boxes, by the thesis's single-object or multi-object method.
//! 3. [`measure`](fn@measure): range from the base row, width and height, lateral edges
//!    in the robot frame, the trusted-range flag.
//! 4. [`avoid`](fn@avoid): the chapter VI cases against the clearance L, one shift
//!    clearing every obstacle (or none), the MML commands, the new path.
//!
//! [`detect`] runs them all. Pixels are top-left origin, y down, throughout;
//! where the thesis counts rows from the bottom, the conversion is noted.

pub(crate) mod avoid;
pub(crate) mod base;
pub(crate) mod classify;
pub(crate) mod floor_cue;
pub(crate) mod isolate;
pub(crate) mod measure;
pub(crate) mod profile;
pub mod refine;

use serde::{Deserialize, Serialize};

use image::RgbImage;

use crate::camera::Camera;
use crate::frames::Pose2;
use crate::thresholds::Thresholds;
use crate::view::ModelLine;
use crate::view::floor::FloorRegion;
use crate::vision::ImageLine;

pub use avoid::{Avoidance, AvoidanceCase, Decision, LateralLimits, ObstacleCase, avoid};
pub use classify::{ClassifiedLine, Fate, FloorLimit, classify, robot_height_row};
pub use floor_cue::{UnexplainedRegion, unexplained_region};
pub use isolate::{
    BaseEvidence, BaseHypothesis, Evidence, IsolationMethod, PairOutcome, PairRejection,
    PairSearch, PairTrial, PixelBox, PixelRect, SideSpan, Unranged, UnrangedReason, isolate,
    isolate_explained,
};
pub use measure::{Obstacle, measure};

/// What [`detect`] needs besides the lines.
#[derive(Debug, Clone, Copy)]
pub struct DetectParams<'a> {
    /// The camera the frame was taken with.
    pub camera: &'a Camera,
    /// The thresholds, in that camera's pixels.
    pub thresholds: &'a Thresholds,
    /// The floor-wall horizon row (top origin), from the model view
    /// ([`crate::view::ModelView::horizon_row`]): the thesis's filter, used
    /// only when no floor region is given; reported for reference.
    pub horizon_row: f64,
    /// The model's visible floor region (replaces the horizon row as the filter).
    pub floor: Option<&'a FloorRegion>,
    /// The frame, for the model-guided base search; `None`: lines only.
    pub frame: Option<&'a RgbImage>,
    /// How obstacles are isolated: at most one object, or any number.
    pub method: IsolationMethod,
    /// The robot's pose in its global frame (metres, radians), for the new path.
    pub robot_pose: Option<Pose2>,
    /// Walls to the robot's left and right, from the world, if known.
    pub lateral_limits: Option<LateralLimits>,
    /// List every pair of sides isolation tried ([`Detections::pair_trials`]).
    pub explain: bool,
}

/// Everything detection found in one frame (serialises with the field names
/// of the `detect` command's JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Detections {
    pub(crate) horizon_row: f64,
    pub(crate) robot_height_row: f64,
    /// Every image line with what became of it.
    pub image_lines: Vec<ClassifiedLine>,
    /// The obstacles ranged and sized that avoidance acts on.
    pub obstacles: Vec<Obstacle>,
    /// Obstacles measured but not avoided, with the reason.
    pub not_avoided: Vec<NotAvoided>,
    /// Outlined boxes that are not consistent obstacles on the floor, with the reason.
    pub unranged: Vec<Unranged>,
    /// The avoidance outcome (flattened: `decision`, `shift_m`, `message`, `mml`, ...).
    #[serde(flatten)]
    pub avoidance: Avoidance,
    /// With [`DetectParams::explain`]: every pair of sides isolation tried,
    /// in order, and what came of it. Absent from the JSON otherwise, so
    /// that reports stay as they were.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub pair_trials: Vec<PairTrial>,
}

/// An obstacle that was measured but is left out of avoidance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NotAvoided {
    /// The obstacle as measured (flattened).
    #[serde(flatten)]
    pub obstacle: Obstacle,
    /// Why it is not avoided.
    pub reason: NotAvoidedReason,
}

/// Why a measured obstacle is left out of avoidance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NotAvoidedReason {
    /// Farther than `max_trusted_range_m`: (thesis V.B.2, L387) not accurate
    /// enough to navigate by; it is avoided when the robot comes nearer.
    BeyondTrustedRange,
    /// Its middle lies beyond a wall beside the robot (in a doorway's recess,
    /// or a door the model has open but the world has closed): not in the
    /// robot's way.
    BeyondWall,
    /// Measured lower than `low_obstacle_share` of
    /// `smallest_obstacle_height_m`: not an obstacle that matters (most are a
    /// face's own stripe, a label or a floor seam taken for a foot and a
    /// top). One in the path still keeps the frame from "no path alteration".
    BelowSmallest,
    /// Both its sides lie along vertical model lines over its face: a
    /// surface of the model (a doorway's jamb, a door's edge in its recess)
    /// outlined where the line finder ended or joined the model's edges
    /// otherwise than the model does. One in the path still keeps the frame
    /// from "no path alteration".
    ModelFace,
}

/// All detection stages on one frame's image lines and model lines.
pub fn detect(
    image_lines: &[ImageLine],
    model_lines: &[ModelLine],
    p: &DetectParams,
) -> Detections {
    let t = p.thresholds;
    let robot_row = robot_height_row(
        p.camera,
        t.obstacles.robot_height_m,
        t.obstacles.max_trusted_range_m,
    );
    let floor = match p.floor {
        Some(f) => FloorLimit::Region(f),
        None => FloorLimit::Row(p.horizon_row),
    };
    let classified = classify(image_lines, model_lines, floor, robot_row, p.camera, t);
    let evidence = Evidence {
        frame: p.frame,
        floor: p.floor,
        horizon_row: p.camera.horizon_row(),
        camera: Some(p.camera),
        edge_sharpness: None,
    };
    let (boxes, mut unranged, pair_trials) =
        isolate_explained(&classified, p.method, &t.obstacles, &evidence, p.explain);
    let (measured, above) = measure(&boxes, p.camera, &t.obstacles);
    unranged.extend(above);
    let mut obstacles = Vec::new();
    let mut not_avoided = Vec::new();
    for o in measured {
        let centre = 0.5 * (o.lateral_left_m + o.lateral_right_m);
        let reason = if o.beyond_trusted_range {
            Some(NotAvoidedReason::BeyondTrustedRange)
        } else if p
            .lateral_limits
            .is_some_and(|w| centre > w.left_m || centre < w.right_m)
        {
            Some(NotAvoidedReason::BeyondWall)
        } else if below_smallest(&o, &classified, p.camera, t) {
            Some(NotAvoidedReason::BelowSmallest)
        } else if on_model_face(&o, model_lines, t) {
            Some(NotAvoidedReason::ModelFace)
        } else {
            None
        };
        match reason {
            Some(reason) => not_avoided.push(NotAvoided {
                obstacle: o,
                reason,
            }),
            None => obstacles.push(o),
        }
    }
    let mut avoidance = avoid(&obstacles, &t.avoidance, p.lateral_limits, p.robot_pose);
    // Safety first: "no path alteration" only when nothing in the path is
    // left unexplained. An outline there whose foot could not be placed is
    // an object of unknown range, and the frame cannot say the way is clear.
    if avoidance.decision == Decision::NoChange
        && let Some(n) = not_avoided.iter().find(|n| {
            matches!(
                n.reason,
                NotAvoidedReason::BelowSmallest | NotAvoidedReason::ModelFace
            ) && in_band(
                n.obstacle.lateral_left_m,
                n.obstacle.lateral_right_m,
                t.avoidance.clearance_m,
            )
        })
    {
        // A low thing in the path may be a box measured on its own stripe
        // (its true foot missed), and a box in the path may stand framed by
        // a doorway's edges: neither is evidence enough that the way is
        // clear.
        let what = if n.reason == NotAvoidedReason::ModelFace {
            "framed by the model's own edges".to_string()
        } else {
            format!(
                "measured {:.2} m high, lower than any obstacle looked for",
                n.obstacle.height_m
            )
        };
        avoidance = Avoidance::unknown(
            t.avoidance.clearance_m,
            &format!(
                "an outline in the path (columns {:.0}..{:.0}) {what}",
                n.obstacle.left, n.obstacle.right
            ),
        );
    } else if avoidance.decision == Decision::NoChange
        && let Some(u) = unranged.iter().find(|u| unranged_in_path(u, p.camera, t))
    {
        let why = serde_json::to_value(u.reason)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default();
        avoidance = Avoidance::unknown(
            t.avoidance.clearance_m,
            &format!(
                "an outline in the path (columns {:.0}..{:.0}) could not be ranged ({why})",
                u.pixel_box.left, u.pixel_box.right
            ),
        );
    }
    // The floor cue: a thing in the path whose outline the lines missed (a
    // box cut by the image's bottom with faint sides, a box with faint
    // edges farther out) still keeps the frame from "no path alteration".
    if avoidance.decision == Decision::NoChange
        && let Some(a) = floor_cue_unknown(p, &obstacles, &not_avoided, &unranged)
    {
        avoidance = a;
    }
    Detections {
        horizon_row: p.horizon_row,
        robot_height_row: robot_row,
        image_lines: classified,
        obstacles,
        not_avoided,
        unranged,
        avoidance,
        pair_trials,
    }
}

/// `unknown` when the floor cue finds a region in the path that nothing
/// found explains (see [`floor_cue`]); `None` without a frame and a floor
/// region, or when there is none.
fn floor_cue_unknown(
    p: &DetectParams,
    obstacles: &[Obstacle],
    not_avoided: &[NotAvoided],
    unranged: &[Unranged],
) -> Option<Avoidance> {
    let (frame, floor) = (p.frame?, p.floor?);
    let t = p.thresholds;
    let explained: Vec<PixelRect> = obstacles
        .iter()
        .chain(not_avoided.iter().map(|n| &n.obstacle))
        .map(Obstacle::rect)
        .chain(unranged.iter().map(|u| u.pixel_box.rect()))
        .collect();
    let r = floor_cue::unexplained_region(frame, floor, p.camera, t, &explained)?;
    let range = p
        .camera
        .range_from_row(r.rect.bottom.min(p.camera.height as f64))
        .unwrap_or(f64::NAN);
    let how_far = if r.reaches_bottom {
        format!("nearer than {range:.2} m")
    } else {
        format!("its lowest row {range:.2} m ahead")
    };
    Some(Avoidance::unknown(
        t.avoidance.clearance_m,
        &format!(
            "a region in the path (columns {:.0}..{:.0}, rows {:.0}..{:.0}) is not the floor's colour and stands up like a face, {how_far}",
            r.rect.left, r.rect.right, r.rect.top, r.rect.bottom
        ),
    ))
}

/// Whether a measured obstacle is a face of the model (see
/// [`NotAvoidedReason::ModelFace`]): each of its two side columns lies within
/// `match_distance_px` of a vertical model line over the face's rows (its
/// rows less `face_rows_margin` of its height at the top and the base, the
/// rows its side columns are measured on). The sides of a thing the model
/// does not hold are explained by no model line; a face of the model whose
/// edges the line finder ended past the model's ends (a door's edge run on
/// into its recess's shadow) is bounded by two. A `near` obstacle is never
/// judged this way.
fn on_model_face(o: &Obstacle, model_lines: &[ModelLine], t: &Thresholds) -> bool {
    let height = o.bottom - o.top;
    if o.near || height.is_nan() || height <= 0.0 {
        return false;
    }
    let margin = t.obstacles.face_rows_margin * height;
    let rows = [o.top + margin, o.bottom - margin];
    // Explained as `classify` explains a line's ends: within the match
    // distance of a vertical model segment.
    let along = |col: f64| {
        model_lines.iter().any(|m| {
            m.vertical
                && rows.iter().all(|&y| {
                    classify::lies_along(
                        crate::pixel::Pixel { x: col, y },
                        m,
                        t.matching.match_distance_px,
                    )
                })
        })
    };
    along(o.left) && along(o.right)
}

/// Whether a measured obstacle is too low to be one that matters (see
/// [`NotAvoidedReason::BelowSmallest`]). A `near` obstacle's height is only
/// an upper bound of what is in view and is never judged by it.
///
/// The height judged is the outline's or, where a side line runs on above
/// the top found, up to that line's top: a box whose top was taken at an
/// edge inside its face (a crate's rib, a label's band) while its foot is
/// right is as tall as its sides, and stays an obstacle. A face's own band
/// taken for a foot and a top has sides no taller than the band.
fn below_smallest(o: &Obstacle, lines: &[ClassifiedLine], camera: &Camera, t: &Thresholds) -> bool {
    let o_t = &t.obstacles;
    let smallest = o_t.low_obstacle_share * o_t.smallest_obstacle_height_m;
    if o.near || o.height_m.is_nan() || o.height_m >= smallest {
        return false;
    }
    let b = &o.pixel_box;
    // Only a side line that reaches into the outline's rows is its side.
    let side_top = [b.left_line, b.right_line]
        .into_iter()
        .flatten()
        .filter_map(|i| lines.get(i))
        .map(|c| (c.line.p1.y.min(c.line.p2.y), c.line.p1.y.max(c.line.p2.y)))
        .filter(|&(top, bottom)| bottom >= b.top && top < b.bottom)
        .map(|(top, _)| top)
        .fold(b.top, f64::min);
    // Measured as `measure` measures the outline's own height.
    let height =
        camera.height_at_range(side_top, o.range_m) - camera.height_at_range(b.bottom, o.range_m);
    height < smallest
}

/// Whether lateral edges `left_m` and `right_m` (REP 103: left positive)
/// reach into the band of `band_m` either side of the robot's centre line.
fn in_band(left_m: f64, right_m: f64, band_m: f64) -> bool {
    left_m >= -band_m && right_m <= band_m
}

/// Whether an outline left unranged may be an object in the robot's path:
/// one whose foot could not be placed although it stands on the floor
/// (hidden by a nearer object, sides running on past every row tried, or
/// no height above the row found), whose lowest row lies within the trusted
/// range (its foot is there or lower in the image, so nearer), and whose
/// columns, over every range from the image's bottom row (a foot out of
/// view makes a `near` box instead) out to that one, reach into the band
/// of `clearance_m` either side of the robot's centre line.
pub(crate) fn unranged_in_path(u: &Unranged, camera: &Camera, t: &Thresholds) -> bool {
    if !matches!(
        u.reason,
        UnrangedReason::BaseHidden | UnrangedReason::SidesPastBase | UnrangedReason::NoHeight
    ) {
        return false;
    }
    let b = &u.pixel_box;
    let o = &t.obstacles;
    let Some(far) = camera.range_from_row(b.bottom) else {
        return false;
    };
    if far.is_nan() || far > o.max_trusted_range_m {
        return false;
    }
    let near = camera
        .range_from_row(camera.height as f64)
        .unwrap_or(o.near_range_min_m)
        .max(o.near_range_min_m)
        .min(far);
    let lateral = [b.left, b.right].map(|col| [near, far].map(|r| camera.lateral_at_range(col, r)));
    let left = lateral
        .iter()
        .flatten()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let right = lateral
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);
    in_band(left, right, t.avoidance.clearance_m)
}

#[cfg(test)]
pub(crate) mod testutil {
    use crate::view::{EdgeKind, LineSource, ModelLine, Pixel};
    use crate::vision::{ImageLine, Orientation};

    pub(crate) use crate::camera::tests::yamabico;

    /// The image column of the floor point `lateral_m` left of the optical
    /// axis at forward distance `range_m`, for a camera without roll or yaw:
    /// the ray through it meets the floor farther out than the similar
    /// triangles say by `cos(tilt) + (h / r) sin(tilt)`.
    pub(crate) fn column(cam: &crate::camera::Camera, lateral_m: f64, range_m: f64) -> f64 {
        let k = cam.tilt_down.cos() + cam.height_m / range_m * cam.tilt_down.sin();
        cam.cx - lateral_m * cam.fx / (range_m * k)
    }

    /// The image row of a point `height_m` above the floor at forward
    /// distance `range_m` (on the optical axis's vertical plane).
    pub(crate) fn row_of(cam: &crate::camera::Camera, range_m: f64, height_m: f64) -> f64 {
        cam.cy + cam.fy * (((cam.height_m - height_m) / range_m).atan() - cam.tilt_down).tan()
    }

    /// 4:2:0 chroma as a JPEG holds it: the colour differences averaged
    /// over 2 x 2 pixels and interpolated back linearly (a decoder's
    /// "fancy" upsampling), luma untouched.
    pub(crate) fn jpeg_420(img: &image::RgbImage) -> image::RgbImage {
        let (w, h) = img.dimensions();
        let ycc = |p: &image::Rgb<u8>| {
            let [r, g, b] = p.0.map(f64::from);
            let y = 0.299 * r + 0.587 * g + 0.114 * b;
            [y, 0.564 * (b - y), 0.713 * (r - y)]
        };
        let block = |bx: i64, by: i64, k: usize| {
            let (bx, by) = (bx.clamp(0, w as i64 / 2 - 1), by.clamp(0, h as i64 / 2 - 1));
            let at = |dx, dy| ycc(img.get_pixel(2 * bx as u32 + dx, 2 * by as u32 + dy))[k];
            (at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1)) / 4.0
        };
        // Chroma sample (bx, by) sits at pixel centre 2 bx + 0.5.
        let chroma = |x: u32, y: u32, k: usize| {
            let (fx, fy) = ((x as f64 - 0.5) / 2.0, (y as f64 - 0.5) / 2.0);
            let (x0, y0) = (fx.floor() as i64, fy.floor() as i64);
            let (u, v) = (fx - x0 as f64, fy - y0 as f64);
            let row = |by| (1.0 - u) * block(x0, by, k) + u * block(x0 + 1, by, k);
            (1.0 - v) * row(y0) + v * row(y0 + 1)
        };
        image::RgbImage::from_fn(w, h, |x, y| {
            let l = ycc(img.get_pixel(x, y))[0];
            let (cb, cr) = (chroma(x, y, 1), chroma(x, y, 2));
            let (r, b) = (l + cr / 0.713, l + cb / 0.564);
            let g = (l - 0.299 * r - 0.114 * b) / 0.587;
            image::Rgb([r, g, b].map(|c| c.round().clamp(0.0, 255.0) as u8))
        })
    }

    /// A box from two side lines (0 and 1) with a spanning base line.
    pub(crate) fn pixel_box(left: f64, right: f64, top: f64, bottom: f64) -> super::PixelBox {
        super::PixelBox {
            left,
            right,
            top,
            bottom,
            left_line: Some(0),
            right_line: Some(1),
            partial: false,
            near: false,
            behind: false,
            doubtful_foot: false,
            bottom_line: None,
            top_line: None,
            base: super::BaseEvidence::SpanningLine,
            base_at_sides: None,
            side_face: None,
        }
    }

    /// An image line from (x1, y1) to (x2, y2), orientation from its angle.
    pub(crate) fn line(x1: f64, y1: f64, x2: f64, y2: f64) -> ImageLine {
        let (dx, dy) = (x2 - x1, y2 - y1);
        // Normal in the thesis's sense (y up), wrapped to (-pi/2, pi/2].
        let mut phi = (-dy).atan2(dx) + std::f64::consts::FRAC_PI_2;
        while phi > std::f64::consts::FRAC_PI_2 {
            phi -= std::f64::consts::PI;
        }
        while phi <= -std::f64::consts::FRAC_PI_2 {
            phi += std::f64::consts::PI;
        }
        let orientation = if phi.abs() < 4f64.to_radians() {
            Orientation::Vertical
        } else if std::f64::consts::FRAC_PI_2 - phi.abs() < 3.5f64.to_radians() {
            Orientation::Horizontal
        } else {
            Orientation::Diagonal
        };
        let len = (dx * dx + dy * dy).sqrt();
        ImageLine {
            p1: Pixel { x: x1, y: y1 },
            p2: Pixel { x: x2, y: y2 },
            phi,
            thickness: 0.02,
            length_px: len,
            pixels: (2.0 * len) as u32,
            orientation,
        }
    }

    pub(crate) fn model(x1: f64, y1: f64, x2: f64, y2: f64, vertical: bool) -> ModelLine {
        let len = ((x2 - x1).powi(2) + (y2 - y1).powi(2)).sqrt();
        ModelLine {
            p1: Pixel { x: x1, y: y1 },
            p2: Pixel { x: x2, y: y2 },
            vertical,
            length_px: len,
            source: LineSource {
                instance: "wall".into(),
                class: "hall".into(),
                polygon: "floor".into(),
                vertex: 0,
                kind: if vertical {
                    EdgeKind::Vertical
                } else {
                    EdgeKind::Horizontal
                },
            },
            p1_robot: nalgebra::Point3::origin(),
            p2_robot: nalgebra::Point3::origin(),
        }
    }

    /// The four edges of a box seen face-on: columns left..right, rows top..bottom.
    pub(crate) fn box_lines(left: f64, right: f64, top: f64, bottom: f64) -> Vec<ImageLine> {
        vec![
            line(left, top, left, bottom),
            line(right, top, right, bottom),
            line(left, bottom, right, bottom),
            line(left, top, right, top),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::testutil::*;
    use super::*;

    fn outline(left: f64, right: f64, bottom: f64, reason: UnrangedReason) -> Unranged {
        Unranged {
            pixel_box: crate::detect::testutil::pixel_box(left, right, bottom - 60.0, bottom),
            reason,
        }
    }

    /// Straight ahead at 4 m an unplaced foot blocks the "clear" answer;
    /// the same outline 2 m to the side, past the trusted range, above the
    /// horizon, or unranged because it is on the wall, does not.
    #[test]
    fn an_unranged_outline_in_the_path_is_found_by_its_columns_and_rows() {
        let c = yamabico();
        let t = Thresholds::yamabico();
        let row = |r: f64| c.row_from_range(r).unwrap();
        let at = |lateral: f64, r: f64| c.cx - lateral * c.fx / r;
        let ahead = outline(
            at(0.2, 4.0),
            at(-0.2, 4.0),
            row(4.0),
            UnrangedReason::BaseHidden,
        );
        assert!(unranged_in_path(&ahead, &c, &t));
        let hidden = outline(
            at(0.2, 4.0),
            at(-0.2, 4.0),
            row(4.0),
            UnrangedReason::NoHeight,
        );
        assert!(unranged_in_path(&hidden, &c, &t));
        let side = outline(
            at(2.4, 4.0),
            at(2.0, 4.0),
            row(4.0),
            UnrangedReason::SidesPastBase,
        );
        assert!(!unranged_in_path(&side, &c, &t));
        let far = outline(
            at(0.2, 14.0),
            at(-0.2, 14.0),
            row(14.0),
            UnrangedReason::BaseHidden,
        );
        assert!(!unranged_in_path(&far, &c, &t));
        let above = outline(
            300.0,
            340.0,
            c.horizon_row() - 5.0,
            UnrangedReason::BaseHidden,
        );
        assert!(!unranged_in_path(&above, &c, &t));
        let wall = outline(
            at(0.2, 4.0),
            at(-0.2, 4.0),
            row(4.0),
            UnrangedReason::BaseOffFloor,
        );
        assert!(!unranged_in_path(&wall, &c, &t));
    }

    fn params<'a>(cam: &'a Camera, t: &'a Thresholds) -> DetectParams<'a> {
        DetectParams {
            camera: cam,
            thresholds: t,
            horizon_row: 210.0,
            floor: None,
            frame: None,
            method: IsolationMethod::MultiObject,
            robot_pose: Some(Pose2::new(2.0, 1.0, 0.0)),
            lateral_limits: None,
            explain: false,
        }
    }

    /// A 40 cm wide outline only 8 cm high (a label's band taken for a foot
    /// and a top) is below the smallest obstacle that matters (25 cm; 0.6 of
    /// it is 15 cm): listed as not avoided, and, straight ahead, the frame
    /// says `unknown` rather than "no path alteration". Off to the side it
    /// changes nothing; 18 cm high it is an obstacle.
    #[test]
    fn an_outline_lower_than_any_obstacle_looked_for_is_not_avoided_but_blocks_the_clear_answer() {
        let cam = yamabico();
        let t = Thresholds::yamabico();
        let o = &t.obstacles;
        assert!((o.low_obstacle_share * o.smallest_obstacle_height_m - 0.15).abs() < 1e-12);
        let range = 5.0;
        let bottom = cam.row_from_range(range).unwrap();
        let strip = |lateral: f64, height: f64| {
            box_lines(
                column(&cam, lateral + 0.2, range),
                column(&cam, lateral - 0.2, range),
                row_of(&cam, range, height),
                bottom,
            )
        };
        let d = detect(&strip(0.0, 0.08), &[], &params(&cam, &t));
        assert!(d.obstacles.is_empty(), "{:?}", d.obstacles);
        assert_eq!(d.not_avoided.len(), 1);
        let n = &d.not_avoided[0];
        assert_eq!(n.reason, NotAvoidedReason::BelowSmallest);
        assert!(
            (n.obstacle.height_m - 0.08).abs() < 1e-6 && (n.obstacle.range_m - range).abs() < 1e-6
        );
        assert_eq!(d.avoidance.decision, Decision::Unknown);
        let json = serde_json::to_value(&d).unwrap();
        assert_eq!(json["not_avoided"][0]["reason"], "below_smallest");

        let aside = detect(&strip(0.9, 0.08), &[], &params(&cam, &t));
        assert!(aside.obstacles.is_empty());
        assert_eq!(aside.not_avoided[0].reason, NotAvoidedReason::BelowSmallest);
        assert_eq!(aside.avoidance.decision, Decision::NoChange);

        let low_box = detect(&strip(0.0, 0.18), &[], &params(&cam, &t));
        assert_eq!(low_box.obstacles.len(), 1);
        assert!(low_box.not_avoided.is_empty());
        assert_eq!(low_box.avoidance.decision, Decision::Shift);
    }

    /// The height judged runs up a side line that goes on above the top
    /// found (a top taken at a rib or a band inside the face, the foot
    /// right), but not up a line that stops short of the outline's rows.
    #[test]
    fn a_side_running_on_above_a_low_top_makes_the_obstacle_as_tall_as_its_side() {
        let cam = yamabico();
        let t = Thresholds::yamabico();
        let range = 5.0;
        let (left, right) = (column(&cam, 0.2, range), column(&cam, -0.2, range));
        let bottom = cam.row_from_range(range).unwrap();
        let top = row_of(&cam, range, 0.08);
        let (measured, _) = measure(&[pixel_box(left, right, top, bottom)], &cam, &t.obstacles);
        let o = &measured[0];
        assert!((o.height_m - 0.08).abs() < 1e-6);
        let side = |top_row: f64, bottom_row: f64| ClassifiedLine {
            line: line(left, top_row, left, bottom_row),
            fate: Fate::Kept,
            obstacle: true,
        };
        let band = [side(top, bottom), side(top, bottom)];
        assert!(below_smallest(o, &band, &cam, &t));
        // The left side goes on up to 30 cm: the box is that tall.
        let tall = [side(row_of(&cam, range, 0.30), bottom), side(top, bottom)];
        assert!(!below_smallest(o, &tall, &cam, &t));
        // A line above the outline that ends before its top is not its side.
        let apart = [
            side(row_of(&cam, range, 0.60), top - 10.0),
            side(top, bottom),
        ];
        assert!(below_smallest(o, &apart, &cam, &t));
        // Lines not given (a side found in the frame, not as a line): the outline's height.
        assert!(below_smallest(o, &[], &cam, &t));
    }

    /// A tall narrow outline between two vertical model lines (a doorway's
    /// jamb whose image edges run on 10 px past the model's, more than the
    /// match distance, so they are not explained) is a face of the model:
    /// not avoided, and in the path the frame says `unknown`, not "no path
    /// alteration". With a model line at one side only, or both 8 px off the
    /// sides, it stays an obstacle.
    #[test]
    fn an_outline_between_two_model_edges_is_a_face_of_the_model() {
        let cam = yamabico();
        let t = Thresholds::yamabico();
        assert!(t.matching.match_distance_px < 10.0);
        let range = 7.0;
        let bottom = cam.row_from_range(range).unwrap();
        let top = row_of(&cam, range, 2.0);
        let sides = |lateral: f64| {
            (
                column(&cam, lateral + 0.1, range),
                column(&cam, lateral - 0.1, range),
            )
        };
        let run = |lateral: f64, models: &dyn Fn(f64, f64) -> Vec<ModelLine>| {
            let (l, r) = sides(lateral);
            detect(
                &box_lines(l, r, top, bottom),
                &models(l, r),
                &params(&cam, &t),
            )
        };
        let edges = |off: f64| {
            move |l: f64, r: f64| {
                vec![
                    model(l + off, top, l + off, bottom - 10.0, true),
                    model(r + off, top, r + off, bottom - 10.0, true),
                ]
            }
        };
        let aside = run(1.0, &edges(0.0));
        assert!(aside.obstacles.is_empty(), "{:?}", aside.obstacles);
        assert_eq!(aside.not_avoided.len(), 1);
        assert_eq!(aside.not_avoided[0].reason, NotAvoidedReason::ModelFace);
        assert!((aside.not_avoided[0].obstacle.range_m - range).abs() < 1e-6);
        assert_eq!(aside.avoidance.decision, Decision::NoChange);
        let json = serde_json::to_value(&aside).unwrap();
        assert_eq!(json["not_avoided"][0]["reason"], "model_face");

        let ahead = run(0.0, &edges(0.0));
        assert_eq!(ahead.not_avoided[0].reason, NotAvoidedReason::ModelFace);
        assert_eq!(ahead.avoidance.decision, Decision::Unknown);

        let one_side = run(0.0, &|l: f64, _r: f64| {
            vec![model(l, top, l, bottom - 10.0, true)]
        });
        assert_eq!(one_side.obstacles.len(), 1);
        assert_eq!(one_side.avoidance.decision, Decision::Shift);
        let off = run(0.0, &edges(8.0));
        assert_eq!(off.obstacles.len(), 1);
    }

    #[test]
    fn end_to_end_on_constructed_lines() {
        // A 44 x 29 cm box at 5 m straight ahead, plus a door frame the model explains.
        let cam = yamabico();
        let t = crate::thresholds::Thresholds::yamabico();
        let range = 5.0;
        let bottom = cam.row_from_range(range).unwrap();
        let (left, right) = (column(&cam, 0.145, range), column(&cam, -0.145, range));
        let mut lines = box_lines(left, right, row_of(&cam, range, 0.44), bottom);
        lines.push(line(100.0, 120.0, 100.0, 300.0));
        let models = vec![model(100.5, 110.0, 100.5, 310.0, true)];
        let p = DetectParams {
            camera: &cam,
            thresholds: &t,
            horizon_row: 210.0,
            floor: None,
            frame: None,
            method: IsolationMethod::MultiObject,
            robot_pose: Some(Pose2::new(2.0, 1.0, 0.0)),
            lateral_limits: None,
            explain: false,
        };
        let d = detect(&lines, &models, &p);
        assert_eq!(d.obstacles.len(), 1);
        let o = &d.obstacles[0];
        assert!((o.range_m - range).abs() < 1e-6);
        assert!((o.width_m - 0.29).abs() < 1e-6 && (o.height_m - 0.44).abs() < 1e-6);
        assert!(!o.beyond_trusted_range);
        // The door frame was matched to the model.
        assert!(matches!(d.image_lines[4].fate, Fate::Matched { model: 0 }));
        // Straight ahead: bisected; half width + L = 0.145 + 0.5 either way;
        // ties go right (negative: REP 103's y is left positive).
        assert_eq!(d.avoidance.decision, Decision::Shift);
        let s = d.avoidance.shift_m.unwrap();
        assert!((s + 0.645).abs() < 1e-6, "{s}");
        let json = serde_json::to_value(&d).unwrap();
        for k in [
            "range_m",
            "width_m",
            "height_m",
            "lateral_left_m",
            "lateral_right_m",
            "left",
            "right",
            "top",
            "bottom",
            "beyond_trusted_range",
        ] {
            assert!(json["obstacles"][0].get(k).is_some(), "missing {k}");
        }
        assert!(json.get("shift_m").is_some() && json.get("mml").is_some());
    }
}
