//! Pose CSV as `modelsight frames` reads it from standard input: bounded
//! lines, byte-order mark, header, comments, numbers; three or six a line.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::frames::csv::PoseCsv;

fuzz_target!(|data: &[u8]| {
    let Some((&k, rest)) = data.split_first() else {
        return;
    };
    let n = if k % 2 == 0 { 3 } else { 6 };
    for item in PoseCsv::new(rest, n) {
        if let Ok((_, v)) = item {
            assert_eq!(v.len(), n);
            assert!(v.iter().all(|x| x.is_finite()));
        }
    }
});
