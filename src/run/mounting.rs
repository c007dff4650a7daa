//! What a run uses of the camera's mounting beyond the camera file
//! (`run --check-camera`, `run --track-tilt`): a first pass over the run's
//! frames ([`super::collect`]) that estimates the tilt and roll over the
//! run, or the tilt frame by frame, before the frames are processed.
//!
//! The check warns (among the report's `problems`, so on the page too) when
//! the run's tilt or roll differs from the camera file's by more than
//! `calibration.check_tilt_deg` / `check_roll_deg`; it changes nothing.
//! The track ranges every frame with its own tilt, smoothed over time
//! ([`crate::calibrate::track`]). The report's settings record both, and
//! each frame's record the tilt it was ranged with.

use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use crate::calibrate::track::{FrameTilt, TiltSource, frame_tilt, smooth};
use crate::calibrate::{MountParam, Observation, calibrate};
use crate::pipeline::LoadedScene;

use super::{Problem, Progress, RunError, RunSpec, collect};

/// The code of the check's warning in the report's `problems`.
pub const MOUNTING_DIFFERS: &str = "run::camera_mounting_differs";

/// What the camera check found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraCheck {
    /// Frames estimated from (at most `calibration.check_frames_max`,
    /// spread over the run) and of those, the ones the fit used.
    pub frames: usize,
    pub frames_used: usize,
    pub tilt_file_deg: f64,
    pub roll_file_deg: f64,
    /// The run's estimates with their standard errors; `None` when the
    /// frames do not constrain them (or no estimate could be made: `error`).
    pub tilt_deg: Option<f64>,
    pub tilt_error_deg: Option<f64>,
    pub roll_deg: Option<f64>,
    pub roll_error_deg: Option<f64>,
    /// The thresholds compared against.
    pub check_tilt_deg: f64,
    pub check_roll_deg: f64,
    /// Whether the run's tilt or roll differs by more than its threshold.
    pub differs: bool,
    /// Why no estimate could be made.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// What the tilt track did, over the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TiltTrack {
    /// The smoothing window (`calibration.track_window_s`).
    pub window_s: f64,
    pub tilt_file_deg: f64,
    /// Frames whose own lines gave a tilt; frames ranged with a smoothed
    /// tilt; frames ranged with the file's (no frame near enough gave one).
    pub frames_with_own_tilt: usize,
    pub frames_smoothed: usize,
    pub frames_file: usize,
    /// The smallest and largest tilt used, degrees.
    pub tilt_min_deg: Option<f64>,
    pub tilt_max_deg: Option<f64>,
}

/// What a run uses of the mounting, made by [`first_pass`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MountingUse {
    pub check: Option<CameraCheck>,
    pub track: Option<TiltTrack>,
    /// The tilt each frame is ranged with (by frame index), radians.
    pub tilts: BTreeMap<u64, f64>,
}

/// How the report's settings record it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MountingSettings {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check: Option<CameraCheck>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<TiltTrack>,
}

impl MountingUse {
    /// The part the report's settings hold.
    pub fn settings(&self) -> MountingSettings {
        MountingSettings {
            check: self.check.clone(),
            track: self.track.clone(),
        }
    }

    /// The check's warning (for the report's `problems`), naming `camera_file`.
    pub fn warning(&self, camera_file: &str) -> Option<Problem> {
        let c = self.check.as_ref().filter(|c| c.differs)?;
        let part = |name: &str, est: Option<f64>, err: Option<f64>, file: f64, limit: f64| {
            est.filter(|v| (v - file).abs() > limit).map(|v| {
                format!(
                    "{name} {v:.2} +- {:.2} deg where the file says {file:.2} (more than {limit} deg apart)",
                    err.unwrap_or(f64::NAN)
                )
            })
        };
        let parts: Vec<String> = [
            part(
                "tilt",
                c.tilt_deg,
                c.tilt_error_deg,
                c.tilt_file_deg,
                c.check_tilt_deg,
            ),
            part(
                "roll",
                c.roll_deg,
                c.roll_error_deg,
                c.roll_file_deg,
                c.check_roll_deg,
            ),
        ]
        .into_iter()
        .flatten()
        .collect();
        Some(Problem {
            file: camera_file.to_string(),
            topic: None,
            log_time: None,
            reason: format!(
                "the camera is mounted other than its file says: the run's frames give {}; its ranges are off by as much",
                parts.join(", ")
            ),
            code: Some(MOUNTING_DIFFERS.into()),
            help: Some(
                "calibrate the camera file from this run: modelsight camera calibrate (the run's inputs) -o CAMERA.ron (docs/calibration.md); or run with --track-tilt".into(),
            ),
        })
    }
}

/// Read every frame of `spec` once before the run: for `check`, the tilt
/// and roll over at most `calibration.check_frames_max` frames spread over
/// the run; for `track`, every frame's own tilt, smoothed.
pub fn first_pass(
    spec: &RunSpec,
    scene: &LoadedScene,
    progress: &dyn Progress,
    stop: &AtomicBool,
    check: bool,
    track: bool,
) -> Result<MountingUse, RunError> {
    let t = &scene.thresholds.calibration;
    let frames = super::open_topics(spec)?
        .2
        .div_ceil(spec.stride.max(1) as u64);
    // Every k-th frame for the check, so that at most check_frames_max are kept.
    let every = frames.div_ceil(t.check_frames_max.max(1) as u64).max(1);
    let per_frame = |s: &crate::pipeline::Setup<'_>,
                     o: Observation|
     -> Option<(Option<FrameTilt>, Option<Observation>)> {
        let tilt = track.then(|| frame_tilt(s, &o));
        let kept = (check && o.index.is_multiple_of(every)).then_some(o);
        Some((tilt, kept))
    };
    let read = collect::collect(spec, scene, progress, stop, &per_frame)?;
    let (tilts, observations): (Vec<_>, Vec<_>) = read.frames.into_iter().unzip();
    let observations: Vec<Observation> = observations.into_iter().flatten().collect();
    let tilts: Vec<FrameTilt> = tilts.into_iter().flatten().collect();
    let file_tilt = scene.camera.tilt_down.to_degrees();
    let mut out = MountingUse::default();
    if check {
        out.check = Some(check_of(scene, &observations));
    }
    if track {
        let used = smooth(&tilts, t.track_window_s, file_tilt);
        let count = |src: TiltSource| used.iter().filter(|u| u.source == src).count();
        let fold = |f: fn(f64, f64) -> f64| used.iter().map(|u| u.tilt_deg).reduce(f);
        out.track = Some(TiltTrack {
            window_s: t.track_window_s,
            tilt_file_deg: file_tilt,
            frames_with_own_tilt: tilts.iter().filter(|f| f.tilt_deg.is_some()).count(),
            frames_smoothed: count(TiltSource::Smoothed),
            frames_file: count(TiltSource::File),
            tilt_min_deg: fold(f64::min),
            tilt_max_deg: fold(f64::max),
        });
        out.tilts = tilts
            .iter()
            .zip(&used)
            .map(|(f, u)| (f.index, u.tilt_deg.to_radians()))
            .collect();
    }
    Ok(out)
}

/// The tilt and roll over `frames`, against the camera file's.
fn check_of(scene: &LoadedScene, frames: &[Observation]) -> CameraCheck {
    let t = &scene.thresholds.calibration;
    let built = scene.scene();
    let s = collect::setup(scene, &built);
    let mut c = CameraCheck {
        frames: frames.len(),
        frames_used: 0,
        tilt_file_deg: scene.camera.tilt_down.to_degrees(),
        roll_file_deg: scene.camera.roll.to_degrees(),
        tilt_deg: None,
        tilt_error_deg: None,
        roll_deg: None,
        roll_error_deg: None,
        check_tilt_deg: t.check_tilt_deg,
        check_roll_deg: t.check_roll_deg,
        differs: false,
        error: None,
    };
    match calibrate(&s, frames, &[MountParam::Tilt, MountParam::Roll]) {
        Ok(cal) => {
            c.frames_used = cal.frames_used;
            let est = |p| cal.estimate(p).and_then(|e| Some((e.estimate?, e.error())));
            if let Some((v, e)) = est(MountParam::Tilt) {
                (c.tilt_deg, c.tilt_error_deg) = (Some(v), Some(e));
            }
            if let Some((v, e)) = est(MountParam::Roll) {
                (c.roll_deg, c.roll_error_deg) = (Some(v), Some(e));
            }
            c.differs = c
                .tilt_deg
                .is_some_and(|v| (v - c.tilt_file_deg).abs() > c.check_tilt_deg)
                || c.roll_deg
                    .is_some_and(|v| (v - c.roll_file_deg).abs() > c.check_roll_deg);
        }
        Err(e) => c.error = Some(e.to_string()),
    }
    c
}
