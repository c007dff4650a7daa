//! Reports: what one run of the pipeline found, as JSON and as an overlay
//! image. Reports hold no wall-clock times, so the same inputs always give
//! byte-identical files; timings travel separately ([`StageTimings`]).

use image::{Rgb, RgbImage};

use crate::detect::Detections;
use crate::draw;
use crate::view::{ModelView, Pixel};

pub use crate::frames::PoseDeg;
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
pub fn detection_overlay(
    frame: &RgbImage,
    view: &ModelView,
    floor: Option<&crate::view::floor::FloorRegion>,
    d: &Detections,
) -> RgbImage {
    let mut out = RgbImage::from_fn(frame.width(), frame.height(), |x, y| {
        let p = frame.get_pixel(x, y).0;
        let v = ((p[0] as u32 * 299 + p[1] as u32 * 587 + p[2] as u32 * 114) / 1000 * 3 / 4) as u8;
        Rgb([v, v, v])
    });
    for l in view.vertical.iter().chain(&view.horizontal) {
        draw::segment(&mut out, l.p1, l.p2, MODEL);
    }
    let w = frame.width() as f64;
    match floor {
        Some(f) => {
            for (c, &top) in f.top.iter().enumerate().step_by(3) {
                let (x, y) = (c as i64, top.floor() as i64);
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
                draw::segment(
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
        draw::segment(&mut out, c.line.p1, c.line.p2, KEPT);
    }
    for o in d
        .obstacles
        .iter()
        .chain(d.not_avoided.iter().map(|n| &n.obstacle))
    {
        draw::rectangle(&mut out, o.left, o.top, o.right, o.bottom, 2, OBSTACLE);
        let label = format!("{:.2}m {:.2}x{:.2}", o.range_m, o.width_m, o.height_m);
        let y = if o.top > 16.0 {
            o.top - 14.0
        } else {
            o.bottom + 6.0
        };
        draw::text(
            &mut out,
            o.left.round() as i64,
            y.round() as i64,
            &label,
            2,
            LABEL,
        );
    }
    out
}
