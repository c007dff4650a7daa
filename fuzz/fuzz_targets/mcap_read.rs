//! MCAP reading as recorded runs do it: every message of a stream in file
//! order, each decoded by `decode_message` as its encodings and schema say
//! (ROS 2 CDR or Foxglove protobuf). Neither a damaged file nor a hostile
//! payload may panic or allocate from a corrupt length.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::record::{McapMessages, decode_message};

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz.mcap");
    for m in McapMessages::from_reader(path, data).take(10_000) {
        let Ok(m) = m else { break };
        let _ = decode_message(&m, None);
    }
});
