//! `modelsight world plan W.ron -o plan.svg [--png] [--labels] [--pose X,Y,TH ...]`:
//! the world from above, to scale (see [`modelsight::world::plan`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use miette::{IntoDiagnostic, WrapErr};
use modelsight::view::render::Palette;
use modelsight::world::World;
use modelsight::world::plan::{FieldOfView, Frame, Plan, PlanOptions, rasterize};

use super::shown;
use super::view::FrameArg;

#[derive(Debug, Clone, clap::Args)]
pub struct PlanArgs {
    /// The RON world.
    pub world: PathBuf,
    /// Where to write the SVG (written whole or not at all).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write a PNG beside the SVG (same name, `.png`).
    #[arg(long)]
    pub png: bool,
    /// Name every instance.
    #[arg(long)]
    pub labels: bool,
    /// A robot pose `X,Y,THETA_DEG` to draw (repeat for more; may start with `-`).
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y,TH")]
    pub pose: Vec<String>,
    /// Frame of the poses: `vision` (world units, heading from the world's
    /// heading_zero) or `robot` (metres, heading from +x).
    #[arg(long, value_enum, default_value_t = FrameArg::Vision)]
    pub frame: FrameArg,
    /// The camera whose field of view is drawn at each pose (RON).
    #[arg(long)]
    pub camera: Option<PathBuf>,
    /// Colour obstacles by class from a render palette (RON).
    #[arg(long)]
    pub palette: Option<PathBuf>,
    /// Paper scale 1:N (default: the largest standard scale within 800 mm).
    #[arg(long)]
    pub scale: Option<f64>,
    /// Pixels per millimetre of paper in the PNG.
    #[arg(long, default_value_t = 4.0)]
    pub px_per_mm: f64,
    /// Re-draw on every save of a file read (world, camera and its URDF, palette).
    #[arg(long)]
    pub watch: bool,
}

/// How far the field of view is drawn: the range detection trusts (the
/// thesis's ten metres, `obstacles.max_trusted_range_m`).
fn fov_range_m() -> f64 {
    modelsight::thresholds::Thresholds::yamabico()
        .obstacles
        .max_trusted_range_m
}

impl PlanArgs {
    fn png_path(&self) -> Option<PathBuf> {
        self.png.then(|| self.output.with_extension("png"))
    }

    /// The files this command reads.
    pub fn inputs(&self) -> Vec<PathBuf> {
        let mut v = vec![self.world.clone()];
        v.extend(self.camera.clone());
        v.extend(self.camera.as_deref().and_then(super::camera_urdf));
        v.extend(self.palette.clone());
        v
    }
}

pub fn run(a: PlanArgs) -> miette::Result<ExitCode> {
    let inputs = a.inputs();
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    let png = a.png_path();
    super::check_outputs(&inputs, &[Some(&a.output), png.as_deref()])?;
    if png.as_deref() == Some(a.output.as_path()) {
        return Err(super::usage(
            "usage::output",
            "with --png, -o names the SVG (the PNG is written beside it as .png)",
        ));
    }
    if let Some(s) = a.scale
        && !(s.is_finite() && (1.0..=1.0e6).contains(&s))
    {
        return Err(super::usage(
            "usage::scale",
            format!("--scale {s} must be between 1 and 1000000 (1:N)"),
        ));
    }
    if !(a.px_per_mm.is_finite() && (0.1..=40.0).contains(&a.px_per_mm)) {
        return Err(super::usage(
            "usage::px_per_mm",
            format!("--px-per-mm {} must be between 0.1 and 40", a.px_per_mm),
        ));
    }
    if a.watch {
        let b = a.clone();
        return super::watch::watch(move || b.inputs(), move || once(&a));
    }
    once(&a)
}

/// Draw the plan once.
pub fn once(a: &PlanArgs) -> miette::Result<ExitCode> {
    let (world, warnings) = World::load(&a.world)?;
    super::note_warnings(&warnings);
    let camera = super::load_camera(a.camera.as_deref())?;
    let palette = a.palette.as_deref().map(Palette::load).transpose()?;
    let mut options = PlanOptions {
        labels: a.labels,
        scale: a.scale,
        ..PlanOptions::default()
    };
    if let Some(p) = &palette {
        for (class, m) in &p.classes {
            let (r, g, b) = m.color;
            options
                .class_colours
                .insert(class.clone(), format!("#{r:02x}{g:02x}{b:02x}"));
        }
    }
    let mut plan = Plan::new(&world, options);
    let fov = camera.as_ref().map(|c| FieldOfView {
        half_angle: (c.width as f64 / 2.0 / c.fx).atan(),
        range_m: fov_range_m(),
        forward_m: c.forward_m,
    });
    if !a.pose.is_empty() && camera.is_none() {
        errln!("note: no --camera: the poses are drawn without a field of view");
    }
    for (k, p) in a.pose.iter().enumerate() {
        let pose = super::view::parse_pose(p, a.frame, &world)?;
        let body = pose.body_in_world(&world).into_diagnostic()?;
        let label = format!("pose {} ({p})", k + 1);
        plan.robot(Frame::Vision, body, fov, Some(&label));
    }
    if !a.pose.is_empty() {
        plan.legend(
            "robot and its field of view",
            modelsight::world::plan::Style::line(modelsight::world::plan::colours::ROBOT, 0.35),
        );
    }
    let svg = plan.to_svg();
    modelsight::output::write_atomic(&a.output, svg.as_bytes())
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", shown(&a.output)))?;
    outln!("wrote {}", shown(&a.output));
    if let Some(png) = a.png_path() {
        let img = rasterize(&svg, a.px_per_mm)?;
        let mut bytes = Vec::new();
        img.write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .into_diagnostic()?;
        modelsight::output::write_atomic(&png, &bytes)
            .into_diagnostic()
            .wrap_err_with(|| format!("cannot write {}", shown(&png)))?;
        outln!("wrote {}", shown(&png));
    }
    Ok(ExitCode::SUCCESS)
}
