//! MCAP reading as recorded runs do it: every message of a stream in file
//! order, each decoded as the ROS 2 message its schema names. Neither a
//! damaged file nor a hostile payload may panic or allocate from a corrupt
//! length.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::record::{McapMessages, ros2};

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz.mcap");
    for m in McapMessages::from_reader(path, data).take(10_000) {
        let Ok(m) = m else { break };
        let _ = ros2::decode(&m.schema_name, &m.data, None);
    }
});
