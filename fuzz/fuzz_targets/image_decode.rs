//! Image decoding as `lines`, `detect` and `overlay` do it: format guessed
//! from the content, size and memory limits, 8-bit RGB only; then image
//! lines on whatever decodes (a small frame, so each run stays fast).
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::vision::{LineParams, decode_rgb, image_lines};

fuzz_target!(|data: &[u8]| {
    if let Ok(img) = decode_rgb(data, "fuzz.png", None) {
        if u64::from(img.width()) * u64::from(img.height()) <= 1 << 20 {
            let p = LineParams::from_thresholds(&modelsight::thresholds::Thresholds::yamabico());
            let _ = image_lines(&img, &p);
        }
    }
});
