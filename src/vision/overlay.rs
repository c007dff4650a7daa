//! Overlay images: the frame's grey image with fitted lines drawn on it
//! (vertical red, horizontal green, diagonal blue), the thesis's figure 4.8.

use image::{Rgb, RgbImage};

use super::{ImageLine, Orientation, grey};
use crate::pixel::Pixel;

/// Colour of a line of each orientation.
pub(crate) fn colour(o: Orientation) -> Rgb<u8> {
    match o {
        Orientation::Vertical => Rgb([230, 30, 30]),
        Orientation::Horizontal => Rgb([30, 200, 30]),
        Orientation::Diagonal => Rgb([40, 90, 255]),
    }
}

/// The frame in grey (dimmed, so colours stand out) with `lines` drawn over it.
pub fn lines_overlay(frame: &RgbImage, lines: &[ImageLine]) -> RgbImage {
    let g = grey(frame);
    let mut out = RgbImage::from_fn(frame.width(), frame.height(), |x, y| {
        let v = (g.get_pixel(x, y).0[0] as u16 * 3 / 4) as u8;
        Rgb([v, v, v])
    });
    for l in lines {
        draw_segment(&mut out, l.p1, l.p2, colour(l.orientation));
    }
    out
}

/// Draw a segment (sub-pixel endpoints; pixel (i, j) covers [i, i+1) x [j, j+1)),
/// clipped to the image.
pub(crate) fn draw_segment(img: &mut RgbImage, a: Pixel, b: Pixel, c: Rgb<u8>) {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let len = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt();
    if !len.is_finite() {
        return;
    }
    // Four samples per pixel of length: no gaps on any slope.
    let n = (len * 4.0).ceil().clamp(1.0, 1.0e6) as usize;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (x, y) = (a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
        if x >= 0.0 && y >= 0.0 && x < w && y < h {
            img.put_pixel(x as u32, y as u32, c);
        }
    }
}
