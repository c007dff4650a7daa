//! `modelsight world from-sonar` end to end: the bundled sonar map of the
//! Spanagel hall (written by an independent Python sampler), the report,
//! located errors, open walls, refused options and outputs.

mod common;
use common::modelsight;

use std::path::Path;

const MAP: &str = "worlds/sonar/spanagel-hall.csv";

fn from_sonar(input: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    modelsight()
        .args(["world", "from-sonar"])
        .arg(input)
        .arg("-o")
        .arg(out)
        .args(["--height", "2.5908"])
        .args(extra)
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn the_bundled_sonar_map_becomes_a_valid_world_the_same_every_time() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.ron"), dir.path().join("b.ron"));
    let o = from_sonar(
        Path::new(MAP),
        &a,
        &["--orthogonal", "--jamb-depth", "0.1346", "--report"],
    );
    let out = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}{}", text(&o.stderr));
    // The report: walls with their segments, corners, doorways, the worst residual.
    assert!(out.contains("merge    W1:"), "{out}");
    assert!(out.contains("corner   F1:"), "{out}");
    // One doorway per opening of the hand-made model's corridor and lobby
    // (counted from the model file, as the sampler that wrote the map saw them).
    let openings: usize = common::sonar::hallway(true)
        .openings_in
        .iter()
        .map(Vec::len)
        .sum();
    assert_eq!(out.matches("\ndoorway  ").count(), openings, "{out}");
    assert!(out.contains("worst residual 0.0"), "{out}");
    let v = modelsight().arg("validate").arg(&a).output().unwrap();
    assert_eq!(v.status.code(), Some(0), "{}", text(&v.stdout));
    let world = std::fs::read_to_string(&a).unwrap();
    // The hall runs along the robot's x axis: vision +y is robot +x.
    let rot: f64 = world
        .split("rotation_deg: ")
        .nth(1)
        .and_then(|r| r.split(',').next())
        .and_then(|r| r.parse().ok())
        .unwrap();
    assert!((rot + 90.0).abs() < 0.05, "{rot}");
    assert!(world.contains("heading_zero: plus_y"));
    assert!(world.contains("// W1: "), "which segments made each wall");
    assert!(world.contains("doorway D1, "));
    // A palette to render it with: it loads as `render` loads it.
    let pal = dir.path().join("pal.ron");
    let o = from_sonar(
        Path::new(MAP),
        &dir.path().join("p.ron"),
        &["--orthogonal", "--palette", pal.to_str().unwrap()],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let v = modelsight().arg("validate").arg(&pal).output().unwrap();
    assert_eq!(v.status.code(), Some(0), "{}", text(&v.stdout));
    assert!(
        std::fs::read_to_string(&pal)
            .unwrap()
            .contains("\"sonar_map\": Material(")
    );
    // Byte-identical for the same input.
    from_sonar(
        Path::new(MAP),
        &b,
        &["--orthogonal", "--jamb-depth", "0.1346", "--report"],
    );
    assert_eq!(world, std::fs::read_to_string(&b).unwrap());
    // Inches in, inches out.
    let csv = std::fs::read_to_string(MAP).unwrap();
    let inches: String = csv
        .lines()
        .map(|l| {
            if l.starts_with('#') || l.starts_with('x') {
                return format!("{l}\n");
            }
            let v: Vec<f64> = l.split(',').map(|f| f.parse().unwrap()).collect();
            format!(
                "{},{},{},{},{}\n",
                v[0] / 0.0254,
                v[1] / 0.0254,
                v[2] / 0.0254,
                v[3] / 0.0254,
                v[4]
            )
        })
        .collect();
    let inp = dir.path().join("inches.csv");
    std::fs::write(&inp, inches).unwrap();
    let c = dir.path().join("c.ron");
    let o = modelsight()
        .args(["world", "from-sonar"])
        .arg(&inp)
        .arg("-o")
        .arg(&c)
        .args([
            "--height",
            "102",
            "--units",
            "in",
            "--orthogonal",
            "--jamb-depth",
            "5.3",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let w = std::fs::read_to_string(&c).unwrap();
    assert!(w.contains("units: inch"), "{w}");
    assert!(w.contains("z: 102.0, role: ceiling"), "{w}");
    assert!(
        w.contains("z: 84.0, role: ceiling"),
        "door jambs at 84 in: {w}"
    );
}

#[test]
fn bad_segments_are_located_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let inp = dir.path().join("bad.csv");
    std::fs::write(
        &inp,
        "x1,y1,x2,y2\n0,0,4,0\n4,0,4,nan\n4,3,4,3\n0,3,zero,0\n",
    )
    .unwrap();
    let out = dir.path().join("w.ron");
    let o = from_sonar(&inp, &out, &[]);
    assert_eq!(o.status.code(), Some(1));
    let err = text(&o.stderr);
    let shown = inp.display().to_string();
    for (line, what) in [(3, "non-finite y2"), (4, "zero length"), (5, "`zero`")] {
        assert!(
            err.contains(&format!("{shown}:{line}:")),
            "line {line}:\n{err}"
        );
        assert!(err.contains(what), "{what}:\n{err}");
    }
    assert!(!out.exists());
}

#[test]
fn an_open_boundary_names_its_loose_ends_and_can_be_closed() {
    let dir = tempfile::tempdir().unwrap();
    let inp = dir.path().join("u.csv");
    // A room 6 x 3 m with its east wall (x = 6) never mapped.
    std::fs::write(
        &inp,
        "0,0,3.1,0\n2.9,0,5.9,0.01\n0,3,3,3\n3,3,5.95,3\n0,0.1,0,1.6\n0,1.5,0,2.9\n",
    )
    .unwrap();
    let out = dir.path().join("w.ron");
    let o = from_sonar(&inp, &out, &["--orthogonal"]);
    assert_eq!(o.status.code(), Some(1));
    let err = text(&o.stderr);
    assert!(err.contains("the walls do not close"), "{err}");
    assert!(
        err.contains("line 2") && err.contains("line 4"),
        "names the segments at the loose ends:\n{err}"
    );
    assert!(
        err.contains("--close-max 3.1"),
        "says how to close it:\n{err}"
    );
    assert!(!out.exists());
    let o = from_sonar(
        &inp,
        &out,
        &["--orthogonal", "--close-max", "3.2", "--report"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("close    "), "{}", text(&o.stdout));
    let w = std::fs::read_to_string(&out).unwrap();
    assert!(w.contains("an open side closed (--close-max)"), "{w}");
}

#[test]
fn usage_mistakes_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w.ron");
    // The output would overwrite the input.
    let o = from_sonar(Path::new(MAP), Path::new(MAP), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    // A format the name does not tell.
    let o = from_sonar(Path::new("README.md"), &out, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    // Options that cannot work together.
    let o = from_sonar(Path::new(MAP), &out, &["--door-min", "2.5"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("--door-min"),
        "{}",
        text(&o.stderr)
    );
    let o = from_sonar(Path::new(MAP), &out, &["--door-height", "3"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(!out.exists());
}

#[test]
fn a_boundary_that_crosses_itself_names_the_walls() {
    let dir = tempfile::tempdir().unwrap();
    let inp = dir.path().join("x.csv");
    // (0,0) (4,0) (4,4) (2,4) (2,-2) (0,-2): the wall x = 2 cuts the wall y = 0.
    std::fs::write(
        &inp,
        "# walls\n0,0,4,0\n4,0,4,4\n4,4,2,4\n2,4,2,-2\n2,-2,0,-2\n0,-2,0,0\n",
    )
    .unwrap();
    let out = dir.path().join("w.ron");
    let o = from_sonar(&inp, &out, &[]);
    assert_eq!(o.status.code(), Some(1));
    let err = text(&o.stderr);
    assert!(err.contains("crosses itself"), "{err}");
    assert!(
        err.contains("line 2") && err.contains("line 5"),
        "names both walls' segments:\n{err}"
    );
    assert!(!out.exists());
}
