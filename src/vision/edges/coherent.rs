//! Straight parts of a wide region, by gradient-orientation coherence
//! (after LSD's region growing: Grompone von Gioi et al., IEEE PAMI 2010).
//!
//! Why: the labelling grows a region in raster order and lets its mean
//! direction stray up to `region_direction_factor` x C2 from a pixel's, so
//! that an aliased slanted edge (whose Sobel direction wobbles from step to
//! step) stays whole. On real photographs the same slack chains a straight
//! edge into whatever touches it with a similar direction: a soft bend, a
//! crossing texture, the second of two close parallel edges. Such a region is
//! wider than one edge, and its moment fit is the chord across all of it,
//! which lies on none of them. A single physical edge is a level line of the
//! image: along it every pixel's gradient is normal to it, whatever the
//! blur (a blurred edge is wide but coherent). So a region wider than one
//! edge is grown again from its own pixels: seeded at its strongest pixel
//! (whose direction is the least disturbed by noise: the angle error of a
//! gradient falls as noise over magnitude), a part takes each 8-connected
//! pixel of the region whose gradient is within C2 of the part's mean
//! gradient (factor 1: no drift), then the next part from the strongest
//! pixel left, and so on. Each part is then a region as any other (C3-C5,
//! hysteresis: it must hold a pixel above C1, and the validation).
//!
//! A thin region (an aliased edge is thin: its wobble is across a pixel or
//! two) keeps the labelling's growth, and so does a wide one whose largest
//! coherent part holds most of its pixels (one edge, blurred, with a few
//! pixels of a corner attached). Parts of one edge that a junction cut
//! apart are joined again (the crossing edge's pixels have its direction,
//! so the growth stops there).

use super::{Dir, EdgeRun, Fit, Region, fit_region};
use crate::vision::{LineParams, sobel};

/// One pixel of a region being regrown: position, gradient, squared magnitude.
#[derive(Debug, Clone, Copy)]
struct Px {
    x: u32,
    y: u32,
    gx: i32,
    gy: i32,
    m2: i32,
}

/// Reusable buffers of [`split`].
#[derive(Debug, Default, Clone)]
pub(super) struct Scratch {
    px: Vec<Px>,
    order: Vec<u32>,
    /// Index of the pixel at each cell of the region's bounding box (or NONE).
    grid: Vec<u32>,
    used: Vec<bool>,
    queue: Vec<u32>,
    part: Vec<u32>,
    /// Each pixel's part (NONE: left out), the parts, and each part's
    /// index among the lines written (NONE: merged away or failing C3/C4).
    part_of: Vec<u32>,
    parts: Vec<Part>,
    fit_of: Vec<u32>,
}

const NONE: u32 = u32::MAX;

/// The straight parts of the region made of `runs` (each with its row),
/// appended to `out` as fits that pass C3 and C4 of `p` and hold a pixel
/// whose squared magnitude is above `strong2` (C1); `grads` is the frame's
/// packed gradient store (`w` wide). False, and nothing appended, when the
/// region is one coherent edge after all (its largest part holds
/// [`KEEP_SHARE`] of its pixels): it then keeps its own fit. Parts come in
/// the order of their seeds (strongest first, ties in raster order):
/// deterministic.
pub(super) fn split(
    runs: &[(u32, EdgeRun)],
    grads: &[u32],
    w: usize,
    p: &LineParams,
    strong2: i32,
    s: &mut Scratch,
    out: &mut Vec<Fit>,
) -> bool {
    let Some((x0, y0, bw, bh)) = gather_pixels(runs, grads, w, s) else {
        return false;
    };
    let loose = LineParams {
        thickness_max: f64::INFINITY,
        pixels_min: 2,
        ..*p
    };
    let c = p.direction_difference_max.cos();
    grow_parts(s, (x0, y0, bw, bh), c, strong2);
    let largest = s.parts.iter().map(|q| q.m.m00).max().unwrap_or(0);
    if largest as f64 >= KEEP_SHARE * s.px.len() as f64 {
        return false;
    }
    fit_parts(s, &loose);
    join_parts(s, c, &loose);
    let first = out.len();
    s.fit_of.clear();
    for part in &s.parts {
        let f = if part.root == s.fit_of.len() as u32 {
            fit_region(&part.m, p).map(|mut f| {
                f.dir = part.sum;
                out.push(f);
                (out.len() - 1) as u32
            })
        } else {
            None
        };
        s.fit_of.push(f.unwrap_or(NONE));
    }
    // Extents: the extreme projections of each line's pixels.
    for (k, q) in s.px.iter().enumerate() {
        let part = s.part_of[k];
        if part == NONE {
            continue;
        }
        let fi = s.fit_of[s.parts[part as usize].root as usize];
        if fi == NONE {
            continue;
        }
        let f = &mut out[fi as usize];
        let t = (q.x as f64 + 0.5 - f.cx) * f.ux + (q.y as f64 + 0.5 - f.cy) * f.uy;
        f.tmin = f.tmin.min(t);
        f.tmax = f.tmax.max(t);
    }
    debug_assert!(out[first..].iter().all(|f| f.tmin <= f.tmax));
    true
}

/// The region's pixels with their gradients into `s.px`, and a grid of
/// their indices over its bounding box: the box's corner and size, `None`
/// for a region without pixels.
fn gather_pixels(
    runs: &[(u32, EdgeRun)],
    grads: &[u32],
    w: usize,
    s: &mut Scratch,
) -> Option<(u32, u32, usize, usize)> {
    s.px.clear();
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0u32, 0u32);
    for (y, r) in runs {
        for x in r.x0..=r.x1 {
            let (gx, gy) = sobel::unpack(grads[*y as usize * w + x as usize]);
            let (gx, gy) = (gx as i32, gy as i32);
            s.px.push(Px {
                x,
                y: *y,
                gx,
                gy,
                m2: gx * gx + gy * gy,
            });
        }
        x0 = x0.min(r.x0);
        x1 = x1.max(r.x1);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if s.px.is_empty() {
        return None;
    }
    let (bw, bh) = ((x1 - x0 + 1) as usize, (y1 - y0 + 1) as usize);
    s.grid.clear();
    s.grid.resize(bw * bh, NONE);
    for (k, q) in s.px.iter().enumerate() {
        s.grid[(q.y - y0) as usize * bw + (q.x - x0) as usize] = k as u32;
    }
    Some((x0, y0, bw, bh))
}

/// Grow the region's parts the way LSD grows its regions: from the
/// strongest pixel left (above `strong2`, C1), each 8-connected pixel whose
/// gradient lies within the angle whose cosine is `c` of the part's mean
/// direction, into `s.parts` (the grid over the box `x0, y0, bw, bh`).
fn grow_parts(s: &mut Scratch, (x0, y0, bw, bh): (u32, u32, usize, usize), c: f64, strong2: i32) {
    // Strongest first; the pixels come in raster order, and the sort is
    // stable, so ties stay in raster order.
    s.order.clear();
    s.order.extend(0..s.px.len() as u32);
    let px = &s.px;
    s.order
        .sort_by_key(|&k| std::cmp::Reverse(px[k as usize].m2));
    s.used.clear();
    s.used.resize(s.px.len(), false);
    s.part_of.clear();
    s.part_of.resize(s.px.len(), NONE);
    s.parts.clear();
    for &seed in &s.order {
        if s.used[seed as usize] {
            continue;
        }
        let q = s.px[seed as usize];
        // Below C1 every part left would be a weak one (Canny's rule).
        if q.m2 <= strong2 {
            break;
        }
        s.used[seed as usize] = true;
        s.queue.clear();
        s.queue.push(seed);
        s.part.clear();
        let mut sum = Dir {
            x: q.gx as f64,
            y: q.gy as f64,
        };
        let mut head = 0;
        while head < s.queue.len() {
            let k = s.queue[head];
            head += 1;
            s.part.push(k);
            let (cx, cy) = (s.px[k as usize].x - x0, s.px[k as usize].y - y0);
            for (dx, dy) in [
                (-1i32, -1i32),
                (0, -1),
                (1, -1),
                (-1, 0),
                (1, 0),
                (-1, 1),
                (0, 1),
                (1, 1),
            ] {
                let (nx, ny) = (cx as i32 + dx, cy as i32 + dy);
                if nx < 0 || ny < 0 || nx >= bw as i32 || ny >= bh as i32 {
                    continue;
                }
                let n = s.grid[ny as usize * bw + nx as usize];
                if n == NONE || s.used[n as usize] {
                    continue;
                }
                let g = s.px[n as usize];
                let gd = Dir {
                    x: g.gx as f64,
                    y: g.gy as f64,
                };
                if gd.within_angle(sum, c) {
                    s.used[n as usize] = true;
                    sum = sum.add(Dir {
                        x: g.gx as f64,
                        y: g.gy as f64,
                    });
                    s.queue.push(n);
                }
            }
        }
        let mut m = Region::default();
        for &k in &s.part {
            let q = s.px[k as usize];
            s.part_of[k as usize] = s.parts.len() as u32;
            m.add_run(
                &EdgeRun {
                    x0: q.x,
                    x1: q.x,
                    tag: 0,
                },
                q.y,
            );
        }
        s.parts.push(Part {
            m,
            sum,
            line: None,
            root: s.parts.len() as u32,
        });
    }
}

/// Each part's own line (loose: any thickness) and its extents.
fn fit_parts(s: &mut Scratch, loose: &LineParams) {
    for q in s.parts.iter_mut() {
        q.line = fit_region(&q.m, loose);
    }
    for (k, q) in s.px.iter().enumerate() {
        let part = s.part_of[k];
        if part == NONE {
            continue;
        }
        if let Some(f) = s.parts[part as usize].line.as_mut() {
            let t = (q.x as f64 + 0.5 - f.cx) * f.ux + (q.y as f64 + 0.5 - f.cy) * f.uy;
            f.tmin = f.tmin.min(t);
            f.tmax = f.tmax.max(t);
        }
    }
}

/// Join the parts a junction cut apart (see the comment inside).
fn join_parts(s: &mut Scratch, c: f64, loose: &LineParams) {
    // Parts of one straight edge that a junction cut apart (the pixels
    // where another edge meets it have the other's direction, so the
    // growth stops there) are one line again: their gradients agree within
    // C2, together they are as thin as the wider of them (within half a
    // pixel), and they are at most a Sobel window's width apart along it. The
    // strongest first, each joining the first earlier line it continues.
    for j in 1..s.parts.len() {
        let Some(b) = s.parts[j].line else {
            continue;
        };
        for i in 0..j.min(MERGE_WITH) {
            if s.parts[i].root != i as u32 {
                continue;
            }
            let Some(a) = s.parts[i].line else {
                continue;
            };
            if !s.parts[i].sum.within_angle(s.parts[j].sum, c) || !continues(&a, &b) {
                continue;
            }
            let m = s.parts[i].m.plus(&s.parts[j].m);
            let Some(mut f) = fit_region(&m, loose) else {
                continue;
            };
            if f.half_width > a.half_width.max(b.half_width) + MERGE_SLACK_PX {
                continue;
            }
            // The joined line's extents: the ends of both, on its axis.
            for g in [&a, &b] {
                for t in [g.tmin, g.tmax] {
                    let (x, y) = (g.cx + t * g.ux, g.cy + t * g.uy);
                    let u = (x - f.cx) * f.ux + (y - f.cy) * f.uy;
                    f.tmin = f.tmin.min(u);
                    f.tmax = f.tmax.max(u);
                }
            }
            s.parts[i].m = m;
            s.parts[i].sum = s.parts[i].sum.add(s.parts[j].sum);
            s.parts[i].line = Some(f);
            s.parts[j].root = i as u32;
            break;
        }
    }
}

/// Earlier lines a part is compared with (a textured blob can make
/// hundreds of parts; its first, strongest, are where a line would be).
const MERGE_WITH: usize = 64;

/// A region whose largest coherent part holds this share of its pixels is
/// one edge with a few pixels attached (a corner's, a crossing's): it keeps
/// the labelling's region, blur and all.
const KEEP_SHARE: f64 = 0.75;

/// How much wider than the wider of two parts their union may be and still
/// be one line, pixels (half a pixel: about a pixel of offset between them).
const MERGE_SLACK_PX: f64 = 0.5;

/// The widest gap along the line between two parts of one edge, pixels: a
/// junction disturbs the 3 x 3 Sobel window either side of the crossing
/// edge, and one pixel more for the crossing edge's own blur.
const JUNCTION_GAP_PX: f64 = 4.0;

/// Whether line `b` continues line `a`: the gap between their extents
/// along `a` is at most [`JUNCTION_GAP_PX`] (their overlap, if any, is no gap).
fn continues(a: &Fit, b: &Fit) -> bool {
    let along = |x: f64, y: f64| (x - a.cx) * a.ux + (y - a.cy) * a.uy;
    let e0 = along(b.cx + b.tmin * b.ux, b.cy + b.tmin * b.uy);
    let e1 = along(b.cx + b.tmax * b.ux, b.cy + b.tmax * b.uy);
    let gap = (e0.min(e1) - a.tmax).max(a.tmin - e1.max(e0));
    gap <= JUNCTION_GAP_PX
}

/// A part of a region being split: its moments, gradient sum, half width,
/// and the part it was merged into (itself if none).
#[derive(Debug, Clone, Copy)]
struct Part {
    m: Region,
    sum: Dir,
    /// Its line (any thickness) with its pixels' extents, once they are known.
    line: Option<Fit>,
    root: u32,
}

#[cfg(test)]
mod tests {
    use super::{Fit, continues};
    use crate::vision::edges::Dir;
    use crate::vision::{ImageLine, LineExtractor, LineParams};
    use image::{GrayImage, Luma};

    /// The shipped line parameters with the coherent regrowth on (or off).
    fn params(split: bool) -> LineParams {
        let mut t = crate::thresholds::Thresholds::yamabico();
        t.edges.coherent_split = split;
        LineParams::from_thresholds(&t)
    }

    /// A step of 100 grey levels (70 to 170) across the signed distance
    /// `d(x, y)` (bright where positive), blurred by a Gaussian lens of
    /// sigma 1.5 px (the step's profile is the normal CDF of d / sigma, by
    /// the logistic approximation, within 0.01 of it).
    fn blurred_step(w: u32, h: u32, d: impl Fn(f64, f64) -> f64) -> GrayImage {
        GrayImage::from_fn(w, h, |x, y| {
            let s = d(x as f64 + 0.5, y as f64 + 0.5) / 1.5;
            Luma([(70.0 + 100.0 * cdf(s)).round() as u8])
        })
    }

    /// The standard normal CDF, logistic approximation (within 0.01).
    fn cdf(s: f64) -> f64 {
        1.0 / (1.0 + (-1.702 * s).exp())
    }

    /// Direction of a line from p1 to p2, degrees in (-90, 90] (image axes).
    fn direction_deg(l: &ImageLine) -> f64 {
        let a = (l.p2.y - l.p1.y).atan2(l.p2.x - l.p1.x).to_degrees();
        if a > 90.0 {
            a - 180.0
        } else if a <= -90.0 {
            a + 180.0
        } else {
            a
        }
    }

    /// An edge that bends by 30 deg (more than C2, less than the labelling's
    /// 2 C2 for a region's mean): horizontal at y = 150 left of x = 200,
    /// then rising at 30 deg to the right border. Blurred, it is one wide
    /// region to the labelling, whose fit is a chord on neither arm (or
    /// nothing, too thick for C3); regrown by coherence it is its two
    /// arms, each at its own angle within half a degree and about its own
    /// length (200 px and 230 px to the borders, less the border's pixel).
    #[test]
    fn a_bent_edge_becomes_its_two_straight_arms() {
        let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
        let img = blurred_step(400, 300, |x, y| {
            let arm_a = y - 150.0;
            let arm_b = (x - 200.0) * s + (y - 150.0) * c;
            arm_a.max(arm_b)
        });
        let arms = |lines: &[ImageLine]| -> (usize, usize) {
            let near = |l: &ImageLine, deg: f64, len: f64| {
                (direction_deg(l) - deg).abs() < 0.5 && (l.length_px - len).abs() < 12.0
            };
            (
                lines.iter().filter(|l| near(l, 0.0, 199.0)).count(),
                lines.iter().filter(|l| near(l, -30.0, 229.0)).count(),
            )
        };
        let split = LineExtractor::new().lines(&img, &params(true));
        assert_eq!(arms(&split), (1, 1), "{split:?}");
        let grown = LineExtractor::new().lines(&img, &params(false));
        assert_ne!(arms(&grown), (1, 1), "{grown:?}");
    }

    /// A straight blurred edge (vertical, x = 200, rows 0 to 299, a step
    /// of 100 levels) that a weaker one crosses (horizontal, y = 150, 70
    /// levels): wide (blurred), so it is regrown, and it stays one line the
    /// whole height of the image (298 px: the border rows have no Sobel),
    /// within a quarter degree of vertical and half a pixel of x = 200; the
    /// crossing edge is two lines, cut by the stronger one.
    #[test]
    fn a_crossing_does_not_cut_a_straight_edge() {
        let img = GrayImage::from_fn(400, 300, |x, y| {
            let (x, y) = (x as f64 + 0.5, y as f64 + 0.5);
            let right = cdf((x - 200.0) / 1.5);
            let below = cdf((y - 150.0) / 1.5);
            Luma([(70.0 + 100.0 * right + 70.0 * below).round() as u8])
        });
        let lines = LineExtractor::new().lines(&img, &params(true));
        let vertical: Vec<&ImageLine> = lines
            .iter()
            .filter(|l| {
                (direction_deg(l).abs() - 90.0).abs() < 2.0 && (l.mid().x - 200.0).abs() < 3.0
            })
            .collect();
        assert_eq!(vertical.len(), 1, "{vertical:?}");
        let l = vertical[0];
        assert!((l.length_px - 298.0).abs() < 4.0, "{l:?}");
        assert!((direction_deg(l).abs() - 90.0).abs() < 0.25, "{l:?}");
        assert!(
            (l.p1.x - 200.0).abs() < 0.5 && (l.p2.x - 200.0).abs() < 0.5,
            "{l:?}"
        );
    }

    /// Two horizontal parts of one edge (y = 100): the second continues
    /// the first across a gap of up to a Sobel window and a pixel (4 px
    /// between their extreme pixel centres), not across 5 px; overlapping
    /// parts continue each other too.
    #[test]
    fn parts_continue_each_other_across_a_junction_gap_only() {
        let part = |x0: f64, x1: f64| Fit {
            cx: 0.5 * (x0 + x1),
            cy: 100.5,
            ux: 1.0,
            uy: 0.0,
            thickness: 0.01,
            pixels: 100,
            half_width: 1.0,
            dir: Dir { x: 0.0, y: 1.0 },
            tmin: -0.5 * (x1 - x0),
            tmax: 0.5 * (x1 - x0),
        };
        let a = part(10.5, 80.5);
        assert!(continues(&a, &part(84.5, 150.5)));
        assert!(continues(&part(84.5, 150.5), &a));
        assert!(!continues(&a, &part(85.5, 150.5)));
        assert!(!continues(&part(85.5, 150.5), &a));
        assert!(continues(&a, &part(60.5, 150.5)));
    }
}
