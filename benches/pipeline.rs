//! The whole `detect` pipeline on one rendered 646 x 486 frame (issue 4
//! goal: under 2 ms on one core without refinement), and the floor cue
//! alone on a photoreal frame with a clear path (where it runs).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use modelsight::camera::Camera;
use modelsight::detect::{IsolationMethod, unexplained_region};
use modelsight::frames::FramedPose;
use modelsight::pipeline::{Setup, run_frame};
use modelsight::thresholds::Thresholds;
use modelsight::view::render::{ObstaclesFile, Palette, Sensor, render, scene_with_boxes};
use modelsight::view::scene::Scene;
use modelsight::world::World;

fn bench(c: &mut Criterion) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let world = World::load(&repo.join("worlds/spanagel-5th.ron"))
        .expect("world")
        .0;
    let camera = Camera::load(&repo.join("cameras/yamabico-jvc.ron"))
        .expect("camera")
        .0;
    let thresholds = Thresholds::yamabico();
    let palette = Palette::load(&repo.join("worlds/spanagel-palette.ron")).expect("palette");
    let boxes =
        ObstaclesFile::load(&repo.join("tests/data/scenarios/two-boxes.ron")).expect("boxes");
    let pose = FramedPose::vision(49.0, 100.0, 0.0);
    let body = pose.body_in_world(&world).expect("pose");
    let frame = render(
        &scene_with_boxes(&world, Some(&boxes)),
        &camera,
        body,
        &palette,
        &Sensor {
            noise_sigma: 2.0,
            blur_sigma_px: 0.0,
            seed: 7,
        },
    );
    let scene = Scene::build(&world);
    let scene = &scene;
    let setup = |refine| Setup {
        world: &world,
        scene,
        camera: &camera,
        thresholds: &thresholds,
        method: IsolationMethod::MultiObject,
        refine,
        explain: false,
    };
    let run = |c: &mut Criterion, label: &str, pose: FramedPose, frame: &image::RgbImage| {
        for (what, refine) in [("no refinement", false), ("pose refinement", true)] {
            let setup = setup(refine);
            c.bench_function(&format!("detect/run_frame{label} ({what})"), |b| {
                b.iter(|| {
                    run_frame(&setup, black_box(pose), black_box(frame), "frame")
                        .map(|(r, _)| r.detections.obstacles.len())
                })
            });
        }
    };
    run(c, "", pose, &frame);
    // A photoreal frame of the dev set (beside the project as ../shared), when
    // there, at frame 006's reported pose (truth.json, vision frame).
    if let Ok(img) = image::open(repo.join("../shared/dev-set/frames/006.png")) {
        run(
            c,
            " dev 006",
            FramedPose::vision(45.9245, 1202.3964, -1.4699),
            &img.to_rgb8(),
        );
    }
    // A clear path (a coir mat on the floor, tests/data/photoreal): the
    // floor cue runs on every frame that would say "no path alteration".
    let mat = image::open(repo.join("tests/data/photoreal/coir-mat-seed2718-017.jpg"))
        .expect("photoreal frame")
        .to_rgb8();
    let mat_pose = FramedPose::vision(48.3942, 1445.7657, 1.1784);
    run(c, " photoreal clear path", mat_pose, &mat);
    let report = run_frame(&setup(false), mat_pose, &mat, "frame")
        .expect("run_frame")
        .0;
    c.bench_function("detect/floor_cue (photoreal clear path)", |b| {
        b.iter(|| {
            unexplained_region(
                black_box(&mat),
                &report.floor_region,
                &camera,
                &thresholds,
                &[],
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
