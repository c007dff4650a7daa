//! Image lines and detection together on constructed frames: a box's face
//! drawn where the Yamabico camera would see it (pinhole, tilt, height), found,
//! ranged and sized, with the shift that clears it.

use std::path::Path;

use image::{Rgb, RgbImage};
use modelsight::camera::Camera;
use modelsight::detect::{Decision, DetectParams, IsolationMethod, detect, robot_height_row};
use modelsight::frames::Pose2;
use modelsight::thresholds::Thresholds;
use modelsight::vision::{LineParams, image_lines};

fn camera() -> Camera {
    Camera::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("cameras/yamabico-jvc.ron"))
        .unwrap()
        .0
}

/// Image point of a robot-frame point (x forward, y left, z up), metres.
fn project(c: &Camera, x: f64, y: f64, z: f64) -> (f64, f64) {
    let p = c.robot_to_optical()
        * nalgebra::Vector3::new(x - c.forward_m, y - c.lateral_m, z - c.height_m);
    (c.cx + c.fx * p.x / p.z, c.cy + c.fy * p.y / p.z)
}

struct BoxFace {
    range: f64,
    lateral: f64,
    width: f64,
    height: f64,
    shade: u8,
}

/// A frame with the front faces of `boxes` (each a flat rectangle facing the
/// camera) on a plain floor, pixels filled when their centre falls inside.
fn frame(c: &Camera, boxes: &[BoxFace]) -> RgbImage {
    let faces: Vec<(f64, f64, f64, f64, u8)> = boxes
        .iter()
        .map(|b| {
            let (l, bottom) = project(c, b.range, b.lateral + b.width / 2.0, 0.0);
            let (r, top) = project(c, b.range, b.lateral - b.width / 2.0, b.height);
            (l, r, top, bottom, b.shade)
        })
        .collect();
    RgbImage::from_fn(c.width, c.height, |x, y| {
        let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
        for &(l, r, t, b, s) in &faces {
            if px >= l && px < r && py >= t && py < b {
                return Rgb([s, s, s.saturating_sub(20)]);
            }
        }
        Rgb([70, 75, 80])
    })
}

fn run(
    c: &Camera,
    img: &RgbImage,
    walls: Option<modelsight::detect::LateralLimits>,
) -> modelsight::detect::Detections {
    let t = Thresholds::yamabico();
    let lines = image_lines(img, &LineParams::from_thresholds(&t));
    let rh = robot_height_row(
        c,
        t.obstacles.robot_height_m,
        t.obstacles.max_trusted_range_m,
    );
    // No model lines: the horizon defaults to the robot-height row.
    let horizon = rh;
    let p = DetectParams {
        camera: c,
        thresholds: &t,
        horizon_row: horizon,
        floor: None,
        frame: Some(img),
        method: IsolationMethod::MultiObject,
        robot_pose: Some(Pose2::IDENTITY),
        lateral_limits: walls,
        explain: false,
    };
    detect(&lines, &[], &p)
}

#[test]
fn one_box_ahead_is_found_ranged_sized_and_avoided() {
    let c = camera();
    for range in [4.0, 6.0, 8.0] {
        let b = BoxFace {
            range,
            lateral: 0.3,
            width: 0.29,
            height: 0.44,
            shade: 190,
        };
        let d = run(&c, &frame(&c, &[b]), None);
        assert_eq!(d.obstacles.len(), 1, "at {range} m: {:#?}", d.obstacles);
        let o = &d.obstacles[0];
        assert!(
            (o.range_m - range).abs() / range < 0.02,
            "range {} vs {range}",
            o.range_m
        );
        assert!((o.width_m - 0.29).abs() < 0.015, "width {}", o.width_m);
        assert!((o.height_m - 0.44).abs() < 0.015, "height {}", o.height_m);
        assert!(
            (o.lateral_left_m - 0.445).abs() < 0.015 && (o.lateral_right_m - 0.155).abs() < 0.015,
            "{o:?}"
        );
        // Wholly left of the path but closer than L = 0.5: shift right
        // (negative, REP 103) by L - 0.155.
        assert_eq!(d.avoidance.decision, Decision::Shift);
        assert!(
            (d.avoidance.shift_m.unwrap() + (0.5 - 0.155)).abs() < 0.015,
            "{:?}",
            d.avoidance
        );
    }
}

#[test]
fn three_boxes_give_three_obstacles_and_one_shift() {
    let c = camera();
    let boxes = [
        BoxFace {
            range: 5.0,
            lateral: 0.9,
            width: 0.4,
            height: 0.5,
            shade: 200,
        },
        BoxFace {
            range: 6.0,
            lateral: 0.0,
            width: 0.3,
            height: 0.4,
            shade: 170,
        },
        BoxFace {
            range: 7.0,
            lateral: -1.0,
            width: 0.5,
            height: 0.3,
            shade: 220,
        },
    ];
    let d = run(&c, &frame(&c, &boxes), None);
    assert_eq!(d.obstacles.len(), 3, "{:#?}", d.obstacles);
    // Left to right in the image: the left box first.
    for (o, b) in d.obstacles.iter().zip([&boxes[0], &boxes[1], &boxes[2]]) {
        assert!((o.range_m - b.range).abs() / b.range < 0.02, "{o:?}");
        assert!((o.width_m - b.width).abs() < 0.015, "{o:?}");
    }
    // With L = 0.5 the boxes forbid path positions y in (0.2, 1.6), (-0.65,
    // 0.65) and (-1.75, -0.25): together (-1.75, 1.6). The nearest clear
    // position is y = 1.6, a shift of 1.6 m to the left (positive, REP 103).
    let s = d.avoidance.shift_m.unwrap();
    assert!((s - 1.6).abs() < 0.03, "{:?}", d.avoidance);
    assert_eq!(
        d.avoidance.cases[1].case,
        modelsight::detect::AvoidanceCase::Bisects
    );
    // With a wall 1.5 m to the right, nothing is left.
    let d = run(
        &c,
        &frame(&c, &boxes),
        Some(modelsight::detect::LateralLimits {
            left_m: 1.6,
            right_m: -1.5,
        }),
    );
    assert_eq!(d.avoidance.decision, Decision::NoShiftExists);
}

/// Uniform sensor noise of +-`half` grey levels (deterministic xorshift).
fn noisy(mut img: RgbImage, half: i32) -> RgbImage {
    let mut s: u64 = 0x2545_f491_4f6c_dd1d;
    for p in img.pixels_mut() {
        for c in p.0.iter_mut() {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let n = ((s >> 40) % (2 * half as u64 + 1)) as i32 - half;
            *c = (*c as i32 + n).clamp(0, 255) as u8;
        }
    }
    img
}

#[test]
fn sensor_noise_does_not_add_or_lose_obstacles() {
    let c = camera();
    for half in [2, 4, 8] {
        let b = BoxFace {
            range: 6.0,
            lateral: -0.2,
            width: 0.35,
            height: 0.45,
            shade: 180,
        };
        let d = run(&c, &noisy(frame(&c, &[b]), half), None);
        assert_eq!(d.obstacles.len(), 1, "noise +-{half}: {:#?}", d.obstacles);
        let o = &d.obstacles[0];
        assert!(
            (o.range_m - 6.0).abs() / 6.0 < 0.02,
            "noise +-{half}: range {}",
            o.range_m
        );
        assert!(
            (o.width_m - 0.35).abs() < 0.015 && (o.height_m - 0.45).abs() < 0.015,
            "noise +-{half}: {o:?}"
        );
    }
}

#[test]
fn empty_floor_gives_no_obstacles() {
    let c = camera();
    let d = run(&c, &frame(&c, &[]), None);
    assert!(d.obstacles.is_empty() && d.image_lines.is_empty());
    assert_eq!(d.avoidance.decision, Decision::NoChange);
    for half in [2, 4, 8] {
        let d = run(&c, &noisy(frame(&c, &[]), half), None);
        assert!(d.obstacles.is_empty(), "noise +-{half}: {:?}", d.obstacles);
    }
}
