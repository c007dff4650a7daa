//! `world diff`: what changed in meaning between two worlds, not in text.
//!
//! Both worlds are compared in the robot's global frame (REP 103, metres),
//! which each declares its own way into (a sonar world has its own vision
//! frame and units). Instances are matched by name (and class) where the
//! names agree, then by geometry where they do not: enclosures by how much
//! their floors overlap, obstacles by congruent footprints, nearest first.
//! Then:
//! - a class of one name in both whose geometry differs is listed with the
//!   polygons and vertices that changed (ceilings among them);
//! - a matched instance placed differently is moved (how far its pivot
//!   went) and/or rotated (by how much), doors with their state;
//! - two enclosures of different classes (a hand-made hall and the one a
//!   sonar map made) have their walls compared piece by piece: how much of
//!   each lies within the tolerance of the other's and how far, and where
//!   each piece that does not match stands; and their ceilings' heights;
//! - an instance in one world only is added or removed, said with where it
//!   stands in the other: beyond its walls, at one of its walls, overhead,
//!   or in its free space. The first three are what a map such as sonar's
//!   cannot show (doors closed in their doorways, moldings, lights, rooms
//!   behind the walls), told apart from the last: a real difference.
//!
//! Everything within the tolerance is the same. The worlds agree when no
//! change is left.

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use super::footprint::{self, DoorState, Kind, point_segment};
use super::geometry::{contains, signed_area};
use super::schema::{Role, WorldFile};
use super::{PolyhedronModel, World};

/// How a pair of instances was matched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MatchedBy {
    /// By name (and class), or by name alone where it is unique (a class renamed).
    Name,
    /// By geometry: enclosures by floor overlap, obstacles by congruent footprints, nearest first.
    Geometry,
}

/// Where a part of one world stands in the other.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "where")]
pub enum Place {
    /// Outside the other world's floor: it has nothing there (a map ends
    /// at the walls it saw; rooms behind them are not in it).
    BeyondWalls,
    /// Along one of the other world's walls: a door closed in its doorway,
    /// a molding or a panel on the wall.
    AtWall,
    /// Above the floor with no height of its own: a light on the ceiling.
    Overhead,
    /// Across an opening of the other world (a wall from one of its walls to
    /// another over its floor: a doorway closed), where it has `door` if any.
    AcrossOpening {
        /// The door the other world has in that opening, if any (its instance name).
        door: Option<String>,
    },
    /// Within `offset_m` of the other world's walls, though beyond the
    /// tolerance: the same wall, moved.
    Displaced {
        /// Distance to the other world's nearest wall, metres.
        offset_m: f64,
    },
    /// In the other world's free space: a real difference.
    InFreeSpace,
}

impl Place {
    /// Is this something a partial map (sonar's) cannot show, rather than a
    /// difference in the space both worlds describe?
    pub fn unseen(&self) -> bool {
        matches!(
            self,
            Place::BeyondWalls | Place::AtWall | Place::Overhead | Place::AcrossOpening { .. }
        )
    }
}

/// A polygon of a class that differs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PolygonChange {
    /// The polygon's id in its class.
    pub id: String,
    /// Its role (floor, wall, ceiling, ...) in B, or in A when removed.
    pub role: Role,
    /// `added`, `removed`, or what changed: `height`, `role`, `convex`,
    /// `vertex count`, `vertices`.
    pub what: Vec<String>,
    /// Heights (metres) in A and B when it changed.
    pub z_m: Option<(f64, f64)>,
    /// Vertices that moved: index, name (B's, if any), how far (metres).
    pub vertices: Vec<(usize, Option<String>, f64)>,
}

/// A piece of wall in one world that is not within the tolerance of the other's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallPiece {
    /// Robot frame, metres.
    pub from: [f64; 2],
    /// The piece's other end (robot frame, metres).
    pub to: [f64; 2],
    /// Its length, metres.
    pub length_m: f64,
    /// Where it stands in the other world (flattened into the piece: `where` and its fields).
    #[serde(flatten)]
    pub place: Place,
}

/// How the walls of two enclosures of different classes agree.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallComparison {
    /// Total wall length of each, metres.
    pub a_length_m: f64,
    /// Total wall length of B, metres.
    pub b_length_m: f64,
    /// How much of each lies within the tolerance of the other's walls.
    pub a_matched_m: f64,
    /// How much of B's walls lies within the tolerance of A's, metres.
    pub b_matched_m: f64,
    /// The farthest a matched wall point lies from the other's walls.
    pub max_offset_m: f64,
    /// A's wall pieces not within the tolerance of B's walls.
    pub a_only: Vec<WallPiece>,
    /// B's wall pieces not within the tolerance of A's walls.
    pub b_only: Vec<WallPiece>,
    /// Ceiling cells whose heights differ beyond the tolerance: where (a
    /// point of the cell, robot frame), A's and B's height, and the area over
    /// which they differ (m^2).
    pub ceilings: Vec<CeilingChange>,
}

/// A ceiling cell whose height differs between the two worlds beyond the tolerance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CeilingChange {
    /// A point of the cell (robot frame, metres).
    pub at: [f64; 2],
    /// The ceiling polygon of A over that point (`instance/polygon`).
    pub a_cell: String,
    /// The ceiling polygon of B over that point.
    pub b_cell: String,
    /// A's ceiling height there, metres.
    pub a_height_m: f64,
    /// B's ceiling height there, metres.
    pub b_height_m: f64,
    /// The area over which the heights differ, m^2.
    pub area_m2: f64,
}

/// One difference.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "change")]
pub enum Change {
    /// In B only.
    Added {
        /// The instance's name in B.
        name: String,
        /// Its class in B.
        class: String,
        /// What kind of thing it is (enclosure, obstacle, door, ...).
        kind: Kind,
        /// Its footprint's centre, robot frame.
        at: [f64; 2],
        /// Where it stands in A.
        #[serde(flatten)]
        place: Place,
    },
    /// In A only.
    Removed {
        /// The instance's name in A.
        name: String,
        /// Its class in A.
        class: String,
        /// What kind of thing it is.
        kind: Kind,
        /// Its footprint's centre, robot frame, metres.
        at: [f64; 2],
        /// Where it stood, in B.
        #[serde(flatten)]
        place: Place,
    },
    /// Placed differently.
    Moved {
        /// A's name of the instance.
        name: String,
        /// B's name, when matched by geometry.
        b_name: String,
        /// Its class.
        class: String,
        /// What kind of thing it is.
        kind: Kind,
        /// Whether it was matched by name or by geometry.
        matched_by: MatchedBy,
        /// Its pivot in A and in B (robot frame).
        from: [f64; 2],
        /// Its pivot in B (robot frame, metres).
        to: [f64; 2],
        /// How far its pivot went, metres.
        moved_m: f64,
        /// Counter-clockwise, (-180, 180].
        rotated_deg: f64,
        /// The door's state in A and in B.
        door: Option<(DoorState, DoorState)>,
    },
    /// A class of this name in both whose geometry differs.
    ClassChanged {
        /// The class's name.
        class: String,
        /// `fixed`, `obstacle`, `vertical edges`, `ceiling links` when those differ.
        flags: Vec<String>,
        /// Each polygon added, removed or changed.
        polygons: Vec<PolygonChange>,
    },
    /// A class in one world only that no added or removed instance uses.
    ClassAdded {
        /// The class's name (in B only).
        class: String,
    },
    /// A class in A only that no removed instance uses.
    ClassRemoved {
        /// The class's name (in A only).
        class: String,
    },
    /// Two enclosures of different classes matched by geometry, whose walls
    /// or ceilings differ.
    Walls {
        /// The enclosure's name in A.
        a_name: String,
        /// The enclosure's name in B.
        b_name: String,
        /// How their walls and ceilings agree (flattened into the change).
        #[serde(flatten)]
        walls: Box<WallComparison>,
    },
}

/// A matched pair (kept for the report: what was compared with what).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pair {
    /// The instance's name in A.
    pub a: String,
    /// The instance's name in B.
    pub b: String,
    pub(crate) matched_by: MatchedBy,
}

/// The differences between two worlds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorldDiff {
    /// World A's path, as given.
    pub a: String,
    /// World B's path, as given.
    pub b: String,
    /// Everything within this distance is the same, metres.
    pub tolerance_m: f64,
    /// Pairs matched by geometry (by name is the rule, not listed).
    pub matched_by_geometry: Vec<Pair>,
    /// Enclosures compared wall by wall that agree within the tolerance.
    pub walls_agree: Vec<(String, String, WallComparison)>,
    /// What differs (none when the worlds agree).
    pub changes: Vec<Change>,
}

impl WorldDiff {
    /// Do the worlds agree within the tolerance?
    pub fn same(&self) -> bool {
        self.changes.is_empty()
    }
}

/// A world seen from above in the robot frame.
struct Placed<'w> {
    world: &'w World,
    kinds: Vec<(Kind, Option<DoorState>)>,
    /// Footprints, robot frame, by instance.
    prints: Vec<Vec<[f64; 2]>>,
    z: Vec<(f64, f64)>,
    /// Walls (robot frame) with their instance.
    walls: Vec<(usize, [f64; 2], [f64; 2])>,
    /// Enclosure floor polygons (robot frame).
    floors: Vec<(usize, Vec<[f64; 2]>)>,
    /// Ceiling cells of enclosures: instance, polygon id, height, outline.
    ceilings: Vec<(usize, String, f64, Vec<[f64; 2]>)>,
}

fn robot(w: &World, p: [f64; 2]) -> [f64; 2] {
    let r = w.frame.vision_local_point_to_robot([p[0], p[1], 0.0]);
    [r[0], r[1]]
}

impl<'w> Placed<'w> {
    fn new(world: &'w World) -> Placed<'w> {
        let kinds = footprint::kinds(world);
        let n = world.instances.len();
        let mut prints = vec![Vec::new(); n];
        let mut z = vec![(0.0, 0.0); n];
        let mut floors = Vec::new();
        for f in footprint::footprints(world) {
            let pts: Vec<[f64; 2]> = f.points.iter().map(|&p| robot(world, p)).collect();
            z[f.instance] = f.z;
            let inst = &world.instances[f.instance];
            let ph = &world.polyhedra[inst.class];
            if !ph.obstacle && ph.polygons[f.polygon].role == Role::Floor {
                floors.push((f.instance, pts.clone()));
            }
            prints[f.instance].extend(pts);
        }
        let walls = footprint::walls(world)
            .iter()
            .map(|w| (w.instance, robot(world, w.a), robot(world, w.b)))
            .collect();
        let mut ceilings = Vec::new();
        for (i, inst) in world.instances.iter().enumerate() {
            let ph = &world.polyhedra[inst.class];
            if ph.obstacle {
                continue;
            }
            for g in ph.polygons.iter().filter(|g| g.role == Role::Ceiling) {
                let pts = inst
                    .place_outline(g)
                    .into_iter()
                    .map(|p| robot(world, p))
                    .collect();
                ceilings.push((i, g.id.clone(), inst.position[2] + g.z, pts));
            }
        }
        Placed {
            world,
            kinds,
            prints,
            z,
            walls,
            floors,
            ceilings,
        }
    }

    fn name(&self, i: usize) -> &str {
        &self.world.instances[i].name
    }

    fn class(&self, i: usize) -> &str {
        &self.world.polyhedra[self.world.instances[i].class].class
    }

    fn on_floor(&self, p: [f64; 2]) -> bool {
        self.floors.iter().any(|(_, f)| contains(f, p, 1e-9))
    }

    fn to_walls(&self, p: [f64; 2]) -> f64 {
        self.walls
            .iter()
            .map(|&(_, a, b)| point_segment(p, a, b))
            .fold(f64::INFINITY, f64::min)
    }

    /// The pivot of instance `i` and its rotation, robot frame.
    fn pivot(&self, i: usize) -> ([f64; 2], f64) {
        let inst = &self.world.instances[i];
        let p = inst.place(inst.pivot, 0.0);
        (
            robot(self.world, [p.x, p.y]),
            inst.rotation + self.world.frame.transform.rotation_deg.to_radians(),
        )
    }

    /// The ceiling height over `p` (the smallest cell holding it).
    fn ceiling_at(&self, p: [f64; 2]) -> Option<(&str, f64)> {
        self.ceilings
            .iter()
            .filter(|c| contains(&c.3, p, 1e-9))
            .min_by(|x, y| signed_area(&x.3).abs().total_cmp(&signed_area(&y.3).abs()))
            .map(|c| (c.1.as_str(), c.2))
    }

    /// The nearest point of this world's walls to `p`, and its distance.
    fn nearest_wall_point(&self, p: [f64; 2]) -> Option<([f64; 2], f64)> {
        self.walls
            .iter()
            .map(|&(_, a, b)| {
                let q = footprint::closest_point(p, a, b);
                (q, dist(p, q))
            })
            .min_by(|x, y| x.1.total_cmp(&y.1))
    }

    /// Where instance `i` of `other` stands in this world.
    fn place_of(&self, other: &Placed, i: usize, tol: f64) -> Place {
        let pts = &other.prints[i];
        if pts.is_empty() {
            return Place::InFreeSpace;
        }
        let thickness = footprint::long_axis(pts).map_or(0.0, |(_, _, t)| t);
        let mut probe = pts.clone();
        probe.push(footprint::centroid(pts));
        // Thin things along a wall (a door in its jamb, a molding, a panel).
        if thickness <= THIN_M && probe.iter().all(|&p| self.to_walls(p) <= tol + AT_WALL_M) {
            return Place::AtWall;
        }
        let inside = probe
            .iter()
            .any(|&p| self.on_floor(p) && self.to_walls(p) > tol);
        if !inside {
            return Place::BeyondWalls;
        }
        let (lo, hi) = other.z[i];
        if hi - lo <= 0.0 && lo > 0.0 {
            return Place::Overhead;
        }
        Place::InFreeSpace
    }
}

/// Thicker than this, a thing at a wall is something a map sees on its own.
const THIN_M: f64 = 0.1;
/// A thin thing within this of a wall (beyond the tolerance) stands at it:
/// a door in a jamb 5.3 in (13.5 cm) deep, with a little to spare.
const AT_WALL_M: f64 = 0.15;

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn angle_deg(a: f64) -> f64 {
    let d = crate::frames::normalize_angle(a).to_degrees();
    if d.abs() < 1e-9 { 0.0 } else { d }
}

/// Compare world A with world B (both valid; see [`World::build`]).
pub fn diff(a: &WorldFile, b: &WorldFile, tolerance_m: f64) -> WorldDiff {
    let (wa, wb) = (World::build(a), World::build(b));
    let (pa, pb) = (Placed::new(&wa), Placed::new(&wb));
    let tol = tolerance_m;
    let Matching {
        pairs,
        free_a,
        free_b,
    } = match_instances(&pa, &pb, tol);
    let mut changes = class_changes(&pa, &pb, b, &free_a, &free_b, tol);

    // --- matched pairs -------------------------------------------------------
    let mut matched_by_geometry = Vec::new();
    let mut walls_agree = Vec::new();
    for &(i, j, by) in &pairs {
        if by == MatchedBy::Geometry {
            matched_by_geometry.push(Pair {
                a: pa.name(i).into(),
                b: pb.name(j).into(),
                matched_by: by,
            });
        }
        let same_class = pa.class(i) == pb.class(j);
        if pa.kinds[i].0 == Kind::Enclosure && !same_class {
            let cmp = compare_walls(&pa, i, &pb, j, tol);
            if cmp.a_only.is_empty() && cmp.b_only.is_empty() && cmp.ceilings.is_empty() {
                walls_agree.push((pa.name(i).into(), pb.name(j).into(), cmp));
            } else {
                changes.push(Change::Walls {
                    a_name: pa.name(i).into(),
                    b_name: pb.name(j).into(),
                    walls: Box::new(cmp),
                });
            }
            continue;
        }
        changes.extend(moved(&pa, &pb, (i, j, by), tol));
    }

    // --- in one world only ---------------------------------------------------
    for &j in &free_b {
        changes.push(Change::Added {
            name: pb.name(j).into(),
            class: pb.class(j).into(),
            kind: pb.kinds[j].0,
            at: footprint::centroid(&pb.prints[j]),
            place: pa.place_of(&pb, j, tol),
        });
    }
    for &i in &free_a {
        changes.push(Change::Removed {
            name: pa.name(i).into(),
            class: pa.class(i).into(),
            kind: pa.kinds[i].0,
            at: footprint::centroid(&pa.prints[i]),
            place: pb.place_of(&pa, i, tol),
        });
    }
    WorldDiff {
        a: wa.name.clone(),
        b: wb.name.clone(),
        tolerance_m,
        matched_by_geometry,
        walls_agree,
        changes,
    }
}

/// Instances of A paired with instances of B, and those left in one world.
struct Matching {
    /// `(instance in A, instance in B, how)`, in A's order.
    pairs: Vec<(usize, usize, MatchedBy)>,
    free_a: BTreeSet<usize>,
    free_b: BTreeSet<usize>,
}

/// Match instances: by name and class, by a name unique on both sides (a
/// class renamed), enclosures by overlap, obstacles by congruent footprints.
fn match_instances(pa: &Placed, pb: &Placed, tol: f64) -> Matching {
    let mut pairs: Vec<(usize, usize, MatchedBy)> = Vec::new();
    let mut free_a: BTreeSet<usize> = (0..pa.world.instances.len()).collect();
    let mut free_b: BTreeSet<usize> = (0..pb.world.instances.len()).collect();
    let key = |p: &Placed, i: usize| (p.name(i).to_string(), p.class(i).to_string());
    let by_key_b: BTreeMap<(String, String), usize> = (0..pb.world.instances.len())
        .map(|j| (key(pb, j), j))
        .collect();
    for i in 0..pa.world.instances.len() {
        if let Some(&j) = by_key_b.get(&key(pa, i))
            && free_b.contains(&j)
        {
            pairs.push((i, j, MatchedBy::Name));
            free_a.remove(&i);
            free_b.remove(&j);
        }
    }
    // Names unique on both sides (a class renamed).
    let unique = |p: &Placed, free: &BTreeSet<usize>| {
        let mut m: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for &i in free {
            m.entry(p.name(i).to_string()).or_default().push(i);
        }
        m.into_iter()
            .filter_map(|(k, v)| (v.len() == 1).then(|| (k, v[0])))
            .collect::<BTreeMap<String, usize>>()
    };
    let (ua, ub) = (unique(pa, &free_a), unique(pb, &free_b));
    for (name, &i) in &ua {
        if let Some(&j) = ub.get(name)
            && (pa.kinds[i].0 == Kind::Enclosure) == (pb.kinds[j].0 == Kind::Enclosure)
        {
            pairs.push((i, j, MatchedBy::Name));
            free_a.remove(&i);
            free_b.remove(&j);
        }
    }
    // Enclosures by overlap: the share of the smaller floor inside the other.
    for i in free_a.clone() {
        if pa.kinds[i].0 != Kind::Enclosure {
            continue;
        }
        let best = free_b
            .iter()
            .filter(|&&j| pb.kinds[j].0 == Kind::Enclosure)
            .map(|&j| (overlap(pa, i, pb, j), j))
            .filter(|&(o, _)| o >= 0.5)
            .max_by(|x, y| x.0.total_cmp(&y.0));
        if let Some((_, j)) = best {
            pairs.push((i, j, MatchedBy::Geometry));
            free_a.remove(&i);
            free_b.remove(&j);
        }
    }
    // Obstacles by congruent footprints, nearest first (within 2 m).
    let mut cands: Vec<(f64, usize, usize)> = Vec::new();
    for &i in &free_a {
        for &j in &free_b {
            if pa.kinds[i].0 == Kind::Enclosure || pb.kinds[j].0 == Kind::Enclosure {
                continue;
            }
            if congruent(&pa.prints[i], &pb.prints[j], tol)
                && (pa.z[i].0 - pb.z[j].0).abs() <= tol
                && (pa.z[i].1 - pb.z[j].1).abs() <= tol
            {
                let d = dist(
                    footprint::centroid(&pa.prints[i]),
                    footprint::centroid(&pb.prints[j]),
                );
                if d <= 2.0 {
                    cands.push((d, i, j));
                }
            }
        }
    }
    cands.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    for (_, i, j) in cands {
        if free_a.contains(&i) && free_b.contains(&j) {
            pairs.push((i, j, MatchedBy::Geometry));
            free_a.remove(&i);
            free_b.remove(&j);
        }
    }
    pairs.sort();
    Matching {
        pairs,
        free_a,
        free_b,
    }
}

/// Changes of classes: of one name in both and changed, or added or
/// removed without an instance.
fn class_changes(
    pa: &Placed,
    pb: &Placed,
    b: &WorldFile,
    free_a: &BTreeSet<usize>,
    free_b: &BTreeSet<usize>,
    tol: f64,
) -> Vec<Change> {
    let mut changes = Vec::new();
    let classes_b: BTreeMap<&str, &PolyhedronModel> = pb
        .world
        .polyhedra
        .iter()
        .map(|p| (p.class.as_str(), p))
        .collect();
    let classes_a: BTreeMap<&str, &PolyhedronModel> = pa
        .world
        .polyhedra
        .iter()
        .map(|p| (p.class.as_str(), p))
        .collect();
    for pa_ in &pa.world.polyhedra {
        if let Some(pb_) = classes_b.get(pa_.class.as_str())
            && let Some(c) = class_change(pa_, pb_, b, tol)
        {
            changes.push(c);
        }
    }
    let used_a: BTreeSet<&str> = free_a.iter().map(|&i| pa.class(i)).collect();
    let used_b: BTreeSet<&str> = free_b.iter().map(|&j| pb.class(j)).collect();
    for c in classes_b.keys() {
        if !classes_a.contains_key(c) && !used_b.contains(c) {
            let in_use = (0..pb.world.instances.len()).any(|j| pb.class(j) == *c);
            if !in_use {
                changes.push(Change::ClassAdded {
                    class: c.to_string(),
                });
            }
        }
    }
    for c in classes_a.keys() {
        if !classes_b.contains_key(c) && !used_a.contains(c) {
            let in_use = (0..pa.world.instances.len()).any(|i| pa.class(i) == *c);
            if !in_use {
                changes.push(Change::ClassRemoved {
                    class: c.to_string(),
                });
            }
        }
    }
    changes
}

/// A matched pair (not two enclosures of different classes) that moved or
/// turned by more than the tolerance.
fn moved(
    pa: &Placed,
    pb: &Placed,
    (i, j, by): (usize, usize, MatchedBy),
    tol: f64,
) -> Option<Change> {
    let same_class = pa.class(i) == pb.class(j);
    // Where A's geometry lands in B: the same local points through B's
    // placement when the class is the same, else the footprints' centres.
    let (from, ra) = pa.pivot(i);
    let (to, rb, worst) = if same_class {
        let ia = &pa.world.instances[i];
        let ib = &pb.world.instances[j];
        let to = {
            let p = ib.place(ia.pivot, 0.0);
            robot(pb.world, [p.x, p.y])
        };
        let rb = ib.rotation + pb.world.frame.transform.rotation_deg.to_radians();
        // The largest move of any vertex of the class (A's geometry).
        let worst = pa.world.polyhedra[ia.class]
            .polygons
            .iter()
            .flat_map(|g| g.vertices.iter().map(move |v| (*v, g.z)))
            .map(|(v, z)| {
                let p = ia.place(v, z);
                let q = ib.place(v, z);
                let (p, q) = (robot(pa.world, [p.x, p.y]), robot(pb.world, [q.x, q.y]));
                dist(p, q).max((ia.position[2] - ib.position[2]).abs())
            })
            .fold(0.0, f64::max);
        (to, rb, worst)
    } else {
        let (ca, cb) = (
            footprint::centroid(&pa.prints[i]),
            footprint::centroid(&pb.prints[j]),
        );
        let axis = |p: &[[f64; 2]]| {
            footprint::long_axis(p).map_or(0.0, |(a, b, _)| (b[1] - a[1]).atan2(b[0] - a[0]))
        };
        let (aa, ab) = (axis(&pa.prints[i]), axis(&pb.prints[j]));
        // A long axis has no direction: the turn is taken within +-90 deg.
        let mut turn = crate::frames::normalize_angle(ab - aa);
        if turn > std::f64::consts::FRAC_PI_2 {
            turn -= std::f64::consts::PI;
        } else if turn < -std::f64::consts::FRAC_PI_2 {
            turn += std::f64::consts::PI;
        }
        let worst = dist(ca, cb) + turn.abs() * footprint_radius(&pa.prints[i]);
        (cb, ra + turn, worst)
    };
    let from = if same_class {
        from
    } else {
        footprint::centroid(&pa.prints[i])
    };
    if worst > tol {
        let door = match (pa.kinds[i].1, pb.kinds[j].1) {
            (Some(x), Some(y)) => Some((x, y)),
            _ => None,
        };
        Some(Change::Moved {
            name: pa.name(i).into(),
            b_name: pb.name(j).into(),
            class: pa.class(i).into(),
            kind: pa.kinds[i].0,
            matched_by: by,
            from,
            to,
            moved_m: dist(from, to),
            rotated_deg: angle_deg(rb - ra),
            door,
        })
    } else {
        None
    }
}

fn footprint_radius(p: &[[f64; 2]]) -> f64 {
    let c = footprint::centroid(p);
    p.iter().map(|&q| dist(q, c)).fold(0.0, f64::max)
}

/// The share of the smaller of two enclosures' floors that lies inside the
/// other's (sampled on a grid of about 40,000 points over the smaller).
fn overlap(pa: &Placed, i: usize, pb: &Placed, j: usize) -> f64 {
    let fa: Vec<&Vec<[f64; 2]>> = pa
        .floors
        .iter()
        .filter(|f| f.0 == i)
        .map(|f| &f.1)
        .collect();
    let fb: Vec<&Vec<[f64; 2]>> = pb
        .floors
        .iter()
        .filter(|f| f.0 == j)
        .map(|f| &f.1)
        .collect();
    let area = |fs: &[&Vec<[f64; 2]>]| fs.iter().map(|f| signed_area(f).abs()).sum::<f64>();
    let (small, big) = if area(&fa) <= area(&fb) {
        (fa, fb)
    } else {
        (fb, fa)
    };
    let pts: Vec<[f64; 2]> = small.iter().flat_map(|f| f.iter().copied()).collect();
    if pts.is_empty() {
        return 0.0;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &pts {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let (mut inside, mut both) = (0usize, 0usize);
    const N: usize = 200;
    for u in 0..N {
        for v in 0..N {
            let p = [
                lo[0] + (hi[0] - lo[0]) * (u as f64 + 0.5) / N as f64,
                lo[1] + (hi[1] - lo[1]) * (v as f64 + 0.5) / N as f64,
            ];
            if small.iter().any(|f| contains(f, p, 0.0)) {
                inside += 1;
                if big.iter().any(|f| contains(f, p, 0.0)) {
                    both += 1;
                }
            }
        }
    }
    if inside == 0 {
        0.0
    } else {
        both as f64 / inside as f64
    }
}

/// Same shape within `tol`: as many vertices, the same sorted edge lengths.
fn congruent(a: &[[f64; 2]], b: &[[f64; 2]], tol: f64) -> bool {
    if a.len() != b.len() || a.is_empty() {
        return false;
    }
    let edges = |p: &[[f64; 2]]| {
        let mut e: Vec<f64> = (0..p.len())
            .map(|k| dist(p[k], p[(k + 1) % p.len()]))
            .collect();
        e.sort_by(f64::total_cmp);
        e
    };
    edges(a)
        .iter()
        .zip(edges(b))
        .all(|(x, y)| (x - y).abs() <= tol)
}

/// The differences of two classes of one name (local frames, metres).
fn class_change(
    a: &PolyhedronModel,
    b: &PolyhedronModel,
    fb: &WorldFile,
    tol: f64,
) -> Option<Change> {
    let mut flags = Vec::new();
    if a.fixed != b.fixed {
        flags.push("fixed".into());
    }
    if a.obstacle != b.obstacle {
        flags.push("obstacle".into());
    }
    let mut polygons = Vec::new();
    let names_b = vertex_names(fb, &b.class);
    for g in &a.polygons {
        match b.polygons.iter().position(|h| h.id == g.id) {
            None => polygons.push(PolygonChange {
                id: g.id.clone(),
                role: g.role,
                what: vec!["removed".into()],
                z_m: None,
                vertices: Vec::new(),
            }),
            Some(k) => {
                let h = &b.polygons[k];
                let mut what = Vec::new();
                if (g.z - h.z).abs() > tol {
                    what.push("height".into());
                }
                if g.role != h.role {
                    what.push("role".into());
                }
                if g.convex != h.convex {
                    what.push("convex".into());
                }
                let mut vertices = Vec::new();
                if g.vertices.len() != h.vertices.len() {
                    what.push(format!(
                        "vertex count {} -> {}",
                        g.vertices.len(),
                        h.vertices.len()
                    ));
                } else {
                    for (vi, (p, q)) in g.vertices.iter().zip(&h.vertices).enumerate() {
                        let d = dist(*p, *q);
                        if d > tol {
                            let name = names_b.get(&(h.id.clone(), vi)).cloned();
                            vertices.push((vi, name, d));
                        }
                    }
                    if !vertices.is_empty() {
                        what.push("vertices".into());
                    }
                }
                if !what.is_empty() {
                    polygons.push(PolygonChange {
                        id: g.id.clone(),
                        role: h.role,
                        what,
                        z_m: Some((g.z, h.z)),
                        vertices,
                    });
                }
            }
        }
    }
    for h in &b.polygons {
        if !a.polygons.iter().any(|g| g.id == h.id) {
            polygons.push(PolygonChange {
                id: h.id.clone(),
                role: h.role,
                what: vec!["added".into()],
                z_m: None,
                vertices: Vec::new(),
            });
        }
    }
    if a.vertical_edges != b.vertical_edges {
        flags.push("vertical edges".into());
    }
    if a.ceilings != b.ceilings {
        flags.push("ceiling links".into());
    }
    (!flags.is_empty() || !polygons.is_empty()).then(|| Change::ClassChanged {
        class: a.class.clone(),
        flags,
        polygons,
    })
}

/// (polygon id, vertex index) -> vertex name, for one class of a file.
fn vertex_names(f: &WorldFile, class: &str) -> BTreeMap<(String, usize), String> {
    use super::schema::PolyhedronSpec;
    let mut m = BTreeMap::new();
    for p in &f.polyhedra {
        if let PolyhedronSpec::Polyhedron(ph) = p
            && ph.class == class
        {
            for g in &ph.polygons {
                for (k, v) in g.vertices.iter().enumerate() {
                    if let Some(n) = &v.name {
                        m.insert((g.id.clone(), k), n.clone());
                    }
                }
            }
        }
    }
    m
}

// ------------------------------------------------------------------ walls ---

/// The parameters `t` in [0, 1] of segment `a`-`b` within `tol` of segment
/// `c`-`d`: one interval (the distance along a line to a segment is convex).
fn near_interval(
    a: [f64; 2],
    b: [f64; 2],
    c: [f64; 2],
    d: [f64; 2],
    tol: f64,
) -> Option<(f64, f64)> {
    let at = |t: f64| point_segment([a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t], c, d);
    // Ternary search for the nearest point, then bisection either side.
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if at(m1) <= at(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    let t0 = (lo + hi) / 2.0;
    if at(t0) > tol {
        return None;
    }
    let edge = |mut inside: f64, mut outside: f64| {
        if at(outside) <= tol {
            return outside;
        }
        for _ in 0..50 {
            let m = (inside + outside) / 2.0;
            if at(m) <= tol {
                inside = m;
            } else {
                outside = m;
            }
        }
        inside
    };
    Some((edge(t0, 0.0), edge(t0, 1.0)))
}

/// Union of intervals, sorted.
fn union(mut v: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    v.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (s, e) in v {
        match out.last_mut() {
            Some(l) if s <= l.1 + 1e-9 => l.1 = l.1.max(e),
            _ => out.push((s, e)),
        }
    }
    out
}

/// The walls of instance `i` of `x` against those of `y`: matched length,
/// the largest offset of a matched point, and the pieces that do not match.
fn one_side(x: &Placed, i: usize, y: &Placed, tol: f64) -> (f64, f64, f64, Vec<WallPiece>) {
    let (mut total, mut matched, mut worst) = (0.0, 0.0, 0.0f64);
    let mut pieces = Vec::new();
    let ys: Vec<([f64; 2], [f64; 2])> = y.walls.iter().map(|&(_, a, b)| (a, b)).collect();
    let near_band = (10.0 * tol).max(0.15);
    for &(_, a, b) in x.walls.iter().filter(|w| w.0 == i) {
        let len = dist(a, b);
        if len <= 0.0 {
            continue;
        }
        total += len;
        let bb = |p: [f64; 2], q: [f64; 2], m: f64| {
            (
                p[0].min(q[0]) - m,
                p[0].max(q[0]) + m,
                p[1].min(q[1]) - m,
                p[1].max(q[1]) + m,
            )
        };
        let (x0, x1, y0, y1) = bb(a, b, tol);
        let cover = union(
            ys.iter()
                .filter(|(c, d)| {
                    let (u0, u1, v0, v1) = bb(*c, *d, 0.0);
                    u1 >= x0 && u0 <= x1 && v1 >= y0 && v0 <= y1
                })
                .filter_map(|&(c, d)| near_interval(a, b, c, d, tol))
                .collect(),
        );
        let at = |t: f64| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
        for &(s, e) in &cover {
            matched += (e - s) * len;
            let steps = (((e - s) * len / 0.01).ceil() as usize).clamp(1, 2000);
            for k in 0..=steps {
                let p = at(s + (e - s) * k as f64 / steps as f64);
                worst = worst.max(y.to_walls(p));
            }
        }
        // The gaps between the covered intervals.
        let mut t = 0.0;
        let mut gaps = Vec::new();
        for &(s, e) in &cover {
            if s > t {
                gaps.push((t, s));
            }
            t = t.max(e);
        }
        if t < 1.0 {
            gaps.push((t, 1.0));
        }
        for (s, e) in gaps {
            let l = (e - s) * len;
            if l <= tol {
                continue; // a sliver at a corner
            }
            let (p, q) = (at(s), at(e));
            let offset = (0..=20)
                .map(|k| y.to_walls(at(s + (e - s) * k as f64 / 20.0)))
                .fold(0.0, f64::max);
            let mid = at((s + e) / 2.0);
            // Near a wall of `y`: the same wall moved, when the strip between
            // them is floor in either world (they disagree about it); when it
            // is solid in both, a face of the wall `y` does not model.
            let strip_free = y.nearest_wall_point(mid).is_some_and(|(f, _)| {
                let c = [(mid[0] + f[0]) / 2.0, (mid[1] + f[1]) / 2.0];
                x.on_floor(c) || y.on_floor(c)
            });
            let place = if offset <= near_band && strip_free {
                Place::Displaced { offset_m: offset }
            } else if !y.on_floor(mid) {
                Place::BeyondWalls
            } else if y.to_walls(p) <= near_band && y.to_walls(q) <= near_band {
                // A door of `y` standing along the piece.
                let door = (0..y.world.instances.len())
                    .filter(|&k| y.kinds[k].0 == Kind::Door)
                    .find(|&k| {
                        let c = footprint::centroid(&y.prints[k]);
                        point_segment(c, p, q) <= near_band
                    })
                    .map(|k| y.name(k).to_string());
                Place::AcrossOpening { door }
            } else {
                Place::InFreeSpace
            };
            pieces.push(WallPiece {
                from: p,
                to: q,
                length_m: l,
                place,
            });
        }
    }
    (total, matched, worst, pieces)
}

fn compare_walls(pa: &Placed, i: usize, pb: &Placed, j: usize, tol: f64) -> WallComparison {
    let (a_len, a_matched, wa, a_only) = one_side(pa, i, pb, tol);
    let (b_len, b_matched, wb, b_only) = one_side(pb, j, pa, tol);
    WallComparison {
        a_length_m: a_len,
        b_length_m: b_len,
        a_matched_m: a_matched,
        b_matched_m: b_matched,
        max_offset_m: wa.max(wb),
        a_only,
        b_only,
        ceilings: compare_ceilings(pa, pb, j, tol),
    }
}

/// B's ceiling cells sampled on a grid, against A's height over each point:
/// the cells (pairs of cells) whose heights differ beyond the tolerance.
fn compare_ceilings(pa: &Placed, pb: &Placed, j: usize, tol: f64) -> Vec<CeilingChange> {
    let mut out: BTreeMap<(String, String), CeilingChange> = BTreeMap::new();
    for (inst, id, zb, cell) in &pb.ceilings {
        if *inst != j {
            continue;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in cell {
            for c in 0..2 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        // A sample every 5 cm or so, 4 to 60 a side.
        let side = |k: usize| (((hi[k] - lo[k]) / 0.05).ceil() as usize).clamp(4, 60);
        let (nu, nv) = (side(0), side(1));
        let cell_area = (hi[0] - lo[0]) * (hi[1] - lo[1]) / (nu * nv) as f64;
        for u in 0..nu {
            for v in 0..nv {
                let p = [
                    lo[0] + (hi[0] - lo[0]) * (u as f64 + 0.5) / nu as f64,
                    lo[1] + (hi[1] - lo[1]) * (v as f64 + 0.5) / nv as f64,
                ];
                // Only where this cell is B's ceiling and A has a floor.
                if !contains(cell, p, 0.0)
                    || pb.ceiling_at(p).map(|c| c.0) != Some(id.as_str())
                    || !pa.on_floor(p)
                {
                    continue;
                }
                let Some((a_id, za)) = pa.ceiling_at(p) else {
                    continue;
                };
                if (za - zb).abs() <= tol {
                    continue;
                }
                let e = out
                    .entry((a_id.to_string(), id.clone()))
                    .or_insert(CeilingChange {
                        at: p,
                        a_cell: a_id.to_string(),
                        b_cell: id.clone(),
                        a_height_m: za,
                        b_height_m: *zb,
                        area_m2: 0.0,
                    });
                e.area_m2 += cell_area;
            }
        }
    }
    // Cells of less than a tenth of a square metre are sampling slivers at
    // an edge the two worlds draw a little apart.
    out.into_values().filter(|c| c.area_m2 >= 0.1).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_of_a_segment_near_another() {
        let (a, b) = ([0.0, 0.0], [10.0, 0.0]);
        // Within 0.02 of a segment 0.01 off: x from 2 - sqrt(0.02^2 - 0.01^2) to 5 + it.
        let (s, e) = near_interval(a, b, [2.0, 0.01], [5.0, 0.01], 0.02).unwrap();
        let r = (0.02f64.powi(2) - 0.01f64.powi(2)).sqrt();
        assert!(
            (s * 10.0 - (2.0 - r)).abs() < 1e-9 && (e * 10.0 - (5.0 + r)).abs() < 1e-9,
            "{s} {e}"
        );
        assert!(near_interval(a, b, [2.0, 1.0], [5.0, 1.0], 0.02).is_none());
        assert_eq!(
            union(vec![(0.5, 0.7), (0.0, 0.2), (0.1, 0.3)]),
            vec![(0.0, 0.3), (0.5, 0.7)]
        );
    }
}
