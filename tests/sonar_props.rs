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

/// The room of `widths` and `depths` (see [`skyline`]) at `origin`, with a
/// door `(width, where)` in its bottom wall, sampled from `seed`, comes back
/// in both modes: as many corners, each within the noise, and its doorway.
fn room_comes_back(
    widths: &[f64],
    depths: &[f64],
    origin: (f64, f64),
    door: Option<(f64, f64)>,
    seed: u64,
) -> Result<(), TestCaseError> {
    let ring = skyline(widths, &depths[..widths.len()], [origin.0, origin.1]);
    prop_assume!(ring.len() >= 4);
    // A door in the bottom wall (the longest straight one), away from its corners.
    let n = ring.len();
    let bottom = (0..n)
        .find(|&i| {
            (ring[i][1] - origin.1).abs() < 1e-9 && (ring[(i + 1) % n][1] - origin.1).abs() < 1e-9
        })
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
        prop_assert_eq!(
            g.boundary.len(),
            ring.len(),
            "corners {:?} vs {:?}",
            g.boundary,
            ring
        );
        // Within the noise: every piece lies within 2 cm of its wall
        // (1 cm sigma, clipped at 2 sigma) and turned up to 0.5 deg,
        // so a short wall fitted to one or two pieces can sit 2.9 cm
        // off, and a corner of two such walls 4 cm. Unsnapped, a short
        // wall's own pieces also fix its direction (see tests/sonar.rs).
        let tol = if orthogonal { 0.04 } else { 0.07 };
        for c in &ring {
            let best = g
                .boundary
                .iter()
                .map(|&p| dist(p, *c))
                .fold(f64::MAX, f64::min);
            prop_assert!(
                best < tol,
                "orthogonal {}: corner {:?} off by {}",
                orthogonal,
                c,
                best
            );
        }
        prop_assert_eq!(g.doorways.len(), doors);
    }
    Ok(())
}

proptest! {
    // 2048 cases: about 4 s of the debug build.
    #![proptest_config(common::proptest_config(2048))]

    #[test]
    fn a_rectilinear_room_comes_back(
        widths in prop::collection::vec(1.5f64..5.0, 1..5),
        depths in prop::collection::vec(2.0f64..6.0, 5),
        origin in (-50.0f64..50.0, -50.0f64..50.0),
        door in prop::option::of((0.7f64..1.2, 0.0f64..1.0)),
        seed in 0u64..1_000_000,
    ) {
        room_comes_back(&widths, &depths, origin, door, seed)?;
    }
}

proptest! {
    #![proptest_config(common::proptest_config(1024))]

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

/// Issue 32 (proptest's shrunk case, `cc 7ed29840` in
/// `sonar_props.proptest-regressions`): a 1.5 m wall at y = 4.75 m and a
/// 2.9 m one at y = 5 m, 5 m apart along x. The short wall's three pieces,
/// 2 cm off their wall either way, tilted its own fit by 2.4 deg; carried
/// 6 m along that tilt, its line passed 1.6 cm from a piece of the y = 5 m
/// wall (2.7 cm from that wall's own group), which joined it: the two walls
/// became one line at y = 4.87 m, and the world a step at x = 6.47 m that
/// is not in the room.
#[test]
fn a_short_wall_does_not_capture_a_parallel_wall_far_along_it() {
    room_comes_back(
        &[1.5, 1.5, 1.5, 2.9119595487890835],
        &[
            4.701182492155622,
            3.638461563332779,
            2.0,
            5.11936968901362,
            2.0,
        ],
        (0.0, 0.0),
        None,
        328362,
    )
    .unwrap_or_else(|e| panic!("{e}"));
}

/// The same failure unsnapped (`cc dd3eb2df`, saved by a CI run of the
/// main branch while issue 32 was open): the three pieces of the 1.7 m wall
/// at y = 5 m fitted 1.5 deg off, and a piece of the wall at y = 5.25 m,
/// 8 m along, joined them.
#[test]
fn a_short_wall_does_not_capture_a_parallel_wall_8_m_along_it() {
    room_comes_back(
        &[
            3.6965413182649325,
            1.7055950270720992,
            3.7924963356909434,
            4.680929327187971,
        ],
        &[
            5.90693393271533,
            4.967547334583159,
            3.4167531015645602,
            5.335390996606173,
            2.0,
        ],
        (0.0, 0.0),
        None,
        628800,
    )
    .unwrap_or_else(|e| panic!("{e}"));
}

/// Issue 32's second case, found by a 20,000-case sweep once the first was
/// fixed (`cc 546eb8b3`): the sampler skips a final piece shorter than 2 cm,
/// and had dropped the piece before it as an inner one, so the bottom wall
/// stopped 0.38 m short of the corner (0, 0), where 0.15 m is promised;
/// unsnapped, the corner was then 0.403 m from the wall's end, beyond
/// `--gap-max` 0.4, and the walls did not close. The sampler was wrong, not
/// from-sonar: now the last piece written always stays.
#[test]
fn the_sampler_keeps_the_last_piece_of_a_wall_before_a_sliver() {
    let (widths, depths) = (
        [2.2647526876159474, 4.286016459992671],
        [5.266693329062683, 4.35286966149649, 2.0, 2.0, 2.0],
    );
    let (w, at) = (0.9476288291081434, 0.07474885898690588);
    room_comes_back(&widths, &depths, (0.0, 0.0), Some((w, at)), 638172)
        .unwrap_or_else(|e| panic!("{e}"));
    // The bottom wall's pieces reach within the promised blind spot (and
    // the 2 cm of a skipped sliver) of the corner.
    let ring = skyline(&widths, &depths[..2], [0.0, 0.0]);
    let total = ring.iter().map(|p| p[0]).fold(0.0, f64::max);
    let s0 = 0.7 + at * (total - w - 1.4);
    let mut openings = vec![Vec::new(); ring.len()];
    let bottom = ring.iter().position(|p| *p == [total, 0.0]).unwrap();
    openings[bottom].push((s0, s0 + w));
    let segs = sample_boundary(&ring, &openings, &GENTLE, &mut Rng::new(638172));
    let nearest = segs
        .iter()
        .filter(|s| s.a[1].abs() < 0.05 && s.b[1].abs() < 0.05)
        .map(|s| s.a[0].min(s.b[0]))
        .fold(f64::MAX, f64::min);
    assert!(
        nearest < GENTLE.corner_blind + 0.02 + 1e-3,
        "the bottom wall starts at x = {nearest}"
    );
}
