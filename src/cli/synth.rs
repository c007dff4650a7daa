//! `modelsight synth SCENARIO.ron -o run.mcap`: a synthetic recorded run.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use miette::WrapErr;
use modelsight::synth::{Scenario, synthesize};

use super::shown;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (RON `Scenario(...)`): world, camera, boxes, path, noise, image format.
    pub scenario: PathBuf,
    /// Output MCAP file (written whole or not at all).
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(a: Args) -> miette::Result<ExitCode> {
    let (scenario, warnings) = Scenario::load(&a.scenario)?;
    super::note_warnings(&scenario.file_warnings);
    super::note_warnings(&warnings);
    let mut inputs: Vec<&Path> = vec![&a.scenario];
    inputs.extend(scenario.inputs.iter().map(PathBuf::as_path));
    super::check_outputs(&inputs, &[Some(&a.output)])?;
    let summary = modelsight::output::write_atomic_with(&a.output, |f| synthesize(&scenario, f))
        .wrap_err_with(|| format!("cannot write {}", shown(&a.output)))?;
    outln!(
        "wrote {}: {} frames over {:.2} s on `{}` and `{}`, {} boxes in the ground truth",
        shown(&a.output),
        summary.frames,
        (summary.last_ns - summary.first_ns) as f64 * 1e-9,
        scenario.image_topic,
        scenario.pose_topic,
        summary.boxes_seen
    );
    Ok(ExitCode::SUCCESS)
}
