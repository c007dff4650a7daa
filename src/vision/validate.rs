//! A-contrario validation of fitted lines (after Desolneux, Moisan and
//! Morel, *Meaningful alignments*, IJCV 2000, as LSD uses it: Grompone von
//! Gioi et al., IEEE PAMI 2010).
//!
//! Why: a region of edge pixels is grown from local tests only (C1, C2), so
//! on real textures (foliage, brick, carpet, JPEG blocks) chains of
//! gradients that happen to agree make regions that C3-C5 accept, and every
//! such line is an unexplained line downstream. The question a-contrario
//! asks of a fitted segment is global: in the rectangle the segment covers,
//! how many pixels have a gradient orthogonal to it (within `tau`), and how
//! likely is that count in an image with no structure, where every
//! gradient direction is independent and uniform (each pixel aligned with
//! probability `p = tau / pi`)? The segment is kept when the expected
//! number of such chance alignments among all the rectangles one could test
//! in an image this size, the *number of false alarms*
//! `NFA = N_tests * P[Binomial(n, p) >= k]`, is below `10^nfa_log10_max`
//! (LSD: 1, i.e. `nfa_log10_max = 0`). `N_tests = (W H)^(5/2)`: the
//! rectangle's two endpoints anywhere among the `W H` pixels and `sqrt(W
//! H)` widths (LSD's count, without its factor 11 for the several
//! precisions it tries; we try one). The test has no contrast threshold of
//! its own: a weak but straight edge passes, a strong but ragged one fails.
//!
//! Each pixel's gradient is the one the line finder took (the strongest of
//! R, G, B for a colour frame, 3 x 3 Sobel), kept by the labelling for the
//! edge pixels (those above the hysteresis floor), so a pixel is aligned
//! exactly when it is one a region could have grown over. A pixel below
//! the floor has no trusted direction (LSD's "not defined", its
//! quantisation bound) and counts as not aligned.

/// What a validation needs of the frame and of the thresholds.
#[derive(Debug, Clone, Copy)]
pub(super) struct Validator<'a> {
    /// Each pixel's packed gradient ([`super::sobel::pack`]), zero below
    /// the hysteresis floor; `w h` words.
    pub(crate) grads: &'a [u32],
    pub(crate) w: usize,
    pub(crate) h: usize,
    /// cos tau (the alignment tolerance, C2).
    pub(crate) cos_tau: f64,
    /// ln p, ln (1 - p), with p = tau / pi.
    pub(crate) ln_p: f64,
    pub(crate) ln_q: f64,
    /// ln N_tests - ln 10 * nfa_log10_max: a segment is kept when the log
    /// binomial tail is below minus this (NFA = N_tests * tail <= 10^max).
    pub(crate) ln_budget: f64,
}

/// A segment to validate, image coordinates (pixel centres at +0.5).
#[derive(Debug, Clone, Copy)]
pub(super) struct Segment {
    /// One end and the unit direction; the other end is at `len` along it.
    pub(crate) ax: f64,
    pub(crate) ay: f64,
    pub(crate) ux: f64,
    pub(crate) uy: f64,
    pub(crate) len: f64,
    /// Half the rectangle's width, pixels.
    pub(crate) half_width: f64,
    /// The expected gradient direction (Sobel's signs: dx right, dy up),
    /// unit length: the segment's normal, towards the region's mean gradient.
    pub(crate) nx: f64,
    pub(crate) ny: f64,
}

impl<'a> Validator<'a> {
    /// `tau` radians; `nfa_log10_max` the largest log10 NFA kept.
    pub(crate) fn new(
        grads: &'a [u32],
        (w, h): (usize, usize),
        tau: f64,
        nfa_log10_max: f64,
    ) -> Validator<'a> {
        let p = (tau / std::f64::consts::PI).clamp(1e-9, 1.0 - 1e-9);
        let ln_tests = 2.5 * ((w * h).max(1) as f64).ln();
        Validator {
            grads,
            w,
            h,
            cos_tau: tau.cos(),
            ln_p: p.ln(),
            ln_q: (1.0 - p).ln(),
            ln_budget: ln_tests - std::f64::consts::LN_10 * nfa_log10_max,
        }
    }

    /// The gradient at interior pixel (x, y) (dx right, dy up; zero below
    /// the floor).
    #[inline]
    fn sobel(&self, x: usize, y: usize) -> (i32, i32) {
        let (gx, gy) = super::sobel::unpack(self.grads[y * self.w + x]);
        (gx as i32, gy as i32)
    }

    /// Pixels in the segment's rectangle and how many are aligned: the
    /// pixels whose centres lie within the half width of the line, column
    /// by column along a mostly horizontal segment (row by row along a
    /// mostly vertical one), between its two ends; the border (no Sobel)
    /// left out.
    pub(crate) fn count(&self, s: &Segment) -> (u32, u32) {
        let (mut n, mut k) = (0u32, 0u32);
        let horizontal = s.ux.abs() >= s.uy.abs();
        // Walk the major axis: coordinate `a` (x or y) and the minor `b`.
        let (a0, b0, ua, ub) = if horizontal {
            (s.ax, s.ay, s.ux, s.uy)
        } else {
            (s.ay, s.ax, s.uy, s.ux)
        };
        let (lo, hi) = {
            let e = a0 + ua * s.len;
            (a0.min(e), a0.max(e))
        };
        let (na, nb) = if horizontal {
            (self.w, self.h)
        } else {
            (self.h, self.w)
        };
        if na < 3 || nb < 3 || !lo.is_finite() || !hi.is_finite() {
            return (0, 0);
        }
        // Pixel centres at i + 0.5 in [lo, hi], interior only.
        let i0 = ((lo - 0.5).ceil().max(1.0)) as usize;
        let i1f = (hi - 0.5).floor().min((na - 2) as f64);
        if i1f < i0 as f64 {
            return (0, 0);
        }
        let i1 = i1f as usize;
        // Across the major axis the rectangle's half width grows by 1 / |ua|.
        let half = s.half_width / ua.abs().max(1e-9);
        let slope = ub / ua;
        let cos2 = self.cos_tau * self.cos_tau;
        for i in i0..=i1 {
            let c = i as f64 + 0.5;
            let b = b0 + (c - a0) * slope;
            let j0 = ((b - half - 0.5).ceil().max(1.0)) as usize;
            let j1f = (b + half - 0.5).floor().min((nb - 2) as f64);
            if j1f < j0 as f64 {
                continue;
            }
            for j in j0..=j1f as usize {
                let (x, y) = if horizontal { (i, j) } else { (j, i) };
                let (gx, gy) = self.sobel(x, y);
                n += 1;
                let m2 = gx * gx + gy * gy;
                let dot = gx as f64 * s.nx + gy as f64 * s.ny;
                // cos(angle) > cos tau, squared (tau < 90 deg: dot > 0).
                let aligned = dot > 0.0 && dot * dot > cos2 * m2 as f64;
                k += aligned as u32;
            }
        }
        (n, k)
    }

    /// Whether the segment is meaningful: NFA <= 10^nfa_log10_max.
    pub(crate) fn meaningful(&self, s: &Segment) -> bool {
        let (n, k) = self.count(s);
        ln_binomial_tail(n, k, self.ln_p, self.ln_q) < -self.ln_budget
    }
}

/// ln n! (exact sums up to 256, Stirling's series beyond, which is then
/// within 1e-12).
fn ln_factorial(n: u32) -> f64 {
    static SMALL: std::sync::OnceLock<[f64; 257]> = std::sync::OnceLock::new();
    let t = SMALL.get_or_init(|| {
        let mut t = [0.0; 257];
        for i in 1..257 {
            t[i] = t[i - 1] + (i as f64).ln();
        }
        t
    });
    if let Some(v) = t.get(n as usize) {
        return *v;
    }
    let x = n as f64;
    x * x.ln() - x + 0.5 * (std::f64::consts::TAU * x).ln() + 1.0 / (12.0 * x)
        - 1.0 / (360.0 * x * x * x)
}

/// ln P[Binomial(n, p) >= k], from ln p and ln (1 - p). The terms past the
/// k-th fall at least geometrically (by (n - i) p / ((i + 1) q)); summed
/// until they no longer change the total.
pub(super) fn ln_binomial_tail(n: u32, k: u32, ln_p: f64, ln_q: f64) -> f64 {
    if k == 0 {
        return 0.0;
    }
    if k > n {
        return f64::NEG_INFINITY;
    }
    let term = |i: u32| {
        ln_factorial(n) - ln_factorial(i) - ln_factorial(n - i)
            + i as f64 * ln_p
            + (n - i) as f64 * ln_q
    };
    let first = term(k);
    // Sum of exp(term(i) - first) for i >= k.
    let ratio_pq = (ln_p - ln_q).exp();
    let (mut sum, mut t) = (1.0f64, 1.0f64);
    let mut i = k;
    while i < n {
        t *= (n - i) as f64 / (i + 1) as f64 * ratio_pq;
        sum += t;
        i += 1;
        if t < sum * 1e-12 {
            break;
        }
    }
    (first + sum.ln()).min(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tail against direct sums of the binomial probabilities.
    #[test]
    fn binomial_tail_equals_the_direct_sum() {
        for (n, p) in [(10u32, 0.125f64), (60, 0.125), (300, 0.3), (7, 0.5)] {
            for k in 0..=n {
                let direct: f64 = (k..=n)
                    .map(|i| {
                        (ln_factorial(n) - ln_factorial(i) - ln_factorial(n - i)).exp()
                            * p.powi(i as i32)
                            * (1.0 - p).powi((n - i) as i32)
                    })
                    .sum();
                let got = ln_binomial_tail(n, k, p.ln(), (1.0 - p).ln());
                if direct > 1e-300 {
                    assert!(
                        (got - direct.ln()).abs() < 1e-9 * (1.0 + direct.ln().abs()),
                        "n {n} k {k} p {p}: {got} vs {}",
                        direct.ln()
                    );
                }
            }
        }
        // P[X >= n] = p^n.
        let got = ln_binomial_tail(40, 40, 0.125f64.ln(), 0.875f64.ln());
        assert!((got - 40.0 * 0.125f64.ln()).abs() < 1e-9);
    }

    /// Stirling's series joins the exact sums smoothly.
    #[test]
    fn ln_factorial_is_continuous_past_the_table() {
        let exact = |n: u32| (1..=n).map(|i| (i as f64).ln()).sum::<f64>();
        for n in [256u32, 257, 300, 5000] {
            assert!((ln_factorial(n) - exact(n)).abs() < 1e-8 * exact(n), "{n}");
        }
    }
}

/// Every interior pixel's 3 x 3 Sobel of a grey image, packed (tests).
#[cfg(test)]
fn grads(g: &[u8], w: usize, h: usize) -> Vec<u32> {
    let mut out = vec![0u32; w * h];
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let p = |dx: usize, dy: usize| g[(y + dy - 1) * w + x + dx - 1] as i32;
            let gx = (p(2, 0) + 2 * p(2, 1) + p(2, 2)) - (p(0, 0) + 2 * p(0, 1) + p(0, 2));
            let gy = (p(0, 0) + 2 * p(1, 0) + p(2, 0)) - (p(0, 2) + 2 * p(1, 2) + p(2, 2));
            out[y * w + x] = super::sobel::pack(gx as i16, gy as i16);
        }
    }
    out
}

/// The gradients of a 40 x 40 grey image with a vertical step (50 to 90)
/// between columns 19 and 20, its shape, and tau = 22.5 deg (tests).
#[cfg(test)]
fn step_40() -> (Vec<u32>, (usize, usize), f64) {
    let (w, h) = (40usize, 40usize);
    let g: Vec<u8> = (0..w * h)
        .map(|i| if i % w >= 20 { 90 } else { 50 })
        .collect();
    (grads(&g, w, h), (w, h), 22.5f64.to_radians())
}

#[cfg(test)]
mod count_tests {
    use super::*;

    /// A vertical step between columns 19 and 20 of a 40 x 40 grey image:
    /// a segment along it with half width 1 covers columns 19 and 20 of
    /// rows 1 ..= 38 (the border has no Sobel), 76 pixels, all aligned; the
    /// same segment turned 30 deg (more than tau = 22.5 deg) aligns none;
    /// and the NFA test keeps the first, whose n ln 8 is far above 2.5
    /// ln(1600), and not the second.
    #[test]
    fn a_step_aligns_every_pixel_of_its_rectangle() {
        let (gr, shape, tau) = step_40();
        let v = Validator::new(&gr, shape, tau, 0.0);
        let along = Segment {
            ax: 20.0,
            ay: 0.0,
            ux: 0.0,
            uy: 1.0,
            len: 40.0,
            half_width: 1.0,
            // Brighter to the right: Sobel's gradient points along +x.
            nx: 1.0,
            ny: 0.0,
        };
        assert_eq!(v.count(&along), (76, 76));
        assert!(v.meaningful(&along));
        // The opposite polarity aligns none.
        let flipped = Segment { nx: -1.0, ..along };
        assert_eq!(v.count(&flipped).1, 0);
        assert!(!v.meaningful(&flipped));
        let a = 30f64.to_radians();
        let turned = Segment {
            ax: 20.0 - 20.0 * a.sin(),
            ay: 20.0 - 20.0 * a.cos(),
            ux: a.sin(),
            uy: a.cos(),
            nx: a.cos(),
            ny: a.sin(),
            ..along
        };
        let (n, k) = v.count(&turned);
        assert!(n > 60, "{n}");
        assert_eq!(k, 0);
        assert!(!v.meaningful(&turned));
    }
}

#[cfg(test)]
mod budget_tests {
    use super::*;

    /// The NFA bound moves the way its name says: a larger
    /// `nfa_log10_max` keeps more. A 12-pixel perfect alignment in a 40 x
    /// 40 image has ln NFA = 2.5 ln 1600 + 12 ln(1/8) = -6.5 (log10 -2.8):
    /// kept at 0 and at -2, not at -3.
    #[test]
    fn a_larger_nfa_bound_keeps_more() {
        let (gr, shape, tau) = step_40();
        // Six rows of the two edge columns: 12 aligned pixels.
        let seg = Segment {
            ax: 20.0,
            ay: 10.0,
            ux: 0.0,
            uy: 1.0,
            len: 6.0,
            half_width: 1.0,
            nx: 1.0,
            ny: 0.0,
        };
        let v = |max: f64| Validator::new(&gr, shape, tau, max);
        assert_eq!(v(0.0).count(&seg), (12, 12));
        let want = (2.5 * 1600f64.ln() + 12.0 * 0.125f64.ln()) / std::f64::consts::LN_10;
        assert!((want + 2.82).abs() < 0.01, "{want}");
        assert!(v(0.0).meaningful(&seg));
        assert!(v(-2.0).meaningful(&seg));
        assert!(!v(-3.0).meaningful(&seg));
    }
}
