//! The renderer's geometry against the pinhole formulas, and the CLI commands.

mod common;
use common::{camera, world};
use std::path::Path;

use assert_cmd::Command;
use modelsight::camera::Camera;
use modelsight::frames::FramedPose;
use modelsight::units::Units;
use modelsight::view::project::CameraView;
use modelsight::view::render::{BoxObstacle, add_boxes, rasterize};
use modelsight::view::scene::{Scene, SurfaceKind};

const IN: f64 = 0.0254;

/// Pixel of a point `fwd` ahead, `left` to the left and `up` above the camera
/// (metres), for a camera tilted down by `t`: optical x' = -left,
/// y' = -up cos t - fwd sin t, z' = fwd cos t - up sin t (written out here,
/// independently of the library).
fn pinhole(c: &Camera, fwd: f64, left: f64, up: f64) -> (f64, f64) {
    let t = c.tilt_down;
    let y = -up * t.cos() - fwd * t.sin();
    let z = fwd * t.cos() - up * t.sin();
    (c.cx - c.fx * left / z, c.cy + c.fy * y / z)
}

#[test]
fn a_box_lands_on_the_pixels_the_pinhole_predicts() {
    let w = world();
    let c = camera();
    // A 16 x 20 x 18 in box centred on the hall's centre line, 290 in ahead of the camera.
    let mut scene = Scene::build(&w);
    let b = BoxObstacle {
        name: "crate".into(),
        class: "box".into(),
        centre: (49.0, 400.0),
        size: (16.0, 20.0, 18.0),
        yaw_deg: 0.0,
    };
    add_boxes(&mut scene, &[b], Units::Inch);
    let body = FramedPose::vision(49.0, 100.0, 0.0)
        .body_in_world(&w)
        .unwrap_or_else(|e| panic!("{e}"));
    let buf = rasterize(&scene, &CameraView::new(&c, body));
    let what = |i: usize, j: usize| -> (String, Option<SurfaceKind>) {
        let id = buf.face.get(j * buf.width + i).copied().unwrap_or(u32::MAX);
        match scene.faces.get(id as usize) {
            Some(f) => (
                scene
                    .instances
                    .get(f.instance)
                    .map(|s| s.name.clone())
                    .unwrap_or_default(),
                Some(f.kind),
            ),
            None => (String::new(), None),
        }
    };
    let h = c.height_m;
    let (near, far, top) = (290.0 * IN, 310.0 * IN, 18.0 * IN - h);
    // Column 323 (centre 323.5) crosses the box's front face.
    let col = 323usize;
    // Base edge: a pixel belongs to the front face when its centre is at or above the edge.
    let (_, v_base) = pinhole(&c, near, 0.0, -h);
    let j = (v_base - 0.5).floor() as usize;
    assert_eq!(
        what(col, j),
        ("crate".to_string(), Some(SurfaceKind::Wall)),
        "row {j} above the base edge {v_base}"
    );
    assert_eq!(
        what(col, j + 1),
        ("hallway".to_string(), Some(SurfaceKind::Floor)),
        "row {} below the base edge {v_base}",
        j + 1
    );
    // Front top edge: the top face above it, the front face below.
    let (_, v_front_top) = pinhole(&c, near, 0.0, top);
    let j = (v_front_top - 0.5).ceil() as usize;
    assert_eq!(what(col, j), ("crate".to_string(), Some(SurfaceKind::Wall)));
    assert_eq!(
        what(col, j - 1),
        ("crate".to_string(), Some(SurfaceKind::Ceiling))
    );
    // Back top edge: the box's silhouette seen from above.
    let (_, v_back_top) = pinhole(&c, far, 0.0, top);
    let j = (v_back_top - 0.5).ceil() as usize;
    assert_eq!(
        what(col, j),
        ("crate".to_string(), Some(SurfaceKind::Ceiling))
    );
    assert_ne!(what(col, j - 1).0, "crate");
    // Left side: the front-left vertical edge (x = 41 in, 8 in left of the camera).
    let (u0, v0) = pinhole(&c, near, 8.0 * IN, -h);
    let (u1, v1) = pinhole(&c, near, 8.0 * IN, top);
    let row = ((v0 + v1) / 2.0).floor() as usize;
    let yc = row as f64 + 0.5;
    let u = u0 + (u1 - u0) * (yc - v0) / (v1 - v0);
    let i = (u - 0.5).ceil() as usize;
    assert_eq!(
        what(i, row).0,
        "crate",
        "column {i} right of the left edge {u}"
    );
    assert_ne!(
        what(i - 1, row).0,
        "crate",
        "column {} left of the left edge {u}",
        i - 1
    );
    // Right side (x = 57 in): symmetric about the principal point's column.
    let (u2, v2) = pinhole(&c, near, -8.0 * IN, -h);
    let (u3, v3) = pinhole(&c, near, -8.0 * IN, top);
    let u = u2 + (u3 - u2) * (yc - v2) / (v3 - v2);
    let i = (u - 0.5).floor() as usize;
    assert_eq!(
        what(i, row).0,
        "crate",
        "column {i} left of the right edge {u}"
    );
    assert_ne!(
        what(i + 1, row).0,
        "crate",
        "column {} right of the right edge {u}",
        i + 1
    );
}

fn bin() -> Command {
    Command::cargo_bin("modelsight").unwrap_or_else(|e| panic!("{e}"))
}

/// `modelsight view` of the Spanagel hall from its centre line, 100 in in, looking down it.
fn view_down_the_hall() -> Command {
    let mut c = bin();
    c.args([
        "view",
        "--world",
        "worlds/spanagel-5th.ron",
        "--camera",
        "cameras/yamabico-jvc.ron",
        "--pose",
        "49,100,0",
    ]);
    c
}

#[test]
fn view_writes_png_and_json_and_render_is_reproducible() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let png = dir.path().join("view.png");
    let json = dir.path().join("lines.json");
    view_down_the_hall()
        .arg("-o")
        .arg(&png)
        .arg("--json")
        .arg(&json)
        .assert()
        .success();
    let img = image::open(&png)
        .unwrap_or_else(|e| panic!("{e}"))
        .to_rgb8();
    assert_eq!((img.width(), img.height()), (646, 486));
    let text = std::fs::read_to_string(&json).unwrap_or_else(|e| panic!("{e}"));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
    assert!(v["vertical"].as_array().is_some_and(|a| !a.is_empty()));
    assert!(v["horizontal"].as_array().is_some_and(|a| !a.is_empty()));
    assert!(v["horizon_row"].as_f64().is_some());
    // Negative pose values, robot frame.
    bin()
        .args([
            "view",
            "--world",
            "worlds/spanagel-5th.ron",
            "--camera",
            "cameras/yamabico-jvc.ron",
            "--frame",
            "robot",
            "--pose",
            "-1,-2,-30",
        ])
        .assert()
        .success();
    let render = |name: &str| {
        let out = dir.path().join(name);
        bin()
            .args([
                "render",
                "--world",
                "worlds/spanagel-5th.ron",
                "--camera",
                "cameras/yamabico-jvc.ron",
                "--pose",
                "49,100,0",
            ])
            .args([
                "--obstacles",
                "tests/data/boxes.ron",
                "--noise",
                "4",
                "--blur",
                "0.8",
                "--seed",
                "9",
                "-o",
            ])
            .arg(&out)
            .assert()
            .success();
        std::fs::read(&out).unwrap_or_else(|e| panic!("{e}"))
    };
    assert_eq!(render("a.png"), render("b.png"));
    // Overlay of a rendered frame; a frame of the wrong size is refused.
    let frame = dir.path().join("a.png");
    bin()
        .arg("overlay")
        .arg(&frame)
        .args([
            "--world",
            "worlds/spanagel-5th.ron",
            "--camera",
            "cameras/yamabico-jvc.ron",
            "--pose",
            "49,100,0",
            "-o",
        ])
        .arg(dir.path().join("over.png"))
        .assert()
        .success();
    let small = dir.path().join("small.png");
    image::RgbImage::new(10, 10)
        .save(&small)
        .unwrap_or_else(|e| panic!("{e}"));
    bin()
        .arg("overlay")
        .arg(&small)
        .args([
            "--world",
            "worlds/spanagel-5th.ron",
            "--camera",
            "cameras/yamabico-jvc.ron",
            "--pose",
            "49,100,0",
            "-o",
        ])
        .arg(dir.path().join("over2.png"))
        .assert()
        .failure()
        .stderr(predicates::str::contains("10 x 10"));
}

/// Golden image, looked at by a person: the hall from (49, 100) looking down
/// it (door jambs, headers, lights, the elevator lobby and its bulletin board
/// on the right, the end wall in the distance).
#[test]
fn view_matches_the_golden_image() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let png = dir.path().join("view.png");
    view_down_the_hall().arg("-o").arg(&png).assert().success();
    let got = image::open(&png)
        .unwrap_or_else(|e| panic!("{e}"))
        .to_rgb8();
    let want = image::open("tests/data/golden/view-49-100-0.png")
        .unwrap_or_else(|e| panic!("{e}"))
        .to_rgb8();
    let differ = got
        .pixels()
        .zip(want.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(differ, 0, "{differ} pixels differ from the golden view");
}

/// Two independent hidden-surface methods agree: every visible model line
/// (exact object-space removal) lies on surfaces the z-buffer sees, i.e. near
/// each of its points the renderer finds nothing much nearer than the line.
/// (`SHOW_BAD=1` prints the points that fail.)
#[test]
fn visible_lines_agree_with_the_z_buffer() {
    use modelsight::view::visible_lines;
    use nalgebra::Vector3;
    let w = world();
    let c = camera();
    let scene = Scene::build(&w);
    let r = c.robot_to_optical();
    let cam = Vector3::new(c.forward_m, c.lateral_m, c.height_m);
    for (x, y, th) in [
        (49.0, 100.0, 0.0),
        (80.0, 600.0, 33.0),
        (20.0, 1400.0, -40.0),
        (90.0, 300.0, -80.0),
    ] {
        let body = FramedPose::vision(x, y, th)
            .body_in_world(&w)
            .unwrap_or_else(|e| panic!("{e}"));
        let view = CameraView::new(&c, body);
        let buf = rasterize(&scene, &view);
        let (mut checked, mut bad) = (0usize, 0usize);
        for l in visible_lines(&scene, &c, body)
            .iter()
            .filter(|l| l.length_px > 6.0)
        {
            let n = (l.length_px / 2.0) as usize;
            for k in 1..n {
                let s = k as f64 / n as f64;
                let p = r * (l.p1_robot.coords + (l.p2_robot.coords - l.p1_robot.coords) * s - cam);
                let (u, v) = (c.cx + c.fx * p.x / p.z, c.cy + c.fy * p.y / p.z);
                // Skip points within 2 px of the line's ends (where an occluder begins).
                let d1 = (u - l.p1.x).hypot(v - l.p1.y);
                let d2 = (u - l.p2.x).hypot(v - l.p2.y);
                if d1 < 2.0 || d2 < 2.0 || u < 2.0 || v < 2.0 || u > 644.0 || v > 484.0 {
                    continue;
                }
                let (i, j) = (u as usize, v as usize);
                let pw = view.centre + view.world_to_optical.transpose() * p;
                // A neighbour sees something no nearer than the line, or a
                // face whose plane holds the line's point (at a concave corner
                // the adjoining wall, seen at a grazing angle, is nearer).
                let mut ok = false;
                for jj in j - 1..=j + 1 {
                    for ii in i - 1..=i + 1 {
                        let at = jj * buf.width + ii;
                        let depth = buf.depth.get(at).copied().unwrap_or(f64::INFINITY);
                        let on_plane = buf
                            .face
                            .get(at)
                            .and_then(|&f| scene.faces.get(f as usize))
                            .is_some_and(|f| (f.normal.dot(&pw.coords) + f.offset).abs() < 1e-3);
                        ok |= depth >= p.z * (1.0 - 1e-3) || on_plane;
                    }
                }
                checked += 1;
                if !ok {
                    bad += 1;
                    if std::env::var_os("SHOW_BAD").is_some() {
                        eprintln!(
                            "bad {:?} {}/{} at ({u:.1},{v:.1}) z {:.4}",
                            l.source.instance, l.source.polygon, l.source.vertex, p.z
                        );
                    }
                }
            }
        }
        assert!(checked > 500, "pose {x},{y},{th}: only {checked} samples");
        assert!(
            bad * 100 <= checked,
            "pose {x},{y},{th}: {bad} of {checked} line points are behind a rendered surface"
        );
    }
}

#[test]
fn render_survives_odd_poses() {
    use modelsight::view::render::{Palette, Sensor, render};
    let w = world();
    // A small camera keeps the debug build quick: same optics scaled by 1/8.
    let mut c = camera();
    c.width = 81;
    c.height = 61;
    c.fx /= 8.0;
    c.fy /= 8.0;
    c.cx /= 8.0;
    c.cy /= 8.0;
    let palette =
        Palette::load(Path::new("worlds/spanagel-palette.ron")).unwrap_or_else(|e| panic!("{e:?}"));
    let scene = Scene::build(&w);
    let cm = 1.0 / 2.54;
    for (x, y, th) in [
        (-500.0, 100.0, -90.0),
        (98.0 - cm, 1000.0, -90.0),
        (0.0, 1000.0, 0.0),
        (49.0, 2351.2 - cm, 0.0),
        (-3.55, 731.0, 90.0),
    ] {
        let body = FramedPose::vision(x, y, th)
            .body_in_world(&w)
            .unwrap_or_else(|e| panic!("{e}"));
        let img = render(
            &scene,
            &c,
            body,
            &palette,
            &Sensor {
                noise_sigma: 2.0,
                blur_sigma_px: 1.0,
                seed: 3,
            },
        );
        assert_eq!((img.width(), img.height()), (81, 61));
    }
}
