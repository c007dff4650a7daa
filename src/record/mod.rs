//! Recorded runs: what a robot logged, read back. MCAP files are streamed
//! message by message ([`mcap_file`]), so memory follows the largest
//! record, not the length of the log. Each message is decoded by
//! [`decode_message`], which chooses by the channel's encodings: ROS 2
//! messages in CDR ([`ros2`]: `sensor_msgs` images, `PoseStamped`,
//! `PoseWithCovarianceStamped`, `Odometry`) and Foxglove messages in
//! protobuf ([`foxglove`]: `RawImage`, `CompressedImage`, `PoseInFrame`)
//! give the same camera frames and robot poses ([`Decoded`]).
//! [`classify`] says which channels carry images or poses that can be
//! decoded, for listing a file's topics.
//!
//! Lengths read from a file are bounded before anything is allocated from
//! them: a record longer than `mcap_file::MAX_RECORD_BYTES`, a field of
//! a record longer than the record (`layout`), a CDR sequence or a
//! protobuf field longer than its payload, an image larger than the frame
//! limits are errors naming the file and the place. Chunk, data-section and
//! summary CRCs are checked where the writer stored them; a chunk cut short
//! or failing its CRC keeps what parses of it ([`mcap_file`]).
//!
//! This is the reading half of recorded runs; [`crate::run`] pairs frames
//! with poses and runs the pipeline over them.

mod decoded;
pub mod foxglove;
pub mod ground_truth;
mod layout;
pub mod mcap_file;
pub(crate) mod message;
mod pixels;
pub mod ros2;

pub use crate::frames::StampedPose;
pub use decoded::Decoded;
pub use ground_truth::{GroundTruth, TruthBox, Xy};
pub use mcap_file::{McapMessages, RawMessage, RecordError};
pub use message::{MessageKind, classify, decode_message};
