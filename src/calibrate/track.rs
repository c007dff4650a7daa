//! The tilt frame by frame, smoothed over time (`run --track-tilt`): for a
//! robot whose camera rocks as it drives, so that each frame is ranged with
//! the tilt it was taken at, not the camera file's.
//!
//! [`frame_tilt`] fits one frame's tilt with its pose (the same fit as
//! [`super::calibrate`], the tilt alone free: the vanishing point's row
//! fixes it in every frame that sees the hall). [`smooth`] joins the frames'
//! tilts by robust local quadratic regression in time (a Gaussian kernel of
//! `calibration.track_window_s`): quadratic, so that the peaks of a rocking
//! motion are not flattened; robust, so that a frame whose fit went wrong
//! is outvoted by its neighbours. A frame without a tilt of its own takes
//! its neighbours', and one with no neighbour the camera file's.

use serde::Serialize;

use crate::pipeline::Setup;

use super::solve::{self, TILT};
use super::{Observation, prepare, settings};

/// One frame's own tilt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct FrameTilt {
    pub(crate) index: u64,
    /// Log time, nanoseconds.
    pub(crate) stamp_ns: u64,
    /// The tilt the frame's lines give, degrees; `None` when they do not
    /// give one (too few lines matched, or no model view).
    pub(crate) tilt_deg: Option<f64>,
    /// Its standard error, degrees.
    pub(crate) sigma_deg: Option<f64>,
    /// Image lines paired with model lines.
    pub(crate) lines: usize,
}

/// The tilt of frame `o` alone (its pose fitted with it), the camera's other
/// mounting parameters as in `s.camera`.
pub(crate) fn frame_tilt(s: &Setup<'_>, o: &Observation) -> FrameTilt {
    let none = FrameTilt {
        index: o.index,
        stamp_ns: o.stamp_ns,
        tilt_deg: None,
        sigma_deg: None,
        lines: 0,
    };
    let Ok(problem) = prepare(s, o) else {
        return none;
    };
    let t = &s.thresholds.calibration;
    let mut free = [false; 4];
    free[TILT] = true;
    let fs = settings(t, free);
    let frames = [problem];
    let st = solve::fit(&frames, s.camera, solve::mount_of(s.camera), &fs);
    let lines = st.pairs[0].len();
    if st.weights[0] <= 0.0 {
        return FrameTilt { lines, ..none };
    }
    let info = solve::information(&frames, s.camera, &st, &fs);
    let var = info.total[(TILT, TILT)];
    let sigma = (var > 0.0).then(|| (1.0 / var).sqrt().to_degrees());
    FrameTilt {
        tilt_deg: Some(st.mount[TILT].to_degrees()),
        sigma_deg: sigma,
        lines,
        ..none
    }
}

/// What a frame was ranged with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct TiltUsed {
    /// The tilt used, degrees.
    pub(crate) tilt_deg: f64,
    /// `smoothed` (from the frame and its neighbours) or `file` (no frame
    /// near enough gave a tilt: the camera file's).
    pub(crate) source: TiltSource,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum TiltSource {
    Smoothed,
    File,
}

/// Kernel weights below this count as no neighbour (beyond 3.7 window widths).
const NEAR_WEIGHT_MIN: f64 = 1e-3;

/// The tilt each of `tilts` (in log order) is ranged with: robust local
/// quadratic regression over time with a Gaussian kernel of `window_s`
/// (see the module comment); `file_deg` where no frame within reach gave one.
pub(crate) fn smooth(tilts: &[FrameTilt], window_s: f64, file_deg: f64) -> Vec<TiltUsed> {
    let known: Vec<(f64, f64, f64)> = tilts
        .iter()
        .filter_map(|f| {
            let t = f.tilt_deg?;
            t.is_finite()
                .then(|| (f.stamp_ns as f64 * 1e-9, t, f.sigma_deg.unwrap_or(f64::NAN)))
        })
        .collect();
    // Pass 1: the kernel alone; the spread of the frames about it sets how
    // much a frame's own standard error counts (the fits' formal errors
    // leave out what repeats within a frame) and what is an outlier.
    let first: Vec<Option<f64>> = known
        .iter()
        .map(|&(t, _, _)| local_fit(&known, t, window_s, |_| 1.0))
        .collect();
    let mut dev: Vec<f64> = known
        .iter()
        .zip(&first)
        .filter_map(|((_, v, _), s)| s.map(|s| (v - s).abs()))
        .collect();
    dev.sort_by(f64::total_cmp);
    // A robust spread (1.4826 MAD), never below a thousandth of a degree.
    let spread = (1.4826 * dev.get(dev.len() / 2).copied().unwrap_or(0.0)).max(1e-3);
    let weight = |j: usize| {
        let (_, v, sigma) = known[j];
        let sigma2 = if sigma.is_finite() {
            sigma * sigma
        } else {
            0.0
        };
        let base = 1.0 / (sigma2 + spread * spread);
        // Cauchy at three spreads from the first pass's curve.
        let near = first[j].map_or(0.0, |s| (v - s) / (3.0 * spread));
        base / (1.0 + near * near)
    };
    let robust: Vec<f64> = (0..known.len()).map(weight).collect();
    tilts
        .iter()
        .map(|f| {
            let t = f.stamp_ns as f64 * 1e-9;
            match local_fit(&known, t, window_s, |j| robust[j]) {
                Some(v) => TiltUsed {
                    tilt_deg: v,
                    source: TiltSource::Smoothed,
                },
                None => TiltUsed {
                    tilt_deg: file_deg,
                    source: TiltSource::File,
                },
            }
        })
        .collect()
}

/// Weighted local polynomial regression at time `t` over `points` (time s,
/// value, _), degree 2 where enough neighbours carry weight, else 1, else
/// 0; `None` when no point is within reach.
fn local_fit(
    points: &[(f64, f64, f64)],
    t: f64,
    window_s: f64,
    extra: impl Fn(usize) -> f64,
) -> Option<f64> {
    let mut w = Vec::new();
    let (mut sum, mut sum2, mut kernel_sum) = (0.0, 0.0, 0.0);
    for (j, &(tj, _, _)) in points.iter().enumerate() {
        let u = (tj - t) / window_s;
        let k = (-0.5 * u * u).exp();
        if k < NEAR_WEIGHT_MIN {
            continue;
        }
        let wj = k * extra(j);
        if wj.is_nan() || wj <= 0.0 {
            continue;
        }
        kernel_sum += k;
        sum += wj;
        sum2 += wj * wj;
        w.push((j, wj));
    }
    if w.is_empty() || kernel_sum < NEAR_WEIGHT_MIN {
        return None;
    }
    // The points' effective number sets the degree the fit can carry.
    let effective = sum * sum / sum2;
    for degree in (0..=2usize).rev() {
        if effective < degree as f64 + 1.0 && degree > 0 {
            continue;
        }
        let n = degree + 1;
        let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut b = nalgebra::DVector::<f64>::zeros(n);
        for &(j, wj) in &w {
            let (tj, v, _) = points[j];
            // Time in window units keeps the matrix well scaled.
            let u = (tj - t) / window_s;
            let basis = [1.0, u, u * u];
            for r in 0..n {
                b[r] += wj * basis[r] * v;
                for c in 0..n {
                    a[(r, c)] += wj * basis[r] * basis[c];
                }
            }
        }
        if let Some(ch) = a.cholesky() {
            let x = ch.solve(&b);
            if x[0].is_finite() {
                return Some(x[0]);
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(rate_hz: f64, n: usize, f: impl Fn(f64) -> Option<f64>) -> Vec<FrameTilt> {
        (0..n)
            .map(|k| {
                let t = k as f64 / rate_hz;
                FrameTilt {
                    index: k as u64,
                    stamp_ns: (t * 1e9) as u64,
                    tilt_deg: f(t),
                    sigma_deg: Some(0.01),
                    lines: 50,
                }
            })
            .collect()
    }

    #[test]
    fn a_rocking_tilt_is_followed_to_its_peaks() {
        // 1.83 +- 0.5 deg at 1 Hz, frames at 10 Hz: local quadratic
        // regression over 0.1 s keeps the peaks within a few hundredths
        // (its bias at a peak is about A w^4 s^4 / 8 = 0.01 deg).
        let rock = |t: f64| 1.83 + 0.5 * (std::f64::consts::TAU * t).sin();
        let s = series(10.0, 60, |t| Some(rock(t)));
        let used = smooth(&s, 0.1, 1.83);
        for (f, u) in s.iter().zip(&used).skip(3).take(54) {
            let t = f.stamp_ns as f64 * 1e-9;
            assert!(
                (u.tilt_deg - rock(t)).abs() < 0.03,
                "t {t}: {} vs {}",
                u.tilt_deg,
                rock(t)
            );
            assert_eq!(u.source, TiltSource::Smoothed);
        }
    }

    #[test]
    fn a_wrong_frame_is_outvoted_and_a_missing_one_filled_in() {
        let s = series(10.0, 30, |t| {
            if (t - 1.0).abs() < 1e-9 {
                Some(4.0) // a fit gone wrong
            } else if (t - 2.0).abs() < 1e-9 {
                None // too few lines
            } else {
                Some(2.8)
            }
        });
        let used = smooth(&s, 0.15, 1.83);
        for u in &used {
            assert!((u.tilt_deg - 2.8).abs() < 0.05, "{u:?}");
        }
    }

    #[test]
    fn frames_far_from_any_tilt_take_the_files() {
        let mut s = series(10.0, 10, |_| Some(2.5));
        s.push(FrameTilt {
            index: 10,
            stamp_ns: 100_000_000_000,
            tilt_deg: None,
            sigma_deg: None,
            lines: 0,
        });
        let used = smooth(&s, 0.15, 1.83);
        assert_eq!(used[10].source, TiltSource::File);
        assert_eq!(used[10].tilt_deg, 1.83);
        assert_eq!(smooth(&[], 0.15, 1.83), Vec::new());
    }
}
