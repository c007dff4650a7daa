//! Filtering and matching image lines against model lines (thesis V.A.1,
//! `match_lines` L5145-5320 and `endpt_test` L5321-5352).
//!
//! Where the thesis's code and prose differ, the prose is followed:
//! - Margins apply to every line "located along the left and right sides" /
//!   "entirely below a height of two pixels" (prose): a line goes when *both*
//!   ends are within the margin. The code applied the side margin only to
//!   vertical lines (by p1.x, and only when vertical model lines existed) and
//!   the bottom margin to a stale mean row for diagonals.
//! - The endpoint test allows `match_distance_px` of slack, as the code's
//!   header says ("within delta of the confines"); the body ignored its delta.
//!   The code's horizontal test only passed for model lines drawn right to
//!   left (a bug); ours is direction-free.
//! - A diagonal matches a model diagonal within `diagonal_tolerance_deg` that
//!   is *nearby* (its midpoint within `match_distance_px` of the model
//!   segment); the code had no position test, so any model diagonal anywhere
//!   with a similar angle removed it.
//! - Lines above the robot's height are kept and marked (the code, and prose
//!   L287), not deleted (prose L285 says both).

use serde::Serialize;

use crate::camera::Camera;
use crate::thresholds::Thresholds;
use crate::view::floor::FloorRegion;
use crate::view::{ModelLine, Pixel};
use crate::vision::{ImageLine, Orientation};

/// What became of an image line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "fate")]
pub enum Fate {
    /// Survived: a candidate part of an obstacle's outline.
    Kept,
    /// Wholly above the visible floor (the model's floor region, or without
    /// one the floor-wall horizon row): an obstacle on the floor reaches down to it.
    AboveFloor,
    /// Within the left or right margin.
    SideMargin,
    /// Within the bottom margin.
    BottomMargin,
    /// Explained by model line number `model` (an index into the model lines given).
    Matched {
        /// The model line's index in the model view's lines.
        model: usize,
    },
}

/// An image line and its fate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassifiedLine {
    #[serde(flatten)]
    pub(crate) line: ImageLine,
    #[serde(flatten)]
    pub(crate) fate: Fate,
    /// False when the line lies wholly above what the robot's height can reach
    /// (kept for reports, ignored by obstacle isolation).
    pub(crate) obstacle: bool,
}

impl ClassifiedLine {
    pub(crate) fn kept(&self) -> bool {
        self.fate == Fate::Kept
    }
}

/// The image row (top origin) above which nothing can touch the robot: where
/// a point at the robot's height appears at the farthest trusted range.
/// Above that row, a point on any object closer than `max_range_m` is higher
/// than the robot. For a robot as tall as its camera (Yamabico: the camera
/// sits on top) that is the row of the horizontal ray, `cy - fy tan(tilt)`
/// (204.5 for the thesis's camera); the thesis used row 250 from the bottom
/// (236 from the top), about 31 px lower, without derivation.
pub fn robot_height_row(camera: &Camera, robot_height_m: f64, max_range_m: f64) -> f64 {
    let below = ((camera.height_m - robot_height_m) / max_range_m).atan();
    camera.cy + camera.fy * (below - camera.tilt_down).tan()
}

/// Where the floor is, for [`classify`].
#[derive(Debug, Clone, Copy)]
pub enum FloorLimit<'a> {
    /// The model's visible floor region, per column.
    Region(&'a FloorRegion),
    /// One floor-wall horizon row for the whole image (the thesis's way).
    Row(f64),
}

impl FloorLimit<'_> {
    /// Is `l` wholly above the floor? A vertical line may be the upper piece
    /// of a side broken at a baseboard, so it counts as reaching the floor
    /// when it would with a gap below it of up to `gap` times its length.
    fn above(&self, l: &ImageLine, gap: f64, margin: f64) -> bool {
        match self {
            FloorLimit::Row(row) => l.p1.y < *row && l.p2.y < *row,
            FloorLimit::Region(f) => {
                if l.orientation == Orientation::Vertical {
                    let b = if l.p1.y >= l.p2.y { l.p1 } else { l.p2 };
                    b.y + gap * l.length_px < f.top_at(b.x) - margin
                } else {
                    [l.p1, l.mid(), l.p2]
                        .iter()
                        .all(|p| p.y < f.top_at(p.x) - margin)
                }
            }
        }
    }
}

/// Filter, match and mark every image line.
pub fn classify(
    image_lines: &[ImageLine],
    model_lines: &[ModelLine],
    floor: FloorLimit<'_>,
    robot_height_row: f64,
    camera: &Camera,
    t: &Thresholds,
) -> Vec<ClassifiedLine> {
    let m = &t.matching;
    let (w, h) = (camera.width as f64, camera.height as f64);
    let (gap, margin) = (t.obstacles.side_join_gap_max, t.obstacles.floor_margin_px);
    image_lines
        .iter()
        .map(|l| {
            let fate = if floor.above(l, gap, margin) {
                Fate::AboveFloor
            } else if (l.p1.x < m.side_margin_px && l.p2.x < m.side_margin_px)
                || (l.p1.x > w - m.side_margin_px && l.p2.x > w - m.side_margin_px)
            {
                Fate::SideMargin
            } else if l.p1.y > h - m.bottom_margin_px && l.p2.y > h - m.bottom_margin_px {
                Fate::BottomMargin
            } else {
                match matching_model(
                    l,
                    model_lines,
                    m.match_distance_px,
                    m.diagonal_tolerance_deg.to_radians(),
                ) {
                    Some(model) => Fate::Matched { model },
                    None => Fate::Kept,
                }
            };
            // Rows grow downward: "above" is a smaller row.
            let obstacle = l.bottom_y() >= robot_height_row;
            ClassifiedLine {
                line: l.clone(),
                fate,
                obstacle,
            }
        })
        .collect()
}

/// The first model line that explains `l`: vertical image lines against
/// vertical model lines, horizontal ones against the others, both by lying
/// along the model segment within `tol` px (ends included); diagonals by angle
/// within `angle_tol` of a nearby non-vertical model line.
fn matching_model(l: &ImageLine, models: &[ModelLine], tol: f64, angle_tol: f64) -> Option<usize> {
    models.iter().position(|md| match l.orientation {
        Orientation::Vertical => {
            md.vertical && lies_along(l.p1, md, tol) && lies_along(l.p2, md, tol)
        }
        Orientation::Horizontal => {
            !md.vertical && lies_along(l.p1, md, tol) && lies_along(l.p2, md, tol)
        }
        Orientation::Diagonal => {
            !md.vertical && lies_along(l.mid(), md, tol) && angle_between(l, md) < angle_tol
        }
    })
}

/// Is `q` within `tol` of the model segment's line, and between its ends
/// (with `tol` of slack at each end)?
pub(super) fn lies_along(q: Pixel, md: &ModelLine, tol: f64) -> bool {
    let (dx, dy) = (md.p2.x - md.p1.x, md.p2.y - md.p1.y);
    let len = (dx * dx + dy * dy).sqrt();
    if len.is_nan() || len <= 1e-9 {
        return false;
    }
    let (ux, uy) = (dx / len, dy / len);
    let (qx, qy) = (q.x - md.p1.x, q.y - md.p1.y);
    let along = qx * ux + qy * uy;
    let across = (qx * uy - qy * ux).abs();
    across < tol && along >= -tol && along <= len + tol
}

/// Angle between two undirected segments, in [0, pi/2].
fn angle_between(l: &ImageLine, md: &ModelLine) -> f64 {
    let a = (l.p2.y - l.p1.y).atan2(l.p2.x - l.p1.x);
    let b = (md.p2.y - md.p1.y).atan2(md.p2.x - md.p1.x);
    let d = (a - b).rem_euclid(std::f64::consts::PI);
    d.min(std::f64::consts::PI - d)
}

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::*;

    fn run(lines: &[ImageLine], models: &[ModelLine]) -> Vec<ClassifiedLine> {
        let cam = yamabico();
        let t = Thresholds::yamabico();
        classify(
            lines,
            models,
            FloorLimit::Row(210.0),
            robot_height_row(
                &cam,
                t.obstacles.robot_height_m,
                t.obstacles.max_trusted_range_m,
            ),
            &cam,
            &t,
        )
    }

    #[test]
    fn robot_height_row_of_the_thesis_camera() {
        let cam = yamabico();
        // Camera on top of the robot: the horizontal ray, cy - f tan(1.83 deg) = 243 - 38.5.
        let r = robot_height_row(&cam, cam.height_m, 10.0);
        assert!((r - (243.0 - cam.fy * 1.83f64.to_radians().tan())).abs() < 1e-9);
        assert!((r - 204.5).abs() < 0.1, "{r}");
        // A lower robot: its height at 10 m is seen lower in the image.
        assert!(robot_height_row(&cam, 0.5, 10.0) > r);
    }

    #[test]
    fn filters_by_horizon_and_margins() {
        let lines = [
            line(300.0, 50.0, 300.0, 200.0),  // wholly above the horizon (210)
            line(300.0, 150.0, 300.0, 300.0), // reaches below it: kept
            line(10.0, 250.0, 12.0, 400.0),   // left margin (20 px)
            line(630.0, 250.0, 640.0, 400.0), // right margin
            line(100.0, 485.0, 300.0, 485.0), // bottom margin (2 px of 486)
            line(100.0, 482.0, 300.0, 482.0), // above the bottom margin: kept
        ];
        let c = run(&lines, &[]);
        let fates: Vec<Fate> = c.iter().map(|c| c.fate).collect();
        assert_eq!(
            fates,
            vec![
                Fate::AboveFloor,
                Fate::Kept,
                Fate::SideMargin,
                Fate::SideMargin,
                Fate::BottomMargin,
                Fate::Kept
            ]
        );
    }

    #[test]
    fn vertical_and_horizontal_match_within_pixdiff_and_endpoints() {
        let models = [
            model(200.0, 220.0, 200.0, 400.0, true),
            model(50.0, 300.0, 600.0, 300.0, false),
        ];
        let lines = [
            line(203.0, 230.0, 203.0, 390.0), // 3 px off the vertical model line, inside: matched
            line(208.0, 230.0, 208.0, 390.0), // 8 px off (pixdiff 6): kept
            line(200.0, 230.0, 200.0, 450.0), // runs 50 px past the model's end: kept
            line(100.0, 302.0, 500.0, 302.0), // along the horizontal model line: matched
            line(200.5, 250.0, 200.5, 300.0), // short, well inside the vertical model line: matched
        ];
        let c = run(&lines, &models);
        assert_eq!(c[0].fate, Fate::Matched { model: 0 });
        assert_eq!(c[1].fate, Fate::Kept);
        assert_eq!(c[2].fate, Fate::Kept);
        assert_eq!(c[3].fate, Fate::Matched { model: 1 });
        assert_eq!(c[4].fate, Fate::Matched { model: 0 });
        // A horizontal image line is never matched to a vertical model line.
        let c = run(&[line(195.0, 300.0, 205.0, 300.0)], &models[..1]);
        assert_eq!(c[0].fate, Fate::Kept);
    }

    #[test]
    fn diagonal_matches_a_nearby_model_diagonal_by_angle() {
        // A floor-wall line receding to the left: model from (50, 450) to (250, 250).
        let models = [model(50.0, 450.0, 250.0, 250.0, false)];
        let c = run(
            &[
                line(100.0, 402.0, 200.0, 298.0), // 1.1 deg off the model's 45 deg, on it: matched
                line(100.0, 410.0, 200.0, 270.0), // 9.5 deg off: kept
                line(400.0, 402.0, 500.0, 298.0), // same angle, far away: kept
            ],
            &models,
        );
        assert_eq!(c[0].fate, Fate::Matched { model: 0 });
        assert_eq!(c[1].fate, Fate::Kept);
        assert_eq!(c[2].fate, Fate::Kept);
    }

    #[test]
    fn lines_above_robot_height_are_kept_but_not_obstacles() {
        // Horizon set high (row 100) so only the robot height test acts.
        let cam = yamabico();
        let t = Thresholds::yamabico();
        let rh = robot_height_row(
            &cam,
            t.obstacles.robot_height_m,
            t.obstacles.max_trusted_range_m,
        );
        let lines = [
            line(300.0, 120.0, 300.0, 190.0),
            line(300.0, 150.0, 300.0, 260.0),
        ];
        let c = classify(&lines, &[], FloorLimit::Row(100.0), rh, &cam, &t);
        assert_eq!(c[0].fate, Fate::Kept);
        assert!(!c[0].obstacle);
        assert!(c[1].obstacle);
    }
}
