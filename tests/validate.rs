//! `modelsight::validate::validate_path` on one broken file per check.
//!
//! Every file under `tests/data/broken/` is a real file a user can feed to
//! `modelsight validate`. Each marks the place its diagnostic must point at
//! with an inline comment: `/*@*/` right before the primary place, `/*@2*/`,
//! `/*@3*/`, ... before secondary places (or before the primary places of
//! further diagnostics). The expected line and column are computed here from
//! the marker's position in the text, independently of the code under test.

use std::path::{Path, PathBuf};

use modelsight::camera::Camera;
use modelsight::config::{Diagnostic, Severity};
use modelsight::validate::{FileReport, validate_path};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn broken(name: &str) -> PathBuf {
    data(&format!("broken/{name}"))
}

/// 1-based (line, column in characters) of the first character after marker `/*@tag*/`.
fn marker(text: &str, tag: &str) -> (usize, usize) {
    let m = format!("/*@{tag}*/");
    let at = text
        .find(&m)
        .unwrap_or_else(|| panic!("no marker {m} in the test file"))
        + m.len();
    assert!(text[at..].find(&m).is_none(), "marker {m} appears twice");
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().unwrap().chars().count() + 1;
    (line, col)
}

fn load(name: &str) -> (FileReport, String) {
    let path = broken(name);
    let text = std::fs::read_to_string(&path).unwrap();
    let report = validate_path(&path);
    assert_eq!(
        report.file,
        path.display().to_string(),
        "diagnostics name the file as given"
    );
    (report, text)
}

fn show(r: &FileReport) -> String {
    r.diagnostics
        .iter()
        .map(|d| {
            format!(
                "  {}:{} {:?} {} {}",
                d.line, d.column, d.severity, d.code, d.message
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The file's diagnostics are exactly `expected` — (code, severity, marker of the
/// primary place) — in any order. Returns them in the order of `expected`.
fn check(name: &str, expected: &[(&str, Severity, &str)]) -> (Vec<Diagnostic>, String) {
    let (r, text) = load(name);
    assert_eq!(
        r.diagnostics.len(),
        expected.len(),
        "{name}: expected {expected:?}, got\n{}",
        show(&r)
    );
    let mut out = Vec::new();
    for &(code, sev, tag) in expected {
        let (line, col) = marker(&text, tag);
        let d = r
            .diagnostics
            .iter()
            .find(|d| d.code == code && d.line == line && d.column == col)
            .unwrap_or_else(|| {
                panic!(
                    "{name}: no {code} at {line}:{col} (marker @{tag}); got\n{}",
                    show(&r)
                )
            });
        assert_eq!(d.severity, sev, "{name}: {code}");
        assert!(
            d.help.as_deref().is_some_and(|h| !h.is_empty()) || code.starts_with("ron::"),
            "{name}: {code} has no help"
        );
        // The primary label sits where line/column say.
        if let Some(&(l, c, _)) = d.places().first() {
            assert_eq!((l, c), (line, col), "{name}: {code} primary label");
        }
        out.push(d.clone());
    }
    let errors = expected.iter().filter(|e| e.1 == Severity::Error).count();
    assert_eq!(r.errors(), errors, "{name}");
    assert_eq!(
        r.summary.is_some(),
        errors == 0,
        "{name}: a summary line only for files without errors"
    );
    (out, text)
}

/// `d` also underlines the place marked `tag`.
fn has_place(d: &Diagnostic, text: &str, tag: &str) {
    let want = marker(text, tag);
    assert!(
        d.places().iter().skip(1).any(|&(l, c, _)| (l, c) == want),
        "{} should also point at {want:?} (marker @{tag}); places {:?}",
        d.code,
        d.places()
    );
}

fn help(d: &Diagnostic) -> &str {
    d.help.as_deref().unwrap_or("")
}

use Severity::{Error, Warning};

// ---------------------------------------------------------------- syntax ---

#[test]
fn ron_syntax_error_at_its_true_position() {
    let (d, _) = check("world-syntax.ron", &[("ron::syntax", Error, "")]);
    assert!(d[0].line > 1);
}

#[test]
fn ron_type_error_at_its_true_position() {
    let (d, _) = check("world-type.ron", &[("ron::type", Error, "")]);
    assert!(d[0].line > 1);
    check("thresholds-type.ron", &[("ron::type", Error, "")]);
}

#[test]
fn unknown_field_has_a_did_you_mean_hint() {
    let (d, _) = check(
        "world-unknown-field.ron",
        &[("ron::unknown_field", Error, "")],
    );
    assert!(d[0].message.contains("polygns"), "{}", d[0].message);
    assert_eq!(help(&d[0]), "did you mean `polygons`?");
}

// -------------------------------------------------------------- polygons ---

#[test]
fn polygon_with_fewer_than_three_vertices() {
    let (d, _) = check(
        "polygon-too-few-vertices.ron",
        &[("world::too_few_vertices", Error, "")],
    );
    assert!(d[0].message.contains("2 vertices"), "{}", d[0].message);
}

#[test]
fn repeated_consecutive_vertices() {
    let (d, text) = check(
        "polygon-repeated-vertex.ron",
        &[("world::repeated_vertex", Error, "")],
    );
    has_place(&d[0], &text, "2");
}

#[test]
fn zero_area_polygon() {
    check("polygon-zero-area.ron", &[("world::zero_area", Error, "")]);
}

#[test]
fn self_intersecting_polygon() {
    let (d, text) = check(
        "polygon-self-intersection.ron",
        &[("world::self_intersection", Error, "")],
    );
    has_place(&d[0], &text, "2");
    assert!(
        d[0].message.contains("edge 0-1") && d[0].message.contains("edge 2-3"),
        "{}",
        d[0].message
    );
}

#[test]
fn enclosure_listed_counter_clockwise() {
    let (d, _) = check("winding-enclosure.ron", &[("world::winding", Error, "")]);
    assert!(
        d[0].message.contains("counter-clockwise, but"),
        "{}",
        d[0].message
    );
}

#[test]
fn obstacle_listed_clockwise() {
    let (d, _) = check("winding-obstacle.ron", &[("world::winding", Error, "")]);
    assert!(
        d[0].message.contains("is clockwise, but"),
        "{}",
        d[0].message
    );
}

// --------------------------------------------------------- vertical edges ---

#[test]
fn vertical_edge_to_a_missing_polygon() {
    let (d, _) = check(
        "edge-missing-polygon.ron",
        &[("world::unknown_polygon", Error, "")],
    );
    assert!(d[0].message.contains("P3"));
}

#[test]
fn vertical_edge_to_a_missing_vertex_by_name() {
    let (d, _) = check(
        "edge-missing-vertex-name.ron",
        &[("world::unknown_vertex", Error, "")],
    );
    assert_eq!(help(&d[0]), "did you mean `B4`?");
}

#[test]
fn vertical_edge_to_a_missing_vertex_by_index() {
    let (d, _) = check(
        "edge-missing-vertex-index.ron",
        &[("world::unknown_vertex", Error, "")],
    );
    assert!(d[0].message.contains("index 4"), "{}", d[0].message);
}

#[test]
fn slanted_vertical_edge() {
    let (d, text) = check("edge-slanted.ron", &[("world::slanted_edge", Error, "")]);
    has_place(&d[0], &text, "2"); // lower vertex
    has_place(&d[0], &text, "3"); // upper vertex
    assert!(d[0].message.contains("0.500"), "{}", d[0].message);
}

#[test]
fn downward_vertical_edge() {
    check(
        "edge-downward.ron",
        &[("world::edge_not_upward", Error, "")],
    );
}

#[test]
fn second_vertical_edge_on_one_lower_vertex_reports_both() {
    let (d, text) = check(
        "edge-duplicate.ron",
        &[("world::duplicate_edge", Error, "")],
    );
    has_place(&d[0], &text, "2");
}

// --------------------------------------------------------------- ceilings ---

#[test]
fn ceiling_association_to_a_missing_polygon() {
    let (d, _) = check(
        "ceiling-missing-polygon.ron",
        &[("world::ceiling_unknown_polygon", Error, "")],
    );
    assert!(help(&d[0]).starts_with("did you mean"), "{}", help(&d[0]));
}

#[test]
fn ceiling_not_above_its_floor() {
    let (d, text) = check(
        "ceiling-not-above.ron",
        &[("world::ceiling_not_above", Error, "")],
    );
    has_place(&d[0], &text, "2");
}

#[test]
fn duplicate_ceiling_association() {
    let (d, text) = check(
        "ceiling-duplicate.ron",
        &[("world::duplicate_ceiling", Error, "")],
    );
    has_place(&d[0], &text, "2");
}

// -------------------------------------------------------------- instances ---

#[test]
fn instance_of_an_unknown_class() {
    // The class it meant is then unused: a warning too.
    let (d, _) = check(
        "instance-unknown-class.ron",
        &[
            ("world::unknown_class", Error, ""),
            ("world::unused_class", Warning, "2"),
        ],
    );
    assert_eq!(help(&d[0]), "did you mean `box`?");
}

#[test]
fn duplicate_instance_name() {
    let (d, text) = check(
        "instance-duplicate-name.ron",
        &[("world::duplicate_instance", Error, "")],
    );
    has_place(&d[0], &text, "2");
}

#[test]
fn non_finite_numbers_anywhere() {
    check(
        "non-finite.ron",
        &[
            ("world::non_finite", Error, ""),
            ("world::non_finite", Error, "2"),
            ("world::non_finite", Error, "3"),
        ],
    );
    check(
        "camera-non-finite.ron",
        &[("camera::non_finite", Error, "")],
    );
}

// ----------------------------------------------------------------- camera ---

#[test]
fn camera_non_positive_focal_length() {
    check(
        "camera-focal-length.ron",
        &[
            ("camera::focal_length", Error, ""),
            ("camera::focal_length", Error, "2"),
        ],
    );
}

#[test]
fn camera_zero_image_size() {
    check(
        "camera-image-size.ron",
        &[("camera::image_size", Error, "")],
    );
}

#[test]
fn camera_principal_point_outside_the_image() {
    check(
        "camera-principal-point.ron",
        &[("camera::principal_point", Error, "")],
    );
}

#[test]
fn camera_tilt_beyond_45_degrees() {
    check("camera-tilt.ron", &[("camera::tilt", Error, "")]);
}

#[test]
fn camera_near_clip_not_below_far_clip() {
    let (d, text) = check("camera-clip.ron", &[("camera::clip", Error, "")]);
    has_place(&d[0], &text, "2");
}

#[test]
fn camera_urdf_that_does_not_parse() {
    let (d, _) = check(
        "camera-urdf-unparseable.ron",
        &[("camera::urdf", Error, "")],
    );
    assert!(
        d[0].message.contains("not-urdf.urdf"),
        "names the URDF: {}",
        d[0].message
    );
}

#[test]
fn camera_urdf_lacking_the_named_link() {
    let (d, _) = check(
        "camera-urdf-missing-link.ron",
        &[("camera::urdf_link", Error, "")],
    );
    assert!(d[0].message.contains("camra_link"));
    assert_eq!(help(&d[0]), "did you mean `camera_link`?");
}

#[test]
fn camera_tilt_from_a_urdf_beyond_45_degrees() {
    // steep.urdf pitches 0.05 + 0.80 rad = 48.7 deg down.
    let (d, _) = check("camera-urdf-tilt.ron", &[("camera::tilt", Error, "")]);
    assert!(d[0].message.contains("48.70"), "{}", d[0].message);
}

#[test]
fn camera_urdf_joint_with_a_nan_origin() {
    // nan-roll.urdf: rpy="nan 0.03 0" parses as numbers, and is refused.
    let (d, _) = check("camera-urdf-nan.ron", &[("camera::non_finite", Error, "")]);
    assert!(
        d[0].message.contains("joint `camera_joint`"),
        "{}",
        d[0].message
    );
}

#[test]
fn camera_mounting_read_from_a_two_joint_urdf_chain() {
    // robot.urdf: base_link -(xyz 0.10 0 0.50, pitch 0.05)-> mast -(xyz 0.04 0.02 0.35, pitch 0.02)-> camera_link.
    // A pitch p about y maps (x, y, z) to (x cos p + z sin p, y, -x sin p + z cos p);
    // positive pitch looks down (REP 103).
    let (cam, diags) = Camera::load(&data("valid/camera-urdf.ron")).unwrap();
    assert!(diags.is_empty(), "{diags:?}");
    let p1: f64 = 0.05;
    let (x2, y2, z2) = (0.04, 0.02, 0.35);
    let forward = 0.10 + x2 * p1.cos() + z2 * p1.sin();
    let height = 0.50 - x2 * p1.sin() + z2 * p1.cos();
    assert!(
        (cam.height_m - height).abs() < 1e-12,
        "height {} vs {height}",
        cam.height_m
    );
    assert!(
        (cam.forward_m - forward).abs() < 1e-12,
        "forward {} vs {forward}",
        cam.forward_m
    );
    assert!(
        (cam.lateral_m - y2).abs() < 1e-12,
        "lateral {}",
        cam.lateral_m
    );
    assert!(
        (cam.tilt_down - 0.07).abs() < 1e-12,
        "tilt {} rad",
        cam.tilt_down
    );
    // The URDF is in metres whatever the camera file's units; the clip is in the file's (m).
    assert_eq!((cam.near_m, cam.far_m), (0.03, 127.0));
}

#[test]
fn camera_roll_and_yaw_beyond_45_degrees() {
    check(
        "camera-roll-yaw.ron",
        &[("camera::roll", Error, ""), ("camera::yaw", Error, "2")],
    );
}

#[test]
fn camera_roll_past_the_vertical_tolerance_warns() {
    check("warn-camera-roll.ron", &[("camera::roll", Warning, "")]);
}

#[test]
fn camera_roll_and_yaw_written_in_the_mounting() {
    let (cam, diags) = Camera::load(&data("valid/camera-rolled.ron")).unwrap();
    assert!(diags.is_empty(), "{diags:?}");
    assert!((cam.roll - 2f64.to_radians()).abs() < 1e-15);
    assert!((cam.yaw + 3f64.to_radians()).abs() < 1e-15);
    assert!((cam.tilt_down - 1.83f64.to_radians()).abs() < 1e-15);
    let d = cam.distortion.unwrap();
    assert_eq!((d.k1, d.k2, d.p1, d.p2, d.k3), (-0.25, 0.08, 0.0, 0.0, 0.0));
}

/// Rz(yaw) Ry(pitch) Rx(roll), written out: a URDF joint's rotation.
fn rpy(r: f64, p: f64, y: f64) -> nalgebra::Matrix3<f64> {
    let (sr, cr) = r.sin_cos();
    let (sp, cp) = p.sin_cos();
    let (sy, cy) = y.sin_cos();
    nalgebra::Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0)
        * nalgebra::Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp)
        * nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr)
}

#[test]
fn camera_roll_pitch_and_yaw_read_from_a_urdf() {
    // robot-rpy.urdf: camera_link at rpy (0.02, 0.05, -0.04) from base_link.
    let (cam, diags) = Camera::load(&data("valid/camera-urdf-rpy.ron")).unwrap();
    assert!(diags.is_empty(), "{diags:?}");
    for (got, want, what) in [
        (cam.roll, 0.02, "roll"),
        (cam.tilt_down, 0.05, "tilt"),
        (cam.yaw, -0.04, "yaw"),
    ] {
        assert!((got - want).abs() < 1e-12, "{what} {got} vs {want}");
    }
    // mast_camera: two joints, yaw 0.10 then roll 0.03 and pitch 0.04. The
    // composed rotation, seen from the optical frame (x right, y down, z
    // forward), is what robot_to_optical must give.
    let text = std::fs::read_to_string(data("valid/camera-urdf-rpy.ron"))
        .unwrap()
        .replace("\"camera_link\"", "\"mast_camera\"");
    let file: modelsight::camera::CameraFile =
        modelsight::config::ron_options().from_str(&text).unwrap();
    let (cam, issues) = modelsight::camera::build(&file, &data("valid"));
    assert!(issues.is_empty(), "{issues:?}");
    let cam = cam.unwrap();
    let body = rpy(0.0, 0.0, 0.10) * rpy(0.03, 0.04, 0.0);
    let base = nalgebra::Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0);
    let want = base * body.transpose();
    let got = cam.robot_to_optical();
    assert!((got - want).abs().max() < 1e-12, "{got} vs {want}");
    // The mast's yaw turns the second joint's offset: (0.05 cos 0.1, 0.05 sin 0.1).
    assert!((cam.forward_m - 0.05 * 0.1f64.cos()).abs() < 1e-12);
    assert!((cam.lateral_m - 0.05 * 0.1f64.sin()).abs() < 1e-12);
    assert!((cam.height_m - 0.80).abs() < 1e-12);
}

// ------------------------------------------------------------- thresholds ---

#[test]
fn thresholds_out_of_range() {
    check(
        "thresholds-out-of-range.ron",
        &[
            ("thresholds::out_of_range", Error, ""),
            ("thresholds::out_of_range", Error, "2"),
            ("thresholds::out_of_range", Error, "3"),
        ],
    );
}

// --------------------------------------------------------------- warnings ---

#[test]
fn warning_unused_polyhedron_class() {
    let (d, _) = check(
        "warn-unused-class.ron",
        &[("world::unused_class", Warning, "")],
    );
    assert!(d[0].message.contains("spare"));
}

#[test]
fn warning_stacked_instances() {
    let (d, text) = check(
        "warn-stacked-instances.ron",
        &[("world::stacked_instances", Warning, "")],
    );
    has_place(&d[0], &text, "2");
}

#[test]
fn warning_reused_instance_name() {
    let (d, text) = check(
        "warn-reused-name.ron",
        &[("world::instance_name_reused", Warning, "")],
    );
    has_place(&d[0], &text, "2");
}

// ------------------------------------------------------------ whole files ---

#[test]
fn several_problems_in_one_file_are_all_reported() {
    check(
        "several-problems.ron",
        &[
            ("world::too_few_vertices", Error, "1"),
            ("world::winding", Error, "2"),
            ("world::duplicate_edge", Error, "3"),
            ("world::unknown_class", Error, "4"),
            ("world::non_finite", Error, "5"),
        ],
    );
}

#[test]
fn errors_come_before_warnings_in_file_order() {
    let (r, _) = load("instance-unknown-class.ron");
    let keys: Vec<_> = r
        .diagnostics
        .iter()
        .map(|d| (d.severity, d.line, d.column))
        .collect();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(keys, sorted);
}

#[test]
fn unknown_file_kind_points_at_the_first_word() {
    let (d, _) = check("unknown-kind.ron", &[("validate::unknown_kind", Error, "")]);
    assert!(d[0].line > 1, "past the leading comments");
    let (r, _) = load("unknown-kind.ron");
    assert!(r.kind.is_none());
}

#[test]
fn non_utf8_file() {
    let r = validate_path(&broken("not-utf8.ron"));
    assert_eq!(r.diagnostics.len(), 1);
    let d = &r.diagnostics[0];
    assert_eq!((d.code, d.severity), ("io::not_utf8", Error));
    assert!(d.message.contains("not-utf8.ron"), "{}", d.message);
    assert_eq!(
        (d.line, d.column),
        (0, 0),
        "no position in a file that has no text"
    );
}

#[test]
fn missing_file() {
    let path = broken("no-such-file.ron");
    assert!(!path.exists());
    let r = validate_path(&path);
    assert_eq!(r.diagnostics.len(), 1);
    let d = &r.diagnostics[0];
    assert_eq!((d.code, d.severity), ("io::read", Error));
    assert!(d.message.contains("no-such-file.ron"), "{}", d.message);
    assert!(r.summary.is_none());
}

#[test]
fn valid_fixtures_have_no_diagnostics() {
    for f in [
        "valid/world.ron",
        "valid/camera-urdf.ron",
        "valid/camera-urdf-rpy.ron",
        "valid/camera-rolled.ron",
    ] {
        let r = validate_path(&data(f));
        assert!(r.diagnostics.is_empty(), "{f}:\n{}", show(&r));
        assert!(r.summary.is_some(), "{f}");
    }
}

#[test]
fn every_broken_file_is_caught() {
    // A new broken file must fail validation (or, for warn-*, warn).
    for e in std::fs::read_dir(data("broken")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "ron") {
            continue;
        }
        let r = validate_path(&p);
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("warn-") {
            assert!(r.errors() == 0 && r.warnings() > 0, "{name}:\n{}", show(&r));
        } else {
            assert!(r.errors() > 0, "{name} validates");
        }
    }
}
