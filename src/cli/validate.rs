//! `modelsight validate FILE...`

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use modelsight::camera::Camera;
use modelsight::config::{Document, FileKind};
use modelsight::thresholds::{CameraFit, Thresholds};
use modelsight::validate::{FileReport, validate_path};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// World, camera or thresholds RON files.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// How to print the diagnostics.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
    /// Check again on every save of a file (or a URDF a camera names).
    #[arg(long)]
    pub watch: bool,
    /// With a thresholds file: the pixels this camera turns its angles of
    /// view into, the floor it sees, and warnings where its geometry puts
    /// the trusted range outside what the thresholds serve.
    #[arg(long)]
    pub camera: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// miette's report: the source line, underlined, with help (on stderr), and one summary line per valid file.
    Human,
    /// A JSON array of diagnostics: file, line, column, severity, code, message, help.
    Json,
}

/// The pixels a camera gives a thresholds file, and the floor it sees.
fn describe_fit(t: &Thresholds, fit: &CameraFit, c: &Camera) -> String {
    let range = |r: Option<f64>, none: &str| r.map_or(none.to_string(), |r| format!("{r:.2} m"));
    let mut s = format!(
        "  camera `{}`: f = {:.1} px; floor seen from {} to {}; the smallest obstacle ({} m tall) as tall as the shortest line out to {:.1} m; trusted range {} m\n",
        c.name,
        fit.focal_px,
        range(fit.floor_from_m, "nowhere"),
        range(fit.floor_to_m, "the horizon"),
        t.obstacles.smallest_obstacle_height_m,
        fit.smallest_seen_to_m,
        t.obstacles.max_trusted_range_m,
    );
    for (name, v, unit) in t.camera_values() {
        s.push_str(&format!("  {name:<40} {v:>9.2} {unit}\n"));
    }
    s.pop();
    s
}

pub fn run(a: Args) -> miette::Result<ExitCode> {
    if a.watch {
        let inputs = || {
            let mut v = a.files.clone();
            v.extend(a.files.iter().filter_map(|f| super::camera_urdf(f)));
            v
        };
        return super::watch::watch(inputs, || once(&a));
    }
    once(&a)
}

/// Validate every file once.
fn once(a: &Args) -> miette::Result<ExitCode> {
    let camera = super::load_camera(a.camera.as_deref())?;
    let mut reports: Vec<FileReport> = a.files.iter().map(|f| validate_path(f)).collect();
    // What the camera makes of each thresholds file that is valid.
    let mut fits = Vec::new();
    if let Some(c) = &camera {
        for (f, r) in a.files.iter().zip(reports.iter_mut()) {
            if r.kind != Some(FileKind::Thresholds) || r.errors() > 0 {
                continue;
            }
            let (Ok((t, _)), Ok(doc)) = (Thresholds::load(f), Document::read(f)) else {
                continue;
            };
            let fit = t.camera_fit(c);
            let table = describe_fit(&t.for_camera(c), &fit, c);
            r.diagnostics.extend(doc.locate(fit.issues));
            fits.push((r.file.clone(), table));
        }
    }
    let errors: usize = reports.iter().map(FileReport::errors).sum();
    match a.format {
        Format::Json => {
            let all: Vec<_> = reports
                .iter()
                .flat_map(|r| r.diagnostics.iter().map(|d| d.to_json()))
                .collect();
            outln!(
                "{}",
                serde_json::to_string_pretty(&all).unwrap_or_else(|_| "[]".into())
            );
        }
        Format::Human => {
            for r in &reports {
                for d in &r.diagnostics {
                    errout!("{}", modelsight::output::render(d));
                }
                match (&r.summary, r.errors()) {
                    (Some(s), 0) => {
                        let w = r.warnings();
                        let warn = if w > 0 {
                            format!(" [{w} warning{}]", if w == 1 { "" } else { "s" })
                        } else {
                            String::new()
                        };
                        outln!("ok   {}: {s}{warn}", r.file);
                    }
                    _ => outln!(
                        "FAIL {}: {} error(s), {} warning(s)",
                        r.file,
                        r.errors(),
                        r.warnings()
                    ),
                }
            }
        }
    }
    if a.format == Format::Human {
        for (file, table) in &fits {
            outln!("{file}, for this camera:\n{table}");
        }
    }
    Ok(ExitCode::from(if errors > 0 {
        super::Exit::Invalid
    } else {
        super::Exit::Ok
    }))
}
