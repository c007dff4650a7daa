//! Recorded runs: the pipeline over MCAP logs, frame by frame in log order,
//! into a reproducible report.
//!
//! A run finds each file's channels from its summary (`scan`), skims
//! each file for when its messages come, then streams each once
//! (`stream`): it hashes the file, follows the poses and the ground truth,
//! gives each image of the chosen topic the pose at its log time (`sync`)
//! once every message near that time is read, runs
//! [`crate::pipeline::run_frame`] on the frames in parallel, and writes each
//! frame's record in log order ([`report`]), scored against the truth when
//! the log carries some (`score`). Memory holds a short queue of frames,
//! whatever the log's length.
//!
//! The report is the same bytes for the same inputs whatever the number of
//! threads, and a run split into shards ([`Shard`]) merges ([`merge`]) into
//! the report of the whole.

pub mod annotated;
pub mod by_file;
pub mod collect;
pub mod html;
mod logs;
pub(crate) mod manifest;
pub mod merge;
mod merge_annotated;
mod merge_error;
pub(crate) mod merge_page;
pub mod mounting;
mod page_material;
pub mod report;
pub(crate) mod scan;
pub(crate) mod score;
mod sink;
mod spec;
mod stream;
pub(crate) mod sync;
mod thumbnail;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::detect::IsolationMethod;
use crate::frames::{FramedPose, Pose2, PoseFrame};
use crate::output::AtomicFile;
use crate::pipeline::{LoadedScene, StageTimings, run_frame};
use crate::record;

pub use logs::check_logs;
use logs::{decode_frame, open_topics};
pub use manifest::RunManifest;
pub use report::{FrameRecord, ReportHeader, Totals};
pub(crate) use score::RunScore;
pub use sink::{FrameDetail, FramePrep, FrameSink, Prepared};
use spec::IN_FLIGHT_PER_THREAD;
pub use spec::{
    DEFAULT_MAX_POSE_GAP_NS, Problem, Progress, RunError, RunSpec, Shard, ShardBy, Silent,
};

/// What a finished (or interrupted) run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// The run's totals (frames, processed, skipped by code, obstacles, decisions), as in the
    /// report.
    pub totals: Totals,
    /// The score against the ground truth, when the logs carry it.
    pub score: Option<RunScore>,
    /// How many problems the report lists.
    pub problems: usize,
    /// The problems about the run as a whole (counted in `problems` too),
    /// with what to do, for the terminal.
    pub findings: Vec<Problem>,
    /// False when interrupted.
    pub complete: bool,
    /// The report written: `report.json`, or `report.partial.json` when interrupted.
    pub report: PathBuf,
}

impl RunSummary {
    /// Everything ran: every file read whole, every frame processed.
    pub fn clean(&self) -> bool {
        self.complete && self.problems == 0 && self.totals.skipped == 0
    }
}

/// The report a run stopped by a signal writes, beside `report.json`.
pub(crate) const PARTIAL_REPORT: &str = "report.partial.json";

/// Every this many frames, one whose pose makes it untrusted is tried with
/// the poses read in the other frame.
const OTHER_FRAME_SAMPLE: u64 = 8;

/// Run `spec` over `scene`, writing `dir/report.json` and `dir/timings.json`.
/// `stop` is checked between frames read and between batches: once set,
/// the frames done are reported in `dir/report.partial.json`
/// (`PARTIAL_REPORT`, `complete: false`), and `dir/report.json` is left
/// as it was.
pub fn execute(
    spec: &RunSpec,
    scene: &LoadedScene,
    dir: &Path,
    progress: &dyn Progress,
    stop: &AtomicBool,
) -> Result<RunSummary, RunError> {
    execute_with(spec, scene, dir, progress, stop, Vec::new())
}

/// [`execute`], also giving every frame with its [`FrameDetail`] to each of
/// `sinks` (in log order), and finishing them once the report is written.
pub fn execute_with(
    spec: &RunSpec,
    scene: &LoadedScene,
    dir: &Path,
    progress: &dyn Progress,
    stop: &AtomicBool,
    sinks: Vec<Box<dyn FrameSink>>,
) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    check_spec(spec)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(spec.jobs.unwrap_or(0))
        .build()
        .map_err(|e| RunError::Settings(format!("cannot start worker threads: {e}")))?;

    let (image_topic, pose_topic, logged_frames) = open_topics(spec)?;
    let expected = logged_frames.div_ceil(spec.stride as u64)
        / spec.shard.map_or(1, |s| s.count as u64).max(1);

    let mut thresholds = scene.thresholds.clone();
    if let Some(c) = spec.clearance_m {
        thresholds.avoidance.clearance_m = c;
    }
    std::fs::create_dir_all(dir).map_err(|source| RunError::Output {
        file: dir.display().to_string(),
        source,
    })?;
    let report_path = dir.join("report.json");
    let out_err = |source| RunError::Output {
        file: report_path.display().to_string(),
        source,
    };
    let map_settings = crate::map::MapSettings {
        thresholds: thresholds.map.clone(),
        vision_to_robot: scene.world.frame.transform,
        units: scene.world.units,
    };
    let writer = report::ReportWriter::new(
        report::FileSpool::create(dir).map_err(out_err)?,
        Some(map_settings.clone()),
    );
    let stop_writing = AtomicBool::new(false);

    let built = scene.scene();
    let setup = crate::pipeline::Setup {
        world: &scene.world,
        scene: &built,
        camera: &scene.camera,
        thresholds: &thresholds,
        method: spec.method,
        refine: spec.refine,
        // Batch reports keep to what one frame decided; `detect --explain`
        // lists a frame's pairings.
        explain: false,
    };
    let preparers: Vec<Option<std::sync::Arc<dyn FramePrep>>> =
        sinks.iter().map(|s| s.preparer()).collect();
    let ctx = FrameContext {
        setup: &setup,
        spec,
        image_topic: &image_topic,
        detail: !sinks.is_empty(),
        // Every sink draws on the workers: the writer needs the message only.
        message_only: preparers.iter().all(Option::is_some),
        preparers,
    };
    progress.begin(expected);
    let threads = pool.current_num_threads();
    let in_flight_max = threads * IN_FLIGHT_PER_THREAD;
    // Three roles: the reader thread streams the files into `jobs`; this
    // thread hands each job to a worker of the pool as a permit allows (at
    // most `in_flight_max` frames decoded or being processed at once); the
    // writer thread puts results back in log order and writes them. No
    // batch barrier: a worker takes the next frame as soon as it is free.
    let (read, written) = std::thread::scope(|scope| {
        let (jobs_tx, jobs) = std::sync::mpsc::sync_channel::<stream::Job>(in_flight_max);
        let (done_tx, done) = std::sync::mpsc::channel::<(u64, Processed)>();
        let (permit, permits) = std::sync::mpsc::sync_channel::<()>(in_flight_max);
        let reader = scope.spawn(|| {
            stream::Reader::new(spec, &image_topic, &pose_topic, stop, jobs_tx)
                .with_roles(by_file::roles(spec, &image_topic))
                .read_all()
        });
        let stop_writing = &stop_writing;
        let writer_thread = scope.spawn(move || {
            write_in_log_order(&done, &permits, writer, sinks, progress, stop_writing)
        });
        pool.in_place_scope(|s| {
            for (this, job) in jobs.iter().enumerate() {
                if stop.load(Ordering::Relaxed) || stop_writing.load(Ordering::Relaxed) {
                    break;
                }
                if permit.send(()).is_err() {
                    break;
                }
                let done_tx = done_tx.clone();
                let ctx = &ctx;
                s.spawn(move |_| {
                    let _ = done_tx.send((this as u64, ctx.process(job)));
                });
            }
            // Unblock the reader if it is waiting to send.
            drop(jobs);
        });
        drop(done_tx);
        (reader.join(), writer_thread.join())
    });
    progress.end();
    let Ok(WriterDone {
        writer,
        sinks,
        timings,
        error: write_error,
    }) = written
    else {
        return Err(RunError::Settings("the writing thread failed".into()));
    };
    if let Some(e) = write_error {
        return Err(out_err(e));
    }
    let Ok(read) = read else {
        return Err(RunError::Settings("the reading thread failed".into()));
    };
    let complete = !stop.load(Ordering::Relaxed);
    let problems = run_problems(spec, scene, read.problems, &read.notes, &pose_topic);
    let header = ReportHeader {
        tool: format!("modelsight {}", env!("CARGO_PKG_VERSION")),
        shard: spec.shard,
        inputs: hashed_inputs(spec, &read.hashes)?,
        settings: run_settings(spec, &image_topic, &pose_topic, &thresholds, map_settings),
    };
    let summary = finish_report(dir, &header, problems, writer, complete, sinks)?;
    if complete {
        write_timings(
            dir,
            timings.finish(threads, started.elapsed().as_secs_f64()),
        )?;
    }
    Ok(summary)
}

/// Write the report (`dir/report.json`, or [`PARTIAL_REPORT`] when the run
/// was stopped) of `header`, the frames `writer` has spooled and
/// `problems`, then, for a complete run, finish each of `sinks` from it.
fn finish_report(
    dir: &Path,
    header: &ReportHeader,
    mut problems: Vec<Problem>,
    writer: report::ReportWriter<report::FileSpool>,
    complete: bool,
    sinks: Vec<Box<dyn FrameSink>>,
) -> Result<RunSummary, RunError> {
    let report_path = dir.join("report.json");
    let out_err = |source| RunError::Output {
        file: report_path.display().to_string(),
        source,
    };
    // Stopped by a signal: only report.partial.json is written, beside a
    // previous complete report (which stays until a complete run replaces
    // it); the page, the annotated log and the timings are not.
    let written = if complete {
        report_path.clone()
    } else {
        dir.join(PARTIAL_REPORT)
    };
    let written_err = |source| RunError::Output {
        file: written.display().to_string(),
        source,
    };
    let mut file = AtomicFile::create(&written).map_err(written_err)?;
    let map = writer.map().unwrap_or_default();
    let (totals, score, findings) = writer
        .finish(header, &problems, complete, &mut file)
        .map_err(written_err)?;
    problems.extend(findings.iter().cloned());
    file.commit().map_err(written_err)?;
    let summary = RunSummary {
        score: score.clone(),
        totals: totals.clone(),
        problems: problems.len(),
        findings,
        complete,
        report: written.clone(),
    };
    if !complete {
        // The sinks' temporary files go with them.
        drop(sinks);
        return Ok(summary);
    }
    // A partial report of an earlier run is stale now.
    let _ = std::fs::remove_file(dir.join(PARTIAL_REPORT));
    let report = report::WrittenReport {
        path: &report_path,
        header,
        problems: &problems,
        totals: &totals,
        score: score.as_ref(),
        map: &map,
        complete,
    };
    for s in sinks {
        s.finish(&report).map_err(out_err)?;
    }
    Ok(summary)
}

/// Refuse a stride of 0, a shard that does not exist, and logs that are
/// not regular files, before anything is made.
fn check_spec(spec: &RunSpec) -> Result<(), RunError> {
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
    check_logs(&spec.mcaps)
}

/// The run's problems: those the reading met (`read`), `--check-camera`'s
/// warning, and what was odd about the poses (`notes`).
fn run_problems(
    spec: &RunSpec,
    scene: &LoadedScene,
    read: Vec<Problem>,
    notes: &sync::TrackNotes,
    pose_topic: &str,
) -> Vec<Problem> {
    let mut problems = read;
    // `--check-camera`'s warning, on the page with the other problems.
    if let Some(m) = &spec.mounting {
        let camera_file = spec.inputs.iter().find(|(role, _)| role == "camera");
        let name = camera_file.map_or(scene.camera.name.clone(), |(_, f)| f.display().to_string());
        problems.extend(m.warning(&name));
    }
    let file_list = || {
        spec.mcaps
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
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
                file: file_list(),
                topic: Some(pose_topic.to_string()),
                log_time: None,
                reason: format!("{n} {what}"),
                code: None,
                help: None,
            });
        }
    }
    problems
}

/// The header's inputs: every input with its hash, the logs' as the
/// reading made them (`hashes`; a file the run stopped in is hashed now).
fn hashed_inputs(
    spec: &RunSpec,
    hashes: &[Option<stream::FileHash>],
) -> Result<Vec<report::InputFile>, RunError> {
    let mut inputs = Vec::new();
    let mut hash =
        |role: &str, path: &Path, known: Option<&stream::FileHash>| -> Result<(), RunError> {
            let (sha256, bytes) = match known {
                Some(h) => (h.sha256.clone(), h.bytes),
                // A file shard hashes its own logs only (the merge takes
                // each log's hash from its owner), and one it cannot read.
                None if role == "mcap" && by_file::not_hashed(spec, path) => {
                    (by_file::NOT_READ.to_string(), 0)
                }
                None => match scan::sha256_file(path) {
                    Ok(h) => h,
                    // An MCAP that cannot be read is among the problems already.
                    Err(_) if role == "mcap" && by_file::is_file_shard(spec) => {
                        (by_file::NOT_READ.to_string(), 0)
                    }
                    Err(_) if role == "mcap" => return Ok(()),
                    Err(source) => {
                        return Err(RunError::Input {
                            file: path.display().to_string(),
                            source,
                        });
                    }
                },
            };
            inputs.push(report::InputFile {
                role: role.into(),
                file: path.display().to_string(),
                sha256,
                bytes,
            });
            Ok(())
        };
    for (role, path) in &spec.inputs {
        hash(role, path, None)?;
    }
    for (k, path) in spec.mcaps.iter().enumerate() {
        hash("mcap", path, hashes.get(k).and_then(Option::as_ref))?;
    }
    Ok(inputs)
}

/// How the run was made, as the report's header states it.
fn run_settings(
    spec: &RunSpec,
    image_topic: &str,
    pose_topic: &str,
    thresholds: &crate::thresholds::Thresholds,
    map_settings: crate::map::MapSettings,
) -> report::Settings {
    report::Settings {
        image_topic: image_topic.to_string(),
        pose_topic: pose_topic.to_string(),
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
        mounting: spec
            .mounting
            .as_deref()
            .map(mounting::MountingUse::settings),
        method: match spec.method {
            IsolationMethod::MultiObject => "multi_object",
            IsolationMethod::SingleObject => "single_object",
        }
        .into(),
        truth_topic: record::ground_truth::TOPIC.into(),
        map: Some(map_settings),
    }
}

/// Write `dir/timings.json` (wall-clock times: not part of the report).
fn write_timings(dir: &Path, t: serde_json::Value) -> Result<(), RunError> {
    let timings_path = dir.join("timings.json");
    let text = serde_json::to_string_pretty(&t).map_err(|e| RunError::Output {
        file: timings_path.display().to_string(),
        source: std::io::Error::other(e),
    })?;
    crate::output::write_atomic(&timings_path, format!("{text}\n").as_bytes()).map_err(|source| {
        RunError::Output {
            file: timings_path.display().to_string(),
            source,
        }
    })
}

/// The writer's role in a run: each frame as the workers finish it (`done`,
/// numbered in log order), put back in log order, tracked into the map in
/// log-time order, written into the report and given to each of `sinks`; a
/// permit is handed back for each frame written. A write that fails stops
/// the reading (`stop_writing`) and comes back as the error.
fn write_in_log_order(
    done: &std::sync::mpsc::Receiver<(u64, Processed)>,
    permits: &std::sync::mpsc::Receiver<()>,
    mut writer: report::ReportWriter<report::FileSpool>,
    mut sinks: Vec<Box<dyn FrameSink>>,
    progress: &dyn Progress,
    stop_writing: &AtomicBool,
) -> WriterDone {
    let mut timings = TimingSum::default();
    let mut error = None;
    let mut next = 0u64;
    let mut waiting: BTreeMap<u64, Processed> = BTreeMap::new();
    // Tracked in log-time order, written in log order.
    let mut in_time = crate::map::order::TimeOrder::<(Processed, String)>::default();
    let mut write = |ready: Vec<(Processed, String)>,
                     writer: &mut report::ReportWriter<_>,
                     error: &mut Option<std::io::Error>| {
        for (p, line) in ready {
            let Processed {
                record,
                timings: frame_timings,
                detail,
                prepared,
                ..
            } = p;
            let written = || -> std::io::Result<()> {
                writer.write_line(&line, &record.tally())?;
                if let Some(d) = &detail {
                    let mut prepared = prepared.into_iter();
                    for s in sinks.iter_mut() {
                        match prepared.next().flatten() {
                            Some(made) => s.frame_prepared(&record, d, made)?,
                            None => s.frame(&record, d)?,
                        }
                    }
                }
                Ok(())
            };
            if error.is_none()
                && let Err(e) = written()
            {
                *error = Some(e);
                // Stop reading: nothing more can be written.
                stop_writing.store(true, Ordering::Relaxed);
            }
            if let Some(t) = &frame_timings {
                timings.add(t);
            }
            progress.advance(1);
        }
    };
    let track = |writer: &mut report::ReportWriter<_>, (p, line): &mut (Processed, String)| {
        *line = writer.track(&mut p.record)?;
        Ok::<_, std::io::Error>(())
    };
    for (seq, p) in done.iter() {
        waiting.insert(seq, p);
        while let Some(p) = waiting.remove(&next) {
            next += 1;
            let (stamp, floor) = (p.record.stamp_ns, p.floor);
            let ready = in_time
                .push(stamp, (p, String::new()), floor, |f| track(&mut writer, f))
                .unwrap_or_else(|e| {
                    error.get_or_insert(e);
                    stop_writing.store(true, Ordering::Relaxed);
                    Vec::new()
                });
            write(ready, &mut writer, &mut error);
            let _ = permits.recv();
        }
    }
    match in_time.finish(|f| track(&mut writer, f)) {
        Ok(ready) => write(ready, &mut writer, &mut error),
        Err(e) => {
            error.get_or_insert(e);
        }
    }
    WriterDone {
        writer,
        sinks,
        timings,
        error,
    }
}

/// What the writer's role hands back when the frames are done.
struct WriterDone {
    writer: report::ReportWriter<report::FileSpool>,
    sinks: Vec<Box<dyn FrameSink>>,
    timings: TimingSum,
    /// The first write that failed.
    error: Option<std::io::Error>,
}

impl stream::Job {
    /// The frame's logged pose in the run's pose frame, or why the frame
    /// is skipped (its code and reason).
    pub(crate) fn framed_pose(&self, spec: &RunSpec) -> Result<FramedPose, (&'static str, String)> {
        match self.pose {
            Ok(p) => Ok(match spec.pose_frame {
                PoseFrame::Robot => FramedPose::robot(p.x, p.y, p.theta_deg()),
                PoseFrame::Vision => FramedPose::vision(p.x, p.y, p.theta_deg()),
            }),
            Err(e) => {
                let code = match e {
                    sync::NoPose::Empty => "no_pose",
                    sync::NoPose::TooFar { .. } => "pose_gap",
                };
                Err((code, e.describe(spec.max_pose_gap_ns)))
            }
        }
    }
}

/// What every frame of a run shares.
struct FrameContext<'a> {
    setup: &'a crate::pipeline::Setup<'a>,
    spec: &'a RunSpec,
    image_topic: &'a str,
    /// Keep each frame's [`FrameDetail`] (some sink wants it).
    detail: bool,
    /// Each sink's work on the workers ([`FrameSink::preparer`]).
    preparers: Vec<Option<std::sync::Arc<dyn FramePrep>>>,
    /// Every sink has a preparer: what goes on to the writer of the
    /// detail is the message alone (not the decoded frame).
    message_only: bool,
}

/// One frame's wall-clock times, milliseconds.
struct FrameTimings {
    decode_ms: f64,
    stages: StageTimings,
}

impl FrameContext<'_> {
    /// The frame processed, and each sink's work on it that can be done
    /// here, on a worker thread.
    fn process(&self, job: stream::Job) -> Processed {
        let mut p = self.process_frame(job);
        if let Some(d) = &mut p.detail {
            p.prepared = (self.preparers.iter())
                .map(|f| f.as_ref().map(|f| f.prepare(&p.record, d)))
                .collect();
            if self.message_only {
                *d = FrameDetail {
                    message: d.message.take(),
                    ..FrameDetail::default()
                };
            }
        }
        p
    }

    fn process_frame(&self, job: stream::Job) -> Processed {
        let file = self.spec.mcaps[job.file].display().to_string();
        let stamp = job.message.log_time;
        let floor = job.floor;
        let truth = job.truth.as_ref();
        let want = self.detail;
        let mut detail = FrameDetail::default();
        let damaged = job.message.damaged.as_deref().map(str::to_string);
        let skipped = |code: &str, reason: String, detail: FrameDetail| Processed {
            record: FrameRecord {
                index: job.index,
                file: file.clone(),
                topic: self.image_topic.to_string(),
                stamp_ns: stamp,
                damaged: damaged.clone(),
                outcome: report::FrameOutcome::Skipped {
                    skipped: report::Skip {
                        code: code.into(),
                        reason,
                    },
                },
                truth: truth.map(|g| score::FrameScore::skipped(&g.boxes)),
            },
            timings: None,
            detail: want.then_some(detail),
            floor,
            prepared: Vec::new(),
        };
        let pose = match job.framed_pose(self.spec) {
            Ok(p) => p,
            Err((code, reason)) => {
                if want {
                    detail.message = Some(job.message);
                }
                return skipped(code, reason, detail);
            }
        };
        let t0 = Instant::now();
        let decoded = decode_frame(&job.message, self.setup.camera);
        if want {
            detail.message = Some(job.message);
        } else {
            drop(job.message);
        }
        let frame = match decoded {
            Ok(f) => f,
            Err(reason) => return skipped("image", reason, detail),
        };
        let decode_ms = t0.elapsed().as_secs_f64() * 1e3;
        let name = format!("{file}@{stamp}");
        // `--track-tilt`: ranged with the frame's own tilt.
        let tilt = (self.spec.mounting.as_deref()).and_then(|m| m.tilts.get(&job.index).copied());
        let tilted = tilt.map(|t| crate::camera::Camera {
            tilt_down: t,
            ..self.setup.camera.clone()
        });
        let setup = crate::pipeline::Setup {
            camera: tilted.as_ref().unwrap_or(self.setup.camera),
            ..*self.setup
        };
        let (mut r, stages) = match run_frame(&setup, pose, &frame, &name) {
            Ok(x) => x,
            Err(e) => return skipped("pipeline", e.to_string(), detail),
        };
        // A sample of the frames the pose makes untrusted, spread over the
        // run and chosen by index alone (so shards choose as the whole run
        // does), is tried with the poses read in the other frame: the
        // report then says which `--frame` fits.
        if r.trust.unknown.is_some_and(|u| u.about_the_pose())
            && job.index.is_multiple_of(OTHER_FRAME_SAMPLE)
        {
            r.trust.other_frame_trusted = Some(crate::pipeline::trusted_in_other_frame(
                &setup, pose, &frame,
            ));
        }
        let (vision, robot_pose) = match self.reported_poses(pose) {
            Ok(poses) => poses,
            Err(e) => return skipped("pipeline", e.to_string(), detail),
        };
        let (obstacles, not_avoided, view_m) = self.on_the_map(
            robot_pose,
            r.pose_refinement.as_ref(),
            &r.floor_region,
            &r.trust,
            &r.detections,
        );
        if want {
            detail.detections = Some(r.detections.clone());
            detail.model_lines = Some(r.model_lines);
            detail.floor_region = Some(r.floor_region);
            detail.frame = Some(frame);
        }
        let d = r.detections;
        let score = truth.map(|g| {
            let found: Vec<_> = d.obstacles.iter().map(score::measures).collect();
            score::FrameScore::of(&g.boxes, &found)
        });
        Processed {
            record: FrameRecord {
                index: job.index,
                file,
                topic: self.image_topic.to_string(),
                stamp_ns: stamp,
                damaged: damaged.clone(),
                outcome: report::FrameOutcome::Processed(Box::new(report::ProcessedFrame {
                    pose: vision,
                    robot_pose,
                    pose_refinement: r.pose_refinement,
                    tilt_used_deg: tilt.map(f64::to_degrees),
                    trust: r.trust,
                    obstacles,
                    not_avoided,
                    unranged: d.unranged,
                    avoidance: d.avoidance,
                    view_m,
                    map_update: Vec::new(),
                })),
                truth: score,
            },
            timings: Some(FrameTimings { decode_ms, stages }),
            detail: want.then_some(detail),
            floor,
            prepared: Vec::new(),
        }
    }
}

impl FrameContext<'_> {
    /// The pose a frame was processed at as its record states it: in the
    /// world's vision frame and in the robot's frame.
    fn reported_poses(
        &self,
        pose: crate::frames::FramedPose,
    ) -> Result<(FramedPose, Pose2), crate::frames::PoseError> {
        let world = self.setup.world;
        let body = pose.body_in_world(world)?;
        Ok((
            FramedPose::from_body(&world.frame, body, PoseFrame::Vision),
            world.frame.vision_local_to_robot(body),
        ))
    }

    /// The frame's obstacles with their sightings on the map, and its view
    /// (for a trusted frame), from the pose it was processed at
    /// (`crate::map`).
    #[allow(clippy::type_complexity)]
    fn on_the_map(
        &self,
        logged: Pose2,
        refinement: Option<&crate::pipeline::Refinement>,
        floor: &crate::view::floor::FloorRegion,
        trust: &crate::pipeline::FrameTrust,
        d: &crate::detect::Detections,
    ) -> (
        Vec<crate::map::Tracked<crate::detect::Obstacle>>,
        Vec<crate::map::Tracked<crate::detect::NotAvoided>>,
        Option<crate::map::View>,
    ) {
        use crate::map::{Tracked, near_hull, pose_covariance, pose_used, sighting};
        let t = self.setup.thresholds;
        let cam = self.setup.camera;
        let pose = pose_used(logged, refinement);
        let cov = pose_covariance(refinement, &t.map);
        let observe = |o: &crate::detect::Obstacle| {
            (
                sighting(o, cam, pose, &cov, &t.map),
                near_hull(o, cam, pose),
            )
        };
        let obstacles = d
            .obstacles
            .iter()
            .map(|o| {
                let (sighting, near_hull_m) = observe(o);
                Tracked {
                    item: o.clone(),
                    sighting,
                    near_hull_m,
                    track: None,
                }
            })
            .collect();
        // An obstacle beyond a wall is real (in a doorway's recess); one
        // beyond the trusted range is not measured well enough to map, and
        // one too low or between the model's own edges is no obstacle.
        let not_avoided = d
            .not_avoided
            .iter()
            .map(|n| match n.reason {
                crate::detect::NotAvoidedReason::BeyondWall => {
                    let (sighting, near_hull_m) = observe(&n.obstacle);
                    Tracked {
                        item: n.clone(),
                        sighting,
                        near_hull_m,
                        track: None,
                    }
                }
                crate::detect::NotAvoidedReason::BeyondTrustedRange
                | crate::detect::NotAvoidedReason::BelowSmallest
                | crate::detect::NotAvoidedReason::ModelFace => Tracked::untracked(n.clone()),
            })
            .collect();
        let view = if trust.unknown.is_none() {
            crate::map::View::of(
                floor,
                cam,
                pose,
                t.obstacles.max_trusted_range_m,
                t.matching.side_margin_px,
            )
        } else {
            None
        };
        (obstacles, not_avoided, view)
    }
}

/// A frame done by a worker.
struct Processed {
    record: FrameRecord,
    timings: Option<FrameTimings>,
    detail: Option<FrameDetail>,
    /// No frame after it is logged earlier ([`stream::Job::floor`]).
    floor: u64,
    /// Each sink's [`FramePrep`] result, in the sinks' order.
    prepared: Vec<Option<Prepared>>,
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
