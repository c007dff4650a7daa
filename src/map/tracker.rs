//! Tracks: the sightings of successive frames associated into objects in
//! the world, fused as an information filter.
//!
//! Frames come in log order ([`Tracker::frame`]); everything is decided
//! from them in that order with fixed tie-breaks, so the tracks are the same
//! whatever the number of worker threads, and a sharded run's frames read
//! back in index order give them again (`report merge`).
//!
//! Per frame:
//! 1. **Gate.** Each sighting `z` (covariance `C`) is compared with each
//!    track's prediction `x` (covariance `P`): a static track predicts its
//!    fused position, a moving one its last position plus its velocity times
//!    the time since. The squared Mahalanobis distance
//!    `(z - x)^T (C + P)^-1 (z - x)` must be at most `gate`.
//! 2. **Assign**, nearest (smallest distance) first, one sighting per track
//!    and one track per sighting; ties by sighting, then track order.
//! 3. **Link.** A sighting left over may continue a track that is tentative
//!    or moving, or a standing one where the velocity fitted to its own
//!    sightings takes it, seen at most `link_max_s` before, at least
//!    `move_min_m` away and at most `max_speed_m_s` fast, of a similar size
//!    (a person walking does not gate with where it was): from then on the
//!    track is gated both where it stands and where its velocity takes it.
//! 4. **New** tracks for what is still left.
//! 5. **Near** obstacles (their foot out of view, no position) are evidence
//!    only: a static track inside one's hull counts as present.
//! 6. **Misses.** A static track not seen, whose front face lies wholly in
//!    the frame's view (visible floor within trusted range) with nothing seen
//!    nearer in front of it, misses once more; a sighting resets the count.
//!
//! A static track's estimate is the information filter over its sightings:
//! `Lambda = sum C_i^-1`, `eta = sum C_i^-1 z_i`, position `Lambda^-1 eta`,
//! covariance `Lambda^-1` plus the `systematic_sigma_m` no fusion removes.
//! Its sightings' sufficient statistics also give, after each one, a fit of
//! their positions against time: a track that no fixed point explains, and
//! whose misfit a constant velocity explains significantly against the
//! scatter it leaves, moving `move_min_m` or more, is moving (a walker,
//! linked or slow enough to keep gating); a box whose stray sightings (a
//! range metres off at 10 m, a wrong width, one linked as a move) spoil the
//! fixed point is not, once its other sightings put it back.
//!
//! At the end a track is `moving` if it moves, `tentative` if seen fewer
//! than `confirm_sightings` times, `gone` if it missed `gone_misses` times
//! since it was last seen, else `confirmed`.

use std::collections::BTreeMap;

use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};
use serde::{Deserialize, Serialize};

use super::sighting::{NearHull, Sighting};
use super::track::{MapTrack, TrackStatus};
use super::view::{View, bearings, covered, inside};
use crate::frames::{FrameTransform, Pose2, VisionFrame};
use crate::record::{TruthBox, Xy};
use crate::thresholds::MapThresholds;
use crate::units::Units;

/// What the tracker needs besides the frames: its thresholds, and the
/// world's frame for positions in the world's own units. Written into the
/// report's settings, so that `report merge` tracks as the run did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSettings {
    pub(crate) thresholds: MapThresholds,
    /// The world's `vision_to_robot` and units.
    pub vision_to_robot: FrameTransform,
    /// The world's length unit.
    pub units: Units,
}

impl MapSettings {
    fn vision(&self) -> VisionFrame {
        VisionFrame {
            transform: self.vision_to_robot,
            units: self.units,
        }
    }
}

/// One obstacle of a frame as the tracker takes it.
#[derive(Debug, Clone, Copy)]
pub struct Item<'a> {
    pub(crate) sighting: Option<&'a Sighting>,
    pub(crate) near: Option<&'a NearHull>,
    pub(crate) width_m: f64,
    pub(crate) height_m: f64,
    /// The truth box scoring matched it to, if any.
    pub(crate) truth: Option<&'a TruthBox>,
}

/// One frame as the tracker takes it.
#[derive(Debug, Clone)]
pub struct FrameInput<'a> {
    pub(crate) index: u64,
    pub(crate) stamp_ns: u64,
    pub(crate) items: Vec<Item<'a>>,
    /// `None` for a frame that was skipped or not trusted: it sees nothing.
    pub(crate) view: Option<&'a View>,
    /// The frame had ground truth (it counts for the map's score).
    pub(crate) has_truth: bool,
    /// Every truth box of the frame (for the boxes the map should hold).
    pub(crate) truth_boxes: &'a [TruthBox],
}

/// Sufficient statistics of a track's sightings for a fixed point and for
/// a constant velocity: sums of `W = C^-1`, `t W`, `t^2 W`, `W z`, `t W z`,
/// `z^T W z` (times from the track's first sighting).
#[derive(Debug, Clone, Default)]
struct Stats {
    w: Matrix2<f64>,
    tw: Matrix2<f64>,
    ttw: Matrix2<f64>,
    wz: Vector2<f64>,
    twz: Vector2<f64>,
    zwz: f64,
    n: u32,
}

impl Stats {
    fn add(&mut self, t: f64, z: Vector2<f64>, w: &Matrix2<f64>) {
        self.w += w;
        self.tw += t * w;
        self.ttw += t * t * w;
        self.wz += w * z;
        self.twz += t * (w * z);
        self.zwz += z.dot(&(w * z));
        self.n += 1;
    }

    /// Chi-square of the best fixed point.
    fn chi2_static(&self) -> Option<f64> {
        let inv = self.w.try_inverse()?;
        Some(self.zwz - self.wz.dot(&(inv * self.wz)))
    }

    /// Where the best constant velocity puts it at `t`, with that
    /// position's covariance (the fit's, times the scatter the fit leaves
    /// per degree of freedom where that is more than 1), and the velocity.
    fn predict_velocity(&self, t: f64) -> Option<(Vector2<f64>, Matrix2<f64>, Vector2<f64>)> {
        let a = self.normal_matrix();
        let b = Vector4::new(self.wz[0], self.wz[1], self.twz[0], self.twz[1]);
        let inv = a.try_inverse()?;
        let theta = inv * b;
        let scatter = if self.n > 2 {
            ((self.zwz - b.dot(&theta)) / (2.0 * self.n as f64 - 4.0)).max(1.0)
        } else {
            1.0
        };
        // x(t) = x0 + t v: J = [I, t I].
        let j = nalgebra::Matrix2x4::new(1.0, 0.0, t, 0.0, 0.0, 1.0, 0.0, t);
        let p = j * inv * j.transpose() * scatter;
        let v = Vector2::new(theta[2], theta[3]);
        Some((Vector2::new(theta[0], theta[1]) + v * t, p, v))
    }

    /// The normal matrix of the constant-velocity fit (position at time 0,
    /// velocity).
    fn normal_matrix(&self) -> Matrix4<f64> {
        Matrix4::from_fn(|r, c| {
            let m = match (r / 2, c / 2) {
                (0, 0) => &self.w,
                (1, 1) => &self.ttw,
                _ => &self.tw,
            };
            m[(r % 2, c % 2)]
        })
    }

    /// Chi-square of the best constant velocity, with the position at time
    /// 0 and the velocity.
    fn fit_velocity(&self) -> Option<(f64, Vector2<f64>, Vector2<f64>)> {
        let b = Vector4::new(self.wz[0], self.wz[1], self.twz[0], self.twz[1]);
        let inv = self.normal_matrix().try_inverse()?;
        let theta = inv * b;
        Some((
            self.zwz - b.dot(&theta),
            Vector2::new(theta[0], theta[1]),
            Vector2::new(theta[2], theta[3]),
        ))
    }
}

/// The chi-square quantile at `z` standard normal deviations (Wilson and
/// Hilferty's approximation, within a few per cent from 2 degrees of freedom).
fn chi2_quantile(dof: f64, z: f64) -> f64 {
    let k = dof.max(1.0);
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// 99.99% one-sided: a box's sightings are tested after each one, so the
/// test's level is per sighting (hundreds of tests per box).
const Z_9999: f64 = 3.72;

/// Chi-square's 99.99% quantile with 2 degrees of freedom (exactly
/// `-2 ln(1e-4)`): the velocity's share of the misfit.
const CHI2_9999_2DOF: f64 = 18.42;

/// Which face of a track's box a sighting shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Face {
    /// The front face (within 45 degrees of the track's).
    Front,
    /// The face opposite it.
    Back,
    /// The side face at the front face's right end (`1.0`) or left (`-1.0`)
    /// as the front was seen.
    Side(i8),
}

impl Face {
    /// The face a sighting whose face runs along `seen` (left to right as
    /// seen) shows of a track whose front runs along `front`.
    fn of(front: Vector2<f64>, seen: Vector2<f64>) -> Face {
        let c = front.dot(&seen);
        let cross = front[0] * seen[1] - front[1] * seen[0];
        if c >= std::f64::consts::FRAC_1_SQRT_2 {
            Face::Front
        } else if c <= -std::f64::consts::FRAC_1_SQRT_2 {
            Face::Back
        } else if cross > 0.0 {
            Face::Side(1)
        } else {
            Face::Side(-1)
        }
    }
}

/// Whether standing track `young`, facing the other way from `old`, is
/// `old`'s back face: the two never seen in one frame (two boxes there),
/// both seen at least [`CONFIRM_FOR_WIDTH`] times, `young`'s front-face
/// centre in line with `old`'s across the face (their covariances and the
/// width difference's doubt added, [`MERGE_GATE_FACTOR`] times the gate)
/// and behind it by a box's depth (`depth_max_m` at most, at least the
/// width's uncertainty). Returns that depth and its variance.
fn back_face_of(old: &Track, young: &Track, s: &MapThresholds) -> Option<(f64, f64)> {
    if old.sightings < CONFIRM_FOR_WIDTH || young.sightings < CONFIRM_FOR_WIDTH {
        return None;
    }
    let (xa, pa) = old.info_position()?;
    let (xb, pb) = young.info_position()?;
    let f = old.face_dir();
    let n = Vector2::new(f[1], -f[0]);
    let d = xb - xa;
    let p = pa + pb + old.width_doubt(young.width_m(), f);
    let (across, behind) = (d.dot(&f), -d.dot(&n));
    let (va, vb) = (f.dot(&(p * f)), n.dot(&(p * n)));
    if across * across / va > MERGE_GATE_FACTOR * s.gate
        || !(WIDTH_SIGMA_M..=s.depth_max_m).contains(&behind)
    {
        return None;
    }
    // Sorted frame lists: one frame in both means two obstacles at once.
    let (mut i, mut j) = (0, 0);
    while i < old.frames.len() && j < young.frames.len() {
        match old.frames[i].cmp(&young.frames[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => return None,
        }
    }
    Some((behind, vb))
}

/// Sightings a track needs before its width judges another's
/// ([`Track::width_doubt`]).
const CONFIRM_FOR_WIDTH: u32 = 3;

/// The uncertainty of a face's width (its two side columns), metres: what
/// a side face's centre adds when it is placed by widths (about two column
/// errors at 5 m).
const WIDTH_SIGMA_M: f64 = 0.02;

#[derive(Debug, Clone)]
struct Track {
    id: u32,
    stats: Stats,
    /// Time of the first sighting, seconds (of the run's clock).
    t0: f64,
    /// Its sightings say it moves ([`Track::moves`]), now.
    moving: bool,
    /// A sighting that did not gate with it continued it as a move while it
    /// was tentative (it may be moving: it is gated as moving too, until it
    /// is confirmed standing still).
    linked: bool,
    last: Vector2<f64>,
    last_cov: Matrix2<f64>,
    last_t: f64,
    velocity: Vector2<f64>,
    sightings: u32,
    near: u32,
    misses: u32,
    first_ns: u64,
    last_ns: u64,
    frames: Vec<u64>,
    /// Weighted sums for the front face: width, direction (left to right);
    /// and for the height (every face).
    weight: f64,
    width: f64,
    height: f64,
    weight_height: f64,
    face: Vector2<f64>,
    /// Depth samples (from back and side faces): weighted sum and weight.
    depth: f64,
    depth_weight: f64,
    /// Sightings by the truth box they matched (id), with that box's true
    /// position each time (front-face sightings only); and those that
    /// matched none.
    votes: BTreeMap<String, (u32, bool, Vec<Xy>)>,
    unmatched: u32,
}

impl Track {
    /// Note that frame `index` saw it. The list stays sorted by index (the
    /// report's order), whatever order frames are tracked in.
    fn saw_in(&mut self, index: u64) {
        if let Err(i) = self.frames.binary_search(&index) {
            self.frames.insert(i, index);
        }
    }

    fn info_position(&self) -> Option<(Vector2<f64>, Matrix2<f64>)> {
        let p = self.stats.w.try_inverse()?;
        Some((p * self.stats.wz, p))
    }

    /// Prediction at `t`, with its covariance (systematic part included).
    fn predict(&self, t: f64, s: &MapThresholds) -> Option<(Vector2<f64>, Matrix2<f64>)> {
        if self.moving {
            return Some(self.predict_moving(t, s));
        }
        self.predict_static(s)
    }

    /// Where it would be at `t` moving on at its velocity.
    fn predict_moving(&self, t: f64, s: &MapThresholds) -> (Vector2<f64>, Matrix2<f64>) {
        let sys = Matrix2::identity() * s.systematic_sigma_m.powi(2);
        let dt = t - self.last_t;
        // Speed changes between sightings: a quarter of the top speed.
        let q = (0.25 * s.max_speed_m_s * dt).powi(2);
        (
            self.last + self.velocity * dt,
            self.last_cov + Matrix2::identity() * q + sys,
        )
    }

    /// Where it stands if it stands still: the fused position.
    fn predict_static(&self, s: &MapThresholds) -> Option<(Vector2<f64>, Matrix2<f64>)> {
        let sys = Matrix2::identity() * s.systematic_sigma_m.powi(2);
        let (x, p) = self.info_position()?;
        Some((x, p + sys))
    }

    /// The depth seen so far, with its variance.
    fn depth_m(&self) -> Option<(f64, f64)> {
        (self.depth_weight > 0.0).then(|| (self.depth / self.depth_weight, 1.0 / self.depth_weight))
    }

    /// Whether the sighting (`z`, `c`, its face along `seen`) fits this
    /// track at `t`, and as which face: its squared Mahalanobis distance.
    fn gate(
        &self,
        z: Vector2<f64>,
        c: &Matrix2<f64>,
        seen: Option<Vector2<f64>>,
        width: f64,
        t: f64,
        s: &MapThresholds,
    ) -> Option<(f64, Face)> {
        // A track that was linked (it may be moving) is tried both ways.
        let still = (!self.moving)
            .then(|| self.predict_static(s))
            .flatten()
            .and_then(|(x, p)| self.gate_at(x, p, false, z, c, seen, width, s));
        let moved = (self.moving || self.linked)
            .then(|| {
                let (x, p) = self.predict_moving(t, s);
                self.gate_at(x, p, true, z, c, seen, width, s)
            })
            .flatten();
        match (still, moved) {
            (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
            (a, b) => a.or(b),
        }
    }

    /// [`Track::gate`] against the prediction `x` (covariance `p`; `moving`:
    /// a moving prediction, which only a front face continues).
    #[allow(clippy::too_many_arguments)]
    fn gate_at(
        &self,
        x: Vector2<f64>,
        p: Matrix2<f64>,
        moving: bool,
        z: Vector2<f64>,
        c: &Matrix2<f64>,
        seen: Option<Vector2<f64>>,
        width: f64,
        s: &MapThresholds,
    ) -> Option<(f64, Face)> {
        let d = z - x;
        // Far apart: no covariance here spans metres (a speed choice).
        if d[0].abs() > REACH_M || d[1].abs() > REACH_M {
            return None;
        }
        let face = match (moving, seen, self.weight > 0.0) {
            (false, Some(seen), true) => Face::of(self.face_dir(), seen),
            _ => Face::Front,
        };
        let f = self.face_dir();
        let n = Vector2::new(f[1], -f[0]);
        // A front or back face measured wider or narrower than the box's
        // face has a side column off by up to the difference: its centre
        // is that much less sure along the face.
        let cov = match face {
            Face::Front | Face::Back => c + p + self.width_doubt(width, f),
            Face::Side(_) => c + p,
        };
        let d2 = match face {
            Face::Front => d.dot(&(cov.try_inverse()? * d)),
            Face::Back => {
                // Across the face it must line up; behind it, at the depth
                // seen (or anywhere out to the deepest box).
                let (a, b) = (d.dot(&f), -d.dot(&n));
                let (va, vb) = (f.dot(&(cov * f)), n.dot(&(cov * n)));
                let across = a * a / va;
                match self.depth_m() {
                    Some((depth, vd)) => {
                        let vab = -f.dot(&(cov * n));
                        let m = Matrix2::new(va, vab, vab, vb + vd);
                        let r = Vector2::new(a, b - depth);
                        r.dot(&(m.try_inverse()? * r))
                    }
                    None => {
                        let slack = 2.0 * vb.sqrt();
                        if b < -slack || b > s.depth_max_m + slack {
                            return None;
                        }
                        across
                    }
                }
            }
            Face::Side(k) => {
                // Its centre lies at the front face's end, half its own
                // width (the box's depth) behind the front.
                if width > s.depth_max_m {
                    return None;
                }
                let expect = x + f * (k as f64 * 0.5 * self.width_m()) - n * (0.5 * width);
                let e = z - expect;
                let w2 = WIDTH_SIGMA_M.powi(2) / 4.0;
                let m = cov + (f * f.transpose() + n * n.transpose()) * w2;
                e.dot(&(m.try_inverse()? * e))
            }
        };
        (d2 <= s.gate).then_some((d2, face))
    }

    /// Take `other`, this box's back face as a track of its own, into this
    /// track: its fused position gives one depth sample (`depth`: metres
    /// behind the front face, with its variance); its sightings count, its
    /// positions (another face's) are not fused into the front's.
    fn absorb_back(&mut self, other: Track, depth: (f64, f64)) {
        self.depth += depth.0 / depth.1;
        self.depth_weight += 1.0 / depth.1;
        self.absorb_seen(other, false);
    }

    /// What `other` saw (its sightings, frames, height and truth votes:
    /// with the truth positions when it saw the same face).
    fn absorb_seen(&mut self, other: Track, same_face: bool) {
        self.sightings += other.sightings;
        self.near += other.near;
        self.misses = self.misses.min(other.misses);
        self.first_ns = self.first_ns.min(other.first_ns);
        self.last_ns = self.last_ns.max(other.last_ns);
        self.frames.extend(other.frames);
        self.frames.sort_unstable();
        self.frames.dedup();
        self.height += other.height;
        self.weight_height += other.weight_height;
        for (id, (n, moving, at)) in other.votes {
            let v = self.votes.entry(id).or_insert((0, false, Vec::new()));
            v.0 += n;
            v.1 |= moving;
            if same_face {
                v.2.extend(at);
            }
        }
        self.unmatched += other.unmatched;
    }

    /// Take `other`'s sightings into this track (the same box).
    fn absorb(&mut self, other: Track) {
        // Its statistics' times count from its own first sighting: shift them.
        let dt = other.t0 - self.t0;
        let o = &other.stats;
        let st = &mut self.stats;
        st.ttw += o.ttw + 2.0 * dt * o.tw + dt * dt * o.w;
        st.tw += o.tw + dt * o.w;
        st.twz += o.twz + dt * o.wz;
        st.w += o.w;
        st.wz += o.wz;
        st.zwz += o.zwz;
        st.n += o.n;
        if other.last_t > self.last_t {
            self.last = other.last;
            self.last_cov = other.last_cov;
            self.last_t = other.last_t;
        }
        self.weight += other.weight;
        self.width += other.width;
        self.face += other.face;
        self.depth += other.depth;
        self.depth_weight += other.depth_weight;
        self.absorb_seen(other, true);
    }

    /// Whether its sightings say it moves: a fit of their positions against
    /// time finds a velocity, where no fixed point explains them.
    ///
    /// A standing box's sightings scatter along the viewing ray (a base row
    /// off by a few pixels at 10 m is metres: the range formula's error
    /// grows as `r^2 / (h f)` a pixel) and, where a side column was taken on
    /// the wrong edge, along its face; a walker's move on consistently in
    /// time. So three things must hold: no fixed point explains the
    /// sightings (their chi-square about the fused position beyond 99.99%
    /// for its degrees of freedom); a constant velocity explains
    /// significantly more of it (the chi-square it removes beyond 99.99%
    /// with 2 degrees of freedom, judged against the scatter left about the
    /// fitted motion where that is more than the covariances say: an F
    /// test whose scale is at least the covariances'); and that velocity
    /// has taken it `move_min_m` or more over its sightings. A box whose
    /// stray sightings (gross range errors, a wrong width, one linked as a
    /// move) spoil the fixed point's chi-square, but that no steady motion
    /// explains, stands where the others put it.
    fn moves(&self, s: &MapThresholds) -> bool {
        let st = &self.stats;
        if st.n < 3 {
            return false;
        }
        let n = st.n as f64;
        let (Some(c0), Some((c1, _, v))) = (st.chi2_static(), st.fit_velocity()) else {
            return false;
        };
        let scatter = (c1 / (2.0 * n - 4.0)).max(1.0);
        let span = (self.last_t - self.t0).max(0.0);
        c0 > chi2_quantile(2.0 * (n - 1.0), Z_9999)
            && (c0 - c1) > CHI2_9999_2DOF * scatter
            && v.norm() * span >= s.move_min_m
    }

    /// Whether sighting `z` (covariance `c`) at `t` lies where the constant
    /// velocity fitted to this track's sightings takes it (within the gate,
    /// the fit's covariance scaled by the scatter it leaves where that is
    /// more than the covariances say), that velocity `move_min_m` or more
    /// over the time since its first sighting.
    fn continues_motion(
        &self,
        z: Vector2<f64>,
        c: &Matrix2<f64>,
        t: f64,
        s: &MapThresholds,
    ) -> bool {
        let st = &self.stats;
        if st.n < 3 {
            return false;
        }
        let Some((x, p, v)) = st.predict_velocity(t - self.t0) else {
            return false;
        };
        if v.norm() * (t - self.t0) < s.move_min_m {
            return false;
        }
        let d = z - x;
        (c + p)
            .try_inverse()
            .is_some_and(|inv| d.dot(&(inv * d)) <= s.gate)
    }

    /// The covariance a face of width `width` (metres, along `f`) adds to
    /// its centre where it disagrees with this track's front width: half
    /// the difference, along the face, as one standard deviation (one side
    /// column off, or a neighbour's edge taken for it). Nothing before the
    /// track is confirmed (its width is not known yet).
    fn width_doubt(&self, width: f64, f: Vector2<f64>) -> Matrix2<f64> {
        if self.sightings < CONFIRM_FOR_WIDTH || self.weight <= 0.0 {
            return Matrix2::zeros();
        }
        let half = 0.5 * (width - self.width_m());
        f * f.transpose() * half * half
    }

    fn width_m(&self) -> f64 {
        if self.weight > 0.0 {
            self.width / self.weight
        } else {
            0.0
        }
    }

    fn face_dir(&self) -> Vector2<f64> {
        let n = self.face.norm();
        if n > 1e-12 {
            self.face / n
        } else {
            Vector2::new(0.0, -1.0)
        }
    }

    /// The front face's two ends now (static estimate).
    fn ends(&self, s: &MapThresholds) -> Option<(Xy, Xy, Vector2<f64>)> {
        let (x, _) = self.predict(self.last_t, s)?;
        let half = 0.5 * self.width_m() * self.face_dir();
        let (a, b) = (x - half, x + half);
        Some((Xy { x: a[0], y: a[1] }, Xy { x: b[0], y: b[1] }, x))
    }

    fn status(&self, s: &MapThresholds) -> TrackStatus {
        if self.moving {
            TrackStatus::Moving
        } else if self.sightings < s.confirm_sightings {
            TrackStatus::Tentative
        } else if self.misses >= s.gone_misses {
            TrackStatus::Gone
        } else {
            TrackStatus::Confirmed
        }
    }
}

/// The tracks of a run, frame by frame.
#[derive(Debug, Clone)]
pub struct Tracker {
    settings: MapSettings,
    tracks: Vec<Track>,
    /// Log time of the first frame: the clock's zero.
    epoch_ns: Option<u64>,
    /// The next new track's id (ids are never reused).
    next_id: u32,
    /// Tracks merged into others: id to the id it joined.
    aliases: BTreeMap<u32, u32>,
    /// For the score: the single sightings' errors against their truth
    /// boxes (static ones with a position), and the truth boxes seen.
    sighting_errors: Vec<f64>,
    truth_seen: BTreeMap<String, bool>,
    frames_with_truth: u64,
}

/// One frame's assignment as [`Tracker::frame`] makes it, step by step.
struct FrameStep {
    /// Seconds since the first frame.
    t: f64,
    /// Each item's track.
    out: Vec<Option<u32>>,
    /// The tracks the frame touched (positions in the list of tracks).
    touched: Vec<usize>,
    /// The tracks an item of this frame has taken.
    taken: Vec<bool>,
}

impl Tracker {
    /// An empty map tracked with `settings`.
    pub fn new(settings: MapSettings) -> Tracker {
        Tracker {
            settings,
            tracks: Vec::new(),
            epoch_ns: None,
            sighting_errors: Vec::new(),
            truth_seen: BTreeMap::new(),
            frames_with_truth: 0,
            next_id: 1,
            aliases: BTreeMap::new(),
        }
    }

    /// Take one frame (frames in log order). Returns each item's track, and
    /// the tracks this frame touched as they now stand.
    pub(crate) fn frame(&mut self, f: &FrameInput) -> (Vec<Option<u32>>, Vec<MapTrack>) {
        let s = self.settings.thresholds.clone();
        let epoch = *self.epoch_ns.get_or_insert(f.stamp_ns);
        let t = (f.stamp_ns as i128 - epoch as i128) as f64 / 1e9;
        self.note_truth(f);
        let mut st = FrameStep {
            t,
            out: vec![None; f.items.len()],
            touched: Vec::new(),
            taken: vec![false; self.tracks.len()],
        };
        // 1-2: gate and assign, nearest first.
        self.assign_gated(f, &s, &mut st);
        // 3: links, for sightings left over.
        self.link_left_over(f, &s, &mut st);
        // 4: new tracks.
        self.start_tracks(f, &mut st);
        // 5: near obstacles over a static track.
        self.keep_under_near_hulls(f, &s, &mut st);
        // 6: misses.
        self.count_misses(f, &s, &st.taken);
        let FrameStep {
            mut out, touched, ..
        } = st;
        // 7: tracks that have come to stand on one spot are one.
        let mut touched: Vec<u32> = touched.iter().map(|&k| self.tracks[k].id).collect();
        for (from, to) in self.merge_standing(&s) {
            for t in touched.iter_mut().chain(out.iter_mut().flatten()) {
                if *t == from {
                    *t = to;
                }
            }
        }
        touched.sort_unstable();
        touched.dedup();
        let snapshot = touched
            .iter()
            .filter_map(|&id| self.tracks.iter().position(|t| t.id == id))
            .map(|k| MapTrack {
                frames: Vec::new(),
                ..self.entry(k)
            })
            .collect();
        (out, snapshot)
    }

    /// Count the frame's truth boxes (which of them are seen moving), for the map's score.
    fn note_truth(&mut self, f: &FrameInput) {
        if f.has_truth {
            self.frames_with_truth += 1;
            for b in f.truth_boxes {
                if let Some(id) = &b.id {
                    let m = self.truth_seen.entry(id.clone()).or_insert(false);
                    *m |= b.moving;
                }
            }
        }
    }

    /// Gate each sighting against every track and assign, nearest first.
    fn assign_gated(&mut self, f: &FrameInput, s: &MapThresholds, st: &mut FrameStep) {
        let t = st.t;
        let mut pairs: Vec<(f64, usize, usize, Face)> = Vec::new();
        for (i, item) in f.items.iter().enumerate() {
            let Some(sg) = item.sighting else { continue };
            let (z, c, seen) = (sg.position(), sg.cov(), sg.face());
            for (k, tr) in self.tracks.iter().enumerate() {
                if tr.moving && t - tr.last_t > s.link_max_s {
                    continue;
                }
                if let Some((d2, face)) = tr.gate(z, &c, seen, item.width_m, t, s) {
                    pairs.push((d2, i, k, face));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        for (_, i, k, face) in pairs {
            if st.out[i].is_some() || st.taken[k] {
                continue;
            }
            st.taken[k] = true;
            st.out[i] = Some(self.tracks[k].id);
            self.update(k, t, f, &f.items[i], face, false);
            st.touched.push(k);
        }
    }

    /// Link each sighting left over to the track whose move it continues.
    fn link_left_over(&mut self, f: &FrameInput, s: &MapThresholds, st: &mut FrameStep) {
        let t = st.t;
        for (i, item) in f.items.iter().enumerate() {
            let Some(sg) = item.sighting else { continue };
            if st.out[i].is_some() {
                continue;
            }
            let (z, c) = (sg.position(), sg.cov());
            let mut best: Option<(f64, usize)> = None;
            for (k, tr) in self.tracks.iter().enumerate() {
                // A standing track continues only where its own sightings'
                // motion takes it (a walker's first few, before that motion
                // showed against their noise).
                let open = tr.moving
                    || tr.sightings < s.confirm_sightings
                    || tr.continues_motion(z, &c, t, s);
                if st.taken[k] || !open {
                    continue;
                }
                let dt = t - tr.last_t;
                if !(dt > 0.0 && dt <= s.link_max_s) {
                    continue;
                }
                let d = (z - tr.last).norm();
                let (w0, w1) = (tr.width_m(), item.width_m);
                let similar = (w0 - w1).abs() <= 0.5 * w0.max(w1);
                if d >= s.move_min_m
                    && d <= s.max_speed_m_s * dt
                    && similar
                    && best.is_none_or(|(bd, _)| d < bd)
                {
                    best = Some((d, k));
                }
            }
            if let Some((_, k)) = best {
                st.taken[k] = true;
                st.out[i] = Some(self.tracks[k].id);
                self.update(k, t, f, item, Face::Front, true);
                st.touched.push(k);
            }
        }
    }

    /// A new track for each sighting still left over.
    fn start_tracks(&mut self, f: &FrameInput, st: &mut FrameStep) {
        let t = st.t;
        for (i, item) in f.items.iter().enumerate() {
            let Some(sg) = item.sighting else { continue };
            if st.out[i].is_some() {
                continue;
            }
            let id = self.next_id;
            self.next_id += 1;
            self.tracks.push(Track {
                id,
                stats: Stats::default(),
                t0: t,
                moving: false,
                linked: false,
                last: sg.position(),
                last_cov: sg.cov(),
                last_t: t,
                velocity: Vector2::zeros(),
                sightings: 0,
                near: 0,
                misses: 0,
                first_ns: f.stamp_ns,
                last_ns: f.stamp_ns,
                frames: Vec::new(),
                weight: 0.0,
                width: 0.0,
                height: 0.0,
                weight_height: 0.0,
                face: Vector2::zeros(),
                depth: 0.0,
                depth_weight: 0.0,
                votes: BTreeMap::new(),
                unmatched: 0,
            });
            st.taken.push(true);
            let k = self.tracks.len() - 1;
            st.out[i] = Some(id);
            self.update(k, t, f, item, Face::Front, false);
            st.touched.push(k);
        }
    }

    /// A near obstacle's hull keeps the static track standing inside it.
    fn keep_under_near_hulls(&mut self, f: &FrameInput, s: &MapThresholds, st: &mut FrameStep) {
        let t = st.t;
        for (i, item) in f.items.iter().enumerate() {
            let Some(hull) = item.near else { continue };
            let mut best: Option<(f64, usize)> = None;
            for (k, tr) in self.tracks.iter().enumerate() {
                // A hull says something stands in its sector, not what: it
                // keeps a track that is there, and does not bring back one
                // already missed as gone (a box moved away, and another
                // one, nearer, in the same sector).
                if st.taken[k] || tr.moving || tr.misses >= s.gone_misses {
                    continue;
                }
                let Some((x, _)) = tr.predict(t, s) else {
                    continue;
                };
                if !inside(&hull.0, Xy { x: x[0], y: x[1] }) {
                    continue;
                }
                let d = f
                    .view
                    .map_or(0.0, |v| (x[0] - v.camera_m[0]).hypot(x[1] - v.camera_m[1]));
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, k));
                }
            }
            if let Some((_, k)) = best {
                st.taken[k] = true;
                st.out[i] = Some(self.tracks[k].id);
                let tr = &mut self.tracks[k];
                tr.near += 1;
                tr.misses = 0;
                tr.last_ns = f.stamp_ns;
                tr.saw_in(f.index);
                st.touched.push(k);
            }
        }
    }

    /// A miss for each static track not `taken` that the frame's view
    /// shows whole and nothing nearer hides.
    fn count_misses(&mut self, f: &FrameInput, s: &MapThresholds, taken: &[bool]) {
        if let Some(view) = f.view {
            let cam = view.camera();
            // What stood in the frame, as bearing intervals and distances.
            let seen: Vec<(f64, f64, f64)> = f
                .items
                .iter()
                .filter_map(|it| match (it.sighting, it.near) {
                    (Some(sg), _) => Some(bearings(cam, sg.ends_m[0], sg.ends_m[1])),
                    (None, Some(h)) if h.0.len() == 4 => {
                        let p = |q: [f64; 2]| Xy { x: q[0], y: q[1] };
                        Some(bearings(cam, p(h.0[1]), p(h.0[2])))
                    }
                    _ => None,
                })
                .collect();
            for (track, &taken) in self.tracks.iter_mut().zip(taken) {
                if taken || track.moving {
                    continue;
                }
                let Some((a, b, _)) = track.ends(s) else {
                    continue;
                };
                if !(view.contains(a) && view.contains(b)) {
                    continue;
                }
                let (lo, hi, dist) = bearings(cam, a, b);
                let hidden = seen.iter().any(|&(l2, h2, d2)| {
                    d2 < dist - OCCLUDER_MARGIN_M && covered(lo, hi, l2, h2) >= 0.5
                });
                if !hidden {
                    track.misses += 1;
                }
            }
        }
    }

    /// Take `item`'s sighting into track `k` as its `face` (`linked`: it
    /// continues the track as a move). A front face is fused; a back or a
    /// side face gives the depth.
    fn update(&mut self, k: usize, t: f64, f: &FrameInput, item: &Item, face: Face, linked: bool) {
        let s = self.settings.thresholds.clone();
        let Some(sg) = item.sighting else { return };
        let (z, c) = (sg.position(), sg.cov());
        // Score: the sighting against the box it matched.
        if let Some(tb) = item.truth
            && let (Some(p), false) = (tb.position_m, tb.moving)
        {
            self.sighting_errors.push((z[0] - p.x).hypot(z[1] - p.y));
        }
        let tr = &mut self.tracks[k];
        match item.truth {
            Some(tb) => {
                let id = tb.id.clone().unwrap_or_default();
                let v = tr.votes.entry(id).or_insert((0, false, Vec::new()));
                v.0 += 1;
                v.1 |= tb.moving;
                if let (Some(p), Face::Front) = (tb.position_m, face) {
                    v.2.push(p);
                }
            }
            None => tr.unmatched += 1,
        }
        if face != Face::Front {
            let fd = tr.face_dir();
            let n = Vector2::new(fd[1], -fd[0]);
            let (sample, var) = match face {
                Face::Back => {
                    let p = tr.info_position().map_or(tr.last, |q| q.0);
                    (-(z - p).dot(&n), n.dot(&(c * n)))
                }
                _ => (item.width_m, WIDTH_SIGMA_M.powi(2)),
            };
            tr.depth += sample / var;
            tr.depth_weight += 1.0 / var;
            tr.sightings += 1;
            tr.misses = 0;
            tr.last_ns = f.stamp_ns;
            tr.saw_in(f.index);
            let weight = 1.0 / c.trace().max(1e-12);
            tr.height += weight * item.height_m;
            tr.weight_height += weight;
            return;
        }
        let dt = t - tr.last_t;
        if linked || tr.linked || tr.moving {
            let measured = if dt > 0.0 {
                (z - tr.last) / dt
            } else {
                tr.velocity
            };
            tr.velocity = if linked && !tr.linked {
                measured
            } else {
                0.5 * (tr.velocity + measured)
            };
            tr.linked = true;
        }

        // A face measured wider or narrower than the box's has its centre
        // that much less sure along the face (a side column on the wrong
        // edge), in the fused position as in the gate.
        let fused = c + tr.width_doubt(item.width_m, tr.face_dir());
        if let Some(w) = fused.try_inverse() {
            tr.stats.add(t - tr.t0, z, &w);
        }
        tr.last = z;
        tr.last_cov = c;
        tr.last_t = t;
        tr.sightings += 1;
        tr.misses = 0;
        tr.last_ns = f.stamp_ns;
        tr.first_ns = tr.first_ns.min(f.stamp_ns);
        tr.saw_in(f.index);
        let weight = 1.0 / c.trace().max(1e-12);
        tr.weight += weight;
        tr.width += weight * item.width_m;
        tr.height += weight * item.height_m;
        tr.weight_height += weight;
        if let Some(d) = sg.face() {
            tr.face += weight * d;
        }
        let was = tr.moving;
        tr.moving = tr.moves(&s);
        // Confirmed where it stands: a link was a stray sighting.
        if !tr.moving && tr.sightings >= s.confirm_sightings {
            tr.linked = false;
        }
        if tr.moving
            && !was
            && !tr.linked
            && let Some((_, _, v)) = tr.stats.fit_velocity()
        {
            tr.velocity = v;
        }
    }

    fn entry(&self, k: usize) -> MapTrack {
        let s = &self.settings.thresholds;
        let tr = &self.tracks[k];
        let sys = Matrix2::identity() * s.systematic_sigma_m.powi(2);
        let (x, p) = if tr.moving {
            (tr.last, tr.last_cov)
        } else {
            tr.info_position()
                .map_or((tr.last, tr.last_cov), |(x, p)| (x, p + sys))
        };
        let v = self
            .settings
            .vision()
            .robot_to_vision(Pose2::new(x[0], x[1], 0.0));
        let face = tr.face_dir();
        // The outward normal, towards the viewer: the face's direction
        // (left to right as seen) turned a quarter turn clockwise.
        let normal = Vector2::new(face[1], -face[0]);
        MapTrack {
            id: tr.id,
            status: tr.status(s),
            position_m: Xy { x: x[0], y: x[1] },
            position_vision: Xy { x: v.x, y: v.y },
            cov_m2: [[p[(0, 0)], p[(0, 1)]], [p[(1, 0)], p[(1, 1)]]],
            width_m: tr.width_m(),
            height_m: if tr.weight_height > 0.0 {
                tr.height / tr.weight_height
            } else {
                0.0
            },
            depth_m: tr.depth_m().map(|(d, _)| d),
            facing_deg: normal[1].atan2(normal[0]).to_degrees(),
            // The least-squares constant velocity over its sightings (the
            // running one it is gated with follows the last few only).
            velocity_m_s: tr.moving.then(|| {
                let v = tr.stats.fit_velocity().map_or(tr.velocity, |(_, _, v)| v);
                Xy { x: v[0], y: v[1] }
            }),
            sightings: tr.sightings,
            near_sightings: tr.near,
            misses: tr.misses,
            first_stamp_ns: tr.first_ns,
            last_stamp_ns: tr.last_ns,
            frames: tr.frames.clone(),
        }
    }

    /// Merge each pair of standing (not moving, not linked) tracks whose
    /// fused positions gate with each other (their covariances added) and
    /// whose widths agree: two tracks of one box, started by a first
    /// sighting far off and then both fed by its sightings. The younger
    /// joins the older; returns (younger, older) for each merge.
    fn merge_standing(&mut self, s: &MapThresholds) -> Vec<(u32, u32)> {
        let mut merged = Vec::new();
        'again: loop {
            let n = self.tracks.len();
            for a in 0..n {
                for b in a + 1..n {
                    let (ta, tb) = (&self.tracks[a], &self.tracks[b]);
                    if ta.moving || tb.moving || ta.linked || tb.linked {
                        continue;
                    }
                    let (Some((xa, pa)), Some((xb, pb))) = (ta.info_position(), tb.info_position())
                    else {
                        continue;
                    };
                    let (wa, wb) = (ta.width_m(), tb.width_m());
                    if (wa - wb).abs() > 0.25 * wa.max(wb) {
                        continue;
                    }
                    if ta.face_dir().dot(&tb.face_dir()) <= -0.7 {
                        // Facing each other's way: the younger may be the
                        // older's back face, seen from the other side.
                        if let Some(depth) = back_face_of(ta, tb, s) {
                            let young = self.tracks.remove(b);
                            let (from, to) = (young.id, self.tracks[a].id);
                            self.tracks[a].absorb_back(young, depth);
                            self.alias(from, to);
                            merged.push((from, to));
                            continue 'again;
                        }
                        continue;
                    }
                    if ta.face_dir().dot(&tb.face_dir()) < 0.7 {
                        continue;
                    }
                    let d = xa - xb;
                    let Some(inv) = (pa + pb).try_inverse() else {
                        continue;
                    };
                    if d.dot(&(inv * d)) > MERGE_GATE_FACTOR * s.gate {
                        continue;
                    }
                    let young = self.tracks.remove(b);
                    let (from, to) = (young.id, self.tracks[a].id);
                    self.tracks[a].absorb(young);
                    self.alias(from, to);
                    merged.push((from, to));
                    continue 'again;
                }
            }
            return merged;
        }
    }

    /// Record that track `from` is now part of `to`.
    fn alias(&mut self, from: u32, to: u32) {
        self.aliases.insert(from, to);
        for v in self.aliases.values_mut() {
            if *v == from {
                *v = to;
            }
        }
    }

    /// Tracks merged into others: each merged id and the track it is now
    /// part of (a frame record naming the first means the second).
    pub(crate) fn aliases(&self) -> &BTreeMap<u32, u32> {
        &self.aliases
    }

    /// The tracks as they stand, by id.
    pub fn tracks(&self) -> Vec<MapTrack> {
        (0..self.tracks.len()).map(|k| self.entry(k)).collect()
    }

    /// The map's score against the truth the frames carried (`None` when no
    /// frame had truth).
    pub fn score(&self) -> Option<super::score::MapScore> {
        if self.frames_with_truth == 0 {
            return None;
        }
        let s = &self.settings.thresholds;
        let tracks: Vec<super::score::ScoredTrack> = self
            .tracks
            .iter()
            .enumerate()
            .map(|(k, tr)| super::score::ScoredTrack {
                entry: self.entry(k),
                votes: tr
                    .votes
                    .iter()
                    .map(|(id, (n, moving, at))| (id.clone(), *n, *moving, at.clone()))
                    .collect(),
                unmatched: tr.unmatched,
                status: tr.status(s),
            })
            .collect();
        Some(super::score::MapScore::of(
            &tracks,
            &self.truth_seen,
            self.sighting_errors.clone(),
        ))
    }
}

/// Two standing tracks merge within this many times the gate: their fused
/// covariances are each a few millimetres, far tighter than the model
/// errors (range-dependent calibration, the lens) that started the second
/// track, and two boxes of one width and facing are not set millimetres
/// apart (a choice, not a quantile).
const MERGE_GATE_FACTOR: f64 = 4.0;

/// How far apart (per axis) a sighting and a track may be and still be
/// compared, metres: far beyond any gate's reach (a speed choice).
const REACH_M: f64 = 3.0;
/// Something seen hides a track only if it is this much nearer, metres (a
/// box's own face does not hide it).
const OCCLUDER_MARGIN_M: f64 = 0.1;
