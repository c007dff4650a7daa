//! Foxglove messages in protobuf (the `protobuf` message encoding with
//! `protobuf` schemas, as the Foxglove SDK and `mcap-protobuf-support`
//! write them): camera frames from `foxglove.RawImage` and
//! `foxglove.CompressedImage` (PNG, JPEG), robot poses from
//! `foxglove.PoseInFrame`.
//!
//! The messages are decoded with `prost` into the structs below, written by
//! hand from the schemas of `foxglove-schemas-protobuf` 0.4.0 (field
//! numbers and types as its descriptors give them). Only the fields used
//! are declared; protobuf readers skip the others, so a `frame_id` that is
//! not UTF-8 does not stop a frame. The schema carried in the file (a
//! `FileDescriptorSet`) is not compared with these: the schema's name
//! chooses the struct. `prost` refuses a length longer than the bytes left
//! before allocating anything from it.

use prost::Message;

use super::decoded::{Decoded, planar_pose};
use super::pixels::{RawRows, rgb_from_rows};

/// The schemas decoded here.
pub const RAW_IMAGE: &str = "foxglove.RawImage";
/// A compressed image (JPEG or PNG).
pub const COMPRESSED_IMAGE: &str = "foxglove.CompressedImage";
/// A pose in a named frame (the robot's pose where a log gives it).
pub const POSE_IN_FRAME: &str = "foxglove.PoseInFrame";

/// Whether [`decode`] reads messages of this schema as images.
pub(crate) fn is_image(schema: &str) -> bool {
    schema == RAW_IMAGE || schema == COMPRESSED_IMAGE
}

/// Whether [`decode`] reads messages of this schema as poses.
pub(crate) fn is_pose(schema: &str) -> bool {
    schema == POSE_IN_FRAME
}

/// `google.protobuf.Timestamp`.
#[derive(Clone, PartialEq, Message)]
struct Timestamp {
    #[prost(int64, tag = "1")]
    seconds: i64,
    #[prost(int32, tag = "2")]
    nanos: i32,
}

/// `foxglove.RawImage` (timestamp, tag 1, and frame_id, tag 7, are not
/// read: a frame's time is its log time, as for ROS 2 images).
#[derive(Clone, PartialEq, Message)]
struct RawImage {
    #[prost(fixed32, tag = "2")]
    width: u32,
    #[prost(fixed32, tag = "3")]
    height: u32,
    #[prost(string, tag = "4")]
    encoding: String,
    #[prost(fixed32, tag = "5")]
    step: u32,
    #[prost(bytes = "vec", tag = "6")]
    data: Vec<u8>,
}

/// `foxglove.CompressedImage` (timestamp, tag 1, and frame_id, tag 4, are
/// not read).
#[derive(Clone, PartialEq, Message)]
struct CompressedImage {
    #[prost(bytes = "vec", tag = "2")]
    data: Vec<u8>,
    #[prost(string, tag = "3")]
    format: String,
}

/// `foxglove.Vector3`.
#[derive(Clone, PartialEq, Message)]
struct Vector3 {
    #[prost(double, tag = "1")]
    x: f64,
    #[prost(double, tag = "2")]
    y: f64,
    #[prost(double, tag = "3")]
    z: f64,
}

/// `foxglove.Quaternion`.
#[derive(Clone, PartialEq, Message)]
struct Quaternion {
    #[prost(double, tag = "1")]
    x: f64,
    #[prost(double, tag = "2")]
    y: f64,
    #[prost(double, tag = "3")]
    z: f64,
    #[prost(double, tag = "4")]
    w: f64,
}

/// `foxglove.Pose`.
#[derive(Clone, PartialEq, Message)]
struct Pose {
    #[prost(message, optional, tag = "1")]
    position: Option<Vector3>,
    #[prost(message, optional, tag = "2")]
    orientation: Option<Quaternion>,
}

/// `foxglove.PoseInFrame` (frame_id, tag 2, is not read).
#[derive(Clone, PartialEq, Message)]
struct PoseInFrame {
    #[prost(message, optional, tag = "1")]
    timestamp: Option<Timestamp>,
    #[prost(message, optional, tag = "3")]
    pose: Option<Pose>,
}

/// Decode one protobuf message of `schema`; `expected` is the camera's
/// frame size, which an image must have. `Err` says why (in words; the
/// caller adds the file, topic and time).
pub fn decode(schema: &str, data: &[u8], expected: Option<(u32, u32)>) -> Result<Decoded, String> {
    match schema {
        RAW_IMAGE => {
            let m: RawImage = protobuf(data, schema)?;
            let rows = RawRows {
                width: m.width,
                height: m.height,
                encoding: &m.encoding,
                step: m.step,
                data: &m.data,
            };
            rgb_from_rows(&rows, expected).map(Decoded::Frame)
        }
        COMPRESSED_IMAGE => {
            let m: CompressedImage = protobuf(data, schema)?;
            // The format names the codec; an empty one is left to the
            // decoder's guess from the data, as for ROS 2 messages.
            match m.format.to_ascii_lowercase().as_str() {
                "" | "png" | "jpeg" | "jpg" => {}
                other => {
                    return Err(format!(
                        "compressed image format `{other}` is not one modelsight reads (jpeg, png)"
                    ));
                }
            }
            crate::input::decode_rgb(&m.data, "in the message", expected)
                .map(Decoded::Frame)
                .map_err(|e| e.to_string())
        }
        POSE_IN_FRAME => {
            let m: PoseInFrame = protobuf(data, schema)?;
            let pose = m
                .pose
                .ok_or_else(|| "the foxglove.PoseInFrame has no pose".to_string())?;
            // Absent submessages are their defaults (protobuf 3): time 0, the
            // origin, and an all-zero quaternion, whose yaw is 0.
            let p = pose.position.unwrap_or_default();
            let q = pose.orientation.unwrap_or_default();
            let stamp_ns = stamp_ns(m.timestamp.unwrap_or_default())?;
            planar_pose(stamp_ns, p.x, p.y, [q.x, q.y, q.z, q.w]).map(Decoded::Pose)
        }
        other => Err(format!(
            "protobuf schema `{other}` is not one modelsight reads ({RAW_IMAGE}, {COMPRESSED_IMAGE}, {POSE_IN_FRAME})"
        )),
    }
}

/// Decode a whole payload as `T`.
fn protobuf<T: Message + Default>(data: &[u8], schema: &str) -> Result<T, String> {
    T::decode(data).map_err(|e| format!("not a valid {schema} protobuf message: {e}"))
}

/// A timestamp in nanoseconds; `Err` if its nanoseconds are out of their
/// range (0 to 999,999,999) or it does not fit in an `i64` of nanoseconds
/// (beyond the year 2262).
fn stamp_ns(t: Timestamp) -> Result<i64, String> {
    if !(0..1_000_000_000).contains(&t.nanos) {
        return Err(format!(
            "the timestamp's nanoseconds {} are not between 0 and 999999999",
            t.nanos
        ));
    }
    t.seconds
        .checked_mul(1_000_000_000)
        .and_then(|s| s.checked_add(t.nanos as i64))
        .ok_or_else(|| {
            format!(
                "the timestamp of {} s is beyond what nanoseconds since 1970 can hold",
                t.seconds
            )
        })
}
