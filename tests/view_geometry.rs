//! Analytic checks of the model view against the pinhole formulas.

mod common;
use common::{camera, thresholds, world};

use modelsight::frames::FramedPose;
use modelsight::view::scene::Scene;
use modelsight::view::{ModelLine, ModelView, model_view, visible_lines};
use modelsight::world::World;
use modelsight::world::geometry::contains;

const IN: f64 = 0.0254;

fn view(w: &World, x: f64, y: f64, th: f64) -> ModelView {
    model_view(
        w,
        &camera(),
        FramedPose::vision(x, y, th),
        &thresholds().model_lines,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn all(v: &ModelView) -> impl Iterator<Item = &ModelLine> {
    v.vertical.iter().chain(v.horizontal.iter())
}

/// Distance of point (px, py) from the infinite line through l.
fn dist(l: &ModelLine, px: f64, py: f64) -> f64 {
    let (dx, dy) = (l.p2.x - l.p1.x, l.p2.y - l.p1.y);
    ((px - l.p1.x) * dy - (py - l.p1.y) * dx).abs() / dx.hypot(dy)
}

#[test]
fn corridor_edges_converge_on_the_vanishing_point() {
    let w = world();
    let c = camera();
    let v = view(&w, 49.0, 100.0, 0.0);
    // Looking along +y from the centre line, lines parallel to the hall meet at
    // the principal point shifted up by f tan(tilt).
    let (vx, vy) = (c.cx, c.cy - c.fy * c.tilt_down.tan());
    let mut n = 0;
    for l in all(&v) {
        let d = l.p2_robot - l.p1_robot;
        // parallel to the hall: only x (forward in the robot frame) changes
        if !l.vertical && d.y.abs() < 1e-9 && d.z.abs() < 1e-9 && d.x.abs() > 0.5 {
            assert!(
                dist(l, vx, vy) < 1e-6,
                "{:?} misses the vanishing point by {}",
                l,
                dist(l, vx, vy)
            );
            n += 1;
        }
    }
    assert!(n >= 4, "only {n} lines along the hall");
    // The floor-wall edges of both walls are among them.
    let floor_wall = |x_robot_left: f64| {
        all(&v).any(|l| {
            !l.vertical
                && l.p1_robot.z.abs() < 1e-9
                && (l.p1_robot.y - x_robot_left).abs() < 1e-6
                && (l.p2_robot.x - l.p1_robot.x).abs() > 1.0
        })
    };
    // Wall x = 0 is 49 in to the left (the molding's foot is 0.2 in nearer), x = 98 is 49 in to the right.
    assert!(
        floor_wall(48.8 * IN) || floor_wall(49.0 * IN),
        "no left floor-wall edge"
    );
    assert!(
        floor_wall(-48.8 * IN) || floor_wall(-49.0 * IN),
        "no right floor-wall edge"
    );
}

#[test]
fn door_jamb_edge_lands_on_the_pinhole_column() {
    let w = world();
    let c = camera();
    // Room 510's far jamb corner: floor vertex (0, 749.4) at the hall's left wall, x = 0.
    // From (49, 100) looking along +y: forward 649.4 in, left 49 in.
    let v = view(&w, 49.0, 100.0, 0.0);
    let (fwd, left) = (649.4 * IN, 49.0 * IN);
    // Its foot on the floor, h below the camera, in the tilted optical frame:
    // x' = -left, y' = h cos(t) - fwd sin(t), z' = fwd cos(t) + h sin(t).
    let (h, t) = (c.height_m, c.tilt_down);
    let z = fwd * t.cos() + h * t.sin();
    let col = c.cx - c.fx * left / z;
    let row = c.cy + c.fy * (h * t.cos() - fwd * t.sin()) / z;
    let hit = v
        .vertical
        .iter()
        .find(|l| (l.p2.x - col).abs() < 1e-6 && (l.p2.y - row).abs() < 1e-6);
    assert!(hit.is_some(), "no vertical line ends at ({col}, {row})");
    // The image of a vertical edge leans toward the vertical vanishing point
    // (cx, cy + f / tan(t)) below the image: its top end is farther from cx.
    let l = hit.map(|l| (l.p1.x, l.p1.y)).unwrap_or_default();
    let vv = (c.cx, c.cy + c.fy / t.tan());
    let cross = (l.0 - col) * (vv.1 - row) - (l.1 - row) * (vv.0 - col);
    assert!(cross.abs() / (vv.1 - row).hypot(vv.0 - col) < 1e-6 * (l.1 - row).abs().max(1.0));
}

#[test]
fn floor_point_at_known_range_projects_to_the_range_row() {
    let w = world();
    let c = camera();
    // Looking along +y from (49, 2000): the far end wall at y = 2351.2 in, 351.2 in ahead.
    let v = view(&w, 49.0, 2000.0, 0.0);
    let row = c.row_from_range(351.2 * IN).unwrap_or(f64::NAN);
    let far = v.horizontal.iter().find(|l| {
        l.p1_robot.z.abs() < 1e-9 && (l.p1.y - row).abs() < 1e-6 && (l.p2.y - row).abs() < 1e-6
    });
    assert!(far.is_some(), "no floor line at row {row}");
}

#[test]
fn raw_lines_lie_inside_the_image() {
    let w = world();
    let c = camera();
    let scene = Scene::build(&w);
    for (x, y, th) in [
        (49.0, 100.0, 0.0),
        (20.0, 900.0, 35.0),
        (80.0, 1500.0, -60.0),
        (49.0, 2300.0, 180.0),
    ] {
        let body = FramedPose::vision(x, y, th)
            .body_in_world(&w)
            .unwrap_or_else(|e| panic!("{e}"));
        for l in visible_lines(&scene, &c, body) {
            for p in [l.p1, l.p2] {
                assert!(
                    p.x >= -1e-6 && p.x <= 646.0 + 1e-6 && p.y >= -1e-6 && p.y <= 486.0 + 1e-6,
                    "{p:?}"
                );
            }
        }
    }
}

#[test]
fn horizon_is_the_end_walls_floor_line() {
    let w = world();
    let c = camera();
    // 351.2 in before the end wall on the centre line, its floor line crosses
    // the centre of the image at the row of the range formula.
    let v = view(&w, 49.0, 2000.0, 0.0);
    let row = c.row_from_range(351.2 * IN).unwrap_or(f64::NAN);
    assert!(v.horizon_from_model);
    assert!(
        (v.horizon_row - row).abs() < 1e-6,
        "horizon {} vs {row}",
        v.horizon_row
    );
    // Facing the bare left wall from the centre line (the picture spans
    // y 1000 +- 13 in and z 24..44 in of it): no model line at all, so the
    // thesis's default row stands.
    let t = thresholds().model_lines;
    let v = view(&w, 49.0, 1000.0, 90.0);
    assert!(
        v.horizontal.is_empty() && v.vertical.is_empty(),
        "{} lines",
        v.horizontal.len() + v.vertical.len()
    );
    assert!(!v.horizon_from_model);
    assert_eq!(v.horizon_row, t.horizon_default_row_px);
}

#[test]
fn spanagel_ceiling_cells_cover_its_floor() {
    // The back-face culling of the hall's surfaces relies on it (see view::visibility).
    let scene = Scene::build(&world());
    assert_eq!(scene.spaces.len(), 1);
    assert_eq!(scene.closed_spaces(), 1);
    // Every point of the floor (sampled every 2 in, off the grid of the
    // model's coordinates) lies under some ceiling cell.
    let s = &scene.spaces[0];
    let mut holes = Vec::new();
    for yi in (-10..2360).step_by(2) {
        for xi in (-250..460).step_by(2) {
            let p = [(xi as f64 + 0.37) * IN, (yi as f64 + 0.41) * IN];
            if contains(&s.floor, p, 0.0) && !s.cells.iter().any(|(c, _)| contains(c, p, 0.0)) {
                holes.push((xi, yi));
            }
        }
    }
    assert!(
        holes.is_empty(),
        "no ceiling over {:?}",
        &holes[..holes.len().min(10)]
    );
}

#[test]
fn culling_does_not_change_what_is_visible() {
    use modelsight::view::project::CameraView;
    use modelsight::view::visibility::{Culling, Occluders};
    let w = world();
    let c = camera();
    let scene = Scene::build(&w);
    let poses = [
        (49.0, 100.0, 0.0),
        (80.0, 600.0, 33.0),
        (10.0, 1500.0, 75.0),
        (90.0, 300.0, -80.0), // towards the elevator lobby
        (49.0, 2200.0, 170.0),
        (-100.0, 730.0, -90.0),  // inside room 510, towards its door
        (-500.0, 1000.0, -90.0), // outside the building
    ];
    for (x, y, th) in poses {
        let body = FramedPose::vision(x, y, th)
            .body_in_world(&w)
            .unwrap_or_else(|e| panic!("{e}"));
        let view = CameraView::new(&c, body);
        let mut fast = Occluders::new(&scene, &view);
        let mut full = Occluders::with_culling(
            &scene,
            &view,
            Culling {
                by_bounds: false,
                back_faces: false,
            },
        );
        for e in &scene.edges {
            let (a, b) = (view.to_optical(&e.a), view.to_optical(&e.b));
            let len = (b - a).norm();
            let r1 = fast.visible_ranges(&view, &a, &b);
            let r2 = full.visible_ranges(&view, &a, &b);
            let total = |r: &[(f64, f64)]| r.iter().map(|(s, t)| t - s).sum::<f64>() * len;
            // Equal to a micrometre of edge.
            assert!(
                (total(&r1) - total(&r2)).abs() < 1e-6,
                "pose {x},{y},{th}: {:?} {r1:?} vs {r2:?}",
                e.source
            );
        }
    }
}

/// The model view from the hall's centre line with a camera mounted with
/// `roll_deg` and `yaw_deg` (tilt as the thesis's, `tilt_deg`).
fn oriented_view(
    roll_deg: f64,
    tilt_deg: f64,
    yaw_deg: f64,
) -> (modelsight::camera::Camera, ModelView) {
    let c = modelsight::camera::Camera {
        roll: roll_deg.to_radians(),
        tilt_down: tilt_deg.to_radians(),
        yaw: yaw_deg.to_radians(),
        ..camera()
    };
    let v = model_view(
        &world(),
        &c,
        FramedPose::vision(49.0, 100.0, 0.0),
        &thresholds().model_lines,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    (c, v)
}

#[test]
fn a_rolled_camera_sees_level_cross_hall_lines_tilted_by_its_roll() {
    // Roll turns the image about the principal point (fx = fy). A level line
    // across the view (constant robot x and z) is a horizontal image line
    // for an unrolled camera, whatever the tilt; rolled by +2 deg (left side
    // up, REP 103) the image turns clockwise on the screen, so the line rises
    // to the right by 2 deg: dy / dx = -tan(2 deg) (y down).
    for tilt in [1.83, 0.0] {
        let (_, level) = oriented_view(0.0, tilt, 0.0);
        let (_, rolled) = oriented_view(2.0, tilt, 0.0);
        let across = |v: &ModelView| -> Vec<f64> {
            all(v)
                .filter(|l| {
                    let d = l.p2_robot - l.p1_robot;
                    !l.vertical && d.x.abs() < 1e-9 && d.z.abs() < 1e-9 && l.length_px > 20.0
                })
                .map(|l| (l.p2.y - l.p1.y).atan2(l.p2.x - l.p1.x))
                .collect()
        };
        let (a, b) = (across(&level), across(&rolled));
        assert!(b.len() >= 4, "only {} level lines across the hall", b.len());
        for s in a {
            assert!(s.abs() < 1e-9, "unrolled: {} deg", s.to_degrees());
        }
        for s in b {
            assert!(
                (s + 2f64.to_radians()).abs() < 1e-9,
                "rolled 2 deg (tilt {tilt}): the line slopes {} deg",
                s.to_degrees()
            );
        }
    }
}

#[test]
fn a_yawed_camera_shifts_the_vanishing_point_by_fx_tan_yaw() {
    // Yaw turns the camera about the robot's vertical before it pitches (URDF
    // rpy), so the hall's direction lands at x = cx + fx tan(yaw) / cos(tilt)
    // (to the right when looking left), y unchanged at cy - fy tan(tilt). For a
    // level camera that is exactly fx tan(yaw).
    for (yaw, tilt) in [(3.0f64, 0.0f64), (3.0, 1.83), (-5.0, 1.83)] {
        let (c, v) = oriented_view(0.0, tilt, yaw);
        let (y, t) = (yaw.to_radians(), tilt.to_radians());
        let shift = c.fx * y.tan() / t.cos();
        if tilt == 0.0 {
            assert!((shift - c.fx * y.tan()).abs() < 1e-12);
        }
        let (vx, vy) = (c.cx + shift, c.cy - c.fy * t.tan());
        let mut n = 0;
        for l in all(&v) {
            let d = l.p2_robot - l.p1_robot;
            if !l.vertical && d.y.abs() < 1e-9 && d.z.abs() < 1e-9 && d.x.abs() > 0.5 {
                assert!(
                    dist(l, vx, vy) < 1e-6,
                    "yaw {yaw} tilt {tilt}: {l:?} misses ({vx}, {vy}) by {}",
                    dist(l, vx, vy)
                );
                n += 1;
            }
        }
        assert!(n >= 4, "yaw {yaw}: only {n} lines along the hall");
    }
}
