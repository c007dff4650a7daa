//! MCAP reading as recorded runs do it: every message of a stream in file
//! order (past damage that does not end the file, such as a chunk whose
//! CRC fails), each decoded by `decode_message` as its encodings and schema
//! say (ROS 2 CDR or Foxglove protobuf); the summary read from the end,
//! as `run` and `validate` read it; and the skim of the records' times. Neither a damaged file nor a
//! hostile payload may panic or allocate from a corrupt length.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::record::mcap_file::{TimeMap, read_summary};
use modelsight::record::{McapMessages, decode_message};

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz.mcap");
    for m in McapMessages::from_reader(path, data).take(10_000) {
        match m {
            Ok(m) => {
                let _ = decode_message(&m, None);
            }
            Err(e) if e.ends_file() => break,
            Err(_) => {}
        }
    }
    let _ = read_summary(&mut std::io::Cursor::new(data), data.len() as u64);
    let map = TimeMap::skim(&mut std::io::Cursor::new(data));
    let _ = map.earliest_from(data.len() as u64 / 2);
});
