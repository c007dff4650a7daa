//! Synthetic recorded runs (`modelsight synth`): the file read back by the
//! official Python `mcap` and `mcap-ros2-support` libraries (an independent
//! peer, installed by scripts/test) and by modelsight's own reader; ground truth against analytic
//! geometry; determinism; hostile scenarios; `validate` on scenarios.

mod common;

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::process::Command;

use assert_cmd::cargo::CommandCargoExt;
use common::{peers, repo};
use modelsight::config::{Document, FileKind, LoadError};
use modelsight::record::ros2::{Decoded, decode};
use modelsight::record::{GroundTruth, McapMessages, ground_truth};
use modelsight::synth::{Scenario, synthesize};

/// A scenario text in the Spanagel world with the shipped camera, its
/// remaining fields `rest` (the world and camera by absolute path, so the
/// file may live in a temporary directory).
fn scenario_text(rest: &str) -> String {
    format!(
        "Scenario(\n    world: {:?},\n    camera: {:?},\n{rest}\n)\n",
        repo("worlds/spanagel-5th.ron").display().to_string(),
        repo("cameras/yamabico-jvc.ron").display().to_string(),
    )
}

fn write_scenario(dir: &Path, name: &str, rest: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, scenario_text(rest)).unwrap();
    p
}

fn load(path: &Path) -> Scenario {
    Scenario::load(path).unwrap_or_else(|e| panic!("{e:?}")).0
}

fn synth_bytes(s: &Scenario) -> Vec<u8> {
    let mut out = Cursor::new(Vec::new());
    synthesize(s, &mut out).unwrap();
    out.into_inner()
}

/// Four raw frames, 0.25 s apart, driving 0.1 m/s down the hall from
/// (49, 100) in heading 0; one box ahead; exact poses.
const RAW_RUN: &str = r#"    obstacles: Inline(units: inch, boxes: [
        Box(name: "thesis_box", centre: (49.0, 302.65), size: (17.3, 11.6, 11.6)),
    ]),
    units: m,
    frame: robot,
    path: Waypoints(poses: [(2.54, 1.2446, 0.0), (2.615, 1.2446, 0.0)], speed_m_s: 0.1, rate_hz: 4.0),
    start_ns: 1700000000000000000,
"#;

/// The Python side: every message decoded, as JSON on standard output.
const READ_BACK_PY: &str = r#"
import json, sys
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
out = {"channels": {}, "messages": []}
with open(sys.argv[1], "rb") as f:
    r = make_reader(f, decoder_factories=[DecoderFactory()])
    s = r.get_summary()
    h = r.get_header()
    out["header"] = [h.profile, h.library]
    for c in s.channels.values():
        sc = s.schemas[c.schema_id]
        out["channels"][c.topic] = {"schema": sc.name, "schema_encoding": sc.encoding,
            "message_encoding": c.message_encoding, "count": s.statistics.channel_message_counts[c.id]}
    f.seek(0)
    r = make_reader(f, decoder_factories=[DecoderFactory()])
    for schema, ch, msg in r.iter_messages():
        m = {"topic": ch.topic, "log_time": msg.log_time, "publish_time": msg.publish_time}
        if ch.message_encoding == "json":
            m["truth"] = json.loads(msg.data)
        else:
            d = DecoderFactory().decoder_for("cdr", schema)(msg.data)
            m["stamp"] = d.header.stamp.sec * 1000000000 + d.header.stamp.nanosec
            m["frame_id"] = d.header.frame_id
            if schema.name == "geometry_msgs/msg/PoseStamped":
                p, q = d.pose.position, d.pose.orientation
                m["pose"] = [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
            elif schema.name == "sensor_msgs/msg/Image":
                m["image"] = [d.width, d.height, d.encoding, d.step, len(d.data)]
            else:
                m["compressed"] = [d.format, len(d.data)]
        out["messages"].append(m)
print(json.dumps(out))
"#;

/// Read an MCAP file with the official Python libraries (a missing Python
/// or module fails the test, saying that scripts/test installs them).
fn python_read(path: &Path) -> serde_json::Value {
    let out = peers::python(&["mcap", "mcap_ros2"])
        .arg("-c")
        .arg(READ_BACK_PY)
        .arg(path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "python failed reading {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
#[ignore = "needs the Python MCAP readers: scripts/test"]
fn the_official_python_libraries_read_a_raw_run() {
    let dir = tempfile::tempdir().unwrap();
    let s = load(&write_scenario(dir.path(), "raw.ron", RAW_RUN));
    assert_eq!(s.frames.len(), 4);
    let mcap = dir.path().join("raw.mcap");
    std::fs::write(&mcap, synth_bytes(&s)).unwrap();
    let v = python_read(&mcap);
    assert_eq!(v["header"], serde_json::json!(["ros2", "modelsight"]));
    let ch = &v["channels"];
    let expect = [
        (
            "/camera/image_raw",
            "sensor_msgs/msg/Image",
            "ros2msg",
            "cdr",
        ),
        (
            "/robot/pose",
            "geometry_msgs/msg/PoseStamped",
            "ros2msg",
            "cdr",
        ),
        (
            ground_truth::TOPIC,
            ground_truth::SCHEMA_NAME,
            "jsonschema",
            "json",
        ),
    ];
    assert_eq!(ch.as_object().unwrap().len(), 3, "{ch}");
    for (topic, schema, schema_encoding, encoding) in expect {
        let c = &ch[topic];
        assert_eq!(c["schema"], schema, "{topic}");
        assert_eq!(c["schema_encoding"], schema_encoding, "{topic}");
        assert_eq!(c["message_encoding"], encoding, "{topic}");
        assert_eq!(c["count"], 4, "{topic}");
    }
    let t0: u64 = 1_700_000_000_000_000_000;
    let msgs = v["messages"].as_array().unwrap();
    assert_eq!(msgs.len(), 12);
    for (k, m) in msgs.iter().enumerate() {
        let t = t0 + (k / 3) as u64 * 250_000_000;
        assert_eq!(m["log_time"], t, "{m}");
        assert_eq!(m["publish_time"], t, "{m}");
        match m["topic"].as_str().unwrap() {
            "/camera/image_raw" => {
                assert_eq!(m["stamp"], t);
                assert_eq!(
                    m["image"],
                    serde_json::json!([646, 486, "rgb8", 646 * 3, 646 * 486 * 3])
                );
            }
            "/robot/pose" => {
                assert_eq!(m["stamp"], t);
                assert_eq!(m["frame_id"], "map");
                // 0.1 m/s along +x from (2.54, 1.2446), heading 0.
                let p: Vec<f64> = serde_json::from_value(m["pose"].clone()).unwrap();
                let x = 2.54 + 0.1 * 0.25 * (k / 3) as f64;
                let want = [x, 1.2446, 0.0, 0.0, 0.0, 0.0, 1.0];
                for (a, b) in p.iter().zip(want) {
                    assert!((a - b).abs() < 1e-9, "pose {p:?}, want {want:?}");
                }
            }
            _ => {
                assert_eq!(m["truth"]["stamp_ns"], t);
                assert_eq!(m["truth"]["boxes"].as_array().unwrap().len(), 1);
            }
        }
    }
}

#[test]
fn modelsight_reads_its_own_jpeg_run_with_noisy_poses_back() {
    let dir = tempfile::tempdir().unwrap();
    let rest = r#"    units: inch,
    path: Timed(poses: [
        (t_s: 0.0, x: 49.0, y: 100.0, theta_deg: 0.0),
        (t_s: 0.5, x: 50.0, y: 110.0, theta_deg: 2.0),
        (t_s: 1.25, x: 51.0, y: 120.0, theta_deg: -3.0),
    ]),
    pose_noise: (sigma_m: 0.02, sigma_deg: 0.5),
    seed: 3,
    sensor: (noise: 2.0, blur_px: 0.45),
    image: Jpeg(85),
    topics: (pose: "/amcl/pose"),
"#;
    let s = load(&write_scenario(dir.path(), "jpeg.ron", rest));
    let mcap = dir.path().join("jpeg.mcap");
    std::fs::write(&mcap, synth_bytes(&s)).unwrap();
    let mut poses = Vec::new();
    let mut frames = 0;
    let mut truths = 0;
    for m in McapMessages::open(&mcap).unwrap() {
        let m = m.unwrap();
        let t = [0u64, 500_000_000, 1_250_000_000][poses.len().min(2)];
        match m.topic.as_str() {
            "/camera/image_raw/compressed" => {
                assert_eq!(m.schema_name, "sensor_msgs/msg/CompressedImage");
                let Ok(Decoded::Frame(img)) = decode(&m.schema_name, &m.data, Some((646, 486)))
                else {
                    panic!("not a frame")
                };
                assert_eq!(img.dimensions(), (646, 486));
                frames += 1;
            }
            "/amcl/pose" => {
                assert_eq!(m.log_time, t);
                let Ok(Decoded::Pose(p)) = decode(&m.schema_name, &m.data, None) else {
                    panic!("not a pose")
                };
                assert_eq!(p.stamp_ns as u64, m.log_time);
                poses.push(p.pose);
            }
            t if t == ground_truth::TOPIC => {
                assert_eq!(m.message_encoding, "json");
                let g = GroundTruth::from_json(&m.data).unwrap();
                assert_eq!(g.stamp_ns, m.log_time);
                assert!(g.boxes.is_empty());
                truths += 1;
            }
            other => panic!("unexpected topic {other}"),
        }
    }
    assert_eq!((frames, poses.len(), truths), (3, 3, 3));
    // Reported = true + noise: within 5 sigma of the true pose in the
    // robot frame (x_r = 0.0254 y_v, y_r = 0.0254 (98 - x_v), yaw = theta).
    let truth = [(49.0, 100.0, 0.0), (50.0, 110.0, 2.0), (51.0, 120.0, -3.0)];
    let mut differs = false;
    for (p, (xv, yv, th)) in poses.iter().zip(truth) {
        let (x, y) = (0.0254 * yv, 0.0254 * (98.0 - xv));
        assert!((p.x - x).abs() < 0.1 && (p.y - y).abs() < 0.1, "{p:?}");
        assert!((p.theta_deg() - th).abs() < 2.5, "{p:?}");
        differs |= (p.x - x).abs() > 1e-6;
    }
    assert!(differs, "the pose noise was not applied");
}

/// The thesis's box, 17.3 in wide across the hall, 11.6 in deep and high,
/// its near face 5.0 m ahead of the camera at (49, 100) looking down the
/// hall (the centre is 5 m + half the depth ahead), synthesized into `dir`:
/// the MCAP file and the range.
fn box_straight_ahead(dir: &Path) -> (PathBuf, f64) {
    let range = 5.0;
    let centre_y = 100.0 + range / 0.0254 + 11.6 / 2.0;
    let rest = format!(
        r#"    obstacles: Inline(units: inch, boxes: [
        Box(name: "ahead", centre: (49.0, {centre_y}), size: (17.3, 11.6, 11.6)),
        // Behind the camera and far to the side: not in the frame.
        Box(name: "behind", centre: (49.0, 60.0), size: (10.0, 10.0, 10.0)),
    ]),
    units: inch,
    path: Timed(poses: [(t_s: 0.0, x: 49.0, y: 100.0, theta_deg: 0.0)]),
"#
    );
    let s = load(&write_scenario(dir, "ahead.ron", &rest));
    let mcap = dir.join("ahead.mcap");
    std::fs::write(&mcap, synth_bytes(&s)).unwrap();
    (mcap, range)
}

/// Every ground-truth message of the log at `mcap`, in log order.
fn truth_in(mcap: &Path) -> Vec<GroundTruth> {
    McapMessages::open(mcap)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.topic == ground_truth::TOPIC)
        .map(|m| GroundTruth::from_json(&m.data).unwrap())
        .collect()
}

#[test]
fn ground_truth_of_a_box_straight_ahead_is_the_analytic_geometry() {
    let dir = tempfile::tempdir().unwrap();
    let (mcap, range) = box_straight_ahead(dir.path());
    let truth = truth_in(&mcap);
    assert_eq!(truth.len(), 1);
    let b = truth[0].boxes.as_slice();
    assert_eq!(b.len(), 1, "{b:?}");
    let half = 17.3 / 2.0 * 0.0254;
    let b = b[0].clone();
    assert!((b.range_m - range).abs() < 1e-9, "{b:?}");
    assert!((b.lateral_left_m - half).abs() < 1e-9, "{b:?}");
    assert!((b.lateral_right_m + half).abs() < 1e-9, "{b:?}");
    assert!((b.width_m - 2.0 * half).abs() < 1e-9, "{b:?}");
    assert!((b.height_m - 11.6 * 0.0254).abs() < 1e-9, "{b:?}");
}

#[test]
fn a_box_nearer_than_the_bottom_rows_floor_is_listed_partial_while_more_than_half_shows() {
    // The thesis camera (34 in high, 1.83 deg down, f = 1205 px, 486 rows)
    // sees the floor from h / tan(1.83 deg + atan(243 / 1205)) = 3.67 m out.
    // An 11.6 in (0.295 m) box at 3.4 m: its top edge at row
    // 243 + 1205 tan(atan(0.569 / 3.4) - 1.83 deg) = 407 and its foot at
    // 243 + 1205 tan(atan(0.864 / 3.4) - 1.83 deg) = 501, so about 84% of its
    // front face is above the bottom row. At 2.4 m its top edge is at row 490:
    // nothing of the face shows.
    let dir = tempfile::tempdir().unwrap();
    let centre_y = |range: f64| 100.0 + range / 0.0254 + 11.6 / 2.0;
    let rest = format!(
        r#"    obstacles: Inline(units: inch, boxes: [
        Box(name: "cut", centre: (65.0, {}), size: (17.3, 11.6, 11.6)),
        Box(name: "below", centre: (33.0, {}), size: (17.3, 11.6, 11.6)),
        Box(name: "whole", centre: (49.0, {}), size: (17.3, 11.6, 11.6)),
    ]),
    units: inch,
    path: Timed(poses: [(t_s: 0.0, x: 49.0, y: 100.0, theta_deg: 0.0)]),
"#,
        centre_y(3.4),
        centre_y(2.4),
        centre_y(6.0),
    );
    let s = load(&write_scenario(dir.path(), "near.ron", &rest));
    let mcap = dir.path().join("near.mcap");
    std::fs::write(&mcap, synth_bytes(&s)).unwrap();
    let truth = truth_in(&mcap);
    let b = truth[0].boxes.as_slice();
    assert_eq!(b.len(), 2, "{b:?}");
    // Nearest first: the cut box with its own range and lateral (16 in to
    // the right, +x across the hall being the robot's right here), then the
    // whole one.
    assert!((b[0].range_m - 3.4).abs() < 1e-9 && b[0].partial, "{b:?}");
    let centre = 0.5 * (b[0].lateral_left_m + b[0].lateral_right_m);
    assert!((centre + 16.0 * 0.0254).abs() < 1e-9, "{b:?}");
    assert!((b[1].range_m - 6.0).abs() < 1e-9 && !b[1].partial, "{b:?}");
}

#[test]
#[ignore = "needs the Python MCAP readers: scripts/test"]
fn the_python_reader_sees_the_same_ground_truth() {
    let dir = tempfile::tempdir().unwrap();
    let (mcap, range) = box_straight_ahead(dir.path());
    let v = python_read(&mcap);
    let py = &v["messages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["topic"] == ground_truth::TOPIC)
        .unwrap()["truth"]["boxes"][0];
    assert!(
        (py["range_m"].as_f64().unwrap() - range).abs() < 1e-9,
        "{py}"
    );
}

#[test]
fn the_same_scenario_gives_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let rest = r#"    obstacles: Inline(units: inch, boxes: [
        Box(name: "turned", centre: (45.0, 320.0), size: (16.0, 12.0, 14.0), yaw_deg: 4.0),
    ]),
    units: inch,
    path: Waypoints(poses: [(49.0, 100.0, 0.0), (50.0, 130.0, 1.0)], speed_m_s: 0.5, rate_hz: 2.0),
    pose_noise: (sigma_m: 0.01, sigma_deg: 0.2),
    seed: 11,
    sensor: (noise: 2.0, blur_px: 0.45),
    image: Jpeg(85),
"#;
    let scenario = write_scenario(dir.path(), "det.ron", rest);
    let (a, b) = (dir.path().join("a.mcap"), dir.path().join("b.mcap"));
    for out in [&a, &b] {
        let st = Command::cargo_bin("modelsight")
            .unwrap()
            .args([
                "synth".as_ref(),
                scenario.as_os_str(),
                "-o".as_ref(),
                out.as_os_str(),
            ])
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
    }
    let (a, b) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    assert!(a.len() > 1000);
    assert!(a == b, "two runs of one scenario differ");
    // Another seed gives another file.
    let other = write_scenario(
        dir.path(),
        "other.ron",
        &rest.replace("seed: 11", "seed: 12"),
    );
    assert_ne!(synth_bytes(&load(&other)), a);
}

/// Load `rest` as a scenario that must fail; its diagnostics' codes and lines.
fn errors_of(rest: &str) -> Vec<(String, usize)> {
    let dir = tempfile::tempdir().unwrap();
    let p = write_scenario(dir.path(), "bad.ron", rest);
    match Scenario::load(&p) {
        Err(LoadError::Invalid { diagnostics, .. }) => diagnostics
            .iter()
            .map(|d| (d.code.to_string(), d.line))
            .collect(),
        Err(e) => panic!("not a located error: {e:?}"),
        Ok(_) => panic!("loaded:\n{rest}"),
    }
}

#[test]
fn hostile_scenarios_give_located_errors() {
    // Lines count from the scenario's first line; `rest` starts on line 4.
    let e = errors_of(
        "    units: inch,\n    path: Waypoints(poses: [(NaN, 100.0, 0.0)], speed_m_s: 0.0, rate_hz: 5.0),\n    sensor: (noise: inf),\n",
    );
    assert!(e.contains(&("scenario::pose".into(), 5)), "{e:?}");
    assert!(e.contains(&("scenario::out_of_range".into(), 5)), "{e:?}");
    assert!(e.contains(&("scenario::out_of_range".into(), 6)), "{e:?}");
    // A pose in the wall (x = -40 in is outside the hall).
    let e = errors_of(
        "    units: inch,\n    path: Timed(poses: [(t_s: 0.0, x: 49.0, y: 100.0, theta_deg: 0.0),\n        (t_s: 1.0, x: -40.0, y: 100.0, theta_deg: 0.0)]),\n",
    );
    assert_eq!(e, [("scenario::off_floor".into(), 6)]);
    // A leg through a box between two good waypoints is caught too, at
    // the waypoint it leads to.
    let e = errors_of(
        "    obstacles: Inline(units: inch, boxes: [Box(name: \"b\", centre: (49.0, 200.0), size: (12.0, 12.0, 12.0))]),\n    units: inch,\n    path: Waypoints(poses: [(49.0, 100.0, 0.0),\n        (49.0, 300.0, 0.0)], speed_m_s: 1.0, rate_hz: 5.0),\n",
    );
    assert_eq!(e, [("scenario::in_box".into(), 7)]);
    // Absurd frame counts, planned or listed.
    let e = errors_of(
        "    units: inch,\n    path: Waypoints(poses: [(49.0, 100.0, 0.0), (49.0, 400.0, 0.0)],\n        speed_m_s: 0.000001, rate_hz: 1000000.0),\n",
    );
    assert_eq!(e, [("scenario::too_many_frames".into(), 5)]);
    // No pose at all; a time that goes back; a bad JPEG quality and topic.
    let e = errors_of("    units: inch,\n    path: Timed(poses: []),\n");
    assert_eq!(e, [("scenario::empty_path".into(), 5)]);
    let e = errors_of(
        "    units: inch,\n    path: Timed(poses: [(t_s: 1.0, x: 49.0, y: 100.0, theta_deg: 0.0),\n        (t_s: 0.5, x: 49.0, y: 101.0, theta_deg: 0.0)]),\n    image: Jpeg(0),\n    topics: (pose: \"no slash\"),\n",
    );
    for want in [
        ("scenario::time".to_string(), 6),
        ("scenario::jpeg_quality".into(), 7),
        ("scenario::topic".into(), 8),
    ] {
        assert!(e.contains(&want), "{want:?} in {e:?}");
    }
    // A box inline that is wrong, a world that is missing.
    let e = errors_of(
        "    obstacles: Inline(units: inch, boxes: [Box(name: \"b\", centre: (49.0, 300.0), size: (0.0, 1.0, 1.0))]),\n    units: inch,\n    path: Timed(poses: [(t_s: 0.0, x: 49.0, y: 100.0, theta_deg: 0.0)]),\n",
    );
    assert_eq!(e, [("obstacles::box".into(), 4)]);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("missing-world.ron");
    std::fs::write(
        &p,
        "Scenario(\n    world: \"nowhere.ron\",\n    camera: \"nowhere-cam.ron\",\n    units: m,\n    path: Timed(poses: [(t_s: 0.0, x: 0.0, y: 0.0, theta_deg: 0.0)]),\n)\n",
    )
    .unwrap();
    let Err(LoadError::Invalid { diagnostics, .. }) = Scenario::load(&p) else {
        panic!("loaded a scenario without its world");
    };
    let at: Vec<(&str, usize)> = diagnostics.iter().map(|d| (d.code, d.line)).collect();
    assert_eq!(at, [("scenario::file", 2), ("scenario::file", 3)]);
    // A syntax error stops at parsing, located.
    let e = errors_of("    units: furlong,\n    path: Timed(poses: []),\n");
    assert_eq!(e, [("ron::unknown_variant".into(), 4)]);
}

#[test]
fn the_command_refuses_a_bad_scenario_without_writing_and_never_over_its_input() {
    let dir = tempfile::tempdir().unwrap();
    let bad = write_scenario(
        dir.path(),
        "bad.ron",
        "    units: inch,\n    path: Waypoints(poses: [(49.0, 100.0, 0.0)], speed_m_s: NaN, rate_hz: 5.0),\n",
    );
    let out = dir.path().join("out.mcap");
    let st = Command::cargo_bin("modelsight")
        .unwrap()
        .args([
            "synth".as_ref(),
            bad.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(1));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(
        err.contains("scenario::out_of_range") && err.contains("speed_m_s"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists());
    // The world as the output: refused (exit 2), the world untouched.
    let good = write_scenario(
        dir.path(),
        "good.ron",
        "    units: inch,\n    path: Timed(poses: [(t_s: 0.0, x: 49.0, y: 100.0, theta_deg: 0.0)]),\n",
    );
    let world = repo("worlds/spanagel-5th.ron");
    let before = std::fs::read(&world).unwrap();
    let st = Command::cargo_bin("modelsight")
        .unwrap()
        .args([
            "synth".as_ref(),
            good.as_os_str(),
            "-o".as_ref(),
            world.as_os_str(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        st.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert_eq!(std::fs::read(&world).unwrap(), before);
}

#[test]
fn validate_recognises_scenarios() {
    let demo = repo("runs/hallway-demo-scenario.ron");
    assert_eq!(
        Document::read(&demo).unwrap().kind(),
        Some(FileKind::Scenario)
    );
    let st = Command::cargo_bin("modelsight")
        .unwrap()
        .arg("validate")
        .arg(&demo)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&st.stdout);
    assert!(st.status.success(), "{out}");
    assert!(out.contains("scenario: 51 frames over 20.00 s"), "{out}");
    let dir = tempfile::tempdir().unwrap();
    let bad = write_scenario(
        dir.path(),
        "bad.ron",
        "    units: inch,\n    path: Timed(poses: [(t_s: 0.0, x: 500.0, y: 100.0, theta_deg: 0.0)]),\n",
    );
    let st = Command::cargo_bin("modelsight")
        .unwrap()
        .args(["validate", "--format", "json"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(v[0]["code"], "scenario::off_floor");
    assert_eq!(v[0]["line"], 5);
}

/// The bundled demo log is what its scenario makes with today's renderer and
/// truth (its header comment says how it was made): byte for byte, so a
/// change to `synth` that changes it shows here and the log is remade.
#[test]
fn the_bundled_demo_log_is_what_its_scenario_makes() {
    let s = load(&repo("runs/hallway-demo-scenario.ron"));
    let made = synth_bytes(&s);
    let bundled = std::fs::read(repo("runs/hallway-demo.mcap")).unwrap();
    assert!(
        made == bundled,
        "runs/hallway-demo.mcap is stale: remake it with \
         `modelsight synth runs/hallway-demo-scenario.ron -o runs/hallway-demo.mcap`"
    );
}
