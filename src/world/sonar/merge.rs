//! From noisy sonar segments to walls: group the segments that lie on one
//! line, fit each line by weighted moments (the robot's own line fitting:
//! every segment a uniform rod whose mass is its length times its weight),
//! optionally snap the lines to one orthogonal grid, and split each line
//! into runs along it, bridging small holes and marking doorways.

use super::SonarOptions;
use super::input::{SegmentId, SonarSegment};

/// A fitted wall line: points `p` with `normal . p = offset`, running along `dir`.
#[derive(Debug, Clone)]
pub(crate) struct Line {
    pub(crate) dir: [f64; 2],
    pub(crate) normal: [f64; 2],
    pub(crate) offset: f64,
    /// Indices of the segments on it.
    pub(crate) segments: Vec<usize>,
    /// How far the snap turned the moment fit, degrees (orthogonal mode).
    pub(crate) snapped_deg: Option<f64>,
}

impl Line {
    pub(crate) fn at(&self, t: f64) -> [f64; 2] {
        [
            self.normal[0] * self.offset + self.dir[0] * t,
            self.normal[1] * self.offset + self.dir[1] * t,
        ]
    }

    pub(crate) fn along(&self, p: [f64; 2]) -> f64 {
        dot(self.dir, p)
    }

    pub(crate) fn distance(&self, p: [f64; 2]) -> f64 {
        dot(self.normal, p) - self.offset
    }
}

/// A hole between two covered stretches of a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Gap {
    pub(crate) t0: f64,
    pub(crate) t1: f64,
    /// The segments ending before and starting after it.
    pub(crate) before: SegmentId,
    pub(crate) after: SegmentId,
}

impl Gap {
    pub(crate) fn width(&self) -> f64 {
        self.t1 - self.t0
    }
}

/// A continuous stretch of wall on one line: covered by segments but for
/// bridged holes and doorways.
#[derive(Debug, Clone)]
pub(crate) struct Run {
    pub(crate) line: usize,
    pub(crate) t0: f64,
    pub(crate) t1: f64,
    /// Indices of its segments, in order along the line.
    pub(crate) segments: Vec<usize>,
    pub(crate) doorways: Vec<Gap>,
    /// Holes narrower than a door, filled in as wall.
    pub(crate) bridged: Vec<Gap>,
    /// The segments that reach its two ends.
    pub(crate) first: SegmentId,
    pub(crate) last: SegmentId,
}

impl Run {
    pub(crate) fn length(&self) -> f64 {
        self.t1 - self.t0
    }
}

/// The walls found, and how the grid was chosen.
#[derive(Debug, Clone)]
pub(crate) struct Walls {
    pub(crate) lines: Vec<Line>,
    pub(crate) runs: Vec<Run>,
    /// The dominant wall direction, radians in (-pi/4, pi/4] (orthogonal
    /// mode) or the heaviest line's direction in [0, pi).
    pub(crate) grid: f64,
    /// Segments kept off the grid in orthogonal mode (too far from both axes).
    pub(crate) off_grid: Vec<usize>,
}

pub(super) fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn unit(theta: f64) -> [f64; 2] {
    [theta.cos(), theta.sin()]
}

/// Mass and moments of a set of segments (uniform rods).
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    m: f64,
    sx: f64,
    sy: f64,
    sxx: f64,
    syy: f64,
    sxy: f64,
}

impl Moments {
    fn add(&mut self, s: &SonarSegment) {
        let len = s.length();
        let m = len * s.weight;
        let (cx, cy) = ((s.a[0] + s.b[0]) / 2.0, (s.a[1] + s.b[1]) / 2.0);
        let (dx, dy) = ((s.b[0] - s.a[0]) / len, (s.b[1] - s.a[1]) / len);
        let k = len * len / 12.0;
        self.m += m;
        self.sx += m * cx;
        self.sy += m * cy;
        self.sxx += m * (cx * cx + k * dx * dx);
        self.syy += m * (cy * cy + k * dy * dy);
        self.sxy += m * (cx * cy + k * dx * dy);
    }

    fn merge(&mut self, o: &Moments) {
        self.m += o.m;
        self.sx += o.sx;
        self.sy += o.sy;
        self.sxx += o.sxx;
        self.syy += o.syy;
        self.sxy += o.sxy;
    }

    fn centroid(&self) -> [f64; 2] {
        [self.sx / self.m, self.sy / self.m]
    }

    /// Direction of the principal axis, radians in [0, pi).
    fn direction(&self) -> f64 {
        let [cx, cy] = self.centroid();
        let a = self.sxx / self.m - cx * cx;
        let b = self.syy / self.m - cy * cy;
        let c = self.sxy / self.m - cx * cy;
        let t = 0.5 * (2.0 * c).atan2(a - b);
        t.rem_euclid(std::f64::consts::PI)
    }

    /// Spread along the principal axis (the second moment's larger root), metres^2.
    fn major_variance(&self) -> f64 {
        let [cx, cy] = self.centroid();
        let a = self.sxx / self.m - cx * cx;
        let b = self.syy / self.m - cy * cy;
        let c = self.sxy / self.m - cx * cy;
        0.5 * (a + b) + (0.25 * (a - b) * (a - b) + c * c).sqrt()
    }
}

fn seg_angle(s: &SonarSegment) -> f64 {
    (s.b[1] - s.a[1])
        .atan2(s.b[0] - s.a[0])
        .rem_euclid(std::f64::consts::PI)
}

fn mid(s: &SonarSegment) -> [f64; 2] {
    [(s.a[0] + s.b[0]) / 2.0, (s.a[1] + s.b[1]) / 2.0]
}

/// Signed difference of two line directions, wrapped to (-pi/2, pi/2].
fn dir_diff(a: f64, b: f64) -> f64 {
    use std::f64::consts::PI;
    let mut d = (a - b).rem_euclid(PI);
    if d > PI / 2.0 {
        d -= PI;
    }
    d
}

/// How far a segment's direction may stray from a line's: the angle
/// tolerance, or more for a short segment whose ends are within the distance
/// tolerance of a line in any case.
fn angle_tol(s: &SonarSegment, o: &SonarOptions) -> f64 {
    o.angle_tol_deg
        .to_radians()
        .max((2.0 * o.snap_tol / s.length()).atan())
}

/// Group, fit, snap and split. `segs` are in metres.
pub(crate) fn walls(segs: &[SonarSegment], o: &SonarOptions) -> Walls {
    let grid = dominant_direction(segs);
    let (class_of, class_dir, off_grid) = direction_classes(segs, grid, o);
    let classes = class_spreads(segs, &class_of, &class_dir, o.orthogonal);
    let lines = class_lines(segs, &classes, &class_of, o);
    let grid = regrid(segs, &lines, grid, o);
    let lines = snap_to_grid(segs, lines, grid, o);
    let runs = split_runs(&lines, segs, o);
    Walls {
        lines,
        runs,
        grid,
        off_grid,
    }
}

/// A line of a direction class before snapping: its class, the line, its
/// segments (in order), and its own direction.
type ClassLine = (usize, Line, Vec<usize>, f64);

/// The dominant direction: the mass-weighted circular mean of 4 x angle
/// (walls at right angles vote together).
fn dominant_direction(segs: &[SonarSegment]) -> f64 {
    let (mut s4, mut c4) = (0.0, 0.0);
    for s in segs {
        let m = s.length() * s.weight;
        let a = 4.0 * seg_angle(s);
        s4 += m * a.sin();
        c4 += m * a.cos();
    }
    s4.atan2(c4) / 4.0
}

/// Direction classes: 0 and 1 are the grid's two axes (orthogonal mode);
/// the others collect segments by direction. Each segment's class, the
/// classes' directions, and the segments off the grid (orthogonal mode).
fn direction_classes(
    segs: &[SonarSegment],
    grid: f64,
    o: &SonarOptions,
) -> (Vec<usize>, Vec<f64>, Vec<usize>) {
    use std::f64::consts::{FRAC_PI_2, PI};
    let mut class_of = vec![usize::MAX; segs.len()];
    let mut class_dir: Vec<f64> = Vec::new();
    let mut off_grid = Vec::new();
    if o.orthogonal {
        class_dir = vec![grid.rem_euclid(PI), (grid + FRAC_PI_2).rem_euclid(PI)];
        for (i, s) in segs.iter().enumerate() {
            let a = seg_angle(s);
            let tol = angle_tol(s, o);
            if let Some(k) = (0..2).find(|&k| dir_diff(a, class_dir[k]).abs() <= tol) {
                class_of[i] = k;
            } else {
                off_grid.push(i);
            }
        }
    }
    // The rest: heaviest first, each into the first class near enough.
    let mut free: Vec<usize> = (0..segs.len())
        .filter(|&i| class_of[i] == usize::MAX)
        .collect();
    free.sort_by(|&a, &b| {
        let (ma, mb) = (
            segs[a].length() * segs[a].weight,
            segs[b].length() * segs[b].weight,
        );
        mb.total_cmp(&ma).then(a.cmp(&b))
    });
    let first_free = class_dir.len();
    let mut sums: Vec<(f64, f64)> = Vec::new();
    for &i in &free {
        let a = seg_angle(&segs[i]);
        let tol = angle_tol(&segs[i], o);
        let m = segs[i].length() * segs[i].weight;
        let k = (first_free..class_dir.len()).find(|&k| dir_diff(a, class_dir[k]).abs() <= tol);
        let k = k.unwrap_or_else(|| {
            class_dir.push(a);
            sums.push((0.0, 0.0));
            class_dir.len() - 1
        });
        class_of[i] = k;
        let (ss, cc) = &mut sums[k - first_free];
        *ss += m * (2.0 * a).sin();
        *cc += m * (2.0 * a).cos();
        class_dir[k] = (ss.atan2(*cc) / 2.0).rem_euclid(PI);
    }

    (class_of, class_dir, off_grid)
}

/// Lines within each class, grown in order along the class direction.
fn class_lines(
    segs: &[SonarSegment],
    classes: &[Class],
    class_of: &[usize],
    o: &SonarOptions,
) -> Vec<ClassLine> {
    let mut lines = Vec::new();
    for (k, class) in classes.iter().enumerate() {
        let theta = class.dir;
        let mut members: Vec<usize> = (0..segs.len()).filter(|&i| class_of[i] == k).collect();
        if members.is_empty() {
            continue;
        }
        let d = unit(theta);
        members.sort_by(|&a, &b| {
            dot(d, mid(&segs[a]))
                .total_cmp(&dot(d, mid(&segs[b])))
                .then(a.cmp(&b))
        });
        let mut groups: Vec<Group> = Vec::new();
        for &i in &members {
            let s = &segs[i];
            let best = groups
                .iter()
                .enumerate()
                .filter_map(|(g, group)| {
                    // The segment's middle: its ends stray further with
                    // its misalignment, which the class already bounds.
                    let e = group.line.distance(mid(s)).abs();
                    (e <= o.snap_tol).then_some((e, g))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            match best {
                Some((_, g)) => groups[g].add(segs, &[i], class, o.snap_tol),
                None => groups.push(Group::new(segs, i, class, o.snap_tol)),
            }
        }
        // Groups that ended up on one line (a noisy first piece can start a
        // second group beside the first).
        while let Some((g, h)) = coinciding_pair(&groups, class, segs, o.snap_tol) {
            let other = groups.swap_remove(h);
            groups[g].add(segs, &other.segments, class, o.snap_tol);
        }
        for Group {
            mo,
            segments: mut idx,
            ..
        } in groups
        {
            idx.sort_unstable();
            let dir = mo.direction();
            let l = line_through(&mo, dir);
            lines.push((k, l, idx, dir));
        }
    }
    lines
}

/// The grid again. Orthogonal mode: re-estimated from the long lines
/// themselves (their positions fix their direction far better than the
/// pieces' own angles); otherwise the direction of the line with the most
/// segment length.
fn regrid(segs: &[SonarSegment], lines: &[ClassLine], mut grid: f64, o: &SonarOptions) -> f64 {
    if o.orthogonal {
        let (mut s4, mut c4) = (0.0, 0.0);
        for (k, _, idx, dir) in lines {
            if *k > 1 {
                continue;
            }
            let mut mo = Moments::default();
            idx.iter().for_each(|&i| mo.add(&segs[i]));
            // Weight by mass x length^2: the direction's precision grows with both.
            let w = mo.m * mo.major_variance();
            s4 += w * (4.0 * dir).sin();
            c4 += w * (4.0 * dir).cos();
        }
        if s4 != 0.0 || c4 != 0.0 {
            grid = s4.atan2(c4) / 4.0;
        }
    } else if let Some((_, _, _, dir)) = lines.iter().max_by(|a, b| {
        let m = |idx: &Vec<usize>| idx.iter().map(|&i| segs[i].length()).sum::<f64>();
        m(&a.2).total_cmp(&m(&b.2))
    }) {
        grid = *dir;
    }
    grid
}

/// Every grid line snapped to the grid (orthogonal mode); the others keep
/// their own direction.
fn snap_to_grid(
    segs: &[SonarSegment],
    lines: Vec<ClassLine>,
    grid: f64,
    o: &SonarOptions,
) -> Vec<Line> {
    use std::f64::consts::{FRAC_PI_2, PI};
    lines
        .into_iter()
        .map(|(k, l, idx, dir)| {
            if o.orthogonal && k <= 1 {
                let snapped = (grid + k as f64 * FRAC_PI_2).rem_euclid(PI);
                let mut mo = Moments::default();
                idx.iter().for_each(|&i| mo.add(&segs[i]));
                let mut l = line_through(&mo, snapped);
                l.segments = idx;
                l.snapped_deg = Some(dir_diff(dir, snapped).to_degrees());
                l
            } else {
                Line { segments: idx, ..l }
            }
        })
        .collect()
}

/// A direction class as grouping sees it: its direction, and how far the
/// direction of one of its walls may stray from it (a variance, rad^2).
#[derive(Debug, Clone, Copy)]
struct Class {
    dir: f64,
    spread: f64,
}

/// Mass-weighted deviations of segment directions from a class's direction.
#[derive(Debug, Clone, Copy, Default)]
struct Deviations {
    m: f64,
    m2: f64,
    md2: f64,
}

impl Deviations {
    fn add(&mut self, m: f64, d: f64) {
        self.m += m;
        self.m2 += m * m;
        self.md2 += m * d * d;
    }

    fn merge(&mut self, o: &Deviations) {
        self.m += o.m;
        self.m2 += o.m2;
        self.md2 += o.md2;
    }

    /// Their variance, rad^2.
    fn variance(&self) -> f64 {
        if self.m > 0.0 { self.md2 / self.m } else { 0.0 }
    }

    /// The variance of their weighted mean: the variance over the
    /// effective number of segments, (sum m)^2 / sum m^2.
    fn variance_of_mean(&self) -> f64 {
        if self.m > 0.0 {
            self.variance() * self.m2 / (self.m * self.m)
        } else {
            0.0
        }
    }
}

/// Each class's direction and spread, from the directions of its segments.
/// A grid axis (orthogonal mode) is the mean of the pieces of both axes,
/// and every wall on it will be snapped to it: its spread is that mean's
/// variance. A free class holds walls that need not be parallel: its spread
/// is the pieces' variance itself (as if all of it were the walls').
fn class_spreads(
    segs: &[SonarSegment],
    class_of: &[usize],
    class_dir: &[f64],
    orthogonal: bool,
) -> Vec<Class> {
    let mut dev = vec![Deviations::default(); class_dir.len()];
    for (i, s) in segs.iter().enumerate() {
        let k = class_of[i];
        dev[k].add(s.length() * s.weight, dir_diff(seg_angle(s), class_dir[k]));
    }
    let mut axes = Deviations::default();
    if orthogonal {
        axes.merge(&dev[0]);
        axes.merge(&dev[1]);
    }
    class_dir
        .iter()
        .enumerate()
        .map(|(k, &dir)| Class {
            dir,
            spread: if orthogonal && k <= 1 {
                axes.variance_of_mean()
            } else {
                dev[k].variance()
            },
        })
        .collect()
}

/// The line a group of `n` segments has so far: through its centroid, along
/// its own moment fit and its class's direction, each weighted by how well
/// it is known (inverse variance). The line is carried far beyond the group
/// (the next piece of its wall may lie across a doorway or a side
/// corridor), so its direction matters. A short group's own fit is poor:
/// in issue 32 three pieces of a 1.5 m wall, 2 cm off it either way, fitted
/// 2.4 deg off; carried 6 m on, that line had risen 25 cm, onto the
/// parallel wall at y = 5 m, one of whose pieces joined it (nearer to it
/// than to its own wall's group): the two walls became one line and the
/// world got a step. The class's direction, the mean of many pieces, is better until a
/// wall is tens of metres long, where its own fit takes over (the first
/// grid estimate is centimetres off over the Spanagel hall's 60 m).
fn provisional_line(mo: &Moments, n: usize, class: &Class, snap_tol: f64) -> Line {
    // The fit's direction variance: offset noise (a piece lies within the
    // tolerance of its wall: half of it as one sigma) over the group's
    // spread along the line (a regression slope's variance).
    let noise = snap_tol / 2.0;
    let own = noise * noise / (n as f64 * mo.major_variance());
    let w = if class.spread + own > 0.0 {
        class.spread / (class.spread + own)
    } else {
        0.0
    };
    line_through(mo, class.dir + w * dir_diff(mo.direction(), class.dir))
}

/// Segments on one line so far, while grouping: their moments, and the
/// line they give (kept, as every segment of the class is tested against
/// every group's line).
struct Group {
    mo: Moments,
    segments: Vec<usize>,
    line: Line,
}

impl Group {
    fn new(segs: &[SonarSegment], i: usize, class: &Class, snap_tol: f64) -> Group {
        let mut mo = Moments::default();
        mo.add(&segs[i]);
        Group {
            line: provisional_line(&mo, 1, class, snap_tol),
            mo,
            segments: vec![i],
        }
    }

    fn add(&mut self, segs: &[SonarSegment], idx: &[usize], class: &Class, snap_tol: f64) {
        for &i in idx {
            self.mo.add(&segs[i]);
        }
        self.segments.extend_from_slice(idx);
        self.line = provisional_line(&self.mo, self.segments.len(), class, snap_tol);
    }
}

/// The line along `theta` through the group's centroid (the best offset for
/// a fixed direction in the moment sense).
fn line_through(mo: &Moments, theta: f64) -> Line {
    let dir = unit(theta);
    let normal = [-dir[1], dir[0]];
    Line {
        dir,
        normal,
        offset: dot(normal, mo.centroid()),
        segments: Vec::new(),
        snapped_deg: None,
    }
}

/// The first two groups that lie on one line, if any: the line fitted to
/// both passes within `tol` of the middle of every segment of each.
fn coinciding_pair(
    groups: &[Group],
    class: &Class,
    segs: &[SonarSegment],
    tol: f64,
) -> Option<(usize, usize)> {
    let theta = class.dir;
    for g in 0..groups.len() {
        let lg = &groups[g].line;
        for h in g + 1..groups.len() {
            // Cheap test first: the other group's centroid near this line
            // (loosely: this line's direction may be poorly known).
            let c = groups[h].mo.centroid();
            let far = dot(lg.dir, c) - dot(lg.dir, groups[g].mo.centroid());
            if lg.distance(c).abs() > tol + far.abs() * 0.05 {
                continue;
            }
            // At the class's direction the two lines must nearly be one:
            // two parallel walls offset by more than twice the tolerance
            // differ here, however far apart (one piece alone may sit a
            // tolerance off its wall, so two single pieces up to twice).
            let (ag, ah) = (
                line_through(&groups[g].mo, theta),
                line_through(&groups[h].mo, theta),
            );
            if (ag.offset - ah.offset).abs() > 2.0 * tol {
                continue;
            }
            let mut both = groups[g].mo;
            both.merge(&groups[h].mo);
            let n = groups[g].segments.len() + groups[h].segments.len();
            let l = provisional_line(&both, n, class, tol);
            let near = |idx: &[usize]| idx.iter().all(|&i| l.distance(mid(&segs[i])).abs() <= tol);
            if near(&groups[g].segments) && near(&groups[h].segments) {
                return Some((g, h));
            }
        }
    }
    None
}

/// Cut each line into runs at holes wider than a door; bridge small holes;
/// mark door-wide holes as doorways.
fn split_runs(lines: &[Line], segs: &[SonarSegment], o: &SonarOptions) -> Vec<Run> {
    let mut runs = Vec::new();
    for (li, l) in lines.iter().enumerate() {
        let mut spans: Vec<(f64, f64, usize)> = l
            .segments
            .iter()
            .map(|&i| {
                let (ta, tb) = (l.along(segs[i].a), l.along(segs[i].b));
                (ta.min(tb), ta.max(tb), i)
            })
            .collect();
        spans.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
        let mut cur: Option<Run> = None;
        let mut reach = f64::NEG_INFINITY;
        let mut last_id = SegmentId { line: 0, column: 0 };
        for (t0, t1, i) in spans {
            let id = segs[i].id;
            match cur.as_mut() {
                Some(r) if t0 - reach <= o.door_max => {
                    let gap = t0 - reach;
                    if gap > 0.0 {
                        let g = Gap {
                            t0: reach,
                            t1: t0,
                            before: last_id,
                            after: id,
                        };
                        if gap >= o.door_min {
                            r.doorways.push(g);
                        } else {
                            r.bridged.push(g);
                        }
                    }
                    r.segments.push(i);
                }
                _ => {
                    if let Some(r) = cur.take() {
                        runs.push(Run {
                            t1: reach,
                            last: last_id,
                            ..r
                        });
                    }
                    cur = Some(Run {
                        line: li,
                        t0,
                        t1,
                        segments: vec![i],
                        doorways: Vec::new(),
                        bridged: Vec::new(),
                        first: id,
                        last: id,
                    });
                    reach = f64::NEG_INFINITY;
                }
            }
            if t1 > reach {
                reach = t1;
                last_id = id;
            }
        }
        if let Some(r) = cur.take() {
            runs.push(Run {
                t1: reach,
                last: last_id,
                ..r
            });
        }
    }
    runs
}
