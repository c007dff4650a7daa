//! Drawing model lines into images (SHOWMODEL, CHANGEOVERLAY).

use image::{Rgb, RgbImage};

use super::{ModelLine, ModelView};

/// Set every pixel the model line passes through.
pub(crate) fn draw_line(img: &mut RgbImage, l: &ModelLine, color: Rgb<u8>) {
    crate::draw::segment(img, l.p1, l.p2, color);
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
