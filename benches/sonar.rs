//! `world from-sonar` at building scale (issue 10 target: 10,000 segments
//! in under 1 s): a skyline building outline of 120 bays, its walls cut into
//! overlapping noisy 0.2-1.5 m pieces, seen on two passes.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use modelsight::units::Units;
use modelsight::world::sonar::{SegmentId, SonarOptions, SonarSegment, from_sonar};

/// A small seeded generator (SplitMix64).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// Clockwise skyline: bays 4 m wide whose depths alternate 6 and 9 m.
fn outline(bays: usize) -> Vec<[f64; 2]> {
    let w = 4.0;
    let mut ccw = vec![[0.0, 0.0], [bays as f64 * w, 0.0]];
    for k in (0..bays).rev() {
        let d = if k.is_multiple_of(2) { 6.0 } else { 9.0 };
        ccw.push([(k + 1) as f64 * w, d]);
        ccw.push([k as f64 * w, d]);
    }
    ccw.reverse();
    ccw
}

fn segments(target: usize) -> Vec<SonarSegment> {
    let ring = outline(120);
    let mut rng = Rng(7);
    let mut out = Vec::new();
    'passes: loop {
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            let d = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
            let n = [-d[1], d[0]];
            let mut t = rng.uniform(0.0, 0.15);
            while t < len - 0.15 {
                let q = (t + rng.uniform(0.2, 1.5)).min(len - 0.1);
                let off = rng.uniform(-0.02, 0.02);
                let tilt = rng.uniform(-0.004, 0.004);
                let h = (q - t) / 2.0;
                let m = (t + q) / 2.0;
                let c = [a[0] + d[0] * m + n[0] * off, a[1] + d[1] * m + n[1] * off];
                let e = [d[0] - n[0] * tilt, d[1] - n[1] * tilt];
                out.push(SonarSegment {
                    a: [c[0] - e[0] * h, c[1] - e[1] * h],
                    b: [c[0] + e[0] * h, c[1] + e[1] * h],
                    weight: 1.0,
                    id: SegmentId {
                        line: out.len() + 1,
                        column: 0,
                    },
                });
                if out.len() == target {
                    break 'passes;
                }
                t = q - rng.uniform(0.0, 0.3);
            }
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let segs = segments(10_000);
    let mut o = SonarOptions::new(2.6);
    o.orthogonal = true;
    // The outline is sane: check once that it comes back whole.
    let g = from_sonar(&segs, &o, Units::M, "bench").expect("the bench outline encloses");
    assert_eq!(g.boundary.len(), outline(120).len());
    let mut group = c.benchmark_group("from_sonar");
    group.sample_size(10);
    group.bench_function("10k segments, orthogonal", |b| {
        b.iter(|| from_sonar(black_box(&segs), &o, Units::M, "bench").map(|g| g.text.len()))
    });
    o.orthogonal = false;
    group.bench_function("10k segments, free", |b| {
        b.iter(|| from_sonar(black_box(&segs), &o, Units::M, "bench").map(|g| g.text.len()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
