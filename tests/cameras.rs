//! Detection with any camera a RON file describes (issue 33): the thesis's
//! camera, a wide barrel lens on a tall mount tilted 8 deg down
//! (`cameras/wide-80.ron`) and a narrow long lens low and level
//! (`cameras/narrow-50.ron`), all with the one shipped thresholds file
//! (`cameras/yamabico-thresholds.ron`, angles and metres turned into each
//! camera's pixels at load). Frames are rendered through each camera
//! (lens included) from the Spanagel model with boxes; every box must be
//! found and ranged from the geometry alone (the front face's distance),
//! and a box in the robot's path must never give "no path alteration".

mod common;
use common::repo;

use image::RgbImage;
use modelsight::camera::Camera;
use modelsight::detect::{Decision, IsolationMethod};
use modelsight::frames::FramedPose;
use modelsight::pipeline::{Setup, run_frame};
use modelsight::thresholds::Thresholds;
use modelsight::view::render::{ObstaclesFile, Sensor, render, scene_with_boxes};
use modelsight::view::scene::Scene;
use modelsight::world::World;

const INCH: f64 = 0.0254;
/// On the hall's centre line, looking down the hall (+y).
const ROBOT: (f64, f64) = (49.0, 100.0);

fn camera(name: &str) -> Camera {
    Camera::load(&repo(&format!("cameras/{name}.ron")))
        .unwrap()
        .0
}

/// The shipped thresholds file as written (angles, metres), not yet sized
/// for any camera: the pipeline sizes it for the camera it runs with.
fn shipped() -> Thresholds {
    Thresholds::load(&repo("cameras/yamabico-thresholds.ron"))
        .unwrap()
        .0
}

/// A box ahead of the robot: `range_m` to its front face, its centre
/// `left_m` left of the robot's centre line, `size` (width, depth, height)
/// in inches.
struct Placed {
    range_m: f64,
    left_m: f64,
    size: (f64, f64, f64),
}

fn obstacles(boxes: &[Placed]) -> ObstaclesFile {
    let text = boxes
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let x = ROBOT.0 - b.left_m / INCH;
            let y = ROBOT.1 + b.range_m / INCH + b.size.1 / 2.0;
            format!(
                "Box(name: \"b{k}\", centre: ({x}, {y}), size: ({}, {}, {})),",
                b.size.0, b.size.1, b.size.2
            )
        })
        .collect::<String>();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("boxes.ron");
    std::fs::write(&p, format!("Obstacles(units: inch, boxes: [{text}])")).unwrap();
    ObstaclesFile::load(&p).unwrap()
}

fn frame(world: &World, cam: &Camera, boxes: &ObstaclesFile, seed: u64) -> RgbImage {
    let pose = FramedPose::vision(ROBOT.0, ROBOT.1, 0.0);
    render(
        &scene_with_boxes(world, Some(boxes)),
        cam,
        pose.body_in_world(world).unwrap(),
        &common::palette(),
        &Sensor {
            noise_sigma: 2.0,
            blur_sigma_px: 0.5,
            seed,
        },
    )
}

/// Render each frame's boxes through `cam`, detect with the shipped
/// thresholds (pose refined, as `detect` and `run` do), and check every
/// box: one obstacle within 2% of its range and 2 cm of its width and
/// height, no other obstacle, and a shift whenever a box is in the path.
fn check_camera(name: &str, frames: &[&[Placed]]) {
    let world = common::world();
    let scene = Scene::build(&world);
    let cam = camera(name);
    let thresholds = shipped();
    for (k, boxes) in frames.iter().enumerate() {
        let file = obstacles(boxes);
        let img = frame(&world, &cam, &file, 40 + k as u64);
        let setup = Setup {
            world: &world,
            scene: &scene,
            camera: &cam,
            thresholds: &thresholds,
            method: IsolationMethod::MultiObject,
            refine: true,
            explain: false,
        };
        let pose = FramedPose::vision(ROBOT.0, ROBOT.1, 0.0);
        let report = run_frame(&setup, pose, &img, "rendered").unwrap().0;
        let d = &report.detections;
        let found: Vec<_> = d
            .obstacles
            .iter()
            .map(|o| (o.range_m, o.width_m, o.height_m, o.near))
            .collect();
        let what = format!("{name} frame {k}: found {found:?}");
        assert!(report.trust.unknown.is_none(), "{what}: {:?}", report.trust);
        assert_eq!(d.obstacles.len(), boxes.len(), "{what}");
        for b in boxes.iter() {
            let o = d
                .obstacles
                .iter()
                .min_by(|a, c| {
                    (a.range_m - b.range_m)
                        .abs()
                        .total_cmp(&(c.range_m - b.range_m).abs())
                })
                .unwrap();
            assert!(
                ((o.range_m - b.range_m) / b.range_m).abs() < 0.02,
                "range {:.3} vs {:.3}: {what}",
                o.range_m,
                b.range_m
            );
            assert!(
                (o.width_m - b.size.0 * INCH).abs() < 0.02,
                "width {:.3} vs {:.3}: {what}",
                o.width_m,
                b.size.0 * INCH
            );
            assert!(
                (o.height_m - b.size.2 * INCH).abs() < 0.02,
                "height {:.3} vs {:.3}: {what}",
                o.height_m,
                b.size.2 * INCH
            );
            let centre = (o.lateral_left_m + o.lateral_right_m) / 2.0;
            assert!(
                (centre - b.left_m).abs() < 0.05,
                "lateral {centre:.3}: {what}"
            );
        }
        let in_path = boxes
            .iter()
            .any(|b| (b.left_m).abs() < b.size.0 * INCH / 2.0 + 0.3 && b.range_m <= 9.0);
        if in_path {
            assert_ne!(d.avoidance.decision, Decision::NoChange, "{what}");
        }
    }
}

const SMALL: (f64, f64, f64) = (16.0, 12.0, 14.0);
const TALL: (f64, f64, f64) = (14.0, 12.0, 24.0);

#[test]
fn the_thesis_camera_finds_boxes_from_3_to_9_m() {
    check_camera(
        "yamabico-jvc",
        &[
            &[
                Placed {
                    range_m: 4.0,
                    left_m: 0.35,
                    size: SMALL,
                },
                Placed {
                    range_m: 7.5,
                    left_m: -0.3,
                    size: TALL,
                },
            ],
            &[Placed {
                range_m: 9.0,
                left_m: 0.0,
                size: SMALL,
            }],
        ],
    );
}

#[test]
fn a_wide_distorting_lens_on_a_tall_tilted_mount_finds_boxes_from_2_to_9_m() {
    check_camera(
        "wide-80",
        &[
            &[
                Placed {
                    range_m: 2.5,
                    left_m: 0.4,
                    size: SMALL,
                },
                Placed {
                    range_m: 6.0,
                    left_m: -0.35,
                    size: TALL,
                },
            ],
            // Far out toward the side of the frame, where the lens bends most.
            &[
                Placed {
                    range_m: 3.5,
                    left_m: -0.75,
                    size: SMALL,
                },
                Placed {
                    range_m: 9.0,
                    left_m: 0.1,
                    size: SMALL,
                },
            ],
        ],
    );
}

/// 8 deg down, a plumb line 440 px left of the principal point leans
/// about 4.9 deg in the image (`Camera::plumb_direction_for`), past the
/// 4 deg a vertical line may deviate: the outer side of a box near the
/// left wall, 2 m out, is a vertical edge only measured against the plumb
/// line through it, not against the image's columns.
#[test]
fn a_tilted_mount_finds_a_box_whose_sides_lean_toward_the_frame_s_edge() {
    check_camera(
        "wide-80",
        &[&[Placed {
            range_m: 2.0,
            left_m: 0.95,
            size: SMALL,
        }]],
    );
}

#[test]
fn a_narrow_level_lens_low_on_the_robot_finds_boxes_from_4_to_9_m() {
    check_camera(
        "narrow-50",
        &[
            &[
                Placed {
                    range_m: 4.0,
                    left_m: -0.3,
                    size: SMALL,
                },
                Placed {
                    range_m: 8.0,
                    left_m: 0.35,
                    size: TALL,
                },
            ],
            &[Placed {
                range_m: 9.5,
                left_m: 0.0,
                size: SMALL,
            }],
        ],
    );
}

/// The model view covers what the barrel lens sees: lines run past the
/// ideal image's corners, every one lies inside the frame once distorted,
/// and the floor-wall lines reach the frame's left and right borders.
#[test]
fn the_model_view_of_a_barrel_lens_reaches_the_frames_borders() {
    let world = common::world();
    let cam = camera("wide-80");
    let pose = FramedPose::vision(ROBOT.0, ROBOT.1, 0.0);
    let t = shipped().for_camera(&cam);
    let v = modelsight::view::model_view(&world, &cam, pose, &t.model_lines).unwrap();
    let (w, h) = (cam.width as f64, cam.height as f64);
    let all: Vec<_> = v.vertical.iter().chain(&v.horizontal).collect();
    let beyond = all
        .iter()
        .filter(|l| {
            [l.p1, l.p2]
                .iter()
                .any(|p| p.x < -1.0 || p.x > w + 1.0 || p.y > h + 1.0)
        })
        .count();
    assert!(beyond > 0, "no line past the ideal image");
    for l in &all {
        for p in cam.observed_polyline(l.p1, l.p2) {
            assert!(
                p.x > -0.01 && p.x < w + 0.01 && p.y > -0.01 && p.y < h + 0.01,
                "{p:?} of {l:?} off the frame"
            );
        }
    }
    // The ends past the ideal image that the footprint cut land on the
    // frame's border once distorted (a floor line leaving through the
    // bottom, a ceiling line through the top).
    let on_border = all
        .iter()
        .flat_map(|l| [l.p1, l.p2])
        .filter(|p| p.x < 0.0 || p.x > w || p.y < 0.0 || p.y > h)
        .filter(|p| {
            let (x, y) = cam.distort(p.x, p.y);
            x.abs() < 0.5 || (x - w).abs() < 0.5 || y.abs() < 0.5 || (y - h).abs() < 0.5
        })
        .count();
    assert!(
        on_border >= 2,
        "{on_border} line ends on the frame's border"
    );
    // Without the lens the same lines would have stopped at the ideal
    // rectangle: the ideal view of a pinhole camera with the same
    // intrinsics has no point outside it.
    let pinhole = Camera {
        distortion: None,
        ..cam.clone()
    };
    let p = modelsight::view::model_view(&world, &pinhole, pose, &t.model_lines).unwrap();
    assert!(
        p.vertical.iter().chain(&p.horizontal).all(|l| [l.p1, l.p2]
            .iter()
            .all(|q| q.x > -1e-6 && q.x < w + 1e-6 && q.y > -1e-6 && q.y < h + 1e-6))
    );
}

/// `overlay` draws the model through the lens: on a frame rendered through
/// the wide lens, the drawn floor-wall lines fall on the frame's own edges
/// (the rendered wall foot), not tens of pixels inside them.
#[test]
fn overlay_draws_the_model_through_the_lens() {
    let world = common::world();
    let cam = camera("wide-80");
    let pose = FramedPose::vision(ROBOT.0, ROBOT.1, 0.0);
    let t = shipped().for_camera(&cam);
    let v = modelsight::view::model_view(&world, &cam, pose, &t.model_lines).unwrap();
    let mut drawn = RgbImage::new(cam.width, cam.height);
    modelsight::view::draw::draw_view(&mut drawn, &v, Some(&cam), image::Rgb([255, 255, 255]));
    let mut ideal = RgbImage::new(cam.width, cam.height);
    modelsight::view::draw::draw_view(&mut ideal, &v, None, image::Rgb([255, 255, 255]));
    // Each model line's ideal end near a corner, distorted, is where the
    // through-lens drawing has it, and the ideal drawing is far from there.
    let lit = |img: &RgbImage, x: f64, y: f64, r: i64| {
        let (cx, cy) = (x.round() as i64, y.round() as i64);
        (-r..=r).any(|dy| {
            (-r..=r).any(|dx| {
                let (px, py) = (cx + dx, cy + dy);
                px >= 0
                    && py >= 0
                    && (px as u32) < img.width()
                    && (py as u32) < img.height()
                    && img.get_pixel(px as u32, py as u32).0[0] > 0
            })
        })
    };
    let (mut checked, mut ideal_misses) = (0, 0);
    for l in v.horizontal.iter().filter(|l| l.length_px > 100.0) {
        // A point a quarter along the line, in the frame.
        let q = modelsight::pixel::Pixel {
            x: l.p1.x + 0.25 * (l.p2.x - l.p1.x),
            y: l.p1.y + 0.25 * (l.p2.y - l.p1.y),
        };
        let (x, y) = cam.distort(q.x, q.y);
        if (x - q.x).hypot(y - q.y) < 10.0 || !(0.0..cam.width as f64).contains(&x) {
            continue;
        }
        assert!(lit(&drawn, x, y, 1), "{q:?} -> ({x:.1}, {y:.1}) not drawn");
        ideal_misses += usize::from(!lit(&ideal, x, y, 1));
        checked += 1;
    }
    assert!(checked >= 2, "only {checked} lines bent by 10 px or more");
    // Drawn without the lens, most of those points are missed (another
    // model line may pass near one by chance).
    assert!(2 * ideal_misses >= checked, "{ideal_misses} of {checked}");
}

/// `validate THRESHOLDS --camera CAM` shows the pixels each camera gets:
/// the minimum line length is f tan(0.9506 deg), so 20 px at the thesis's
/// 1205.4 px, 12.66 px at 762.7 px and 34.16 px at 2058.7 px.
#[test]
fn validate_shows_each_cameras_pixels() {
    for (cam, px) in [
        ("yamabico-jvc", "20.00"),
        ("wide-80", "12.66"),
        ("narrow-50", "34.16"),
    ] {
        let out = common::modelsight()
            .args(["validate", "cameras/yamabico-thresholds.ron", "--camera"])
            .arg(format!("cameras/{cam}.ron"))
            .output()
            .unwrap();
        assert!(out.status.success(), "{cam}: {out:?}");
        let text = String::from_utf8_lossy(&out.stdout);
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with("edges.length_min "))
            .unwrap_or_else(|| panic!("{cam}: {text}"));
        assert!(line.contains(px), "{cam}: {line}");
    }
}
