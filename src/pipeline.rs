//! One camera frame through every stage: the model view from the pose, the
//! frame's image lines, matching, isolation, range and size, avoidance. The
//! `detect` command and recorded runs call this; so do the end-to-end tests.

use std::time::Instant;

use image::RgbImage;

use serde::Serialize;

use crate::camera::Camera;
use crate::detect::refine::agreement;
use crate::detect::{DetectParams, IsolationMethod, LateralLimits, detect};
use crate::frames::Pose2;
use crate::report::{DetectReport, PoseDeg, StageTimings};
use crate::thresholds::Thresholds;
use crate::view::floor::FloorRegion;
use crate::view::scene::Scene;
use crate::view::{ModelLine, ModelView, PoseFrame, ViewError, ViewPose, view_scene};
use crate::vision::{ImageLine, LineParams, image_lines, undistort_lines};
use crate::world::World;

/// Why a frame could not go through the pipeline.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum PipelineError {
    #[error(transparent)]
    #[diagnostic(transparent)]
    View(#[from] ViewError),
    #[error("the pose ({x:.3}, {y:.3}) {units} is not on the floor of world `{world}`")]
    #[diagnostic(
        code(detect::pose_off_floor),
        help(
            "give the robot's pose in the world's vision frame (or use --frame robot for metres in the robot frame); `modelsight world info` shows the world's extent"
        )
    )]
    OffTheFloor {
        x: f64,
        y: f64,
        units: String,
        world: String,
    },
}

/// What stays fixed across frames of one run.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    pub world: &'a World,
    /// The world's surfaces, built once per run (`Scene::build(world)`).
    pub scene: &'a Scene,
    pub camera: &'a Camera,
    pub thresholds: &'a Thresholds,
    pub method: IsolationMethod,
    /// Refine the given pose against the model lines before matching.
    pub refine: bool,
}

/// What pose refinement found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Refinement {
    /// The refined pose, in the frame the pose was given in.
    pub pose: ViewPose,
    /// The refined pose in the robot's global frame.
    pub robot_pose: PoseDeg,
    /// The correction in the robot's own frame: forward, left (metres), heading (degrees).
    pub forward_m: f64,
    pub lateral_m: f64,
    pub theta_deg: f64,
    /// Agreement (soft count of image lines on model lines) at the given pose and after.
    pub agreement_given: f64,
    pub agreement_refined: f64,
    /// The vertical and horizontal image lines agreement can count.
    pub lines_scored: usize,
}

impl Refinement {
    /// Share of the scored image lines the model explains at the refined pose.
    pub fn explained(&self) -> f64 {
        if self.lines_scored == 0 {
            1.0
        } else {
            self.agreement_refined / self.lines_scored as f64
        }
    }

    /// Too few image lines lie on model lines for the pose to be believed:
    /// the robot is probably not where it says (or the model is wrong).
    pub fn pose_doubtful(&self) -> bool {
        self.lines_scored >= DOUBT_MIN_LINES && self.explained() < DOUBT_EXPLAINED
    }
}

/// [`Refinement::pose_doubtful`]: with at least this many scored lines ...
const DOUBT_MIN_LINES: usize = 10;
/// ... of which the model explains less than this share.
const DOUBT_EXPLAINED: f64 = 0.25;

/// Search steps: heading (degrees), then position (metres), then a finer heading.
const THETA_STEPS_DEG: [f64; 11] = [-0.5, -0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
const LATERAL_STEPS_M: [f64; 7] = [-0.03, -0.02, -0.01, 0.0, 0.01, 0.02, 0.03];
const FORWARD_STEPS_M: [f64; 3] = [-0.02, 0.0, 0.02];
const FINE_THETA_STEPS_DEG: [f64; 5] = [-0.04, -0.02, 0.0, 0.02, 0.04];
/// Width of the agreement kernel, pixels.
const AGREEMENT_SIGMA_PX: f64 = 1.5;

/// Search poses near `given` (within 3 cm and 0.5 deg, the odometry error
/// the thesis worries about) for the one whose model lines best explain
/// `lines`: heading and lateral offset together, then forward offset, then
/// a finer heading. A candidate must beat the incumbent strictly, so with no evidence
/// the given pose stands. Deterministic: a fixed grid, fixed order.
pub fn refine_pose(
    s: &Setup<'_>,
    given: ViewPose,
    lines: &[ImageLine],
) -> Result<(ViewPose, ModelView, Refinement), ViewError> {
    let body0 = given.body_in_world(s.world)?;
    let score = |off: Pose2| -> Result<(f64, ModelView), ViewError> {
        let pose = pose_in_frame(s.world, body0.compose(&off), given.frame);
        let view = view_scene(s.scene, s.world, s.camera, pose, &s.thresholds.model_lines)?;
        let model: Vec<ModelLine> = view
            .vertical
            .iter()
            .chain(&view.horizontal)
            .cloned()
            .collect();
        Ok((agreement(lines, &model, AGREEMENT_SIGMA_PX), view))
    };
    let (given_score, given_view) = score(Pose2::IDENTITY)?;
    let mut best = (Pose2::IDENTITY, given_score, given_view);
    let consider = |off: Pose2, best: &mut (Pose2, f64, ModelView)| -> Result<(), ViewError> {
        if off == best.0 {
            return Ok(());
        }
        let (sc, view) = score(off)?;
        if sc > best.1 + 1e-9 {
            *best = (off, sc, view);
        }
        Ok(())
    };
    // Lateral offset and heading both slide far lines sideways, so they are
    // searched together; forward error shows only in horizontal lines.
    for t in THETA_STEPS_DEG {
        for l in LATERAL_STEPS_M {
            consider(
                Pose2 {
                    x: 0.0,
                    y: l,
                    theta: t.to_radians(),
                },
                &mut best,
            )?;
        }
    }
    let (y, theta) = (best.0.y, best.0.theta);
    for f in FORWARD_STEPS_M {
        consider(Pose2 { x: f, y, theta }, &mut best)?;
    }
    let (x, y, theta) = (best.0.x, best.0.y, best.0.theta);
    for t in FINE_THETA_STEPS_DEG {
        consider(
            Pose2 {
                x,
                y,
                theta: theta + t.to_radians(),
            },
            &mut best,
        )?;
    }
    let (off, refined_score, view) = best;
    let body = body0.compose(&off);
    let pose = pose_in_frame(s.world, body, given.frame);
    let refinement = Refinement {
        pose,
        robot_pose: s.world.frame.vision_local_to_robot(body).into(),
        forward_m: off.x,
        lateral_m: off.y,
        theta_deg: off.theta.to_degrees(),
        agreement_given: given_score,
        agreement_refined: refined_score,
        lines_scored: lines
            .iter()
            .filter(|l| l.orientation != crate::vision::Orientation::Diagonal)
            .count(),
    };
    Ok((pose, view, refinement))
}

/// A body pose (vision frame's own axes, metres) as a pose in `frame`.
fn pose_in_frame(world: &World, body: Pose2, frame: PoseFrame) -> ViewPose {
    let robot = world.frame.vision_local_to_robot(body);
    match frame {
        PoseFrame::Robot => ViewPose::robot(robot.x, robot.y, robot.theta_deg()),
        PoseFrame::Vision => {
            let v = world.frame.robot_to_vision(robot);
            ViewPose::vision(v.x, v.y, v.theta_deg)
        }
    }
}

/// Run every stage on `frame` (already checked to be the camera's size)
/// seen from `pose` (refined first when `s.refine`). `image` names the frame
/// in the report.
pub fn run_frame(
    s: &Setup<'_>,
    pose: ViewPose,
    frame: &RgbImage,
    image: &str,
) -> Result<(DetectReport, StageTimings), PipelineError> {
    let given = pose.body_in_world(s.world)?;
    if !s.world.on_floor(given.x, given.y) {
        let m = s.world.units.metres();
        let (x, y) = match pose.frame {
            PoseFrame::Vision => (given.x / m, given.y / m),
            PoseFrame::Robot => (pose.x, pose.y),
        };
        let units = match pose.frame {
            PoseFrame::Vision => s.world.units.name().to_string(),
            PoseFrame::Robot => "m".to_string(),
        };
        return Err(PipelineError::OffTheFloor {
            x,
            y,
            units,
            world: s.world.name.clone(),
        });
    }
    let t0 = Instant::now();
    let mut lines = image_lines(frame, &LineParams::from_thresholds(s.thresholds));
    undistort_lines(
        &mut lines,
        s.camera,
        &LineParams::from_thresholds(s.thresholds),
    );
    let image_lines_ms = ms(t0);

    let t1 = Instant::now();
    let (pose, view, refinement) = if s.refine {
        let (p, v, r) = refine_pose(s, pose, &lines)?;
        (p, v, Some(r))
    } else {
        (
            pose,
            view_scene(s.scene, s.world, s.camera, pose, &s.thresholds.model_lines)?,
            None,
        )
    };
    let model_view_ms = ms(t1);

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
    let floor = floor_region(s, &view, body);
    let detections = detect(
        &lines,
        &model_lines,
        &DetectParams {
            camera: s.camera,
            thresholds: s.thresholds,
            horizon_row: view.horizon_row,
            floor: Some(&floor),
            frame: Some(frame),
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
        pose_refinement: refinement,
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

/// The visible floor region of `view`, seen from `body` (the robot's pose in
/// the vision frame's own axes, metres).
pub fn floor_region(s: &Setup<'_>, view: &ModelView, body: Pose2) -> FloorRegion {
    let cam = s.camera;
    let bottom = cam.height as f64 - 0.5;
    FloorRegion::from_view(view, cam.horizon_row(), |col| {
        // Where no floor edge crosses a column, look at the floor point seen
        // at its bottom pixel: on the world's floor, or behind a wall.
        let Some(range) = cam.range_from_row(bottom) else {
            return false;
        };
        let p = body.compose(&Pose2::new(
            cam.forward_m + range,
            cam.lateral_at_range(col, range),
            0.0,
        ));
        s.world.on_floor(p.x, p.y)
    })
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}
