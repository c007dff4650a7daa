//! Sonar-like segments of a known boundary, for the from-sonar tests.

use modelsight::config::Document;
use modelsight::world::schema::{PolyhedronSpec, WorldFile};
use modelsight::world::sonar::{SegmentId, SonarSegment};

pub const IN: f64 = 0.0254;

/// SplitMix64: a small seeded generator, so the tests need no extra crate.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [a, b).
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn gauss(&mut self) -> f64 {
        let u = self.uniform(1e-12, 1.0);
        let v = self.uniform(0.0, 1.0);
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// How hostile the sampling is.
pub struct Sampling {
    pub piece: (f64, f64),
    /// Standard deviation of a piece's offset from its wall, clipped at 2 sigma.
    pub offset_sigma: f64,
    pub misalign_deg: f64,
    pub drop_prob: f64,
    /// How much of a corner sonar does not see, at most.
    pub corner_blind: f64,
}

pub const SONAR_LIKE: Sampling = Sampling {
    piece: (0.2, 1.5),
    offset_sigma: 0.015,
    misalign_deg: 0.5,
    drop_prob: 0.15,
    corner_blind: 0.15,
};

/// Pieces shorter than this are not written (sonar sees no such segment).
const SLIVER: f64 = 0.02;

/// Sonar-like segments of a closed boundary (robot frame, metres):
/// `openings[i]` are the intervals (metres from vertex i) of edge i that
/// have no wall (doorways), sampled as holes.
pub fn sample_boundary(
    ring: &[[f64; 2]],
    openings: &[Vec<(f64, f64)>],
    s: &Sampling,
    rng: &mut Rng,
) -> Vec<SonarSegment> {
    let n = ring.len();
    let mut out: Vec<([f64; 2], [f64; 2])> = Vec::new();
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let d = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        let nrm = [-d[1], d[0]];
        // The wall stretches of this edge: the edge minus its openings.
        let mut stretches = Vec::new();
        let mut t = rng.uniform(0.0, s.corner_blind);
        let mut ops = openings.get(i).cloned().unwrap_or_default();
        ops.sort_by(|x, y| x.0.total_cmp(&y.0));
        for (o0, o1) in ops {
            stretches.push((t, o0, true));
            t = o1;
        }
        stretches.push((t, len - rng.uniform(0.0, s.corner_blind), false));
        for (k, &(t0, t1, door_after)) in stretches.iter().enumerate() {
            let door_before = k > 0;
            // Pieces with overlaps; a piece is dropped only where its
            // neighbours still leave no hole wider than 0.3 m and never at a
            // door's edge (there the hole would just widen the door).
            let mut pieces = Vec::new();
            let mut p = t0;
            while p < t1 - 1e-6 {
                let q = (p + rng.uniform(s.piece.0, s.piece.1)).min(t1);
                pieces.push((p, q));
                if q >= t1 {
                    break;
                }
                p = (q - rng.uniform(0.0, 0.3)).max(p + 0.05);
            }
            // The last piece that is written: the final one can be a
            // sliver, which is not (below), and then the one before it
            // ends the stretch and must stay, or the stretch's end (a
            // corner or a door's edge) would lose up to a hole's width more
            // than the sampling promises (issue 32's second case: 0.38 m
            // of a corner unseen).
            let last = match pieces.last() {
                Some(&(p, q)) if q - p < SLIVER => pieces.len().saturating_sub(2),
                _ => pieces.len().saturating_sub(1),
            };
            let mut keep = vec![true; pieces.len()];
            for j in 0..pieces.len() {
                let at_door = (j == 0 && door_before) || (j + 1 == pieces.len() && door_after);
                // `j >= last` is tested after the draw, so that every
                // stretch without a sliver draws the same numbers as before
                // (the committed regression seeds keep their cases).
                if at_door
                    || j == 0
                    || j + 1 == pieces.len()
                    || rng.uniform(0.0, 1.0) >= s.drop_prob
                    || j >= last
                {
                    continue;
                }
                // Hole if dropped: from the previous kept piece's end to the next piece's start.
                let prev_end = (0..j).rev().find(|&m| keep[m]).map_or(t0, |m| pieces[m].1);
                let next_start = pieces[j + 1].0;
                if next_start - prev_end <= 0.3 {
                    keep[j] = false;
                }
            }
            for (j, &(p, q)) in pieces.iter().enumerate() {
                if !keep[j] || q - p < SLIVER {
                    continue;
                }
                let off = (s.offset_sigma * rng.gauss())
                    .clamp(-2.0 * s.offset_sigma, 2.0 * s.offset_sigma);
                let ang = rng.uniform(-s.misalign_deg, s.misalign_deg).to_radians();
                let m = (p + q) / 2.0;
                let (sn, cs) = ang.sin_cos();
                let dir = [d[0] * cs - nrm[0] * sn, d[1] * cs - nrm[1] * sn];
                let c = [
                    a[0] + d[0] * m + nrm[0] * off,
                    a[1] + d[1] * m + nrm[1] * off,
                ];
                let h = (q - p) / 2.0;
                out.push((
                    [c[0] - dir[0] * h, c[1] - dir[1] * h],
                    [c[0] + dir[0] * h, c[1] + dir[1] * h],
                ));
            }
        }
    }
    // A map is not ordered: shuffle (Fisher-Yates), and flip some.
    for i in (1..out.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        out.swap(i, j);
    }
    out.into_iter()
        .enumerate()
        .map(|(k, (a, b))| {
            let (a, b) = if rng.next_u64().is_multiple_of(2) {
                (a, b)
            } else {
                (b, a)
            };
            SonarSegment {
                a,
                b,
                weight: 1.0,
                id: SegmentId {
                    line: k + 2,
                    column: 0,
                },
            }
        })
        .collect()
}

/// The Spanagel hallway, from the model file: the main corridor (the main
/// ceiling's rectangle), optionally with the elevator lobby (the elevator
/// ceiling's rectangle off the corridor's side), in the vision frame
/// (inches), clockwise, and its openings: the stretches of that boundary
/// where the floor polygon leaves it for a room, alcove or stairwell, at
/// most 2 m wide. Wider stretches (the lobby's mouth, when the lobby is not
/// part of the boundary) are sampled as wall.
pub struct Hallway {
    pub ring_in: Vec<[f64; 2]>,
    pub openings_in: Vec<Vec<(f64, f64)>>,
}

pub fn spanagel() -> WorldFile {
    let doc = Document::read(&super::repo("worlds/spanagel-5th.ron")).unwrap();
    doc.parse().unwrap()
}

fn rect(w: &WorldFile, id: &str) -> ([f64; 2], [f64; 2]) {
    for p in &w.polyhedra {
        if let PolyhedronSpec::Polyhedron(p) = p {
            for g in &p.polygons {
                if g.id == id {
                    let xs = g.vertices.iter().map(|v| v.x);
                    let ys = g.vertices.iter().map(|v| v.y);
                    return (
                        [
                            xs.clone().fold(f64::MAX, f64::min),
                            ys.clone().fold(f64::MAX, f64::min),
                        ],
                        [xs.fold(f64::MIN, f64::max), ys.fold(f64::MIN, f64::max)],
                    );
                }
            }
        }
    }
    panic!("no polygon {id}");
}

pub fn hallway(with_lobby: bool) -> Hallway {
    let w = spanagel();
    let (c0, c1) = rect(&w, "H1P2"); // main ceiling: the corridor
    let (l0, l1) = rect(&w, "H1P3"); // elevator ceiling: the lobby
    let ring_in = if with_lobby {
        assert_eq!(l0[0], c1[0], "the lobby opens off the corridor's side");
        vec![
            [c0[0], c0[1]],
            [c0[0], c1[1]],
            [c1[0], c1[1]],
            [c1[0], l1[1]],
            [l1[0], l1[1]],
            [l1[0], l0[1]],
            [c1[0], l0[1]],
            [c1[0], c0[1]],
        ]
    } else {
        vec![
            [c0[0], c0[1]],
            [c0[0], c1[1]],
            [c1[0], c1[1]],
            [c1[0], c0[1]],
        ]
    };
    // The floor polygon's edges that lie on each boundary edge are wall;
    // the rest of the boundary edge is an opening.
    let floor: Vec<[f64; 2]> = w
        .polyhedra
        .iter()
        .find_map(|p| match p {
            PolyhedronSpec::Polyhedron(p) if p.class == "front_hall" => Some(p),
            _ => None,
        })
        .unwrap()
        .polygons[0]
        .vertices
        .iter()
        .map(|v| [v.x, v.y])
        .collect();
    let n = ring_in.len();
    let mut openings_in = Vec::new();
    for i in 0..n {
        let (a, b) = (ring_in[i], ring_in[(i + 1) % n]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let d = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        let mut covered: Vec<(f64, f64)> = Vec::new();
        for k in 0..floor.len() {
            let (p, q) = (floor[k], floor[(k + 1) % floor.len()]);
            let off = |x: [f64; 2]| ((x[0] - a[0]) * d[1] - (x[1] - a[1]) * d[0]).abs();
            if off(p) < 0.01 && off(q) < 0.01 {
                let tp = (p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1];
                let tq = (q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1];
                let (t0, t1) = (tp.min(tq).max(0.0), tp.max(tq).min(len));
                if t1 > t0 {
                    covered.push((t0, t1));
                }
            }
        }
        covered.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut holes = Vec::new();
        let mut t = 0.0;
        for (c0, c1) in covered {
            if c0 > t + 0.01 {
                holes.push((t, c0));
            }
            t = f64::max(t, c1);
        }
        if len > t + 0.01 {
            holes.push((t, len));
        }
        // Openings are door-wide; wider holes are the lobby's mouth (wall here).
        openings_in.push(
            holes
                .into_iter()
                .filter(|h| h.1 - h.0 <= 2.0 / IN)
                .collect(),
        );
    }
    Hallway {
        ring_in,
        openings_in,
    }
}
