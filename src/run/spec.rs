//! What a run reads and how ([`RunSpec`], its [`Shard`]), what it tells
//! as it goes ([`Progress`]), and what can go wrong ([`Problem`] met on the
//! way, [`RunError`] that stops it): what the run's files share, in a file
//! of its own so that none of them uses the orchestrator (`run/mod.rs`).

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::detect::IsolationMethod;
use crate::frames::PoseFrame;

/// Something wrong with an input that did not stop the run: a file that
/// cannot be read (or stops early), a message that cannot be decoded.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Problem {
    /// The file, as the run was given it.
    pub file: String,
    pub(crate) topic: Option<String>,
    /// Log time of the message, nanoseconds.
    pub(crate) log_time: Option<u64>,
    /// What is wrong, in words.
    pub reason: String,
    /// For a finding about the whole run (such as
    /// [`super::report::UNTRUSTED_POSES`]): its code.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) code: Option<String>,
    /// What to do about it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub help: Option<String>,
}

/// One of `count` deterministic parts of a run: by frame, the frames whose
/// index modulo `count` is `index`; by file, every frame of the logs whose
/// position in the run's file list modulo `count` is `index`
/// ([`super::by_file`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard's number, `0 .. count`.
    pub index: u32,
    /// How many shards the run is split into (at least 1).
    pub count: u32,
    /// What is dealt out: frames (the default) or whole files.
    #[serde(default, skip_serializing_if = "ShardBy::is_frame")]
    pub by: ShardBy,
}

/// How a run is split into shards.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShardBy {
    /// Frame by frame: every shard reads every log.
    #[default]
    Frame,
    /// Whole logs: each shard reads its own.
    File,
}

impl ShardBy {
    fn is_frame(&self) -> bool {
        *self == ShardBy::Frame
    }
}

impl Shard {
    /// Frame `frame_index`, of the log at `file` in the run's list, is this shard's.
    pub(crate) fn takes(&self, frame_index: u64, file: usize) -> bool {
        let n = match self.by {
            ShardBy::Frame => frame_index,
            ShardBy::File => file as u64,
        };
        n % self.count as u64 == self.index as u64
    }
}

/// The default largest gap between a frame and its nearest pose.
pub const DEFAULT_MAX_POSE_GAP_NS: u64 = 100_000_000;

/// What a run reads and how.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// The MCAP files, processed in this order.
    pub mcaps: Vec<PathBuf>,
    /// `None`: found when the files have exactly one topic of the kind.
    pub image_topic: Option<String>,
    /// `None`: found when the files have exactly one topic of the kind.
    pub pose_topic: Option<String>,
    /// The frame the logged poses are in: robot (metres, REP 103) or the world's vision frame.
    pub pose_frame: PoseFrame,
    /// A frame farther than this from every pose is skipped (`pose_gap`), nanoseconds.
    pub max_pose_gap_ns: u64,
    /// Seconds from each file's first image.
    pub window_from_s: Option<f64>,
    /// Seconds from each file's first image; the window's end, open when `None`.
    pub window_to_s: Option<f64>,
    /// Every N-th frame of the window (1: every frame).
    pub stride: u32,
    /// Overrides the thresholds' `avoidance.clearance_m`.
    pub clearance_m: Option<f64>,
    /// Refine each logged pose against the model lines.
    pub refine: bool,
    /// How obstacles are isolated in the image.
    pub method: IsolationMethod,
    /// Which part of the run this process takes; `None`: all of it.
    pub shard: Option<Shard>,
    /// Worker threads; `None` for one per core.
    pub jobs: Option<usize>,
    /// Input files other than the MCAPs, with their roles, for the report's hashes.
    pub inputs: Vec<(String, PathBuf)>,
    /// The mounting's check and per-frame tilts (`run --check-camera`,
    /// `--track-tilt`), from [`super::mounting::first_pass`].
    pub mounting: Option<std::sync::Arc<MountingUse>>,
}

impl RunSpec {
    /// Reading `mcaps` with every default.
    pub fn new(mcaps: Vec<PathBuf>) -> RunSpec {
        RunSpec {
            mcaps,
            image_topic: None,
            pose_topic: None,
            pose_frame: PoseFrame::Robot,
            max_pose_gap_ns: DEFAULT_MAX_POSE_GAP_NS,
            window_from_s: None,
            window_to_s: None,
            stride: 1,
            clearance_m: None,
            refine: true,
            method: IsolationMethod::MultiObject,
            shard: None,
            jobs: None,
            inputs: Vec::new(),
            mounting: None,
        }
    }
}

/// Why a run could not be made at all.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum RunError {
    /// An image or pose topic missing, ambiguous or of a schema modelsight does not read (exit 2).
    #[error("{message}")]
    #[diagnostic(code(run::topic), help("{help}"))]
    Topic {
        /// What is wrong with the topics (the candidates with their schemas).
        message: String,
        /// What to give instead.
        help: String,
    },
    /// An input file cannot be read.
    #[error("cannot read {file}: {source}")]
    #[diagnostic(code(run::input))]
    Input {
        /// The file, as given.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// An output file cannot be written.
    #[error("cannot write {file}: {source}")]
    #[diagnostic(code(run::output))]
    Output {
        /// The file, as given.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The settings do not make a run (the words say which).
    #[error("{0}")]
    #[diagnostic(code(run::settings))]
    Settings(String),
    #[error("no message could be read from the files: {files}")]
    #[diagnostic(
        code(run::unreadable),
        help("are these MCAP files? a damaged file's messages before the damage are still used")
    )]
    /// Not one message could be read from any of the files.
    Unreadable {
        /// The files, comma-separated.
        files: String,
    },
}

/// Told how a run advances (a progress bar, or nothing).
pub trait Progress: Sync {
    /// Scanning is done; `frames` will be processed.
    fn begin(&self, _frames: u64) {}
    /// `frames` more frames are done (processed or skipped).
    fn advance(&self, _frames: u64) {}
    /// The run is over (complete or stopped).
    fn end(&self) {}
}

/// No progress shown.
pub struct Silent;
impl Progress for Silent {}

/// Frames decoded or being processed at once, per worker thread (a
/// bound on memory; enough to keep every worker busy).
pub(super) const IN_FLIGHT_PER_THREAD: usize = 4;

// The camera's mounting as a run uses it (`run --check-camera`,
// `--track-tilt`; made by [`super::mounting::first_pass`]).

/// The code of the check's warning in the report's `problems`.
pub const MOUNTING_DIFFERS: &str = "run::camera_mounting_differs";

/// What the camera check found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraCheck {
    /// Frames estimated from (at most `calibration.check_frames_max`,
    /// spread over the run) and of those, the ones the fit used.
    pub frames: usize,
    /// Of `frames`, the ones the fit used.
    pub frames_used: usize,
    /// The tilt the camera file gives, degrees down.
    pub tilt_file_deg: f64,
    /// The roll the camera file gives, degrees (REP 103: positive lifts the left side).
    pub roll_file_deg: f64,
    /// The run's estimates with their standard errors; `None` when the
    /// frames do not constrain them (or no estimate could be made: `error`).
    pub tilt_deg: Option<f64>,
    /// The tilt estimate's standard error, degrees.
    pub tilt_error_deg: Option<f64>,
    /// The run's roll estimate, degrees; `None` when the frames do not constrain it.
    pub roll_deg: Option<f64>,
    /// The roll estimate's standard error, degrees.
    pub roll_error_deg: Option<f64>,
    /// The thresholds compared against.
    pub(crate) check_tilt_deg: f64,
    pub(crate) check_roll_deg: f64,
    /// Whether the run's tilt or roll differs by more than its threshold.
    pub(crate) differs: bool,
    /// Why no estimate could be made.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// What the tilt track did, over the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TiltTrack {
    /// The smoothing window (`calibration.track_window_s`).
    pub(crate) window_s: f64,
    /// The tilt the camera file gives, degrees down.
    pub tilt_file_deg: f64,
    /// Frames whose own lines gave a tilt; frames ranged with a smoothed
    /// tilt; frames ranged with the file's (no frame near enough gave one).
    pub frames_with_own_tilt: usize,
    /// Frames ranged with a smoothed tilt (their neighbours' within the window).
    pub frames_smoothed: usize,
    /// Frames ranged with the file's tilt (no frame near enough gave one).
    pub frames_file: usize,
    /// The smallest and largest tilt used, degrees.
    pub tilt_min_deg: Option<f64>,
    /// The largest tilt used, degrees.
    pub tilt_max_deg: Option<f64>,
}

/// What a run uses of the mounting, made by [`super::mounting::first_pass`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MountingUse {
    /// The camera check (`run --check-camera`), if asked for.
    pub check: Option<CameraCheck>,
    /// The per-frame tilt track (`run --track-tilt`), if asked for.
    pub track: Option<TiltTrack>,
    /// The tilt each frame is ranged with (by frame index), radians.
    pub(crate) tilts: BTreeMap<u64, f64>,
}

/// How the report's settings record it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MountingSettings {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) check: Option<CameraCheck>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) track: Option<TiltTrack>,
}

impl MountingUse {
    /// The part the report's settings hold.
    pub(crate) fn settings(&self) -> MountingSettings {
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
