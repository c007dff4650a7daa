//! The joint fit behind calibration: the camera's mounting (any of tilt,
//! roll, height, yaw) and every frame's pose correction, by robust
//! Levenberg-Marquardt over the distances of image-line ends from the model
//! lines they are paired with.
//!
//! Each frame's model view is made once (visibility held fixed, as the pose
//! refinement holds it, [`crate::detect::refine`]); its lines' 3-D ends are
//! re-projected through a camera with the trial mounting, from the trial
//! pose. The normal equations have the shape of a bundle adjustment: a few
//! mounting unknowns shared by all frames, three pose unknowns private to
//! each. The frames' blocks are eliminated (a Schur complement), so a step
//! costs a 4 x 4 solve plus a 3 x 3 one per frame, and each frame's share of
//! the mounting's information falls out of the same sums
//! ([`Information`]).

use nalgebra::{Matrix3, Matrix3x4, Matrix4, Point3, Vector3, Vector4};
use rayon::prelude::*;

use crate::camera::Camera;
use crate::detect::refine::Reprojector;
use crate::frames::Pose2;
use crate::pixel::Pixel;
use crate::vision::{ImageLine, Orientation};

/// The mounting in SI units: tilt (down, rad), roll (rad), height (m), yaw (rad).
pub(crate) type Mount = [f64; 4];

/// Index of each mounting parameter in a [`Mount`].
pub(crate) const TILT: usize = 0;
pub(crate) const ROLL: usize = 1;
pub(crate) const HEIGHT: usize = 2;
pub(crate) const YAW: usize = 3;

/// The mounting of `camera` as a [`Mount`].
pub(crate) fn mount_of(camera: &Camera) -> Mount {
    [camera.tilt_down, camera.roll, camera.height_m, camera.yaw]
}

/// `camera` with the mounting `m`.
pub(crate) fn with_mount(camera: &Camera, m: &Mount) -> Camera {
    Camera {
        tilt_down: m[TILT],
        roll: m[ROLL],
        height_m: m[HEIGHT],
        yaw: m[YAW],
        ..camera.clone()
    }
}

/// A model line as the fit needs it: its visible part's 3-D ends in the
/// robot's frame at the view's pose, and whether it is a vertical edge.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Edge {
    pub(crate) a: Point3<f64>,
    pub(crate) b: Point3<f64>,
    pub(crate) vertical: bool,
    /// Which model edge it is (the same in every frame that sees it).
    pub(crate) key: u64,
}

/// One frame's part of the problem.
#[derive(Debug, Clone)]
pub(crate) struct FrameProblem {
    /// Every image line of the frame (undistorted).
    pub(crate) lines: Vec<ImageLine>,
    /// The model view's lines, from the view's pose.
    pub(crate) edges: Vec<Edge>,
    /// Where the logged pose lies, as an offset from the view's pose (the
    /// prior's centre).
    pub(crate) prior: [f64; 3],
    /// The pose correction to start from (the pose refinement's).
    pub(crate) start: [f64; 3],
}

/// How the fit is run (from the thresholds' `calibration` section).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FitSettings {
    /// Which mounting parameters are estimated (the rest stay as given).
    pub(crate) free: [bool; 4],
    pub(crate) gate_start_px: f64,
    pub(crate) gate_end_px: f64,
    pub(crate) rounds: u32,
    pub(crate) iterations: u32,
    /// Sine of the largest angle between paired lines.
    pub(crate) angle_sin: f64,
    /// Cauchy scale of a line end's residual, pixels.
    pub(crate) robust_px: f64,
    /// The prior's standard deviations: forward and lateral (m), heading (rad).
    pub(crate) pose_sigma: [f64; 3],
    pub(crate) lines_min: usize,
    pub(crate) outlier_factor: f64,
    /// Edges off their lines by more than this many robust spreads weigh less.
    pub(crate) edge_factor: f64,
    /// Tilt errors searched either side before the fit, radians (0: none).
    pub(crate) tilt_search: f64,
}

/// An image line paired with a model line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Pair {
    pub(crate) line: usize,
    pub(crate) edge: usize,
}

/// Where the fit ended.
#[derive(Debug, Clone)]
pub(crate) struct FitState {
    pub(crate) mount: Mount,
    /// Each frame's pose correction (forward m, lateral m, heading rad).
    pub(crate) offsets: Vec<[f64; 3]>,
    /// Each frame's pairs at the last association.
    pub(crate) pairs: Vec<Vec<Pair>>,
    /// Each frame's weight: 1, less for an outlier, 0 for a frame with too
    /// few pairs.
    pub(crate) weights: Vec<f64>,
    /// Weights of model edges whose lines sit off them in frame after frame
    /// (by [`Edge::key`]; 1 for the rest).
    pub(crate) edge_weights: std::collections::HashMap<u64, f64>,
    /// Each frame's pairs' weights (their edges').
    pub(crate) pair_weights: Vec<Vec<f64>>,
}

fn as_pose(d: &[f64; 3]) -> Pose2 {
    Pose2::new(d[0], d[1], d[2])
}

/// Unit direction and length of the segment `a`-`b`.
fn direction(a: Pixel, b: Pixel) -> Option<(f64, f64, f64)> {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len = (dx * dx + dy * dy).sqrt();
    (len > 1e-9 && len.is_finite()).then_some((dx / len, dy / len, len))
}

/// A model line re-projected: first end, unit direction, length.
#[derive(Debug, Clone, Copy)]
struct Projected {
    a: Pixel,
    ux: f64,
    uy: f64,
    len: f64,
}

impl Projected {
    fn of(rp: &Reprojector, e: &Edge, off: Pose2) -> Option<Projected> {
        let a = rp.pixel(&e.a, off)?;
        let b = rp.pixel(&e.b, off)?;
        let (ux, uy, len) = direction(a, b)?;
        Some(Projected { a, ux, uy, len })
    }

    /// Signed distance of `p` from the infinite line.
    fn across(&self, p: Pixel) -> f64 {
        (p.x - self.a.x) * self.uy - (p.y - self.a.y) * self.ux
    }

    /// Position of `p` along the line from its first end.
    fn along(&self, p: Pixel) -> f64 {
        (p.x - self.a.x) * self.ux + (p.y - self.a.y) * self.uy
    }
}

/// Pair each image line with the nearest compatible model line: a vertical
/// image line with a vertical edge, any other with a non-vertical edge;
/// within the angle allowed; both ends within `gate` of the model line;
/// overlapping it along its length. Nearest by the farther end; the first of
/// equals (the same pairs whatever the order of work).
pub(crate) fn associate(
    f: &FrameProblem,
    rp: &Reprojector,
    off: Pose2,
    gate: f64,
    angle_sin: f64,
) -> Vec<Pair> {
    let projected: Vec<Option<Projected>> =
        f.edges.iter().map(|e| Projected::of(rp, e, off)).collect();
    let mut pairs = Vec::new();
    for (i, l) in f.lines.iter().enumerate() {
        let Some((lx, ly, llen)) = direction(l.p1, l.p2) else {
            continue;
        };
        let vertical = l.orientation == Orientation::Vertical;
        let mut best: Option<(f64, usize)> = None;
        for (j, (e, p)) in f.edges.iter().zip(&projected).enumerate() {
            let Some(p) = p else { continue };
            if e.vertical != vertical || (lx * p.uy - ly * p.ux).abs() > angle_sin {
                continue;
            }
            let d = p.across(l.p1).abs().max(p.across(l.p2).abs());
            if d > gate {
                continue;
            }
            let (s1, s2) = (p.along(l.p1), p.along(l.p2));
            // Overlap along the model line (its ends are cut by clipping
            // and occlusion at the view's mounting: a gate's slack).
            if s1.max(s2) < -gate || s1.min(s2) > p.len + gate || llen <= 0.0 {
                continue;
            }
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, j));
            }
        }
        if let Some((_, j)) = best {
            pairs.push(Pair { line: i, edge: j });
        }
    }
    pairs
}

/// The residuals of `pairs`: the signed distances of both ends of each image
/// line from its model line re-projected (0 where the model line falls
/// behind the camera at a trial value).
fn residuals(f: &FrameProblem, pairs: &[Pair], rp: &Reprojector, off: Pose2, out: &mut Vec<f64>) {
    out.clear();
    for p in pairs {
        let l = &f.lines[p.line];
        match Projected::of(rp, &f.edges[p.edge], off) {
            Some(m) => {
                out.push(m.across(l.p1));
                out.push(m.across(l.p2));
            }
            None => out.extend([0.0, 0.0]),
        }
    }
}

/// One frame's sums for the normal equations, in units of the line noise
/// `sigma_px` (so the pose prior weighs in at its own scale).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Blocks {
    /// Mounting x mounting.
    pub(crate) a: Matrix4<f64>,
    /// Mounting x pose.
    pub(crate) b: Matrix3x4<f64>,
    /// Pose x pose, the prior included.
    pub(crate) d: Matrix3<f64>,
    pub(crate) gm: Vector4<f64>,
    pub(crate) gd: Vector3<f64>,
    /// The robust cost, the prior included.
    pub(crate) cost: f64,
    /// Sum of weighted squared residuals (px^2) and of the weights: for the
    /// noise estimate.
    pub(crate) wrr: f64,
    pub(crate) w: f64,
}

/// Cauchy's cost of a residual `r` at scale `c`: `c^2 / 2 ln(1 + (r / c)^2)`.
fn cauchy(r: f64, c: f64) -> f64 {
    0.5 * c * c * (r * r / (c * c)).ln_1p()
}

/// Central-difference steps: far below any change that matters (0.06 udeg,
/// 0.01 mm) and far above rounding at these magnitudes.
const MOUNT_STEPS: [f64; 4] = [1e-6, 1e-6, 1e-5, 1e-6];
const POSE_STEPS: [f64; 3] = [1e-5, 1e-5, 1e-6];

/// The normal-equation blocks of frame `f` at mounting `m` and pose offset
/// `d`, its pairs weighted by `weight`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn blocks(
    f: &FrameProblem,
    pairs: &[Pair],
    pair_w: &[f64],
    camera: &Camera,
    m: &Mount,
    d: &[f64; 3],
    weight: f64,
    s: &FitSettings,
    sigma_px: f64,
) -> Blocks {
    let rp = Reprojector::new(&with_mount(camera, m));
    let mut r0 = Vec::new();
    residuals(f, pairs, &rp, as_pose(d), &mut r0);
    let (mut plus, mut minus) = (Vec::new(), Vec::new());
    let mut jm: [Vec<f64>; 4] = Default::default();
    for k in 0..4 {
        if !s.free[k] {
            continue;
        }
        let (mut mp, mut mm) = (*m, *m);
        mp[k] += MOUNT_STEPS[k];
        mm[k] -= MOUNT_STEPS[k];
        residuals(
            f,
            pairs,
            &Reprojector::new(&with_mount(camera, &mp)),
            as_pose(d),
            &mut plus,
        );
        residuals(
            f,
            pairs,
            &Reprojector::new(&with_mount(camera, &mm)),
            as_pose(d),
            &mut minus,
        );
        jm[k] = plus
            .iter()
            .zip(&minus)
            .map(|(a, b)| (a - b) / (2.0 * MOUNT_STEPS[k]))
            .collect();
    }
    let mut jd: [Vec<f64>; 3] = Default::default();
    for c in 0..3 {
        let (mut dp, mut dm) = (*d, *d);
        dp[c] += POSE_STEPS[c];
        dm[c] -= POSE_STEPS[c];
        residuals(f, pairs, &rp, as_pose(&dp), &mut plus);
        residuals(f, pairs, &rp, as_pose(&dm), &mut minus);
        jd[c] = plus
            .iter()
            .zip(&minus)
            .map(|(a, b)| (a - b) / (2.0 * POSE_STEPS[c]))
            .collect();
    }
    let inv_s2 = 1.0 / (sigma_px * sigma_px);
    let mut out = Blocks {
        a: Matrix4::zeros(),
        b: Matrix3x4::zeros(),
        d: Matrix3::zeros(),
        gm: Vector4::zeros(),
        gd: Vector3::zeros(),
        cost: 0.0,
        wrr: 0.0,
        w: 0.0,
    };
    let c = s.robust_px;
    for (i, &r) in r0.iter().enumerate() {
        let wp = weight * pair_w.get(i / 2).copied().unwrap_or(1.0);
        let w = wp / (1.0 + (r / c).powi(2));
        out.cost += wp * cauchy(r, c) * inv_s2;
        out.wrr += w * r * r;
        out.w += w;
        let jmi = Vector4::from_fn(|k, _| if s.free[k] { jm[k][i] } else { 0.0 });
        let jdi = Vector3::new(jd[0][i], jd[1][i], jd[2][i]);
        let ws = w * inv_s2;
        out.a += ws * jmi * jmi.transpose();
        out.b += ws * jdi * jmi.transpose();
        out.d += ws * jdi * jdi.transpose();
        out.gm += ws * r * jmi;
        out.gd += ws * r * jdi;
    }
    for (c, (sigma, prior)) in s.pose_sigma.iter().zip(&f.prior).enumerate() {
        let p = 1.0 / sigma.powi(2);
        let e = d[c] - prior;
        out.d[(c, c)] += p;
        out.gd[c] += p * e;
        out.cost += 0.5 * p * e * e;
    }
    out
}

/// The robust cost of frame `f` at `m`, `d` with fixed pairs (no derivatives).
#[allow(clippy::too_many_arguments)]
fn cost(
    f: &FrameProblem,
    pairs: &[Pair],
    pair_w: &[f64],
    camera: &Camera,
    m: &Mount,
    d: &[f64; 3],
    weight: f64,
    s: &FitSettings,
    sigma_px: f64,
) -> f64 {
    let rp = Reprojector::new(&with_mount(camera, m));
    let mut r = Vec::new();
    residuals(f, pairs, &rp, as_pose(d), &mut r);
    let inv_s2 = 1.0 / (sigma_px * sigma_px);
    let lines: f64 = r
        .iter()
        .enumerate()
        .map(|(i, &r)| {
            weight * pair_w.get(i / 2).copied().unwrap_or(1.0) * cauchy(r, s.robust_px) * inv_s2
        })
        .sum();
    let prior: f64 = (0..3)
        .map(|c| 0.5 * ((d[c] - f.prior[c]) / s.pose_sigma[c]).powi(2))
        .sum();
    lines + prior
}

/// Solve the damped normal equations: the mounting step and each frame's.
fn step(
    all: &[Blocks],
    free: &[bool; 4],
    lambda: f64,
) -> Option<(Vector4<f64>, Vec<Vector3<f64>>)> {
    let damp3 = |d: &Matrix3<f64>| {
        let mut d = *d;
        for c in 0..3 {
            d[(c, c)] *= 1.0 + lambda;
        }
        d
    };
    let mut s = Matrix4::zeros();
    let mut g = Vector4::zeros();
    let mut inverses = Vec::with_capacity(all.len());
    for bl in all {
        let di = damp3(&bl.d).try_inverse()?;
        let bt = bl.b.transpose(); // 4 x 3
        s += bl.a - bt * di * bl.b;
        g += bl.gm - bt * di * bl.gd;
        inverses.push(di);
    }
    for k in 0..4 {
        if free[k] {
            s[(k, k)] += lambda * s[(k, k)].max(0.0);
        } else {
            for j in 0..4 {
                s[(k, j)] = 0.0;
                s[(j, k)] = 0.0;
            }
            s[(k, k)] = 1.0;
            g[k] = 0.0;
        }
    }
    let dm = -s.try_inverse()? * g;
    let dd = all
        .iter()
        .zip(&inverses)
        .map(|(bl, di)| -di * (bl.gd + bl.b * dm))
        .collect();
    Some((dm, dd))
}

/// Run Levenberg-Marquardt for `iterations` with the pairs fixed.
fn iterate(
    frames: &[FrameProblem],
    camera: &Camera,
    st: &mut FitState,
    s: &FitSettings,
    iterations: u32,
) {
    let sigma = s.robust_px;
    let mut lambda = 1e-3;
    for _ in 0..iterations {
        let all: Vec<Blocks> = (0..frames.len())
            .into_par_iter()
            .map(|i| {
                blocks(
                    &frames[i],
                    &st.pairs[i],
                    &st.pair_weights[i],
                    camera,
                    &st.mount,
                    &st.offsets[i],
                    st.weights[i],
                    s,
                    sigma,
                )
            })
            .collect();
        let before: f64 = all.iter().map(|b| b.cost).sum();
        let mut improved = false;
        for _ in 0..6 {
            let Some((dm, dd)) = step(&all, &s.free, lambda) else {
                lambda *= 10.0;
                continue;
            };
            let mut mount = st.mount;
            for k in 0..4 {
                mount[k] += dm[k];
            }
            let offsets: Vec<[f64; 3]> = st
                .offsets
                .iter()
                .zip(&dd)
                .map(|(o, d)| [o[0] + d[0], o[1] + d[1], o[2] + d[2]])
                .collect();
            let after: f64 = (0..frames.len())
                .into_par_iter()
                .map(|i| {
                    cost(
                        &frames[i],
                        &st.pairs[i],
                        &st.pair_weights[i],
                        camera,
                        &mount,
                        &offsets[i],
                        st.weights[i],
                        s,
                        sigma,
                    )
                })
                .sum();
            if after.is_finite() && after <= before && plausible(&mount) {
                st.mount = mount;
                st.offsets = offsets;
                lambda = (lambda / 3.0).max(1e-9);
                improved = true;
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
}

/// A mounting the camera file could hold (the fit never leaves it).
fn plausible(m: &Mount) -> bool {
    let limit = 45f64.to_radians();
    m.iter().all(|v| v.is_finite())
        && m[TILT].abs() < limit
        && m[ROLL].abs() < limit
        && m[YAW].abs() < limit
        && m[HEIGHT] > 0.0
}

/// Re-associate every frame at `gate`; frames with fewer than `lines_min`
/// pairs drop out (weight 0) until they have enough.
fn associate_all(
    frames: &[FrameProblem],
    camera: &Camera,
    st: &mut FitState,
    s: &FitSettings,
    gate: f64,
    outlier_weights: Option<&[f64]>,
) {
    let rp = Reprojector::new(&with_mount(camera, &st.mount));
    st.pairs = (0..frames.len())
        .into_par_iter()
        .map(|i| associate(&frames[i], &rp, as_pose(&st.offsets[i]), gate, s.angle_sin))
        .collect();
    for (i, p) in st.pairs.iter().enumerate() {
        let base = outlier_weights.map_or(1.0, |w| w[i]);
        st.weights[i] = if p.len() >= s.lines_min { base } else { 0.0 };
    }
    st.pair_weights = st
        .pairs
        .iter()
        .zip(frames)
        .map(|(pairs, f)| {
            pairs
                .iter()
                .map(|p| {
                    st.edge_weights
                        .get(&f.edges[p.edge].key)
                        .copied()
                        .unwrap_or(1.0)
                })
                .collect()
        })
        .collect();
}

/// Weights of the model edges from where their lines sit at `st`: an edge
/// whose image lines lie, on median over every frame that pairs them, more
/// than `factor` times the residuals' robust spread to one side of it is
/// not where the image shows it (a lamp its glare widens, a door the model
/// puts at another depth): Cauchy's weight of that offset. An offset the
/// mounting could explain does not last: the mounting takes it up.
fn edge_weights(
    frames: &[FrameProblem],
    camera: &Camera,
    st: &FitState,
    factor: f64,
) -> std::collections::HashMap<u64, f64> {
    let rp = Reprojector::new(&with_mount(camera, &st.mount));
    let mut by_edge: std::collections::BTreeMap<u64, Vec<f64>> = Default::default();
    let mut all = Vec::new();
    let mut r = Vec::new();
    for (i, f) in frames.iter().enumerate() {
        if st.weights[i] <= 0.0 {
            continue;
        }
        residuals(f, &st.pairs[i], &rp, as_pose(&st.offsets[i]), &mut r);
        for (k, p) in st.pairs[i].iter().enumerate() {
            let v = by_edge.entry(f.edges[p.edge].key).or_default();
            v.extend_from_slice(&r[2 * k..2 * k + 2]);
        }
        all.extend(r.iter().map(|x| x.abs()));
    }
    let Some(spread) = median(&mut all).map(|m| 1.4826 * m) else {
        return Default::default();
    };
    let limit = factor * spread.max(1e-6);
    by_edge
        .into_iter()
        .filter_map(|(key, mut v)| {
            let m = median(&mut v)?;
            let w = 1.0 / (1.0 + (m / limit).powi(2));
            (w < 1.0).then_some((key, w))
        })
        .collect()
}

/// The median of `v` (sorted in place); `None` when empty.
fn median(v: &mut [f64]) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied()
}

/// The tilt error that best explains where the image's non-vertical lines
/// lie against the model's: every pair of a line and a model line of like
/// slant under it or over it votes for the row difference at the line's
/// middle (weighted by its length), over all frames. `None` with no vote.
fn tilt_vote(
    frames: &[FrameProblem],
    camera: &Camera,
    st: &FitState,
    s: &FitSettings,
) -> Option<f64> {
    let reach_px = camera.fy * s.tilt_search.tan();
    // Bins of half a pixel; each vote spread over a triangle of +-2 bins
    // (a pixel: a line's row is no surer than that).
    let bin = 0.5;
    let n = (reach_px / bin).ceil() as i64;
    if n <= 0 {
        return None;
    }
    let width = (2 * n + 1) as usize;
    let rp = Reprojector::new(&with_mount(camera, &st.mount));
    let votes: Vec<f64> = frames
        .par_iter()
        .zip(&st.offsets)
        .map(|(f, off)| {
            let mut v = vec![0.0; width];
            let projected: Vec<Option<Projected>> = f
                .edges
                .iter()
                .map(|e| {
                    (!e.vertical)
                        .then(|| Projected::of(&rp, e, as_pose(off)))
                        .flatten()
                })
                .collect();
            for l in &f.lines {
                let Some((lx, ly, _)) = direction(l.p1, l.p2) else {
                    continue;
                };
                // Slanted lines move sideways with a heading error as much
                // as up or down with the tilt: flat ones vote, more the flatter.
                if l.orientation == Orientation::Vertical || ly.abs() > 0.5 {
                    continue;
                }
                let mid = l.mid();
                let w = l.length_px.min(200.0) * lx * lx;
                for p in projected.iter().flatten() {
                    if (lx * p.uy - ly * p.ux).abs() > s.angle_sin || p.ux.abs() < 1e-6 {
                        continue;
                    }
                    // The model line's row at the line's middle column, if it spans it.
                    let t = (mid.x - p.a.x) / p.ux;
                    if t < 0.0 || t > p.len {
                        continue;
                    }
                    let dy = mid.y - (p.a.y + t * p.uy);
                    let k = (dy / bin).round() as i64;
                    for (o, share) in [(-2, 1.0), (-1, 2.0), (0, 3.0), (1, 2.0), (2, 1.0)] {
                        let b = k + o + n;
                        if (0..width as i64).contains(&b) {
                            v[b as usize] += w * share;
                        }
                    }
                }
            }
            v
        })
        .reduce(
            || vec![0.0; width],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x += y;
                }
                a
            },
        );
    let (k, best) =
        votes.iter().enumerate().fold(
            (0usize, 0.0f64),
            |acc, (k, &v)| if v > acc.1 { (k, v) } else { acc },
        );
    if best <= 0.0 {
        return None;
    }
    let dy = (k as i64 - n) as f64 * bin;
    // A camera tilted further down sees everything higher (smaller rows).
    Some(-(dy / camera.fy).atan())
}

/// Fit the mounting (the parameters `s.free`) and every frame's pose from
/// `start`: an optional tilt search, then association rounds with narrowing
/// gates, each followed by Levenberg-Marquardt; then outlier frames are
/// down-weighted and the last round is fitted again.
pub(crate) fn fit(
    frames: &[FrameProblem],
    camera: &Camera,
    start: Mount,
    s: &FitSettings,
) -> FitState {
    let mut st = FitState {
        mount: start,
        offsets: frames.iter().map(|f| f.start).collect(),
        pairs: vec![Vec::new(); frames.len()],
        weights: vec![1.0; frames.len()],
        edge_weights: Default::default(),
        pair_weights: vec![Vec::new(); frames.len()],
    };
    if s.free[TILT]
        && s.tilt_search > 0.0
        && let Some(dt) = tilt_vote(frames, camera, &st, s)
    {
        st.mount[TILT] += dt;
    }
    let rounds = s.rounds.max(1);
    for k in 0..rounds {
        let gate = if rounds == 1 {
            s.gate_end_px
        } else {
            s.gate_start_px + (s.gate_end_px - s.gate_start_px) * k as f64 / (rounds - 1) as f64
        };
        associate_all(frames, camera, &mut st, s, gate, None);
        iterate(frames, camera, &mut st, s, s.iterations);
    }
    // Frames whose lines sit far worse than the median frame's are
    // down-weighted (by the square of the excess), then the fit is redone.
    let scores = frame_scores(frames, camera, &st, s);
    let outlier = outlier_weights(&scores, s.outlier_factor);
    associate_all(frames, camera, &mut st, s, s.gate_end_px, Some(&outlier));
    iterate(frames, camera, &mut st, s, s.iterations * 2);
    // Then model edges that sit off their lines in frame after frame, twice
    // (the mounting moves as they weigh less).
    for _ in 0..2 {
        st.edge_weights = edge_weights(frames, camera, &st, s.edge_factor);
        associate_all(frames, camera, &mut st, s, s.gate_end_px, Some(&outlier));
        iterate(frames, camera, &mut st, s, s.iterations * 2);
    }
    st
}

/// Each frame's weighted RMS line residual, pixels (`None` for a frame out of the fit).
pub(crate) fn frame_scores(
    frames: &[FrameProblem],
    camera: &Camera,
    st: &FitState,
    s: &FitSettings,
) -> Vec<Option<f64>> {
    let rp = Reprojector::new(&with_mount(camera, &st.mount));
    (0..frames.len())
        .into_par_iter()
        .map(|i| {
            if st.pairs[i].len() < s.lines_min {
                return None;
            }
            let mut r = Vec::new();
            residuals(
                &frames[i],
                &st.pairs[i],
                &rp,
                as_pose(&st.offsets[i]),
                &mut r,
            );
            let c = s.robust_px;
            let (mut wrr, mut ws) = (0.0, 0.0);
            for (k, &x) in r.iter().enumerate() {
                let w =
                    st.pair_weights[i].get(k / 2).copied().unwrap_or(1.0) / (1.0 + (x / c).powi(2));
                wrr += w * x * x;
                ws += w;
            }
            (ws > 0.0).then(|| (wrr / ws).sqrt())
        })
        .collect()
}

/// Weights from frame scores: 1 up to `factor` times the median score,
/// `(factor median / score)^2` beyond; frames without a score keep 1 (their
/// pairs decide whether they take part).
pub(crate) fn outlier_weights(scores: &[Option<f64>], factor: f64) -> Vec<f64> {
    let mut known: Vec<f64> = scores.iter().flatten().copied().collect();
    known.sort_by(f64::total_cmp);
    let Some(&median) = known.get(known.len() / 2) else {
        return vec![1.0; scores.len()];
    };
    let limit = factor * median;
    scores
        .iter()
        .map(|s| match s {
            Some(x) if *x > limit && *x > 0.0 => (limit / x).powi(2),
            _ => 1.0,
        })
        .collect()
}

/// The smallest line noise the information assumes, pixels.
const LINE_NOISE_MIN_PX: f64 = 0.1;

/// The mounting's information at the fit's end, and how the frames share it.
#[derive(Debug, Clone)]
pub(crate) struct Information {
    /// The line noise the residuals show, pixels (weighted RMS with the
    /// fit's degrees of freedom taken off).
    pub(crate) sigma_px: f64,
    /// Each frame's reduced information (its pose eliminated), 4 x 4, in
    /// SI units; zero rows for parameters held.
    pub(crate) frames: Vec<Matrix4<f64>>,
    /// Each frame's reduced gradient (for leave-one-out shifts).
    pub(crate) gradients: Vec<Vector4<f64>>,
    /// Their sum.
    pub(crate) total: Matrix4<f64>,
}

/// The information about the free parameters at `st`.
pub(crate) fn information(
    frames: &[FrameProblem],
    camera: &Camera,
    st: &FitState,
    s: &FitSettings,
) -> Information {
    let unit: Vec<Blocks> = (0..frames.len())
        .into_par_iter()
        .map(|i| {
            blocks(
                &frames[i],
                &st.pairs[i],
                &st.pair_weights[i],
                camera,
                &st.mount,
                &st.offsets[i],
                st.weights[i],
                s,
                1.0,
            )
        })
        .collect();
    let used = st.weights.iter().filter(|w| **w > 0.0).count();
    let free = s.free.iter().filter(|f| **f).count();
    let (wrr, w): (f64, f64) = unit
        .iter()
        .zip(&st.weights)
        .filter(|(_, w)| **w > 0.0)
        .fold((0.0, 0.0), |(a, b), (bl, _)| (a + bl.wrr, b + bl.w));
    let dof = w - (free + 3 * used) as f64;
    // Never below a tenth of a pixel: no fitted line's end is surer than
    // that (lines drawn exactly would otherwise claim infinite information,
    // and outweigh the pose prior that is all some directions have).
    let sigma_px = if dof > 0.0 && wrr > 0.0 {
        (wrr / dof).sqrt().max(LINE_NOISE_MIN_PX)
    } else {
        s.robust_px
    };
    // The line terms scale with 1 / sigma^2; the pose prior does not.
    let k = 1.0 / (sigma_px * sigma_px);
    let mut out = Information {
        sigma_px,
        frames: Vec::with_capacity(frames.len()),
        gradients: Vec::with_capacity(frames.len()),
        total: Matrix4::zeros(),
    };
    for (i, bl) in unit.iter().enumerate() {
        let mut d = bl.d * k;
        let mut gd = bl.gd * k;
        for c in 0..3 {
            let p = 1.0 / s.pose_sigma[c].powi(2);
            // `blocks` added the prior unscaled: take it back out of the scaling.
            d[(c, c)] += p * (1.0 - k);
            gd[c] += p * (st.offsets[i][c] - frames[i].prior[c]) * (1.0 - k);
        }
        let (si, gi) = match d.try_inverse() {
            Some(di) => {
                let b = bl.b * k;
                let bt = b.transpose();
                (bl.a * k - bt * di * b, bl.gm * k - bt * di * gd)
            }
            None => (Matrix4::zeros(), Vector4::zeros()),
        };
        out.total += si;
        out.frames.push(si);
        out.gradients.push(gi);
    }
    out
}

/// Each parameter's residuals over all pairs at `st` (pixels, unweighted):
/// for the before-and-after figures.
pub(crate) fn all_residuals(frames: &[FrameProblem], camera: &Camera, st: &FitState) -> Vec<f64> {
    let rp = Reprojector::new(&with_mount(camera, &st.mount));
    let mut out = Vec::new();
    let mut r = Vec::new();
    for (i, f) in frames.iter().enumerate() {
        if st.weights[i] <= 0.0 {
            continue;
        }
        residuals(f, &st.pairs[i], &rp, as_pose(&st.offsets[i]), &mut r);
        out.extend_from_slice(&r);
    }
    out
}

/// With the pairs of `st` held, fit only the frames' poses at the mounting
/// `m`: how well the camera file's mounting explains the same lines.
pub(crate) fn poses_only(
    frames: &[FrameProblem],
    camera: &Camera,
    st: &FitState,
    m: Mount,
    s: &FitSettings,
) -> FitState {
    let mut other = FitState {
        mount: m,
        offsets: frames.iter().map(|f| f.start).collect(),
        ..st.clone()
    };
    let held = FitSettings {
        free: [false; 4],
        ..*s
    };
    iterate(frames, camera, &mut other, &held, s.iterations * 2);
    other
}

/// Fit the frames' poses (and the free parameters) once more from `st` at
/// the final gate: after a parameter has been held.
pub(crate) fn refit(frames: &[FrameProblem], camera: &Camera, st: &mut FitState, s: &FitSettings) {
    // Each frame keeps its weight (one that dropped out stays out).
    let weights = st.weights.clone();
    associate_all(frames, camera, st, s, s.gate_end_px, Some(&weights));
    iterate(frames, camera, st, s, s.iterations * 2);
}
