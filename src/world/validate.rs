//! Semantic checks of a world file. Every problem is reported (not just the
//! first), each with its own code, the place it occurs and a fix.

use std::collections::HashMap;

use super::geometry;
use super::schema::{Instance, Polygon, PolyhedronSpec, Role, Vertex, VertexRef, WorldFile};
use crate::config::Issue;

/// Two vertices closer than this (in the file's units, scaled to inches) are the same point.
const SAME_POINT_INCH: f64 = 1e-6;
/// A vertical edge whose ends differ by more than this in (x, y) is slanted.
const VERTICAL_TOLERANCE_INCH: f64 = 0.01;
/// Most vertices one polygon may have: the self-intersection check is
/// quadratic, and no hand-edited floor plan comes near this.
const MAX_POLYGON_VERTICES: usize = 20_000;
/// Any coordinate larger than this many metres is surely a typo.
const ABSURD_METRES: f64 = 1.0e6;

/// Check `w`, returning every error and warning found.
pub fn validate(w: &WorldFile) -> Vec<Issue> {
    let mut out = Vec::new();
    let inch = crate::units::Units::Inch.convert(1.0, w.units);
    let same = SAME_POINT_INCH * inch;
    let absurd = ABSURD_METRES / w.units.metres();

    check_numbers(w, absurd, &mut out);

    let mut classes: HashMap<&str, usize> = HashMap::new();
    for (pi, ph) in w.polyhedra.iter().enumerate() {
        let path = format!("polyhedra[{pi}]");
        if let Some(first) = classes.insert(ph.class(), pi) {
            classes.insert(ph.class(), first);
            out.push(
                Issue::error(
                    "world::duplicate_class",
                    format!("class `{}` is defined twice", ph.class()),
                )
                .at(format!("{path}.class"), "second definition")
                .at(format!("polyhedra[{first}].class"), "first definition")
                .help("class names must be unique: instances refer to a polyhedron by its class"),
            );
        }
        match ph {
            PolyhedronSpec::Polyhedron(p) => {
                check_polyhedron(&path, p, same, inch, &mut out);
            }
            PolyhedronSpec::Prism(p) => {
                check_outline(
                    &format!("{path}.outline"),
                    &p.outline,
                    p.obstacle,
                    same,
                    "outline",
                    &mut out,
                );
                if p.top <= p.bottom {
                    out.push(
                        Issue::error(
                            "world::prism_height",
                            format!(
                                "prism `{}` has top {} not above bottom {}",
                                p.class, p.top, p.bottom
                            ),
                        )
                        .at(format!("{path}.top"), "top")
                        .at(format!("{path}.bottom"), "bottom")
                        .help("a prism's `top` must be greater than its `bottom`"),
                    );
                }
            }
        }
    }

    check_instances(w, &classes, same, &mut out);
    out
}

fn check_numbers(w: &WorldFile, absurd: f64, out: &mut Vec<Issue>) {
    let bad = |path: String, v: f64, out: &mut Vec<Issue>| {
        if !v.is_finite() {
            out.push(
                Issue::error("world::non_finite", format!("`{v}` is not a finite number"))
                    .at(path, "not finite")
                    .help("every coordinate, height and angle must be a finite number"),
            );
        } else if v.abs() > absurd {
            out.push(
                Issue::error(
                    "world::absurd_value",
                    format!("`{v}` {} is larger than any building", w.units),
                )
                .at(path, "absurd")
                .help(format!(
                    "values beyond {absurd:e} {} are rejected; check the units",
                    w.units
                )),
            );
        }
    };
    let t = &w.vision_to_robot;
    bad("vision_to_robot.rotation_deg".into(), t.rotation_deg, out);
    bad(
        "vision_to_robot.translation[0]".into(),
        t.translation.0,
        out,
    );
    bad(
        "vision_to_robot.translation[1]".into(),
        t.translation.1,
        out,
    );
    for (pi, ph) in w.polyhedra.iter().enumerate() {
        match ph {
            PolyhedronSpec::Polyhedron(p) => {
                for (gi, g) in p.polygons.iter().enumerate() {
                    let gp = format!("polyhedra[{pi}].polygons[{gi}]");
                    bad(format!("{gp}.z"), g.z, out);
                    for (vi, v) in g.vertices.iter().enumerate() {
                        bad(format!("{gp}.vertices[{vi}][0]"), v.x, out);
                        bad(format!("{gp}.vertices[{vi}][1]"), v.y, out);
                    }
                }
            }
            PolyhedronSpec::Prism(p) => {
                bad(format!("polyhedra[{pi}].bottom"), p.bottom, out);
                bad(format!("polyhedra[{pi}].top"), p.top, out);
                for (vi, v) in p.outline.iter().enumerate() {
                    bad(format!("polyhedra[{pi}].outline[{vi}][0]"), v.x, out);
                    bad(format!("polyhedra[{pi}].outline[{vi}][1]"), v.y, out);
                }
            }
        }
    }
    for (ii, i) in w.instances.iter().enumerate() {
        let ip = format!("instances[{ii}]");
        bad(format!("{ip}.position[0]"), i.position.0, out);
        bad(format!("{ip}.position[1]"), i.position.1, out);
        bad(format!("{ip}.position[2]"), i.position.2, out);
        bad(format!("{ip}.pivot[0]"), i.pivot.0, out);
        bad(format!("{ip}.pivot[1]"), i.pivot.1, out);
        bad(format!("{ip}.rotation_deg"), i.rotation_deg, out);
    }
}

fn points(vs: &[Vertex]) -> Vec<[f64; 2]> {
    vs.iter().map(|v| [v.x, v.y]).collect()
}

fn finite(vs: &[Vertex]) -> bool {
    vs.iter().all(|v| v.x.is_finite() && v.y.is_finite())
}

/// Shape checks shared by polygons and prism outlines. Returns false when the
/// polygon is too broken for further (winding) checks.
fn check_outline(
    path: &str,
    vs: &[Vertex],
    obstacle: bool,
    same: f64,
    what: &str,
    out: &mut Vec<Issue>,
) -> bool {
    if !finite(vs) {
        return false; // reported by check_numbers
    }
    let vpath = if what == "outline" {
        path.to_string()
    } else {
        format!("{path}.vertices")
    };
    if vs.len() < 3 {
        out.push(
            Issue::error(
                "world::too_few_vertices",
                format!(
                    "{what} has {} vertices; a polygon needs at least 3",
                    vs.len()
                ),
            )
            .at(vpath, format!("{} vertices", vs.len()))
            .help("add the missing corners, in order around the polygon"),
        );
        return false;
    }
    if vs.len() > MAX_POLYGON_VERTICES {
        out.push(
            Issue::error(
                "world::too_many_vertices",
                format!("{what} has {} vertices, more than the {MAX_POLYGON_VERTICES} a polygon may have", vs.len()),
            )
            .at(vpath, "absurdly many vertices")
            .help("split it into several polygons; the Spanagel hall floor, the largest known, has 254"),
        );
        return false;
    }
    let n = vs.len();
    let mut ok = true;
    for i in 0..n {
        let a = &vs[i];
        let b = &vs[(i + 1) % n];
        if (a.x - b.x).abs() <= same && (a.y - b.y).abs() <= same {
            ok = false;
            out.push(
                Issue::error(
                    "world::repeated_vertex",
                    format!("{what} repeats the point ({}, {}) in consecutive vertices {i} and {}", a.x, a.y, (i + 1) % n),
                )
                .at(format!("{vpath}[{}]", (i + 1) % n), "same as the vertex before")
                .at(format!("{vpath}[{i}]"), "")
                .help("remove the duplicate vertex (the polygon closes itself; do not repeat the first vertex at the end)"),
            );
        }
    }
    if !ok {
        return false;
    }
    let pts = points(vs);
    let area = geometry::signed_area(&pts);
    if area.abs() <= same * same {
        out.push(
            Issue::error(
                "world::zero_area",
                format!("{what} has zero area: its vertices are collinear"),
            )
            .at(vpath, "collinear vertices")
            .help("a polygon must enclose an area; check for a mistyped coordinate"),
        );
        return false;
    }
    if let Some((i, j)) = geometry::self_intersection(&pts, same) {
        out.push(
            Issue::error(
                "world::self_intersection",
                format!(
                    "{what} crosses itself: edge {i}-{} meets edge {j}-{}",
                    (i + 1) % n,
                    (j + 1) % n
                ),
            )
            .at(
                format!("{vpath}[{i}]"),
                format!("edge {i}-{} ...", (i + 1) % n),
            )
            .at(
                format!("{vpath}[{j}]"),
                format!("... meets edge {j}-{}", (j + 1) % n),
            )
            .help("list the vertices in order around the boundary"),
        );
        return false;
    }
    let ccw = area > 0.0;
    if ccw != obstacle {
        let (is, want, role) = if obstacle {
            ("clockwise", "counter-clockwise", "an obstacle")
        } else {
            ("counter-clockwise", "clockwise", "an enclosure")
        };
        out.push(
            Issue::error("world::winding", format!("{what} is {is}, but polygons of {role} must be {want}"))
                .at(vpath, is)
                .help(format!(
                    "reverse the vertex order (seen from above, x right, y up), or set `obstacle: {}` if this is {}",
                    !obstacle,
                    if obstacle { "an enclosure" } else { "an obstacle" }
                )),
        );
    }
    true
}

fn check_polyhedron(
    path: &str,
    p: &super::schema::Polyhedron,
    same: f64,
    inch: f64,
    out: &mut Vec<Issue>,
) {
    // polygon ids and vertex names
    let mut ids: HashMap<&str, usize> = HashMap::new();
    let mut names: HashMap<&str, (usize, usize)> = HashMap::new();
    for (gi, g) in p.polygons.iter().enumerate() {
        let gp = format!("{path}.polygons[{gi}]");
        if let Some(&first) = ids.get(g.id.as_str()) {
            out.push(
                Issue::error(
                    "world::duplicate_polygon_id",
                    format!("polygon id `{}` is used twice", g.id),
                )
                .at(format!("{gp}.id"), "second use")
                .at(format!("{path}.polygons[{first}].id"), "first use")
                .help("give each polygon of a polyhedron its own id"),
            );
        } else {
            ids.insert(&g.id, gi);
        }
        for (vi, v) in g.vertices.iter().enumerate() {
            if let Some(n) = &v.name {
                if let Some(&(fg, fv)) = names.get(n.as_str()) {
                    out.push(
                        Issue::error(
                            "world::duplicate_vertex_name",
                            format!("vertex name `{n}` is used twice"),
                        )
                        .at(format!("{gp}.vertices[{vi}]"), "second use")
                        .at(format!("{path}.polygons[{fg}].vertices[{fv}]"), "first use")
                        .help("vertex names must be unique within a polyhedron"),
                    );
                } else {
                    names.insert(n, (gi, vi));
                }
            }
        }
        let shape_ok = check_outline(
            &gp,
            &g.vertices,
            p.obstacle,
            same,
            &format!("polygon `{}`", g.id),
            out,
        );
        if shape_ok && g.convex && !geometry::is_convex(&points(&g.vertices), same) {
            out.push(
                Issue::warning(
                    "world::convex_flag",
                    format!("polygon `{}` is declared convex but is not", g.id),
                )
                .at_key(format!("{gp}.convex"), "declared convex")
                .help("set `convex: false`"),
            );
        }
    }

    let resolve = |r: &VertexRef| -> Result<(usize, usize), String> {
        match r {
            VertexRef::Name(n) => names
                .get(n.as_str())
                .copied()
                .ok_or_else(|| format!("no vertex is named `{n}`")),
            VertexRef::Index(id, i) => {
                let gi = *ids
                    .get(id.as_str())
                    .ok_or_else(|| format!("no polygon has id `{id}`"))?;
                let len = p.polygons[gi].vertices.len();
                if *i < len {
                    Ok((gi, *i))
                } else {
                    Err(format!(
                        "polygon `{id}` has {len} vertices; index {i} is out of range"
                    ))
                }
            }
        }
    };

    // vertical edges
    let mut lower_used: HashMap<(usize, usize), usize> = HashMap::new();
    for (ei, (lo, up)) in p.vertical_edges.iter().enumerate() {
        let ep = format!("{path}.vertical_edges[{ei}]");
        let mut ends = [None, None];
        for (k, r) in [lo, up].into_iter().enumerate() {
            match resolve(r) {
                Ok(v) => ends[k] = Some(v),
                Err(why) => {
                    let code = match r {
                        VertexRef::Index(id, _) if !ids.contains_key(id.as_str()) => {
                            "world::unknown_polygon"
                        }
                        _ => "world::unknown_vertex",
                    };
                    let mut issue =
                        Issue::error(code, format!("vertical edge refers to {r}: {why}")).at(
                            format!("{ep}[{k}]"),
                            if k == 0 { "lower end" } else { "upper end" },
                        );
                    issue = match r {
                        VertexRef::Name(n) => {
                            let mut cands: Vec<&str> = names.keys().copied().collect();
                            cands.sort_unstable(); // HashMap order varies between runs
                            issue.help(crate::config::suggest(n, &cands, "vertex name"))
                        }
                        VertexRef::Index(id, _) if !ids.contains_key(id.as_str()) => {
                            let mut cands: Vec<&str> = ids.keys().copied().collect();
                            cands.sort_unstable();
                            issue.help(crate::config::suggest(id, &cands, "polygon id"))
                        }
                        _ => issue.help("vertex indices count from 0"),
                    };
                    out.push(issue);
                }
            }
        }
        let [Some(l), Some(u)] = ends else { continue };
        let (gl, gu) = (&p.polygons[l.0], &p.polygons[u.0]);
        let (vl, vu) = (&gl.vertices[l.1], &gu.vertices[u.1]);
        let d = ((vl.x - vu.x).powi(2) + (vl.y - vu.y).powi(2)).sqrt();
        if d > VERTICAL_TOLERANCE_INCH * inch {
            out.push(
                Issue::error(
                    "world::slanted_edge",
                    format!(
                        "vertical edge joins ({}, {}) to ({}, {}): its ends differ by {d:.3} in (x, y)",
                        vl.x, vl.y, vu.x, vu.y
                    ),
                )
                .at(ep.clone(), "not vertical")
                .at(format!("{path}.polygons[{}].vertices[{}]", l.0, l.1), "lower vertex")
                .at(format!("{path}.polygons[{}].vertices[{}]", u.0, u.1), "upper vertex")
                .help("a vertical edge must join a vertex to the one directly above it; fix the coordinate or the reference"),
            );
        }
        if gu.z <= gl.z {
            out.push(
                Issue::error(
                    "world::edge_not_upward",
                    format!("vertical edge goes from z = {} down to z = {}", gl.z, gu.z),
                )
                .at(ep.clone(), "goes downwards")
                .help("write the lower vertex first: (lower, upper)"),
            );
        }
        if let Some(&first) = lower_used.get(&l) {
            out.push(
                Issue::error(
                    "world::duplicate_edge",
                    format!(
                        "vertex {lo} already has a vertical edge; a vertex carries at most one"
                    ),
                )
                .at(ep.clone(), "second edge on this lower vertex")
                .at(format!("{path}.vertical_edges[{first}]"), "first edge")
                .help("the legacy code silently ignored the second edge; remove one of them"),
            );
        } else {
            lower_used.insert(l, ei);
        }
    }

    // ceiling associations
    let mut seen: HashMap<(usize, usize), usize> = HashMap::new();
    for (ci, (f, c)) in p.ceilings.iter().enumerate() {
        let cp = format!("{path}.ceilings[{ci}]");
        let find = |id: &str, k: usize, out: &mut Vec<Issue>| -> Option<usize> {
            let r = ids.get(id).copied();
            if r.is_none() {
                let mut cands: Vec<&str> = ids.keys().copied().collect();
                cands.sort_unstable();
                out.push(
                    Issue::error(
                        "world::ceiling_unknown_polygon",
                        format!("ceiling association names polygon `{id}`, which does not exist"),
                    )
                    .at(format!("{cp}[{k}]"), "unknown polygon")
                    .help(crate::config::suggest(id, &cands, "polygon id")),
                );
            }
            r
        };
        let (Some(fi), Some(ci2)) = (find(f, 0, out), find(c, 1, out)) else {
            continue;
        };
        let (fg, cg): (&Polygon, &Polygon) = (&p.polygons[fi], &p.polygons[ci2]);
        if fg.role != Role::Floor || cg.role != Role::Ceiling {
            out.push(
                Issue::error(
                    "world::ceiling_role",
                    format!("ceiling association must link a floor to a ceiling, but `{}` is a {:?} and `{}` is a {:?}", fg.id, fg.role, cg.id, cg.role),
                )
                .at(cp.clone(), "")
                .help("write (floor id, ceiling id)"),
            );
        }
        if cg.z <= fg.z {
            out.push(
                Issue::error(
                    "world::ceiling_not_above",
                    format!(
                        "ceiling `{}` (z = {}) is not above its floor `{}` (z = {})",
                        cg.id, cg.z, fg.id, fg.z
                    ),
                )
                .at(cp.clone(), "ceiling below floor")
                .at(format!("{path}.polygons[{ci2}].z"), "ceiling height")
                .help("a ceiling must be higher than the floor it covers"),
            );
        }
        if let Some(&first) = seen.get(&(fi, ci2)) {
            out.push(
                Issue::error(
                    "world::duplicate_ceiling",
                    format!(
                        "ceiling `{}` is associated with floor `{}` twice",
                        cg.id, fg.id
                    ),
                )
                .at(cp.clone(), "duplicate")
                .at(format!("{path}.ceilings[{first}]"), "first association")
                .help("remove the repeated association"),
            );
        } else {
            seen.insert((fi, ci2), ci);
        }
    }
}

fn check_instances(w: &WorldFile, classes: &HashMap<&str, usize>, same: f64, out: &mut Vec<Issue>) {
    let mut by_name: HashMap<(&str, &str), usize> = HashMap::new();
    let mut name_any: HashMap<&str, usize> = HashMap::new();
    let mut used = vec![false; w.polyhedra.len()];
    for (ii, inst) in w.instances.iter().enumerate() {
        let ip = format!("instances[{ii}]");
        match classes.get(inst.class.as_str()) {
            Some(&pi) => used[pi] = true,
            None => {
                let mut cands: Vec<&str> = classes.keys().copied().collect();
                cands.sort_unstable();
                out.push(
                    Issue::error(
                        "world::unknown_class",
                        format!(
                            "instance `{}` is of class `{}`, which no polyhedron defines",
                            inst.name, inst.class
                        ),
                    )
                    .at(format!("{ip}.class"), "unknown class")
                    .help(crate::config::suggest(&inst.class, &cands, "class")),
                );
            }
        }
        if let Some(&first) = by_name.get(&(inst.class.as_str(), inst.name.as_str())) {
            out.push(
                Issue::error(
                    "world::duplicate_instance",
                    format!(
                        "class `{}` has two instances named `{}`",
                        inst.class, inst.name
                    ),
                )
                .at(format!("{ip}.name"), "second")
                .at(format!("instances[{first}].name"), "first")
                .help("give each instance its own name"),
            );
        } else {
            by_name.insert((&inst.class, &inst.name), ii);
            if let Some(&first) = name_any.get(inst.name.as_str()) {
                let other: &Instance = &w.instances[first];
                out.push(
                    Issue::warning(
                        "world::instance_name_reused",
                        format!("instance name `{}` is used by classes `{}` and `{}`", inst.name, other.class, inst.class),
                    )
                    .at(format!("{ip}.name"), "second use")
                    .at(format!("instances[{first}].name"), "first use")
                    .help("names are scoped by class, so this is legal, but reports are easier to read with unique names"),
                );
            } else {
                name_any.insert(&inst.name, ii);
            }
        }
    }
    // stacked: same class placed identically twice
    let mut placed: Vec<(usize, &Instance)> = Vec::new();
    for (ii, inst) in w.instances.iter().enumerate() {
        if let Some((first, _)) = placed.iter().find(|(_, o)| {
            o.class == inst.class
                && (o.position.0 - inst.position.0).abs() <= same
                && (o.position.1 - inst.position.1).abs() <= same
                && (o.position.2 - inst.position.2).abs() <= same
                && (o.pivot.0 - inst.pivot.0).abs() <= same
                && (o.pivot.1 - inst.pivot.1).abs() <= same
                && (o.rotation_deg - inst.rotation_deg).abs() <= 1e-9
        }) {
            out.push(
                Issue::warning(
                    "world::stacked_instances",
                    format!(
                        "instances `{}` and `{}` place class `{}` at the same place",
                        w.instances[*first].name, inst.name, inst.class
                    ),
                )
                .at(format!("instances[{ii}].position"), "same placement")
                .at(format!("instances[{first}].position"), "as this one")
                .help("one of them is probably a copy that was meant to move"),
            );
        } else {
            placed.push((ii, inst));
        }
    }
    for (pi, u) in used.iter().enumerate() {
        if !u {
            out.push(
                Issue::warning(
                    "world::unused_class",
                    format!(
                        "class `{}` has no instance, so it is not part of the world",
                        w.polyhedra[pi].class()
                    ),
                )
                .at(format!("polyhedra[{pi}].class"), "never instanced")
                .help("add an `Instance(...)` of it, or remove it"),
            );
        }
    }
}
