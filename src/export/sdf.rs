//! The SDF world (SDFormat 1.9, what libsdformat 12 / Gazebo Fortress and
//! later read): one `<world>` holding a directional light and one static
//! `<model>` per world instance, with one link (`surfaces`) whose every face
//! is a `<visual>` and a `<collision>` sharing one primitive geometry. Robot
//! frame, metres; every model and link sits at the world origin, so each
//! geometry's `<pose>` is its place in the robot frame (a door's hinge and
//! opening are already in the faces).
//!
//! Geometry keeps the file self-contained (no meshes beside it):
//! - a rectangular face (every wall, height step and prism side; the
//!   rectangular floor and ceiling cells) is a `<box>` [`THICKNESS_M`] thick,
//!   a vertical one turned by yaw only;
//! - any other face (a concave floor's convex pieces, a polygonal cell) is a
//!   `<polyline>` of its outline extruded [`THICKNESS_M`]; a horizontal one
//!   (all of them in a 2-D+ world) lists its points in robot `x y`.
//!
//! The slab lies behind the face, on the side away from its front (the free
//! space, or the outside of a solid), so the face itself stays exactly on
//! the model's surface; a face without a known front (a flat patch) is
//! centred on its plane.
//!
//! Numbers are written with at most 6 decimals (micrometres) for lengths and
//! 9 for angles (radians), trailing zeros dropped, never `-0`.

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesText, Event};

use super::{ExportError, ExportFace, Surfaces, kind_colour, kind_name};

/// How thick each face's slab is, metres.
pub(crate) const THICKNESS_M: f64 = 0.01;

/// The SDF version written.
pub(crate) const SDF_VERSION: &str = "1.9";

/// The name of the world's light (no model gets it).
pub(crate) const LIGHT_NAME: &str = "modelsight_light";

/// The primitive geometry of one face.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Solid {
    /// A box centred at `pose`'s position, its edges along `pose`'s axes.
    Box { pose: Pose, size: [f64; 3] },
    /// `points` (in `pose`'s x-y plane) extruded `height` along its +z.
    Polyline {
        pose: Pose,
        points: Vec<[f64; 2]>,
        height: f64,
    },
}

/// An SDF pose: position, then roll, pitch, yaw (the rotation
/// `Rz(yaw) Ry(pitch) Rx(roll)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    pub(crate) xyz: [f64; 3],
    pub(crate) rpy: [f64; 3],
}

/// The SDF document of `s`.
pub(crate) fn write(s: &Surfaces) -> Result<Vec<u8>, ExportError> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    w.write_event(Event::Comment(BytesText::new(
        " Exported by modelsight (world export). Robot frame (REP 103: x forward, y left, z up), metres. \
One static model per world instance; each face is a visual and a collision of one box or polyline slab. ",
    )))?;
    w.create_element("sdf")
        .with_attribute(("version", SDF_VERSION))
        .write_inner_content(|w| {
            w.create_element("world")
                .with_attribute(("name", s.name.as_str()))
                .write_inner_content(|w| {
                    write_light(w)?;
                    for inst in &s.instances {
                        w.create_element("model")
                            .with_attribute(("name", inst.name.as_str()))
                            .write_inner_content(|w| {
                                text(w, "static", "true")?;
                                w.create_element("link")
                                    .with_attribute(("name", "surfaces"))
                                    .write_inner_content(|w| {
                                        for (k, f) in inst.faces.iter().enumerate() {
                                            write_face(w, k, f)?;
                                        }
                                        Ok(())
                                    })?;
                                Ok(())
                            })?;
                    }
                    Ok(())
                })?;
            Ok(())
        })?;
    let mut out = w.into_inner();
    out.push(b'\n');
    Ok(out)
}

type W = Writer<Vec<u8>>;

fn text(w: &mut W, name: &str, value: &str) -> std::io::Result<()> {
    w.create_element(name)
        .write_text_content(BytesText::new(value))?;
    Ok(())
}

fn write_light(w: &mut W) -> std::io::Result<()> {
    w.create_element("light")
        .with_attributes([("type", "directional"), ("name", LIGHT_NAME)])
        .write_inner_content(|w| {
            text(w, "cast_shadows", "false")?;
            text(w, "pose", "0 0 10 0 0 0")?;
            text(w, "diffuse", "0.8 0.8 0.8 1")?;
            text(w, "specular", "0.2 0.2 0.2 1")?;
            text(w, "direction", "-0.5 0.1 -0.9")?;
            Ok(())
        })?;
    Ok(())
}

/// The `<visual>` and `<collision>` of face `k`.
fn write_face(w: &mut W, k: usize, f: &ExportFace) -> std::io::Result<()> {
    let solid = solid_of(f, THICKNESS_M);
    let base = format!("face{k}_{}", kind_name(f.kind));
    let c = kind_colour(f.kind);
    let colour = format!("{} {} {} 1", len(c[0]), len(c[1]), len(c[2]));
    w.create_element("visual")
        .with_attribute(("name", format!("{base}_visual").as_str()))
        .write_inner_content(|w| {
            write_solid(w, &solid)?;
            w.create_element("material").write_inner_content(|w| {
                text(w, "ambient", &colour)?;
                text(w, "diffuse", &colour)?;
                Ok(())
            })?;
            Ok(())
        })?;
    w.create_element("collision")
        .with_attribute(("name", format!("{base}_collision").as_str()))
        .write_inner_content(|w| write_solid(w, &solid))?;
    Ok(())
}

fn write_solid(w: &mut W, s: &Solid) -> std::io::Result<()> {
    let pose = match s {
        Solid::Box { pose, .. } | Solid::Polyline { pose, .. } => pose,
    };
    text(w, "pose", &pose_text(pose))?;
    w.create_element("geometry").write_inner_content(|w| {
        match s {
            Solid::Box { size, .. } => {
                w.create_element("box").write_inner_content(|w| {
                    text(
                        w,
                        "size",
                        &format!("{} {} {}", len(size[0]), len(size[1]), len(size[2])),
                    )
                })?;
            }
            Solid::Polyline { points, height, .. } => {
                w.create_element("polyline").write_inner_content(|w| {
                    for p in points {
                        text(w, "point", &format!("{} {}", len(p[0]), len(p[1])))?;
                    }
                    text(w, "height", &len(*height))
                })?;
            }
        }
        Ok(())
    })?;
    Ok(())
}

fn pose_text(p: &Pose) -> String {
    format!(
        "{} {} {} {} {} {}",
        len(p.xyz[0]),
        len(p.xyz[1]),
        len(p.xyz[2]),
        angle(p.rpy[0]),
        angle(p.rpy[1]),
        angle(p.rpy[2])
    )
}

/// A length in metres as written: 6 decimals at most, no trailing zeros, no `-0`.
pub(crate) fn len(v: f64) -> String {
    fixed(v, 6)
}

/// An angle in radians as written: 9 decimals at most.
pub(crate) fn angle(v: f64) -> String {
    fixed(v, 9)
}

fn fixed(v: f64, decimals: usize) -> String {
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// The slab of face `f`, `t` thick (see the module docs).
pub(crate) fn solid_of(f: &ExportFace, t: f64) -> Solid {
    let n = f.normal;
    // The slab spans [lo, lo + t] along the normal: behind a face with a front.
    let lo = if f.front_known { -t } else { -t / 2.0 };
    if let Some((e1, e2)) = rectangle(&f.vertices) {
        let v0 = f.vertices[0];
        let centre = add(add(v0, scale(add(e1, e2), 0.5)), scale(n, lo + t / 2.0));
        let (l1, l2) = (norm(e1), norm(e2));
        let (u1, u2) = (scale(e1, 1.0 / l1), scale(e2, 1.0 / l2));
        // The box's z axis: whichever of (edge 1, edge 2, normal) is most vertical.
        let cands = [(u1, l1), (u2, l2), (n, t)];
        let zi = (0..3)
            .max_by(|&a, &b| cands[a].0[2].abs().total_cmp(&cands[b].0[2].abs()))
            .unwrap_or(2);
        let (mut z, zlen) = cands[zi];
        if z[2] < 0.0 {
            z = scale(z, -1.0);
        }
        // x: the first of the other two that is an edge.
        let xi = if zi == 0 { 1 } else { 0 };
        let (mut x, xlen) = cands[xi];
        let yi = 3 - zi - xi;
        let ylen = cands[yi].1;
        // Canonical yaw in (-90, 90] degrees: a box is the same turned half a turn about z.
        let yaw = x[1].atan2(x[0]);
        if yaw <= -std::f64::consts::FRAC_PI_2 || yaw > std::f64::consts::FRAC_PI_2 {
            x = scale(x, -1.0);
        }
        let y = cross(z, x);
        return Solid::Box {
            pose: Pose {
                xyz: centre,
                rpy: rpy_of([x, y, z]),
            },
            size: [xlen, ylen, zlen],
        };
    }
    // A polyline extruded along its frame's +z, which is the normal turned
    // to point up (or the normal itself for a vertical face).
    let s = if n[2] < 0.0 { -1.0 } else { 1.0 };
    let z = scale(n, s);
    // The slab along z: [min, min + t] of the span [s lo, s (lo + t)].
    let a = (s * lo).min(s * (lo + t));
    let v0 = f.vertices[0];
    let horizontal = z[0] == 0.0 && z[1] == 0.0;
    if horizontal {
        return Solid::Polyline {
            pose: Pose {
                xyz: [0.0, 0.0, v0[2] + a],
                rpy: [0.0; 3],
            },
            points: f.vertices.iter().map(|v| [v[0], v[1]]).collect(),
            height: t,
        };
    }
    // A tilted or vertical face: x horizontal in its plane, y = z cross x.
    let x = {
        let h = cross([0.0, 0.0, 1.0], z);
        scale(h, 1.0 / norm(h))
    };
    let y = cross(z, x);
    let origin = add(v0, scale(z, a));
    Solid::Polyline {
        pose: Pose {
            xyz: origin,
            rpy: rpy_of([x, y, z]),
        },
        points: f
            .vertices
            .iter()
            .map(|v| {
                let d = sub(*v, v0);
                [dot(d, x), dot(d, y)]
            })
            .collect(),
        height: t,
    }
}

/// The two edges from the first vertex if the face is a rectangle.
fn rectangle(v: &[[f64; 3]]) -> Option<([f64; 3], [f64; 3])> {
    let [v0, v1, v2, v3] = v else {
        return None;
    };
    let (e1, e2) = (sub(*v1, *v0), sub(*v3, *v0));
    let (l1, l2) = (norm(e1), norm(e2));
    if l1 == 0.0 || l2 == 0.0 {
        return None;
    }
    let tol = 1e-9 * (l1 + l2);
    let far = add(*v0, add(e1, e2));
    (dot(e1, e2).abs() <= tol * l1.max(l2) && norm(sub(far, *v2)) <= tol).then_some((e1, e2))
}

/// Roll, pitch, yaw of the rotation whose columns are `axes`.
fn rpy_of(axes: [[f64; 3]; 3]) -> [f64; 3] {
    let [x, y, z] = axes;
    // R = [x y z]: R[row][col]; R31 = x.z, R32 = y.z, R33 = z.z, R21 = x.y, R11 = x.x.
    let pitch = (-x[2]).clamp(-1.0, 1.0).asin();
    let roll = y[2].atan2(z[2]);
    let yaw = x[1].atan2(x[0]);
    [roll, pitch, yaw]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::scene::SurfaceKind;

    /// The rotation of an SDF pose's rpy applied to `v`.
    fn rotate(rpy: [f64; 3], v: [f64; 3]) -> [f64; 3] {
        let (sr, cr) = rpy[0].sin_cos();
        let (sp, cp) = rpy[1].sin_cos();
        let (sy, cy) = rpy[2].sin_cos();
        let r = [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ];
        [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
    }

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        norm(sub(a, b)) < 1e-9
    }

    #[test]
    fn numbers_are_fixed_and_never_negative_zero() {
        assert_eq!(len(2.4892), "2.4892");
        assert_eq!(len(-0.0000001), "0");
        assert_eq!(len(-0.0), "0");
        assert_eq!(len(3.0), "3");
        assert_eq!(len(-1.25), "-1.25");
        assert_eq!(angle(std::f64::consts::FRAC_PI_2), "1.570796327");
    }

    #[test]
    fn a_wall_is_a_box_behind_its_face_turned_by_yaw_only() {
        // A wall on x = 1 from y = 0 to 2, z 0..3, free space towards -x.
        let f = ExportFace {
            kind: SurfaceKind::Wall,
            vertices: vec![
                [1.0, 2.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 0.0, 3.0],
                [1.0, 2.0, 3.0],
            ],
            normal: [-1.0, 0.0, 0.0],
            front_known: true,
        };
        let Solid::Box { pose, size } = solid_of(&f, 0.01) else {
            panic!("not a box");
        };
        assert!(close(pose.xyz, [1.005, 1.0, 1.5]), "{pose:?}");
        assert_eq!((pose.rpy[0], pose.rpy[1]), (0.0, 0.0));
        // Every corner of the face is a corner of the box's face at -t/2 along the normal.
        let half = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
        let mut corners = Vec::new();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    let local = [sx * half[0], sy * half[1], sz * half[2]];
                    corners.push(add(pose.xyz, rotate(pose.rpy, local)));
                }
            }
        }
        for v in &f.vertices {
            assert!(
                corners.iter().any(|c| close(*c, *v)),
                "{v:?} not in {corners:?}"
            );
        }
        let mut s = size;
        s.sort_by(f64::total_cmp);
        assert!(close(s, [0.01, 2.0, 3.0]), "{size:?}");
    }

    #[test]
    fn a_floor_polygon_is_a_polyline_below_it() {
        let f = ExportFace {
            kind: SurfaceKind::Floor,
            vertices: vec![[0.0, 0.0, 0.5], [2.0, 0.0, 0.5], [1.0, 1.0, 0.5]],
            normal: [0.0, 0.0, 1.0],
            front_known: true,
        };
        let Solid::Polyline {
            pose,
            points,
            height,
        } = solid_of(&f, 0.01)
        else {
            panic!("not a polyline");
        };
        assert!(
            close(pose.xyz, [0.0, 0.0, 0.49]) && pose.rpy == [0.0; 3],
            "{pose:?}"
        );
        assert_eq!(points, [[0.0, 0.0], [2.0, 0.0], [1.0, 1.0]]);
        assert_eq!(height, 0.01);
        // A ceiling (front below): the slab above.
        let c = ExportFace {
            normal: [0.0, 0.0, -1.0],
            ..f.clone()
        };
        let Solid::Polyline { pose, .. } = solid_of(&c, 0.01) else {
            panic!("not a polyline");
        };
        assert!(close(pose.xyz, [0.0, 0.0, 0.5]), "{pose:?}");
    }

    #[test]
    fn a_tilted_triangle_keeps_its_points() {
        let n = {
            let v = [0.0, -1.0, 1.0];
            scale(v, 1.0 / norm(v))
        };
        let f = ExportFace {
            kind: SurfaceKind::Patch,
            vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 1.0]],
            normal: n,
            front_known: false,
        };
        let Solid::Polyline { pose, points, .. } = solid_of(&f, 0.01) else {
            panic!("not a polyline");
        };
        // Polyline point (u, v) at mid-height (z = t/2) lands on the face.
        for (p, v) in points.iter().zip(&f.vertices) {
            let world = add(pose.xyz, rotate(pose.rpy, [p[0], p[1], 0.005]));
            assert!(close(world, *v), "{world:?} vs {v:?}");
        }
    }
}
