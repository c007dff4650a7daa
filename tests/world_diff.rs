//! `world diff`: differences in meaning, matched by name and by geometry.
//! A copy of the Spanagel world with one door rotated 90 deg and one box
//! added differs by exactly those two; the world in other units is the same
//! world; the world `from-sonar` makes of the Spanagel hallway as sonar sees
//! it has the hand-made world's walls within 3 cm, and everything else the
//! diff lists is what sonar cannot see (doors closed in their doorways,
//! moldings and panels on the walls, lights, the rooms behind the walls).

mod common;
use common::sonar::{IN, Rng, SONAR_LIKE, hallway, sample_boundary};
use common::{modelsight, repo};

use modelsight::config::{Document, ron_options};
use modelsight::frames::FramedPose;
use modelsight::units::Units;
use modelsight::world::diff::{Change, MatchedBy, Place, WorldDiff, diff};
use modelsight::world::footprint::{DoorState, Kind};
use modelsight::world::schema::{PolyhedronSpec, WorldFile};
use modelsight::world::sonar::{SonarOptions, from_sonar};

fn spanagel_text() -> String {
    std::fs::read_to_string(repo("worlds/spanagel-5th.ron")).unwrap()
}

fn parse(text: &str) -> WorldFile {
    Document::from_text("w.ron", text).parse().unwrap()
}

/// The Spanagel world with door512 rotated 90 deg and a box added.
fn edited() -> String {
    let t = spanagel_text();
    let door = "Instance(name: \"door512\", class: \"office_door\", position: (-5.3, 861.5, 0.2), pivot: (0.0, 35.5)),";
    assert!(t.contains(door));
    t.replace(door, &door.replace(")),", "), rotation_deg: 90.0),"))
        .replace(
            "    ],\n    instances: [\n",
            "        Prism(class: \"box\", fixed: false, obstacle: true,\n            outline: [(0.0, 0.0), (16.0, 0.0), (16.0, 12.0), (0.0, 12.0)],\n            bottom: 0.0, top: 14.0),\n    ],\n    instances: [\n        Instance(name: \"box1\", class: \"box\", position: (40.0, 600.0, 0.0)),\n",
        )
}

fn run_json(a: &std::path::Path, b: &std::path::Path, extra: &[&str]) -> (i32, WorldDiffJson) {
    let out = modelsight()
        .args(["world", "diff"])
        .arg(a)
        .arg(b)
        .arg("--json")
        .args(extra)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    (out.status.code().unwrap(), WorldDiffJson(v))
}

struct WorldDiffJson(serde_json::Value);

#[test]
fn a_door_rotated_and_a_box_added_are_exactly_the_two_changes() {
    let dir = tempfile::tempdir().unwrap();
    let b = dir.path().join("edited.ron");
    std::fs::write(&b, edited()).unwrap();
    let (code, WorldDiffJson(v)) = run_json(&repo("worlds/spanagel-5th.ron"), &b, &[]);
    assert_eq!(code, 1, "the worlds differ");
    let changes = v["changes"].as_array().unwrap();
    assert_eq!(changes.len(), 2, "{changes:#?}");
    let moved = &changes[0];
    assert_eq!(moved["change"], "moved");
    assert_eq!(moved["name"], "door512");
    assert_eq!(moved["kind"], "door");
    assert_eq!(moved["matched_by"], "name");
    assert_eq!(moved["rotated_deg"], 90.0);
    assert!(moved["moved_m"].as_f64().unwrap() < 1e-9, "about its pivot");
    assert_eq!(moved["door"], serde_json::json!(["closed", "open"]));
    let added = &changes[1];
    assert_eq!(added["change"], "added");
    assert_eq!(added["name"], "box1");
    assert_eq!(added["class"], "box");
    assert_eq!(added["where"], "in_free_space");
    // Its centre: vision (48, 606) in, robot (606 in, 98 - 48 in).
    let at = added["at"].as_array().unwrap();
    assert!((at[0].as_f64().unwrap() - 606.0 * IN).abs() < 1e-9);
    assert!((at[1].as_f64().unwrap() - 50.0 * IN).abs() < 1e-9);
    // The text report says the same, and the plan marks both.
    let plan = dir.path().join("diff.svg");
    let out = modelsight()
        .args(["world", "diff", "worlds/spanagel-5th.ron"])
        .arg(&b)
        .arg("--plan")
        .arg(&plan)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(
            "moved    door512 (office_door, door): rotated 90 deg about its pivot; closed -> open"
        ),
        "{text}"
    );
    assert!(
        text.contains("added    box1 (box, obstacle) at (15.3924, 1.27) m: in A's free space"),
        "{text}"
    );
    assert!(text.contains("differ: 2 change(s)"), "{text}");
    let svg = std::fs::read_to_string(&plan).unwrap();
    assert!(svg.contains(">moved door512</text>") && svg.contains(">added box1</text>"));
    assert!(svg.matches("class=\"other-world\"").count() > 80);
}

#[test]
fn a_world_agrees_with_itself_and_with_itself_in_other_units_and_frame() {
    let a = parse(&spanagel_text());
    let d = diff(&a, &a, 1e-9);
    assert!(d.same(), "{:?}", d.changes);
    // The same world in centimetres, its vision origin moved by (100, -50)
    // in and its axes turned: every coordinate re-expressed, nothing moved.
    let mut b = a.clone();
    let k = 2.54;
    b.units = Units::Cm;
    let (dx, dy) = (100.0, -50.0);
    let shift = |x: f64, y: f64| ((x - dx) * k, (y - dy) * k);
    // robot = R(rot) vision + t: moving the origin by (dx, dy) adds R (dx, dy) to t.
    let r = a.vision_to_robot.rotation_deg.to_radians();
    let (t0, t1) = a.vision_to_robot.translation;
    b.vision_to_robot.translation = (
        (t0 + r.cos() * dx - r.sin() * dy) * k,
        (t1 + r.sin() * dx + r.cos() * dy) * k,
    );
    for p in &mut b.polyhedra {
        match p {
            PolyhedronSpec::Prism(pr) => {
                for v in &mut pr.outline {
                    (v.x, v.y) = (v.x * k, v.y * k);
                }
                (pr.bottom, pr.top) = (pr.bottom * k, pr.top * k);
            }
            PolyhedronSpec::Polyhedron(ph) => {
                for g in &mut ph.polygons {
                    g.z *= k;
                    for v in &mut g.vertices {
                        (v.x, v.y) = (v.x * k, v.y * k);
                    }
                }
            }
        }
    }
    for i in &mut b.instances {
        let (x, y) = shift(i.position.0, i.position.1);
        i.position = (x, y, i.position.2 * k);
        i.pivot = (i.pivot.0 * k, i.pivot.1 * k);
    }
    let d = diff(&a, &b, 1e-6);
    assert!(d.same(), "{:#?}", d.changes);
    // ... and a millimetre off is a change at a tolerance of a tenth of one.
    b.instances[5].position.0 += 0.1;
    let d = diff(&a, &b, 1e-4);
    assert_eq!(d.changes.len(), 1, "{:#?}", d.changes);
    assert!(
        matches!(&d.changes[0], Change::Moved { moved_m, .. } if (moved_m - 0.001).abs() < 1e-9)
    );
}

#[test]
fn renamed_instances_are_matched_by_geometry_and_class_edits_are_located() {
    let a = parse(&spanagel_text());
    let mut b = a.clone();
    for i in &mut b.instances {
        i.name = format!("x_{}", i.name);
    }
    let d = diff(&a, &b, 1e-6);
    assert!(d.same(), "{:#?}", d.changes);
    assert_eq!(d.matched_by_geometry.len(), a.instances.len());
    // A renamed box moved by 20 in is still found, as moved.
    let k = b
        .instances
        .iter()
        .position(|i| i.name == "x_door525")
        .unwrap();
    b.instances[k].position.1 += 20.0;
    let d = diff(&a, &b, 1e-6);
    assert_eq!(d.changes.len(), 1, "{:#?}", d.changes);
    match &d.changes[0] {
        Change::Moved {
            name,
            b_name,
            matched_by,
            moved_m,
            rotated_deg,
            ..
        } => {
            assert_eq!(
                (name.as_str(), b_name.as_str(), *matched_by),
                ("door525", "x_door525", MatchedBy::Geometry)
            );
            assert!((moved_m - 20.0 * IN).abs() < 1e-6, "{moved_m}");
            assert!(rotated_deg.abs() < 1e-6);
        }
        c => panic!("{c:?}"),
    }
    // A vertex of the hall's floor and a jamb ceiling's height, edited.
    let mut c = a.clone();
    if let PolyhedronSpec::Polyhedron(ph) = &mut c.polyhedra[0] {
        ph.polygons[0].vertices[1].x -= 1.0; // H1P1V2
        ph.polygons[4].z = 90.0; // H1P5, a door jamb's ceiling at 84 in
    }
    let d = diff(&a, &c, 1e-6);
    assert_eq!(d.changes.len(), 1, "{:#?}", d.changes);
    let Change::ClassChanged {
        class, polygons, ..
    } = &d.changes[0]
    else {
        panic!("{:?}", d.changes[0])
    };
    assert_eq!(class, "front_hall");
    assert_eq!(polygons.len(), 2);
    assert_eq!(polygons[0].id, "H1P1");
    assert_eq!(
        polygons[0].vertices,
        vec![(1, Some("H1P1V2".to_string()), 0.0254)]
    );
    assert_eq!(polygons[1].id, "H1P5");
    assert_eq!(polygons[1].what, vec!["height".to_string()]);
    let (za, zb) = polygons[1].z_m.unwrap();
    assert!((za - 84.0 * IN).abs() < 1e-12 && (zb - 90.0 * IN).abs() < 1e-12);
}

// ---------------------------------------------------- against a sonar map ---

/// The Spanagel hallway (corridor and lobby) as sonar sees it, made into a
/// world by `from-sonar` (as tests/sonar.rs does), written in metres.
fn sonar_world(seed: u64) -> (WorldFile, f64) {
    let w = common::sonar::spanagel();
    let frame = modelsight::frames::VisionFrame {
        transform: w.vision_to_robot,
        units: w.units,
    };
    let to_robot = |p: [f64; 2]| {
        let r = frame.vision_to_robot(FramedPose::vision(p[0], p[1], 0.0));
        [r.x, r.y]
    };
    let h = hallway(true);
    let ring: Vec<[f64; 2]> = h.ring_in.iter().map(|&p| to_robot(p)).collect();
    let openings: Vec<Vec<(f64, f64)>> = h
        .openings_in
        .iter()
        .map(|o| o.iter().map(|&(a, b)| (a * IN, b * IN)).collect())
        .collect();
    let segs = sample_boundary(&ring, &openings, &SONAR_LIKE, &mut Rng::new(seed));
    let mut o = SonarOptions::new(102.0 * IN);
    o.orthogonal = true;
    let g = from_sonar(&segs, &o, Units::M, "sampled.csv").unwrap();
    // The length of wall the ring has: its perimeter less the openings.
    let perimeter: f64 = (0..ring.len())
        .map(|k| {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            (a[0] - b[0]).hypot(a[1] - b[1])
        })
        .sum();
    let open: f64 = openings.iter().flatten().map(|(a, b)| b - a).sum();
    (parse(&g.text), perimeter - open)
}

fn check_against_sonar(d: &WorldDiff, ring_walls_m: f64, what: &str) {
    let walls = d
        .changes
        .iter()
        .find_map(|c| match c {
            Change::Walls {
                a_name,
                b_name,
                walls,
            } => {
                assert_eq!((a_name.as_str(), b_name.as_str()), ("hallway", "sonar_map"));
                Some(walls)
            }
            _ => None,
        })
        .unwrap_or_else(|| panic!("{what}: no wall comparison: {:#?}", d.changes));
    // The hallway's walls within 3 cm: all of the ring's wall (a little
    // is lost at corners sonar sees poorly), and no matched point farther.
    assert!(
        walls.max_offset_m <= 0.03 + 1e-9,
        "{what}: {}",
        walls.max_offset_m
    );
    assert!(
        walls.b_matched_m >= 0.98 * ring_walls_m,
        "{what}: {} m of the ring's {ring_walls_m} m of wall matched",
        walls.b_matched_m
    );
    // What else the sonar world has: the backs of the jambs it closes, where
    // the hand-made world has a door or an alcove; and, at the elevators
    // (openings 0.3 in deep, then 12 in), jambs a few centimetres off.
    let doors = walls
        .b_only
        .iter()
        .filter(|p| matches!(&p.place, Place::AcrossOpening { door: Some(_) }))
        .count();
    assert!(
        doors >= 25,
        "{what}: {doors} doorways closed where a door stands"
    );
    for p in &walls.b_only {
        match &p.place {
            Place::AcrossOpening { .. } => {}
            Place::Displaced { offset_m } => assert!(*offset_m < 0.2, "{what}: {p:?}"),
            Place::BeyondWalls => assert!(p.length_m < 0.1, "{what}: {p:?}"),
            _ => panic!("{what}: a piece of sonar wall is noise: {p:?}"),
        }
    }
    // What the hand-made world has beyond: the rooms behind the walls.
    let beyond: f64 = walls
        .a_only
        .iter()
        .filter(|p| p.place == Place::BeyondWalls)
        .map(|p| p.length_m)
        .sum();
    assert!(beyond > 300.0, "{what}: {beyond} m of wall beyond");
    for p in &walls.a_only {
        assert!(
            matches!(p.place, Place::BeyondWalls | Place::Displaced { .. }),
            "{what}: {p:?}"
        );
    }
    // One ceiling for the whole map: the lobby's 113.3 in is not in it.
    assert!(
        walls
            .ceilings
            .iter()
            .any(|c| c.a_cell == "H1P3" && (c.a_height_m - c.b_height_m - 11.3 * IN).abs() < 1e-6),
        "{what}: {:?}",
        walls.ceilings
    );
    // Every instance the hand-made world has besides the hall is listed as
    // what sonar cannot see: doors closed in their doorways, fixtures on the
    // walls, lights overhead, one molding inside the wall.
    let mut seen = std::collections::BTreeMap::<&str, usize>::new();
    for c in &d.changes {
        match c {
            Change::Removed {
                name, kind, place, ..
            } => {
                let key = match (kind, place) {
                    (Kind::Door, Place::AtWall) => "door at wall",
                    (Kind::Fixture, Place::AtWall) => "fixture at wall",
                    (Kind::Fixture, Place::Overhead) => "overhead",
                    (Kind::Fixture, Place::BeyondWalls) => "beyond",
                    _ => panic!("{what}: {name} is {kind:?} {place:?}"),
                };
                *seen.entry(key).or_default() += 1;
            }
            Change::Walls { .. } => {}
            c => panic!("{what}: {c:?}"),
        }
    }
    assert_eq!(seen["door at wall"], 33, "{what}: {seen:?}");
    assert_eq!(seen["overhead"], 8, "{what}: {seen:?}");
    // 38 molding strips (molding16 twice), a panel, two labels, a control, a board.
    assert_eq!(
        seen["fixture at wall"] + seen["beyond"],
        38 + 5,
        "{what}: {seen:?}"
    );
}

#[test]
fn the_sonar_world_of_the_spanagel_hallway_has_its_walls_within_3_cm() {
    let a = parse(&spanagel_text());
    for seed in 1..=3 {
        let (b, ring_walls) = sonar_world(seed);
        let d = diff(&a, &b, 0.03);
        check_against_sonar(&d, ring_walls, &format!("seed {seed}"));
        assert!(!d.same());
    }
}

#[test]
fn the_bundled_sonar_map_diffed_on_the_command_line() {
    // worlds/sonar/spanagel-hall.csv: the independent Python sampler's map.
    let dir = tempfile::tempdir().unwrap();
    let hall = dir.path().join("hall.ron");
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
        .arg(&hall)
        .assert()
        .success();
    let (code, WorldDiffJson(v)) = run_json(
        &repo("worlds/spanagel-5th.ron"),
        &hall,
        &["--tolerance", "3cm"],
    );
    assert_eq!(code, 1);
    let d: serde_json::Value = v;
    let changes = d["changes"].as_array().unwrap();
    let walls = changes.iter().find(|c| c["change"] == "walls").unwrap();
    assert!(walls["max_offset_m"].as_f64().unwrap() <= 0.03);
    assert!(walls["b_matched_m"].as_f64().unwrap() > 110.0);
    let noise = changes
        .iter()
        .filter(|c| c["where"] == "in_free_space")
        .count();
    assert_eq!(noise, 0, "{changes:#?}");
    // Through the library too: the same (its JSON is the library's value).
    let b: WorldFile = ron_options()
        .from_str(&std::fs::read_to_string(&hall).unwrap())
        .unwrap();
    let lib = diff(&parse(&spanagel_text()), &b, 0.03);
    assert_eq!(serde_json::to_value(&lib).unwrap(), d);
    let _ = DoorState::Closed;
}

#[test]
fn bad_input_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.ron");
    std::fs::write(&bad, "World(name: \"x\", units: m)").unwrap();
    let out = modelsight()
        .args(["world", "diff", "worlds/spanagel-5th.ron"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.ron"));
    let out = modelsight()
        .args([
            "world",
            "diff",
            "worlds/spanagel-5th.ron",
            "worlds/spanagel-5th.ron",
            "--tolerance",
            "-3cm",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
