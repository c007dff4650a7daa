//! `world fmt`: the canonical layout of every bundled file, kept by CI;
//! idempotent; meaning kept (the parsed value equal before and after) on
//! every bundled and test file, on generated worlds in random layouts with
//! random comments, and on the Spanagel world with its whitespace shuffled.

mod common;
use common::{modelsight, repo};

use modelsight::config::ron_options;
use modelsight::validate::same_meaning;
use modelsight::world::fmt::format_text;
use modelsight::world::schema::{
    Instance, Polygon, Polyhedron, PolyhedronSpec, Prism, Role, Vertex, VertexRef, WorldFile,
};
use proptest::prelude::*;

/// The data files modelsight ships (what `validate` checks in the README).
fn bundled() -> Vec<std::path::PathBuf> {
    let mut v = Vec::new();
    for dir in ["worlds", "cameras", "runs"] {
        for e in std::fs::read_dir(repo(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "ron") {
                v.push(p);
            }
        }
    }
    v.sort();
    assert!(v.len() >= 6, "{v:?}");
    v
}

/// Every well-formed RON file of the repository: bundled and test data.
fn all_files() -> Vec<std::path::PathBuf> {
    let mut v = bundled();
    for dir in ["tests/data/valid", "tests/data/scenarios"] {
        for e in std::fs::read_dir(repo(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "ron") {
                v.push(p);
            }
        }
    }
    v.push(repo("tests/data/boxes.ron"));
    v
}

#[test]
fn every_bundled_file_is_in_the_canonical_layout() {
    let mut c = modelsight();
    c.args(["world", "fmt", "--check"]).args(bundled());
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn formatting_is_idempotent_and_keeps_the_meaning_of_every_file() {
    for f in all_files() {
        let text = std::fs::read_to_string(&f).unwrap();
        let once = format_text(&text).unwrap_or_else(|e| panic!("{}: {e:?}", f.display()));
        let twice = format_text(&once).unwrap();
        assert_eq!(once, twice, "{}: formatting twice changes it", f.display());
        same_meaning(&text, &once).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!(comments(&text), comments(&once), "{}", f.display());
    }
}

/// `//` comments, in order (a plain scan; the files have no `//` in strings).
fn comments(text: &str) -> Vec<&str> {
    text.lines()
        .filter_map(|l| l.find("//").map(|i| l[i..].trim_end()))
        .collect()
}

#[test]
fn the_importers_and_from_sonars_worlds_are_canonical() {
    use modelsight::world::legacy::{ImportOptions, import_c};
    let legacy = std::fs::read_to_string(repo("worlds/legacy/spanagel-5th.h")).unwrap();
    let imported = import_c(&legacy, &ImportOptions::default()).ron;
    assert_eq!(format_text(&imported).unwrap(), imported);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("hall.ron");
    modelsight()
        .args([
            "world",
            "from-sonar",
            "worlds/sonar/spanagel-hall.csv",
            "--height",
            "2.59",
            "--orthogonal",
            "-o",
        ])
        .arg(&out)
        .assert()
        .success();
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(format_text(&text).unwrap(), text);
}

#[test]
fn the_spanagel_world_with_its_whitespace_shuffled_comes_back_the_same() {
    let text = std::fs::read_to_string(repo("worlds/spanagel-5th.ron")).unwrap();
    let canonical = format_text(&text).unwrap();
    assert_eq!(canonical, text);
    for seed in 1..=4u64 {
        let shuffled = shuffle_whitespace(&text, seed);
        assert_ne!(shuffled, text);
        let out = format_text(&shuffled).unwrap();
        if out != canonical {
            let line = out.lines().zip(canonical.lines()).position(|(a, b)| a != b);
            panic!("seed {seed}: differs from line {line:?}");
        }
    }
}

/// Tokens (strings, words, punctuation) and comments of a RON text, as
/// `(text, is_comment)`.
fn tokens(text: &str) -> Vec<(&str, bool)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let s = i;
        match b[i] {
            c if c.is_ascii_whitespace() => {
                i += 1;
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                out.push((&text[s..i], true));
                continue;
            }
            b'"' => {
                i += 1;
                while b[i] != b'"' {
                    i += 1 + usize::from(b[i] == b'\\');
                }
                i += 1;
            }
            b'(' | b')' | b'[' | b']' | b'{' | b'}' | b',' | b':' => i += 1,
            _ => {
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b"_-+.".contains(&b[i])) {
                    i += 1;
                }
            }
        }
        out.push((&text[s..i], false));
    }
    out
}

/// `text` with every gap between two tokens that holds no comment replaced
/// by a random run of spaces or a single line break (a trailing comment
/// stays on its line, an own-line comment on its own).
fn shuffle_whitespace(text: &str, seed: u64) -> String {
    let mut rng = common::sonar::Rng::new(seed);
    let toks = tokens(text);
    let mut out = String::new();
    for (k, &(t, is_comment)) in toks.iter().enumerate() {
        if k > 0 {
            let prev = toks[k - 1];
            if prev.1 {
                out.push('\n');
            } else if is_comment {
                // Same line as before? Look at the original gap.
                let gap_has_newline = gap(text, &toks, k).contains('\n');
                out.push_str(if gap_has_newline { "\n" } else { " " });
            } else {
                out.push_str(match rng.next_u64() % 4 {
                    0 => "",
                    1 => " ",
                    2 => "   ",
                    _ => "\n",
                });
                // Two words need a space between them.
                let word = |s: &str| !s.starts_with(['(', ')', '[', ']', '{', '}', ',', ':']);
                if out.ends_with(|c: char| !c.is_whitespace()) && word(prev.0) && word(t) {
                    out.push(' ');
                }
            }
        }
        out.push_str(t);
    }
    out.push('\n');
    out
}

/// The original whitespace before token `k`.
fn gap<'t>(text: &'t str, toks: &[(&'t str, bool)], k: usize) -> &'t str {
    let start = toks[k - 1].0.as_ptr() as usize - text.as_ptr() as usize + toks[k - 1].0.len();
    let end = toks[k].0.as_ptr() as usize - text.as_ptr() as usize;
    &text[start..end]
}

// ------------------------------------------------------- generated worlds ---

fn num() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-5000i32..5000).prop_map(|v| f64::from(v) / 10.0),
        -1.0e6f64..1.0e6
    ]
}

fn name() -> impl Strategy<Value = String> {
    "[a-zA-Z_][a-zA-Z0-9_ ?\"\\\\/]{0,8}"
}

fn vertex() -> impl Strategy<Value = Vertex> {
    (num(), num(), proptest::option::of(name())).prop_map(|(x, y, name)| Vertex { x, y, name })
}

fn polyhedron() -> impl Strategy<Value = PolyhedronSpec> {
    let prism = (
        name(),
        any::<bool>(),
        any::<bool>(),
        prop::collection::vec(vertex(), 0..6),
        num(),
        num(),
    )
        .prop_map(|(class, fixed, obstacle, outline, bottom, top)| {
            PolyhedronSpec::Prism(Prism {
                class,
                fixed,
                obstacle,
                outline: outline
                    .into_iter()
                    .map(|v| Vertex { name: None, ..v })
                    .collect(),
                bottom,
                top,
            })
        });
    let polygon = (
        name(),
        num(),
        any::<bool>(),
        any::<bool>(),
        prop::collection::vec(vertex(), 0..6),
    )
        .prop_map(|(id, z, floor, convex, vertices)| Polygon {
            id,
            z,
            role: if floor { Role::Floor } else { Role::Ceiling },
            convex,
            vertices,
        });
    let vref = prop_oneof![
        name().prop_map(VertexRef::Name),
        (name(), 0usize..9).prop_map(|(p, i)| VertexRef::Index(p, i))
    ];
    let full = (
        name(),
        any::<bool>(),
        any::<bool>(),
        prop::collection::vec(polygon, 0..3),
        prop::collection::vec((vref.clone(), vref), 0..4),
        prop::collection::vec((name(), name()), 0..3),
    )
        .prop_map(
            |(class, fixed, obstacle, polygons, vertical_edges, ceilings)| {
                PolyhedronSpec::Polyhedron(Polyhedron {
                    class,
                    fixed,
                    obstacle,
                    polygons,
                    vertical_edges,
                    ceilings,
                })
            },
        );
    prop_oneof![prism, full]
}

fn world() -> impl Strategy<Value = WorldFile> {
    let instance = (name(), name(), (num(), num(), num()), (num(), num()), num()).prop_map(
        |(name, class, position, pivot, rotation_deg)| Instance {
            name,
            class,
            position,
            pivot,
            rotation_deg,
        },
    );
    (
        name(),
        prop::collection::vec(polyhedron(), 0..4),
        prop::collection::vec(instance, 0..5),
    )
        .prop_map(|(name, polyhedra, instances)| WorldFile {
            name,
            units: modelsight::units::Units::Inch,
            vision_to_robot: modelsight::frames::FrameTransform::IDENTITY,
            polyhedra,
            instances,
        })
}

/// The world as RON, its tokens joined by random whitespace and comments,
/// with random trailing commas.
fn messy(w: &WorldFile, seed: u64) -> String {
    let compact = ron_options()
        .to_string_pretty(
            w,
            ron::ser::PrettyConfig::new()
                .struct_names(true)
                .new_line("")
                .indentor("")
                .separator(""),
        )
        .unwrap();
    let mut rng = common::sonar::Rng::new(seed);
    let toks = tokens(&compact);
    let mut out = String::from("// a generated world\n");
    for (k, &(t, _)) in toks.iter().enumerate() {
        if k > 0 {
            match rng.next_u64() % 9 {
                0 => out.push_str(" // note\n"),
                1 => out.push_str("\n// own line\n"),
                2 => out.push_str(" /* block */ "),
                3 => out.push('\n'),
                4 => out.push_str("\n\n"),
                _ => out.push(' '),
            }
        }
        // A trailing comma before a closer that follows a value.
        let closer = t.starts_with([')', ']', '}']);
        if closer
            && k > 0
            && !toks[k - 1].0.starts_with(['(', '[', '{', ','])
            && rng.next_u64().is_multiple_of(2)
        {
            out.push(',');
        }
        out.push_str(t);
    }
    out.push('\n');
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn generated_worlds_in_any_layout_keep_their_meaning(w in world(), seed in any::<u64>()) {
        let text = messy(&w, seed);
        let parsed: WorldFile = ron_options().from_str(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(&parsed, &w);
        let once = format_text(&text).map_err(|e| TestCaseError::fail(format!("{e:?}\n{text}")))?;
        let back: WorldFile = ron_options().from_str(&once).map_err(|e| TestCaseError::fail(format!("{e}\n{once}")))?;
        prop_assert_eq!(&back, &w, "{}", once);
        prop_assert_eq!(format_text(&once).unwrap(), once.clone(), "not idempotent");
        prop_assert_eq!(once.matches("// note").count(), text.matches("// note").count());
        prop_assert_eq!(once.matches("// own line").count(), text.matches("// own line").count());
        prop_assert_eq!(once.matches("/* block */").count(), text.matches("/* block */").count());
        prop_assert!(same_meaning(&text, &once).is_ok());
    }
}

// ------------------------------------------------------------------ CLI ---

#[test]
fn check_names_the_files_that_would_change_and_fmt_rewrites_them() {
    let dir = tempfile::tempdir().unwrap();
    let messy = dir.path().join("messy.ron");
    std::fs::write(&messy, "// boxes\nObstacles(units: m, boxes: [Box(name: \"a\", centre: (1.0, 2.0), size: (0.3, 0.3, 0.3)), // first\n])\n").unwrap();
    let clean = dir.path().join("clean.ron");
    std::fs::copy(repo("cameras/yamabico-jvc.ron"), &clean).unwrap();
    let broken = dir.path().join("broken.ron");
    std::fs::write(&broken, "World(name: \"a\",\n  units: [m)\n").unwrap();
    let before = std::fs::read(&messy).unwrap();
    let out = modelsight()
        .args(["world", "fmt", "--check"])
        .args([&messy, &clean, &broken])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stdout.contains("would reformat") && stdout.contains("messy.ron"),
        "{stdout}"
    );
    assert!(!stdout.contains("clean.ron"), "{stdout}");
    assert!(stderr.contains("broken.ron:2:12"), "{stderr}");
    assert_eq!(
        std::fs::read(&messy).unwrap(),
        before,
        "--check changes nothing"
    );
    // Without --check: rewritten (the broken file is left, exit 1).
    let out = modelsight()
        .args(["world", "fmt"])
        .args([&messy, &broken])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = std::fs::read_to_string(&messy).unwrap();
    assert_eq!(
        text,
        "// boxes\nObstacles(\n    units: m,\n    boxes: [\n        Box(name: \"a\", centre: (1.0, 2.0), size: (0.3, 0.3, 0.3)), // first\n    ],\n)\n"
    );
    modelsight()
        .args(["world", "fmt", "--check"])
        .arg(&messy)
        .assert()
        .success();
}
