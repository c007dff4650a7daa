//! The visible floor region: for each image column, the rows where the
//! camera's ray meets the world's floor before anything else.
//!
//! The thesis filtered image lines by one "horizon" row, the lowest model
//! line crossing the centre of the image. That row is wrong as soon as the
//! robot is off the centre line or turned (the side walls' baseboards cross
//! the centre window), and wrong for every column but the centre anyway.
//! The model knows better: an obstacle resting on the floor has its base on
//! *visible* floor, and the visible floor's upper boundary in each column is
//! the nearest model edge lying on the floor (the foot of a wall, a door, a
//! fixed object) that crosses that column. Nearest is lowest in the image:
//! hidden-line removal has already dropped floor edges behind walls, so edges
//! still higher up in the same column are floor seen farther away (through a
//! doorway), not a nearer boundary.

use serde::Serialize;

use super::{ModelLine, ModelView};
use crate::camera::Camera;
use crate::frames::Pose2;
use crate::world::World;

/// A model edge lies on the floor when both its ends are this close to it,
/// metres: a tolerance for rounding (world files put floor edges at exactly
/// zero height), not a detection threshold.
const ON_FLOOR_M: f64 = 1e-3;

/// Per column, the first row (top origin) of visible floor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FloorRegion {
    pub(crate) width: u32,
    pub(crate) height: u32,
    /// `top[c]`: visible floor spans rows `top[c] .. height` in column `c`
    /// (pixel centres at `c + 0.5`); `height` where no floor is visible.
    pub(crate) top: Vec<f64>,
}

impl FloorRegion {
    /// The floor region of a model view. `floor_below(col)` says whether the
    /// floor is visible at the bottom of column `col` when no floor edge
    /// crosses it or any column beyond it on one side (the foot of a wall has
    /// left the image: either the column sees floor up to the camera's
    /// horizon row `horizon_row`, or none).
    pub(crate) fn from_view(
        view: &ModelView,
        horizon_row: f64,
        mut floor_below: impl FnMut(f64) -> bool,
    ) -> FloorRegion {
        let (w, h) = (view.width as usize, view.height as f64);
        let mut top = vec![f64::NAN; w];
        for l in view.horizontal.iter().chain(&view.vertical) {
            if !on_floor(l) {
                continue;
            }
            cover(&mut top, l);
        }
        // Columns no floor edge crosses. Between columns that have one (a
        // doorway: the model's floor runs on into the room, with no edge at
        // the threshold), the wall's foot is carried across the gap: what
        // stands in a doorway (a door the model has open) is not on the
        // hall's floor. At the image's sides (the foot of a wall has left the
        // image), the floor is seen to the horizon or not at all.
        let known: Vec<usize> = (0..w).filter(|&c| !top[c].is_nan()).collect();
        // `known[next]`: the first column with an edge beyond `c` (one sweep,
        // not a search per column).
        let mut next = 0;
        for c in 0..w {
            while known.get(next).is_some_and(|&k| k <= c) {
                next += 1;
            }
            if !top[c].is_nan() {
                continue;
            }
            let before = next.checked_sub(1).map(|i| known[i]);
            let after = known.get(next).copied();
            top[c] = match (before, after) {
                (Some(a), Some(b)) => {
                    let f = (c - a) as f64 / (b - a) as f64;
                    top[a] + (top[b] - top[a]) * f
                }
                // Beyond where the foot of a wall leaves the image through its
                // bottom edge lies that wall: no floor (the floor point seen
                // there may be in a room behind it, on the world's floor but
                // hidden). (Within a row of the bottom: pixel rounding.)
                (Some(k), None) | (None, Some(k)) if top[k] >= h - 1.0 => h,
                _ if floor_below(c as f64 + 0.5) => horizon_row.clamp(0.0, h),
                _ => h,
            };
        }
        for t in top.iter_mut() {
            *t = t.clamp(0.0, h);
        }
        FloorRegion {
            width: view.width,
            height: view.height,
            top,
        }
    }

    /// The floor region of the model view `view` of `world` seen by `camera`
    /// from `body` (the robot's pose in the vision frame's own axes, metres).
    pub fn of_view(view: &ModelView, world: &World, camera: &Camera, body: Pose2) -> FloorRegion {
        let bottom = camera.height as f64 - 0.5;
        FloorRegion::from_view(view, camera.horizon_row(), |col| {
            // Where no floor edge bounds a column, look at the floor point seen
            // at its bottom pixel: on the world's floor, or behind a wall.
            let Some((forward, left)) = camera.floor_point(col, bottom) else {
                return false;
            };
            let p = body.compose(&Pose2::new(forward, left, 0.0));
            world.on_floor(p.x, p.y)
        })
    }

    /// Shade the visible floor (light blue) under what `img` already shows.
    pub fn shade(&self, img: &mut image::RgbImage) {
        let (w, h) = (img.width().min(self.width), img.height().min(self.height));
        for x in 0..w {
            let top = self.top[x as usize];
            for y in 0..h {
                if (y as f64 + 0.5) >= top {
                    let p = img.get_pixel_mut(x, y);
                    // Display only: a quarter of light blue over the frame.
                    for (c, tint) in p.0.iter_mut().zip([150u16, 200, 255]) {
                        *c = ((*c as u16 * 3 + tint) / 4) as u8;
                    }
                }
            }
        }
    }

    /// The first floor row of the column holding `x` (clamped to the image).
    pub(crate) fn top_at(&self, x: f64) -> f64 {
        if self.top.is_empty() {
            return self.height as f64;
        }
        let c = if x.is_nan() {
            0
        } else {
            (x.floor().max(0.0) as usize).min(self.top.len() - 1)
        };
        self.top[c]
    }

    /// Is `(x, y)` on visible floor, with `tol` pixels of slack upward?
    pub(crate) fn contains(&self, x: f64, y: f64, tol: f64) -> bool {
        y >= self.top_at(x) - tol
    }
}

fn on_floor(l: &ModelLine) -> bool {
    l.p1_robot.z.abs() < ON_FLOOR_M && l.p2_robot.z.abs() < ON_FLOOR_M
}

/// Lower `top` to the line's row in every column whose centre it spans.
fn cover(top: &mut [f64], l: &ModelLine) {
    let (a, b) = if l.p1.x <= l.p2.x {
        (l.p1, l.p2)
    } else {
        (l.p2, l.p1)
    };
    let dx = b.x - a.x;
    if !(dx.is_finite() && a.y.is_finite() && b.y.is_finite()) || dx <= 1e-9 {
        return;
    }
    // Columns whose centre c + 0.5 lies in [a.x, b.x].
    let c0 = (a.x - 0.5).ceil().max(0.0) as usize;
    let c1 = ((b.x - 0.5).floor().min(top.len() as f64 - 1.0)).max(-1.0);
    if c1 < 0.0 {
        return;
    }
    for (c, t) in top.iter_mut().enumerate().take(c1 as usize + 1).skip(c0) {
        let x = c as f64 + 0.5;
        let y = a.y + (b.y - a.y) * (x - a.x) / dx;
        // The nearest floor edge is the lowest in the image.
        if t.is_nan() || y > *t {
            *t = y;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::{EdgeKind, LineSource, Pixel};
    use nalgebra::Point3;

    fn floor_line(x1: f64, y1: f64, x2: f64, y2: f64, z: f64) -> ModelLine {
        ModelLine {
            p1: Pixel { x: x1, y: y1 },
            p2: Pixel { x: x2, y: y2 },
            vertical: false,
            length_px: (x2 - x1).hypot(y2 - y1),
            source: LineSource {
                instance: "hall".into(),
                class: "hall".into(),
                polygon: "floor".into(),
                vertex: 0,
                kind: EdgeKind::Horizontal,
            },
            p1_robot: Point3::new(5.0, 1.0, z),
            p2_robot: Point3::new(5.0, -1.0, z),
        }
    }

    fn view(lines: Vec<ModelLine>) -> ModelView {
        ModelView {
            width: 100,
            height: 80,
            vertical: vec![],
            horizontal: lines,
            horizon_row: 30.0,
            horizon_from_model: true,
        }
    }

    #[test]
    fn nearest_floor_edge_bounds_each_column() {
        // The end wall's foot at row 30 across the image; a nearer wall's foot
        // descending from (0, 70) to (40, 30) on the left; a ceiling edge (z = 2.4)
        // at row 10 that must not count; a farther floor edge through a doorway at row 20.
        let v = view(vec![
            floor_line(0.0, 30.0, 100.0, 30.0, 0.0),
            floor_line(0.0, 70.0, 40.0, 30.0, 0.0),
            floor_line(0.0, 10.0, 100.0, 10.0, 2.4),
            floor_line(60.0, 20.0, 80.0, 20.0, 0.0),
        ]);
        let f = FloorRegion::from_view(&v, 25.0, |_| true);
        // Column 10 (centre 10.5): the near wall's foot at 70 - 10.5 = 59.5.
        assert!((f.top_at(10.2) - 59.5).abs() < 1e-9, "{}", f.top_at(10.2));
        assert!((f.top_at(50.0) - 30.0).abs() < 1e-9);
        // The doorway edge is farther (higher): the end wall's foot still bounds.
        assert!((f.top_at(70.0) - 30.0).abs() < 1e-9);
        assert!(f.contains(10.0, 60.0, 0.0) && !f.contains(10.0, 50.0, 0.0));
    }

    #[test]
    fn a_doorway_gap_carries_the_wall_foot_across() {
        // The right wall's foot from (50, 40) to (60, 45), a doorway (no floor
        // edge) from 60 to 80, the foot again from (80, 55) to (100, 65).
        let v = view(vec![
            floor_line(50.0, 40.0, 60.0, 45.0, 0.0),
            floor_line(80.0, 55.0, 100.0, 65.0, 0.0),
        ]);
        let f = FloorRegion::from_view(&v, 25.0, |_| true);
        // Column 70 lies midway between columns 59 and 80 (the last and first covered).
        let (a, b) = (f.top_at(59.0), f.top_at(80.0));
        let mid = a + (b - a) * (70.0 - 59.0) / (80.0 - 59.0);
        assert!(
            (f.top_at(70.0) - mid).abs() < 1e-9,
            "{} vs {mid}",
            f.top_at(70.0)
        );
    }

    #[test]
    fn columns_no_floor_edge_crosses() {
        let v = view(vec![floor_line(0.0, 79.0, 50.0, 40.0, 0.0)]);
        // Right of the wall's foot: the floor is seen (to the horizon) or not at all.
        let seen = FloorRegion::from_view(&v, 25.0, |_| true);
        assert_eq!(seen.top_at(75.0), 25.0);
        let wall = FloorRegion::from_view(&v, 25.0, |_| false);
        assert_eq!(wall.top_at(75.0), 80.0);
        assert!(!wall.contains(75.0, 79.0, 0.0));
        // Out-of-image and NaN queries are clamped, not panics.
        assert_eq!(wall.top_at(-5.0), seen.top_at(-5.0));
        let _ = wall.top_at(f64::NAN);
        let _ = wall.top_at(1e300);
    }
}
