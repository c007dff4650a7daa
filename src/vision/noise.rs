//! The frame's own sensor noise, measured, so that edge thresholds follow the
//! sensor instead of levels tuned to one camera.
//!
//! Immerkær's estimator (*Fast noise variance estimation*, CVIU 64(2),
//! 1996): the mask `[1 -2 1; -2 4 -2; 1 -2 1]` is the difference of two
//! Laplacians, which cancels any locally planar image (shading, blur, smooth
//! gradients), so what it responds to is noise and edges. On white noise of
//! standard deviation `sigma` its response has standard deviation `6 sigma`
//! (the mask's squared weights sum to 36). Immerkær averages the absolute
//! response; here the *median* is taken, as edges and texture are a minority
//! of pixels in any frame a robot sees and the median ignores them:
//! `sigma = median |r| / (0.6745 * 6)` (0.6745: the median of `|z|` for a
//! standard normal `z`). Each of R, G and B is measured and the mean of the
//! three returned; every fourth row is enough (over 70,000 samples on a
//! 646 x 486 frame).

use image::RgbImage;

/// Rows between the rows sampled.
const ROW_STEP: usize = 4;

/// The mask's largest response on 8-bit samples: 16 x 255.
const MAX_RESPONSE: usize = 16 * 255;

/// The standard deviation of the frame's noise, grey levels (0 for a frame
/// under 3 x 3 pixels, or a flat one).
pub fn noise_sigma(img: &RgbImage) -> f64 {
    let (w, h) = (img.width() as usize, img.height() as usize);
    if w < 3 || h < 3 {
        return 0.0;
    }
    let raw = img.as_raw();
    let mut sigma = 0.0;
    let mut hist = vec![0u32; MAX_RESPONSE + 1];
    for ch in 0..3 {
        hist.iter_mut().for_each(|c| *c = 0);
        let mut n = 0u64;
        let px = |x: usize, y: usize| raw[3 * (y * w + x) + ch] as i32;
        for y in (1..h - 1).step_by(ROW_STEP) {
            for x in 1..w - 1 {
                let corners =
                    px(x - 1, y - 1) + px(x + 1, y - 1) + px(x - 1, y + 1) + px(x + 1, y + 1);
                let edges = px(x, y - 1) + px(x - 1, y) + px(x + 1, y) + px(x, y + 1);
                let r = corners - 2 * edges + 4 * px(x, y);
                hist[r.unsigned_abs() as usize] += 1;
                n += 1;
            }
        }
        sigma += median_of(&hist, n) / (0.6745 * 6.0);
    }
    sigma / 3.0
}

/// The median of the values counted in `hist` (`n` in all), interpolated
/// within its bin as for a continuous variable (integer responses of low
/// noise sit on a few bins: `0.4` and `0.6` of one bin are different noise).
/// A median in bin 0 is 0: most of the frame is exactly planar.
fn median_of(hist: &[u32], n: u64) -> f64 {
    let half = n as f64 / 2.0;
    let mut below = 0u64;
    for (v, &c) in hist.iter().enumerate() {
        let c = c as u64;
        if c > 0 && (below + c) as f64 >= half {
            if v == 0 {
                return 0.0;
            }
            // Bin `v` covers [v - 0.5, v + 0.5).
            return v as f64 - 0.5 + (half - below as f64) / c as f64;
        }
        below += c;
    }
    0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame of a smooth ramp plus a step edge, with Gaussian noise of
    /// `sigma` from a fixed seed (Box-Muller over a xorshift).
    fn frame(sigma: f64, seed: u64) -> RgbImage {
        let mut s = seed;
        let mut uniform = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        RgbImage::from_fn(320, 240, |x, y| {
            let base = 60.0 + 0.3 * x as f64 + 0.2 * y as f64 + if x > 160 { 50.0 } else { 0.0 };
            let mut px = [0u8; 3];
            for p in &mut px {
                let (u1, u2) = (uniform().max(1e-12), uniform());
                let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
                *p = (base + sigma * z).round().clamp(0.0, 255.0) as u8;
            }
            image::Rgb(px)
        })
    }

    #[test]
    fn measures_the_noise_that_was_added() {
        // Rounding to 8 bits adds uniform noise of 1/sqrt(12) = 0.29 levels.
        for sigma in [2.0, 4.0, 8.0] {
            let got = noise_sigma(&frame(sigma, 7));
            let want = (sigma * sigma + 1.0 / 12.0).sqrt();
            assert!((got - want).abs() < 0.08 * want, "sigma {sigma}: got {got}");
        }
    }

    #[test]
    fn shading_and_an_edge_are_not_noise() {
        // What is left is the rounding of the ramp to 8 bits (0.29 levels).
        let got = noise_sigma(&frame(0.0, 1));
        assert!(got < 0.4, "{got}");
    }

    #[test]
    fn tiny_and_flat_frames() {
        assert_eq!(noise_sigma(&RgbImage::new(2, 2)), 0.0);
        assert_eq!(noise_sigma(&RgbImage::new(10, 10)), 0.0);
    }
}
