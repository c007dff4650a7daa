//! Ground truth carried in a recorded run: the `/ground_truth` channel
//! (JSON message encoding, schema `modelsight.GroundTruth` with a JSON
//! Schema), one message at each image's log time, listing the boxes the
//! camera sees, relative to the *true* camera pose (the reported pose may
//! differ). `synth` writes it; `run` scores against it.
//!
//! Beyond what the dev set's messages hold, a message may give the true
//! pose (`pose_m`) and each box its identity across frames (`id`), the
//! centre of its front face on the floor in the robot's map frame
//! (`position_m`), and whether it is moving (`moving`): what the map's
//! tracks are scored against. Each is optional, and left out when absent.

use serde::{Deserialize, Serialize};

use crate::frames::Pose2;

/// The topic ground truth is logged on.
pub const TOPIC: &str = "/ground_truth";
/// Its schema name (schema encoding `jsonschema`, message encoding `json`).
pub const SCHEMA_NAME: &str = "modelsight.GroundTruth";
/// The JSON Schema written with the channel.
pub(crate) const JSON_SCHEMA: &str = r#"{"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "modelsight.GroundTruth", "type": "object", "required": ["stamp_ns", "boxes"], "properties": {"stamp_ns": {"type": "integer"}, "pose_m": {"type": "object", "required": ["x", "y", "theta_deg"], "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "theta_deg": {"type": "number"}}}, "boxes": {"type": "array", "items": {"type": "object", "required": ["range_m", "lateral_left_m", "lateral_right_m", "width_m", "height_m"], "properties": {"range_m": {"type": "number"}, "lateral_left_m": {"type": "number"}, "lateral_right_m": {"type": "number"}, "width_m": {"type": "number"}, "height_m": {"type": "number"}, "partial": {"type": "boolean"}, "id": {"type": "string"}, "position_m": {"type": "object", "required": ["x", "y"], "properties": {"x": {"type": "number"}, "y": {"type": "number"}}}, "moving": {"type": "boolean"}, "footprint_m": {"type": "array", "items": {"type": "object", "required": ["x", "y"], "properties": {"x": {"type": "number"}, "y": {"type": "number"}}}}}}}}}"#;

/// What one frame shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// The image's log time, nanoseconds.
    pub stamp_ns: u64,
    /// The true pose in the robot's map frame (metres, degrees), when known.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "crate::frames::deg::option"
    )]
    pub(crate) pose_m: Option<Pose2>,
    /// The boxes in view at that time.
    pub boxes: Vec<TruthBox>,
}

/// A point on the floor in the robot's map frame, metres (REP 103).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Xy {
    /// Metres along the map frame's x axis.
    pub x: f64,
    /// Metres along the map frame's y axis.
    pub y: f64,
}

/// One box, camera-relative at the true pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthBox {
    /// Horizontal distance along the true heading from the camera to the
    /// box's front face, metres.
    pub range_m: f64,
    /// Robot-local y (left positive) of the front face's vertical edges, metres.
    pub lateral_left_m: f64,
    /// Robot-local y (left positive) of the front face's right vertical edge, metres.
    pub lateral_right_m: f64,
    /// The box's width, metres.
    pub width_m: f64,
    /// The box's height above the floor, metres.
    pub height_m: f64,
    /// The image's border cuts the box: some of its front face is out of
    /// view (below the bottom row, or past a side), though at least half of
    /// it shows. The measures above are still the whole box's. Absent (false)
    /// in logs written before partly seen boxes were listed.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub partial: bool,
    /// The box's name: the same box in every frame that shows it (a box
    /// moved to a new place is another name there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) id: Option<String>,
    /// The centre of its front face on the floor, in the map frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) position_m: Option<Xy>,
    /// It is moving (a person walking).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub(crate) moving: bool,
    /// Its footprint's corners on the floor, in the map frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) footprint_m: Option<Vec<Xy>>,
}

impl GroundTruth {
    /// Parse one message; `Err` says why in words. Every number must be finite.
    pub fn from_json(data: &[u8]) -> Result<GroundTruth, String> {
        let g: GroundTruth =
            serde_json::from_slice(data).map_err(|e| format!("not a ground-truth message: {e}"))?;
        for (k, b) in g.boxes.iter().enumerate() {
            let all = [
                b.range_m,
                b.lateral_left_m,
                b.lateral_right_m,
                b.width_m,
                b.height_m,
            ];
            let at = b.position_m.map_or([0.0; 2], |p| [p.x, p.y]);
            let corners = b.footprint_m.iter().flatten().flat_map(|p| [p.x, p.y]);
            if !all
                .iter()
                .chain(&at)
                .copied()
                .chain(corners)
                .all(f64::is_finite)
            {
                return Err(format!("box {k} has a number that is not finite"));
            }
        }
        if let Some(p) = g.pose_m
            && !(p.x.is_finite() && p.y.is_finite() && p.theta.is_finite())
        {
            return Err("the true pose has a number that is not finite".into());
        }
        Ok(g)
    }
}
