//! Drawing model lines into images (SHOWMODEL, CHANGEOVERLAY).

use image::{Rgb, RgbImage};

use super::ModelView;
use crate::camera::Camera;

/// Every line of a view: in the ideal pinhole image (`lens` `None`), or
/// through `lens` onto a frame as the camera took it, each straight model
/// line as the curve the lens makes of it ([`Camera::observed_polyline`]).
pub fn draw_view(img: &mut RgbImage, v: &ModelView, lens: Option<&Camera>, color: Rgb<u8>) {
    for l in v.vertical.iter().chain(v.horizontal.iter()) {
        match lens {
            Some(c) => crate::draw::polyline(img, &c.observed_polyline(l.p1, l.p2), color),
            None => crate::draw::segment(img, l.p1, l.p2, color),
        }
    }
}

/// The thesis's SHOWMODEL: black model lines on white at the camera's
/// resolution, in the ideal pinhole image (the coordinates the view's
/// lines are given in).
pub fn show_model(v: &ModelView) -> RgbImage {
    let mut img = RgbImage::from_pixel(v.width, v.height, Rgb([255, 255, 255]));
    draw_view(&mut img, v, None, Rgb([0, 0, 0]));
    img
}
