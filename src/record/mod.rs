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
