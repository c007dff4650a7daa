//! ROS 2 messages in CDR (the `cdr` message encoding with `ros2msg`
//! schemas): camera frames from `sensor_msgs/msg/Image` and
//! `sensor_msgs/msg/CompressedImage`, robot poses from
//! `geometry_msgs/msg/PoseStamped`, `geometry_msgs/msg/PoseWithCovarianceStamped`
//! (what AMCL publishes) and `nav_msgs/msg/Odometry`.
//!
//! A CDR payload starts with a 4-byte encapsulation header whose second
//! byte gives the byte order (0 big endian, 1 little endian); the rest is
//! decoded with `cdr-encoding`, which refuses a sequence longer than the
//! bytes left instead of allocating it.

use byteorder::{BigEndian, LittleEndian};
use serde::Deserialize;

pub use super::decoded::Decoded;
use super::decoded::planar_pose;
use super::pixels::{RawRows, rgb_from_rows};

/// The schemas decoded here.
pub const IMAGE: &str = "sensor_msgs/msg/Image";
/// A compressed image (JPEG or PNG).
pub const COMPRESSED_IMAGE: &str = "sensor_msgs/msg/CompressedImage";
/// A pose with a header (the robot's pose where a log gives it).
pub const POSE_STAMPED: &str = "geometry_msgs/msg/PoseStamped";
/// AMCL's pose with its covariance.
pub const POSE_WITH_COVARIANCE_STAMPED: &str = "geometry_msgs/msg/PoseWithCovarianceStamped";
/// Odometry; its pose is used.
pub const ODOMETRY: &str = "nav_msgs/msg/Odometry";

/// Whether [`decode`] reads messages of this schema.
pub fn is_image(schema: &str) -> bool {
    schema == IMAGE || schema == COMPRESSED_IMAGE
}

/// Whether [`decode`] reads messages of this schema as poses.
pub fn is_pose(schema: &str) -> bool {
    matches!(
        schema,
        POSE_STAMPED | POSE_WITH_COVARIANCE_STAMPED | ODOMETRY
    )
}

#[derive(Debug, Deserialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}

#[derive(Debug, Deserialize)]
struct Header {
    stamp: Time,
    #[allow(dead_code)]
    frame_id: String,
}

/// Pixel data are borrowed from the message (a raw frame is copied once,
/// into the RGB image, not first into a vector byte by byte).
#[derive(Debug, Deserialize)]
struct Image<'a> {
    #[allow(dead_code)]
    header: Header,
    height: u32,
    width: u32,
    encoding: String,
    #[allow(dead_code)]
    is_bigendian: u8,
    step: u32,
    data: &'a [u8],
}

#[derive(Debug, Deserialize)]
struct CompressedImage<'a> {
    #[allow(dead_code)]
    header: Header,
    #[allow(dead_code)]
    format: String,
    data: &'a [u8],
}

#[derive(Debug, Deserialize)]
struct Point {
    x: f64,
    y: f64,
    #[allow(dead_code)]
    z: f64,
}

#[derive(Debug, Deserialize)]
struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Debug, Deserialize)]
struct Pose {
    position: Point,
    orientation: Quaternion,
}

#[derive(Debug, Deserialize)]
struct PoseStamped {
    header: Header,
    pose: Pose,
}

/// `float64[36]`: serde's arrays stop at 32, and CDR lays a fixed array
/// out as its elements in a row, so two arrays in a row read the same bytes.
#[derive(Debug, Deserialize)]
struct Covariance(#[allow(dead_code)] [f64; 32], #[allow(dead_code)] [f64; 4]);

#[derive(Debug, Deserialize)]
struct PoseWithCovariance {
    pose: Pose,
    #[allow(dead_code)]
    covariance: Covariance,
}

#[derive(Debug, Deserialize)]
struct PoseWithCovarianceStamped {
    header: Header,
    pose: PoseWithCovariance,
}

/// `nav_msgs/msg/Odometry` up to its pose (the twist that follows is not needed).
#[derive(Debug, Deserialize)]
struct Odometry {
    header: Header,
    #[allow(dead_code)]
    child_frame_id: String,
    pose: PoseWithCovariance,
}

/// Decode one CDR message of `schema`; `expected` is the camera's frame
/// size, which an image must have. `Err` says why (in words; the caller
/// adds the file, topic and time).
pub fn decode(schema: &str, data: &[u8], expected: Option<(u32, u32)>) -> Result<Decoded, String> {
    match schema {
        IMAGE => {
            let m: Image = cdr(data)?;
            let rows = RawRows {
                width: m.width,
                height: m.height,
                encoding: &m.encoding,
                step: m.step,
                data: m.data,
            };
            rgb_from_rows(&rows, expected).map(Decoded::Frame)
        }
        COMPRESSED_IMAGE => {
            let m: CompressedImage = cdr(data)?;
            crate::input::decode_rgb(m.data, "in the message", expected)
                .map(Decoded::Frame)
                .map_err(|e| e.to_string())
        }
        POSE_STAMPED => {
            let m: PoseStamped = cdr(data)?;
            stamped(&m.header, &m.pose)
        }
        POSE_WITH_COVARIANCE_STAMPED => {
            let m: PoseWithCovarianceStamped = cdr(data)?;
            stamped(&m.header, &m.pose.pose)
        }
        ODOMETRY => {
            let m: Odometry = cdr(data)?;
            stamped(&m.header, &m.pose.pose)
        }
        other => Err(format!("schema `{other}` is not one modelsight reads")),
    }
}

/// Strip the encapsulation header and decode in its byte order.
fn cdr<'de, T: Deserialize<'de>>(data: &'de [u8]) -> Result<T, String> {
    let (head, body) = data
        .split_at_checked(4)
        .ok_or_else(|| format!("{} bytes are too short for a CDR message", data.len()))?;
    let decoded = match head[1] {
        0 => cdr_encoding::from_bytes::<T, BigEndian>(body),
        1 => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        k => return Err(format!("CDR representation {k} is not plain CDR (0 or 1)")),
    };
    decoded
        .map(|(v, _)| v)
        .map_err(|e| format!("not a valid CDR message: {e}"))
}

fn stamped(h: &Header, p: &Pose) -> Result<Decoded, String> {
    let q = &p.orientation;
    // sec is an i32, so the product cannot overflow an i64.
    let stamp_ns = h.stamp.sec as i64 * 1_000_000_000 + h.stamp.nanosec as i64;
    planar_pose(stamp_ns, p.position.x, p.position.y, [q.x, q.y, q.z, q.w]).map(Decoded::Pose)
}
