//! The world as surfaces and edges in its vision frame (metres): what the
//! model view tests lines against and what the renderer shades.
//!
//! The 2-D+ surface semantics (see `DESIGN.md`):
//! - an *enclosure* (a polyhedron with `obstacle: false`) contributes its floor
//!   polygons as walkable floor and their associated ceiling polygons as
//!   ceiling cells; a wall stands on every floor-polygon edge (free space meets
//!   the outside of the floor polygon) from the floor up to the ceiling of the
//!   cell over that part of the edge, and a *step* wall stands wherever two
//!   cells of different height meet, from the lower ceiling to the higher
//!   (the header above a door jamb, 84 in to 102 in);
//! - every other polyhedron is a solid prism for each (floor, ceiling)
//!   association: bottom, top and one side quad per floor-outline edge;
//! - a polygon of a polyhedron in no association is a flat patch (a ceiling light).
//!
//! Every face is a planar *convex* polygon (concave ones are split by ear
//! clipping), which is what the exact hidden-line test needs.
//! The model lines are the model's own edges: every polygon edge and every
//! vertical edge of every instance, as the thesis draws them.

use std::sync::Arc;

use nalgebra::{Point3, Vector3};

use super::{EdgeKind, LineSource};
use crate::world::geometry::{contains, is_convex, signed_area};
use crate::world::schema::Role;
use crate::world::{InstanceModel, PolyhedronModel, World};

/// What kind of surface a face is (chooses its material in the renderer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceKind {
    /// Walkable floor, or the bottom of a prism.
    Floor,
    /// A ceiling cell, or the top of a prism.
    Ceiling,
    /// An enclosure wall, a height step, or the side of a prism.
    Wall,
    /// A flat patch (a single polygon, e.g. a ceiling light).
    Patch,
}

/// One planar convex face, vertices in the vision frame (metres).
#[derive(Debug, Clone, PartialEq)]
pub struct Face {
    /// Corners in order, vision frame, metres.
    pub vertices: Vec<Point3<f64>>,
    /// What kind of surface it is (floor, ceiling, wall, patch): its material in the renderer.
    pub kind: SurfaceKind,
    /// Index into [`Scene::instances`].
    pub instance: usize,
    /// Unit normal `n` and offset `c` of the face's plane, `n . p + c = 0`
    /// (zero normal for a degenerate face).
    pub normal: Vector3<f64>,
    /// The plane's offset `c` in `n . p + c = 0`, metres.
    pub offset: f64,
    /// The side the face is seen from, when it bounds a closed region.
    pub(crate) front: Option<Front>,
}

/// Which side of a face is its front: the side where `sign * (n . p + c) > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Front {
    pub(crate) sign: f64,
    pub(crate) closed: Closed,
}

/// What region a one-sided face bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Closed {
    /// The outside of a solid prism: its back faces never show.
    Solid,
    /// The free space of [`Scene::spaces`]`[i]`: its back faces do not show to a
    /// camera standing inside it.
    FreeSpace(usize),
}

/// The free space of one enclosure floor: above the floor polygon, below the
/// ceiling cells.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeSpace {
    /// The floor polygon, vision frame (x, y), metres.
    pub floor: Vec<[f64; 2]>,
    pub(crate) z: f64,
    /// The ceiling cells over the floor: each a polygon (x, y, metres) and its height, metres.
    pub cells: Vec<(Vec<[f64; 2]>, f64)>,
}

impl Face {
    pub(crate) fn new(vertices: Vec<Point3<f64>>, kind: SurfaceKind, instance: usize) -> Face {
        // Newell's method: robust for any planar polygon.
        let n = vertices.len();
        let mut normal = Vector3::zeros();
        let mut centroid = Vector3::zeros();
        for i in 0..n {
            let (p, q) = (vertices[i], vertices[(i + 1) % n]);
            normal += Vector3::new(
                (p.y - q.y) * (p.z + q.z),
                (p.z - q.z) * (p.x + q.x),
                (p.x - q.x) * (p.y + q.y),
            );
            centroid += p.coords;
        }
        let len = normal.norm();
        let normal = if len > 0.0 && len.is_finite() {
            normal / len
        } else {
            Vector3::zeros()
        };
        let offset = if n > 0 {
            -normal.dot(&(centroid / n as f64))
        } else {
            0.0
        };
        Face {
            vertices,
            kind,
            instance,
            normal,
            offset,
            front: None,
        }
    }

    /// Mark the face one-sided, seen from the side `dir` points to.
    fn facing(mut self, dir: Vector3<f64>, closed: Closed) -> Face {
        let d = self.normal.dot(&dir);
        if d != 0.0 {
            self.front = Some(Front {
                sign: d.signum(),
                closed,
            });
        }
        self
    }
}

/// One model edge, endpoints in the vision frame (metres).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneEdge {
    /// One end, vision frame, metres.
    pub a: Point3<f64>,
    /// The other end, vision frame, metres.
    pub b: Point3<f64>,
    pub(crate) vertical: bool,
    /// Which instance, polygon and vertices the edge comes from.
    pub source: LineSource,
}

/// An instance's names, for sources and materials.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneInstance {
    /// The instance's name in the world.
    pub name: String,
    pub(crate) class: String,
}

/// Surfaces and edges of a world, ready for any number of views.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// Every instance of the world, indexed by the faces and sources.
    pub instances: Vec<SceneInstance>,
    /// Every face of the world's surfaces.
    pub faces: Vec<Face>,
    /// Every model edge of the world.
    pub edges: Vec<SceneEdge>,
    /// Each enclosure floor's free space.
    pub spaces: Vec<FreeSpace>,
}

impl Scene {
    /// Whether an enclosure's free space is closed (its cells tile its floor).
    pub fn closed_spaces(&self) -> usize {
        self.faces
            .iter()
            .filter_map(|f| match f.front {
                Some(Front {
                    closed: Closed::FreeSpace(i),
                    ..
                }) => Some(i),
                _ => None,
            })
            .collect::<std::collections::BTreeSet<_>>()
            .len()
    }

    /// The free space a point stands in, if any (strictly between floor and ceiling).
    pub(crate) fn free_space_at(&self, p: &Point3<f64>) -> Option<usize> {
        let xy = [p.x, p.y];
        self.spaces.iter().position(|s| {
            p.z > s.z
                && contains(&s.floor, xy, 0.0)
                && s.cells
                    .iter()
                    .any(|(c, z)| p.z < *z && contains(c, xy, 0.0))
        })
    }

    /// Bounding box `(min, max)` of every edge endpoint, vision frame; `None` without edges.
    pub(crate) fn edge_bounds(&self) -> Option<(Point3<f64>, Point3<f64>)> {
        let mut it = self.edges.iter().flat_map(|e| [e.a, e.b]);
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.inf(&p), hi.sup(&p))))
    }
}

/// Offset of the probe points used to tell which cell lies beside an edge, metres
/// (far below any feature of a building model, far above rounding error).
const PROBE_M: f64 = 1e-5;
/// Tolerance for "this vertex lies on that edge", metres.
const ON_EDGE_M: f64 = 1e-7;

impl Scene {
    /// Build the surfaces and edges of every instance of `world`.
    pub fn build(world: &World) -> Scene {
        let mut scene = Scene::default();
        for inst in &world.instances {
            let Some(ph) = world.polyhedra.get(inst.class) else {
                continue;
            };
            scene.add_instance(inst, ph);
        }
        scene
    }

    /// Add one placed polyhedron: its edges and its surfaces.
    pub(crate) fn add_instance(&mut self, inst: &InstanceModel, ph: &PolyhedronModel) {
        let idx = self.instances.len();
        self.instances.push(SceneInstance {
            name: inst.name.clone(),
            class: ph.class.clone(),
        });
        // World-frame outlines of every polygon.
        let placed: Vec<Vec<[f64; 2]>> = ph
            .polygons
            .iter()
            .map(|g| {
                g.vertices
                    .iter()
                    .map(|v| {
                        let p = inst.place(*v, 0.0);
                        [p.x, p.y]
                    })
                    .collect()
            })
            .collect();
        let z_of = |gi: usize| ph.polygons.get(gi).map_or(0.0, |g| inst.position[2] + g.z);
        let (instance, class): (Arc<str>, Arc<str>) =
            (inst.name.as_str().into(), ph.class.as_str().into());
        let polygons: Vec<Arc<str>> = ph.polygons.iter().map(|g| g.id.as_str().into()).collect();
        let source = |gi: usize, vi: usize, kind: EdgeKind| LineSource {
            instance: instance.clone(),
            class: class.clone(),
            polygon: polygons.get(gi).cloned().unwrap_or_else(|| "".into()),
            vertex: vi,
            kind,
        };
        // Edges: every polygon edge, every vertical edge.
        for (gi, pts) in placed.iter().enumerate() {
            let z = z_of(gi);
            let n = pts.len();
            for i in 0..n {
                let (p, q) = (pts[i], pts[(i + 1) % n]);
                if p == q {
                    continue;
                }
                self.edges.push(SceneEdge {
                    a: Point3::new(p[0], p[1], z),
                    b: Point3::new(q[0], q[1], z),
                    vertical: false,
                    source: source(gi, i, EdgeKind::Horizontal),
                });
            }
        }
        for &((lg, lv), (ug, uv)) in &ph.vertical_edges {
            let (Some(lo), Some(up)) = (
                placed.get(lg).and_then(|p| p.get(lv)),
                placed.get(ug).and_then(|p| p.get(uv)),
            ) else {
                continue;
            };
            let (za, zb) = (z_of(lg), z_of(ug));
            if za == zb {
                continue;
            }
            self.edges.push(SceneEdge {
                a: Point3::new(lo[0], lo[1], za),
                b: Point3::new(up[0], up[1], zb),
                vertical: true,
                source: source(lg, lv, EdgeKind::Vertical),
            });
        }
        // Surfaces.
        if ph.obstacle {
            self.add_solid(idx, ph, &placed, &z_of);
        } else {
            self.add_enclosure(idx, ph, &placed, &z_of);
        }
    }

    fn push_polygon(
        &mut self,
        instance: usize,
        kind: SurfaceKind,
        outline: &[[f64; 2]],
        z: f64,
        front: Option<(f64, Closed)>,
    ) {
        for piece in convex_pieces(outline) {
            let f = Face::new(
                piece.iter().map(|p| Point3::new(p[0], p[1], z)).collect(),
                kind,
                instance,
            );
            self.faces.push(match front {
                Some((up, closed)) => f.facing(Vector3::new(0.0, 0.0, up), closed),
                None => f,
            });
        }
    }

    /// A wall quad on `p`-`q` from `z0` to `z1`, seen from the side `front.0` points to.
    fn push_wall(
        &mut self,
        instance: usize,
        p: [f64; 2],
        q: [f64; 2],
        z0: f64,
        z1: f64,
        front: Option<([f64; 2], Closed)>,
    ) {
        if z1 <= z0 || p == q {
            return;
        }
        let f = Face::new(
            vec![
                Point3::new(p[0], p[1], z0),
                Point3::new(q[0], q[1], z0),
                Point3::new(q[0], q[1], z1),
                Point3::new(p[0], p[1], z1),
            ],
            SurfaceKind::Wall,
            instance,
        );
        self.faces.push(match front {
            Some((d, closed)) => f.facing(Vector3::new(d[0], d[1], 0.0), closed),
            None => f,
        });
    }

    /// Obstacle polyhedra: a solid prism per (floor, ceiling) association, the
    /// rest flat patches.
    fn add_solid(
        &mut self,
        idx: usize,
        ph: &PolyhedronModel,
        placed: &[Vec<[f64; 2]>],
        z_of: &dyn Fn(usize) -> f64,
    ) {
        let mut used = vec![false; ph.polygons.len()];
        for &(f, c) in &ph.ceilings {
            let (Some(floor), Some(ceil)) = (placed.get(f), placed.get(c)) else {
                continue;
            };
            if let Some(u) = used.get_mut(f) {
                *u = true;
            }
            if let Some(u) = used.get_mut(c) {
                *u = true;
            }
            let (z0, z1) = (z_of(f), z_of(c));
            let up = if z1 >= z0 { 1.0 } else { -1.0 };
            self.push_polygon(
                idx,
                SurfaceKind::Floor,
                floor,
                z0,
                Some((-up, Closed::Solid)),
            );
            self.push_polygon(
                idx,
                SurfaceKind::Ceiling,
                ceil,
                z1,
                Some((up, Closed::Solid)),
            );
            // Outward across a side: right of p -> q for a counter-clockwise outline.
            let ccw = if signed_area(floor) >= 0.0 { 1.0 } else { -1.0 };
            let n = floor.len();
            for i in 0..n {
                let (p, q) = (floor[i], floor[(i + 1) % n]);
                let out = [ccw * (q[1] - p[1]), -ccw * (q[0] - p[0])];
                self.push_wall(
                    idx,
                    p,
                    q,
                    z0.min(z1),
                    z0.max(z1),
                    Some((out, Closed::Solid)),
                );
            }
        }
        for (gi, pts) in placed.iter().enumerate() {
            if !used.get(gi).copied().unwrap_or(true) {
                self.push_polygon(idx, SurfaceKind::Patch, pts, z_of(gi), None);
            }
        }
    }

    /// Enclosures: floor, ceiling cells, walls on the floor outline up to the
    /// cell above, steps between cells.
    fn add_enclosure(
        &mut self,
        idx: usize,
        ph: &PolyhedronModel,
        placed: &[Vec<[f64; 2]>],
        z_of: &dyn Fn(usize) -> f64,
    ) {
        for (fi, g) in ph.polygons.iter().enumerate() {
            if g.role != Role::Floor {
                continue;
            }
            let Some(floor) = placed.get(fi) else {
                continue;
            };
            let z_floor = z_of(fi);
            let mut cells: Vec<usize> = ph
                .ceilings
                .iter()
                .filter(|(f, _)| *f == fi)
                .map(|(_, c)| *c)
                .collect();
            if cells.is_empty() {
                cells = ph
                    .polygons
                    .iter()
                    .enumerate()
                    .filter(|(_, g)| g.role == Role::Ceiling)
                    .map(|(i, _)| i)
                    .collect();
            }
            let cell_pts: Vec<(&[[f64; 2]], f64)> = cells
                .iter()
                .filter_map(|&c| placed.get(c).map(|p| (p.as_slice(), z_of(c))))
                .collect();
            let highest = cell_pts
                .iter()
                .map(|c| c.1)
                .fold(f64::NEG_INFINITY, f64::max);
            // The free space is closed when the cells cover the floor polygon;
            // only then may its back faces be culled. Cells lie inside the
            // floor, so a total cell area short of the floor's means a hole.
            // (Overlapping cells could mask a hole; the Spanagel cells overlap
            // by about 70 in^2 at the elevator jambs and leave none, which
            // tests/view_geometry.rs checks by sampling.)
            let cell_area: f64 = cell_pts.iter().map(|(p, _)| signed_area(p).abs()).sum();
            let floor_area = signed_area(floor).abs();
            let closed = cell_area >= floor_area * (1.0 - 1e-9);
            let space = closed.then_some(Closed::FreeSpace(self.spaces.len()));
            self.spaces.push(FreeSpace {
                floor: floor.clone(),
                z: z_floor,
                cells: cell_pts.iter().map(|(p, z)| (p.to_vec(), *z)).collect(),
            });
            self.push_polygon(
                idx,
                SurfaceKind::Floor,
                floor,
                z_floor,
                space.map(|s| (1.0, s)),
            );
            for (pts, z) in &cell_pts {
                self.push_polygon(idx, SurfaceKind::Ceiling, pts, *z, space.map(|s| (-1.0, s)));
            }
            let cell_at = |p: [f64; 2], skip: Option<usize>| -> Option<f64> {
                cell_pts
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| Some(*i) != skip)
                    .find(|(_, (pts, _))| contains(pts, p, 0.0))
                    .map(|(_, c)| c.1)
            };
            let all_cell_vertices: Vec<[f64; 2]> =
                cell_pts.iter().flat_map(|c| c.0.iter().copied()).collect();
            // Walls on the floor outline, split wherever a cell boundary meets the edge.
            let n = floor.len();
            for i in 0..n {
                let (p, q) = (floor[i], floor[(i + 1) % n]);
                for (a, b) in split_at(p, q, &all_cell_vertices) {
                    let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
                    // The free-space side: the probe that falls inside the floor polygon.
                    let [l, r] = probes(a, b, mid);
                    let inside = if contains(floor, l, 0.0) { l } else { r };
                    let top = cell_at(inside, None).unwrap_or(if highest.is_finite() {
                        highest
                    } else {
                        z_floor
                    });
                    let into = [inside[0] - mid[0], inside[1] - mid[1]];
                    self.push_wall(idx, a, b, z_floor, top, space.map(|s| (into, s)));
                }
            }
            // Steps between cells, built from the lower side only.
            for (ci, (pts, z)) in cell_pts.iter().enumerate() {
                let m = pts.len();
                for i in 0..m {
                    let (p, q) = (pts[i], pts[(i + 1) % m]);
                    for (a, b) in split_at(p, q, &all_cell_vertices) {
                        let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
                        let [l, r] = probes(a, b, mid);
                        let outside = if contains(pts, l, 0.0) { r } else { l };
                        if let Some(other) = cell_at(outside, Some(ci))
                            && other > *z
                        {
                            // Free space lies under the higher ceiling.
                            let into = [outside[0] - mid[0], outside[1] - mid[1]];
                            self.push_wall(idx, a, b, *z, other, space.map(|s| (into, s)));
                        }
                    }
                }
            }
        }
    }
}

/// Points `PROBE_M` to the left and right of `mid` across the edge `a`-`b`.
fn probes(a: [f64; 2], b: [f64; 2], mid: [f64; 2]) -> [[f64; 2]; 2] {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = dx.hypot(dy).max(f64::MIN_POSITIVE);
    let (nx, ny) = (-dy / len * PROBE_M, dx / len * PROBE_M);
    [[mid[0] + nx, mid[1] + ny], [mid[0] - nx, mid[1] - ny]]
}

/// Split the segment `p`-`q` at every point of `cuts` lying on it.
fn split_at(p: [f64; 2], q: [f64; 2], cuts: &[[f64; 2]]) -> Vec<([f64; 2], [f64; 2])> {
    let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
    let len2 = dx * dx + dy * dy;
    if len2 == 0.0 {
        return Vec::new();
    }
    let len = len2.sqrt();
    let mut ts: Vec<f64> = vec![0.0, 1.0];
    for c in cuts {
        let t = ((c[0] - p[0]) * dx + (c[1] - p[1]) * dy) / len2;
        let off = ((c[0] - p[0]) * dy - (c[1] - p[1]) * dx).abs() / len;
        if off <= ON_EDGE_M && t * len > ON_EDGE_M && (1.0 - t) * len > ON_EDGE_M {
            ts.push(t);
        }
    }
    ts.sort_by(f64::total_cmp);
    ts.dedup_by(|a, b| (*a - *b) * len <= ON_EDGE_M);
    ts.windows(2)
        .filter_map(|w| match w {
            [t0, t1] => Some((
                [p[0] + dx * t0, p[1] + dy * t0],
                [p[0] + dx * t1, p[1] + dy * t1],
            )),
            _ => None,
        })
        .collect()
}

/// A simple polygon as convex pieces: itself when convex, else ear-clipped triangles.
pub(crate) fn convex_pieces(outline: &[[f64; 2]]) -> Vec<Vec<[f64; 2]>> {
    if outline.len() < 3 {
        return Vec::new();
    }
    if is_convex(outline, 1e-15) {
        return vec![outline.to_vec()];
    }
    ear_clip(outline)
}

/// Ear clipping of a simple polygon (either winding); collinear vertices are
/// dropped without emitting a triangle.
fn ear_clip(outline: &[[f64; 2]]) -> Vec<Vec<[f64; 2]>> {
    let mut pts: Vec<[f64; 2]> = outline.to_vec();
    if signed_area(&pts) < 0.0 {
        pts.reverse();
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut idx: Vec<usize> = (0..pts.len()).collect();
    let mut out = Vec::new();
    let mut guard = 0usize;
    while idx.len() > 3 && guard < 4 * pts.len() * pts.len() {
        guard += 1;
        let n = idx.len();
        let mut clipped = false;
        for k in 0..n {
            let (ia, ib, ic) = (idx[(k + n - 1) % n], idx[k], idx[(k + 1) % n]);
            let (a, b, c) = (pts[ia], pts[ib], pts[ic]);
            let turn = cross(a, b, c);
            let scale = (b[0] - a[0]).hypot(b[1] - a[1]) * (c[0] - b[0]).hypot(c[1] - b[1]);
            if turn.abs() <= 1e-12 * scale {
                idx.remove(k); // collinear: no area, drop the vertex
                clipped = true;
                break;
            }
            if turn < 0.0 {
                continue; // reflex
            }
            let blocked = idx.iter().any(|&j| {
                if j == ia || j == ib || j == ic {
                    return false;
                }
                let p = pts[j];
                cross(a, b, p) >= 0.0
                    && cross(b, c, p) >= 0.0
                    && cross(c, a, p) >= 0.0
                    && p != a
                    && p != b
                    && p != c
            });
            if !blocked {
                out.push(vec![a, b, c]);
                idx.remove(k);
                clipped = true;
                break;
            }
        }
        if !clipped {
            break; // not simple: give up on the rest rather than loop
        }
    }
    if idx.len() == 3 {
        let tri = vec![pts[idx[0]], pts[idx[1]], pts[idx[2]]];
        if cross(tri[0], tri[1], tri[2]).abs() > 0.0 {
            out.push(tri);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ear_clip_covers_the_area() {
        let l_shape = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        let tris = convex_pieces(&l_shape);
        let total: f64 = tris.iter().map(|t| signed_area(t).abs()).sum();
        assert!((total - 3.0).abs() < 1e-12, "area {total}");
        // Clockwise input with a collinear vertex.
        let mut cw = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        cw.reverse();
        let total: f64 = convex_pieces(&cw)
            .iter()
            .map(|t| signed_area(t).abs())
            .sum();
        assert!((total - 3.0).abs() < 1e-12, "area {total}");
    }

    #[test]
    fn split_finds_points_on_the_edge_only() {
        let parts = split_at(
            [0.0, 0.0],
            [10.0, 0.0],
            &[[3.0, 0.0], [5.0, 1.0], [0.0, 0.0], [7.0, 0.0]],
        );
        assert_eq!(parts.len(), 3);
        assert_eq!(parts[1], ([3.0, 0.0], [7.0, 0.0]));
    }
}
