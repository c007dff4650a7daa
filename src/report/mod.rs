//! Reports: what one run of the pipeline found, as JSON and as an overlay
//! image. Reports hold no wall-clock times, so the same inputs always give
//! byte-identical files; timings travel separately ([`StageTimings`]).

use image::{Rgb, RgbImage};

use crate::camera::Camera;
use crate::detect::Detections;
use crate::draw;
use crate::view::{ModelView, Pixel};

pub use crate::pipeline::{DetectReport, StageTimings};

/// The name a unit enum variant has in the JSON reports (`base_off_floor`,
/// `beyond_wall`, ...), for text that quotes it; `None` for anything that
/// does not serialise to a plain string.
pub fn json_name(v: &impl serde::Serialize) -> Option<String> {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => Some(s),
        _ => None,
    }
}

/// Median, 95th percentile and largest of a set of errors.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Spread {
    /// The median, in the errors' unit.
    pub median: f64,
    /// The 95th percentile.
    pub p95: f64,
    /// The largest.
    pub max: f64,
}

impl Spread {
    /// `None` for no values. The median of an even count is the mean of the two middle values.
    pub(crate) fn of(mut v: Vec<f64>) -> Option<Spread> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Some(Spread {
            median,
            p95: v[(0.95 * (n - 1) as f64) as usize],
            max: v[n - 1],
        })
    }
}

const MODEL: Rgb<u8> = Rgb([255, 200, 0]);
const KEPT: Rgb<u8> = Rgb([255, 40, 200]);
const OBSTACLE: Rgb<u8> = Rgb([255, 40, 40]);
const LABEL: Rgb<u8> = Rgb([255, 255, 255]);
const HORIZON: Rgb<u8> = Rgb([0, 200, 255]);

/// The frame dimmed to grey, with the model lines (amber), the boundary of
/// the visible floor region that image lines are filtered by (cyan, dotted;
/// without a floor region, the thesis's horizon row, dashed), the image
/// lines that survived matching (magenta) and each obstacle's box (red)
/// labelled with its range and size (`4.07m 0.44x0.30`).
///
/// The model view, the undistorted image lines and the boxes are all in
/// the ideal pinhole image; each is drawn through `camera`'s lens
/// ([`Camera::observed_polyline`]), so that it lands on the frame as taken
/// (a straight model line becomes the curve the lens makes of it).
pub fn detection_overlay(
    frame: &RgbImage,
    camera: &Camera,
    view: &ModelView,
    floor: Option<&crate::view::floor::FloorRegion>,
    d: &Detections,
) -> RgbImage {
    let line = |img: &mut RgbImage, a: Pixel, b: Pixel, c: Rgb<u8>| {
        draw::polyline(img, &camera.observed_polyline(a, b), c);
    };
    // The frame in grey, darkened, under the drawing (along the bytes: a
    // pixel-by-pixel `from_fn` was a twentieth of a run with the page on).
    let mut out = RgbImage::new(frame.width(), frame.height());
    for (o, p) in out.chunks_exact_mut(3).zip(frame.as_raw().chunks_exact(3)) {
        let v = ((p[0] as u32 * 299 + p[1] as u32 * 587 + p[2] as u32 * 114) / 1000 * 3 / 4) as u8;
        o.fill(v);
    }
    for l in view.vertical.iter().chain(&view.horizontal) {
        line(&mut out, l.p1, l.p2, MODEL);
    }
    let w = frame.width() as f64;
    match floor {
        Some(f) => {
            for (c, &top) in f.top.iter().enumerate().step_by(3) {
                // The boundary at the centre of ideal column c, through the lens.
                let (x, y) = camera.distort(c as f64 + 0.5, top);
                let (x, y) = (x.floor() as i64, y.floor() as i64);
                if x >= 0 && (x as u32) < out.width() && y >= 0 && (y as u32) < out.height() {
                    out.put_pixel(x as u32, y as u32, HORIZON);
                    if (x as u32) + 1 < out.width() {
                        out.put_pixel(x as u32 + 1, y as u32, HORIZON);
                    }
                }
            }
        }
        None => {
            let mut x = 0.0;
            while x < w {
                let y = d.horizon_row;
                line(
                    &mut out,
                    Pixel { x, y },
                    Pixel {
                        x: (x + 6.0).min(w),
                        y,
                    },
                    HORIZON,
                );
                x += 12.0;
            }
        }
    }
    for c in d.image_lines.iter().filter(|c| c.kept()) {
        line(&mut out, c.line.p1, c.line.p2, KEPT);
    }
    for o in d
        .obstacles
        .iter()
        .chain(d.not_avoided.iter().map(|n| &n.obstacle))
    {
        for k in 0..2 {
            let d = k as f64;
            let (l, t, r, b) = (o.left + d, o.top + d, o.right - d, o.bottom - d);
            let p = |x, y| Pixel { x, y };
            line(&mut out, p(l, t), p(r, t), OBSTACLE);
            line(&mut out, p(r, t), p(r, b), OBSTACLE);
            line(&mut out, p(r, b), p(l, b), OBSTACLE);
            line(&mut out, p(l, b), p(l, t), OBSTACLE);
        }
        let label = format!("{:.2}m {:.2}x{:.2}", o.range_m, o.width_m, o.height_m);
        let (left, top) = camera.distort(o.left, o.top);
        let (_, bottom) = camera.distort(o.left, o.bottom);
        let y = if top > 16.0 { top - 14.0 } else { bottom + 6.0 };
        draw::text(
            &mut out,
            left.round() as i64,
            y.round() as i64,
            &label,
            2,
            LABEL,
        );
    }
    out
}
