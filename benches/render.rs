//! Shaded synthetic frame of the Spanagel world (goal: under 20 ms per 646 x 486 frame).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use modelsight::camera::Camera;
use modelsight::frames::FramedPose;
use modelsight::view::project::CameraView;
use modelsight::view::render::{
    ObstaclesFile, Palette, Sensor, rasterize, render, scene_with_boxes,
};
use modelsight::world::World;

fn bench(c: &mut Criterion) {
    let (world, _) = World::load(Path::new("worlds/spanagel-5th.ron")).expect("world");
    let (camera, _) = Camera::load(Path::new("cameras/yamabico-jvc.ron")).expect("camera");
    let palette = Palette::load(Path::new("worlds/spanagel-palette.ron")).expect("palette");
    let boxes = ObstaclesFile::load(Path::new("tests/data/boxes.ron")).expect("boxes");
    let scene = scene_with_boxes(&world, Some(&boxes));
    let body = FramedPose::vision(49.0, 100.0, 0.0)
        .body_in_world(&world)
        .expect("pose");
    c.bench_function("rasterize_down_hall", |b| {
        b.iter(|| rasterize(black_box(&scene), &CameraView::new(&camera, body)))
    });
    c.bench_function("render_down_hall", |b| {
        b.iter(|| {
            render(
                black_box(&scene),
                &camera,
                body,
                &palette,
                &Sensor::default(),
            )
        })
    });
    let sensor = Sensor {
        noise_sigma: 3.0,
        blur_sigma_px: 0.8,
        seed: 1,
    };
    c.bench_function("render_down_hall_noise_blur", |b| {
        b.iter(|| render(black_box(&scene), &camera, body, &palette, &sensor))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
