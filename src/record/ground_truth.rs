//! Ground truth carried in a recorded run: the `/ground_truth` channel
//! (JSON message encoding, schema `modelsight.GroundTruth` with a JSON
//! Schema), one message at each image's log time, listing the boxes the
//! camera sees, relative to the *true* camera pose (the reported pose may
//! differ). `synth` writes it; `run` scores against it.

use serde::{Deserialize, Serialize};

/// The topic ground truth is logged on.
pub const TOPIC: &str = "/ground_truth";
/// Its schema name (schema encoding `jsonschema`, message encoding `json`).
pub const SCHEMA_NAME: &str = "modelsight.GroundTruth";
/// The JSON Schema written with the channel.
pub const JSON_SCHEMA: &str = r#"{"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "modelsight.GroundTruth", "type": "object", "required": ["stamp_ns", "boxes"], "properties": {"stamp_ns": {"type": "integer"}, "boxes": {"type": "array", "items": {"type": "object", "required": ["range_m", "lateral_left_m", "lateral_right_m", "width_m", "height_m"], "properties": {"range_m": {"type": "number"}, "lateral_left_m": {"type": "number"}, "lateral_right_m": {"type": "number"}, "width_m": {"type": "number"}, "height_m": {"type": "number"}, "partial": {"type": "boolean"}}}}}}"#;

/// What one frame shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// The image's log time, nanoseconds.
    pub stamp_ns: u64,
    pub boxes: Vec<TruthBox>,
}

/// One box, camera-relative at the true pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TruthBox {
    /// Horizontal distance along the true heading from the camera to the
    /// box's front face, metres.
    pub range_m: f64,
    /// Robot-local y (left positive) of the front face's vertical edges, metres.
    pub lateral_left_m: f64,
    pub lateral_right_m: f64,
    pub width_m: f64,
    pub height_m: f64,
    /// The image's border cuts the box: some of its front face is out of
    /// view (below the bottom row, or past a side), though at least half of
    /// it shows. The measures above are still the whole box's. Absent (false)
    /// in logs written before partly seen boxes were listed.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub partial: bool,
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
            if !all.iter().all(|v| v.is_finite()) {
                return Err(format!("box {k} has a number that is not finite"));
            }
        }
        Ok(g)
    }
}
