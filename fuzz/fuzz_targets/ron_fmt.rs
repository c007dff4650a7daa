//! `world fmt` on arbitrary text: it must not panic; what it formats it
//! formats for good (formatting the output again changes nothing) and
//! without changing its meaning (the parsed value, as `validate::same_meaning`
//! compares it, is equal before and after).
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::validate::same_meaning;
use modelsight::world::fmt::format_text;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(once) = format_text(&text) else {
        return;
    };
    assert_eq!(format_text(&once).as_deref(), Ok(once.as_str()), "not idempotent");
    assert_eq!(same_meaning(&text, &once), Ok(()), "meaning changed");
});
