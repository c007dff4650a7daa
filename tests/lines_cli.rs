//! `modelsight lines`: batches, bad images, determinism, overlays.

use assert_cmd::Command;
use image::{GrayImage, Rgb, RgbImage};

fn rectangle(w: u32, h: u32) -> RgbImage {
    RgbImage::from_fn(w, h, |x, y| {
        if (w / 4..3 * w / 4).contains(&x) && (h / 4..3 * h / 4).contains(&y) {
            Rgb([210, 200, 190])
        } else {
            Rgb([40, 50, 60])
        }
    })
}

#[test]
fn batch_reports_bad_images_and_continues() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.png");
    rectangle(646, 486).save(&good).unwrap();
    let small = dir.path().join("small.png");
    rectangle(120, 90).save(&small).unwrap();
    let grey = dir.path().join("grey.png");
    GrayImage::new(50, 50).save(&grey).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.path().join("cut.png");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    let json = dir.path().join("out.json");
    let overlay = dir.path().join("ov.png");

    let out = Command::cargo_bin("modelsight")
        .unwrap()
        .arg("lines")
        .args([&good, &cut, &grey, &small])
        .arg("--json")
        .arg(&json)
        .arg("-o")
        .arg(&overlay)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "a bad image makes the exit code 1"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("ok   ")
            && stdout.contains("good.png: 4 lines (2 vertical, 2 horizontal, 0 diagonal)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("FAIL ") && stdout.contains("cut.png"),
        "{stdout}"
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("8-bit grey"), "{stderr}");

    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let imgs = v["images"].as_array().unwrap();
    assert_eq!(imgs.len(), 4);
    assert_eq!(imgs[0]["lines"].as_array().unwrap().len(), 4);
    assert_eq!(imgs[1]["error"]["code"], "image::decode");
    assert_eq!(imgs[2]["error"]["code"], "image::format");
    assert_eq!(imgs[3]["width"], 120);
    // A vertical line's fields, with the left edge of the rectangle at x = 646 / 4 = 161 (integer division).
    let left = imgs[0]["lines"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["orientation"] == "vertical" && l["p1"]["x"].as_f64().unwrap() < 300.0)
        .unwrap();
    assert!(
        (left["p1"]["x"].as_f64().unwrap() - 161.0).abs() < 0.1,
        "{left}"
    );
    for k in ["phi", "thickness", "length_px", "pixels"] {
        assert!(left.get(k).is_some(), "missing {k}");
    }
    // Overlays for the good images only.
    assert!(dir.path().join("ov-good.png").exists());
    assert!(dir.path().join("ov-small.png").exists());
    assert!(!dir.path().join("ov-cut.png").exists());
    let ov = image::open(dir.path().join("ov-good.png"))
        .unwrap()
        .to_rgb8();
    assert_eq!(ov.dimensions(), (646, 486));
}

#[test]
fn grey_gradient_and_edge_images() {
    let dir = tempfile::tempdir().unwrap();
    let img = dir.path().join("f.png");
    rectangle(100, 80).save(&img).unwrap();
    let (g, gr, e) = (
        dir.path().join("g.png"),
        dir.path().join("gr.png"),
        dir.path().join("e.png"),
    );
    Command::cargo_bin("modelsight")
        .unwrap()
        .arg("lines")
        .arg(&img)
        .arg("--grey")
        .arg(&g)
        .arg("--gradient")
        .arg(&gr)
        .arg("--edges")
        .arg(&e)
        .assert()
        .success();
    let g = image::open(&g).unwrap();
    assert!(matches!(g, image::DynamicImage::ImageLuma8(_)));
    // NTSC grey of (40, 50, 60): 0.299 * 40 + 0.587 * 50 + 0.114 * 60 = 48.2.
    assert_eq!(g.to_luma8().get_pixel(2, 2).0[0], 48);
    let gr = image::open(&gr).unwrap().into_luma16();
    // The rectangle's left edge (x = 25) at mid height: a step of ~154 grey levels gives 4 x 154, x 16.
    let step = (0.299 * 210.0 + 0.587 * 200.0 + 0.114 * 190.0 - 48.2f64).round();
    assert!(
        (gr.get_pixel(25, 40).0[0] as f64 - 16.0 * 4.0 * step).abs() <= 16.0 * 4.0,
        "{}",
        gr.get_pixel(25, 40).0[0]
    );
    let e = image::open(&e).unwrap().into_luma8();
    assert_eq!(e.get_pixel(25, 40).0[0], 0);
    assert_eq!(e.get_pixel(50, 40).0[0], 255);
}

#[test]
fn identical_inputs_give_byte_identical_json() {
    let dir = tempfile::tempdir().unwrap();
    let img = dir.path().join("f.png");
    rectangle(300, 200).save(&img).unwrap();
    let run = |name: &str| {
        let j = dir.path().join(name);
        Command::cargo_bin("modelsight")
            .unwrap()
            .arg("lines")
            .arg(&img)
            .arg("--json")
            .arg(&j)
            .assert()
            .success();
        std::fs::read(j).unwrap()
    };
    assert_eq!(run("a.json"), run("b.json"));
}

#[test]
fn bad_thresholds_file_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let img = dir.path().join("f.png");
    rectangle(64, 64).save(&img).unwrap();
    let t = dir.path().join("t.ron");
    std::fs::write(&t, "Thresholds(name: \"x\")").unwrap();
    let out = Command::cargo_bin("modelsight")
        .unwrap()
        .arg("lines")
        .arg(&img)
        .arg("--thresholds")
        .arg(&t)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("t.ron"));
}
