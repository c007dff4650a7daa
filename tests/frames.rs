//! Frames (thesis IV.A.3): round trips, the configuration algebra against
//! homogeneous matrices, the Spanagel transform against the thesis's formula,
//! and the `frames` CLI.

mod common;

use std::f64::consts::PI;
use std::path::Path;
use std::sync::OnceLock;

use assert_cmd::Command;
use modelsight::frames::{FrameTransform, FramedPose, HeadingZero, Pose2, VisionFrame};
use modelsight::units::Units;
use modelsight::world::World;
use proptest::prelude::*;
use serde_json::Value;

const INCH: f64 = 0.0254;
/// The thesis's hallway width w (IV.A.3), inches.
const W_IN: f64 = 98.0;
const SPANAGEL: &str = "worlds/spanagel-5th.ron";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The frame the bundled Spanagel world declares (loaded once).
fn spanagel() -> VisionFrame {
    static F: OnceLock<VisionFrame> = OnceLock::new();
    *F.get_or_init(|| World::load(&root().join(SPANAGEL)).unwrap().0.frame)
}

/// `a - b` wrapped to (-180, 180] degrees.
fn angle_diff_deg(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}

fn close_pose(a: Pose2, b: Pose2, tol: f64) -> bool {
    (a.x - b.x).abs() <= tol
        && (a.y - b.y).abs() <= tol
        && angle_diff_deg(a.theta.to_degrees(), b.theta.to_degrees()).abs() <= 1e-9
}

/// The homogeneous matrix of a configuration: rotation by theta, then translation.
fn matrix(q: Pose2) -> [[f64; 3]; 3] {
    let (s, c) = q.theta.sin_cos();
    [[c, -s, q.x], [s, c, q.y], [0.0, 0.0, 1.0]]
}

fn mul(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

fn pose_of(m: [[f64; 3]; 3]) -> Pose2 {
    Pose2::new(m[0][2], m[1][2], m[1][0].atan2(m[0][0]))
}

fn pose() -> impl Strategy<Value = Pose2> {
    (-1.0e4..1.0e4f64, -1.0e4..1.0e4f64, -720.0..720.0f64)
        .prop_map(|(x, y, t)| Pose2::from_deg(x, y, t))
}

fn units() -> impl Strategy<Value = Units> {
    prop_oneof![Just(Units::Inch), Just(Units::Cm), Just(Units::M)]
}

fn transform() -> impl Strategy<Value = FrameTransform> {
    (
        -360.0..360.0f64,
        -1.0e4..1.0e4f64,
        -1.0e4..1.0e4f64,
        prop_oneof![Just(HeadingZero::PlusX), Just(HeadingZero::PlusY)],
    )
        .prop_map(|(r, tx, ty, h)| FrameTransform {
            rotation_deg: r,
            translation: (tx, ty),
            heading_zero: h,
        })
}

fn vision_pose() -> impl Strategy<Value = FramedPose> {
    (-3.0e3..3.0e3f64, -3.0e3..3.0e3f64, -180.0..180.0f64)
        .prop_map(|(x, y, t)| FramedPose::vision(x, y, t))
}

#[test]
fn spanagel_world_declares_the_thesis_transform() {
    let f = spanagel();
    assert_eq!(f.units, Units::Inch);
    // (x1, y1, theta1) -> (y1, w - x1, theta1): a -90 deg turn, then (0, w).
    let t = f.transform;
    assert_eq!(
        (t.rotation_deg, t.translation, t.heading_zero),
        (-90.0, (0.0, W_IN), HeadingZero::PlusY)
    );
}

proptest! {
    // Microseconds a case.
    #![proptest_config(common::proptest_config(1024))]
    #[test]
    fn spanagel_vision_to_robot_is_the_thesis_formula(v in vision_pose()) {
        // Thesis IV.A.3: (x1, y1, theta1) -> (y1, w - x1, theta1), w = 98 in, then metres.
        // Vision headings are measured from +y, robot headings from +x: the
        // same number, because the -90 deg turn maps +y onto +x.
        let r = spanagel().vision_to_robot(v);
        prop_assert!((r.x - v.y * INCH).abs() < 1e-9);
        prop_assert!((r.y - (W_IN - v.x) * INCH).abs() < 1e-9);
        prop_assert!(angle_diff_deg(r.theta.to_degrees(), v.theta_deg).abs() < 1e-9);
    }

    #[test]
    fn spanagel_round_trip(v in vision_pose()) {
        let f = spanagel();
        let back = f.robot_to_vision(f.vision_to_robot(v));
        prop_assert!((back.x - v.x).abs() < 1e-9 && (back.y - v.y).abs() < 1e-9, "{back:?} vs {v:?}");
        prop_assert!(angle_diff_deg(back.theta_deg, v.theta_deg).abs() < 1e-9);
    }

    #[test]
    fn declared_transform_round_trip(t in transform(), u in units(), v in vision_pose()) {
        let f = VisionFrame { transform: t, units: u };
        let back = f.robot_to_vision(f.vision_to_robot(v));
        prop_assert!((back.x - v.x).abs() < 1e-7 && (back.y - v.y).abs() < 1e-7, "{back:?} vs {v:?}");
        prop_assert!(angle_diff_deg(back.theta_deg, v.theta_deg).abs() < 1e-9);
        // and robot -> vision -> robot
        let r = Pose2::from_deg(v.x * 0.01, v.y * 0.01, v.theta_deg);
        let again = f.vision_to_robot(f.robot_to_vision(r));
        prop_assert!(close_pose(again, r, 1e-9), "{again:?} vs {r:?}");
    }

    #[test]
    fn declared_transform_maps_the_origin_and_axes_as_declared(t in transform(), u in units()) {
        // The vision origin lands on the declared translation (scaled to metres), and
        // a heading of 0 points along the heading-zero axis, turned by the rotation.
        let f = VisionFrame { transform: t, units: u };
        let o = f.vision_to_robot(FramedPose::vision(0.0, 0.0, 0.0));
        prop_assert!((o.x - t.translation.0 * u.metres()).abs() < 1e-9);
        prop_assert!((o.y - t.translation.1 * u.metres()).abs() < 1e-9);
        let axis = match t.heading_zero { HeadingZero::PlusX => 0.0, HeadingZero::PlusY => 90.0 };
        prop_assert!(angle_diff_deg(o.theta.to_degrees(), axis + t.rotation_deg).abs() < 1e-9);
        // One unit along vision +x lands one unit (in metres) away, along the rotated x axis.
        let p = f.vision_to_robot(FramedPose::vision(1.0, 0.0, 0.0));
        let r = t.rotation_deg.to_radians();
        prop_assert!((p.x - o.x - r.cos() * u.metres()).abs() < 1e-9);
        prop_assert!((p.y - o.y - r.sin() * u.metres()).abs() < 1e-9);
    }

    #[test]
    fn compose_with_inverse_is_identity_both_orders(q in pose()) {
        let tol = 1e-9 * (1.0 + q.x.abs() + q.y.abs());
        prop_assert!(close_pose(q.compose(&q.inverse()), Pose2::IDENTITY, tol));
        prop_assert!(close_pose(q.inverse().compose(&q), Pose2::IDENTITY, tol));
    }

    #[test]
    fn compose_is_matrix_product(a in pose(), b in pose()) {
        let want = pose_of(mul(matrix(a), matrix(b)));
        let tol = 1e-9 * (1.0 + a.x.abs() + a.y.abs() + b.x.abs() + b.y.abs());
        prop_assert!(close_pose(a.compose(&b), want, tol), "{:?} vs {want:?}", a.compose(&b));
    }

    #[test]
    fn compose_is_associative(a in pose(), b in pose(), c in pose()) {
        let l = a.compose(&b).compose(&c);
        let r = a.compose(&b.compose(&c));
        let tol = 1e-8 * (1.0 + a.x.abs() + a.y.abs() + b.x.abs() + b.y.abs() + c.x.abs() + c.y.abs());
        prop_assert!(close_pose(l, r, tol), "{l:?} vs {r:?}");
    }

    #[test]
    fn headings_are_normalised(q in pose()) {
        let t = q.compose(&Pose2::IDENTITY).theta;
        prop_assert!(t > -PI - 1e-12 && t <= PI + 1e-12);
    }
}

// ------------------------------------------------------------------ CLI ---

fn run(args: &[&str], stdin: Option<&str>) -> (i32, String, String) {
    let mut c = Command::cargo_bin("modelsight").unwrap();
    c.current_dir(root()).env("NO_COLOR", "1").args(args);
    if let Some(s) = stdin {
        c.write_stdin(s);
    }
    let o = c.output().unwrap();
    (
        o.status.code().unwrap(),
        String::from_utf8(o.stdout).unwrap(),
        String::from_utf8(o.stderr).unwrap(),
    )
}

fn json_pose(line: &str) -> (f64, f64, f64, String) {
    let v: Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"));
    let obj = v.as_object().unwrap();
    let mut keys: Vec<&String> = obj.keys().collect();
    keys.sort();
    assert_eq!(keys, ["theta_deg", "units", "x", "y"], "{line}");
    (
        v["x"].as_f64().unwrap(),
        v["y"].as_f64().unwrap(),
        v["theta_deg"].as_f64().unwrap(),
        v["units"].as_str().unwrap().to_string(),
    )
}

fn assert_near(got: (f64, f64, f64), want: (f64, f64, f64)) {
    assert!(
        (got.0 - want.0).abs() < 1e-6
            && (got.1 - want.1).abs() < 1e-6
            && angle_diff_deg(got.2, want.2).abs() < 1e-6,
        "{got:?} vs {want:?}"
    );
}

#[test]
fn cli_vision_to_robot_json_in_metres_and_cm() {
    // Hallway centre line x = 49 in, 1000 in down the hall, heading 10 deg.
    let want = (1000.0 * INCH, (W_IN - 49.0) * INCH, 10.0);
    let (code, out, err) = run(
        &[
            "frames",
            "vision-to-robot",
            "--world",
            SPANAGEL,
            "--json",
            "49,1000,10",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let (x, y, t, u) = json_pose(out.trim());
    assert_near((x, y, t), want);
    assert_eq!(u, "m");

    let (code, out, _) = run(
        &[
            "frames",
            "vision-to-robot",
            "--world",
            SPANAGEL,
            "--json",
            "--units",
            "cm",
            "49,1000,10",
        ],
        None,
    );
    assert_eq!(code, 0);
    let (x, y, t, u) = json_pose(out.trim());
    assert_near((x, y, t), (want.0 * 100.0, want.1 * 100.0, want.2));
    assert_eq!(u, "cm");
}

#[test]
fn cli_robot_to_vision_inverts_the_thesis_formula() {
    // Robot (X, Y) = (y1, w - x1) in inches, so x1 = w - Y, y1 = X.
    let (code, out, err) = run(
        &[
            "frames",
            "robot-to-vision",
            "--world",
            SPANAGEL,
            "--json",
            "--units",
            "cm",
            "254,127,-30",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let (x, y, t, u) = json_pose(out.trim());
    assert_near((x, y, t), (W_IN - 127.0 / 2.54, 254.0 / 2.54, -30.0));
    assert_eq!(u, "inch", "vision poses are in the world's units");
}

#[test]
fn cli_compose_and_inverse() {
    // q0 = (1, 2, 90 deg): q1 = (1, 0, 0) one unit ahead of q0 is (1, 3) facing +y.
    let (code, out, _) = run(&["frames", "compose", "--json", "1,2,90", "1,0,0"], None);
    assert_eq!(code, 0);
    let (x, y, t, _) = json_pose(out.trim());
    assert_near((x, y, t), (1.0, 3.0, 90.0));
    // inverse of (1, 2, 90): R(-90) (-1, -2) = (-2, 1), heading -90.
    let (code, out, _) = run(&["frames", "inverse", "--json", "1,2,90"], None);
    assert_eq!(code, 0);
    let (x, y, t, _) = json_pose(out.trim());
    assert_near((x, y, t), (-2.0, 1.0, -90.0));
    // negative numbers are poses, not options
    let (code, out, err) = run(&["frames", "inverse", "-2,1,-90"], None);
    assert_eq!(code, 0, "{err}");
    let v: Vec<f64> = out.trim().split(',').map(|s| s.parse().unwrap()).collect();
    assert_near((v[0], v[1], v[2]), (1.0, 2.0, 90.0));
}

#[test]
fn cli_stdin_csv_with_header_and_a_bad_line() {
    let input = "x,y,theta_deg\n49,1000,10\n1,2\n0,0,0\n";
    let bad_line = input.lines().position(|l| l == "1,2").unwrap() + 1;
    let (code, out, err) = run(
        &["frames", "vision-to-robot", "--world", SPANAGEL, "--json"],
        Some(input),
    );
    assert_eq!(code, 1, "a bad line makes the run fail");
    assert!(
        err.contains(&format!("line {bad_line}")),
        "the bad line is named: {err}"
    );
    assert_eq!(
        err.lines().filter(|l| l.contains("error")).count(),
        1,
        "{err}"
    );
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2, "the good lines are still printed: {out}");
    let (x, y, t, _) = json_pose(lines[0]);
    assert_near((x, y, t), (1000.0 * INCH, 49.0 * INCH, 10.0));
    let (x, y, t, _) = json_pose(lines[1]);
    assert_near((x, y, t), (0.0, W_IN * INCH, 0.0));
}

#[test]
fn cli_stdin_compose_takes_six_numbers_a_line() {
    let (code, out, err) = run(
        &["frames", "compose"],
        Some("x0,y0,t0,x1,y1,t1\n1,2,90,1,0,0\n0,0,0,5,6,7\n"),
    );
    assert_eq!(code, 0, "{err}");
    let rows: Vec<Vec<f64>> = out
        .lines()
        .map(|l| l.split(',').map(|s| s.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2);
    assert_near((rows[0][0], rows[0][1], rows[0][2]), (1.0, 3.0, 90.0));
    assert_near((rows[1][0], rows[1][1], rows[1][2]), (5.0, 6.0, 7.0));
}

#[test]
fn cli_frames_usage_errors_exit_2() {
    for args in [
        &["frames", "vision-to-robot", "49,1000,10"][..], // no --world
        &["frames", "compose", "--units", "furlong", "1,2,3", "4,5,6"],
        &[
            "frames",
            "vision-to-robot",
            "--world",
            SPANAGEL,
            "49,1000,10",
            "--json",
        ], // option after poses
    ] {
        let (code, _, err) = run(args, None);
        assert_eq!(code, 2, "{args:?}: {err}");
    }
}

#[test]
fn results_that_overflow_are_errors_not_inf() {
    // Numbers that would overflow are refused as they are read (every
    // coordinate within 10,000 km, issue 25), so no result is infinite.
    assert_cmd::Command::cargo_bin("modelsight")
        .unwrap()
        .args(["frames", "compose", "1e308,1e308,0", "1e308,0,0"])
        .assert()
        .code(1)
        .stdout(predicates::prelude::PredicateBooleanExt::not(
            predicates::str::contains("inf"),
        ))
        .stderr(predicates::str::contains(
            "x = 1e308 is beyond +-10000000: a typo or a unit mistake",
        ));
}
