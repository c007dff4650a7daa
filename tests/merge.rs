//! `report merge` (issue 27): a sharded run merged holds what the unsharded
//! run writes — report.json, index.html with its images, annotated.mcap —
//! and shards whose outputs are missing, cut or of another run are refused,
//! naming the file, with nothing written.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

mod common;
use common::{modelsight, peers, repo};
use predicates::prelude::*;

/// The demo (runs/hallway-demo.ron, 51 frames) run whole and in 3 shards,
/// merged: made once for the tests of this file.
struct Demo {
    _dir: tempfile::TempDir,
    root: PathBuf,
}

impl Demo {
    fn path(&self, p: &str) -> PathBuf {
        self.root.join(p)
    }
}

fn run_demo(out: &Path, extra: &[&str]) {
    run_manifest(&repo("runs/hallway-demo.ron"), out, extra);
}

fn merge(parts: &[PathBuf], out: &Path) -> assert_cmd::assert::Assert {
    modelsight()
        .args(["report", "merge"])
        .args(parts)
        .arg("-o")
        .arg(out)
        .assert()
}

fn demo() -> &'static Demo {
    static DEMO: OnceLock<Demo> = OnceLock::new();
    DEMO.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().to_path_buf();
        run_demo(&root.join("whole"), &[]);
        for i in 0..3 {
            run_demo(&root.join(format!("s{i}")), &["--shard", &format!("{i}/3")]);
        }
        // In any order.
        let parts: Vec<PathBuf> = [2, 0, 1]
            .iter()
            .map(|i| root.join(format!("s{i}")))
            .collect();
        merge(&parts, &root.join("merged"))
            .success()
            .stdout(predicate::str::contains("51 frame(s) from 3 shard(s)"))
            .stdout(predicate::str::contains("annotated.mcap"))
            .stdout(predicate::str::contains("index.html"));
        Demo { _dir: dir, root }
    })
}

/// The files under `dir/sub`, by name, with their bytes.
fn images(dir: &Path, sub: &str) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir.join(sub))
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn a_demo_run_in_three_shards_merges_into_what_the_unsharded_run_writes() {
    let d = demo();
    let read = |p: &str| std::fs::read(d.path(p)).unwrap();
    assert_eq!(read("whole/report.json"), read("merged/report.json"));
    // The same page, byte for byte: the same numbers, plots, frames, and
    // the same size of the annotated log it names.
    let page = String::from_utf8(read("merged/index.html")).unwrap();
    assert_eq!(String::from_utf8(read("whole/index.html")).unwrap(), page);
    assert!(
        page.contains("Showing 51 of 51 frames"),
        "every frame shown"
    );
    assert!(!page.contains("Shard "), "the merged page is not a shard's");
    let annotated = read("merged/annotated.mcap");
    assert!(page.contains(&format!("id=\"annotated-bytes\">{}<", annotated.len())));
    // The images the page links to, from the shards.
    for sub in ["thumbs", "frames"] {
        let (whole, merged) = (
            images(&d.path("whole"), sub),
            images(&d.path("merged"), sub),
        );
        assert_eq!(whole.len(), 51, "{sub}");
        assert!(whole == merged, "{sub}/ differs");
    }
    // The annotated log: the unsharded run's bytes.
    assert!(read("whole/annotated.mcap") == annotated);
    // The shards' page material stays with the shards.
    assert!(d.path("s0/page-material.json").is_file());
    assert!(!d.path("merged/page-material.json").exists());
    assert!(!d.path("merged/timings.json").exists());
    // Each shard's page shows only its own frames.
    let s1 = std::fs::read_to_string(d.path("s1/index.html")).unwrap();
    assert!(s1.contains("Showing 17 of 17 frames"), "shard 1/3's page");
}

/// Every message of `file` in file order: topic, log time, sha256 of the
/// payload, as the official Python reader reads them.
fn messages(file: &Path) -> Vec<(String, u64, String)> {
    let script = r#"
import hashlib, json, sys
from mcap.reader import make_reader
with open(sys.argv[1], "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
        print(json.dumps([channel.topic, message.log_time, hashlib.sha256(message.data).hexdigest()]))
"#;
    let out = peers::python(&["mcap"])
        .args(["-c", script])
        .arg(file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
#[ignore = "needs the Python MCAP readers: scripts/test"]
fn the_merged_annotated_log_has_every_message_in_log_order_for_the_official_reader() {
    let d = demo();
    let whole = messages(&d.path("whole/annotated.mcap"));
    let merged = messages(&d.path("merged/annotated.mcap"));
    assert_eq!(whole.len(), merged.len());
    for (k, (w, m)) in whole.iter().zip(&merged).enumerate() {
        assert_eq!(w, m, "message {k}");
    }
    // Every frame's image and its annotations, frames in log order.
    let images = merged
        .iter()
        .filter(|m| m.0 == "/camera/image_raw/compressed")
        .count();
    assert_eq!(images, 51);
    assert!(merged.windows(2).all(|w| w[0].1 <= w[1].1), "log order");
    for topic in ["/modelsight/annotations", "/modelsight/scene"] {
        assert_eq!(
            merged.iter().filter(|m| m.0 == topic).count(),
            51,
            "{topic}"
        );
    }
    // And the shards' messages are all there: each shard's file, read by the
    // same reader, is its frames' part of the merged one. The map is the
    // exception: each shard's is of its own frames, the merged log's
    // (checked above against the whole run's) of all of them.
    let map = "/modelsight/map";
    let of_frames = |m: &Vec<(String, u64, String)>| m.iter().filter(|m| m.0 != map).count();
    let shards: usize = (0..3)
        .map(|i| of_frames(&messages(&d.path(&format!("s{i}/annotated.mcap")))))
        .sum();
    assert_eq!(shards, of_frames(&merged));
    assert!(
        merged.iter().any(|m| m.0 == map),
        "the merged log has the map"
    );
}

/// A copy of the demo's shard directories, to spoil.
fn shard_copies(into: &Path) -> Vec<PathBuf> {
    let d = demo();
    (0..3)
        .map(|i| {
            let to = into.join(format!("s{i}"));
            copy_dir(&d.path(&format!("s{i}")), &to);
            to
        })
        .collect()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// Merging `parts` into `dir/out` fails, saying `what` about `file`, and
/// writes nothing.
fn refused(parts: &[PathBuf], out: &Path, file: &Path, what: &str) {
    let a = merge(parts, out).failure();
    // The message as words, without miette's wrapping and margins.
    let stderr = String::from_utf8_lossy(&a.get_output().stderr).replace('│', " ");
    let words = stderr.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(words.contains(&file.display().to_string()), "{words}");
    assert!(words.contains(what), "{words}");
    for f in [
        "report.json",
        "index.html",
        "annotated.mcap",
        "thumbs",
        "frames",
    ] {
        assert!(!out.join(f).exists(), "{f} written");
    }
}

#[test]
fn shards_whose_page_or_annotated_log_is_missing_or_spoilt_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("merged");

    // A shard missing its page material.
    let parts = shard_copies(&tmp.path().join("a"));
    let material = parts[1].join("page-material.json");
    std::fs::remove_file(&material).unwrap();
    refused(
        &parts,
        &out,
        &material,
        "page material `report merge` needs does not exist",
    );
    // Or its page.
    std::fs::remove_file(parts[1].join("index.html")).unwrap();
    refused(
        &parts,
        &out,
        &parts[1].join("index.html"),
        "page does not exist",
    );
    // With --no-html, the rest merges.
    modelsight()
        .args(["report", "merge", "--no-html"])
        .args(&parts)
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    assert!(out.join("report.json").is_file() && out.join("annotated.mcap").is_file());
    assert!(!out.join("index.html").exists());
    std::fs::remove_dir_all(&out).unwrap();

    // A thumbnail gone from a shard.
    let parts = shard_copies(&tmp.path().join("b"));
    let thumb = parts[2].join("thumbs/000005.png");
    std::fs::remove_file(&thumb).unwrap();
    refused(&parts, &out, &thumb, "image of frame 5");

    // Page material of another run's report (another shard's).
    let parts = shard_copies(&tmp.path().join("c"));
    std::fs::copy(
        parts[0].join("page-material.json"),
        parts[1].join("page-material.json"),
    )
    .unwrap();
    refused(
        &parts,
        &out,
        &parts[1].join("page-material.json"),
        "another report",
    );

    // A shard without its annotated log, or with one cut short.
    let parts = shard_copies(&tmp.path().join("d"));
    let log = parts[0].join("annotated.mcap");
    let bytes = std::fs::read(&log).unwrap();
    std::fs::remove_file(&log).unwrap();
    refused(&parts, &out, &log, "annotated log does not exist");
    std::fs::write(&log, &bytes[..bytes.len() / 2]).unwrap();
    refused(&parts, &out, &log, "");
    // Another shard's annotated log: its frames are at other times.
    std::fs::copy(parts[1].join("annotated.mcap"), &log).unwrap();
    refused(&parts, &out, &log, "not of this report");

    // Shards run without either: the reports merge as before.
    let parts = shard_copies(&tmp.path().join("e"));
    for p in &parts {
        std::fs::remove_file(p.join("annotated.mcap")).unwrap();
        std::fs::remove_file(p.join("index.html")).unwrap();
        std::fs::remove_file(p.join("page-material.json")).unwrap();
    }
    merge(&parts, &out).success();
    assert_eq!(
        std::fs::read(out.join("report.json")).unwrap(),
        std::fs::read(demo().path("whole/report.json")).unwrap()
    );
    assert!(!out.join("index.html").exists() && !out.join("annotated.mcap").exists());
}

#[test]
fn where_the_page_shows_a_sample_the_merged_page_shows_the_whole_runs() {
    use modelsight::run::html::{self, HtmlOptions};
    use modelsight::run::{FrameSink, RunSpec, Shard, ShardBy, Silent, annotated, execute_with};
    let scene = modelsight::SceneFiles::new(
        &repo("worlds/spanagel-5th.ron"),
        &repo("cameras/yamabico-jvc.ron"),
    )
    .load()
    .unwrap();
    // Caps of two frames a kind: the dev set's 8 frames are sampled.
    let options = HtmlOptions {
        problem_frames: 2,
        obstacle_frames: 2,
        other_frames: 2,
        annotated: true,
        ..HtmlOptions::default()
    };
    let tmp = tempfile::tempdir().unwrap();
    let stop = std::sync::atomic::AtomicBool::new(false);
    let go = |dir: &Path, shard: Option<Shard>| {
        let mut spec = RunSpec::new(vec![repo("tests/data/mcap/run_dev8.mcap")]);
        spec.shard = shard;
        spec.jobs = Some(2);
        let sinks: Vec<Box<dyn FrameSink>> = vec![
            annotated::sink(dir, &scene.camera).unwrap(),
            html::sink(dir, options, &scene.camera),
        ];
        execute_with(&spec, &scene, dir, &Silent, &stop, sinks).unwrap();
    };
    go(&tmp.path().join("whole"), None);
    let parts: Vec<PathBuf> = (0..3)
        .map(|index| {
            let d = tmp.path().join(format!("s{index}"));
            go(
                &d,
                Some(Shard {
                    index,
                    count: 3,
                    by: ShardBy::Frame,
                }),
            );
            d
        })
        .collect();
    modelsight::run::merge::merge(&parts, &tmp.path().join("merged")).unwrap();
    let read = |p: &str| std::fs::read(tmp.path().join(p)).unwrap();
    let page = String::from_utf8(read("merged/index.html")).unwrap();
    let shown = page.matches(" id=\"frame-").count();
    assert!(shown > 0 && shown < 8, "{shown} of 8 frames shown");
    assert!(page.contains(&format!("Showing {shown} of 8 frames")));
    assert_eq!(String::from_utf8(read("whole/index.html")).unwrap(), page);
    for sub in ["thumbs", "frames"] {
        let merged = images(&tmp.path().join("merged"), sub);
        assert_eq!(merged.len(), shown, "{sub}");
        assert!(images(&tmp.path().join("whole"), sub) == merged, "{sub}/");
    }
    assert!(read("whole/annotated.mcap") == read("merged/annotated.mcap"));
}

/// A manifest of `logs` (paths in the repository) in `dir`.
fn manifest(dir: &Path, logs: &[&str]) -> PathBuf {
    let list: Vec<String> = logs
        .iter()
        .map(|l| format!("{:?}", repo(l).display().to_string()))
        .collect();
    let text = format!(
        "Run(mcap: [{}], world: {:?}, camera: {:?}, image_topic: \"/camera/image_raw/compressed\", pose_topic: \"/robot/pose\")\n",
        list.join(", "),
        repo("worlds/spanagel-5th.ron").display().to_string(),
        repo("cameras/yamabico-jvc.ron").display().to_string(),
    );
    let m = dir.join("fleet.ron");
    std::fs::write(&m, text).unwrap();
    m
}

fn run_manifest(m: &Path, out: &Path, extra: &[&str]) {
    modelsight()
        .arg("run")
        .arg(m)
        .arg("-o")
        .arg(out)
        .args(extra)
        .assert()
        .success();
}

#[test]
fn sharding_by_file_or_by_frame_merges_into_the_same_run() {
    // One log split in two files: each file's frames need the other's poses
    // at the cut, so each file shard reads the other file's poses.
    let tmp = tempfile::tempdir().unwrap();
    let d = |p: &str| tmp.path().join(p);
    let m = manifest(
        tmp.path(),
        &[
            "tests/data/mcap/run_split_a.mcap",
            "tests/data/mcap/run_split_b.mcap",
        ],
    );
    run_manifest(&m, &d("whole"), &[]);
    for by in ["file", "frame"] {
        let parts: Vec<PathBuf> = (0..2)
            .map(|i| {
                let p = d(&format!("{by}{i}"));
                run_manifest(&m, &p, &["--shard", &format!("{i}/2"), "--shard-by", by]);
                p
            })
            .collect();
        merge(&parts, &d(&format!("merged-{by}"))).success();
        for f in ["report.json", "index.html", "annotated.mcap"] {
            assert!(
                std::fs::read(d("whole").join(f)).unwrap()
                    == std::fs::read(d(&format!("merged-{by}")).join(f)).unwrap(),
                "{f} by {by}"
            );
        }
    }
    // By file, each shard has one file's frames, all of them.
    let files = |dir: &str| -> Vec<String> {
        let r: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d(dir).join("report.json")).unwrap()).unwrap();
        r["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                f["file"]
                    .as_str()
                    .unwrap()
                    .rsplit('/')
                    .next()
                    .unwrap()
                    .to_string()
            })
            .collect()
    };
    assert_eq!(files("file0"), ["run_split_a.mcap"; 2]);
    assert_eq!(files("file1"), ["run_split_b.mcap"; 2]);
    // Shards by different rules are not one run.
    merge(&[d("file0"), d("frame1")], &d("mixed"))
        .failure()
        .stderr(predicate::str::contains("--shard-by"));
    // --shard-by needs --shard.
    modelsight()
        .arg("run")
        .arg(&m)
        .args(["-o", d("x").to_str().unwrap(), "--shard-by", "file"])
        .assert()
        .failure();
}

#[test]
fn a_file_shard_leaves_a_log_far_in_time_unread_and_the_merge_takes_its_owners_hash() {
    // The split log and the demo, recorded at other times: shard 1/2 owns
    // run_split_b only, reads run_split_a for its poses, and counts the
    // demo's frames from its summary.
    let tmp = tempfile::tempdir().unwrap();
    let d = |p: &str| tmp.path().join(p);
    let m = manifest(
        tmp.path(),
        &[
            "tests/data/mcap/run_split_a.mcap",
            "tests/data/mcap/run_split_b.mcap",
            "runs/hallway-demo.mcap",
        ],
    );
    // The split log's poses overlap (a problem the report states: exit 1).
    let go = |out: &str, extra: &[&str]| {
        modelsight()
            .arg("run")
            .arg(&m)
            .arg("-o")
            .arg(d(out))
            .args(["--no-html", "--no-annotated"])
            .args(extra)
            .assert()
            .code(predicate::in_iter([0, 1]));
    };
    go("whole", &[]);
    for i in 0..2 {
        go(
            &format!("s{i}"),
            &["--shard", &format!("{i}/2"), "--shard-by", "file"],
        );
    }
    let r: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d("s1/report.json")).unwrap()).unwrap();
    let hashes: Vec<&str> = r["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|i| i["role"] == "mcap")
        .map(|i| i["sha256"].as_str().unwrap())
        .collect();
    assert_eq!(hashes.len(), 3);
    // run_split_a, read for its poses, is hashed as it was read.
    assert_eq!(hashes[0].len(), 64);
    assert_eq!(hashes[1].len(), 64);
    assert_eq!(hashes[2], modelsight::run::by_file::NOT_READ);
    // Its frames are numbered in the whole run: after run_split_a's two.
    let idx: Vec<u64> = r["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["index"].as_u64().unwrap())
        .collect();
    assert_eq!(idx, [2, 3]);
    merge(&[d("s1"), d("s0")], &d("merged")).success();
    assert_eq!(
        std::fs::read(d("whole/report.json")).unwrap(),
        std::fs::read(d("merged/report.json")).unwrap()
    );
}
