//! Detection stages after image lines (classify, isolate, measure, avoid) on
//! the lines of a synthetic 646 x 486 frame with three boxes.

use criterion::{Criterion, criterion_group, criterion_main};
use image::{Rgb, RgbImage};
use modelsight::camera::Camera;
use modelsight::detect::{DetectParams, IsolationMethod, detect, robot_height_row};
use modelsight::frames::Pose2;
use modelsight::thresholds::Thresholds;
use modelsight::vision::{LineParams, image_lines};

fn camera() -> Camera {
    let text = include_str!("../cameras/yamabico-jvc.ron");
    let file: modelsight::camera::CameraFile = modelsight::config::ron_options()
        .from_str(text)
        .expect("shipped camera parses");
    modelsight::camera::build(&file, std::path::Path::new("."))
        .0
        .expect("shipped camera is valid")
}

/// Boxes as (left, right, top, bottom) pixel rectangles.
fn frame() -> RgbImage {
    let boxes = [
        (60.0, 150.0, 300.0, 400.0),
        (290.0, 350.0, 300.0, 376.0),
        (450.0, 540.0, 300.0, 352.0),
    ];
    RgbImage::from_fn(646, 486, |x, y| {
        let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
        if boxes
            .iter()
            .any(|&(l, r, t, b)| px >= l && px < r && py >= t && py < b)
        {
            Rgb([200, 190, 180])
        } else {
            Rgb([70, 75, 80])
        }
    })
}

fn bench(c: &mut Criterion) {
    let cam = camera();
    let t = Thresholds::yamabico();
    let img = frame();
    let lines = image_lines(&img, &LineParams::from_thresholds(&t));
    let rh = robot_height_row(
        &cam,
        t.obstacles.robot_height_m,
        t.obstacles.max_trusted_range_m,
    );
    for method in [IsolationMethod::MultiObject, IsolationMethod::SingleObject] {
        let p = DetectParams {
            camera: &cam,
            thresholds: &t,
            horizon_row: rh,
            floor: None,
            frame: Some(&img),
            method,
            robot_pose: Some(Pose2::IDENTITY),
            lateral_limits: None,
            explain: false,
        };
        eprintln!(
            "{method:?}: {} lines -> {} obstacles",
            lines.len(),
            detect(&lines, &[], &p).obstacles.len()
        );
        c.bench_function(&format!("detect_after_lines_{method:?}"), |b| {
            b.iter(|| detect(std::hint::black_box(&lines), &[], &p))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
