//! Pose refinement (`pipeline::refine_pose`) on frames rendered from the
//! Spanagel model: the frame is rendered at a true pose, refinement is given
//! a pose off by a known error, and must come back to the truth. Also the
//! re-projection it rests on (`detect::refine::Reprojector`) against fresh
//! model views.

mod common;

use modelsight::detect::IsolationMethod;
use modelsight::detect::refine::Reprojector;
use modelsight::frames::FramedPose;
use modelsight::frames::Pose2;
use modelsight::pipeline::{Setup, refine_pose};
use modelsight::thresholds::Thresholds;
use modelsight::view::render::{Palette, Sensor, render, scene_with_boxes};
use modelsight::view::scene::Scene;
use modelsight::view::{ModelLine, ModelView, Pixel, view_scene};
use modelsight::vision::{ImageLine, LineParams, image_lines};
use modelsight::world::World;

const INCH: f64 = 0.0254;
/// The hall's centre line (vision x, inches) and a place along it.
const CENTRE_X: f64 = 49.0;
const ALONG_Y: f64 = 100.0;

struct Fixture {
    world: World,
    scene: Scene,
    camera: modelsight::camera::Camera,
    thresholds: Thresholds,
    palette: Palette,
}

fn fixture() -> Fixture {
    let world = common::world();
    Fixture {
        scene: Scene::build(&world),
        world,
        camera: common::camera(),
        thresholds: common::thresholds(),
        palette: common::palette(),
    }
}

impl Fixture {
    fn setup(&self) -> Setup<'_> {
        Setup {
            world: &self.world,
            scene: &self.scene,
            camera: &self.camera,
            thresholds: &self.thresholds,
            method: IsolationMethod::MultiObject,
            refine: true,
            explain: false,
        }
    }

    /// Image lines of the model rendered from `truth` (sensor noise sigma 2).
    fn lines(&self, truth: FramedPose, seed: u64) -> Vec<ImageLine> {
        let body = truth.body_in_world(&self.world).unwrap();
        let frame = render(
            &scene_with_boxes(&self.world, None),
            &self.camera,
            body,
            &self.palette,
            &Sensor {
                noise_sigma: 2.0,
                blur_sigma_px: 0.0,
                seed,
            },
        );
        image_lines(&frame, &LineParams::from_thresholds(&self.thresholds))
    }

    /// `truth` moved by `err` in its own frame (forward, left in metres,
    /// heading in degrees), as a pose in the robot frame.
    fn offset(&self, truth: FramedPose, err: (f64, f64, f64)) -> FramedPose {
        let body = truth.body_in_world(&self.world).unwrap();
        let moved = body.compose(&Pose2::from_deg(err.0, err.1, err.2));
        let r = self.world.frame.vision_local_to_robot(moved);
        FramedPose::robot(r.x, r.y, r.theta_deg())
    }

    /// `pose` relative to `truth` in the truth's frame: forward, left (m), heading (deg).
    fn error(&self, truth: FramedPose, pose: FramedPose) -> (f64, f64, f64) {
        let t = truth.body_in_world(&self.world).unwrap();
        let p = pose.body_in_world(&self.world).unwrap();
        let e = t.inverse().compose(&p);
        (e.x, e.y, e.theta.to_degrees())
    }
}

/// Refine from `truth` moved by `err` and check the result: within 1 cm
/// laterally and 0.1 deg, and forward within 1 cm unless refinement held
/// forward at the given value (then it must be exactly the given value).
fn check(f: &Fixture, truth: FramedPose, err: (f64, f64, f64), seed: u64) {
    let lines = f.lines(truth, seed);
    let given = f.offset(truth, err);
    let (pose, view, r) = refine_pose(&f.setup(), given, &lines).unwrap();
    let (fwd, lat, th) = f.error(truth, pose);
    let what = format!("truth {truth:?}, error {err:?}: left ({fwd:.4}, {lat:.4}, {th:.4}), {r:?}");
    assert!(r.accepted, "{what}");
    // A forward error that refinement holds (the lines do not pin it down)
    // is absorbed partly by the lateral offset: far vertical lines shift
    // with both. Then lateral is within 1 cm plus half the held forward error.
    let held_forward = r.held.iter().any(|h| h == "forward");
    let lat_tol = if held_forward {
        0.01 + 0.5 * fwd.abs()
    } else {
        0.01
    };
    assert!(lat.abs() < lat_tol, "lateral: {what}");
    assert!(th.abs() < 0.1, "heading: {what}");
    if held_forward {
        assert!(r.correction.x == 0.0, "forward held yet moved: {what}");
    } else {
        assert!(fwd.abs() < 0.01, "forward: {what}");
    }
    assert!(r.held.iter().all(|h| h == "forward"), "{what}");
    assert!(r.agreement_refined >= r.agreement_given, "{what}");
    // The view returned is the one at the refined pose.
    let fresh = view_scene(
        &f.scene,
        &f.world,
        &f.camera,
        pose,
        &f.thresholds.model_lines,
    )
    .unwrap();
    assert_eq!(view, fresh, "{what}");
}

#[test]
fn errors_between_and_beyond_the_old_grid_are_corrected() {
    let f = fixture();
    let truth = FramedPose::vision(CENTRE_X, ALONG_Y, 0.0);
    for err in [
        (0.0, 0.037, -0.63),
        (0.025, -0.045, 0.9),
        (0.0, 0.05, -1.0),
        (0.0, -0.05, 1.0),
        (-0.03, 0.02, 0.45),
    ] {
        check(&f, truth, err, 3);
    }
}

#[test]
fn off_centre_and_turned_robots_are_refined_too() {
    let f = fixture();
    let m = 1.0 / INCH;
    // Vision headings count from the hall's axis: 0 looks down it (+y).
    for (k, (dx_m, dy_in, heading)) in [
        (0.3, 100.0, 0.0),
        (-0.5, 120.0, 3.0),
        (0.7, 90.0, -4.0),
        (-0.9, 110.0, 5.0),
        (0.6, 130.0, -5.0),
    ]
    .into_iter()
    .enumerate()
    {
        let truth = FramedPose::vision(CENTRE_X + dx_m * m, dy_in, heading);
        for err in [(0.0, 0.037, -0.63), (0.02, -0.04, 0.8)] {
            check(&f, truth, err, 20 + k as u64);
        }
    }
}

#[test]
fn with_no_lines_the_given_pose_stands() {
    let f = fixture();
    let given = FramedPose::vision(CENTRE_X + 1.3, ALONG_Y - 0.7, 0.37);
    let (pose, view, r) = refine_pose(&f.setup(), given, &[]).unwrap();
    assert_eq!(pose, given);
    assert!(!r.accepted && r.iterations == 0, "{r:?}");
    assert_eq!(r.correction, modelsight::Pose2::IDENTITY);
    let fresh = view_scene(
        &f.scene,
        &f.world,
        &f.camera,
        given,
        &f.thresholds.model_lines,
    )
    .unwrap();
    assert_eq!(view, fresh);
}

#[test]
fn refinement_is_deterministic() {
    let f = fixture();
    let truth = FramedPose::vision(CENTRE_X, ALONG_Y, 0.0);
    let lines = f.lines(truth, 5);
    let given = f.offset(truth, (0.01, -0.03, 0.7));
    let a = refine_pose(&f.setup(), given, &lines).unwrap();
    let b = refine_pose(&f.setup(), given, &lines).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.0.x.to_bits(), b.0.x.to_bits());
}

fn lines_of(v: &ModelView) -> Vec<&ModelLine> {
    v.vertical.iter().chain(&v.horizontal).collect()
}

fn perpendicular(a: Pixel, b: Pixel, p: Pixel) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    ((p.x - a.x) * dy - (p.y - a.y) * dx).abs() / dx.hypot(dy)
}

#[test]
fn reprojection_matches_fresh_model_views() {
    let f = fixture();
    let rp = Reprojector::new(&f.camera);
    for (pose, off) in [
        (
            FramedPose::vision(CENTRE_X, ALONG_Y, 0.0),
            Pose2::from_deg(0.02, -0.03, 0.5),
        ),
        (
            FramedPose::vision(CENTRE_X - 20.0, 120.0, 4.0),
            Pose2::from_deg(-0.03, 0.04, -0.8),
        ),
    ] {
        let view = view_scene(
            &f.scene,
            &f.world,
            &f.camera,
            pose,
            &f.thresholds.model_lines,
        )
        .unwrap();
        // At zero offset: the model view's own endpoints.
        for l in lines_of(&view) {
            let (a, b) = rp.line(l, Pose2::IDENTITY).unwrap();
            let d = (a.x - l.p1.x)
                .hypot(a.y - l.p1.y)
                .max((b.x - l.p2.x).hypot(b.y - l.p2.y));
            assert!(d < 1e-6, "{l:?}: {a:?} {b:?}");
        }
        // At an offset: a fresh view at the moved pose. Every fresh line lies
        // on the re-projection of the same edge (within 0.05 px); lines that
        // stay whole (the same 3-D ends, moved into the new robot frame)
        // match end for end.
        let body = pose.body_in_world(&f.world).unwrap().compose(&off);
        let r = f.world.frame.vision_local_to_robot(body);
        let moved = FramedPose::robot(r.x, r.y, r.theta_deg());
        let fresh = view_scene(
            &f.scene,
            &f.world,
            &f.camera,
            moved,
            &f.thresholds.model_lines,
        )
        .unwrap();
        let to_moved = |p: &nalgebra::Point3<f64>| {
            let (s, c) = off.theta.sin_cos();
            let (x, y) = (p.x - off.x, p.y - off.y);
            nalgebra::Point3::new(c * x + s * y, -s * x + c * y, p.z)
        };
        let old = lines_of(&view);
        let (mut whole, mut on_line) = (0, 0);
        for l in lines_of(&fresh) {
            // Old lines of the same edge whose 3-D line holds this one's ends
            // (merged horizontal lines join nearly collinear edges, and
            // need not).
            let back = |p: &nalgebra::Point3<f64>| {
                let (s, c) = off.theta.sin_cos();
                nalgebra::Point3::new(c * p.x - s * p.y + off.x, s * p.x + c * p.y + off.y, p.z)
            };
            let on_3d = |o: &ModelLine, p: &nalgebra::Point3<f64>| {
                let u = (o.p2_robot - o.p1_robot).normalize();
                let v = back(p) - o.p1_robot;
                (v - u * v.dot(&u)).norm() < 1e-6
            };
            let same: Vec<&&ModelLine> = old
                .iter()
                .filter(|o| o.source == l.source && o.vertical == l.vertical)
                .filter(|o| on_3d(o, &l.p1_robot) && on_3d(o, &l.p2_robot))
                .collect();
            let projected: Vec<(Pixel, Pixel)> =
                same.iter().filter_map(|o| rp.line(o, off)).collect();
            if projected.is_empty() {
                continue; // newly visible at the moved pose
            }
            let d = projected
                .iter()
                .map(|&(a, b)| perpendicular(a, b, l.p1).max(perpendicular(a, b, l.p2)))
                .fold(f64::INFINITY, f64::min);
            assert!(d < 0.05, "{l:?}: {d} px off its re-projected line");
            on_line += 1;
            for o in same {
                let ends_kept = (to_moved(&o.p1_robot) - l.p1_robot).norm() < 1e-9
                    && (to_moved(&o.p2_robot) - l.p2_robot).norm() < 1e-9;
                if ends_kept {
                    let (a, b) = rp.line(o, off).unwrap();
                    let e = (a.x - l.p1.x)
                        .hypot(a.y - l.p1.y)
                        .max((b.x - l.p2.x).hypot(b.y - l.p2.y));
                    assert!(e < 1e-6, "{l:?}: ends {e} px from the re-projection");
                    whole += 1;
                }
            }
        }
        assert!(
            on_line >= 50 && whole >= 20,
            "only {on_line} lines compared, {whole} whole"
        );
        assert!(whole >= 20, "only {whole} whole lines compared");
    }
}
