//! `modelsight run` and `report merge` on MCAP files written by the official
//! Python libraries (tests/data/mcap/make_run_fixtures.py): pose sync,
//! ground-truth scoring, reproducible reports, shards, manifests, bad input.

use std::path::{Path, PathBuf};

mod common;
use common::{modelsight, peers, repo, run_command};
use predicates::prelude::*;
use serde_json::Value;

/// `run FILE --world --camera -o DIR` plus `extra`.
fn run(mcap: &Path, dir: &Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    run_command(mcap, dir, extra).assert()
}

fn report(dir: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap()
}

/// Every frame of `dir/report.json` read back as a `FrameRecord` (what
/// `report merge` gives the merged page) writes the bytes the run wrote.
/// Returns the number of frames.
fn frames_read_back_to_the_same_bytes(dir: &Path) -> usize {
    let file = std::fs::File::open(dir.join("report.json")).unwrap();
    let mut n = 0;
    modelsight::run::report::stream_report(file, |raw| {
        let record: modelsight::run::FrameRecord =
            serde_json::from_str(raw.get()).map_err(|e| format!("frame {n}: {e}"))?;
        assert_eq!(
            serde_json::to_string(&record).unwrap(),
            raw.get(),
            "frame {n}"
        );
        n += 1;
        Ok(())
    })
    .unwrap();
    n
}

/// The Spanagel world with the thesis's camera, loaded for the library's `execute`.
fn spanagel() -> modelsight::LoadedScene {
    modelsight::SceneFiles::new(
        &repo("worlds/spanagel-5th.ron"),
        &repo("cameras/yamabico-jvc.ron"),
    )
    .load()
    .unwrap()
}

fn dev8() -> PathBuf {
    repo("tests/data/mcap/run_dev8.mcap")
}

#[test]
fn each_frame_gets_the_pose_interpolated_at_its_log_time() {
    let dir = tempfile::tempdir().unwrap();
    run(&dev8(), dir.path(), &["--no-refine"]).success();
    let r = report(dir.path());
    let frames = r["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 8);
    // The dev set's reported pose of frame 1 (truth.json), which the two
    // poses logged 20 ms before and 30 ms after it interpolate to.
    let f = &frames[1];
    assert_eq!(f["stamp_ns"], 1_765_000_000_500_000_000u64);
    assert_eq!(f["topic"], "/camera/image_raw/compressed");
    let p = &f["robot_pose"];
    assert!((p["x"].as_f64().unwrap() - 31.18993).abs() < 1e-6, "{p}");
    assert!((p["y"].as_f64().unwrap() - 1.343406).abs() < 1e-6, "{p}");
    assert!(
        (p["theta_deg"].as_f64().unwrap() - -1.047).abs() < 1e-3,
        "{p}"
    );
    // The same pose in the vision frame: inches (truth.json's reported_pose_vision).
    let v = &f["pose"];
    assert_eq!(v["frame"], "vision");
    assert!((v["x"].as_f64().unwrap() - 45.11).abs() < 1e-3, "{v}");
    assert!((v["y"].as_f64().unwrap() - 1227.95).abs() < 1e-3, "{v}");
    assert!(f["pose_refinement"].is_null());
}

#[test]
fn a_log_split_in_two_files_pairs_the_frame_before_the_cut_with_the_pose_after_it() {
    // File a ends with frame 1; the pose 30 ms after it opens file b.
    let dir = tempfile::tempdir().unwrap();
    let b = repo("tests/data/mcap/run_split_b.mcap");
    run(
        &repo("tests/data/mcap/run_split_a.mcap"),
        dir.path(),
        &[b.to_str().unwrap(), "--no-refine", "--no-html"],
    )
    .success();
    let r = report(dir.path());
    let frames = r["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 4);
    assert!(
        frames[1]["file"]
            .as_str()
            .unwrap()
            .ends_with("run_split_a.mcap")
    );
    assert!(
        frames[2]["file"]
            .as_str()
            .unwrap()
            .ends_with("run_split_b.mcap")
    );
    // Frame 1's pose is the interpolation of both (truth.json's reported pose).
    let p = &frames[1]["robot_pose"];
    assert!((p["x"].as_f64().unwrap() - 31.18993).abs() < 1e-6, "{p}");
    assert!((p["y"].as_f64().unwrap() - 1.343406).abs() < 1e-6, "{p}");
    assert_eq!(
        r["inputs"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|i| i["role"] == "mcap")
            .count(),
        2
    );
}

#[test]
fn ground_truth_is_matched_by_the_stated_rule() {
    let dir = tempfile::tempdir().unwrap();
    run(&dev8(), dir.path(), &[])
        .success()
        .stdout(predicate::str::contains("ground truth: recall"));
    let r = report(dir.path());
    // The truth the Python writer logged for frame 1 (from the dev set).
    let b = &r["frames"][1]["truth"]["boxes"][0];
    assert_eq!(b["range_m"], 8.24031);
    assert_eq!(b["width_m"], 0.2);
    // Score the report's obstacles again here, by the rule score.py states.
    let (mut boxes, mut found, mut dets, mut errors) = (0, 0, 0, Vec::new());
    for f in r["frames"].as_array().unwrap() {
        let obs = f["obstacles"].as_array().unwrap();
        dets += obs.len();
        let mut used = vec![false; obs.len()];
        for b in f["truth"]["boxes"].as_array().unwrap() {
            boxes += 1;
            let tr = b["range_m"].as_f64().unwrap();
            let tl = (b["lateral_left_m"].as_f64().unwrap()
                + b["lateral_right_m"].as_f64().unwrap())
                / 2.0;
            let mut best: Option<usize> = None;
            for (k, o) in obs.iter().enumerate() {
                let r_ = o["range_m"].as_f64().unwrap();
                let lat = (o["lateral_left_m"].as_f64().unwrap()
                    + o["lateral_right_m"].as_f64().unwrap())
                    / 2.0;
                if !used[k] && (r_ - tr).abs() / tr <= 0.15 && (lat - tl).abs() <= 0.25 {
                    let d = |k: usize| (obs[k]["range_m"].as_f64().unwrap() - tr).abs();
                    if best.is_none_or(|b| d(k) < d(b)) {
                        best = Some(k);
                    }
                }
            }
            if let Some(k) = best {
                used[k] = true;
                found += 1;
                errors.push((obs[k]["range_m"].as_f64().unwrap() - tr).abs() / tr);
            }
        }
    }
    let s = &r["score"];
    assert_eq!(s["truth_boxes"], boxes);
    assert_eq!(s["matched"], found);
    assert_eq!(s["detections"], dets);
    assert!(
        found >= 8,
        "the dev frames' boxes are found: {found}/{boxes}"
    );
    errors.sort_by(f64::total_cmp);
    assert_eq!(
        s["range_error"]["max"].as_f64().unwrap(),
        *errors.last().unwrap()
    );
    assert_eq!(
        s["range_error"]["p95"].as_f64().unwrap(),
        errors[(0.95 * (errors.len() - 1) as f64) as usize]
    );
    assert!(s["rule"].as_str().unwrap().contains("15%"));
    assert_eq!(r["totals"]["frames"], 8);
    assert_eq!(r["complete"], true);
    // Hashes of every input.
    let roles: Vec<&str> = r["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["role"].as_str().unwrap())
        .collect();
    assert_eq!(roles, ["world", "camera", "mcap"]);
    let sha = r["inputs"][2]["sha256"].as_str().unwrap();
    assert_eq!(sha.len(), 64);
    assert!(dir.path().join("timings.json").is_file());
}

#[test]
fn reports_are_byte_identical_whatever_the_threads_and_across_repeats() {
    let dir = tempfile::tempdir().unwrap();
    let read = |d: &str| std::fs::read(dir.path().join(d).join("report.json")).unwrap();
    run(&dev8(), &dir.path().join("a"), &["--jobs", "1"]).success();
    run(&dev8(), &dir.path().join("b"), &["--jobs", "2"]).success();
    run(&dev8(), &dir.path().join("c"), &["--jobs", "2"]).success();
    assert_eq!(read("a"), read("b"));
    assert_eq!(read("b"), read("c"));
    // Timings are kept apart.
    assert!(
        !String::from_utf8(read("a"))
            .unwrap()
            .contains("\"detect_ms\"")
    );
    let t: Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("a/timings.json")).unwrap()).unwrap();
    assert_eq!(t["threads"], 1);
}

#[test]
fn three_shards_merge_into_the_unsharded_report() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| dir.path().join(n);
    run(&dev8(), &d("whole"), &["--jobs", "1"]).success();
    for i in 0..3 {
        run(
            &dev8(),
            &d(&format!("s{i}")),
            &["--shard", &format!("{i}/3")],
        )
        .success();
        let r = report(&d(&format!("s{i}")));
        assert_eq!(r["shard"]["index"], i);
        let idx: Vec<u64> = r["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["index"].as_u64().unwrap())
            .collect();
        assert!(idx.iter().all(|k| k % 3 == i), "{idx:?}");
    }
    // In any order.
    modelsight()
        .args(["report", "merge"])
        .args([d("s2"), d("s0"), d("s1")])
        .arg("-o")
        .arg(d("merged"))
        .assert()
        .success();
    assert_eq!(
        std::fs::read(d("whole/report.json")).unwrap(),
        std::fs::read(d("merged/report.json")).unwrap()
    );

    // A shard missing, a shard twice, a whole report: refused, nothing written.
    let merge = |parts: &[PathBuf], out: &str| {
        modelsight()
            .args(["report", "merge"])
            .args(parts)
            .arg("-o")
            .arg(d(out))
            .assert()
    };
    merge(&[d("s0"), d("s1")], "m1")
        .failure()
        .stderr(predicate::str::contains("2/3 missing"));
    merge(&[d("s0"), d("s1"), d("s1")], "m2")
        .failure()
        .stderr(predicate::str::contains("are both shard 1/3"));
    merge(&[d("whole")], "m3")
        .failure()
        .stderr(predicate::str::contains("whole run"));
    // A shard of another run (other settings).
    run(&dev8(), &d("other"), &["--shard", "2/3", "--stride", "2"]).success();
    merge(&[d("s0"), d("s1"), d("other")], "m4")
        .failure()
        .stderr(predicate::str::contains("settings differ"));
    for m in ["m1", "m2", "m3", "m4"] {
        assert!(!d(m).join("report.json").exists());
    }
    // A bad shard spec is a usage error.
    run(&dev8(), &d("x"), &["--shard", "3/3"]).code(2);
}

#[test]
fn bad_frames_and_poses_are_reported_and_the_rest_is_processed() {
    let dir = tempfile::tempdir().unwrap();
    let broken = repo("tests/data/mcap/run_broken.mcap");
    // Two pose topics: the run asks which, listing both with their schemas.
    run(&broken, dir.path(), &[])
        .code(2)
        .stderr(predicate::str::contains("2 pose topics"))
        .stderr(predicate::str::contains(
            "`/bad_pose` (geometry_msgs/msg/PoseStamped",
        ))
        .stderr(predicate::str::contains("`/robot/pose`"));
    run(&broken, dir.path(), &["--pose-topic", "/robot/pose"])
        .code(1)
        .stdout(predicate::str::contains(
            "3 frame(s), 1 processed, 2 skipped",
        ));
    let r = report(dir.path());
    let frames = r["frames"].as_array().unwrap();
    assert_eq!(frames_read_back_to_the_same_bytes(dir.path()), 3);
    assert!(frames[0]["obstacles"].is_array());
    assert_eq!(frames[1]["skipped"]["code"], "image");
    assert!(
        frames[1]["skipped"]["reason"]
            .as_str()
            .unwrap()
            .contains("320 x 240")
    );
    assert_eq!(frames[2]["skipped"]["code"], "pose_gap");
    let problems: Vec<&str> = r["problems"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["reason"].as_str().unwrap())
        .collect();
    assert!(
        problems
            .iter()
            .any(|p| p.contains("1 pose(s) logged out of time order")),
        "{problems:?}"
    );
    assert!(
        problems
            .iter()
            .any(|p| p.contains("1 pose(s) at a log time another pose has")),
        "{problems:?}"
    );
    assert_eq!(r["totals"]["skipped_by_code"]["image"], 1);

    // A pose topic with no usable pose: every frame skipped, each bad pose listed.
    run(
        &broken,
        &dir.path().join("nan"),
        &["--pose-topic", "/bad_pose"],
    )
    .code(1);
    let r = report(&dir.path().join("nan"));
    assert!(
        r["frames"]
            .as_array()
            .unwrap()
            .iter()
            .all(|f| f["skipped"]["code"] == "no_pose")
    );
    assert!(r["problems"][0]["reason"].as_str().unwrap().contains("NaN"));
    assert_eq!(r["problems"][0]["topic"], "/bad_pose");

    // A foreign encoding and an unknown schema are named as such.
    run(
        &broken,
        dir.path(),
        &[
            "--pose-topic",
            "/robot/pose",
            "--image-topic",
            "/ros1_image",
        ],
    )
    .code(2)
    .stderr(predicate::str::contains("(ros2msg / ros1)"));
    run(
        &broken,
        dir.path(),
        &["--pose-topic", "/robot/pose", "--image-topic", "/thing"],
    )
    .code(2)
    .stderr(predicate::str::contains("my_msgs/msg/Thing"));
    run(&broken, dir.path(), &["--pose-topic", "/nowhere"])
        .code(2)
        .stderr(predicate::str::contains(
            "no file has the pose topic `/nowhere`",
        ));
}

#[test]
fn a_log_written_topic_by_topic_still_gives_every_frame_its_pose() {
    // All 300 frames come before any pose: more than a run holds while it
    // waits, so it reads the file a second time for them. Had a frame gone
    // out before its pose was read it would be skipped for `no_pose`; every
    // one gets its pose and is then refused for its size (16 x 12).
    let dir = tempfile::tempdir().unwrap();
    run(&repo("tests/data/mcap/run_grouped.mcap"), dir.path(), &[]).code(1);
    let r = report(dir.path());
    let frames = r["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 300);
    assert!(
        frames.iter().all(|f| f["skipped"]["code"] == "image"),
        "{}",
        frames[0]
    );
    let idx: Vec<u64> = frames
        .iter()
        .map(|f| f["index"].as_u64().unwrap())
        .collect();
    assert_eq!(idx, (0..300).collect::<Vec<u64>>());
}

#[test]
fn a_foxglove_log_gives_what_the_ros_2_log_of_the_same_frames_gives() {
    // The same dev-set frames and poses, as foxglove.CompressedImage and
    // foxglove.PoseInFrame (protobuf, written by mcap-protobuf-support).
    let dir = tempfile::tempdir().unwrap();
    run(
        &repo("tests/data/mcap/run_foxglove.mcap"),
        &dir.path().join("fox"),
        &[],
    )
    .success();
    run(&dev8(), &dir.path().join("ros"), &[]).success();
    let (fox, ros) = (
        report(&dir.path().join("fox")),
        report(&dir.path().join("ros")),
    );
    assert_eq!(fox["settings"]["image_topic"], "/camera/compressed");
    let fox = fox["frames"].as_array().unwrap();
    assert_eq!(fox.len(), 4);
    for (f, r) in fox.iter().zip(ros["frames"].as_array().unwrap()) {
        assert_eq!(f["stamp_ns"], r["stamp_ns"]);
        let (fo, ro) = (
            f["obstacles"].as_array().unwrap(),
            r["obstacles"].as_array().unwrap(),
        );
        assert_eq!(fo.len(), ro.len(), "frame {}", f["index"]);
        for (a, b) in fo.iter().zip(ro) {
            let (a, b) = (
                a["range_m"].as_f64().unwrap(),
                b["range_m"].as_f64().unwrap(),
            );
            // The ROS 2 log's poses are interpolated (to 1e-9): the same box.
            assert!((a - b).abs() < 1e-3 * b, "{a} vs {b}");
        }
        assert_eq!(
            f["truth"]["matches"].as_array().unwrap().len(),
            r["truth"]["matches"].as_array().unwrap().len()
        );
    }
}

#[test]
fn two_image_topics_must_be_chosen_between() {
    let dir = tempfile::tempdir().unwrap();
    run(
        &repo("tests/data/mcap/run_two_cameras.mcap"),
        dir.path(),
        &[],
    )
    .code(2)
    .stderr(predicate::str::contains(
        "2 image topics; choose one with --image-topic",
    ))
    .stderr(predicate::str::contains("/left/image_raw/compressed"))
    .stderr(predicate::str::contains("/right/image_raw/compressed"));
    // Chosen: its frame is the wrong size, a per-frame problem.
    run(
        &repo("tests/data/mcap/run_two_cameras.mcap"),
        dir.path(),
        &["--image-topic", "/left/image_raw/compressed"],
    )
    .code(1);
    assert_eq!(report(dir.path())["frames"][0]["skipped"]["code"], "image");
}

#[test]
fn a_truncated_log_gives_the_frames_before_the_cut_and_says_where_it_ends() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(dev8()).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    run(&cut, &dir.path().join("out"), &[]).code(1);
    let r = report(&dir.path().join("out"));
    let n = r["frames"].as_array().unwrap().len();
    assert!(n > 0 && n < 8, "{n} frames");
    let why = r["problems"][0]["reason"].as_str().unwrap();
    assert!(why.contains("not a readable MCAP file after"), "{why}");
    assert!(
        r["problems"][0]["file"]
            .as_str()
            .unwrap()
            .ends_with("cut.mcap")
    );

    // Not an MCAP at all: an error naming the file and the reason.
    let junk = dir.path().join("junk.mcap");
    std::fs::write(&junk, [b"garbage!".as_slice(), &bytes].concat()).unwrap();
    run(&junk, &dir.path().join("junk"), &[])
        .code(1)
        .stderr(predicate::str::contains("junk.mcap"))
        .stderr(predicate::str::contains("magic"));
    // A good file beside a bad one still runs; the bad one is a problem.
    // (The second file comes after the options: a positional argument anywhere.)
    let good = dev8();
    run(&junk, &dir.path().join("both"), &[good.to_str().unwrap()]).code(1);
    let r = report(&dir.path().join("both"));
    assert_eq!(r["frames"].as_array().unwrap().len(), 8);
    assert!(
        r["problems"][0]["file"]
            .as_str()
            .unwrap()
            .ends_with("junk.mcap")
    );
}

fn write_manifest(dir: &Path, body: &str) -> PathBuf {
    let m = dir.join("run.ron");
    std::fs::write(&m, body).unwrap();
    m
}

#[test]
fn a_manifest_names_everything_relative_to_itself() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(dev8(), dir.path().join("log.mcap")).unwrap();
    let root = repo("");
    let m = write_manifest(
        dir.path(),
        &format!(
            "Run(\n    mcap: [\"log.mcap\"],\n    world: \"{w}\",\n    camera: \"{c}\",\n    stride: 2,\n    clearance_m: 0.4,\n    window: (from_s: 0.5),\n)\n",
            w = root.join("worlds/spanagel-5th.ron").display(),
            c = root.join("cameras/yamabico-jvc.ron").display()
        ),
    );
    modelsight()
        .arg("validate")
        .arg(&m)
        .assert()
        .success()
        .stdout(predicate::str::contains("run manifest"));
    modelsight()
        .arg("run")
        .arg(&m)
        .arg("-o")
        .arg(dir.path().join("out"))
        .assert()
        .success();
    let r = report(&dir.path().join("out"));
    // Frames 1..7 are in the window (0.5 s on); every second one: 1, 3, 5, 7.
    let stamps: Vec<u64> = r["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["stamp_ns"].as_u64().unwrap())
        .collect();
    let t0 = 1_765_000_000_000_000_000u64;
    assert_eq!(stamps, [1, 3, 5, 7].map(|k| t0 + k * 500_000_000));
    assert_eq!(r["settings"]["clearance_m"], 0.4);
    assert_eq!(r["frames"][0]["clearance_m"], 0.4);
    assert_eq!(r["inputs"][0]["role"], "manifest");
    // The topics come from the manifest, not the command line.
    modelsight()
        .arg("run")
        .arg(&m)
        .args(["--image-topic", "/x", "-o"])
        .arg(dir.path().join("o2"))
        .assert()
        .code(2);
}

#[test]
fn validate_locates_a_manifests_missing_files_and_topics() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(dev8(), dir.path().join("log.mcap")).unwrap();
    let root = repo("");
    // `modelsight validate` on a manifest of `mcap` files with `extra` fields.
    let validate = |mcap: &str, extra: &str| {
        let m = write_manifest(
            dir.path(),
            &format!(
                "Run(\n    mcap: [{mcap}],\n    world: \"{}\",\n    camera: \"{}\",\n{extra})\n",
                root.join("worlds/spanagel-5th.ron").display(),
                root.join("cameras/yamabico-jvc.ron").display()
            ),
        );
        modelsight().arg("validate").arg(&m).assert()
    };
    validate("\"log.mcap\", \"gone.mcap\"", "")
        .code(1)
        .stderr(predicate::str::contains("run::missing_file"))
        .stderr(predicate::str::contains("`gone.mcap` does not exist"))
        .stderr(predicate::str::contains("run.ron:2:"));
    validate(
        "\"log.mcap\"",
        "    pose_topic: \"/amcl_pose\",\n    stride: 0,\n",
    )
    .code(1)
    .stderr(predicate::str::contains("`stride` = 0"))
    .stderr(predicate::str::contains("run.ron:6:"));
    validate("\"log.mcap\"", "    pose_topic: \"/amcl_pose\",\n")
        .code(1)
        .stderr(predicate::str::contains(
            "no file has the pose topic `/amcl_pose`",
        ))
        .stderr(predicate::str::contains("run.ron:5:"))
        .stderr(predicate::str::contains("/robot/pose"));
    validate("\"log.mcap\"", "").success();
}

#[test]
fn an_interrupted_run_writes_what_is_done_marked_incomplete() {
    use modelsight::run::{Progress, RunSpec, execute};
    use std::sync::atomic::{AtomicBool, Ordering};
    struct StopAfterFirstBatch<'a>(&'a AtomicBool);
    impl Progress for StopAfterFirstBatch<'_> {
        fn advance(&self, _frames: u64) {
            self.0.store(true, Ordering::SeqCst);
        }
    }
    let scene = spanagel();
    let dir = tempfile::tempdir().unwrap();
    let mut spec = RunSpec::new(vec![dev8()]);
    spec.jobs = Some(1);
    let stop = AtomicBool::new(false);
    let s = execute(
        &spec,
        &scene,
        dir.path(),
        &StopAfterFirstBatch(&stop),
        &stop,
    )
    .unwrap();
    assert!(!s.complete);
    // Only the partial report is written: no report.json, page or timings.
    assert_eq!(s.report, dir.path().join("report.partial.json"));
    let r: Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("report.partial.json")).unwrap())
            .unwrap();
    assert_eq!(r["complete"], false);
    let n = r["frames"].as_array().unwrap().len() as u64;
    assert_eq!(n, s.totals.frames);
    assert!(n >= 1);
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["report.partial.json"]);
}

/// The dev set's JPEG figures as docs/status.md states them: recall and
/// precision (%) at least, range error median and p95 (%) and size error
/// median (cm) at most. Detection that scores worse fails here; a change
/// that moves them changes the docs and these together.
const DEV_JPEG_RECALL_MIN: f64 = 97.5;
const DEV_JPEG_PRECISION_MIN: f64 = 100.0;
const DEV_JPEG_RANGE_MEDIAN_MAX: f64 = 0.26;
const DEV_JPEG_RANGE_P95_MAX: f64 = 3.0;
const DEV_JPEG_SIZE_MEDIAN_MAX: f64 = 0.6;

/// The dev-set regression test: `run` on the dev set's JPEG log prints what
/// `score.py --jpeg` prints for the same frames (`detect` on each, the same
/// binary), and no worse than the documented figures. The dev set lives
/// beside the repository (`../shared/dev-set`, or `$MODELSIGHT_DEV_SET`);
/// scripts/test runs this test and fails when the dev set is not there.
#[test]
#[ignore = "needs ../shared/dev-set and Python: scripts/test"]
fn the_dev_set_log_scores_as_score_py_does_and_as_documented() {
    let dev = peers::dev_set();
    let bin = env!("CARGO_BIN_EXE_modelsight");
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(bin)
        .current_dir(repo(""))
        .arg("run")
        .arg(dev.join("dev_jpeg.mcap"))
        .args([
            "--world",
            "worlds/spanagel-5th.ron",
            "--camera",
            "cameras/yamabico-jvc.ron",
            // The score is the report's; the page and the annotated run
            // (tested elsewhere) would only add time.
            "--no-html",
            "--no-annotated",
            "-o",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let ours = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "run failed: {ours}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let score = peers::python(&[])
        .current_dir(repo(""))
        .arg(dev.join("score.py"))
        .args(["--jpeg", "--bin", bin])
        .output()
        .unwrap();
    let theirs = String::from_utf8(score.stdout).unwrap();
    assert!(
        score.status.success(),
        "score.py failed: {theirs}\n{}",
        String::from_utf8_lossy(&score.stderr)
    );
    // score.py: "jpeg q85: recall 95.0% (38/40), precision ..., size error median 0.5 cm, 0 frames failed"
    let core = |s: &str| {
        let from = s
            .find("recall")
            .unwrap_or_else(|| panic!("no score in {s:?}"));
        let to = s[from..].find(" cm").map(|k| from + k).unwrap();
        s[from..to].to_string()
    };
    let ours = core(&ours);
    assert_eq!(ours, core(&theirs), "score.py: {theirs}");
    assert!(theirs.contains(", 0 frames failed"), "{theirs}");
    // The number after `key` in "recall 97.5% (39/40), precision 100.0% ...".
    let figure = |key: &str| -> f64 {
        let at = ours
            .find(key)
            .unwrap_or_else(|| panic!("no {key} in {ours}"))
            + key.len();
        let v = ours[at..].trim_start();
        let end = v
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(v.len());
        v[..end].parse().unwrap()
    };
    let documented = "as docs/status.md states (lower the figures there and above only on purpose)";
    assert!(
        figure("recall") >= DEV_JPEG_RECALL_MIN,
        "{ours}: {documented}"
    );
    assert!(
        figure("precision") >= DEV_JPEG_PRECISION_MIN,
        "{ours}: {documented}"
    );
    assert!(
        figure("range error median") <= DEV_JPEG_RANGE_MEDIAN_MAX,
        "{ours}: {documented}"
    );
    assert!(
        figure("p95") <= DEV_JPEG_RANGE_P95_MAX,
        "{ours}: {documented}"
    );
    assert!(
        figure("size error median") <= DEV_JPEG_SIZE_MEDIAN_MAX,
        "{ours}: {documented}"
    );
}

#[test]
fn frame_sinks_see_every_frame_in_log_order_with_what_it_showed() {
    use modelsight::run::{FrameDetail, FrameRecord, FrameSink, RunSpec, Silent, execute_with};
    use std::sync::{Arc, Mutex};
    #[derive(Default)]
    struct Seen {
        frames: Vec<(u64, bool, bool, usize)>,
        finished: Option<PathBuf>,
    }
    struct Sink(Arc<Mutex<Seen>>);
    impl FrameSink for Sink {
        fn frame(&mut self, r: &FrameRecord, d: &FrameDetail) -> std::io::Result<()> {
            let lines = d.detections.as_ref().map_or(0, |x| x.image_lines.len());
            self.0.lock().unwrap().frames.push((
                r.index,
                d.message.is_some(),
                d.frame.is_some(),
                lines,
            ));
            Ok(())
        }
        fn finish(
            self: Box<Self>,
            report: &modelsight::run::report::WrittenReport,
        ) -> std::io::Result<()> {
            assert!(
                report.path.is_file(),
                "the report is written before the sinks finish"
            );
            self.0.lock().unwrap().finished = Some(report.path.to_path_buf());
            Ok(())
        }
    }
    let scene = spanagel();
    let dir = tempfile::tempdir().unwrap();
    let seen = Arc::new(Mutex::new(Seen::default()));
    let mut spec = RunSpec::new(vec![repo("tests/data/mcap/run_broken.mcap")]);
    spec.pose_topic = Some("/robot/pose".into());
    let stop = std::sync::atomic::AtomicBool::new(false);
    execute_with(
        &spec,
        &scene,
        dir.path(),
        &Silent,
        &stop,
        vec![Box::new(Sink(seen.clone()))],
    )
    .unwrap();
    let seen = seen.lock().unwrap();
    // Frame 0 processed (decoded, with its lines); 1 refused for its size
    // (its message kept, no frame); 2 without a pose near it (the same).
    assert_eq!(seen.frames.len(), 3);
    assert_eq!(
        seen.frames.iter().map(|f| f.0).collect::<Vec<_>>(),
        [0, 1, 2]
    );
    assert!(
        seen.frames[0].1 && seen.frames[0].2 && seen.frames[0].3 > 10,
        "{:?}",
        seen.frames[0]
    );
    assert_eq!(seen.frames[1], (1, true, false, 0));
    assert_eq!(seen.frames[2], (2, true, false, 0));
    assert_eq!(
        seen.finished.as_deref(),
        Some(dir.path().join("report.json").as_path())
    );
}

#[test]
fn a_second_run_into_the_same_directory_replaces_the_pages_images_as_a_whole() {
    let dir = tempfile::tempdir().unwrap();
    let count = |sub: &str| std::fs::read_dir(dir.path().join(sub)).map_or(0, |d| d.count());
    run(&dev8(), dir.path(), &["--no-annotated"]).success();
    assert_eq!(count("thumbs"), 8);
    // Every fourth frame: two frames, so two thumbnails, none left of the first run.
    run(&dev8(), dir.path(), &["--no-annotated", "--stride", "4"]).success();
    assert_eq!(count("thumbs"), 2);
    assert_eq!(count("frames"), 2);
    let hidden: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "left behind: {hidden:?}");
    // A run that fails (its output clashes with an input) leaves them as they were.
    let m = dir.path().join("report.json");
    run(&m, dir.path(), &["--no-annotated"]).failure();
    assert_eq!(count("thumbs"), 2);
}

#[test]
fn the_page_states_the_annotated_logs_size_only_when_this_run_wrote_it() {
    let dir = tempfile::tempdir().unwrap();
    run(&dev8(), dir.path(), &[]).success();
    let bytes = std::fs::metadata(dir.path().join("annotated.mcap"))
        .unwrap()
        .len();
    let page = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
    assert!(
        page.contains(&format!("id=\"annotated-bytes\">{bytes}<")),
        "size {bytes} not on the page"
    );
    // Without it, a file left by the earlier run is not claimed.
    run(&dev8(), dir.path(), &["--no-annotated"]).success();
    let page = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
    assert!(!page.contains("annotated-bytes"));
}

/// The README's first command on the bundled demo (51 synthetic JPEG frames
/// past four boxes, the truth the renderer computed): the figures the README
/// and BENCHMARKS.md state, as lower bounds. The truth lists the boxes the
/// bottom row cuts (nearer than its floor at 3.67 m) as `partial`, and
/// detection reports them as near, their range an upper bound.
#[test]
fn the_readme_demo_finds_its_boxes_near_ones_included() {
    let dir = tempfile::tempdir().unwrap();
    let st = modelsight()
        .args(["run", "runs/hallway-demo.ron", "-o"])
        .arg(dir.path())
        .args(["--no-html", "--no-annotated"])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let r = report(dir.path());
    let s = &r["score"];
    let f = |k: &str| s[k].as_f64().unwrap();
    assert!(f("recall") >= 0.92, "{s}");
    assert!(f("precision") >= 0.90, "{s}");
    assert!(s["range_error"]["p95"].as_f64().unwrap() <= 0.01, "{s}");
    // The boxes the bottom row cuts are found as near obstacles, and a frame
    // with one in the path band (the clearance either side of the centre
    // line) never says "no path alteration".
    assert!(s["matched_near"].as_u64().unwrap() >= 12, "{s}");
    let mut cut_in_path = 0;
    for fr in r["frames"].as_array().unwrap() {
        let cut = fr["truth"]["boxes"].as_array().unwrap().iter().any(|b| {
            b["partial"] == true
                && b["lateral_right_m"].as_f64().unwrap() < 0.5
                && b["lateral_left_m"].as_f64().unwrap() > -0.5
        });
        if cut {
            cut_in_path += 1;
            assert_ne!(fr["decision"], "no_change", "frame {}", fr["index"]);
        }
    }
    assert!(cut_in_path >= 12, "{cut_in_path}");
    // Near obstacles, turned boxes, refinements, shifts and tracks all read
    // back to the same bytes.
    assert_eq!(
        frames_read_back_to_the_same_bytes(dir.path()),
        r["frames"].as_array().unwrap().len()
    );
}
