//! Hostile and careless input, one row per case found by trying the tool
//! as such a user would (issue 12): each gets its exit code and a clear
//! message, never a panic, a hang or a destroyed file. The table is the
//! regression list: a case that comes back fails here.

mod common;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Duration;

use assert_cmd::Command;
use common::repo;

/// What a row expects.
struct Expect {
    code: i32,
    /// Fragment of stderr.
    stderr: &'static str,
}

const fn fails(code: i32, stderr: &'static str) -> Expect {
    Expect { code, stderr }
}

/// A scratch directory with files the cases use.
struct Scratch {
    _dir: tempfile::TempDir,
    root: PathBuf,
}

impl Scratch {
    fn new() -> Scratch {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().to_path_buf();
        std::fs::copy(
            repo("runs/synthetic/hall-two-boxes.png"),
            root.join("frame.png"),
        )
        .unwrap();
        std::fs::copy(repo("worlds/legacy/spanagel-5th.h"), root.join("world.h")).unwrap();
        Scratch { _dir: dir, root }
    }

    fn path(&self, name: &str) -> String {
        self.root.join(name).display().to_string()
    }

    /// A camera file: the shipped one with `from` replaced by `to`.
    fn camera_with(&self, name: &str, from: &str, to: &str) -> String {
        let text = std::fs::read_to_string(repo("cameras/yamabico-jvc.ron")).unwrap();
        assert!(text.contains(from), "{from}");
        std::fs::write(self.root.join(name), text.replace(from, to)).unwrap();
        self.path(name)
    }
}

fn bin() -> Command {
    let mut c = Command::cargo_bin("modelsight").unwrap();
    c.current_dir(repo("."));
    // Nothing here may take long: a hang is a failure, not a stuck CI run.
    c.timeout(Duration::from_secs(60));
    c
}

fn detect_args(frame: &str) -> Vec<String> {
    [
        "detect",
        frame,
        "--world",
        "worlds/spanagel-5th.ron",
        "--camera",
        "cameras/yamabico-jvc.ron",
        "--pose",
        "49,100,0",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// The binary as a plain process, for the cases that redirect its
/// standard streams to files or devices.
fn plain() -> std::process::Command {
    let mut c = std::process::Command::new(assert_cmd::cargo::cargo_bin("modelsight"));
    c.current_dir(repo("."));
    c
}

fn check(what: &str, mut cmd: Command, e: Expect) {
    let out = cmd.output().unwrap_or_else(|err| panic!("{what}: {err}"));
    check_output(what, out, e);
}

fn check_output(what: &str, out: std::process::Output, e: Expect) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{what}: panicked\n{stderr}");
    assert_eq!(
        out.status.code(),
        Some(e.code),
        "{what}: exit {:?}\n{stderr}",
        out.status
    );
    // Diagnostics wrap at 100 columns, continuing behind a `│`: compare
    // with whitespace and those bars collapsed.
    let flat = stderr
        .split_whitespace()
        .filter(|w| *w != "│")
        .collect::<Vec<_>>()
        .join(" ");
    assert!(
        flat.contains(e.stderr),
        "{what}: stderr lacks `{}`\n{stderr}",
        e.stderr
    );
}

#[test]
fn failed_writes_to_stdout_are_errors_not_panics() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    for args in [
        vec!["validate", "cameras/yamabico-jvc.ron"],
        vec!["frames", "inverse", "1,2,3"],
        vec![
            "camera",
            "range",
            "--camera",
            "cameras/yamabico-jvc.ron",
            "--row",
            "300",
        ],
    ] {
        let out = plain()
            .args(&args)
            .stdout(Stdio::from(std::fs::File::create("/dev/full").unwrap()))
            .output()
            .unwrap();
        check_output(
            &args.join(" "),
            out,
            fails(1, "cannot write to standard output"),
        );
    }
}

#[test]
fn diagnostics_on_very_long_lines_are_clipped() {
    let s = Scratch::new();
    let long = format!("Camera(name: \"{}\", bogus: 1)", "a".repeat(70_000));
    std::fs::write(s.root.join("long.ron"), long).unwrap();
    let mut c = bin();
    c.args(["validate", &s.path("long.ron")]);
    check("long line", c, fails(1, "too long to show"));
}

#[cfg(unix)]
#[test]
fn fifos_devices_and_streams_neither_hang_nor_exhaust_memory() {
    let s = Scratch::new();
    let fifo = s.root.join("fifo.ron");
    let c_path = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo with a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0);
    let mut c = bin();
    c.args(["validate", &s.path("fifo.ron")]);
    check("fifo without a writer", c, fails(1, "fifo.ron"));

    let mut c = bin();
    c.args(["validate", "/dev/zero"]);
    check("/dev/zero as RON", c, fails(1, "goes on past"));

    let mut c = bin();
    c.args(["lines", "/dev/zero"]);
    check("/dev/zero as an image", c, fails(1, "goes on past"));

    let out = plain()
        .args(["frames", "inverse"])
        .stdin(Stdio::from(std::fs::File::open("/dev/zero").unwrap()))
        .output()
        .unwrap();
    check_output(
        "endless stdin line",
        out,
        fails(1, "longer than 65536 bytes"),
    );

    // A run of `[`: rejected at once, not indexed token by token.
    std::fs::write(
        s.root.join("brackets.ron"),
        format!("World({}", "[".repeat(5 << 20)),
    )
    .unwrap();
    let mut c = bin();
    c.args(["validate", &s.path("brackets.ron")]);
    check("5 MB of [", c, fails(1, "brackets.ron"));
}

#[test]
fn deeply_nested_urdf_is_refused_before_parsing() {
    let s = Scratch::new();
    let deep = format!(
        "<robot name=\"r\">{}{}</robot>",
        "<a>".repeat(30_000),
        "</a>".repeat(30_000)
    );
    std::fs::write(s.root.join("deep.urdf"), deep).unwrap();
    let cam = std::fs::read_to_string(repo("tests/data/valid/camera-urdf.ron"))
        .unwrap()
        .replace("robot.urdf", "deep.urdf");
    std::fs::write(s.root.join("cam.ron"), cam).unwrap();
    let mut c = bin();
    c.args(["validate", &s.path("cam.ron")]);
    check("deep URDF", c, fails(1, "nest more than 64 deep"));
}

#[test]
fn outputs_never_replace_inputs_or_each_other() {
    let s = Scratch::new();
    let frame = s.path("frame.png");
    let before = std::fs::read(&frame).unwrap();
    let cases: Vec<(&str, Vec<String>, Expect)> = vec![
        (
            "detect X --json X",
            [detect_args(&frame), vec!["--json".into(), frame.clone()]].concat(),
            fails(2, "also an input"),
        ),
        (
            "detect --json world",
            [
                detect_args(&frame),
                vec!["--json".into(), "worlds/spanagel-5th.ron".into()],
            ]
            .concat(),
            fails(2, "also an input"),
        ),
        (
            "detect -o F --json F",
            [
                detect_args(&frame),
                vec!["-o".into(), s.path("f"), "--json".into(), s.path("f")],
            ]
            .concat(),
            fails(2, "two outputs"),
        ),
        (
            "lines a -o a",
            vec!["lines".into(), frame.clone(), "-o".into(), frame.clone()],
            fails(2, "also an input"),
        ),
        (
            "world import-c x.h -o x.h",
            vec![
                "world".into(),
                "import-c".into(),
                s.path("world.h"),
                "-o".into(),
                s.path("world.h"),
            ],
            fails(2, "also an input"),
        ),
    ];
    for (what, args, e) in cases {
        let mut c = bin();
        c.args(&args);
        check(what, c, e);
    }
    // The URDF a camera file names is an input too.
    std::fs::copy(
        repo("tests/data/valid/robot.urdf"),
        s.root.join("robot.urdf"),
    )
    .unwrap();
    std::fs::copy(
        repo("tests/data/valid/camera-urdf.ron"),
        s.root.join("camera-urdf.ron"),
    )
    .unwrap();
    let mut args = detect_args(&frame);
    args[5] = s.path("camera-urdf.ron");
    args.extend(["--json".into(), s.path("robot.urdf")]);
    let mut c = bin();
    c.args(&args);
    check(
        "detect --json <the camera's URDF>",
        c,
        fails(2, "also an input"),
    );
    assert_eq!(std::fs::read(&frame).unwrap(), before, "the frame changed");
    assert!(s.root.join("world.h").metadata().unwrap().len() > 0);
}

#[cfg(unix)]
#[test]
fn devices_and_read_only_files_are_not_replaced_and_other_outputs_still_land() {
    use std::os::unix::fs::{FileTypeExt, PermissionsExt};
    let s = Scratch::new();
    let frame = s.path("frame.png");
    let ro = s.root.join("ro.json");
    std::fs::write(&ro, "keep").unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    let mut c = bin();
    c.args(detect_args(&frame)).args([
        "--json",
        ro.to_str().unwrap(),
        "-o",
        &s.path("overlay.png"),
    ]);
    check("read-only --json", c, fails(1, "read-only"));
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "keep");
    // The overlay is independent of the failed report.
    assert!(s.root.join("overlay.png").metadata().unwrap().len() > 1000);

    let mut c = bin();
    c.args(detect_args(&frame)).args(["--json", "/dev/null"]);
    check("--json /dev/null", c, fails(1, "not a regular file"));
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
}

#[test]
fn implausible_cameras_are_located_errors() {
    let s = Scratch::new();
    for (name, from, to, fragment) in [
        ("high.ron", "height: 34.0", "height: 1e300", "too high"),
        ("fx.ron", "fx: 1205.4", "fx: 1e308", "far too long"),
        ("fy.ron", "fy: 1205.4", "fy: 100.0", "fx and fy disagree"),
    ] {
        let cam = s.camera_with(name, from, to);
        let mut c = bin();
        c.args(["validate", &cam]);
        check(name, c, fails(1, fragment));
        // And `detect` refuses the camera instead of deciding "clear".
        let mut c = bin();
        let mut args = detect_args(&s.path("frame.png"));
        args[5] = cam.clone();
        c.args(&args);
        check(&format!("detect with {name}"), c, fails(1, fragment));
    }
}

#[test]
fn a_malformed_number_argument_is_a_usage_error_in_every_command() {
    let cam = "cameras/yamabico-jvc.ron";
    for args in [
        vec!["camera", "range", "--camera", cam, "--row", "nan"],
        vec![
            "camera",
            "size",
            "--camera",
            cam,
            "--range-m",
            "5",
            "--px",
            "1,nan",
        ],
        vec![
            "view",
            "--world",
            "worlds/spanagel-5th.ron",
            "--camera",
            cam,
            "--pose",
            "nan,100,0",
        ],
    ] {
        let mut c = bin();
        c.args(&args);
        check(&args.join(" "), c, fails(2, "not a finite number"));
    }
    let mut c = bin();
    c.args([
        "world",
        "import-c",
        "worlds/legacy/spanagel-5th.h",
        "-o",
        "/nonexistent/x.ron",
        "--vision-to-robot",
        "90,nan,0,plus_x",
    ]);
    check(
        "import-c --vision-to-robot nan",
        c,
        fails(2, "not a finite number"),
    );
    let mut c = bin();
    c.args(["frames", "compose", "1,2,3"]);
    check(
        "compose with one pose",
        c,
        fails(2, "compose needs two poses"),
    );
    let mut c = bin();
    let mut args = detect_args("runs/synthetic/hall-two-boxes.png");
    args[7] = "49,100,1e300".into();
    c.args(&args);
    check("absurd heading", c, fails(2, "outside +-1000000 deg"));
}

#[test]
fn images_past_the_size_limit_are_refused_before_decoding() {
    let s = Scratch::new();
    let wide = s.root.join("wide.png");
    image::RgbImage::new(16_385, 1).save(&wide).unwrap();
    let mut c = bin();
    c.args(["lines", wide.to_str().unwrap()]);
    check(
        "16385 px wide",
        c,
        fails(1, "larger than the limit of 16 Mpx"),
    );
}

#[test]
fn a_ron_file_with_a_byte_order_mark_reads_as_without() {
    let s = Scratch::new();
    let text = std::fs::read_to_string(repo("cameras/yamabico-jvc.ron")).unwrap();
    std::fs::write(s.root.join("bom.ron"), format!("\u{feff}{text}")).unwrap();
    let out = bin()
        .args(["validate", &s.path("bom.ron")])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{out:?}");
}

#[test]
fn csv_headers_are_column_names_and_a_bom_is_skipped() {
    let mut c = bin();
    c.args(["frames", "inverse"])
        .write_stdin("49,1000,1O\n1,2,3\n");
    check("typo on line 1", c, fails(1, "`1O`"));
    let out = bin()
        .args(["frames", "inverse"])
        .write_stdin("\u{feff}x,y,theta_deg\n1,2,3\n")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "-1.103301,-1.944923,-3.000000\n"
    );
}

/// The bundled frame as a JPEG (quality 85), as a camera would send it.
fn frame_jpeg() -> Vec<u8> {
    let img = image::open(repo("runs/synthetic/hall-two-boxes.png"))
        .unwrap()
        .to_rgb8();
    let mut out = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 85)
        .encode_image(&img)
        .unwrap();
    out
}

#[test]
fn a_frame_that_is_not_whole_is_an_error_never_a_decision() {
    let s = Scratch::new();
    let jpeg = frame_jpeg();
    // The lenient decoder shows each of these cuts as a frame (greyed below
    // the cut), and `detect` once said "No path alteration necessary".
    for fraction in [0.25, 0.5, 0.9, 0.999] {
        let cut = (jpeg.len() as f64 * fraction) as usize;
        assert!(image::load_from_memory(&jpeg[..cut]).is_ok());
        let name = format!("cut{cut}.jpg");
        std::fs::write(s.root.join(&name), &jpeg[..cut]).unwrap();
        let mut c = bin();
        c.args(detect_args(&s.path(&name)));
        check(
            &format!("detect on a JPEG cut at {fraction}"),
            c,
            fails(1, "is not whole: it is cut inside the image data"),
        );
    }
    // The whole JPEG decides.
    std::fs::write(s.root.join("whole.jpg"), &jpeg).unwrap();
    let out = bin()
        .args(detect_args(&s.path("whole.jpg")))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    // A PNG with a byte of its image data changed: its chunk CRC refuses it.
    let mut png = std::fs::read(s.root.join("frame.png")).unwrap();
    let idat = png.windows(4).position(|w| w == b"IDAT").unwrap();
    png[idat + 100] ^= 0x40;
    std::fs::write(s.root.join("flipped.png"), &png).unwrap();
    let mut c = bin();
    c.args(detect_args(&s.path("flipped.png")));
    check(
        "detect on a corrupt PNG",
        c,
        fails(1, "cannot decode image"),
    );
    // A frame of another camera's size.
    image::RgbImage::new(320, 240)
        .save(s.root.join("small.png"))
        .unwrap();
    let mut c = bin();
    c.args(detect_args(&s.path("small.png")));
    check(
        "detect on a 320 x 240 frame",
        c,
        fails(1, "but the camera's frame is 646 x 486 px"),
    );
}

#[test]
#[ignore = "needs the Python MCAP writers: scripts/test"]
fn a_log_of_half_received_jpegs_skips_every_frame_and_decides_none() {
    let s = Scratch::new();
    let log = s.root.join("cut.mcap");
    common::hostile_log(&repo("runs/hallway-demo.mcap"), &log, &["cut-jpeg", "0.5"]);
    let out = s.root.join("out");
    let run = common::run_command(&log, &out, &["--no-html", "--no-annotated"])
        .output()
        .unwrap();
    // Exit 1: frames failed. Before, 51 of 51 were processed as `no_change`.
    assert_eq!(run.status.code(), Some(1), "{run:?}");
    let r: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(r["totals"]["frames"], 51);
    assert_eq!(r["totals"]["processed"], 0);
    assert_eq!(r["totals"]["skipped_by_code"]["image"], 51);
    for f in r["frames"].as_array().unwrap() {
        assert!(f["decision"].is_null(), "{f}");
        let why = f["skipped"]["reason"].as_str().unwrap();
        assert!(why.contains("is not whole"), "{why}");
    }
}

#[test]
fn a_pose_in_a_wall_off_the_floor_or_contradicted_by_the_frame_decides_nothing() {
    let frame = "runs/synthetic/hall-two-boxes.png";
    // The frame was taken at 49,100,0. Each of these once gave a shift.
    for (pose, fragment) in [
        // On the hall's wall (x = 98 in), at the corner of a door recess.
        ("98,100,0", "the pose puts the camera inside a wall"),
        ("100,100,0", "0.0 cm from a wall"),
        (
            "97,100,0",
            "2.5 cm from a wall, nearer than its near clip distance",
        ),
        // Outside the building.
        ("-5,100,0", "the pose is not on the floor of the world"),
        // 5 deg off: a shift into the far box, with only a warning before.
        (
            "49,100,5",
            "the model explains too little of the frame at the refined pose",
        ),
    ] {
        let mut args = detect_args(frame);
        args[7] = pose.into();
        let mut c = bin();
        c.args(&args);
        check(&format!("detect --pose {pose}"), c, fails(3, fragment));
    }
    // Vision-frame numbers given as robot-frame metres: unknown, and the
    // help names the frame that fits.
    let mut c = bin();
    c.args(detect_args(frame)).args(["--frame", "robot"]);
    check(
        "detect --frame robot with a vision pose",
        c,
        fails(3, "read in the vision frame the pose is trusted"),
    );
}

#[test]
fn a_frame_noisier_than_the_thresholds_trust_decides_nothing() {
    let s = Scratch::new();
    // The bundled frame's scene (runs/synthetic/README.md) with sensor noise
    // of sigma 2 (as shipped) and 20 grey levels: the noisy one once gave a
    // phantom obstacle and a shift.
    for (noise, code, fragment) in [
        ("2", 0, ""),
        (
            "20",
            3,
            "the frame is too noisy for its edges to be trusted",
        ),
    ] {
        let png = s.path(&format!("noise{noise}.png"));
        let mut c = bin();
        c.args(["render", "--world", "worlds/spanagel-5th.ron"])
            .args(["--camera", "cameras/yamabico-jvc.ron", "--pose", "49,100,0"])
            .args(["--obstacles", "tests/data/scenarios/two-boxes.ron"])
            .args(["--noise", noise, "--seed", "7", "-o", &png]);
        check(&format!("render --noise {noise}"), c, fails(0, ""));
        let json = s.path(&format!("noise{noise}.json"));
        let mut c = bin();
        c.args(detect_args(&png)).args(["--json", &json]);
        check(
            &format!("detect at noise {noise}"),
            c,
            fails(code, fragment),
        );
        let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        let sigma = r["trust"]["noise_sigma"].as_f64().unwrap();
        if noise == "20" {
            assert_eq!(r["trust"]["unknown"], "too_noisy", "{r}");
            assert!(sigma > 12.0, "measured noise {sigma}");
            assert_eq!(r["decision"], "unknown", "{r}");
        } else {
            assert!(r["trust"]["unknown"].is_null(), "{}", r["trust"]);
            assert_eq!(r["decision"], "shift", "{r}");
            assert!(sigma < 4.0, "measured noise {sigma}");
        }
    }
}

#[test]
fn robot_poses_read_as_vision_poses_are_untrusted_and_the_run_says_which_frame_fits() {
    let s = Scratch::new();
    // In the options, and in a manifest.
    let manifest = s.root.join("vision.ron");
    let text = std::fs::read_to_string(repo("runs/hallway-demo.ron")).unwrap();
    let text = text
        .replace(
            "\"hallway-demo.mcap\"",
            &format!("{:?}", repo("runs/hallway-demo.mcap")),
        )
        .replace("\"../", &format!("\"{}/", repo(".").display()));
    let text = if text.contains("pose_frame") {
        text.replace("pose_frame: robot", "pose_frame: vision")
    } else {
        text.replacen("Run(", "Run(\n    pose_frame: vision,", 1)
    };
    std::fs::write(&manifest, text).unwrap();
    for (what, mut c, dir) in [
        (
            "--frame vision",
            common::run_command(
                &repo("runs/hallway-demo.mcap"),
                &s.root.join("a"),
                &[
                    "--frame",
                    "vision",
                    "--no-html",
                    "--no-annotated",
                    "--no-refine",
                ],
            ),
            s.root.join("a"),
        ),
        ("pose_frame: vision", bin(), s.root.join("b")),
    ] {
        if what.starts_with("pose_frame") {
            c.arg("run")
                .arg(&manifest)
                .args(["--no-html", "--no-annotated", "--no-refine", "-o"])
                .arg(&dir);
        }
        let out = c.output().unwrap();
        // Before: 51 frames processed, 33 shifts, exit 0, no problem listed.
        check_output(what, out, fails(1, "run with `--frame robot`"));
        let r: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
        assert_eq!(r["totals"]["decisions"]["unknown"], 51, "{what}");
        assert!(r["totals"]["decisions"].get("shift").is_none(), "{what}");
        let p = r["problems"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["code"] == "run::untrusted_poses")
            .unwrap_or_else(|| panic!("{what}: no problem about the poses"));
        assert!(
            p["reason"]
                .as_str()
                .unwrap()
                .contains("51 of 51 processed frames"),
            "{p}"
        );
        assert!(
            p["help"].as_str().unwrap().contains("`--frame robot`"),
            "{p}"
        );
    }
}

#[test]
fn implausible_camera_fields_and_converted_numbers_are_refused() {
    let s = Scratch::new();
    for (name, from, to, fragment) in [
        (
            "k1.ron",
            "distortion: None",
            "distortion: (k1: 1e10, k2: 0.0)",
            "no lens does that over this frame",
        ),
        (
            "fold.ron",
            "distortion: None",
            "distortion: (k1: -40.0, k2: 0.0)",
            "folds the image back on itself",
        ),
        ("far.ron", "far: 5000.0", "far: 1e308", "far clip 1e308"),
        ("near.ron", "near: 1.24", "near: 1e-300", "near clip"),
        (
            "offset.ron",
            "forward: 0.0",
            "forward: 1e300",
            "forward offset",
        ),
    ] {
        let cam = s.camera_with(name, from, to);
        let mut c = bin();
        c.args(["validate", &cam]);
        check(name, c, fails(1, fragment));
        // `detect` refuses the camera instead of deciding.
        let mut args = detect_args(&s.path("frame.png"));
        args[5] = cam.clone();
        let mut c = bin();
        c.args(&args);
        check(&format!("detect with {name}"), c, fails(1, fragment));
    }
    let cam = "cameras/yamabico-jvc.ron";
    let mut c = bin();
    c.args(["camera", "range", "--camera", cam, "--row", "1e308"]);
    check(
        "camera range --row 1e308",
        c,
        fails(2, "--row 1e308 is outside the camera's 646 x 486 image"),
    );
    let mut c = bin();
    c.args(["camera", "range", "--camera", cam, "--row=-1"]);
    check("camera range --row -1", c, fails(2, "outside"));
    let mut c = bin();
    c.args([
        "camera",
        "size",
        "--camera",
        cam,
        "--range-m",
        "1e300",
        "--px",
        "10,10",
    ]);
    check(
        "camera size --range-m 1e300",
        c,
        fails(2, "beyond the camera's far clip distance"),
    );
    let mut c = bin();
    c.args([
        "frames",
        "vision-to-robot",
        "--world",
        "worlds/spanagel-5th.ron",
        "1e308,0,0",
    ]);
    check(
        "frames vision-to-robot 1e308",
        c,
        fails(1, "x = 1e308 inch is beyond"),
    );
    let mut c = bin();
    c.args(["frames", "inverse", "0,-1e300,0"]);
    check("frames inverse -1e300", c, fails(1, "y = -1e300 is beyond"));
    let mut args = detect_args("runs/synthetic/hall-two-boxes.png");
    args[7] = "1e308,100,0".into();
    let mut c = bin();
    c.args(&args);
    check(
        "detect --pose 1e308",
        c,
        fails(2, "x = 1e308 inch is beyond"),
    );
}

/// `run` on `log` into `dir` (no page, no annotated log): its exit code and report.
fn run_log(log: &Path, dir: &Path) -> (Option<i32>, serde_json::Value) {
    let out = common::run_command(log, dir, &["--no-html", "--no-annotated", "--no-refine"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    let r = serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    (out.status.code(), r)
}

/// An MCAP record: opcode, length, body.
fn mcap_record(opcode: u8, body: &[u8]) -> Vec<u8> {
    [&[opcode][..], &(body.len() as u64).to_le_bytes(), body].concat()
}

#[cfg(unix)]
#[test]
fn mcap_lengths_past_their_record_reserve_nothing_under_a_memory_limit() {
    use std::os::unix::process::CommandExt;
    let s = Scratch::new();
    // A Schema whose name and a Channel whose topic claim 4 GB, in a
    // record of a few bytes (the `mcap` crate reserved the claimed length).
    let string = |t: &str| [&(t.len() as u32).to_le_bytes()[..], t.as_bytes()].concat();
    let huge = (u32::MAX - 16).to_le_bytes();
    let schema = [&[1u8, 0][..], &huge, b"sensor_msgs/msg/Image"].concat();
    let channel = [&[1u8, 0, 1, 0][..], &huge, b"/camera"].concat();
    let log = [
        &b"\x89MCAP0\r\n"[..],
        &mcap_record(0x01, &[string("ros2"), string("hand")].concat()),
        &mcap_record(0x03, &schema),
        &mcap_record(0x04, &channel),
    ]
    .concat();
    std::fs::write(s.root.join("huge-name.mcap"), log).unwrap();
    for (log, fragment) in [
        (
            s.path("huge-name.mcap"),
            "the Schema record's name needs 4294967279 bytes",
        ),
        // The fuzzer's 116-byte file: a Header profile claiming 2.85 GB.
        (
            repo("tests/data/mcap/hostile-string-length.mcap")
                .display()
                .to_string(),
            "the Header record's profile needs 2852126724 bytes",
        ),
    ] {
        let mut c = plain();
        c.args(["run", &log, "--world", "worlds/spanagel-5th.ron"])
            .args(["--camera", "cameras/yamabico-jvc.ron", "-o"])
            .arg(s.root.join("out"));
        // SAFETY: setrlimit(2) only, between fork and exec. 1.5 GB of
        // address space: a run needs far less, a reservation of the claimed
        // length does not fit (before: "memory allocation of 2852126724
        // bytes failed", abort).
        unsafe {
            c.pre_exec(|| {
                let lim = libc::rlimit {
                    rlim_cur: 1_500_000_000,
                    rlim_max: 1_500_000_000,
                };
                if libc::setrlimit(libc::RLIMIT_AS, &lim) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        check_output(&log, c.output().unwrap(), fails(1, fragment));
    }
}

#[test]
#[ignore = "needs the Python MCAP writers: scripts/test"]
fn a_log_cut_inside_its_one_chunk_keeps_the_frames_before_the_cut() {
    let s = Scratch::new();
    // 40 frames in one chunk, as the held-out log has them.
    let log = s.root.join("one-chunk.mcap");
    common::hostile_log(&repo("runs/hallway-demo.mcap"), &log, &["first", "40"]);
    let bytes = std::fs::read(&log).unwrap();
    let cut = s.root.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let (code, r) = run_log(&cut, &s.root.join("out"));
    assert_eq!(code, Some(1));
    // Before: 0 frames. The cut falls in frame 24's record (of 40).
    let frames = r["frames"].as_array().unwrap();
    assert!(frames.len() >= 20, "{} frames", frames.len());
    assert!(frames.iter().all(|f| {
        f["damaged"]
            .as_str()
            .is_some_and(|d| d.contains("cut inside this chunk"))
    }));
    let why = r["problems"][0]["reason"].as_str().unwrap();
    assert!(
        why.contains("cut inside the chunk") && why.contains("bytes of records are lost"),
        "{why}"
    );
}

#[test]
#[ignore = "needs the Python MCAP writers: scripts/test"]
fn a_chunk_whose_crc_fails_is_reported_and_its_frames_marked() {
    let s = Scratch::new();
    // Uncompressed chunks of 256 KiB, so that a changed byte stays one byte.
    let log = s.root.join("plain.mcap");
    common::hostile_log(
        &repo("runs/hallway-demo.mcap"),
        &log,
        &["chunked", "none", "262144"],
    );
    let mut bytes = std::fs::read(&log).unwrap();
    // A byte in the middle of the second chunk (of JPEG data, most likely).
    let mut chunks = Vec::new();
    let mut at = 8;
    while at + 9 <= bytes.len() && bytes[at] != 0x0F {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if bytes[at] == 0x06 {
            chunks.push(at + 9 + len / 2);
        }
        at += 9 + len;
    }
    bytes[chunks[1]] ^= 0x01;
    let broken = s.root.join("crc.mcap");
    std::fs::write(&broken, &bytes).unwrap();
    let (code, r) = run_log(&broken, &s.root.join("out"));
    assert_eq!(code, Some(1));
    let frames = r["frames"].as_array().unwrap();
    // Every frame is still there; those of the damaged chunk are marked.
    assert_eq!(frames.len(), 51);
    let marked = frames.iter().filter(|f| f["damaged"].is_string()).count();
    assert!(marked > 0 && marked < 51, "{marked}");
    let problems: Vec<&str> = r["problems"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["reason"].as_str().unwrap())
        .collect();
    assert!(
        problems.iter().any(|p| p.contains("fails its CRC")),
        "{problems:?}"
    );
}

/// Each frame of a report by its log time, without the fields that name
/// where it was in the file (its index and file).
fn frames_by_time(r: &serde_json::Value) -> std::collections::BTreeMap<u64, serde_json::Value> {
    r["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let mut f = f.clone();
            let o = f.as_object_mut().unwrap();
            o.remove("index");
            o.remove("file");
            (o["stamp_ns"].as_u64().unwrap(), f)
        })
        .collect()
}

#[test]
#[ignore = "needs the Python MCAP writers: scripts/test"]
fn pose_pairing_is_by_log_time_whatever_the_order_of_messages_in_the_file() {
    let s = Scratch::new();
    let demo = repo("runs/hallway-demo.mcap");
    let (code, ordered) = run_log(&demo, &s.root.join("ordered"));
    assert_eq!(code, Some(0));
    // Every message shuffled (one chunk of 1 MiB or two, zstd); the poses
    // after all the images, latest first. Before: 18 frames skipped as
    // `pose_gap`, then 50 of 51 as `no_pose`.
    for kind in [&["shuffle", "7"][..], &["poses-reversed"]] {
        let log = s.root.join(format!("{}.mcap", kind[0]));
        common::hostile_log(&demo, &log, kind);
        let (code, r) = run_log(&log, &s.root.join(kind[0]));
        // Exit 1: the poses out of time order are listed (sorted), and
        // nothing else is wrong.
        assert_eq!(code, Some(1), "{kind:?}");
        let problems = r["problems"].as_array().unwrap();
        assert_eq!(problems.len(), 1, "{kind:?}: {problems:?}");
        assert!(
            problems[0]["reason"]
                .as_str()
                .unwrap()
                .contains("logged out of time order"),
            "{problems:?}"
        );
        assert_eq!(r["totals"]["skipped"], 0, "{kind:?}");
        assert_eq!(
            frames_by_time(&r),
            frames_by_time(&ordered),
            "{kind:?}: a frame differs from the ordered log's"
        );
    }
}

#[cfg(unix)]
mod signals {
    //! SIGINT and SIGTERM: a run keeps the complete report it had and writes
    //! what it did beside it; every other long command quits at once and
    //! leaves no partial output.

    use super::*;
    use std::time::Instant;

    /// Send `signal` to `child`.
    fn send(child: &std::process::Child, signal: i32) {
        // SAFETY: kill(2) on the pid of a child this test started.
        assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
    }

    /// Wait (at most `secs`) until `ready`.
    fn wait_until(secs: u64, ready: impl Fn() -> bool) -> bool {
        let t = Instant::now();
        while t.elapsed() < Duration::from_secs(secs) {
            if ready() {
                return true;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        false
    }

    /// The child's exit code, waiting at most `secs` (then it is killed).
    fn exit_within(child: &mut std::process::Child, secs: u64) -> Option<i32> {
        let t = Instant::now();
        while t.elapsed() < Duration::from_secs(secs) {
            if let Some(status) = child.try_wait().unwrap() {
                return status.code();
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = child.kill();
        panic!("still running {secs} s after the signal");
    }

    /// The names in `dir` (hidden ones too).
    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// A temporary file of this run in `dir` holds a frame: processing is under way.
    fn spooling(dir: &Path) -> bool {
        std::fs::read_dir(dir).is_ok_and(|d| {
            d.flatten().any(|e| {
                e.file_name()
                    .to_string_lossy()
                    .starts_with(".report.frames.tmp")
                    && e.metadata().is_ok_and(|m| m.len() > 0)
            })
        })
    }

    /// `run` on the bundled log into `dir`, which holds a complete report.
    fn run_into(dir: &Path, extra: &[&str]) -> std::process::Child {
        plain()
            .args([
                "run",
                "runs/hallway-demo.mcap",
                "--world",
                "worlds/spanagel-5th.ron",
            ])
            .args(["--camera", "cameras/yamabico-jvc.ron", "-o"])
            .arg(dir)
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap()
    }

    const COMPLETE: &str = "{\"complete\": true, \"the previous run\": 1}\n";

    #[test]
    fn a_signalled_run_keeps_the_complete_report_and_writes_a_partial_one_beside_it() {
        let s = Scratch::new();
        for (signal, code, extra) in [
            (libc::SIGINT, 130, &["--no-html", "--no-annotated"][..]),
            // With the page and the annotated log: their temporary files go too.
            (libc::SIGTERM, 143, &[][..]),
        ] {
            let dir = s.root.join(format!("out{signal}"));
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(dir.join("report.json"), COMPLETE).unwrap();
            let mut child = run_into(&dir, extra);
            assert!(wait_until(120, || spooling(&dir)), "no frame done");
            send(&child, signal);
            assert_eq!(exit_within(&mut child, 120), Some(code), "signal {signal}");
            // The complete report is untouched; the partial one is beside it.
            assert_eq!(
                std::fs::read_to_string(dir.join("report.json")).unwrap(),
                COMPLETE
            );
            let r: serde_json::Value =
                serde_json::from_slice(&std::fs::read(dir.join("report.partial.json")).unwrap())
                    .unwrap();
            assert_eq!(r["complete"], false);
            assert!(!r["frames"].as_array().unwrap().is_empty());
            // Nothing else: no temporary file, no page or log of a partial run.
            assert_eq!(
                names(&dir),
                ["report.json", "report.partial.json"],
                "signal {signal}"
            );
        }
    }

    #[test]
    fn a_second_signal_quits_at_once_without_touching_the_complete_report() {
        let s = Scratch::new();
        let dir = s.root.join("out");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("report.json"), COMPLETE).unwrap();
        let mut child = run_into(&dir, &[]);
        assert!(wait_until(120, || spooling(&dir)), "no frame done");
        send(&child, libc::SIGINT);
        std::thread::sleep(Duration::from_millis(200));
        send(&child, libc::SIGTERM);
        // At once: not after the frames in progress. The code is the first signal's.
        assert_eq!(exit_within(&mut child, 10), Some(130));
        assert_eq!(
            std::fs::read_to_string(dir.join("report.json")).unwrap(),
            COMPLETE
        );
        let left: Vec<String> = names(&dir)
            .into_iter()
            .filter(|n| n != "report.json" && n != "report.partial.json")
            .collect();
        assert!(left.is_empty(), "left behind: {left:?}");
    }

    /// A world of a large hall holding `n` small boxes: slow enough to
    /// validate and export that a signal comes in the middle.
    fn big_world(path: &Path, n: usize) {
        let mut w = String::from(
            "World(name: \"big\", units: m, vision_to_robot: (rotation_deg: 0.0, translation: (0.0, 0.0), heading_zero: plus_x), polyhedra: [\n\
             Prism(class: \"hall\", fixed: true, obstacle: false, outline: [(0.0, 0.0), (0.0, 1000.0), (1000.0, 1000.0), (1000.0, 0.0)], bottom: 0.0, top: 3.0),\n\
             Prism(class: \"box\", fixed: true, obstacle: true, outline: [(0.0, 0.0), (0.2, 0.0), (0.2, 0.2), (0.0, 0.2)], bottom: 0.0, top: 1.0),\n\
             ], instances: [\nInstance(name: \"hall\", class: \"hall\", position: (0.0, 0.0, 0.0)),\n",
        );
        for k in 0..n {
            let (x, y) = (1.0 + (k % 400) as f64 * 2.4, 1.0 + (k / 400) as f64 * 2.4);
            w.push_str(&format!(
                "Instance(name: \"b{k}\", class: \"box\", position: ({x:.1}, {y:.1}, 0.0)),\n"
            ));
        }
        w.push_str("])\n");
        std::fs::write(path, w).unwrap();
    }

    #[test]
    fn long_commands_stop_promptly_and_leave_no_partial_output() {
        let s = Scratch::new();
        let world = s.root.join("big.ron");
        big_world(&world, 40_000);
        let copies: Vec<PathBuf> = (0..40)
            .map(|k| {
                let p = s.root.join(format!("copy{k}.ron"));
                std::fs::copy(&world, &p).unwrap();
                p
            })
            .collect();
        // Sonar segments enough for seconds of work, even on an idle
        // machine (300,000 were done within 1.5 s there).
        let mut csv = String::from("x1,y1,x2,y2\n");
        for k in 0..1_200_000 {
            let x = k as f64 * 0.01;
            csv.push_str(&format!("{x:.2},0.0,{:.2},0.0\n", x + 0.008));
        }
        std::fs::write(s.root.join("walls.csv"), csv).unwrap();
        let out = s.root.join("outputs");
        std::fs::create_dir_all(&out).unwrap();
        let o = |name: &str| out.join(name).display().to_string();
        let cases: Vec<(&str, Vec<String>)> = vec![
            (
                "synth",
                vec![
                    "synth".into(),
                    "runs/hallway-demo-scenario.ron".into(),
                    "-o".into(),
                    o("run.mcap"),
                ],
            ),
            (
                "world export",
                vec![
                    "world".into(),
                    "export".into(),
                    world.display().to_string(),
                    "--format".into(),
                    "gltf".into(),
                    "-o".into(),
                    o("big.glb"),
                ],
            ),
            (
                "world from-sonar",
                vec![
                    "world".into(),
                    "from-sonar".into(),
                    s.path("walls.csv"),
                    "--height".into(),
                    "2.5".into(),
                    "-o".into(),
                    o("sonar.ron"),
                ],
            ),
            (
                "validate of many files",
                std::iter::once("validate".to_string())
                    .chain(copies.iter().map(|p| p.display().to_string()))
                    .collect(),
            ),
        ];
        for (what, args) in cases {
            let mut child = plain()
                .args(&args)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap();
            // Long enough for the handlers to be in place, well short of the work.
            std::thread::sleep(Duration::from_millis(800));
            assert!(
                child.try_wait().unwrap().is_none(),
                "{what} ended before the signal"
            );
            send(&child, libc::SIGINT);
            assert_eq!(exit_within(&mut child, 5), Some(130), "{what}");
            assert!(names(&out).is_empty(), "{what} left {:?}", names(&out));
        }
    }
}

#[cfg(unix)]
fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo with a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

#[cfg(unix)]
#[test]
fn fifos_and_devices_as_logs_or_reports_are_refused_at_once() {
    let s = Scratch::new();
    let fifo = s.root.join("log.mcap");
    mkfifo(&fifo);
    let out = s.root.join("out");
    // Before: blocked forever, leaving a temporary file.
    let mut c = bin();
    c.args([
        "run",
        fifo.to_str().unwrap(),
        "--world",
        "worlds/spanagel-5th.ron",
    ])
    .args([
        "--camera",
        "cameras/yamabico-jvc.ron",
        "-o",
        out.to_str().unwrap(),
    ]);
    check(
        "run FIFO",
        c,
        fails(1, "is a FIFO (named pipe), not a regular file"),
    );
    assert!(!out.exists(), "the run made its output directory");
    let mut c = bin();
    c.args(["run", "/dev/zero", "--world", "worlds/spanagel-5th.ron"])
        .args([
            "--camera",
            "cameras/yamabico-jvc.ron",
            "-o",
            out.to_str().unwrap(),
        ]);
    check(
        "run /dev/zero",
        c,
        fails(1, "is a device, not a regular file"),
    );
    // A manifest naming them: "does not exist" before.
    for (name, target) in [
        ("fifo.ron", fifo.to_str().unwrap()),
        ("dev.ron", "/dev/null"),
        ("dir.ron", "/tmp"),
    ] {
        let text = std::fs::read_to_string(repo("runs/hallway-demo.ron"))
            .unwrap()
            .replace("\"hallway-demo.mcap\"", &format!("{target:?}"))
            .replace("\"../", &format!("\"{}/", repo(".").display()));
        std::fs::write(s.root.join(name), text).unwrap();
        let mut c = bin();
        c.args(["validate", &s.path(name)]);
        check(
            &format!("validate {name}"),
            c,
            fails(1, "not a regular file"),
        );
    }
    // `report merge` of a device or a FIFO: refused, not read to 2 GB.
    for part in ["/dev/zero", fifo.to_str().unwrap()] {
        let mut c = bin();
        c.args(["report", "merge", part, "-o", out.to_str().unwrap()]);
        check(
            &format!("report merge {part}"),
            c,
            fails(1, "not a regular file"),
        );
    }
}

#[test]
fn a_report_with_a_value_past_the_bound_is_refused_without_reading_it_whole() {
    let s = Scratch::new();
    // A shard report whose one frame is a 100 MB string.
    let mut f = std::fs::File::create(s.root.join("report.json")).unwrap();
    use std::io::Write;
    write!(
        f,
        "{{\"tool\": \"modelsight\", \"shard\": {{\"index\": 0, \"count\": 1}}, \"frames\": [\""
    )
    .unwrap();
    let chunk = vec![b'a'; 1 << 20];
    for _ in 0..100 {
        f.write_all(&chunk).unwrap();
    }
    write!(f, "\"]}}").unwrap();
    drop(f);
    let mut c = bin();
    c.args([
        "report",
        "merge",
        &s.path("report.json"),
        "-o",
        &s.path("out"),
    ]);
    check(
        "report merge of a 100 MB value",
        c,
        fails(1, "longer than 67108864 bytes"),
    );
}

#[test]
#[ignore = "needs the Python MCAP writers: scripts/test"]
fn jobs_beyond_the_cores_are_capped_with_a_note() {
    let s = Scratch::new();
    let log = s.root.join("first3.mcap");
    common::hostile_log(&repo("runs/hallway-demo.mcap"), &log, &["first", "3"]);
    let out = common::run_command(
        &log,
        &s.root.join("out"),
        &[
            "--jobs",
            "10000",
            "--no-html",
            "--no-annotated",
            "--no-refine",
        ],
    )
    .output()
    .unwrap();
    check_output(
        "--jobs 10000",
        out,
        fails(0, "note: --jobs 10000 is more than the"),
    );
    let t: serde_json::Value =
        serde_json::from_slice(&std::fs::read(s.root.join("out/timings.json")).unwrap()).unwrap();
    let cores = std::thread::available_parallelism().unwrap().get() as u64;
    assert_eq!(t["threads"].as_u64(), Some(cores));
}

#[test]
fn sonar_json_parses_in_linear_time() {
    // 200,000 segments on one line each: quadratic locating took minutes
    // (1 M were still running after 300 s, CSV 0.55 s). The 60 s limit of
    // every case here is the guard.
    let s = Scratch::new();
    let mut json = String::from("{\"segments\": [\n");
    for k in 0..200_000 {
        let x = k as f64 * 0.01;
        json.push_str(&format!("[{x:.2}, 0.0, {:.2}, 0.0],\n", x + 0.008));
    }
    json.push_str("[0.0, 0.0, 0.0, 5.0]\n]}\n");
    std::fs::write(s.root.join("walls.json"), json).unwrap();
    let mut c = bin();
    c.args([
        "world",
        "from-sonar",
        &s.path("walls.json"),
        "--height",
        "2.5",
    ])
    .args(["-o", &s.path("w.ron")]);
    let out = c.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    // The walls do not close (exit 1), but every segment was read and located.
    assert!(out.status.code().is_some(), "{stderr}");
}

#[test]
fn close_max_closes_an_open_side_within_it_and_says_so_in_the_units_given() {
    let s = Scratch::new();
    // A 6 x 4 m room whose bottom wall has a 2.756 m hole (wider than a door).
    std::fs::write(
        s.root.join("room.csv"),
        "x1,y1,x2,y2\n0,0,1.5,0\n4.256,0,6,0\n6,0,6,4\n6,4,0,4\n0,4,0,0\n",
    )
    .unwrap();
    let from_sonar = |extra: &[&str]| {
        let mut c = bin();
        c.args([
            "world",
            "from-sonar",
            &s.path("room.csv"),
            "--height",
            "2.5",
        ])
        .args(["-o", &s.path("room.ron")])
        .args(extra);
        c
    };
    // Before: "wider than --close-max 10", and the suggested 2.9 failed the same way.
    let mut c = from_sonar(&[]);
    check(
        "no --close-max",
        c,
        fails(1, "its open side is 2.756 m wide: pass --close-max 2.9"),
    );
    for close in ["10", "2.9"] {
        c = from_sonar(&["--close-max", close]);
        check(&format!("--close-max {close}"), c, fails(0, ""));
        let mut v = bin();
        v.args(["validate", &s.path("room.ron")]);
        check("the closed room", v, fails(0, ""));
    }
    c = from_sonar(&["--close-max", "2"]);
    check("--close-max 2", c, fails(1, "wider than --close-max 2:"));
    // In centimetres, the numbers are centimetres.
    std::fs::write(
        s.root.join("room-cm.csv"),
        "x1,y1,x2,y2\n0,0,150,0\n425.6,0,600,0\n600,0,600,400\n600,400,0,400\n0,400,0,0\n",
    )
    .unwrap();
    let mut c = bin();
    c.args([
        "world",
        "from-sonar",
        &s.path("room-cm.csv"),
        "--height",
        "250",
    ])
    .args(["--units", "cm", "-o", &s.path("room-cm.ron")]);
    check(
        "--units cm",
        c,
        fails(
            1,
            "275.600 cm wide: pass --close-max 289.39 (in --units, cm)",
        ),
    );
}

#[test]
fn outputs_that_are_files_or_unwritable_are_named_in_clear_words() {
    let s = Scratch::new();
    std::fs::write(s.root.join("afile"), "x").unwrap();
    // Before: "File exists (os error 17)".
    let mut c = bin();
    c.args(["run", "runs/hallway-demo.ron", "-o", &s.path("afile")]);
    check("run -o FILE", c, fails(2, "-o"));
    let mut c = bin();
    c.args(["run", "runs/hallway-demo.ron", "-o", &s.path("afile")]);
    check("run -o FILE", c, fails(2, "is a file, not a directory"));
    let mut c = bin();
    c.args(["report", "merge", &s.path("x"), "-o", &s.path("afile")]);
    check(
        "report merge -o FILE",
        c,
        fails(2, "is a file, not a directory"),
    );
    // Before: "No such file or directory (os error 2)", naming nothing.
    let mut c = bin();
    c.args([
        "world",
        "export",
        "worlds/spanagel-5th.ron",
        "--format",
        "sdf",
    ])
    .args(["-o", &s.path("missing/dir/x.sdf")]);
    check(
        "world export into a missing directory",
        c,
        fails(1, "cannot write"),
    );
    let mut c = bin();
    c.args([
        "world",
        "export",
        "worlds/spanagel-5th.ron",
        "--format",
        "sdf",
    ])
    .args(["-o", &s.path("missing/dir/x.sdf")]);
    check(
        "world export into a missing directory",
        c,
        fails(1, "missing/dir/x.sdf"),
    );
}

#[test]
fn validate_applies_every_check_run_applies_to_a_manifest() {
    let s = Scratch::new();
    let manifest = |name: &str, replace: &[(&str, &str)]| {
        let mut text = std::fs::read_to_string(repo("runs/hallway-demo.ron"))
            .unwrap()
            .replace(
                "\"hallway-demo.mcap\"",
                &format!("{:?}", repo("runs/hallway-demo.mcap")),
            )
            .replace("\"../", &format!("\"{}/", repo(".").display()));
        for (from, to) in replace {
            assert!(text.contains(from), "{from}");
            text = text.replace(from, to);
        }
        std::fs::write(s.root.join(name), text).unwrap();
        s.path(name)
    };
    // A camera that does not load (run refuses it): validate passed the manifest.
    let cam = s.camera_with(
        "k1.ron",
        "distortion: None",
        "distortion: (k1: 1e10, k2: 0.0)",
    );
    let bad_camera = manifest(
        "bad-camera.ron",
        &[(
            &format!("\"{}/cameras/yamabico-jvc.ron\"", repo(".").display()),
            &format!("{cam:?}"),
        )],
    );
    let mut c = bin();
    c.args(["validate", &bad_camera]);
    check(
        "validate with a bad camera",
        c,
        fails(1, "does not load: the distortion"),
    );
    let mut c = bin();
    c.args(["run", &bad_camera, "-o", &s.path("out")]);
    check("run with a bad camera", c, fails(1, "no lens does that"));
    // An MCAP file with no readable message.
    std::fs::write(s.root.join("junk.mcap"), b"\x89MCAP0\r\n not records").unwrap();
    let junk = manifest(
        "junk.ron",
        &[(
            &format!("{:?}", repo("runs/hallway-demo.mcap")),
            &format!("{:?}", s.root.join("junk.mcap")),
        )],
    );
    let mut c = bin();
    c.args(["validate", &junk]);
    check(
        "validate with an unreadable log",
        c,
        fails(1, "no message can be read"),
    );
    let mut c = bin();
    c.args(["run", &junk, "-o", &s.path("out2")]);
    check(
        "run with an unreadable log",
        c,
        fails(1, "no message could be read"),
    );
}

#[test]
fn the_bundled_world_validates_without_notes_and_each_note_prints_once() {
    let out = bin()
        .args(["validate", "worlds/spanagel-5th.ron"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!stdout.contains("warning"), "{stdout}");
    assert!(String::from_utf8_lossy(&out.stderr).trim().is_empty());
    // Every command on it: no note.
    let out = bin()
        .args(detect_args("runs/synthetic/hall-two-boxes.png"))
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&out.stderr).contains("note:"));
    // A world with a note: one line, for every command that loads it.
    let s = Scratch::new();
    let text = std::fs::read_to_string(repo("worlds/spanagel-5th.ron"))
        .unwrap()
        .replace(
            "Instance(name: \"molding16b\"",
            "Instance(name: \"molding16\"",
        );
    std::fs::write(s.root.join("w.ron"), text).unwrap();
    let mut args = detect_args("runs/synthetic/hall-two-boxes.png");
    args[3] = s.path("w.ron");
    let out = bin().args(&args).output().unwrap();
    let notes = String::from_utf8_lossy(&out.stderr)
        .matches("note:")
        .count();
    assert_eq!(notes, 1, "{}", String::from_utf8_lossy(&out.stderr));
    let manifest = std::fs::read_to_string(repo("runs/hallway-demo.ron"))
        .unwrap()
        .replace(
            "\"hallway-demo.mcap\"",
            &format!("{:?}", repo("runs/hallway-demo.mcap")),
        )
        .replace(
            "\"../worlds/spanagel-5th.ron\"",
            &format!("{:?}", s.root.join("w.ron")),
        )
        .replace("\"../", &format!("\"{}/", repo(".").display()));
    std::fs::write(s.root.join("m.ron"), manifest).unwrap();
    let out = bin()
        .args([
            "run",
            &s.path("m.ron"),
            "-o",
            &s.path("out"),
            "--no-html",
            "--no-annotated",
        ])
        .args(["--no-refine"])
        .output()
        .unwrap();
    let notes = String::from_utf8_lossy(&out.stderr)
        .matches("note:")
        .count();
    assert_eq!(notes, 1, "{}", String::from_utf8_lossy(&out.stderr));
}
