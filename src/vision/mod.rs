//! Image lines (thesis IV.B): grey, Sobel gradient, edge regions, moment line fit.

use serde::Serialize;

use crate::view::Pixel;

/// How an image line lies (thesis: vertical within 4 deg, horizontal within 3.5 deg).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Orientation {
    Vertical,
    Horizontal,
    Diagonal,
}

/// A straight line segment fitted to one edge region.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImageLine {
    /// Endpoints, pixels, top-left origin; p1 is the left end (the top end of a vertical line).
    pub p1: Pixel,
    pub p2: Pixel,
    /// Direction of the line's normal from +x, radians (the thesis's phi: 0 for a vertical line).
    pub phi: f64,
    /// Thickness: minor / major axis of the region's equivalent ellipse.
    pub rho: f64,
    pub length_px: f64,
    /// Pixels in the region.
    pub pixels: u32,
    pub orientation: Orientation,
}
