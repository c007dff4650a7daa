//! A shaded synthetic camera frame of the model's surfaces (and optional box
//! obstacles), for synthetic runs and detection accuracy tests.
//!
//! Geometry is exact: every face is clipped to the near plane in 3-D,
//! projected with the same pinhole as the model view, and a pixel belongs to
//! a face when the pixel's *centre* `(i + 0.5, j + 0.5)` lies inside the
//! face's projection (scanline spans of the convex projected polygon). Its
//! depth is the exact ray-plane intersection at that centre, and the nearest
//! face wins (a z-buffer). So a box's base edge, sides and top fall on the
//! pixels the pinhole model predicts, to the pixel-centre sampling.
//!
//! Shading (not physics): per-class colours from a [`Palette`] RON file;
//! emissive flat patches (the ceiling lights) are drawn at full colour and
//! each lights the scene as a point lamp `lamp_drop_m` below its centre,
//! with Lambert's cosine and a `1 / (1 + (d / falloff)^2)` fall-off, no
//! shadows. Then an optional Gaussian blur and Gaussian sensor noise from a
//! seeded generator, so the same inputs always give the same bytes.
//!
//! A camera with lens distortion gets a distorted frame: the ideal pinhole
//! image is rendered first, then every observed pixel samples it through
//! `Camera::undistort` (bilinear). Without distortion nothing changes.

use std::collections::BTreeMap;
use std::path::Path;

use image::{Rgb, RgbImage};
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::project::CameraView;
use super::scene::{Scene, SurfaceKind};
use super::visibility::clip_polygon;
use crate::camera::Camera;
use crate::config::{Document, FileKind, Issue, LoadError, RonFile};
use crate::frames::Pose2;
use crate::units::Units;
use crate::world::schema::Role;
use crate::world::{InstanceModel, PolygonModel, PolyhedronModel, World};

/// A palette file (`worlds/*-palette.ron`): materials per polyhedron class.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Palette", deny_unknown_fields)]
pub struct Palette {
    /// The palette's name.
    pub name: String,
    /// Fraction of a surface's colour shown with no lamp at all (0..1).
    pub ambient: f64,
    /// Scale of the lamps' diffuse light.
    pub lamp_gain: f64,
    /// Distance at which a lamp's light has fallen to half, metres.
    pub lamp_falloff_m: f64,
    /// How far below an emissive patch its point lamp hangs, metres (a lamp in
    /// the ceiling's own plane would light the ceiling edge-on, not at all).
    pub lamp_drop_m: f64,
    /// Colour of pixels that see no surface.
    pub background: (u8, u8, u8),
    /// Material of classes the palette does not name.
    pub default: Material,
    /// Materials by polyhedron class name.
    #[serde(default)]
    pub classes: BTreeMap<String, Material>,
}

/// A class's colours: `color` for walls and sides, optional `floor` and
/// `ceiling` colours for floors / prism bottoms and ceilings / prism tops.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Colour of walls and sides, RGB 0-255.
    pub color: (u8, u8, u8),
    #[serde(default)]
    pub(crate) floor: Option<(u8, u8, u8)>,
    #[serde(default)]
    pub(crate) ceiling: Option<(u8, u8, u8)>,
    /// Glows at its own colour and lights the scene (ceiling lights).
    #[serde(default)]
    pub(crate) emissive: bool,
}

/// An obstacles file: boxes standing on the floor.
///
/// ```ron
/// Obstacles(
///     units: inch,
///     boxes: [
///         // centre in the world's vision frame; size = (along yaw, across, height)
///         Box(name: "crate", class: "box", centre: (49.0, 300.0), size: (20.0, 16.0, 18.0), yaw_deg: 0.0),
///     ],
/// )
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Obstacles", deny_unknown_fields)]
pub struct ObstaclesFile {
    /// Unit of every length in the file.
    pub units: Units,
    /// The boxes.
    pub boxes: Vec<BoxObstacle>,
}

/// A box on the floor (z = 0), in the world's vision frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Box", deny_unknown_fields)]
pub struct BoxObstacle {
    /// The box's name (its instance name in the rendered scene).
    pub name: String,
    /// Palette class (default `box`).
    #[serde(default = "box_class")]
    pub class: String,
    /// Centre of the base, vision frame.
    pub centre: (f64, f64),
    /// (length along the yaw direction, width across it, height).
    pub size: (f64, f64, f64),
    /// Yaw of the length axis, degrees counter-clockwise from the vision +x axis.
    #[serde(default)]
    pub yaw_deg: f64,
}

fn box_class() -> String {
    "box".into()
}

/// Sensor effects, applied after shading: blur, then noise.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensor {
    /// Standard deviation of additive Gaussian noise, grey levels (0: none).
    pub noise_sigma: f64,
    /// Standard deviation of the Gaussian blur, pixels (0: none).
    pub blur_sigma_px: f64,
    /// Seed of the noise's random numbers: the same seed gives the same image.
    pub seed: u64,
}

/// Relative depth advantage of a flat patch over a coplanar surface.
const PATCH_BIAS: f64 = 1e-9;

/// Largest box side we accept, metres (a sanity bound on user input).
const MAX_BOX_M: f64 = 1000.0;

impl Palette {
    /// Read and check a palette file.
    pub fn load(path: &Path) -> Result<Palette, LoadError> {
        Palette::from_document(&Document::read(path)?)
    }

    /// A palette from its document's text, checked (its findings are all errors).
    pub fn from_document(doc: &Document) -> Result<Palette, LoadError> {
        // A palette's findings are all errors: a loaded one has no warnings.
        crate::config::load_document(doc, Path::new("")).map(|(p, _)| p)
    }

    fn material(&self, class: &str) -> &Material {
        self.classes.get(class).unwrap_or(&self.default)
    }
}

impl ObstaclesFile {
    /// Read and check the obstacles file at `path`.
    pub fn load(path: &Path) -> Result<ObstaclesFile, LoadError> {
        ObstaclesFile::from_document(&Document::read(path)?)
    }

    pub(crate) fn from_document(doc: &Document) -> Result<ObstaclesFile, LoadError> {
        // Every finding about boxes is an error: a loaded file has no warnings.
        crate::config::load_document(doc, Path::new("")).map(|(f, _)| f)
    }
}

impl RonFile for Palette {
    const KIND: FileKind = FileKind::Palette;
    type Raw = Palette;

    fn check(p: Palette, _base: &Path) -> (Option<Palette>, Vec<Issue>) {
        let mut issues = Vec::new();
        for (path, v, lo, hi) in [
            ("ambient", p.ambient, 0.0, 1.0),
            ("lamp_gain", p.lamp_gain, 0.0, 100.0),
            ("lamp_falloff_m", p.lamp_falloff_m, 1e-6, 1e4),
            ("lamp_drop_m", p.lamp_drop_m, 0.0, 100.0),
        ] {
            if !(v.is_finite() && v >= lo && v <= hi) {
                issues.push(
                    Issue::error(
                        "palette::out_of_range",
                        format!("`{path}` = {v} is outside {lo}..{hi}"),
                    )
                    .at(path, "out of range")
                    .help(format!("`{path}` lies between {lo} and {hi}")),
                );
            }
        }
        (Some(p), issues)
    }
}

impl RonFile for ObstaclesFile {
    const KIND: FileKind = FileKind::Obstacles;
    type Raw = ObstaclesFile;

    fn check(f: ObstaclesFile, _base: &Path) -> (Option<ObstaclesFile>, Vec<Issue>) {
        let m = f.units.metres();
        let mut issues = Vec::new();
        for (k, b) in f.boxes.iter().enumerate() {
            let all = [
                b.centre.0, b.centre.1, b.size.0, b.size.1, b.size.2, b.yaw_deg,
            ];
            let sizes_ok = [b.size.0, b.size.1, b.size.2]
                .iter()
                .all(|s| *s > 0.0 && s * m <= MAX_BOX_M);
            if !all.iter().all(|v| v.is_finite()) || !sizes_ok {
                issues.push(
                    Issue::error(
                        "obstacles::box",
                        format!("box `{}` has a bad centre, size or yaw", b.name),
                    )
                    .at(format!("boxes[{k}]"), "this box")
                    .help(format!(
                        "sizes are positive and at most {MAX_BOX_M} m; every number is finite"
                    )),
                );
            }
        }
        (Some(f), issues)
    }
}

/// Add box obstacles to a scene as solid prisms (`units` of the boxes' file).
pub fn add_boxes(scene: &mut Scene, boxes: &[BoxObstacle], units: Units) {
    let m = units.metres();
    for b in boxes {
        let (hl, hw) = (b.size.0 * m / 2.0, b.size.1 * m / 2.0);
        let outline = vec![[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]];
        let ph = PolyhedronModel {
            class: b.class.clone(),
            fixed: false,
            obstacle: true,
            polygons: vec![
                PolygonModel {
                    id: "bottom".into(),
                    z: 0.0,
                    role: Role::Floor,
                    convex: true,
                    vertices: outline.clone(),
                },
                PolygonModel {
                    id: "top".into(),
                    z: b.size.2 * m,
                    role: Role::Ceiling,
                    convex: true,
                    vertices: outline,
                },
            ],
            vertical_edges: (0..4).map(|i| ((0, i), (1, i))).collect(),
            ceilings: vec![(0, 1)],
        };
        let inst = InstanceModel {
            name: b.name.clone(),
            class: 0,
            position: [b.centre.0 * m, b.centre.1 * m, 0.0],
            pivot: [0.0, 0.0],
            rotation: b.yaw_deg.to_radians(),
        };
        scene.add_instance(&inst, &ph);
    }
}

/// The scene of a world with optional boxes.
pub fn scene_with_boxes(world: &World, obstacles: Option<&ObstaclesFile>) -> Scene {
    let mut scene = Scene::build(world);
    if let Some(o) = obstacles {
        add_boxes(&mut scene, &o.boxes, o.units);
    }
    scene
}

/// Which face each pixel sees and how far: the z-buffer pass.
#[derive(Debug, Clone)]
pub struct FaceBuffer {
    /// Image width, pixels (the buffer is row-major, `width` pixels a row).
    pub width: usize,
    pub(crate) height: usize,
    /// Face index per pixel (row-major), `u32::MAX` for none.
    pub face: Vec<u32>,
    /// Optical depth per pixel, metres (infinity for none).
    pub depth: Vec<f64>,
}

/// Rasterize every face of `scene` as seen by `view`.
pub fn rasterize(scene: &Scene, view: &CameraView) -> FaceBuffer {
    let (w, h) = (view.width as usize, view.height as usize);
    let mut buf = FaceBuffer {
        width: w,
        height: h,
        face: vec![u32::MAX; w * h],
        depth: vec![f64::INFINITY; w * h],
    };
    let frustum = view.frustum();
    let near = frustum[0];
    let mut poly: Vec<Vector3<f64>> = Vec::new();
    let mut px: Vec<(f64, f64)> = Vec::new();
    for (fi, f) in scene.faces.iter().enumerate() {
        poly.clear();
        poly.extend(f.vertices.iter().map(|p| view.to_optical(p)));
        if frustum
            .iter()
            .any(|hs| poly.iter().all(|p| hs.eval(p) < 0.0))
        {
            continue;
        }
        let clipped = clip_polygon(&poly, &near);
        if clipped.len() < 3 {
            continue;
        }
        // The face plane in optical coordinates: n . p + d = 0.
        let n = view.world_to_optical * f.normal;
        let d = f.offset + f.normal.dot(&view.centre.coords);
        if n.norm() == 0.0 || d.abs() < 1e-12 {
            continue; // degenerate, or seen edge-on
        }
        let patch = f.kind == SurfaceKind::Patch;
        px.clear();
        px.extend(clipped.iter().map(|p| view.project(p)));
        let ymin = px
            .iter()
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min)
            .max(0.0);
        let ymax = px
            .iter()
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max)
            .min(view.height);
        // Rows whose centre y = j + 0.5 lies in [ymin, ymax].
        let j0 = (ymin - 0.5).ceil().max(0.0) as usize;
        let j1 = ((ymax - 0.5).floor().min(view.height - 1.0)).max(-1.0);
        if j1 < 0.0 {
            continue;
        }
        let j1 = j1 as usize;
        let m = px.len();
        for j in j0..=j1 {
            let yc = j as f64 + 0.5;
            let (mut xl, mut xr) = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..m {
                let (a, b) = (px[k], px[(k + 1) % m]);
                if (a.1 <= yc && b.1 >= yc) || (b.1 <= yc && a.1 >= yc) {
                    if a.1 == b.1 {
                        xl = xl.min(a.0.min(b.0));
                        xr = xr.max(a.0.max(b.0));
                    } else {
                        let x = a.0 + (b.0 - a.0) * (yc - a.1) / (b.1 - a.1);
                        xl = xl.min(x);
                        xr = xr.max(x);
                    }
                }
            }
            if xl > xr {
                continue;
            }
            // Columns whose centre x = i + 0.5 lies in [xl, xr].
            let i0 = (xl - 0.5).ceil().max(0.0);
            let i1 = (xr - 0.5).floor().min(view.width - 1.0);
            if i1 < i0 {
                continue;
            }
            let ry = (yc - view.cy) / view.fy;
            for i in (i0 as usize)..=(i1 as usize) {
                let rx = (i as f64 + 0.5 - view.cx) / view.fx;
                let denom = n.x * rx + n.y * ry + n.z;
                if denom == 0.0 {
                    continue;
                }
                let z = -d / denom;
                if !(z >= view.near && z <= view.far) {
                    continue;
                }
                // A flat patch lies in the plane of the surface it is mounted
                // on (a light in the ceiling): it wins the tie.
                let z = if patch { z * (1.0 - PATCH_BIAS) } else { z };
                let at = j * w + i;
                if let (Some(dz), Some(fc)) = (buf.depth.get_mut(at), buf.face.get_mut(at))
                    && z < *dz
                {
                    *dz = z;
                    *fc = fi as u32;
                }
            }
        }
    }
    buf
}

/// A face's colour, whether it glows, and its normal on the camera's side.
type Look = ((u8, u8, u8), bool, Vector3<f64>);

/// Shade a face buffer into an image.
pub(crate) fn shade(
    scene: &Scene,
    view: &CameraView,
    buf: &FaceBuffer,
    palette: &Palette,
) -> RgbImage {
    // Lamps: the centres of emissive patches, a little below.
    let lamps: Vec<Point3<f64>> = scene
        .faces
        .iter()
        .filter(|f| {
            f.kind == SurfaceKind::Patch
                && scene
                    .instances
                    .get(f.instance)
                    .is_some_and(|i| palette.material(&i.class).emissive)
        })
        .map(|f| {
            let n = f.vertices.len().max(1) as f64;
            let c = f
                .vertices
                .iter()
                .fold(Vector3::zeros(), |s, p| s + p.coords)
                / n;
            Point3::from(c - Vector3::new(0.0, 0.0, palette.lamp_drop_m))
        })
        .collect();
    let optical_to_world = view.world_to_optical.transpose();
    let bg = palette.background;
    let mut img =
        RgbImage::from_pixel(buf.width as u32, buf.height as u32, Rgb([bg.0, bg.1, bg.2]));
    let falloff2 = palette.lamp_falloff_m * palette.lamp_falloff_m;
    // Per face, once: its colour, whether it glows, and its normal on the camera's side.
    let looks: Vec<Look> = scene
        .faces
        .iter()
        .map(|f| {
            let class = scene
                .instances
                .get(f.instance)
                .map_or("", |s| s.class.as_str());
            let mat = palette.material(class);
            let base = match f.kind {
                SurfaceKind::Floor => mat.floor.unwrap_or(mat.color),
                SurfaceKind::Ceiling => mat.ceiling.unwrap_or(mat.color),
                SurfaceKind::Wall | SurfaceKind::Patch => mat.color,
            };
            let side = f.normal.dot(&view.centre.coords) + f.offset;
            let n = if side >= 0.0 { f.normal } else { -f.normal };
            (base, mat.emissive, n)
        })
        .collect();
    for j in 0..buf.height {
        let ry = (j as f64 + 0.5 - view.cy) / view.fy;
        // Lighting is smooth within a face: it is computed at even columns and
        // shared by the odd column after it when that sees the same face.
        let mut last: (u32, f64) = (u32::MAX, 0.0);
        for i in 0..buf.width {
            let at = j * buf.width + i;
            let (Some(&fi), Some(&z)) = (buf.face.get(at), buf.depth.get(at)) else {
                continue;
            };
            let Some(&(base, emissive, n)) = looks.get(fi as usize) else {
                continue;
            };
            let light = if emissive {
                1.0
            } else if i % 2 == 1 && last.0 == fi {
                last.1
            } else {
                let ray = Vector3::new((i as f64 + 0.5 - view.cx) / view.fx, ry, 1.0);
                let p = view.centre + optical_to_world * (ray * z);
                let mut sum = 0.0;
                for l in &lamps {
                    let v = l - p;
                    let d2 = v.norm_squared();
                    let nv = n.dot(&v);
                    if nv > 0.0 && d2 > 0.0 {
                        sum += nv / (d2.sqrt() * (1.0 + d2 / falloff2));
                    }
                }
                let l = (palette.ambient + palette.lamp_gain * sum).min(1.0);
                last = (fi, l);
                l
            };
            let c = |v: u8| to_u8(v as f64 * light);
            img.put_pixel(i as u32, j as u32, Rgb([c(base.0), c(base.1), c(base.2)]));
        }
    }
    img
}

/// Render a frame: rasterize, shade, then the sensor's blur and noise.
pub fn render(
    scene: &Scene,
    camera: &Camera,
    body: Pose2,
    palette: &Palette,
    sensor: &Sensor,
) -> RgbImage {
    let mut img = if camera.distortion.is_some() {
        render_distorted(scene, camera, body, palette)
    } else {
        let view = CameraView::new(camera, body);
        let buf = rasterize(scene, &view);
        shade(scene, &view, &buf, palette)
    };
    if sensor.blur_sigma_px > 0.0 {
        img = gaussian_blur(&img, sensor.blur_sigma_px);
    }
    if sensor.noise_sigma > 0.0 {
        add_noise(&mut img, sensor.noise_sigma, sensor.seed);
    }
    img
}

/// Widest margin the ideal image may get around the frame, as a share of
/// the frame's side: a lens that needs more is no lens this renderer serves.
const MAX_DISTORTION_MARGIN: f64 = 0.5;

/// A frame through a lens with distortion: the ideal pinhole image is
/// rendered (with a margin wide enough to hold every pixel the lens brings
/// into the frame), and each observed pixel samples it, bilinearly, at its
/// centre's undistorted position ([`Camera::undistort`]). Blur and noise come
/// after, as sensor effects on the observed frame.
fn render_distorted(scene: &Scene, camera: &Camera, body: Pose2, palette: &Palette) -> RgbImage {
    let (w, h) = (camera.width as f64, camera.height as f64);
    // The frame's border, undistorted, bounds the ideal field it sees (barrel
    // distortion pushes it outward, pincushion pulls it in).
    let [x0, y0, x1, y1] = camera.ideal_bounds();
    let clamp = |m: f64, side: f64| m.clamp(0.0, MAX_DISTORTION_MARGIN * side).ceil() + 2.0;
    let (left, right) = (clamp(-x0, w), clamp(x1 - w, w));
    let (top, bottom) = (clamp(-y0, h), clamp(y1 - h, h));
    let mut view = CameraView::new(camera, body);
    view.cx += left;
    view.cy += top;
    view.width = w + left + right;
    view.height = h + top + bottom;
    view.bounds = [0.0, 0.0, view.width, view.height];
    let buf = rasterize(scene, &view);
    let ideal = shade(scene, &view, &buf, palette);
    let (iw, ih) = (ideal.width() as f64, ideal.height() as f64);
    let raw = ideal.as_raw();
    let stride = ideal.width() as usize * 3;
    RgbImage::from_fn(camera.width, camera.height, |i, j| {
        let (ux, uy) = camera.undistort(i as f64 + 0.5, j as f64 + 0.5);
        // Pixel (m, n) of the ideal image has its centre at (m + 0.5, n + 0.5).
        let (sx, sy) = (
            (ux + left - 0.5).clamp(0.0, iw - 1.0),
            (uy + top - 0.5).clamp(0.0, ih - 1.0),
        );
        let (mx, my) = (sx.floor(), sy.floor());
        let (fx, fy) = (sx - mx, sy - my);
        let (m0, n0) = (mx as usize, my as usize);
        let m1 = (m0 + 1).min(ideal.width() as usize - 1);
        let n1 = (n0 + 1).min(ideal.height() as usize - 1);
        let at = |m: usize, n: usize, c: usize| raw[n * stride + 3 * m + c] as f64;
        let mut out = [0u8; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let top_row = at(m0, n0, c) * (1.0 - fx) + at(m1, n0, c) * fx;
            let bottom_row = at(m0, n1, c) * (1.0 - fx) + at(m1, n1, c) * fx;
            *o = to_u8(top_row * (1.0 - fy) + bottom_row * fy);
        }
        Rgb(out)
    })
}

/// Separable Gaussian blur with clamped borders.
pub(crate) fn gaussian_blur(img: &RgbImage, sigma: f64) -> RgbImage {
    let r = (3.0 * sigma).ceil().clamp(1.0, 64.0) as usize;
    let kernel: Vec<f32> = (0..=2 * r)
        .map(|k| {
            let o = k as f64 - r as f64;
            (-(o * o) / (2.0 * sigma * sigma)).exp() as f32
        })
        .collect();
    let total: f32 = kernel.iter().sum();
    let kernel: Vec<f32> = kernel.iter().map(|k| k / total).collect();
    let (w, h) = (img.width() as usize, img.height() as usize);
    if w == 0 || h == 0 {
        return img.clone();
    }
    let src: Vec<f32> = img.as_raw().iter().map(|&v| v as f32).collect();
    let row = 3 * w;
    // Horizontal: each tap adds a shifted copy of the border-padded row.
    let mut tmp = vec![0f32; src.len()];
    let mut padded = vec![0f32; 3 * (w + 2 * r)];
    for (src_row, tmp_row) in src.chunks_exact(row).zip(tmp.chunks_exact_mut(row)) {
        for (k, px) in padded.chunks_exact_mut(3).enumerate() {
            let x = k.saturating_sub(r).min(w - 1);
            px.copy_from_slice(&src_row[3 * x..3 * x + 3]);
        }
        for (k, kw) in kernel.iter().enumerate() {
            for (o, p) in tmp_row.iter_mut().zip(&padded[3 * k..3 * k + row]) {
                *o += kw * p;
            }
        }
    }
    // Vertical: each tap adds a whole (border-clamped) row.
    let mut acc = vec![0f32; row];
    let mut out = vec![0u8; src.len()];
    for (y, out_row) in out.chunks_exact_mut(row).enumerate() {
        acc.iter_mut().for_each(|a| *a = 0.0);
        for (k, kw) in kernel.iter().enumerate() {
            let yy = (y + k).saturating_sub(r).min(h - 1);
            for (a, p) in acc.iter_mut().zip(&tmp[yy * row..yy * row + row]) {
                *a += kw * p;
            }
        }
        for (o, a) in out_row.iter_mut().zip(&acc) {
            *o = to_u8(*a as f64);
        }
    }
    RgbImage::from_raw(w as u32, h as u32, out).unwrap_or_else(|| img.clone())
}

/// Round to the nearest grey level in 0..=255 (half up). A cast, not
/// `f64::round`, which is a library call on baseline x86-64.
fn to_u8(v: f64) -> u8 {
    (v.clamp(0.0, 255.0) + 0.5) as u8
}

/// Add Gaussian noise (the same draw to R, G and B: a grey sensor's noise).
pub(crate) fn add_noise(img: &mut RgbImage, sigma: f64, seed: u64) {
    let mut rng = SplitMix64(seed);
    let mut spare: Option<f64> = None;
    for p in img.pixels_mut() {
        let g = match spare.take() {
            Some(g) => g,
            None => {
                let (a, b) = rng.gaussian_pair();
                spare = Some(b);
                a
            }
        };
        let n = g * sigma;
        for c in 0..3 {
            p[c] = to_u8(p[c] as f64 + n);
        }
    }
}

/// SplitMix64: tiny, fast and fully determined by its seed (also the
/// generator of synthetic runs' pose noise).
pub(crate) struct SplitMix64(pub(crate) u64);

impl SplitMix64 {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [-1, 1).
    fn signed_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// Two independent standard normals (Marsaglia's polar method).
    pub(crate) fn gaussian_pair(&mut self) -> (f64, f64) {
        loop {
            let (u, v) = (self.signed_unit(), self.signed_unit());
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let f = (-2.0 * s.ln() / s).sqrt();
                return (u * f, v * f);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_seeded_and_centred() {
        let mut a = RgbImage::from_pixel(64, 64, Rgb([128, 128, 128]));
        let mut b = a.clone();
        add_noise(&mut a, 5.0, 7);
        add_noise(&mut b, 5.0, 7);
        assert_eq!(a, b);
        let mean: f64 = a.pixels().map(|p| p[0] as f64).sum::<f64>() / 4096.0;
        let var: f64 = a
            .pixels()
            .map(|p| (p[0] as f64 - mean).powi(2))
            .sum::<f64>()
            / 4096.0;
        assert!((mean - 128.0).abs() < 0.5, "mean {mean}");
        assert!((var.sqrt() - 5.0).abs() < 0.3, "sigma {}", var.sqrt());
    }

    #[test]
    fn blur_keeps_flat_images_and_spreads_a_step() {
        let flat = RgbImage::from_pixel(20, 10, Rgb([90, 90, 90]));
        assert_eq!(gaussian_blur(&flat, 1.5), flat);
        let step = RgbImage::from_fn(20, 1, |x, _| {
            if x < 10 {
                Rgb([0, 0, 0])
            } else {
                Rgb([200, 200, 200])
            }
        });
        let out = gaussian_blur(&step, 1.0);
        // Symmetric about the step: pixels 9 and 10 sum to 200.
        assert_eq!(
            out.get_pixel(9, 0)[0] as u32 + out.get_pixel(10, 0)[0] as u32,
            200
        );
        assert!(out.get_pixel(9, 0)[0] > 0 && out.get_pixel(10, 0)[0] < 200);
    }
}
