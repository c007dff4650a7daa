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
