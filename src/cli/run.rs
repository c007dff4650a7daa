//! `modelsight run`: the pipeline over recorded MCAP runs, into
//! `DIR/report.json`, `DIR/timings.json`, `DIR/index.html` and `DIR/annotated.mcap`; `modelsight report merge`
//! joins the partial reports of a sharded run.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use miette::WrapErr;
use modelsight::config;
use modelsight::detect::IsolationMethod;
use modelsight::frames::PoseFrame;
use modelsight::pipeline::SceneFiles;
use modelsight::run::html::HtmlOptions;
use modelsight::run::{
    FrameSink, Progress, RunManifest, RunSpec, RunSummary, Shard, ShardBy, execute_with,
};

use super::detect::Method;
use super::view::FrameArg;
use super::{Exit, shown, usage, usage_with_help};

/// What a run reads: manifests, or MCAP files with the scene and the
/// reading options (`run` and `camera calibrate` take the same).
#[derive(Debug, clap::Args)]
pub struct InputArgs {
    /// Run manifests (`runs/*.ron`), or MCAP files (with --world and --camera).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// World file (RON), for MCAP inputs.
    #[arg(long)]
    pub world: Option<PathBuf>,
    /// Camera file (RON), for MCAP inputs.
    #[arg(long)]
    pub camera: Option<PathBuf>,
    /// Thresholds file (RON); default: the thesis's Yamabico values.
    #[arg(long)]
    pub thresholds: Option<PathBuf>,
    /// The image topic; found when the files have exactly one.
    #[arg(long)]
    pub image_topic: Option<String>,
    /// The pose topic; found when the files have exactly one.
    #[arg(long)]
    pub pose_topic: Option<String>,
    /// The frame the logged poses are in [default: robot].
    #[arg(long, value_enum)]
    pub frame: Option<FrameArg>,
    /// Largest gap between a frame and its nearest pose, milliseconds [default: 100].
    #[arg(long)]
    pub max_pose_gap_ms: Option<f64>,
    /// Every N-th frame [default: 1].
    #[arg(long)]
    pub stride: Option<u32>,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub input: InputArgs,
    /// Output directory: report.json and timings.json (one subdirectory per
    /// manifest when several are given).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Obstacle isolation method.
    #[arg(long, value_enum, default_value_t = Method::Multi)]
    pub method: Method,
    /// Use the logged poses as they are, without refining them.
    #[arg(long)]
    pub no_refine: bool,
    /// Process shard I of N (0-based): frames whose index modulo N is I
    /// (or, with --shard-by file, the logs whose position modulo N is I).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// How --shard splits the run: frame by frame (every shard reads every
    /// log) or by whole logs (each shard reads its own) [default: frame].
    #[arg(long, value_enum, requires = "shard")]
    pub shard_by: Option<ShardByArg>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Do not write DIR/index.html (nor its thumbnails and overlays).
    #[arg(long)]
    pub no_html: bool,
    /// Write every frame's full-size overlay to DIR/frames/ (by default only
    /// the frames index.html shows).
    #[arg(long, conflicts_with = "no_html")]
    pub overlays: bool,
    /// Do not write DIR/annotated.mcap (the run with its annotations, for Foxglove).
    #[arg(long)]
    pub no_annotated: bool,
    /// Estimate the camera's tilt and roll over the run first, and warn when
    /// they differ from the camera file's by more than the thresholds'
    /// calibration.check_tilt_deg / check_roll_deg (docs/calibration.md).
    #[arg(long)]
    pub check_camera: bool,
    /// Range each frame with its own tilt, estimated from its lines and
    /// smoothed over calibration.track_window_s (for a camera that rocks).
    #[arg(long)]
    pub track_tilt: bool,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ShardByArg {
    Frame,
    File,
}

#[derive(Debug, clap::Subcommand)]
pub enum ReportCommand {
    /// Join the partial reports of `run --shard I/N` into the whole run's report.
    Merge {
        /// Shard output directories (or their report.json files).
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output directory for the merged report.json, index.html and annotated.mcap.
        #[arg(short, long)]
        output: PathBuf,
        /// Do not write the merged index.html (nor its images).
        #[arg(long)]
        no_html: bool,
        /// Do not write the merged annotated.mcap.
        #[arg(long)]
        no_annotated: bool,
    },
}

fn parse_shard(s: &str) -> miette::Result<Shard> {
    let bad = || {
        usage_with_help(
            "usage::shard",
            format!("--shard `{s}` is not I/N"),
            "give the shard as I/N with 0 <= I < N, e.g. --shard 0/4 (Slurm: $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)",
        )
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (index, count): (u32, u32) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if count == 0 || index >= count {
        return Err(bad());
    }
    Ok(Shard {
        index,
        count,
        by: ShardBy::Frame,
    })
}

/// A progress bar on a terminal; nothing otherwise.
struct Bar(indicatif::ProgressBar);

impl Progress for Bar {
    fn begin(&self, frames: u64) {
        self.0.set_length(frames);
        self.0.reset_eta();
    }
    fn advance(&self, frames: u64) {
        self.0.inc(frames);
    }
    fn end(&self) {
        self.0.finish_and_clear();
    }
}

fn bar() -> Bar {
    use std::io::IsTerminal;
    let b = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(0)
    } else {
        indicatif::ProgressBar::hidden()
    };
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {per_sec}, ETA {eta}")
    {
        b.set_style(style);
    }
    Bar(b)
}

/// One run's inputs: what it reads and its scene files.
pub(crate) struct Source {
    pub spec: RunSpec,
    pub world: PathBuf,
    pub camera: PathBuf,
    pub thresholds: Option<PathBuf>,
    /// The manifest it came from, if any.
    pub manifest: Option<PathBuf>,
}

/// One run to make: its inputs and where it goes.
struct Planned {
    source: Source,
    dir: PathBuf,
    /// Write `dir/annotated.mcap`.
    annotated: bool,
    /// `--check-camera`, `--track-tilt`.
    check_camera: bool,
    track_tilt: bool,
}

/// The runs `a` names: one per manifest, or one of all the MCAP files.
pub(crate) fn sources(a: &InputArgs) -> miette::Result<Vec<Source>> {
    let manifests = a
        .inputs
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .count();
    if manifests == a.inputs.len() {
        source_manifests(a)
    } else if manifests == 0 {
        Ok(vec![source_mcaps(a)?])
    } else {
        Err(usage_with_help(
            "usage::run_inputs",
            "give either run manifests (.ron) or MCAP files, not both",
            "a manifest names its own MCAP files",
        ))
    }
}

pub fn run(a: Args) -> miette::Result<ExitCode> {
    let shard = a
        .shard
        .as_deref()
        .map(parse_shard)
        .transpose()?
        .map(|s| Shard {
            by: match a.shard_by {
                Some(ShardByArg::File) => ShardBy::File,
                _ => ShardBy::Frame,
            },
            ..s
        });
    super::check_output_dir("-o", &a.output)?;
    if a.jobs == Some(0) {
        return Err(usage(
            "usage::jobs",
            "--jobs 0: give at least one worker thread",
        ));
    }
    // More threads than cores only add switching (10000 took 85 s for 51
    // frames): capped, with a note.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = a.jobs.map(|j| {
        if j > cores {
            errln!(
                "note: --jobs {j} is more than the {cores} core(s) available here: using {cores}"
            );
        }
        j.min(cores)
    });
    let several = a.input.inputs.len() > 1;
    let mut plans = Vec::new();
    let mut dirs: Vec<PathBuf> = Vec::new();
    for mut source in sources(&a.input)? {
        source.spec.method = method(a.method);
        if a.no_refine {
            source.spec.refine = false;
        }
        let dir = match &source.manifest {
            Some(m) if several => {
                let stem = m.file_stem().map(PathBuf::from).unwrap_or_default();
                a.output.join(stem)
            }
            _ => a.output.clone(),
        };
        if dirs.contains(&dir) {
            return Err(usage(
                "usage::run_manifest_names",
                format!(
                    "two manifests would both write {}: give them different file names",
                    shown(&dir)
                ),
            ));
        }
        dirs.push(dir.clone());
        plans.push(Planned {
            source,
            dir,
            annotated: !a.no_annotated,
            check_camera: a.check_camera,
            track_tilt: a.track_tilt,
        });
    }
    // SIGINT or SIGTERM: finish the frames in progress, write
    // report.partial.json; a second one quits at once.
    super::signals::graceful();
    let mut exit = Exit::Ok;
    for mut p in plans {
        p.source.spec.shard = shard;
        p.source.spec.jobs = jobs;
        let html = (!a.no_html).then(|| HtmlOptions {
            all_overlays: a.overlays,
            ..HtmlOptions::default()
        });
        let summary = run_one(&p, html)?;
        print_summary(&summary)?;
        if !summary.complete {
            return Ok(ExitCode::from(super::signals::exit_code()));
        }
        if !summary.clean() {
            exit = Exit::Invalid;
        }
    }
    Ok(exit.into())
}

fn source_mcaps(a: &InputArgs) -> miette::Result<Source> {
    let (Some(world), Some(camera)) = (&a.world, &a.camera) else {
        return Err(usage_with_help(
            "usage::run_scene",
            "running MCAP files needs --world and --camera",
            "or give a run manifest (runs/*.ron) that names them",
        ));
    };
    let gap_ms = a.max_pose_gap_ms.unwrap_or(100.0);
    let stride = a.stride.unwrap_or(1);
    if !(gap_ms.is_finite() && (0.0..=60_000.0).contains(&gap_ms)) {
        return Err(usage(
            "usage::max_pose_gap",
            format!("--max-pose-gap-ms {gap_ms} must be between 0 and 60000"),
        ));
    }
    if stride == 0 {
        return Err(usage(
            "usage::stride",
            "--stride 0: give every N-th frame with N >= 1",
        ));
    }
    let mut spec = RunSpec::new(a.inputs.clone());
    spec.image_topic = a.image_topic.clone();
    spec.pose_topic = a.pose_topic.clone();
    spec.pose_frame = pose_frame(a.frame);
    spec.max_pose_gap_ns = (gap_ms * 1e6).round() as u64;
    spec.stride = stride;
    Ok(Source {
        spec,
        world: world.clone(),
        camera: camera.clone(),
        thresholds: a.thresholds.clone(),
        manifest: None,
    })
}

/// `--frame`, robot by default.
pub(crate) fn pose_frame(f: Option<FrameArg>) -> PoseFrame {
    match f.unwrap_or(FrameArg::Robot) {
        FrameArg::Robot => PoseFrame::Robot,
        FrameArg::Vision => PoseFrame::Vision,
    }
}

fn method(m: Method) -> IsolationMethod {
    match m {
        Method::Multi => IsolationMethod::MultiObject,
        Method::Single => IsolationMethod::SingleObject,
    }
}

fn source_manifests(a: &InputArgs) -> miette::Result<Vec<Source>> {
    if a.world.is_some()
        || a.camera.is_some()
        || a.thresholds.is_some()
        || a.image_topic.is_some()
        || a.pose_topic.is_some()
        || a.frame.is_some()
        || a.max_pose_gap_ms.is_some()
        || a.stride.is_some()
    {
        return Err(usage_with_help(
            "usage::run_manifest_flags",
            "--world, --camera, --thresholds, the topics, --frame, --max-pose-gap-ms and --stride come from the manifest",
            "edit the manifest, or run the MCAP files directly with these flags",
        ));
    }
    let mut out = Vec::new();
    for m in &a.inputs {
        let (manifest, warnings) = config::load::<RunManifest>(m)?;
        super::note_warnings(&warnings);
        let mut spec = manifest.spec();
        spec.inputs.push(("manifest".into(), m.clone()));
        out.push(Source {
            spec,
            world: manifest.world,
            camera: manifest.camera,
            thresholds: manifest.thresholds,
            manifest: Some(m.clone()),
        });
    }
    Ok(out)
}

fn run_one(planned: &Planned, html: Option<HtmlOptions>) -> miette::Result<RunSummary> {
    let p = &planned.source;
    let files = SceneFiles {
        thresholds: p.thresholds.as_deref(),
        ..SceneFiles::new(&p.world, &p.camera)
    };
    let mut inputs: Vec<&Path> = files.paths();
    inputs.extend(p.spec.mcaps.iter().map(PathBuf::as_path));
    inputs.extend(p.spec.inputs.iter().map(|(_, f)| f.as_path()));
    let report = planned.dir.join("report.json");
    let timings = planned.dir.join("timings.json");
    let annotated = planned.dir.join(modelsight::run::annotated::FILE_NAME);
    let page = planned.dir.join("index.html");
    super::check_outputs(
        &inputs,
        &[
            Some(&report),
            Some(&timings),
            planned.annotated.then_some(annotated.as_path()),
            html.is_some().then_some(page.as_path()),
        ],
    )?;
    modelsight::run::check_logs(&p.spec.mcaps)?;
    let scene = files.load()?;
    super::note_warnings(&scene.warnings);
    let mut spec = p.spec.clone();
    spec.inputs.push(("world".into(), p.world.clone()));
    spec.inputs.push(("camera".into(), p.camera.clone()));
    if let Some(u) = super::camera_urdf(&p.camera) {
        spec.inputs.push(("camera_urdf".into(), u));
    }
    if let Some(t) = &p.thresholds {
        spec.inputs.push(("thresholds".into(), t.clone()));
    }
    if planned.check_camera || planned.track_tilt {
        let m = modelsight::run::mounting::first_pass(
            &spec,
            &scene,
            &bar(),
            super::signals::stop_flag(),
            planned.check_camera,
            planned.track_tilt,
        )
        .map_err(miette::Report::new)
        .wrap_err("cannot read the run's frames for the camera's mounting")?;
        print_mounting(&m, &shown(&p.camera))?;
        spec.mounting = Some(std::sync::Arc::new(m));
    }
    let bar = bar();
    // The annotated MCAP first: sinks finish in order, and the page states its size.
    let mut sinks: Vec<Box<dyn FrameSink>> = Vec::new();
    if planned.annotated {
        sinks.push(modelsight::run::annotated::sink(
            &planned.dir,
            &scene.camera,
        )?);
    }
    if let Some(o) = html {
        sinks.push(modelsight::run::html::sink_with_world(
            &planned.dir,
            HtmlOptions {
                annotated: planned.annotated,
                ..o
            },
            &scene.camera,
            scene.world.clone(),
        ));
    }
    let summary = execute_with(
        &spec,
        &scene,
        &planned.dir,
        &bar,
        super::signals::stop_flag(),
        sinks,
    )
    .map_err(miette::Report::new)
    .wrap_err_with(|| format!("run into {} failed", shown(&planned.dir)))?;
    if planned.annotated && summary.complete {
        let bytes = std::fs::metadata(&annotated).map_or(0, |m| m.len());
        outln!("{}: {bytes} bytes", shown(&annotated));
    }
    Ok(summary)
}

/// What `--check-camera` and `--track-tilt` found, before the run.
fn print_mounting(
    m: &modelsight::run::mounting::MountingUse,
    camera_file: &str,
) -> miette::Result<()> {
    if let Some(c) = &m.check {
        let shown = |v: Option<f64>, e: Option<f64>| match (v, e) {
            (Some(v), Some(e)) => format!("{v:.3} +- {e:.3} deg"),
            _ => "not constrained".into(),
        };
        match &c.error {
            Some(e) => errln!("note: --check-camera: no estimate: {e}"),
            None => outln!(
                "camera check over {} of {} frame(s): tilt {} (file {:.3}), roll {} (file {:.3})",
                c.frames_used,
                c.frames,
                shown(c.tilt_deg, c.tilt_error_deg),
                c.tilt_file_deg,
                shown(c.roll_deg, c.roll_error_deg),
                c.roll_file_deg
            ),
        }
    }
    if let Some(w) = m.warning(camera_file) {
        errln!("warning: {}: {}", w.file, w.reason);
        if let Some(h) = &w.help {
            errln!("  help: {h}");
        }
    }
    if let Some(t) = &m.track {
        outln!(
            "tilt track: {} frame(s) with their own tilt, {} smoothed, {} with the file's {:.3} deg; tilt used {:.3} to {:.3} deg",
            t.frames_with_own_tilt,
            t.frames_smoothed,
            t.frames_file,
            t.tilt_file_deg,
            t.tilt_min_deg.unwrap_or(f64::NAN),
            t.tilt_max_deg.unwrap_or(f64::NAN)
        );
    }
    Ok(())
}

fn print_summary(s: &RunSummary) -> miette::Result<()> {
    let t = &s.totals;
    outln!(
        "{}: {} frame(s), {} processed, {} skipped, {} obstacle(s){}",
        shown(&s.report),
        t.frames,
        t.processed,
        t.skipped,
        t.obstacles,
        if s.complete {
            ""
        } else {
            " (stopped by a signal: this partial report is beside any previous complete report.json, which stays)"
        }
    );
    for (code, n) in &t.skipped_by_code {
        outln!("  skipped {n}: {code}");
    }
    if s.problems > 0 {
        outln!(
            "  {} problem(s) with the inputs: see `problems` in the report",
            s.problems
        );
    }
    if let Some(sc) = &s.score {
        let pct = |x: f64| 100.0 * x;
        let (rm, rp) = sc
            .range_error
            .map_or((f64::NAN, f64::NAN), |r| (pct(r.median), pct(r.p95)));
        outln!(
            "  ground truth: recall {:.1}% ({}/{}), precision {:.1}% ({}/{}), range error median {:.2}% p95 {:.2}%, size error median {:.1} cm",
            pct(sc.recall),
            sc.matched,
            sc.truth_boxes,
            pct(sc.precision),
            sc.matched,
            sc.detections,
            rm,
            rp,
            sc.size_error_m.map_or(f64::NAN, |s| 100.0 * s.median)
        );
    }
    for f in &s.findings {
        errln!("warning: {}", f.reason);
        if let Some(h) = &f.help {
            errln!("  help: {h}");
        }
    }
    Ok(())
}

pub fn run_report(c: ReportCommand) -> miette::Result<ExitCode> {
    match c {
        ReportCommand::Merge {
            parts,
            output,
            no_html,
            no_annotated,
        } => {
            let inputs: Vec<PathBuf> = parts
                .iter()
                .map(|p| {
                    if p.is_dir() {
                        p.join("report.json")
                    } else {
                        p.clone()
                    }
                })
                .collect();
            super::check_output_dir("-o", &output)?;
            let refs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
            let annotated = output.join(modelsight::run::annotated::FILE_NAME);
            let page = output.join("index.html");
            super::check_outputs(
                &refs,
                &[
                    Some(&output.join("report.json")),
                    (!no_annotated).then_some(annotated.as_path()),
                    (!no_html).then_some(page.as_path()),
                ],
            )?;
            let outputs = modelsight::run::merge::MergeOutputs {
                html: !no_html,
                annotated: !no_annotated,
            };
            let merged = modelsight::run::merge::merge_with(&parts, &output, outputs)?;
            let n = merged.frames;
            outln!(
                "{}: {n} frame(s) from {} shard(s)",
                shown(&output.join("report.json")),
                parts.len()
            );
            for f in &merged.written {
                let bytes = std::fs::metadata(f).map_or(0, |m| m.len());
                outln!("{}: {bytes} bytes", shown(f));
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
