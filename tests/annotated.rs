//! `DIR/annotated.mcap` (issue 9), read back by readers independent of
//! modelsight: the official Python `mcap` reader with
//! `mcap-protobuf-support` decoding every annotation message against the
//! schemas in the file, and `foxglove-schemas-protobuf` naming them
//! (tests/data/annotated/check_annotated.py says what it checks; those
//! tests need the Python peers, which scripts/test installs). Also: the
//! bytes are reproducible, report.json does not depend on the annotated
//! output, `--no-annotated` writes none, and for raw images the file is
//! about the input's size.

use std::path::Path;

mod common;
use common::{modelsight, peers, repo, run_command};
use predicates::prelude::PredicateBooleanExt;

/// `run FILE --world --camera -o DIR` plus `extra`.
fn run(mcap: &Path, dir: &Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    run_command(mcap, dir, extra).assert()
}

/// The Python modules the checker imports (scripts/python-peers.txt pins them).
const MODULES: &[&str] = &[
    "mcap",
    "mcap_protobuf",
    "foxglove_schemas_protobuf",
    "google.protobuf",
];

/// The checker over `dir`'s annotated.mcap; `mounting` is the camera's
/// `forward,lateral,height,tilt_deg` (metres, degrees).
fn check(dir: &Path, input: &Path, mounting: &str) -> serde_json::Value {
    let out = peers::python(MODULES)
        .arg(repo("tests/data/annotated/check_annotated.py"))
        .arg(dir.join("annotated.mcap"))
        .arg(input)
        .arg(dir.join("report.json"))
        .arg(mounting)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "check_annotated.py failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(stdout.trim()).unwrap()
}

/// Yamabico's camera: on the centre line, 34 in up, 1.83 deg down.
const YAMABICO: &str = "0,0,0.8636,1.83";

#[test]
#[ignore = "needs the Python MCAP readers: scripts/test"]
fn the_annotated_run_reads_back_with_independent_readers_and_matches_the_report() {
    let input = repo("tests/data/mcap/run_dev8.mcap");
    let dir = tempfile::tempdir().unwrap();
    run(&input, dir.path(), &[]).success();
    let summary = check(dir.path(), &input, YAMABICO);
    // The dev set's eight frames, every obstacle boxed and cubed, and the
    // frames that shift have their path (see report.json's decisions).
    assert_eq!(summary["frames"], 8, "{summary}");
    assert_eq!(summary["images"], 8, "{summary}");
    assert!(summary["boxes"].as_u64().unwrap() >= 9, "{summary}");
    assert_eq!(summary["boxes"], summary["cubes"], "{summary}");
    assert!(summary["paths"].as_u64().unwrap() >= 1, "{summary}");
}

#[test]
fn the_annotated_run_is_reproducible_and_leaves_the_report_alone() {
    let input = repo("tests/data/mcap/run_dev8.mcap");
    let dir = tempfile::tempdir().unwrap();
    run(&input, dir.path(), &[])
        .success()
        .stdout(predicates::str::contains("annotated.mcap: "));
    // The same bytes again, whatever the threads; report.json is the same
    // bytes with or without the annotated file.
    let again = tempfile::tempdir().unwrap();
    run(&input, again.path(), &["--jobs", "1"]).success();
    let bytes = |d: &Path, f: &str| std::fs::read(d.join(f)).unwrap();
    assert!(bytes(dir.path(), "annotated.mcap") == bytes(again.path(), "annotated.mcap"));
    let none = tempfile::tempdir().unwrap();
    run(&input, none.path(), &["--no-annotated"])
        .success()
        .stdout(predicates::str::contains("annotated.mcap").not());
    assert!(!none.path().join("annotated.mcap").exists());
    assert_eq!(
        bytes(dir.path(), "report.json"),
        bytes(none.path(), "report.json")
    );
    // No temporary file is left beside the outputs.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
}

/// A short raw (rgb8) run made by `modelsight synth` (three frames) in
/// `dir`, and `run` over it: the input's path and the output directory.
fn raw_run(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let scenario = dir.join("raw.ron");
    std::fs::write(
        &scenario,
        format!(
            r#"Scenario(
    world: "{}",
    camera: "{}",
    obstacles: Inline(units: inch, boxes: [
        Box(name: "right_wide", centre: (71.0, 335.0), size: (18.0, 14.0, 16.0)),
    ]),
    units: inch,
    frame: vision,
    path: Waypoints(poses: [(53.0, 100.0, 1.5), (52.0, 116.0, 1.0)], speed_m_s: 0.4, rate_hz: 2.5),
    pose_noise: (sigma_m: 0.0, sigma_deg: 0.0),
    seed: 1,
    sensor: (noise: 2.0, blur_px: 0.45),
    image: Raw,
    start_ns: 1700000000000000000,
)"#,
            repo("worlds/spanagel-5th.ron").display(),
            repo("cameras/yamabico-jvc.ron").display()
        ),
    )
    .unwrap();
    let input = dir.join("raw.mcap");
    modelsight()
        .arg("synth")
        .arg(&scenario)
        .arg("-o")
        .arg(&input)
        .assert()
        .success();
    let out = dir.join("out");
    run(&input, &out, &[]).success();
    (input, out)
}

#[test]
#[ignore = "needs the Python MCAP readers: scripts/test"]
fn raw_images_are_copied_as_the_independent_readers_see_them() {
    let dir = tempfile::tempdir().unwrap();
    let (input, out) = raw_run(dir.path());
    let summary = check(&out, &input, YAMABICO);
    assert_eq!(summary["images"], 3, "{summary}");
}

#[test]
fn with_raw_images_the_file_is_about_the_inputs_size() {
    let dir = tempfile::tempdir().unwrap();
    let (input, out) = raw_run(dir.path());
    let size = |p: &Path| std::fs::metadata(p).unwrap().len() as f64;
    let (input_bytes, annotated) = (size(&input), size(&out.join("annotated.mcap")));
    // The images are most of it, compressed as the input's were (zstd);
    // the annotations add a few percent.
    assert!(
        annotated >= input_bytes * 0.98 && annotated <= input_bytes * 1.08,
        "annotated.mcap is {annotated} bytes for an input of {input_bytes}"
    );
}
