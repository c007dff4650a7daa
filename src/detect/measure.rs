//! Range, size and lateral position of obstacle boxes (thesis V.B-C,
//! `get_range` L5822, `get_dimensions` L5844).
//!
//! Range is the prose's `r = h / tan(alpha + atan(rho / f))` from the base
//! row ([`Camera::range_from_row`]); the code linearised the arctangent
//! (`alpha + pix * delta`), which we do not. The code's size is pixels times
//! range over f (`px * range / 1205`, [`Camera::size_at_range`]), which
//! ignores the tilt; we take the height from the top's row through the tilt
//! ([`Camera::height_at_range`]) and the width between the sides' exact
//! floor points ([`Camera::lateral_at_range`]): the same within 1% for the
//! thesis's camera, and right for a steep one. The ten metre trust limit is
//! the prose's (L387); the code applied none.

use serde::{Deserialize, Serialize};

use super::isolate::{PixelBox, PixelRect, Unranged, UnrangedReason};
use crate::camera::Camera;
use crate::thresholds::ObstacleThresholds;

/// A ranged and sized obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    /// Along the floor from the camera to the obstacle's base, metres.
    pub range_m: f64,
    /// Width of the front face, metres.
    pub width_m: f64,
    /// Height above the floor, metres.
    pub height_m: f64,
    /// Lateral positions of the left and right edges in the robot frame
    /// (REP 103: y left positive), metres.
    pub lateral_left_m: f64,
    /// Lateral position of the right edge, robot frame (y left positive), metres.
    pub lateral_right_m: f64,
    /// Pixel box, top-left origin.
    pub(crate) left: f64,
    pub(crate) right: f64,
    pub(crate) top: f64,
    pub(crate) bottom: f64,
    /// Farther than `max_trusted_range_m`: reported, but its numbers are rough.
    pub beyond_trusted_range: bool,
    /// Its foot is out of view below the image: `range_m`, `width_m` and
    /// `height_m` are upper bounds, and the lateral edges span every range
    /// from the robot's front out to `range_m` (see [`measure`]).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub near: bool,
    /// A turned box seen with three vertical edges (its front face and one
    /// side face, the front's feet both measured): its yaw, degrees
    /// counter-clockwise from square to the view (REP 103: a box whose right
    /// end is nearer is turned counter-clockwise, positive) ...
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yaw_deg: Option<f64>,
    /// ... and the width of its side face, metres (`width_m` is the front
    /// face's), from the shared corner's foot to the side face's far foot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub side_width_m: Option<f64>,
    /// The lines the box was built from.
    #[serde(rename = "box")]
    pub pixel_box: PixelBox,
}

impl Obstacle {
    /// Its pixel box alone.
    pub(crate) fn rect(&self) -> PixelRect {
        PixelRect {
            left: self.left,
            right: self.right,
            top: self.top,
            bottom: self.bottom,
        }
    }
}

/// Measure each box; boxes whose base is at or above the camera's horizon
/// (no floor there) come back separately, unmeasured.
///
/// A `near` box (its foot below the image) is nearer than the floor at the
/// image's bottom row: its `range_m` is that row's range, an upper bound, as
/// are its width and height at it; and since it may stand anywhere along
/// the rays of its columns from `near_range_min_m` out, its lateral edges
/// are the outermost and innermost positions those rays take over that span
/// (a column left of centre is farther left the farther out, so the inner
/// edge is taken at the nearest range and the outer at the farthest): the
/// extent avoidance must clear whatever its true range.
pub fn measure(
    boxes: &[PixelBox],
    camera: &Camera,
    t: &ObstacleThresholds,
) -> (Vec<Obstacle>, Vec<Unranged>) {
    let mut obstacles = Vec::new();
    let mut unranged = Vec::new();
    for b in boxes {
        match camera.range_from_row(b.bottom) {
            Some(range) if range.is_finite() => {
                // From the top's row through the tilt (the thesis's
                // similar triangles treat it as on the optical axis; see
                // Camera::height_at_range).
                let height_m =
                    camera.height_at_range(b.top, range) - camera.height_at_range(b.bottom, range);
                let mut face = Face::of(b, camera, range);
                let turned = face.feet.and_then(|feet| turned_box(b, camera, feet));
                if b.near {
                    let near = t.near_range_min_m.min(range);
                    let at = |col: f64| {
                        let (a, z) = (
                            camera.lateral_at_range(col, near),
                            camera.lateral_at_range(col, range),
                        );
                        (a.min(z), a.max(z))
                    };
                    let (l, r) = (at(b.left), at(b.right));
                    face.lateral_left_m = l.1.max(r.1);
                    face.lateral_right_m = l.0.min(r.0);
                }
                obstacles.push(Obstacle {
                    range_m: range,
                    width_m: face.width_m,
                    height_m,
                    lateral_left_m: face.lateral_left_m,
                    lateral_right_m: face.lateral_right_m,
                    left: b.left,
                    right: b.right,
                    top: b.top,
                    bottom: b.bottom,
                    beyond_trusted_range: range > t.max_trusted_range_m,
                    near: b.near,
                    yaw_deg: turned.map(|(yaw, _)| yaw.to_degrees()),
                    side_width_m: turned.map(|(_, w)| w),
                    pixel_box: b.clone(),
                });
            }
            _ => unranged.push(Unranged {
                pixel_box: b.clone(),
                reason: UnrangedReason::BaseAboveHorizon,
            }),
        }
    }
    (obstacles, unranged)
}

/// A box's front face on the floor: its width and the lateral positions of
/// its sides.
struct Face {
    width_m: f64,
    lateral_left_m: f64,
    lateral_right_m: f64,
    /// The feet under the left and right sides, (forward, left) metres,
    /// where each was placed at its own range.
    feet: Option<[(f64, f64); 2]>,
}

/// A turned box's yaw (radians, counter-clockwise) and side face width from
/// its front face's feet and its side face's outer edge ([`PixelBox::side_face`]).
/// The front face runs from its left foot to its right one: square to the
/// view that is straight to the right, `(0, -w)`, and a box turned by `yaw`
/// counter-clockwise turns it to `(w sin yaw, -w cos yaw)`. A box's faces
/// meet square, so the side face runs back from the shared corner's foot
/// along `(cos yaw, sin yaw)`; its far foot is where that line meets the
/// floor seen in the outer edge's column (a straight line on the floor).
/// Its own foot row is not used: a side face seen edge-on is too narrow for
/// the rows under its ends to be told apart. `None` when the far foot is
/// not behind the corner (the edges are not one box).
fn turned_box(b: &PixelBox, camera: &Camera, feet: [(f64, f64); 2]) -> Option<(f64, f64)> {
    let s = b.side_face?;
    let [(rl, ll), (rr, lr)] = feet;
    let yaw = (rr - rl).atan2(ll - lr);
    let corner = if s.right { (rr, lr) } else { (rl, ll) };
    let back = (yaw.cos(), yaw.sin());
    // Two floor points of the outer edge's column.
    let (r0, r1) = (corner.0, corner.0 + 1.0);
    let p = (r0, camera.lateral_at_range(s.column, r0));
    let e = (r1 - r0, camera.lateral_at_range(s.column, r1) - p.1);
    // corner + t back = p + u e.
    let det = e.0 * back.1 - back.0 * e.1;
    let (dx, dy) = (p.0 - corner.0, p.1 - corner.1);
    let t = (e.0 * dy - e.1 * dx) / det;
    (t.is_finite() && t > 0.0).then_some((yaw, t))
}

impl Face {
    /// Where the base's row under each side is known, each side's foot is
    /// placed on the floor at its own range, and the width is the distance
    /// between the two feet: a face turned against the view has one end
    /// nearer than the other, and its width at one range (the thesis's
    /// `px * range / f`) is only its extent across the view, `cos(turn)` of
    /// its width (6% short at 20 deg). A turn past 45 deg (the feet farther
    /// apart in range than across) is not what a face seen from the front
    /// can show, so such rows are not trusted and the width is taken at the
    /// base's range, as the thesis does.
    fn of(b: &PixelBox, camera: &Camera, range: f64) -> Face {
        let (left, right) = (
            camera.lateral_at_range(b.left, range),
            camera.lateral_at_range(b.right, range),
        );
        let level = Face {
            width_m: (left - right).abs(),
            lateral_left_m: left,
            lateral_right_m: right,
            feet: None,
        };
        let Some([yl, yr]) = b.base_at_sides else {
            return level;
        };
        let (Some(rl), Some(rr)) = (camera.range_from_row(yl), camera.range_from_row(yr)) else {
            return level;
        };
        let (ll, lr) = (
            camera.lateral_at_range(b.left, rl),
            camera.lateral_at_range(b.right, rr),
        );
        let (along, across) = ((rl - rr).abs(), (ll - lr).abs());
        if along.is_nan() || across.is_nan() || along > across {
            return level;
        }
        Face {
            width_m: (ll - lr).hypot(rl - rr),
            lateral_left_m: ll,
            lateral_right_m: lr,
            feet: Some([(rl, ll), (rr, lr)]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::*;
    use crate::camera::RowOrigin;

    use crate::detect::testutil::{column, pixel_box as pbox, row_of};

    #[test]
    fn thesis_base_rows_give_thesis_ranges() {
        // Thesis V.B.2 (L368): bases at 28.2, 57.0, 156.7, 164.5 px from the
        // bottom were boxes at 4.0, 4.5, 8.0, 8.5 m. Rows from the bottom
        // become top-origin rows here.
        let cam = yamabico();
        for (row, metres) in [(28.2, 4.0), (57.0, 4.5), (156.7, 8.0), (164.5, 8.5)] {
            let bottom = cam.row_from_top(row, RowOrigin::Bottom);
            let (o, _) = measure(
                &[pbox(300.0, 340.0, bottom - 30.0, bottom)],
                &cam,
                &crate::thresholds::Thresholds::yamabico().obstacles,
            );
            let r = o[0].range_m;
            assert!(
                ((r - metres) / metres).abs() < 0.05,
                "row {row}: {r:.3} m vs {metres} m"
            );
        }
    }

    #[test]
    fn thesis_box_dimensions_at_507_cm() {
        // Thesis V.C (L422): a box at 507 cm, 106 px high and 70 px wide,
        // "estimated to be 44x29.5 cm" (true size 44 x 29 cm).
        let cam = yamabico();
        let (w, h) = cam.size_at_range(5.07, 70.0, 106.0);
        // Width: 70 * 5.07 / 1205.4 = 29.44 cm, within 0.5 cm of the printed 29.5.
        assert!((w * 100.0 - 29.5).abs() < 0.5, "width {:.2} cm", w * 100.0);
        // Height: 106 * 5.07 / 1205.4 = 44.58 cm. The printed "44" is 0.58 cm
        // away, outside 0.5 cm; the thesis's own get_dimensions (px * range /
        // 1205) gives 44.59 cm, so "44" is not what its code printed (44.6 rounds
        // to "44x29.5" only if truncated). We test against the thesis's formula.
        let thesis_code_cm = 106.0 * 507.0 / 1205.0;
        assert!(
            (h * 100.0 - thesis_code_cm).abs() < 0.5,
            "height {:.2} cm",
            h * 100.0
        );
        assert!(
            (h * 100.0 - 44.0).abs() < 0.6,
            "within 0.6 cm of the printed 44"
        );
        // (44.5 cm, the edge of the tolerance, would need f >= 1207.6 px, more
        // than the camera's 1205.4; we keep the thesis's f.)
    }

    #[test]
    fn lateral_edges_and_size() {
        let cam = yamabico();
        let range = 6.0;
        let bottom = cam.row_from_range(range).unwrap();
        // A box 0.4 m tall whose left edge is 0.2 m left of the axis and
        // right edge 0.3 m right.
        let (l, r) = (column(&cam, 0.2, range), column(&cam, -0.3, range));
        let (o, un) = measure(
            &[pbox(l, r, row_of(&cam, range, 0.4), bottom)],
            &cam,
            &crate::thresholds::Thresholds::yamabico().obstacles,
        );
        assert!(un.is_empty());
        let o = &o[0];
        assert!((o.range_m - range).abs() < 1e-9);
        assert!((o.lateral_left_m - 0.2).abs() < 1e-9 && (o.lateral_right_m + 0.3).abs() < 1e-9);
        assert!((o.width_m - 0.5).abs() < 1e-9);
        assert!((o.height_m - 0.4).abs() < 1e-9, "{}", o.height_m);
    }

    #[test]
    fn a_turned_face_is_as_wide_as_its_feet_are_apart() {
        // A 0.5 m face turned 20 deg: its left foot 5.0 m ahead and 0.2 m
        // left, its right foot 0.5 sin 20 nearer, 0.5 cos 20 to the right.
        let cam = yamabico();
        let turn = 20f64.to_radians();
        let (rl, ll) = (5.0, 0.2);
        let (rr, lr) = (rl - 0.5 * turn.sin(), ll - 0.5 * turn.cos());
        let col = |lat: f64, r: f64| column(&cam, lat, r);
        let (yl, yr) = (
            cam.row_from_range(rl).unwrap(),
            cam.row_from_range(rr).unwrap(),
        );
        let mut b = pbox(col(ll, rl), col(lr, rr), yr - 60.0, yr);
        b.base_at_sides = Some([yl, yr]);
        let (o, _) = measure(
            &[b.clone()],
            &cam,
            &crate::thresholds::Thresholds::yamabico().obstacles,
        );
        assert!((o[0].width_m - 0.5).abs() < 1e-9, "{}", o[0].width_m);
        assert!((o[0].lateral_left_m - ll).abs() < 1e-9);
        assert!((o[0].lateral_right_m - lr).abs() < 1e-9);
        // Without the rows under the sides: the extent across the view at
        // the nearer foot's range, short of the width.
        b.base_at_sides = None;
        let (o, _) = measure(
            &[b.clone()],
            &cam,
            &crate::thresholds::Thresholds::yamabico().obstacles,
        );
        assert!(o[0].width_m < 0.5 * turn.cos() + 0.01, "{}", o[0].width_m);
        // Rows that would put the feet farther apart in range than across
        // (a turn past 45 deg) are not trusted.
        b.base_at_sides = Some([cam.row_from_range(8.0).unwrap(), yr]);
        let (o2, _) = measure(
            &[b],
            &cam,
            &crate::thresholds::Thresholds::yamabico().obstacles,
        );
        assert_eq!(o2[0].width_m, o[0].width_m);
    }

    #[test]
    fn far_boxes_are_flagged_and_boxes_above_the_horizon_unranged() {
        let cam = yamabico();
        let b12 = cam.row_from_range(12.0).unwrap();
        let b9 = cam.row_from_range(9.0).unwrap();
        let (o, un) = measure(
            &[
                pbox(300.0, 330.0, b12 - 20.0, b12),
                pbox(300.0, 330.0, b9 - 20.0, b9),
                pbox(300.0, 330.0, 100.0, 150.0),
            ],
            &cam,
            &crate::thresholds::Thresholds::yamabico().obstacles,
        );
        assert_eq!(o.len(), 2);
        assert!(o[0].beyond_trusted_range && !o[1].beyond_trusted_range);
        assert_eq!(un.len(), 1);
    }
}
