//! Raster drawing primitives shared by every image modelsight writes
//! (SHOWMODEL views, line overlays, detection overlays): sub-pixel segments,
//! rectangles and a tiny bitmap font for labels. Pixel `(i, j)` covers
//! `[i, i + 1) x [j, j + 1)`, top-left origin.

use image::{Rgb, RgbImage};

use crate::pixel::Pixel;

/// Set every pixel a segment passes through, clipped to the image. Sampled
/// four times per pixel of length, so no slope leaves gaps; points on the
/// right or bottom border belong to the last pixel.
pub(crate) fn segment(img: &mut RgbImage, a: Pixel, b: Pixel, c: Rgb<u8>) {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let len = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt();
    if !len.is_finite() || w < 1.0 || h < 1.0 {
        return;
    }
    let n = (len * 4.0).ceil().clamp(1.0, 1.0e6) as usize;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (x, y) = (a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
        let (xi, yi) = (x.floor().min(w - 1.0), y.floor().min(h - 1.0));
        if xi >= 0.0 && yi >= 0.0 && x <= w && y <= h {
            img.put_pixel(xi as u32, yi as u32, c);
        }
    }
}

/// Consecutive points joined by [`segment`]s (a curve drawn as chords,
/// e.g. a straight model line as a lens bends it).
pub(crate) fn polyline(img: &mut RgbImage, points: &[Pixel], c: Rgb<u8>) {
    for w in points.windows(2) {
        segment(img, w[0], w[1], c);
    }
}

/// 3 x 5 glyphs for labels like `4.07 m 0.44 x 0.30`: each row is 3 bits, left to right.
fn glyph(ch: char) -> Option<[u8; 5]> {
    Some(match ch {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        'm' => [0b000, 0b000, 0b111, 0b111, 0b101],
        'x' => [0b000, 0b101, 0b010, 0b101, 0b000],
        '?' => [0b111, 0b001, 0b011, 0b000, 0b010],
        ' ' => [0; 5],
        _ => return None,
    })
}

/// Write `text` with its top-left corner at `(x, y)`, each glyph pixel a
/// `scale` x `scale` square, on a dark backing so it reads on any frame.
/// Characters without a glyph are drawn as `?`.
pub(crate) fn text(img: &mut RgbImage, x: i64, y: i64, s: &str, scale: u32, c: Rgb<u8>) {
    let scale = scale.max(1) as i64;
    let n = s.chars().count() as i64;
    let (w, h) = (img.width() as i64, img.height() as i64);
    let mut put = |px: i64, py: i64, col: Rgb<u8>| {
        if px >= 0 && py >= 0 && px < w && py < h {
            img.put_pixel(px as u32, py as u32, col);
        }
    };
    for py in (y - scale)..(y + 6 * scale) {
        for px in (x - scale)..(x + 4 * n * scale) {
            put(px, py, Rgb([0, 0, 0]));
        }
    }
    for (i, ch) in s.chars().enumerate() {
        let g = glyph(ch).or_else(|| glyph('?')).unwrap_or([0; 5]);
        let gx = x + 4 * scale * i as i64;
        for (row, bits) in g.iter().enumerate() {
            for col in 0..3 {
                if bits & (0b100 >> col) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            put(gx + col * scale + dx, y + row as i64 * scale + dy, c);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horizontal_segment_sets_exactly_its_pixels() {
        let mut img = RgbImage::new(10, 5);
        let red = Rgb([255, 0, 0]);
        segment(
            &mut img,
            Pixel { x: 1.5, y: 2.5 },
            Pixel { x: 6.5, y: 2.5 },
            red,
        );
        let set: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| **p == red)
            .map(|(x, y, _)| (x, y))
            .collect();
        assert_eq!(set, (1..=6).map(|x| (x, 2)).collect::<Vec<_>>());
    }

    #[test]
    fn drawing_outside_the_image_is_clipped_not_a_panic() {
        let mut img = RgbImage::new(4, 4);
        segment(
            &mut img,
            Pixel { x: -100.0, y: -3.0 },
            Pixel { x: 100.0, y: 50.0 },
            Rgb([1, 2, 3]),
        );
        segment(
            &mut img,
            Pixel {
                x: f64::NAN,
                y: 0.0,
            },
            Pixel { x: 1.0, y: 1.0 },
            Rgb([1, 2, 3]),
        );
        polyline(
            &mut img,
            &[
                Pixel { x: -5.0, y: -5.0 },
                Pixel { x: 50.0, y: -5.0 },
                Pixel { x: 50.0, y: 50.0 },
            ],
            Rgb([9, 9, 9]),
        );
        text(&mut img, -3, 2, "4.07 m", 2, Rgb([255, 255, 255]));
    }

    #[test]
    fn text_draws_the_glyph_bits() {
        let mut img = RgbImage::new(20, 10);
        let w = Rgb([255, 255, 255]);
        text(&mut img, 2, 2, "1", 1, w);
        // '1' = 010 / 110 / 010 / 010 / 111
        let on = |x, y| *img.get_pixel(x, y) == w;
        assert!(on(3, 2) && !on(2, 2) && !on(4, 2));
        assert!(on(2, 3) && on(3, 3));
        assert!(on(2, 6) && on(3, 6) && on(4, 6));
    }
}
