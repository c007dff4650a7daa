//! `modelsight world diff A.ron B.ron [--tolerance D] [--plan diff.svg] [--json]`:
//! what changed in meaning (see [`modelsight::world::diff`]). Exit 0 when
//! the worlds agree within the tolerance, 1 when they differ.

use std::path::PathBuf;
use std::process::ExitCode;

use miette::{IntoDiagnostic, WrapErr};
use modelsight::config::Document;
use modelsight::world::World;
use modelsight::world::diff::{Change, Place, WallComparison, WorldDiff, diff};
use modelsight::world::footprint::{DoorState, Kind};
use modelsight::world::plan::{Frame, Plan, PlanOptions, Style};
use modelsight::world::schema::WorldFile;

use super::shown;

#[derive(Debug, clap::Args)]
pub struct DiffArgs {
    /// The first world (A).
    pub a: PathBuf,
    /// The second world (B).
    pub b: PathBuf,
    /// Differences up to this length are none: metres, or with a unit
    /// (`3cm`, `5mm`, `1in`).
    #[arg(long, default_value = "0.001")]
    pub tolerance: String,
    /// Also write a plan of A with B overlaid and every difference marked (SVG).
    #[arg(long)]
    pub plan: Option<PathBuf>,
    /// Print the differences as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// A length with an optional unit, in metres.
fn parse_length(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (num, k) = [("mm", 0.001), ("cm", 0.01), ("in", 0.0254), ("m", 1.0)]
        .iter()
        .find_map(|(u, k)| t.strip_suffix(u).map(|n| (n.trim(), *k)))
        .unwrap_or((t, 1.0));
    match num.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 && v * k <= 100.0 => Ok(v * k),
        _ => Err(format!(
            "--tolerance `{s}` must be a length from 0 to 100 m (metres, or with mm, cm or in)"
        )),
    }
}

fn load(p: &std::path::Path) -> miette::Result<WorldFile> {
    let (_, warnings) = World::load(p)?;
    super::note_warnings(&warnings);
    Document::read(p)?
        .parse()
        .map_err(|i| miette::miette!(code = "diff::read", "{}: {}", shown(p), i.message))
}

pub fn run(a: DiffArgs) -> miette::Result<ExitCode> {
    let tol = parse_length(&a.tolerance).map_err(|e| super::usage("usage::tolerance", e))?;
    super::check_outputs(&[&a.a, &a.b], &[a.plan.as_deref()])?;
    let (fa, fb) = (load(&a.a)?, load(&a.b)?);
    let d = diff(&fa, &fb, tol);
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&d).into_diagnostic()?);
    } else {
        for line in text(&d, &shown(&a.a), &shown(&a.b)) {
            outln!("{line}");
        }
    }
    if let Some(p) = &a.plan {
        let (wa, wb) = (World::build(&fa), World::build(&fb));
        let svg = plan(&wa, &wb, &d);
        modelsight::output::write_atomic(p, svg.as_bytes())
            .into_diagnostic()
            .wrap_err_with(|| format!("cannot write {}", shown(p)))?;
        if !a.json {
            outln!("wrote {}", shown(p));
        }
    }
    Ok(ExitCode::from(if d.same() {
        super::Exit::Ok
    } else {
        super::Exit::Invalid
    }))
}

fn m(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

fn xy(p: [f64; 2]) -> String {
    format!("({}, {}) m", m(p[0]), m(p[1]))
}

fn kind(k: Kind) -> &'static str {
    match k {
        Kind::Enclosure => "enclosure",
        Kind::Door => "door",
        Kind::Fixture => "fixture",
        Kind::Obstacle => "obstacle",
    }
}

/// Where a part stands in the other world, in words.
fn place(p: &Place, other: &str) -> String {
    match p {
        Place::BeyondWalls => format!("beyond {other}'s walls ({other} has nothing there)"),
        Place::AtWall => format!("at a wall of {other} ({other} shows only the wall)"),
        Place::Overhead => "overhead, flat (a ceiling fixture)".into(),
        Place::AcrossOpening { door: Some(d) } => {
            format!("across an opening of {other}, where {other} has {d}")
        }
        Place::AcrossOpening { door: None } => format!("across an opening of {other}"),
        Place::Displaced { offset_m } => format!("{} m off {other}'s wall", m(*offset_m)),
        Place::InFreeSpace => format!("in {other}'s free space"),
    }
}

/// Where an instance in one world only stands in the other, in words.
fn thing_place(k: Kind, p: &Place, other: &str) -> String {
    match (k, p) {
        (Kind::Door, Place::AtWall) => format!("a door in its doorway, where {other} has a wall"),
        (_, Place::AtWall) => format!("on a wall of {other} (too thin to tell from it)"),
        _ => place(p, other),
    }
}

fn state(s: DoorState) -> &'static str {
    match s {
        DoorState::Closed => "closed",
        DoorState::Open => "open",
    }
}

/// The report as lines of text.
pub fn text(d: &WorldDiff, a: &str, b: &str) -> Vec<String> {
    let mut out = vec![format!(
        "A {a} ({}), B {b} ({}): tolerance {} m, compared in the robot frame",
        d.a,
        d.b,
        m(d.tolerance_m)
    )];
    for p in &d.matched_by_geometry {
        out.push(format!("match    {} (A) is {} (B), by geometry", p.a, p.b));
    }
    for (x, y, w) in &d.walls_agree {
        out.push(format!("walls    {x} (A) and {y} (B) agree"));
        out.extend(walls(w));
    }
    let mut unseen = 0;
    for c in &d.changes {
        match c {
            Change::Added {
                name,
                class,
                kind: k,
                at,
                place: p,
            } => {
                unseen += usize::from(p.unseen());
                out.push(format!(
                    "added    {name} ({class}, {}) at {}: {}",
                    kind(*k),
                    xy(*at),
                    thing_place(*k, p, "A")
                ));
            }
            Change::Removed {
                name,
                class,
                kind: k,
                at,
                place: p,
            } => {
                unseen += usize::from(p.unseen());
                out.push(format!(
                    "removed  {name} ({class}, {}) at {}: {}",
                    kind(*k),
                    xy(*at),
                    thing_place(*k, p, "B")
                ));
            }
            Change::Moved { .. } => out.extend(moved_line(c, d.tolerance_m)),
            Change::ClassChanged {
                class,
                flags,
                polygons,
            } => out.extend(class_lines(class, flags, polygons)),
            Change::ClassAdded { class } => out.push(format!("class    {class} added (unused)")),
            Change::ClassRemoved { class } => {
                out.push(format!("class    {class} removed (it was unused)"))
            }
            Change::Walls {
                a_name,
                b_name,
                walls: w,
            } => {
                out.push(format!("walls    {a_name} (A) and {b_name} (B) differ"));
                out.extend(walls(w));
            }
        }
    }
    let n = d.changes.len();
    out.push(if n == 0 {
        "same: the worlds agree within the tolerance".into()
    } else {
        format!(
            "differ: {n} change(s){}",
            if unseen > 0 {
                format!(
                    ", {unseen} of them parts one world shows and the other cannot (beyond its walls, at its walls, overhead, across its openings)"
                )
            } else {
                String::new()
            }
        )
    });
    out
}

/// The line of a matched pair that moved or turned.
fn moved_line(c: &Change, tolerance_m: f64) -> Option<String> {
    let Change::Moved {
        name,
        b_name,
        class,
        kind: k,
        matched_by,
        from,
        to,
        moved_m,
        rotated_deg,
        door,
    } = c
    else {
        return None;
    };
    let mut s = format!("moved    {name}");
    if b_name != name {
        s += &format!(" (B: {b_name}, matched by {matched_by:?})").to_lowercase();
    }
    s += &format!(" ({class}, {}): ", kind(*k));
    let mut parts = Vec::new();
    if *moved_m > tolerance_m {
        parts.push(format!(
            "moved {} m, {} -> {}",
            m(*moved_m),
            xy(*from),
            xy(*to)
        ));
    }
    if rotated_deg.abs() > 1e-9 {
        parts.push(format!("rotated {} deg about its pivot", m(*rotated_deg)));
    }
    if parts.is_empty() {
        parts.push("its shape moved (a vertex moved more than the tolerance)".into());
    }
    s += &parts.join(", ");
    if let Some((x, y)) = door
        && x != y
    {
        s += &format!("; {} -> {}", state(*x), state(*y));
    }
    Some(s)
}

/// The lines of a class that changed: its flags, each polygon's changes
/// and at most 20 of its vertices that moved.
fn class_lines(
    class: &str,
    flags: &[String],
    polygons: &[modelsight::world::diff::PolygonChange],
) -> Vec<String> {
    let mut out = Vec::new();
    let mut s = format!("class    {class} changed");
    if !flags.is_empty() {
        s += &format!(": {}", flags.join(", "));
    }
    out.push(s);
    for p in polygons {
        let what = if p.role == modelsight::world::schema::Role::Ceiling {
            "ceiling"
        } else {
            "polygon"
        };
        let mut s = format!("           {what} {}: {}", p.id, p.what.join(", "));
        if let Some((za, zb)) = p.z_m
            && p.what.iter().any(|w| w == "height")
        {
            s += &format!(" ({} -> {} m)", m(za), m(zb));
        }
        out.push(s);
        for (i, name, dd) in p.vertices.iter().take(20) {
            out.push(format!(
                "             vertex {i}{} moved {} m",
                name.as_ref().map(|n| format!(" {n}")).unwrap_or_default(),
                m(*dd)
            ));
        }
        if p.vertices.len() > 20 {
            out.push(format!(
                "             and {} more vertices",
                p.vertices.len() - 20
            ));
        }
    }
    out
}

fn walls(w: &WallComparison) -> Vec<String> {
    let mut out = vec![format!(
        "           B's walls: {} of {} m within the tolerance of A's; A's walls: {} of {} m within it of B's; matched points at most {} m off",
        m(w.b_matched_m),
        m(w.b_length_m),
        m(w.a_matched_m),
        m(w.a_length_m),
        m(w.max_offset_m)
    )];
    for (side, pieces, other) in [("B", &w.b_only, "A"), ("A", &w.a_only, "B")] {
        // Grouped by where they stand.
        let mut groups: std::collections::BTreeMap<String, (usize, f64, Vec<String>)> =
            Default::default();
        for p in pieces {
            let key = match &p.place {
                Place::AcrossOpening { door: Some(_) } => {
                    format!("across openings of {other} where {other} has a door")
                }
                Place::Displaced { .. } => {
                    format!("displaced from {other}'s walls beyond the tolerance")
                }
                q => place(q, other),
            };
            let g = groups.entry(key).or_default();
            g.0 += 1;
            g.1 += p.length_m;
            let detail = match &p.place {
                Place::AcrossOpening { door: Some(d) } => d.clone(),
                Place::Displaced { offset_m } => {
                    format!("{} m off at {}", m(*offset_m), xy(p.from))
                }
                _ => xy(p.from),
            };
            g.2.push(detail);
        }
        for (key, (count, len, details)) in groups {
            let shown: Vec<&str> = details.iter().take(12).map(String::as_str).collect();
            let more = if details.len() > 12 {
                format!(", and {} more", details.len() - 12)
            } else {
                String::new()
            };
            out.push(format!(
                "           {side} only: {count} piece(s), {} m, {key}: {}{more}",
                m(len),
                shown.join(", ")
            ));
        }
    }
    for c in &w.ceilings {
        out.push(format!(
            "           ceiling: B's {} at {} m over A's {} at {} m ({} m {}) over {} m^2, at {}",
            c.b_cell,
            m(c.b_height_m),
            c.a_cell,
            m(c.a_height_m),
            m((c.b_height_m - c.a_height_m).abs()),
            if c.b_height_m < c.a_height_m {
                "lower"
            } else {
                "higher"
            },
            m(c.area_m2),
            xy(c.at)
        ));
    }
    out
}

/// A's plan with B's outlines and every difference marked.
fn plan(wa: &World, wb: &World, d: &WorldDiff) -> String {
    let mut p = Plan::new(wa, PlanOptions::default());
    let magenta = "#c2188b";
    let orange = "#e66101";
    p.other_world(
        wb,
        Style::line(magenta, 0.3).dashed(),
        &format!("B: {}", d.b),
    );
    let mark = Style::line(orange, 0.5);
    let r = 0.4;
    for c in &d.changes {
        match c {
            Change::Added { name, at, .. } => {
                p.ellipse(
                    Frame::Robot,
                    *at,
                    [r, r],
                    0.0,
                    mark.clone(),
                    Some(&format!("added {name}")),
                );
            }
            Change::Removed {
                name, at, place, ..
            } if !place.unseen() => {
                p.ellipse(
                    Frame::Robot,
                    *at,
                    [r, r],
                    0.0,
                    mark.clone(),
                    Some(&format!("removed {name}")),
                );
            }
            Change::Removed { at, .. } => {
                p.ellipse(
                    Frame::Robot,
                    *at,
                    [0.1, 0.1],
                    0.0,
                    Style::line(magenta, 0.2),
                    None,
                );
            }
            Change::Moved { name, from, to, .. } => {
                p.path(Frame::Robot, &[*from, *to], mark.clone(), None);
                p.ellipse(
                    Frame::Robot,
                    *to,
                    [r, r],
                    0.0,
                    mark.clone(),
                    Some(&format!("moved {name}")),
                );
            }
            Change::Walls { walls, .. } => {
                for w in &walls.b_only {
                    let s = if w.place.unseen() {
                        Style::line(magenta, 0.8)
                    } else {
                        Style::line(orange, 0.8)
                    };
                    p.path(Frame::Robot, &[w.from, w.to], s, None);
                }
                for w in &walls.a_only {
                    if !w.place.unseen() {
                        p.path(
                            Frame::Robot,
                            &[w.from, w.to],
                            Style::line(orange, 0.8),
                            None,
                        );
                    }
                }
                for c in &walls.ceilings {
                    p.ellipse(
                        Frame::Robot,
                        c.at,
                        [r, r],
                        0.0,
                        Style::line(orange, 0.3).dashed(),
                        Some(&format!(
                            "ceiling {} -> {} m",
                            m(c.a_height_m),
                            m(c.b_height_m)
                        )),
                    );
                }
            }
            Change::ClassChanged { .. }
            | Change::ClassAdded { .. }
            | Change::ClassRemoved { .. } => {}
        }
    }
    p.legend("difference (marked)", mark);
    p.legend("what B cannot show", Style::line(magenta, 0.8));
    p.to_svg()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerances_take_units() {
        assert_eq!(parse_length("0.03"), Ok(0.03));
        assert!((parse_length("3cm").unwrap() - 0.03).abs() < 1e-12);
        assert!((parse_length("1in").unwrap() - 0.0254).abs() < 1e-12);
        assert!((parse_length("5 mm").unwrap() - 0.005).abs() < 1e-12);
        assert!(
            parse_length("-1").is_err()
                && parse_length("NaN").is_err()
                && parse_length("1km").is_err()
        );
    }
}
