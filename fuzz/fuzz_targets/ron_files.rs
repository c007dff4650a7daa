//! Every RON file kind through the same path as `modelsight validate`:
//! kind detection, deserialization, every semantic check, and locating the
//! findings (the span index). The first byte picks a kind's opening so the
//! fuzzer reaches each kind's checks, not only "cannot tell what kind".
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::config::Document;
use modelsight::validate::validate_document;

const OPENINGS: [&str; 7] = [
    "World(",
    "Camera(",
    "Thresholds(",
    "Palette(",
    "Obstacles(",
    "Scenario(",
    "",
];

fuzz_target!(|data: &[u8]| {
    let Some((&k, rest)) = data.split_first() else {
        return;
    };
    let text = format!(
        "{}{}",
        OPENINGS[k as usize % OPENINGS.len()],
        String::from_utf8_lossy(rest)
    );
    let doc = Document::from_text("fuzz.ron", text);
    // No files beside it: a URDF the input names is looked up here, and
    // whatever path it gives is read bounded.
    let report = validate_document(&doc, std::path::Path::new("/nonexistent-fuzz-dir"));
    for d in &report.diagnostics {
        // Rendering runs miette over the located spans (long lines, odd
        // offsets): it must not panic either.
        let _ = modelsight::output::render(d);
    }
});
