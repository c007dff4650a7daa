//! The Sobel pass of line extraction: for every interior pixel, the
//! gradient components and the hysteresis flag (0 below the floor, 1 a weak
//! edge pixel, 2 a strong one above C1). Colour frames take the gradient of
//! whichever of R, G and B is strongest at the pixel (see the module doc of
//! `vision`).
//!
//! This is the hottest loop of the tool (every pixel of every frame, three
//! channels each), so it is written for the compiler's vectoriser: packed
//! RGB rows are split into planes first (a channel's neighbours 3 bytes
//! apart do not vectorise), and the channel choice is a value select, not a
//! branch (noise makes the winner unpredictable). On x86-64 CPUs with AVX2
//! an explicit kernel does 16 pixels at a time (chosen at run time); every
//! other CPU runs the portable kernel, and a test holds the two equal.

/// One row of the pass's output, handed on as soon as it is made, so that
/// the labelling reads it from L1 cache and no frame-sized gradient or
/// flag buffer is ever written (on a host whose L2 holds less than the
/// frame's RGB, gradients and flags together, those round trips through
/// L3 cost more than the arithmetic).
pub(super) struct SobelRow<'a> {
    /// The row (1 ..= h - 2; the border rows have no Sobel).
    pub(crate) y: usize,
    /// The gradients of the row above and of this row, packed as [`pack`]
    /// does, `w + 1` words each: the last is a spare zero, so that four
    /// words may be loaded at any interior column. Border columns (and the
    /// whole row above row 1) are zero.
    pub(crate) above: &'a [u32],
    pub(crate) here: &'a [u32],
    /// This row's flags, `w` bytes; the border columns are zero.
    pub(crate) flag: &'a [u8],
}

/// The pass's scratch, reused across frames: three rows of R, G and B
/// planes, a grey row's squared magnitudes, the AVX2 kernel's vertical
/// terms, and the two rows of output a [`SobelRow`] shows.
#[derive(Debug, Default, Clone)]
pub(super) struct Scratch {
    ring: Vec<u8>,
    m2: Vec<i32>,
    sd: Vec<i16>,
    out: RowPair,
}

/// Two rows of gradients (row `y` in slot `y % 2`) and one of flags.
#[derive(Debug, Default, Clone)]
struct RowPair {
    g: Vec<u32>,
    flag: Vec<u8>,
    w: usize,
}

impl RowPair {
    /// Zero both rows for a `w`-wide frame: border cells are never written,
    /// and the slot above row 1 stands for row 0.
    fn begin(&mut self, w: usize) {
        self.w = w;
        self.g.clear();
        self.g.resize(2 * (w + 1), 0);
        self.flag.clear();
        self.flag.resize(w, 0);
    }

    /// The row above `y` (shared), row `y`'s gradients (`w` words, to be
    /// written) and its flags.
    fn slots(&mut self, y: usize) -> (&[u32], &mut [u32], &mut [u8]) {
        let w = self.w;
        let (a, b) = self.g.split_at_mut(w + 1);
        let (above, here) = if y.is_multiple_of(2) {
            (&*b, a)
        } else {
            (&*a, b)
        };
        (above, &mut here[..w], &mut self.flag[..])
    }

    /// Row `y` as written, with the row above.
    fn row(&self, y: usize) -> SobelRow<'_> {
        let w = self.w;
        let (a, b) = self.g.split_at(w + 1);
        let (above, here) = if y.is_multiple_of(2) { (b, a) } else { (a, b) };
        SobelRow {
            y,
            above,
            here,
            flag: &self.flag,
        }
    }
}

/// Where the pass hands each row.
pub(super) type Sink<'s> = dyn FnMut(SobelRow) + 's;

/// A gradient `(gx, gy)` in one word: gx in the low 16 bits, gy in the
/// high, each as i16 (little-endian i16 pairs, what SSE2's `pmaddwd` takes).
#[inline(always)]
pub(super) fn pack(gx: i16, gy: i16) -> u32 {
    gx as u16 as u32 | (gy as u16 as u32) << 16
}

/// The components of a [`pack`]ed gradient.
#[inline(always)]
pub(super) fn unpack(g: u32) -> (i16, i16) {
    (g as u16 as i16, (g >> 16) as u16 as i16)
}

/// Squared-magnitude thresholds: (hysteresis floor, C1).
pub(super) type Thresholds2 = (i32, i32);

/// The strongest-channel Sobel of packed RGB (`3 w h` bytes, `w, h >= 3`),
/// each interior row handed to `sink` in order.
pub(super) fn rgb(
    rgb: &[u8],
    scratch: &mut Scratch,
    (w, h): (usize, usize),
    thresholds: Thresholds2,
    sink: &mut Sink,
) {
    scratch.ring.resize(9 * w, 0);
    scratch.out.begin(w);
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        unsafe { rgb_frame_avx2(rgb, scratch, (w, h), thresholds, sink) };
        return;
    }
    let Scratch { ring, out, .. } = scratch;
    rgb_frame(rgb, ring, out, (w, h), thresholds, sink, rgb_row);
}

/// The Sobel of a grey image (`w h` bytes, `w, h >= 3`), each interior row
/// handed to `sink` in order.
pub(super) fn grey(
    g: &[u8],
    scratch: &mut Scratch,
    (w, h): (usize, usize),
    (low, high): Thresholds2,
    sink: &mut Sink,
) {
    scratch.out.begin(w);
    scratch.m2.resize(w, 0);
    let Scratch { m2, out, .. } = scratch;
    let m2 = &mut m2[..w];
    for y in 1..h - 1 {
        let rows = (
            &g[(y - 1) * w..y * w],
            &g[y * w..(y + 1) * w],
            &g[(y + 1) * w..(y + 2) * w],
        );
        let (_, gp, flag) = out.slots(y);
        for x in 1..w - 1 {
            let (dx, dy, m) = sobel3(rows, x);
            (gp[x], m2[x]) = (pack(dx, dy), m);
        }
        for x in 1..w - 1 {
            flag[x] = (m2[x] > low) as u8 + (m2[x] > high) as u8;
        }
        sink(out.row(y));
    }
}

/// The rows of one channel plane: above, at and below the pixel's row.
type Rows<'a> = (&'a [u8], &'a [u8], &'a [u8]);

/// A row kernel: the three channels' rows, and the output row's gradients and flags.
#[cfg(test)]
type RowKernel = fn([Rows; 3], (&mut [u32], &mut [u8]), Thresholds2);

/// [`rgb_frame`] with the AVX2 row kernel, compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rgb_frame_avx2(
    rgb: &[u8],
    scratch: &mut Scratch,
    shape: (usize, usize),
    thresholds: Thresholds2,
    sink: &mut Sink,
) {
    // The kernel's scratch: two rows (vertical sums and differences) per channel.
    let Scratch { ring, sd, out, .. } = scratch;
    sd.resize(6 * shape.0, 0);
    rgb_frame(rgb, ring, out, shape, thresholds, sink, |rows, out, t| {
        // SAFETY: this closure runs only inside `rgb_frame_avx2`, which
        // requires AVX2.
        unsafe { avx2::rgb_row(rows, out, t, sd) }
    });
}

/// Each interior row of the frame: rows of packed RGB are split into
/// planes in a ring of three rows (each row split once, the ring stays in
/// L1 cache), then `kernel` takes the Sobel of the middle row, and `sink`
/// gets it.
#[inline(always)]
fn rgb_frame(
    rgb: &[u8],
    ring: &mut [u8],
    out: &mut RowPair,
    (w, h): (usize, usize),
    thresholds: Thresholds2,
    sink: &mut Sink,
    mut kernel: impl FnMut([Rows; 3], (&mut [u32], &mut [u8]), Thresholds2),
) {
    // Ring slot `s`, channel `c`: bytes `(3 s + c) w ..`.
    let split = |ring: &mut [u8], y: usize| {
        let (r, rest) = ring[3 * (y % 3) * w..][..3 * w].split_at_mut(w);
        let (g, b) = rest.split_at_mut(w);
        for (((p, r), g), b) in rgb[3 * y * w..3 * (y + 1) * w]
            .chunks_exact(3)
            .zip(r.iter_mut())
            .zip(g.iter_mut())
            .zip(b.iter_mut())
        {
            (*r, *g, *b) = (p[0], p[1], p[2]);
        }
    };
    split(ring, 0);
    split(ring, 1);
    for y in 1..h - 1 {
        split(ring, y + 1);
        let plane = |s: usize, c: usize| &ring[(3 * (s % 3) + c) * w..][..w];
        let rows = |c: usize| (plane(y - 1, c), plane(y, c), plane(y + 1, c));
        let (_, g, flag) = out.slots(y);
        kernel([rows(0), rows(1), rows(2)], (g, flag), thresholds);
        sink(out.row(y));
    }
}

/// The Sobel components and squared magnitude at column `x` of three rows
/// (above, at, below). |dx|, |dy| <= 4 * 255 = 1020: fits i16, and the
/// squared magnitude fits i32.
#[inline(always)]
fn sobel3((up, mid, dn): Rows, x: usize) -> (i16, i16, i32) {
    let (tl, tt, tr) = (up[x - 1] as i16, up[x] as i16, up[x + 1] as i16);
    let (l, r) = (mid[x - 1] as i16, mid[x + 1] as i16);
    let (bl, b, br) = (dn[x - 1] as i16, dn[x] as i16, dn[x + 1] as i16);
    let dx = (tr + 2 * r + br) - (tl + 2 * l + bl);
    let dy = (tl + 2 * tt + tr) - (bl + 2 * b + br);
    (dx, dy, dx as i32 * dx as i32 + dy as i32 * dy as i32)
}

/// The portable row kernel: pixels `from .. w - 1` of one row, each the
/// strongest channel's Sobel (ties go to the first: R, then G).
#[inline(always)]
fn rgb_pixels(
    rows: [Rows; 3],
    (g, flag): (&mut [u32], &mut [u8]),
    (low, high): Thresholds2,
    from: usize,
) {
    let w = g.len();
    let flag = &mut flag[..w];
    let rows = rows.map(|(u, m, d)| (&u[..w], &m[..w], &d[..w]));
    for x in from..w - 1 {
        let (mut bx, mut by, mut m) = sobel3(rows[0], x);
        for &ch in &rows[1..] {
            let (cx, cy, cm) = sobel3(ch, x);
            let stronger = cm > m;
            m = if stronger { cm } else { m };
            bx = if stronger { cx } else { bx };
            by = if stronger { cy } else { by };
        }
        g[x] = pack(bx, by);
        flag[x] = (m > low) as u8 + (m > high) as u8;
    }
}

fn rgb_row(rows: [Rows; 3], out: (&mut [u32], &mut [u8]), t: Thresholds2) {
    rgb_pixels(rows, out, t, 1);
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Rows, Thresholds2, rgb_pixels};
    use std::arch::x86_64::*;

    /// Sixteen bytes at `p[at..]`, widened to i16.
    ///
    /// # Safety
    /// AVX2, and `at + 16 <= p.len()`.
    #[inline(always)]
    unsafe fn load16(p: &[u8], at: usize) -> __m256i {
        debug_assert!(at + 16 <= p.len());
        // SAFETY: in bounds by the caller's contract; unaligned load.
        unsafe { _mm256_cvtepu8_epi16(_mm_loadu_si128(p.as_ptr().add(at) as *const __m128i)) }
    }

    /// `a + b` and `a - b` of sixteen i16 lanes: the kernel's adds.
    #[inline(always)]
    unsafe fn add(a: __m256i, b: __m256i) -> __m256i {
        // SAFETY: AVX2 (every caller is compiled with it).
        unsafe { _mm256_add_epi16(a, b) }
    }

    /// One channel's vertical Sobel terms of every column of a row: the
    /// smoothing `S = up + 2 mid + down` and the difference `D = up -
    /// down`. The kernel is separable: then `gx(x) = S(x + 1) - S(x - 1)`
    /// and `gy(x) = D(x - 1) + 2 D(x) + D(x + 1)`, the 3 x 3 Sobel exactly
    /// (integers), from five loads per channel instead of eight.
    ///
    /// # Safety
    /// AVX2; `s` and `d` as long as the rows.
    #[inline(always)]
    unsafe fn vertical((up, mid, dn): Rows, s: &mut [i16], d: &mut [i16]) {
        let w = s.len();
        assert!(d.len() == w && up.len() >= w && mid.len() >= w && dn.len() >= w);
        let mut x = 0;
        while x < w {
            // The last sixteen columns end at the row's end, overlapping the
            // vector before (they are rewritten with the same values): no
            // scalar tail. Rows narrower than sixteen go column by column.
            if x + 16 > w {
                if w < 16 {
                    break;
                }
                x = w - 16;
            }
            // SAFETY: x + 16 <= w bounds every load and store.
            unsafe {
                let (u, m, b) = (load16(up, x), load16(mid, x), load16(dn, x));
                let sum = add(add(u, b), _mm256_slli_epi16(m, 1));
                _mm256_storeu_si256(s.as_mut_ptr().add(x) as *mut __m256i, sum);
                let diff = _mm256_sub_epi16(u, b);
                _mm256_storeu_si256(d.as_mut_ptr().add(x) as *mut __m256i, diff);
            }
            x += 16;
        }
        for x in x..w {
            let (u, m, b) = (up[x] as i16, mid[x] as i16, dn[x] as i16);
            (s[x], d[x]) = (u + 2 * m + b, u - b);
        }
    }

    /// One channel's Sobel of pixels `x .. x + 16` from its vertical terms:
    /// (gx, gy) as i16 and the squared magnitudes as two i32 vectors in
    /// `unpacklo`/`unpackhi` order (pixels 0-3 and 8-11, then 4-7 and
    /// 12-15), which `packs` turns back into pixel order.
    ///
    /// # Safety
    /// AVX2, `x >= 1` and `x + 17 <= len` of `s` and `d`.
    #[inline(always)]
    unsafe fn channel(s: &[i16], d: &[i16], x: usize) -> (__m256i, __m256i, __m256i, __m256i) {
        debug_assert!(x >= 1 && x + 17 <= s.len() && x + 17 <= d.len());
        // SAFETY: x - 1 .. x + 17 lies inside both rows (the contract).
        unsafe {
            let at = |r: &[i16], k: usize| _mm256_loadu_si256(r.as_ptr().add(k) as *const __m256i);
            let gx = _mm256_sub_epi16(at(s, x + 1), at(s, x - 1));
            let gy = add(
                add(at(d, x - 1), at(d, x + 1)),
                _mm256_slli_epi16(at(d, x), 1),
            );
            // gx^2 + gy^2 of each pixel: multiply-add of interleaved pairs.
            let lo = _mm256_unpacklo_epi16(gx, gy);
            let hi = _mm256_unpackhi_epi16(gx, gy);
            (gx, gy, _mm256_madd_epi16(lo, lo), _mm256_madd_epi16(hi, hi))
        }
    }

    /// The AVX2 row kernel: sixteen pixels at a time, the rest of the row
    /// by the portable kernel. Same results as the portable kernel, bit for
    /// bit (ties go to the first channel: the comparisons are strict).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn rgb_row(
        rows: [Rows; 3],
        (g, flag): (&mut [u32], &mut [u8]),
        (low, high): Thresholds2,
        sd: &mut [i16],
    ) {
        let w = g.len();
        assert!(flag.len() == w && sd.len() >= 6 * w);
        assert!(
            rows.iter()
                .all(|r| r.0.len() >= w && r.1.len() >= w && r.2.len() >= w)
        );
        // Per channel c: S at `sd[2 c w ..]`, D at `sd[(2 c + 1) w ..]`.
        for (c, chunk) in sd.chunks_exact_mut(2 * w).take(3).enumerate() {
            let (s, d) = chunk.split_at_mut(w);
            // SAFETY: AVX2 (this function's contract); lengths asserted above.
            unsafe { vertical(rows[c], s, d) };
        }
        let sd: &[i16] = sd;
        let plane = |k: usize| &sd[k * w..(k + 1) * w];
        let (s, d) = (
            [plane(0), plane(2), plane(4)],
            [plane(1), plane(3), plane(5)],
        );
        let (vlow, vhigh) = (_mm256_set1_epi32(low), _mm256_set1_epi32(high));
        let mut x = 1;
        while x + 1 < w {
            // The last sixteen pixels end at the last interior column,
            // overlapping the vector before (rewritten with the same
            // values): no scalar tail. Rows of fewer than 18 columns go to
            // the portable kernel.
            if x + 17 > w {
                if w < 18 {
                    break;
                }
                x = w - 17;
            }
            // SAFETY: AVX2 (this function's contract); 1 <= x and x + 17 <= w
            // bound every load, and x + 16 <= w every store.
            unsafe {
                let (mut bx, mut by, mut blo, mut bhi) = channel(s[0], d[0], x);
                for c in 1..3 {
                    let (cx, cy, clo, chi) = channel(s[c], d[c], x);
                    let stronger = _mm256_packs_epi32(
                        _mm256_cmpgt_epi32(clo, blo),
                        _mm256_cmpgt_epi32(chi, bhi),
                    );
                    bx = _mm256_blendv_epi8(bx, cx, stronger);
                    by = _mm256_blendv_epi8(by, cy, stronger);
                    blo = _mm256_max_epi32(blo, clo);
                    bhi = _mm256_max_epi32(bhi, chi);
                }
                // (gx, gy) pairs in pixel order: unpack works within
                // 128-bit lanes (pixels 0-3 and 8-11, then 4-7 and 12-15).
                let (lo, hi) = (_mm256_unpacklo_epi16(bx, by), _mm256_unpackhi_epi16(bx, by));
                let gp = g.as_mut_ptr().add(x) as *mut __m256i;
                _mm256_storeu_si256(gp, _mm256_permute2x128_si256(lo, hi, 0x20));
                _mm256_storeu_si256(gp.add(1), _mm256_permute2x128_si256(lo, hi, 0x31));
                // Flags 0, 1, 2: minus the sum of the two all-ones masks.
                let above = |t: __m256i| {
                    _mm256_packs_epi32(_mm256_cmpgt_epi32(blo, t), _mm256_cmpgt_epi32(bhi, t))
                };
                let f16 = _mm256_sub_epi16(
                    _mm256_setzero_si256(),
                    _mm256_add_epi16(above(vlow), above(vhigh)),
                );
                // packus works within 128-bit lanes: bytes 0-7 of each lane
                // hold pixels 0-7 and 8-15; gather those two quadwords.
                let bytes = _mm256_permute4x64_epi64(_mm256_packus_epi16(f16, f16), 0b1000);
                _mm_storeu_si128(
                    flag.as_mut_ptr().add(x) as *mut __m128i,
                    _mm256_castsi256_si128(bytes),
                );
            }
            x += 16;
        }
        rgb_pixels(rows, (g, flag), (low, high), x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(n: usize, mut s: u64) -> Vec<u8> {
        (0..n)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s >> 32) as u8
            })
            .collect()
    }

    /// The rows a pass hands on, gathered into whole frames (gradients,
    /// flags), checking on the way that each row's `above` is the row
    /// before (zero above row 1).
    fn collect((w, h): (usize, usize), pass: impl FnOnce(&mut Sink)) -> (Vec<u32>, Vec<u8>) {
        let (mut g, mut flag) = (vec![0; w * h], vec![0; w * h]);
        let mut next = 1;
        pass(&mut |r: SobelRow| {
            assert_eq!(r.y, next, "rows in order");
            next += 1;
            assert!(r.above.len() == w + 1 && r.here.len() == w + 1 && r.flag.len() == w);
            assert_eq!((r.above[w], r.here[w]), (0, 0), "spare words stay zero");
            let above = &g[(r.y - 1) * w..r.y * w];
            assert_eq!(&r.above[..w], above, "row {} above", r.y);
            g[r.y * w..(r.y + 1) * w].copy_from_slice(&r.here[..w]);
            flag[r.y * w..(r.y + 1) * w].copy_from_slice(r.flag);
        });
        assert_eq!(next, h - 1, "every interior row");
        (g, flag)
    }

    fn run(rgb_bytes: &[u8], (w, h): (usize, usize), kernel: RowKernel) -> (Vec<u32>, Vec<u8>) {
        let mut ring = vec![0; 9 * w];
        let mut out = RowPair::default();
        out.begin(w);
        collect((w, h), |sink| {
            rgb_frame(
                rgb_bytes,
                &mut ring,
                &mut out,
                (w, h),
                (1600, 5776),
                sink,
                kernel,
            )
        })
    }

    /// The dispatched pass (AVX2 where the CPU has it) equals the portable
    /// kernel bit for bit, on noise (every channel wins somewhere, ties
    /// included: saturated and flat patches) and widths around the
    /// 16-pixel blocks.
    #[test]
    fn dispatched_kernel_equals_portable_kernel() {
        let mut scratch = Scratch::default();
        for (w, h) in [
            (3, 3),
            (15, 4),
            (16, 4),
            (17, 4),
            (18, 5),
            (19, 4),
            (33, 7),
            (34, 4),
            (646, 12),
            (100, 3),
        ] {
            let mut bytes = noise(3 * w * h, 0x9e37_79b9_7f4a_7c15 ^ (w * h) as u64);
            // A flat block and a saturated block: ties between channels.
            for b in bytes.iter_mut().take(3 * w) {
                *b = 200;
            }
            for b in bytes.iter_mut().skip(3 * w).take(3 * w / 2) {
                *b = 255;
            }
            let want = run(&bytes, (w, h), rgb_row);
            // One scratch for every shape, as a `LineExtractor` keeps it.
            let got = collect((w, h), |sink| {
                rgb(&bytes, &mut scratch, (w, h), (1600, 5776), sink)
            });
            assert_eq!(got, want, "{w} x {h}");
        }
    }

    /// A vertical step of 100 in blue only: gx = 4 * 100 on the two columns
    /// beside it, from the blue channel (R and G are flat), strong (above
    /// C1 = 76, squared 5776).
    #[test]
    fn strongest_channel_carries_the_gradient() {
        let (w, h) = (40, 5);
        let mut bytes = vec![50u8; 3 * w * h];
        for y in 0..h {
            for x in 20..w {
                bytes[3 * (y * w + x) + 2] = 150;
            }
        }
        let (g, flag) = collect((w, h), |sink| {
            rgb(&bytes, &mut Scratch::default(), (w, h), (1600, 5776), sink)
        });
        for y in 1..h - 1 {
            for x in 1..w - 1 {
                let i = y * w + x;
                let want = if x == 19 || x == 20 { 400 } else { 0 };
                assert_eq!(unpack(g[i]), (want, 0), "({x}, {y})");
                assert_eq!(flag[i], if want > 0 { 2 } else { 0 }, "({x}, {y})");
            }
        }
    }
}
