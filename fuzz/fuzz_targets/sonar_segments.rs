//! Sonar wall segments as `world from-sonar` reads them (CSV, RON or JSON,
//! chosen by the first byte with the options), then the whole generation:
//! merging, joining, extruding and validating. Any input gives segments or
//! located findings, and then a world or a typed error; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::config::Document;
use modelsight::units::Units;
use modelsight::world::sonar::{SegmentFormat, SonarOptions, from_sonar, parse_segments};

fuzz_target!(|data: &[u8]| {
    let Some((&k, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let format = [SegmentFormat::Csv, SegmentFormat::Ron, SegmentFormat::Json][(k % 3) as usize];
    let doc = Document::from_text("fuzz", text);
    let Ok(segs) = parse_segments(&doc, format, Units::M) else {
        return;
    };
    let mut o = SonarOptions::new(2.6);
    o.orthogonal = k & 4 != 0;
    o.close_max = if k & 8 != 0 { 5.0 } else { 0.0 };
    if let Ok(g) = from_sonar(&segs, &o, Units::M, "fuzz") {
        assert!(g.boundary.len() >= 3);
    }
});
