//! One camera frame through every stage: the model view from the pose, the
//! frame's image lines, matching, isolation, range and size, avoidance. The
//! `detect` command and recorded runs call this; so do the end-to-end tests.

mod load;

use std::time::Instant;

use image::RgbImage;

use serde::{Deserialize, Serialize};

use crate::camera::Camera;
use crate::detect::refine::{agreement, solve};
use crate::detect::{DetectParams, Detections, IsolationMethod, LateralLimits, detect};
use crate::frames::{FramedPose, Pose2, PoseError, PoseFrame};
use crate::thresholds::Thresholds;
use crate::view::floor::FloorRegion;
use crate::view::scene::Scene;
use crate::view::{ModelLine, ModelView, ViewError, view_at};
use crate::vision::{
    ImageLine, LineParams, image_lines, noise_sigma, orient_to_plumb, undistort_image,
    undistort_lines,
};
use crate::world::World;

pub use load::{LoadedScene, SceneFiles, shipped_palette};

/// Why a frame could not go through the pipeline.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum PipelineError {
    /// The model view cannot be made (a camera or pose the view refuses).
    #[error(transparent)]
    #[diagnostic(transparent)]
    View(#[from] ViewError),
    /// The pose cannot be used (not finite).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Pose(#[from] PoseError),
}

/// The `detect` command's report for one image.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DetectReport {
    /// The image as named on the command line.
    pub(crate) image: String,
    /// The pose the model view was made from (the refined pose when
    /// refinement ran; the given one is in `pose_refinement`).
    pub(crate) pose: FramedPose,
    /// The same pose in the robot's global frame (metres, degrees).
    #[serde(with = "crate::frames::deg")]
    pub robot_pose: Pose2,
    /// What refining the given pose against the model lines found.
    pub pose_refinement: Option<Refinement>,
    /// The model view: vertical and other model lines, and the horizon.
    pub model_lines: ModelView,
    /// Where the model sees floor, per column (what image lines are filtered by).
    pub floor_region: FloorRegion,
    /// Whether the frame can be trusted to decide anything.
    pub trust: FrameTrust,
    /// `image_lines`: every fitted line (before matching) with its `fate`;
    /// those with fate `kept` are the lines left after matching. Then the
    /// obstacles and the avoidance decision.
    #[serde(flatten)]
    pub detections: Detections,
}

/// Wall-clock time of each stage, milliseconds (kept out of [`DetectReport`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StageTimings {
    /// Reading and decoding the image, milliseconds.
    pub load_ms: f64,
    pub(crate) model_view_ms: f64,
    pub(crate) image_lines_ms: f64,
    pub(crate) detect_ms: f64,
    /// The whole frame, milliseconds.
    pub total_ms: f64,
}

/// What stays fixed across frames of one run.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    /// The world, checked, in metres.
    pub world: &'a World,
    /// The world's surfaces, built once per run (`Scene::build(world)`).
    pub scene: &'a Scene,
    /// The camera.
    pub camera: &'a Camera,
    /// The thresholds, in the camera's pixels.
    pub thresholds: &'a Thresholds,
    /// How obstacles are isolated in the image.
    pub method: IsolationMethod,
    /// Refine the given pose against the model lines before matching.
    pub refine: bool,
    /// List every pair of sides isolation tried (`detect --explain`).
    pub explain: bool,
}

/// What pose refinement found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Refinement {
    /// The refined pose, in the frame the pose was given in.
    pub pose: FramedPose,
    /// The refined pose in the robot's global frame.
    #[serde(with = "crate::frames::deg")]
    pub(crate) robot_pose: Pose2,
    /// The correction in the robot's own frame (`x` forward, `y` left,
    /// metres; radians), written as `forward_m`, `lateral_m`, `theta_deg`.
    #[serde(flatten, with = "correction_fields")]
    pub correction: Pose2,
    /// Agreement (soft count of image lines on model lines) at the given pose and after.
    pub agreement_given: f64,
    /// Agreement at the refined pose (the same soft count).
    pub agreement_refined: f64,
    /// The vertical and horizontal image lines agreement can count.
    pub(crate) lines_scored: usize,
    /// Gauss-Newton iterations run.
    pub iterations: u32,
    /// Image lines associated with a model line at the last iteration.
    pub(crate) lines_matched: usize,
    /// Pose components held at the given value because the lines did not
    /// constrain them (`forward`, `lateral`, `heading`).
    pub held: Vec<String>,
    /// Whether the correction was kept (a non-zero correction that explains
    /// the image lines no worse than the given pose).
    pub accepted: bool,
    /// The thresholds' `refinement.doubt_lines_min` and
    /// `refinement.doubt_explained_min`, for [`Refinement::pose_doubtful`]
    /// (not part of the report).
    #[serde(skip)]
    doubt: (u32, f64),
    /// What the image lines say about the correction (forward m, left m,
    /// heading rad): the inverse of its covariance where it was accepted,
    /// zero where the given pose stands ([`crate::detect::refine::Solution::information`];
    /// not part of the report: the map's sightings carry what it made).
    #[serde(skip)]
    pub(crate) information: nalgebra::Matrix3<f64>,
}

impl Refinement {
    /// Share of the scored image lines the model explains at the refined pose.
    pub(crate) fn explained(&self) -> f64 {
        if self.lines_scored == 0 {
            1.0
        } else {
            self.agreement_refined / self.lines_scored as f64
        }
    }

    /// Too few image lines lie on model lines for the pose to be believed:
    /// the robot is probably not where it says (or the model is wrong).
    pub(crate) fn pose_doubtful(&self) -> bool {
        let (lines_min, explained_min) = self.doubt;
        self.lines_scored >= lines_min as usize && self.explained() < explained_min
    }
}

/// A refinement's correction as the report writes it: forward and left in
/// metres, the heading in degrees.
mod correction_fields {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use crate::frames::Pose2;

    #[derive(Serialize, Deserialize)]
    struct Fields {
        forward_m: f64,
        lateral_m: f64,
        theta_deg: f64,
    }

    pub(crate) fn serialize<S: Serializer>(p: &Pose2, s: S) -> Result<S::Ok, S::Error> {
        Fields {
            forward_m: p.x,
            lateral_m: p.y,
            theta_deg: p.theta_deg(),
        }
        .serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Pose2, D::Error> {
        let f = Fields::deserialize(d)?;
        Ok(Pose2::new(
            f.forward_m,
            f.lateral_m,
            crate::frames::deg::radians_of_degrees(f.theta_deg),
        ))
    }
}

/// Correct `given` so the model lines explain `lines` best
/// (`crate::detect::refine::solve`: one model view, its 3-D line ends
/// re-projected analytically, Gauss-Newton with re-association), then make
/// the model view at the corrected pose. The correction is kept only if its
/// agreement with the image lines is no worse than the given pose's;
/// otherwise (and with too few lines to go on) `given` is returned as it
/// was, with its view. Costs two model views at most. Deterministic.
pub fn refine_pose(
    s: &Setup<'_>,
    given: FramedPose,
    lines: &[ImageLine],
) -> Result<(FramedPose, ModelView, Refinement), ViewError> {
    let body = given.body_in_world(s.world)?;
    let (pose, _, view, refinement) = refine_at(s, given, body, lines)?;
    Ok((pose, view, refinement))
}

/// [`refine_pose`] of `given`, whose body pose ([`FramedPose::body_in`]) is
/// `body0`; also the body pose of the pose returned.
fn refine_at(
    s: &Setup<'_>,
    given: FramedPose,
    body0: Pose2,
    lines: &[ImageLine],
) -> Result<(FramedPose, Pose2, ModelView, Refinement), ViewError> {
    let t = &s.thresholds.refinement;
    let given_view = view_at(s.scene, s.camera, body0, &s.thresholds.model_lines);
    let given_model = scored_model_lines(&given_view);
    let given_score = agreement(lines, &given_model, t.agreement_sigma_px, t.flat_max_deg);
    let sol = solve(lines, &given_model, s.camera, t);
    let mut off = sol.offset;
    let mut refined = (given, body0, given_view, given_score);
    if off != Pose2::IDENTITY {
        let pose = FramedPose::from_body(&s.world.frame, body0.compose(&off), given.frame);
        // The view is made at the refined pose as the report states it
        // (through its degrees), the pose a run given the refined poses
        // would start from.
        let at = pose.body_in_world(s.world)?;
        let view = view_at(s.scene, s.camera, at, &s.thresholds.model_lines);
        let score = agreement(
            lines,
            &scored_model_lines(&view),
            t.agreement_sigma_px,
            t.flat_max_deg,
        );
        if score >= refined.3 {
            refined = (pose, at, view, score);
        } else {
            off = Pose2::IDENTITY;
        }
    }
    let (pose, at, view, refined_score) = refined;
    let body = body0.compose(&off);
    let refinement = Refinement {
        pose,
        robot_pose: s.world.frame.vision_local_to_robot(body),
        correction: off,
        agreement_given: given_score,
        agreement_refined: refined_score,
        lines_scored: lines
            .iter()
            .filter(|l| l.orientation != crate::vision::Orientation::Diagonal)
            .count(),
        iterations: sol.iterations,
        lines_matched: sol.lines_matched,
        held: ["forward", "lateral", "heading"]
            .iter()
            .zip(sol.held)
            .filter(|(_, h)| *h)
            .map(|(n, _)| n.to_string())
            .collect(),
        accepted: off != Pose2::IDENTITY,
        doubt: (t.doubt_lines_min, t.doubt_explained_min),
        information: if off != Pose2::IDENTITY {
            sol.information
        } else {
            nalgebra::Matrix3::zeros()
        },
    };
    Ok((pose, at, view, refinement))
}

/// The model lines agreement and refinement look at: all of them, vertical first.
fn scored_model_lines(view: &ModelView) -> Vec<ModelLine> {
    view.vertical
        .iter()
        .chain(&view.horizontal)
        .cloned()
        .collect()
}

/// A frame's image lines, as every stage after them sees them.
#[derive(Debug, Clone)]
pub(crate) struct FrameLines {
    /// Every fitted line, moved into the ideal (undistorted) image.
    pub(crate) lines: Vec<ImageLine>,
    /// The frame's measured noise, grey levels ([`crate::vision::noise_sigma`]).
    pub(crate) noise_sigma: f64,
    /// The setup's thresholds in the camera's pixels ([`Thresholds::for_camera`]),
    /// raised to the frame's noise ([`Thresholds::for_noise`]).
    pub(crate) thresholds: Thresholds,
}

/// The image lines of `frame`: thresholds in this camera's pixels, adapted
/// to the frame's own noise (never below the file's levels), lines fitted,
/// then undistorted and classed vertical by the plumb line ([`orient_to_plumb`]). What [`run_frame`] starts with, and what camera
/// calibration reads.
pub(crate) fn frame_lines(s: &Setup<'_>, frame: &RgbImage) -> FrameLines {
    let noise_sigma = noise_sigma(frame);
    let thresholds = s.thresholds.for_camera(s.camera).for_noise(noise_sigma);
    let params = LineParams::from_thresholds(&thresholds);
    let mut lines = image_lines(frame, &params);
    undistort_lines(&mut lines, s.camera, &params);
    orient_to_plumb(&mut lines, s.camera, &params);
    FrameLines {
        lines,
        noise_sigma,
        thresholds,
    }
}

/// Run every stage on `frame` (already checked to be the camera's size)
/// seen from `pose` (refined first when `s.refine`). `image` names the frame
/// in the report.
pub fn run_frame(
    s: &Setup<'_>,
    pose: FramedPose,
    frame: &RgbImage,
    image: &str,
) -> Result<(DetectReport, StageTimings), PipelineError> {
    let given = pose.body_in_world(s.world)?;
    // Judged on the pose as given: a refinement of a few centimetres does
    // not make a pose inside a wall believable.
    let placement = placement(s, pose, given);
    let t0 = Instant::now();
    let FrameLines {
        lines,
        noise_sigma,
        thresholds: adapted,
    } = frame_lines(s, frame);
    let s = &Setup {
        thresholds: &adapted,
        ..*s
    };
    let image_lines_ms = ms(t0);

    let t1 = Instant::now();
    let (pose, body, view, refinement) = if s.refine {
        let (p, b, v, r) = refine_at(s, pose, given, &lines)?;
        (p, b, v, Some(r))
    } else {
        let view = view_at(s.scene, s.camera, given, &s.thresholds.model_lines);
        (pose, given, view, None)
    };
    let model_view_ms = ms(t1);

    let t2 = Instant::now();
    let robot_pose = s.world.frame.vision_local_to_robot(body);
    // Walls beside the robot bound the shift (thesis VI: "unless the world's walls leave less than L").
    let lateral_limits = match s
        .world
        .lateral_walls(body, s.thresholds.obstacles.robot_height_m)
    {
        (Some(left_m), Some(right_m)) => Some(LateralLimits { left_m, right_m }),
        _ => None,
    };
    let model_lines = scored_model_lines(&view);
    let floor = FloorRegion::of_view(&view, s.world, s.camera, body);
    // Colour profiles are measured where the image lines are: in the ideal image.
    let ideal = undistort_image(frame, s.camera);
    let mut detections = detect(
        &lines,
        &model_lines,
        &DetectParams {
            camera: s.camera,
            thresholds: s.thresholds,
            horizon_row: view.horizon_row,
            floor: Some(&floor),
            frame: Some(ideal.as_ref().unwrap_or(frame)),
            method: s.method,
            robot_pose: Some(robot_pose),
            lateral_limits,
            explain: s.explain,
        },
    );
    let mut trust = FrameTrust::assess(&lines, &model_lines, noise_sigma, s.thresholds);
    // A camera that sees no floor within the trusted range can say nothing
    // of the path, whatever the frame holds.
    if s.thresholds
        .camera_fit(s.camera)
        .serves_nothing(s.thresholds)
    {
        trust.unknown = Some(UnknownReason::NoFloorInTrustedRange);
    }
    trust.judge_pose(placement, refinement.as_ref());
    if let Some(why) = trust.unknown {
        let words = match &trust.detail {
            Some(d) => format!("{}: {d}", why.describe()),
            None => why.describe().to_string(),
        };
        detections.avoidance =
            crate::detect::Avoidance::unknown(s.thresholds.avoidance.clearance_m, &words);
    }
    let detect_ms = ms(t2);
    let report = DetectReport {
        image: image.to_string(),
        pose,
        robot_pose,
        pose_refinement: refinement,
        model_lines: view,
        floor_region: floor,
        trust,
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

/// Whether a frame can be trusted to decide anything, "clear" included.
/// Detection finds what the model does not explain; when the model explains
/// almost nothing (a wrong pose, a wrong world, a frame from elsewhere), or
/// there is almost nothing to explain (a black, white, blurred or noise-drowned
/// frame, on which a person may still see boxes the line finder cannot), an
/// empty obstacle list means nothing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameTrust {
    /// Vertical and horizontal image lines (those the model can explain).
    pub lines_scored: usize,
    /// Their share on model lines (soft count, kernel width `match_distance_px`).
    pub explained: f64,
    /// The frame's measured noise, grey levels ([`crate::vision::noise_sigma`]).
    pub(crate) noise_sigma: f64,
    /// Why nothing is decided; `None` when the frame is trusted.
    pub unknown: Option<UnknownReason>,
    /// What was wrong with the pose, in words, when `unknown` is about it
    /// (where the pose lies, how much of the image the model explains).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
    /// When `unknown` is about the pose and the frame was tried again with
    /// the same numbers read in the other frame (robot for vision, vision
    /// for robot; [`trusted_in_other_frame`]): whether it is trusted so.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub other_frame_trusted: Option<bool>,
}

/// Why a frame's decision is `unknown`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnknownReason {
    /// The robot's given position is not on the world's floor.
    PoseOffFloor,
    /// The camera would be inside a wall or a solid, or nearer a wall than
    /// its near clip distance (no view from there is believable).
    PoseInWall,
    /// Fewer image lines than `trust.lines_min`.
    TooLittleStructure,
    /// The model explains less than `trust.explained_min` of the image lines.
    ModelExplainsTooLittle,
    /// The frame's noise is above `trust.noise_sigma_max`.
    TooNoisy,
    /// The camera sees no floor nearer than `obstacles.max_trusted_range_m`
    /// (its mounting, or the thresholds, do not suit each other).
    NoFloorInTrustedRange,
    /// At the refined pose the model explains less than
    /// `refinement.doubt_explained_min` of the image lines (with at least
    /// `refinement.doubt_lines_min` of them): the pose is probably wrong.
    PoseDoubtful,
}

impl UnknownReason {
    /// Whether the reason points at the pose, the world or the camera
    /// (rather than at the frame's content, or at a camera whose mounting
    /// sees no floor the thresholds trust, which no pose can mend).
    pub fn about_the_pose(self) -> bool {
        !matches!(
            self,
            UnknownReason::TooLittleStructure
                | UnknownReason::TooNoisy
                | UnknownReason::NoFloorInTrustedRange
        )
    }

    /// The reason in words, for reports and messages.
    pub fn describe(self) -> &'static str {
        match self {
            UnknownReason::PoseOffFloor => "the pose is not on the floor of the world",
            UnknownReason::PoseInWall => "the pose puts the camera inside a wall",
            UnknownReason::PoseDoubtful => {
                "the model explains too little of the frame at the refined pose (is the pose, the world or the camera right?)"
            }
            UnknownReason::TooLittleStructure => {
                "the frame has too little structure (black, white, blurred or noisy)"
            }
            UnknownReason::ModelExplainsTooLittle => {
                "the model explains too little of the frame (is the pose, the world or the camera right?)"
            }
            UnknownReason::NoFloorInTrustedRange => {
                "the camera sees no floor within the trusted range (see `modelsight validate THRESHOLDS --camera CAMERA`)"
            }
            UnknownReason::TooNoisy => {
                "the frame is too noisy for its edges to be trusted (sensor noise above trust.noise_sigma_max)"
            }
        }
    }
}

impl FrameTrust {
    /// Judge a frame by its image lines against the model lines of the pose used.
    pub(crate) fn assess(
        lines: &[ImageLine],
        model: &[ModelLine],
        noise_sigma: f64,
        t: &Thresholds,
    ) -> FrameTrust {
        let lines_scored = lines
            .iter()
            .filter(|l| l.orientation != crate::vision::Orientation::Diagonal)
            .count();
        let explained = if lines_scored == 0 {
            0.0
        } else {
            // A kernel as wide as matching's tolerance: trust asks whether
            // the model explains the lines at all, not how finely (a pose a
            // few centimetres off still explains them).
            agreement(
                lines,
                model,
                t.matching.match_distance_px,
                t.refinement.flat_max_deg,
            ) / lines_scored as f64
        };
        let unknown = if noise_sigma > t.trust.noise_sigma_max {
            Some(UnknownReason::TooNoisy)
        } else if (lines_scored as u64) < t.trust.lines_min as u64 {
            Some(UnknownReason::TooLittleStructure)
        } else if explained < t.trust.explained_min {
            Some(UnknownReason::ModelExplainsTooLittle)
        } else {
            None
        };
        FrameTrust {
            lines_scored,
            explained,
            noise_sigma,
            unknown,
            detail: None,
            other_frame_trusted: None,
        }
    }

    /// Add what is known of the pose: where it lies (`placement`, which
    /// outranks every other reason), and whether refinement doubts it.
    pub(crate) fn judge_pose(
        &mut self,
        placement: Option<(UnknownReason, String)>,
        refinement: Option<&Refinement>,
    ) {
        if let Some((why, words)) = placement {
            self.unknown = Some(why);
            self.detail = Some(words);
            return;
        }
        if self.unknown.is_some() {
            return;
        }
        if let Some(r) = refinement.filter(|r| r.pose_doubtful()) {
            self.unknown = Some(UnknownReason::PoseDoubtful);
            self.detail = Some(format!(
                "{:.0}% of {} image lines on model lines",
                100.0 * r.explained() + 0.0,
                r.lines_scored
            ));
        }
    }
}

/// The frame the numbers of `pose` would be in if they were not in its own.
pub fn other_frame(frame: PoseFrame) -> PoseFrame {
    match frame {
        PoseFrame::Robot => PoseFrame::Vision,
        PoseFrame::Vision => PoseFrame::Robot,
    }
}

/// Would `frame` be trusted if the numbers of `pose` were in the other
/// frame (a log's robot-frame metres given as vision-frame inches, or the
/// reverse: the usual mistake behind a frame the model cannot explain)?
/// Runs every stage again at that pose.
pub fn trusted_in_other_frame(s: &Setup<'_>, pose: FramedPose, frame: &RgbImage) -> bool {
    let other = FramedPose {
        frame: other_frame(pose.frame),
        ..pose
    };
    let quiet = Setup {
        explain: false,
        ..*s
    };
    run_frame(&quiet, other, frame, "").is_ok_and(|(r, _)| r.trust.unknown.is_none())
}

/// Whether the given pose can be where the robot is: its position on the
/// floor, the camera clear of every wall and solid by the camera's near
/// clip distance (nearer, the model view clips the wall away). `None` when
/// it can; otherwise the reason and where, in the pose's own units.
fn placement(s: &Setup<'_>, pose: FramedPose, body: Pose2) -> Option<(UnknownReason, String)> {
    let w = s.world;
    let m = w.units.metres();
    let place = |x: f64, y: f64| match pose.frame {
        PoseFrame::Vision => format!("({:.3}, {:.3}) {}", x / m, y / m, w.units.name()),
        PoseFrame::Robot => {
            let r = w.frame.vision_local_to_robot(Pose2::new(x, y, 0.0));
            format!("({:.3}, {:.3}) m", r.x, r.y)
        }
    };
    if !w.on_floor(body.x, body.y) {
        return Some((
            UnknownReason::PoseOffFloor,
            format!(
                "the pose {} is not on the floor of world `{}` (give poses in the frame the log has: --frame robot for metres in the robot frame, vision for the world's units; `modelsight world info` shows the world's extent)",
                place(body.x, body.y),
                w.name
            ),
        ));
    }
    let c = s.camera;
    let cam = body.compose(&Pose2::new(c.forward_m, c.lateral_m, 0.0));
    let at = place(cam.x, cam.y);
    if !w.on_floor(cam.x, cam.y) {
        return Some((
            UnknownReason::PoseInWall,
            format!(
                "the camera at {at} is not on the floor of world `{}`",
                w.name
            ),
        ));
    }
    if let Some(solid) = w.solid_at(cam.x, cam.y, c.height_m) {
        return Some((
            UnknownReason::PoseInWall,
            format!("the camera at {at} is inside `{solid}`"),
        ));
    }
    w.wall_within(cam.x, cam.y, c.near_m).map(|d| {
        (
            UnknownReason::PoseInWall,
            format!(
                "the camera at {at} is {:.1} cm from a wall, nearer than its near clip distance ({:.1} cm)",
                100.0 * d,
                100.0 * c.near_m
            ),
        )
    })
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}
