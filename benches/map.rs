//! Tracking (issue 28): the map's tracker over the frames of a run's
//! `report.json`, as `run` and `report merge` feed it (`Tracker::take_line`
//! on each frame's line), against the run's own time per frame.
//!
//! The report is made first by `modelsight run runs/hallway-demo.ron`
//! (51 frames, four boxes); `MODELSIGHT_MAP_REPORT=path/report.json` tracks
//! that report's frames as well (the long scenario's run, say). Besides
//! criterion's figures, each report's line says the run's own mean time per
//! frame (`timings.json`, when it is beside the report) and the tracking's
//! share of it.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use modelsight::map::{MapSettings, Tracker};

/// The frames of `report` as one-line JSON each, and its map settings.
fn frames(report: &Path) -> (Vec<String>, MapSettings) {
    let text = std::fs::read_to_string(report).expect("the report reads");
    let r: serde_json::Value = serde_json::from_str(&text).expect("the report is JSON");
    let settings: MapSettings = serde_json::from_value(r["settings"]["map"].clone())
        .expect("the report's settings name the map's");
    let lines = r["frames"]
        .as_array()
        .expect("frames")
        .iter()
        .map(|f| serde_json::to_string(f).expect("a frame"))
        .collect();
    (lines, settings)
}

fn track_all(lines: &[String], settings: &MapSettings) -> usize {
    let mut t = Tracker::new(settings.clone());
    for l in lines {
        t.take_line(black_box(l))
            .expect("a frame the tracker reads");
    }
    t.tracks().len()
}

/// The demo's report, made by the release binary into a temporary directory.
fn demo_report() -> PathBuf {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("modelsight-map-bench-{}", std::process::id()));
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_modelsight"))
        .current_dir(repo)
        .args([
            "run",
            "runs/hallway-demo.ron",
            "--no-html",
            "--no-annotated",
            "-o",
        ])
        .arg(&dir)
        .status()
        .expect("modelsight runs");
    assert!(status.code().is_some_and(|c| c <= 1), "the demo run failed");
    dir.join("report.json")
}

fn bench(c: &mut Criterion) {
    let demo = demo_report();
    let mut reports = vec![("demo", demo.clone())];
    if let Ok(p) = std::env::var("MODELSIGHT_MAP_REPORT") {
        reports.push(("MODELSIGHT_MAP_REPORT", PathBuf::from(p)));
    }
    for (name, report) in &reports {
        let (lines, settings) = frames(report);
        let n = lines.len();
        c.bench_function(&format!("map/track {name} ({n} frames)"), |b| {
            b.iter(|| track_all(&lines, &settings))
        });
        // What this tracker makes of the report's frames (its score, where
        // they carry truth), beside the timing.
        let mut t = Tracker::new(settings.clone());
        for l in &lines {
            t.take_line(l).expect("a frame the tracker reads");
        }
        if let Some(s) = t.score() {
            let spread = |x: &Option<modelsight::report::Spread>| {
                x.as_ref().map_or("-".to_string(), |x| {
                    format!("median {:.4} p95 {:.4} max {:.4}", x.median, x.p95, x.max)
                })
            };
            println!(
                "map/{name}: {} boxes, {} found once, {} duplicated, {} missed, {} false, \
                 {} moving as static; {} confirmed, {} gone, {} tentative, {} moving; \
                 tracks {} m, sightings {} m; 95% ellipses {:?}",
                s.boxes,
                s.found_once,
                s.duplicated,
                s.missed,
                s.false_tracks,
                s.moving_as_static,
                s.confirmed,
                s.gone,
                s.tentative,
                s.moving,
                spread(&s.position_error_m),
                spread(&s.sighting_error_m),
                s.ellipse_95
            );
            for b in &s.per_box {
                let tracks: Vec<String> = b
                    .tracks
                    .iter()
                    .map(|r| format!("{} {:?} {:?}", r.id, r.status, r.in_ellipse))
                    .collect();
                println!("map/{name}:   {}: {}", b.id, tracks.join(", "));
            }
        }
        // One more pass, timed, beside the run's own time per frame.
        let t0 = Instant::now();
        let rounds = 20;
        for _ in 0..rounds {
            black_box(track_all(&lines, &settings));
        }
        let per_frame_ms = t0.elapsed().as_secs_f64() * 1e3 / (rounds * n.max(1)) as f64;
        let run_ms = std::fs::read_to_string(report.with_file_name("timings.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|t| t["mean_ms"]["frame"].as_f64());
        match run_ms {
            Some(run) => println!(
                "map/{name}: tracking {per_frame_ms:.4} ms a frame; the run's frame {run:.1} ms \
                 (one thread): {:.3}% of it",
                100.0 * per_frame_ms / run
            ),
            None => println!("map/{name}: tracking {per_frame_ms:.4} ms a frame"),
        }
    }
    let _ = std::fs::remove_dir_all(demo.parent().expect("the report's directory"));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
