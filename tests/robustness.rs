//! Bad input never panics: arbitrary text, and the real world file with random
//! damage, always give diagnostics (or a clean pass), never a crash. These
//! are the stable-toolchain side of fuzzing (they run in `cargo test`); the
//! coverage-guided targets are in `fuzz/` (see FUZZING.md).

mod common;

use std::path::Path;

use modelsight::config::Document;
use modelsight::frames::csv::PoseCsv;
use modelsight::validate::validate_document;
use modelsight::vision::decode_rgb;
use modelsight::world::legacy::{ImportOptions, import_c};
use proptest::prelude::*;

const SPANAGEL: &str = include_str!("../worlds/spanagel-5th.ron");
const LEGACY: &str = include_str!("../worlds/legacy/spanagel-5th.h");
const CAMERA: &str = include_str!("../cameras/yamabico-jvc.ron");
/// 32 x 24 RGB images written by Pillow (the fuzz targets' seeds).
const TINY_PNG: &[u8] = include_bytes!("../fuzz/seeds/image_decode/a.png");
const TINY_JPEG: &[u8] = include_bytes!("../fuzz/seeds/image_decode/b.jpg");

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
    // Small inputs, a millisecond or less a case in the debug build.
    #![proptest_config(common::proptest_config(1024))]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,400}") {
        let doc = Document::from_text("random.ron", text.clone());
        let _ = validate_document(&doc, Path::new("."));
        let _ = import_c(&text, &ImportOptions::default());
    }

    #[test]
    fn damaged_camera_never_panics(at in 0usize..2_000, del in 0usize..20, ins in "[()\\[\\],:a-z0-9. -]{0,6}") {
        let doc = Document::from_text("damaged.ron", damage(CAMERA, at, del, &ins));
        let _ = validate_document(&doc, Path::new("."));
    }

    #[test]
    fn pose_csv_never_panics_and_yields_only_finite_poses(bytes in proptest::collection::vec(any::<u8>(), 0..400), six in any::<bool>()) {
        let n = if six { 6 } else { 3 };
        for (line, v) in PoseCsv::new(&bytes[..], n).flatten() {
            prop_assert!(line >= 1 && v.len() == n && v.iter().all(|x| x.is_finite()));
        }
    }

    #[test]
    fn pose_csv_of_numbers_reads_them_back(poses in proptest::collection::vec((-1e6f64..1e6, -1e6f64..1e6, -360f64..360.0), 0..20)) {
        let text: String = poses.iter().map(|(x, y, t)| format!("{x},{y},{t}\n")).collect();
        let read: Vec<Vec<f64>> = PoseCsv::new(text.as_bytes(), 3).map(|r| r.unwrap().1).collect();
        let want: Vec<Vec<f64>> = poses.iter().map(|&(x, y, t)| vec![x, y, t]).collect();
        prop_assert_eq!(read, want);
    }

    #[test]
    fn damaged_images_are_errors_or_images(at in 0usize..2_000, del in 0usize..8, ins in proptest::collection::vec(any::<u8>(), 0..8), jpeg in any::<bool>()) {
        let seed = if jpeg { TINY_JPEG } else { TINY_PNG };
        let mut bytes = seed.to_vec();
        let at = at % bytes.len();
        let end = (at + del).min(bytes.len());
        bytes.splice(at..end, ins);
        if let Ok(img) = decode_rgb(&bytes, "damaged", None) {
            prop_assert!(img.width() > 0 && img.height() > 0);
        }
    }
}

proptest! {
    // The whole Spanagel world or its legacy source, damaged: about 15 ms a
    // case in the debug build.
    #![proptest_config(common::proptest_config(256))]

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
    fn damaged_legacy_source_never_panics(at in 0usize..120_000, del in 0usize..40, ins in "[();,=\"a-zA-Z0-9. -]{0,6}") {
        let _ = import_c(&damage(LEGACY, at, del, &ins), &ImportOptions::default());
    }
}

/// Absurd sizes get a clear error, not minutes of work or an allocation failure.
#[test]
fn absurd_sizes_are_refused() {
    let n = 25_000;
    let outline: Vec<String> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            format!("({:.6}, {:.6})", 100.0 * a.cos(), 100.0 * a.sin())
        })
        .collect();
    let world = format!(
        "World(name: \"big\", units: inch, vision_to_robot: (rotation_deg: 0.0, translation: (0.0, 0.0), heading_zero: plus_x),
         polyhedra: [Prism(class: \"disc\", fixed: true, obstacle: true, outline: [{}], bottom: 0.0, top: 1.0)],
         instances: [Instance(name: \"d\", class: \"disc\", position: (0.0, 0.0, 0.0))])",
        outline.join(", ")
    );
    let r = validate_document(&Document::from_text("big.ron", world), Path::new("."));
    assert_eq!(
        r.diagnostics.iter().map(|d| d.code).collect::<Vec<_>>(),
        ["world::too_many_vertices"]
    );

    let camera = CAMERA.replace(
        "image: (width: 646, height: 486)",
        "image: (width: 16000, height: 16000)",
    );
    assert_ne!(camera, CAMERA);
    let r = validate_document(&Document::from_text("huge.ron", camera), Path::new("."));
    // (the optics block no longer matches the focal length at this width: a warning)
    let errors: Vec<_> = r
        .diagnostics
        .iter()
        .filter(|d| d.severity == modelsight::config::Severity::Error)
        .map(|d| d.code)
        .collect();
    assert_eq!(errors, ["camera::image_size"]);
}
