//! `modelsight lines IMAGE...`: image lines (stage 1) for any 8-bit RGB images.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use miette::Diagnostic as _;
use modelsight::camera::Camera;
use modelsight::thresholds::Thresholds;
use modelsight::vision::noise_sigma;
use modelsight::vision::{
    ImageLine, LineExtractor, LineParams, Orientation, edge_image, gradient, grey, lines_overlay,
    load_rgb,
};
use serde::Serialize;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// PNG or JPEG images, 8-bit RGB, any size.
    #[arg(required = true)]
    pub images: Vec<PathBuf>,
    /// Thresholds file (default: the shipped Yamabico profile).
    #[arg(long)]
    pub thresholds: Option<PathBuf>,
    /// Camera file whose focal length turns the thresholds' angles of view
    /// into pixels (default: the thesis's camera, f = 1205.4 px).
    #[arg(long)]
    pub camera: Option<PathBuf>,
    /// Write every image's lines as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write an overlay PNG (grey frame, lines coloured by orientation). With
    /// several images, each gets `<stem>-<image stem>.png` beside this path.
    #[arg(short = 'o', long = "overlay")]
    pub overlay: Option<PathBuf>,
    /// Write the NTSC grey image (PNG), named like the overlay.
    #[arg(long)]
    pub grey: Option<PathBuf>,
    /// Write the Sobel gradient magnitude (PNG, 16-bit grey, magnitude x 16,
    /// saturating), named like the overlay.
    #[arg(long)]
    pub gradient: Option<PathBuf>,
    /// Write the thesis's "gradient image" (PNG: black above C1, white
    /// elsewhere), named like the overlay.
    #[arg(long)]
    pub edges: Option<PathBuf>,
}

#[derive(Serialize)]
struct Report<'a> {
    thresholds: &'a str,
    images: Vec<ImageReport>,
}

#[derive(Serialize)]
struct ImageReport {
    file: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    width: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    height: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    counts: Option<Counts>,
    #[serde(skip_serializing_if = "Option::is_none")]
    lines: Option<Vec<ImageLine>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<ErrorReport>,
}

#[derive(Serialize, Default)]
struct Counts {
    vertical: usize,
    horizontal: usize,
    diagonal: usize,
}

#[derive(Serialize)]
struct ErrorReport {
    code: String,
    message: String,
}

pub fn run(a: Args) -> miette::Result<ExitCode> {
    let thresholds = load_thresholds(&a)?;
    let paths = |o: &Option<PathBuf>| o.as_ref().map(|o| output_paths(o, &a.images));
    let views = ViewPaths {
        overlay: paths(&a.overlay),
        grey: paths(&a.grey),
        gradient: paths(&a.gradient),
        edges: paths(&a.edges),
    };
    let mut inputs: Vec<&Path> = a.images.iter().map(PathBuf::as_path).collect();
    inputs.extend(a.thresholds.as_deref());
    inputs.extend(a.camera.as_deref());
    let mut outputs: Vec<Option<&Path>> = vec![a.json.as_deref()];
    for paths in [&views.overlay, &views.grey, &views.gradient, &views.edges]
        .into_iter()
        .flatten()
    {
        outputs.extend(paths.iter().map(|p| Some(p.as_path())));
    }
    super::check_outputs(&inputs, &outputs)?;
    let mut ex = LineExtractor::new();
    let mut reports = Vec::new();
    let mut failed = 0usize;
    for (k, path) in a.images.iter().enumerate() {
        let file = super::shown(path);
        match load_rgb(path, None) {
            Err(e) => {
                failed += 1;
                errout!("{}", modelsight::output::render(&e));
                outln!("FAIL {file}: {e}");
                let code = e.code().map(|c| c.to_string()).unwrap_or_default();
                reports.push(ImageReport {
                    file,
                    width: None,
                    height: None,
                    counts: None,
                    lines: None,
                    error: Some(ErrorReport {
                        code,
                        message: e.to_string(),
                    }),
                });
            }
            Ok(img) => {
                // As the pipeline does: the edge thresholds follow the
                // image's own noise.
                let adapted = thresholds.for_noise(noise_sigma(&img));
                let lines = ex.lines_rgb(&img, &LineParams::from_thresholds(&adapted));
                let mut counts = Counts::default();
                for l in &lines {
                    match l.orientation {
                        Orientation::Vertical => counts.vertical += 1,
                        Orientation::Horizontal => counts.horizontal += 1,
                        Orientation::Diagonal => counts.diagonal += 1,
                    }
                }
                outln!(
                    "ok   {file}: {} lines ({} vertical, {} horizontal, {} diagonal)",
                    lines.len(),
                    counts.vertical,
                    counts.horizontal,
                    counts.diagonal
                );
                write_views(&views, k, &img, &lines, &adapted, &mut failed)?;
                reports.push(ImageReport {
                    file,
                    width: Some(img.width()),
                    height: Some(img.height()),
                    counts: Some(counts),
                    lines: Some(lines),
                    error: None,
                });
            }
        }
    }
    if let Some(j) = &a.json {
        let report = Report {
            thresholds: &thresholds.name,
            images: reports,
        };
        let mut text = serde_json::to_string_pretty(&report)
            .map_err(|e| miette::miette!("cannot encode JSON: {e}"))?;
        text.push('\n');
        write(j, text.as_bytes())?;
    }
    Ok(ExitCode::from(if failed > 0 {
        super::Exit::Invalid
    } else {
        super::Exit::Ok
    }))
}

/// The thresholds, sized for the camera (the thesis's without one).
fn load_thresholds(a: &Args) -> miette::Result<Thresholds> {
    let camera = match &a.camera {
        Some(p) => {
            let (c, warnings) = Camera::load(p)?;
            super::note_warnings(&warnings);
            c
        }
        None => Camera::thesis(),
    };
    let thresholds = match &a.thresholds {
        Some(p) => {
            let (t, warnings) = Thresholds::load(p)?;
            super::note_warnings(&warnings);
            t
        }
        None => Thresholds::shipped_file(),
    }
    .for_camera(&camera);
    Ok(thresholds)
}

/// The image views asked for, one path per image each.
struct ViewPaths {
    overlay: Option<Vec<PathBuf>>,
    grey: Option<Vec<PathBuf>>,
    gradient: Option<Vec<PathBuf>>,
    edges: Option<Vec<PathBuf>>,
}

/// Write image `k`'s views: its lines over it, grey, gradient magnitude,
/// edge pixels. A failed write is reported and counted in `failed`.
fn write_views(
    views: &ViewPaths,
    k: usize,
    img: &image::RgbImage,
    lines: &[ImageLine],
    adapted: &Thresholds,
    failed: &mut usize,
) -> miette::Result<()> {
    // A failed write is reported and counted; the batch goes on.
    let mut put = |out: &Path, bytes: miette::Result<Vec<u8>>| {
        if let Err(e) = bytes.and_then(|b| write(out, &b)) {
            errout!("{}", modelsight::output::render(e.as_ref()));
            *failed += 1;
        }
    };
    if let Some(out) = views.overlay.as_ref().and_then(|v| v.get(k)) {
        put(out, encode_png(&lines_overlay(img, lines).into()));
    }
    let g = grey(img);
    if let Some(out) = views.grey.as_ref().and_then(|v| v.get(k)) {
        put(out, encode_png(&g.clone().into()));
    }
    if views.gradient.is_some() || views.edges.is_some() {
        let gr = gradient(&g);
        if let Some(out) = views.gradient.as_ref().and_then(|v| v.get(k)) {
            let px: Vec<u16> = gr
                .magnitude
                .iter()
                .map(|m| (m * 16.0).round().min(u16::MAX as f32) as u16)
                .collect();
            let img16 =
                image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(gr.width, gr.height, px)
                    .ok_or_else(|| miette::miette!("internal: gradient image size"))?;
            put(out, encode_png(&img16.into()));
        }
        if let Some(out) = views.edges.as_ref().and_then(|v| v.get(k)) {
            put(
                out,
                encode_png(&edge_image(&gr, adapted.edges.gradient_magnitude_min).into()),
            );
        }
    }
    Ok(())
}

/// One overlay path per image: the given path itself for a single image,
/// else `<stem>-<image stem>.<ext>` (with `-<n>` added when stems repeat).
fn output_paths(o: &Path, images: &[PathBuf]) -> Vec<PathBuf> {
    if images.len() == 1 {
        return vec![o.to_path_buf()];
    }
    let stem = o
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "overlay".into());
    let ext = o
        .extension()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "png".into());
    let dir = o.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut seen = std::collections::BTreeSet::new();
    images
        .iter()
        .enumerate()
        .map(|(k, img)| {
            let s = img
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| format!("{k}"));
            let mut name = format!("{stem}-{s}.{ext}");
            if !seen.insert(name.clone()) {
                name = format!("{stem}-{s}-{k}.{ext}");
                seen.insert(name.clone());
            }
            dir.join(name)
        })
        .collect()
}

fn encode_png(img: &image::DynamicImage) -> miette::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| miette::miette!("cannot encode the overlay PNG: {e}"))?;
    Ok(bytes)
}

fn write(path: &Path, bytes: &[u8]) -> miette::Result<()> {
    modelsight::output::write_atomic(path, bytes)
        .map_err(|e| miette::miette!("cannot write {}: {e}", path.display()))
}
