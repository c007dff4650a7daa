//! `modelsight camera range|size`: the thesis's range and size formulas.

use std::path::PathBuf;
use std::process::ExitCode;

use modelsight::camera::{Camera, RowOrigin};
use serde::Serialize;

#[derive(Debug, clap::Subcommand)]
pub enum CameraCommand {
    /// Estimate the mounting (tilt, roll, height, yaw) from the model's lines over many frames; write the camera file with it.
    Calibrate(Box<super::calibrate::Args>),
    /// Range along the floor to a floor point seen at image row R: r = h / tan(alpha + atan(rho / f)).
    Range {
        #[arg(long)]
        camera: PathBuf,
        /// Image row, pixels (sub-pixel allowed).
        #[arg(long)]
        row: f64,
        /// Where rows are counted from: top (modelsight) or bottom (the thesis).
        #[arg(long, value_enum, default_value_t = Origin::Top)]
        origin: Origin,
        #[arg(long)]
        json: bool,
    },
    /// Width and height of an object W x H pixels at a known range: size = px * range / f.
    Size {
        #[arg(long)]
        camera: PathBuf,
        /// Range to the object, metres.
        #[arg(long)]
        range_m: f64,
        /// `W,H` in pixels.
        #[arg(long)]
        px: String,
        #[arg(long)]
        json: bool,
    },
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Origin {
    Top,
    Bottom,
}

#[derive(Serialize)]
struct RangeOut {
    row_top: f64,
    range_m: Option<f64>,
    above_horizon: bool,
}

#[derive(Serialize)]
struct SizeOut {
    range_m: f64,
    width_m: f64,
    height_m: f64,
}

pub fn run(c: CameraCommand) -> miette::Result<ExitCode> {
    match c {
        CameraCommand::Calibrate(a) => super::calibrate::run(*a),
        CameraCommand::Range {
            camera,
            row,
            origin,
            json,
        } => {
            let (cam, warnings) = Camera::load(&camera)?;
            super::note_warnings(&warnings);
            if !row.is_finite() {
                // A malformed argument is a usage error (exit 2), as `--pose nan` is.
                return Err(super::usage(
                    "usage::row",
                    format!("--row {row} is not a finite number"),
                ));
            }
            let o = match origin {
                Origin::Top => RowOrigin::Top,
                Origin::Bottom => RowOrigin::Bottom,
            };
            let row_top = cam.row_from_top(row, o);
            // A row outside the frame is no pixel the camera has: a typo,
            // or a row of another camera.
            if !(0.0..=cam.height as f64).contains(&row_top) {
                return Err(super::usage_with_help(
                    "usage::row",
                    format!(
                        "the camera's rows run from 0 to {} ({}); rows from the bottom need --origin bottom",
                        cam.height,
                        match origin {
                            Origin::Top => "from the top",
                            Origin::Bottom => "from the bottom",
                        }
                    ),
                    format!(
                        "--row {} is outside the camera's {} x {} image",
                        super::number(row),
                        cam.width,
                        cam.height
                    ),
                ));
            }
            let range = cam.range_from_row(row_top);
            if json {
                let out = RangeOut {
                    row_top,
                    range_m: range,
                    above_horizon: range.is_none(),
                };
                outln!("{}", serde_json::to_string(&out).unwrap_or_default());
            } else {
                match range {
                    Some(r) => outln!("{r:.4} m"),
                    None => outln!("row {row} is at or above the horizon: no floor there"),
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        CameraCommand::Size {
            camera,
            range_m,
            px,
            json,
        } => {
            let (cam, warnings) = Camera::load(&camera)?;
            super::note_warnings(&warnings);
            let v = super::parse_numbers(&px, 2, "--px W,H")
                .map_err(|e| super::usage("usage::px", e.to_string()))?;
            if !(range_m.is_finite() && range_m > 0.0) || v.iter().any(|p| *p < 0.0) {
                return Err(super::usage(
                    "usage::size",
                    "range must be positive and pixel sizes non-negative",
                ));
            }
            // Beyond the far clip the model sees nothing, and no object is
            // larger than the frame it is seen in.
            if range_m > cam.far_m {
                return Err(super::usage(
                    "usage::size",
                    format!(
                        "--range-m {} is beyond the camera's far clip distance ({} m)",
                        super::number(range_m),
                        cam.far_m
                    ),
                ));
            }
            if v[0] > cam.width as f64 || v[1] > cam.height as f64 {
                return Err(super::usage(
                    "usage::size",
                    format!(
                        "--px {px} is larger than the camera's {} x {} image",
                        cam.width, cam.height
                    ),
                ));
            }
            let (w, h) = cam.size_at_range(range_m, v[0], v[1]);
            if !(w.is_finite() && h.is_finite()) {
                return Err(miette::miette!(
                    "the size ({w} x {h} m) is not finite: the input is too large"
                ));
            }
            if json {
                outln!(
                    "{}",
                    serde_json::to_string(&SizeOut {
                        range_m,
                        width_m: w,
                        height_m: h
                    })
                    .unwrap_or_default()
                );
            } else {
                outln!("{w:.4} m x {h:.4} m");
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
