//! The ring extruded into a world file, with comments that say where each
//! wall came from and what was inferred, and the report of `--report`.

use std::fmt::Write as _;

use super::enclose::{EdgeSource, Joint, Ring};
use super::input::{SegmentId, SonarSegment};
use super::merge::Walls;
use super::{SonarError, SonarOptions, id_list};
use crate::frames::{FrameTransform, HeadingZero};
use crate::units::Units;
use crate::world::geometry::{is_convex, signed_area};
use crate::world::schema::ron_string as quote;

/// A world made from segments.
#[derive(Debug, Clone)]
pub struct GeneratedWorld {
    /// The world file's text (RON, with comments).
    pub text: String,
    /// The floor polygon (with the jamb notches), robot frame, metres, clockwise.
    pub floor: Vec<[f64; 2]>,
    /// The boundary without the notches (the main ceiling's outline).
    pub boundary: Vec<[f64; 2]>,
    /// Each doorway's two ends on its wall's line, robot frame, metres.
    pub doorways: Vec<[[f64; 2]; 2]>,
    /// What was merged, inferred and filled (what `--report` prints).
    pub report: SonarReport,
}

/// What `--report` prints: merges, snaps, joins, doorways, the worst residual.
#[derive(Debug, Clone, PartialEq)]
pub struct SonarReport {
    pub(crate) units: Units,
    pub(crate) segments: usize,
    pub(crate) items: Vec<ReportItem>,
    /// The largest distance of a segment end from its wall's fitted line, metres.
    pub(crate) worst_residual: Option<(f64, SegmentId)>,
}

/// One finding of the report (lengths in metres).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ReportItem {
    Wall {
        name: String,
        segments: Vec<SegmentId>,
        length: f64,
        residual: f64,
        snapped_deg: Option<f64>,
    },
    Bridged {
        wall: String,
        width: f64,
        before: SegmentId,
        after: SegmentId,
        /// Wider than `--gap-max`: more than sonar is expected to miss.
        wide: bool,
    },
    Doorway {
        name: String,
        wall: String,
        width: f64,
        before: SegmentId,
        after: SegmentId,
    },
    Corner {
        vertex: String,
        walls: (String, String),
        extend: (f64, f64),
    },
    Jog {
        walls: (String, String),
        length: f64,
    },
    Closure {
        walls: (String, String),
        length: f64,
    },
    Dropped {
        segments: Vec<SegmentId>,
        length: f64,
    },
    OffGrid {
        segment: SegmentId,
    },
}

impl SonarReport {
    fn len(&self, m: f64) -> String {
        len_text(m, self.units)
    }
}

impl std::fmt::Display for SonarReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{} segments", self.segments)?;
        for it in &self.items {
            match it {
                ReportItem::Wall {
                    name,
                    segments,
                    length,
                    residual,
                    snapped_deg,
                } => {
                    write!(
                        f,
                        "merge    {name}: {} segment(s), {} long, residual max {}",
                        segments.len(),
                        self.len(*length),
                        self.len(*residual)
                    )?;
                    if let Some(s) = snapped_deg {
                        write!(f, ", snapped by {} deg", fmt_num(*s, 3))?;
                    }
                    writeln!(f, " ({})", id_list(segments))?;
                }
                ReportItem::Bridged {
                    wall,
                    width,
                    before,
                    after,
                    wide,
                } => writeln!(
                    f,
                    "bridge   {wall}: hole of {} between {before} and {after} filled in{}",
                    self.len(*width),
                    if *wide {
                        " (wider than --gap-max, narrower than --door-min: check it)"
                    } else {
                        ""
                    }
                )?,
                ReportItem::Doorway {
                    name,
                    wall,
                    width,
                    before,
                    after,
                } => writeln!(
                    f,
                    "doorway  {name} in {wall}: {} wide, between {before} and {after}",
                    self.len(*width)
                )?,
                ReportItem::Corner {
                    vertex,
                    walls,
                    extend,
                } => writeln!(
                    f,
                    "corner   {vertex}: {} and {} meet ({} {}, {} {})",
                    walls.0,
                    walls.1,
                    walls.0,
                    ext_text(extend.0, self.units),
                    walls.1,
                    ext_text(extend.1, self.units)
                )?,
                ReportItem::Jog { walls, length } => writeln!(
                    f,
                    "jog      {} to {}: a {} wall inferred at right angles",
                    walls.0,
                    walls.1,
                    self.len(*length)
                )?,
                ReportItem::Closure { walls, length } => writeln!(
                    f,
                    "close    {} to {}: open side of {} closed by an inferred wall",
                    walls.0,
                    walls.1,
                    self.len(*length)
                )?,
                ReportItem::Dropped { segments, length } => writeln!(
                    f,
                    "drop     a stray {} piece joined to nothing ({})",
                    self.len(*length),
                    id_list(segments)
                )?,
                ReportItem::OffGrid { segment } => writeln!(
                    f,
                    "offgrid  segment at {segment} is too far from both grid axes to snap; kept as measured"
                )?,
            }
        }
        match self.worst_residual {
            Some((r, id)) => writeln!(f, "worst residual {} (segment at {id})", self.len(r)),
            None => Ok(()),
        }
    }
}

/// A number rounded to `places` decimals, without `-0` and with at least
/// one decimal (RON reads `2` as an integer).
pub(crate) fn fmt_num(v: f64, places: usize) -> String {
    let p = 10f64.powi(places as i32);
    let mut r = (v * p).round() / p;
    if r == 0.0 {
        r = 0.0;
    }
    let mut s = format!("{r:.places$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.push('0');
        }
    }
    s
}

/// Decimal places of coordinates in the world file: 0.1 mm in any unit.
fn places(units: Units) -> usize {
    match units {
        Units::M => 4,
        Units::Cm | Units::Inch => 2,
    }
}

/// The vision frame of the thesis's kind: +y along the hall's main axis
/// (the grid direction with the most wall), headings from +y, origin at the
/// boundary's lower-left corner, so every coordinate is non-negative.
fn vision_frame(walls: &Walls, ring: &Ring, units: Units) -> FrameTransform {
    use std::f64::consts::{FRAC_PI_2, PI};
    // Wall length along the grid and across it.
    let (mut along, mut across) = (0.0, 0.0);
    for r in &walls.runs {
        let d = walls.lines[r.line].dir;
        let a = d[1].atan2(d[0]);
        let off = (a - walls.grid).rem_euclid(PI);
        if (off - FRAC_PI_2).abs() < PI / 4.0 {
            across += r.length();
        } else {
            along += r.length();
        }
    }
    let mut hall = if along >= across {
        walls.grid
    } else {
        walls.grid + FRAC_PI_2
    };
    // The hall's axis either way: choose it within (-90, 90] degrees.
    hall = (hall + FRAC_PI_2).rem_euclid(PI) - FRAC_PI_2;
    let rotation_deg = (hall.to_degrees() - 90.0 + 180.0).rem_euclid(360.0) - 180.0;
    let rotation_deg = (rotation_deg * 1e4).round() / 1e4;
    let r = rotation_deg.to_radians();
    let (s, c) = r.sin_cos();
    // Vision coordinates with a zero translation: R^T p.
    let (mut mx, mut my) = (f64::INFINITY, f64::INFINITY);
    for p in &ring.points {
        mx = mx.min(c * p[0] + s * p[1]);
        my = my.min(-s * p[0] + c * p[1]);
    }
    // t = R m, in the file's units, rounded as the file writes it.
    let k = units.metres();
    let round = |v: f64| {
        let p = 10f64.powi(places(units) as i32);
        (v / k * p).round() / p
    };
    FrameTransform {
        rotation_deg,
        translation: (round(c * mx - s * my), round(s * mx + c * my)),
        heading_zero: HeadingZero::PlusY,
    }
}

/// Robot frame (metres) to the vision frame, in file units.
fn to_vision(t: &FrameTransform, units: Units, p: [f64; 2]) -> [f64; 2] {
    let k = units.metres();
    let r = t.rotation_deg.to_radians();
    let (s, c) = r.sin_cos();
    let (dx, dy) = (p[0] - t.translation.0 * k, p[1] - t.translation.1 * k);
    [(c * dx + s * dy) / k, (-s * dx + c * dy) / k]
}

/// One vertex of the floor, with what the file says about it.
struct FloorVertex {
    p: [f64; 2],
    name: String,
    /// The ceiling vertex above it: in the main ceiling (`None`) or in a doorway cell.
    door: Option<usize>,
    comment: String,
    leading: Vec<String>,
}

/// The ring's edges named in ring order: walls W1.., inferred walls J1..
/// (jogs), X1.. (closures).
struct EdgeNames {
    names: Vec<String>,
    /// How many are walls (from segments).
    walls: usize,
    /// How many are inferred (jogs and closures).
    inferred: usize,
}

fn edge_names(ring: &Ring) -> EdgeNames {
    let mut names = Vec::with_capacity(ring.edges.len());
    let (mut nw, mut nj, mut nx) = (0, 0, 0);
    for e in &ring.edges {
        names.push(match e.source {
            EdgeSource::Wall(_) => {
                nw += 1;
                format!("W{nw}")
            }
            EdgeSource::Jog => {
                nj += 1;
                format!("J{nj}")
            }
            EdgeSource::Closure => {
                nx += 1;
                format!("X{nx}")
            }
        });
    }
    EdgeNames {
        names,
        walls: nw,
        inferred: nj + nx,
    }
}

/// What the ring's edges say: the report's items for walls, inferred
/// walls, holes filled in, segments off the grid and runs dropped; the worst
/// residual; and each edge's comment line in the file.
struct WallFindings {
    items: Vec<ReportItem>,
    worst: Option<(f64, SegmentId)>,
    lines: Vec<String>,
}

fn wall_findings(
    segs: &[SonarSegment],
    walls: &Walls,
    ring: &Ring,
    edge_names: &[String],
    o: &SonarOptions,
    units: Units,
) -> WallFindings {
    let n = ring.points.len();
    let mut items = Vec::new();
    let mut worst: Option<(f64, SegmentId)> = None;
    let mut wall_lines: Vec<String> = vec![String::new(); n];
    for (i, e) in ring.edges.iter().enumerate() {
        let EdgeSource::Wall(r) = e.source else {
            let len = dist(ring.points[i], ring.points[(i + 1) % n]);
            let (prev, next) = (
                edge_names[(i + n - 1) % n].clone(),
                edge_names[(i + 1) % n].clone(),
            );
            wall_lines[i] = format!(
                "{}: {} inferred between {prev} and {next}, {} long (not mapped)",
                edge_names[i],
                if matches!(e.source, EdgeSource::Jog) {
                    "a jog at right angles"
                } else {
                    "an open side closed (--close-max)"
                },
                len_text(len, units)
            );
            items.push(if matches!(e.source, EdgeSource::Jog) {
                ReportItem::Jog {
                    walls: (prev, next),
                    length: len,
                }
            } else {
                ReportItem::Closure {
                    walls: (prev, next),
                    length: len,
                }
            });
            continue;
        };
        let run = &walls.runs[r];
        let line = &walls.lines[run.line];
        let ids: Vec<SegmentId> = run.segments.iter().map(|&k| segs[k].id).collect();
        let mut residual: f64 = 0.0;
        for &k in &run.segments {
            for p in [segs[k].a, segs[k].b] {
                let d = line.distance(p).abs();
                residual = residual.max(d);
                if worst.is_none_or(|(w, _)| d > w) {
                    worst = Some((d, segs[k].id));
                }
            }
        }
        let name = &edge_names[i];
        let mut text = format!(
            "{name}: {} segment(s) ({}), residual max {}",
            ids.len(),
            id_list(&ids),
            len_text(residual, units)
        );
        if let Some(s) = line.snapped_deg {
            let _ = write!(text, ", snapped by {} deg", fmt_num(s, 3));
        }
        if !run.bridged.is_empty() {
            let widths: Vec<String> = run
                .bridged
                .iter()
                .map(|g| len_text(g.width(), units))
                .collect();
            let _ = write!(text, "; holes filled in: {}", widths.join(", "));
        }
        wall_lines[i] = text;
        items.push(ReportItem::Wall {
            name: name.clone(),
            segments: ids,
            length: dist(ring.points[i], ring.points[(i + 1) % n]),
            residual,
            snapped_deg: line.snapped_deg,
        });
        for g in &run.bridged {
            items.push(ReportItem::Bridged {
                wall: name.clone(),
                width: g.width(),
                before: g.before,
                after: g.after,
                wide: g.width() > o.gap_max,
            });
        }
    }
    for &k in &walls.off_grid {
        items.push(ReportItem::OffGrid {
            segment: segs[k].id,
        });
    }
    for &r in &ring.dropped {
        items.push(ReportItem::Dropped {
            segments: walls.runs[r].segments.iter().map(|&k| segs[k].id).collect(),
            length: walls.runs[r].length(),
        });
    }
    WallFindings {
        items,
        worst,
        lines: wall_lines,
    }
}

/// The floor ring with its jamb notches (robot frame), and the doorways.
struct Floor {
    vertices: Vec<FloorVertex>,
    /// Each doorway's jamb notch: its four corners, in ring order.
    doors: Vec<[[f64; 2]; 4]>,
    /// Each doorway's comment line in the file.
    door_lines: Vec<String>,
}

/// The floor ring with its jamb notches; outward is left of the clockwise
/// travel. The report's corner and doorway items are added to `items`, in
/// ring order.
fn floor_ring(
    ring: &Ring,
    edge_names: &[String],
    wall_lines: &[String],
    o: &SonarOptions,
    units: Units,
    items: &mut Vec<ReportItem>,
) -> Floor {
    let n = ring.points.len();
    let mut floor: Vec<FloorVertex> = Vec::new();
    let mut doors: Vec<[[f64; 2]; 4]> = Vec::new();
    let mut door_lines: Vec<String> = Vec::new();
    for i in 0..n {
        let (a, b) = (ring.points[i], ring.points[(i + 1) % n]);
        let j = ring.corners[i].joint;
        let prev_edge = (i + n - 1) % n;
        let comment = match ring.joints[j] {
            Joint::Meet {
                extend_a, extend_b, ..
            } => {
                let (wa, wb) = (edge_names[prev_edge].clone(), edge_names[i].clone());
                items.push(ReportItem::Corner {
                    vertex: format!("F{}", i + 1),
                    walls: (wa.clone(), wb.clone()),
                    extend: (extend_a, extend_b),
                });
                format!(
                    "corner of {wa} and {wb} ({wa} {}, {wb} {})",
                    ext_text(extend_a, units),
                    ext_text(extend_b, units)
                )
            }
            Joint::Jog { .. } => "end of a jog (inferred)".into(),
            Joint::Closure { .. } => "end of the closed open side (inferred)".into(),
        };
        floor.push(FloorVertex {
            p: a,
            name: format!("F{}", i + 1),
            door: None,
            comment,
            leading: vec![wall_lines[i].clone()],
        });
        let len = dist(a, b);
        let d = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        let out = [-d[1], d[0]];
        for dw in &ring.edges[i].doorways {
            let k = doors.len();
            let name = format!("D{}", k + 1);
            let at = |s: f64, depth: f64| {
                [
                    a[0] + d[0] * s + out[0] * depth,
                    a[1] + d[1] * s + out[1] * depth,
                ]
            };
            let q = [
                at(dw.s0, 0.0),
                at(dw.s0, o.jamb_depth),
                at(dw.s1, o.jamb_depth),
                at(dw.s1, 0.0),
            ];
            let width = dw.s1 - dw.s0;
            items.push(ReportItem::Doorway {
                name: name.clone(),
                wall: edge_names[i].clone(),
                width,
                before: dw.gap.before,
                after: dw.gap.after,
            });
            door_lines.push(format!(
                "{name}: the jamb of a {} doorway in {} (a hole between the segments at {} and {}), {} deep, closed at its back",
                len_text(width, units),
                edge_names[i],
                dw.gap.before,
                dw.gap.after,
                len_text(o.jamb_depth, units)
            ));
            for (m, p) in q.iter().enumerate() {
                floor.push(FloorVertex {
                    p: *p,
                    name: format!("{name}{}", ['a', 'b', 'c', 'd'][m]),
                    door: Some(k),
                    comment: if m == 0 {
                        format!("doorway {name}, {} wide", len_text(width, units))
                    } else {
                        String::new()
                    },
                    leading: Vec::new(),
                });
            }
            doors.push(q);
        }
    }
    Floor {
        vertices: floor,
        doors,
        door_lines,
    }
}

/// A robot-frame point in the vision frame, in file units, rounded as the
/// file writes it.
fn vision_rounded(transform: &FrameTransform, units: Units, p: [f64; 2]) -> [f64; 2] {
    let pl = places(units);
    let q = to_vision(transform, units, p);
    [round_to(q[0], pl), round_to(q[1], pl)]
}

/// Everything the world file says, gathered before it is written.
struct Draft<'a> {
    /// How many segments came in.
    segments: usize,
    names: EdgeNames,
    worst: Option<(f64, SegmentId)>,
    floor: Floor,
    ring: &'a Ring,
    transform: FrameTransform,
    o: &'a SonarOptions,
    units: Units,
    /// Where the segments came from, for the first comment.
    source: &'a str,
}

impl Draft<'_> {
    /// The world file's text: one polyhedron (the hall) and its instance.
    fn text(&self) -> String {
        let (o, pl) = (self.o, places(self.units));
        let units = self.units;
        let mut t = String::new();
        self.write_header(&mut t);
        let _ = writeln!(t, "World(");
        let _ = writeln!(t, "    name: {},", quote(&o.name));
        let _ = writeln!(t, "    units: {units},");
        let _ = writeln!(
            t,
            "    vision_to_robot: (rotation_deg: {}, translation: ({}, {}), heading_zero: plus_y),",
            fmt_num(self.transform.rotation_deg, 4),
            fmt_num(self.transform.translation.0, pl),
            fmt_num(self.transform.translation.1, pl)
        );
        let _ = writeln!(t, "    polyhedra: [");
        let _ = writeln!(
            t,
            "        Polyhedron(class: {}, fixed: true, obstacle: false,",
            quote(&o.name)
        );
        let _ = writeln!(t, "            polygons: [");
        self.write_polygons(&mut t);
        let _ = writeln!(t, "            ],");
        self.write_edges(&mut t);
        let _ = writeln!(t, "        ),");
        let _ = writeln!(t, "    ],");
        let _ = writeln!(t, "    instances: [");
        let _ = writeln!(
            t,
            "        Instance(name: {}, class: {}, position: (0.0, 0.0, 0.0)),",
            quote(&o.name),
            quote(&o.name)
        );
        let _ = writeln!(t, "    ],");
        let _ = writeln!(t, ")");
        t
    }

    /// The comments at the top of the file: where it came from, the
    /// options, the vision frame, the worst residual.
    fn write_header(&self, t: &mut String) {
        let (o, units) = (self.o, self.units);
        let pl = places(units);
        let k = units.metres();
        let doorways = self.floor.doors.len();
        let _ = writeln!(
            t,
            "// Made by `modelsight world from-sonar` from {}: {} segments became {} walls{}{}.",
            one_line(self.source),
            self.segments,
            self.names.walls,
            if doorways == 0 {
                String::new()
            } else {
                format!(", {doorways} doorway(s)")
            },
            if self.names.inferred > 0 {
                format!(", {} inferred walls", self.names.inferred)
            } else {
                String::new()
            }
        );
        let _ = writeln!(
            t,
            "// Options: --height {} --units {units}{} --snap-tol {} --angle-tol {} --gap-max {} --door-min {} --door-max {} --door-height {} --jamb-depth {} --close-max {}",
            fmt_num(o.height / k, pl),
            if o.orthogonal { " --orthogonal" } else { "" },
            fmt_num(o.snap_tol / k, pl),
            fmt_num(o.angle_tol_deg, 3),
            fmt_num(o.gap_max / k, pl),
            fmt_num(o.door_min / k, pl),
            fmt_num(o.door_max / k, pl),
            fmt_num(o.door_height / k, pl),
            fmt_num(o.jamb_depth / k, pl),
            fmt_num(o.close_max / k, pl),
        );
        let _ = writeln!(
            t,
            "// The vision frame, as the thesis's: +y along the hall's main axis, headings from +y, origin at the"
        );
        let _ = writeln!(
            t,
            "// boundary's lower-left corner. Poses recorded on the robot map onto this world through vision_to_robot."
        );
        if let Some((r, id)) = self.worst {
            let _ = writeln!(
                t,
                "// Worst residual: {} (a segment end at {id} from its wall's fitted line).",
                len_text(r, units)
            );
        }
    }

    /// The polygons: the floor with its notches, the ceiling over the hall,
    /// and a ceiling at the door height over each doorway's notch.
    fn write_polygons(&self, t: &mut String) {
        let (o, units, floor) = (self.o, self.units, &self.floor);
        let pl = places(units);
        let k = units.metres();
        let v = |p: [f64; 2]| vision_rounded(&self.transform, units, p);
        let floor_v: Vec<[f64; 2]> = floor.vertices.iter().map(|f| v(f.p)).collect();
        let ceiling_v: Vec<[f64; 2]> = self.ring.points.iter().map(|&p| v(p)).collect();
        let _ = writeln!(
            t,
            "                // The floor: the mapped boundary, clockwise, with a jamb notch at every doorway."
        );
        let _ = writeln!(
            t,
            "                Polygon(id: \"floor\", z: 0.0, role: floor, convex: {}, vertices: [",
            is_convex(&floor_v, 1e-9)
        );
        for (f, p) in floor.vertices.iter().zip(&floor_v) {
            for l in &f.leading {
                let _ = writeln!(t, "                    // {}", one_line(l));
            }
            let _ = write!(
                t,
                "                    ({}, {}, {}),",
                fmt_num(p[0], pl),
                fmt_num(p[1], pl),
                quote(&f.name)
            );
            if !f.comment.is_empty() {
                let _ = write!(t, " // {}", one_line(&f.comment));
            }
            t.push('\n');
        }
        let _ = writeln!(t, "                ]),");
        let _ = writeln!(
            t,
            "                // The ceiling over the hall, at --height (the boundary without the jamb notches)."
        );
        let _ = writeln!(
            t,
            "                Polygon(id: \"ceiling\", z: {}, role: ceiling, convex: {}, vertices: [",
            fmt_num(o.height / k, pl),
            is_convex(&ceiling_v, 1e-9)
        );
        for (i, p) in ceiling_v.iter().enumerate() {
            let _ = writeln!(
                t,
                "                    ({}, {}, \"C{}\"),",
                fmt_num(p[0], pl),
                fmt_num(p[1], pl),
                i + 1
            );
        }
        let _ = writeln!(t, "                ]),");
        for (kd, q) in floor.doors.iter().enumerate() {
            let name = format!("D{}", kd + 1);
            let mut qv: Vec<([f64; 2], char)> = q
                .iter()
                .zip(['a', 'b', 'c', 'd'])
                .map(|(p, c)| (v(*p), c))
                .collect();
            // Ceiling polygons of an enclosure are clockwise, like its floor.
            let ring_v: Vec<[f64; 2]> = qv.iter().map(|x| x.0).collect();
            if signed_area(&ring_v) > 0.0 {
                qv.reverse();
            }
            let _ = writeln!(t, "                // {}", one_line(&floor.door_lines[kd]));
            let _ = writeln!(
                t,
                "                Polygon(id: {}, z: {}, role: ceiling, convex: true, vertices: [",
                quote(&name),
                fmt_num(o.door_height / k, pl)
            );
            for (p, c) in &qv {
                let _ = writeln!(
                    t,
                    "                    ({}, {}, \"{name}{c}_top\"),",
                    fmt_num(p[0], pl),
                    fmt_num(p[1], pl)
                );
            }
            let _ = writeln!(t, "                ]),");
        }
    }

    /// The vertical edges (a floor corner to the main ceiling's, a notch's
    /// corner to its doorway ceiling's) and the ceiling associations.
    fn write_edges(&self, t: &mut String) {
        let _ = writeln!(t, "            vertical_edges: [");
        let mut corner = 0;
        for f in &self.floor.vertices {
            match f.door {
                None => {
                    corner += 1;
                    let _ = writeln!(t, "                ({}, \"C{corner}\"),", quote(&f.name));
                }
                Some(_) => {
                    let _ = writeln!(
                        t,
                        "                ({}, {}),",
                        quote(&f.name),
                        quote(&format!("{}_top", f.name))
                    );
                }
            }
        }
        let _ = writeln!(t, "            ],");
        let _ = writeln!(t, "            ceilings: [");
        let _ = writeln!(t, "                (\"floor\", \"ceiling\"),");
        for kd in 0..self.floor.doors.len() {
            let _ = writeln!(t, "                (\"floor\", \"D{}\"),", kd + 1);
        }
        let _ = writeln!(t, "            ],");
    }
}

/// What `validate` would say: a generated world that does not load is a bug
/// or an input that slipped past the checks before; never write it silently.
fn check_loads(text: String) -> Result<String, SonarError> {
    let doc = crate::config::Document::from_text("<generated world>", text.clone());
    if let Err(e) = crate::world::World::from_document(&doc) {
        let detail = match &e {
            crate::config::LoadError::Invalid { diagnostics, .. } => diagnostics
                .iter()
                .map(|d| format!("{}:{}: {}", d.line, d.column, d.message))
                .collect::<Vec<_>>()
                .join("; "),
            other => other.to_string(),
        };
        return Err(SonarError::Invalid { detail, text });
    }
    Ok(text)
}

pub(super) fn world(
    segs: &[SonarSegment],
    walls: &Walls,
    ring: Ring,
    o: &SonarOptions,
    units: Units,
    source: &str,
) -> Result<super::GeneratedWorld, SonarError> {
    let names = edge_names(&ring);
    let WallFindings {
        mut items,
        worst,
        lines: wall_lines,
    } = wall_findings(segs, walls, &ring, &names.names, o, units);
    let floor = floor_ring(&ring, &names.names, &wall_lines, o, units, &mut items);
    let draft = Draft {
        segments: segs.len(),
        names,
        worst,
        floor,
        ring: &ring,
        transform: vision_frame(walls, &ring, units),
        o,
        units,
        source,
    };
    let text = check_loads(draft.text())?;
    Ok(super::GeneratedWorld {
        text,
        floor: draft.floor.vertices.iter().map(|f| f.p).collect(),
        boundary: ring.points.clone(),
        doorways: draft.floor.doors.iter().map(|q| [q[0], q[3]]).collect(),
        report: SonarReport {
            units,
            segments: segs.len(),
            items,
            worst_residual: worst,
        },
    })
}

fn round_to(v: f64, places: usize) -> f64 {
    let p = 10f64.powi(places as i32);
    let r = (v * p).round() / p;
    if r == 0.0 { 0.0 } else { r }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn len_text(m: f64, units: Units) -> String {
    format!("{} {units}", fmt_num(m / units.metres(), places(units)))
}

fn ext_text(x: f64, units: Units) -> String {
    if x >= 0.0 {
        format!("extended {}", len_text(x, units))
    } else {
        format!("trimmed {}", len_text(-x, units))
    }
}

/// Text safe inside a `//` comment: one line.
fn one_line(s: &str) -> String {
    s.replace(['\n', '\r'], " ")
}
