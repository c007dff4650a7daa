//! Image lines on a 646 x 486 frame (goal: under 1 ms on one core).
//!
//! The frame is synthetic and deterministic: a hallway-like scene (floor,
//! two walls, door frames, a box, a ceiling light) under uniform sensor noise
//! of +-1 grey level (sigma 0.8) and +-4 (sigma 2.6). With the thesis's C1 of
//! 7.6 grey levels, the noisier frame makes about 70% of pixels edge pixels.

use criterion::{Criterion, criterion_group, criterion_main};
use image::{Rgb, RgbImage};
use modelsight::vision::{LineExtractor, LineParams, grey};

fn frame(noise_half_range: u64) -> RgbImage {
    let mut s: u64 = 0x2545_f491_4f6c_dd1d;
    let mut noise = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        ((s >> 40) % (2 * noise_half_range + 1)) as i32 - noise_half_range as i32
    };
    RgbImage::from_fn(646, 486, |x, y| {
        let (xf, yf) = (x as f64, y as f64);
        // Floor below the horizon row 260, walls converging to (323, 200).
        let mut v: i32 = if yf > 260.0 { 90 } else { 150 };
        let left_wall = xf < 323.0 - (yf - 200.0).abs() * 2.2;
        let right_wall = xf > 323.0 + (yf - 200.0).abs() * 2.2;
        if left_wall {
            v = 120;
        }
        if right_wall {
            v = 130;
        }
        // Door frames.
        for dx in [120.0, 180.0, 470.0, 520.0] {
            if (xf - dx).abs() < 4.0 && yf > 60.0 && yf < 330.0 {
                v = 60;
            }
        }
        // A box on the floor.
        if (280.0..360.0).contains(&xf) && (300.0..360.0).contains(&yf) {
            v = 200;
        }
        // A ceiling light.
        if (290.0..356.0).contains(&xf) && (40.0..52.0).contains(&yf) {
            v = 250;
        }
        let g = (v + noise()).clamp(0, 255) as u8;
        Rgb([g, g.saturating_add(5), g.saturating_sub(5)])
    })
}

/// This process's user + system CPU time, seconds (Linux `/proc/self/stat`,
/// clock ticks of 10 ms); `None` elsewhere. On a shared, loaded machine,
/// wall time includes time spent descheduled; CPU time does not.
fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = s.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let (u, k): (f64, f64) = (f.get(11)?.parse().ok()?, f.get(12)?.parse().ok()?);
    Some((u + k) / 100.0)
}

/// CPU time per call of `f`, over enough calls for 3 s of CPU.
fn cpu_per_call(mut f: impl FnMut()) -> Option<f64> {
    let start = cpu_seconds()?;
    let mut n = 0u64;
    while cpu_seconds()? - start < 3.0 {
        for _ in 0..50 {
            f();
        }
        n += 50;
    }
    Some((cpu_seconds()? - start) / n as f64)
}

fn thresholds() -> modelsight::thresholds::Thresholds {
    // In the thesis camera's pixels.
    modelsight::thresholds::Thresholds::yamabico()
}

fn bench(c: &mut Criterion) {
    let p = LineParams::from_thresholds(&thresholds());
    let mut ex = LineExtractor::new();
    // `MODELSIGHT_BENCH_FRAMES=dir` writes the frames as PNG, for
    // `benches/lsd_compare.py` (OpenCV's LSD on the same frames).
    let dump = std::env::var_os("MODELSIGHT_BENCH_FRAMES").map(std::path::PathBuf::from);
    for noise in [1, 4] {
        let img = frame(noise);
        if let Some(d) = &dump {
            let _ = std::fs::create_dir_all(d);
            img.save(d.join(format!("noise{noise}.png")))
                .expect("write a bench frame");
        }
        let g = grey(&img);
        eprintln!(
            "synthetic frame, noise +-{noise}: {} lines",
            ex.lines(&g, &p).len()
        );
        c.bench_function(
            &format!("image_lines_646x486_noise{noise} (grey + sobel + regions + fit)"),
            |b| b.iter(|| ex.lines_rgb(std::hint::black_box(&img), &p)),
        );
        if let Some(t) = cpu_per_call(|| {
            std::hint::black_box(ex.lines_rgb(std::hint::black_box(&img), &p));
        }) {
            eprintln!(
                "cpu time per frame, image_lines noise +-{noise}: {:.3} ms",
                t * 1e3
            );
        }
        c.bench_function(&format!("lines_from_grey_646x486_noise{noise}"), |b| {
            b.iter(|| ex.lines(std::hint::black_box(&g), &p))
        });
    }
    // The thesis's comment's reading of C1 (5e6 packed, 76 grey levels), on the noisy frame.
    let p76 = LineParams {
        gradient_magnitude_min: 76.0,
        ..p
    };
    let img = frame(4);
    eprintln!(
        "synthetic frame, noise +-4, C1 = 76: {} lines",
        ex.lines_rgb(&img, &p76).len()
    );
    c.bench_function("image_lines_646x486_noise4_c1_76", |b| {
        b.iter(|| ex.lines_rgb(std::hint::black_box(&img), &p76))
    });
    // Photoreal frames of the dev set (beside the project as ../shared), when there.
    for n in ["006", "029"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../shared/dev-set/frames/{n}.png"));
        if let Ok(img) = image::open(&path) {
            let img = img.to_rgb8();
            eprintln!("dev frame {n}: {} lines", ex.lines_rgb(&img, &p).len());
            c.bench_function(&format!("noise_sigma dev {n}"), |b| {
                b.iter(|| modelsight::vision::noise_sigma(std::hint::black_box(&img)))
            });
            c.bench_function(
                &format!("image_lines dev {n} (photoreal, colour + hysteresis)"),
                |b| b.iter(|| ex.lines_rgb(std::hint::black_box(&img), &p)),
            );
            if let Some(t) = cpu_per_call(|| {
                std::hint::black_box(ex.lines_rgb(std::hint::black_box(&img), &p));
            }) {
                eprintln!("cpu time per frame, image_lines dev {n}: {:.3} ms", t * 1e3);
            }
        }
    }
    // A real photograph (York Urban, beside the project as ../shared), when
    // there: the shipped line stage and the one with the coherent regrowth
    // (`edges.coherent_split`), the thresholds adapted to its noise as
    // `modelsight lines` does.
    let york =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/york/images/P1020833.jpg");
    if let Ok(img) = image::open(&york) {
        let img = img.to_rgb8();
        let t = modelsight::thresholds::Thresholds::yamabico()
            .for_noise(modelsight::vision::noise_sigma(&img));
        let mut on = t.clone();
        on.edges.coherent_split = true;
        for (name, t) in [("shipped", t), ("coherent", on)] {
            let p = LineParams::from_thresholds(&t);
            eprintln!(
                "york P1020833 {name}: {} lines",
                ex.lines_rgb(&img, &p).len()
            );
            c.bench_function(&format!("image_lines york P1020833 {name}"), |b| {
                b.iter(|| ex.lines_rgb(std::hint::black_box(&img), &p))
            });
        }
    }
    // Decoding a JPEG frame: the strict path every frame takes (marker
    // and Huffman walk, then zune-jpeg strict) against the `image` crate's
    // lenient decoder it replaced.
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 85)
        .encode_image(&frame(4))
        .unwrap();
    c.bench_function("decode_jpeg_646x486_q85_strict", |b| {
        b.iter(|| {
            modelsight::vision::decode_rgb(std::hint::black_box(&jpeg), "bench", None).unwrap()
        })
    });
    c.bench_function("decode_jpeg_646x486_q85_walk_only", |b| {
        b.iter(|| modelsight::input::jpeg::check_structure(std::hint::black_box(&jpeg)).unwrap())
    });
    c.bench_function("decode_jpeg_646x486_q85_lenient", |b| {
        b.iter(|| image::load_from_memory(std::hint::black_box(&jpeg)).unwrap())
    });
    let img = frame(1);
    c.bench_function("grey_646x486", |b| {
        b.iter(|| grey(std::hint::black_box(&img)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
