//! Protobuf payloads decoded as each Foxglove message type recorded runs
//! read: the first byte chooses the type, the rest is the payload.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::record::foxglove;

fuzz_target!(|data: &[u8]| {
    let Some((&k, payload)) = data.split_first() else {
        return;
    };
    let schema = [
        foxglove::RAW_IMAGE,
        foxglove::COMPRESSED_IMAGE,
        foxglove::POSE_IN_FRAME,
    ][k as usize % 3];
    let _ = foxglove::decode(schema, payload, Some((8, 6)));
});
