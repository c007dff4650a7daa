//! `modelsight render`: a shaded synthetic camera frame of the model's surfaces.

use std::path::PathBuf;
use std::process::ExitCode;

use modelsight::view::render::{Sensor, render, scene_with_boxes};

use super::view::{SceneArgs, load_with, write_png};

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Box obstacles on the floor (RON `Obstacles(units: .., boxes: [Box(..), ..])`).
    #[arg(long)]
    pub obstacles: Option<PathBuf>,
    /// Materials per class (RON `Palette(..)`); default: the Spanagel palette.
    #[arg(long)]
    pub palette: Option<PathBuf>,
    /// Gaussian sensor noise, standard deviation in grey levels.
    #[arg(long, default_value_t = 0.0)]
    pub noise: f64,
    /// Gaussian blur, standard deviation in pixels.
    #[arg(long, default_value_t = 0.0)]
    pub blur: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output PNG.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Render again on every save of a file read (world, camera and its URDF, palette, obstacles, thresholds).
    #[arg(long)]
    pub watch: bool,
}

pub fn run(a: RenderArgs) -> miette::Result<ExitCode> {
    let inputs = a
        .scene
        .files(a.palette.as_deref(), a.obstacles.as_deref())
        .paths();
    super::check_outputs(&inputs, &[Some(&a.output)])?;
    if !(a.noise.is_finite() && (0.0..=255.0).contains(&a.noise)) {
        return Err(super::usage(
            "usage::noise",
            format!("--noise {} must be between 0 and 255 grey levels", a.noise),
        ));
    }
    if !(a.blur.is_finite() && (0.0..=20.0).contains(&a.blur)) {
        return Err(super::usage(
            "usage::blur",
            format!("--blur {} must be between 0 and 20 px", a.blur),
        ));
    }
    if a.watch {
        let inputs = || {
            a.scene
                .watched(a.palette.as_deref(), a.obstacles.as_deref())
        };
        return super::watch::watch(inputs, || once(&a));
    }
    once(&a)
}

/// Render once.
fn once(a: &RenderArgs) -> miette::Result<ExitCode> {
    let l = load_with(&a.scene, a.palette.as_deref(), a.obstacles.as_deref())?;
    let scene = scene_with_boxes(&l.world, l.obstacles.as_ref());
    let body = l.pose.body_in_world(&l.world)?;
    let sensor = Sensor {
        noise_sigma: a.noise,
        blur_sigma_px: a.blur,
        seed: a.seed,
    };
    let img = render(&scene, &l.camera, body, &l.palette, &sensor);
    write_png(&a.output, &img)?;
    Ok(ExitCode::SUCCESS)
}
