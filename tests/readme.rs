//! The README's RON examples are real files: each must validate with no errors,
//! so the documentation cannot drift from the formats.

use modelsight::config::Document;
use modelsight::validate::validate_document;

#[test]
fn readme_ron_examples_validate() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let blocks: Vec<&str> = readme
        .split("```ron\n")
        .skip(1)
        .filter_map(|b| b.split("```").next())
        .collect();
    assert!(
        blocks.len() >= 3,
        "expected world, camera and thresholds examples"
    );
    let mut kinds = Vec::new();
    for (i, b) in blocks.iter().enumerate() {
        let doc = Document::from_text(format!("README block {i}"), b.to_string());
        let r = validate_document(&doc, std::path::Path::new("."));
        let msgs: Vec<_> = r
            .diagnostics
            .iter()
            .map(|d| format!("{}:{} {} {}", d.line, d.column, d.code, d.message))
            .collect();
        assert_eq!(r.errors(), 0, "README block {i} has errors: {msgs:#?}");
        kinds.push(r.kind.map(|k| k.name()));
    }
    for k in ["world", "camera", "thresholds"] {
        assert!(kinds.contains(&Some(k)), "README shows no {k} example");
    }
    // The thresholds example is the shipped profile, value for value (as
    // written: angles and metres, before any camera sizes them in pixels).
    let shipped = modelsight::thresholds::Thresholds::shipped_file();
    let shown: Vec<modelsight::thresholds::Thresholds> = blocks
        .iter()
        .filter(|b| b.trim_start().starts_with("Thresholds("))
        .map(|b| modelsight::config::ron_options().from_str(b).unwrap())
        .collect();
    assert_eq!(shown.len(), 1);
    assert_eq!(
        shown[0], shipped,
        "README's thresholds differ from the shipped profile"
    );
}
