//! `modelsight detect IMAGE`: every stage on one camera frame: model view,
//! image lines, matching, obstacle isolation, range and size, avoidance.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use miette::{IntoDiagnostic, WrapErr};
use modelsight::detect::{
    BaseHypothesis, Detections, IsolationMethod, NotAvoidedReason, PairOutcome, PairTrial, SideSpan,
};
use modelsight::frames::PoseFrame;
use modelsight::pipeline::{DetectReport, Setup, run_frame};
use modelsight::report::{detection_overlay, json_name};
use modelsight::view::scene::Scene;
use modelsight::vision::load_rgb;

use super::shown;
use super::view::{SceneArgs, load, write_png};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Camera frame (PNG or JPEG, 8-bit RGB, the camera's size).
    pub image: PathBuf,
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Obstacle isolation: the thesis's multi-object method, or its single-object one.
    #[arg(long, value_enum, default_value_t = Method::Multi)]
    pub method: Method,
    /// Use the pose as given, without refining it against the model lines first.
    #[arg(long)]
    pub no_refine: bool,
    /// Write the report (JSON).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the overlay: model lines, surviving image lines, obstacle boxes with range and size (PNG).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write per-stage wall-clock timings (JSON), kept apart so reports stay byte-identical.
    #[arg(long)]
    pub timings: Option<PathBuf>,
    /// List every pair of sides obstacle isolation tried and what came of
    /// it (an outline, an unranged outline and its reason, or why no
    /// outline), in the order tried; the JSON report gets them as
    /// `pair_trials`. For reading why a box was missed.
    #[arg(long)]
    pub explain: bool,
}

/// One line of `--explain`: how the pair was found, its two sides, and the outcome.
fn describe_trial(t: &PairTrial) -> String {
    let side = |s: &Option<SideSpan>| match s {
        None => "(none found)".to_string(),
        Some(s) if s.border => format!("border x {:.1}", s.x),
        // Rounded first, and + 0.0 turns a -0 (a top fitted half a pixel
        // above the frame) into 0.
        Some(s) => format!(
            "x {:.1} rows {}-{}",
            s.x,
            s.top.round() + 0.0,
            s.bottom.round() + 0.0
        ),
    };
    let outcome = match &t.outcome {
        PairOutcome::Outline { outline: o } => format!(
            "outline x {:.1}..{:.1}, rows {:.1}..{:.1}",
            o.left, o.right, o.top, o.bottom
        ),
        PairOutcome::Unranged { reason } => format!("unranged ({})", name(reason)),
        PairOutcome::Rejected { why } => format!("no outline ({})", name(why)),
    };
    let mut text = format!(
        "{:<12} {} | {}: {outcome}",
        name(&t.search),
        side(&t.left),
        side(&t.right)
    );
    for b in &t.bases {
        text.push_str(&format!("\n      {}", describe_base(b)));
    }
    text
}

/// One candidate foot of `--explain`: its row, step, the sides' end against
/// what a foot may leave, the tests it failed, and whether it was taken.
fn describe_base(b: &BaseHypothesis) -> String {
    let end = b.side_end.map_or("no side edge".to_string(), |r| {
        format!("sides end {r:.2} (max {:.2})", b.side_end_max)
    });
    let mut failed = Vec::new();
    if !b.spans {
        failed.push("not across the face");
    }
    if b.extends_past {
        failed.push("runs on past both sides");
    }
    if b.wall_foot {
        failed.push("at the wall's foot");
    }
    if b.nearer_top {
        failed.push("a nearer object's top");
    }
    if b.runs_on {
        failed.push("sides run on below");
    }
    if b.sides_end_only {
        failed.push("where both sides end, no step");
    }
    format!(
        "{} foot at row {:.1}: step {:.1}, {end}{}{}",
        if b.chosen { "*" } else { "-" },
        b.y,
        b.strength,
        if failed.is_empty() { "" } else { "; " },
        failed.join(", ")
    )
}

/// The name a variant has in the JSON report.
fn name(v: &impl serde::Serialize) -> String {
    json_name(v).unwrap_or_else(|| "?".to_string())
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Method {
    Multi,
    Single,
}

/// Pretty JSON with a final newline, written whole or not at all.
fn write_json(p: &std::path::Path, value: &impl serde::Serialize) -> miette::Result<()> {
    let text = serde_json::to_string_pretty(value).into_diagnostic()?;
    modelsight::output::write_atomic(p, format!("{text}\n").as_bytes())
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", shown(p)))
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

pub fn run(a: Args) -> miette::Result<ExitCode> {
    let mut inputs = a.scene.inputs();
    inputs.push(&a.image);
    super::check_outputs(
        &inputs,
        &[a.json.as_deref(), a.output.as_deref(), a.timings.as_deref()],
    )?;
    let t0 = Instant::now();
    let l = load(&a.scene)?;
    let frame = load_rgb(&a.image, Some((l.camera.width, l.camera.height)))
        .map_err(miette::Report::new)
        .wrap_err_with(|| format!("cannot use {} as a frame", shown(&a.image)))?;
    let load_ms = ms(t0);

    let scene = Scene::build(&l.world);
    let setup = Setup {
        world: &l.world,
        scene: &scene,
        camera: &l.camera,
        thresholds: &l.thresholds,
        method: match a.method {
            Method::Multi => IsolationMethod::MultiObject,
            Method::Single => IsolationMethod::SingleObject,
        },
        refine: !a.no_refine,
        explain: a.explain,
    };
    let (mut report, mut timings) = run_frame(&setup, l.pose, &frame, &shown(&a.image))?;
    // A pose the frame contradicts is most often given in the wrong frame:
    // try the other one, to say so.
    if report.trust.unknown.is_some_and(|u| u.about_the_pose()) {
        report.trust.other_frame_trusted = Some(modelsight::pipeline::trusted_in_other_frame(
            &setup, l.pose, &frame,
        ));
    }
    timings.load_ms = load_ms;
    timings.total_ms += load_ms;
    let detections = &report.detections;
    let summary = obstacle_lines(detections);
    // Each output is written on its own: one that fails (a full disk, a
    // read-only file) is reported, the others are still written, and the
    // exit code says something failed.
    let mut failed = 0usize;
    let mut report_failure = |r: miette::Result<()>| {
        if let Err(e) = r {
            errout!("{}", modelsight::output::render(e.as_ref()));
            failed += 1;
        }
    };
    if let Some(p) = &a.output {
        report_failure(write_png(
            p,
            &detection_overlay(
                &frame,
                &l.camera,
                &report.model_lines,
                Some(&report.floor_region),
                detections,
            ),
        ));
    }
    let message = &detections.avoidance.message;
    let mml = &detections.avoidance.mml;
    if let Some(p) = &a.json {
        report_failure(write_json(p, &report));
    }
    if let Some(p) = &a.timings {
        report_failure(write_json(p, &timings));
    }
    outln!(
        "{}: {} obstacle(s){}; {message}",
        shown(&a.image),
        detections.obstacles.len(),
        match detections.not_avoided.len() {
            0 => String::new(),
            n => format!(" and {n} not avoided"),
        }
    );
    for s in &summary {
        outln!("  {s}");
    }
    for m in mml {
        outln!("  {m}");
    }
    if a.explain {
        outln!(
            "  {} pair(s) of sides tried, in order:",
            detections.pair_trials.len()
        );
        for trial in &detections.pair_trials {
            outln!("    {}", describe_trial(trial));
        }
    }
    warn_untrusted(&report, l.pose.frame);
    // A failed output outranks an untrusted frame: something asked for was not written.
    Ok(if failed > 0 {
        ExitCode::from(super::Exit::Invalid)
    } else if report.trust.unknown.is_some() {
        ExitCode::from(super::Exit::Unknown)
    } else {
        ExitCode::SUCCESS
    })
}

/// One line for each obstacle found, avoided or not.
fn obstacle_lines(detections: &Detections) -> Vec<String> {
    detections
        .obstacles
        .iter()
        .map(|o| (o, None))
        .chain(
            detections
                .not_avoided
                .iter()
                .map(|n| (&n.obstacle, Some(n.reason))),
        )
        .map(|(o, why)| {
            // A near obstacle's numbers are bounds: its foot is out of view.
            let (at, most) = if o.near {
                ("nearer than", "at most ")
            } else {
                ("at", "")
            };
            // A turned box seen with three edges: its yaw and side face.
            let turned = match (o.yaw_deg, o.side_width_m) {
                (Some(yaw), Some(side)) => format!(", turned {yaw:+.1} deg, side face {side:.2} m"),
                _ => String::new(),
            };
            format!(
                "obstacle {at} {:.2} m: {most}{:.2} x {:.2} m, lateral {:+.2} .. {:+.2} m{turned}{}",
                o.range_m,
                o.width_m,
                o.height_m,
                o.lateral_right_m,
                o.lateral_left_m,
                match why {
                    None => "",
                    Some(NotAvoidedReason::BeyondTrustedRange) => {
                        " (beyond the trusted range: not avoided)"
                    }
                    Some(NotAvoidedReason::BeyondWall) => " (beyond a wall: not avoided)",
                    Some(NotAvoidedReason::BelowSmallest) => {
                        " (lower than any obstacle looked for: not avoided)"
                    }
                    Some(NotAvoidedReason::ModelFace) => {
                        " (a face of the model, between its edges: not avoided)"
                    }
                }
            )
        })
        .collect()
}

/// Why the decision is unknown, on standard error; and whether the pose
/// is trusted in the other frame, when it was tried.
fn warn_untrusted(report: &DetectReport, frame: PoseFrame) {
    if let Some(why) = report.trust.unknown {
        let detail = match &report.trust.detail {
            Some(d) => format!("; {d}"),
            None => String::new(),
        };
        errln!(
            "warning: decision unknown: {}{detail} ({} image lines, {:.0}% explained by the model)",
            why.describe(),
            report.trust.lines_scored,
            100.0 * report.trust.explained + 0.0
        );
        if report.trust.other_frame_trusted == Some(true) {
            let other = match modelsight::pipeline::other_frame(frame) {
                PoseFrame::Robot => "robot",
                PoseFrame::Vision => "vision",
            };
            errln!(
                "  help: read in the {other} frame the pose is trusted: is it a {other}-frame pose? (--frame {other})"
            );
        }
    }
}
