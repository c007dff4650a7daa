//! From walls to one closed boundary: join the ends of the runs into
//! corners (extending or trimming each wall to the intersection of the two
//! lines), bridge small offsets between parallel walls, optionally close one
//! open side, and walk the joins into a single clockwise ring.

use std::collections::HashMap;

use super::input::{SegmentId, SonarSegment};
use super::merge::{Gap, Walls, dot};
use super::{SonarError, SonarOptions};
use crate::world::geometry::{self_intersection, signed_area};

/// How two wall ends were joined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Joint {
    /// The two lines meet at `at`; each wall was extended (positive) or
    /// trimmed (negative) by the given length to reach it.
    Meet {
        at: [f64; 2],
        extend_a: f64,
        extend_b: f64,
    },
    /// Two parallel walls offset by a short wall nobody mapped: from `a` on
    /// the first to `b` on the second, at right angles to both.
    Jog { a: [f64; 2], b: [f64; 2] },
    /// An open side closed by an inferred wall from `a` to `b` (`--close-max`).
    Closure { a: [f64; 2], b: [f64; 2] },
}

impl Joint {
    fn points(&self) -> Vec<[f64; 2]> {
        match *self {
            Joint::Meet { at, .. } => vec![at],
            Joint::Jog { a, b } | Joint::Closure { a, b } => vec![a, b],
        }
    }
}

/// What made one edge of the ring.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum EdgeSource {
    /// A mapped wall: index into [`Walls::runs`].
    Wall(usize),
    /// The short wall of a [`Joint::Jog`].
    Jog,
    /// The wall of a [`Joint::Closure`].
    Closure,
}

/// A doorway on an edge: from `s0` to `s1` metres from the edge's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EdgeDoorway {
    pub(crate) s0: f64,
    pub(crate) s1: f64,
    pub(crate) gap: Gap,
}

/// Edge `i` of the ring runs from `points[i]` to `points[i + 1]`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RingEdge {
    pub(crate) source: EdgeSource,
    pub(crate) doorways: Vec<EdgeDoorway>,
}

/// What made a ring vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RingCorner {
    /// The joint it belongs to (index into [`Ring::joints`]).
    pub(crate) joint: usize,
}

/// The closed boundary, clockwise seen from above, robot frame, metres.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ring {
    pub(crate) points: Vec<[f64; 2]>,
    pub(crate) corners: Vec<RingCorner>,
    pub(crate) edges: Vec<RingEdge>,
    /// Every joint, in ring order.
    pub(crate) joints: Vec<Joint>,
    /// Runs left out: too short and joined to nothing (stray echoes).
    pub(crate) dropped: Vec<usize>,
}

/// The end `side` (0: start, 1: finish) of run `r` is end `2 r + side`.
fn end_point(w: &Walls, e: usize) -> [f64; 2] {
    let r = &w.runs[e / 2];
    w.lines[r.line].at(if e & 1 == 0 { r.t0 } else { r.t1 })
}

/// The direction the wall leaves through end `e`.
fn end_out(w: &Walls, e: usize) -> [f64; 2] {
    let d = w.lines[w.runs[e / 2].line].dir;
    if e & 1 == 0 { [-d[0], -d[1]] } else { d }
}

fn end_id(w: &Walls, e: usize) -> SegmentId {
    let r = &w.runs[e / 2];
    if e & 1 == 0 { r.first } else { r.last }
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Lines closer than 30 degrees to parallel do not meet at a corner.
const MIN_CORNER_SIN: f64 = 0.5;

/// How ends `e` and `f` may be joined within `reach`, and what it costs
/// (the length of wall made up).
fn joint(
    w: &Walls,
    e: usize,
    f: usize,
    reach: f64,
    closing: bool,
    o: &SonarOptions,
) -> Option<(f64, Joint)> {
    let (re, rf) = (&w.runs[e / 2], &w.runs[f / 2]);
    let (le, lf) = (&w.lines[re.line], &w.lines[rf.line]);
    let (pe, pf) = (end_point(w, e), end_point(w, f));
    let (oe, of) = (end_out(w, e), end_out(w, f));
    // A wall may overshoot its corner a little (noise, misalignment).
    let overshoot = 2.0 * o.snap_tol;
    let s = cross(le.dir, lf.dir);
    if s.abs() >= MIN_CORNER_SIN {
        // Intersection of the two lines.
        let pe0 = le.at(0.0);
        let t = cross(sub(lf.at(0.0), pe0), lf.dir) / s;
        let at = [pe0[0] + le.dir[0] * t, pe0[1] + le.dir[1] * t];
        let (xe, xf) = (dot(sub(at, pe), oe), dot(sub(at, pf), of));
        let ok = |x: f64| x >= -overshoot && x <= reach;
        if ok(xe) && ok(xf) {
            return Some((
                xe.abs() + xf.abs(),
                Joint::Meet {
                    at,
                    extend_a: xe,
                    extend_b: xf,
                },
            ));
        }
        if closing && dist(pe, pf) <= reach {
            return Some((dist(pe, pf), Joint::Closure { a: pe, b: pf }));
        }
        return None;
    }
    let d = dist(pe, pf);
    if re.line == rf.line {
        // A hole wider than a door in one straight wall: not a wall, unless
        // closing, when the inferred wall fills it along the line (the two
        // ends facing each other across it).
        if closing && d <= reach && dot(oe, of) < 0.0 && dot(sub(pf, pe), oe) > 0.0 {
            return Some((d, Joint::Closure { a: pe, b: pf }));
        }
        return None;
    }
    if d > reach {
        return None;
    }
    if dot(oe, of) < 0.0 {
        // Parallel walls continuing one another across a short offset: a
        // jog at right angles to them, halfway between the two ends.
        let m = [(pe[0] + pf[0]) / 2.0, (pe[1] + pf[1]) / 2.0];
        let a = le.at(le.along(m));
        let b = lf.at(lf.along(m));
        // A tiny penalty so a true corner wins a tie.
        return Some((d + 1e-6, Joint::Jog { a, b }));
    }
    if closing {
        // Two parallel walls ending side by side (a corridor's open end):
        // the closing wall at right angles, level with the farther end.
        let (ae, af) = (dot(pe, oe), dot(pf, oe));
        let far = if ae >= af { pe } else { pf };
        let a = le.at(le.along(far));
        let b = lf.at(lf.along(far));
        return Some((d, Joint::Closure { a, b }));
    }
    None
}

/// Pair the run ends (cheapest joins first) among `ends`, within `reach`.
fn match_ends(
    w: &Walls,
    ends: &[usize],
    partner: &mut [Option<(usize, Joint)>],
    reach: f64,
    closing: bool,
    o: &SonarOptions,
) {
    // Ends are hashed into cells as wide as the farthest join (two walls
    // each made up by `reach`), so candidates are in the 3 x 3 cells around.
    let cell = (2.0 * reach + 4.0 * o.snap_tol).max(1e-3);
    let key = |p: [f64; 2]| ((p[0] / cell).floor() as i64, (p[1] / cell).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for &e in ends {
        grid.entry(key(end_point(w, e))).or_default().push(e);
    }
    let mut cands: Vec<(f64, usize, usize, Joint)> = Vec::new();
    for &e in ends {
        let (kx, ky) = key(end_point(w, e));
        for dx in -1..=1 {
            for dy in -1..=1 {
                let Some(list) = grid.get(&(kx + dx, ky + dy)) else {
                    continue;
                };
                for &f in list {
                    if f <= e || f / 2 == e / 2 {
                        continue;
                    }
                    if let Some((c, j)) = joint(w, e, f, reach, closing, o) {
                        cands.push((c, e, f, j));
                    }
                }
            }
        }
    }
    cands.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    for (_, e, f, j) in cands {
        if partner[e].is_none() && partner[f].is_none() {
            partner[e] = Some((f, j));
            partner[f] = Some((e, j));
        }
    }
}

/// The joint as seen leaving through end `e` (a Meet reads the same both
/// ways; a two-point joint is reversed when entered from its other side).
fn oriented(e: usize, f: usize, j: Joint) -> Joint {
    if e < f {
        return j;
    }
    match j {
        Joint::Meet {
            at,
            extend_a,
            extend_b,
        } => Joint::Meet {
            at,
            extend_a: extend_b,
            extend_b: extend_a,
        },
        Joint::Jog { a, b } => Joint::Jog { a: b, b: a },
        Joint::Closure { a, b } => Joint::Closure { a: b, b: a },
    }
}

/// A door-wide hole between two collinear walls is a doorway, unless the
/// walls of a side space start at both its edges (a bay or a side corridor
/// opening off the hall, which sonar mapped): then the hole is that space's
/// mouth, and its run is cut there so the side walls can meet it.
pub(crate) fn open_side_spaces(mut w: Walls, segs: &[SonarSegment], o: &SonarOptions) -> Walls {
    let reach = o.gap_max + 2.0 * o.snap_tol;
    let cell = reach.max(1e-3);
    let key = |p: [f64; 2]| ((p[0] / cell).floor() as i64, (p[1] / cell).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for e in 0..2 * w.runs.len() {
        grid.entry(key(end_point(&w, e))).or_default().push(e);
    }
    // Is there an end of a wall across `line` (not parallel to it) near `p`?
    let side_wall_at = |w: &Walls, r: usize, p: [f64; 2]| {
        let dir = w.lines[w.runs[r].line].dir;
        let (kx, ky) = key(p);
        (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                grid.get(&(kx + dx, ky + dy)).is_some_and(|list| {
                    list.iter().any(|&e| {
                        e / 2 != r
                            && cross(w.lines[w.runs[e / 2].line].dir, dir).abs() >= MIN_CORNER_SIN
                            && dist(end_point(w, e), p) <= reach
                    })
                })
            })
        })
    };
    let mut out = Vec::with_capacity(w.runs.len());
    for r in 0..w.runs.len() {
        let run = &w.runs[r];
        let line = &w.lines[run.line];
        let cuts: Vec<Gap> = run
            .doorways
            .iter()
            .filter(|g| side_wall_at(&w, r, line.at(g.t0)) && side_wall_at(&w, r, line.at(g.t1)))
            .copied()
            .collect();
        if cuts.is_empty() {
            out.push(run.clone());
            continue;
        }
        let mut piece = run.clone();
        for g in cuts {
            let mut rest = piece.clone();
            piece.t1 = g.t0;
            piece.last = g.before;
            piece.doorways.retain(|d| d.t1 <= g.t0);
            piece.bridged.retain(|d| d.t1 <= g.t0);
            rest.t0 = g.t1;
            rest.first = g.after;
            rest.doorways.retain(|d| d.t0 >= g.t1);
            rest.bridged.retain(|d| d.t0 >= g.t1);
            out.push(piece);
            piece = rest;
        }
        out.push(piece);
    }
    // Each piece keeps the segments that reach into it.
    for run in &mut out {
        let line = &w.lines[run.line];
        let (t0, t1) = (run.t0, run.t1);
        run.segments.retain(|&i| {
            let (a, b) = (line.along(segs[i].a), line.along(segs[i].b));
            a.max(b) > t0 && a.min(b) < t1
        });
    }
    w.runs = out;
    w
}

/// The runs' joins (`partner` of each of the `n` runs' two ends) walked
/// from each `live` run: the closed cycles, each as (run, reversed) in
/// order, and the ends of the chains that do not close.
fn walk_joins(
    partner: &[Option<(usize, Joint)>],
    n: usize,
    live: &dyn Fn(usize) -> bool,
) -> (Vec<Vec<(usize, bool)>>, Vec<usize>) {
    let mut seen = vec![false; n];
    let mut cycles: Vec<Vec<(usize, bool)>> = Vec::new();
    let mut open_ends: Vec<usize> = Vec::new();
    for start in 0..n {
        if seen[start] || !live(start) {
            continue;
        }
        // Forward from `start`, entering at its end 0.
        let mut seq = vec![(start, false)];
        seen[start] = true;
        let mut exit = 2 * start + 1;
        let closed = loop {
            let Some((f, _)) = partner[exit] else {
                open_ends.push(exit);
                break false;
            };
            let r = f / 2;
            if r == start {
                break true;
            }
            if seen[r] {
                break true; // cannot happen with a matching; stop safely
            }
            seen[r] = true;
            let reversed = f & 1 == 1;
            seq.push((r, reversed));
            exit = if reversed { 2 * r } else { 2 * r + 1 };
        };
        if closed {
            cycles.push(seq);
            continue;
        }
        // Backward from `start`'s end 0, to find the chain's other end.
        let mut back = 2 * start;
        loop {
            let Some((f, _)) = partner[back] else {
                open_ends.push(back);
                break;
            };
            let r = f / 2;
            if seen[r] {
                break;
            }
            seen[r] = true;
            back = if f & 1 == 0 { 2 * r + 1 } else { 2 * r };
        }
    }
    (cycles, open_ends)
}

/// Join the walls into one clockwise ring.
pub(crate) fn enclose(w: &Walls, o: &SonarOptions) -> Result<Ring, SonarError> {
    let n = w.runs.len();
    if n == 0 {
        return Err(SonarError::NothingLeft);
    }
    let mut partner: Vec<Option<(usize, Joint)>> = vec![None; 2 * n];
    let all: Vec<usize> = (0..2 * n).collect();
    match_ends(w, &all, &mut partner, o.gap_max, false, o);

    // Stray echoes: runs shorter than a door joined to nothing.
    let dropped: Vec<usize> = (0..n)
        .filter(|&r| {
            partner[2 * r].is_none()
                && partner[2 * r + 1].is_none()
                && w.runs[r].length() < o.door_min
        })
        .collect();
    let live = |r: usize| !dropped.contains(&r);
    if o.close_max > 0.0 {
        let open: Vec<usize> = (0..2 * n)
            .filter(|&e| partner[e].is_none() && live(e / 2))
            .collect();
        if open.len() == 2 {
            match_ends(w, &open, &mut partner, o.close_max, true, o);
        }
    }

    // Walk the joins: every live run must lie on one cycle.
    let (mut cycles, open_ends) = walk_joins(&partner, n, &live);
    if !open_ends.is_empty() {
        let ends: Vec<(SegmentId, [f64; 2])> = open_ends
            .iter()
            .map(|&e| (end_id(w, e), end_point(w, e)))
            .collect();
        let widest = if ends.len() == 2 {
            Some(dist(ends[0].1, ends[1].1))
        } else {
            None
        };
        return Err(SonarError::Open {
            ends,
            widest,
            close_max: o.close_max,
            units: crate::units::Units::M,
        });
    }
    cycles.sort_by_key(|c| std::cmp::Reverse(c.len()));
    if cycles.len() > 1 {
        let ids = cycles[1..]
            .iter()
            .flat_map(|c| c.iter().map(|&(r, _)| w.runs[r].first))
            .collect();
        return Err(SonarError::SeveralLoops {
            loops: cycles.len(),
            segments: ids,
        });
    }
    let Some(seq) = cycles.pop() else {
        return Err(SonarError::NothingLeft);
    };
    let mut ring = without_repeats(ring_of(w, &seq, &partner));
    ring.dropped = dropped;
    if ring.points.len() < 3 || signed_area(&ring.points).abs() < 1e-6 {
        return Err(SonarError::NothingLeft);
    }
    if signed_area(&ring.points) > 0.0 {
        reverse(&mut ring);
    }
    if let Some((i, j)) = self_intersection(&ring.points, 1e-9) {
        let ids = |k: usize| match ring.edges[k].source {
            EdgeSource::Wall(r) => vec![w.runs[r].first, w.runs[r].last],
            _ => Vec::new(),
        };
        let mut segments = ids(i);
        segments.extend(ids(j));
        return Err(SonarError::SelfCrossing {
            a: ring.points[i],
            b: ring.points[j],
            segments,
        });
    }
    Ok(ring)
}

/// The ring's points and edges for a cycle of runs (each with whether it is
/// walked backwards).
fn ring_of(w: &Walls, seq: &[(usize, bool)], partner: &[Option<(usize, Joint)>]) -> Ring {
    let mut points = Vec::new();
    let mut corners = Vec::new();
    let mut edges = Vec::new();
    let mut joints = Vec::new();
    let k = seq.len();
    for i in 0..k {
        let (r, rev) = seq[i];
        let exit = if rev { 2 * r } else { 2 * r + 1 };
        let Some((f, j)) = partner[exit] else {
            continue;
        };
        let j = oriented(exit, f, j);
        let ji = joints.len();
        joints.push(j);
        let pts = j.points();
        for (m, p) in pts.iter().enumerate() {
            points.push(*p);
            corners.push(RingCorner { joint: ji });
            // The edge leaving this point: inside a two-point joint, the
            // inferred wall; after the joint's last point, the next run.
            let source = if m + 1 < pts.len() {
                match j {
                    Joint::Closure { .. } => EdgeSource::Closure,
                    _ => EdgeSource::Jog,
                }
            } else {
                EdgeSource::Wall(seq[(i + 1) % k].0)
            };
            edges.push(RingEdge {
                source,
                doorways: Vec::new(),
            });
        }
    }
    // Doorways: each wall edge's doorways as distances from its start.
    let np = points.len();
    for (i, e) in edges.iter_mut().enumerate() {
        let EdgeSource::Wall(r) = e.source else {
            continue;
        };
        let run = &w.runs[r];
        let line = &w.lines[run.line];
        let (a, b) = (points[i], points[(i + 1) % np]);
        let (sa, sb) = (line.along(a), line.along(b));
        let forward = sb >= sa;
        let len = (sb - sa).abs();
        for g in &run.doorways {
            let (s0, s1) = if forward {
                (g.t0 - sa, g.t1 - sa)
            } else {
                (sa - g.t1, sa - g.t0)
            };
            if s0 > 0.0 && s1 < len {
                e.doorways.push(EdgeDoorway { s0, s1, gap: *g });
            }
        }
        e.doorways.sort_by(|a, b| a.s0.total_cmp(&b.s0));
    }
    Ring {
        points,
        corners,
        edges,
        joints,
        dropped: Vec::new(),
    }
}

/// The ring without a point that repeats the one before it (a jog of no
/// length, a corner where a wall's run vanished): the zero-length edge
/// between them goes, the next edge stays.
fn without_repeats(ring: Ring) -> Ring {
    let n = ring.points.len();
    let keep: Vec<usize> = (0..n)
        .filter(|&i| dist(ring.points[i], ring.points[(i + 1) % n]) > 1e-9)
        .collect();
    if keep.len() == n {
        return ring;
    }
    // Point i is dropped when edge i (from it to the next) has no length:
    // the next point stands in the same place and keeps its own edge.
    Ring {
        points: keep.iter().map(|&i| ring.points[i]).collect(),
        corners: keep.iter().map(|&i| ring.corners[i]).collect(),
        edges: keep.iter().map(|&i| ring.edges[i].clone()).collect(),
        joints: ring.joints,
        dropped: ring.dropped,
    }
}

/// Walk the ring the other way round.
fn reverse(ring: &mut Ring) {
    let n = ring.points.len();
    let len = |i: usize| dist(ring.points[i], ring.points[(i + 1) % n]);
    // Edge i (p_i -> p_i+1) becomes the edge from p_i+1 to p_i.
    let mut edges: Vec<RingEdge> = (0..n)
        .map(|i| {
            let l = len(i);
            let mut e = ring.edges[i].clone();
            for d in &mut e.doorways {
                (d.s0, d.s1) = (l - d.s1, l - d.s0);
            }
            e.doorways.sort_by(|a, b| a.s0.total_cmp(&b.s0));
            e
        })
        .collect();
    // New order of points: p0, p_{n-1}, ..., p1; new edge i runs from new
    // point i to new point i+1, which is old edge (n - 1 - i) reversed.
    let mut points = Vec::with_capacity(n);
    let mut corners = Vec::with_capacity(n);
    points.push(ring.points[0]);
    corners.push(ring.corners[0]);
    for i in (1..n).rev() {
        points.push(ring.points[i]);
        corners.push(ring.corners[i]);
    }
    let mut new_edges = Vec::with_capacity(n);
    for i in 0..n {
        new_edges.push(std::mem::replace(
            &mut edges[(n - 1 - i) % n],
            RingEdge {
                source: EdgeSource::Jog,
                doorways: Vec::new(),
            },
        ));
    }
    ring.points = points;
    ring.corners = corners;
    ring.edges = new_edges;
}
