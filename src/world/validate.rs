//! Semantic checks of a world file. Every problem is reported (not just the
//! first), each with its own code, the place it occurs and a fix.

use std::collections::HashMap;

use super::geometry;
use super::schema::{
    Instance, Polygon, Polyhedron, PolyhedronSpec, Role, Vertex, VertexRef, WorldFile,
};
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
pub(crate) fn validate(w: &WorldFile) -> Vec<Issue> {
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

/// A polygon or prism outline being checked.
struct Outline<'a> {
    /// Path of the vertex list.
    vpath: String,
    vs: &'a [Vertex],
    pts: Vec<[f64; 2]>,
    obstacle: bool,
    same: f64,
    /// How findings name it: "outline" or "polygon `P1`".
    what: &'a str,
}

/// One shape check of an outline; `false` when the shape is too broken for
/// the checks after it.
type OutlineRule = fn(&Outline, &mut Vec<Issue>) -> bool;

/// The shape checks, in order; the first to fail stops the rest.
const OUTLINE_RULES: [OutlineRule; 7] = [
    finite_vertices,
    enough_vertices,
    not_too_many_vertices,
    no_repeated_vertex,
    nonzero_area,
    no_self_intersection,
    winding,
];

/// Shape checks shared by polygons and prism outlines. Returns false when the
/// polygon is too broken for further checks (of its `convex` flag).
fn check_outline(
    path: &str,
    vs: &[Vertex],
    obstacle: bool,
    same: f64,
    what: &str,
    out: &mut Vec<Issue>,
) -> bool {
    let vpath = if what == "outline" {
        path.to_string()
    } else {
        format!("{path}.vertices")
    };
    let o = Outline {
        vpath,
        vs,
        pts: points(vs),
        obstacle,
        same,
        what,
    };
    OUTLINE_RULES.iter().all(|rule| rule(&o, out))
}

fn finite_vertices(o: &Outline, _: &mut Vec<Issue>) -> bool {
    finite(o.vs) // reported by check_numbers
}

fn enough_vertices(o: &Outline, out: &mut Vec<Issue>) -> bool {
    let n = o.vs.len();
    if n >= 3 {
        return true;
    }
    out.push(
        Issue::error(
            "world::too_few_vertices",
            format!("{} has {n} vertices; a polygon needs at least 3", o.what),
        )
        .at(o.vpath.clone(), format!("{n} vertices"))
        .help("add the missing corners, in order around the polygon"),
    );
    false
}

fn not_too_many_vertices(o: &Outline, out: &mut Vec<Issue>) -> bool {
    if o.vs.len() <= MAX_POLYGON_VERTICES {
        return true;
    }
    out.push(
        Issue::error(
            "world::too_many_vertices",
            format!(
                "{} has {} vertices, more than the {MAX_POLYGON_VERTICES} a polygon may have",
                o.what,
                o.vs.len()
            ),
        )
        .at(o.vpath.clone(), "absurdly many vertices")
        .help(
            "split it into several polygons; the Spanagel hall floor, the largest known, has 254",
        ),
    );
    false
}

fn no_repeated_vertex(o: &Outline, out: &mut Vec<Issue>) -> bool {
    let (vs, n, vpath) = (o.vs, o.vs.len(), &o.vpath);
    let mut ok = true;
    for i in 0..n {
        let a = &vs[i];
        let b = &vs[(i + 1) % n];
        if (a.x - b.x).abs() <= o.same && (a.y - b.y).abs() <= o.same {
            ok = false;
            out.push(
                Issue::error(
                    "world::repeated_vertex",
                    format!("{} repeats the point ({}, {}) in consecutive vertices {i} and {}", o.what, a.x, a.y, (i + 1) % n),
                )
                .at(format!("{vpath}[{}]", (i + 1) % n), "same as the vertex before")
                .at(format!("{vpath}[{i}]"), "")
                .help("remove the duplicate vertex (the polygon closes itself; do not repeat the first vertex at the end)"),
            );
        }
    }
    ok
}

fn nonzero_area(o: &Outline, out: &mut Vec<Issue>) -> bool {
    // An area that overflows to NaN is not zero: the later checks judge it.
    let zero = geometry::signed_area(&o.pts).abs() <= o.same * o.same;
    if zero {
        out.push(
            Issue::error(
                "world::zero_area",
                format!("{} has zero area: its vertices are collinear", o.what),
            )
            .at(o.vpath.clone(), "collinear vertices")
            .help("a polygon must enclose an area; check for a mistyped coordinate"),
        );
    }
    !zero
}

fn no_self_intersection(o: &Outline, out: &mut Vec<Issue>) -> bool {
    let Some((i, j)) = geometry::self_intersection(&o.pts, o.same) else {
        return true;
    };
    let (n, vpath) = (o.vs.len(), &o.vpath);
    out.push(
        Issue::error(
            "world::self_intersection",
            format!(
                "{} crosses itself: edge {i}-{} meets edge {j}-{}",
                o.what,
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
    false
}

/// Obstacles wind counter-clockwise, enclosures clockwise. A wrong winding
/// leaves the shape sound for later checks.
fn winding(o: &Outline, out: &mut Vec<Issue>) -> bool {
    let (obstacle, what) = (o.obstacle, o.what);
    let ccw = geometry::signed_area(&o.pts) > 0.0;
    if ccw != obstacle {
        let (is, want, role) = if obstacle {
            ("clockwise", "counter-clockwise", "an obstacle")
        } else {
            ("counter-clockwise", "clockwise", "an enclosure")
        };
        out.push(
            Issue::error("world::winding", format!("{what} is {is}, but polygons of {role} must be {want}"))
                .at(o.vpath.clone(), is)
                .help(format!(
                    "reverse the vertex order (seen from above, x right, y up), or set `obstacle: {}` if this is {}",
                    !obstacle,
                    if obstacle { "an enclosure" } else { "an obstacle" }
                )),
        );
    }
    true
}

/// A polyhedron being checked: where it is, and the first use of each
/// polygon id and vertex name in it.
struct PolyhedronCheck<'a> {
    path: &'a str,
    p: &'a Polyhedron,
    same: f64,
    inch: f64,
    /// Polygon id -> index of the first polygon with it.
    ids: HashMap<&'a str, usize>,
    /// Vertex name -> (polygon, vertex) of its first use.
    names: HashMap<&'a str, (usize, usize)>,
}

impl<'a> PolyhedronCheck<'a> {
    fn new(path: &'a str, p: &'a Polyhedron, same: f64, inch: f64) -> PolyhedronCheck<'a> {
        let mut ids = HashMap::new();
        let mut names = HashMap::new();
        for (gi, g) in p.polygons.iter().enumerate() {
            ids.entry(g.id.as_str()).or_insert(gi);
            for (vi, v) in g.vertices.iter().enumerate() {
                if let Some(n) = &v.name {
                    names.entry(n.as_str()).or_insert((gi, vi));
                }
            }
        }
        PolyhedronCheck {
            path,
            p,
            same,
            inch,
            ids,
            names,
        }
    }

    fn polygon_path(&self, gi: usize) -> String {
        format!("{}.polygons[{gi}]", self.path)
    }

    /// The (polygon, vertex) a reference names, or why it names none.
    fn resolve(&self, r: &VertexRef) -> Result<(usize, usize), String> {
        match r {
            VertexRef::Name(n) => self
                .names
                .get(n.as_str())
                .copied()
                .ok_or_else(|| format!("no vertex is named `{n}`")),
            VertexRef::Index(id, i) => {
                let gi = *self
                    .ids
                    .get(id.as_str())
                    .ok_or_else(|| format!("no polygon has id `{id}`"))?;
                let len = self.p.polygons[gi].vertices.len();
                if *i < len {
                    Ok((gi, *i))
                } else {
                    Err(format!(
                        "polygon `{id}` has {len} vertices; index {i} is out of range"
                    ))
                }
            }
        }
    }

    /// "did you mean" among the polygon ids.
    fn suggest_id(&self, id: &str) -> String {
        let mut cands: Vec<&str> = self.ids.keys().copied().collect();
        cands.sort_unstable(); // HashMap order varies between runs
        crate::config::suggest(id, &cands, "polygon id")
    }
}

fn check_polyhedron(path: &str, p: &Polyhedron, same: f64, inch: f64, out: &mut Vec<Issue>) {
    let cx = PolyhedronCheck::new(path, p, same, inch);
    for (gi, g) in p.polygons.iter().enumerate() {
        for rule in POLYGON_RULES {
            rule(&cx, gi, g, out);
        }
    }
    check_vertical_edges(&cx, out);
    check_ceilings(&cx, out);
}

/// One check of the polygon at an index of a polyhedron.
type PolygonRule = fn(&PolyhedronCheck, usize, &Polygon, &mut Vec<Issue>);

/// The checks of each polygon, in order.
const POLYGON_RULES: [PolygonRule; 3] =
    [duplicate_polygon_id, duplicate_vertex_names, polygon_shape];

fn duplicate_polygon_id(cx: &PolyhedronCheck, gi: usize, g: &Polygon, out: &mut Vec<Issue>) {
    let first = cx.ids[g.id.as_str()];
    if first != gi {
        out.push(
            Issue::error(
                "world::duplicate_polygon_id",
                format!("polygon id `{}` is used twice", g.id),
            )
            .at(format!("{}.id", cx.polygon_path(gi)), "second use")
            .at(format!("{}.id", cx.polygon_path(first)), "first use")
            .help("give each polygon of a polyhedron its own id"),
        );
    }
}

fn duplicate_vertex_names(cx: &PolyhedronCheck, gi: usize, g: &Polygon, out: &mut Vec<Issue>) {
    for (vi, v) in g.vertices.iter().enumerate() {
        let Some(n) = &v.name else { continue };
        let (fg, fv) = cx.names[n.as_str()];
        if (fg, fv) != (gi, vi) {
            out.push(
                Issue::error(
                    "world::duplicate_vertex_name",
                    format!("vertex name `{n}` is used twice"),
                )
                .at(
                    format!("{}.vertices[{vi}]", cx.polygon_path(gi)),
                    "second use",
                )
                .at(
                    format!("{}.vertices[{fv}]", cx.polygon_path(fg)),
                    "first use",
                )
                .help("vertex names must be unique within a polyhedron"),
            );
        }
    }
}

/// The outline checks, then, for a sound shape, its `convex` flag.
fn polygon_shape(cx: &PolyhedronCheck, gi: usize, g: &Polygon, out: &mut Vec<Issue>) {
    let gp = cx.polygon_path(gi);
    let what = format!("polygon `{}`", g.id);
    let shape_ok = check_outline(&gp, &g.vertices, cx.p.obstacle, cx.same, &what, out);
    if shape_ok && g.convex && !geometry::is_convex(&points(&g.vertices), cx.same) {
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

/// A vertical edge whose two ends name vertices.
struct Edge<'a> {
    path: String,
    /// The lower end as written.
    lower_ref: &'a VertexRef,
    /// (polygon, vertex) of each end.
    lower: (usize, usize),
    upper: (usize, usize),
    index: usize,
    /// The first edge on the same lower vertex (`index` if this is it).
    first_on_lower: usize,
}

/// One check of a vertical edge whose ends resolve.
type EdgeRule = fn(&PolyhedronCheck, &Edge) -> Option<Issue>;

/// The checks of each vertical edge, in order.
const EDGE_RULES: [EdgeRule; 3] = [slanted_edge, edge_upward, duplicate_edge];

fn check_vertical_edges(cx: &PolyhedronCheck, out: &mut Vec<Issue>) {
    let ends: Vec<[Result<(usize, usize), String>; 2]> =
        cx.p.vertical_edges
            .iter()
            .map(|(lo, up)| [cx.resolve(lo), cx.resolve(up)])
            .collect();
    let mut first_on: HashMap<(usize, usize), usize> = HashMap::new();
    for (ei, e) in ends.iter().enumerate() {
        if let [Ok(l), Ok(_)] = e {
            first_on.entry(*l).or_insert(ei);
        }
    }
    for (ei, ((lo, up), e)) in cx.p.vertical_edges.iter().zip(&ends).enumerate() {
        let ep = format!("{}.vertical_edges[{ei}]", cx.path);
        for (k, (r, end)) in [(lo, &e[0]), (up, &e[1])].into_iter().enumerate() {
            if let Err(why) = end {
                out.push(unknown_end(cx, &ep, k, r, why));
            }
        }
        let [Ok(l), Ok(u)] = e else { continue };
        let edge = Edge {
            path: ep,
            lower_ref: lo,
            lower: *l,
            upper: *u,
            index: ei,
            first_on_lower: first_on[l],
        };
        out.extend(EDGE_RULES.iter().filter_map(|rule| rule(cx, &edge)));
    }
}

/// End `k` (0 lower, 1 upper) of the edge at `ep` names no vertex.
fn unknown_end(cx: &PolyhedronCheck, ep: &str, k: usize, r: &VertexRef, why: &str) -> Issue {
    let unknown_polygon = matches!(r, VertexRef::Index(id, _) if !cx.ids.contains_key(id.as_str()));
    let code = if unknown_polygon {
        "world::unknown_polygon"
    } else {
        "world::unknown_vertex"
    };
    let issue = Issue::error(code, format!("vertical edge refers to {r}: {why}")).at(
        format!("{ep}[{k}]"),
        if k == 0 { "lower end" } else { "upper end" },
    );
    match r {
        VertexRef::Name(n) => {
            let mut cands: Vec<&str> = cx.names.keys().copied().collect();
            cands.sort_unstable(); // HashMap order varies between runs
            issue.help(crate::config::suggest(n, &cands, "vertex name"))
        }
        VertexRef::Index(id, _) if unknown_polygon => issue.help(cx.suggest_id(id)),
        _ => issue.help("vertex indices count from 0"),
    }
}

fn slanted_edge(cx: &PolyhedronCheck, e: &Edge) -> Option<Issue> {
    let (l, u) = (e.lower, e.upper);
    let vl = &cx.p.polygons[l.0].vertices[l.1];
    let vu = &cx.p.polygons[u.0].vertices[u.1];
    let d = ((vl.x - vu.x).powi(2) + (vl.y - vu.y).powi(2)).sqrt();
    (d > VERTICAL_TOLERANCE_INCH * cx.inch).then(|| {
        Issue::error(
            "world::slanted_edge",
            format!(
                "vertical edge joins ({}, {}) to ({}, {}): its ends differ by {d:.3} in (x, y)",
                vl.x, vl.y, vu.x, vu.y
            ),
        )
        .at(e.path.clone(), "not vertical")
        .at(format!("{}.vertices[{}]", cx.polygon_path(l.0), l.1), "lower vertex")
        .at(format!("{}.vertices[{}]", cx.polygon_path(u.0), u.1), "upper vertex")
        .help("a vertical edge must join a vertex to the one directly above it; fix the coordinate or the reference")
    })
}

fn edge_upward(cx: &PolyhedronCheck, e: &Edge) -> Option<Issue> {
    let (zl, zu) = (cx.p.polygons[e.lower.0].z, cx.p.polygons[e.upper.0].z);
    (zu <= zl).then(|| {
        Issue::error(
            "world::edge_not_upward",
            format!("vertical edge goes from z = {zl} down to z = {zu}"),
        )
        .at(e.path.clone(), "goes downwards")
        .help("write the lower vertex first: (lower, upper)")
    })
}

fn duplicate_edge(cx: &PolyhedronCheck, e: &Edge) -> Option<Issue> {
    (e.first_on_lower != e.index).then(|| {
        Issue::error(
            "world::duplicate_edge",
            format!(
                "vertex {} already has a vertical edge; a vertex carries at most one",
                e.lower_ref
            ),
        )
        .at(e.path.clone(), "second edge on this lower vertex")
        .at(
            format!("{}.vertical_edges[{}]", cx.path, e.first_on_lower),
            "first edge",
        )
        .help("the legacy code silently ignored the second edge; remove one of them")
    })
}

/// A ceiling association whose two polygon ids exist.
struct CeilingLink {
    path: String,
    floor: usize,
    ceiling: usize,
    index: usize,
    /// The first association of the same pair (`index` if this is it).
    first: usize,
}

/// One check of a ceiling association whose polygons exist.
type CeilingRule = fn(&PolyhedronCheck, &CeilingLink) -> Option<Issue>;

/// The checks of each ceiling association, in order.
const CEILING_RULES: [CeilingRule; 3] = [ceiling_role, ceiling_above, duplicate_ceiling];

fn check_ceilings(cx: &PolyhedronCheck, out: &mut Vec<Issue>) {
    let pair = |f: &str, c: &str| Some((*cx.ids.get(f)?, *cx.ids.get(c)?));
    let mut first: HashMap<(usize, usize), usize> = HashMap::new();
    for (ci, (f, c)) in cx.p.ceilings.iter().enumerate() {
        if let Some(fc) = pair(f, c) {
            first.entry(fc).or_insert(ci);
        }
    }
    for (ci, (f, c)) in cx.p.ceilings.iter().enumerate() {
        let cp = format!("{}.ceilings[{ci}]", cx.path);
        for (k, id) in [f, c].into_iter().enumerate() {
            if !cx.ids.contains_key(id.as_str()) {
                out.push(
                    Issue::error(
                        "world::ceiling_unknown_polygon",
                        format!("ceiling association names polygon `{id}`, which does not exist"),
                    )
                    .at(format!("{cp}[{k}]"), "unknown polygon")
                    .help(cx.suggest_id(id)),
                );
            }
        }
        let Some((floor, ceiling)) = pair(f, c) else {
            continue;
        };
        let link = CeilingLink {
            path: cp,
            floor,
            ceiling,
            index: ci,
            first: first[&(floor, ceiling)],
        };
        out.extend(CEILING_RULES.iter().filter_map(|rule| rule(cx, &link)));
    }
}

fn ceiling_role(cx: &PolyhedronCheck, c: &CeilingLink) -> Option<Issue> {
    let (fg, cg) = (&cx.p.polygons[c.floor], &cx.p.polygons[c.ceiling]);
    (fg.role != Role::Floor || cg.role != Role::Ceiling).then(|| {
        Issue::error(
            "world::ceiling_role",
            format!("ceiling association must link a floor to a ceiling, but `{}` is a {:?} and `{}` is a {:?}", fg.id, fg.role, cg.id, cg.role),
        )
        .at(c.path.clone(), "")
        .help("write (floor id, ceiling id)")
    })
}

fn ceiling_above(cx: &PolyhedronCheck, c: &CeilingLink) -> Option<Issue> {
    let (fg, cg) = (&cx.p.polygons[c.floor], &cx.p.polygons[c.ceiling]);
    (cg.z <= fg.z).then(|| {
        Issue::error(
            "world::ceiling_not_above",
            format!(
                "ceiling `{}` (z = {}) is not above its floor `{}` (z = {})",
                cg.id, cg.z, fg.id, fg.z
            ),
        )
        .at(c.path.clone(), "ceiling below floor")
        .at(
            format!("{}.z", cx.polygon_path(c.ceiling)),
            "ceiling height",
        )
        .help("a ceiling must be higher than the floor it covers")
    })
}

fn duplicate_ceiling(cx: &PolyhedronCheck, c: &CeilingLink) -> Option<Issue> {
    let (fg, cg) = (&cx.p.polygons[c.floor], &cx.p.polygons[c.ceiling]);
    (c.first != c.index).then(|| {
        Issue::error(
            "world::duplicate_ceiling",
            format!(
                "ceiling `{}` is associated with floor `{}` twice",
                cg.id, fg.id
            ),
        )
        .at(c.path.clone(), "duplicate")
        .at(
            format!("{}.ceilings[{}]", cx.path, c.first),
            "first association",
        )
        .help("remove the repeated association")
    })
}

/// The instance rules, in the order their findings are reported: per
/// instance its class and its name, then placements, then unused classes.
fn check_instances(w: &WorldFile, classes: &HashMap<&str, usize>, same: f64, out: &mut Vec<Issue>) {
    let mut names = InstanceNames::default();
    let mut used = vec![false; w.polyhedra.len()];
    for (ii, inst) in w.instances.iter().enumerate() {
        match classes.get(inst.class.as_str()) {
            Some(&pi) => used[pi] = true,
            None => out.push(unknown_class(ii, inst, classes)),
        }
        out.extend(names.check(w, ii, inst));
    }
    stacked_instances(w, same, out);
    unused_classes(w, &used, out);
}

/// `world::unknown_class`: an instance of a class no polyhedron defines.
fn unknown_class(ii: usize, inst: &Instance, classes: &HashMap<&str, usize>) -> Issue {
    let mut cands: Vec<&str> = classes.keys().copied().collect();
    cands.sort_unstable();
    Issue::error(
        "world::unknown_class",
        format!(
            "instance `{}` is of class `{}`, which no polyhedron defines",
            inst.name, inst.class
        ),
    )
    .at(format!("instances[{ii}].class"), "unknown class")
    .help(crate::config::suggest(&inst.class, &cands, "class"))
}

/// The names seen so far: `world::duplicate_instance` (two instances of one
/// class with one name, an error) and `world::instance_name_reused` (one
/// name in two classes, legal: a warning).
#[derive(Default)]
struct InstanceNames<'w> {
    by_class: HashMap<(&'w str, &'w str), usize>,
    any_class: HashMap<&'w str, usize>,
}

impl<'w> InstanceNames<'w> {
    fn check(&mut self, w: &'w WorldFile, ii: usize, inst: &'w Instance) -> Option<Issue> {
        let ip = format!("instances[{ii}]");
        if let Some(&first) = self
            .by_class
            .get(&(inst.class.as_str(), inst.name.as_str()))
        {
            return Some(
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
        }
        self.by_class.insert((&inst.class, &inst.name), ii);
        let Some(&first) = self.any_class.get(inst.name.as_str()) else {
            self.any_class.insert(&inst.name, ii);
            return None;
        };
        let other: &Instance = &w.instances[first];
        Some(
            Issue::warning(
                "world::instance_name_reused",
                format!(
                    "instance name `{}` is used by classes `{}` and `{}`",
                    inst.name, other.class, inst.class
                ),
            )
            .at(format!("{ip}.name"), "second use")
            .at(format!("instances[{first}].name"), "first use")
            .help("names are scoped by class, so this is legal, but reports are easier to read with unique names"),
        )
    }
}

/// `world::stacked_instances`: one class placed identically twice (within
/// `same` world units).
fn stacked_instances(w: &WorldFile, same: f64, out: &mut Vec<Issue>) {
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
}

/// `world::unused_class`: a class with no instance is not part of the world.
fn unused_classes(w: &WorldFile, used: &[bool], out: &mut Vec<Issue>) {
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
