//! Image coordinates, shared by every layer that works in pixels (the
//! camera's lens model, the model view, image lines, drawing).
//!
//! Origin at the top-left corner of the image, x right, y down; pixel
//! `(i, j)` covers `[i, i + 1) x [j, j + 1)`, so its centre is `(i + 0.5,
//! j + 0.5)` and the image spans `[0, width] x [0, height]`. The thesis
//! counts rows from the bottom; that conversion is made where its numbers
//! enter (and said there).

use serde::Serialize;

/// A point in the image, pixels: origin top-left, x right, y down, sub-pixel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pixel {
    /// Column, pixels from the image's left edge (x right).
    pub x: f64,
    /// Row, pixels from the image's top edge (y down).
    pub y: f64,
}
