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
    // Not an error: the frame is processed, and nothing is decided.
    detect(&frame, "600,100,0")
        .code(3)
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
        predicate::str::contains("warning: decision unknown")
            .and(predicate::str::contains("the model explains too little")),
    );
    // 5 deg off: refinement cannot bring the model onto the frame's lines,
    // and the refined pose is doubted (once: a shift into the far box).
    detect(&frame, "49,100,5").code(3).stderr(
        predicate::str::contains("warning: decision unknown")
            .and(predicate::str::contains("at the refined pose")),
    );
    detect(&frame, "49,100,0")
        .code(0)
        .stderr(predicate::str::contains("warning").not());
}

#[test]
fn explain_lists_the_pairings_tried_and_changes_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let (plain, explained) = (
        dir.path().join("plain.json"),
        dir.path().join("explained.json"),
    );
    let frame = std::path::Path::new("runs/synthetic/hall-two-boxes.png");
    let out = |json: &std::path::Path, explain: bool| {
        let mut c = Command::cargo_bin("modelsight").unwrap();
        c.current_dir(env!("CARGO_MANIFEST_DIR"))
            .arg("detect")
            .arg(frame)
            .args(["--world", "worlds/spanagel-5th.ron"])
            .args(["--camera", "cameras/yamabico-jvc.ron"])
            .args(["--pose", "49,100,0", "--json"])
            .arg(json);
        if explain {
            c.arg("--explain");
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let said = out(&plain, false);
    assert!(!said.contains("pair(s) of sides tried"), "{said}");
    let said = out(&explained, true);
    assert!(said.contains("pair(s) of sides tried, in order:"), "{said}");
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let (a, mut b) = (read(&plain), read(&explained));
    assert!(a.get("pair_trials").is_none(), "no key unless asked for");
    let trials = b
        .as_object_mut()
        .unwrap()
        .remove("pair_trials")
        .expect("pair_trials with --explain");
    // Apart from the list, the report is the same.
    assert_eq!(a, b);
    // Every obstacle's outline is among the pairs tried (faces of one object
    // may merge after, so: an outline within each obstacle's columns), and
    // the terminal lists each trial on its own line.
    let trials = trials.as_array().unwrap();
    let outlines: Vec<_> = trials
        .iter()
        .filter(|t| t["outcome"] == "outline")
        .map(|t| &t["outline"])
        .collect();
    let obstacles = a["obstacles"].as_array().unwrap();
    assert!(!obstacles.is_empty());
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    for o in obstacles {
        assert!(
            outlines.iter().any(|t| f(t, "left") >= f(o, "left") - 1.0
                && f(t, "right") <= f(o, "right") + 1.0
                && (f(t, "bottom") - f(o, "bottom")).abs() < 1.0),
            "no outline of {o} among {outlines:?}"
        );
    }
    let indented = |n: usize| {
        let pad = " ".repeat(n);
        said.lines()
            .filter(|l| l.starts_with(&pad) && !l[n..].starts_with(' '))
            .count()
    };
    assert_eq!(indented(4), trials.len(), "{said}");
    // Under each pair, one line per candidate foot tested, one of them taken
    // in each pair that gave an outline.
    let bases: usize = trials
        .iter()
        .map(|t| t.get("bases").map_or(0, |b| b.as_array().unwrap().len()))
        .sum();
    assert!(bases > 0, "{said}");
    assert_eq!(indented(6), bases, "{said}");
    for t in trials.iter().filter(|t| t["outcome"] == "outline") {
        let chosen = t["bases"]
            .as_array()
            .map_or(0, |b| b.iter().filter(|b| b["chosen"] == true).count());
        assert_eq!(chosen, 1, "{t}");
    }
    for t in trials {
        assert!(
            ["outline", "unranged", "rejected"].contains(&t["outcome"].as_str().unwrap()),
            "{t}"
        );
    }
}
