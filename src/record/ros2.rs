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
use image::RgbImage;
use serde::Deserialize;

use crate::frames::Pose2;

/// What a message carries, once decoded.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    /// A camera frame, 8-bit RGB.
    Frame(RgbImage),
    /// The robot's pose in its global frame (metres, radians; REP 103).
    Pose(StampedPose),
}

/// A pose with the time its header gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StampedPose {
    /// The header's stamp, nanoseconds.
    pub stamp_ns: i64,
    pub pose: Pose2,
}

/// The schemas decoded here.
pub const IMAGE: &str = "sensor_msgs/msg/Image";
pub const COMPRESSED_IMAGE: &str = "sensor_msgs/msg/CompressedImage";
pub const POSE_STAMPED: &str = "geometry_msgs/msg/PoseStamped";
pub const POSE_WITH_COVARIANCE_STAMPED: &str = "geometry_msgs/msg/PoseWithCovarianceStamped";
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

#[derive(Debug, Deserialize)]
struct Image {
    #[allow(dead_code)]
    header: Header,
    height: u32,
    width: u32,
    encoding: String,
    #[allow(dead_code)]
    is_bigendian: u8,
    step: u32,
    data: Vec<u8>,
}

#[derive(Debug, Deserialize)]
struct CompressedImage {
    #[allow(dead_code)]
    header: Header,
    #[allow(dead_code)]
    format: String,
    data: Vec<u8>,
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

/// Largest image decoded, pixels (the limit image files have).
const MAX_PIXELS: u64 = crate::vision::MAX_IMAGE_BYTES / 3;

/// Decode one CDR message of `schema`; `expected` is the camera's frame
/// size, which an image must have. `Err` says why (in words; the caller
/// adds the file, topic and time).
pub fn decode(schema: &str, data: &[u8], expected: Option<(u32, u32)>) -> Result<Decoded, String> {
    match schema {
        IMAGE => raw_frame(cdr(data)?, expected).map(Decoded::Frame),
        COMPRESSED_IMAGE => {
            let m: CompressedImage = cdr(data)?;
            crate::vision::decode_rgb(m.data, "compressed image", expected)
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
fn cdr<T: for<'de> Deserialize<'de>>(data: &[u8]) -> Result<T, String> {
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
    // Yaw (about z, counter-clockwise) of the quaternion, REP 103.
    let yaw = (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z));
    let pose = Pose2::new(p.position.x, p.position.y, yaw);
    if !pose.is_finite() {
        return Err(format!(
            "the pose ({}, {}) with quaternion ({}, {}, {}, {}) is not finite",
            p.position.x, p.position.y, q.x, q.y, q.z, q.w
        ));
    }
    Ok(Decoded::Pose(StampedPose {
        stamp_ns: h.stamp.sec as i64 * 1_000_000_000 + h.stamp.nanosec as i64,
        pose,
    }))
}

/// A raw image as 8-bit RGB. Its size must be the camera's, its step at
/// least a row's bytes and its data at least `height * step` bytes.
fn raw_frame(m: Image, expected: Option<(u32, u32)>) -> Result<RgbImage, String> {
    let (w, h) = (m.width, m.height);
    if let Some((ew, eh)) = expected
        && (w, h) != (ew, eh)
    {
        return Err(format!(
            "the image is {w} x {h}, the camera's frames are {ew} x {eh}"
        ));
    }
    if w == 0 || h == 0 || w as u64 * h as u64 > MAX_PIXELS {
        return Err(format!(
            "an image of {w} x {h} pixels is empty or too large"
        ));
    }
    // Bytes per pixel, and where R, G and B are among them.
    let (channels, [ri, gi, bi]): (usize, [usize; 3]) = match m.encoding.as_str() {
        "rgb8" => (3, [0, 1, 2]),
        "bgr8" => (3, [2, 1, 0]),
        "rgba8" => (4, [0, 1, 2]),
        "bgra8" => (4, [2, 1, 0]),
        "mono8" => (1, [0, 0, 0]),
        other => {
            return Err(format!(
                "image encoding `{other}` is not one modelsight reads (rgb8, bgr8, rgba8, bgra8, mono8)"
            ));
        }
    };
    let row = w as usize * channels;
    let step = m.step as usize;
    if step < row {
        return Err(format!(
            "the step {step} is less than a row of {w} {} pixels ({row} bytes)",
            m.encoding
        ));
    }
    if (m.data.len() as u64) < h as u64 * step as u64 {
        return Err(format!(
            "{} bytes of data are too few for {h} rows of step {step}",
            m.data.len()
        ));
    }
    let mut out = Vec::with_capacity(w as usize * h as usize * 3);
    for r in m.data.chunks_exact(step).take(h as usize) {
        for px in r[..row].chunks_exact(channels) {
            out.extend_from_slice(&[px[ri], px[gi], px[bi]]);
        }
    }
    RgbImage::from_raw(w, h, out).ok_or_else(|| "image buffer size mismatch".to_string())
}
