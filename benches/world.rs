//! Loading and validating the Spanagel world (issue 2 target: under 5 ms),
//! and exporting it (`world export`).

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
}

criterion_group!(benches, bench);
criterion_main!(benches);
