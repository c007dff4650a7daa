//! Hidden-line behaviours around doors, and poses that must not break the view.

mod common;
use common::{camera, thresholds, world};

use modelsight::frames::FramedPose;
use modelsight::view::scene::Scene;
use modelsight::view::{ModelLine, ModelView, model_view, visible_lines};
use modelsight::world::World;
use nalgebra::Point3;

const IN: f64 = 0.0254;

/// Spanagel vision pose in inches / degrees from +y.
fn pose(x: f64, y: f64, th: f64) -> FramedPose {
    FramedPose::vision(x, y, th)
}

/// A line's endpoints back in the vision frame, inches (the pose is a Spanagel vision pose).
fn world_pts(l: &ModelLine, p: FramedPose) -> [Point3<f64>; 2] {
    let h = (p.theta_deg + 90.0).to_radians();
    let (s, c) = h.sin_cos();
    let f = |q: &Point3<f64>| {
        Point3::new(
            p.x + (c * q.x - s * q.y) / IN,
            p.y + (s * q.x + c * q.y) / IN,
            q.z / IN,
        )
    };
    [f(&l.p1_robot), f(&l.p2_robot)]
}

fn lines(v: &ModelView) -> Vec<&ModelLine> {
    v.vertical.iter().chain(v.horizontal.iter()).collect()
}

/// Inside room 510, behind the door of its jamb (y 713.7..749.4 at x -5.3..0).
fn in_room_510(q: &Point3<f64>) -> bool {
    q.x < -5.31 && q.y > 677.0 && q.y < 784.0
}

fn open_door(w: &mut World, name: &str, deg: f64) {
    for i in w.instances.iter_mut().filter(|i| i.name == name) {
        i.rotation += deg.to_radians();
    }
}

const LOOK: (f64, f64, f64) = (80.0, 600.0, 33.0); // at door 510 from across the hall

#[test]
fn closed_door_hides_the_room_and_the_jamb_behind_it() {
    let w = world();
    let p = pose(LOOK.0, LOOK.1, LOOK.2);
    let v =
        model_view(&w, &camera(), p, &thresholds().model_lines).unwrap_or_else(|e| panic!("{e}"));
    for l in lines(&v) {
        let [a, b] = world_pts(l, p);
        assert!(
            !(in_room_510(&a) || in_room_510(&b)),
            "room line visible behind the closed door: {l:?}"
        );
    }
    // The jamb's inner far corner (-5.3, 749.4) lies behind the slab.
    let corner = lines(&v).into_iter().any(|l| {
        let [a, b] = world_pts(l, p);
        l.vertical
            && (a.x + 5.3).abs() < 1e-6
            && (a.y - 749.4).abs() < 1e-6
            && (b.z - a.z).abs() > 1.0
    });
    assert!(!corner, "the jamb corner behind the door slab is drawn");
}

#[test]
fn header_above_the_jamb_shows_its_bottom_edge() {
    let w = world();
    let c = camera();
    // Far enough back (325 in) for 84 in to be in the picture.
    let p = pose(95.0, 420.0, 17.0);
    let v = model_view(&w, &c, p, &thresholds().model_lines).unwrap_or_else(|e| panic!("{e}"));
    // The jamb ceiling H1P5 (z 84 in) meets the 102 in hall ceiling along x = 0:
    // the header's bottom edge, from (0, 713.7, 84) to (0, 749.4, 84).
    let edge = lines(&v).into_iter().find(|l| {
        let [a, b] = world_pts(l, p);
        !l.vertical
            && a.x.abs() < 1e-6
            && b.x.abs() < 1e-6
            && (a.z - 84.0).abs() < 1e-6
            && (b.z - 84.0).abs() < 1e-6
    });
    let Some(edge) = edge else {
        panic!("no header bottom edge")
    };
    let [a, b] = world_pts(edge, p);
    let (lo, hi) = (a.y.min(b.y), a.y.max(b.y));
    assert!(
        (lo - 713.7).abs() < 1e-6 && (hi - 749.4).abs() < 1e-6,
        "header edge spans {lo}..{hi}"
    );
}

#[test]
fn opening_a_door_reveals_the_room_and_changes_nothing_else() {
    let c = camera();
    let closed = world();
    let mut open = world();
    open_door(&mut open, "door510", 90.0);
    let p = pose(LOOK.0, LOOK.1, LOOK.2);
    let body = p.body_in_world(&closed).unwrap_or_else(|e| panic!("{e}"));
    let before = visible_lines(&Scene::build(&closed), &c, body);
    let after = visible_lines(&Scene::build(&open), &c, body);
    // Lines on the hall side of the wall (x >= 0) and of other instances are untouched.
    let keep = |l: &&ModelLine| {
        let [a, b] = world_pts(l, p);
        &*l.source.instance != "door510" && a.x >= -1e-6 && b.x >= -1e-6
    };
    let key = |l: &ModelLine| {
        format!(
            "{:.9} {:.9} {:.9} {:.9} {}",
            l.p1.x, l.p1.y, l.p2.x, l.p2.y, l.source.instance
        )
    };
    let mut k0: Vec<String> = before.iter().filter(keep).map(key).collect();
    let mut k1: Vec<String> = after.iter().filter(keep).map(key).collect();
    k0.sort();
    k1.sort();
    assert_eq!(k0, k1, "hall-side lines changed when a door opened");
    // The door's own lines moved.
    let door = |v: &[ModelLine]| {
        let mut d: Vec<String> = v
            .iter()
            .filter(|l| &*l.source.instance == "door510")
            .map(key)
            .collect();
        d.sort();
        d
    };
    assert_ne!(door(&before), door(&after));
    // The room appears: long lines inside room 510, and the jamb's far inner corner.
    let room_px: f64 = after
        .iter()
        .filter(|l| {
            let [a, b] = world_pts(l, p);
            in_room_510(&a) && in_room_510(&b)
        })
        .map(|l| l.length_px)
        .sum();
    assert!(
        room_px > 100.0,
        "only {room_px} px of room 510 visible through the open door"
    );
    let room_before: f64 = before
        .iter()
        .filter(|l| {
            let [a, b] = world_pts(l, p);
            in_room_510(&a) || in_room_510(&b)
        })
        .map(|l| l.length_px)
        .sum();
    assert!(
        room_before < 2.0,
        "{room_before} px of the room seen through the closed door's gaps"
    );
    let corner = after.iter().any(|l| {
        let [a, b] = world_pts(l, p);
        l.vertical
            && (a.x + 5.3).abs() < 1e-6
            && (a.y - 749.4).abs() < 1e-6
            && (b.z - a.z).abs() > 10.0
    });
    assert!(
        corner,
        "the jamb corner is still hidden after the door opened"
    );
}

#[test]
fn odd_poses_do_not_break_the_view() {
    let w = world();
    let c = camera();
    let t = thresholds().model_lines;
    let cm = 1.0 / 2.54;
    let poses = [
        pose(-500.0, 100.0, -90.0),       // outside the building, looking at it
        pose(5000.0, -3000.0, 10.0),      // far outside, looking away
        pose(98.0 - cm, 1000.0, -90.0),   // 1 cm from the right wall, facing it
        pose(cm, 1000.0, 90.0),           // 1 cm from the left wall, facing it
        pose(0.0, 1000.0, 0.0),           // camera in the wall plane
        pose(49.0, 2351.2 - cm, 0.0),     // 1 cm from the end wall
        pose(-3.55, 731.0, 90.0),         // inside a door slab's plane
        FramedPose::robot(0.0, 0.0, 0.0), // robot frame origin
    ];
    for p in poses {
        let v = model_view(&w, &c, p, &t).unwrap_or_else(|e| panic!("{p:?}: {e}"));
        for l in lines(&v) {
            assert!(
                l.p1.x.is_finite()
                    && l.p1.y.is_finite()
                    && l.p2.x.is_finite()
                    && l.p2.y.is_finite(),
                "{p:?}: {l:?}"
            );
        }
    }
    assert!(model_view(&w, &c, pose(f64::NAN, 0.0, 0.0), &t).is_err());
}

#[test]
fn robot_and_vision_frames_give_the_same_view() {
    let w = world();
    let c = camera();
    let t = thresholds().model_lines;
    // Thesis IV.A.3: vision (x, y, theta) is robot (y, 98 - x, theta) in inches.
    let v1 = model_view(&w, &c, pose(30.0, 400.0, 12.0), &t).unwrap_or_else(|e| panic!("{e}"));
    let v2 = model_view(&w, &c, FramedPose::robot(400.0 * IN, 68.0 * IN, 12.0), &t)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(v1.horizontal.len(), v2.horizontal.len());
    assert_eq!(v1.vertical.len(), v2.vertical.len());
    for (a, b) in lines(&v1).into_iter().zip(lines(&v2)) {
        assert!((a.p1.x - b.p1.x).abs() < 1e-6 && (a.p2.y - b.p2.y).abs() < 1e-6);
    }
}

proptest::proptest! {
    #![proptest_config(common::proptest_config(64))]
    /// Any pose, in the building or not: lines inside the image, at least the
    /// minimum length, ends ordered as documented.
    #[test]
    fn any_pose_gives_well_formed_lines(x in -600.0f64..800.0, y in -500.0f64..2900.0, th in -360.0f64..360.0) {
        let w = world();
        let t = thresholds().model_lines;
        let v = model_view(&w, &camera(), pose(x, y, th), &t).unwrap_or_else(|e| panic!("{e}"));
        for l in lines(&v) {
            for p in [l.p1, l.p2] {
                proptest::prop_assert!(p.x >= -1e-6 && p.x <= 646.0 + 1e-6 && p.y >= -1e-6 && p.y <= 486.0 + 1e-6);
            }
            proptest::prop_assert!(l.length_px >= t.length_min_px);
            if l.vertical {
                proptest::prop_assert!(l.p1.y <= l.p2.y);
            } else {
                proptest::prop_assert!(l.p1.x <= l.p2.x);
            }
        }
        proptest::prop_assert!(v.horizon_row >= t.horizon_default_row_px);
    }
}
