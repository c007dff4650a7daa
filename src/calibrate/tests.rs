//! Calibration on exact lines: image lines made by projecting the model
//! through a camera mounted as the test says, so the answer is known to
//! the last digit and only the fit is under test.

use std::path::Path;

use super::solve::{Edge, FrameProblem};
use super::*;
use crate::detect::testutil::line;
use crate::pipeline::{LoadedScene, SceneFiles};
use crate::view::view_scene;

fn repo(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn spanagel() -> LoadedScene {
    SceneFiles::new(
        &repo("worlds/spanagel-5th.ron"),
        &repo("cameras/yamabico-jvc.ron"),
    )
    .load()
    .unwrap()
}

/// The camera mounted as the mis-mounted scenario's: 35 in, 2.8 deg, 0.8 deg roll.
fn mis_mounted(file: &Camera) -> Camera {
    Camera {
        height_m: 35.0 * 0.0254,
        tilt_down: 2.8f64.to_radians(),
        roll: 0.8f64.to_radians(),
        ..file.clone()
    }
}

/// Frames down the hall seen by `truth`, logged with a small pose error:
/// every model line of the true view as an image line.
fn frames_seen_by(scene: &LoadedScene, truth: &Camera, n: usize) -> Vec<Observation> {
    let built = scene.scene();
    (0..n)
        .map(|k| {
            let y = 110.0 + 25.0 * k as f64;
            let x = 50.0 + 3.0 * ((k % 3) as f64 - 1.0);
            let th = 0.8 * ((k % 5) as f64 - 2.0) / 2.0;
            let pose = FramedPose::vision(x, y, th);
            let view = view_scene(
                &built,
                &scene.world,
                truth,
                pose,
                &scene.thresholds.model_lines,
            )
            .unwrap();
            let lines = view
                .vertical
                .iter()
                .chain(&view.horizontal)
                .filter(|l| l.length_px > 25.0)
                .map(|l| line(l.p1.x, l.p1.y, l.p2.x, l.p2.y))
                .collect();
            // The log is off by up to an inch and 0.2 deg.
            let logged = FramedPose::vision(
                x + ((k % 4) as f64 - 1.5) * 0.6,
                y + ((k % 3) as f64 - 1.0) * 0.8,
                th + ((k % 7) as f64 - 3.0) * 0.06,
            );
            Observation {
                index: k as u64,
                name: format!("frame{k}"),
                stamp_ns: k as u64 * 400_000_000,
                pose: logged,
                lines,
            }
        })
        .collect()
}

#[test]
fn exact_lines_give_back_the_true_mounting() {
    let scene = spanagel();
    let truth = mis_mounted(&scene.camera);
    let frames = frames_seen_by(&scene, &truth, 12);
    let built = scene.scene();
    let s = scene.setup(&built, crate::detect::IsolationMethod::MultiObject, true);
    let cal = calibrate(
        &s,
        &frames,
        &[MountParam::Tilt, MountParam::Roll, MountParam::Height],
    )
    .unwrap();
    let got = |p: MountParam| cal.estimate(p).unwrap().estimate.unwrap();
    assert!((got(MountParam::Tilt) - 2.8).abs() < 0.002, "{cal:#?}");
    assert!((got(MountParam::Roll) - 0.8).abs() < 0.002, "{cal:#?}");
    assert!(
        (got(MountParam::Height) - 35.0 * 0.0254).abs() < 2e-4,
        "{cal:#?}"
    );
    assert_eq!(cal.frames_used, 12);
    assert!(
        cal.outliers.is_empty() && cal.left_out.is_empty(),
        "{cal:#?}"
    );
    // The file's mounting leaves the lines pixels off; the estimate puts
    // them on the model's to rounding.
    assert!(
        cal.residual_before.rms_px > 2.0,
        "{:?}",
        cal.residual_before
    );
    assert!(cal.residual_after.rms_px < 0.05, "{:?}", cal.residual_after);
    // The calibrated camera is the file's with the three values changed.
    assert!((cal.camera.tilt_down.to_degrees() - 2.8).abs() < 0.002);
    assert_eq!(cal.camera.fx, scene.camera.fx);
    for e in &cal.parameters {
        let total: f64 = e.frames.iter().map(|f| f.share).sum();
        assert!(
            e.frames.len() == 3 && total > 0.0 && total <= 1.0 + 1e-9,
            "{e:?}"
        );
        assert!(
            e.frames.windows(2).all(|w| w[0].share >= w[1].share),
            "{e:?}"
        );
        assert!(e.standard_error > 0.0 && e.standard_error < 0.01, "{e:?}");
    }
}

#[test]
fn yaw_is_not_told_from_the_heading_by_a_dozen_frames() {
    // Yaw and the robot's heading turn the view alike; only the logged
    // headings (a 0.5 deg prior each) tell them apart, so a dozen frames
    // leave yaw's standard error near 0.15 deg: not constrained, the file's
    // value stands, and the other parameters are estimated all the same.
    let scene = spanagel();
    let truth = Camera {
        yaw: 1.0f64.to_radians(),
        ..mis_mounted(&scene.camera)
    };
    let frames = frames_seen_by(&scene, &truth, 12);
    let built = scene.scene();
    let s = scene.setup(&built, crate::detect::IsolationMethod::MultiObject, true);
    let cal = calibrate(&s, &frames, &MountParam::ALL).unwrap();
    let yaw = cal
        .parameters
        .iter()
        .find(|e| e.parameter == MountParam::Yaw)
        .unwrap();
    assert!(!yaw.constrained && yaw.estimate.is_none(), "{yaw:?}");
    assert!(yaw.standard_error > 0.05, "{yaw:?}");
    assert_eq!(cal.camera.yaw, 0.0);
    let tilt = cal.estimate(MountParam::Tilt).unwrap();
    assert!((tilt.estimate.unwrap() - 2.8).abs() < 0.01, "{tilt:?}");
}

/// Frames along one wall whose only model line is where that wall meets
/// the floor: the line's slope is the height over the wall's distance, and
/// nothing else tells the two apart.
fn one_floor_edge(camera: &Camera, n: usize) -> Vec<FrameProblem> {
    let rp = crate::detect::refine::Reprojector::new(camera);
    (0..n)
        .map(|k| {
            // Pieces of the wall's foot, 1.2 m to the left, 3 to 30 m ahead.
            let edges: Vec<Edge> = (0..9)
                .map(|i| {
                    let x0 = 3.0 + 3.0 * i as f64;
                    Edge {
                        a: Point3::new(x0, 1.2 + 0.01 * k as f64, 0.0),
                        b: Point3::new(x0 + 2.5, 1.2 + 0.01 * k as f64, 0.0),
                        vertical: false,
                        key: i,
                    }
                })
                .collect();
            let lines = edges
                .iter()
                .filter_map(|e| {
                    let a = rp.pixel(&e.a, Pose2::IDENTITY)?;
                    let b = rp.pixel(&e.b, Pose2::IDENTITY)?;
                    Some(line(a.x, a.y, b.x, b.y))
                })
                .collect();
            FrameProblem {
                lines,
                edges,
                prior: [0.0; 3],
                start: [0.0; 3],
            }
        })
        .collect()
}

use nalgebra::Point3;

#[test]
fn height_from_one_wall_is_reported_as_not_constrained() {
    let t = crate::thresholds::Thresholds::yamabico().calibration;
    let truth = mis_mounted(&spanagel().camera);
    let problems = one_floor_edge(&truth, 8);
    let names: Vec<(u64, String)> = (0..8).map(|k| (k, format!("frame{k}"))).collect();
    let t = CalibrationThresholds { lines_min: 3, ..t };
    let cal = estimate(
        &problems,
        &names,
        Vec::new(),
        8,
        &truth,
        &t,
        &[MountParam::Height],
    )
    .unwrap();
    let h = &cal.parameters[0];
    assert!(!h.constrained && h.estimate.is_none(), "{h:?}");
    // The lateral prior (10 cm) is all there is: centimetres, not millimetres.
    assert!(h.standard_error > 0.01, "{h:?}");
    assert_eq!(cal.camera.height_m, truth.height_m);
}

#[test]
fn a_frame_whose_lines_sit_apart_is_down_weighted_and_listed() {
    let scene = spanagel();
    let truth = mis_mounted(&scene.camera);
    let mut frames = frames_seen_by(&scene, &truth, 12);
    // Frame 5's lines moved 4 px down (a frame from a jolt of the robot).
    for l in &mut frames[5].lines {
        l.p1.y += 4.0;
        l.p2.y += 4.0;
    }
    let built = scene.scene();
    let s = scene.setup(&built, crate::detect::IsolationMethod::MultiObject, true);
    let cal = calibrate(
        &s,
        &frames,
        &[MountParam::Tilt, MountParam::Roll, MountParam::Height],
    )
    .unwrap();
    assert!(
        cal.outliers.iter().any(|o| o.index == 5) || cal.left_out.iter().any(|o| o.index == 5),
        "{cal:#?}"
    );
    let tilt = cal.estimate(MountParam::Tilt).unwrap().estimate.unwrap();
    assert!((tilt - 2.8).abs() < 0.01, "{tilt}");
}

#[test]
fn frames_off_the_floor_are_left_out_with_the_reason() {
    let scene = spanagel();
    let truth = mis_mounted(&scene.camera);
    let mut frames = frames_seen_by(&scene, &truth, 6);
    frames[2].pose = FramedPose::vision(-500.0, 100.0, 0.0);
    let built = scene.scene();
    let s = scene.setup(&built, crate::detect::IsolationMethod::MultiObject, true);
    let cal = calibrate(&s, &frames, &[MountParam::Tilt]).unwrap();
    assert_eq!(cal.left_out.len(), 1, "{cal:#?}");
    assert_eq!(cal.left_out[0].index, 2);
    assert!(cal.left_out[0].reason.contains("floor"), "{cal:#?}");
    assert_eq!(cal.frames, 6);
    assert_eq!(cal.frames_used, 5);
    assert!(matches!(
        calibrate(&s, &[], &[MountParam::Tilt]),
        Err(CalibrateError::NoFrames)
    ));
}

#[test]
fn frames_without_lines_are_too_few() {
    let scene = spanagel();
    let mut frames = frames_seen_by(&scene, &scene.camera, 3);
    for f in &mut frames {
        f.lines.clear();
    }
    let built = scene.scene();
    let s = scene.setup(&built, crate::detect::IsolationMethod::MultiObject, true);
    let e = calibrate(&s, &frames, &[MountParam::Tilt]).unwrap_err();
    assert!(
        matches!(
            e,
            CalibrateError::TooFewFrames {
                used: 0,
                given: 3,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn parameter_lists_parse_in_any_order_once_each() {
    assert_eq!(
        MountParam::parse_list("height, tilt").unwrap(),
        [MountParam::Tilt, MountParam::Height]
    );
    assert_eq!(
        MountParam::parse_list("tilt,roll,height,yaw").unwrap(),
        MountParam::ALL
    );
    assert!(
        MountParam::parse_list("tilt,tilt")
            .unwrap_err()
            .contains("twice")
    );
    assert!(
        MountParam::parse_list("pitch")
            .unwrap_err()
            .contains("`pitch`")
    );
    assert!(MountParam::parse_list("").is_err());
}
