//! The camera: intrinsics, mounting on the robot, and the thesis's range and
//! size formulas (chapter V.B-C).
//!
//! A camera file (`cameras/*.ron`) is read into [`CameraFile`], checked by
//! [`validate`], and built into [`Camera`], which is in SI units. Pixel
//! coordinates have their origin at the top-left, x right, y down; the thesis
//! measures rows from the bottom of the image, and [`RowOrigin`] converts at
//! the boundary.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::config::{Diagnostic, Document, Issue, LoadError, Severity};
use crate::units::Units;

/// A camera file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Camera", deny_unknown_fields)]
pub struct CameraFile {
    pub name: String,
    /// Unit of the mounting offsets and clip distances.
    pub units: Units,
    pub image: ImageSize,
    pub focal_length_px: FocalLength,
    pub principal_point_px: PixelPoint,
    /// Lens distortion; `None` for a pinhole (Yamabico's camera).
    #[serde(default)]
    pub distortion: Option<Distortion>,
    /// Mounting on the robot; may be left out when `urdf` gives it.
    #[serde(default)]
    pub mounting: Option<Mounting>,
    /// Read the mounting from a URDF instead (joint chain from `base_link`).
    #[serde(default)]
    pub urdf: Option<UrdfMounting>,
    pub clip: Clip,
    /// The optics behind the focal length, for the record (checked for consistency).
    #[serde(default)]
    pub optics: Option<Optics>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSize {
    pub width: u32,
    pub height: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FocalLength {
    pub fx: f64,
    pub fy: f64,
}

/// A point in pixels, top-left origin, x right, y down.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PixelPoint {
    pub x: f64,
    pub y: f64,
}

/// Brown-Conrady distortion coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Distortion {
    pub k1: f64,
    pub k2: f64,
    #[serde(default)]
    pub p1: f64,
    #[serde(default)]
    pub p2: f64,
    #[serde(default)]
    pub k3: f64,
}

/// Where the camera sits on the robot (robot frame: x forward, y left, z up).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mounting {
    /// Height of the optical centre above the floor.
    pub height: f64,
    /// Downward tilt of the optical axis, degrees: positive looks down
    /// (a positive pitch in REP 103).
    pub tilt_down_deg: f64,
    /// Offset forward of the robot origin.
    #[serde(default)]
    pub forward: f64,
    /// Offset to the left of the robot origin.
    #[serde(default)]
    pub lateral: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UrdfMounting {
    /// URDF file, relative to the camera file.
    pub file: String,
    /// The camera's link (x forward, as a body link, not an optical frame).
    pub link: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clip {
    pub near: f64,
    pub far: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Optics {
    pub lens_focal_length_cm: f64,
    pub ccd_size_cm: f64,
    pub horizontal_view_deg: f64,
}

/// A checked camera in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub distortion: Option<Distortion>,
    /// Optical centre height above the floor, metres.
    pub height_m: f64,
    /// Downward tilt, radians (positive looks down).
    pub tilt_down: f64,
    pub forward_m: f64,
    pub lateral_m: f64,
    pub near_m: f64,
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
        let doc = Document::read(path)?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let file: CameraFile = doc.parse().map_err(|i| LoadError::Invalid {
            file: doc.file.clone(),
            diagnostics: doc.locate(vec![i]),
        })?;
        let (cam, issues) = build(&file, &base);
        let mut diags = doc.locate(issues);
        diags.sort_by_key(|d| d.severity);
        match cam {
            Some(c) if !diags.iter().any(|d| d.severity == Severity::Error) => Ok((c, diags)),
            _ => Err(LoadError::Invalid {
                file: doc.file.clone(),
                diagnostics: diags,
            }),
        }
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
    pub fn range_from_row(&self, row_top: f64) -> Option<f64> {
        let rho = row_top - self.cy;
        let beta = self.tilt_down + (rho / self.fy).atan();
        let r = self.height_m / beta.tan();
        (beta > 0.0 && beta < std::f64::consts::FRAC_PI_2 && r.is_finite() && r > 0.0).then_some(r)
    }

    /// The camera's horizon row (top origin): where a level ray through the
    /// optical centre appears, the limit of the floor at infinite range.
    pub fn horizon_row(&self) -> f64 {
        self.cy - self.fy * self.tilt_down.tan()
    }

    /// The image row (top origin) at which the floor at `range_m` appears.
    pub fn row_from_range(&self, range_m: f64) -> Option<f64> {
        if !(range_m > 0.0 && range_m.is_finite()) {
            return None;
        }
        let beta = (self.height_m / range_m).atan();
        Some(self.cy + self.fy * (beta - self.tilt_down).tan())
    }

    /// Size of an object `(width_px, height_px)` at `range_m`, by the thesis's
    /// similar triangles: `size = pixels * range / f`.
    pub fn size_at_range(&self, range_m: f64, width_px: f64, height_px: f64) -> (f64, f64) {
        (width_px * range_m / self.fx, height_px * range_m / self.fy)
    }

    /// Lateral offset (left positive, metres) of image column `col` at `range_m`.
    pub fn lateral_at_range(&self, col: f64, range_m: f64) -> f64 {
        // Columns right of the principal point are to the robot's right (negative y).
        self.lateral_m - (col - self.cx) * range_m / self.fx
    }

    /// Rotation from robot axes (x fwd, y left, z up) to camera optical axes
    /// (x right, y down, z forward), including the tilt.
    pub fn robot_to_optical(&self) -> Matrix3<f64> {
        // optical z = forward, x = -left, y = -up, then tilt down about optical x.
        // Looking down, the robot's level forward direction lies *above* the
        // optical axis (optical y < 0): with `row_from_range` the horizon is at
        // cy - fy tan(tilt). That is a rotation by +tilt about optical x.
        let base = Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0);
        let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), self.tilt_down);
        tilt.matrix() * base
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
                // The same limits as a written `mounting`, pointed at the link they came from.
                if mo.tilt_down_deg.abs() > 45.0 {
                    out.push(
                        Issue::error("camera::tilt", format!("tilt {:.2} deg (from the URDF) is beyond +-45 deg", mo.tilt_down_deg))
                            .at("urdf.link", "too steep")
                            .help("the model view assumes a nearly level camera; check the joint pitches (positive looks down)"),
                    );
                }
                if mo.height <= 0.0 {
                    out.push(
                        Issue::error("camera::height", format!("the URDF puts the camera {:.4} m high, not above the floor", mo.height))
                            .at("urdf.link", "not above the floor")
                            .help("range from the base row needs the camera above the floor; check the joint origins"),
                    );
                }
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
        forward_m: mo.forward,
        lateral_m: mo.lateral,
        near_m: f.clip.near * m,
        far_m: f.clip.far * m,
    };
    (Some(cam), out)
}

/// Widest field of view we accept across either image axis, degrees: a
/// pinhole camera wider than this is a typo in the focal length.
const MAX_FIELD_OF_VIEW_DEG: f64 = 170.0;
/// Largest image side we accept.
const MAX_IMAGE_SIDE: u32 = 16_384;
/// Largest frame we accept, pixels: the view and the renderer hold a few
/// buffers of this size (64 Mpx, 100 times a Yamabico frame).
const MAX_IMAGE_PIXELS: u64 = 64 << 20;

/// Check a camera file's values.
pub fn validate(f: &CameraFile) -> Vec<Issue> {
    let mut out = Vec::new();
    let finite = |path: &str, v: f64, out: &mut Vec<Issue>| -> bool {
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
    };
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
    for (p, v) in [
        ("focal_length_px.fx", f.focal_length_px.fx),
        ("focal_length_px.fy", f.focal_length_px.fy),
    ] {
        if finite(p, v, &mut out) && v <= 0.0 {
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
    for (p, fl, side) in [
        ("focal_length_px.fx", f.focal_length_px.fx, f.image.width),
        ("focal_length_px.fy", f.focal_length_px.fy, f.image.height),
    ] {
        let fov = 2.0 * (side as f64 / 2.0 / fl).atan().to_degrees();
        if fl > 0.0 && fl.is_finite() && side > 0 && fov > MAX_FIELD_OF_VIEW_DEG {
            out.push(
                Issue::error("camera::focal_length", format!("focal length {fl} px over {side} px is a {fov:.1} deg field of view"))
                    .at(p, "far too short")
                    .help(format!("a pinhole view wider than {MAX_FIELD_OF_VIEW_DEG} deg is surely a typo; the focal length is in pixels")),
            );
        }
    }
    let (px, py) = (f.principal_point_px.x, f.principal_point_px.y);
    if finite("principal_point_px.x", px, &mut out)
        && finite("principal_point_px.y", py, &mut out)
        && (px < 0.0 || py < 0.0 || px > f.image.width as f64 || py > f.image.height as f64)
    {
        out.push(
            Issue::error("camera::principal_point", format!("principal point ({px}, {py}) lies outside the {} x {} image", f.image.width, f.image.height))
                .at("principal_point_px", "outside the image")
                .help("pixel coordinates start at the top-left corner; the centre of the image is (width / 2, height / 2)"),
        );
    }
    if let Some(mo) = &f.mounting {
        if finite("mounting.tilt_down_deg", mo.tilt_down_deg, &mut out)
            && mo.tilt_down_deg.abs() > 45.0
        {
            out.push(
                Issue::error("camera::tilt", format!("tilt {} deg is beyond +-45 deg", mo.tilt_down_deg))
                    .at("mounting.tilt_down_deg", "too steep")
                    .help("the model view assumes a nearly level camera (the thesis used 1.83 deg down); tilt is in degrees, positive down"),
            );
        }
        if finite("mounting.height", mo.height, &mut out) && mo.height <= 0.0 {
            out.push(
                Issue::error(
                    "camera::height",
                    format!("mounting height {} is not above the floor", mo.height),
                )
                .at("mounting.height", "not positive")
                .help("range from the base row needs the camera above the floor"),
            );
        }
        finite("mounting.forward", mo.forward, &mut out);
        finite("mounting.lateral", mo.lateral, &mut out);
    }
    let (n, fa) = (f.clip.near, f.clip.far);
    if finite("clip.near", n, &mut out) && finite("clip.far", fa, &mut out) {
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
        }
    }
    if let Some(o) = &f.optics {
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
    out
}

/// The camera link's pose in `base_link`, composed along the joint chain.
fn mounting_from_urdf(path: &Path, link: &str) -> Result<Mounting, Issue> {
    let shown = path.display().to_string();
    let robot = urdf_rs::read_file(path).map_err(|e| {
        Issue::error("camera::urdf", format!("cannot read URDF {shown}: {e}"))
            .at("urdf.file", "this file")
            .help("check that the file exists and is valid URDF XML")
    })?;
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
    let (_, pitch, _) = iso.rotation.euler_angles();
    let t = iso.translation.vector;
    Ok(Mounting {
        height: t.z,
        tilt_down_deg: pitch.to_degrees(),
        forward: t.x,
        lateral: t.y,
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
}
