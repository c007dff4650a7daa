//! Model view of the Spanagel world (goal: under 1 ms per pose on one core).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use modelsight::camera::Camera;
use modelsight::config::Document;
use modelsight::frames::FramedPose;
use modelsight::thresholds::Thresholds;
use modelsight::view::scene::Scene;
use modelsight::view::view_scene;
use modelsight::world::World;

fn bench(c: &mut Criterion) {
    let (world, _) = World::load(Path::new("worlds/spanagel-5th.ron")).expect("world");
    let (camera, _) = Camera::load(Path::new("cameras/yamabico-jvc.ron")).expect("camera");
    let t: Thresholds = Document::read(Path::new("cameras/yamabico-thresholds.ron"))
        .expect("thresholds")
        .parse::<Thresholds>()
        .expect("thresholds")
        .for_camera(&camera);
    let scene = Scene::build(&world);
    c.bench_function("scene_build_spanagel", |b| {
        b.iter(|| Scene::build(black_box(&world)))
    });
    // Down the hall from the start (the longest view), and across at a door.
    for (name, pose) in [
        ("view_down_hall", FramedPose::vision(49.0, 100.0, 0.0)),
        ("view_at_door", FramedPose::vision(80.0, 600.0, 33.0)),
    ] {
        c.bench_function(name, |b| {
            b.iter(|| {
                view_scene(black_box(&scene), &world, &camera, pose, &t.model_lines).expect("view")
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
