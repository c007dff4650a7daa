//! Writing ROS 2 messages: the `ros2msg` schema texts and CDR payloads of
//! the three message types a synthetic run logs.
//!
//! A payload is the 4-byte encapsulation header `00 01 00 00` (plain CDR,
//! little endian) and the message serialized by `cdr-encoding`, whose
//! alignment counts from just after the header, as ROS 2's does. The
//! schema texts are the full definitions (the message, then every nested
//! type after a `====` line and `MSG: pkg/Type`) that `ros2 bag record`
//! writes and that `mcap-ros2-support` needs to decode; they are the texts of
//! `tests/data/mcap/make_fixtures.py`.

use byteorder::LittleEndian;
use serde::{Serialize, Serializer};

use crate::frames::Pose2;
use crate::record::ros2::{COMPRESSED_IMAGE, IMAGE, POSE_STAMPED};

/// The `std_msgs/Header` definitions every message below ends with.
const HEADER_DEFS: &str =
    "================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
";

/// The definition of `sensor_msgs/msg/Image`, without the header's.
const IMAGE_DEF: &str = "std_msgs/Header header
uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data
";

/// The definition of `sensor_msgs/msg/CompressedImage`, without the header's.
const COMPRESSED_DEF: &str = "std_msgs/Header header
string format
uint8[] data
";

/// The definition of `geometry_msgs/msg/PoseStamped` and its pose, without the header's.
const POSE_STAMPED_DEF: &str = "std_msgs/Header header
Pose pose
================================================================================
MSG: geometry_msgs/Pose
Point position
Quaternion orientation
================================================================================
MSG: geometry_msgs/Point
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x 0
float64 y 0
float64 z 0
float64 w 1
";

/// The schema name and full `ros2msg` text of a message type written here.
pub(crate) fn schema(name: &str) -> Option<String> {
    let body = match name {
        IMAGE => IMAGE_DEF,
        COMPRESSED_IMAGE => COMPRESSED_DEF,
        POSE_STAMPED => POSE_STAMPED_DEF,
        _ => return None,
    };
    Some(format!("{body}{HEADER_DEFS}"))
}

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, Serialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, Serialize)]
struct Header<'a> {
    stamp: Time,
    frame_id: &'a str,
}

/// A `uint8[]`: its length, then the bytes in one write (serde's default
/// for a slice would serialize them one by one).
#[derive(Debug, Clone, Copy)]
struct Bytes<'a>(&'a [u8]);

impl Serialize for Bytes<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(self.0)
    }
}

#[derive(Debug, Serialize)]
struct Image<'a> {
    header: Header<'a>,
    height: u32,
    width: u32,
    encoding: &'a str,
    is_bigendian: u8,
    step: u32,
    data: Bytes<'a>,
}

#[derive(Debug, Serialize)]
struct CompressedImage<'a> {
    header: Header<'a>,
    format: &'a str,
    data: Bytes<'a>,
}

#[derive(Debug, Serialize)]
struct Point {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Debug, Serialize)]
struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Debug, Serialize)]
struct Pose {
    position: Point,
    orientation: Quaternion,
}

#[derive(Debug, Serialize)]
struct PoseStamped<'a> {
    header: Header<'a>,
    pose: Pose,
}

/// Why a message could not be encoded.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum EncodeError {
    /// ROS 2 stamps count seconds in an `int32`.
    #[error("the time {stamp_ns} ns is past what a ROS 2 stamp holds (2^31 - 1 s)")]
    #[diagnostic(code(synth::stamp))]
    Stamp { stamp_ns: u64 },
    #[error("cannot encode a {schema} message: {reason}")]
    #[diagnostic(code(synth::cdr))]
    Cdr {
        schema: &'static str,
        reason: String,
    },
}

/// The largest log time a ROS 2 stamp can carry, nanoseconds.
pub(crate) const MAX_STAMP_NS: u64 = i32::MAX as u64 * 1_000_000_000 + 999_999_999;

fn stamp(stamp_ns: u64) -> Result<Time, EncodeError> {
    let sec =
        i32::try_from(stamp_ns / 1_000_000_000).map_err(|_| EncodeError::Stamp { stamp_ns })?;
    Ok(Time {
        sec,
        nanosec: (stamp_ns % 1_000_000_000) as u32,
    })
}

/// The encapsulation header and the little-endian CDR of `value`.
fn cdr<T: Serialize>(
    schema: &'static str,
    value: &T,
    size_hint: usize,
) -> Result<Vec<u8>, EncodeError> {
    let body =
        cdr_encoding::to_vec_with_size_hint::<T, LittleEndian>(value, size_hint).map_err(|e| {
            EncodeError::Cdr {
                schema,
                reason: e.to_string(),
            }
        })?;
    let mut out = Vec::with_capacity(body.len() + 4);
    out.extend_from_slice(&[0, 1, 0, 0]);
    out.extend_from_slice(&body);
    Ok(out)
}

/// A `sensor_msgs/msg/Image` of 8-bit RGB pixels (`rgb8`, rows `3 * width`
/// bytes apart).
pub(crate) fn image_rgb8(
    stamp_ns: u64,
    frame_id: &str,
    width: u32,
    height: u32,
    pixels: &[u8],
) -> Result<Vec<u8>, EncodeError> {
    let m = Image {
        header: Header {
            stamp: stamp(stamp_ns)?,
            frame_id,
        },
        height,
        width,
        encoding: "rgb8",
        is_bigendian: 0,
        step: width.saturating_mul(3),
        data: Bytes(pixels),
    };
    cdr(IMAGE, &m, pixels.len() + 128)
}

/// A `sensor_msgs/msg/CompressedImage` (`format` as image_transport names
/// it: `jpeg`, `png`).
pub(crate) fn compressed_image(
    stamp_ns: u64,
    frame_id: &str,
    format: &str,
    bytes: &[u8],
) -> Result<Vec<u8>, EncodeError> {
    let m = CompressedImage {
        header: Header {
            stamp: stamp(stamp_ns)?,
            frame_id,
        },
        format,
        data: Bytes(bytes),
    };
    cdr(COMPRESSED_IMAGE, &m, bytes.len() + 128)
}

/// A `geometry_msgs/msg/PoseStamped` of a planar pose (metres, radians; on
/// the floor, z = 0), its orientation the quaternion of the yaw about z.
pub(crate) fn pose_stamped(
    stamp_ns: u64,
    frame_id: &str,
    pose: Pose2,
) -> Result<Vec<u8>, EncodeError> {
    let (s, c) = (pose.theta / 2.0).sin_cos();
    let m = PoseStamped {
        header: Header {
            stamp: stamp(stamp_ns)?,
            frame_id,
        },
        pose: Pose {
            position: Point {
                x: pose.x,
                y: pose.y,
                z: 0.0,
            },
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: s,
                w: c,
            },
        },
    };
    cdr(POSE_STAMPED, &m, 128)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::ros2::{Decoded, decode};

    #[test]
    fn what_is_written_reads_back() {
        let p = pose_stamped(1_500_000_000_250, "map", Pose2::new(1.5, -0.25, 0.3)).unwrap();
        assert_eq!(&p[..4], &[0, 1, 0, 0]);
        let Ok(Decoded::Pose(sp)) = decode(POSE_STAMPED, &p, None) else {
            panic!("not a pose");
        };
        assert_eq!(sp.stamp_ns, 1_500_000_000_250);
        assert!((sp.pose.x - 1.5).abs() < 1e-15 && (sp.pose.y + 0.25).abs() < 1e-15);
        assert!((sp.pose.theta - 0.3).abs() < 1e-12);
        let px: Vec<u8> = (0..2 * 3 * 3).map(|v| v as u8).collect();
        let m = image_rgb8(7, "camera", 3, 2, &px).unwrap();
        let Ok(Decoded::Frame(img)) = decode(IMAGE, &m, Some((3, 2))) else {
            panic!("not a frame");
        };
        assert_eq!(img.as_raw(), &px);
        assert!(matches!(
            pose_stamped(MAX_STAMP_NS + 1, "map", Pose2::IDENTITY),
            Err(EncodeError::Stamp { .. })
        ));
        assert!(schema(POSE_STAMPED).unwrap().ends_with("uint32 nanosec\n"));
    }
}
