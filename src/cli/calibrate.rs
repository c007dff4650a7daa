//! `modelsight camera calibrate INPUTS... -o CAM2.ron`: the camera's mounting
//! (tilt, roll, height, yaw) estimated from the model's lines over many
//! frames, written into a copy of the camera file.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use miette::WrapErr;
use modelsight::calibrate::{COMMENT_MARK, calibrated_text};
use modelsight::calibrate::{Calibration, MountParam, Observation, calibrate};
use modelsight::config::Document;
use modelsight::pipeline::SceneFiles;
use modelsight::run::collect::{self, Collected};
use modelsight::run::{RunSpec, Silent};

use super::run::{InputArgs, Source, pose_frame, sources};
use super::{shown, usage, usage_with_help};

#[derive(Debug, clap::Args)]
#[command(
    long_about = "Estimate the camera's mounting from the model's lines over many frames, \
each frame's pose refined with it, and write the camera file with the estimates.\n\n\
INPUTS are what `run` reads (run manifests, or MCAP files with --world and --camera), \
or image lists: CSV files of `image,x,y,theta_deg` lines (an image file relative to the \
list and its pose, in --frame), with --world and --camera."
)]
pub struct Args {
    #[command(flatten)]
    pub input: InputArgs,
    /// The mounting parameters to estimate: any of tilt, roll, height, yaw.
    #[arg(long, default_value = "tilt,roll,height")]
    pub estimate: String,
    /// Write the camera file, the estimates in place of the file's values
    /// (everything else kept as written), here.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write the calibration's report (JSON).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// Everything read, from every input.
struct Read {
    world: PathBuf,
    camera: PathBuf,
    thresholds: Option<PathBuf>,
    /// The files the frames came from, for the comment.
    files: Vec<PathBuf>,
    specs: Vec<RunSpec>,
    lists: Vec<PathBuf>,
}

/// The inputs: image lists, or what `run` takes (one scene for all).
fn plan(a: &InputArgs) -> miette::Result<Read> {
    let is_list = |p: &PathBuf| p.extension().is_some_and(|e| e == "csv");
    let lists = a.inputs.iter().filter(|p| is_list(p)).count();
    if lists > 0 {
        if lists != a.inputs.len() {
            return Err(usage_with_help(
                "usage::calibrate_inputs",
                "give image lists (.csv) or what `run` takes (manifests or MCAP files), not both",
                "give image lists (.csv) alone, or manifests or MCAP files",
            ));
        }
        let (Some(world), Some(camera)) = (&a.world, &a.camera) else {
            return Err(usage(
                "usage::calibrate_scene",
                "image lists need --world and --camera",
            ));
        };
        return Ok(Read {
            world: world.clone(),
            camera: camera.clone(),
            thresholds: a.thresholds.clone(),
            files: a.inputs.clone(),
            specs: Vec::new(),
            lists: a.inputs.clone(),
        });
    }
    let all: Vec<Source> = sources(a)?;
    let first = &all[0];
    if all.iter().any(|s| {
        s.world != first.world || s.camera != first.camera || s.thresholds != first.thresholds
    }) {
        return Err(usage(
            "usage::calibrate_manifests",
            "the manifests name different worlds, cameras or thresholds: calibrate one camera at a time",
        ));
    }
    Ok(Read {
        world: first.world.clone(),
        camera: first.camera.clone(),
        thresholds: first.thresholds.clone(),
        files: all.iter().flat_map(|s| s.spec.mcaps.clone()).collect(),
        specs: all.iter().map(|s| s.spec.clone()).collect(),
        lists: Vec::new(),
    })
}

pub fn run(a: Args) -> miette::Result<ExitCode> {
    let params = MountParam::parse_list(&a.estimate)
        .map_err(|e| usage("usage::estimate", format!("--estimate {}: {e}", a.estimate)))?;
    if a.jobs == Some(0) {
        return Err(usage(
            "usage::jobs",
            "--jobs 0: give at least one worker thread",
        ));
    }
    let read = plan(&a.input)?;
    let files = SceneFiles {
        thresholds: read.thresholds.as_deref(),
        ..SceneFiles::new(&read.world, &read.camera)
    };
    let mut inputs: Vec<&Path> = files.paths();
    inputs.extend(read.files.iter().map(PathBuf::as_path));
    super::check_outputs(&inputs, &[a.output.as_deref(), a.json.as_deref()])?;
    let scene = files.load()?;
    super::note_warnings(&scene.warnings);
    let camera_doc = Document::read(&read.camera)?;

    // A signal quits at once (the default of every command but `run`):
    // nothing is written before the end.
    let keep = |_: &modelsight::Setup<'_>, o: Observation| Some(o);
    let mut observations: Vec<Observation> = Vec::new();
    let mut skipped = Vec::new();
    let mut problems = Vec::new();
    let mut add = |c: Collected<Observation>| {
        // Frame indices run on across inputs, so each names one frame.
        let base = observations.len() as u64 + skipped.len() as u64;
        observations.extend(c.frames.into_iter().map(|mut o| {
            o.index += base;
            o
        }));
        skipped.extend(c.skipped);
        problems.extend(c.problems);
        c.complete
    };
    let mut complete = true;
    for spec in &read.specs {
        let spec = RunSpec {
            jobs: a.jobs,
            ..spec.clone()
        };
        let c = collect::collect(&spec, &scene, &Silent, super::signals::stop_flag(), &keep)
            .map_err(miette::Report::new)
            .wrap_err("cannot read the frames")?;
        complete &= add(c);
    }
    let frame = pose_frame(a.input.frame);
    for list in &read.lists {
        let images = collect::read_image_list(list, frame)?;
        let c =
            collect::collect_images(&images, &scene, a.jobs, &keep).map_err(miette::Report::new)?;
        complete &= add(c);
    }
    if !complete {
        errln!("interrupted: nothing written");
        return Ok(ExitCode::from(130));
    }
    for s in &skipped {
        errln!("note: frame {} skipped ({}): {}", s.name, s.code, s.reason);
    }
    for p in &problems {
        errln!("note: {}: {}", p.file, p.reason);
    }

    let built = scene.scene();
    let setup = collect::setup(&scene, &built);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.jobs.unwrap_or(0))
        .build()
        .map_err(|e| miette::miette!("cannot start worker threads: {e}"))?;
    let cal = pool.install(|| calibrate(&setup, &observations, &params))?;
    let file_units = camera_doc
        .parse::<modelsight::camera::CameraFile>()
        .map(|f| f.units)
        .unwrap_or(modelsight::units::Units::M);
    print(&cal, &read.files, file_units)?;

    if let Some(j) = &a.json {
        let text = serde_json::to_string_pretty(&cal).map_err(|e| miette::miette!("{e}"))?;
        modelsight::output::write_atomic(j, format!("{text}\n").as_bytes())
            .map_err(|e| miette::miette!(code = "io::write", "cannot write {}: {e}", shown(j)))?;
    }
    let estimated = cal.parameters.iter().any(|p| p.constrained);
    if let Some(out) = &a.output {
        if !estimated {
            return Err(miette::miette!(
                code = "calibrate::nothing_constrained",
                help = "give frames that see more of the hall (both walls, the floor edges, door frames), or estimate fewer parameters",
                "no parameter is constrained by these frames: {} not written",
                shown(out)
            ));
        }
        let comment = comment(&cal, &read.files, file_units);
        let text = calibrated_text(&camera_doc, &cal, &comment)?;
        // What `validate` will say: the file loads (its warnings shown).
        let base = read
            .camera
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let check = Document::from_text(shown(out), text.clone());
        let (_, warnings) = modelsight::config::load_document::<modelsight::Camera>(&check, &base)?;
        super::note_warnings(&warnings);
        modelsight::output::write_atomic(out, text.as_bytes())
            .map_err(|e| miette::miette!(code = "io::write", "cannot write {}: {e}", shown(out)))?;
        outln!("wrote {}", shown(out));
    }
    Ok(if estimated {
        ExitCode::SUCCESS
    } else {
        super::Exit::Invalid.into()
    })
}

/// A value of `p` (SI in reports: deg or m) as people read it: degrees, or
/// the camera file's length unit.
fn human(p: MountParam, v: f64, units: modelsight::units::Units) -> String {
    if p.is_angle() {
        format!("{v:.3} deg")
    } else {
        format!("{:.3} {}", v / units.metres(), units.name())
    }
}

fn human_error(p: MountParam, v: f64, units: modelsight::units::Units) -> String {
    if !v.is_finite() {
        return "unbounded".into();
    }
    if p.is_angle() {
        format!("{v:.4} deg")
    } else {
        format!("{:.4} {}", v / units.metres(), units.name())
    }
}

/// The files named in a sentence (the first few).
fn sources_text(files: &[PathBuf]) -> String {
    let names: Vec<String> = files.iter().take(3).map(|f| shown(f)).collect();
    match files.len() {
        0 => "no file".into(),
        n if n <= 3 => names.join(", "),
        n => format!("{} and {} more", names.join(", "), n - 3),
    }
}

fn print(
    cal: &Calibration,
    files: &[PathBuf],
    units: modelsight::units::Units,
) -> miette::Result<()> {
    outln!(
        "calibrated from {} of {} frame(s) of {}: {} image line(s) matched to model lines",
        cal.frames_used,
        cal.frames,
        sources_text(files),
        cal.residual_after.lines
    );
    for e in &cal.parameters {
        let p = e.parameter;
        match e.estimate {
            Some(v) => {
                let most: Vec<String> = e
                    .frames
                    .iter()
                    .map(|f| format!("{} ({:.0}%)", f.name, 100.0 * f.share))
                    .collect();
                outln!(
                    "  {:<6} {} +- {} (the file says {}; {:+.4}); constrained most by {}",
                    p.name(),
                    human(p, v, units),
                    human_error(p, e.error(), units),
                    human(p, e.file, units),
                    if p.is_angle() {
                        v - e.file
                    } else {
                        (v - e.file) / units.metres()
                    },
                    if most.is_empty() {
                        "no frame in particular".into()
                    } else {
                        most.join(", ")
                    }
                );
            }
            None => outln!(
                "  {:<6} not constrained by these frames (standard error {}, more than calibration.sigma_max allows): the file's {} stands",
                p.name(),
                human_error(p, e.standard_error, units),
                human(p, e.file, units)
            ),
        }
    }
    let (b, f) = (&cal.residual_before, &cal.residual_after);
    outln!(
        "  line residual: {:.2} px RMS (median {:.2} px) with the camera file's mounting, {:.2} px RMS (median {:.2} px) calibrated",
        b.rms_px,
        b.median_px,
        f.rms_px,
        f.median_px
    );
    for o in &cal.outliers {
        outln!(
            "  outlier frame {} (weight {:.2}): {}",
            o.name,
            o.weight,
            o.reason
        );
    }
    for o in &cal.left_out {
        outln!("  frame {} left out: {}", o.name, o.reason);
    }
    Ok(())
}

/// Today's date (UTC), `YYYY-MM-DD`, from the system clock: for the comment
/// only (no report carries a date).
fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (y, m, d) = civil_from_days((secs / 86_400) as i64);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The proleptic Gregorian date of a day count from 1970-01-01 (Howard
/// Hinnant's `civil_from_days`).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

/// The comment written above the calibrated mounting.
fn comment(cal: &Calibration, files: &[PathBuf], units: modelsight::units::Units) -> Vec<String> {
    let changed: Vec<String> = cal
        .parameters
        .iter()
        .filter(|e| e.constrained)
        .map(|e| {
            let p = e.parameter;
            let v = e.estimate.unwrap_or(e.file);
            format!(
                "{} {} -> {} (+- {})",
                p.field(),
                human(p, e.file, units),
                human(p, v, units),
                human_error(p, e.error(), units)
            )
        })
        .collect();
    let mut lines = vec![format!(
        "{COMMENT_MARK} by `modelsight camera calibrate` on {} from {} frame(s) of {}:",
        today(),
        cal.frames_used,
        sources_text(files)
    )];
    lines.extend(changed.iter().map(|c| format!("  {c};")));
    lines.push(format!(
        "  the line residual went from {:.2} to {:.2} px RMS.",
        cal.residual_before.rms_px, cal.residual_after.rms_px
    ));
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn days_count_to_the_civil_date() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(20_811), (2026, 12, 24));
        assert_eq!(civil_from_days(-1), (1969, 12, 31));
    }
}
