//! The pinhole camera placed in the world, and exact 3-D clipping.
//!
//! Points are moved into the camera's optical frame (x right, y down, z
//! forward, metres). The view volume is six planes there, all linear in the
//! point: near `z >= near`, far `z <= far`, and the four planes through the
//! optical centre and the image borders (`u >= 0` is `fx x + cx z >= 0`, and
//! so on). A segment is clipped against them by its parameter `t`, which never
//! divides by a depth, so segments crossing the camera plane (z = 0) are
//! handled exactly; only points already inside (z >= near > 0) are projected.

use nalgebra::{Matrix3, Point3, Vector3};

use crate::camera::Camera;
use crate::frames::Pose2;

/// A camera placed at a robot pose, in the world's vision frame.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraView {
    /// Optical centre in the vision frame, metres.
    pub centre: Point3<f64>,
    /// Rotation from vision-frame vectors to optical-frame vectors.
    pub world_to_optical: Matrix3<f64>,
    pub(crate) fx: f64,
    pub(crate) fy: f64,
    pub(crate) cx: f64,
    pub(crate) cy: f64,
    pub(crate) width: f64,
    pub(crate) height: f64,
    /// The window of the ideal pinhole image the view volume spans,
    /// `[left, top, right, bottom]` in pixels: the image `[0, width] x
    /// [0, height]`, or with [`CameraView::through_lens`] all a distorting
    /// lens brings into the frame.
    pub(crate) bounds: [f64; 4],
    pub(crate) near: f64,
    pub(crate) far: f64,
}

/// A linear half-space `n . p + d >= 0` in optical coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HalfSpace {
    pub(crate) n: Vector3<f64>,
    pub(crate) d: f64,
}

impl HalfSpace {
    pub(crate) fn eval(&self, p: &Vector3<f64>) -> f64 {
        self.n.dot(p) + self.d
    }
}

impl CameraView {
    /// The camera mounted on a robot whose pose `body` is given in the vision
    /// frame's own axes (metres, heading radians from the vision +x axis).
    /// The world's floor is z = 0.
    pub fn new(camera: &Camera, body: Pose2) -> CameraView {
        let (s, c) = body.theta.sin_cos();
        let centre = Point3::new(
            body.x + c * camera.forward_m - s * camera.lateral_m,
            body.y + s * camera.forward_m + c * camera.lateral_m,
            camera.height_m,
        );
        // vision -> robot body axes is a rotation by -theta about z.
        let world_to_body = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
        CameraView {
            centre,
            world_to_optical: camera.robot_to_optical() * world_to_body,
            fx: camera.fx,
            fy: camera.fy,
            cx: camera.cx,
            cy: camera.cy,
            width: camera.width as f64,
            height: camera.height as f64,
            bounds: [0.0, 0.0, camera.width as f64, camera.height as f64],
            near: camera.near_m,
            far: camera.far_m,
        }
    }

    /// [`CameraView::new`] whose view volume holds everything the camera's
    /// lens sees ([`Camera::ideal_bounds`]): with barrel distortion the
    /// frame shows more than the ideal image, toward its corners most.
    pub(crate) fn through_lens(camera: &Camera, body: Pose2) -> CameraView {
        CameraView {
            bounds: camera.ideal_bounds(),
            ..CameraView::new(camera, body)
        }
    }

    /// A vision-frame point in optical coordinates.
    pub fn to_optical(&self, p: &Point3<f64>) -> Vector3<f64> {
        self.world_to_optical * (p - self.centre)
    }

    /// Pixel of an optical-frame point with `z > 0`.
    pub(crate) fn project(&self, p: &Vector3<f64>) -> (f64, f64) {
        (self.cx + self.fx * p.x / p.z, self.cy + self.fy * p.y / p.z)
    }

    /// The view volume's six half-spaces (optical frame).
    pub(crate) fn frustum(&self) -> [HalfSpace; 6] {
        let [left, top, right, bottom] = self.bounds;
        let h = |x: f64, y: f64, z: f64, d: f64| HalfSpace {
            n: Vector3::new(x, y, z),
            d,
        };
        [
            h(0.0, 0.0, 1.0, -self.near),
            h(0.0, 0.0, -1.0, self.far),
            h(self.fx, 0.0, self.cx - left, 0.0),
            h(-self.fx, 0.0, right - self.cx, 0.0),
            h(0.0, self.fy, self.cy - top, 0.0),
            h(0.0, -self.fy, bottom - self.cy, 0.0),
        ]
    }
}

/// Clip the segment `a + t (b - a)`, `t` in `[t0, t1]`, to the half-space:
/// the narrowed range, or `None` if nothing is left.
pub(crate) fn clip_range(
    h: &HalfSpace,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    t0: f64,
    t1: f64,
) -> Option<(f64, f64)> {
    let fa = h.eval(a);
    let fb = h.eval(b);
    // f(t) = fa + t (fb - fa), linear: keep where f >= 0.
    let df = fb - fa;
    let (mut lo, mut hi) = (t0, t1);
    if df == 0.0 {
        return (fa >= 0.0).then_some((lo, hi));
    }
    let root = -fa / df;
    if df > 0.0 {
        lo = lo.max(root);
    } else {
        hi = hi.min(root);
    }
    (lo < hi).then_some((lo, hi))
}

/// Clip a segment to the whole view volume.
pub(crate) fn clip_to_frustum(
    planes: &[HalfSpace],
    a: &Vector3<f64>,
    b: &Vector3<f64>,
) -> Option<(f64, f64)> {
    let mut r = (0.0, 1.0);
    for h in planes {
        r = clip_range(h, a, b, r.0, r.1)?;
    }
    Some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_through_the_camera_plane_clips_at_near() {
        let h = HalfSpace {
            n: Vector3::new(0.0, 0.0, 1.0),
            d: -0.5,
        };
        let a = Vector3::new(0.0, 0.0, -2.0);
        let b = Vector3::new(0.0, 0.0, 2.0);
        let (t0, t1) = clip_range(&h, &a, &b, 0.0, 1.0).unwrap_or((9.0, 9.0));
        assert!((t0 - 0.625).abs() < 1e-12 && t1 == 1.0);
        assert!(clip_range(&h, &a, &Vector3::new(1.0, 0.0, -1.0), 0.0, 1.0).is_none());
    }
}
