//! Loading and validating the Spanagel world (issue 2 target: under 5 ms),
//! exporting it (`world export`), and editing it as text (issue 31:
//! `world fmt`, `world plan`, `world diff`).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use modelsight::config::Document;
use modelsight::export::{Format, export};
use modelsight::world::{World, check_document, schema::WorldFile};

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/spanagel-5th.ron");
    let text = std::fs::read_to_string(&path).expect("worlds/spanagel-5th.ron");

    c.bench_function("spanagel/read+parse+validate+build", |b| {
        b.iter(|| World::load(black_box(&path)).map(|(w, _)| w.instances.len()))
    });
    c.bench_function("spanagel/parse only", |b| {
        b.iter(|| {
            modelsight::config::ron_options()
                .from_str::<WorldFile>(black_box(&text))
                .map(|w| w.polyhedra.len())
        })
    });
    c.bench_function("spanagel/span index", |b| {
        b.iter(|| {
            Document::from_text("spanagel-5th.ron", black_box(text.clone()))
                .index()
                .lookup("instances[84].rotation_deg")
        })
    });
    let doc = Document::from_text("spanagel-5th.ron", text.clone());
    c.bench_function("spanagel/parse+validate (validate command)", |b| {
        b.iter(|| check_document(black_box(&doc)).map(|(_, i)| i.len()))
    });
    let world = World::load(&path).expect("worlds/spanagel-5th.ron").0;
    c.bench_function("spanagel/export sdf", |b| {
        b.iter(|| export(black_box(&world), Format::Sdf).map(|v| v.len()))
    });
    c.bench_function("spanagel/export glb", |b| {
        b.iter(|| export(black_box(&world), Format::Glb).map(|v| v.len()))
    });
    c.bench_function("spanagel/fmt", |b| {
        b.iter(|| modelsight::world::fmt::format_text(black_box(&text)).map(|t| t.len()))
    });
    c.bench_function("spanagel/plan svg", |b| {
        b.iter(|| {
            modelsight::world::plan::Plan::new(black_box(&world), Default::default())
                .to_svg()
                .len()
        })
    });
    let file: WorldFile = doc.parse().expect("the Spanagel world parses");
    let mut copy = file.clone();
    copy.instances[3].rotation_deg = 90.0;
    c.bench_function("spanagel/diff against an edited copy", |b| {
        b.iter(|| {
            modelsight::world::diff::diff(black_box(&file), &copy, 0.001)
                .changes
                .len()
        })
    });
    // The world from-sonar makes of the bundled sonar map (as the CLI does).
    let csv = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/sonar/spanagel-hall.csv");
    let csv_doc = Document::read(&csv).expect("worlds/sonar/spanagel-hall.csv");
    use modelsight::world::sonar::{SegmentFormat, SonarOptions, from_sonar, parse_segments};
    let segs = parse_segments(&csv_doc, SegmentFormat::Csv, modelsight::units::Units::M)
        .expect("the sonar map parses");
    let mut o = SonarOptions::new(2.59);
    o.orthogonal = true;
    let sonar = from_sonar(&segs, &o, modelsight::units::Units::M, "spanagel-hall.csv")
        .expect("the sonar map makes a world");
    let sonar: WorldFile = Document::from_text("hall.ron", sonar.text)
        .parse()
        .expect("the sonar world parses");
    c.bench_function("spanagel/diff against the sonar world", |b| {
        b.iter(|| {
            modelsight::world::diff::diff(black_box(&file), &sonar, 0.03)
                .changes
                .len()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
