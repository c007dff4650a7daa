//! `world export`: the SDF through libsdformat 12 (Gazebo's parser, via the
//! C++ checker `tests/data/export/sdf_check.cc`, compiled here with g++), the
//! glTF through the Khronos validator (npm `gltf-validator`, in
//! `tests/data/export/node/`) and the `gltf` crate; every surface of
//! `Scene::build` at its place in the robot frame, hand-picked points, byte
//! identity, and the command line.
//!
//! The tests through libsdformat need g++, pkg-config and libsdformat-dev,
//! those through the validator node and `npm ci` in `tests/data/export/node`:
//! they are ignored by a plain `cargo test`, and scripts/test installs the
//! peers and runs them (missing, they fail: they do not skip).

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use common::{modelsight, peers, repo};
use modelsight::export::{self, Format, Surfaces, gltf::robot_from_gltf, kind_name};
use modelsight::view::scene::{Scene, SurfaceKind};
use modelsight::world::World;

const SPANAGEL: &str = "worlds/spanagel-5th.ron";
const IN: f64 = 0.0254;

fn spanagel() -> World {
    common::world()
}

/// Hand-picked points of the Spanagel world: (model, surface kind, robot
/// frame point in metres, what it is). Computed by hand from the world file
/// with robot (X, Y, Z) = (y1, 98 in - x1, z1).
fn hand_picked() -> Vec<(&'static str, SurfaceKind, [f64; 3], &'static str)> {
    vec![
        (
            "hallway",
            SurfaceKind::Floor,
            [0.0, 98.0 * IN, 0.0],
            "hall floor corner H1P1V1, vision (0, 0, 0) in",
        ),
        (
            "hallway",
            SurfaceKind::Ceiling,
            [2351.2 * IN, 0.0, 102.0 * IN],
            "main ceiling corner H1P2V3, vision (98, 2351.2, 102) in",
        ),
        (
            "hallway",
            SurfaceKind::Wall,
            [0.0, 98.0 * IN, 0.0],
            "the wall on x1 = 0 starts at the hall floor corner",
        ),
        (
            "door506",
            SurfaceKind::Ceiling,
            // Position (-5.3, 239.6, 0.2) + local (1.75, 35.5), top 83.5.
            [275.1 * IN, (98.0 + 3.55) * IN, 83.7 * IN],
            "door506's top corner, vision (-3.55, 275.1, 83.7) in",
        ),
        (
            "door_",
            SurfaceKind::Floor,
            // `door?` at (293.8, 415.65, 0.2), pivot (0, 35.5), turned -90 deg:
            // local (1.75, 0) - pivot = (1.75, -35.5), turned (-35.5, -1.75).
            [413.9 * IN, (98.0 - 258.3) * IN, 0.2 * IN],
            "the turned door `door?`'s bottom corner, vision (258.3, 413.9, 0.2) in",
        ),
    ]
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
}

/// The Scene's faces in the robot frame, per instance: (kind, vertices).
fn scene_faces(world: &World) -> Vec<Vec<(SurfaceKind, Vec<[f64; 3]>)>> {
    let scene = Scene::build(world);
    let mut out = vec![Vec::new(); scene.instances.len()];
    for f in &scene.faces {
        let v = f
            .vertices
            .iter()
            .map(|p| world.frame.vision_local_point_to_robot([p.x, p.y, p.z]))
            .collect();
        out[f.instance].push((f.kind, v));
    }
    out
}

fn run(cmd: &mut Command, what: &str) -> std::process::Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {what}: {e}"));
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

// ---------------------------------------------------------------- SDF

/// The checker, compiled once per source version into the target's temp dir.
fn sdf_checker() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        use sha2::Digest;
        let src = repo("tests/data/export/sdf_check.cc");
        let text = std::fs::read(&src).unwrap();
        let hash = sha2::Sha256::digest(&text);
        let tag: String = hash[..8].iter().map(|b| format!("{b:02x}")).collect();
        let bin = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sdf_check-{tag}"));
        if bin.exists() {
            return bin;
        }
        let flags = peers::program("pkg-config", "pkg-config (with libsdformat-dev)")
            .args(["--cflags", "--libs", "sdformat12"])
            .output()
            .unwrap();
        assert!(
            flags.status.success(),
            "libsdformat 12 not found by pkg-config (libsdformat-dev): \
             scripts/test installs it and runs this test\n{}",
            String::from_utf8_lossy(&flags.stderr)
        );
        let flags = String::from_utf8(flags.stdout).unwrap();
        let tmp = bin.with_extension("tmp");
        run(
            peers::program("g++", "g++ (for the libsdformat checker)")
                .arg("-O1")
                .arg("-o")
                .arg(&tmp)
                .arg(&src)
                .args(flags.split_whitespace()),
            "g++ on tests/data/export/sdf_check.cc",
        );
        std::fs::rename(&tmp, &bin).unwrap();
        bin
    })
}

/// One `V` or `C` line of the checker.
#[derive(Debug, Clone, PartialEq)]
struct Geom {
    model: String,
    name: String,
    kind: String,
    corners: Vec<[f64; 3]>,
}

/// The parser's view of an SDF file (see sdf_check.cc).
#[derive(Debug, Default)]
struct SdfView {
    worlds: usize,
    models: Vec<(String, usize, usize, usize, bool)>,
    visuals: Vec<Geom>,
    collisions: Vec<Geom>,
}

fn check_sdf(path: &Path) -> SdfView {
    let out = run(
        Command::new(sdf_checker()).arg(path),
        "the libsdformat checker",
    );
    let mut v = SdfView::default();
    for line in String::from_utf8(out.stdout).unwrap().lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.first().copied() {
            Some("worlds") => v.worlds = w[1].parse().unwrap(),
            Some("models") => {}
            Some("model") => v.models.push((
                w[1].into(),
                w[3].parse().unwrap(),
                w[5].parse().unwrap(),
                w[7].parse().unwrap(),
                w[9] == "1",
            )),
            Some(tag @ ("V" | "C")) => {
                let k: usize = w[4].parse().unwrap();
                let nums: Vec<f64> = w[5..].iter().map(|s| s.parse().unwrap()).collect();
                assert_eq!(nums.len(), 3 * k, "{line}");
                let g = Geom {
                    model: w[1].into(),
                    name: w[2].into(),
                    kind: w[3].into(),
                    corners: nums.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
                };
                if tag == "V" {
                    v.visuals.push(g);
                } else {
                    v.collisions.push(g);
                }
            }
            _ => panic!("unexpected checker line: {line}"),
        }
    }
    v
}

fn export_cli(format: &str, out: &Path) {
    modelsight()
        .args(["world", "export", SPANAGEL, "--format", format, "-o"])
        .arg(out)
        .assert()
        .success();
}

#[test]
#[ignore = "needs libsdformat (g++, pkg-config, libsdformat-dev): scripts/test"]
fn sdf_loads_in_libsdformat_with_every_surface_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("spanagel.sdf");
    export_cli("sdf", &path);
    let view = check_sdf(&path);
    let world = spanagel();
    let surfaces = Surfaces::of(&world).unwrap();
    let faces = scene_faces(&world);
    assert_eq!(view.worlds, 1);
    // One static model per instance, named as the export names them.
    assert_eq!(view.models.len(), world.instances.len());
    assert_eq!(faces.len(), world.instances.len());
    for ((m, inst), f) in view.models.iter().zip(&surfaces.instances).zip(&faces) {
        assert_eq!(m.0, inst.name);
        assert_eq!((m.1, m.2, m.3, m.4), (1, f.len(), f.len(), true), "{m:?}");
    }
    // Every model named once (the names are made unique where they are not).
    let names: std::collections::BTreeSet<&str> =
        view.models.iter().map(|m| m.0.as_str()).collect();
    assert_eq!(names.len(), view.models.len());
    assert!(surfaces.instances.iter().any(|i| i.name == "molding16b"));
    // Every face of the scene is a visual and a collision of that model, in
    // order, its vertices corners of the slab (6 decimals written: 1e-6 m).
    assert_eq!(view.visuals.len(), 1097);
    assert_eq!(view.collisions.len(), 1097);
    let mut k = 0;
    for (inst, f) in surfaces.instances.iter().zip(&faces) {
        for (j, (kind, verts)) in f.iter().enumerate() {
            let (vis, col) = (&view.visuals[k], &view.collisions[k]);
            k += 1;
            assert_eq!(vis.model, inst.name);
            let base = format!("face{j}_{}", kind_name(*kind));
            assert_eq!(vis.name, format!("{base}_visual"));
            assert_eq!(col.name, format!("{base}_collision"));
            assert_eq!((&vis.kind, &vis.corners), (&col.kind, &col.corners));
            // A face without a front (a flat patch) is centred on its plane.
            let ef = &inst.faces[j];
            let half = if ef.front_known { 0.0 } else { 0.005 };
            for p in verts {
                let on = |q: [f64; 3]| vis.corners.iter().any(|c| close(*c, q, 2e-6));
                let along = |s: f64| [0, 1, 2].map(|i| p[i] + s * half * ef.normal[i]);
                assert!(
                    on(along(1.0)) && on(along(-1.0)),
                    "{}/{}: vertex {p:?} not a corner of {:?}",
                    inst.name,
                    vis.name,
                    vis.corners
                );
            }
            if *kind == SurfaceKind::Wall {
                assert_eq!(vis.kind, "box", "{}/{}", inst.name, vis.name);
            }
        }
    }
    // Hand-picked points, through the parser's own poses.
    for (model, kind, p, what) in hand_picked() {
        let tag = format!("_{}_visual", kind_name(kind));
        let hit = view.visuals.iter().any(|g| {
            g.model == model
                && g.name.ends_with(&tag)
                && g.corners.iter().any(|c| close(*c, p, 2e-6))
        });
        assert!(hit, "{what}: {p:?} not a corner of a {tag} of {model}");
    }
    // Every floor slab of the hall lies below its face (the floor at z = 0),
    // so the face stays on the surface.
    let hall: Vec<&Geom> = view
        .visuals
        .iter()
        .filter(|g| g.model == "hallway")
        .collect();
    for g in &hall {
        let zs = g.corners.iter().map(|c| c[2]);
        let (lo, hi) = zs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| {
            (a.min(z), b.max(z))
        });
        if g.name.contains("_floor_") {
            assert!((hi - 0.0).abs() < 1e-9 && (lo + 0.01).abs() < 1e-9, "{g:?}");
        }
    }
}

#[test]
#[ignore = "needs libsdformat (g++, pkg-config, libsdformat-dev): scripts/test"]
fn the_sdf_checker_rejects_a_broken_file() {
    // The checker must fail on what libsdformat rejects, or the test above proves nothing.
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.sdf");
    std::fs::write(&good, export::export(&spanagel(), Format::Sdf).unwrap()).unwrap();
    let text = std::fs::read_to_string(&good).unwrap();
    for (what, broken) in [
        (
            "misspelt element",
            text.replacen("<size>", "<sise>", 1)
                .replacen("</size>", "</sise>", 1),
        ),
        (
            "two models of one name",
            text.replacen("name=\"door510\"", "name=\"door506\"", 1),
        ),
        ("unclosed element", text.replacen("</sdf>", "", 1)),
    ] {
        let bad = dir.path().join("bad.sdf");
        std::fs::write(&bad, broken).unwrap();
        let out = Command::new(sdf_checker()).arg(&bad).output().unwrap();
        assert!(!out.status.success(), "{what}: accepted");
    }
}

// ---------------------------------------------------------------- glTF

/// The Khronos validator's summary line and messages; panics on any error.
fn validate_glb(path: &Path) -> String {
    let dir = peers::gltf_validator_dir();
    let out = run(
        peers::program("node", "node (for the glTF validator)")
            .arg(dir.join("validate.js"))
            .arg(path),
        "node tests/data/export/node/validate.js",
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
#[ignore = "needs node and the Khronos glTF validator: scripts/test"]
fn glb_passes_the_khronos_validator() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("spanagel.glb");
    export_cli("gltf", &path);
    let report = validate_glb(&path);
    let first = report.lines().next().unwrap_or("");
    eprintln!("glTF validator: {}", report.trim());
    assert!(first.starts_with("errors 0 "), "{report}");
    // Not required, but nothing to warn about either (reported above).
    assert!(first.starts_with("errors 0 warnings 0 "), "{report}");
}

/// Positions (robot frame) and triangle count per node name and material name.
type GlbFaces = HashMap<String, HashMap<String, (Vec<[f64; 3]>, usize)>>;

#[test]
fn glb_reads_back_with_every_surface_in_place() {
    let world = spanagel();
    let bytes = export::export(&world, Format::Glb).unwrap();
    let (doc, buffers) = {
        let g = gltf::Gltf::from_slice(&bytes).unwrap();
        let blob = g.blob.clone().unwrap();
        (g.document, vec![blob])
    };
    let surfaces = Surfaces::of(&world).unwrap();
    let faces = scene_faces(&world);
    let nodes: Vec<_> = doc.default_scene().unwrap().nodes().collect();
    assert_eq!(nodes.len(), world.instances.len());
    let mut total_faces = 0;
    for ((node, inst), f) in nodes.iter().zip(&surfaces.instances).zip(&faces) {
        assert_eq!(node.name(), Some(inst.name.as_str()));
        let identity = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        assert_eq!(node.transform().matrix(), identity);
        let mesh = node.mesh().unwrap();
        let mut by_kind: HashMap<String, (Vec<[f64; 3]>, usize)> = HashMap::new();
        for prim in mesh.primitives() {
            assert!(prim.material().double_sided());
            let reader = prim.reader(|b| Some(&buffers[b.index()]));
            let pos: Vec<[f64; 3]> = reader
                .read_positions()
                .unwrap()
                .map(robot_from_gltf)
                .collect();
            let normals: Vec<[f32; 3]> = reader.read_normals().unwrap().collect();
            assert_eq!(normals.len(), pos.len());
            let idx: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
            let tris = idx.len() / 3;
            // Every triangle is wound counter-clockwise around its normal.
            for t in idx.chunks(3) {
                let [a, b, c] = [0, 1, 2].map(|k| pos[t[k] as usize]);
                let n = robot_from_gltf(normals[t[0] as usize]);
                let (e1, e2) = (
                    [0, 1, 2].map(|k| b[k] - a[k]),
                    [0, 1, 2].map(|k| c[k] - a[k]),
                );
                let x = [
                    e1[1] * e2[2] - e1[2] * e2[1],
                    e1[2] * e2[0] - e1[0] * e2[2],
                    e1[0] * e2[1] - e1[1] * e2[0],
                ];
                assert!(
                    x[0] * n[0] + x[1] * n[1] + x[2] * n[2] > 0.0,
                    "{}: {t:?}",
                    inst.name
                );
            }
            // The hall's floor faces up into the hall, its ceiling down.
            let want = match (inst.name.as_str(), prim.material().name()) {
                ("hallway", Some("floor")) => Some([0.0, 0.0, 1.0]),
                ("hallway", Some("ceiling")) => Some([0.0, 0.0, -1.0]),
                _ => None,
            };
            if let Some(w) = want {
                assert!(normals.iter().all(|n| close(robot_from_gltf(*n), w, 1e-6)));
            }
            by_kind.insert(prim.material().name().unwrap().into(), (pos, tris));
        }
        // Every face: its vertices, in order, among its kind's positions (a
        // face's vertices are its own, f32: 1e-5 m at 60 m), and its
        // triangles counted.
        let mut used: HashMap<&str, (usize, usize)> = HashMap::new();
        for (kind, verts) in f {
            total_faces += 1;
            let name = kind_name(*kind);
            let (pos, _) = by_kind
                .get(name)
                .unwrap_or_else(|| panic!("{}: no {name} primitive", inst.name));
            let e = used.entry(name).or_default();
            let mine = &pos[e.0..e.0 + verts.len()];
            // Wound towards the front: either the scene's order or its reverse.
            let fwd = mine.iter().zip(verts).all(|(a, b)| close(*a, *b, 2e-5));
            let mut rev = verts.clone();
            rev.reverse();
            let back = mine.iter().zip(&rev).all(|(a, b)| close(*a, *b, 2e-5));
            assert!(
                fwd || back,
                "{}: {name} face {verts:?} vs {mine:?}",
                inst.name
            );
            e.0 += verts.len();
            e.1 += verts.len() - 2;
        }
        for (name, (nv, nt)) in used {
            let (pos, tris) = &by_kind[name];
            assert_eq!((pos.len(), *tris), (nv, nt), "{}: {name}", inst.name);
        }
    }
    assert_eq!(total_faces, 1097);
    // Hand-picked points.
    let (glb, names) = read_glb(&bytes);
    assert_eq!(names.len(), world.instances.len());
    for (model, kind, p, what) in hand_picked() {
        let (pos, _) = &glb[model][kind_name(kind)];
        assert!(
            pos.iter().any(|c| close(*c, p, 2e-5)),
            "{what}: {p:?} not among {model}'s {} positions",
            kind_name(kind)
        );
    }
}

/// Every primitive of a `.glb` (read without the `gltf` crate's `import` feature).
fn read_glb(bytes: &[u8]) -> (GlbFaces, Vec<String>) {
    let g = gltf::Gltf::from_slice(bytes).unwrap();
    let buffers = [g.blob.clone().unwrap()];
    let mut names = Vec::new();
    let mut out: GlbFaces = HashMap::new();
    for node in g.document.default_scene().unwrap().nodes() {
        let name = node.name().unwrap().to_string();
        names.push(name.clone());
        let Some(mesh) = node.mesh() else { continue };
        for prim in mesh.primitives() {
            let reader = prim.reader(|b| Some(&buffers[b.index()]));
            let pos: Vec<[f64; 3]> = reader
                .read_positions()
                .unwrap()
                .map(robot_from_gltf)
                .collect();
            let tris = reader.read_indices().unwrap().into_u32().count() / 3;
            out.entry(name.clone())
                .or_default()
                .insert(prim.material().name().unwrap().to_string(), (pos, tris));
        }
    }
    (out, names)
}

// ---------------------------------------------------------------- both

#[test]
fn exports_of_one_world_are_byte_identical() {
    let world = spanagel();
    for format in [Format::Sdf, Format::Glb] {
        let a = export::export(&world, format).unwrap();
        let b = export::export(&spanagel(), format).unwrap();
        assert!(a == b, "{format:?} differs between two exports");
    }
    // And through the command line.
    let dir = tempfile::tempdir().unwrap();
    for (format, ext) in [("sdf", "sdf"), ("gltf", "glb")] {
        let (a, b) = (
            dir.path().join(format!("a.{ext}")),
            dir.path().join(format!("b.{ext}")),
        );
        export_cli(format, &a);
        export_cli(format, &b);
        assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
    }
}

/// The bundled small world: a turned box and a block, identity frame.
fn small_world() -> World {
    World::load(&repo("tests/data/valid/world.ron")).unwrap().0
}

#[test]
#[ignore = "needs libsdformat (g++, pkg-config, libsdformat-dev): scripts/test"]
fn a_small_world_loads_in_libsdformat() {
    let dir = tempfile::tempdir().unwrap();
    let sdf = dir.path().join("w.sdf");
    std::fs::write(&sdf, export::export(&small_world(), Format::Sdf).unwrap()).unwrap();
    let view = check_sdf(&sdf);
    assert_eq!(view.models.len(), 2);
    // box1: (0, 0) local at (40, 200) in, turned 30 deg: its corner is there.
    let p = [40.0 * IN, 200.0 * IN, 0.0];
    assert!(
        view.visuals
            .iter()
            .any(|g| g.model == "box1" && g.corners.iter().any(|c| close(*c, p, 2e-6)))
    );
}

#[test]
#[ignore = "needs node and the Khronos glTF validator: scripts/test"]
fn a_small_world_passes_the_khronos_validator() {
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("w.glb");
    std::fs::write(&glb, export::export(&small_world(), Format::Glb).unwrap()).unwrap();
    let report = validate_glb(&glb);
    assert!(report.starts_with("errors 0 warnings 0 "), "{report}");
}

// ---------------------------------------------------------------- CLI

#[test]
fn cli_writes_the_file_whole_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("hall.glb");
    modelsight()
        .args(["world", "export", SPANAGEL, "--format", "gltf", "-o"])
        .arg(&out)
        .assert()
        .success()
        .stdout(format!("wrote {}\n", out.display()));
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["hall.glb"], "temporary files left behind");
}

#[test]
fn cli_refuses_to_overwrite_its_input() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("w.ron");
    std::fs::copy(repo(SPANAGEL), &input).unwrap();
    let before = std::fs::read(&input).unwrap();
    modelsight()
        .args(["world", "export"])
        .arg(&input)
        .args(["--format", "sdf", "-o"])
        .arg(&input)
        .assert()
        .code(2)
        .stderr(predicates::str::contains("usage::output_is_input"));
    assert_eq!(std::fs::read(&input).unwrap(), before);
}

#[test]
fn cli_unknown_format_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w.obj");
    modelsight()
        .args(["world", "export", SPANAGEL, "--format", "obj", "-o"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicates::str::contains("invalid value 'obj'"));
    assert!(!out.exists());
}

#[test]
fn cli_invalid_world_is_located_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w.sdf");
    let broken = "tests/data/broken/polygon-self-intersection.ron";
    let validate = modelsight()
        .args(["validate", broken])
        .assert()
        .code(1)
        .get_output()
        .stderr
        .clone();
    let validate = String::from_utf8(validate).unwrap();
    let place = format!("{broken}:9:28");
    assert!(validate.contains(&place), "{validate}");
    modelsight()
        .args(["world", "export", broken, "--format", "sdf", "-o"])
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicates::str::contains(place.as_str()))
        .stderr(predicates::str::contains("world::self_intersection"));
    assert!(!out.exists());
}

#[test]
fn cli_world_without_surfaces_is_an_error() {
    // A valid world with a polyhedron and no instance has nothing to export.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("empty.ron");
    let text = std::fs::read_to_string(repo("tests/data/valid/world.ron")).unwrap();
    let start = text.find("    instances: [").unwrap();
    let end = text[start..].find("    ],").unwrap() + start + "    ],".len();
    let empty = format!("{}    instances: [],{}", &text[..start], &text[end..]);
    std::fs::write(&input, empty).unwrap();
    modelsight()
        .args(["validate"])
        .arg(&input)
        .assert()
        .success();
    for format in ["sdf", "gltf"] {
        let out = dir.path().join(format!("out.{format}"));
        modelsight()
            .args(["world", "export"])
            .arg(&input)
            .args(["--format", format, "-o"])
            .arg(&out)
            .assert()
            .code(1)
            .stderr(predicates::str::contains("export::empty"))
            .stderr(predicates::str::contains("has no surfaces"));
        assert!(!out.exists());
    }
}

/// The world `world from-sonar` makes of the bundled Spanagel hall map, and
/// the boundary it inferred (robot frame, metres).
fn sonar_world() -> (World, Vec<[f64; 2]>) {
    use modelsight::config::Document;
    use modelsight::units::Units;
    use modelsight::world::sonar::{SegmentFormat, SonarOptions, from_sonar, parse_segments};
    let doc = Document::read(&repo("worlds/sonar/spanagel-hall.csv")).unwrap();
    let segs = parse_segments(&doc, SegmentFormat::Csv, Units::M).unwrap();
    let mut o = SonarOptions::new(2.5908);
    o.orthogonal = true;
    let g = from_sonar(&segs, &o, Units::M, "spanagel-hall.csv").unwrap();
    let world = World::from_document(&Document::from_text("hall.ron", g.text.clone()))
        .unwrap()
        .0;
    (world, g.boundary)
}

#[test]
#[ignore = "needs libsdformat (g++, pkg-config, libsdformat-dev): scripts/test"]
fn a_world_made_by_from_sonar_loads_in_libsdformat() {
    let (world, boundary) = sonar_world();
    let faces: usize = scene_faces(&world).iter().map(Vec::len).sum();
    let dir = tempfile::tempdir().unwrap();
    let sdf = dir.path().join("hall.sdf");
    std::fs::write(&sdf, export::export(&world, Format::Sdf).unwrap()).unwrap();
    let view = check_sdf(&sdf);
    assert_eq!(view.models.len(), 1);
    assert_eq!(view.visuals.len(), faces);
    assert_eq!(view.collisions.len(), faces);
    // Every corner of the generated boundary, in the robot frame, is a
    // corner of some surface at the floor and at the ceiling.
    for p in &boundary {
        for z in [0.0, 2.5908] {
            let q = [p[0], p[1], z];
            assert!(
                view.visuals
                    .iter()
                    .any(|v| v.corners.iter().any(|c| close(*c, q, 1e-4))),
                "corner {q:?} is not in the SDF"
            );
        }
    }
}

#[test]
#[ignore = "needs node and the Khronos glTF validator: scripts/test"]
fn a_world_made_by_from_sonar_passes_the_khronos_validator() {
    let (world, _) = sonar_world();
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("hall.glb");
    std::fs::write(&glb, export::export(&world, Format::Glb).unwrap()).unwrap();
    let report = validate_glb(&glb);
    assert!(report.starts_with("errors 0 warnings 0 "), "{report}");
}
