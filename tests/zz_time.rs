mod common;
use modelsight::detect::IsolationMethod;
use modelsight::pipeline::{Setup, refine_pose};
use modelsight::view::ViewPose;
use modelsight::view::render::{ObstaclesFile, Sensor, render, scene_with_boxes};
use modelsight::view::scene::Scene;
use modelsight::vision::{LineParams, image_lines};
#[test]
fn zz_time() {
    let world = common::world();
    let scene = Scene::build(&world);
    let camera = common::camera();
    let t = common::thresholds();
    let boxes = ObstaclesFile::load(&common::repo("tests/data/scenarios/two-boxes.ron")).unwrap();
    let pose = ViewPose::vision(49.0, 100.0, 0.0);
    let body = pose.body_in_world(&world).unwrap();
    let frame = render(
        &scene_with_boxes(&world, Some(&boxes)),
        &camera,
        body,
        &common::palette(),
        &Sensor {
            noise_sigma: 2.0,
            blur_sigma_px: 0.0,
            seed: 7,
        },
    );
    let lines = image_lines(&frame, &LineParams::from_thresholds(&t));
    let s = Setup {
        world: &world,
        scene: &scene,
        camera: &camera,
        thresholds: &t,
        method: IsolationMethod::MultiObject,
        refine: true,
    };
    for _ in 0..3 {
        let t0 = std::time::Instant::now();
        let r = refine_pose(&s, pose, &lines).unwrap();
        eprintln!(
            "TIME refine {:?} lines {} {:?}",
            t0.elapsed(),
            lines.len(),
            r.2
        );
    }
}
