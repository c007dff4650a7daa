//! CDR payloads decoded as each ROS 2 message type recorded runs read:
//! the first byte chooses the type, the rest is the payload.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::record::ros2;

fuzz_target!(|data: &[u8]| {
    let Some((&k, payload)) = data.split_first() else {
        return;
    };
    let schema = [
        ros2::IMAGE,
        ros2::COMPRESSED_IMAGE,
        ros2::POSE_STAMPED,
        ros2::POSE_WITH_COVARIANCE_STAMPED,
        ros2::ODOMETRY,
    ][k as usize % 5];
    let _ = ros2::decode(schema, payload, Some((8, 6)));
});
