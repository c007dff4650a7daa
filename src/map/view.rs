//! What a frame could see: the floor the model shows visible, out to the
//! trusted range, on the map. A track whose front face lies wholly inside
//! a frame's view, with nothing nearer in front of it, should have been
//! seen there; one that was not, frame after frame, is gone.
//!
//! The view is the visible floor region ([`FloorRegion`]: per column, the
//! first row of floor the model leaves visible, walls and doors having hidden
//! the rest) sampled at [`COLUMNS`] columns inside the side margins that
//! matching ignores, each column's floor from the bottom row up to that row
//! (or to the trusted range, whichever is nearer), as one outline on the
//! floor of the map, to the millimetre.

use serde::{Deserialize, Serialize};

use super::sighting::round_mm;
use crate::camera::Camera;
use crate::frames::Pose2;
use crate::record::Xy;
use crate::view::floor::FloorRegion;

/// Columns the view's outline is sampled at: about one every 40 pixels
/// across a 646-pixel frame (a speed and size choice: the outline is in
/// every frame record).
pub(crate) const COLUMNS: usize = 16;

/// A frame's view on the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct View {
    /// The camera's optical centre on the floor, map frame.
    pub(crate) camera_m: [f64; 2],
    /// The visible floor within trusted range: an outline in the map frame
    /// (near edge left to right, then the far edge back).
    pub(crate) floor_m: Vec<[f64; 2]>,
}

impl View {
    /// The view of a frame seen from `pose` (map frame) whose visible floor
    /// is `region`, out to `max_range_m` from the camera, inside
    /// `margin_px` of each side. `None` where no floor is visible.
    pub(crate) fn of(
        region: &FloorRegion,
        camera: &Camera,
        pose: Pose2,
        max_range_m: f64,
        margin_px: f64,
    ) -> Option<View> {
        let w = region.width as f64;
        let h = region.height as f64;
        let (lo, hi) = (
            margin_px.clamp(0.5, w / 2.0),
            (w - margin_px).clamp(w / 2.0, w - 0.5),
        );
        let bottom = h - 0.5;
        let (s, c) = pose.theta.sin_cos();
        let to_map = |(x, y): (f64, f64)| {
            [
                round_mm(pose.x + c * x - s * y),
                round_mm(pose.y + s * x + c * y),
            ]
        };
        let mut near = Vec::with_capacity(COLUMNS + 1);
        let mut far = Vec::with_capacity(COLUMNS + 1);
        for k in 0..=COLUMNS {
            let col = lo + (hi - lo) * k as f64 / COLUMNS as f64;
            let ci = (col as usize).min(region.top.len().saturating_sub(1));
            let top = region.top.get(ci).copied().unwrap_or(h);
            let Some(n) = camera.floor_point(col, bottom) else {
                continue;
            };
            // The far edge: the floor's first visible row, or the trusted
            // range's row where that is nearer (the horizon has no floor point).
            let top = camera
                .row_from_range(max_range_m)
                .map_or(top, |r| top.max(r));
            let mut f = if top < bottom {
                camera.floor_point(col, top.max(0.0)).unwrap_or(n)
            } else {
                n
            };
            let range = f.0 - camera.forward_m;
            if range.is_nan() || range > max_range_m {
                let t = ((max_range_m + camera.forward_m - n.0) / (f.0 - n.0)).clamp(0.0, 1.0);
                f = (n.0 + t * (f.0 - n.0), n.1 + t * (f.1 - n.1));
            }
            if f.0 < n.0 {
                f = n;
            }
            near.push(to_map(n));
            far.push(to_map(f));
        }
        if near.len() < 2 {
            return None;
        }
        far.reverse();
        near.extend(far);
        let cam = to_map((camera.forward_m, camera.lateral_m));
        Some(View {
            camera_m: cam,
            floor_m: near,
        })
    }

    /// Whether `p` lies inside the outline (even-odd rule).
    pub(crate) fn contains(&self, p: Xy) -> bool {
        inside(&self.floor_m, p)
    }

    pub(crate) fn camera(&self) -> Xy {
        Xy {
            x: self.camera_m[0],
            y: self.camera_m[1],
        }
    }
}

/// Even-odd point in polygon.
pub(crate) fn inside(poly: &[[f64; 2]], p: Xy) -> bool {
    let mut inside = false;
    let n = poly.len();
    if n < 3 {
        return false;
    }
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > p.y) != (b[1] > p.y) {
            let x = a[0] + (p.y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p.x < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// The bearing interval (radians, from `from`) and nearest distance of the
/// segment `a`-`b`.
pub(crate) fn bearings(from: Xy, a: Xy, b: Xy) -> (f64, f64, f64) {
    let ba = (a.y - from.y).atan2(a.x - from.x);
    let bb = (b.y - from.y).atan2(b.x - from.x);
    // Unwrapped so that the interval is the short way round.
    let mut d = bb - ba;
    while d > std::f64::consts::PI {
        d -= std::f64::consts::TAU;
    }
    while d < -std::f64::consts::PI {
        d += std::f64::consts::TAU;
    }
    let (lo, hi) = if d >= 0.0 { (ba, ba + d) } else { (ba + d, ba) };
    let dist = (a.x - from.x)
        .hypot(a.y - from.y)
        .min((b.x - from.x).hypot(b.y - from.y));
    (lo, hi, dist)
}

/// Share of the interval `[lo, hi]` that `[lo2, hi2]` covers (both the
/// short way round, near each other: unwrapped against the first).
pub(crate) fn covered(lo: f64, hi: f64, lo2: f64, hi2: f64) -> f64 {
    let mid = 0.5 * (lo + hi);
    let mut shift = 0.0;
    let m2 = 0.5 * (lo2 + hi2);
    while m2 + shift - mid > std::f64::consts::PI {
        shift -= std::f64::consts::TAU;
    }
    while m2 + shift - mid < -std::f64::consts::PI {
        shift += std::f64::consts::TAU;
    }
    let (a, b) = ((lo2 + shift).max(lo), (hi2 + shift).min(hi));
    if hi <= lo {
        return if a <= lo && b >= hi { 1.0 } else { 0.0 };
    }
    ((b - a) / (hi - lo)).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_view_down_an_open_floor_reaches_the_trusted_range() {
        let cam = crate::camera::tests::yamabico();
        let region = FloorRegion {
            width: cam.width,
            height: cam.height,
            top: vec![cam.horizon_row(); cam.width as usize],
        };
        let v = View::of(&region, &cam, Pose2::new(1.0, 2.0, 0.0), 10.0, 20.0).unwrap();
        assert_eq!(v.floor_m.len(), 2 * (COLUMNS + 1));
        let far_x = v.floor_m.iter().map(|p| p[0]).fold(f64::MIN, f64::max);
        assert!(
            (far_x - (1.0 + cam.forward_m + 10.0)).abs() < 0.01,
            "{far_x}"
        );
        assert!(v.contains(Xy { x: 6.0, y: 2.0 }));
        assert!(!v.contains(Xy { x: 12.5, y: 2.0 }));
        // Beside the view, a few metres out: outside the camera's field.
        assert!(!v.contains(Xy { x: 3.0, y: 4.0 }));
    }

    #[test]
    fn bearings_and_cover() {
        let o = Xy { x: 0.0, y: 0.0 };
        let (lo, hi, d) = bearings(o, Xy { x: 5.0, y: 1.0 }, Xy { x: 5.0, y: -1.0 });
        assert!(lo < 0.0 && hi > 0.0 && (d - 26f64.sqrt()).abs() < 1e-12);
        assert!((covered(lo, hi, lo, 0.0) - 0.5).abs() < 1e-12);
        assert_eq!(covered(lo, hi, 1.0, 2.0), 0.0);
    }
}
