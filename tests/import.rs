//! Legacy C import (`modelsight::world::legacy::import_c`, `world import-c`).

use std::path::Path;

use assert_cmd::Command;
use modelsight::config::{Document, Severity, ron_options};
use modelsight::world::World;
use modelsight::world::legacy::{ImportOptions, import_c};
use modelsight::world::schema::WorldFile;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap()
}

const LEGACY: &str = "worlds/legacy/spanagel-5th.h";
const RON: &str = "worlds/spanagel-5th.ron";

#[test]
fn spanagel_import_reproduces_the_bundled_world_byte_for_byte() {
    let imp = import_c(&read(LEGACY), &ImportOptions::default());
    let errors: Vec<_> = imp
        .issues
        .iter()
        .filter(|i| i.severity == Severity::Error)
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
    let bundled = read(RON);
    if imp.ron != bundled {
        let first = imp
            .ron
            .lines()
            .zip(bundled.lines())
            .position(|(a, b)| a != b);
        panic!(
            "import differs from {RON} (first differing line {:?} of {} vs {})",
            first.map(|i| i + 1),
            imp.ron.lines().count(),
            bundled.lines().count()
        );
    }
    // ... and the two parse to the same world.
    let a: WorldFile = ron_options().from_str(&imp.ron).unwrap();
    let b: WorldFile = ron_options().from_str(&bundled).unwrap();
    assert_eq!(a, b);
}

#[test]
fn spanagel_import_validates_without_errors() {
    let imp = import_c(&read(LEGACY), &ImportOptions::default());
    let doc = Document::from_text("imported.ron", imp.ron);
    let (world, warnings) = World::from_document(&doc).expect("the import validates");
    assert!(warnings.iter().all(|d| d.severity == Severity::Warning));
    // The directive comment gives the thesis's frame: -90 deg, then (0, 98) in, headings from +y.
    let f = world.frame.transform;
    assert_eq!((f.rotation_deg, f.translation), (-90.0, (0.0, 98.0)));
}

/// The numbers of the first legacy `add_instance("NAME", ...)` call.
fn legacy_instance(src: &str, name: &str) -> (String, [f64; 6]) {
    let call = format!("add_instance(\"{name}\",");
    let line = src
        .lines()
        .find(|l| l.trim_start().starts_with(&call))
        .unwrap();
    let inner = &line[line.find('(').unwrap() + 1..line.find(')').unwrap()];
    let a: Vec<&str> = inner.split(',').map(str::trim).collect();
    let n: Vec<f64> = a[3..9].iter().map(|s| s.parse().unwrap()).collect();
    (a[2].to_string(), [n[0], n[1], n[2], n[3], n[4], n[5]])
}

/// `(x, y)` of every `VAR = add_vertex(PG, x, y)` of polygon `pg`.
fn legacy_vertices(src: &str, pg: &str) -> Vec<(f64, f64)> {
    let call = format!("add_vertex({pg},");
    src.lines()
        .filter(|l| l.contains(&call))
        .map(|l| {
            let inner = &l[l.find(&call).unwrap() + call.len()..l.find(')').unwrap()];
            let v: Vec<f64> = inner
                .split(',')
                .map(|s| s.trim().parse().unwrap())
                .collect();
            (v[0], v[1])
        })
        .collect()
}

#[test]
fn rotated_legacy_door_lands_where_the_legacy_formula_puts_it() {
    let src = read(LEGACY);
    let (ph, [x, y, z, px, py, rot]) = legacy_instance(&src, "door?");
    assert_eq!(ph, "H2");
    assert_eq!(rot, 90.0, "the door? instance is the one turned 90 deg");
    let floor = legacy_vertices(&src, "H2P1");
    assert_eq!(floor.len(), 4);

    let imp = import_c(&src, &ImportOptions::default());
    let file: WorldFile = ron_options().from_str(&imp.ron).unwrap();
    let world = World::build(&file);
    let inst = world.instances.iter().find(|i| i.name == "door?").unwrap();
    let m = 0.0254;
    let r = rot.to_radians();
    for (lx, ly) in floor {
        // Legacy: LOCAL = V - PIVOT; ROT_X = cos r LX + sin r LY; ROT_Y = cos r LY - sin r LX.
        let (dx, dy) = (lx - px, ly - py);
        let want = (
            x + r.cos() * dx + r.sin() * dy,
            y + r.cos() * dy - r.sin() * dx,
        );
        let p = inst.place([lx * m, ly * m], 0.0);
        assert!(
            (p.x / m - want.0).abs() < 1e-9 && (p.y / m - want.1).abs() < 1e-9,
            "({lx}, {ly}) -> {p:?} vs {want:?}"
        );
        assert!((p.z / m - z).abs() < 1e-9);
    }
    // By hand: the pivot corner (0, 35.5) stays at the position; the corner (0, 0),
    // 35.5 in behind it, turns clockwise onto -x: (293.8 - 35.5, 415.65).
    let p = inst.place([0.0, 0.0], 0.0);
    assert!(
        (p.x / m - 258.3).abs() < 1e-9 && (p.y / m - 415.65).abs() < 1e-9,
        "{p:?}"
    );
    // The RON states the rotation counter-clockwise: the legacy 90 deg (clockwise) is -90.
    assert_eq!(
        file.instances
            .iter()
            .find(|i| i.name == "door?")
            .unwrap()
            .rotation_deg,
        -90.0
    );
}

/// 1-based line of the first line containing `needle`.
fn line_of(src: &str, needle: &str) -> usize {
    src.lines().position(|l| l.contains(needle)).unwrap() + 1
}

const BAD: &str = r#"W = add_world("w", 1);
H1 = add_ph("box", 3, W, 0, 1);
H1P1 = add_pg(H1, 0.0, 1, 1);
this is not C;
H1P1V1 = add_vertex(H1P1, 0.0, 0.0);
H1P1V2 = add_vertex(H1P2, 1.0, 0.0);
add_wall(H1P1, 3.0);
H1P1V3 = add_vertex(H1P1, 1.0, 1.0)
"#;

#[test]
fn unparseable_statements_are_reported_with_their_line() {
    let imp = import_c(BAD, &ImportOptions::default());
    let doc = Document::from_text("bad.h", BAD);
    let diags = doc.locate(imp.issues);
    let found: Vec<(&str, usize)> = diags.iter().map(|d| (d.code, d.line)).collect();
    for (code, needle) in [
        ("import::unparseable", "this is not C"),
        ("import::unknown_name", "H1P2"),
        ("import::unknown_function", "add_wall"),
        ("import::missing_semicolon", "H1P1V3"),
    ] {
        let line = line_of(BAD, needle);
        assert!(
            found.contains(&(code, line)),
            "{code} on line {line}: {found:?}"
        );
    }
    assert!(diags.iter().all(|d| d.severity == Severity::Error));
    assert_eq!(diags.len(), 4, "{found:?}");
}

fn modelsight() -> Command {
    let mut c = Command::cargo_bin("modelsight").unwrap();
    c.current_dir(root()).env("NO_COLOR", "1");
    c
}

#[test]
fn import_c_cli_writes_the_world() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("spanagel.ron");
    let o = modelsight()
        .args(["world", "import-c", LEGACY, "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), read(RON));
    // No temporary file left beside it.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn import_c_cli_refuses_a_file_with_errors() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("bad.h");
    std::fs::write(&src, BAD).unwrap();
    let out = dir.path().join("bad.ron");
    let o = modelsight()
        .args(["world", "import-c"])
        .arg(&src)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(!out.exists(), "nothing written");
    let stderr = String::from_utf8(o.stderr).unwrap();
    let shown = src.display().to_string();
    let line = line_of(BAD, "this is not C");
    assert!(
        stderr.contains(&format!("{shown}:{line}:1")),
        "names the place:\n{stderr}"
    );
    assert!(stderr.contains("import::unparseable"), "{stderr}");
}

#[test]
fn import_c_cli_usage_errors_exit_2() {
    // no -o
    let o = modelsight()
        .args(["world", "import-c", LEGACY])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}
