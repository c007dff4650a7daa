//! `modelsight view` (the thesis's SHOWMODEL) and `modelsight overlay`
//! (CHANGEOVERLAY): the expected model view from a pose, as an image, as JSON,
//! or drawn over a camera frame.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use image::Rgb;
use miette::{IntoDiagnostic, WrapErr};
use modelsight::camera::Camera;
use modelsight::frames::{FramedPose, PoseFrame};
use modelsight::pipeline::{LoadedScene, SceneFiles};
use modelsight::thresholds::Thresholds;
use modelsight::view::render::{ObstaclesFile, Palette};
use modelsight::view::{ModelView, draw, model_view};
use modelsight::world::World;

use super::shown;

/// The world, camera and pose of one view.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// World file (RON).
    #[arg(long)]
    pub world: PathBuf,
    /// Camera file (RON).
    #[arg(long)]
    pub camera: PathBuf,
    /// Robot pose `X,Y,THETA_DEG` (may start with `-`).
    #[arg(long, allow_hyphen_values = true)]
    pub pose: String,
    /// Frame of the pose: `vision` (world units, heading from the world's
    /// heading_zero) or `robot` (metres, heading from +x).
    #[arg(long, value_enum, default_value_t = FrameArg::Vision)]
    pub frame: FrameArg,
    /// Thresholds file (RON); default: the thesis's Yamabico values.
    #[arg(long)]
    pub thresholds: Option<PathBuf>,
}

impl SceneArgs {
    /// The scene's files, with a palette and box obstacles if given.
    pub fn files<'a>(
        &'a self,
        palette: Option<&'a Path>,
        obstacles: Option<&'a Path>,
    ) -> SceneFiles<'a> {
        SceneFiles {
            world: &self.world,
            camera: &self.camera,
            thresholds: self.thresholds.as_deref(),
            palette,
            obstacles,
        }
    }

    /// The files this scene reads (for [`super::check_outputs`]).
    pub fn inputs(&self) -> Vec<&Path> {
        self.files(None, None).paths()
    }

    /// Every file a run reads, the camera's URDF too (what `--watch` watches).
    pub fn watched(&self, palette: Option<&Path>, obstacles: Option<&Path>) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = self
            .files(palette, obstacles)
            .paths()
            .iter()
            .map(|p| p.to_path_buf())
            .collect();
        v.extend(super::camera_urdf(&self.camera));
        v
    }
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum FrameArg {
    Vision,
    Robot,
}

#[derive(Debug, clap::Args)]
pub struct ViewArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Write the view as black lines on white (PNG).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Shade the visible floor region in the PNG: where an obstacle on the
    /// floor can have its base (what detection filters image lines by).
    #[arg(long)]
    pub floor_mask: bool,
    /// Write both line lists and the horizon as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Draw again on every save of a file read (world, camera and its URDF, thresholds).
    #[arg(long)]
    pub watch: bool,
}

#[derive(Debug, clap::Args)]
pub struct OverlayArgs {
    /// Camera image (PNG or JPEG) of the camera's size.
    pub image: PathBuf,
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output PNG.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Everything a view needs, loaded.
pub struct Loaded {
    pub world: World,
    pub camera: Camera,
    pub thresholds: Thresholds,
    pub palette: Palette,
    pub obstacles: Option<ObstaclesFile>,
    pub pose: FramedPose,
}

/// Load a scene through the library's loader ([`SceneFiles`]), showing
/// its warnings as notes, and parse the pose.
pub fn load(a: &SceneArgs) -> miette::Result<Loaded> {
    load_with(a, None, None)
}

/// [`load`] with a palette and box obstacles (`render`).
pub fn load_with(
    a: &SceneArgs,
    palette: Option<&Path>,
    obstacles: Option<&Path>,
) -> miette::Result<Loaded> {
    let scene = a.files(palette, obstacles).load()?;
    super::note_warnings(&scene.warnings);
    let LoadedScene {
        world,
        camera,
        thresholds,
        palette,
        obstacles,
        ..
    } = scene;
    let pose = parse_pose(&a.pose, a.frame, &world)?;
    Ok(Loaded {
        world,
        camera,
        thresholds,
        palette,
        obstacles,
        pose,
    })
}

/// A `--pose X,Y,THETA_DEG` in `frame` (usage errors for what is not one,
/// or for numbers no pose in `world` has).
pub fn parse_pose(text: &str, frame: FrameArg, world: &World) -> miette::Result<FramedPose> {
    let v = super::parse_numbers(text, 3, "--pose X,Y,THETA_DEG")
        .map_err(|e| super::usage("usage::pose", e.to_string()))?;
    let frame = match frame {
        FrameArg::Vision => PoseFrame::Vision,
        FrameArg::Robot => PoseFrame::Robot,
    };
    // Any angle is a heading, but one of 1e300 deg has no digits left for
    // where it points, and a position of 1e300 is nowhere: a typo or a unit
    // mistake.
    let (metres, unit) = match frame {
        PoseFrame::Vision => (world.units.metres(), world.units.name()),
        PoseFrame::Robot => (1.0, "m"),
    };
    modelsight::frames::check_pose_numbers(v[0], v[1], v[2], metres, unit).map_err(|e| {
        super::usage_with_help(
            "usage::pose",
            "give --pose as X,Y,THETA_DEG in the frame's units (vision: the world's; robot: metres) and degrees, e.g. `--pose 49,100,0`",
            format!("--pose {text}: {e}"),
        )
    })?;
    Ok(FramedPose {
        frame,
        x: v[0],
        y: v[1],
        theta_deg: v[2],
    })
}

pub fn compute(l: &Loaded) -> miette::Result<ModelView> {
    Ok(model_view(
        &l.world,
        &l.camera,
        l.pose,
        &l.thresholds.model_lines,
    )?)
}

pub fn write_png(path: &Path, img: &image::RgbImage) -> miette::Result<()> {
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .into_diagnostic()?;
    modelsight::output::write_atomic(path, &bytes)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", shown(path)))
}

/// `view`'s picture and JSON are the ideal pinhole image, whatever the
/// lens (`detect` undistorts image lines to match it); `overlay` draws
/// through the lens instead. Said once, so nobody lays the picture over a
/// distorted frame by hand.
fn warn_ideal_view(l: &Loaded, a: &SceneArgs) {
    if l.camera.distortion.is_some() {
        errln!(
            "note: {}: the view is the ideal (undistorted) pinhole image; `modelsight overlay` draws it through the lens onto a frame",
            shown(&a.camera)
        );
    }
}

pub fn run_view(a: ViewArgs) -> miette::Result<ExitCode> {
    let inputs = a.scene.inputs();
    super::check_outputs(&inputs, &[a.output.as_deref(), a.json.as_deref()])?;
    if a.watch {
        return super::watch::watch(|| a.scene.watched(None, None), || view_once(&a));
    }
    view_once(&a)
}

/// The view once.
fn view_once(a: &ViewArgs) -> miette::Result<ExitCode> {
    let l = load(&a.scene)?;
    warn_ideal_view(&l, &a.scene);
    let v = compute(&l)?;
    if let Some(p) = &a.output {
        let mut img = draw::show_model(&v);
        if a.floor_mask {
            let body = l.pose.body_in_world(&l.world).into_diagnostic()?;
            modelsight::view::floor::FloorRegion::of_view(&v, &l.world, &l.camera, body)
                .shade(&mut img);
        }
        write_png(p, &img)?;
    }
    if let Some(p) = &a.json {
        let text = serde_json::to_string_pretty(&v).into_diagnostic()?;
        modelsight::output::write_atomic(p, format!("{text}\n").as_bytes())
            .into_diagnostic()
            .wrap_err_with(|| format!("cannot write {}", shown(p)))?;
    }
    if a.output.is_none() && a.json.is_none() {
        outln!(
            "{} vertical and {} horizontal model lines; horizon row {:.2}{}",
            v.vertical.len(),
            v.horizontal.len(),
            v.horizon_row,
            if v.horizon_from_model {
                ""
            } else {
                " (default)"
            }
        );
    }
    Ok(ExitCode::SUCCESS)
}

pub fn run_overlay(a: OverlayArgs) -> miette::Result<ExitCode> {
    let mut inputs = a.scene.inputs();
    inputs.push(&a.image);
    super::check_outputs(&inputs, &[Some(&a.output)])?;
    let l = load(&a.scene)?;
    // The same checked decoder as `lines` and `detect` (size and memory
    // limits, 8-bit RGB, the camera's frame size).
    let img = modelsight::vision::load_rgb(&a.image, Some((l.camera.width, l.camera.height)))?;
    let v = compute(&l)?;
    let mut out = img;
    // Magenta: rare in building interiors, visible on grey and colour frames.
    // Through the lens: the lines land on the frame as it was taken.
    draw::draw_view(&mut out, &v, Some(&l.camera), Rgb([255, 0, 255]));
    write_png(&a.output, &out)?;
    Ok(ExitCode::SUCCESS)
}
