//! One entry for every logged message: [`decode_message`] picks the decoder
//! from the channel's message encoding and schema encoding (`cdr` with
//! ROS 2 schemas → [`ros2`], `protobuf` with protobuf schemas →
//! [`foxglove`]), and [`classify`] tells topic discovery
//! which channels carry images or poses it can decode.

use super::mcap_file::RawMessage;
use super::{foxglove, ros2};

pub use super::decoded::Decoded;

/// What a channel carries, as far as modelsight is concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageKind {
    /// Camera frames ([`Decoded::Frame`]).
    Image,
    /// Robot poses ([`Decoded::Pose`]).
    Pose,
}

/// The two ways of encoding a message modelsight decodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Codec {
    /// ROS 2 messages in CDR.
    Ros2Cdr,
    /// Foxglove schemas in protobuf.
    FoxgloveProtobuf,
}

/// The codec of a channel, from its encodings; `Err` says why there is none.
fn codec(schema_encoding: &str, message_encoding: &str) -> Result<Codec, String> {
    match (message_encoding, schema_encoding) {
        // rosbag2 writes `ros2msg` schemas, and `ros2idl` for types defined
        // only in IDL; the CDR payload is the same, and decoding goes by the
        // schema's name, not its text.
        ("cdr", "ros2msg" | "ros2idl") => Ok(Codec::Ros2Cdr),
        ("protobuf", "protobuf") => Ok(Codec::FoxgloveProtobuf),
        ("cdr", other) => Err(format!(
            "schema encoding `{other}` does not describe ROS 2 messages in CDR (ros2msg, ros2idl)"
        )),
        ("protobuf", other) => Err(format!(
            "schema encoding `{other}` does not describe protobuf messages (protobuf)"
        )),
        (other, _) => Err(format!(
            "message encoding `{other}` is not one modelsight reads (cdr, protobuf)"
        )),
    }
}

/// Whether messages of this schema and these encodings are images or poses
/// that [`decode_message`] reads; `None` for any channel it cannot decode
/// (other schemas, other encodings, ground truth).
pub fn classify(
    schema_name: &str,
    schema_encoding: &str,
    message_encoding: &str,
) -> Option<MessageKind> {
    let (image, pose) = match codec(schema_encoding, message_encoding).ok()? {
        Codec::Ros2Cdr => (ros2::is_image(schema_name), ros2::is_pose(schema_name)),
        Codec::FoxgloveProtobuf => (
            foxglove::is_image(schema_name),
            foxglove::is_pose(schema_name),
        ),
    };
    match (image, pose) {
        (true, _) => Some(MessageKind::Image),
        (_, true) => Some(MessageKind::Pose),
        _ => None,
    }
}

/// Decode one message by its encodings and schema; `expected` is the
/// camera's frame size, which an image must have. `Err` says why in words
/// (the caller adds the file, topic and time).
pub fn decode_message(m: &RawMessage, expected: Option<(u32, u32)>) -> Result<Decoded, String> {
    match codec(&m.schema_encoding, &m.message_encoding)? {
        Codec::Ros2Cdr => ros2::decode(&m.schema_name, &m.data, expected),
        Codec::FoxgloveProtobuf => foxglove::decode(&m.schema_name, &m.data, expected),
    }
}
