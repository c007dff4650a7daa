//! End to end: frames rendered from the Spanagel model with box obstacles
//! (scenario files in `tests/data/scenarios/`), then every detection stage.
//! Expectations come from the scenario geometry, not from the pipeline:
//! range = distance from the camera to the box's near face, width and height
//! = the box's size, lateral edges from its x extent, the avoidance shift
//! from the thesis's chapter VI rules worked out here by hand.

mod common;
use common::repo;

use modelsight::camera::Camera;
use modelsight::detect::{AvoidanceCase, Decision, IsolationMethod};
use modelsight::frames::FramedPose;
use modelsight::pipeline::{Setup, run_frame};
use modelsight::thresholds::Thresholds;
use modelsight::view::render::{ObstaclesFile, Palette, Sensor, render, scene_with_boxes};
use modelsight::view::scene::Scene;
use modelsight::world::World;

const INCH: f64 = 0.0254;
/// The robot stands on the hall's centre line, looking down the hall (+y).
const ROBOT: (f64, f64) = (49.0, 100.0);

struct Fixture {
    world: World,
    /// The model's own surfaces (no boxes): what the pipeline expects to see.
    scene: Scene,
    camera: Camera,
    thresholds: Thresholds,
    palette: Palette,
}

fn fixture() -> Fixture {
    let world = common::world();
    Fixture {
        scene: Scene::build(&world),
        world,
        camera: common::camera(),
        thresholds: common::thresholds(),
        palette: common::palette(),
    }
}

/// A box as the scenario places it, in robot terms (metres).
#[derive(Debug)]
struct Truth {
    name: String,
    range_m: f64,
    width_m: f64,
    height_m: f64,
    /// Robot-frame y of the left (vision -x) and right (vision +x) edges.
    lateral_left_m: f64,
    lateral_right_m: f64,
}

fn truths(o: &ObstaclesFile) -> Vec<Truth> {
    o.boxes
        .iter()
        .map(|b| {
            assert_eq!(
                b.yaw_deg, 0.0,
                "these scenarios use boxes square to the hall"
            );
            // size = (along vision x = across the hall, along y = depth, height)
            Truth {
                name: b.name.clone(),
                range_m: (b.centre.1 - b.size.1 / 2.0 - ROBOT.1) * INCH,
                width_m: b.size.0 * INCH,
                height_m: b.size.2 * INCH,
                // The robot faces +y, so its left is vision -x.
                lateral_left_m: (ROBOT.0 - (b.centre.0 - b.size.0 / 2.0)) * INCH,
                lateral_right_m: (ROBOT.0 - (b.centre.0 + b.size.0 / 2.0)) * INCH,
            }
        })
        .collect()
}

struct Outcome {
    truths: Vec<Truth>,
    report: modelsight::report::DetectReport,
}

fn run(f: &Fixture, scenario: &str, noise: f64) -> Outcome {
    let obstacles =
        ObstaclesFile::load(&repo(&format!("tests/data/scenarios/{scenario}"))).unwrap();
    let rendered = scene_with_boxes(&f.world, Some(&obstacles));
    let pose = FramedPose::vision(ROBOT.0, ROBOT.1, 0.0);
    let body = pose.body_in_world(&f.world).unwrap();
    let frame = render(
        &rendered,
        &f.camera,
        body,
        &f.palette,
        &Sensor {
            noise_sigma: noise,
            blur_sigma_px: 0.0,
            seed: 7,
        },
    );
    let setup = Setup {
        world: &f.world,
        scene: &f.scene,
        camera: &f.camera,
        thresholds: &f.thresholds,
        method: IsolationMethod::MultiObject,
        refine: true,
        explain: false,
    };
    let (report, _) = run_frame(&setup, pose, &frame, scenario).unwrap();
    Outcome {
        truths: truths(&obstacles),
        report,
    }
}

/// Every box found once, nothing else, each within the tolerances.
fn check_found(o: &Outcome, scenario: &str) {
    let found = &o.report.detections.obstacles;
    let shown: Vec<String> = found
        .iter()
        .map(|d| {
            format!(
                "{:.3} m {:.3} x {:.3} lat {:.3}..{:.3}",
                d.range_m, d.width_m, d.height_m, d.lateral_right_m, d.lateral_left_m
            )
        })
        .collect();
    assert_eq!(
        found.len(),
        o.truths.len(),
        "{scenario}: expected {:?}, found {shown:#?}",
        o.truths
    );
    for t in &o.truths {
        let d = found
            .iter()
            .min_by(|a, b| {
                (a.range_m - t.range_m)
                    .abs()
                    .total_cmp(&(b.range_m - t.range_m).abs())
            })
            .unwrap();
        let why = format!("{scenario} / {}: found {shown:?}, truth {t:?}", t.name);
        assert!(
            ((d.range_m - t.range_m) / t.range_m).abs() < 0.02,
            "range off by more than 2%: {why}"
        );
        assert!(
            (d.width_m - t.width_m).abs() < 0.015,
            "width off by more than 1.5 cm: {why}"
        );
        assert!(
            (d.height_m - t.height_m).abs() < 0.015,
            "height off by more than 1.5 cm: {why}"
        );
        assert!(
            (d.lateral_left_m - t.lateral_left_m).abs() < 0.02,
            "left edge: {why}"
        );
        assert!(
            (d.lateral_right_m - t.lateral_right_m).abs() < 0.02,
            "right edge: {why}"
        );
        assert!(!d.beyond_trusted_range, "{why}");
    }
}

const L: f64 = 0.5; // cameras/yamabico-thresholds.ron avoidance.clearance_m

#[test]
fn empty_hall_has_no_phantom_obstacles() {
    let f = fixture();
    for noise in [0.0, 3.0] {
        let o = run(&f, "empty.ron", noise);
        check_found(&o, "empty.ron");
        assert_eq!(o.report.detections.avoidance.decision, Decision::NoChange);
        assert_eq!(o.report.detections.avoidance.shift_m, Some(0.0));
    }
}

/// The thesis's walls-and-clearance rule worked out from the truth: the
/// allowed lateral path positions y keep L from every box and from the hall's
/// walls (its moldings stand 48.8 in either side of the centre line); the
/// answer is the allowed y nearest the current path, as a shift (left
/// positive, REP 103's y: the shift is that y).
fn expected_shift(truths: &[Truth]) -> Option<f64> {
    let wall = 48.8 * INCH;
    let allowed = |y: f64| {
        y >= -wall + L - 1e-9
            && y <= wall - L + 1e-9
            && truths
                .iter()
                .all(|t| y >= t.lateral_left_m + L - 1e-9 || y <= t.lateral_right_m - L + 1e-9)
    };
    let mut candidates = vec![0.0, -wall + L, wall - L];
    for t in truths {
        candidates.push(t.lateral_left_m + L);
        candidates.push(t.lateral_right_m - L);
    }
    candidates
        .into_iter()
        .filter(|&y| allowed(y))
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
}

#[test]
fn box_the_path_bisects_is_passed_by_the_smaller_shift() {
    let f = fixture();
    let o = run(&f, "centre-5m.ron", 2.0);
    check_found(&o, "centre-5m.ron");
    let a = &o.report.detections.avoidance;
    assert_eq!(a.cases[0].case, AvoidanceCase::Bisects);
    // A centred box: both sides need L + half its width; the walls leave
    // room on both, so either side is right when the measured edges tie.
    let t = &o.truths[0];
    let s = a.shift_m.unwrap();
    assert!((s.abs() - (L + t.width_m / 2.0)).abs() < 0.02, "shift {s}");
    assert_eq!(
        a.mml[0],
        format!("def_configuration(0, {:.1}, 0, 0, &local)", s * 100.0)
    );
    let p = a.new_path.expect("a new path");
    // The new path runs parallel to the old one, |s| to the side (robot frame
    // = metres; the Spanagel robot frame's heading 0 looks down the hall, +x):
    // the report's robot pose (refined from the true one, so within a small
    // fraction of a degree of heading 0) composed with (0, s, 0).
    let r = &o.report.robot_pose;
    assert!(r.theta_deg().abs() < 0.1, "{r:?}");
    let (sn, cs) = r.theta.sin_cos();
    assert!((p.theta - r.theta).abs() < 1e-9);
    assert!((p.x - (r.x - s * sn)).abs() < 1e-9 && (p.y - (r.y + s * cs)).abs() < 1e-9);
}

#[test]
fn box_extending_left_shifts_right_and_extending_right_shifts_left() {
    let f = fixture();
    let o = run(&f, "extends-left-7m.ron", 2.0);
    check_found(&o, "extends-left-7m.ron");
    let a = &o.report.detections.avoidance;
    assert_eq!(a.cases[0].case, AvoidanceCase::ExtendsLeft);
    let expect = expected_shift(&o.truths).unwrap();
    assert!(
        (expect + (L - o.truths[0].lateral_right_m)).abs() < 1e-9,
        "the smaller move is to the right"
    );
    assert!(
        a.shift_m.unwrap() < 0.0 && (a.shift_m.unwrap() - expect).abs() < 0.02,
        "{:?} vs {expect}",
        a.shift_m
    );

    let o = run(&f, "extends-right-6m.ron", 2.0);
    check_found(&o, "extends-right-6m.ron");
    let a = &o.report.detections.avoidance;
    assert_eq!(a.cases[0].case, AvoidanceCase::ExtendsRight);
    let expect = expected_shift(&o.truths).unwrap();
    assert!(
        (expect - (o.truths[0].lateral_left_m + L)).abs() < 1e-9,
        "the smaller move is to the left"
    );
    assert!(
        a.shift_m.unwrap() > 0.0 && (a.shift_m.unwrap() - expect).abs() < 0.02,
        "{:?} vs {expect}",
        a.shift_m
    );
}

#[test]
fn boxes_clear_of_the_path_need_no_change() {
    let f = fixture();
    for (scenario, case) in [
        ("clear-left-4m.ron", AvoidanceCase::ClearLeft),
        ("clear-right-9m.ron", AvoidanceCase::ClearRight),
    ] {
        let o = run(&f, scenario, 2.0);
        check_found(&o, scenario);
        let a = &o.report.detections.avoidance;
        assert_eq!(a.cases[0].case, case, "{scenario}");
        assert_eq!(a.decision, Decision::NoChange, "{scenario}");
        assert!(a.mml.is_empty());
    }
}

#[test]
fn boxes_at_the_ends_of_the_range_are_measured() {
    let f = fixture();
    let o = run(&f, "near-and-far.ron", 2.0);
    check_found(&o, "near-and-far.ron");
    // Both ranges lie within the 4 to 10 m the issue asks for.
    let mut r: Vec<f64> = o.truths.iter().map(|t| t.range_m).collect();
    r.sort_by(f64::total_cmp);
    assert!(
        (r[0] - 4.0).abs() < 1e-3 && (r[1] - 9.8).abs() < 1e-3,
        "{r:?}"
    );
}

#[test]
fn two_boxes_one_shift_clears_both() {
    let f = fixture();
    let o = run(&f, "two-boxes.ron", 2.0);
    check_found(&o, "two-boxes.ron");
    let a = &o.report.detections.avoidance;
    let expect = expected_shift(&o.truths).expect("the scenario leaves a lane");
    assert!(expect < 0.0, "the lane is on the right");
    assert_eq!(a.decision, Decision::Shift);
    assert!(
        (a.shift_m.unwrap() - expect).abs() < 0.02,
        "{:?} vs {expect}",
        a.shift_m
    );
}

#[test]
fn three_boxes_are_all_found_and_no_lane_is_left() {
    let f = fixture();
    let o = run(&f, "three-boxes.ron", 2.0);
    check_found(&o, "three-boxes.ron");
    assert_eq!(
        expected_shift(&o.truths),
        None,
        "the scenario is meant to block the hall"
    );
    let a = &o.report.detections.avoidance;
    assert_eq!(a.decision, Decision::NoShiftExists);
    assert_eq!(a.shift_m, None);
    assert!(a.mml.is_empty());
}

#[test]
fn the_same_frame_gives_a_byte_identical_report() {
    let f = fixture();
    let a = serde_json::to_string(&run(&f, "three-boxes.ron", 2.0).report).unwrap();
    let b = serde_json::to_string(&run(&f, "three-boxes.ron", 2.0).report).unwrap();
    assert_eq!(a, b);
}

/// `run`, but the frame goes through JPEG at `quality` and detection is
/// given a pose off by `(dx_in, dy_in, dtheta_deg)` from the one rendered.
fn run_degraded(f: &Fixture, scenario: &str, quality: Option<u8>, err: (f64, f64, f64)) -> Outcome {
    let obstacles =
        ObstaclesFile::load(&repo(&format!("tests/data/scenarios/{scenario}"))).unwrap();
    let rendered = scene_with_boxes(&f.world, Some(&obstacles));
    let truth_pose = FramedPose::vision(ROBOT.0, ROBOT.1, 0.0);
    let body = truth_pose.body_in_world(&f.world).unwrap();
    let mut frame = render(
        &rendered,
        &f.camera,
        body,
        &f.palette,
        &Sensor {
            noise_sigma: 2.0,
            blur_sigma_px: 0.0,
            seed: 11,
        },
    );
    if let Some(q) = quality {
        let mut bytes = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, q)
            .encode_image(&frame)
            .unwrap();
        frame = image::load_from_memory(&bytes).unwrap().to_rgb8();
    }
    let setup = Setup {
        world: &f.world,
        scene: &f.scene,
        camera: &f.camera,
        thresholds: &f.thresholds,
        method: IsolationMethod::MultiObject,
        refine: true,
        explain: false,
    };
    let given = FramedPose::vision(ROBOT.0 + err.0, ROBOT.1 + err.1, err.2);
    let (report, _) = run_frame(&setup, given, &frame, scenario).unwrap();
    Outcome {
        truths: truths(&obstacles),
        report,
    }
}

#[test]
fn jpeg_quality_85_frames_still_give_every_box() {
    let f = fixture();
    for scenario in [
        "empty.ron",
        "centre-5m.ron",
        "extends-left-7m.ron",
        "extends-right-6m.ron",
        "clear-left-4m.ron",
        "clear-right-9m.ron",
        "two-boxes.ron",
        "three-boxes.ron",
        "near-and-far.ron",
    ] {
        let o = run_degraded(&f, scenario, Some(85), (0.0, 0.0, 0.0));
        check_found(&o, scenario);
    }
}

#[test]
fn odometry_off_by_2_cm_and_0_3_deg_is_tolerated() {
    let f = fixture();
    let cm2 = 2.0 / 2.54; // inches
    for err in [(cm2, 0.0, 0.3), (-cm2, cm2, -0.3), (0.0, -cm2, 0.3)] {
        for scenario in ["centre-5m.ron", "two-boxes.ron", "empty.ron"] {
            let o = run_degraded(&f, scenario, None, err);
            check_found(&o, &format!("{scenario} with pose error {err:?}"));
            // Refinement brings the pose back to the one the frame was rendered
            // from: laterally (vision x; the robot faces +y) and in heading.
            // Forward (vision y) is corrected only when the lines constrain it;
            // down this hall they seldom do (a standard deviation of about
            // 3.5 cm), and then it is held at the given value (in the given
            // pose's frame, turned from the true one by the heading error:
            // hence a millimetre's slack).
            let r = o.report.pose_refinement.as_ref().expect("refinement ran");
            assert!(r.agreement_refined > r.agreement_given, "{r:?}");
            let (dx, dy) = ((r.pose.x - ROBOT.0) * INCH, (r.pose.y - ROBOT.1) * INCH);
            assert!(dx.abs() < 0.01, "{scenario} {err:?}: refined {r:?}");
            if r.held.iter().any(|h| h == "forward") {
                assert!(
                    r.correction.x == 0.0 && (dy - err.1 * INCH).abs() < 1e-3,
                    "{scenario} {err:?}: refined {r:?}"
                );
            } else {
                assert!(dy.abs() < 0.01, "{scenario} {err:?}: refined {r:?}");
            }
            assert!(
                r.pose.theta_deg.abs() < 0.1,
                "{scenario} {err:?}: refined {r:?}"
            );
        }
    }
}
