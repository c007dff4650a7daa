//! Recorded runs: what a robot logged, read back. MCAP files are streamed
//! message by message ([`mcap_file`]), so memory follows the largest
//! record, not the length of the log; ROS 2 messages are decoded from CDR
//! ([`ros2`]) into camera frames and robot poses.
//!
//! Lengths read from a file are bounded before anything is allocated from
//! them: a record longer than [`mcap_file::MAX_RECORD_BYTES`], a CDR
//! sequence longer than its payload, an image larger than the frame limits
//! are errors naming the file and the place. One gap is known: the `mcap`
//! crate (0.26) reserves a record's inner string length unchecked (see
//! FUZZING.md and the ignored test in `tests/record.rs`).
//!
//! This is the reading half of recorded runs (issue 8); pairing frames with
//! poses, manifests, the `run` command and its reports come next.

pub mod ground_truth;
pub mod mcap_file;
pub mod ros2;

pub use ground_truth::{GroundTruth, TruthBox};
pub use mcap_file::{McapMessages, RawMessage, RecordError};
pub use ros2::{Decoded, StampedPose, decode};

/// What a message is, for choosing topics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageKind {
    Image,
    Pose,
}

/// The kind of message a channel carries, `None` when modelsight cannot decode it.
pub fn classify(
    schema_name: &str,
    schema_encoding: &str,
    message_encoding: &str,
) -> Option<MessageKind> {
    if message_encoding != "cdr" || schema_encoding != "ros2msg" {
        return None;
    }
    if ros2::is_image(schema_name) {
        Some(MessageKind::Image)
    } else if ros2::is_pose(schema_name) {
        Some(MessageKind::Pose)
    } else {
        None
    }
}

/// Decode one message by its encodings and schema.
pub fn decode_message(m: &RawMessage, expected: Option<(u32, u32)>) -> Result<Decoded, String> {
    match (m.message_encoding.as_str(), m.schema_encoding.as_str()) {
        ("cdr", "ros2msg") => decode(&m.schema_name, &m.data, expected),
        (enc, _) => Err(format!(
            "message encoding `{enc}` is not one modelsight reads (cdr)"
        )),
    }
}
