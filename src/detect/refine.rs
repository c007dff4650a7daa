//! Pose refinement against the model lines, before matching.
//!
//! The thesis names odometry error as its main concern: a pose off by 2 cm
//! and 0.3 deg moves far model lines by several pixels, and unexplained
//! model-world mismatch turns into phantom obstacles. [`agreement`] scores
//! how well a set of model lines explains the image lines (a soft count of
//! image lines lying on a model line of the same orientation); the pipeline
//! searches poses near the given one for the best score
//! ([`crate::pipeline::refine_pose`]).

use crate::view::ModelLine;
use crate::vision::{ImageLine, Orientation};

/// Soft count of image lines explained by model lines: each vertical or
/// horizontal image line adds `exp(-(d / sigma)^2)` for the nearest model
/// line of the same kind that overlaps it, `d` being the perpendicular
/// offset in pixels at the image line's middle. Diagonals are left out: they
/// are few, and their offsets mix position with angle.
pub fn agreement(image: &[ImageLine], model: &[ModelLine], sigma_px: f64) -> f64 {
    let s2 = sigma_px * sigma_px;
    image
        .iter()
        .filter_map(|l| {
            let m = l.mid();
            let d = match l.orientation {
                Orientation::Vertical => model
                    .iter()
                    .filter(|ml| ml.vertical)
                    .filter_map(|ml| offset_at_row(ml, m.y).map(|x| (x - m.x).abs()))
                    .min_by(f64::total_cmp),
                Orientation::Horizontal => model
                    .iter()
                    .filter(|ml| !ml.vertical && is_flat(ml))
                    .filter_map(|ml| offset_at_col(ml, m.x).map(|y| (y - m.y).abs()))
                    .min_by(f64::total_cmp),
                Orientation::Diagonal => None,
            }?;
            Some((-(d * d) / s2).exp())
        })
        .sum()
}

/// A model line's column at `row`, if it spans that row.
fn offset_at_row(ml: &ModelLine, row: f64) -> Option<f64> {
    let (a, b) = (ml.p1, ml.p2);
    let (lo, hi) = (a.y.min(b.y), a.y.max(b.y));
    if row < lo - 1.0 || row > hi + 1.0 || (b.y - a.y).abs() < 1e-9 {
        return None;
    }
    Some(a.x + (row - a.y) * (b.x - a.x) / (b.y - a.y))
}

/// A model line's row at `col`, if it spans that column.
fn offset_at_col(ml: &ModelLine, col: f64) -> Option<f64> {
    let (a, b) = (ml.p1, ml.p2);
    let (lo, hi) = (a.x.min(b.x), a.x.max(b.x));
    if col < lo - 1.0 || col > hi + 1.0 || (b.x - a.x).abs() < 1e-9 {
        return None;
    }
    Some(a.y + (col - a.x) * (b.y - a.y) / (b.x - a.x))
}

/// Within 10 deg of horizontal in the image.
fn is_flat(ml: &ModelLine) -> bool {
    let (dx, dy) = (ml.p2.x - ml.p1.x, ml.p2.y - ml.p1.y);
    dy.abs() <= dx.abs() * 10f64.to_radians().tan()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detect::testutil::line;
    use crate::view::{EdgeKind, LineSource, ModelLine, Pixel};
    use nalgebra::Point3;

    fn model(x1: f64, y1: f64, x2: f64, y2: f64, vertical: bool) -> ModelLine {
        ModelLine {
            p1: Pixel { x: x1, y: y1 },
            p2: Pixel { x: x2, y: y2 },
            vertical,
            length_px: ((x2 - x1).powi(2) + (y2 - y1).powi(2)).sqrt(),
            source: LineSource {
                instance: "i".into(),
                class: "c".into(),
                polygon: "p".into(),
                vertex: 0,
                kind: if vertical {
                    EdgeKind::Vertical
                } else {
                    EdgeKind::Horizontal
                },
            },
            p1_robot: Point3::origin(),
            p2_robot: Point3::origin(),
        }
    }

    #[test]
    fn agreement_peaks_when_the_model_sits_on_the_image_lines() {
        let image = vec![
            line(100.0, 50.0, 100.0, 150.0),
            line(200.0, 300.0, 300.0, 300.0),
        ];
        let at = |dx: f64| {
            agreement(
                &image,
                &[
                    model(100.0 + dx, 40.0, 100.0 + dx, 160.0, true),
                    model(190.0, 300.0 + dx, 310.0, 300.0 + dx, false),
                ],
                2.0,
            )
        };
        assert!((at(0.0) - 2.0).abs() < 1e-9);
        assert!(at(1.0) < at(0.0) && at(3.0) < at(1.0) && at(10.0) < 1e-9);
    }
}
