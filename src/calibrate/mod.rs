//! The camera calibrates itself from the hallway: the mounting's tilt, roll,
//! height and yaw estimated from the model's lines over many frames.
//!
//! Every range modelsight reports rests on the camera's height and tilt. The
//! thesis measured its tilt by hand, saw that it changes as the robot moves,
//! and proposed computing it from each image (chapter VII): where the wall
//! meets the floor, with the range to the wall, fixes the tilt. The model
//! view already predicts those edges in every frame, so a run holds all it
//! takes:
//!
//! - `observe` reads a frame's image lines (as [`crate::pipeline::run_frame`]
//!   does) with the pose the log gives it;
//! - [`calibrate`] fits the chosen mounting parameters jointly over the
//!   frames, each frame's pose correction (the refinement's forward, lateral
//!   and heading) a nuisance parameter of its own, robustly: only image
//!   lines paired with a model line count, each line end with Cauchy's
//!   weight, and frames whose lines sit far worse than the median frame's are
//!   down-weighted and listed. It reports each estimate with its standard
//!   error, the line residual before and after, and the frames that
//!   constrained each parameter most; a parameter the frames cannot pin down
//!   (its standard error from the information matrix beyond
//!   `calibration.sigma_max_*`) keeps the camera file's value and is reported
//!   as not constrained, never guessed;
//! - `track` estimates the tilt frame by frame and smooths it over time, for
//!   robots whose tilt rocks as they drive (`run --track-tilt`);
//! - `camera_file` writes the result into the user's camera file, changing
//!   only the estimated fields.
//!
//! The fit itself is in `solve`. How the lines constrain the mounting:
//! the floor-wall edges converge at the vanishing point, whose row is the
//! tilt; their slopes are the height over each wall's distance, and with
//! both walls (or door frames at known places along one) the height; the
//! verticals' lean and the level edges' slope across the image are the roll.
//! Yaw and the robot's heading turn the view alike: only the logged headings
//! (a prior of `calibration.pose_sigma_deg` per frame) tell them apart, so a
//! yaw estimate is as good as the log's heading is unbiased.

mod camera_file;
mod solve;
pub(crate) mod track;

use image::RgbImage;
use nalgebra::Matrix4;
use rayon::prelude::*;
use serde::Serialize;

use crate::camera::Camera;
use crate::frames::{FramedPose, Pose2};
use crate::pipeline::{Setup, frame_lines, refine_pose};
use crate::thresholds::CalibrationThresholds;
use crate::vision::ImageLine;

pub use camera_file::{COMMENT_MARK, EditError, calibrated_text};
use solve::{Edge, FitSettings, FrameProblem, HEIGHT, ROLL, TILT, YAW};

/// A mounting parameter calibration can estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MountParam {
    /// Downward tilt (`tilt_down_deg`).
    Tilt,
    /// Roll about the forward axis (`roll_deg`).
    Roll,
    /// Height of the optical centre above the floor (`height`).
    Height,
    /// Yaw about the vertical (`yaw_deg`).
    Yaw,
}

impl MountParam {
    /// All of them, in the order reports list them.
    pub(crate) const ALL: [MountParam; 4] = [
        MountParam::Tilt,
        MountParam::Roll,
        MountParam::Height,
        MountParam::Yaw,
    ];

    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            MountParam::Tilt => "tilt",
            MountParam::Roll => "roll",
            MountParam::Height => "height",
            MountParam::Yaw => "yaw",
        }
    }

    /// The camera file's field under `mounting`.
    pub fn field(self) -> &'static str {
        match self {
            MountParam::Tilt => "tilt_down_deg",
            MountParam::Roll => "roll_deg",
            MountParam::Height => "height",
            MountParam::Yaw => "yaw_deg",
        }
    }

    fn index(self) -> usize {
        match self {
            MountParam::Tilt => TILT,
            MountParam::Roll => ROLL,
            MountParam::Height => HEIGHT,
            MountParam::Yaw => YAW,
        }
    }

    /// An angle (reported in degrees), or the height (metres).
    pub fn is_angle(self) -> bool {
        self != MountParam::Height
    }

    /// The unit reports give it in: `deg` or `m`.
    pub(crate) fn unit(self) -> &'static str {
        if self.is_angle() { "deg" } else { "m" }
    }

    /// An SI value (radians or metres) in the report's unit.
    fn shown(self, si: f64) -> f64 {
        if self.is_angle() { si.to_degrees() } else { si }
    }

    /// Its value in `camera`, SI.
    pub(crate) fn of(self, camera: &Camera) -> f64 {
        solve::mount_of(camera)[self.index()]
    }

    /// Parse `tilt,roll,height,yaw` (any of them, any order, no repeats).
    pub fn parse_list(text: &str) -> Result<Vec<MountParam>, String> {
        let mut out = Vec::new();
        for word in text.split(',').map(str::trim) {
            let p = MountParam::ALL
                .into_iter()
                .find(|p| p.name() == word)
                .ok_or_else(|| {
                    format!(
                        "`{word}` is not a mounting parameter: give any of tilt, roll, height, yaw"
                    )
                })?;
            if out.contains(&p) {
                return Err(format!("`{word}` is given twice"));
            }
            out.push(p);
        }
        out.sort();
        Ok(out)
    }
}

/// One frame as calibration reads it: its image lines and the pose the log
/// gives it.
#[derive(Debug, Clone)]
pub struct Observation {
    /// The frame's index in its run.
    pub index: u64,
    /// How reports name it (`file@stamp`, or the image file).
    pub(crate) name: String,
    /// Log time, nanoseconds (0 for a still image).
    pub(crate) stamp_ns: u64,
    /// The pose as logged.
    pub(crate) pose: FramedPose,
    /// Every image line, undistorted.
    pub(crate) lines: Vec<ImageLine>,
}

/// The image lines of `frame` seen from `pose`, as calibration takes them.
pub(crate) fn observe(
    s: &Setup<'_>,
    frame: &RgbImage,
    pose: FramedPose,
    index: u64,
    name: String,
    stamp_ns: u64,
) -> Observation {
    Observation {
        index,
        name,
        stamp_ns,
        pose,
        lines: frame_lines(s, frame).lines,
    }
}

/// Why a calibration could not be made.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum CalibrateError {
    /// No frame was given or could be read.
    #[error("no frame to calibrate from")]
    #[diagnostic(
        code(calibrate::no_frames),
        help("give run manifests, MCAP files or images with poses that hold camera frames")
    )]
    NoFrames,
    /// Too few frames match enough model lines.
    #[error(
        "only {used} of {given} frame(s) match enough model lines to calibrate from (at least {lines_min} image lines each)"
    )]
    #[diagnostic(
        code(calibrate::too_few_frames),
        help(
            "is this the right world, camera and pose frame? `modelsight detect` on one frame shows its model lines over the image"
        )
    )]
    TooFewFrames {
        /// Frames that match enough lines.
        used: usize,
        /// Frames given.
        given: usize,
        /// The image lines a frame needs (`calibration.lines_min`).
        lines_min: u32,
    },
}

/// A frame's part in a parameter's estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameShare {
    pub(crate) index: u64,
    /// The frame's name: its log and log time, or its image file.
    pub name: String,
    /// Share of the parameter's information (its variance's reduction) the
    /// frame gave, 0..1.
    pub share: f64,
}

/// One mounting parameter's estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParameterEstimate {
    /// Which parameter (tilt, roll, yaw, height).
    pub parameter: MountParam,
    /// `deg` or `m`.
    pub(crate) unit: &'static str,
    /// The camera file's value.
    pub file: f64,
    /// The estimate; `None` when the frames do not constrain it (the file's
    /// value stands).
    pub estimate: Option<f64>,
    /// Whether the frames pin it down to within `calibration.sigma_max_*`.
    pub constrained: bool,
    /// Standard error from the information matrix (the residuals' own
    /// noise, each frame's pose eliminated).
    pub standard_error: f64,
    /// Standard error from the frames' scatter (leave-one-frame-out), which
    /// also shows errors that repeat within a frame; `None` with fewer than
    /// three frames.
    pub(crate) scatter_error: Option<f64>,
    /// The frames that constrained it most, most first.
    pub frames: Vec<FrameShare>,
}

impl ParameterEstimate {
    /// The larger of the two standard errors: what to quote.
    pub fn error(&self) -> f64 {
        self.scatter_error
            .map_or(self.standard_error, |s| s.max(self.standard_error))
    }
}

/// Line-end distances from their model lines, pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Residuals {
    /// Image lines paired with a model line.
    pub lines: usize,
    /// Root mean square of the line ends' distances, pixels.
    pub rms_px: f64,
    /// Median of the line ends' distances, pixels.
    pub median_px: f64,
}

impl Residuals {
    fn of(r: &[f64]) -> Residuals {
        let mut abs: Vec<f64> = r.iter().map(|x| x.abs()).collect();
        abs.sort_by(f64::total_cmp);
        let n = abs.len();
        let rms = if n == 0 {
            0.0
        } else {
            (abs.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt()
        };
        Residuals {
            lines: n / 2,
            rms_px: rms,
            median_px: abs.get(n / 2).copied().unwrap_or(0.0),
        }
    }
}

/// A frame the fit left out or down-weighted, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameNote {
    pub(crate) index: u64,
    /// The frame's name: its log and log time, or its image file.
    pub name: String,
    /// Its weight in the fit (0 when left out).
    pub weight: f64,
    /// Why it was left out or down-weighted.
    pub reason: String,
}

/// What calibration found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// Frames given.
    pub frames: usize,
    /// Frames that took part (some perhaps down-weighted).
    pub frames_used: usize,
    /// The parameters asked for, in the order of `MountParam::ALL`.
    pub parameters: Vec<ParameterEstimate>,
    /// The paired lines with the camera file's mounting (each frame's pose
    /// fitted to them) and with the estimate.
    pub residual_before: Residuals,
    /// The paired lines with the estimated mounting (each frame's pose fitted again).
    pub residual_after: Residuals,
    /// The line noise the fit's residuals show, pixels.
    pub(crate) line_noise_px: f64,
    /// Model edges (of a class, one polygon edge) whose lines sit off them
    /// frame after frame, down-weighted.
    pub(crate) edges_down_weighted: usize,
    /// Frames down-weighted as outliers.
    pub outliers: Vec<FrameNote>,
    /// Frames left out (too few lines matched, or no model view).
    pub left_out: Vec<FrameNote>,
    /// The camera with the estimate (the file's values where not constrained).
    #[serde(skip)]
    pub(crate) camera: Camera,
}

impl Calibration {
    /// The estimate of `p`, if it was asked for and constrained.
    pub(crate) fn estimate(&self, p: MountParam) -> Option<&ParameterEstimate> {
        self.parameters
            .iter()
            .find(|e| e.parameter == p && e.constrained)
    }
}

fn settings(t: &CalibrationThresholds, free: [bool; 4]) -> FitSettings {
    FitSettings {
        free,
        gate_start_px: t.gate_start_px,
        gate_end_px: t.gate_end_px,
        rounds: t.rounds,
        iterations: t.iterations,
        angle_sin: t.angle_max_deg.to_radians().sin(),
        robust_px: t.robust_scale_px,
        pose_sigma: [
            t.pose_sigma_m,
            t.pose_sigma_m,
            t.pose_sigma_deg.to_radians(),
        ],
        lines_min: t.lines_min as usize,
        outlier_factor: t.outlier_factor,
        edge_factor: t.edge_factor,
        tilt_search: t.tilt_search_deg.to_radians(),
    }
}

/// How near a ceiling's height an edge must be to lie on it, metres (a
/// tolerance for rounding, not a threshold: ceilings are flat).
const ON_CEILING_M: f64 = 0.005;

/// Whether the point `xy` (vision frame, metres) at height `z` lies on a
/// ceiling: in a free space's ceiling cell, at its height.
fn on_ceiling(scene: &crate::view::scene::Scene, xy: [f64; 2], z: f64) -> bool {
    scene.spaces.iter().any(|space| {
        space.cells.iter().any(|(pts, zc)| {
            (z - zc).abs() <= ON_CEILING_M && crate::world::geometry::contains(pts, xy, 1e-6)
        })
    })
}

/// A model edge's identity across frames: its class's polygon and vertex
/// (every instance of a class alike: a lamp's glare is every lamp's),
/// hashed (SipHash with fixed keys: the same in every run).
fn edge_key(s: &crate::view::LineSource) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::hash::DefaultHasher::new();
    (&*s.class, &*s.polygon, s.vertex, s.kind as u8).hash(&mut h);
    h.finish()
}

/// One frame made ready for the fit: the model view at its pose refined
/// with the camera file's mounting. `Err` says why it cannot take part.
fn prepare(s: &Setup<'_>, o: &Observation) -> Result<FrameProblem, String> {
    let body = o.pose.body_in_world(s.world).map_err(|e| e.to_string())?;
    if !s.world.on_floor(body.x, body.y) {
        return Err("the pose is not on the world's floor".into());
    }
    let (pose, view, refinement) = refine_pose(s, o.pose, &o.lines).map_err(|e| e.to_string())?;
    let at = pose.body_in_world(s.world).map_err(|e| e.to_string())?;
    let (sin, cos) = at.theta.sin_cos();
    let ceiling_edges = s.thresholds.calibration.ceiling_edges;
    let edges = view
        .vertical
        .iter()
        .chain(&view.horizontal)
        .filter(|l| {
            if ceiling_edges || l.vertical {
                return true;
            }
            // The edge's middle in the vision frame.
            let m = (l.p1_robot.coords + l.p2_robot.coords) * 0.5;
            let p = [at.x + cos * m.x - sin * m.y, at.y + sin * m.x + cos * m.y];
            !on_ceiling(s.scene, p, m.z)
        })
        .map(|l| Edge {
            a: l.p1_robot,
            b: l.p2_robot,
            vertical: l.vertical,
            key: edge_key(&l.source),
        })
        .collect();
    // The view is made at the refined pose; the logged pose is where the
    // correction came from, seen from there.
    let off = if refinement.accepted {
        refinement.correction
    } else {
        Pose2::IDENTITY
    };
    let back = off.inverse();
    Ok(FrameProblem {
        lines: o.lines.clone(),
        edges,
        prior: [back.x, back.y, back.theta],
        start: [0.0; 3],
    })
}

/// Estimate the mounting parameters `params` of `s.camera` from `frames`
/// (see the module comment). Deterministic; the frames' work runs on the
/// current rayon pool.
pub fn calibrate(
    s: &Setup<'_>,
    frames: &[Observation],
    params: &[MountParam],
) -> Result<Calibration, CalibrateError> {
    if frames.is_empty() {
        return Err(CalibrateError::NoFrames);
    }
    let t = &s.thresholds.calibration;
    let prepared: Vec<Result<FrameProblem, String>> =
        frames.par_iter().map(|o| prepare(s, o)).collect();
    let mut left_out = Vec::new();
    let mut problems = Vec::new();
    let mut kept: Vec<&Observation> = Vec::new();
    for (o, p) in frames.iter().zip(prepared) {
        match p {
            Ok(p) => {
                problems.push(p);
                kept.push(o);
            }
            Err(reason) => left_out.push(FrameNote {
                index: o.index,
                name: o.name.clone(),
                weight: 0.0,
                reason,
            }),
        }
    }
    let names: Vec<(u64, String)> = kept.iter().map(|o| (o.index, o.name.clone())).collect();
    estimate(
        &problems,
        &names,
        left_out,
        frames.len(),
        s.camera,
        t,
        params,
    )
}

/// The fit of [`calibrate`] over frames made ready (`names` gives each
/// one's index and name; `left_out` those that could not be).
pub(crate) fn estimate(
    problems: &[FrameProblem],
    names: &[(u64, String)],
    mut left_out: Vec<FrameNote>,
    given: usize,
    camera: &Camera,
    t: &CalibrationThresholds,
    params: &[MountParam],
) -> Result<Calibration, CalibrateError> {
    let file = solve::mount_of(camera);
    let mut free = [false; 4];
    for p in params {
        free[p.index()] = true;
    }
    let mut fs = settings(t, free);
    let mut st = solve::fit(problems, camera, file, &fs);
    let used = st.weights.iter().filter(|w| **w > 0.0).count();
    if used == 0 || (used < 2 && params.len() > 1) {
        return Err(CalibrateError::TooFewFrames {
            used,
            given,
            lines_min: t.lines_min,
        });
    }

    // Hold, one at a time, the parameter the frames constrain least, until
    // every one left is constrained; each hold is followed by a refit.
    let sigma_max = |k: usize| {
        if k == HEIGHT {
            t.sigma_max_height_m
        } else {
            t.sigma_max_deg.to_radians()
        }
    };
    let mut held_sigma = [None::<f64>; 4];
    let (info, cov) = loop {
        let info = solve::information(problems, camera, &st, &fs);
        let cov = covariance(&info.total, &fs.free);
        let worst = (0..4)
            .filter(|&k| fs.free[k])
            .map(|k| (k, cov.map_or(f64::INFINITY, |c| c[(k, k)].max(0.0).sqrt())))
            .map(|(k, sd)| (k, sd, sd / sigma_max(k)))
            .max_by(|a, b| a.2.total_cmp(&b.2));
        match worst {
            Some((k, sd, ratio)) if ratio.is_nan() || ratio > 1.0 => {
                held_sigma[k] = Some(sd);
                fs.free[k] = false;
                st.mount[k] = file[k];
                if fs.free.iter().any(|f| *f) {
                    solve::refit(problems, camera, &mut st, &fs);
                }
            }
            _ => break (info, cov),
        }
    };

    let scatter = leave_one_out(&info, &fs.free, &st.weights);
    let mut parameters = Vec::new();
    for &p in params {
        let k = p.index();
        let constrained = fs.free[k];
        let (standard_error, frames_most) = match (constrained, &cov) {
            (true, Some(c)) => (c[(k, k)].max(0.0).sqrt(), top_frames(&info, c, k, names)),
            _ => (held_sigma[k].unwrap_or(f64::INFINITY), Vec::new()),
        };
        parameters.push(ParameterEstimate {
            parameter: p,
            unit: p.unit(),
            file: p.shown(file[k]),
            estimate: constrained.then(|| p.shown(st.mount[k])),
            constrained,
            standard_error: p.shown(standard_error),
            scatter_error: if constrained {
                scatter.map(|s| p.shown(s[k]))
            } else {
                None
            },
            frames: frames_most,
        });
    }

    let before = solve::poses_only(problems, camera, &st, file, &fs);
    let residual_before = Residuals::of(&solve::all_residuals(problems, camera, &before));
    let residual_after = Residuals::of(&solve::all_residuals(problems, camera, &st));
    let scores = solve::frame_scores(problems, camera, &st, &fs);
    let mut outliers = Vec::new();
    for (i, (index, name)) in names.iter().enumerate() {
        let w = st.weights[i];
        let note = |weight: f64, reason: String| FrameNote {
            index: *index,
            name: name.clone(),
            weight,
            reason,
        };
        if w <= 0.0 {
            left_out.push(note(
                0.0,
                format!(
                    "{} image line(s) matched a model line, fewer than calibration.lines_min ({})",
                    st.pairs[i].len(),
                    t.lines_min
                ),
            ));
        } else if w < 1.0 {
            let score = scores[i].unwrap_or(f64::NAN);
            outliers.push(note(
                w,
                format!("its lines sit {score:.2} px from the model's, against the frames' median"),
            ));
        }
    }
    left_out.sort_by_key(|n| n.index);
    Ok(Calibration {
        frames: given,
        frames_used: st.weights.iter().filter(|w| **w > 0.0).count(),
        parameters,
        residual_before,
        residual_after,
        line_noise_px: info.sigma_px,
        edges_down_weighted: st.edge_weights.values().filter(|w| **w < 0.5).count(),
        outliers,
        left_out,
        camera: solve::with_mount(camera, &st.mount),
    })
}

/// The covariance of the free parameters (held ones zero), if their
/// information is invertible.
fn covariance(info: &Matrix4<f64>, free: &[bool; 4]) -> Option<Matrix4<f64>> {
    let idx: Vec<usize> = (0..4).filter(|&k| free[k]).collect();
    let n = idx.len();
    if n == 0 {
        return Some(Matrix4::zeros());
    }
    let sub = nalgebra::DMatrix::from_fn(n, n, |a, b| info[(idx[a], idx[b])]);
    let inv = sub.try_inverse()?;
    let mut out = Matrix4::zeros();
    for a in 0..n {
        for b in 0..n {
            out[(idx[a], idx[b])] = inv[(a, b)];
        }
    }
    (0..n)
        .all(|a| inv[(a, a)].is_finite() && inv[(a, a)] > 0.0)
        .then_some(out)
}

/// How many frames a parameter's report names.
const FRAMES_LISTED: usize = 3;

/// The frames whose information reduced parameter `k`'s variance most:
/// frame i's share is `(C S_i C)_kk / C_kk` (the shares of all frames sum
/// to one, each frame's pose prior included in its own).
fn top_frames(
    info: &solve::Information,
    cov: &Matrix4<f64>,
    k: usize,
    names: &[(u64, String)],
) -> Vec<FrameShare> {
    let ckk = cov[(k, k)];
    if ckk.is_nan() || ckk <= 0.0 {
        return Vec::new();
    }
    let mut shares: Vec<(usize, f64)> = info
        .frames
        .iter()
        .enumerate()
        .map(|(i, si)| (i, (cov * si * cov)[(k, k)] / ckk))
        .filter(|(_, s)| *s > 0.0)
        .collect();
    shares.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    shares
        .into_iter()
        .take(FRAMES_LISTED)
        .map(|(i, share)| FrameShare {
            index: names[i].0,
            name: names[i].1.clone(),
            share,
        })
        .collect()
}

/// Each free parameter's standard error from the frames' scatter: the
/// jackknife over frames, each frame's leave-one-out shift taken one Newton
/// step from the joint solution (`(S - S_i)^-1 g_i`, with `g_i` the frame's
/// reduced gradient there). `None` with fewer than three frames.
fn leave_one_out(info: &solve::Information, free: &[bool; 4], weights: &[f64]) -> Option<[f64; 4]> {
    let used: Vec<usize> = (0..weights.len()).filter(|&i| weights[i] > 0.0).collect();
    let n = used.len();
    if n < 3 {
        return None;
    }
    let idx: Vec<usize> = (0..4).filter(|&k| free[k]).collect();
    let m = idx.len();
    if m == 0 {
        return Some([0.0; 4]);
    }
    let mut shifts = Vec::with_capacity(n);
    for &i in &used {
        let rest = info.total - info.frames[i];
        let sub = nalgebra::DMatrix::from_fn(m, m, |a, b| rest[(idx[a], idx[b])]);
        let g = nalgebra::DVector::from_fn(m, |a, _| info.gradients[i][idx[a]]);
        // A frame without which the rest do not constrain a parameter: the
        // scatter cannot be told.
        let shift = sub.try_inverse()? * g;
        shifts.push(shift);
    }
    let mut out = [0.0; 4];
    for (a, &k) in idx.iter().enumerate() {
        let mean = shifts.iter().map(|s| s[a]).sum::<f64>() / n as f64;
        let ss: f64 = shifts.iter().map(|s| (s[a] - mean).powi(2)).sum();
        out[k] = ((n - 1) as f64 / n as f64 * ss).sqrt();
    }
    Some(out)
}

#[cfg(test)]
mod tests;
