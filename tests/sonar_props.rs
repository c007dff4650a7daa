//! Properties of `world from-sonar`: any axis-aligned rectilinear room,
//! sampled as sonar sees it, comes back as the same polygon within the
//! noise, with its doorways; and no input, however wrong, makes it panic.

mod common;
use common::sonar::{Rng, Sampling, sample_boundary};

use modelsight::config::Document;
use modelsight::units::Units;
use modelsight::world::sonar::{
    SegmentFormat, SegmentId, SonarOptions, SonarSegment, from_sonar, parse_segments,
};
use proptest::prelude::*;

/// A "skyline" room: columns side by side on the x axis, each with its own
/// depth; neighbouring depths differ by at least 1 m (or the columns merge),
/// so every wall is long enough for sonar to see. Depths are on a 0.25 m
/// grid: two walls of one orientation are collinear or clearly apart (two
/// walls offset by about the distance tolerance are one wall or two at the
/// noise's whim, for any method). Clockwise seen from
/// above, robot frame, metres, shifted by `origin`.
fn skyline(widths: &[f64], depths: &[f64], origin: [f64; 2]) -> Vec<[f64; 2]> {
    let mut cols: Vec<(f64, f64)> = Vec::new();
    for (&w, &d) in widths.iter().zip(depths) {
        let d = (d * 4.0).round() / 4.0;
        match cols.last_mut() {
            Some(last) if (last.1 - d).abs() < 1.0 => last.0 += w,
            _ => cols.push((w, d)),
        }
    }
    // Counter-clockwise first: along the bottom, up and over the steps.
    let total: f64 = cols.iter().map(|c| c.0).sum();
    let mut ccw = vec![[0.0, 0.0], [total, 0.0]];
    let mut x = total;
    for &(w, d) in cols.iter().rev() {
        ccw.push([x, d]);
        x -= w;
        ccw.push([x, d]);
    }
    // No repeated points (there are none, but be safe).
    let mut pts: Vec<[f64; 2]> = Vec::new();
    for p in ccw {
        if pts.last() != Some(&p) {
            pts.push(p);
        }
    }
    pts.reverse(); // clockwise
    pts.iter()
        .map(|p| [p[0] + origin[0], p[1] + origin[1]])
        .collect()
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

const GENTLE: Sampling = Sampling {
    piece: (0.2, 1.5),
    offset_sigma: 0.01,
    misalign_deg: 0.5,
    drop_prob: 0.15,
    corner_blind: 0.15,
};

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(96),
        ..ProptestConfig::default()
    })]

    #[test]
    fn a_rectilinear_room_comes_back(
        widths in prop::collection::vec(1.5f64..5.0, 1..5),
        depths in prop::collection::vec(2.0f64..6.0, 5),
        origin in (-50.0f64..50.0, -50.0f64..50.0),
        door in prop::option::of((0.7f64..1.2, 0.0f64..1.0)),
        seed in 0u64..1_000_000,
    ) {
        let ring = skyline(&widths, &depths[..widths.len()], [origin.0, origin.1]);
        let origin = (origin.0, origin.1);
        prop_assume!(ring.len() >= 4);
        // A door in the bottom wall (the longest straight one), away from its corners.
        let n = ring.len();
        let bottom = (0..n)
            .find(|&i| (ring[i][1] - origin.1).abs() < 1e-9 && (ring[(i + 1) % n][1] - origin.1).abs() < 1e-9)
            .unwrap();
        let blen = dist(ring[bottom], ring[(bottom + 1) % n]);
        let mut openings = vec![Vec::new(); n];
        if let Some((w, at)) = door
            && blen > w + 1.5
        {
            let s0 = 0.7 + at * (blen - w - 1.4);
            openings[bottom].push((s0, s0 + w));
        }
        let doors = openings[bottom].len();
        let mut rng = Rng::new(seed);
        let segs = sample_boundary(&ring, &openings, &GENTLE, &mut rng);
        for orthogonal in [true, false] {
            let mut o = SonarOptions::new(2.6);
            o.orthogonal = orthogonal;
            let g = from_sonar(&segs, &o, Units::M, "room.csv")
                .map_err(|e| TestCaseError::fail(format!("orthogonal {orthogonal}: {e}")))?;
            prop_assert_eq!(g.boundary.len(), ring.len(), "corners {:?} vs {:?}", g.boundary, ring);
            // Within the noise: every piece lies within 2 cm of its wall
            // (1 cm sigma, clipped at 2 sigma) and turned up to 0.5 deg,
            // so a short wall fitted to one or two pieces can sit 2.9 cm
            // off, and a corner of two such walls 4 cm. Unsnapped, a short
            // wall's own pieces also fix its direction (see tests/sonar.rs).
            let tol = if orthogonal { 0.04 } else { 0.07 };
            for c in &ring {
                let best = g.boundary.iter().map(|&p| dist(p, *c)).fold(f64::MAX, f64::min);
                prop_assert!(best < tol, "orthogonal {}: corner {:?} off by {}", orthogonal, c, best);
            }
            prop_assert_eq!(g.doorways.len(), doors);
        }
    }

    #[test]
    fn any_segments_never_panic(
        raw in prop::collection::vec(
            (prop_oneof![-3i32..3, -300i32..300], prop_oneof![-3i32..3, -300i32..300],
             prop_oneof![-3i32..3, -300i32..300], prop_oneof![-3i32..3, -300i32..300],
             prop_oneof![Just(1.0f64), 0.01f64..10.0]),
            0..60),
        scale in prop_oneof![Just(0.5f64), Just(0.013), 0.001f64..3.0],
        orthogonal in any::<bool>(),
        close_max in prop_oneof![Just(0.0f64), 0.1f64..20.0],
        gap_max in 0.0f64..0.5,
    ) {
        let segs: Vec<SonarSegment> = raw
            .iter()
            .enumerate()
            .map(|(k, &(a, b, c, d, w))| SonarSegment {
                a: [a as f64 * scale, b as f64 * scale],
                b: [c as f64 * scale, d as f64 * scale],
                weight: w,
                id: SegmentId { line: k + 1, column: 0 },
            })
            .collect();
        let mut o = SonarOptions::new(2.6);
        o.orthogonal = orthogonal;
        o.close_max = close_max;
        o.gap_max = gap_max;
        // Ok or a typed error; a world that comes back has been validated.
        if let Ok(g) = from_sonar(&segs, &o, Units::M, "any.csv") {
            prop_assert!(g.boundary.len() >= 3);
        }
    }

    #[test]
    fn any_text_never_panics(text in "(?s).{0,400}", fmt in 0usize..3) {
        let format = [SegmentFormat::Csv, SegmentFormat::Ron, SegmentFormat::Json][fmt];
        let doc = Document::from_text("any", text);
        let _ = parse_segments(&doc, format, Units::Inch);
    }
}
