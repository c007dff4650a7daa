//! What a run uses of the camera's mounting beyond the camera file
//! (`run --check-camera`, `run --track-tilt`): a first pass over the run's
//! frames ([`super::collect`]) that estimates the tilt and roll over the
//! run, or the tilt frame by frame, before the frames are processed.
//!
//! The check warns (among the report's `problems`, so on the page too) when
//! the run's tilt or roll differs from the camera file's by more than
//! `calibration.check_tilt_deg` / `check_roll_deg`; it changes nothing.
//! The track ranges every frame with its own tilt, smoothed over time
//! (`crate::calibrate::track`). The report's settings record both, and
//! each frame's record the tilt it was ranged with.

use std::sync::atomic::AtomicBool;

use crate::calibrate::track::{FrameTilt, TiltSource, frame_tilt, smooth};
use crate::calibrate::{MountParam, Observation, calibrate};
use crate::pipeline::LoadedScene;

use super::collect;
use super::spec::{Progress, RunError, RunSpec};

pub use super::spec::{CameraCheck, MOUNTING_DIFFERS, MountingSettings, MountingUse, TiltTrack};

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
    let frames = super::logs::open_topics(spec)?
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
