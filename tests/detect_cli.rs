//! `modelsight detect` on bad input: clear errors naming the file, exit 1, no panic.

use assert_cmd::Command;
use image::{ImageBuffer, Luma, Rgb, Rgba};
use predicates::prelude::*;

fn detect(image: &std::path::Path, pose: &str) -> assert_cmd::assert::Assert {
    Command::cargo_bin("modelsight")
        .unwrap()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["detect"])
        .arg(image)
        .args([
            "--world",
            "worlds/spanagel-5th.ron",
            "--camera",
            "cameras/yamabico-jvc.ron",
            "--pose",
            pose,
        ])
        .env("NO_COLOR", "1")
        .assert()
}

#[test]
fn bad_frames_are_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);

    ImageBuffer::<Rgb<u8>, _>::new(100, 80)
        .save(p("small.png"))
        .unwrap();
    ImageBuffer::<Luma<u8>, _>::new(646, 486)
        .save(p("grey.png"))
        .unwrap();
    ImageBuffer::<Rgb<u16>, _>::new(646, 486)
        .save(p("deep.png"))
        .unwrap();
    ImageBuffer::<Rgba<u8>, _>::new(646, 486)
        .save(p("alpha.png"))
        .unwrap();
    ImageBuffer::<Rgb<u8>, _>::from_pixel(646, 486, Rgb([90, 90, 90]))
        .save(p("full.png"))
        .unwrap();
    let bytes = std::fs::read(p("full.png")).unwrap();
    std::fs::write(p("truncated.png"), &bytes[..bytes.len() / 2]).unwrap();
    std::fs::write(p("not-an-image.png"), b"hello").unwrap();

    for (name, says) in [
        ("small.png", "100 x 80"),
        ("grey.png", "grey"),
        ("deep.png", "16"),
        ("alpha.png", "alpha"),
        ("truncated.png", "truncated.png"),
        ("not-an-image.png", "not-an-image.png"),
        ("missing.png", "missing.png"),
    ] {
        detect(&p(name), "49,100,0")
            .code(1)
            .stderr(predicate::str::contains(says).and(predicate::str::contains("panicked").not()));
    }
    // A uniform frame of the right size has no lines and no obstacles, and
    // cannot say "clear": the decision is unknown (exit 3), with the reason.
    detect(&p("full.png"), "49,100,0")
        .code(3)
        .stdout(
            predicate::str::contains("0 obstacle(s)")
                .and(predicate::str::contains(
                    "Unknown: the frame has too little structure",
                ))
                .and(predicate::str::contains("No path alteration").not()),
        )
        .stderr(predicate::str::contains("decision unknown"));
}

#[test]
fn a_pose_off_the_floor_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let frame = dir.path().join("frame.png");
    ImageBuffer::<Rgb<u8>, _>::from_pixel(646, 486, Rgb([90, 90, 90]))
        .save(&frame)
        .unwrap();
    detect(&frame, "600,100,0")
        .code(1)
        .stderr(predicate::str::contains("not on the floor"));
    detect(&frame, "NaN,100,0").code(2);
    detect(&frame, "49,100").code(2);
}

#[test]
fn a_pose_the_frame_contradicts_gets_a_warning() {
    let frame =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("runs/synthetic/hall-two-boxes.png");
    // Turned 80 deg from where the frame was taken: the model explains almost
    // nothing, so the pose is doubted and nothing is decided.
    detect(&frame, "49,100,280").code(3).stderr(
        predicate::str::contains("warning: the model explains only")
            .and(predicate::str::contains("the model explains too little")),
    );
    detect(&frame, "49,100,0")
        .code(0)
        .stderr(predicate::str::contains("warning").not());
}
