//! The page's thumbnails: a frame shrunk with the triangle (bilinear)
//! filter, the pixels `image::imageops::resize(.., FilterType::Triangle)`
//! gives, byte for byte (the same weights and the same `f32` sums, taken in
//! the same order), a few times faster: the crate's generic version reads
//! the image pixel by pixel through checked accessors, column by column,
//! and took a fifth of a run's time with the page on (issue 27). Here each
//! pass runs along rows of bytes, where the compiler vectorises it.

use image::RgbImage;

/// The input pixels that make one output pixel along one axis: from
/// `left`, one weight each (normalised to sum to one).
struct Taps {
    left: usize,
    weights: Vec<f32>,
}

/// The triangle kernel, as the image crate writes it.
fn triangle(x: f32) -> f32 {
    if x.abs() < 1.0 { 1.0 - x.abs() } else { 0.0 }
}

/// The image crate's bounds: `min` below, `max` above, else `a`.
fn clamp<N: PartialOrd>(a: N, min: N, max: N) -> N {
    if a < min {
        min
    } else if a > max {
        max
    } else {
        a
    }
}

/// The taps of each of `output` pixels sampling `input` ones (the image
/// crate's `horizontal_sample` and `vertical_sample`, with the triangle's
/// support of one pixel).
fn taps(input: u32, output: u32) -> Vec<Taps> {
    let ratio = input as f32 / output as f32;
    let sratio = if ratio < 1.0 { 1.0 } else { ratio };
    let support = 1.0 * sratio;
    (0..output)
        .map(|o| {
            let centre = (o as f32 + 0.5) * ratio;
            let left = clamp((centre - support).floor() as i64, 0, i64::from(input) - 1);
            let right = clamp((centre + support).ceil() as i64, left + 1, i64::from(input));
            // The kernel takes a pixel's centre as 0.
            let centre = centre - 0.5;
            let mut weights: Vec<f32> = (left..right)
                .map(|i| triangle((i as f32 - centre) / sratio))
                .collect();
            let mut sum = 0.0f32;
            for w in &weights {
                sum += w;
            }
            for w in &mut weights {
                *w /= sum;
            }
            Taps {
                left: left as usize,
                weights,
            }
        })
        .collect()
}

/// `image` resized to `width` x `height` with the triangle filter:
/// `image::imageops::resize(image, width, height, FilterType::Triangle)`.
pub(crate) fn shrink(image: &RgbImage, width: u32, height: u32) -> RgbImage {
    let (w, h) = image.dimensions();
    if w == 0 || h == 0 || width == 0 || height == 0 {
        return RgbImage::new(width, height);
    }
    if (w, h) == (width, height) {
        return image.clone();
    }
    let src = image.as_raw();
    let row = w as usize * 3;
    // The vertical pass first, into f32 (as the crate does): each output
    // row sums its input rows, each weighted, in order.
    let mut tmp = vec![0.0f32; row * height as usize];
    for (acc, t) in tmp.chunks_exact_mut(row).zip(taps(h, height)) {
        for (k, &wt) in t.weights.iter().enumerate() {
            let line = &src[(t.left + k) * row..][..row];
            for (a, &p) in acc.iter_mut().zip(line) {
                *a += f32::from(p) * wt;
            }
        }
    }
    // Then along each row, rounded to the nearest byte.
    let across = taps(w, width);
    // Written in place: the buffer is the output image's own.
    let mut out = RgbImage::new(width, height);
    for (dst, line) in out
        .chunks_exact_mut(width as usize * 3)
        .zip(tmp.chunks_exact(row))
    {
        for (px, t) in dst.chunks_exact_mut(3).zip(&across) {
            let mut sum = [0.0f32; 3];
            for (k, &wt) in t.weights.iter().enumerate() {
                let p = &line[(t.left + k) * 3..][..3];
                for c in 0..3 {
                    sum[c] += p[c] * wt;
                }
            }
            for c in 0..3 {
                px[c] = clamp(sum[c], 0.0, 255.0).round() as u8;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::imageops::{FilterType, resize};

    /// A frame of pseudo-random bytes with some smooth structure.
    fn frame(w: u32, h: u32, seed: u64) -> RgbImage {
        let mut s = seed;
        RgbImage::from_fn(w, h, |x, y| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let noise = (s >> 56) as u8;
            image::Rgb([
                noise,
                ((x * 7 + y * 3) % 256) as u8,
                if (x / 5 + y / 3) % 2 == 0 {
                    255
                } else {
                    noise / 4
                },
            ])
        })
    }

    #[test]
    fn shrinking_gives_the_image_crates_triangle_resize_byte_for_byte() {
        for (k, &(w, h, nw, nh)) in [
            (646, 486, 240, 180),
            (640, 480, 240, 180),
            (1920, 1080, 240, 135),
            (241, 97, 240, 96),
            (100, 37, 40, 15),
            (5, 3, 3, 2),
            (1, 1, 1, 1),
            (3, 200, 1, 67),
            (10, 10, 24, 24),
        ]
        .iter()
        .enumerate()
        {
            let img = frame(w, h, k as u64 + 1);
            let ours = shrink(&img, nw, nh);
            let theirs = resize(&img, nw, nh, FilterType::Triangle);
            assert_eq!(ours.dimensions(), theirs.dimensions());
            assert!(
                ours.as_raw() == theirs.as_raw(),
                "{w}x{h} -> {nw}x{nh}: {} of {} bytes differ",
                ours.as_raw()
                    .iter()
                    .zip(theirs.as_raw())
                    .filter(|(a, b)| a != b)
                    .count(),
                ours.as_raw().len()
            );
        }
    }
}
