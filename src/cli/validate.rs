//! `modelsight validate FILE...`

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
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
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// miette's report: the source line, underlined, with help (on stderr), and one summary line per valid file.
    Human,
    /// A JSON array of diagnostics: file, line, column, severity, code, message, help.
    Json,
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
    let reports: Vec<FileReport> = a.files.iter().map(|f| validate_path(f)).collect();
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
    Ok(ExitCode::from(if errors > 0 {
        super::Exit::Invalid
    } else {
        super::Exit::Ok
    }))
}
