//! Recorded runs: the pipeline over MCAP logs, frame by frame in log order,
//! into a reproducible report.
//!
//! A run reads each file twice, streaming. The first pass ([`scan`]) finds
//! the channels, every pose and the ground truth, and hashes the file; the
//! second reads the images of the chosen topic, gives each the pose at its
//! log time ([`sync`]), runs [`crate::pipeline::run_frame`] on batches of
//! frames in parallel, and writes each frame's record in log order
//! ([`report`]), scored against the truth when the log carries some
//! ([`score`]). Memory holds one batch of images, whatever the log's length.
//!
//! The report is the same bytes for the same inputs whatever the number of
//! threads, and a run split into shards ([`Shard`]) merges ([`merge`]) into
//! the report of the whole.

pub mod manifest;
pub mod merge;
pub mod report;
pub mod scan;
pub mod score;
pub mod sync;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::detect::IsolationMethod;
use crate::frames::{FramedPose, Pose2, PoseFrame};
use crate::output::AtomicFile;
use crate::pipeline::{LoadedScene, PipelineError, StageTimings, run_frame};
use crate::record::{self, Decoded, GroundTruth, McapMessages, MessageKind, RawMessage};

pub use manifest::RunManifest;
pub use report::{FrameRecord, ReportHeader, Totals};
pub use scan::FileScan;
pub use score::RunScore;
pub use sync::PoseTrack;

/// Something wrong with an input that did not stop the run: a file that
/// cannot be read (or stops early), a message that cannot be decoded.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Problem {
    pub file: String,
    pub topic: Option<String>,
    /// Log time of the message, nanoseconds.
    pub log_time: Option<u64>,
    pub reason: String,
}

/// One of `count` deterministic parts of a run: the frames whose index
/// modulo `count` is `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    pub fn takes(&self, frame_index: u64) -> bool {
        frame_index % self.count as u64 == self.index as u64
    }
}

/// The default largest gap between a frame and its nearest pose.
pub const DEFAULT_MAX_POSE_GAP_NS: u64 = 100_000_000;

/// What a run reads and how.
#[derive(Debug, Clone)]
pub struct RunSpec {
    pub mcaps: Vec<PathBuf>,
    /// `None`: found when the files have exactly one topic of the kind.
    pub image_topic: Option<String>,
    pub pose_topic: Option<String>,
    /// The frame the logged poses are in: robot (metres, REP 103) or the world's vision frame.
    pub pose_frame: PoseFrame,
    pub max_pose_gap_ns: u64,
    /// Seconds from each file's first image.
    pub window_from_s: Option<f64>,
    pub window_to_s: Option<f64>,
    pub stride: u32,
    /// Overrides the thresholds' `avoidance.clearance_m`.
    pub clearance_m: Option<f64>,
    pub refine: bool,
    pub method: IsolationMethod,
    pub shard: Option<Shard>,
    /// Worker threads; `None` for one per core.
    pub jobs: Option<usize>,
    /// Input files other than the MCAPs, with their roles, for the report's hashes.
    pub inputs: Vec<(String, PathBuf)>,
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
        }
    }
}

/// Why a run could not be made at all.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum RunError {
    #[error("{message}")]
    #[diagnostic(code(run::topic), help("{help}"))]
    Topic { message: String, help: String },
    #[error("cannot read {file}: {source}")]
    #[diagnostic(code(run::input))]
    Input {
        file: String,
        source: std::io::Error,
    },
    #[error("cannot write {file}: {source}")]
    #[diagnostic(code(run::output))]
    Output {
        file: String,
        source: std::io::Error,
    },
    #[error("{0}")]
    #[diagnostic(code(run::settings))]
    Settings(String),
    #[error("no message could be read from the files: {files}")]
    #[diagnostic(
        code(run::unreadable),
        help("are these MCAP files? a damaged file's messages before the damage are still used")
    )]
    Unreadable { files: String },
}

/// Told how a run advances (a progress bar, or nothing).
pub trait Progress: Sync {
    /// Scanning is done; `frames` will be processed.
    fn begin(&self, _frames: u64) {}
    fn advance(&self, _frames: u64) {}
    fn end(&self) {}
}

/// No progress shown.
pub struct Silent;
impl Progress for Silent {}

/// What a finished (or interrupted) run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    pub totals: Totals,
    pub score: Option<RunScore>,
    pub problems: usize,
    /// False when interrupted.
    pub complete: bool,
    pub report: PathBuf,
}

impl RunSummary {
    /// Everything ran: every file read whole, every frame processed.
    pub fn clean(&self) -> bool {
        self.complete && self.problems == 0 && self.totals.skipped == 0
    }
}

/// Frames read ahead of the workers, per worker thread.
const BATCH_PER_THREAD: usize = 8;

/// One frame, read and waiting for a worker.
struct Job {
    index: u64,
    file: usize,
    message: RawMessage,
}

/// Run `spec` over `scene`, writing `dir/report.json` and `dir/timings.json`.
/// `stop` is checked between batches: once set, the frames done are
/// reported and the report says `complete: false`.
pub fn execute(
    spec: &RunSpec,
    scene: &LoadedScene,
    dir: &Path,
    progress: &dyn Progress,
    stop: &AtomicBool,
) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    if spec.stride == 0 {
        return Err(RunError::Settings("the stride must be at least 1".into()));
    }
    if let Some(s) = spec.shard
        && (s.count == 0 || s.index >= s.count)
    {
        return Err(RunError::Settings(format!(
            "shard {}/{} does not exist: shards are numbered 0 to N-1",
            s.index, s.count
        )));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(spec.jobs.unwrap_or(0))
        .build()
        .map_err(|e| RunError::Settings(format!("cannot start worker threads: {e}")))?;

    // Pass 1.
    let mut problems = Vec::new();
    let mut scans: Vec<Option<FileScan>> = Vec::new();
    for f in &spec.mcaps {
        match scan::scan(f, record::ground_truth::TOPIC) {
            Ok(s) => {
                problems.extend(s.problems.iter().cloned());
                scans.push(Some(s));
            }
            Err(e) => {
                problems.push(Problem {
                    file: f.display().to_string(),
                    topic: None,
                    log_time: None,
                    reason: format!("cannot read the file: {e}"),
                });
                scans.push(None);
            }
        }
    }
    let read: Vec<&FileScan> = scans.iter().flatten().collect();
    if read.iter().all(|s| s.channels.is_empty()) {
        // Nothing to choose topics from: say why, file by file.
        return Err(RunError::Unreadable {
            files: problems
                .iter()
                .map(|p| format!("{}: {}", p.file, p.reason))
                .collect::<Vec<_>>()
                .join("; "),
        });
    }
    let image_topic = choose_topic(&read, MessageKind::Image, spec.image_topic.as_deref())?;
    let pose_topic = choose_topic(&read, MessageKind::Pose, spec.pose_topic.as_deref())?;
    for s in &read {
        for (topic, what) in [(&image_topic, "image"), (&pose_topic, "pose")] {
            if !s.channels.contains_key(topic) {
                problems.push(Problem {
                    file: s.file.display().to_string(),
                    topic: Some(topic.clone()),
                    log_time: None,
                    reason: format!("the file has no {what} topic `{topic}`"),
                });
            }
        }
    }
    // Problems with other topics' messages are not this run's.
    problems.retain(|p| {
        p.topic.as_ref().is_none_or(|t| {
            *t == image_topic || *t == pose_topic || t == record::ground_truth::TOPIC
        })
    });
    let logged: Vec<(u64, Pose2)> = read
        .iter()
        .filter_map(|s| s.poses.get(&pose_topic))
        .flatten()
        .copied()
        .collect();
    let (track, notes) = PoseTrack::from_logged(logged);
    for (n, what) in [
        (
            notes.out_of_order,
            "pose(s) logged out of time order (sorted by log time)",
        ),
        (
            notes.duplicates,
            "pose(s) at a log time another pose has (the first logged is kept)",
        ),
    ] {
        if n > 0 {
            problems.push(Problem {
                file: spec
                    .mcaps
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                topic: Some(pose_topic.clone()),
                log_time: None,
                reason: format!("{n} {what}"),
            });
        }
    }
    let truth: BTreeMap<u64, GroundTruth> = read
        .iter()
        .flat_map(|s| s.truth.iter().map(|(k, v)| (*k, v.clone())))
        .collect();
    let selected = select_frames(&scans, &image_topic, spec);
    let mine = |index: u64| spec.shard.is_none_or(|s| s.takes(index));
    let todo = selected
        .iter()
        .flatten()
        .flat_map(|m| m.values())
        .filter(|i| mine(**i))
        .count() as u64;

    // The header.
    let mut inputs = Vec::new();
    for (role, path) in &spec.inputs {
        let shown = path.display().to_string();
        let sha = scan::sha256_file(path).map_err(|source| RunError::Input {
            file: shown.clone(),
            source,
        })?;
        let bytes = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        inputs.push(report::InputFile {
            role: role.clone(),
            file: shown,
            sha256: sha,
            bytes,
        });
    }
    for s in &read {
        inputs.push(report::InputFile {
            role: "mcap".into(),
            file: s.file.display().to_string(),
            sha256: s.sha256.clone(),
            bytes: s.bytes,
        });
    }
    let mut thresholds = scene.thresholds.clone();
    if let Some(c) = spec.clearance_m {
        thresholds.avoidance.clearance_m = c;
    }
    let header = ReportHeader {
        tool: format!("modelsight {}", env!("CARGO_PKG_VERSION")),
        shard: spec.shard,
        inputs,
        settings: report::Settings {
            image_topic: image_topic.clone(),
            pose_topic: pose_topic.clone(),
            pose_frame: match spec.pose_frame {
                PoseFrame::Robot => "robot",
                PoseFrame::Vision => "vision",
            }
            .into(),
            max_pose_gap_ms: spec.max_pose_gap_ns as f64 / 1e6,
            window_from_s: spec.window_from_s,
            window_to_s: spec.window_to_s,
            stride: spec.stride,
            clearance_m: thresholds.avoidance.clearance_m,
            refine: spec.refine,
            method: match spec.method {
                IsolationMethod::MultiObject => "multi_object",
                IsolationMethod::SingleObject => "single_object",
            }
            .into(),
            truth_topic: record::ground_truth::TOPIC.into(),
        },
    };

    std::fs::create_dir_all(dir).map_err(|source| RunError::Output {
        file: dir.display().to_string(),
        source,
    })?;
    let report_path = dir.join("report.json");
    let out_err = |source| RunError::Output {
        file: report_path.display().to_string(),
        source,
    };
    let file = AtomicFile::create(&report_path).map_err(out_err)?;
    let mut writer = report::ReportWriter::start(file, &header).map_err(out_err)?;

    // Pass 2.
    let built = scene.scene();
    let setup = crate::pipeline::Setup {
        world: &scene.world,
        scene: &built,
        camera: &scene.camera,
        thresholds: &thresholds,
        method: spec.method,
        refine: spec.refine,
    };
    let ctx = FrameContext {
        setup: &setup,
        track: &track,
        truth: &truth,
        spec,
        image_topic: &image_topic,
    };
    progress.begin(todo);
    let threads = pool.current_num_threads();
    let batch = threads * BATCH_PER_THREAD;
    let mut timings = TimingSum::default();
    let mut late_problems = Vec::new();
    let mut write_error = None;
    std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Job>(batch);
        let reader = scope.spawn(|| {
            let mut problems = Vec::new();
            'files: for (k, path) in spec.mcaps.iter().enumerate() {
                let (Some(scan), Some(chosen)) = (&scans[k], &selected[k]) else {
                    continue;
                };
                if chosen.is_empty() {
                    continue;
                }
                let Ok(messages) = McapMessages::open(path) else {
                    problems.push(Problem {
                        file: path.display().to_string(),
                        topic: None,
                        log_time: None,
                        reason: "the file could not be opened a second time".into(),
                    });
                    continue;
                };
                let mut ordinal = 0u64;
                for m in messages {
                    if stop.load(Ordering::Relaxed) {
                        break 'files;
                    }
                    let m = match m {
                        Ok(m) => m,
                        Err(e) => {
                            // Reported already when the first pass stopped here too.
                            if scan.complete {
                                problems.push(Problem {
                                    file: path.display().to_string(),
                                    topic: None,
                                    log_time: None,
                                    reason: scan::reason_of(&e),
                                });
                            }
                            break;
                        }
                    };
                    if m.topic != image_topic {
                        continue;
                    }
                    let this = ordinal;
                    ordinal += 1;
                    if let Some(&index) = chosen.get(&this)
                        && mine(index)
                        && tx
                            .send(Job {
                                index,
                                file: k,
                                message: m,
                            })
                            .is_err()
                    {
                        break 'files;
                    }
                }
            }
            drop(tx);
            problems
        });
        let mut pending: Vec<Job> = Vec::with_capacity(batch);
        let mut flush = |pending: &mut Vec<Job>, timings: &mut TimingSum| -> std::io::Result<()> {
            let done: Vec<(FrameRecord, Option<FrameTimings>)> =
                pool.install(|| pending.par_drain(..).map(|j| ctx.process(j)).collect());
            for (r, t) in &done {
                writer.frame(r)?;
                if let Some(t) = t {
                    timings.add(t);
                }
            }
            progress.advance(done.len() as u64);
            Ok(())
        };
        for job in rx.iter() {
            pending.push(job);
            if pending.len() == batch {
                if let Err(e) = flush(&mut pending, &mut timings) {
                    write_error = Some(e);
                    break;
                }
                if stop.load(Ordering::Relaxed) {
                    break;
                }
            }
        }
        if write_error.is_none()
            && !stop.load(Ordering::Relaxed)
            && let Err(e) = flush(&mut pending, &mut timings)
        {
            write_error = Some(e);
        }
        // Unblock the reader if it is waiting to send.
        drop(rx);
        late_problems = reader.join().unwrap_or_default();
    });
    progress.end();
    if let Some(e) = write_error {
        return Err(out_err(e));
    }
    problems.extend(late_problems);
    let complete = !stop.load(Ordering::Relaxed);
    let (file, totals, score) = writer.finish(&problems, complete).map_err(out_err)?;
    file.commit().map_err(out_err)?;
    let wall_s = started.elapsed().as_secs_f64();
    let timings_path = dir.join("timings.json");
    let t = timings.finish(threads, wall_s);
    let text = serde_json::to_string_pretty(&t).map_err(|e| RunError::Output {
        file: timings_path.display().to_string(),
        source: std::io::Error::other(e),
    })?;
    crate::output::write_atomic(&timings_path, format!("{text}\n").as_bytes()).map_err(
        |source| RunError::Output {
            file: timings_path.display().to_string(),
            source,
        },
    )?;
    Ok(RunSummary {
        score,
        totals,
        problems: problems.len(),
        complete,
        report: report_path,
    })
}

/// For each file, the frames to process: image ordinal on the topic (in
/// file order) to run-wide frame index. `None` for a file not read.
fn select_frames(
    scans: &[Option<FileScan>],
    topic: &str,
    spec: &RunSpec,
) -> Vec<Option<BTreeMap<u64, u64>>> {
    let mut next = 0u64;
    scans
        .iter()
        .map(|s| {
            let s = s.as_ref()?;
            let times = s.image_times.get(topic).map(Vec::as_slice).unwrap_or(&[]);
            let t0 = times.iter().copied().min().unwrap_or(0);
            let from = spec.window_from_s.map(|x| t0 as f64 + x * 1e9);
            let to = spec.window_to_s.map(|x| t0 as f64 + x * 1e9);
            let mut chosen = BTreeMap::new();
            let mut in_window = 0u64;
            for (ordinal, &t) in times.iter().enumerate() {
                let t = t as f64;
                if from.is_some_and(|f| t < f) || to.is_some_and(|e| t > e) {
                    continue;
                }
                if in_window % spec.stride as u64 == 0 {
                    chosen.insert(ordinal as u64, next);
                    next += 1;
                }
                in_window += 1;
            }
            Some(chosen)
        })
        .collect()
}

/// The topic of `kind` to use: the one named (which must exist and be
/// decodable), or the only one there is.
pub(crate) fn choose_topic(
    scans: &[&FileScan],
    kind: MessageKind,
    named: Option<&str>,
) -> Result<String, RunError> {
    let what = match kind {
        MessageKind::Image => "image",
        MessageKind::Pose => "pose",
    };
    let flag = format!("--{what}-topic");
    // Every topic of every file, with its schema (the first file's, where files differ).
    let mut all: BTreeMap<&str, &scan::ChannelInfo> = BTreeMap::new();
    for s in scans {
        for (t, c) in &s.channels {
            all.entry(t.as_str()).or_insert(c);
        }
    }
    let candidates: Vec<(&str, &scan::ChannelInfo)> = all
        .iter()
        .filter(|(_, c)| c.kind == Some(kind))
        .map(|(t, c)| (*t, *c))
        .collect();
    let list = |v: &[(&str, &scan::ChannelInfo)]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.iter()
                .map(|(t, c)| format!("`{t}` ({}, {} messages)", c.schema_name, c.messages))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    let supported = match kind {
        MessageKind::Image => {
            "sensor_msgs/msg/Image, sensor_msgs/msg/CompressedImage, foxglove.RawImage, foxglove.CompressedImage"
        }
        MessageKind::Pose => {
            "geometry_msgs/msg/PoseStamped, geometry_msgs/msg/PoseWithCovarianceStamped, nav_msgs/msg/Odometry, foxglove.PoseInFrame"
        }
    };
    match named {
        Some(name) => match all.get(name) {
            Some(c) if c.kind == Some(kind) => Ok(name.to_string()),
            Some(c) => Err(RunError::Topic {
                message: format!(
                    "the {what} topic `{name}` has schema `{}` ({} / {}), which modelsight does not read as {what}s",
                    c.schema_name, c.schema_encoding, c.message_encoding
                ),
                help: format!(
                    "{what} schemas read: {supported}; {what} topics in the files: {}",
                    list(&candidates)
                ),
            }),
            None => Err(RunError::Topic {
                message: format!("no file has the {what} topic `{name}`"),
                help: format!("{what} topics in the files: {}", list(&candidates)),
            }),
        },
        None => match candidates.as_slice() {
            [(t, _)] => Ok(t.to_string()),
            [] => Err(RunError::Topic {
                message: format!("the files have no {what} topic modelsight reads"),
                help: format!(
                    "{what} schemas read: {supported}; topics in the files: {}",
                    list(&all.iter().map(|(t, c)| (*t, *c)).collect::<Vec<_>>())
                ),
            }),
            many => Err(RunError::Topic {
                message: format!(
                    "the files have {} {what} topics; choose one with {flag}",
                    many.len()
                ),
                help: format!("{what} topics: {}", list(many)),
            }),
        },
    }
}

/// What every frame of a run shares.
struct FrameContext<'a> {
    setup: &'a crate::pipeline::Setup<'a>,
    track: &'a PoseTrack,
    truth: &'a BTreeMap<u64, GroundTruth>,
    spec: &'a RunSpec,
    image_topic: &'a str,
}

/// One frame's wall-clock times, milliseconds.
struct FrameTimings {
    decode_ms: f64,
    stages: StageTimings,
}

impl FrameContext<'_> {
    fn process(&self, job: Job) -> (FrameRecord, Option<FrameTimings>) {
        let file = self.spec.mcaps[job.file].display().to_string();
        let stamp = job.message.log_time;
        let truth = self.truth.get(&stamp);
        let skipped = |code: &str, reason: String| {
            (
                FrameRecord {
                    index: job.index,
                    file: file.clone(),
                    topic: self.image_topic.to_string(),
                    stamp_ns: stamp,
                    outcome: report::FrameOutcome::Skipped {
                        skipped: report::Skip {
                            code: code.into(),
                            reason,
                        },
                    },
                    truth: truth.map(|g| score::FrameScore::skipped(&g.boxes)),
                },
                None,
            )
        };
        let gap = self.spec.max_pose_gap_ns;
        let logged = match self.track.at(stamp, gap) {
            Ok(p) => p,
            Err(e @ sync::NoPose::Empty) => return skipped("no_pose", e.describe(gap)),
            Err(e) => return skipped("pose_gap", e.describe(gap)),
        };
        let pose = match self.spec.pose_frame {
            PoseFrame::Robot => FramedPose::robot(logged.x, logged.y, logged.theta_deg()),
            PoseFrame::Vision => FramedPose::vision(logged.x, logged.y, logged.theta_deg()),
        };
        let cam = self.setup.camera;
        let t0 = Instant::now();
        let frame = match record::decode_message(&job.message, Some((cam.width, cam.height))) {
            Ok(Decoded::Frame(f)) => f,
            Ok(Decoded::Pose(_)) => {
                return skipped("image", "the message is a pose, not an image".into());
            }
            Err(reason) => return skipped("image", reason),
        };
        let decode_ms = t0.elapsed().as_secs_f64() * 1e3;
        drop(job.message);
        let name = format!("{file}@{stamp}");
        let (r, stages) = match run_frame(self.setup, pose, &frame, &name) {
            Ok(x) => x,
            Err(e @ PipelineError::OffTheFloor { .. }) => {
                return skipped("off_floor", e.to_string());
            }
            Err(e) => return skipped("pipeline", e.to_string()),
        };
        let world = self.setup.world;
        let (vision, robot_pose) = match pose.body_in_world(world) {
            Ok(body) => (
                FramedPose::from_body(&world.frame, body, PoseFrame::Vision),
                world.frame.vision_local_to_robot(body).into(),
            ),
            Err(e) => return skipped("pipeline", e.to_string()),
        };
        let d = r.detections;
        let score = truth.map(|g| {
            let found: Vec<_> = d.obstacles.iter().map(score::measures).collect();
            score::FrameScore::of(&g.boxes, &found)
        });
        (
            FrameRecord {
                index: job.index,
                file,
                topic: self.image_topic.to_string(),
                stamp_ns: stamp,
                outcome: report::FrameOutcome::Processed(Box::new(report::ProcessedFrame {
                    pose: vision,
                    robot_pose,
                    pose_refinement: r.pose_refinement,
                    trust: r.trust,
                    obstacles: d.obstacles,
                    not_avoided: d.not_avoided,
                    unranged: d.unranged,
                    avoidance: d.avoidance,
                })),
                truth: score,
            },
            Some(FrameTimings { decode_ms, stages }),
        )
    }
}

/// Sums of frame timings, for `timings.json`.
#[derive(Default)]
struct TimingSum {
    frames: u64,
    decode_ms: f64,
    model_view_ms: f64,
    image_lines_ms: f64,
    detect_ms: f64,
    total_ms: f64,
}

impl TimingSum {
    fn add(&mut self, t: &FrameTimings) {
        self.frames += 1;
        self.decode_ms += t.decode_ms;
        self.model_view_ms += t.stages.model_view_ms;
        self.image_lines_ms += t.stages.image_lines_ms;
        self.detect_ms += t.stages.detect_ms;
        self.total_ms += t.stages.total_ms + t.decode_ms;
    }

    fn finish(self, threads: usize, wall_s: f64) -> serde_json::Value {
        let mean = |x: f64| {
            if self.frames == 0 {
                0.0
            } else {
                x / self.frames as f64
            }
        };
        serde_json::json!({
            "threads": threads,
            "wall_s": wall_s,
            "frames_processed": self.frames,
            "frames_per_s": if wall_s > 0.0 { self.frames as f64 / wall_s } else { 0.0 },
            "mean_ms": {
                "decode": mean(self.decode_ms),
                "image_lines": mean(self.image_lines_ms),
                "model_view": mean(self.model_view_ms),
                "detect": mean(self.detect_ms),
                "frame": mean(self.total_ms),
            }
        })
    }
}
