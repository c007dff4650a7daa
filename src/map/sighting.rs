//! One obstacle of one frame as a position on the floor of the map, with
//! the covariance the physics of its measurement gives it.
//!
//! Three sources of error, each carried to the front face's centre by its
//! Jacobian (taken by central differences of the camera's own functions, so
//! a rolled or yawed mount is handled as measurement handles it):
//!
//! - the base row, `base_row_sigma_px`: through the range formula
//!   `r = h / tan(alpha + atan(rho / f))` it moves the face along the view,
//!   by `dr/drho = -h f / ((f^2 + rho^2) sin^2(alpha + atan(rho / f)))`
//!   (about `r^2 / (h f)`: 2.4 cm a pixel at 5 m for Yamabico, 9.6 cm at 10 m)
//!   and, through the lateral position's dependence on range, across it;
//! - the side columns, `column_sigma_px`: `r / f` a pixel across the view;
//! - the pose, after refinement ([`pose_covariance`]): a position error moves
//!   every sighting of the frame as it is, a heading error `dtheta` moves a
//!   point at `(x, y)` in the robot frame by `dtheta (-y, x)`.
//!
//! A face turned against the view has its own base row under each side
//! (independent errors); a face seen square has one (shared). A `near`
//! obstacle (its foot out of view) has no position: its range is only an
//! upper bound, and its lateral extent a hull over every range out to it, so
//! it is kept as [`NearHull`], evidence that something is there.

use nalgebra::{Matrix2, Matrix3, SMatrix, Vector2};
use serde::{Deserialize, Serialize};

use crate::camera::Camera;
use crate::detect::Obstacle;
use crate::frames::Pose2;
use crate::pipeline::Refinement;
use crate::record::Xy;
use crate::thresholds::MapThresholds;

/// Where one obstacle's front face stood in the map, as one frame saw it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Sighting {
    /// The centre of the front face on the floor, map frame, metres.
    pub(crate) position_m: Xy,
    /// Its covariance, square metres (x, y of the map frame).
    pub(crate) cov_m2: [[f64; 2]; 2],
    /// The feet of the face's left and right sides (as the robot saw them).
    pub(crate) ends_m: [Xy; 2],
}

/// A `near` obstacle's extent on the floor: the quadrilateral between the
/// robot's front and its range bound, across its lateral hull (map frame).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub(crate) struct NearHull(pub(crate) Vec<[f64; 2]>);

impl Sighting {
    pub(crate) fn position(&self) -> Vector2<f64> {
        Vector2::new(self.position_m.x, self.position_m.y)
    }

    pub(crate) fn cov(&self) -> Matrix2<f64> {
        let c = self.cov_m2;
        Matrix2::new(c[0][0], c[0][1], c[1][0], c[1][1])
    }

    /// The face's direction, left end to right end (unit; `None` if it has none).
    pub(crate) fn face(&self) -> Option<Vector2<f64>> {
        let [l, r] = self.ends_m;
        let d = Vector2::new(r.x - l.x, r.y - l.y);
        let n = d.norm();
        (n > 1e-9).then(|| d / n)
    }
}

/// The pose a frame was processed at, in the map frame (metres, radians):
/// the refined one where refinement was accepted, else the logged one.
pub(crate) fn pose_used(logged: Pose2, refinement: Option<&Refinement>) -> Pose2 {
    match refinement {
        Some(r) if r.accepted => r.robot_pose,
        _ => logged,
    }
}

/// The pose's covariance in the robot's own axes (forward m, left m,
/// heading rad) after refinement: each component the image lines
/// constrained has the covariance their fit gives (the inverse of the
/// refinement's information over those components); a component they did
/// not (held), or every component where refinement did not run or its
/// correction was not kept, has the logged pose's (`pose_sigma_m`,
/// `pose_sigma_deg`), widened when the correction itself shows the logged
/// pose erring more than that (see [`pose_covariance_of`]).
pub fn pose_covariance(refinement: Option<&Refinement>, t: &MapThresholds) -> Matrix3<f64> {
    match refinement.filter(|r| r.accepted) {
        Some(r) => {
            let held = ["forward", "lateral", "heading"].map(|n| r.held.iter().any(|h| h == n));
            pose_covariance_of(
                &r.information,
                held,
                [r.correction.x, r.correction.y, r.correction.theta],
                t,
            )
        }
        None => prior(t, 1.0),
    }
}

fn prior(t: &MapThresholds, scale: f64) -> Matrix3<f64> {
    let s2 = scale * scale;
    Matrix3::from_diagonal(&nalgebra::Vector3::new(
        s2 * t.pose_sigma_m.powi(2),
        s2 * t.pose_sigma_m.powi(2),
        s2 * t.pose_sigma_deg.to_radians().powi(2),
    ))
}

/// [`pose_covariance`] of an accepted correction `correction` (forward m,
/// left m, heading rad) whose fit has `information`, `held` components
/// aside. A held component keeps the logged pose's sigma, times how many of
/// its own sigmas the largest correction of the other components was (at
/// least once): a logged pose the lines had to move by five sigmas in
/// heading is not believed to within one sigma in forward.
pub(crate) fn pose_covariance_of(
    information: &Matrix3<f64>,
    held: [bool; 3],
    correction: [f64; 3],
    t: &MapThresholds,
) -> Matrix3<f64> {
    let sigmas = [
        t.pose_sigma_m,
        t.pose_sigma_m,
        t.pose_sigma_deg.to_radians(),
    ];
    let active: Vec<usize> = (0..3).filter(|&k| !held[k]).collect();
    let scale = active
        .iter()
        .map(|&k| correction[k].abs() / sigmas[k])
        .fold(1.0, f64::max);
    let mut cov = prior(t, scale);
    let m = active.len();
    if m == 0 {
        return cov;
    }
    let sub = nalgebra::DMatrix::from_fn(m, m, |a, b| information[(active[a], active[b])]);
    let Some(inv) = sub.try_inverse() else {
        return cov;
    };
    // An inverse that is not a covariance (a degenerate fit) leaves the prior.
    if (0..m).any(|a| !(inv[(a, a)].is_finite() && inv[(a, a)] > 0.0)) {
        return cov;
    }
    for (a, &ca) in active.iter().enumerate() {
        for (b, &cb) in active.iter().enumerate() {
            cov[(ca, cb)] = inv[(a, b)];
        }
    }
    cov
}

/// Finite-difference step for the Jacobians, pixels: far below any row
/// error that matters, far above rounding at image magnitudes.
const STEP_PX: f64 = 1e-3;

/// The front face of `o` on the floor of the map, seen from `pose` (map
/// frame) with the pose covariance `pose_cov` ([`pose_covariance`]).
/// `None` for a `near` obstacle (see [`near_hull`]) or where the numbers
/// are not finite (a base at the horizon).
pub(crate) fn sighting(
    o: &Obstacle,
    camera: &Camera,
    pose: Pose2,
    pose_cov: &Matrix3<f64>,
    t: &MapThresholds,
) -> Option<Sighting> {
    if o.near {
        return None;
    }
    // The rows under the sides, where measurement placed each foot at its
    // own range (a turned face), else the base row under both.
    let sides = o.pixel_box.base_at_sides.filter(|&[yl, _]| {
        camera
            .range_from_row(yl)
            .is_some_and(|rl| (camera.lateral_at_range(o.left, rl) - o.lateral_left_m).abs() < 1e-9)
    });
    // Variables: the side rows (two, or one shared) then the two columns.
    let vars: Vec<f64> = match sides {
        Some([yl, yr]) => vec![yl, yr, o.left, o.right],
        None => vec![o.bottom, o.left, o.right],
    };
    let sigmas: Vec<f64> = match sides {
        Some(_) => vec![t.base_row_sigma_px, t.base_row_sigma_px],
        None => vec![t.base_row_sigma_px],
    }
    .into_iter()
    .chain([t.column_sigma_px, t.column_sigma_px])
    .collect();
    let rows = vars.len() - 2;
    let feet = |v: &[f64]| -> Option<[[f64; 2]; 2]> {
        let (yl, yr) = if rows == 2 {
            (v[0], v[1])
        } else {
            (v[0], v[0])
        };
        let (cl, cr) = (v[rows], v[rows + 1]);
        let (rl, rr) = (camera.range_from_row(yl)?, camera.range_from_row(yr)?);
        Some([
            [camera.forward_m + rl, camera.lateral_at_range(cl, rl)],
            [camera.forward_m + rr, camera.lateral_at_range(cr, rr)],
        ])
    };
    let centre = |v: &[f64]| -> Option<[f64; 2]> {
        let [a, b] = feet(v)?;
        Some([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])])
    };
    let ends = feet(&vars)?;
    let q = centre(&vars)?;
    // C_q = J diag(sigma^2) J^T, J by central differences.
    let mut cq = Matrix2::zeros();
    for (k, s) in sigmas.iter().enumerate() {
        let (mut up, mut down) = (vars.clone(), vars.clone());
        up[k] += STEP_PX;
        down[k] -= STEP_PX;
        let (a, b) = (centre(&up)?, centre(&down)?);
        let j = Vector2::new(a[0] - b[0], a[1] - b[1]) / (2.0 * STEP_PX);
        cq += s * s * j * j.transpose();
    }
    // Into the map: p = t + R q, perturbed by the pose in its own axes.
    let (s, c) = pose.theta.sin_cos();
    let rot = Matrix2::new(c, -s, s, c);
    let jp = SMatrix::<f64, 2, 3>::new(1.0, 0.0, -q[1], 0.0, 1.0, q[0]);
    let cov = rot * (cq + jp * pose_cov * jp.transpose()) * rot.transpose();
    let to_map = |p: [f64; 2]| Xy {
        x: pose.x + c * p[0] - s * p[1],
        y: pose.y + s * p[0] + c * p[1],
    };
    let cov = 0.5 * (cov + cov.transpose());
    let out = Sighting {
        position_m: to_map(q),
        cov_m2: [[cov[(0, 0)], cov[(0, 1)]], [cov[(1, 0)], cov[(1, 1)]]],
        ends_m: [to_map(ends[0]), to_map(ends[1])],
    };
    let all = [
        out.position_m.x,
        out.position_m.y,
        out.ends_m[0].x,
        out.ends_m[0].y,
        out.ends_m[1].x,
        out.ends_m[1].y,
        cov[(0, 0)],
        cov[(0, 1)],
        cov[(1, 1)],
    ];
    (all.iter().all(|v| v.is_finite()) && cov.determinant() > 0.0).then_some(out)
}

/// A `near` obstacle's hull on the floor of the map: from the camera out to
/// its range bound, between its lateral edges (which already span every
/// range out to it). `None` for an obstacle that is not near.
pub(crate) fn near_hull(o: &Obstacle, camera: &Camera, pose: Pose2) -> Option<NearHull> {
    if !o.near {
        return None;
    }
    let (s, c) = pose.theta.sin_cos();
    let (x0, x1) = (camera.forward_m, camera.forward_m + o.range_m);
    let (l, r) = (o.lateral_left_m, o.lateral_right_m);
    let quad = [[x0, r], [x1, r], [x1, l], [x0, l]];
    let pts: Vec<[f64; 2]> = quad
        .iter()
        .map(|p| {
            [
                round_mm(pose.x + c * p[0] - s * p[1]),
                round_mm(pose.y + s * p[0] + c * p[1]),
            ]
        })
        .collect();
    pts.iter()
        .flatten()
        .all(|v| v.is_finite())
        .then_some(NearHull(pts))
}

/// A length rounded to the millimetre (what the report keeps of outlines).
pub(crate) fn round_mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::detect::PixelBox;

    fn camera() -> Camera {
        crate::camera::tests::yamabico()
    }

    /// A floor point's depth along the optical axis at `range` (tilt only):
    /// `range cos(tilt) + h sin(tilt)`; a lateral offset `y` is seen
    /// `fx y / depth` pixels from the principal point.
    pub(crate) fn depth(cam: &Camera, range: f64) -> f64 {
        range * cam.tilt_down.cos() + cam.height_m * cam.tilt_down.sin()
    }

    fn square_box(cam: &Camera, range: f64, centre: f64, width: f64) -> Obstacle {
        let bottom = cam.row_from_range(range).unwrap();
        let col = |lat: f64| cam.cx - (lat - cam.lateral_m) * cam.fx / depth(cam, range);
        let (left, right) = (col(centre + width / 2.0), col(centre - width / 2.0));
        let b = PixelBox {
            left,
            right,
            top: bottom - 40.0,
            bottom,
            left_line: None,
            right_line: None,
            partial: false,
            near: false,
            behind: false,
            bottom_line: None,
            top_line: None,
            base: crate::detect::BaseEvidence::SpanningLine,
            base_at_sides: None,
            side_face: None,
            doubtful_foot: false,
        };
        Obstacle {
            range_m: range,
            width_m: width,
            height_m: 0.3,
            lateral_left_m: cam.lateral_at_range(left, range),
            lateral_right_m: cam.lateral_at_range(right, range),
            left,
            right,
            top: b.top,
            bottom,
            beyond_trusted_range: false,
            near: false,
            yaw_deg: None,
            side_width_m: None,
            pixel_box: b,
        }
    }

    fn thresholds() -> MapThresholds {
        crate::thresholds::Thresholds::yamabico().map
    }

    #[test]
    fn the_range_uncertainty_follows_the_range_formulas_derivative() {
        // A box straight ahead: the base row's error moves it along x only,
        // by dr/drho = -h f / ((f^2 + rho^2) sin^2 beta) per pixel.
        let cam = camera();
        let t = MapThresholds {
            column_sigma_px: 1e-9,
            ..thresholds()
        };
        for range in [3.0, 5.0, 9.0] {
            let o = square_box(&cam, range, 0.0, 0.4);
            let s = sighting(&o, &cam, Pose2::IDENTITY, &Matrix3::zeros(), &t).unwrap();
            let rho = o.bottom - cam.cy;
            let beta = cam.tilt_down + (rho / cam.fy).atan();
            let drdrho =
                cam.height_m * cam.fy / ((cam.fy * cam.fy + rho * rho) * beta.sin().powi(2));
            let expected = (drdrho * t.base_row_sigma_px).powi(2);
            let got = s.cov_m2[0][0];
            assert!(
                ((got - expected) / expected).abs() < 1e-4,
                "{range} m: {got} vs {expected}"
            );
            // About r^2 / (h f) per pixel.
            let approx = range * range / (cam.height_m * cam.fy) * t.base_row_sigma_px;
            assert!((got.sqrt() / approx - 1.0).abs() < 0.05);
            assert!(s.cov_m2[1][1] < 1e-10 && s.cov_m2[0][1].abs() < 1e-8);
            assert!((s.position_m.x - (cam.forward_m + range)).abs() < 1e-9);
        }
    }

    #[test]
    fn columns_and_heading_spread_a_sighting_across_the_view() {
        let cam = camera();
        let t = MapThresholds {
            base_row_sigma_px: 1e-9,
            ..thresholds()
        };
        let o = square_box(&cam, 5.0, 0.0, 0.4);
        let s = sighting(&o, &cam, Pose2::IDENTITY, &Matrix3::zeros(), &t).unwrap();
        // The centre is the mean of two columns: (d / f)^2 sigma^2 / 2,
        // d the depth along the optical axis.
        let expected = (depth(&cam, 5.0) / cam.fx * t.column_sigma_px).powi(2) / 2.0;
        assert!(
            (s.cov_m2[1][1] / expected - 1.0).abs() < 1e-4,
            "{:?} vs {expected}",
            s.cov_m2
        );
        // A heading sigma of 0.2 deg adds (x sigma)^2 across, x the point's forward distance.
        let mut pc = Matrix3::zeros();
        pc[(2, 2)] = 0.2f64.to_radians().powi(2);
        let s2 = sighting(&o, &cam, Pose2::IDENTITY, &pc, &t).unwrap();
        let x = cam.forward_m + 5.0;
        let added = s2.cov_m2[1][1] - s.cov_m2[1][1];
        assert!((added / (x * 0.2f64.to_radians()).powi(2) - 1.0).abs() < 1e-6);
        // Turned a quarter turn left, the same spread lies along the map's x.
        let s3 = sighting(
            &o,
            &cam,
            Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2),
            &pc,
            &t,
        )
        .unwrap();
        assert!((s3.cov_m2[0][0] - s2.cov_m2[1][1]).abs() < 1e-12);
        assert!((s3.position_m.x - 1.0).abs() < 1e-9 && (s3.position_m.y - (2.0 + x)).abs() < 1e-9);
    }

    #[test]
    fn the_pose_covariance_keeps_the_prior_where_refinement_held_or_failed() {
        let t = thresholds();
        let prior = pose_covariance(None, &t);
        assert!((prior[(0, 0)] - t.pose_sigma_m.powi(2)).abs() < 1e-15);
        assert!((prior[(2, 2)] - t.pose_sigma_deg.to_radians().powi(2)).abs() < 1e-15);
    }

    #[test]
    fn a_near_obstacle_has_a_hull_and_no_position() {
        let cam = camera();
        let mut o = square_box(&cam, 1.5, 0.0, 0.4);
        o.near = true;
        assert!(sighting(&o, &cam, Pose2::IDENTITY, &Matrix3::zeros(), &thresholds()).is_none());
        let h = near_hull(&o, &cam, Pose2::IDENTITY).unwrap();
        assert_eq!(h.0.len(), 4);
        assert!((h.0[1][0] - round_mm(cam.forward_m + 1.5)).abs() < 1e-12);
    }
}
