//! `modelsight render`: a shaded synthetic camera frame of the model's surfaces.

use std::path::PathBuf;
use std::process::ExitCode;

use modelsight::config::Document;
use modelsight::view::render::{ObstaclesFile, Palette, Sensor, render, scene_with_boxes};

use super::view::{SceneArgs, load, write_png};

/// The Spanagel palette shipped with modelsight, used when `--palette` is not given.
const DEFAULT_PALETTE: &str = include_str!("../../worlds/spanagel-palette.ron");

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
}

pub fn run(a: RenderArgs) -> miette::Result<ExitCode> {
    let mut inputs = a.scene.inputs();
    inputs.extend(a.obstacles.as_deref());
    inputs.extend(a.palette.as_deref());
    super::check_outputs(&inputs, &[Some(&a.output)])?;
    if !(a.noise.is_finite() && (0.0..=255.0).contains(&a.noise)) {
        return Err(miette::miette!(
            code = "usage::noise",
            "--noise {} must be between 0 and 255 grey levels",
            a.noise
        ));
    }
    if !(a.blur.is_finite() && (0.0..=20.0).contains(&a.blur)) {
        return Err(miette::miette!(
            code = "usage::blur",
            "--blur {} must be between 0 and 20 px",
            a.blur
        ));
    }
    let l = load(&a.scene)?;
    let palette = match &a.palette {
        Some(p) => Palette::load(p)?,
        None => Palette::from_document(&Document::from_text(
            "<built-in spanagel palette>",
            DEFAULT_PALETTE,
        ))?,
    };
    let obstacles = a
        .obstacles
        .as_deref()
        .map(ObstaclesFile::load)
        .transpose()?;
    let scene = scene_with_boxes(&l.world, obstacles.as_ref());
    let body = l.pose.body_in_world(&l.world)?;
    let sensor = Sensor {
        noise_sigma: a.noise,
        blur_sigma_px: a.blur,
        seed: a.seed,
    };
    let img = render(&scene, &l.camera, body, &palette, &sensor);
    write_png(&a.output, &img)?;
    Ok(ExitCode::SUCCESS)
}
