//! One camera frame through every stage: the model view from the pose, the
//! frame's image lines, matching, isolation, range and size, avoidance. The
//! `detect` command and recorded runs call this; so do the end-to-end tests.

use std::time::Instant;

use image::RgbImage;

use crate::camera::Camera;
use crate::detect::{DetectParams, IsolationMethod, LateralLimits, detect};
use crate::report::{DetectReport, StageTimings};
use crate::thresholds::Thresholds;
use crate::view::{ModelLine, ViewError, ViewPose, model_view};
use crate::vision::{LineParams, image_lines};
use crate::world::World;

/// What stays fixed across frames of one run.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    pub world: &'a World,
    pub camera: &'a Camera,
    pub thresholds: &'a Thresholds,
    pub method: IsolationMethod,
}

/// Run every stage on `frame` (already checked to be the camera's size)
/// seen from `pose`. `image` names the frame in the report.
pub fn run_frame(
    s: &Setup<'_>,
    pose: ViewPose,
    frame: &RgbImage,
    image: &str,
) -> Result<(DetectReport, StageTimings), ViewError> {
    let t0 = Instant::now();
    let view = model_view(s.world, s.camera, pose, &s.thresholds.model_lines)?;
    let model_view_ms = ms(t0);

    let t1 = Instant::now();
    let lines = image_lines(frame, &LineParams::from_thresholds(s.thresholds));
    let image_lines_ms = ms(t1);

    let t2 = Instant::now();
    let body = pose.body_in_world(s.world)?;
    let robot_pose = s.world.frame.vision_local_to_robot(body);
    // Walls beside the robot bound the shift (thesis VI: "unless the world's walls leave less than L").
    let lateral_limits = match s
        .world
        .lateral_walls(body, s.thresholds.obstacles.robot_height_m)
    {
        (Some(left_m), Some(right_m)) => Some(LateralLimits { left_m, right_m }),
        _ => None,
    };
    let model_lines: Vec<ModelLine> = view
        .vertical
        .iter()
        .chain(&view.horizontal)
        .cloned()
        .collect();
    let detections = detect(
        &lines,
        &model_lines,
        &DetectParams {
            camera: s.camera,
            thresholds: s.thresholds,
            horizon_row: view.horizon_row,
            method: s.method,
            robot_pose: Some(robot_pose),
            lateral_limits,
        },
    );
    let detect_ms = ms(t2);
    let report = DetectReport {
        image: image.to_string(),
        pose,
        robot_pose: robot_pose.into(),
        model_lines: view,
        detections,
    };
    let timings = StageTimings {
        load_ms: 0.0,
        model_view_ms,
        image_lines_ms,
        detect_ms,
        total_ms: ms(t0),
    };
    Ok((report, timings))
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}
