//! The `modelsight` command line: argument definitions and dispatch. Each
//! subcommand lives in its own file and only calls the library.

/// `println!` to standard output that returns a failed write (a full
/// disk; a closed pipe where SIGPIPE is ignored) as an error, exit 1, where
/// `println!` would panic.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

/// `eprintln!` that never panics: when standard error itself cannot be
/// written there is nowhere left to say so, and the exit code still tells.
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::cli::write_stderr(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprint!` that never panics (see `errln!`).
macro_rules! errout {
    ($($arg:tt)*) => {
        $crate::cli::write_stderr(format_args!($($arg)*))
    };
}

mod add_obstacles;
mod calibrate;
mod camera;
mod detect;
mod diff;
mod error;
mod fmt;
mod frames;
mod lines;
mod plan;
mod render;
mod run;
mod signals;
mod sonar;
mod synth;
mod validate;
mod view;
mod watch;
mod world;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Model-based obstacle detection for a mobile robot's single camera.
#[derive(Debug, Parser)]
#[command(name = "modelsight", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check world, camera, thresholds, palette, obstacles and scenario files; report every problem with its place.
    Validate(validate::Args),
    /// Inspect worlds and import legacy C ones.
    #[command(subcommand)]
    World(world::WorldCommand),
    /// Convert poses between the vision model's frame and the robot's frame.
    #[command(subcommand)]
    Frames(frames::FramesCommand),
    /// The camera: calibrate its mounting from frames; its range and size formulas as a calculator.
    #[command(subcommand)]
    Camera(camera::CameraCommand),
    /// The expected model view from a pose (the thesis's SHOWMODEL): lines as PNG and JSON.
    View(view::ViewArgs),
    /// Model lines drawn over a camera image (the thesis's CHANGEOVERLAY).
    Overlay(view::OverlayArgs),
    /// A shaded synthetic camera frame of the model (z-buffer, palette, lamps, noise).
    Render(render::RenderArgs),
    /// Fit image lines (grey, Sobel, edge regions, moment fit) to 8-bit RGB images.
    Lines(lines::Args),
    /// All stages on one frame: model view, image lines, matching, obstacles, range, size, avoidance.
    Detect(detect::Args),
    /// The pipeline over recorded MCAP runs (manifests or files): report.json, timings.json.
    Run(run::Args),
    /// Work with run reports: merge the partial reports of a sharded run.
    #[command(subcommand)]
    Report(run::ReportCommand),
    /// A synthetic recorded run: a scenario's path rendered frame by frame, written as ROS 2 MCAP with ground truth.
    Synth(synth::Args),
}

pub(crate) use error::{Exit, usage, usage_with_help};

/// Run a parsed command line.
pub fn run(cli: Cli) -> ExitCode {
    signals::install(|what| {
        write_stderr(format_args!(
            "\n{what}: finishing the frames in progress and writing report.partial.json (a previous report.json stays as it is; signal again to quit now)\n"
        ));
    });
    let result = match cli.command {
        Command::Validate(a) => validate::run(a),
        Command::World(c) => world::run(c),
        Command::Frames(c) => frames::run(c),
        Command::Camera(c) => camera::run(c),
        Command::View(a) => view::run_view(a),
        Command::Overlay(a) => view::run_overlay(a),
        Command::Render(a) => render::run(a),
        Command::Lines(a) => lines::run(a),
        Command::Detect(a) => detect::run(a),
        Command::Run(a) => run::run(a),
        Command::Report(c) => run::run_report(c),
        Command::Synth(a) => synth::run(a),
    };
    match result {
        Ok(code) => code,
        Err(report) => {
            errout!("{}", modelsight::output::render(report.as_ref()));
            error::exit_of(&report).into()
        }
    }
}

/// Write to standard output (see `outln!`).
pub(crate) fn write_stdout(args: std::fmt::Arguments) -> miette::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_fmt(args)
        .and_then(|()| out.flush())
        .map_err(|e| miette::miette!(code = "io::stdout", "cannot write to standard output: {e}"))
}

/// Write to standard error, ignoring failure (see `errln!`).
pub(crate) fn write_stderr(args: std::fmt::Arguments) {
    use std::io::Write;
    let _ = std::io::stderr().lock().write_fmt(args);
}

/// Refuse (usage error) outputs that are inputs or repeat each other; see
/// [`modelsight::output::check_outputs`].
/// A camera file's URDF is an input too.
pub(crate) fn check_outputs(
    inputs: &[&std::path::Path],
    outputs: &[Option<&std::path::Path>],
) -> miette::Result<()> {
    let urdfs: Vec<std::path::PathBuf> = inputs.iter().filter_map(|p| camera_urdf(p)).collect();
    let mut all: Vec<&std::path::Path> = inputs.to_vec();
    all.extend(urdfs.iter().map(|p| p.as_path()));
    let outputs: Vec<&std::path::Path> = outputs.iter().flatten().copied().collect();
    modelsight::output::check_outputs(&all, &outputs)?;
    Ok(())
}

/// The URDF a camera file (`.ron`) names, if it is one and names one.
pub(crate) fn camera_urdf(p: &std::path::Path) -> Option<std::path::PathBuf> {
    if p.extension()? != "ron" {
        return None;
    }
    let doc = modelsight::config::Document::read(p).ok()?;
    if doc.kind()? != modelsight::config::FileKind::Camera {
        return None;
    }
    let file: modelsight::camera::CameraFile = doc.parse().ok()?;
    Some(modelsight::camera::urdf_path(p, file.urdf.as_ref()?))
}

/// An optional camera file, loaded with its warnings noted.
pub(crate) fn load_camera(
    path: Option<&std::path::Path>,
) -> miette::Result<Option<modelsight::camera::Camera>> {
    let Some(p) = path else {
        return Ok(None);
    };
    let (c, w) = modelsight::camera::Camera::load(p)?;
    note_warnings(&w);
    Ok(Some(c))
}

/// Show load warnings as one note each (file:line:col, message, code):
/// every command but `validate` does so, which shows them in full.
pub(crate) fn note_warnings(warnings: &[modelsight::config::Diagnostic]) {
    for d in warnings {
        errln!(
            "note: {}:{}:{}: {} [{}] (`modelsight validate {}` shows more)",
            d.file,
            d.line,
            d.column,
            d.message,
            d.code,
            d.file
        );
    }
}

/// Write an output whole or not at all ([`modelsight::output::write_atomic`]);
/// a failure names the file.
pub(crate) fn write_output(path: &std::path::Path, bytes: &[u8]) -> miette::Result<()> {
    use miette::{IntoDiagnostic, WrapErr};
    modelsight::output::write_atomic(path, bytes)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", shown(path)))
}

/// An output directory: refused (a usage error) when it names something
/// that exists and is not a directory, instead of "File exists (os error 17)".
pub(crate) fn check_output_dir(flag: &str, dir: &std::path::Path) -> miette::Result<()> {
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => Err(usage_with_help(
            "usage::output_dir",
            "give a directory (it is made when missing); its files are written inside it",
            format!(
                "{flag} {} is {}, not a directory",
                shown(dir),
                modelsight::input::kind_of(&m)
            ),
        )),
        _ => Ok(()),
    }
}

/// A number as a message shows it: huge ones in exponent form (`1e308`,
/// not 309 digits).
pub(crate) fn number(v: f64) -> String {
    if v.abs() >= 1e9 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A path argument shown as given.
pub(crate) fn shown(p: &std::path::Path) -> String {
    p.display().to_string()
}

/// Parse `a,b,c` into numbers (see [`modelsight::frames::csv::parse_numbers`]).
pub(crate) use modelsight::frames::csv::parse_numbers;
