//! The floor's own appearance as a second cue (issue 24): a region inside
//! the model's floor region that does not look like this frame's floor.
//!
//! Line-based isolation needs an outline: where a box's sides are faint or
//! its foot is below the image, it can find nothing, and the frame would say
//! "no path alteration" with a box in the way. The floor, though, is one
//! material: under white light of any strength its *chromaticity* (the
//! ratios of R, G and B) is the same everywhere, in shadow, in a pool of
//! light or in a reflection's sheen, while its brightness is not. So the
//! floor's chromaticity is measured in each frame (the median over the
//! visible floor within the trusted range, where an obstacle covers a small
//! share of the pixels), with its spread (the median absolute deviation, so
//! a noisy sensor or a warm light widens it), and a pixel farther from it
//! than `floor_chroma_multiple_min` spreads is not floor.
//!
//! What is not floor is not yet an obstacle: a mat, paper or tape lies flat
//! on the floor. The test is the physics of a vertical face. A flat patch's
//! width in the image shrinks with its rows' range (pixels are `f w / r`),
//! so between the region's bottom rows and its top rows it narrows by the
//! ratio of their floor ranges; a face standing up keeps its width (one
//! range for all its rows). A region whose foot is in view has a range, so a
//! height, and a mat or a board turned on the floor (whose rows need not
//! narrow one by one) is too low to be an outline. A region in the robot's
//! path that no obstacle or outline explains makes the frame `unknown`
//! instead of "no path alteration": a box cut by the image bottom whose
//! sides were too faint to make a `near` obstacle (something nearer than
//! the nearest visible floor), or one farther whose outline the lines
//! missed. (It is not yet ranged as an obstacle of its own.)
//!
//! Pixels with a clipped channel (`floor_saturated_min`) carry no
//! chromaticity and count for neither side; a neutral box (white, grey,
//! black) has the floor's chromaticity and is left to the lines.

use image::RgbImage;
use serde::Serialize;

use super::isolate::PixelRect;
use crate::camera::Camera;
use crate::thresholds::Thresholds;
use crate::view::floor::FloorRegion;

/// A region of the floor that does not look like the floor, pixels (top-left
/// origin), with the measures its test used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnexplainedRegion {
    /// The region's extent: left and right columns, top and bottom rows.
    pub rect: PixelRect,
    /// Its width over its top quarter of rows divided by that over its bottom
    /// quarter (1 for a face standing up).
    pub width_ratio: f64,
    /// The ratio a flat patch on the floor would show: the floor range of its
    /// bottom row over that of its top row.
    pub flat_ratio: f64,
    /// It reaches the image's bottom: something nearer than the nearest
    /// visible floor, of unknown range.
    pub reaches_bottom: bool,
}

/// The floor's chromaticity in one frame: medians and spreads of
/// `ln(R / G)` and `ln(B / G)`.
#[derive(Debug, Clone, Copy)]
struct FloorChroma {
    u: f32,
    v: f32,
    su: f32,
    sv: f32,
}

/// `ln(c + 4)` for every 8-bit level: the offset keeps dark pixels' ratios
/// finite and damps their noise (a level of 2 in 10 is not a colour).
fn ln_table() -> [f32; 256] {
    std::array::from_fn(|i| (i as f32 + 4.0).ln())
}

fn median(v: &mut [f32]) -> Option<f32> {
    if v.is_empty() {
        return None;
    }
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, f32::total_cmp);
    Some(*m)
}

/// Median absolute deviation as a standard deviation (times 1.4826).
fn spread(v: &mut [f32], m: f32) -> Option<f32> {
    for x in v.iter_mut() {
        *x = (*x - m).abs();
    }
    median(v).map(|d| d * 1.4826)
}

/// A region inside the path band within the trusted range that is not floor
/// and stands up like an object's face, outside every rectangle of
/// `explained` (and the mirror image below it: a glossy floor reflects what
/// stands on it); the largest, if any.
pub fn unexplained_region(
    frame: &RgbImage,
    floor: &FloorRegion,
    camera: &Camera,
    t: &Thresholds,
    explained: &[PixelRect],
) -> Option<UnexplainedRegion> {
    let o = &t.obstacles;
    let (w, h) = (
        frame.width().min(floor.width).min(camera.width) as usize,
        frame.height().min(floor.height).min(camera.height) as usize,
    );
    let cell = o.floor_cell_px.max(1) as usize;
    if w < cell || h < cell {
        return None;
    }
    // Rows of floor within the trusted range.
    let far_row = camera.row_from_range(o.max_trusted_range_m)?;
    let first = (far_row.max(0.0).ceil() as usize).min(h);
    let ln = ln_table();
    let clip = o.floor_saturated_min.clamp(0.0, 255.0) as u8;
    // Cells, the floor region, the outlines and the geometry are in the
    // ideal pinhole image (as the lines are, undistorted); a lens's frame is
    // read where the ideal pixel's centre lands in it.
    let lens = camera.distortion.is_some();
    let (fw, fh) = (frame.width() as f64, frame.height() as f64);
    let chroma = |x: usize, y: usize| -> Option<(f32, f32)> {
        if ((y as f64) + 0.5) < floor.top[x] {
            return None;
        }
        let p = if lens {
            let (ox, oy) = camera.distort(x as f64 + 0.5, y as f64 + 0.5);
            if !(ox >= 0.0 && oy >= 0.0 && ox < fw && oy < fh) {
                return None;
            }
            frame.get_pixel(ox as u32, oy as u32).0
        } else {
            frame.get_pixel(x as u32, y as u32).0
        };
        if p.iter().any(|&c| c >= clip) {
            return None;
        }
        let g = ln[p[1] as usize];
        Some((ln[p[0] as usize] - g, ln[p[2] as usize] - g))
    };
    let fc = floor_chroma(w, h, first, &chroma, o.floor_chroma_spread_min as f32)?;
    let k = o.floor_chroma_multiple_min as f32;
    let (iu, iv, k2) = (1.0 / fc.su, 1.0 / fc.sv, k * k);
    let not_floor = |x: usize, y: usize| {
        chroma(x, y).is_some_and(|(u, v)| {
            let (a, b) = ((u - fc.u) * iu, (v - fc.v) * iv);
            a * a + b * b > k2
        })
    };
    // Cells of `cell` x `cell` pixels, the bottom one flush with the image's
    // bottom; a cell is not floor when more than `floor_cell_share` of its
    // pixels are not.
    let (cols, rows) = (w / cell, (h - first) / cell);
    let y0 = h - rows * cell;
    let need = (o.floor_cell_share * (cell * cell) as f64).floor() as usize;
    let pad = cell as f64;
    let covered = |cx: usize, cy: usize| {
        let (x, y) = ((cx * cell) as f64, (y0 + cy * cell) as f64);
        explained.iter().any(|r| {
            let below = r.bottom + (r.bottom - r.top).max(0.0);
            x + pad > r.left - pad && x < r.right + pad && y + pad > r.top - pad && y < below + pad
        })
    };
    let mut marked = vec![false; cols * rows];
    for cy in 0..rows {
        for cx in 0..cols {
            if covered(cx, cy) {
                continue;
            }
            // Stop as soon as the cell is decided either way.
            let (mut yes, mut left) = (0, cell * cell);
            for i in 0..cell * cell {
                left -= 1;
                yes += usize::from(not_floor(cx * cell + i % cell, y0 + cy * cell + i / cell));
                if yes > need || yes + left <= need {
                    break;
                }
            }
            marked[cy * cols + cx] = yes > need;
        }
    }
    let geometry = Geometry {
        camera,
        t,
        cell,
        y0,
        first,
        height: h,
    };
    components(&marked, cols, rows)
        .into_iter()
        .filter_map(|c| geometry.face(&c))
        .max_by(|a, b| {
            let area =
                |r: &UnexplainedRegion| (r.rect.right - r.rect.left) * (r.rect.bottom - r.rect.top);
            area(a).total_cmp(&area(b))
        })
}

/// The floor's chromaticity from every second pixel of every second row
/// from `first` down (a box covers a small share of them; the median does
/// not see it).
fn floor_chroma(
    w: usize,
    h: usize,
    first: usize,
    chroma: &impl Fn(usize, usize) -> Option<(f32, f32)>,
    spread_min: f32,
) -> Option<FloorChroma> {
    let (mut us, mut vs) = (Vec::new(), Vec::new());
    for y in (first..h).step_by(2) {
        for x in (0..w).step_by(2) {
            if let Some((u, v)) = chroma(x, y) {
                us.push(u);
                vs.push(v);
            }
        }
    }
    // Too little floor in view to say what it looks like.
    if us.len() < 1000 {
        return None;
    }
    let (u, v) = (median(&mut us)?, median(&mut vs)?);
    Some(FloorChroma {
        u,
        v,
        su: spread(&mut us, u)?.max(spread_min),
        sv: spread(&mut vs, v)?.max(spread_min),
    })
}

/// 4-connected components of marked cells, as (column, row) lists.
fn components(marked: &[bool], cols: usize, rows: usize) -> Vec<Vec<(usize, usize)>> {
    let mut seen = vec![false; marked.len()];
    let mut out = Vec::new();
    for start in 0..marked.len() {
        if !marked[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        let mut stack = vec![start];
        let mut cells = Vec::new();
        while let Some(i) = stack.pop() {
            let (cx, cy) = (i % cols, i / cols);
            cells.push((cx, cy));
            let mut visit = |j: usize| {
                if marked[j] && !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            };
            if cx > 0 {
                visit(i - 1);
            }
            if cx + 1 < cols {
                visit(i + 1);
            }
            if cy > 0 {
                visit(i - cols);
            }
            if cy + 1 < rows {
                visit(i + cols);
            }
        }
        out.push(cells);
    }
    out
}

/// The camera geometry a region is judged by.
struct Geometry<'a> {
    camera: &'a Camera,
    t: &'a Thresholds,
    cell: usize,
    /// Top row of the first row of cells.
    y0: usize,
    /// The first row looked at (the floor at the trusted range).
    first: usize,
    height: usize,
}

impl Geometry<'_> {
    /// The region of `cells` if it stands up like a face (over rows enough to
    /// tell), is as tall as an outline must be when its foot is in view, and
    /// lies in the path band. A face whose foot is out of view has no height
    /// to test: it may be at any range nearer, and what shows only a little
    /// above the bottom may be the top of a taller thing nearer.
    fn face(&self, cells: &[(usize, usize)]) -> Option<UnexplainedRegion> {
        let c = self.cell as f64;
        let top_cell = cells.iter().map(|p| p.1).min()?;
        let bottom_cell = cells.iter().map(|p| p.1).max()?;
        let left_cell = cells.iter().map(|p| p.0).min()?;
        let right_cell = cells.iter().map(|p| p.0).max()?;
        let row_of = |cy: usize| (self.y0 + cy * self.cell) as f64;
        let (top, bottom) = (row_of(top_cell), row_of(bottom_cell) + c);
        let reaches_bottom = bottom >= self.height as f64;
        let bottom_range = self.camera.range_from_row(bottom.min(self.height as f64))?;
        // Median width of the top and bottom quarters of its rows.
        let n_rows = bottom_cell - top_cell + 1;
        let quarter = (n_rows / 4).max(1);
        let mut widths = vec![0usize; n_rows];
        for &(_, cy) in cells {
            widths[cy - top_cell] += 1;
        }
        let med = |s: &[usize]| {
            let mut v = s.to_vec();
            v.sort_unstable();
            v[v.len() / 2] as f64
        };
        let (upper, lower) = (med(&widths[..quarter]), med(&widths[n_rows - quarter..]));
        let top_range = self.camera.range_from_row(top)?;
        let (width_ratio, flat_ratio) = (upper / lower.max(1.0), bottom_range / top_range);
        // Too few rows to tell: the widths are measured to a cell at each
        // side, so the flat patch's narrowing must be at least twice that
        // error (a sliver at the bottom is not judged; the top of anything
        // taller shows more rows).
        if 1.0 - flat_ratio < 4.0 / lower.max(1.0) {
            return None;
        }
        // Between flat (the floor ranges' ratio) and standing (1): the
        // geometric mean, so each is as many times off the line.
        if width_ratio <= flat_ratio.sqrt() {
            return None;
        }
        // A region whose foot is in view has a range, so a height: lower
        // than the least an outline may be (`low_obstacle_share` of the
        // smallest obstacle) it is a mat or a board lying there, whatever its
        // outline (a turned rectangle on the floor need not narrow row by
        // row). Cut by the first row looked at, it may be taller.
        let o = &self.t.obstacles;
        if !reaches_bottom
            && top > self.first as f64 + c
            && self.camera.height_at_range(top, bottom_range)
                < o.low_obstacle_share * o.smallest_obstacle_height_m
        {
            return None;
        }
        // In the path: its columns at the bottom row's range reach into the
        // band of `clearance_m` either side of the robot's centre line.
        let band = self.t.avoidance.clearance_m;
        let (left, right) = (left_cell as f64 * c, (right_cell + 1) as f64 * c);
        let lat_left = self.camera.lateral_at_range(left, bottom_range);
        let lat_right = self.camera.lateral_at_range(right, bottom_range);
        let (hi, lo) = (lat_left.max(lat_right), lat_left.min(lat_right));
        if lo > band || hi < -band {
            return None;
        }
        Some(UnexplainedRegion {
            rect: PixelRect {
                left,
                right,
                top,
                bottom,
            },
            width_ratio,
            flat_ratio,
            reaches_bottom,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detect::testutil::{column, row_of, yamabico};
    use crate::detect::{Decision, DetectParams, IsolationMethod, detect};
    use crate::frames::Pose2;

    const KRAFT: [f64; 3] = [150.0, 112.0, 70.0];

    /// A grey floor below the horizon (a neutral tile, brighter towards the
    /// camera and with a pool of light, as sheen and lamps make it, plus
    /// deterministic noise of about 2 levels), walls above it.
    fn hall(cam: &Camera) -> (RgbImage, FloorRegion) {
        let (w, h) = (cam.width, cam.height);
        let horizon = cam.horizon_row() + 30.0;
        let img = RgbImage::from_fn(w, h, |x, y| {
            let noise = ((x.wrapping_mul(7919) ^ y.wrapping_mul(104_729)) % 5) as f64 - 2.0;
            if (y as f64) < horizon {
                return image::Rgb([90, 92, 96]);
            }
            let pool =
                40.0 * (-((x as f64 - 420.0).powi(2) + (y as f64 - 430.0).powi(2)) / 3000.0).exp();
            let light = 0.7 + 0.3 * (y as f64 / h as f64) + pool / 160.0;
            let grey =
                [160.0, 156.0, 146.0].map(|c: f64| (c * light + noise).clamp(0.0, 255.0) as u8);
            image::Rgb(grey)
        });
        let floor = FloorRegion {
            width: w,
            height: h,
            top: vec![horizon; w as usize],
        };
        (img, floor)
    }

    /// Paint `colour` (shaded by the row, as a face lit from above is) over
    /// the columns `cols(row)` of rows `top..` the image's bottom.
    fn paint(img: &mut RgbImage, top: f64, colour: [f64; 3], cols: impl Fn(f64) -> (f64, f64)) {
        let h = img.height();
        for y in (top.max(0.0) as u32)..h {
            let (a, b) = cols(y as f64 + 0.5);
            for x in (a.max(0.0) as u32)..(b.min(img.width() as f64) as u32) {
                let shade = 0.8 + 0.2 * (y as f64 / h as f64);
                img.put_pixel(x, y, image::Rgb(colour.map(|c| (c * shade) as u8)));
            }
        }
    }

    /// The front face of a box `height_m` tall, `lateral_m` left of the
    /// axis, 40 cm wide, standing 3 m ahead: nearer than the bottom row's
    /// 3.67 m, so its foot is out of view.
    fn near_box(img: &mut RgbImage, cam: &Camera, lateral_m: f64, height_m: f64, colour: [f64; 3]) {
        near_box_at(img, cam, 3.0, lateral_m, height_m, colour);
    }

    fn near_box_at(
        img: &mut RgbImage,
        cam: &Camera,
        r: f64,
        lateral_m: f64,
        height_m: f64,
        colour: [f64; 3],
    ) {
        let (a, b) = (
            column(cam, lateral_m + 0.2, r),
            column(cam, lateral_m - 0.2, r),
        );
        paint(img, row_of(cam, r, height_m), colour, |_| (a, b));
    }

    fn found(
        img: &RgbImage,
        floor: &FloorRegion,
        explained: &[PixelRect],
    ) -> Option<UnexplainedRegion> {
        unexplained_region(img, floor, &yamabico(), &Thresholds::yamabico(), explained)
    }

    #[test]
    fn a_box_cut_by_the_image_bottom_in_the_path_is_found_by_its_colour() {
        let cam = yamabico();
        let (mut img, floor) = hall(&cam);
        assert_eq!(
            found(&img, &floor, &[]),
            None,
            "the bare floor, pool of light and all"
        );
        near_box(&mut img, &cam, 0.0, 0.45, KRAFT);
        let r = found(&img, &floor, &[]).expect("the box");
        let (a, b) = (column(&cam, 0.2, 3.0), column(&cam, -0.2, 3.0));
        let cell = Thresholds::yamabico().obstacles.floor_cell_px as f64;
        assert!(
            (r.rect.left - a).abs() <= cell && (r.rect.right - b).abs() <= cell,
            "{r:?}"
        );
        assert!(
            (r.rect.top - row_of(&cam, 3.0, 0.45)).abs() <= cell,
            "{r:?}"
        );
        assert_eq!(r.rect.bottom, cam.height as f64);
        assert!((r.width_ratio - 1.0).abs() < 0.05, "{r:?}");
        // A flat patch between the bottom row (3.67 m) and the top row would
        // narrow by their ranges' ratio.
        let expect = cam.range_from_row(486.0).unwrap() / cam.range_from_row(r.rect.top).unwrap();
        assert!(
            (r.flat_ratio - expect).abs() < 1e-9 && r.flat_ratio < 0.8,
            "{r:?}"
        );
        // Brightness alone is no cue: the same box in the floor's own colour,
        // darker, is left to the lines.
        let (mut grey, _) = hall(&cam);
        near_box(&mut grey, &cam, 0.0, 0.45, [100.0, 97.5, 91.0]);
        assert_eq!(found(&grey, &floor, &[]), None);
    }

    #[test]
    fn flat_thin_explained_or_distant_regions_are_not_acted_on() {
        let cam = yamabico();
        let (img0, floor) = hall(&cam);
        // A mat 60 cm wide from under the camera's view out to 6 m: its
        // sides converge as floor lines do.
        let mut mat = img0.clone();
        let top = cam.row_from_range(6.0).unwrap();
        paint(&mut mat, top, KRAFT, |y| {
            let r = cam.range_from_row(y).unwrap();
            (column(&cam, 0.3, r), column(&cam, -0.3, r))
        });
        assert_eq!(found(&mat, &floor, &[]), None, "a flat mat");
        // A sliver at the bottom: 7 cm of a box 3.6 m ahead shows 6 rows,
        // too few to tell a face from a patch; 15 cm of one 3.5 m ahead
        // (perhaps the top of a 25 cm box at 3 m) is judged, and stands.
        let mut sliver = img0.clone();
        near_box_at(&mut sliver, &cam, 3.6, 0.0, 0.07, KRAFT);
        assert_eq!(found(&sliver, &floor, &[]), None, "a sliver");
        let mut low = img0.clone();
        near_box_at(&mut low, &cam, 3.5, 0.0, 0.15, KRAFT);
        assert!(found(&low, &floor, &[]).is_some(), "a 15 cm step");
        // A box beside the path: its right side 0.6 m left of the axis,
        // beyond the 0.5 m band; moved in to 0.4 m it is in the path.
        let mut aside = img0.clone();
        near_box(&mut aside, &cam, 0.8, 0.45, KRAFT);
        assert_eq!(found(&aside, &floor, &[]), None, "beside the path");
        let mut inside = img0.clone();
        near_box(&mut inside, &cam, 0.6, 0.45, KRAFT);
        assert!(
            found(&inside, &floor, &[]).is_some(),
            "reaching into the path"
        );
        // A box detection has outlined (as a `near` obstacle).
        let mut seen = img0.clone();
        near_box(&mut seen, &cam, 0.0, 0.45, KRAFT);
        let outline = PixelRect {
            left: column(&cam, 0.2, 3.0),
            right: column(&cam, -0.2, 3.0),
            top: row_of(&cam, 3.0, 0.45),
            bottom: cam.height as f64,
        };
        assert!(found(&seen, &floor, &[]).is_some());
        assert_eq!(found(&seen, &floor, &[outline]), None, "explained");
    }

    /// A box standing 6 m ahead (its foot in view) is found the same way,
    /// not reaching the bottom; a mat from 5 m to 8 m is flat.
    #[test]
    fn a_box_farther_out_is_found_and_a_mat_there_is_flat() {
        let cam = yamabico();
        let (img0, floor) = hall(&cam);
        let mut boxed = img0.clone();
        let (a, b) = (column(&cam, 0.2, 6.0), column(&cam, -0.2, 6.0));
        let (top, foot) = (row_of(&cam, 6.0, 0.45), cam.row_from_range(6.0).unwrap());
        paint(&mut boxed, top, KRAFT, |y| {
            if y < foot { (a, b) } else { (0.0, 0.0) }
        });
        let r = found(&boxed, &floor, &[]).expect("the box");
        assert!(!r.reaches_bottom, "{r:?}");
        let cell = Thresholds::yamabico().obstacles.floor_cell_px as f64;
        // Its rows above the floor's at the trusted range (10 m) are not looked at.
        let far = cam.row_from_range(10.0).unwrap();
        assert!(top < far, "the box's top is above the 10 m row");
        assert!(
            (r.rect.bottom - foot).abs() <= cell && (r.rect.top - far).abs() <= cell,
            "{r:?}"
        );
        let mut mat = img0.clone();
        let (near, far) = (
            cam.row_from_range(5.0).unwrap(),
            cam.row_from_range(8.0).unwrap(),
        );
        paint(&mut mat, far, KRAFT, |y| {
            let r = cam.range_from_row(y).unwrap();
            if y < near {
                (column(&cam, 0.3, r), column(&cam, -0.3, r))
            } else {
                (0.0, 0.0)
            }
        });
        assert_eq!(found(&mat, &floor, &[]), None, "a flat mat");
        // A board on the floor turned so its image is a parallelogram (its
        // rows do not narrow as a patch's would) from 4.8 to 5.5 m: its foot
        // is in view, and its top row is 11 cm up at that range.
        let mut board = img0.clone();
        let (near, far) = (
            cam.row_from_range(4.8).unwrap(),
            cam.row_from_range(5.5).unwrap(),
        );
        paint(&mut board, far, KRAFT, |y| {
            let shift = 2.0 * (near - y);
            if y < near {
                (230.0 + shift, 390.0 + shift)
            } else {
                (0.0, 0.0)
            }
        });
        assert_eq!(found(&board, &floor, &[]), None, "a turned board");
    }

    /// Through `detect`: with no image line at all, the frame with the box
    /// says `unknown`; the bare floor says "no path alteration".
    #[test]
    fn the_region_makes_the_frame_unknown_instead_of_clear() {
        let cam = yamabico();
        let t = Thresholds::yamabico();
        let (bare, floor) = hall(&cam);
        let mut boxed = bare.clone();
        near_box(&mut boxed, &cam, 0.1, 0.45, KRAFT);
        let decide = |img: &RgbImage| {
            let p = DetectParams {
                camera: &cam,
                thresholds: &t,
                horizon_row: floor.top[0],
                floor: Some(&floor),
                frame: Some(img),
                method: IsolationMethod::MultiObject,
                robot_pose: Some(Pose2::new(2.0, 1.0, 0.0)),
                lateral_limits: None,
                explain: false,
            };
            detect(&[], &[], &p).avoidance
        };
        assert_eq!(decide(&bare).decision, Decision::NoChange);
        let a = decide(&boxed);
        assert_eq!(a.decision, Decision::Unknown, "{}", a.message);
        assert!(
            a.message.contains("not the floor's colour"),
            "{}",
            a.message
        );
    }
}
