//! `modelsight camera calibrate` and `run --check-camera` on the bundled
//! recorded run, whose frames synth rendered with the camera file's own
//! mounting (`runs/hallway-demo-scenario.ron` has no `true_mount`): the
//! independent expectation is that mounting (34 in, 1.83 deg, no roll).

mod common;

use std::path::Path;

use common::{modelsight, repo};
use serde_json::Value;

const INCH: f64 = 0.0254;

#[test]
fn calibrate_recovers_the_mounting_synth_rendered_with_and_edits_only_it() {
    let dir = tempfile::tempdir().unwrap();
    // The camera file copied beside its URDF-free self, so CAM2 is written
    // next to it as a user would.
    let original = std::fs::read_to_string(repo("cameras/yamabico-jvc.ron")).unwrap();
    let cam2 = dir.path().join("jvc-calibrated.ron");
    let json = dir.path().join("calibration.json");
    let out = modelsight()
        .args(["camera", "calibrate", "runs/hallway-demo.mcap", "--world"])
        .args([
            "worlds/spanagel-5th.ron",
            "--camera",
            "cameras/yamabico-jvc.ron",
        ])
        .args(["--stride", "2", "--estimate", "tilt,roll,height", "-o"])
        .arg(&cam2)
        .arg("--json")
        .arg(&json)
        .assert()
        .success();
    let stdout = String::from_utf8_lossy(&out.get_output().stdout).to_string();
    assert!(stdout.contains("line residual"), "{stdout}");
    assert!(stdout.contains("constrained most by"), "{stdout}");

    // Within the targets of the truth.
    let (cam, _) = modelsight::Camera::load(&cam2).unwrap_or_else(|e| panic!("{e:?}"));
    assert!(
        (cam.tilt_down.to_degrees() - 1.83).abs() < 0.05,
        "{}",
        cam.tilt_down.to_degrees()
    );
    assert!(
        cam.roll.to_degrees().abs() < 0.05,
        "{}",
        cam.roll.to_degrees()
    );
    assert!(
        (cam.height_m - 34.0 * INCH).abs() < 0.005,
        "{}",
        cam.height_m
    );

    // Only the estimated fields changed: every other line of the file is
    // there, in order, byte for byte; the provenance comment sits above
    // `mounting`; and the camera is the file's but for those three values.
    let text = std::fs::read_to_string(&cam2).unwrap();
    let estimated = ["height:", "tilt_down_deg:", "roll_deg:"];
    let kept: Vec<&str> = original
        .lines()
        .filter(|l| !estimated.iter().any(|f| l.trim_start().starts_with(f)))
        .collect();
    let mut rest = text.lines();
    for line in &kept {
        assert!(
            rest.any(|l| l == *line),
            "line `{line}` of the camera file is missing or out of order in:\n{text}"
        );
    }
    let mounting_at = text.find("mounting: (").unwrap();
    let comment_at = text.find("// Mounting calibrated by `modelsight camera calibrate` on ");
    assert!(comment_at.is_some_and(|c| c < mounting_at), "{text}");
    assert!(text.contains("hallway-demo.mcap"), "{text}");
    let (file_cam, _) = modelsight::Camera::load(&repo("cameras/yamabico-jvc.ron")).unwrap();
    assert_eq!(
        modelsight::Camera {
            tilt_down: file_cam.tilt_down,
            roll: file_cam.roll,
            height_m: file_cam.height_m,
            ..cam.clone()
        },
        file_cam
    );

    // `validate` accepts it.
    modelsight().arg("validate").arg(&cam2).assert().success();

    // The report: estimates with standard errors, residuals, frames.
    let report: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for p in report["parameters"].as_array().unwrap() {
        assert_eq!(p["constrained"], true, "{p}");
        assert!(p["standard_error"].as_f64().unwrap() > 0.0, "{p}");
        assert_eq!(p["frames"].as_array().unwrap().len(), 3, "{p}");
    }
    assert!(
        report["residual_after"]["rms_px"].as_f64() <= report["residual_before"]["rms_px"].as_f64()
    );

    // Calibrating the calibrated file again replaces the comment rather
    // than stacking a second one.
    let cam3 = dir.path().join("again.ron");
    modelsight()
        .args(["camera", "calibrate", "runs/hallway-demo.mcap", "--world"])
        .args(["worlds/spanagel-5th.ron", "--camera"])
        .arg(&cam2)
        .args(["--stride", "4", "--estimate", "tilt", "-o"])
        .arg(&cam3)
        .assert()
        .success();
    let again = std::fs::read_to_string(&cam3).unwrap();
    assert_eq!(
        again.matches("// Mounting calibrated").count(),
        1,
        "{again}"
    );
}

#[test]
fn calibrate_refuses_bad_arguments_clearly() {
    modelsight()
        .args([
            "camera",
            "calibrate",
            "runs/hallway-demo.ron",
            "--estimate",
            "pitch",
        ])
        .assert()
        .failure()
        .stderr(predicates::str::contains(
            "`pitch` is not a mounting parameter",
        ));
    modelsight()
        .args(["camera", "calibrate", "runs/hallway-demo.mcap"])
        .assert()
        .failure()
        .stderr(predicates::str::contains("--world and --camera"));
}

fn check_camera_run(camera: &Path, dir: &Path) -> (String, Value) {
    let out = modelsight()
        .args([
            "run",
            "runs/hallway-demo.mcap",
            "--world",
            "worlds/spanagel-5th.ron",
        ])
        .arg("--camera")
        .arg(camera)
        .args([
            "--stride",
            "3",
            "--check-camera",
            "--no-html",
            "--no-annotated",
            "-o",
        ])
        .arg(dir)
        .output()
        .unwrap();
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    (String::from_utf8_lossy(&out.stderr).to_string(), report)
}

#[test]
fn check_camera_warns_when_the_file_says_another_tilt_than_the_frames() {
    let dir = tempfile::tempdir().unwrap();
    // The right file: no warning, the check recorded in the settings.
    let (stderr, report) =
        check_camera_run(&repo("cameras/yamabico-jvc.ron"), &dir.path().join("right"));
    assert!(!stderr.contains("mounted other than"), "{stderr}");
    let check = &report["settings"]["mounting"]["check"];
    assert_eq!(check["differs"], false, "{check}");
    assert!(
        (check["tilt_deg"].as_f64().unwrap() - 1.83).abs() < 0.05,
        "{check}"
    );

    // A file that says 2.8 deg where synth rendered 1.83: warned in the
    // terminal and among the report's problems (which the page lists).
    let wrong = dir.path().join("wrong.ron");
    let text = std::fs::read_to_string(repo("cameras/yamabico-jvc.ron"))
        .unwrap()
        .replace("tilt_down_deg: 1.83", "tilt_down_deg: 2.8");
    std::fs::write(&wrong, text).unwrap();
    let (stderr, report) = check_camera_run(&wrong, &dir.path().join("wrong"));
    assert!(
        stderr.contains("warning:") && stderr.contains("mounted other than"),
        "{stderr}"
    );
    let check = &report["settings"]["mounting"]["check"];
    assert_eq!(check["differs"], true, "{check}");
    // From a whole degree off, the fit does not reach the truth (it stops
    // about 0.3 deg short: BENCHMARKS.md, issue 29), but it moves most of
    // the way there.
    let tilt = check["tilt_deg"].as_f64().unwrap();
    assert!(
        tilt < 1.83 + 0.5 * (2.8 - 1.83) && tilt > 1.83 - 0.2,
        "{check}"
    );
    let problems = report["problems"].as_array().unwrap();
    assert!(
        problems
            .iter()
            .any(|p| p["code"] == "run::camera_mounting_differs"),
        "{problems:?}"
    );
}
