//! Grey, Sobel, edge regions and the moment line fit (see the module doc of
//! `vision` for every choice made where the thesis's code is lost).

use image::{GrayImage, RgbImage};

use super::validate::{Segment, Validator};

mod coherent;
use super::{ImageLine, LineParams, Orientation, sobel};
use crate::pixel::Pixel;

/// The Sobel gradient of a grey image, for display and inspection.
/// Row-major, `width * height` values; the one-pixel border is zero.
#[derive(Debug, Clone, PartialEq)]
pub struct Gradient {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// `sqrt(dx^2 + dy^2)`, grey levels (un-normalised kernel: a step of s gives 4 s).
    pub magnitude: Vec<f32>,
    /// `atan2(dy, dx)`, radians in (-pi, pi], counter-clockwise on the screen
    /// (dy = row above minus row below, as in the thesis); 0 where the magnitude is 0.
    pub(crate) direction: Vec<f32>,
}

/// Reusable scratch buffers for line extraction: keep one per thread and
/// call [`LineExtractor::lines`] for each frame; nothing is allocated per
/// pixel, and after the first frame of a size, almost nothing per frame.
#[derive(Debug, Default, Clone)]
pub struct LineExtractor {
    /// The Sobel pass's rows (it hands each to the labelling as it makes
    /// it: no frame-sized buffer of gradients or flags).
    sobel: sobel::Scratch,
    /// The labels of the row above and of this row.
    prev: Vec<u32>,
    cur: Vec<u32>,
    parent: Vec<u32>,
    /// Columns of the edge pixels of this row and the row above.
    xs: Vec<u32>,
    xs_prev: Vec<u32>,
    /// Edge pixels in raster order, as runs of one row and one provisional
    /// label, and where each row's runs begin.
    runs: Vec<EdgeRun>,
    row_runs: Vec<RowRuns>,
    /// Each label's sum of gradient vectors (meaningful at roots).
    dirs: Vec<Dir>,
    /// Each label's region (numbered in root order), then its index in
    /// `fits` (`fit`).
    slot: Vec<u32>,
    /// Each region's pixel count, then its index among the candidates,
    /// then in `fits` (`fit`).
    region: Vec<u32>,
    /// Each region's root label, then each candidate's gradient sum.
    roots: Vec<u32>,
    cand_dirs: Vec<Dir>,
    /// Each candidate's runs with their rows, and where each candidate's begin.
    cand_runs: Vec<(u32, EdgeRun)>,
    cand_start: Vec<u32>,
    /// The packed gradient (as [`sobel::pack`]) of each edge pixel of the
    /// frame, zero elsewhere, for the validation; `w h` words, all zero
    /// between frames (`fit` clears the edge pixels it set).
    grads: Vec<u32>,
    fits: Vec<Fit>,
    /// The regrowth of wide regions (`coherent`).
    coherent: coherent::Scratch,
    /// Tests only: label with the baseline x86-64 build of the loop even on
    /// a CPU that runs [`RowLabeller::row_v3`], to hold the two equal.
    #[cfg(test)]
    portable_only: bool,
}

/// NTSC grey, `Y = 0.299 R + 0.587 G + 0.114 B`, rounded to 8 bits.
pub fn grey(img: &RgbImage) -> GrayImage {
    let (w, h) = img.dimensions();
    let mut out = vec![0u8; img.as_raw().len() / 3];
    grey_into(img.as_raw(), &mut out);
    GrayImage::from_raw(w, h, out).unwrap_or_else(|| GrayImage::new(w, h))
}

/// NTSC grey of packed RGB bytes into `out` (one byte per pixel).
fn grey_into(rgb: &[u8], out: &mut [u8]) {
    // Fixed point weights out of 2^16: 19595 + 38470 + 7471 = 65536, so white stays 255.
    #[inline(always)]
    fn y(r: u8, g: u8, b: u8) -> u8 {
        ((19595 * r as u32 + 38470 * g as u32 + 7471 * b as u32 + 32768) >> 16) as u8
    }
    let n = out.len().min(rgb.len() / 3);
    let (rgb, out) = (&rgb[..3 * n], &mut out[..n]);
    // Two pixels per 64-bit multiply: each channel pair sits in two 32-bit
    // lanes (the weighted sum stays below 2^24, so lanes never carry).
    let mut oc = out.chunks_exact_mut(2);
    let mut ic = rgb.chunks_exact(6);
    for (o, p) in oc.by_ref().zip(ic.by_ref()) {
        let lane = |a: u8, b: u8| a as u64 | ((b as u64) << 32);
        let v = lane(p[0], p[3]) * 19595
            + lane(p[1], p[4]) * 38470
            + lane(p[2], p[5]) * 7471
            + (32768 | (32768 << 32));
        o[0] = (v >> 16) as u8;
        o[1] = (v >> 48) as u8;
    }
    for (o, p) in oc
        .into_remainder()
        .iter_mut()
        .zip(ic.remainder().chunks_exact(3))
    {
        *o = y(p[0], p[1], p[2]);
    }
}

/// The Sobel gradient image (magnitude and direction) of `grey`.
pub fn gradient(grey: &GrayImage) -> Gradient {
    let (w, h) = (grey.width() as usize, grey.height() as usize);
    let n = w * h;
    let mut magnitude = vec![0f32; n];
    let mut direction = vec![0f32; n];
    if w >= 3 && h >= 3 {
        let g = grey.as_raw();
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let (dx, dy) = sobel_at(g, w, y * w + x);
                let i = y * w + x;
                magnitude[i] = ((dx * dx + dy * dy) as f32).sqrt();
                direction[i] = if dx == 0 && dy == 0 {
                    0.0
                } else {
                    (dy as f32).atan2(dx as f32)
                };
            }
        }
    }
    Gradient {
        width: grey.width(),
        height: grey.height(),
        magnitude,
        direction,
    }
}

/// The thesis's "gradient image" (its figure 4.7): black where the magnitude
/// is above C1, white elsewhere.
pub fn edge_image(g: &Gradient, gradient_magnitude_min: f64) -> GrayImage {
    let t = gradient_magnitude_min as f32;
    let px: Vec<u8> = g
        .magnitude
        .iter()
        .map(|&m| if m > t { 0 } else { 255 })
        .collect();
    GrayImage::from_raw(g.width, g.height, px).unwrap_or_else(|| GrayImage::new(g.width, g.height))
}

/// Sobel at interior pixel `i` of a `w`-wide grey buffer: (dx, dy) with dx =
/// right minus left, dy = row above minus row below (the thesis's signs).
#[inline]
fn sobel_at(g: &[u8], w: usize, i: usize) -> (i32, i32) {
    let p = |k: usize| g[k] as i32;
    let (tl, t, tr) = (p(i - w - 1), p(i - w), p(i - w + 1));
    let (l, r) = (p(i - 1), p(i + 1));
    let (bl, b, br) = (p(i + w - 1), p(i + w), p(i + w + 1));
    let dx = (tr + 2 * r + br) - (tl + 2 * l + bl);
    let dy = (tl + 2 * t + tr) - (bl + 2 * b + br);
    (dx, dy)
}

const NONE: u32 = u32::MAX;

/// Frames this large or larger give no lines: labels, one at most per
/// pixel, must stay below [`STRONG`]. (Images from files stop at 16 Mpx.)
const MAX_PIXELS: u64 = STRONG as u64;

/// Bit `k` set where neighbour `k` of column `x` (left, up-left, up,
/// up-right; `here` is the pixel's row of packed gradients, `above` the
/// row above) has a gradient within C2 of the pixel's own: cos(angle) >
/// cos C2, squared to avoid square roots (`cc` is cos^2 C2, `c_pos`: cos
/// C2 >= 0); and the pixel's squared magnitude. Branch-free: noise makes
/// such branches unpredictable. On x86-64 the four neighbours are tested at
/// once with SSE2 (every x86-64 CPU has it), with the same single-precision
/// operations in the same order, so both versions agree bit for bit (tested).
///
/// # Safety
/// `x >= 1`, `x + 3 <= above.len()` and `x < here.len()`: true for an
/// interior column of a [`sobel::SobelRow`] (its rows carry a spare word).
/// The caller checks that once a row, not here once a pixel (the check
/// cost more than the test itself).
#[inline(always)]
unsafe fn similar_neighbours(
    above: &[u32],
    here: &[u32],
    x: usize,
    cc: f32,
    c_pos: bool,
) -> (u32, i32) {
    #[cfg(target_arch = "x86_64")]
    {
        debug_assert!(x >= 1 && x + 3 <= above.len() && x < here.len());
        // SAFETY: SSE2 is part of x86-64; the bounds are the caller's contract.
        unsafe { similar_neighbours_sse2(above, here, x, cc, c_pos) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    similar_neighbours_scalar(above, here, x, cc, c_pos)
}

#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[inline(always)]
fn similar_neighbours_scalar(
    above: &[u32],
    here: &[u32],
    x: usize,
    cc: f32,
    c_pos: bool,
) -> (u32, i32) {
    let (ax, ay) = sobel::unpack(here[x]);
    let (ax, ay) = (ax as i32, ay as i32);
    // |gx|, |gy| <= 1020, so squares and dot products fit i32.
    let na = ax * ax + ay * ay;
    let naf = na as f32 * cc;
    let mut mask = 0u32;
    let neighbours = [here[x - 1], above[x - 1], above[x], above[x + 1]];
    for (k, n) in neighbours.into_iter().enumerate() {
        let (bx, by) = sobel::unpack(n);
        let (bx, by) = (bx as i32, by as i32);
        let dot = ax * bx + ay * by;
        let dd = (dot as f32) * (dot as f32);
        let rhs = naf * (bx * bx + by * by) as f32;
        let ok = (c_pos & (dot > 0) & (dd > rhs)) | (!c_pos & ((dot >= 0) | (dd < rhs)));
        mask |= (ok as u32) << k;
    }
    (mask, na)
}

/// [`similar_neighbours`] with SSE2.
///
/// # Safety
/// `x >= 1`, `x + 3 <= above.len()` and `x < here.len()`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn similar_neighbours_sse2(
    above: &[u32],
    here: &[u32],
    x: usize,
    cc: f32,
    c_pos: bool,
) -> (u32, i32) {
    use std::arch::x86_64::*;
    // SAFETY: the bounds are the caller's contract; SSE2 is baseline x86-64.
    unsafe {
        let p = here.as_ptr();
        // [up-left, up, up-right, (next)] shifted up one lane, the left
        // neighbour in lane 0: [left, up-left, up, up-right].
        let up = _mm_loadu_si128(above.as_ptr().add(x - 1) as *const __m128i);
        let nb = _mm_or_si128(
            _mm_slli_si128(up, 4),
            _mm_cvtsi32_si128(*p.add(x - 1) as i32),
        );
        let a = _mm_set1_epi32(*p.add(x) as i32);
        // i16 pairs multiplied and summed: gx gx' + gy gy', gx'^2 + gy'^2,
        // and the pixel's own gx^2 + gy^2 in every lane.
        let dot = _mm_madd_epi16(nb, a);
        let nb2 = _mm_madd_epi16(nb, nb);
        let na = _mm_madd_epi16(a, a);
        let dotf = _mm_cvtepi32_ps(dot);
        let dd = _mm_mul_ps(dotf, dotf);
        let naf = _mm_mul_ps(_mm_cvtepi32_ps(na), _mm_set1_ps(cc));
        let rhs = _mm_mul_ps(naf, _mm_cvtepi32_ps(nb2));
        let zero = _mm_setzero_si128();
        let ok = if c_pos {
            _mm_and_ps(
                _mm_castsi128_ps(_mm_cmpgt_epi32(dot, zero)),
                _mm_cmpgt_ps(dd, rhs),
            )
        } else {
            // dot >= 0 is not (0 > dot).
            let nonneg = _mm_xor_si128(_mm_cmpgt_epi32(zero, dot), _mm_set1_epi32(-1));
            _mm_or_ps(_mm_castsi128_ps(nonneg), _mm_cmplt_ps(dd, rhs))
        };
        (_mm_movemask_ps(ok) as u32, _mm_cvtsi128_si32(na))
    }
}

/// The labels of the left, up-left, up and up-right neighbours of column
/// `x` (`cur`: this row's labels so far, `prev`: the row above's), and bit
/// `k` set where neighbour `k` has one (is an edge pixel). On x86-64 the
/// four are gathered and tested at once with SSE2 (baseline there), in the
/// layout of [`similar_neighbours`]; tested equal to the portable version.
///
/// # Safety
/// `x >= 1`, `x + 3 <= prev.len()` and `x <= cur.len()` (the row buffers
/// hold a spare label past the last column, so any interior column will
/// do); checked by the caller once a row.
#[inline(always)]
unsafe fn neighbour_labels(cur: &[u32], prev: &[u32], x: usize) -> ([u32; 4], u32) {
    #[cfg(target_arch = "x86_64")]
    {
        debug_assert!(x >= 1 && x + 3 <= prev.len() && x <= cur.len());
        // SAFETY: SSE2 is part of x86-64; the bounds are the caller's contract.
        unsafe { neighbour_labels_sse2(cur, prev, x) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    neighbour_labels_scalar(cur, prev, x)
}

#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[inline(always)]
fn neighbour_labels_scalar(cur: &[u32], prev: &[u32], x: usize) -> ([u32; 4], u32) {
    let nal = [cur[x - 1], prev[x - 1], prev[x], prev[x + 1]];
    let mut mask = 0u32;
    for (k, &l) in nal.iter().enumerate() {
        mask |= ((l != NONE) as u32) << k;
    }
    (nal, mask)
}

/// [`neighbour_labels`] with SSE2.
///
/// # Safety
/// `x >= 1`, `x + 3 <= prev.len()` and `x <= cur.len()`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn neighbour_labels_sse2(cur: &[u32], prev: &[u32], x: usize) -> ([u32; 4], u32) {
    use std::arch::x86_64::*;
    // SAFETY: the bounds are the caller's contract; SSE2 is baseline x86-64.
    unsafe {
        // [up-left, up, up-right, (next)] shifted up one lane, the left
        // neighbour in lane 0.
        let above = _mm_loadu_si128(prev.as_ptr().add(x - 1) as *const __m128i);
        let nb = _mm_or_si128(
            _mm_slli_si128(above, 4),
            _mm_cvtsi32_si128(*cur.as_ptr().add(x - 1) as i32),
        );
        let none = _mm_cmpeq_epi32(nb, _mm_set1_epi32(NONE as i32));
        let mask = !(_mm_movemask_ps(_mm_castsi128_ps(none)) as u32) & 0xf;
        let mut nal = [0u32; 4];
        _mm_storeu_si128(nal.as_mut_ptr() as *mut __m128i, nb);
        (nal, mask)
    }
}

/// Whether this CPU runs [`RowLabeller::row_v3`] (the features are
/// detected once by `std` and cached).
#[cfg(target_arch = "x86_64")]
fn runs_x86_v3() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("bmi1")
        && std::arch::is_x86_feature_detected!("bmi2")
        && std::arch::is_x86_feature_detected!("lzcnt")
        && std::arch::is_x86_feature_detected!("popcnt")
}

/// Bit `k` set where `nal[k] == v`: with SSE2 on x86-64 (one compare of
/// the four), else one by one.
#[inline(always)]
fn lanes_equal(nal: &[u32; 4], v: u32) -> u32 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; the load reads the array's 16 bytes.
        unsafe {
            let l = _mm_loadu_si128(nal.as_ptr() as *const __m128i);
            let eq = _mm_cmpeq_epi32(l, _mm_set1_epi32(v as i32));
            _mm_movemask_ps(_mm_castsi128_ps(eq)) as u32
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        nal.iter()
            .enumerate()
            .fold(0, |m, (k, &l)| m | ((l == v) as u32) << k)
    }
}

/// A new row for the labeller: the row buffers rotate, `cur` getting the
/// labels of two rows up, cleared where that row had edge pixels (its
/// columns, `xs_prev` after the swap), and `xs` this row's edge pixels
/// (most flags are zero). `cur` holds `w + 1` labels.
#[inline(always)]
fn rotate_rows(
    (prev, cur): (&mut Vec<u32>, &mut Vec<u32>),
    (xs_prev, xs): (&mut Vec<u32>, &mut Vec<u32>),
    flag: &[u8],
    w: usize,
) {
    assert!(cur.len() == w + 1 && prev.len() == w + 1);
    std::mem::swap(prev, cur);
    for &x in xs_prev.iter() {
        debug_assert!((x as usize) < w);
        // SAFETY: `xs_prev` holds columns of a row of this frame, each
        // below w (`flagged_columns` of a w-byte row), and `cur` holds
        // w + 1 labels (asserted above).
        unsafe { *cur.get_unchecked_mut(x as usize) = NONE };
    }
    std::mem::swap(xs_prev, xs);
    xs.clear();
    flagged_columns(flag, xs);
}

/// Append the indices of the non-zero bytes of `row` to `xs`, in order:
/// sixteen flags at a time with SSE2 (baseline x86-64: compare with zero,
/// one bit per byte), eight at a time elsewhere. Branch-free: each group of
/// eight flags writes all eight of its table's columns and keeps as many as
/// it has set bits (a loop over the set bits mispredicted its exit about
/// once a group, as costly as all the rest).
#[inline(always)]
fn flagged_columns(row: &[u8], xs: &mut Vec<u32>) {
    // Slack of a group: the last group writes up to 8 columns past its last kept one.
    xs.reserve(row.len() + 8);
    let start = xs.len();
    let spare = xs.spare_capacity_mut();
    let mut n = 0usize;
    let mut group = |bits: u32, base: usize, n: &mut usize| {
        let offsets = &SET_BITS[bits as usize];
        // n <= base (at most one column kept per flag so far), and base + 8 <=
        // row.len(), so the window lies within the reserved slack.
        let window = &mut spare[*n..*n + 8];
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            // SAFETY: SSE2 is part of x86-64; the 8-byte load reads `offsets`
            // and the two 16-byte stores write the 8 words of `window`.
            unsafe {
                let k8 = _mm_loadl_epi64(offsets.as_ptr() as *const __m128i);
                let k16 = _mm_unpacklo_epi8(k8, _mm_setzero_si128());
                let b = _mm_set1_epi32(base as i32);
                let lo = _mm_add_epi32(_mm_unpacklo_epi16(k16, _mm_setzero_si128()), b);
                let hi = _mm_add_epi32(_mm_unpackhi_epi16(k16, _mm_setzero_si128()), b);
                let out = window.as_mut_ptr() as *mut __m128i;
                _mm_storeu_si128(out, lo);
                _mm_storeu_si128(out.add(1), hi);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        for (slot, &k) in window.iter_mut().zip(offsets) {
            slot.write((base + k as usize) as u32);
        }
        *n += bits.count_ones() as usize;
    };
    let mut chunks = row.chunks_exact(16);
    for (ci, chunk) in chunks.by_ref().enumerate() {
        #[cfg(target_arch = "x86_64")]
        let bits = {
            use std::arch::x86_64::*;
            // SAFETY: SSE2 is part of x86-64; the chunk holds 16 bytes
            // (unaligned load).
            unsafe {
                let v = _mm_loadu_si128(chunk.as_ptr() as *const __m128i);
                !(_mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_setzero_si128())) as u32) & 0xffff
            }
        };
        #[cfg(not(target_arch = "x86_64"))]
        let bits = chunk
            .iter()
            .enumerate()
            .fold(0u32, |m, (k, &f)| m | ((f != 0) as u32) << k);
        group(bits & 0xff, ci * 16, &mut n);
        group(bits >> 8, ci * 16 + 8, &mut n);
    }
    let tail = row.len() - chunks.remainder().len();
    for (k, &f) in chunks.remainder().iter().enumerate() {
        if f != 0 {
            spare[n].write((tail + k) as u32);
            n += 1;
        }
    }
    // SAFETY: the first n spare slots were written (group g wrote slots
    // n_g .. n_g + 8, and n_(g+1) <= n_g + 8), and n <= row.len() <= the
    // reserved capacity.
    unsafe { xs.set_len(start + n) };
}

/// For each byte value, the positions of its set bits, lowest first,
/// padded with zeros: the columns a group of eight flags keeps.
static SET_BITS: [[u8; 8]; 256] = {
    let mut t = [[0u8; 8]; 256];
    let mut v = 0;
    while v < 256 {
        let (mut k, mut n) = (0, 0);
        while k < 8 {
            if v >> k & 1 == 1 {
                t[v][n] = k as u8;
                n += 1;
            }
            k += 1;
        }
        v += 1;
    }
    t
};

/// Edge pixels found by the labelling pass: columns `x0..=x1` of one row
/// (see `RowRuns`), consecutive, with one provisional label (runs come in
/// raster order). Runs, not pixels: a horizontal edge's pixels come in runs
/// of dozens, and a run's moments and extents have closed forms (see
/// `fit`). Twelve bytes, so that a frame of noise (runs of a pixel or two)
/// takes no more memory than a table of pixels would.
#[derive(Debug, Clone, Copy)]
pub(super) struct EdgeRun {
    pub(super) x0: u32,
    pub(super) x1: u32,
    /// The provisional label, and [`STRONG`] set if the run holds a pixel
    /// above C1 (labels stay below 2^31: a frame has fewer pixels).
    pub(super) tag: u32,
}

/// The bit of [`EdgeRun::tag`] marking a strong run.
const STRONG: u32 = 1 << 31;

impl EdgeRun {
    #[inline(always)]
    fn label(&self) -> u32 {
        self.tag & !STRONG
    }

    #[inline(always)]
    fn strong(&self) -> bool {
        self.tag & STRONG != 0
    }
}

/// Where a row's runs begin in the run table: `(row, first run)`, for the
/// rows that have any, in order.
type RowRuns = (u32, u32);

/// A region's sums: its pixels' moments, summed over its runs in `fit`
/// (integers: exact in any order). The labelling itself needs only each
/// region's gradient sum (`dirs`), so it keeps nothing else per pixel.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Region {
    /// Moments of the pixel positions.
    pub(super) m00: u64,
    m10: u64,
    m01: u64,
    m11: u64,
    m20: u64,
    m02: u64,
}

impl Region {
    /// The moments of both regions' pixels together.
    pub(super) fn plus(&self, o: &Region) -> Region {
        Region {
            m00: self.m00 + o.m00,
            m10: self.m10 + o.m10,
            m01: self.m01 + o.m01,
            m11: self.m11 + o.m11,
            m20: self.m20 + o.m20,
            m02: self.m02 + o.m02,
        }
    }

    /// Add the pixels of a run: the sums over `x0..=x1` in closed form
    /// (`sum x^2 over 0..=k` is `k (k + 1) (2 k + 1) / 6`).
    #[inline]
    pub(super) fn add_run(&mut self, r: &EdgeRun, y: u32) {
        let (a, b, y) = (r.x0 as u64, r.x1 as u64, y as u64);
        let n = b - a + 1;
        let sx = (a + b) * n / 2;
        let sq = |k: u64| k * (k + 1) * (2 * k + 1) / 6;
        let sxx = sq(b) - if a == 0 { 0 } else { sq(a - 1) };
        self.m00 += n;
        self.m10 += sx;
        self.m01 += y * n;
        self.m11 += y * sx;
        self.m20 += sxx;
        self.m02 += y * y * n;
    }
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Fit {
    pub(super) cx: f64,
    pub(super) cy: f64,
    pub(super) ux: f64,
    pub(super) uy: f64,
    pub(super) thickness: f64,
    pub(super) pixels: u32,
    /// Half the width of the region's equivalent rectangle (`sqrt(3
    /// lambda_min)`), pixels.
    pub(super) half_width: f64,
    /// The region's sum of gradient vectors (Sobel signs).
    pub(super) dir: Dir,
    /// Extreme projections of the pixel centres on the axis.
    pub(super) tmin: f64,
    pub(super) tmax: f64,
}

impl LineExtractor {
    /// An extractor with empty buffers; they grow to the first frame's size and are reused.
    pub fn new() -> LineExtractor {
        LineExtractor::default()
    }

    /// Image lines of an 8-bit RGB image. The gradient of each pixel is that
    /// of its R, G or B channel, whichever is strongest (colour-aware: a brown
    /// box on a grey floor differs far more in blue than in grey; see the
    /// module doc of `vision`).
    pub fn lines_rgb(&mut self, img: &RgbImage, p: &LineParams) -> Vec<ImageLine> {
        let (w, h) = (img.width() as usize, img.height() as usize);
        if w < 3 || h < 3 || (w * h) as u64 >= MAX_PIXELS {
            return Vec::new();
        }
        let (scratch, mut labels) = self.labeller((w, h), p);
        let rgb = img.as_raw();
        sobel::rgb(rgb, scratch, (w, h), thresholds_squared(p), &mut |r| {
            labels.row(r)
        });
        self.fit(p, (w, h))
    }

    /// Image lines of a grey image. Images with fewer than 3 rows or columns
    /// (no interior for the Sobel window), or 2^31 pixels or more, give none.
    pub fn lines(&mut self, grey: &GrayImage, p: &LineParams) -> Vec<ImageLine> {
        self.lines_raw(
            grey.as_raw(),
            grey.width() as usize,
            grey.height() as usize,
            p,
        )
    }

    fn lines_raw(&mut self, grey: &[u8], w: usize, h: usize, p: &LineParams) -> Vec<ImageLine> {
        if w < 3 || h < 3 || (w * h) as u64 >= MAX_PIXELS {
            return Vec::new();
        }
        let (scratch, mut labels) = self.labeller((w, h), p);
        sobel::grey(grey, scratch, (w, h), thresholds_squared(p), &mut |r| {
            labels.row(r)
        });
        self.fit(p, (w, h))
    }

    /// The Sobel pass's scratch, and the labelling of a `w`-wide frame
    /// (cleared), borrowing the rest: the pass feeds it row by row.
    fn labeller(
        &mut self,
        (w, h): (usize, usize),
        p: &LineParams,
    ) -> (&mut sobel::Scratch, RowLabeller<'_>) {
        // Pairwise: cos of C2, squared tests as below. Region mean: within
        // `region_direction_factor` x C2 (no angle exceeds pi).
        let c = p.direction_difference_max.cos();
        let c_mean = (p.region_direction_factor * p.direction_difference_max)
            .min(std::f64::consts::PI)
            .cos();
        // The second build of the loop where the CPU runs it (tests can ask
        // for the baseline one).
        #[cfg(all(target_arch = "x86_64", test))]
        let x86_v3 = !self.portable_only && runs_x86_v3();
        #[cfg(all(target_arch = "x86_64", not(test)))]
        let x86_v3 = runs_x86_v3();
        let LineExtractor {
            sobel,
            prev,
            cur,
            parent,
            xs,
            xs_prev,
            runs,
            row_runs,
            dirs,
            grads,
            ..
        } = self;
        if grads.len() != w * h {
            grads.clear();
            grads.resize(w * h, 0);
        }
        dirs.clear();
        parent.clear();
        runs.clear();
        row_runs.clear();
        // One spare label past the last column: `neighbour_labels` loads
        // four at a time.
        prev.clear();
        prev.resize(w + 1, NONE);
        cur.clear();
        cur.resize(w + 1, NONE);
        xs.clear();
        xs_prev.clear();
        let labels = RowLabeller {
            w,
            cc: (c * c) as f32,
            c_pos: c >= 0.0,
            c_mean,
            #[cfg(target_arch = "x86_64")]
            x86_v3,
            prev,
            cur,
            parent,
            xs,
            xs_prev,
            runs,
            row_runs,
            dirs,
            grads,
        };
        (sobel, labels)
    }

    /// C3/C4 and the principal-axis fit of each region, extents, C5, and
    /// the a-contrario validation of each line on `src` (see `validate`).
    fn fit(&mut self, p: &LineParams, shape: (usize, usize)) -> Vec<ImageLine> {
        let regions = self.number_regions();
        let candidates = self.select_candidates(p, regions);
        self.group_candidate_runs(candidates);
        self.fit_candidates(p, shape, candidates);
        let validator = p.nfa_log10_max.is_finite().then(|| {
            Validator::new(
                &self.grads,
                shape,
                p.direction_difference_max,
                p.nfa_log10_max,
            )
        });
        let mut out = Vec::new();
        for f in &self.fits {
            // Half a pixel past the extreme pixel centres at each end.
            let (t0, t1) = (f.tmin - 0.5, f.tmax + 0.5);
            let length = t1 - t0;
            if length.is_nan() || length < p.length_min_px {
                continue;
            }
            if let Some(v) = &validator {
                // The normal in Sobel's axes (y up) is (-uy, -ux) or its
                // opposite: the one the region's gradients point along.
                let (nx, ny) = (-f.uy, -f.ux);
                let sign = if nx * f.dir.x + ny * f.dir.y >= 0.0 {
                    1.0
                } else {
                    -1.0
                };
                let seg = Segment {
                    ax: f.cx + t0 * f.ux,
                    ay: f.cy + t0 * f.uy,
                    ux: f.ux,
                    uy: f.uy,
                    len: length,
                    half_width: f.half_width.max(1.0),
                    nx: sign * nx,
                    ny: sign * ny,
                };
                if !v.meaningful(&seg) {
                    continue;
                }
            }
            let a = Pixel {
                x: f.cx + t0 * f.ux,
                y: f.cy + t0 * f.uy,
            };
            let b = Pixel {
                x: f.cx + t1 * f.ux,
                y: f.cy + t1 * f.uy,
            };
            // Line direction in the thesis's sense (y up) is (ux, -uy); its normal is +90 deg.
            let phi = wrap_half_pi((-f.uy).atan2(f.ux) + std::f64::consts::FRAC_PI_2);
            let orientation = p.orientation(phi);
            let a_first = match orientation {
                Orientation::Vertical => (a.y, a.x) <= (b.y, b.x),
                _ => (a.x, a.y) <= (b.x, b.y),
            };
            let (p1, p2) = if a_first { (a, b) } else { (b, a) };
            out.push(ImageLine {
                p1,
                p2,
                phi,
                thickness: f.thickness,
                length_px: length,
                pixels: f.pixels,
                orientation,
            });
        }
        // Leave the gradient store zero for the next frame: only edge
        // pixels (all in runs) were written.
        let w = shape.0;
        for (y, runs) in rows_of_runs(&self.row_runs, &self.runs) {
            let row = y as usize * w;
            for r in runs {
                self.grads[row + r.x0 as usize..=row + r.x1 as usize].fill(0);
            }
        }
        out
    }

    /// Number every label's region in root order, into `slot`; the count.
    fn number_regions(&mut self) -> u32 {
        // Every label's region, numbered in root order (a region's root is
        // the label of its first pixel in raster order: unions keep the
        // smaller). A label's parent is a smaller label (unions keep the
        // smaller, path halving moves up), so one pass in label order
        // resolves each from its parent's.
        let n = self.parent.len();
        self.slot.clear();
        self.slot.resize(n, NONE);
        let mut regions = 0u32;
        self.roots.clear();
        for l in 0..n {
            let up = self.parent[l] as usize;
            self.slot[l] = if up == l {
                self.roots.push(l as u32);
                regions += 1;
                regions - 1
            } else {
                self.slot[up]
            };
        }
        regions
    }

    /// The candidate regions (C4 and a pixel above C1), numbered into
    /// `region`, with their directions in `cand_dirs`; the count.
    fn select_candidates(&mut self, p: &LineParams, regions: u32) -> u32 {
        // Each region's pixel count, and [`STRONG`] if it holds a pixel
        // above C1 (counts stay below 2^31: a frame has fewer pixels).
        self.region.clear();
        self.region.resize(regions as usize, 0);
        for r in &self.runs {
            let c = &mut self.region[self.slot[r.label() as usize] as usize];
            *c = (*c + (r.x1 - r.x0 + 1)) | (r.tag & STRONG);
        }
        // Candidates, in region order: enough pixels (C4) and, as hysteresis
        // in Canny, at least one above C1; `region` becomes each region's
        // index among them. Sanity: fewer than two pixels have no principal
        // axis. Moments are summed for candidates only (on noise nearly every
        // region is a pixel or two).
        let min_pixels = p.pixels_min.max(2) as u64;
        let mut candidates = 0u32;
        self.cand_dirs.clear();
        for (c, &root) in self.region.iter_mut().zip(&self.roots) {
            *c = if *c & STRONG != 0 && (*c & !STRONG) as u64 >= min_pixels {
                self.cand_dirs.push(self.dirs[root as usize]);
                candidates += 1;
                candidates - 1
            } else {
                NONE
            };
        }
        candidates
    }

    /// Each candidate's runs, together, into `cand_runs` from `cand_start`.
    fn group_candidate_runs(&mut self, candidates: u32) {
        // Each candidate's runs, together (a counting sort by candidate,
        // raster order kept within each).
        self.cand_start.clear();
        self.cand_start.resize(candidates as usize + 1, 0);
        for r in &self.runs {
            let c = self.region[self.slot[r.label() as usize] as usize];
            if c != NONE {
                self.cand_start[c as usize + 1] += 1;
            }
        }
        for k in 1..self.cand_start.len() {
            self.cand_start[k] += self.cand_start[k - 1];
        }
        let total = self.cand_start.last().copied().unwrap_or(0) as usize;
        self.cand_runs.clear();
        self.cand_runs.resize(
            total,
            (
                0,
                EdgeRun {
                    x0: 0,
                    x1: 0,
                    tag: 0,
                },
            ),
        );
        {
            let mut next = self.cand_start.clone();
            for (y, runs) in rows_of_runs(&self.row_runs, &self.runs) {
                for r in runs {
                    let c = self.region[self.slot[r.label() as usize] as usize];
                    if c != NONE {
                        self.cand_runs[next[c as usize] as usize] = (y, *r);
                        next[c as usize] += 1;
                    }
                }
            }
        }
    }

    /// Each candidate's fit into `fits` (see the comment inside).
    fn fit_candidates(&mut self, p: &LineParams, shape: (usize, usize), candidates: u32) {
        // The fit of each candidate: the principal axis of all its pixels.
        // A region that fails C3 as grown (too thick: grown round a bend or
        // a corner, or along two edges) is fitted again
        // (`edges.refit_iterations` times) to its pixels within
        // `edges.inlier_distance_px` of the last axis, so that its main
        // straight part becomes a line instead of nothing; then C4 and C3
        // on those pixels.
        self.fits.clear();
        let loose = LineParams {
            thickness_max: f64::INFINITY,
            pixels_min: 2,
            ..*p
        };
        let strong2 = thresholds_squared(p).1;
        for c in 0..candidates as usize {
            let runs =
                &self.cand_runs[self.cand_start[c] as usize..self.cand_start[c + 1] as usize];
            let mut m = Region::default();
            for (y, r) in runs {
                m.add_run(r, *y);
            }
            let Some(mut f) = fit_region(&m, &loose) else {
                continue;
            };
            // A region wider than one edge that is not one coherent edge
            // is made of its straight parts (see `coherent`).
            if f.half_width > p.coherent_split_half_width_px
                && coherent::split(
                    runs,
                    &self.grads,
                    shape.0,
                    p,
                    strong2,
                    &mut self.coherent,
                    &mut self.fits,
                )
            {
                continue;
            }
            // A region that passes C3 as grown keeps its fit (and all its
            // pixels: a soft edge's blur is not clipped away).
            let refit = fit_region(&m, p).is_none();
            for _ in 0..if refit { p.refit_iterations } else { 0 } {
                let mut mi = Region::default();
                for (y, r) in runs {
                    if let Some(cl) = clip_run(r, *y, &f, p.inlier_distance_px) {
                        mi.add_run(&cl, *y);
                    }
                }
                if mi.m00 == m.m00 {
                    break;
                }
                m = mi;
                match fit_region(&m, &loose) {
                    Some(g) => f = g,
                    None => break,
                }
            }
            let Some(mut f) = fit_region(&m, p) else {
                continue;
            };
            // Extents: a pixel's projection on the axis is monotonic along
            // a run (a row, so only x varies; each rounding step is
            // monotonic), so its extremes are at the run's two ends, bit
            // for bit the same as over every pixel.
            for (y, r) in runs {
                let r = if refit && p.refit_iterations > 0 {
                    match clip_run(r, *y, &f, p.inlier_distance_px) {
                        Some(cl) => cl,
                        None => continue,
                    }
                } else {
                    *r
                };
                let yc = *y as f64 + 0.5;
                for x in [r.x0, r.x1] {
                    let t = (x as f64 + 0.5 - f.cx) * f.ux + (yc - f.cy) * f.uy;
                    f.tmin = f.tmin.min(t);
                    f.tmax = f.tmax.max(t);
                }
            }
            f.dir = self.cand_dirs[c];
            self.fits.push(f);
        }
    }
}

/// The labelling pass, fed one row of the Sobel pass at a time (raster
/// order): threshold by C1, union 8-neighbours whose gradients differ by
/// less than C2. Fills `runs`, `parent` and `dirs` of its
/// [`LineExtractor`].
struct RowLabeller<'a> {
    w: usize,
    /// cos^2 C2, and whether cos C2 >= 0 (the pairwise test).
    cc: f32,
    c_pos: bool,
    /// The cosine of the region-mean tolerance.
    c_mean: f64,
    /// Whether the CPU runs [`RowLabeller::row_v3`].
    #[cfg(target_arch = "x86_64")]
    x86_v3: bool,
    prev: &'a mut Vec<u32>,
    cur: &'a mut Vec<u32>,
    parent: &'a mut Vec<u32>,
    xs: &'a mut Vec<u32>,
    xs_prev: &'a mut Vec<u32>,
    runs: &'a mut Vec<EdgeRun>,
    row_runs: &'a mut Vec<RowRuns>,
    dirs: &'a mut Vec<Dir>,
    /// The frame's edge-pixel gradients (see [`LineExtractor`]).
    grads: &'a mut [u32],
}

impl RowLabeller<'_> {
    /// Label one row: the loop compiled for the signs of the two cosines
    /// (one choice per frame, not a test per pixel).
    fn row(&mut self, r: sobel::SobelRow) {
        #[cfg(target_arch = "x86_64")]
        if self.x86_v3 {
            // SAFETY: the CPU has the features `row_v3` is compiled for
            // (detected in `labeller`).
            unsafe { self.row_v3(r) };
            return;
        }
        self.row_signs(r);
    }

    /// [`RowLabeller::row`] compiled for x86-64 CPUs with AVX2, BMI and
    /// POPCNT (those of the last decade): the same operations, with
    /// three-operand vector instructions and single-instruction bit counts,
    /// so the same labels bit for bit (no FMA: no contraction of the
    /// floating-point tests).
    ///
    /// # Safety
    /// The CPU must have AVX2, BMI1, BMI2, LZCNT and POPCNT.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,bmi1,bmi2,lzcnt,popcnt")]
    unsafe fn row_v3(&mut self, r: sobel::SobelRow) {
        self.row_signs(r);
    }

    /// The loop for this frame's signs of the cosines.
    #[inline(always)]
    fn row_signs(&mut self, r: sobel::SobelRow) {
        match (self.c_pos, self.c_mean >= 0.0) {
            (true, true) => self.row_with::<true, true>(r),
            (true, false) => self.row_with::<true, false>(r),
            (false, true) => self.row_with::<false, true>(r),
            (false, false) => self.row_with::<false, false>(r),
        }
    }

    /// [`RowLabeller::row`] for `C_POS`: cos C2 >= 0, and `MEAN_POS`: the
    /// region-mean cosine >= 0.
    #[inline(always)]
    fn row_with<const C_POS: bool, const MEAN_POS: bool>(&mut self, r: sobel::SobelRow) {
        let sobel::SobelRow {
            y,
            above,
            here,
            flag,
        } = r;
        // Plain local borrows: the hot loop then keeps the buffers' pointers
        // in registers instead of reloading them through `self`.
        let RowLabeller {
            w,
            cc,
            c_mean,
            ref mut prev,
            ref mut cur,
            ref mut parent,
            ref mut xs,
            ref mut xs_prev,
            ref mut runs,
            ref mut row_runs,
            ref mut dirs,
            ref mut grads,
            ..
        } = *self;
        // The neighbour tests' unchecked loads rely on these shapes.
        assert!(flag.len() == w && above.len() == w + 1 && here.len() == w + 1 && w >= 3);
        assert!(prev.len() == w + 1 && cur.len() == w + 1);
        rotate_rows((prev, cur), (xs_prev, xs), flag, w);
        // Slices, not the vectors: their pointers then stay in registers
        // across the pushes below (through `&mut Vec` they were reloaded at
        // every pixel).
        let (cur, prev) = (cur.as_mut_slice(), prev.as_slice());
        // The neighbour loads below read columns x - 1 ..= x + 2 of this
        // row and the one above (of gradients and labels). The Sobel
        // pass never flags the one-pixel border, so every flagged column
        // is interior; checked here once a row (columns come in order),
        // not per pixel.
        let (Some(&first), Some(&last)) = (xs.first(), xs.last()) else {
            return;
        };
        assert!(first >= 1 && (last as usize) + 2 <= w);
        // This row's runs are written in place, the open one rewritten
        // at each pixel (branch-free: whether a pixel extends the run
        // is data, and as a branch it mispredicted often).
        runs.reserve(xs.len());
        let base = runs.len();
        let spare = runs.spare_capacity_mut();
        let mut n = 0usize;
        row_runs.push((y as u32, base as u32));
        // This row's slice of the gradient store (y < h: a row of the frame).
        let grow = &mut grads[y * w..(y + 1) * w];
        let mut open = EdgeRun {
            x0: 0,
            x1: 0,
            tag: NONE,
        };
        for &x in xs.iter() {
            let x = x as usize;
            // SAFETY: x <= last < w (columns come in order, asserted above),
            // and `here` holds w + 1 words.
            let packed = unsafe { *here.get_unchecked(x) };
            // SAFETY: x < w = grow.len().
            unsafe { *grow.get_unchecked_mut(x) = packed };
            let (ax, ay) = sobel::unpack(packed);
            // Which neighbours are edge pixels with a gradient within C2,
            // and the pixel's squared magnitude.
            // SAFETY: 1 <= x <= w - 2 (checked above for this row), and
            // `above`, `here`, `cur` and `prev` hold w + 1 words (asserted),
            // so the words read lie inside them (see the two functions'
            // contracts).
            let (similar, na) = unsafe { similar_neighbours(above, here, x, cc, C_POS) };
            let (nal, labelled) = unsafe { neighbour_labels(cur, prev, x) };
            let mut mask = labelled & similar;
            let u = Dir {
                x: ax as f64,
                y: ay as f64,
            };
            // |u|^2 exactly (an integer below 2^21), as `within` would sum it.
            let nu = na as f64;
            // Join the first similar neighbour's region if the region's mean
            // direction is within (the factor times) C2 of this pixel's; then
            // merge the other similar neighbours' regions whose means are
            // within that of it.
            let mut lab = NONE;
            if mask != 0 {
                // Most often the similar neighbours all carry one label:
                // then that is all the loop below would do (its repeats are
                // skipped), without its varying trip count, whose exit
                // mispredicted about once a pixel.
                // `& 3`: a non-zero 4-bit mask's lowest bit is below 4 (no bounds check).
                let first = nal[mask.trailing_zeros() as usize & 3];
                if mask & !lanes_equal(&nal, first) == 0 {
                    // SAFETY: `first` is a neighbour's label, an index
                    // pushed to `parent` (and `dirs`, kept as long) this
                    // frame; its root is a smaller one.
                    let r = unsafe { find(parent, first) };
                    debug_assert!(dirs.len() == parent.len());
                    let slot = unsafe { dirs.get_unchecked_mut(r as usize) };
                    let sr = *slot;
                    // A branch, not selects: along an edge nearly every
                    // pixel joins, and a predicted join adds to the region's
                    // sum without waiting for the test on the sum the
                    // previous pixel left (with selects each pixel's test
                    // waited for the one before; measured, BENCHMARKS.md).
                    let joins = u.within::<MEAN_POS>(nu, sr, c_mean);
                    if joins {
                        *slot = sr.add(u);
                        lab = r;
                    }
                    mask = 0;
                }
            }
            let mut last = NONE;
            while mask != 0 {
                let nl = nal[mask.trailing_zeros() as usize & 3];
                mask &= mask - 1;
                // Neighbours in a row often carry one label: look it up once.
                if nl == last {
                    continue;
                }
                last = nl;
                // SAFETY: as above, `nl` is a label of this frame.
                let r = unsafe { find(parent, nl) };
                if r == lab {
                    continue;
                }
                let sr = dirs[r as usize];
                if lab == NONE {
                    if u.within::<MEAN_POS>(nu, sr, c_mean) {
                        dirs[r as usize] = sr.add(u);
                        lab = r;
                    }
                } else {
                    let sl = dirs[lab as usize];
                    if sl.within::<MEAN_POS>(sl.norm2(), sr, c_mean) {
                        let (lo, hi) = if lab < r { (lab, r) } else { (r, lab) };
                        parent[hi as usize] = lo;
                        let merged = dirs[hi as usize];
                        dirs[lo as usize] = dirs[lo as usize].add(merged);
                        lab = lo;
                    }
                }
            }
            if lab == NONE {
                lab = parent.len() as u32;
                parent.push(lab);
                dirs.push(u);
            }
            // SAFETY: x < w, and `cur` holds w + 1 labels and `flag` w bytes
            // (asserted above): no bounds checks at every pixel.
            unsafe { *cur.get_unchecked_mut(x) = lab };
            let strong = unsafe { *flag.get_unchecked(x) } == 2;
            let x = x as u32;
            // The pixel extends the open run when its left neighbour carries
            // the same label: that neighbour is then the run's last pixel
            // (`nal[0]` is this row's label at x - 1, NONE unless it is an
            // edge pixel, and the label it was given then, which is the
            // run's). `lab` is never NONE here, so the row's first pixel
            // opens a run.
            let extend = nal[0] == lab;
            n += !extend as usize;
            let strong = strong | (extend & open.strong());
            open = EdgeRun {
                x0: if extend { open.x0 } else { x },
                x1: x,
                tag: lab | if strong { STRONG } else { 0 },
            };
            // SAFETY: 1 <= n <= the pixels so far <= xs.len(), the spare
            // capacity reserved above.
            unsafe { spare.get_unchecked_mut(n - 1).write(open) };
        }
        // SAFETY: slots 0 .. n of the spare capacity were written (each
        // run's slot at its every pixel), and n <= xs.len(), reserved.
        unsafe { runs.set_len(base + n) };
    }
}

/// The hysteresis floor and C1 on squared integer magnitudes: `m2 > c^2 <=>
/// m2 > floor(c^2)`. A floor at or above C1 means no hysteresis.
fn thresholds_squared(p: &LineParams) -> (i32, i32) {
    let sq = |c: f64| (c.max(0.0) * c.max(0.0)).floor().min(i32::MAX as f64) as i32;
    let high = sq(p.gradient_magnitude_min);
    (sq(p.gradient_magnitude_low).min(high), high)
}

/// C4 and C3 on a region's moments; the centroid (pixel centres) and the
/// major-axis direction (image axes, y down).
pub(super) fn fit_region(r: &Region, p: &LineParams) -> Option<Fit> {
    if r.m00 < p.pixels_min as u64 || r.m00 < 2 {
        return None;
    }
    // Central moments from exact integers: n^2 mu_pq = n m_pq - m_p0 m_0q.
    let n = r.m00 as i128;
    let (m10, m01) = (r.m10 as i128, r.m01 as i128);
    let n2 = (n * n) as f64;
    let mu20 = (n * r.m20 as i128 - m10 * m10) as f64 / n2;
    let mu02 = (n * r.m02 as i128 - m01 * m01) as f64 / n2;
    let mu11 = (n * r.m11 as i128 - m10 * m01) as f64 / n2;
    let half_tr = 0.5 * (mu20 + mu02);
    let d = (0.25 * (mu20 - mu02).powi(2) + mu11 * mu11).sqrt();
    let (l1, l2) = (half_tr + d, (half_tr - d).max(0.0));
    if l1.is_nan() || l1 <= 0.0 {
        return None;
    }
    // Equivalent ellipse semi-axes are 2 sqrt(lambda): their ratio is sqrt(l2 / l1).
    let thickness = (l2 / l1).sqrt();
    if thickness.is_nan() || thickness > p.thickness_max {
        return None;
    }
    let theta = 0.5 * (2.0 * mu11).atan2(mu20 - mu02);
    let nf = r.m00 as f64;
    Some(Fit {
        cx: r.m10 as f64 / nf + 0.5,
        cy: r.m01 as f64 / nf + 0.5,
        ux: theta.cos(),
        uy: theta.sin(),
        thickness,
        pixels: r.m00.min(u32::MAX as u64) as u32,
        half_width: (3.0 * l2).sqrt(),
        dir: Dir { x: 0.0, y: 0.0 },
        tmin: f64::INFINITY,
        tmax: f64::NEG_INFINITY,
    })
}

/// The part of run `r` (row `y`) whose pixel centres lie within `d` of the
/// fit's axis: an interval, the distance being linear along the row.
fn clip_run(r: &EdgeRun, y: u32, f: &Fit, d: f64) -> Option<EdgeRun> {
    // Signed distance of pixel x's centre: (x + 0.5 - cx) nx + q, normal (-uy, ux).
    let (nx, ny) = (-f.uy, f.ux);
    let q = (y as f64 + 0.5 - f.cy) * ny;
    let (x0, x1) = if nx.abs() < 1e-12 {
        if q.abs() > d {
            return None;
        }
        (r.x0, r.x1)
    } else {
        let at = |s: f64| f.cx - 0.5 + (s - q) / nx;
        let (a, b) = (at(-d), at(d));
        let lo = a.min(b).ceil().max(r.x0 as f64);
        let hi = a.max(b).floor().min(r.x1 as f64);
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return None;
        }
        (lo as u32, hi as u32)
    };
    Some(EdgeRun { x0, x1, tag: r.tag })
}

/// Each row that has runs, with its runs.
fn rows_of_runs<'a>(
    rows: &'a [RowRuns],
    runs: &'a [EdgeRun],
) -> impl Iterator<Item = (u32, &'a [EdgeRun])> + 'a {
    rows.iter().enumerate().map(move |(k, &(y, start))| {
        let end = rows.get(k + 1).map_or(runs.len(), |r| r.1 as usize);
        (y, runs.get(start as usize..end).unwrap_or_default())
    })
}

/// Wrap an angle to (-pi/2, pi/2].
pub(super) fn wrap_half_pi(a: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut r = a.rem_euclid(pi);
    if r > std::f64::consts::FRAC_PI_2 {
        r -= pi;
    }
    r
}

/// The root of label `a`'s region, halving the path on the way.
///
/// # Safety
/// `a` and every label in `parent` are less than `parent.len()`: true of
/// the labelling's table, whose labels are indices it pushed, each parent
/// a smaller label (checked in debug builds). Unchecked because it runs at
/// nearly every edge pixel.
#[inline(always)]
unsafe fn find(parent: &mut [u32], mut a: u32) -> u32 {
    debug_assert!((a as usize) < parent.len());
    // SAFETY: every index is a label, below parent.len() (the contract).
    unsafe {
        loop {
            let up = *parent.get_unchecked(a as usize);
            if up == a {
                return a;
            }
            debug_assert!(up < a);
            let grand = *parent.get_unchecked(up as usize);
            *parent.get_unchecked_mut(a as usize) = grand;
            a = grand;
        }
    }
}

/// A sum of gradient vectors: a region's mean direction, weighted by
/// gradient magnitude (strong pixels count more than faint ones).
#[derive(Debug, Clone, Copy)]
pub(super) struct Dir {
    pub(super) x: f64,
    pub(super) y: f64,
}

impl Dir {
    #[inline]
    pub(super) fn add(self, o: Dir) -> Dir {
        Dir {
            x: self.x + o.x,
            y: self.y + o.y,
        }
    }

    /// Whether the angle between the two directions is less than the one
    /// whose cosine is `c` (false when either is zero).
    pub(super) fn within_angle(self, o: Dir, c: f64) -> bool {
        if c >= 0.0 {
            self.within::<true>(self.norm2(), o, c)
        } else {
            self.within::<false>(self.norm2(), o, c)
        }
    }

    /// Its squared length.
    #[inline]
    pub(super) fn norm2(self) -> f64 {
        self.x * self.x + self.y * self.y
    }

    /// Is the angle between the two directions less than the one whose
    /// cosine is `c`? Squared to avoid a square root; false when either is
    /// zero. `n2` is `self`'s squared length (a pixel's is known exactly, as
    /// an integer), and `C_POS` says whether `c >= 0` (one per frame, so the
    /// labelling is compiled once for each sign rather than testing it at
    /// every pixel).
    #[inline(always)]
    fn within<const C_POS: bool>(self, n2: f64, o: Dir, c: f64) -> bool {
        debug_assert!(C_POS == (c >= 0.0));
        let dot = self.x * o.x + self.y * o.y;
        let nn = n2 * o.norm2();
        let rhs = c * c * nn;
        // Non-short-circuit operators: every term is cheap, and on noise
        // each comparison's outcome is unpredictable.
        (nn > 0.0)
            & if C_POS {
                (dot > 0.0) & (dot * dot > rhs)
            } else {
                (dot >= 0.0) | (dot * dot < rhs)
            }
    }
}

#[cfg(test)]
mod neighbour_tests {
    use super::*;

    /// Flagged columns come out in order, for every row length and pattern
    /// around the 16-byte blocks and the 8-flag groups: sparse, every flag
    /// set, none, and every one of the 256 patterns of a group.
    #[test]
    fn flagged_columns_are_the_non_zero_bytes() {
        let patterns: [fn(usize) -> u8; 4] = [
            |i| [0u8, 1, 0, 2, 0, 0, 0][(i * i + 3 * i) % 7],
            |_| 2,
            |_| 0,
            |i| ((i / 8) >> (i % 8) & 1) as u8,
        ];
        for n in [0usize, 1, 7, 8, 9, 15, 16, 17, 31, 33, 646, 2048] {
            for pattern in patterns {
                let row: Vec<u8> = (0..n).map(pattern).collect();
                let want: Vec<u32> = (0..n as u32).filter(|&i| row[i as usize] != 0).collect();
                let mut xs = vec![99];
                flagged_columns(&row, &mut xs);
                assert_eq!(xs[0], 99);
                assert_eq!(&xs[1..], &want[..], "{n}");
            }
        }
    }

    /// A run's moments in closed form equal its pixels' sums, at the left
    /// border, in the middle and at the largest image side.
    #[test]
    fn run_moments_equal_pixel_sums() {
        for (x0, x1, y) in [
            (0, 0, 0),
            (0, 9, 3),
            (1, 1, 1),
            (5, 644, 485),
            (16_000, 16_383, 16_383),
        ] {
            let mut run = Region::default();
            run.add_run(
                &EdgeRun {
                    x0,
                    x1,
                    tag: 7 | STRONG,
                },
                y,
            );
            let mut px = Region::default();
            for x in x0 as u64..=x1 as u64 {
                let y = y as u64;
                px.m00 += 1;
                px.m10 += x;
                px.m01 += y;
                px.m11 += x * y;
                px.m20 += x * x;
                px.m02 += y * y;
            }
            let m = |r: &Region| [r.m00, r.m10, r.m01, r.m11, r.m20, r.m02];
            assert_eq!(m(&run), m(&px), "{x0}..={x1} at {y}");
        }
    }

    /// The extents taken at a run's two ends equal those over every pixel
    /// (the projection, rounded, is monotonic along a row), bit for bit.
    #[test]
    fn run_extents_are_at_its_ends() {
        let mut s: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let theta = std::f64::consts::TAU * next();
            let (ux, uy) = (theta.cos(), theta.sin());
            let (cx, cy) = (700.0 * next(), 500.0 * next());
            let x0 = (650.0 * next()) as u32;
            let x1 = x0 + (40.0 * next()) as u32;
            let y = (480.0 * next()).floor() + 0.5;
            let t = |x: u32| (x as f64 + 0.5 - cx) * ux + (y - cy) * uy;
            let all = (x0..=x1).map(t);
            let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            assert_eq!(lo.to_bits(), t(x0).min(t(x1)).to_bits());
            assert_eq!(hi.to_bits(), t(x0).max(t(x1)).to_bits());
        }
    }

    /// The SSE2 gathering of the neighbours' labels equals the portable
    /// one, for every pattern of labelled and unlabelled neighbours.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn sse2_neighbour_labels_equal_the_portable_ones() {
        let w = 9;
        for pattern in 0..(1u32 << (w + 1)) {
            let label = |k: usize, row: u32| {
                if pattern >> k & 1 == 1 {
                    NONE
                } else {
                    row * 100 + k as u32
                }
            };
            let prev: Vec<u32> = (0..w + 1).map(|k| label(k, 1)).collect();
            let cur: Vec<u32> = (0..w + 1).map(|k| label((k + 3) % (w + 1), 2)).collect();
            for x in 1..w - 1 {
                // SAFETY: 1 <= x and x + 3 <= w + 1.
                let fast = unsafe { neighbour_labels_sse2(&cur, &prev, x) };
                assert_eq!(
                    fast,
                    neighbour_labels_scalar(&cur, &prev, x),
                    "{pattern} {x}"
                );
            }
        }
    }

    /// The labelling compiled for AVX2/BMI/POPCNT CPUs gives the same lines
    /// as the baseline x86-64 build, on a photoreal dev frame (when the
    /// dev set is beside the project) and on colour noise with edges.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_x86_v3_labelling_equals_the_baseline_one() {
        if !runs_x86_v3() {
            return;
        }
        let p = crate::vision::LineParams::from_thresholds(&crate::vision::tests::thresholds());
        let mut n = crate::vision::tests::Noise(0x2545_f491_4f6c_dd1d);
        // Blocks of colour (edges of every direction) under noise.
        let blocks: Vec<(u32, u32, u32, [u8; 3])> = (0..40)
            .map(|_| {
                let mut k = |m: f64| (n.next() * m) as u32;
                (
                    k(180.0),
                    k(120.0),
                    8 + k(40.0),
                    [k(256.0), k(256.0), k(256.0)].map(|c| c as u8),
                )
            })
            .collect();
        let noisy = image::RgbImage::from_fn(211, 147, |x, y| {
            let base = blocks
                .iter()
                .rev()
                .find(|&&(bx, by, sz, _)| x >= bx && x < bx + sz && y >= by && y < by + sz)
                .map_or([128, 128, 128], |b| b.3);
            image::Rgb(base.map(|c| c.saturating_add((n.next() * 24.0) as u8).saturating_sub(12)))
        });
        let mut frames = vec![noisy];
        let dev = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../shared/dev-set/frames/006.png");
        if let Ok(img) = image::open(dev) {
            frames.push(img.to_rgb8());
        }
        for img in &frames {
            let mut fast = LineExtractor::new();
            let mut base = LineExtractor {
                portable_only: true,
                ..LineExtractor::new()
            };
            let want = base.lines_rgb(img, &p);
            assert!(want.len() > 10, "{} lines", want.len());
            assert_eq!(fast.lines_rgb(img, &p), want);
        }
    }

    /// `lanes_equal` marks exactly the lanes holding the value, for every
    /// pattern of equal and unequal lanes (and NONE, the top bit set).
    #[test]
    fn lanes_equal_marks_the_equal_lanes() {
        for v in [0, 7, NONE, STRONG] {
            for pattern in 0..16u32 {
                let nal: [u32; 4] = std::array::from_fn(|k| {
                    if pattern >> k & 1 == 1 {
                        v
                    } else {
                        v ^ (1 << k)
                    }
                });
                assert_eq!(lanes_equal(&nal, v), pattern, "{v} {pattern}");
            }
        }
    }

    /// The SSE2 neighbour test and the portable one agree bit for bit on
    /// every kind of gradient pair (random, opposite, zero, the extremes
    /// +-1020), for cos C2 of either sign.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn sse2_neighbour_test_equals_the_portable_one() {
        let w = 7;
        let mut s: u64 = 0x853c_49e6_748f_ea9b;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let component = |r: u64| -> i16 {
            match r % 8 {
                0 => 0,
                1 => 1020,
                2 => -1020,
                _ => ((r >> 8) % 2041) as i16 - 1020,
            }
        };
        for round in 0..20_000 {
            // Two rows of w words plus the spare one a `SobelRow` carries.
            let mut row = || -> Vec<u32> {
                (0..w + 1)
                    .map(|_| {
                        let r = next();
                        sobel::pack(component(r), component(r >> 20))
                    })
                    .collect()
            };
            let (above, here) = (row(), row());
            let x = 1 + (round % (w - 2));
            let (ax, ay) = sobel::unpack(here[x]);
            let na = ax as i32 * ax as i32 + ay as i32 * ay as i32;
            for c2_deg in [22.5f64, 5.0, 89.0, 100.0, 170.0] {
                let c = c2_deg.to_radians().cos();
                let cc = (c * c) as f32;
                let c_pos = c >= 0.0;
                // SAFETY: 1 <= x <= w - 2 and both rows hold w + 1 words.
                let fast = unsafe { similar_neighbours_sse2(&above, &here, x, cc, c_pos) };
                assert_eq!(
                    fast,
                    similar_neighbours_scalar(&above, &here, x, cc, c_pos),
                    "round {round}, C2 {c2_deg}"
                );
                assert_eq!(fast.1, na, "round {round}");
            }
        }
    }
}
