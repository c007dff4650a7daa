//! Drawing model lines into images (SHOWMODEL, CHANGEOVERLAY).

use image::{Rgb, RgbImage};

use super::{ModelLine, ModelView};

/// Set every pixel the segment passes through (sampled every quarter pixel;
/// a pixel `(i, j)` covers `[i, i + 1) x [j, j + 1)`).
pub fn draw_line(img: &mut RgbImage, l: &ModelLine, color: Rgb<u8>) {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let steps = (l.length_px * 4.0).ceil().max(1.0) as usize;
    for k in 0..=steps {
        let s = k as f64 / steps as f64;
        let x = l.p1.x + (l.p2.x - l.p1.x) * s;
        let y = l.p1.y + (l.p2.y - l.p1.y) * s;
        // Points on the right or bottom border belong to the last pixel.
        let (xi, yi) = (x.floor().min(w - 1.0), y.floor().min(h - 1.0));
        if xi >= 0.0 && yi >= 0.0 && xi < w && yi < h {
            img.put_pixel(xi as u32, yi as u32, color);
        }
    }
}

/// Every line of a view.
pub fn draw_view(img: &mut RgbImage, v: &ModelView, color: Rgb<u8>) {
    for l in v.vertical.iter().chain(v.horizontal.iter()) {
        draw_line(img, l, color);
    }
}

/// The thesis's SHOWMODEL: black model lines on white at the camera's resolution.
pub fn show_model(v: &ModelView) -> RgbImage {
    let mut img = RgbImage::from_pixel(v.width, v.height, Rgb([255, 255, 255]));
    draw_view(&mut img, v, Rgb([0, 0, 0]));
    img
}
