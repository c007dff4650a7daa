//! Worlds from sonar-mapped wall segments (thesis chapter VII.B.2): the
//! robot's sonar cartography gives the walls around it as line segments in
//! its global frame; this turns them into a 2-D+ world that `validate`,
//! `view`, `render` and `detect` take like a hand-made one.
//!
//! The stages, one file each:
//! 1. `input`: read CSV, RON or JSON segments, every finding located.
//! 2. `merge`: group collinear segments into lines (weighted moment fit,
//!    optionally snapped to one orthogonal grid) and split each line into
//!    runs, bridging small holes and marking door-wide ones as doorways.
//! 3. `enclose`: join the runs' ends into corners, jogs and (if allowed)
//!    one closed open side, and walk them into one clockwise ring.
//! 4. `write`: extrude the ring into a world: the floor polygon with a
//!    jamb notch at every doorway, the ceiling at `--height`, a lower
//!    ceiling cell over every jamb (as the Spanagel model's 84 in door
//!    jambs), a vertical edge at every corner, and comments that say which
//!    segments made each wall and what was inferred.
//!
//! The world is written in the thesis's kind of vision frame (+y along the
//! hall's main axis, headings measured from +y, origin at the boundary's
//! lower-left corner) with its `vision_to_robot` transform declared, so that
//! poses recorded on the robot map onto it unchanged.

pub(crate) mod enclose;
pub(crate) mod input;
pub(crate) mod merge;
pub(crate) mod write;

use crate::units::Units;
pub use input::{SegmentFormat, SegmentId, SonarSegment, parse_segments};
pub use write::{GeneratedWorld, SonarReport};

/// What `world from-sonar` may infer, in metres (the CLI converts from `--units`).
#[derive(Debug, Clone, PartialEq)]
pub struct SonarOptions {
    /// Ceiling height.
    pub(crate) height: f64,
    /// Snap every wall to one orthogonal grid (the thesis's world: walls meet at right angles).
    pub orthogonal: bool,
    /// Segments whose ends lie within this distance of one line are one wall.
    pub snap_tol: f64,
    /// Segments this close in direction (degrees) may share a line (short
    /// ones are allowed more: see `merge`).
    pub angle_tol_deg: f64,
    /// The widest hole filled in as wall, and the farthest a wall is
    /// extended to meet its neighbour at a corner.
    pub gap_max: f64,
    /// Holes between these widths are doorways.
    pub door_min: f64,
    /// (`door_min` .. `door_max`: the widest doorway.)
    pub door_max: f64,
    /// Height of a doorway's jamb ceiling.
    pub door_height: f64,
    /// How deep a doorway's jamb is (the wall's thickness); the doorway is
    /// closed at the jamb's back, since what lies beyond was not mapped.
    pub jamb_depth: f64,
    /// The widest open side that may be closed by an inferred wall (0: none).
    pub close_max: f64,
    /// The world's name and its hall polyhedron's class.
    pub name: String,
}

impl SonarOptions {
    /// Defaults for a building like the thesis's: doors 0.6 to 2 m wide
    /// (the Spanagel hall's double fire door is 1.83 m), jambs 84 in high
    /// and 5.3 in deep, as the Spanagel model's.
    pub fn new(height: f64) -> SonarOptions {
        SonarOptions {
            height,
            orthogonal: false,
            snap_tol: 0.05,
            angle_tol_deg: 10.0,
            gap_max: 0.4,
            door_min: 0.6,
            door_max: 2.0,
            door_height: 84.0 * 0.0254,
            jamb_depth: 5.3 * 0.0254,
            close_max: 0.0,
            name: "sonar_map".into(),
        }
    }

    /// Every option that cannot work, as `(flag, reason)`.
    pub fn problems(&self) -> Vec<(&'static str, String)> {
        let mut p = Vec::new();
        let mut positive = |flag: &'static str, v: f64, may_be_zero: bool| {
            if !v.is_finite() || v < 0.0 || (!may_be_zero && v == 0.0) || v > 1.0e4 {
                p.push((
                    flag,
                    format!(
                        "must be a {} length, got {v}",
                        if may_be_zero {
                            "non-negative"
                        } else {
                            "positive"
                        }
                    ),
                ));
            }
        };
        positive("--height", self.height, false);
        positive("--snap-tol", self.snap_tol, false);
        positive("--gap-max", self.gap_max, true);
        positive("--door-min", self.door_min, false);
        positive("--door-max", self.door_max, false);
        positive("--door-height", self.door_height, false);
        positive("--jamb-depth", self.jamb_depth, false);
        positive("--close-max", self.close_max, true);
        if !(self.angle_tol_deg > 0.0 && self.angle_tol_deg < 45.0) {
            p.push((
                "--angle-tol",
                format!(
                    "must be between 0 and 45 degrees, got {}",
                    self.angle_tol_deg
                ),
            ));
        }
        if self.door_min > self.door_max {
            p.push((
                "--door-min",
                format!(
                    "{} is wider than --door-max {}",
                    self.door_min, self.door_max
                ),
            ));
        }
        if self.gap_max >= self.door_min {
            p.push(("--gap-max", format!("{} must be narrower than --door-min {} (a hole is either filled in or a doorway)", self.gap_max, self.door_min)));
        }
        if self.door_height >= self.height {
            p.push((
                "--door-height",
                format!(
                    "{} must be below the ceiling (--height {})",
                    self.door_height, self.height
                ),
            ));
        }
        if self.name.is_empty() || self.name.chars().any(|c| c.is_control()) {
            p.push((
                "--name",
                "must be a non-empty name without control characters".into(),
            ));
        }
        p
    }
}

/// Why segments could not become a world.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum SonarError {
    /// A command-line option out of range.
    #[error("{flag} {reason}")]
    #[diagnostic(code(sonar::option))]
    Option {
        /// The option (`--snap-tol`, ...).
        flag: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
    /// A segment that cannot be used (not finite, of no length, ...).
    #[error("segment at {id} is not usable: {why}")]
    #[diagnostic(code(sonar::segment))]
    Segment {
        /// Where the segment is in its file.
        id: SegmentId,
        /// Why.
        why: String,
    },
    /// Merging left no wall.
    #[error("no wall is left after merging the segments")]
    #[diagnostic(
        code(sonar::nothing_left),
        help("the segments must outline a room: at least three walls that meet")
    )]
    NothingLeft,
    /// The walls do not close into a boundary.
    #[error("the walls do not close: {}", open_ends(.ends))]
    #[diagnostic(code(sonar::open), help("{}", open_help(.ends, *.widest, *.close_max, *.units)))]
    Open {
        /// Each dangling wall end: the segment that reaches it, and where it is (robot frame, metres).
        ends: Vec<(SegmentId, [f64; 2])>,
        /// The distance between the two ends, when there are two.
        widest: Option<f64>,
        /// `--close-max`, metres.
        close_max: f64,
        /// The units lengths are given in on the command line (`--units`).
        units: Units,
    },
    /// The walls form more than one closed boundary.
    #[error("the walls form {loops} separate closed boundaries; the smaller ones start at {}", id_list(.segments))]
    #[diagnostic(
        code(sonar::several_loops),
        help("a world from sonar is one enclosure: map or remove the other boundaries separately")
    )]
    SeveralLoops {
        /// How many boundaries.
        loops: usize,
        /// A segment of each smaller boundary.
        segments: Vec<SegmentId>,
    },
    /// The boundary crosses itself.
    #[error("the boundary crosses itself near ({:.3}, {:.3}) and ({:.3}, {:.3}) m: walls of {}", .a[0], .a[1], .b[0], .b[1], id_list(.segments))]
    #[diagnostic(
        code(sonar::self_crossing),
        help("two walls were joined wrongly; a smaller --gap-max or --snap-tol keeps them apart")
    )]
    SelfCrossing {
        /// A point near the crossing (robot frame, metres).
        a: [f64; 2],
        /// The other point near the crossing (robot frame, metres).
        b: [f64; 2],
        /// The segments of the walls that cross.
        segments: Vec<SegmentId>,
    },
    /// The world made does not validate (a bug, or an input not foreseen).
    #[error("the generated world does not validate: {detail}")]
    #[diagnostic(
        code(sonar::invalid_world),
        help(
            "this is a bug in from-sonar or an input it did not foresee; the world is written for inspection"
        )
    )]
    Invalid {
        /// What `validate` found.
        detail: String,
        /// The world's text, for inspection.
        text: String,
    },
}

fn open_ends(ends: &[(SegmentId, [f64; 2])]) -> String {
    let list: Vec<String> = ends
        .iter()
        .take(8)
        .map(|(id, p)| {
            format!(
                "a wall ends at ({:.3}, {:.3}) m (segment at {id})",
                p[0], p[1]
            )
        })
        .collect();
    let more = ends.len().saturating_sub(8);
    if more > 0 {
        format!("{}; and {more} more", list.join("; "))
    } else {
        list.join("; ")
    }
}

fn open_help(
    ends: &[(SegmentId, [f64; 2])],
    widest: Option<f64>,
    close_max: f64,
    units: Units,
) -> String {
    // Lengths as the command line gives them: in --units.
    let k = units.metres();
    let unit = units.name();
    match widest {
        Some(w) if ends.len() == 2 && close_max > 0.0 && w <= close_max => format!(
            "the boundary is one open chain; its open side is {:.3} {unit} wide, within --close-max {}, but its two ends cannot be joined by one inferred wall (they point away from each other): add the missing wall's segments",
            w / k,
            close_max / k
        ),
        Some(w) if ends.len() == 2 => format!(
            "the boundary is one open chain; its open side is {:.3} {unit} wide{}: pass --close-max {} (in --units, {unit}) to close it with an inferred wall, or add the missing wall's segments",
            w / k,
            if close_max > 0.0 {
                format!(", wider than --close-max {}", close_max / k)
            } else {
                String::new()
            },
            (w / k * 1.05 * 100.0).ceil() / 100.0
        ),
        _ => "each wall end must meet another wall within --gap-max; map the missing walls, or raise --gap-max if the corners were only poorly seen".into(),
    }
}

/// Segment ids as a short list (`line 3, line 7-9, ...`).
pub(crate) fn id_list(ids: &[SegmentId]) -> String {
    let mut ids = ids.to_vec();
    ids.sort();
    ids.dedup();
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < ids.len() {
        let mut j = i;
        while j + 1 < ids.len()
            && ids[j + 1].column == 0
            && ids[i].column == 0
            && ids[j + 1].line == ids[j].line + 1
        {
            j += 1;
        }
        if j > i + 1 {
            parts.push(format!("lines {}-{}", ids[i].line, ids[j].line));
        } else {
            for id in &ids[i..=j] {
                parts.push(id.to_string());
            }
        }
        i = j + 1;
    }
    const SHOWN: usize = 12;
    if parts.len() > SHOWN {
        let more = parts.len() - SHOWN;
        parts.truncate(SHOWN);
        parts.push(format!("and {more} more"));
    }
    parts.join(", ")
}

/// Turn segments (robot frame, metres) into a world: walls, ring, and the
/// world's text. `source` names the input in the world's comments; `units`
/// is the unit the world is written in (the input's).
pub fn from_sonar(
    segments: &[SonarSegment],
    options: &SonarOptions,
    units: Units,
    source: &str,
) -> Result<GeneratedWorld, SonarError> {
    if let Some((flag, reason)) = options.problems().into_iter().next() {
        return Err(SonarError::Option { flag, reason });
    }
    // A library caller may pass segments that never went through
    // `parse_segments`: the same checks here.
    for s in segments {
        let bad = if ![s.a[0], s.a[1], s.b[0], s.b[1], s.weight]
            .iter()
            .all(|v| v.is_finite())
        {
            Some("a coordinate or the weight is not finite".to_string())
        } else if [s.a[0], s.a[1], s.b[0], s.b[1]]
            .iter()
            .any(|v| v.abs() > input::MAX_COORD_M)
        {
            Some(format!(
                "a coordinate is beyond {} km",
                input::MAX_COORD_M / 1000.0
            ))
        } else if s.length() < input::MIN_LENGTH_M {
            Some("it has zero length".into())
        } else if s.weight <= 0.0 || s.weight > 1.0e6 {
            Some(format!(
                "its weight {} is not a positive confidence",
                s.weight
            ))
        } else {
            None
        };
        if let Some(why) = bad {
            return Err(SonarError::Segment { id: s.id, why });
        }
    }
    if segments.len() > input::MAX_SEGMENTS {
        return Err(SonarError::Segment {
            id: segments[input::MAX_SEGMENTS].id,
            why: format!("more than {} segments", input::MAX_SEGMENTS),
        });
    }
    let walls = merge::walls(segments, options);
    let walls = enclose::open_side_spaces(walls, segments, options);
    let ring = enclose::enclose(&walls, options).map_err(|e| match e {
        SonarError::Open {
            ends,
            widest,
            close_max,
            ..
        } => SonarError::Open {
            ends,
            widest,
            close_max,
            units,
        },
        e => e,
    })?;
    write::world(segments, &walls, ring, options, units, source)
}
