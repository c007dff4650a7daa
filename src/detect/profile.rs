//! Colour profiles of a frame across a candidate obstacle: the model-guided
//! search for edges the line finder missed.
//!
//! The thesis (V.A) says to focus the search for an obstacle where the model
//! predicts it cannot be explained. Between two found sides of a box, the
//! box's base is a horizontal colour step, however faint: on a glossy floor
//! the floor mirrors the box, so the grey level barely changes (8-15 levels
//! spread over a few rows) while the colour does (brown cardboard against its
//! paler, bluer reflection). Averaging each row over the columns between the
//! sides takes the sensor noise down by the square root of the width (a
//! 40 px wide box: from sigma 2 to 0.3 grey levels), so such a step stands
//! clear of noise even where no single pixel's gradient does.
//!
//! Rows are top-origin; a step "at row k" lies between rows k - 1 and k, at
//! the continuous coordinate y = k (as edges do in [`crate::vision`]).

use crate::thresholds::ObstacleThresholds;
use image::RgbImage;

/// Mean colour of each row `y0 .. y1` over columns `x0 .. x1` (clamped to
/// the frame), as `[r, g, b]` in grey levels. Empty when the span is empty.
pub(crate) fn row_means(
    frame: &RgbImage,
    x0: usize,
    x1: usize,
    y0: usize,
    y1: usize,
) -> Vec<[f64; 3]> {
    let (w, h) = (frame.width() as usize, frame.height() as usize);
    let (x1, y1) = (x1.min(w), y1.min(h));
    if x0 >= x1 || y0 >= y1 {
        return Vec::new();
    }
    let raw = frame.as_raw();
    let n = (x1 - x0) as f64;
    (y0..y1)
        .map(|y| {
            if y + PREFETCH_ROWS < y1 {
                let ahead = y + PREFETCH_ROWS;
                prefetch(raw, 3 * (ahead * w + x0), 3 * (ahead * w + x1));
            }
            let s = channel_sums(&raw[3 * (y * w + x0)..3 * (y * w + x1)]);
            [s[0] as f64 / n, s[1] as f64 / n, s[2] as f64 / n]
        })
        .collect()
}

/// How many rows ahead the profiles ask for the frame's bytes. A profile
/// reads a short run of each of a few hundred rows, one frame row (about
/// 2 kB) apart: too far apart for the hardware to see a stream, so each
/// row's first load waited for memory (the frame left the caches during
/// labelling). Asking a few rows ahead overlaps those waits.
const PREFETCH_ROWS: usize = 8;

/// Ask for the cache lines holding bytes `start .. end` of `bytes` (a hint:
/// it changes no result). On x86-64 with SSE's `prefetcht0` (baseline
/// there); nothing elsewhere.
#[inline(always)]
fn prefetch(bytes: &[u8], start: usize, end: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        // The line holding `start`, then each later line that begins before
        // `end`. Offsets, not slices: this runs for every row of every
        // profile (about 10,000 a frame), and the slicing's bounds checks
        // were most of its instructions.
        let end = end.min(bytes.len());
        let mut i = start;
        while i < end {
            // SAFETY: SSE is part of x86-64; `i < end <= bytes.len()`, so the
            // pointer is inside `bytes`, and a prefetch neither faults nor
            // changes memory.
            unsafe {
                std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
                    bytes.as_ptr().add(i) as *const i8,
                )
            };
            i = (i & !63) + 64;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (bytes, start, end);
}

/// The R, G and B sums of a run of packed RGB pixels (exact integers).
/// On x86-64, sixteen pixels (48 bytes, three 16-byte blocks) at a time
/// with SSE2 (baseline there): each block masked to one channel's bytes
/// (byte `j` of block `v` is channel `(16 v + j) % 3`) and summed by
/// `psadbw`; the rest pixel by pixel. Most runs are a box's width, a few
/// dozen to a few hundred pixels, where a plain loop costs a cycle a byte.
fn channel_sums(px: &[u8]) -> [u64; 3] {
    if px.len() < 48 {
        return channel_sums_plain(px, [0; 3]);
    }
    let mut s = [0u64; 3];
    #[cfg(target_arch = "x86_64")]
    let px = {
        use std::arch::x86_64::*;
        let mut blocks = px.chunks_exact(48);
        // SAFETY: SSE2 is part of x86-64; every load reads 16 bytes of a
        // 48-byte chunk (unaligned), the masks are 16-byte arrays.
        unsafe {
            let masks: [[__m128i; 3]; 3] = std::array::from_fn(|c| {
                std::array::from_fn(|v| {
                    _mm_loadu_si128(CHANNEL_MASKS[c][v].as_ptr() as *const __m128i)
                })
            });
            let zero = _mm_setzero_si128();
            let mut acc = [zero; 3];
            for b in blocks.by_ref() {
                let v: [__m128i; 3] = std::array::from_fn(|k| {
                    _mm_loadu_si128(b.as_ptr().add(16 * k) as *const __m128i)
                });
                for c in 0..3 {
                    for k in 0..3 {
                        let sad = _mm_sad_epu8(_mm_and_si128(v[k], masks[c][k]), zero);
                        acc[c] = _mm_add_epi64(acc[c], sad);
                    }
                }
            }
            for c in 0..3 {
                let mut lanes = [0u64; 2];
                _mm_storeu_si128(lanes.as_mut_ptr() as *mut __m128i, acc[c]);
                s[c] = lanes[0] + lanes[1];
            }
        }
        blocks.remainder()
    };
    channel_sums_plain(px, s)
}

/// [`channel_sums`] pixel by pixel, added to `s`.
fn channel_sums_plain(px: &[u8], mut s: [u64; 3]) -> [u64; 3] {
    for p in px.chunks_exact(3) {
        s[0] += p[0] as u64;
        s[1] += p[1] as u64;
        s[2] += p[2] as u64;
    }
    s
}

/// `CHANNEL_MASKS[c][v]`: 0xff at the bytes of 16-byte block `v` of a
/// 48-byte run of packed RGB that belong to channel `c`.
#[cfg(target_arch = "x86_64")]
const CHANNEL_MASKS: [[[u8; 16]; 3]; 3] = {
    let mut m = [[[0u8; 16]; 3]; 3];
    let mut i = 0;
    while i < 48 {
        m[i % 3][i / 16][i % 16] = 0xff;
        i += 1;
    }
    m
};

/// Mean colour of each column `x0 .. x1` over rows `y0 .. y1` (clamped).
pub(crate) fn column_means(
    frame: &RgbImage,
    x0: usize,
    x1: usize,
    y0: usize,
    y1: usize,
) -> Vec<[f64; 3]> {
    let (w, h) = (frame.width() as usize, frame.height() as usize);
    let (x1, y1) = (x1.min(w), y1.min(h));
    if x0 >= x1 || y0 >= y1 {
        return Vec::new();
    }
    let raw = frame.as_raw();
    // One accumulator per byte of the span (a flat loop vectorises), in
    // 16-bit lanes, twice as many to a vector as 32-bit ones: up to
    // `U16_ROWS` rows of bytes fit, then they are added into 32-bit sums.
    let span = 3 * (x1 - x0);
    let mut s = vec![0u32; span];
    let mut part = vec![0u16; span];
    let mut y = y0;
    while y < y1 {
        let end = (y + U16_ROWS).min(y1);
        for r in y..end {
            if r + PREFETCH_ROWS < y1 {
                let ahead = r + PREFETCH_ROWS;
                prefetch(raw, 3 * (ahead * w + x0), 3 * (ahead * w + x1));
            }
            let row = &raw[3 * (r * w + x0)..3 * (r * w + x1)];
            for (acc, &b) in part.iter_mut().zip(row) {
                *acc += b as u16;
            }
        }
        for (acc, p) in s.iter_mut().zip(part.iter_mut()) {
            *acc += *p as u32;
            *p = 0;
        }
        y = end;
    }
    let n = (y1 - y0) as f64;
    s.chunks_exact(3)
        .map(|a| [a[0] as f64 / n, a[1] as f64 / n, a[2] as f64 / n])
        .collect()
}

/// Rows of bytes whose sum fits a 16-bit lane: 257 x 255 = 65535.
const U16_ROWS: usize = (u16::MAX / u8::MAX as u16) as usize + 1;

/// A colour step in a profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Step {
    /// Where it lies, in profile coordinates (between samples `k - 1` and
    /// `k` is `k`), refined to a fraction of a sample.
    pub(crate) at: f64,
    /// Euclidean RGB distance between the means of the `window` samples
    /// before and after it, grey levels.
    pub(crate) strength: f64,
}

/// Strength of the step at every boundary `k` in `window ..= len - window`
/// (index `k - window` of the result). The raw step `D(k)` is the RGB
/// difference between the mean of samples `k .. k + window` and of `k -
/// window .. k`: a window of a few samples measures a blurred step at full
/// height, and a one-sample line (a tile seam) at a fraction of its contrast.
/// But a smooth shading ramp (light pooling on a glossy floor) also gives a
/// raw step, of `window` times its slope. So the strength is the raw step
/// less the smaller of the raw steps one window before and after, `|D(k)| -
/// min(|D(k - window)|, |D(k + window)|)`: a ramp scores zero, and a sharp
/// step its full contrast as long as one side of it is flat: an obstacle's
/// edge bounds its uniform face, even where the other side is a shading ramp
/// (the floor's reflection of the box, brightening away from its base).
/// Where a neighbouring window falls off the profile, its term is zero.
/// How far past a step found in a row profile the next search starts, rows:
/// one row past the step's peak boundary, plus the half row by which its
/// refined position may lie before that peak ([`Steps::strongest`]
/// moves it by at most 0.5). Derived from the profile, not a detection
/// threshold: the same step is never found twice.
pub(crate) const PAST_STEP_ROWS: f64 = 1.5;

/// The mean colour of each row between two sides (inset), rows `y0 .. y1`.
pub(crate) struct Rows {
    y0: usize,
    /// Rows in the profile.
    len: usize,
    steps: Steps,
    window: usize,
}

impl Rows {
    pub(crate) fn new(
        frame: &RgbImage,
        left: f64,
        right: f64,
        y0: f64,
        y1: f64,
        t: &ObstacleThresholds,
    ) -> Option<Rows> {
        let (x0, x1) = (
            (left + t.profile_inset_px).ceil(),
            (right - t.profile_inset_px).floor(),
        );
        if !(x1 - x0 >= 1.0 && y1 > y0) {
            return None;
        }
        let window = t.profile_window_px.max(1.0) as usize;
        let y0 = (y0.floor() as isize - window as isize).max(0) as usize;
        let y1 = y1.ceil().max(0.0) as usize + window;
        let means = row_means(frame, x0 as usize, x1 as usize, y0, y1);
        Some(Rows {
            y0,
            len: means.len(),
            steps: Steps::new(&means, window),
            window,
        })
    }

    /// The first step at rows `lo ..= hi` (image rows) at least `min` strong,
    /// taken at its peak (the strongest within the profile window after the
    /// first row that reaches `min`: a blurred step rises over a few rows).
    pub(crate) fn first(&self, lo: f64, hi: f64, min: f64) -> Option<(f64, f64)> {
        let s = self.steps.strengths();
        let w = self.window;
        let rel = |y: f64| (y.max(0.0) as usize).saturating_sub(self.y0);
        let first = rel(lo.ceil()).max(w);
        let last = rel(hi.floor()).min(self.len.saturating_sub(w));
        let k0 = (first..=last).find(|&k| s[k - w] >= min)?;
        self.strongest(
            (self.y0 + k0) as f64,
            (self.y0 + (k0 + 2 * w).min(last)) as f64,
            min,
        )
    }

    /// A box's candidate tops, lowest first, once each: the side pieces'
    /// tops (those at least `top_gap_min_px` above `below`) that have a
    /// colour step within `side_tolerance_px`. A piece above the box's own
    /// top is a collinear line of something behind the box; a piece starting
    /// where a baseboard behind the box broke the side has the uniform face,
    /// no step, between the sides.
    pub(crate) fn tops(
        &self,
        tops: impl Iterator<Item = f64>,
        below: f64,
        t: &ObstacleThresholds,
    ) -> Vec<f64> {
        let mut v: Vec<f64> = tops
            .filter(|&y| y + t.top_gap_min_px < below)
            .filter_map(|y| {
                self.strongest(
                    y - t.side_tolerance_px,
                    y + t.side_tolerance_px,
                    t.base_step_min,
                )
            })
            .map(|s| s.0)
            .collect();
        v.sort_by(|a, b| b.total_cmp(a));
        v.dedup();
        v
    }

    /// Every step at rows `lo ..= hi` at least `min` strong, top to bottom,
    /// each at its peak ([`Rows::first`] again past each).
    pub(crate) fn steps(&self, lo: f64, hi: f64, min: f64) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let mut y = lo;
        while let Some((f, s)) = self.first(y, hi, min) {
            out.push((f, s));
            // Always forward (see the top face band's search in `complete`).
            y = f.max(y) + PAST_STEP_ROWS;
        }
        out
    }

    /// The strongest step at rows `lo ..= hi` (image rows), if at least `min` strong.
    pub(crate) fn strongest(&self, lo: f64, hi: f64, min: f64) -> Option<(f64, f64)> {
        let rel = |y: f64| (y.max(0.0) as usize).saturating_sub(self.y0);
        self.steps
            .strongest(rel(lo.floor()), rel(hi.ceil()))
            .filter(|s| s.strength >= min)
            .map(|s| (self.y0 as f64 + s.at, s.strength))
    }
}

#[cfg(test)]
pub(crate) fn step_strengths(profile: &[[f64; 3]], window: usize) -> Vec<f64> {
    Steps::new(profile, window).strength
}

/// The strongest step at a boundary in `lo ..= hi` (profile coordinates),
/// if any boundary there can be measured ([`Steps::strongest`]).
#[cfg(test)]
pub(crate) fn strongest_step(
    profile: &[[f64; 3]],
    window: usize,
    lo: usize,
    hi: usize,
) -> Option<Step> {
    Steps::new(profile, window).strongest(lo, hi)
}

/// How many pixels, along a row and down a column, share one colour sample
/// in a JPEG with 4:2:0 chroma (most cameras' encoders, and PIL's).
const CHROMA_SUBSAMPLING: usize = 2;

/// The colour of each sample without its grey: `p - mean(p) (1, 1, 1)`. It
/// is a function of the channels' differences alone (`R - G`, `B - G`),
/// which in a JPEG depend on its two chroma planes only (`R - G = 2.116 Cr +
/// 0.344 Cb`, `B - G = 2.116 Cb + 0.714 Cr`): all of it is at the chroma's
/// resolution.
fn chroma(profile: &[[f64; 3]]) -> Vec<[f64; 3]> {
    profile
        .iter()
        .map(|p| {
            let grey = (p[0] + p[1] + p[2]) / 3.0;
            [p[0] - grey, p[1] - grey, p[2] - grey]
        })
        .collect()
}

/// A profile's raw steps and step strengths ([`step_strengths`]), computed
/// once for the several searches a box makes over the same profile.
#[derive(Debug, Clone)]
pub(crate) struct Steps {
    window: usize,
    /// Samples in the profile.
    len: usize,
    /// `|D(k)|` at index `k - window`.
    raw: Vec<f64>,
    /// The strength at index `k - window`: the raw step less the smaller of
    /// its neighbours a window away, or its colour read with longer windows
    /// where that is stronger (see `Steps::new`).
    strength: Vec<f64>,
}

impl Steps {
    pub(crate) fn new(profile: &[[f64; 3]], window: usize) -> Steps {
        let w = window.max(1);
        let raw = raw_steps(profile, w);
        let n = raw.len();
        // Raw steps are never negative, so where a neighbouring window falls
        // off the profile the smaller term is that zero.
        let mut strength = raw.clone();
        if n > 2 * w {
            let inner = strength[w..n - w].iter_mut().zip(&raw).zip(&raw[2 * w..]);
            for ((s, &before), &after) in inner {
                *s -= before.min(after);
            }
        }
        // The step's colour read with windows twice as long, where that
        // reads stronger. A frame decoded from a JPEG holds its colour at
        // half the rows and columns (4:2:0 chroma), and the decoder's
        // interpolation spreads a colour step over 4 px, past windows of 3
        // beside it: a brown face over its bluer reflection, a box's colour
        // against the floor's, lost half their step. Only the colour part
        // (see [`chroma`]) is read with the long windows, so edges a few
        // rows apart stay apart in luma; a step between flat shades reads
        // the same with either.
        let wc = CHROMA_SUBSAMPLING * w;
        let colour = raw_steps(&chroma(profile), wc);
        let nc = colour.len();
        if nc > 2 * wc {
            let s: Vec<f64> = (wc..nc - wc)
                .map(|j| colour[j] - colour[j - wc].min(colour[j + wc]))
                .collect();
            // Only at the colour step's own row: its long windows still see
            // it from up to `wc - 1` rows away (a flank of 1/6 to 5/6 of
            // it), and a flank is no step (it put a box's top 3 rows low,
            // where a search began below the top).
            let reach = wc - 1;
            for (m, &v) in s.iter().enumerate() {
                let near = &s[m.saturating_sub(reach)..(m + reach + 1).min(s.len())];
                if near.iter().all(|&u| u <= v) {
                    // Boundary `k = m + 2 wc`, at index `k - w` of `strength`.
                    let i = m + 2 * wc - w;
                    strength[i] = strength[i].max(v);
                }
            }
        }
        Steps {
            window: w,
            len: profile.len(),
            raw,
            strength,
        }
    }

    /// The strength of every measurable boundary, boundary `k` at index `k - window`.
    pub(crate) fn strengths(&self) -> &[f64] {
        &self.strength
    }

    /// The strongest step at a boundary in `lo ..= hi` (profile
    /// coordinates), if any boundary there can be measured. The position is
    /// refined by a parabola through the peak and its neighbours.
    pub(crate) fn strongest(&self, lo: usize, hi: usize) -> Option<Step> {
        let (s, raw, window, len) = (&self.strength, &self.raw, self.window, self.len);
        let first = lo.max(window);
        let last = hi.min(len.saturating_sub(window));
        if s.is_empty() || first > last {
            return None;
        }
        let idx = |k: usize| k - window;
        let mut best = first;
        for k in first..=last {
            if s[idx(k)] > s[idx(best)] {
                best = k;
            }
        }
        let v = s[idx(best)];
        // The position from the raw steps (the correction is not symmetric
        // about a blurred step): their peak within a window of the corrected
        // one, then a parabola through it and its neighbours.
        let (a0, b0) = (
            best.saturating_sub(window - 1).max(window),
            (best + window - 1).min(len - window),
        );
        let mut peak = best;
        for k in a0..=b0 {
            if raw[idx(k)] > raw[idx(peak)] {
                peak = k;
            }
        }
        let mut at = peak as f64;
        if peak > window && peak < len - window {
            let (a, c, m) = (raw[idx(peak - 1)], raw[idx(peak + 1)], raw[idx(peak)]);
            let denom = a - 2.0 * m + c;
            if denom < 0.0 {
                at += (0.5 * (a - c) / denom).clamp(-0.5, 0.5);
            }
        }
        Some(Step { at, strength: v })
    }
}

/// `|D(k)|` for every boundary `k` in `window ..= len - window` (index `k - window`).
fn raw_steps(profile: &[[f64; 3]], w: usize) -> Vec<f64> {
    if profile.len() < 2 * w {
        return Vec::new();
    }
    // Running sums: the sum of samples `0 .. i` at `i`.
    // Collected, not pushed: with a push per sample (which may reallocate)
    // the running sum lived on the stack, and each addition waited on the
    // store of the one before (the hottest spot of `Steps::new` in perf).
    let mut acc = [0.0f64; 3];
    let cum: Vec<[f64; 3]> = std::iter::once(acc)
        .chain(profile.iter().map(|p| {
            acc = [acc[0] + p[0], acc[1] + p[1], acc[2] + p[2]];
            acc
        }))
        .collect();
    // The mean of the window of samples `j .. j + w` at `j`: each window is
    // the one after one boundary and before another, so each mean is
    // divided out once, not twice.
    let wf = w as f64;
    let means: Vec<[f64; 3]> = cum[w..]
        .iter()
        .zip(&cum)
        .map(|(b, a)| [(b[0] - a[0]) / wf, (b[1] - a[1]) / wf, (b[2] - a[2]) / wf])
        .collect();
    // Boundary `k` has the window `k - w` before it and `k` after it.
    means
        .iter()
        .zip(&means[w..])
        .map(|(before, after)| {
            let d = [
                after[0] - before[0],
                after[1] - before[1],
                after[2] - before[2],
            ];
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_between_two_colours_is_found_where_it_is() {
        // Rows 0..20 brown, 20..40 a paler, bluer reflection: a grey step of
        // only 8 levels, a colour step of 20.
        let mut p = vec![[105.0, 81.0, 56.0]; 20];
        p.extend(vec![[105.0, 90.0, 74.0]; 20]);
        let s = strongest_step(&p, 3, 0, 40).unwrap();
        assert_eq!(s.at, 20.0);
        // The windows beside a clean step see no change: full contrast.
        let full = (81.0f64 + 324.0).sqrt();
        assert!((s.strength - full).abs() < 1e-9);
        // Outside the searched span it is not found (the colour's longer
        // windows see it from there, but only its own row counts).
        let s = strongest_step(&p, 3, 25, 40).unwrap();
        assert!(s.strength < 1e-9, "{}", s.strength);
    }

    #[test]
    fn a_colour_step_through_jpeg_chroma_keeps_its_strength() {
        // Grey (100, 100, 100) over a blue of the same luma (80, 100, 152.5):
        // all of the step is colour, which a JPEG with 4:2:0 chroma holds
        // one sample for rows 20 and 21 and interpolates back, so the step
        // at row 21 ramps over rows 19 .. 23 in every channel.
        let (grey, blue) = ([100.0, 100.0, 100.0], [80.0, 100.0, 152.5]);
        let p: Vec<[f64; 3]> = (0..40)
            .map(|y| {
                let u = ((y as f64 - 19.0) / 4.0).clamp(0.0, 1.0);
                std::array::from_fn(|c| grey[c] + (blue[c] - grey[c]) * u)
            })
            .collect();
        let full = (20.0f64 * 20.0 + 52.5 * 52.5).sqrt();
        // Windows of 3 beside it read 0.58 of it (0.67 less the ramp's
        // continuation); the colour's windows of 6 read 0.79.
        let s = strongest_step(&p, 3, 0, 40).unwrap();
        assert!((s.at - 21.0).abs() <= 1.5, "{s:?}");
        assert!(s.strength > 0.7 * full, "{} of {full}", s.strength);
        // Shading that changes the colour as much over 16 rows is no step.
        let ramp: Vec<[f64; 3]> = (0..40)
            .map(|y| {
                let u = ((y as f64 - 12.0) / 16.0).clamp(0.0, 1.0);
                std::array::from_fn(|c| grey[c] + (blue[c] - grey[c]) * u)
            })
            .collect();
        let r = strongest_step(&ramp, 3, 0, 40).unwrap();
        assert!(r.strength < 0.4 * full, "{} of {full}", r.strength);
        // A clean step is one step: its flanks are not (the colour's long
        // windows still see it from 5 rows away, a sixth of it at least).
        let clean: Vec<[f64; 3]> = (0..40).map(|y| if y < 20 { grey } else { blue }).collect();
        let s = step_strengths(&clean, 3);
        for k in (14..18).chain(23..27) {
            assert!(s[k - 3] < 1e-9, "boundary {k}: {}", s[k - 3]);
        }
        assert!((s[20 - 3] - full).abs() < 1e-9);
    }

    #[test]
    fn a_thin_line_is_weaker_than_a_step_of_the_same_contrast() {
        let mut p = vec![[150.0, 150.0, 150.0]; 40];
        p[10] = [120.0, 120.0, 120.0]; // a tile seam: one dark row
        for q in p.iter_mut().skip(30) {
            *q = [120.0, 120.0, 120.0]; // a real step, same contrast
        }
        let s = strongest_step(&p, 3, 0, 40).unwrap();
        assert_eq!(s.at, 30.0);
        let seam = step_strengths(&p, 3)[10 - 3];
        assert!(seam < s.strength / 2.0, "{seam} vs {}", s.strength);
    }

    #[test]
    fn a_smooth_ramp_is_no_step() {
        // Floor brightening by 2 levels a row (light pooling on a glossy floor):
        // a raw 3-row step of 6 levels per channel, but no edge anywhere.
        let p: Vec<[f64; 3]> = (0..40).map(|i| [100.0 + 2.0 * i as f64; 3]).collect();
        let s = step_strengths(&p, 3);
        assert!(s[3..s.len() - 3].iter().all(|v| v.abs() < 1e-9), "{s:?}");
        // A step of 10 on top of the ramp still stands out at its full height.
        let q: Vec<[f64; 3]> = p
            .iter()
            .enumerate()
            .map(|(i, v)| if i >= 20 { [v[0] + 10.0; 3] } else { *v })
            .collect();
        let st = strongest_step(&q, 3, 0, 40).unwrap();
        assert_eq!(st.at, 20.0);
        assert!(st.strength > 10.0 * 3f64.sqrt() - 1e-6, "{}", st.strength);
    }

    #[test]
    fn sub_pixel_position_of_a_blurred_step() {
        // A linear ramp from row 18 to 23 centred on 20.5.
        let p: Vec<[f64; 3]> = (0..40)
            .map(|i| {
                let t = ((i as f64 + 0.5 - 20.5) / 5.0 + 0.5).clamp(0.0, 1.0);
                let v = 100.0 + 60.0 * t;
                [v, v, v]
            })
            .collect();
        let s = strongest_step(&p, 3, 0, 40).unwrap();
        assert!((s.at - 20.5).abs() < 0.3, "{}", s.at);
    }

    /// The blocked sums equal pixel-by-pixel sums for every run length
    /// around the 16-pixel blocks, every phase, saturated bytes included.
    #[test]
    fn channel_sums_equal_plain_sums() {
        let mut bytes: Vec<u8> = (0..3 * 100u32).map(|i| (i * 37 % 251) as u8).collect();
        bytes[40..90].iter_mut().for_each(|b| *b = 255);
        for start in 0..3 {
            for n in 0..90 {
                let px = &bytes[3 * start..3 * (start + n)];
                let mut want = [0u64; 3];
                for p in px.chunks_exact(3) {
                    for c in 0..3 {
                        want[c] += p[c] as u64;
                    }
                }
                assert_eq!(channel_sums(px), want, "start {start}, {n} pixels");
            }
        }
    }

    #[test]
    fn means_over_a_frame_region() {
        let mut f = RgbImage::new(10, 6);
        for y in 0..6 {
            for x in 0..10 {
                f.put_pixel(x, y, image::Rgb([(10 * x) as u8, (10 * y) as u8, 7]));
            }
        }
        let r = row_means(&f, 2, 6, 1, 3);
        assert_eq!(r, vec![[35.0, 10.0, 7.0], [35.0, 20.0, 7.0]]);
        let c = column_means(&f, 8, 20, 0, 6);
        assert_eq!(c, vec![[80.0, 25.0, 7.0], [90.0, 25.0, 7.0]]);
        assert!(row_means(&f, 5, 5, 0, 6).is_empty());
        assert!(strongest_step(&r, 3, 0, 2).is_none());
    }
}
