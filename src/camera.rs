//! The camera: intrinsics, mounting on the robot, and the thesis's range and
//! size formulas (chapter V.B-C).
//!
//! A camera file (`cameras/*.ron`) is read into [`CameraFile`], checked by
//! `validate`, and built into [`Camera`], which is in SI units. Pixel
//! coordinates have their origin at the top-left, x right, y down; the thesis
//! measures rows from the bottom of the image, and [`RowOrigin`] converts at
//! the boundary.
//!
//! **Mounting orientation.** The camera's body (x forward, y left, z up, a
//! URDF link rather than an optical frame) is rotated from the robot's axes
//! by roll, pitch and yaw as URDF and REP 103 define them: fixed axes, roll
//! about x, then pitch about y, then yaw about z, so
//! `R = Rz(yaw) Ry(pitch) Rx(roll)`. Pitch is the thesis's downward tilt
//! (positive looks down). [`Camera::robot_to_optical`] uses all three;
//! `Camera::ray` and `Camera::floor_point` are the exact ray geometry, and
//! [`Camera::range_from_row`], `Camera::lateral_at_range` and
//! `Camera::height_at_range` agree with them (the thesis's similar
//! triangles ignored the tilt; see each).
//!
//! **Lens distortion: undistort the image lines, not distort the model.**
//! [`Camera::distort`] maps an ideal pinhole pixel to the observed one
//! (Brown-Conrady, as OpenCV defines it); `Camera::undistort` inverts it
//! iteratively. The pipeline moves the two endpoints of every image line into
//! the ideal image ([`crate::vision::undistort_lines`]) right after line
//! extraction, and everything downstream (model view, matching, range and
//! size) works in the ideal pinhole image. That costs two points per line,
//! where distorting the model view would bend its straight edges into curves
//! that hidden-line removal, clipping and line matching cannot represent.
//! The price: a long line fitted to a curved (distorted) edge is a chord, so
//! its undistorted endpoints are the ideal line's only to the curvature's
//! sagitta (well under a pixel for mild distortion). The renderer goes the
//! other way (it distorts whole frames, [`crate::view::render`]) so tests can
//! make frames with lens distortion. The thesis's camera had none.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::config::{Diagnostic, FileKind, Issue, LoadError, RonFile};
use crate::pixel::Pixel;
use crate::units::Units;

/// A camera file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Camera", deny_unknown_fields)]
pub struct CameraFile {
    pub(crate) name: String,
    /// Unit of the mounting offsets and clip distances.
    pub units: Units,
    pub(crate) image: ImageSize,
    pub(crate) focal_length_px: FocalLength,
    pub(crate) principal_point_px: PixelPoint,
    /// Lens distortion; `None` for a pinhole (Yamabico's camera).
    #[serde(default)]
    pub(crate) distortion: Option<Distortion>,
    /// Mounting on the robot; may be left out when `urdf` gives it.
    #[serde(default)]
    pub(crate) mounting: Option<Mounting>,
    /// Read the mounting from a URDF instead (joint chain from `base_link`).
    #[serde(default)]
    pub urdf: Option<UrdfMounting>,
    pub(crate) clip: Clip,
    /// The optics behind the focal length, for the record (checked for consistency).
    #[serde(default)]
    pub(crate) optics: Option<Optics>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ImageSize {
    pub(crate) width: u32,
    pub(crate) height: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FocalLength {
    pub(crate) fx: f64,
    pub(crate) fy: f64,
}

/// A point in pixels, top-left origin, x right, y down.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PixelPoint {
    pub(crate) x: f64,
    pub(crate) y: f64,
}

/// Brown-Conrady distortion coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Distortion {
    /// Radial coefficient of r^2 (OpenCV's `k1`).
    pub k1: f64,
    /// Radial coefficient of r^4 (OpenCV's `k2`).
    pub k2: f64,
    /// First tangential coefficient (OpenCV's `p1`); 0 by default.
    #[serde(default)]
    pub p1: f64,
    /// Second tangential coefficient (OpenCV's `p2`); 0 by default.
    #[serde(default)]
    pub p2: f64,
    /// Radial coefficient of r^6 (OpenCV's `k3`); 0 by default.
    #[serde(default)]
    pub k3: f64,
}

/// Where the camera sits on the robot (robot frame: x forward, y left, z up).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Mounting {
    /// Height of the optical centre above the floor.
    pub(crate) height: f64,
    /// Downward tilt of the optical axis, degrees: positive looks down
    /// (a positive pitch in REP 103).
    pub(crate) tilt_down_deg: f64,
    /// Offset forward of the robot origin.
    #[serde(default)]
    pub(crate) forward: f64,
    /// Offset to the left of the robot origin.
    #[serde(default)]
    pub(crate) lateral: f64,
    /// Roll about the forward axis, degrees (REP 103: positive lifts the
    /// camera's left side). Optional, 0 by default.
    #[serde(default)]
    pub(crate) roll_deg: f64,
    /// Yaw about the vertical, degrees (REP 103: positive turns the camera
    /// to the left). Optional, 0 by default.
    #[serde(default)]
    pub(crate) yaw_deg: f64,
}

/// The mounting from a URDF (`urdf: (file: .., link: ..)`, instead of `mounting`): the joint
/// origins (xyz and the full rpy) composed from `base_link` to the link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UrdfMounting {
    /// URDF file, relative to the camera file.
    pub(crate) file: String,
    /// The camera's link (x forward, as a body link, not an optical frame).
    pub(crate) link: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Clip {
    pub(crate) near: f64,
    pub(crate) far: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Optics {
    pub(crate) lens_focal_length_cm: f64,
    pub(crate) ccd_size_cm: f64,
    pub(crate) horizontal_view_deg: f64,
}

/// A checked camera in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    /// The camera file's `name`.
    pub name: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels from the left edge.
    pub cx: f64,
    /// Principal point y, pixels from the top edge (y down).
    pub cy: f64,
    /// Lens distortion (Brown-Conrady, as OpenCV defines it); `None`: an ideal pinhole.
    pub distortion: Option<Distortion>,
    /// Optical centre height above the floor, metres.
    pub height_m: f64,
    /// Downward tilt, radians (positive looks down): the mounting's pitch.
    pub tilt_down: f64,
    /// Roll about the camera's forward axis, radians (REP 103: positive
    /// lifts the camera's left side, so level lines rise to the right in
    /// the image).
    pub roll: f64,
    /// Yaw about the robot's vertical, radians (REP 103: positive looks left).
    pub yaw: f64,
    /// Offset of the optical centre forward of the robot origin, metres.
    pub forward_m: f64,
    /// Offset of the optical centre to the left of the robot origin, metres.
    pub lateral_m: f64,
    /// Near clip distance, metres.
    pub near_m: f64,
    /// Far clip distance, metres.
    pub far_m: f64,
}

/// Where image rows are counted from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum RowOrigin {
    /// Row 0 is the top of the image (modelsight's convention).
    #[default]
    Top,
    /// Row 0 is the bottom of the image (the thesis's convention).
    Bottom,
}

impl Camera {
    /// Read, validate and build a camera from `path`.
    pub fn load(path: &Path) -> Result<(Camera, Vec<Diagnostic>), LoadError> {
        crate::config::load(path)
    }

    /// Convert a row between the thesis's bottom origin and the top origin.
    pub fn row_from_top(&self, row: f64, origin: RowOrigin) -> f64 {
        match origin {
            RowOrigin::Top => row,
            // The thesis's row r (from the bottom) is top-origin row (height - r).
            RowOrigin::Bottom => self.height as f64 - row,
        }
    }

    /// Range along the floor to a floor point seen at image row `row_top`
    /// (top origin): `r = h / tan(alpha + atan(rho / f))`, where `rho` is the
    /// row's distance below the principal point and `alpha` the tilt.
    /// `None` when the row is at or above the horizon (no floor there).
    /// `None` also when the ray points at or past straight down (the formula
    /// would turn negative there) or the row is non-finite.
    ///
    /// The range is measured along the robot's forward axis from the optical
    /// centre, in the ideal (undistorted) image. For a rolled or yawed camera
    /// a row alone does not fix it: this is the range at the principal
    /// point's column, `floor_point(cx, row_top)` less the forward offset
    /// (for zero roll and yaw that *is* the thesis's formula, which is kept
    /// verbatim so its numbers do not move by a rounding).
    pub fn range_from_row(&self, row_top: f64) -> Option<f64> {
        if self.has_roll_or_yaw() {
            let (forward, _) = self.floor_point(self.cx, row_top)?;
            let r = forward - self.forward_m;
            return (r.is_finite() && r > 0.0).then_some(r);
        }
        let rho = row_top - self.cy;
        let beta = self.tilt_down + (rho / self.fy).atan();
        let r = self.height_m / beta.tan();
        (beta > 0.0 && beta < std::f64::consts::FRAC_PI_2 && r.is_finite() && r > 0.0).then_some(r)
    }

    /// The camera's horizon row (top origin) at the principal point's
    /// column: where a level ray appears, the limit of the floor at infinite
    /// range (exact for a mount without roll or yaw).
    pub(crate) fn horizon_row(&self) -> f64 {
        self.cy - self.fy * self.tilt_down.tan()
    }

    /// The image row (top origin) at which the floor at `range_m` appears
    /// (at the principal point's column; the inverse of [`Camera::range_from_row`]).
    pub fn row_from_range(&self, range_m: f64) -> Option<f64> {
        if !(range_m > 0.0 && range_m.is_finite()) {
            return None;
        }
        if self.has_roll_or_yaw() {
            // The ray through (cx, cy + fy v) is a + v b in robot axes; it meets
            // the floor at forward distance h (a.x + v b.x) / -(a.z + v b.z).
            let to_robot = self.robot_to_optical().transpose();
            let a = to_robot * Vector3::z();
            let b = to_robot * Vector3::y();
            let h = self.height_m;
            let v = -(range_m * a.z + h * a.x) / (h * b.x + range_m * b.z);
            let row = self.cy + self.fy * v;
            // Only a row whose ray really goes down to that floor point counts.
            return (row.is_finite() && (a.z + v * b.z) < 0.0).then_some(row);
        }
        let beta = (self.height_m / range_m).atan();
        Some(self.cy + self.fy * (beta - self.tilt_down).tan())
    }

    /// Size of an object `(width_px, height_px)` at `range_m`, by the thesis's
    /// similar triangles: `size = pixels * range / f`.
    pub fn size_at_range(&self, range_m: f64, width_px: f64, height_px: f64) -> (f64, f64) {
        (width_px * range_m / self.fx, height_px * range_m / self.fy)
    }

    /// Height above the floor of the point at forward distance `range_m`
    /// from the optical centre that is seen at image row `row_top`:
    /// `h - range tan(alpha + atan(rho / f))`, the range formula solved for
    /// the height, so a box's top is measured where its top edge is, however
    /// far below or above the principal point that is.
    ///
    /// The thesis measured heights by similar triangles, `pixels * range /
    /// f` ([`Camera::size_at_range`]), which treats every row as if it lay
    /// on the optical axis. That is within 1% for its camera (1.83 deg
    /// tilt, boxes near the image centre: the 507 cm box measures 44.9 cm
    /// here against its 44.6), but a box low in the frame of a camera tilted
    /// 8 deg down is 9% short. We follow the physics. Exact for a mount
    /// without roll or yaw; with them, at the principal point's column.
    pub(crate) fn height_at_range(&self, row_top: f64, range_m: f64) -> f64 {
        if self.has_roll_or_yaw() {
            // The ray through (cx, row) in robot axes, scaled to the range.
            let d = self.ray(Pixel {
                x: self.cx,
                y: row_top,
            });
            return self.height_m + range_m * d.z / d.x;
        }
        let beta = self.tilt_down + ((row_top - self.cy) / self.fy).atan();
        self.height_m - range_m * beta.tan()
    }

    /// Lateral offset (left positive, metres, robot frame) of the point at
    /// forward distance `range_m` from the optical centre seen in image
    /// column `col` on the floor (as [`Camera::range_from_row`] gives it):
    /// the exact floor point of the column and range.
    ///
    /// The thesis's similar triangles, `lateral - (col - cx) range / fx`,
    /// ignore the tilt: a ray that looks down meets the floor farther out
    /// by the factor `cos(tilt) + (h / range) sin(tilt)`. That is 0.6% at
    /// 4 m for Yamabico, but 6% at 2.5 m for a camera 1.22 m high tilted
    /// 8 deg down, where a box's width came out 2 cm short. We follow the
    /// physics; roll and yaw enter the same way.
    pub(crate) fn lateral_at_range(&self, col: f64, range_m: f64) -> f64 {
        self.exact_lateral(col, range_m)
    }

    /// The floor point at forward distance `range_m` from the optical centre
    /// whose image column is `col`: its lateral offset, metres (robot frame).
    fn exact_lateral(&self, col: f64, range_m: f64) -> f64 {
        // Floor points (range, y', -h) from the optical centre are a + y' b in
        // optical axes; solve cx + fx (a.x + y' b.x) / (a.z + y' b.z) = col.
        let m = self.robot_to_optical();
        let a = m * Vector3::new(range_m, 0.0, -self.height_m);
        let b = m * Vector3::y();
        let q = (col - self.cx) / self.fx;
        self.lateral_m + (a.x - q * a.z) / (q * b.z - b.x)
    }

    /// Whether the mounting has any roll or yaw (else the thesis's closed forms hold).
    fn has_roll_or_yaw(&self) -> bool {
        self.roll != 0.0 || self.yaw != 0.0
    }

    /// Rotation from robot axes (x fwd, y left, z up) to camera optical axes
    /// (x right, y down, z forward), including tilt, roll and yaw.
    ///
    /// With the body rotation `R = Rz(yaw) Ry(tilt) Rx(roll)` (URDF rpy) this
    /// is `base R^T`, `base` taking body axes to optical ones. Moved to the
    /// optical side, each body rotation becomes one about an optical axis:
    /// body x is optical z, body y is optical -x, body z is optical -y, so
    /// `base R^T = Rz_opt(-roll) Rx_opt(tilt) Ry_opt(yaw) base`. That form
    /// keeps today's tilt-only matrix bit for bit when roll and yaw are zero
    /// (a zero-angle rotation is an exact identity).
    pub fn robot_to_optical(&self) -> Matrix3<f64> {
        // optical z = forward, x = -left, y = -up, then tilt down about optical x.
        // Looking down, the robot's level forward direction lies *above* the
        // optical axis (optical y < 0): with `row_from_range` the horizon is at
        // cy - fy tan(tilt). That is a rotation by +tilt about optical x.
        let base = Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0);
        let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), self.tilt_down);
        let m = tilt.matrix() * base;
        if !self.has_roll_or_yaw() {
            return m;
        }
        let roll = Rotation3::from_axis_angle(&Vector3::z_axis(), -self.roll);
        let yaw = Rotation3::from_axis_angle(&Vector3::y_axis(), self.yaw);
        roll.matrix() * tilt.matrix() * yaw.matrix() * base
    }

    /// Robot-frame unit direction of the ray through the ideal (undistorted)
    /// pixel `p`.
    pub(crate) fn ray(&self, p: Pixel) -> Vector3<f64> {
        let optical = Vector3::new((p.x - self.cx) / self.fx, (p.y - self.cy) / self.fy, 1.0);
        (self.robot_to_optical().transpose() * optical).normalize()
    }

    /// The robot's up direction in the camera's optical axes: what
    /// [`Camera::plumb_direction_for`] takes, computed once for many pixels
    /// (it builds the mounting's rotation).
    pub(crate) fn optical_up(&self) -> Vector3<f64> {
        self.robot_to_optical() * Vector3::new(0.0, 0.0, 1.0)
    }

    /// The unit image direction `(dx, dy)` (x right, y down, `dy >= 0`) in
    /// which a plumb line (vertical in the world) runs through the ideal
    /// pixel `p`, `up` being [`Camera::optical_up`]: toward the vertical's
    /// vanishing point `K R (0, 0, 1)`, which for a camera tilted down lies
    /// far below the image. A level mount sees every plumb line as an image
    /// column; a mount tilted by `t` leans one at `dx` pixels from the
    /// principal point by about `atan(dx sin t / (f cos t))`, 6.7 deg at the
    /// edge of an 80 deg lens tilted 8 deg down, more than a vertical line's
    /// tolerance.
    pub(crate) fn plumb_direction_for(&self, up: Vector3<f64>, p: Pixel) -> (f64, f64) {
        // v - p v_z for the homogeneous vanishing point v = K up: finite
        // also when the vanishing point is at infinity (a level mount).
        let dx = self.fx * up.x + (self.cx - p.x) * up.z;
        let dy = self.fy * up.y + (self.cy - p.y) * up.z;
        let n = dx.hypot(dy);
        if !(n.is_finite() && n > 0.0) {
            return (0.0, 1.0);
        }
        let s = if dy < 0.0 { -1.0 } else { 1.0 };
        (s * dx / n, s * dy / n)
    }

    /// Where the ray through the ideal pixel `(x_px, y_px)` meets the floor:
    /// `(forward_m, left_m)` in the robot frame, the camera's mounting offsets
    /// included. `None` for a ray that does not go down (at or above the
    /// horizon) or a non-finite pixel.
    pub(crate) fn floor_point(&self, x_px: f64, y_px: f64) -> Option<(f64, f64)> {
        let d = self.ray(Pixel { x: x_px, y: y_px });
        // Also false for a NaN ray.
        if d.z.is_nan() || d.z >= 0.0 {
            return None;
        }
        let t = self.height_m / -d.z;
        let (forward, left) = (self.forward_m + t * d.x, self.lateral_m + t * d.y);
        (forward.is_finite() && left.is_finite()).then_some((forward, left))
    }

    /// The observed pixel of the ideal pinhole pixel `(x, y)`: Brown-Conrady
    /// distortion as OpenCV defines it, on normalised coordinates
    /// `x' = (x - cx) / fx`, `y' = (y - cy) / fy`, `r^2 = x'^2 + y'^2`:
    /// `x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x' y' + p2 (r^2 + 2 x'^2)`,
    /// `y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y'^2) + 2 p2 x' y'`,
    /// then back to pixels. The identity when the camera has no distortion.
    pub fn distort(&self, x: f64, y: f64) -> (f64, f64) {
        let Some(d) = &self.distortion else {
            return (x, y);
        };
        let (xn, yn) = ((x - self.cx) / self.fx, (y - self.cy) / self.fy);
        let (xd, yd) = distort_normalised(d, xn, yn);
        (self.cx + self.fx * xd, self.cy + self.fy * yd)
    }

    /// The ideal pinhole pixel that [`Camera::distort`] takes to the observed
    /// pixel `(x, y)`. Newton's method on the 2 x 2 Jacobian from the
    /// observed point, at most [`UNDISTORT_ITERATIONS`] steps; in the image of
    /// a sane lens it converges to far below 1e-6 px in a handful. Where it
    /// cannot (non-finite input, a point far outside the lens's valid field,
    /// a singular Jacobian) it returns the best estimate found, measured by the
    /// residual, and never panics. The identity when there is no distortion.
    pub(crate) fn undistort(&self, x: f64, y: f64) -> (f64, f64) {
        let Some(d) = &self.distortion else {
            return (x, y);
        };
        if !(x.is_finite() && y.is_finite()) {
            return (x, y);
        }
        let (tx, ty) = ((x - self.cx) / self.fx, (y - self.cy) / self.fy);
        let (mut ux, mut uy) = (tx, ty);
        let mut best = (f64::INFINITY, ux, uy);
        for _ in 0..UNDISTORT_ITERATIONS {
            let (dx, dy) = distort_normalised(d, ux, uy);
            let (ex, ey) = (dx - tx, dy - ty);
            // Residual in pixels, so the tolerance means the same for any f.
            let err = (ex * self.fx).hypot(ey * self.fy);
            if !err.is_finite() {
                break;
            }
            if err < best.0 {
                best = (err, ux, uy);
            }
            if err < UNDISTORT_TOLERANCE_PX {
                break;
            }
            let [[a, b], [c, e]] = distort_jacobian(d, ux, uy);
            let det = a * e - b * c;
            if !(det.is_finite() && det.abs() > 1e-12) {
                break;
            }
            ux -= (e * ex - b * ey) / det;
            uy -= (a * ey - c * ex) / det;
        }
        let (_, bx, by) = best;
        (self.cx + self.fx * bx, self.cy + self.fy * by)
    }

    /// Where the straight ideal-pinhole segment `a`-`b` lies in the observed
    /// image: a polyline of distorted points, dense enough that its chords
    /// stay within a fraction of a pixel of the curve a real lens makes of
    /// the line (one chord per `LENS_POLYLINE_STEP_PX` of ideal length).
    /// Without distortion, the two ends. This is how overlays draw the
    /// model and the detections onto the frame as it was taken.
    pub fn observed_polyline(&self, a: Pixel, b: Pixel) -> Vec<Pixel> {
        let at = |t: f64| {
            let (x, y) = self.distort(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
            Pixel { x, y }
        };
        if self.distortion.is_none() {
            return vec![at(0.0), at(1.0)];
        }
        let len = (b.x - a.x).hypot(b.y - a.y);
        let n = if len.is_finite() {
            (len / LENS_POLYLINE_STEP_PX).ceil().clamp(1.0, 512.0) as usize
        } else {
            1
        };
        (0..=n).map(|k| at(k as f64 / n as f64)).collect()
    }

    /// Whether the ideal pinhole pixel `(x, y)` is seen by the sensor: its
    /// distorted position lies on the image (within `margin` pixels
    /// outside it). With a barrel lens the sensor sees past the ideal
    /// image's corners; with a pincushion lens, less than it.
    pub(crate) fn sees_ideal(&self, x: f64, y: f64, margin: f64) -> bool {
        let (u, v) = self.distort(x, y);
        let (w, h) = (self.width as f64, self.height as f64);
        u >= -margin && u <= w + margin && v >= -margin && v <= h + margin
    }

    /// The ideal-pinhole rectangle that holds everything the sensor sees:
    /// the bounds of the image border pushed back through the lens
    /// (`[left, top, right, bottom]`; the image itself without distortion).
    /// The model view is clipped to it, then to the exact footprint
    /// ([`Camera::sees_ideal`]).
    pub(crate) fn ideal_bounds(&self) -> [f64; 4] {
        let (w, h) = (self.width as f64, self.height as f64);
        if self.distortion.is_none() {
            return [0.0, 0.0, w, h];
        }
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        const STEPS: usize = 64;
        for k in 0..=STEPS {
            let t = k as f64 / STEPS as f64;
            for (x, y) in [(t * w, 0.0), (t * w, h), (0.0, t * h), (w, t * h)] {
                let (ux, uy) = self.undistort(x, y);
                if ux.is_finite() && uy.is_finite() {
                    b = [b[0].min(ux), b[1].min(uy), b[2].max(ux), b[3].max(uy)];
                }
            }
        }
        // A lens so strong that the border does not map back (never for a
        // validated camera): the ideal image.
        if b.iter().all(|v| v.is_finite()) {
            [b[0].min(0.0), b[1].min(0.0), b[2].max(w), b[3].max(h)]
        } else {
            [0.0, 0.0, w, h]
        }
    }
}

/// Ideal-image length of one chord of [`Camera::observed_polyline`]: with
/// the test lenses (up to 83 px of distortion at the corners) a chord this
/// long departs from the curve by well under 0.1 px.
pub(crate) const LENS_POLYLINE_STEP_PX: f64 = 8.0;

/// Most Newton steps [`Camera::undistort`] takes.
pub(crate) const UNDISTORT_ITERATIONS: usize = 20;
/// [`Camera::undistort`] stops once the point distorts to within this of the target.
const UNDISTORT_TOLERANCE_PX: f64 = 1e-9;

/// OpenCV's distortion on normalised image coordinates.
fn distort_normalised(d: &Distortion, x: f64, y: f64) -> (f64, f64) {
    let r2 = x * x + y * y;
    let radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    (
        x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
        y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y,
    )
}

/// Jacobian of [`distort_normalised`]: `[[dxd/dx, dxd/dy], [dyd/dx, dyd/dy]]`.
fn distort_jacobian(d: &Distortion, x: f64, y: f64) -> [[f64; 2]; 2] {
    let r2 = x * x + y * y;
    let radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    // d(radial)/d(r^2).
    let dr = d.k1 + r2 * (2.0 * d.k2 + 3.0 * d.k3 * r2);
    let cross = 2.0 * x * y * dr + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
    [
        [
            radial + 2.0 * x * x * dr + 2.0 * d.p1 * y + 6.0 * d.p2 * x,
            cross,
        ],
        [
            cross,
            radial + 2.0 * y * y * dr + 6.0 * d.p1 * y + 2.0 * d.p2 * x,
        ],
    ]
}

impl Camera {
    /// The thesis's camera, `cameras/yamabico-jvc.ron` as shipped (compiled
    /// in, so that commands given no camera file work from any directory).
    pub fn thesis() -> Camera {
        let raw: CameraFile = crate::config::ron_options()
            .from_str(include_str!("../cameras/yamabico-jvc.ron"))
            .unwrap_or_else(|e| unreachable!("the shipped camera file parses (tested): {e}"));
        build(&raw, Path::new("."))
            .0
            .unwrap_or_else(|| unreachable!("the shipped camera file is valid (tested)"))
    }
}

impl RonFile for Camera {
    const KIND: FileKind = FileKind::Camera;
    type Raw = CameraFile;

    fn check(raw: CameraFile, base: &Path) -> (Option<Camera>, Vec<Issue>) {
        build(&raw, base)
    }
}

/// Build a camera from its file, with every finding. `base` is the camera
/// file's directory (URDF paths are relative to it).
pub fn build(f: &CameraFile, base: &Path) -> (Option<Camera>, Vec<Issue>) {
    let mut out = validate(f);
    let m = f.units.metres();
    let mounting = match (&f.urdf, &f.mounting) {
        (Some(u), _) => match mounting_from_urdf(&base.join(&u.file), &u.link) {
            Ok(mo) => {
                // The same rules as a written `mounting`, pointed at the link
                // they came from. URDF lengths are metres, whatever the
                // camera file's units.
                check_mounting(&mo, MountingSource::Urdf, &mut out);
                Some(mo)
            }
            Err(e) => {
                out.push(e);
                None
            }
        },
        (None, Some(mo)) => Some(Mounting {
            height: mo.height * m,
            tilt_down_deg: mo.tilt_down_deg,
            forward: mo.forward * m,
            lateral: mo.lateral * m,
            roll_deg: mo.roll_deg,
            yaw_deg: mo.yaw_deg,
        }),
        (None, None) => {
            out.push(
                Issue::error("camera::no_mounting", "the camera has neither `mounting` nor `urdf`")
                    .at("", "")
                    .help("add `mounting: (height: .., tilt_down_deg: ..)` or `urdf: (file: .., link: ..)`"),
            );
            None
        }
    };
    if out.iter().any(Issue::is_error) {
        return (None, out);
    }
    let Some(mo) = mounting else {
        return (None, out);
    };
    let cam = Camera {
        name: f.name.clone(),
        width: f.image.width,
        height: f.image.height,
        fx: f.focal_length_px.fx,
        fy: f.focal_length_px.fy,
        cx: f.principal_point_px.x,
        cy: f.principal_point_px.y,
        distortion: f.distortion,
        height_m: mo.height,
        tilt_down: mo.tilt_down_deg.to_radians(),
        roll: mo.roll_deg.to_radians(),
        yaw: mo.yaw_deg.to_radians(),
        forward_m: mo.forward,
        lateral_m: mo.lateral,
        near_m: f.clip.near * m,
        far_m: f.clip.far * m,
    };
    (Some(cam), out)
}

/// Steepest tilt (pitch) we accept either way, degrees: the model view
/// assumes a nearly level camera.
const MAX_TILT_DEG: f64 = 45.0;
/// Largest roll we accept either way, degrees.
const MAX_ROLL_DEG: f64 = 45.0;
/// Largest yaw we accept either way, degrees: range is measured along the
/// robot's forward axis, so the camera must look roughly forward.
const MAX_YAW_DEG: f64 = 45.0;
/// Roll beyond which we warn, degrees: image lines are called vertical or
/// horizontal by their image angle (the thesis's tolerances are 4 and 3.5
/// deg), and a rolled camera turns world verticals by its roll.
const ROLL_WARN_DEG: f64 = 3.5;

/// Widest field of view we accept across either image axis, degrees: a
/// pinhole camera wider than this is a typo in the focal length.
const MAX_FIELD_OF_VIEW_DEG: f64 = 170.0;
/// Narrowest field of view accepted: a focal length giving less than half a
/// degree across the image (74,000 px over 646 px) is a typo, not a lens a
/// robot navigates by; an absurd one (1e308) would make every obstacle 0 m.
const MIN_FIELD_OF_VIEW_DEG: f64 = 0.5;
/// Pixel aspect ratio `fx / fy` accepted (error outside), and the range
/// beyond which it is worth a warning: real sensors are square to a few
/// per cent (old frame grabbers up to 10%); `fy` = 100 with `fx` = 1205
/// would make a 0.5 m box 5.5 m tall.
const ASPECT_LIMITS: (f64, f64) = (0.5, 2.0);
const ASPECT_WARN: (f64, f64) = (0.9, 1.0 / 0.9);
/// Highest camera mounting accepted, metres: a mobile robot's camera, not
/// a crane's (the thesis's is 0.86 m). A height of 1e300 would put every
/// base row at the horizon and "see" a clear floor.
const MAX_HEIGHT_M: f64 = 10.0;
/// Largest image side we accept.
const MAX_IMAGE_SIDE: u32 = 16_384;
/// Largest frame we accept, pixels: the line finder, the view and the
/// renderer hold a few buffers of this size (16 Mpx, 53 times a Yamabico
/// frame; see `vision::MAX_IMAGE_BYTES` for what it bounds).
const MAX_IMAGE_PIXELS: u64 = 16 << 20;

/// Check a camera file's values: every rule of `RULES`, in order.
pub(crate) fn validate(f: &CameraFile) -> Vec<Issue> {
    let mut out = Vec::new();
    for rule in RULES {
        rule(f, &mut out);
    }
    out
}

/// One check of a camera file; it adds its findings (code, message, place
/// and help) to the list.
type Rule = fn(&CameraFile, &mut Vec<Issue>);

/// Every check of a camera file, in the order its findings are reported.
const RULES: [Rule; 11] = [
    image_sides,
    image_pixels,
    focal_lengths,
    fields_of_view,
    pixel_aspect,
    principal_point,
    distortion,
    distortion_plausible,
    written_mounting,
    clip,
    optics,
];

/// `camera::non_finite` when `v` is not a finite number; true when it is.
fn finite(path: &str, v: f64, out: &mut Vec<Issue>) -> bool {
    if v.is_finite() {
        return true;
    }
    out.push(
        Issue::error(
            "camera::non_finite",
            format!("`{v}` is not a finite number"),
        )
        .at(path, "not finite")
        .help("use a finite number"),
    );
    false
}

fn image_sides(f: &CameraFile, out: &mut Vec<Issue>) {
    for (p, v) in [
        ("image.width", f.image.width),
        ("image.height", f.image.height),
    ] {
        if v == 0 || v > MAX_IMAGE_SIDE {
            out.push(
                Issue::error("camera::image_size", format!("image {} is {v} px", &p[6..]))
                    .at(p, "bad size")
                    .help(format!(
                        "image sides must be between 1 and {MAX_IMAGE_SIDE} px"
                    )),
            );
        }
    }
}

fn image_pixels(f: &CameraFile, out: &mut Vec<Issue>) {
    let pixels = f.image.width as u64 * f.image.height as u64;
    if pixels > MAX_IMAGE_PIXELS
        && f.image.width <= MAX_IMAGE_SIDE
        && f.image.height <= MAX_IMAGE_SIDE
    {
        out.push(
            Issue::error(
                "camera::image_size",
                format!(
                    "a {} x {} image is {pixels} pixels",
                    f.image.width, f.image.height
                ),
            )
            .at("image", "too large")
            .help(format!("frames are limited to {MAX_IMAGE_PIXELS} pixels")),
        );
    }
}

/// Each focal length with its path and the image side it spans.
fn focal_axes(f: &CameraFile) -> [(&'static str, f64, u32); 2] {
    [
        ("focal_length_px.fx", f.focal_length_px.fx, f.image.width),
        ("focal_length_px.fy", f.focal_length_px.fy, f.image.height),
    ]
}

fn focal_lengths(f: &CameraFile, out: &mut Vec<Issue>) {
    for (p, v, _) in focal_axes(f) {
        if finite(p, v, out) && v <= 0.0 {
            out.push(
                Issue::error(
                    "camera::focal_length",
                    format!("focal length {v} px is not positive"),
                )
                .at(p, "not positive")
                .help("focal lengths are positive, in pixels"),
            );
        }
    }
}

/// The field of view, degrees, of focal length `fl` over `side` pixels.
fn field_of_view_deg(fl: f64, side: u32) -> f64 {
    2.0 * (side as f64 / 2.0 / fl).atan().to_degrees()
}

/// The focal length is positive, finite, and gives a field of view in the accepted range.
fn plausible_focal_length(fl: f64, side: u32) -> bool {
    fl > 0.0
        && fl.is_finite()
        && (MIN_FIELD_OF_VIEW_DEG..=MAX_FIELD_OF_VIEW_DEG).contains(&field_of_view_deg(fl, side))
}

/// The field of view across each axis: wider than any lens or narrower
/// than any robot would navigate by is a typo in the focal length.
fn fields_of_view(f: &CameraFile, out: &mut Vec<Issue>) {
    for (p, fl, side) in focal_axes(f) {
        if !(fl > 0.0 && fl.is_finite() && side > 0) {
            continue;
        }
        let fov = field_of_view_deg(fl, side);
        if fov > MAX_FIELD_OF_VIEW_DEG {
            out.push(
                Issue::error("camera::focal_length", format!("focal length {fl} px over {side} px is a {fov:.1} deg field of view"))
                    .at(p, "far too short")
                    .help(format!("a pinhole view wider than {MAX_FIELD_OF_VIEW_DEG} deg is surely a typo; the focal length is in pixels")),
            );
        } else if fov < MIN_FIELD_OF_VIEW_DEG {
            out.push(
                Issue::error("camera::focal_length", format!("focal length {fl} px over {side} px is a {fov:.3} deg field of view"))
                    .at(p, "far too long")
                    .help(format!("expected a field of view between {MIN_FIELD_OF_VIEW_DEG} and {MAX_FIELD_OF_VIEW_DEG} deg; the focal length is in pixels (Yamabico's: 1205.4 px over 646 px, 30 deg)")),
            );
        }
    }
}

/// The ratio `fx / fy`, only once each focal length is plausible on its
/// own (a typo in one is one error, not two).
fn pixel_aspect(f: &CameraFile, out: &mut Vec<Issue>) {
    if !focal_axes(f)
        .iter()
        .all(|&(_, fl, side)| plausible_focal_length(fl, side))
    {
        return;
    }
    let aspect = f.focal_length_px.fx / f.focal_length_px.fy;
    let (lo, hi) = ASPECT_LIMITS;
    let (wlo, whi) = ASPECT_WARN;
    if !(lo..=hi).contains(&aspect) {
        out.push(
            Issue::error("camera::aspect", format!("fx / fy = {aspect:.3}: pixels {aspect:.2} times as wide as tall"))
                .at("focal_length_px", "fx and fy disagree")
                .help(format!("expected fx / fy between {lo} and {hi} (square pixels give 1); heights are measured with fy, widths with fx")),
        );
    } else if !(wlo..=whi).contains(&aspect) {
        out.push(
            Issue::warning("camera::aspect", format!("fx / fy = {aspect:.3}: pixels far from square"))
                .at("focal_length_px", "check fx and fy")
                .help(format!("real sensors give fx / fy within {wlo:.2} to {whi:.2}; a calibration typo makes heights or widths wrong by this factor")),
        );
    }
}

fn principal_point(f: &CameraFile, out: &mut Vec<Issue>) {
    let (px, py) = (f.principal_point_px.x, f.principal_point_px.y);
    if finite("principal_point_px.x", px, out)
        && finite("principal_point_px.y", py, out)
        && (px < 0.0 || py < 0.0 || px > f.image.width as f64 || py > f.image.height as f64)
    {
        out.push(
            Issue::error("camera::principal_point", format!("principal point ({px}, {py}) lies outside the {} x {} image", f.image.width, f.image.height))
                .at("principal_point_px", "outside the image")
                .help("pixel coordinates start at the top-left corner; the centre of the image is (width / 2, height / 2)"),
        );
    }
}

fn distortion(f: &CameraFile, out: &mut Vec<Issue>) {
    if let Some(d) = &f.distortion {
        for (p, v) in [
            ("distortion.k1", d.k1),
            ("distortion.k2", d.k2),
            ("distortion.p1", d.p1),
            ("distortion.p2", d.p2),
            ("distortion.k3", d.k3),
        ] {
            finite(p, v, out);
        }
    }
}

/// Largest share of its distance from the principal point by which
/// distortion may move a point of the image: a real lens bends the
/// corners of its frame by a few tens of percent at most.
const MAX_DISTORTION_SHARE: f64 = 1.0;

/// The distortion must be one a lens can have over the frame: moving no
/// point of the image by more than [`MAX_DISTORTION_SHARE`] of its
/// distance from the principal point, and keeping the order of points
/// along every ray from it (a model that folds the image back cannot be
/// undistorted). Checked along the rays to the corners and the sides'
/// middles; only once the focal lengths and the principal point are sound.
fn distortion_plausible(f: &CameraFile, out: &mut Vec<Issue>) {
    let Some(d) = &f.distortion else {
        return;
    };
    let all = [d.k1, d.k2, d.p1, d.p2, d.k3];
    let (fx, fy) = (f.focal_length_px.fx, f.focal_length_px.fy);
    let (cx, cy) = (f.principal_point_px.x, f.principal_point_px.y);
    let sound = all.iter().all(|v| v.is_finite())
        && focal_axes(f)
            .iter()
            .all(|&(_, fl, side)| plausible_focal_length(fl, side))
        && cx.is_finite()
        && cy.is_finite();
    if !sound {
        return;
    }
    let (w, h) = (f.image.width as f64, f.image.height as f64);
    let targets = [
        (0.0, 0.0),
        (w, 0.0),
        (0.0, h),
        (w, h),
        (w / 2.0, 0.0),
        (w / 2.0, h),
        (0.0, h / 2.0),
        (w, h / 2.0),
    ];
    const STEPS: usize = 64;
    for (tx, ty) in targets {
        let (nx, ny) = ((tx - cx) / fx, (ty - cy) / fy);
        let r_end = nx.hypot(ny);
        if r_end == 0.0 {
            continue;
        }
        let mut last = 0.0;
        for k in 1..=STEPS {
            let s = k as f64 / STEPS as f64;
            let (x, y) = (nx * s, ny * s);
            let (dx, dy) = distort_normalised(d, x, y);
            let r = x.hypot(y);
            let moved = (dx - x).hypot(dy - y);
            // Along the ray: how far out the distorted point lies.
            let along = (dx * nx + dy * ny) / r_end;
            let bad = if moved.is_nan() || moved > MAX_DISTORTION_SHARE * r {
                Some(format!(
                    "moves the image point ({:.0}, {:.0}) px by {:.3e} px",
                    cx + fx * x,
                    cy + fy * y,
                    moved * fx.max(fy)
                ))
            } else if along <= last {
                Some(format!(
                    "folds the image back on itself towards ({tx:.0}, {ty:.0}) px (points farther out land nearer the centre)"
                ))
            } else {
                None
            };
            if let Some(what) = bad {
                out.push(
                    Issue::error(
                        "camera::distortion",
                        format!(
                            "the distortion (k1 {}, k2 {}, p1 {}, p2 {}, k3 {}) {what}: no lens does that over this frame",
                            d.k1, d.k2, d.p1, d.p2, d.k3
                        ),
                    )
                    .at("distortion", "implausible")
                    .help("the coefficients are OpenCV's (Brown-Conrady on normalised coordinates, x = (u - cx) / fx); calibrated lenses give |k1| below about 1 and |p1|, |p2| below about 0.01: check the values and their order"),
                );
                return;
            }
            last = along;
        }
    }
}

/// The `mounting` written in the file (checked even when a `urdf` overrides it).
fn written_mounting(f: &CameraFile, out: &mut Vec<Issue>) {
    if let Some(mo) = &f.mounting {
        check_mounting(mo, MountingSource::File(f.units), out);
    }
}

fn clip(f: &CameraFile, out: &mut Vec<Issue>) {
    let (n, fa) = (f.clip.near, f.clip.far);
    if finite("clip.near", n, out) && finite("clip.far", fa, out) {
        if n <= 0.0 {
            out.push(
                Issue::error("camera::clip", format!("near clip {n} is not positive"))
                    .at("clip.near", "not positive")
                    .help("the near clip distance must be greater than zero"),
            );
        } else if n >= fa {
            out.push(
                Issue::error(
                    "camera::clip",
                    format!("near clip {n} is not less than far clip {fa}"),
                )
                .at("clip.near", "near")
                .at("clip.far", "far")
                .help("near must be less than far"),
            );
        } else {
            let m = f.units.metres();
            let (lo, hi) = CLIP_LIMITS_M;
            for (p, v, name) in [("clip.near", n, "near"), ("clip.far", fa, "far")] {
                if !(lo..=hi).contains(&(v * m)) {
                    out.push(
                        Issue::error(
                            "camera::clip",
                            format!("{name} clip {} {} is {:.3e} m", shown(v), f.units.name(), v * m),
                        )
                        .at(p, "implausible")
                        .help(format!("clip distances lie between {lo} m and {hi} m (the thesis's camera: 1.24 in and 5000 in); is the unit right?")),
                    );
                }
            }
        }
    }
}

/// A number as a message shows it: exponent form where digits would run on.
fn shown(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Accepted clip distances, metres: from a millimetre to ten kilometres.
const CLIP_LIMITS_M: (f64, f64) = (1e-3, 1e4);

fn optics(f: &CameraFile, out: &mut Vec<Issue>) {
    if let Some(o) = &f.optics {
        for (p, v) in [
            ("optics.lens_focal_length_cm", o.lens_focal_length_cm),
            ("optics.ccd_size_cm", o.ccd_size_cm),
        ] {
            if finite(p, v, out) && !(v > 0.0 && v <= 100.0) {
                out.push(
                    Issue::error("camera::optics", format!("{} is {v} cm", &p[7..]))
                        .at(p, "implausible")
                        .help("lens focal lengths and sensor sizes are positive, in centimetres (the thesis's: 4.16 cm and 1.69 cm)"),
                );
            }
        }
        let view = o.horizontal_view_deg;
        if finite("optics.horizontal_view_deg", view, out) && !(view > 0.0 && view < 180.0) {
            out.push(
                Issue::error("camera::optics", format!("a horizontal view of {view} deg"))
                    .at("optics.horizontal_view_deg", "implausible")
                    .help(
                        "a pinhole camera's view lies between 0 and 180 deg (the thesis's: 30 deg)",
                    ),
            );
            return;
        }
        // f = (width / 2) / tan(view / 2) should agree with fx.
        let expect = f.image.width as f64 / 2.0 / (o.horizontal_view_deg.to_radians() / 2.0).tan();
        if expect.is_finite()
            && f.focal_length_px.fx > 0.0
            && ((expect - f.focal_length_px.fx) / expect).abs() > 0.02
        {
            out.push(
                Issue::warning(
                    "camera::optics_mismatch",
                    format!(
                        "a {} deg horizontal view over {} px means fx = {expect:.1} px, not {}",
                        o.horizontal_view_deg, f.image.width, f.focal_length_px.fx
                    ),
                )
                .at("focal_length_px.fx", "disagrees with optics")
                .help("fix one of them; the focal length in pixels is what the pipeline uses"),
            );
        }
    }
}

/// Where a mounting's values come from: written in the camera file (in its
/// units), or composed from a URDF's joints (metres). The mounting rules
/// and their limits are the same for both; a finding points at, and speaks
/// of, its source.
#[derive(Debug, Clone, Copy)]
enum MountingSource {
    File(Units),
    Urdf,
}

impl MountingSource {
    /// Where a finding about the mounting's `field` points.
    fn path(self, field: &str) -> String {
        match self {
            MountingSource::File(_) => format!("mounting.{field}"),
            MountingSource::Urdf => "urdf.link".to_string(),
        }
    }

    /// Metres per unit of the mounting's lengths.
    fn metres(self) -> f64 {
        match self {
            MountingSource::File(units) => units.metres(),
            MountingSource::Urdf => 1.0,
        }
    }

    /// The value must be finite (`camera::non_finite` otherwise), written
    /// or composed from URDF joints (a URDF may say `rpy="nan 0 0"`: it
    /// parses as a number).
    fn finite(self, field: &str, v: f64, out: &mut Vec<Issue>) -> bool {
        finite(&self.path(field), v, out)
    }
}

/// One check of a mounting, shared by written and URDF mountings.
type MountingRule = fn(&Mounting, MountingSource, &mut Vec<Issue>);

/// Check a mounting from `source`.
fn check_mounting(mo: &Mounting, source: MountingSource, out: &mut Vec<Issue>) {
    // The order findings are reported in: a URDF's height comes first.
    let rules: &[MountingRule] = match source {
        MountingSource::File(_) => &[
            mounting_tilt,
            mounting_roll,
            mounting_yaw,
            mounting_height,
            mounting_offsets,
        ],
        MountingSource::Urdf => &[mounting_height, mounting_tilt, mounting_roll, mounting_yaw],
    };
    for rule in rules {
        rule(mo, source, out);
    }
}

fn mounting_height(mo: &Mounting, source: MountingSource, out: &mut Vec<Issue>) {
    let h = mo.height;
    if !source.finite("height", h, out) {
        return;
    }
    let height_m = h * source.metres();
    if h > 0.0 && height_m <= MAX_HEIGHT_M {
        return;
    }
    let (message, label, help) = match source {
        MountingSource::File(units) if h > 0.0 => (
            format!("mounting height {h} {} is {height_m:.3e} m", units.name()),
            "too high",
            format!(
                "expected a height above the floor up to {MAX_HEIGHT_M} m (the thesis's camera: 34 in); is the unit right?"
            ),
        ),
        MountingSource::File(_) => (
            format!("mounting height {h} is not above the floor"),
            "not positive",
            "range from the base row needs the camera above the floor".to_string(),
        ),
        MountingSource::Urdf => (
            format!("the URDF puts the camera {h:.3} m above base_link"),
            "implausible height",
            format!(
                "expected a height above the floor up to {MAX_HEIGHT_M} m; check the joint origins (metres in URDF)"
            ),
        ),
    };
    out.push(
        Issue::error("camera::height", message)
            .at(source.path("height"), label)
            .help(help),
    );
}

fn mounting_tilt(mo: &Mounting, source: MountingSource, out: &mut Vec<Issue>) {
    let v = mo.tilt_down_deg;
    if source.finite("tilt_down_deg", v, out) && v.abs() > MAX_TILT_DEG {
        let (message, help) = match source {
            MountingSource::File(_) => (
                format!("tilt {v} deg is beyond +-45 deg"),
                "the model view assumes a nearly level camera (the thesis used 1.83 deg down); tilt is in degrees, positive down",
            ),
            MountingSource::Urdf => (
                format!("tilt {v:.2} deg (from the URDF) is beyond +-45 deg"),
                "the model view assumes a nearly level camera; check the joint pitches (positive looks down)",
            ),
        };
        out.push(
            Issue::error("camera::tilt", message)
                .at(source.path("tilt_down_deg"), "too steep")
                .help(help),
        );
    }
}

fn mounting_roll(mo: &Mounting, source: MountingSource, out: &mut Vec<Issue>) {
    let v = mo.roll_deg;
    if !source.finite("roll_deg", v, out) {
        return;
    }
    if v.abs() > MAX_ROLL_DEG {
        let (message, label, help) = match source {
            MountingSource::File(_) => (
                format!("roll {v} deg is beyond +-{MAX_ROLL_DEG} deg"),
                "too large",
                "the model view assumes a nearly upright camera; roll is in degrees about the forward axis, positive lifts the left side (REP 103)",
            ),
            MountingSource::Urdf => (
                format!("roll {v:.2} deg (from the URDF) is beyond +-{MAX_ROLL_DEG} deg"),
                "roll too large",
                "the model view and the range along the robot's forward axis assume a camera looking roughly forward and upright; check the joint rolls",
            ),
        };
        out.push(
            Issue::error("camera::roll", message)
                .at(source.path("roll_deg"), label)
                .help(help),
        );
    } else if v.abs() > ROLL_WARN_DEG {
        out.push(
            Issue::warning("camera::roll", format!("roll {v:.2} deg tilts vertical edges in the image by as much"))
                .at(source.path("roll_deg"), "rolled")
                .help("image lines are vertical or horizontal within the thresholds' tolerances (4 and 3.5 deg for Yamabico); a larger roll leaves them diagonal, so widen the tolerances or level the camera"),
        );
    }
}

fn mounting_yaw(mo: &Mounting, source: MountingSource, out: &mut Vec<Issue>) {
    let v = mo.yaw_deg;
    if source.finite("yaw_deg", v, out) && v.abs() > MAX_YAW_DEG {
        let (message, label, help) = match source {
            MountingSource::File(_) => (
                format!("yaw {v} deg is beyond +-{MAX_YAW_DEG} deg"),
                "too large",
                "range is measured along the robot's forward axis, so the camera must look roughly forward; yaw is in degrees, positive looks left (REP 103)",
            ),
            MountingSource::Urdf => (
                format!("yaw {v:.2} deg (from the URDF) is beyond +-{MAX_YAW_DEG} deg"),
                "yaw too large",
                "the model view and the range along the robot's forward axis assume a camera looking roughly forward and upright; check the joint yaws",
            ),
        };
        out.push(
            Issue::error("camera::yaw", message)
                .at(source.path("yaw_deg"), label)
                .help(help),
        );
    }
}

/// The offsets must be finite and within a robot's reach of its centre,
/// [`MAX_HEIGHT_M`] (only a written mounting is checked).
fn mounting_offsets(mo: &Mounting, source: MountingSource, out: &mut Vec<Issue>) {
    for (field, v) in [("forward", mo.forward), ("lateral", mo.lateral)] {
        if source.finite(field, v, out) && (v * source.metres()).abs() > MAX_HEIGHT_M {
            out.push(
                Issue::error(
                    "camera::offset",
                    format!("a {field} offset of {} is {:.3e} m from the robot's centre", shown(v), v * source.metres()),
                )
                .at(source.path(field), "too far")
                .help(format!("the camera sits on the robot: offsets up to {MAX_HEIGHT_M} m; is the unit right?")),
            );
        }
    }
}

/// Deepest element nesting accepted in a URDF file.
pub(crate) const MAX_URDF_DEPTH: usize = 64;

/// The line where XML elements first nest deeper than `max`, if they do.
/// A tag scan, not a parser: comments, processing instructions,
/// declarations and CDATA are skipped, `</x>` closes, `<x/>` opens nothing.
fn xml_too_deep(text: &str, max: usize) -> Option<usize> {
    let b = text.as_bytes();
    let (mut i, mut depth) = (0usize, 0usize);
    let line = |at: usize| text[..at].matches('\n').count() + 1;
    while let Some(k) = b[i..].iter().position(|&c| c == b'<') {
        let at = i + k;
        let rest = &text[at..];
        let skip_to = |end: &str| rest.find(end).map_or(b.len(), |e| at + e + end.len());
        i = if rest.starts_with("<!--") {
            skip_to("-->")
        } else if rest.starts_with("<![CDATA[") {
            skip_to("]]>")
        } else if rest.starts_with("<?") || rest.starts_with("<!") {
            skip_to(">")
        } else {
            let end = skip_to(">");
            let tag = &text[at..end];
            if tag.starts_with("</") {
                depth = depth.saturating_sub(1);
            } else if !tag.ends_with("/>") {
                depth += 1;
                if depth > max {
                    return Some(line(at));
                }
            }
            end
        };
        if i >= b.len() {
            break;
        }
    }
    None
}

/// The camera link's pose in `base_link`, composed along the joint chain.
fn mounting_from_urdf(path: &Path, link: &str) -> Result<Mounting, Issue> {
    let shown = path.display().to_string();
    let unreadable = |e: String| {
        Issue::error("camera::urdf", format!("cannot read URDF {shown}: {e}"))
            .at("urdf.file", "this file")
            .help("check that the file exists and is valid URDF XML")
    };
    let bytes = crate::input::read_limited(path, crate::config::MAX_FILE_BYTES)
        .map_err(|e| unreadable(e.to_string()))?;
    let text = String::from_utf8(bytes).map_err(|_| unreadable("not UTF-8 text".into()))?;
    // The XML parser recurses per element: bound the nesting first (a URDF
    // is a flat list of links and joints, a few levels deep).
    if let Some(line) = xml_too_deep(&text, MAX_URDF_DEPTH) {
        return Err(unreadable(format!(
            "elements nest more than {MAX_URDF_DEPTH} deep (line {line})"
        )));
    }
    let robot = urdf_rs::read_from_string(&text).map_err(|e| unreadable(e.to_string()))?;
    if !robot.links.iter().any(|l| l.name == link) {
        let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        return Err(Issue::error(
            "camera::urdf_link",
            format!("URDF {shown} has no link `{link}`"),
        )
        .at("urdf.link", "missing link")
        .help(crate::config::suggest(link, &names, "link")));
    }
    let mut iso = nalgebra::Isometry3::identity();
    let mut cur = link.to_string();
    let mut guard = 0;
    while cur != "base_link" {
        let Some(j) = robot.joints.iter().find(|j| j.child.link == cur) else {
            return Err(Issue::error(
                "camera::urdf_chain",
                format!(
                    "URDF {shown}: no joint chain from `base_link` to `{link}` (stuck at `{cur}`)"
                ),
            )
            .at("urdf.link", "not connected to base_link")
            .help("the camera link must descend from `base_link`"));
        };
        let [x, y, z] = *j.origin.xyz;
        let [r, p, yw] = *j.origin.rpy;
        // `nan` and `inf` parse as numbers; a joint made of them is no mounting.
        if ![x, y, z, r, p, yw].iter().all(|v| v.is_finite()) {
            return Err(Issue::error(
                "camera::non_finite",
                format!(
                    "URDF {shown}: joint `{}` has a non-finite origin (xyz {x} {y} {z}, rpy {r} {p} {yw})",
                    j.name
                ),
            )
            .at("urdf.link", "not finite")
            .help("give the joint's origin as finite numbers (metres and radians)"));
        }
        let joint = nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(x, y, z),
            nalgebra::UnitQuaternion::from_euler_angles(r, p, yw),
        );
        iso = joint * iso;
        cur = j.parent.link.clone();
        guard += 1;
        if guard > robot.joints.len() {
            return Err(Issue::error(
                "camera::urdf_chain",
                format!("URDF {shown}: the joints form a loop"),
            )
            .at("urdf.link", ""));
        }
    }
    // nalgebra's Euler angles are URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
    let (roll, pitch, yaw) = iso.rotation.euler_angles();
    let t = iso.translation.vector;
    Ok(Mounting {
        height: t.z,
        tilt_down_deg: pitch.to_degrees(),
        forward: t.x,
        lateral: t.y,
        roll_deg: roll.to_degrees(),
        yaw_deg: yaw.to_degrees(),
    })
}

/// Path of a URDF relative to its camera file.
pub fn urdf_path(camera_file: &Path, u: &UrdfMounting) -> PathBuf {
    camera_file.parent().unwrap_or(Path::new(".")).join(&u.file)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The thesis's camera: 646 x 486, f from a 30 deg horizontal view, 34 in high, 1.83 deg down.
    pub fn yamabico() -> Camera {
        let f = 323.0 / 15f64.to_radians().tan();
        Camera {
            name: "yamabico".into(),
            width: 646,
            height: 486,
            fx: f,
            fy: f,
            cx: 323.0,
            cy: 243.0,
            distortion: None,
            height_m: 34.0 * 0.0254,
            tilt_down: 1.83f64.to_radians(),
            roll: 0.0,
            yaw: 0.0,
            forward_m: 0.0,
            lateral_m: 0.0,
            near_m: 0.03,
            far_m: 127.0,
        }
    }

    #[test]
    fn thesis_base_rows_give_thesis_ranges() {
        // Thesis V.B.2: base rows (from the bottom) 28.2, 57.0, 156.7, 164.5 px
        // were boxes at 4.0, 4.5, 8.0, 8.5 m.
        let c = yamabico();
        for (row, metres) in [(28.2, 4.0), (57.0, 4.5), (156.7, 8.0), (164.5, 8.5)] {
            let r = c
                .range_from_row(c.row_from_top(row, RowOrigin::Bottom))
                .unwrap();
            assert!(
                ((r - metres) / metres).abs() < 0.05,
                "row {row}: {r} m vs {metres} m"
            );
        }
    }

    #[test]
    fn rays_at_or_past_straight_down_have_no_range() {
        // A steep, wide camera: tilt 45 deg and fy = 100 px, so rows far below
        // the centre look past the vertical, where tan turns negative.
        let c = Camera {
            tilt_down: 45f64.to_radians(),
            fy: 100.0,
            ..yamabico()
        };
        let straight_down = c.cy + c.fy * (45f64.to_radians()).tan();
        assert!(c.range_from_row(straight_down - 1.0).unwrap() > 0.0);
        assert!(c.range_from_row(straight_down + 1.0).is_none());
        assert!(c.range_from_row(1e9).is_none() && c.range_from_row(f64::NAN).is_none());
    }

    #[test]
    fn a_focal_length_wider_than_any_lens_is_an_error() {
        let text = include_str!("../cameras/yamabico-jvc.ron")
            .replace("fx: 1205.4, fy: 1205.4", "fx: 1e-9, fy: 1205.4");
        let f: CameraFile = crate::config::ron_options().from_str(&text).unwrap();
        let codes: Vec<_> = validate(&f)
            .iter()
            .filter(|i| i.is_error())
            .map(|i| i.code)
            .collect();
        assert_eq!(codes, ["camera::focal_length"]);
    }

    #[test]
    fn range_and_row_are_inverse() {
        let c = yamabico();
        for r in [1.0, 4.0, 7.3, 10.0, 40.0] {
            let row = c.row_from_range(r).unwrap();
            assert!((c.range_from_row(row).unwrap() - r).abs() < 1e-9 * r);
        }
        // At and above the horizon there is no floor.
        let horizon = c.cy - c.fy * c.tilt_down.tan();
        assert!(c.range_from_row(horizon - 1.0).is_none());
    }

    #[test]
    fn optical_axis_points_forward_and_down() {
        let c = yamabico();
        let fwd = c.robot_to_optical() * Vector3::new(1.0, 0.0, 0.0);
        // forward maps to optical +z; the camera pitched down sees the level
        // forward direction above its axis: optical y (down) negative.
        assert!(fwd.z > 0.99 && fwd.y < 0.0);
        assert!((fwd.y.atan2(fwd.z) + c.tilt_down).abs() < 1e-12);
        // A floor point at range r projects to the row of the range formula.
        let r = 3.0;
        let p = c.robot_to_optical() * Vector3::new(r, 0.0, -c.height_m);
        let row = c.cy + c.fy * p.y / p.z;
        assert!((row - c.row_from_range(r).unwrap_or(f64::NAN)).abs() < 1e-9);
        let left = c.robot_to_optical() * Vector3::new(0.0, 1.0, 0.0);
        assert!((left.x + 1.0).abs() < 1e-12);
    }

    /// A lens with every coefficient in play, for the OpenCV check.
    fn lens() -> Camera {
        Camera {
            fx: 800.0,
            fy: 780.0,
            cx: 320.0,
            cy: 240.0,
            width: 640,
            height: 480,
            distortion: Some(Distortion {
                k1: -0.28,
                k2: 0.07,
                p1: 0.0012,
                p2: -0.0008,
                k3: 0.01,
            }),
            ..yamabico()
        }
    }

    #[test]
    fn distortion_follows_the_opencv_convention() {
        // Computed independently with numpy from OpenCV's documented model
        // (calib3d, "Detailed Description"): p1 goes with 2 x y in x and with
        // r^2 + 2 y^2 in y.
        //   x = (u - cx) / fx; y = (v - cy) / fy; r2 = x*x + y*y
        //   rad = 1 + k1*r2 + k2*r2**2 + k3*r2**3
        //   xd = x*rad + 2*p1*x*y + p2*(r2 + 2*x*x)
        //   yd = y*rad + p1*(r2 + 2*y*y) + 2*p2*x*y
        //   print(fx*xd + cx, fy*yd + cy)
        let c = lens();
        for ((u, v), (ud, vd)) in [
            ((600.0, 50.0), (585.972088175176, 59.6101698672299)),
            ((100.0, 400.0), (106.75310418952637, 395.1440359127872)),
            ((320.0, 240.0), (320.0, 240.0)),
            ((20.0, 20.0), (37.32704254451744, 33.015921244239394)),
        ] {
            let (x, y) = c.distort(u, v);
            assert!(
                (x - ud).abs() < 1e-9 && (y - vd).abs() < 1e-9,
                "({u}, {v}) -> ({x}, {y}), want ({ud}, {vd})"
            );
            let (bx, by) = c.undistort(ud, vd);
            assert!(
                (bx - u).abs() < 1e-6 && (by - v).abs() < 1e-6,
                "({ud}, {vd}) back to ({bx}, {by})"
            );
        }
    }

    #[test]
    fn no_distortion_is_the_identity() {
        let c = yamabico();
        for (x, y) in [(0.0, 0.0), (12.34, 456.7), (f64::NAN, 1.0), (1e300, -1e300)] {
            let (a, b) = c.distort(x, y);
            let (d, e) = c.undistort(x, y);
            assert!(a.to_bits() == x.to_bits() && b.to_bits() == y.to_bits());
            assert!(d.to_bits() == x.to_bits() && e.to_bits() == y.to_bits());
        }
    }

    #[test]
    fn undistort_survives_nan_and_huge_input() {
        let c = lens();
        for (x, y) in [
            (f64::NAN, 100.0),
            (100.0, f64::INFINITY),
            (1e300, 1e300),
            (-1e12, 3e11),
            (1e5, -1e5),
        ] {
            // Any answer, no panic; a finite input gets a finite answer.
            let (u, v) = c.undistort(x, y);
            if x.is_finite() && y.is_finite() {
                assert!(u.is_finite() && v.is_finite(), "({x}, {y}) -> ({u}, {v})");
            }
        }
    }

    proptest::proptest! {
        #[test]
        fn distort_and_undistort_round_trip_over_the_image(
            u in -20.0f64..660.0,
            v in -20.0f64..500.0,
        ) {
            // The e2e lens on the Yamabico camera, and the lens with every coefficient.
            let yam = Camera {
                distortion: Some(Distortion { k1: -0.25, k2: 0.08, p1: 0.0, p2: 0.0, k3: 0.0 }),
                ..yamabico()
            };
            for c in [yam, lens()] {
                let (x, y) = c.distort(u, v);
                let (bu, bv) = c.undistort(x, y);
                proptest::prop_assert!((bu - u).hypot(bv - v) < 1e-6, "ideal ({u}, {v}) -> ({x}, {y}) -> ({bu}, {bv})");
                // And the other way: an observed pixel, undistorted, distorts back.
                let (iu, iv) = c.undistort(u, v);
                let (ou, ov) = c.distort(iu, iv);
                proptest::prop_assert!((ou - u).hypot(ov - v) < 1e-6, "observed ({u}, {v}) -> ({iu}, {iv}) -> ({ou}, {ov})");
            }
        }
    }

    /// Rz(yaw) Ry(pitch) Rx(roll), written out: the URDF body rotation.
    fn urdf_rotation(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
        let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
        let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
        rz * ry * rx
    }

    fn oriented(roll_deg: f64, tilt_deg: f64, yaw_deg: f64) -> Camera {
        Camera {
            roll: roll_deg.to_radians(),
            tilt_down: tilt_deg.to_radians(),
            yaw: yaw_deg.to_radians(),
            forward_m: 0.12,
            lateral_m: -0.05,
            ..yamabico()
        }
    }

    #[test]
    fn robot_to_optical_is_the_urdf_rotation_seen_from_the_optical_frame() {
        // Body (x fwd, y left, z up) to optical (x right, y down, z fwd).
        let base = Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0);
        for (r, p, y) in [
            (2.0, 1.83, 0.0),
            (0.0, 1.83, 3.0),
            (-4.0, 10.0, 7.5),
            (30.0, -20.0, -40.0),
        ] {
            let c = oriented(r, p, y);
            let want = base * urdf_rotation(c.roll, c.tilt_down, c.yaw).transpose();
            let got = c.robot_to_optical();
            assert!(
                (got - want).abs().max() < 1e-12,
                "rpy ({r}, {p}, {y}): {got} vs {want}"
            );
        }
    }

    #[test]
    fn zero_roll_and_yaw_keep_the_tilt_only_rotation_bit_for_bit() {
        let c = yamabico();
        let base = Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0);
        let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), c.tilt_down);
        assert_eq!(c.robot_to_optical(), tilt.matrix() * base);
    }

    #[test]
    fn floor_point_agrees_with_the_range_formula_for_a_level_mounting() {
        let c = Camera {
            forward_m: 0.12,
            lateral_m: -0.05,
            ..yamabico()
        };
        for row in [260.0, 300.0, 400.0, 480.0] {
            let r = c.range_from_row(row).unwrap();
            let (f, l) = c.floor_point(c.cx, row).unwrap();
            assert!(
                (f - c.forward_m - r).abs() < 1e-9 * r,
                "row {row}: {f} vs {r}"
            );
            assert!((l - c.lateral_m).abs() < 1e-12);
            // Off-centre columns: the same forward distance (rows are level),
            // and the exact lateral is the thesis's similar triangles times
            // cos(tilt) + (h / r) sin(tilt), the factor they leave out.
            for col in [0.0, 100.0, 600.0] {
                let (f2, l2) = c.floor_point(col, row).unwrap();
                assert!((f2 - f).abs() < 1e-9 * r);
                let k = c.tilt_down.cos() + c.height_m / r * c.tilt_down.sin();
                let thesis = -(col - c.cx) * r / c.fx;
                assert!(
                    (l2 - c.lateral_m - thesis * k).abs() < 1e-9,
                    "col {col} row {row}"
                );
                assert!((c.lateral_at_range(col, r) - l2).abs() < 1e-9);
            }
        }
        // Above the horizon the ray never meets the floor.
        assert!(c.floor_point(c.cx, 100.0).is_none());
        assert!(c.floor_point(f64::NAN, 300.0).is_none());
    }

    #[test]
    fn rolled_and_yawed_ranges_agree_with_floor_point_and_approach_the_thesis() {
        for (r, y) in [(2.0, 0.0), (0.0, 3.0), (-1.5, -2.0)] {
            let c = oriented(r, 1.83, y);
            for row in [300.0, 380.0, 470.0] {
                let range = c.range_from_row(row).unwrap();
                let (f, _) = c.floor_point(c.cx, row).unwrap();
                assert!(
                    (f - c.forward_m - range).abs() < 1e-9,
                    "rpy ({r}, {y}) row {row}"
                );
                let back = c.row_from_range(range).unwrap();
                assert!(
                    (back - row).abs() < 1e-6,
                    "row {row} -> {range} m -> row {back}"
                );
                // lateral_at_range is the exact floor point's.
                for col in [40.0, 323.0, 610.0] {
                    let (fc, lc) = c.floor_point(col, row).unwrap();
                    let at = fc - c.forward_m;
                    let lat = c.lateral_at_range(col, at);
                    assert!(
                        (lat - lc).abs() < 1e-9,
                        "rpy ({r}, {y}) col {col} row {row}: {lat} vs {lc}"
                    );
                }
            }
        }
        // A vanishing roll and yaw give the thesis's numbers back.
        let c = oriented(1e-12, 1.83, 1e-12);
        let level = oriented(0.0, 1.83, 0.0);
        for row in [260.0, 300.0, 470.0] {
            let (a, b) = (
                c.range_from_row(row).unwrap(),
                level.range_from_row(row).unwrap(),
            );
            assert!((a - b).abs() < 1e-9 * b);
            assert!((c.lateral_at_range(100.0, a) - level.lateral_at_range(100.0, b)).abs() < 1e-9);
            assert!((c.row_from_range(b).unwrap() - row).abs() < 1e-6);
        }
    }

    /// A point of known height at a known range, projected by the ray
    /// geometry, measures back to its height: exactly, for the thesis's
    /// tilt and a steep one, wherever in the frame it is; and the thesis's
    /// 507 cm box (106 px high) is 44.9 cm tall where its similar triangles
    /// give 44.6 (the thesis printed 44).
    #[test]
    fn heights_come_from_the_rows_through_the_tilt() {
        for tilt in [1.83, 8.0, -3.0] {
            let c = oriented(0.0, tilt, 0.0);
            for (range, height) in [(2.5, 0.356), (5.07, 0.295), (9.0, 0.6)] {
                // The row where the point (range, 0, height) appears.
                let o = c.robot_to_optical() * Vector3::new(range, 0.0, height - c.height_m);
                let row = c.cy + c.fy * o.y / o.z;
                let h = c.height_at_range(row, range);
                assert!((h - height).abs() < 1e-9, "tilt {tilt}: {h} vs {height}");
                // The rolled camera's formula at its principal column agrees.
                let rolled = oriented(1e-9, tilt, 0.0);
                assert!((rolled.height_at_range(row, range) - height).abs() < 1e-6);
            }
        }
        let c = yamabico();
        let base = c.row_from_range(5.07).unwrap();
        let h = c.height_at_range(base - 106.0, 5.07) - c.height_at_range(base, 5.07);
        assert!((h - 0.449).abs() < 0.001, "{h}");
        assert!((c.size_at_range(5.07, 70.0, 106.0).1 - 0.4458).abs() < 0.001);
    }

    #[test]
    fn a_ray_through_the_principal_point_is_the_optical_axis() {
        let c = oriented(5.0, 10.0, 20.0);
        let d = c.ray(Pixel { x: c.cx, y: c.cy });
        let axis = urdf_rotation(c.roll, c.tilt_down, c.yaw) * Vector3::x();
        assert!((d - axis).norm() < 1e-12, "{d} vs {axis}");
    }

    #[test]
    fn roll_and_yaw_are_checked_where_they_are_written() {
        let text = include_str!("../cameras/yamabico-jvc.ron").replace(
            "lateral: 0.0,",
            "lateral: 0.0, roll_deg: 2.0, yaw_deg: -3.0,",
        );
        let f: CameraFile = crate::config::ron_options().from_str(&text).unwrap();
        let (cam, issues) = build(&f, Path::new("."));
        assert!(issues.iter().all(|i| !i.is_error()), "{issues:?}");
        let cam = cam.unwrap();
        assert!(
            (cam.roll - 2f64.to_radians()).abs() < 1e-15
                && (cam.yaw + 3f64.to_radians()).abs() < 1e-15
        );
        let codes = |text: &str| -> Vec<(&'static str, bool)> {
            let f: CameraFile = crate::config::ron_options().from_str(text).unwrap();
            validate(&f)
                .iter()
                .map(|i| (i.code, i.is_error()))
                .collect()
        };
        let base = include_str!("../cameras/yamabico-jvc.ron");
        let with = |r: &str, y: &str| {
            base.replace(
                "lateral: 0.0,",
                &format!("lateral: 0.0, roll_deg: {r}, yaw_deg: {y},"),
            )
        };
        assert_eq!(codes(&with("46.0", "0.0")), [("camera::roll", true)]);
        assert_eq!(codes(&with("5.0", "0.0")), [("camera::roll", false)]);
        assert_eq!(codes(&with("0.0", "-50.0")), [("camera::yaw", true)]);
        assert_eq!(codes(&with("0.0", "inf")), [("camera::non_finite", true)]);
    }

    /// The plumb direction is where a world-vertical segment projects: two
    /// points of one vertical edge through the camera's own rotation, for a
    /// tilted and rolled mount and a level one, anywhere in the frame.
    #[test]
    fn a_plumb_line_runs_along_the_projected_vertical() {
        let mut tilted = yamabico();
        tilted.tilt_down = 8f64.to_radians();
        tilted.roll = 3f64.to_radians();
        let mut level = yamabico();
        level.tilt_down = 0.0;
        for cam in [tilted, level, yamabico()] {
            let r = cam.robot_to_optical();
            let pixel = |p: Vector3<f64>| {
                let o = r * (p - Vector3::new(cam.forward_m, cam.lateral_m, cam.height_m));
                Pixel {
                    x: cam.cx + cam.fx * o.x / o.z,
                    y: cam.cy + cam.fy * o.y / o.z,
                }
            };
            for (fwd, left) in [(3.0, 1.2), (2.0, -0.9), (6.0, 0.0), (1.5, 0.4)] {
                let (a, b) = (
                    pixel(Vector3::new(fwd, left, 0.9)),
                    pixel(Vector3::new(fwd, left, 0.1)),
                );
                let (dx, dy) = (b.x - a.x, b.y - a.y);
                let n = dx.hypot(dy);
                let mid = Pixel {
                    x: 0.5 * (a.x + b.x),
                    y: 0.5 * (a.y + b.y),
                };
                let (px, py) = cam.plumb_direction_for(cam.optical_up(), mid);
                assert!(py > 0.0 && (px.hypot(py) - 1.0).abs() < 1e-12);
                // The lower point is downward along the plumb direction.
                assert!(
                    (dx * px + dy * py) / n > 1.0 - 1e-9,
                    "{a:?} {b:?} {px} {py}"
                );
            }
        }
        // A level, unrolled mount: every plumb line is an image column.
        let mut level = yamabico();
        level.tilt_down = 0.0;
        assert_eq!(
            level.plumb_direction_for(level.optical_up(), Pixel { x: 0.0, y: 0.0 }),
            (0.0, 1.0)
        );
        // 8 deg down, 640 px left of the principal point of a 762.7 px
        // lens, at its row: the lean is atan(640 sin 8 / (762.7 cos 8)).
        let mut wide = yamabico();
        wide.tilt_down = 8f64.to_radians();
        wide.fx = 762.7;
        wide.fy = 762.7;
        let (px, py) = wide.plumb_direction_for(
            wide.optical_up(),
            Pixel {
                x: wide.cx - 640.0,
                y: wide.cy,
            },
        );
        let expected = (640.0 * 8f64.to_radians().sin() / (762.7 * 8f64.to_radians().cos())).atan();
        assert!((px.atan2(py) - expected).abs() < 1e-12, "{px} {py}");
        assert!((expected.to_degrees() - 6.7).abs() < 0.1);
    }
}
