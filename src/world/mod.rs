//! The world model ("2-D+", thesis chapter IV.A): polyhedra of horizontal
//! polygons joined by vertical edges, placed by instances.
//!
//! [`schema`] is the file format; `validate` checks it; [`World`] is the
//! expanded, checked model in SI units that the model view consumes;
//! [`legacy`] imports the thesis's C construction files.

pub mod diff;
pub mod fmt;
pub mod footprint;
pub mod geometry;
pub mod legacy;
pub mod plan;
pub mod schema;
pub mod sonar;
pub(crate) mod validate;

use std::path::Path;

use nalgebra::{Point3, Vector2};
use serde::Serialize;

use crate::config::{Diagnostic, Document, FileKind, Issue, LoadError, RonFile};
use crate::frames::VisionFrame;
use crate::units::Units;
use schema::{PolyhedronSpec, Role, VertexRef, WorldFile};

/// A checked world in metres.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// The world file's `name`.
    pub name: String,
    /// The units the file was written in (for reporting back in them).
    pub units: Units,
    /// The vision frame: how the file's frame sits in the robot's, and its units.
    pub frame: VisionFrame,
    pub(crate) polyhedra: Vec<PolyhedronModel>,
    /// Every placement of a class, in file order.
    pub instances: Vec<InstanceModel>,
}

/// A polyhedron after prism shorthands are expanded; lengths in metres, local frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PolyhedronModel {
    pub(crate) class: String,
    pub(crate) fixed: bool,
    pub(crate) obstacle: bool,
    pub(crate) polygons: Vec<PolygonModel>,
    /// `(lower, upper)` as (polygon index, vertex index).
    pub(crate) vertical_edges: Vec<((usize, usize), (usize, usize))>,
    /// `(floor polygon index, ceiling polygon index)`.
    pub(crate) ceilings: Vec<(usize, usize)>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PolygonModel {
    pub(crate) id: String,
    pub(crate) z: f64,
    pub(crate) role: Role,
    pub(crate) convex: bool,
    pub(crate) vertices: Vec<[f64; 2]>,
}

/// One placement: `world = position + R(rotation) (local - pivot)`, rotation counter-clockwise.
#[derive(Debug, Clone, PartialEq)]
pub struct InstanceModel {
    /// The instance's name, unique in the world.
    pub name: String,
    /// Index into [`World::polyhedra`].
    pub(crate) class: usize,
    pub(crate) position: [f64; 3],
    pub(crate) pivot: [f64; 2],
    /// Rotation about the pivot, radians counter-clockwise.
    pub rotation: f64,
}

impl InstanceModel {
    /// A local point of the instanced polyhedron in the world's vision frame (metres).
    pub fn place(&self, local: [f64; 2], z: f64) -> Point3<f64> {
        let (s, c) = self.rotation.sin_cos();
        let d = Vector2::new(local[0] - self.pivot[0], local[1] - self.pivot[1]);
        Point3::new(
            self.position[0] + c * d.x - s * d.y,
            self.position[1] + s * d.x + c * d.y,
            self.position[2] + z,
        )
    }
}

impl InstanceModel {
    /// A polygon of the instanced polyhedron seen from above: its vertices
    /// placed, `(x, y)` in the world's vision frame (metres).
    pub(crate) fn place_outline(&self, g: &PolygonModel) -> Vec<[f64; 2]> {
        g.vertices
            .iter()
            .map(|v| {
                let p = self.place(*v, g.z);
                [p.x, p.y]
            })
            .collect()
    }
}

/// Counts of `world info`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Counts {
    /// Polyhedron classes (prisms included).
    pub polyhedra: usize,
    /// Polygons, after prism expansion.
    pub polygons: usize,
    /// Polygon vertices, after prism expansion.
    pub vertices: usize,
    /// Vertical edges, after prism expansion.
    pub vertical_edges: usize,
    /// Ceiling links (floor, ceiling), after prism expansion.
    pub ceilings: usize,
    /// Instances.
    pub instances: usize,
}

/// Axis-aligned bounding box in the file's units.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct BBox {
    /// The smallest `(x, y, z)` of the instanced geometry, file units.
    pub min: [f64; 3],
    /// The largest `(x, y, z)`, file units.
    pub max: [f64; 3],
}

/// `world info` as JSON.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct WorldInfo {
    /// The world file's `name`.
    pub name: String,
    /// The unit the file is written in.
    pub units: Units,
    /// How many of each thing the world holds.
    pub counts: Counts,
    /// The bounding box of the instanced geometry; `None` without instances.
    pub bbox: Option<BBox>,
    /// Each class with its number of instances.
    pub classes: std::collections::BTreeMap<String, usize>,
}

impl AsRef<VisionFrame> for World {
    fn as_ref(&self) -> &VisionFrame {
        &self.frame
    }
}

impl World {
    /// Parse, validate and build a world from `path`. Warnings do not fail the
    /// load; they are returned alongside.
    pub fn load(path: &Path) -> Result<(World, Vec<Diagnostic>), LoadError> {
        crate::config::load(path)
    }

    /// Parse, validate and build from a document already read.
    pub fn from_document(doc: &Document) -> Result<(World, Vec<Diagnostic>), LoadError> {
        crate::config::load_document(doc, Path::new(""))
    }

    /// Expand a *valid* file into the model (call `validate::validate` first).
    pub fn build(f: &WorldFile) -> World {
        let m = f.units.metres();
        let polyhedra: Vec<PolyhedronModel> = f.polyhedra.iter().map(|p| expand(p, m)).collect();
        let instances = f
            .instances
            .iter()
            .filter_map(|i| {
                let class = polyhedra.iter().position(|p| p.class == i.class)?;
                Some(InstanceModel {
                    name: i.name.clone(),
                    class,
                    position: [i.position.0 * m, i.position.1 * m, i.position.2 * m],
                    pivot: [i.pivot.0 * m, i.pivot.1 * m],
                    rotation: i.rotation_deg.to_radians(),
                })
            })
            .collect();
        World {
            name: f.name.clone(),
            units: f.units,
            frame: VisionFrame {
                transform: f.vision_to_robot,
                units: f.units,
            },
            polyhedra,
            instances,
        }
    }

    /// Counts, bounding box (of all instanced geometry, in file units) and classes.
    pub fn info(&self) -> WorldInfo {
        let counts = Counts {
            polyhedra: self.polyhedra.len(),
            polygons: self.polyhedra.iter().map(|p| p.polygons.len()).sum(),
            vertices: self
                .polyhedra
                .iter()
                .flat_map(|p| &p.polygons)
                .map(|g| g.vertices.len())
                .sum(),
            vertical_edges: self.polyhedra.iter().map(|p| p.vertical_edges.len()).sum(),
            ceilings: self.polyhedra.iter().map(|p| p.ceilings.len()).sum(),
            instances: self.instances.len(),
        };
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for inst in &self.instances {
            for g in &self.polyhedra[inst.class].polygons {
                for v in &g.vertices {
                    let p = inst.place(*v, g.z);
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                }
            }
        }
        let back = 1.0 / self.units.metres();
        let bbox = lo[0].is_finite().then(|| BBox {
            min: lo.map(|v| round6(v * back)),
            max: hi.map(|v| round6(v * back)),
        });
        let mut classes = std::collections::BTreeMap::new();
        for p in &self.polyhedra {
            classes.insert(p.class.clone(), 0);
        }
        for i in &self.instances {
            *classes
                .entry(self.polyhedra[i.class].class.clone())
                .or_insert(0) += 1;
        }
        WorldInfo {
            name: self.name.clone(),
            units: self.units,
            counts,
            bbox,
            classes,
        }
    }
}

impl World {
    /// The nearest wall or solid (anything reaching below `height_m`)
    /// straight to the left and to the right of `body`, a pose in the vision
    /// frame's own axes (metres, radians from the vision +x axis). Returned as
    /// robot-frame lateral positions: left positive, right negative; `None`
    /// on a side where nothing is hit (outside the building).
    pub(crate) fn lateral_walls(
        &self,
        body: crate::frames::Pose2,
        height_m: f64,
    ) -> (Option<f64>, Option<f64>) {
        let origin = [body.x, body.y];
        let left = [-body.theta.sin(), body.theta.cos()];
        let (mut best_left, mut best_right): (Option<f64>, Option<f64>) = (None, None);
        for inst in &self.instances {
            let ph = &self.polyhedra[inst.class];
            let zs = ph.polygons.iter().map(|g| inst.position[2] + g.z);
            let (lo, hi) = zs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| {
                (a.min(z), b.max(z))
            });
            // An enclosure's walls stand on its floor polygons; a solid blocks
            // only if it is a prism that reaches down to the robot's height.
            let blocks = if ph.obstacle {
                lo <= height_m && hi > lo
            } else {
                true
            };
            if !blocks {
                continue;
            }
            for g in ph.polygons.iter().filter(|g| g.role == Role::Floor) {
                let n = g.vertices.len();
                for i in 0..n {
                    let a = inst.place(g.vertices[i], g.z);
                    let b = inst.place(g.vertices[(i + 1) % n], g.z);
                    if let Some(t) = ray_hit(origin, left, [a.x, a.y], [b.x, b.y]) {
                        if t > 0.0 {
                            best_left = Some(best_left.map_or(t, |v| v.min(t)));
                        } else if t < 0.0 {
                            best_right = Some(best_right.map_or(t, |v| v.max(t)));
                        }
                    }
                }
            }
        }
        (best_left, best_right)
    }
}

impl World {
    /// Does the point `(x, y)` (vision frame's own axes, metres) stand on the
    /// floor of some enclosure (a floor polygon of a non-obstacle polyhedron)?
    pub(crate) fn on_floor(&self, x: f64, y: f64) -> bool {
        self.instances.iter().any(|inst| {
            let ph = &self.polyhedra[inst.class];
            !ph.obstacle
                && ph
                    .polygons
                    .iter()
                    .filter(|g| g.role == Role::Floor)
                    .any(|g| geometry::contains(&inst.place_outline(g), [x, y], 1e-9))
        })
    }
}

impl World {
    /// The floor polygons of every instance, placed (vision frame's own
    /// axes, metres): of enclosures (`obstacle: false`) or of solids.
    fn placed_floors(
        &self,
        obstacle: bool,
    ) -> impl Iterator<Item = (&InstanceModel, Vec<[f64; 2]>)> {
        self.instances.iter().flat_map(move |inst| {
            let ph = &self.polyhedra[inst.class];
            ph.polygons
                .iter()
                .filter(move |g| ph.obstacle == obstacle && g.role == Role::Floor)
                .map(move |g| {
                    let pts = g.vertices.iter().map(|v| {
                        let p = inst.place(*v, g.z);
                        [p.x, p.y]
                    });
                    (inst, pts.collect())
                })
        })
    }

    /// The distance from `(x, y)` to the nearest wall, when one is nearer
    /// than `within` (metres, vision frame's own axes): an edge of a floor
    /// polygon with no floor beyond it. An edge between two floor polygons
    /// (a doorway from one enclosure into the next) is not a wall.
    pub(crate) fn wall_within(&self, x: f64, y: f64, within: f64) -> Option<f64> {
        let mut near: Vec<([f64; 2], f64, [f64; 2])> = Vec::new();
        for (_, pts) in self.placed_floors(false) {
            for k in 0..pts.len() {
                let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                let (q, d) = nearest_on_segment([x, y], a, b);
                let e = [b[0] - a[0], b[1] - a[1]];
                let len = e[0].hypot(e[1]);
                if d < within && len > 0.0 {
                    near.push((q, d, [e[1] / len, -e[0] / len]));
                }
            }
        }
        let nearest = near.iter().map(|n| n.1).reduce(f64::min)?;
        // Is there a point off the floor within reach? Just past each near
        // edge (away from the point, or across it when the point is on
        // it), and around the point (a corner, where two edges meet, has
        // floor just past each of them).
        let step = 1e-4;
        let off = |p: [f64; 2]| !self.on_floor(p[0], p[1]);
        let past_an_edge = near.iter().any(|&(q, d, n)| {
            let dirs = if d > 1e-9 {
                vec![[(q[0] - x) / d, (q[1] - y) / d]]
            } else {
                vec![n, [-n[0], -n[1]]]
            };
            dirs.iter()
                .any(|u| off([q[0] + step * u[0], q[1] + step * u[1]]))
        });
        let around = || {
            (0..64).any(|k| {
                let a = k as f64 * std::f64::consts::TAU / 64.0;
                off([x + within * a.cos(), y + within * a.sin()])
            })
        };
        (past_an_edge || around()).then_some(nearest)
    }

    /// The instance of a solid (a door, a molding, a pillar: a polyhedron
    /// that is not an enclosure) whose volume holds the point `(x, y, z)`
    /// (metres, vision frame's own axes), if one does.
    pub(crate) fn solid_at(&self, x: f64, y: f64, z: f64) -> Option<&str> {
        self.placed_floors(true).find_map(|(inst, pts)| {
            let ph = &self.polyhedra[inst.class];
            let zs = ph.polygons.iter().map(|g| inst.position[2] + g.z);
            let (lo, hi) = zs.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), z| {
                (l.min(z), h.max(z))
            });
            (hi > lo && (lo..=hi).contains(&z) && geometry::contains(&pts, [x, y], 0.0))
                .then_some(inst.name.as_str())
        })
    }
}

/// The point of segment `a-b` nearest to `p`, and its distance.
fn nearest_on_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> ([f64; 2], f64) {
    let e = [b[0] - a[0], b[1] - a[1]];
    let len2 = e[0] * e[0] + e[1] * e[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + t * e[0], a[1] + t * e[1]];
    (q, (p[0] - q[0]).hypot(p[1] - q[1]))
}

/// Signed distance along the line `o + t d` (|d| = 1) to segment `a-b`, if the line crosses it.
fn ray_hit(o: [f64; 2], d: [f64; 2], a: [f64; 2], b: [f64; 2]) -> Option<f64> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let den = d[0] * e[1] - d[1] * e[0];
    if den.abs() < 1e-12 {
        return None; // parallel
    }
    let w = [a[0] - o[0], a[1] - o[1]];
    let t = (w[0] * e[1] - w[1] * e[0]) / den;
    let u = (w[0] * d[1] - w[1] * d[0]) / den;
    (0.0..=1.0).contains(&u).then_some(t)
}

fn round6(v: f64) -> f64 {
    let r = (v * 1e6).round() / 1e6;
    if r == 0.0 { 0.0 } else { r }
}

impl RonFile for World {
    const KIND: FileKind = FileKind::World;
    type Raw = WorldFile;

    /// The world is built only from a file without errors.
    fn check(raw: WorldFile, _base: &Path) -> (Option<World>, Vec<Issue>) {
        let issues = validate::validate(&raw);
        let world = (!issues.iter().any(Issue::is_error)).then(|| World::build(&raw));
        (world, issues)
    }
}

/// Parse and validate a world document: the file, and every finding; or the
/// syntax/type error that stopped parsing.
pub fn check_document(doc: &Document) -> Result<(WorldFile, Vec<Issue>), Issue> {
    let file: WorldFile = doc.parse()?;
    let issues = validate::validate(&file);
    Ok((file, issues))
}

fn expand(p: &PolyhedronSpec, m: f64) -> PolyhedronModel {
    match p {
        PolyhedronSpec::Prism(pr) => {
            let verts: Vec<[f64; 2]> = pr.outline.iter().map(|v| [v.x * m, v.y * m]).collect();
            let convex = geometry::is_convex(&verts, 1e-12);
            let n = verts.len();
            PolyhedronModel {
                class: pr.class.clone(),
                fixed: pr.fixed,
                obstacle: pr.obstacle,
                polygons: vec![
                    PolygonModel {
                        id: "bottom".into(),
                        z: pr.bottom * m,
                        role: Role::Floor,
                        convex,
                        vertices: verts.clone(),
                    },
                    PolygonModel {
                        id: "top".into(),
                        z: pr.top * m,
                        role: Role::Ceiling,
                        convex,
                        vertices: verts,
                    },
                ],
                vertical_edges: (0..n).map(|i| ((0, i), (1, i))).collect(),
                ceilings: vec![(0, 1)],
            }
        }
        PolyhedronSpec::Polyhedron(ph) => {
            // Name lookups through a map: the Spanagel hall has ~600 named
            // vertices and ~250 edges, too many for a linear search per end.
            let names: std::collections::HashMap<&str, (usize, usize)> = ph
                .polygons
                .iter()
                .enumerate()
                .flat_map(|(gi, g)| {
                    g.vertices
                        .iter()
                        .enumerate()
                        .filter_map(move |(vi, v)| Some((v.name.as_deref()?, (gi, vi))))
                })
                .collect();
            let find = |r: &VertexRef| -> Option<(usize, usize)> {
                match r {
                    VertexRef::Name(n) => names.get(n.as_str()).copied(),
                    VertexRef::Index(id, i) => ph
                        .polygons
                        .iter()
                        .position(|g| &g.id == id)
                        .map(|gi| (gi, *i)),
                }
            };
            let idx = |id: &str| ph.polygons.iter().position(|g| g.id == id);
            PolyhedronModel {
                class: ph.class.clone(),
                fixed: ph.fixed,
                obstacle: ph.obstacle,
                polygons: ph
                    .polygons
                    .iter()
                    .map(|g| PolygonModel {
                        id: g.id.clone(),
                        z: g.z * m,
                        role: g.role,
                        convex: g.convex,
                        vertices: g.vertices.iter().map(|v| [v.x * m, v.y * m]).collect(),
                    })
                    .collect(),
                vertical_edges: ph
                    .vertical_edges
                    .iter()
                    .filter_map(|(a, b)| Some((find(a)?, find(b)?)))
                    .collect(),
                ceilings: ph
                    .ceilings
                    .iter()
                    .filter_map(|(f, c)| Some((idx(f)?, idx(c)?)))
                    .collect(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::FramedPose;

    fn spanagel() -> World {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/spanagel-5th.ron");
        World::load(&path).unwrap().0
    }

    #[test]
    fn walls_near_a_point_are_edges_with_no_floor_beyond() {
        let w = spanagel();
        let m = 0.0254;
        // On the centre line: no wall within a metre.
        assert_eq!(w.wall_within(49.0 * m, 1000.0 * m, 1.0), None);
        // 1 in from the x = 0 wall (unbroken from y = 275.2 to 713.7 in).
        let d = w.wall_within(1.0 * m, 500.0 * m, 0.05).unwrap();
        assert!((d - 1.0 * m).abs() < 1e-12, "{d}");
        // On the x = 98 wall at the corner of the stairwell's door recess
        // (98..103.3 x 64.3..100 in): floor lies just past each of the two
        // edges that meet there, but not diagonally beyond the corner.
        assert_eq!(w.wall_within(98.0 * m, 100.0 * m, 0.03), Some(0.0));
        // Through the recess in the stairwell, 2 in from its far wall (x = 150).
        let d = w.wall_within(148.0 * m, 80.0 * m, 0.06).unwrap();
        assert!((d - 2.0 * m).abs() < 1e-9, "{d}");
        // At the recess's open side (x = 98, y = 80), nothing: floor both ways.
        assert_eq!(w.wall_within(98.0 * m, 80.0 * m, 0.03), None);
    }

    #[test]
    fn a_point_inside_a_door_panel_is_inside_its_solid() {
        let w = spanagel();
        let m = 0.0254;
        // door506: 1.75 x 35.5 in, its corner at (-5.3, 239.6) in, 83.5 in tall.
        assert_eq!(w.solid_at(-4.5 * m, 250.0 * m, 0.86), Some("door506"));
        assert_eq!(w.solid_at(-4.5 * m, 250.0 * m, 84.0 * m), None);
        assert_eq!(w.solid_at(49.0 * m, 250.0 * m, 0.86), None);
    }

    #[test]
    fn hallway_walls_beside_the_centre_line() {
        // On the centre line x = 49 in at y = 1000 in, looking down the hall
        // (heading 0 = +y in the Spanagel vision frame), the robot's left is
        // -x: the x = 0 wall, faced there by molding5 (y 975.2..1047.7, 0.2 in
        // thick). Its right is the x = 98 wall, faced by molding24 (y
        // 877.1..1079.1, 0.2 in thick). Both are 49 - 0.2 = 48.8 in away.
        let w = spanagel();
        let m = 0.0254;
        let body = FramedPose::vision(49.0, 1000.0, 0.0)
            .body_in(&w.frame)
            .unwrap();
        let (l, r) = w.lateral_walls(body, 0.8636);
        assert!((l.unwrap() - 48.8 * m).abs() < 1e-9, "{l:?}");
        assert!((r.unwrap() + 48.8 * m).abs() < 1e-9, "{r:?}");
        // Turned to face the x = 0 wall from 30 in away: the hall runs left-right.
        let facing = FramedPose::vision(30.0, 1000.0, 90.0)
            .body_in(&w.frame)
            .unwrap();
        let (l, r) = w.lateral_walls(facing, 0.8636);
        assert!(l.unwrap() > 1.0 && r.unwrap() < -1.0, "{l:?} {r:?}");
    }
}
