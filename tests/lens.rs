//! Lens distortion end to end: frames rendered through a distorting lens
//! (Brown-Conrady, k1 = -0.25, k2 = 0.08 on the Yamabico camera: barrel,
//! about 11 px at the corners) go through `pipeline::run_frame`. With the
//! lens in the camera the image lines are undistorted and every box is
//! measured as well as in a pinhole frame; told there is no lens, the same
//! frame gives measurably worse numbers.

mod common;
use common::repo;

use modelsight::camera::{Camera, Distortion};
use modelsight::detect::IsolationMethod;
use modelsight::frames::FramedPose;
use modelsight::pipeline::{Setup, run_frame};
use modelsight::report::DetectReport;
use modelsight::view::render::{ObstaclesFile, Sensor, render, scene_with_boxes};
use modelsight::view::scene::Scene;
use modelsight::vision::{ImageLine, LineParams, image_lines, undistort_lines};

const INCH: f64 = 0.0254;
/// On the hall's centre line, looking down the hall (+y), as in detect_e2e.
const ROBOT: (f64, f64) = (49.0, 100.0);

fn lens_camera() -> Camera {
    Camera {
        distortion: Some(Distortion {
            k1: -0.25,
            k2: 0.08,
            p1: 0.0,
            p2: 0.0,
            k3: 0.0,
        }),
        ..common::camera()
    }
}

/// (range, width, height, lateral left, lateral right) of each box, metres.
fn truth(o: &ObstaclesFile) -> Vec<[f64; 5]> {
    o.boxes
        .iter()
        .map(|b| {
            [
                (b.centre.1 - b.size.1 / 2.0 - ROBOT.1) * INCH,
                b.size.0 * INCH,
                b.size.2 * INCH,
                (ROBOT.0 - (b.centre.0 - b.size.0 / 2.0)) * INCH,
                (ROBOT.0 - (b.centre.0 + b.size.0 / 2.0)) * INCH,
            ]
        })
        .collect()
}

/// Render `scenario` through `render_cam`, then detect with each of `detect_cams`.
fn detect(
    scenario: &str,
    render_cam: &Camera,
    detect_cams: &[&Camera],
) -> (Vec<DetectReport>, Vec<[f64; 5]>) {
    let world = common::world();
    let scene = Scene::build(&world);
    let obstacles =
        ObstaclesFile::load(&repo(&format!("tests/data/scenarios/{scenario}"))).unwrap();
    let pose = FramedPose::vision(ROBOT.0, ROBOT.1, 0.0);
    let body = pose.body_in_world(&world).unwrap();
    let frame = render(
        &scene_with_boxes(&world, Some(&obstacles)),
        render_cam,
        body,
        &common::palette(),
        &Sensor {
            noise_sigma: 2.0,
            blur_sigma_px: 0.0,
            seed: 7,
        },
    );
    let thresholds = common::thresholds();
    let reports = detect_cams
        .iter()
        .map(|cam| {
            let setup = Setup {
                world: &world,
                scene: &scene,
                camera: cam,
                thresholds: &thresholds,
                method: IsolationMethod::MultiObject,
                refine: true,
                explain: false,
            };
            run_frame(&setup, pose, &frame, scenario).unwrap().0
        })
        .collect();
    (reports, truth(&obstacles))
}

/// Per box: (signed relative range error, worst size error m, worst lateral
/// error m) of the detection nearest in range; `None` unless there are
/// exactly as many detections as boxes.
fn errors(r: &DetectReport, truth: &[[f64; 5]]) -> Option<Vec<(f64, f64, f64)>> {
    let found = &r.detections.obstacles;
    if found.len() != truth.len() {
        return None;
    }
    truth
        .iter()
        .map(|t| {
            let d = found.iter().min_by(|a, b| {
                (a.range_m - t[0])
                    .abs()
                    .total_cmp(&(b.range_m - t[0]).abs())
            })?;
            Some((
                (d.range_m - t[0]) / t[0],
                (d.width_m - t[1]).abs().max((d.height_m - t[2]).abs()),
                (d.lateral_left_m - t[3])
                    .abs()
                    .max((d.lateral_right_m - t[4]).abs()),
            ))
        })
        .collect()
}

fn shown(r: &DetectReport) -> Vec<String> {
    r.detections
        .obstacles
        .iter()
        .map(|d| {
            format!(
                "{:.3} m {:.3} x {:.3} lat {:.3}..{:.3}",
                d.range_m, d.width_m, d.height_m, d.lateral_right_m, d.lateral_left_m
            )
        })
        .collect()
}

#[test]
fn distorted_frames_are_measured_with_the_lens_and_worse_without_it() {
    let lens = lens_camera();
    let pinhole = common::camera();
    // (relative range error with the lens, without) for boxes nearer than 6 m.
    let mut near = Vec::new();
    for scenario in ["clear-left-4m.ron", "centre-5m.ron", "near-and-far.ron"] {
        let (r, truth) = detect(scenario, &lens, &[&lens, &pinhole]);
        let with = errors(&r[0], &truth)
            .unwrap_or_else(|| panic!("{scenario}: boxes {truth:.3?}, found {:?}", shown(&r[0])));
        let why = format!(
            "{scenario}: truth {truth:.3?}, with the lens {:?}, without {:?}",
            shown(&r[0]),
            shown(&r[1])
        );
        for e in &with {
            assert!(e.0.abs() < 0.02, "range off by more than 2%: {why}");
            assert!(e.1 < 0.015, "size off by more than 1.5 cm: {why}");
            assert!(e.2 < 0.02, "lateral edge off by more than 2 cm: {why}");
        }
        // Without the lens, every box must still be found to compare (this
        // lens is mild), but barrel distortion lifts each base row towards
        // the centre, so near ranges come out long.
        let without = errors(&r[1], &truth).unwrap_or_else(|| panic!("{why}"));
        for ((w, wo), t) in with.iter().zip(&without).zip(&truth) {
            if t[0] < 6.0 {
                assert!(wo.0 > 0.0, "an uncorrected range should be long: {why}");
                near.push((w.0.abs(), wo.0));
            }
        }
    }
    let mean = |f: fn(&(f64, f64)) -> f64| near.iter().map(f).sum::<f64>() / near.len() as f64;
    let (with, without) = (mean(|p| p.0), mean(|p| p.1));
    assert!(near.len() == 3, "{near:?}");
    // Measured: about 0.1% with the lens, 0.75% without it.
    assert!(
        without > 0.005 && without > 3.0 * with,
        "mean near range error {with:.4} with the lens, {without:.4} without: {near:?}"
    );
}

#[test]
fn rendered_lens_frames_undistort_onto_the_pinhole_frame() {
    // The empty hall through the lens and through a pinhole: the lens frame's
    // lines, undistorted, lie on the pinhole frame's; left distorted they do not.
    let world = common::world();
    let scene = Scene::build(&world);
    let body = FramedPose::vision(ROBOT.0, ROBOT.1, 0.0)
        .body_in_world(&world)
        .unwrap();
    let (lens, pinhole) = (lens_camera(), common::camera());
    let params = LineParams::from_thresholds(&common::thresholds());
    let lines = |cam: &Camera| {
        let f = render(&scene, cam, body, &common::palette(), &Sensor::default());
        image_lines(&f, &params)
    };
    let ideal = lines(&pinhole);
    let observed = lines(&lens);
    let mut undistorted = observed.clone();
    undistort_lines(&mut undistorted, &lens, &params);
    // How far each long ideal line is from the nearest line of `set`.
    let off = |set: &[ImageLine]| -> Vec<f64> {
        ideal
            .iter()
            .filter(|l| l.length_px > 60.0)
            .map(|l| {
                set.iter()
                    .map(|m| end_distance(l, m))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    };
    let (after, before) = (off(&undistorted), off(&observed));
    assert!(after.len() >= 10, "{} long lines", after.len());
    let worst = after.iter().copied().fold(0.0, f64::max);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    // Compare on the lines that have a counterpart.
    let kept: Vec<usize> = (0..after.len()).filter(|&i| after[i] < 3.0).collect();
    let pick = |v: &[f64]| kept.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    let (mean_before, mean_after) = (mean(&pick(&before)), mean(&pick(&after)));
    // Measured: mean 0.41 px after, 0.93 px before (most lines lie near the
    // centre, where this lens moves little); the worst after, 2.4 px, is a
    // long floor edge in a bottom corner, where a fitted line is the chord of
    // a curved edge.
    // Nearly every long line comes back within 3 px; a line the two frames'
    // extractors split differently (a colour edge broken at another place)
    // has no counterpart to come back to, so a few may not.
    let within = after.iter().filter(|&&d| d < 3.0).count();
    assert!(
        within as f64 >= 0.9 * after.len() as f64,
        "undistorted lines within 3 px of the pinhole ones: {after:.2?} (worst {worst:.2})"
    );
    assert!(
        mean_before > 2.0 * mean_after,
        "distorted lines should sit measurably farther off: before {before:.2?}, after {after:.2?}"
    );
    // The line the lens moves most (the top edge in a top corner, 7.9 px)
    // comes back to a fraction of a pixel.
    let (k, most) = kept
        .iter()
        .map(|&i| (i, &before[i]))
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    assert!(
        *most > 5.0 && after[k] < 0.5,
        "moved {most:.2} px, back to {:.2}",
        after[k]
    );
}

/// How far line `b` lies from line `a`: the distance of `a`'s midpoint from
/// `b`'s infinite line, plus 20 px per degree their directions differ
/// (infinite unless `a`'s midpoint falls within `b`'s extent). The ends are
/// left out: the lens shows more of the hall at the frame's edges, so lines
/// cut by the border end in different places.
fn end_distance(a: &ImageLine, b: &ImageLine) -> f64 {
    let m = a.mid();
    let (dx, dy) = (b.p2.x - b.p1.x, b.p2.y - b.p1.y);
    let len = dx.hypot(dy);
    let t = ((m.x - b.p1.x) * dx + (m.y - b.p1.y) * dy) / (len * len);
    if !(0.0..=1.0).contains(&t) {
        return f64::INFINITY;
    }
    let perp = ((m.x - b.p1.x) * dy - (m.y - b.p1.y) * dx).abs() / len;
    let mut turn = (a.phi - b.phi).abs();
    turn = turn.min(std::f64::consts::PI - turn);
    perp + 2.0 * turn.to_degrees()
}

#[test]
fn undistorting_lines_without_a_lens_changes_nothing() {
    let world = common::world();
    let scene = Scene::build(&world);
    let body = FramedPose::vision(ROBOT.0, ROBOT.1, 0.0)
        .body_in_world(&world)
        .unwrap();
    let cam = common::camera();
    let params = LineParams::from_thresholds(&common::thresholds());
    let f = render(&scene, &cam, body, &common::palette(), &Sensor::default());
    let lines = image_lines(&f, &params);
    let mut same = lines.clone();
    undistort_lines(&mut same, &cam, &params);
    assert_eq!(format!("{lines:?}"), format!("{same:?}"));
    assert!(!lines.is_empty());
}
