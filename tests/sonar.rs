//! `world from-sonar` against the hand-made Spanagel model: its hallway
//! boundary, turned into the robot frame and sampled as a sonar map would
//! see it (short noisy, misaligned, overlapping pieces, some dropped, the
//! corners poorly seen, nothing across the doorways), must come back as the
//! same boundary with a doorway at every door.

mod common;
use common::sonar::{Hallway, IN, Rng, SONAR_LIKE, hallway, sample_boundary, spanagel};

use modelsight::config::Document;
use modelsight::frames::FramedPose;
use modelsight::units::Units;
use modelsight::world::geometry::signed_area;
use modelsight::world::schema::{PolyhedronSpec, WorldFile};
use modelsight::world::sonar::{GeneratedWorld, SonarOptions, from_sonar};

/// Spanagel's vision frame (inches) to the robot frame (metres), through the
/// world file's own declared transform.
fn to_robot(p: [f64; 2]) -> [f64; 2] {
    static FRAME: std::sync::OnceLock<modelsight::frames::VisionFrame> = std::sync::OnceLock::new();
    let frame = FRAME.get_or_init(|| {
        let w = spanagel();
        modelsight::frames::VisionFrame {
            transform: w.vision_to_robot,
            units: w.units,
        }
    });
    let r = frame.vision_to_robot(FramedPose::vision(p[0], p[1], 0.0));
    [r.x, r.y]
}

fn generate(h: &Hallway, seed: u64, orthogonal: bool) -> (GeneratedWorld, Vec<[f64; 2]>) {
    let ring: Vec<[f64; 2]> = h.ring_in.iter().map(|&p| to_robot(p)).collect();
    let openings: Vec<Vec<(f64, f64)>> = h
        .openings_in
        .iter()
        .map(|o| o.iter().map(|&(a, b)| (a * IN, b * IN)).collect())
        .collect();
    let mut rng = Rng::new(seed);
    let segs = sample_boundary(&ring, &openings, &SONAR_LIKE, &mut rng);
    let mut o = SonarOptions::new(102.0 * IN);
    o.orthogonal = orthogonal;
    o.jamb_depth = 5.3 * IN;
    let world = match from_sonar(&segs, &o, Units::M, "spanagel-sampled.csv") {
        Ok(w) => w,
        Err(modelsight::world::sonar::SonarError::Invalid { detail, text }) => {
            let _ = std::fs::write(std::env::temp_dir().join("sonar-invalid.ron"), text);
            panic!("seed {seed}: {detail} (world in the temp dir, sonar-invalid.ron)")
        }
        Err(e) => panic!("seed {seed}: {e}"),
    };
    (world, ring)
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Every corner and doorway end within `tol` (3 cm asked), the floor's
/// area within 1%, a doorway at every opening.
fn check(h: &Hallway, world: &GeneratedWorld, ring: &[[f64; 2]], tol: f64, what: &str) {
    assert_eq!(
        world.boundary.len(),
        ring.len(),
        "{what}: corners {:?}",
        world.boundary
    );
    for c in ring {
        let best = world
            .boundary
            .iter()
            .map(|&p| dist(p, *c))
            .fold(f64::MAX, f64::min);
        assert!(
            best < tol,
            "{what}: corner {c:?} is {best} m from the nearest generated one"
        );
    }
    let openings: Vec<([f64; 2], [f64; 2])> = h
        .openings_in
        .iter()
        .enumerate()
        .flat_map(|(i, o)| {
            let (a, b) = (h.ring_in[i], h.ring_in[(i + 1) % h.ring_in.len()]);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            o.iter()
                .map(move |&(t0, t1)| {
                    let at = |t: f64| {
                        [
                            a[0] + (b[0] - a[0]) * t / len,
                            a[1] + (b[1] - a[1]) * t / len,
                        ]
                    };
                    (to_robot(at(t0)), to_robot(at(t1)))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(
        openings.len() >= 20,
        "{what}: the model has {} openings",
        openings.len()
    );
    assert_eq!(world.doorways.len(), openings.len(), "{what}: doorways");
    for (p, q) in &openings {
        let found = world.doorways.iter().any(|d| {
            (dist(d[0], *p) < tol && dist(d[1], *q) < tol)
                || (dist(d[0], *q) < tol && dist(d[1], *p) < tol)
        });
        assert!(
            found,
            "{what}: no doorway at {p:?}..{q:?}: {:?}",
            world.doorways
        );
    }
    // The floor: the boundary plus a 5.3 in jamb behind every opening.
    let truth = signed_area(ring).abs()
        + openings
            .iter()
            .map(|(p, q)| dist(*p, *q) * 5.3 * IN)
            .sum::<f64>();
    let area = signed_area(&world.floor).abs();
    assert!(
        (area - truth).abs() / truth < 0.01,
        "{what}: floor {area} m^2, truth {truth} m^2"
    );
}

/// With `--orthogonal` (the thesis's world: walls meet at right angles)
/// every corner comes back within 3 cm. Without it, a short wall's
/// direction rests on its own few pieces only (the corridor's 2.5 m end
/// walls get three or four): 1.5 cm of offset noise over 2.5 m turns it by
/// about 0.7 deg, which moves its corners by 2-4 cm; 6 cm is asked there.
fn both_modes(with_lobby: bool) {
    let h = hallway(with_lobby);
    let what = if with_lobby { "lobby" } else { "corridor" };
    for seed in 1..=6 {
        let (world, ring) = generate(&h, seed, true);
        check(
            &h,
            &world,
            &ring,
            0.03,
            &format!("{what} seed {seed} orthogonal"),
        );
        let (world, ring) = generate(&h, seed, false);
        check(&h, &world, &ring, 0.06, &format!("{what} seed {seed} free"));
    }
}

#[test]
fn the_spanagel_corridor_comes_back_from_sonar() {
    both_modes(false);
}

#[test]
fn the_spanagel_corridor_with_its_elevator_lobby_comes_back_from_sonar() {
    both_modes(true);
}

// ------------------------------------------------- the generated world in use ---

use modelsight::detect::IsolationMethod;
use modelsight::pipeline::{Setup, run_frame};
use modelsight::view::render::{BoxObstacle, ObstaclesFile, Sensor, render, scene_with_boxes};
use modelsight::view::scene::Scene;
use modelsight::view::{ModelLine, model_view};
use modelsight::world::World;

/// The generated corridor as the pipeline's model and as written (the file
/// keeps the vertex names the model drops).
fn generated_world() -> (World, WorldFile) {
    let (g, _) = generate(&hallway(false), 1, true);
    let doc = Document::from_text("generated.ron", g.text);
    let world = World::from_document(&doc)
        .unwrap_or_else(|e| panic!("{e:?}"))
        .0;
    (world, doc.parse().unwrap())
}

/// Distance from `p` to the segment `a`-`b`, pixels.
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

fn on_floor(l: &ModelLine) -> bool {
    !l.vertical && l.p1_robot.z.abs() < 0.01 && l.p2_robot.z.abs() < 0.01
}

/// The floor-wall edges of a generated world's walls land within 2 px of
/// the hand-made world's floor-level edges, seen from the same robot poses.
/// Not compared: the jambs' backs and sides, where the hand-made model
/// stands a door slab 1.75 in in front of the jamb's back and sonar saw
/// only a hole (the generated world closes the jamb at its back).
#[test]
fn the_generated_worlds_floor_edges_match_the_hand_made_ones() {
    let (gw, file) = generated_world();
    let hw = common::world();
    let camera = common::camera();
    let t = common::thresholds();
    let floor_names: Vec<String> = match &file.polyhedra[0] {
        PolyhedronSpec::Polyhedron(p) => {
            assert_eq!(p.polygons[0].id, "floor");
            p.polygons[0]
                .vertices
                .iter()
                .map(|v| v.name.clone().unwrap_or_default())
                .collect()
        }
        PolyhedronSpec::Prism(_) => panic!("the hall is a polyhedron"),
    };
    let mut compared = 0;
    for &(x, y, th) in &[
        (3.0, 1.25, 0.0),
        (12.0, 0.8, 4.0),
        (30.0, 1.7, -5.0),
        (45.0, 1.0, 180.0),
        (20.0, 1.9, 176.0),
        (50.0, 0.5, 3.0),
        (38.0, 1.3, -178.0),
        (8.0, 2.1, -4.0),
    ] {
        let pose = FramedPose::robot(x, y, th);
        let vg = model_view(&gw, &camera, pose, &t.model_lines).unwrap();
        let vh = model_view(&hw, &camera, pose, &t.model_lines).unwrap();
        let hand: Vec<&ModelLine> = vh.horizontal.iter().filter(|l| on_floor(l)).collect();
        for l in vg.horizontal.iter().filter(|l| on_floor(l)) {
            let name = &floor_names[l.source.vertex];
            if !name.starts_with('F') {
                continue; // a jamb edge
            }
            for k in 0..=10 {
                let f = k as f64 / 10.0;
                let p = [
                    l.p1.x + (l.p2.x - l.p1.x) * f,
                    l.p1.y + (l.p2.y - l.p1.y) * f,
                ];
                let d = hand
                    .iter()
                    .map(|h| to_segment(p, [h.p1.x, h.p1.y], [h.p2.x, h.p2.y]))
                    .fold(f64::MAX, f64::min);
                assert!(
                    d <= 2.0,
                    "pose {x},{y},{th}: a point of the generated {name} edge is {d:.2} px from the hand-made floor edges"
                );
                compared += 1;
            }
        }
    }
    assert!(compared > 100, "only {compared} points compared");
}

/// A box rendered in the generated world is found with the same range and
/// size as the same box rendered in the hand-made world, each within the
/// tolerances of the end-to-end tests (2% range, 1.5 cm size).
#[test]
fn a_box_in_the_generated_world_is_detected_as_in_the_hand_made_one() {
    let (gw, _) = generated_world();
    let hw = common::world();
    let camera = common::camera();
    let t = common::thresholds();
    let mut palette = common::palette();
    let hall = palette.classes["front_hall"].clone();
    palette.classes.insert("sonar_map".into(), hall);
    // The thesis's box (44 x 29.5 cm face, 30 cm deep) 5.07 m ahead of a
    // robot 0.1 m left of the corridor's centre line, in the robot frame.
    let robot = (4.0, 1.35, 0.0);
    let (bx, by) = (4.0 + 5.07 + 0.15, 1.2);
    let (w, d, h) = (0.44, 0.30, 0.295);
    let mut results = Vec::new();
    for world in [&hw, &gw] {
        let units = world.units;
        let v = world
            .frame
            .robot_to_vision(modelsight::Pose2::new(bx, by, 0.0));
        let k = units.metres();
        // Square to the corridor (robot x): its across-hall side along robot -y.
        let yaw_deg = -90.0 - world.frame.transform.rotation_deg;
        let boxes = ObstaclesFile {
            units,
            boxes: vec![BoxObstacle {
                name: "box".into(),
                class: "box".into(),
                centre: (v.x, v.y),
                size: (w / k, d / k, h / k),
                yaw_deg,
            }],
        };
        let scene = Scene::build(world);
        let rendered = scene_with_boxes(world, Some(&boxes));
        let pose = FramedPose::robot(robot.0, robot.1, robot.2);
        let body = pose.body_in_world(world).unwrap();
        let frame = render(&rendered, &camera, body, &palette, &Sensor::default());
        let setup = Setup {
            world,
            scene: &scene,
            camera: &camera,
            thresholds: &t,
            method: IsolationMethod::MultiObject,
            refine: true,
            explain: false,
        };
        let (report, _) = run_frame(&setup, pose, &frame, "box").unwrap();
        let found = &report.detections.obstacles;
        assert_eq!(found.len(), 1, "{}: {found:?}", world.name);
        let o = &found[0];
        let range = bx - d / 2.0 - robot.0;
        assert!(
            ((o.range_m - range) / range).abs() < 0.02,
            "{}: {o:?}",
            world.name
        );
        assert!((o.width_m - w).abs() < 0.015, "{}: {o:?}", world.name);
        assert!((o.height_m - h).abs() < 0.015, "{}: {o:?}", world.name);
        results.push((o.range_m, o.width_m, o.height_m));
    }
    let (a, b) = (results[0], results[1]);
    assert!((a.0 - b.0).abs() < 0.02 * a.0, "ranges {a:?} vs {b:?}");
    assert!(
        (a.1 - b.1).abs() < 0.01 && (a.2 - b.2).abs() < 0.01,
        "sizes {a:?} vs {b:?}"
    );
}
