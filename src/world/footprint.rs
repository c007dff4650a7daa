//! A world seen from above: every instance's footprint, the walls of its
//! enclosures, and its doors, open or closed. What the plan draws and what
//! `world diff` compares; coordinates are the vision frame's own axes in
//! metres (as [`World`] holds them) unless a function says otherwise.

use super::World;
use super::geometry::signed_area;
use super::schema::Role;

/// One polygon of an instance seen from above.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Footprint {
    /// Index into [`World::instances`].
    pub(crate) instance: usize,
    /// Index of the polygon in its polyhedron.
    pub(crate) polygon: usize,
    /// The placed outline (vision frame, metres), in the file's order.
    pub(crate) points: Vec<[f64; 2]>,
    /// Lowest and highest z of the instance (metres, from the floor).
    pub(crate) z: (f64, f64),
}

/// What an instance is, seen from above.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// An enclosure (walls and floor; `obstacle: false`).
    Enclosure,
    /// A movable obstacle hung at a wall by its pivot: a door.
    Door,
    /// A fixed obstacle: moldings, lights, panels.
    Fixture,
    /// A movable obstacle that is not a door: a box.
    Obstacle,
}

/// A wall: one edge of an enclosure's floor polygon (vision frame, metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Wall {
    pub(crate) instance: usize,
    pub(crate) polygon: usize,
    /// The edge from vertex `edge` to the next.
    pub(crate) edge: usize,
    pub(crate) a: [f64; 2],
    pub(crate) b: [f64; 2],
}

/// A door's state, judged from where it stands: closed when its leaf spans
/// an opening (both ends of its long side at a wall or another door, its
/// middle clear of them), open otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DoorState {
    /// Its leaf spans an opening.
    Closed,
    /// It does not span an opening.
    Open,
}

/// How close (metres) a hinge or a leaf's end must be to a wall to stand at it.
pub(crate) const WALL_REACH_M: f64 = 0.05;

/// Every instance's footprint: its floor polygons placed, or, for a polyhedron
/// with none (a ceiling light), all its polygons.
pub(crate) fn footprints(world: &World) -> Vec<Footprint> {
    let mut out = Vec::new();
    for (i, inst) in world.instances.iter().enumerate() {
        let ph = &world.polyhedra[inst.class];
        let zs = ph.polygons.iter().map(|g| inst.position[2] + g.z);
        let z = zs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), z| {
            (lo.min(z), hi.max(z))
        });
        let floors: Vec<usize> = (0..ph.polygons.len())
            .filter(|&k| ph.polygons[k].role == Role::Floor)
            .collect();
        let chosen = if floors.is_empty() {
            (0..ph.polygons.len()).collect()
        } else {
            floors
        };
        for k in chosen {
            let points = inst.place_outline(&ph.polygons[k]);
            out.push(Footprint {
                instance: i,
                polygon: k,
                points,
                z,
            });
        }
    }
    out
}

/// The walls of every enclosure: the edges of its floor polygons.
pub(crate) fn walls(world: &World) -> Vec<Wall> {
    let mut out = Vec::new();
    for f in footprints(world) {
        let inst = &world.instances[f.instance];
        if world.polyhedra[inst.class].obstacle
            || world.polyhedra[inst.class].polygons[f.polygon].role != Role::Floor
        {
            continue;
        }
        let n = f.points.len();
        for e in 0..n {
            out.push(Wall {
                instance: f.instance,
                polygon: f.polygon,
                edge: e,
                a: f.points[e],
                b: f.points[(e + 1) % n],
            });
        }
    }
    out
}

/// The point of the segment `a`-`b` nearest to `p`.
pub(crate) fn closest_point(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [a[0] + t * dx, a[1] + t * dy]
}

/// Distance from `p` to the segment `a`-`b`.
pub(crate) fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let q = closest_point(p, a, b);
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Distance from `p` to the nearest wall (infinite when there is none).
pub(crate) fn to_walls(p: [f64; 2], walls: &[Wall]) -> f64 {
    walls
        .iter()
        .map(|w| point_segment(p, w.a, w.b))
        .fold(f64::INFINITY, f64::min)
}

/// The long axis of an outline: its two ends (the middles of the short
/// sides of its oriented box along its longest edge) and its thickness.
pub(crate) fn long_axis(points: &[[f64; 2]]) -> Option<([f64; 2], [f64; 2], f64)> {
    let n = points.len();
    let (mut best, mut dir) = (0.0, [1.0, 0.0]);
    for k in 0..n {
        let (a, b) = (points[k], points[(k + 1) % n]);
        let l = (b[0] - a[0]).hypot(b[1] - a[1]);
        if l > best {
            best = l;
            dir = [(b[0] - a[0]) / l, (b[1] - a[1]) / l];
        }
    }
    if best == 0.0 {
        return None;
    }
    let nrm = [-dir[1], dir[0]];
    let proj = |d: [f64; 2]| {
        points
            .iter()
            .map(move |p| p[0] * d[0] + p[1] * d[1])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    };
    let (u0, u1) = proj(dir);
    let (v0, v1) = proj(nrm);
    let vm = (v0 + v1) / 2.0;
    let at = |u: f64| [dir[0] * u + nrm[0] * vm, dir[1] * u + nrm[1] * vm];
    Some((at(u0), at(u1), v1 - v0))
}

/// Each instance's kind, and each door's state, by instance index.
pub(crate) fn kinds(world: &World) -> Vec<(Kind, Option<DoorState>)> {
    let walls = walls(world);
    let prints = footprints(world);
    let hinge_at_wall = |i: usize| {
        let inst = &world.instances[i];
        let p = inst.place(inst.pivot, 0.0);
        to_walls([p.x, p.y], &walls) <= WALL_REACH_M
    };
    let mut kinds: Vec<(Kind, Option<DoorState>)> = world
        .instances
        .iter()
        .enumerate()
        .map(|(i, inst)| {
            let ph = &world.polyhedra[inst.class];
            let k = if !ph.obstacle {
                Kind::Enclosure
            } else if ph.fixed {
                Kind::Fixture
            } else if hinge_at_wall(i) {
                Kind::Door
            } else {
                Kind::Obstacle
            };
            (k, None)
        })
        .collect();
    // The leaves of every door, for double doors whose leaves meet.
    let leaves: Vec<(usize, [f64; 2], [f64; 2], f64)> = prints
        .iter()
        .filter(|f| kinds[f.instance].0 == Kind::Door)
        .filter_map(|f| long_axis(&f.points).map(|(a, b, t)| (f.instance, a, b, t)))
        .collect();
    for &(i, a, b, t) in &leaves {
        let reach = WALL_REACH_M.max(t);
        let near = |p: [f64; 2]| {
            to_walls(p, &walls) <= reach
                || leaves
                    .iter()
                    .any(|&(j, c, d, _)| j != i && point_segment(p, c, d) <= reach)
        };
        let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
        let closed = near(a) && near(b) && to_walls(mid, &walls) > reach;
        kinds[i].1 = Some(if closed {
            DoorState::Closed
        } else {
            DoorState::Open
        });
    }
    kinds
}

/// The centroid of an outline (its vertices' mean when it has no area).
pub(crate) fn centroid(points: &[[f64; 2]]) -> [f64; 2] {
    let a = signed_area(points);
    let n = points.len();
    if a.abs() < 1e-12 || n < 3 {
        let k = n.max(1) as f64;
        return [
            points.iter().map(|p| p[0]).sum::<f64>() / k,
            points.iter().map(|p| p[1]).sum::<f64>() / k,
        ];
    }
    let (mut cx, mut cy) = (0.0, 0.0);
    for i in 0..n {
        let (p, q) = (points[i], points[(i + 1) % n]);
        let c = p[0] * q[1] - q[0] * p[1];
        cx += (p[0] + q[0]) * c;
        cy += (p[1] + q[1]) * c;
    }
    [cx / (6.0 * a), cy / (6.0 * a)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spanagel() -> World {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/spanagel-5th.ron");
        World::load(&path).unwrap().0
    }

    #[test]
    fn the_spanagel_doors_are_doors_and_closed() {
        let w = spanagel();
        let kinds = kinds(&w);
        for (i, inst) in w.instances.iter().enumerate() {
            let class = &w.polyhedra[inst.class].class;
            let (k, state) = kinds[i];
            if class.ends_with("door") {
                assert_eq!(k, Kind::Door, "{}", inst.name);
                assert_eq!(state, Some(DoorState::Closed), "{}", inst.name);
            } else if class == "front_hall" {
                assert_eq!(k, Kind::Enclosure);
            } else {
                assert_eq!(k, Kind::Fixture, "{}", inst.name);
            }
        }
    }

    #[test]
    fn a_door_swung_open_is_open() {
        let mut w = spanagel();
        let i = w
            .instances
            .iter()
            .position(|i| i.name == "door512")
            .unwrap();
        w.instances[i].rotation = 90f64.to_radians();
        assert_eq!(kinds(&w)[i], (Kind::Door, Some(DoorState::Open)));
    }
}
