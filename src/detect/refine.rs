//! Pose refinement against the model lines, before matching.
//!
//! The thesis names odometry error as its main concern: a pose off by 2 cm
//! and 0.3 deg moves far model lines by several pixels, and unexplained
//! model-world mismatch turns into phantom obstacles. `solve` corrects the
//! pose by iterative least squares, with no further model views: the model
//! view is made once, its lines' 3-D endpoints are re-projected for a pose
//! offset ([`Reprojector`], holding visibility fixed). Vertical image lines
//! first vote for (heading, lateral) offsets on a grid, since nearest-line
//! association cannot bridge errors of many line spacings; from the best
//! few peaks, vertical and horizontal image lines are associated with the
//! nearest compatible model line and the Cauchy-weighted sum of squared
//! distances from image-line endpoints to the model lines is minimised over
//! (forward, left, heading) by Gauss-Newton, re-associating each iteration
//! (ICP style) with a shrinking gate. A component the lines do not
//! constrain (forward, down a hall) is held at the given value. The run
//! whose result explains the image lines best (`agreement`) wins, and the
//! pipeline keeps it only if it scores no worse than the given pose
//! ([`crate::pipeline::refine_pose`]).

use nalgebra::{Matrix3, Point3, Vector3};

use crate::camera::Camera;
use crate::frames::Pose2;
use crate::thresholds::RefinementThresholds;
use crate::view::{ModelLine, Pixel};
use crate::vision::{ImageLine, Orientation};

/// Soft count of image lines explained by model lines: each vertical or
/// horizontal image line adds `exp(-(d / sigma)^2)` for the nearest model
/// line of the same kind that overlaps it, `d` being the perpendicular
/// offset in pixels at the image line's middle. Diagonals are left out: they
/// are few, and their offsets mix position with angle.
/// Horizontal image lines pair only with model lines within `flat_max_deg`
/// of horizontal in the image (`refinement.flat_max_deg`).
pub(crate) fn agreement(
    image: &[ImageLine],
    model: &[ModelLine],
    sigma_px: f64,
    flat_max_deg: f64,
) -> f64 {
    let segs: Vec<Segment> = model
        .iter()
        .map(|m| Segment {
            a: m.p1,
            b: m.p2,
            vertical: m.vertical,
        })
        .collect();
    agreement_of(image, &segs, sigma_px, flat_max_deg)
}

/// A model line's image segment: all agreement needs.
#[derive(Debug, Clone, Copy)]
struct Segment {
    a: Pixel,
    b: Pixel,
    vertical: bool,
}

fn agreement_of(image: &[ImageLine], model: &[Segment], sigma_px: f64, flat_max_deg: f64) -> f64 {
    let s2 = sigma_px * sigma_px;
    // Once, not for every pair of lines (a libm call each).
    let flat_tan = flat_tangent(flat_max_deg);
    image
        .iter()
        .filter_map(|l| {
            let m = l.mid();
            let d = match l.orientation {
                Orientation::Vertical => model
                    .iter()
                    .filter(|ml| ml.vertical)
                    .filter_map(|ml| offset_at_row(ml, m.y).map(|x| (x - m.x).abs()))
                    .min_by(f64::total_cmp),
                Orientation::Horizontal => model
                    .iter()
                    .filter(|ml| !ml.vertical && is_flat(ml, flat_tan))
                    .filter_map(|ml| offset_at_col(ml, m.x).map(|y| (y - m.y).abs()))
                    .min_by(f64::total_cmp),
                Orientation::Diagonal => None,
            }?;
            Some((-(d * d) / s2).exp())
        })
        .sum()
}

/// How far past its ends a model line still counts as spanning a row or
/// column, pixels: a tolerance for where line ends fall (a fitted line ends
/// half a pixel past its extreme pixels, a model line's end is cut by
/// clipping), not a detection threshold.
const SPAN_SLACK_PX: f64 = 1.0;

/// A model line's column at `row`, if it spans that row.
fn offset_at_row(ml: &Segment, row: f64) -> Option<f64> {
    let (a, b) = (ml.a, ml.b);
    let (lo, hi) = (a.y.min(b.y), a.y.max(b.y));
    if row < lo - SPAN_SLACK_PX || row > hi + SPAN_SLACK_PX || (b.y - a.y).abs() < 1e-9 {
        return None;
    }
    Some(a.x + (row - a.y) * (b.x - a.x) / (b.y - a.y))
}

/// A model line's row at `col`, if it spans that column.
fn offset_at_col(ml: &Segment, col: f64) -> Option<f64> {
    let (a, b) = (ml.a, ml.b);
    let (lo, hi) = (a.x.min(b.x), a.x.max(b.x));
    if col < lo - SPAN_SLACK_PX || col > hi + SPAN_SLACK_PX || (b.x - a.x).abs() < 1e-9 {
        return None;
    }
    Some(a.y + (col - a.x) * (b.y - a.y) / (b.x - a.x))
}

/// Within `flat_max_deg` of horizontal in the image (`flat_tan` is its
/// tangent, [`flat_tangent`]): a non-vertical model line a horizontal image
/// line may lie on, in [`agreement`] and in the refinement's association
/// alike (`refinement.flat_max_deg`).
fn is_flat(ml: &Segment, flat_tan: f64) -> bool {
    let (dx, dy) = (ml.b.x - ml.a.x, ml.b.y - ml.a.y);
    dy.abs() <= dx.abs() * flat_tan
}

/// The tangent [`is_flat`] compares slopes with.
fn flat_tangent(flat_max_deg: f64) -> f64 {
    flat_max_deg.to_radians().tan()
}

/// Projects robot-frame points into the camera's ideal image from a pose offset, for pose
/// refinement (built once per camera).
#[derive(Debug, Clone)]
pub struct Reprojector {
    robot_to_optical: Matrix3<f64>,
    /// The optical centre in the robot frame, metres.
    centre: Vector3<f64>,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    near: f64,
}

impl Reprojector {
    /// The projector of `camera`'s mounting and intrinsics.
    pub fn new(camera: &Camera) -> Reprojector {
        Reprojector {
            robot_to_optical: camera.robot_to_optical(),
            centre: Vector3::new(camera.forward_m, camera.lateral_m, camera.height_m),
            fx: camera.fx,
            fy: camera.fy,
            cx: camera.cx,
            cy: camera.cy,
            near: camera.near_m,
        }
    }

    /// Pixel of `p` (robot frame at the view's pose) seen from that pose
    /// composed with `off` (forward, left in metres and heading in radians,
    /// in the view pose's own frame, as [`Pose2::compose`] takes it). `None`
    /// when the point falls nearer than the near clip plane.
    pub(crate) fn pixel(&self, p: &Point3<f64>, off: Pose2) -> Option<Pixel> {
        // A fixed point in the moved robot's frame: R(-theta) (p - t).
        let (s, c) = off.theta.sin_cos();
        let (x, y) = (p.x - off.x, p.y - off.y);
        let q = Vector3::new(c * x + s * y, -s * x + c * y, p.z);
        let o = self.robot_to_optical * (q - self.centre);
        (o.z >= self.near).then(|| Pixel {
            x: self.cx + self.fx * o.x / o.z,
            y: self.cy + self.fy * o.y / o.z,
        })
    }

    /// Both ends of a model line from the offset pose.
    pub fn line(&self, l: &ModelLine, off: Pose2) -> Option<(Pixel, Pixel)> {
        Some((self.pixel(&l.p1_robot, off)?, self.pixel(&l.p2_robot, off)?))
    }
}

/// What [`solve`] found: the correction and how it got there.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Solution {
    /// The correction in the view pose's own frame (forward, left, heading).
    pub(crate) offset: Pose2,
    /// Gauss-Newton iterations run.
    pub(crate) iterations: u32,
    /// Image lines associated with a model line at the last iteration.
    pub(crate) lines_matched: usize,
    /// Components (forward, lateral, heading) held at the given value
    /// because the associated lines did not constrain them.
    pub(crate) held: [bool; 3],
    /// What the lines say about the correction, at the last iteration: the
    /// Cauchy-weighted normal matrix over the residuals' variance (the
    /// weighted squared residuals over the degrees of freedom), the inverse
    /// of the correction's covariance in (forward m, left m, heading rad).
    /// Zero where no iteration ran; held components' rows mean nothing.
    pub(crate) information: Matrix3<f64>,
}

impl Solution {
    /// No correction: the given pose stands.
    const NONE: Solution = Solution {
        offset: Pose2::IDENTITY,
        iterations: 0,
        lines_matched: 0,
        held: [false; 3],
        information: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };
}

/// One image line paired with one model line.
struct Pair {
    ends: [Pixel; 2],
    model: usize,
}

fn as_pose(x: &[f64; 3]) -> Pose2 {
    Pose2 {
        x: x[0],
        y: x[1],
        theta: x[2],
    }
}

/// Unit direction and length of the line from `a` to `b` (`None` if it has none).
fn line_frame(a: Pixel, b: Pixel) -> Option<(f64, f64, f64)> {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    // Not `hypot`: this is hot, and pixel magnitudes cannot overflow.
    let len = (dx * dx + dy * dy).sqrt();
    (len > 1e-9).then_some((dx / len, dy / len, len))
}

/// Correct the pose of the view whose lines are `model` so that they explain
/// the vertical and horizontal `image` lines best (see the module comment).
/// Deterministic: fixed order, first of equals, no randomness.
pub(crate) fn solve(
    image: &[ImageLine],
    model: &[ModelLine],
    camera: &Camera,
    t: &RefinementThresholds,
) -> Solution {
    let rp = Reprojector::new(camera);
    let scored: Vec<&ImageLine> = image
        .iter()
        .filter(|l| l.orientation != Orientation::Diagonal)
        .collect();
    // Nearest-line association only works once the model lies within about
    // half a line spacing of the image, which 1 deg (21 px) is not: start
    // from where the vertical lines vote the pose to be. Lateral offset and
    // heading trade against each other for all but the nearest lines, and
    // close parallel edges (door frames) make nearest-line local minima
    // along that valley, so the best few vote peaks are each refined and
    // the one that explains the image lines best wins (the first of equals).
    let mut best: Option<(f64, Solution)> = None;
    if scored.len() < t.lines_min as usize {
        return Solution::NONE;
    }
    for start in vote(&scored, model, &rp, t) {
        let sol = gauss_newton(&scored, model, &rp, t, start);
        let segs: Vec<Segment> = model
            .iter()
            .filter_map(|l| {
                let (a, b) = rp.line(l, sol.offset)?;
                Some(Segment {
                    a,
                    b,
                    vertical: l.vertical,
                })
            })
            .collect();
        let score = agreement_of(image, &segs, t.agreement_sigma_px, t.flat_max_deg);
        if best.as_ref().is_none_or(|(b, _)| score > *b) {
            best = Some((score, sol));
        }
    }
    best.map_or(Solution::NONE, |b| b.1)
}

/// Gauss-Newton with re-association from `start` (forward, left, heading).
fn gauss_newton(
    scored: &[&ImageLine],
    model: &[ModelLine],
    rp: &Reprojector,
    t: &RefinementThresholds,
    start: [f64; 3],
) -> Solution {
    let bounds = [
        t.max_position_m,
        t.max_position_m,
        t.max_heading_deg.to_radians(),
    ];
    let sigma_max = [
        t.sigma_max_position_m,
        t.sigma_max_position_m,
        t.sigma_max_heading_deg.to_radians(),
    ];
    let mut x = start;
    let mut out = Solution::NONE;
    let n = t.iterations;
    // Once a step is small at a wide gate, the next iteration goes straight
    // to the narrowest gate, where wrong pairs no longer pull.
    let mut narrow = false;
    for k in 0..n {
        let gate = if narrow || n <= 1 {
            t.gate_end_px
        } else {
            t.gate_start_px + (t.gate_end_px - t.gate_start_px) * k as f64 / (n - 1) as f64
        };
        let (vertical, flat) = lanes_at(model, rp, &x, t);
        let pairs = associate(scored, &vertical, &flat, gate);
        out.lines_matched = pairs.len();
        if pairs.len() < t.lines_min as usize {
            if k == 0 {
                // Too little to go on even from the start: the start itself
                // is unverified, so the given pose stands.
                x = [0.0; 3];
            }
            break;
        }
        out.iterations = k + 1;
        let (r0, jac) = residuals_and_jacobian(&pairs, model, rp, &x);
        // Cauchy-weighted normal equations (IRLS): w = 1 / (1 + (r / c)^2).
        let mut hm = Matrix3::zeros();
        let mut g = Vector3::zeros();
        for (i, r) in r0.iter().enumerate() {
            let w = 1.0 / (1.0 + (r / t.robust_scale_px).powi(2));
            let j = Vector3::new(jac[0][i], jac[1][i], jac[2][i]);
            hm += w * j * j.transpose();
            g += w * r * j;
        }
        let active = constrained(&hm, t.robust_scale_px, &sigma_max);
        // The residuals' own variance (what the fit left), for the covariance.
        let (wrr, wsum) = r0.iter().fold((0.0, 0.0), |(a, b), r| {
            let w = 1.0 / (1.0 + (r / t.robust_scale_px).powi(2));
            (a + w * r * r, b + w)
        });
        let dof = (wsum - 3.0).max(1.0);
        let variance = (wrr / dof).max(f64::MIN_POSITIVE);
        out.information = hm / variance;
        // Held components go back to the given value (their step undoes
        // what earlier, wider-gated iterations gave them) rather than take a
        // value the lines cannot vouch for; the others are solved given that.
        let mut delta = [0.0; 3];
        for c in 0..3 {
            if !active[c] {
                delta[c] = -x[c];
            }
        }
        let idx: Vec<usize> = (0..3).filter(|&c| active[c]).collect();
        if !idx.is_empty() {
            let m = idx.len();
            let mut ha = nalgebra::DMatrix::<f64>::zeros(m, m);
            let mut ga = nalgebra::DVector::<f64>::zeros(m);
            for (a, &ca) in idx.iter().enumerate() {
                ga[a] = g[ca] + (0..3).map(|c| hm[(ca, c)] * delta[c]).sum::<f64>();
                for (b, &cb) in idx.iter().enumerate() {
                    ha[(a, b)] = hm[(ca, cb)];
                }
            }
            if let Some(step) = ha.cholesky().map(|ch| ch.solve(&(-ga))) {
                for (a, &ca) in idx.iter().enumerate() {
                    delta[ca] = step[a];
                }
            }
        }
        for c in 0..3 {
            x[c] = (x[c] + delta[c]).clamp(-bounds[c], bounds[c]);
        }
        out.held = [!active[0], !active[1], !active[2]];
        let small = delta[0].hypot(delta[1]) < t.converged_position_m
            && delta[2].abs() < t.converged_heading_deg.to_radians();
        if small {
            if gate <= t.gate_end_px {
                break;
            }
            narrow = true;
        }
    }
    out.offset = as_pose(&x);
    out
}

/// The model lines re-projected at pose correction `x`, by the kind of
/// image line they can pair with: vertical, and flat.
fn lanes_at(
    model: &[ModelLine],
    rp: &Reprojector,
    x: &[f64; 3],
    t: &RefinementThresholds,
) -> (Lanes, Lanes) {
    let (mut vertical, mut flat) = (Vec::new(), Vec::new());
    for (j, l) in model.iter().enumerate() {
        match LineFrame::new(l, rp, as_pose(x), t.flat_max_deg) {
            Some(f) if f.vertical => vertical.push((j, f)),
            Some(f) if f.flat => flat.push((j, f)),
            _ => {}
        }
    }
    (Lanes::new(vertical, true), Lanes::new(flat, false))
}

/// The residuals at pose correction `x`, the signed distances of both
/// image endpoints of each pair from the model line through its
/// re-projected ends, and their Jacobian by central differences.
fn residuals_and_jacobian(
    pairs: &[Pair],
    model: &[ModelLine],
    rp: &Reprojector,
    x: &[f64; 3],
) -> (Vec<f64>, [Vec<f64>; 3]) {
    let residuals = |x: &[f64; 3], r: &mut Vec<f64>| {
        r.clear();
        for p in pairs {
            let ends = rp.line(&model[p.model], as_pose(x));
            let frame = ends.and_then(|(a, b)| line_frame(a, b).map(|f| (a, f)));
            for e in p.ends {
                // A line pushed behind the near plane by a trial step adds nothing.
                r.push(frame.map_or(0.0, |(a, (ux, uy, _))| (e.x - a.x) * uy - (e.y - a.y) * ux));
            }
        }
    };
    let mut r0 = Vec::new();
    residuals(x, &mut r0);
    // Central differences: steps far below any pose change that matters
    // (0.01 mm, 0.00006 deg) yet far above rounding at these magnitudes.
    let steps = [1e-5, 1e-5, 1e-6];
    let mut jac: [Vec<f64>; 3] = Default::default();
    let (mut rp_, mut rm_) = (Vec::new(), Vec::new());
    for (c, h) in steps.iter().enumerate() {
        let (mut xp, mut xm) = (*x, *x);
        xp[c] += h;
        xm[c] -= h;
        residuals(&xp, &mut rp_);
        residuals(&xm, &mut rm_);
        jac[c] = rp_
            .iter()
            .zip(&rm_)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect();
    }
    (r0, jac)
}

/// A coarse (lateral, heading) from the vertical lines: each image vertical
/// and each model vertical spanning its rows agree on the poses that put one
/// on the other, a line in (heading, lateral) to first order; every pair
/// votes along its line in a grid of `vote_heading_step_deg` x
/// `vote_lateral_step_m` cells within `vote_heading_range_deg` and
/// `vote_lateral_range_m` of the given pose, each image line at most once
/// per cell (by its best pair, weighted by how close they are at the cell's
/// centre). The `starts` highest peaks are returned, best first. Forward
/// starts at the given value: it moves vertical lines least.
fn vote(
    image: &[&ImageLine],
    model: &[ModelLine],
    rp: &Reprojector,
    t: &RefinementThresholds,
) -> Vec<[f64; 3]> {
    let (th_max, y_max) = (
        t.vote_heading_range_deg.min(t.max_heading_deg).to_radians(),
        t.vote_lateral_range_m.min(t.max_position_m),
    );
    let (th_step, y_step) = (t.vote_heading_step_deg.to_radians(), t.vote_lateral_step_m);
    // Cells each side of the given pose; the 1e-9 keeps a range that is a
    // whole number of steps (1.5 / 0.1) from losing a cell to rounding.
    let n_th = (th_max / th_step + 1e-9).floor() as usize;
    let n_y = (y_max / y_step + 1e-9).floor() as usize;
    let (cols, rows) = (2 * n_th + 1, 2 * n_y + 1);
    // Cell (k, m) is heading (k - n_th) th_step, lateral (m - n_y) y_step.
    let mut votes = vec![0.0f64; cols * rows];
    // The image line that last voted in a cell, and its vote there: a line
    // counts once per cell, by its best model line.
    let mut cast = vec![(usize::MAX, 0.0f64); cols * rows];
    // The pairs' first-order coefficients, by forward differences of 0.1 mm
    // and 0.1 mrad (the relation is linear to well under a pixel over the bounds).
    let h = 1e-4;
    let at = |dy: f64, dth: f64| Pose2 {
        x: 0.0,
        y: dy,
        theta: dth,
    };
    // Each model vertical at the given pose and nudged in heading and lateral.
    let lines: Vec<[LineFrame; 3]> = model
        .iter()
        .filter(|l| l.vertical)
        .filter_map(|l| {
            Some([
                LineFrame::new(l, rp, at(0.0, 0.0), t.flat_max_deg)?,
                LineFrame::new(l, rp, at(0.0, h), t.flat_max_deg)?,
                LineFrame::new(l, rp, at(h, 0.0), t.flat_max_deg)?,
            ])
        })
        .collect();
    let signed = |f: &LineFrame, e: Pixel| (e.x - f.a.x) * f.uy - (e.y - f.a.y) * f.ux;
    // A vote of 1 for a pair exactly on each other at the cell's centre,
    // falling to 0 at `vote_reach_px` apart (Epanechnikov: cheap, smooth).
    let reach = t.vote_reach_px;
    for (i, l) in image.iter().enumerate() {
        if l.orientation != Orientation::Vertical {
            continue;
        }
        let mid = l.mid();
        let (top, bottom) = (l.p1.y.min(l.p2.y), l.p1.y.max(l.p2.y));
        for ml in &lines {
            let f = &ml[0];
            let y_end = f.a.y + f.uy * f.len;
            let (y0, y1) = (f.a.y.min(y_end), f.a.y.max(y_end));
            if bottom < y0 || top > y1 {
                continue;
            }
            // r0 + a_th dth + a_y dy = 0 puts the image line on the model line.
            let r0 = signed(f, mid);
            let a_th = (signed(&ml[1], mid) - r0) / h;
            let a_y = (signed(&ml[2], mid) - r0) / h;
            if r0.abs() > a_th.abs() * th_max + a_y.abs() * y_max + reach {
                continue;
            }
            // Heading cells where some lateral cell can be within reach:
            // |r0 + a_th th| <= reach + |a_y| y_max. (Tolerances, here and
            // for lateral below: a pair that moves less than this, pixels
            // per cell, is taken not to depend on that coordinate.)
            let (k0, k1) = if a_th.abs() * th_step < 1e-9 {
                (0, cols - 1)
            } else {
                let w = reach + a_y.abs() * y_max;
                let (lo, hi) = ((-w - r0) / a_th, (w - r0) / a_th);
                let k = |th: f64| (th / th_step + n_th as f64).clamp(-1.0, cols as f64);
                let (lo, hi) = (k(lo.min(hi)).ceil(), k(lo.max(hi)).floor());
                if lo > hi || hi < 0.0 || lo > (cols - 1) as f64 {
                    continue;
                }
                (lo.max(0.0) as usize, hi.min((cols - 1) as f64) as usize)
            };
            for k in k0..=k1 {
                let c0 = r0 + a_th * (k as f64 - n_th as f64) * th_step;
                // Lateral cells within reach of the pair's line at this heading.
                let (m0, m1) = if a_y.abs() * y_step < 1e-6 {
                    if c0.abs() >= reach {
                        continue;
                    }
                    (0, rows - 1)
                } else {
                    let (lo, hi) = ((-reach - c0) / a_y, (reach - c0) / a_y);
                    let m = |y: f64| (y / y_step + n_y as f64).clamp(-1.0, rows as f64);
                    let (lo, hi) = (m(lo.min(hi)).ceil(), m(lo.max(hi)).floor());
                    if lo > hi || hi < 0.0 || lo > (rows - 1) as f64 {
                        continue;
                    }
                    (lo.max(0.0) as usize, hi.min((rows - 1) as f64) as usize)
                };
                for m in m0..=m1 {
                    let d = (c0 + a_y * (m as f64 - n_y as f64) * y_step) / reach;
                    let w = 1.0 - d * d;
                    if w <= 0.0 {
                        continue;
                    }
                    let c = k * rows + m;
                    let (by, was) = &mut cast[c];
                    if *by != i {
                        (*by, *was) = (i, 0.0);
                    }
                    if w > *was {
                        votes[c] += w - *was;
                        *was = w;
                    }
                }
            }
        }
    }
    // With no vote at all, the given pose.
    let mut peaks = grid_peaks(&votes, cols, rows);
    peaks.truncate(t.starts as usize);
    if peaks.is_empty() {
        peaks.push(n_th * rows + n_y);
    }
    peaks
        .into_iter()
        .map(|c| {
            [
                0.0,
                ((c % rows) as f64 - n_y as f64) * y_step,
                ((c / rows) as f64 - n_th as f64) * th_step,
            ]
        })
        .collect()
}

/// The peaks of a `cols` x `rows` vote grid (cell `k * rows + m`): cells no
/// lower than any neighbour and with some vote, most votes first, then in
/// cell order.
fn grid_peaks(votes: &[f64], cols: usize, rows: usize) -> Vec<usize> {
    let mut peaks: Vec<usize> = (0..votes.len())
        .filter(|&c| {
            let (k, m) = ((c / rows) as isize, (c % rows) as isize);
            votes[c] > 0.0
                && (-1..=1).all(|dk| {
                    (-1..=1).all(|dm| {
                        let (kk, mm) = (k + dk, m + dm);
                        kk < 0
                            || mm < 0
                            || kk >= cols as isize
                            || mm >= rows as isize
                            || votes[kk as usize * rows + mm as usize] <= votes[c]
                    })
                })
        })
        .collect();
    peaks.sort_by(|&a, &b| votes[b].total_cmp(&votes[a]).then(a.cmp(&b)));
    peaks
}

/// For each scored image line, the nearest compatible model line (vertical
/// with vertical; horizontal with a model line within `flat_max_deg` of
/// horizontal as re-projected) with both image endpoints within `gate` pixels of its
/// infinite line, and overlapping it along its length. Nearest by the
/// farther of the two endpoints; the first of equals.
fn associate(image: &[&ImageLine], vertical: &Lanes, flat: &Lanes, gate: f64) -> Vec<Pair> {
    let mut pairs = Vec::new();
    for l in image {
        let lanes = if l.orientation == Orientation::Vertical {
            vertical
        } else {
            flat
        };
        let mut best: Option<(f64, usize)> = None;
        for &(j, ref f) in lanes.near(l, gate) {
            let perp = |e: Pixel| ((e.x - f.a.x) * f.uy - (e.y - f.a.y) * f.ux).abs();
            let d = perp(l.p1).max(perp(l.p2));
            if d > gate {
                continue;
            }
            let along = |e: Pixel| (e.x - f.a.x) * f.ux + (e.y - f.a.y) * f.uy;
            let (s1, s2) = (along(l.p1), along(l.p2));
            if s1.max(s2) < 0.0 || s1.min(s2) > f.len {
                continue;
            }
            // Nearest, then lowest model index: the same pair whatever the lanes' order.
            if best.is_none_or(|(bd, bj)| d < bd || (d == bd && j < bj)) {
                best = Some((d, j));
            }
        }
        if let Some((_, j)) = best {
            pairs.push(Pair {
                ends: [l.p1, l.p2],
                model: j,
            });
        }
    }
    pairs
}

/// Re-projected model lines of one kind sorted by where they start across
/// the image (columns for vertical lines, rows for flat ones), so an image
/// line is compared only with those that can lie within the gate. A line
/// within `gate` of both image endpoints, nearly parallel to it, lies within
/// about `gate` of them in that coordinate too: the window is widened by
/// half again for the slant allowed (4 deg image lines, 10 deg flat lines).
/// The 1.5 sets the cost only, not which lines pair (a margin, not a
/// threshold): a line within the gate lies within `gate / cos(slant)`, under
/// 1.5 `gate` for any slant below 48 deg.
struct Lanes {
    /// (model index, frame), by the low end in the sort coordinate.
    lines: Vec<(usize, LineFrame)>,
    lo: Vec<f64>,
    /// Each line's low end in the sort coordinate, and the widest extent.
    widest: f64,
    across_x: bool,
}

impl Lanes {
    fn new(mut lines: Vec<(usize, LineFrame)>, across_x: bool) -> Lanes {
        let span = |f: &LineFrame| {
            let (a, d) = if across_x {
                (f.a.x, f.ux * f.len)
            } else {
                (f.a.y, f.uy * f.len)
            };
            (a.min(a + d), a.max(a + d))
        };
        // Model indices are distinct, so the order is total and the same every run.
        lines.sort_unstable_by(|p, q| span(&p.1).0.total_cmp(&span(&q.1).0).then(p.0.cmp(&q.0)));
        let lo = lines.iter().map(|(_, f)| span(f).0).collect();
        let widest = lines
            .iter()
            .map(|(_, f)| {
                let (a, b) = span(f);
                b - a
            })
            .fold(0.0, f64::max);
        Lanes {
            lines,
            lo,
            widest,
            across_x,
        }
    }

    fn near(&self, l: &ImageLine, gate: f64) -> &[(usize, LineFrame)] {
        let (a, b) = if self.across_x {
            (l.p1.x, l.p2.x)
        } else {
            (l.p1.y, l.p2.y)
        };
        let reach = 1.5 * gate;
        let from = self
            .lo
            .partition_point(|&v| v < a.min(b) - reach - self.widest);
        let to = self.lo.partition_point(|&v| v <= a.max(b) + reach);
        &self.lines[from..to.max(from)]
    }
}

/// A re-projected model line as association needs it: its first end, unit
/// direction and length, and which image lines may pair with it.
struct LineFrame {
    a: Pixel,
    ux: f64,
    uy: f64,
    len: f64,
    vertical: bool,
    /// Non-vertical and within `flat_max_deg` of horizontal, as horizontal image lines are.
    flat: bool,
}

impl LineFrame {
    fn new(l: &ModelLine, rp: &Reprojector, off: Pose2, flat_max_deg: f64) -> Option<LineFrame> {
        let (a, b) = rp.line(l, off)?;
        let (ux, uy, len) = line_frame(a, b)?;
        Some(LineFrame {
            a,
            ux,
            uy,
            len,
            vertical: l.vertical,
            flat: !l.vertical
                && is_flat(
                    &Segment {
                        a,
                        b,
                        vertical: false,
                    },
                    flat_tangent(flat_max_deg),
                ),
        })
    }
}

/// Which components the normal matrix `h` (with `noise_px` per residual)
/// pins down to within `sigma_max` each: drop the worst-determined
/// component until the rest are all determined (or none is left).
fn constrained(h: &Matrix3<f64>, noise_px: f64, sigma_max: &[f64; 3]) -> [bool; 3] {
    let mut active = [true; 3];
    loop {
        let idx: Vec<usize> = (0..3).filter(|&c| active[c]).collect();
        if idx.is_empty() {
            return active;
        }
        let m = idx.len();
        let sub = nalgebra::DMatrix::from_fn(m, m, |a, b| h[(idx[a], idx[b])]);
        // Each active component's standard deviation over its limit.
        let Some(inv) = sub.clone().try_inverse() else {
            // Singular: the least informed component goes first.
            let least = (0..m).min_by(|&a, &b| {
                (sub[(a, a)] * sigma_max[idx[a]].powi(2))
                    .total_cmp(&(sub[(b, b)] * sigma_max[idx[b]].powi(2)))
            });
            if let Some(a) = least {
                active[idx[a]] = false;
            }
            continue;
        };
        let ratio: Vec<f64> = (0..m)
            .map(|a| {
                let v = inv[(a, a)];
                if v.is_finite() && v > 0.0 {
                    noise_px * v.sqrt() / sigma_max[idx[a]]
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        let worst = (0..m).max_by(|&a, &b| ratio[a].total_cmp(&ratio[b]));
        match worst {
            Some(a) if ratio[a] > 1.0 => active[idx[a]] = false,
            _ => return active,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detect::testutil::line;
    use crate::view::{EdgeKind, LineSource, ModelLine, Pixel};
    use nalgebra::Point3;

    fn model(x1: f64, y1: f64, x2: f64, y2: f64, vertical: bool) -> ModelLine {
        ModelLine {
            p1: Pixel { x: x1, y: y1 },
            p2: Pixel { x: x2, y: y2 },
            vertical,
            length_px: ((x2 - x1).powi(2) + (y2 - y1).powi(2)).sqrt(),
            source: LineSource {
                instance: "i".into(),
                class: "c".into(),
                polygon: "p".into(),
                vertex: 0,
                kind: if vertical {
                    EdgeKind::Vertical
                } else {
                    EdgeKind::Horizontal
                },
            },
            p1_robot: Point3::origin(),
            p2_robot: Point3::origin(),
        }
    }

    #[test]
    fn agreement_peaks_when_the_model_sits_on_the_image_lines() {
        let image = vec![
            line(100.0, 50.0, 100.0, 150.0),
            line(200.0, 300.0, 300.0, 300.0),
        ];
        let at = |dx: f64| {
            agreement(
                &image,
                &[
                    model(100.0 + dx, 40.0, 100.0 + dx, 160.0, true),
                    model(190.0, 300.0 + dx, 310.0, 300.0 + dx, false),
                ],
                2.0,
                10.0,
            )
        };
        assert!((at(0.0) - 2.0).abs() < 1e-9);
        assert!(at(1.0) < at(0.0) && at(3.0) < at(1.0) && at(10.0) < 1e-9);
    }

    fn camera() -> Camera {
        Camera {
            name: "test".into(),
            width: 646,
            height: 486,
            fx: 1205.0,
            fy: 1205.0,
            cx: 323.0,
            cy: 243.0,
            distortion: None,
            height_m: 0.86,
            tilt_down: 0.05,
            roll: 0.0,
            yaw: 0.0,
            forward_m: 0.1,
            lateral_m: 0.02,
            near_m: 0.03,
            far_m: 100.0,
        }
    }

    fn thresholds() -> RefinementThresholds {
        crate::thresholds::Thresholds::yamabico().refinement
    }

    /// A hall's edges in the robot frame: door-frame verticals on both walls
    /// and edges across it on the floor and at the top of the walls.
    fn hall(rp: &Reprojector) -> Vec<ModelLine> {
        let mut out = Vec::new();
        let mut add = |a: Point3<f64>, b: Point3<f64>, vertical: bool| {
            let (pa, pb) = (
                rp.pixel(&a, Pose2::IDENTITY).unwrap(),
                rp.pixel(&b, Pose2::IDENTITY).unwrap(),
            );
            let mut l = model(pa.x, pa.y, pb.x, pb.y, vertical);
            l.p1_robot = a;
            l.p2_robot = b;
            out.push(l);
        };
        for x in [3.0, 3.9, 5.5, 7.0, 9.5, 13.0] {
            for y in [-1.2, 1.25] {
                add(Point3::new(x, y, 2.0), Point3::new(x, y, 0.0), true);
            }
        }
        for (x, z) in [(2.6, 0.0), (4.5, 0.0), (8.0, 0.0), (4.0, 2.1), (12.0, 2.1)] {
            add(Point3::new(x, 1.2, z), Point3::new(x, -1.2, z), false);
        }
        out
    }

    #[test]
    fn solve_recovers_an_offset_from_exact_lines() {
        let (cam, t) = (camera(), thresholds());
        let rp = Reprojector::new(&cam);
        let model = hall(&rp);
        for truth in [
            Pose2::from_deg(0.02, -0.04, 0.8),
            Pose2::from_deg(-0.03, 0.05, -1.0),
            Pose2::from_deg(0.0, 0.037, -0.63),
        ] {
            // The image the robot sees if it really stands at `truth` from the view's pose.
            let image: Vec<ImageLine> = model
                .iter()
                .filter_map(|l| rp.line(l, truth))
                .map(|(a, b)| line(a.x, a.y, b.x, b.y))
                .collect();
            let sol = solve(&image, &model, &cam, &t);
            let o = sol.offset;
            assert!(
                (o.x - truth.x).abs() < 1e-3
                    && (o.y - truth.y).abs() < 1e-3
                    && (o.theta - truth.theta).abs().to_degrees() < 0.01,
                "{truth:?}: {sol:?}"
            );
            assert_eq!(sol.held, [false; 3], "{sol:?}");
        }
    }

    #[test]
    fn too_few_lines_leave_the_pose_alone() {
        let (cam, t) = (camera(), thresholds());
        let rp = Reprojector::new(&cam);
        let model = hall(&rp);
        let sol = solve(&[], &model, &cam, &t);
        assert_eq!(sol.offset, Pose2::IDENTITY);
        assert_eq!(sol.iterations, 0);
        // Two lines are not enough either (lines_min is 6).
        let image: Vec<ImageLine> = model[..2]
            .iter()
            .filter_map(|l| rp.line(l, Pose2::from_deg(0.0, 0.01, 0.2)))
            .map(|(a, b)| line(a.x, a.y, b.x, b.y))
            .collect();
        assert_eq!(solve(&image, &model, &cam, &t).offset, Pose2::IDENTITY);
    }
}
