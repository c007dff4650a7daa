//! Image lines (thesis IV.B): grey, Sobel gradient, edge regions, moment line fit.
//!
//! The thesis's own code for this stage (`edgesupport.h`, `npsimagesupport.h`:
//! `rgbalong_to_bwlong`, `pixel_membership`, `check_active_edges`, `line_test`)
//! is missing from its appendix; only `process_all_image` (the Sobel loop and
//! C1) survives. What follows is reconstructed from the prose (IV.B.1-3) and the
//! moment method it cites (Kanayama, Noguchi and Hartman 1990). Choices:
//!
//! - **Pixel coordinates.** Top-left origin, x right, y down; pixel `(i, j)`
//!   covers `[i, i+1) x [j, j+1)`, so its centre is `(i + 0.5, j + 0.5)` and a
//!   step edge between columns `i - 1` and `i` lies at `x = i`. This makes the
//!   principal point `(w / 2, h / 2)` the image centre, as in the thesis
//!   (`middle = 646.0 / 2.0`).
//! - **Grey** ([`grey`]): NTSC luma `Y = 0.299 R + 0.587 G + 0.114 B`, rounded
//!   to 8 bits (fixed point, weights 19595, 38470, 7471 out of 65536, which sum
//!   to exactly 1). The equation itself was lost in the OCR; the prose names the
//!   NTSC weights.
//! - **Sobel** ([`gradient`]): the thesis's un-normalised 3x3 kernel (a clean
//!   step of `s` grey levels gives magnitude `4 s`); `dx` = right column minus
//!   left column, `dy` = row above minus row below, so the direction
//!   `atan2(dy, dx)` is the thesis's, counter-clockwise as seen on the screen.
//!   The one-pixel border has no gradient (as in `process_all_image`).
//! - **Colour** ([`image_lines`], [`LineExtractor::lines_rgb`]): on an RGB
//!   frame the gradient of each pixel is that of whichever of R, G, B has
//!   the strongest Sobel magnitude (its sign kept, so polarity still counts).
//!   Grey loses exactly the edges that matter on real floors: a brown box
//!   against its own reflection on a pale glossy floor differs by 8-15 grey
//!   levels but 15-25 in blue (the dev set: LSD on grey finds 25 of 40 box
//!   bases, on blue 38). A neutral edge gives the same magnitude in every
//!   channel, so C1 keeps its meaning there. The grey path ([`grey`],
//!   [`LineExtractor::lines`]) stays for grey inputs and the `--grey` views.
//! - **Hysteresis**: pixels above `gradient_magnitude_low` are edge pixels
//!   too, but a region counts only if it holds a pixel above C1 (Canny's
//!   rule), so a soft edge stays whole where it dips under C1.
//! - **C1**: a pixel is an edge pixel when its magnitude is strictly above
//!   `gradient_magnitude_min` (the code compares squared magnitudes; so do we,
//!   in exact integers).
//! - **C2, regions**: an edge pixel joins an 8-connected edge neighbour's
//!   region when the angle between their gradient vectors is less than C2
//!   (tested on the vectors, `cos angle > cos C2`, so the wrap at +-pi needs
//!   no special case) *and* the region's mean direction (the direction of
//!   the sum of its pixels' gradient vectors, so weighted by magnitude; after
//!   the thesis's `avg_phi` / `sum_phi` "dynamic averaging phi") is within
//!   2 C2 of the pixel's; two regions a pixel
//!   touches merge when their means are within 2 C2 (the factor is
//!   `edges.region_direction_factor`). One raster pass,
//!   union-find. Why both: the pairwise test alone lets direction drift, so
//!   at an antialiased or blurred corner the side and top edges of a box chain
//!   into one L-shaped region that C3 rejects; the mean test alone (within C2)
//!   breaks staircase (aliased) slanted edges, whose Sobel direction wobbles
//!   by more than C2 from step to step. The factor 2 is ours. Direction is
//!   taken **modulo 2 pi** (edge polarity counts): the two sides of a thin
//!   bright stripe have opposite gradients and become two thin lines, instead
//!   of one region that C3 would reject.
//! - **Moments**: m00, m10, m01, m11, m20, m02 over pixel centres, in exact
//!   integers; central moments give the equivalent ellipse, whose axis ratio
//!   `rho = sqrt(lambda_min / lambda_max)` is the thickness (C3: `rho <=
//!   thickness_max`), C4: `m00 >= pixels_min`.
//! - **Fit**: the principal (major) axis through the centroid is the
//!   least-squares line (total least squares, as in Kanayama et al.); its
//!   endpoints are the extreme projections of the region's pixel centres on that
//!   axis, extended by half a pixel at each end so a line covers its pixels.
//!   C5: `length >= length_min_px`.
//! - **phi** is the normal's direction in the thesis's sense (counter-clockwise
//!   on the screen, y up), wrapped to `(-pi/2, pi/2]`: 0 for a vertical line,
//!   pi/2 for a horizontal one. Orientation: vertical when `|phi| <
//!   vertical_tolerance`, horizontal when `pi/2 - |phi| < horizontal_tolerance`
//!   (the thesis's tests at L5176, L5184), else diagonal.
//! - **Order**: lines come out in the raster order of their regions' first
//!   pixels, so the output is deterministic.
//!
//! Input: the pipeline takes [`image::RgbImage`] (8-bit RGB), the format the
//! thesis's frame grabber produced. [`load_rgb`] and [`check_rgb`] (from
//! `crate::input::rgb`) are the API boundary: grey, 16-bit, float or alpha images are refused with a typed
//! error (rather than silently converted: a grey or alpha frame usually means
//! the wrong file or an unexpected camera pipeline), as is a frame of the wrong
//! size when the camera's size is given.

mod edges;
mod noise;
mod overlay;
mod sobel;
mod validate;

use serde::Serialize;

use crate::camera::Camera;
use crate::pixel::Pixel;
use crate::thresholds::Thresholds;

pub use edges::{Gradient, LineExtractor, edge_image, gradient, grey};
// Decoding and checking a frame is the input's job (below both branches:
// reading a log needs it too); its paths here stay for the library's users.
pub use crate::input::rgb::{
    InputError, MAX_IMAGE_BYTES, MAX_IMAGE_FILE_BYTES, MAX_IMAGE_SIDE, check_rgb, decode_rgb,
    load_rgb,
};
pub use noise::noise_sigma;
pub use overlay::lines_overlay;

/// How an image line lies (thesis: vertical within 4 deg, horizontal within 3.5 deg).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Orientation {
    /// Within the vertical tolerance of the plumb line through its middle.
    Vertical,
    /// Within the horizontal tolerance of the image's rows.
    Horizontal,
    /// Neither.
    Diagonal,
}

/// A straight line segment fitted to one edge region.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImageLine {
    /// Endpoints, pixels, top-left origin; p1 is the left end (the top end of a vertical line).
    pub p1: Pixel,
    /// The other end: the right end (the bottom end of a vertical line).
    pub p2: Pixel,
    /// Direction of the line's normal from +x, radians (the thesis's phi: 0 for a vertical line).
    pub phi: f64,
    /// Thickness: minor / major axis of the region's equivalent ellipse
    /// (the thesis's C3 test; its code called it rho, which is not Hough's
    /// rho, hence the name here).
    pub(crate) thickness: f64,
    /// Length, pixels.
    pub length_px: f64,
    /// Pixels in the region.
    pub(crate) pixels: u32,
    /// Vertical, horizontal or diagonal.
    pub orientation: Orientation,
}

impl ImageLine {
    /// Midpoint of the segment.
    pub fn mid(&self) -> Pixel {
        Pixel {
            x: 0.5 * (self.p1.x + self.p2.x),
            y: 0.5 * (self.p1.y + self.p2.y),
        }
    }

    /// Largest row (lowest point in the image, top-left origin).
    pub(crate) fn bottom_y(&self) -> f64 {
        self.p1.y.max(self.p2.y)
    }

    /// Smallest row (highest point in the image).
    pub(crate) fn top_y(&self) -> f64 {
        self.p1.y.min(self.p2.y)
    }
}

/// The line-extraction constants C1-C5 and the orientation tolerances, in the
/// units the extractor uses (grey-level Sobel magnitude, radians, pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineParams {
    /// C1, grey-level Sobel magnitude.
    pub gradient_magnitude_min: f64,
    /// Hysteresis floor: weaker edge pixels that join a region holding a
    /// pixel above C1 (the same units; at or above C1, no hysteresis).
    pub gradient_magnitude_low: f64,
    /// C2, radians.
    pub direction_difference_max: f64,
    /// A region's mean direction stays within this many times C2 of each
    /// pixel joining it (`edges.region_direction_factor`).
    pub region_direction_factor: f64,
    /// C3.
    pub thickness_max: f64,
    /// C4.
    pub pixels_min: u32,
    /// C5, pixels.
    pub length_min_px: f64,
    /// Radians.
    pub vertical_tolerance: f64,
    /// Radians.
    pub horizontal_tolerance: f64,
    /// A-contrario validation: a line is kept when log10 of its number of
    /// false alarms is at most this (`edges.nfa_log10_max`; infinite: no
    /// validation).
    pub nfa_log10_max: f64,
    /// Refits of each region to its pixels within `inlier_distance_px` of
    /// the last fit (`edges.refit_iterations`; 0: the thesis's single fit).
    pub refit_iterations: u32,
    /// Pixels, see `refit_iterations`.
    pub inlier_distance_px: f64,
    /// Regions wider than this (half width, pixels) are regrown by
    /// gradient-orientation coherence (`edges.coherent_split`; infinite:
    /// never).
    pub coherent_split_half_width_px: f64,
}

impl LineParams {
    /// The line extractor's parameters from a thresholds file's `edges` section.
    pub fn from_thresholds(t: &Thresholds) -> LineParams {
        LineParams {
            gradient_magnitude_min: t.edges.gradient_magnitude_min,
            gradient_magnitude_low: t.edges.gradient_magnitude_low,
            direction_difference_max: t.edges.direction_difference_max_deg.to_radians(),
            region_direction_factor: t.edges.region_direction_factor,
            thickness_max: t.edges.thickness_max,
            pixels_min: t.edges.pixels_min,
            length_min_px: t.edges.length_min_px,
            vertical_tolerance: t.matching.vertical_tolerance_deg.to_radians(),
            horizontal_tolerance: t.matching.horizontal_tolerance_deg.to_radians(),
            nfa_log10_max: t.edges.nfa_log10_max,
            refit_iterations: t.edges.refit_iterations,
            inlier_distance_px: t.edges.inlier_distance_px,
            coherent_split_half_width_px: if t.edges.coherent_split {
                t.edges.coherent_split_half_width_px
            } else {
                f64::INFINITY
            },
        }
    }

    /// Classify a normal direction `phi` (thesis sense, wrapped to (-pi/2, pi/2]).
    pub(crate) fn orientation(&self, phi: f64) -> Orientation {
        let a = phi.abs();
        if a < self.vertical_tolerance {
            Orientation::Vertical
        } else if std::f64::consts::FRAC_PI_2 - a < self.horizontal_tolerance {
            Orientation::Horizontal
        } else {
            Orientation::Diagonal
        }
    }
}

/// Move every line into the ideal (undistorted) pinhole image of `camera`:
/// both endpoints through `Camera::undistort`, then phi, length,
/// orientation (with `params`' tolerances) and the endpoint order recomputed
/// from them as the line fit defines them. Thickness and pixel count describe
/// the observed region and stay. Two points per line is all the lens costs;
/// everything downstream then works in the pinhole image the model view is
/// drawn in (see [`crate::camera`]). Leaves the lines untouched, bit for bit,
/// when the camera has no distortion.
pub fn undistort_lines(lines: &mut [ImageLine], camera: &Camera, params: &LineParams) {
    if camera.distortion.is_none() {
        return;
    }
    for l in lines.iter_mut() {
        let u = |p: Pixel| {
            let (x, y) = camera.undistort(p.x, p.y);
            Pixel { x, y }
        };
        let (a, b) = (u(l.p1), u(l.p2));
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        // As in the fit: the direction in the thesis's sense (y up) is
        // (dx, -dy), and phi is its normal, +90 deg, wrapped.
        let phi = edges::wrap_half_pi((-dy).atan2(dx) + std::f64::consts::FRAC_PI_2);
        let orientation = params.orientation(phi);
        let a_first = match orientation {
            Orientation::Vertical => (a.y, a.x) <= (b.y, b.x),
            _ => (a.x, a.y) <= (b.x, b.y),
        };
        let (p1, p2) = if a_first { (a, b) } else { (b, a) };
        l.p1 = p1;
        l.p2 = p2;
        l.phi = phi;
        l.length_px = dx.hypot(dy);
        l.orientation = orientation;
    }
}

/// Classify each line of the ideal image as vertical by its angle to the
/// plumb line through its middle ([`Camera::plumb_direction_for`]), not to the
/// image's columns: an obstacle's side and a door frame are vertical in the
/// world, and a camera tilted down sees them lean away from the principal
/// point's column, up to 6.7 deg at the edge of an 80 deg lens tilted 8 deg,
/// past `params`' vertical tolerance (the thesis's fixed image angle,
/// `vertical_tolerance_deg`, assumes its 1.83 deg tilt, where the lean stays
/// under 0.5 deg). Horizontal lines stay as the fit classed them (a level
/// line square to the view stays level under a tilt); a line that leans
/// from the plumb line past the tolerance becomes diagonal. A vertical
/// line's ends are ordered top first, any other's left first, as the fit
/// orders them. Leaves the lines untouched, bit for bit, for a camera
/// without tilt or roll (its plumb lines are image columns).
pub(crate) fn orient_to_plumb(lines: &mut [ImageLine], camera: &Camera, params: &LineParams) {
    if camera.tilt_down == 0.0 && camera.roll == 0.0 {
        return;
    }
    let up = camera.optical_up();
    for l in lines.iter_mut() {
        if l.orientation == Orientation::Horizontal {
            continue;
        }
        let (dx, dy) = (l.p2.x - l.p1.x, l.p2.y - l.p1.y);
        let n = dx.hypot(dy);
        if !(n.is_finite() && n > 0.0) {
            continue;
        }
        let (px, py) = camera.plumb_direction_for(up, l.mid());
        // The sine of the angle between the two undirected directions.
        let lean = ((dx * py - dy * px) / n).abs().min(1.0).asin();
        let orientation = if lean < params.vertical_tolerance {
            Orientation::Vertical
        } else {
            Orientation::Diagonal
        };
        if orientation == l.orientation {
            continue;
        }
        let (a, b) = (l.p1, l.p2);
        let a_first = match orientation {
            Orientation::Vertical => (a.y, a.x) <= (b.y, b.x),
            _ => (a.x, a.y) <= (b.x, b.y),
        };
        if !a_first {
            (l.p1, l.p2) = (b, a);
        }
        l.orientation = orientation;
    }
}

/// Image lines of an 8-bit RGB image. The scratch buffers (a few per pixel)
/// are kept per thread and reused from frame to frame: allocating and
/// first touching them cost about as much as the Sobel pass. Calls from
/// several threads at once each use their own.
pub fn image_lines(image: &image::RgbImage, params: &LineParams) -> Vec<ImageLine> {
    thread_local! {
        static EXTRACTOR: std::cell::RefCell<LineExtractor> =
            std::cell::RefCell::new(LineExtractor::new());
    }
    EXTRACTOR.with(|e| match e.try_borrow_mut() {
        Ok(mut ex) => ex.lines_rgb(image, params),
        // Re-entered on this thread (never in this crate): fresh buffers.
        Err(_) => LineExtractor::new().lines_rgb(image, params),
    })
}

#[cfg(test)]
mod tests;

/// The frame as an ideal pinhole camera would have seen it: each pixel
/// samples the observed frame (bilinearly) where the lens put its centre
/// ([`Camera::distort`]). `None` for a camera without distortion (the frame
/// is already ideal). Detection measures colour profiles on this image, in
/// the same ideal coordinates as the undistorted image lines.
pub(crate) fn undistort_image(
    frame: &image::RgbImage,
    camera: &crate::camera::Camera,
) -> Option<image::RgbImage> {
    camera.distortion.as_ref()?;
    let (w, h) = (frame.width() as usize, frame.height() as usize);
    if w == 0 || h == 0 {
        return None;
    }
    let raw = frame.as_raw();
    let stride = w * 3;
    Some(image::RgbImage::from_fn(
        frame.width(),
        frame.height(),
        |i, j| {
            let (dx, dy) = camera.distort(i as f64 + 0.5, j as f64 + 0.5);
            // Pixel (m, n) has its centre at (m + 0.5, n + 0.5); outside the frame, clamp.
            let sx = if dx.is_finite() {
                (dx - 0.5).clamp(0.0, (w - 1) as f64)
            } else {
                0.0
            };
            let sy = if dy.is_finite() {
                (dy - 0.5).clamp(0.0, (h - 1) as f64)
            } else {
                0.0
            };
            let (m0, n0) = (sx.floor() as usize, sy.floor() as usize);
            let (fx, fy) = (sx - m0 as f64, sy - n0 as f64);
            let (m1, n1) = ((m0 + 1).min(w - 1), (n0 + 1).min(h - 1));
            let at = |m: usize, n: usize, c: usize| raw[n * stride + 3 * m + c] as f64;
            let mut out = [0u8; 3];
            for (c, o) in out.iter_mut().enumerate() {
                let top = at(m0, n0, c) * (1.0 - fx) + at(m1, n0, c) * fx;
                let bottom = at(m0, n1, c) * (1.0 - fx) + at(m1, n1, c) * fx;
                *o = (top * (1.0 - fy) + bottom * fy).round().clamp(0.0, 255.0) as u8;
            }
            image::Rgb(out)
        },
    ))
}
