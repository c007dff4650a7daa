//! Bad input never panics: arbitrary text, and the real world file with random
//! damage, always give diagnostics (or a clean pass), never a crash.

use std::path::Path;

use modelsight::config::Document;
use modelsight::validate::validate_document;
use modelsight::world::legacy::{ImportOptions, import_c};
use proptest::prelude::*;

const SPANAGEL: &str = include_str!("../worlds/spanagel-5th.ron");
const LEGACY: &str = include_str!("../worlds/legacy/spanagel-5th.h");
const CAMERA: &str = include_str!("../cameras/yamabico-jvc.ron");

/// Cut `text` at `at` (by chars), delete `del` chars and insert `ins` there.
fn damage(text: &str, at: usize, del: usize, ins: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let at = at % chars.len().max(1);
    let end = (at + del).min(chars.len());
    chars[..at]
        .iter()
        .chain(ins.chars().collect::<Vec<_>>().iter())
        .chain(chars[end..].iter())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,400}") {
        let doc = Document::from_text("random.ron", text.clone());
        let _ = validate_document(&doc, Path::new("."));
        let _ = import_c(&text, &ImportOptions::default());
    }

    #[test]
    fn damaged_world_never_panics(at in 0usize..200_000, del in 0usize..40, ins in "[()\\[\\],:\"a-z0-9. -]{0,6}") {
        let text = damage(SPANAGEL, at, del, &ins);
        let doc = Document::from_text("damaged.ron", text);
        let r = validate_document(&doc, Path::new("."));
        // Every diagnostic points inside the file.
        for d in &r.diagnostics {
            prop_assert!(d.line >= 1 && d.column >= 1);
        }
    }

    #[test]
    fn damaged_camera_never_panics(at in 0usize..2_000, del in 0usize..20, ins in "[()\\[\\],:a-z0-9. -]{0,6}") {
        let doc = Document::from_text("damaged.ron", damage(CAMERA, at, del, &ins));
        let _ = validate_document(&doc, Path::new("."));
    }

    #[test]
    fn damaged_legacy_source_never_panics(at in 0usize..120_000, del in 0usize..40, ins in "[();,=\"a-zA-Z0-9. -]{0,6}") {
        let _ = import_c(&damage(LEGACY, at, del, &ins), &ImportOptions::default());
    }
}
