//! `modelsight frames vision-to-robot|robot-to-vision|compose|inverse`
//!
//! Poses are `X,Y,THETA_DEG`. Without pose arguments, poses are read from
//! standard input as CSV, one per line (`compose` takes six numbers a line);
//! blank lines, `#` comments and a header line of column names are skipped.

use std::path::PathBuf;
use std::process::ExitCode;

use modelsight::frames::csv::PoseCsv;
use modelsight::frames::{FramedPose, Pose2};
use modelsight::units::Units;
use modelsight::world::World;
use serde::Serialize;

#[derive(Debug, clap::Subcommand)]
pub enum FramesCommand {
    /// Vision-frame pose (world units, degrees) to the robot's global frame (metres).
    VisionToRobot {
        #[command(flatten)]
        common: WorldArgs,
        /// Poses `X,Y,THETA_DEG` in the vision frame; none: read CSV from stdin.
        #[arg(allow_hyphen_values = true)]
        poses: Vec<String>,
    },
    /// Robot global pose (metres, or --units) to the world's vision frame.
    RobotToVision {
        #[command(flatten)]
        common: WorldArgs,
        /// Poses `X,Y,THETA_DEG` in the robot frame; none: read CSV from stdin.
        #[arg(allow_hyphen_values = true)]
        poses: Vec<String>,
    },
    /// The thesis's compose q0 o q1: q1 given in q0's local frame, into q0's parent frame.
    Compose {
        #[command(flatten)]
        out: OutArgs,
        /// `X0,Y0,T0` then `X1,Y1,T1`; none: read `x0,y0,t0,x1,y1,t1` lines from stdin.
        #[arg(allow_hyphen_values = true, num_args = 0..=2)]
        poses: Vec<String>,
    },
    /// The inverse configuration: q o inverse(q) is the identity.
    Inverse {
        #[command(flatten)]
        out: OutArgs,
        /// Poses `X,Y,THETA_DEG`; none: read CSV from stdin.
        #[arg(allow_hyphen_values = true)]
        poses: Vec<String>,
    },
}

#[derive(Debug, clap::Args)]
pub struct WorldArgs {
    /// The world whose vision frame is meant.
    #[arg(long)]
    world: PathBuf,
    #[command(flatten)]
    out: OutArgs,
}

#[derive(Debug, clap::Args)]
pub struct OutArgs {
    /// Print one JSON object per pose: {"x","y","theta_deg","units"}.
    #[arg(long)]
    json: bool,
    /// Unit of robot-frame values (read and printed): m, cm or inch (in).
    #[arg(long, default_value = "m")]
    units: Units,
}

#[derive(Serialize)]
struct PoseOut<'a> {
    x: f64,
    y: f64,
    theta_deg: f64,
    units: &'a str,
}

/// Why a pose line gave no output.
enum Fail {
    /// This line is bad (reported, and the next line is read).
    Input(String),
    /// Standard output cannot be written: nothing more can be.
    Output(miette::Report),
}

impl From<miette::Report> for Fail {
    fn from(r: miette::Report) -> Fail {
        Fail::Output(r)
    }
}

/// Print one pose; a result that overflowed to infinity is an error, not output.
fn print(out: &OutArgs, x: f64, y: f64, theta_deg: f64, units: Units) -> Result<(), Fail> {
    if !(x.is_finite() && y.is_finite() && theta_deg.is_finite()) {
        return Err(Fail::Input(format!(
            "the result ({x}, {y}, {theta_deg}) is not finite: the input is too large"
        )));
    }
    // Rounded to 1e-9 (no `-0.000000`, no float noise in the last digits);
    // a value too large to scale is left as it is.
    let r = |v: f64| {
        let scaled = (v * 1e9).round() / 1e9;
        let v = if scaled.is_finite() { scaled } else { v };
        if v == 0.0 { 0.0 } else { v }
    };
    if out.json {
        let p = PoseOut {
            x: r(x),
            y: r(y),
            theta_deg: r(theta_deg),
            units: units.name(),
        };
        outln!("{}", serde_json::to_string(&p).unwrap_or_default());
    } else {
        outln!("{:.6},{:.6},{:.6}", r(x), r(y), r(theta_deg));
    }
    Ok(())
}

/// Feed each pose line (from args or stdin, see [`PoseCsv`]) to `f`;
/// report bad lines and keep going.
fn each_line(
    args: &[String],
    n: usize,
    mut f: impl FnMut(&[f64]) -> Result<(), Fail>,
) -> miette::Result<ExitCode> {
    let mut bad = 0usize;
    let mut handle = |label: String, v: &[f64]| -> miette::Result<usize> {
        let fail = match f(v) {
            Ok(()) => return Ok(0),
            Err(Fail::Output(r)) => return Err(r),
            Err(Fail::Input(e)) => e,
        };
        errln!("error: {label}: {fail}");
        Ok(1)
    };
    if args.is_empty() {
        for item in PoseCsv::new(std::io::stdin().lock(), n) {
            match item {
                Ok((line, v)) => bad += handle(format!("stdin line {line}"), &v)?,
                Err(e) => {
                    errln!("error: stdin line {}: {}", e.line, e.message);
                    bad += 1;
                }
            }
        }
    } else {
        let joined = [args.join(",")];
        let lines: &[String] = if n == 6 { &joined } else { args };
        for (i, a) in lines.iter().enumerate() {
            let label = if n == 6 {
                "arguments".to_string()
            } else {
                format!("argument {}", i + 1)
            };
            match super::parse_numbers(a, n, "a pose") {
                Ok(v) => bad += handle(label, &v)?,
                Err(e) => {
                    errln!("error: {label}: {e}");
                    bad += 1;
                }
            }
        }
    }
    Ok(if bad > 0 {
        ExitCode::from(super::Exit::Invalid)
    } else {
        ExitCode::SUCCESS
    })
}

/// A pose's numbers within [`modelsight::frames::check_pose_numbers`]'s
/// limits (a bad line, reported, and the others still converted).
fn plausible(v: &[f64], metres: f64, unit: &str) -> Result<(), Fail> {
    modelsight::frames::check_pose_numbers(v[0], v[1], v[2], metres, unit).map_err(Fail::Input)
}

/// Poses may start with `-` (negative x), so the pose list accepts hyphens and
/// would swallow options written after it: refuse those with a clear message.
fn options_first(poses: &[String]) -> miette::Result<()> {
    match poses.iter().find(|p| p.starts_with("--")) {
        Some(p) => Err(super::usage_with_help(
            "usage::option_after_poses",
            "write options before the poses, e.g. `modelsight frames vision-to-robot --world W --json 49,100,0`",
            format!("`{p}` comes after the poses, where it is read as a pose"),
        )),
        None => Ok(()),
    }
}

pub fn run(c: FramesCommand) -> miette::Result<ExitCode> {
    match &c {
        FramesCommand::VisionToRobot { poses, .. }
        | FramesCommand::RobotToVision { poses, .. }
        | FramesCommand::Compose { poses, .. }
        | FramesCommand::Inverse { poses, .. } => options_first(poses)?,
    }
    match c {
        FramesCommand::VisionToRobot { common, poses } => {
            let (world, warnings) = World::load(&common.world)?;
            super::note_warnings(&warnings);
            let out = &common.out;
            each_line(&poses, 3, |v| {
                plausible(v, world.units.metres(), world.units.name())?;
                let r = world
                    .frame
                    .vision_to_robot(FramedPose::vision(v[0], v[1], v[2]));
                let s = Units::M.convert(1.0, out.units);
                print(out, r.x * s, r.y * s, r.theta_deg(), out.units)
            })
        }
        FramesCommand::RobotToVision { common, poses } => {
            let (world, warnings) = World::load(&common.world)?;
            super::note_warnings(&warnings);
            let out = &common.out;
            each_line(&poses, 3, |v| {
                plausible(v, out.units.metres(), out.units.name())?;
                let s = out.units.metres();
                let p = world
                    .frame
                    .robot_to_vision(Pose2::from_deg(v[0] * s, v[1] * s, v[2]));
                print(out, p.x, p.y, p.theta_deg, world.units)
            })
        }
        FramesCommand::Compose { out, poses } => {
            if poses.len() == 1 {
                return Err(super::usage(
                    "usage::compose",
                    "compose needs two poses, `X0,Y0,T0 X1,Y1,T1`",
                ));
            }
            each_line(&poses, 6, |v| {
                plausible(&v[..3], 1.0, "")?;
                plausible(&v[3..], 1.0, "")?;
                let q =
                    Pose2::from_deg(v[0], v[1], v[2]).compose(&Pose2::from_deg(v[3], v[4], v[5]));
                print(&out, q.x, q.y, q.theta_deg(), out.units)
            })
        }
        FramesCommand::Inverse { out, poses } => each_line(&poses, 3, |v| {
            plausible(v, 1.0, "")?;
            let q = Pose2::from_deg(v[0], v[1], v[2]).inverse();
            print(&out, q.x, q.y, q.theta_deg(), out.units)
        }),
    }
}
