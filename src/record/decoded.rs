//! What the decoders give, shared by them and by the entry that picks one
//! ([`super::message`]): a camera frame or a stamped robot pose.

use image::RgbImage;

use crate::frames::{Pose2, StampedPose};

/// What a message carries, once decoded.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    /// A camera frame, 8-bit RGB.
    Frame(RgbImage),
    /// The robot's pose in its global frame (metres, radians; REP 103).
    Pose(StampedPose),
}

/// The planar pose of a position and an orientation quaternion `[x, y, z, w]`:
/// yaw about z, counter-clockwise (REP 103). `Err` if it is not finite.
pub(crate) fn planar_pose(
    stamp_ns: i64,
    x: f64,
    y: f64,
    [qx, qy, qz, qw]: [f64; 4],
) -> Result<StampedPose, String> {
    let yaw = (2.0 * (qw * qz + qx * qy)).atan2(1.0 - 2.0 * (qy * qy + qz * qz));
    let pose = Pose2::new(x, y, yaw);
    if !pose.is_finite() {
        return Err(format!(
            "the pose ({x}, {y}) with quaternion ({qx}, {qy}, {qz}, {qw}) is not finite"
        ));
    }
    crate::frames::check_pose_numbers(x, y, 0.0, 1.0, "m")?;
    Ok(StampedPose { stamp_ns, pose })
}
