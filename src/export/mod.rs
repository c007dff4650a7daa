//! A world's surfaces for simulators and viewers: an SDF world for Gazebo
//! (`sdf`) and binary glTF 2.0 ([`gltf`]).
//!
//! Both start from the same [`Surfaces`]: every face of
//! [`Scene::build`](crate::view::scene::Scene::build) (the 2-D+ surface rules
//! are applied there and only there), moved into the robot's global frame
//! (REP 103: x forward, y left, z up; metres) with
//! [`VisionFrame::vision_local_point_to_robot`](crate::frames::VisionFrame::vision_local_point_to_robot),
//! grouped by world instance, each face wound counter-clockwise seen from
//! its front (the free space, or the outside of a solid) where the scene
//! knows it.
//!
//! Instance names become model and node names: characters other than ASCII
//! letters, digits, `_`, `-` and `.` turn into `_`, and a name already taken
//! gets `_2`, `_3`, ... in instance order (two instances named `molding16`:
//! the second is `molding16_2`), so both formats name every instance once
//! and the same way.
//!
//! Exports are deterministic: the same world gives the same bytes (numbers
//! in fixed formats, no maps with a random order, no time stamps).

pub mod gltf;
pub(crate) mod sdf;

use std::collections::BTreeSet;

use crate::view::scene::{Scene, SurfaceKind};
use crate::world::World;

/// The formats of `world export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// SDF 1.9 (XML) for Gazebo: one static model per instance.
    Sdf,
    /// Binary glTF 2.0 (`.glb`): one mesh and one node per instance.
    Glb,
}

/// Why a world cannot be exported.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum ExportError {
    /// The world has no surfaces to export.
    #[error("world `{world}` has no surfaces: nothing to export")]
    #[diagnostic(
        code(export::empty),
        help("add an instance of a polyhedron to the world's `instances`")
    )]
    Empty {
        /// The world's name.
        world: String,
    },
    /// The SDF document cannot be written.
    #[error("cannot write the SDF document: {0}")]
    #[diagnostic(code(export::sdf))]
    Xml(#[from] std::io::Error),
    /// The glTF document cannot be written (the words say why).
    #[error("cannot write the glTF document: {0}")]
    #[diagnostic(code(export::gltf))]
    Gltf(String),
}

/// A world's surfaces in the robot frame, grouped by instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Surfaces {
    /// The world's name, made safe like the instance names.
    pub(crate) name: String,
    /// One per world instance, in the world's order (instances without
    /// surfaces included).
    pub instances: Vec<InstanceSurfaces>,
}

/// One instance's faces.
#[derive(Debug, Clone, PartialEq)]
pub struct InstanceSurfaces {
    /// Unique, sanitized (see the module docs): the model and node name.
    pub name: String,
    /// The name as the world file gives it.
    pub(crate) source_name: String,
    /// The polyhedron class.
    pub(crate) class: String,
    /// The instance's faces, robot frame, metres.
    pub faces: Vec<ExportFace>,
}

/// One planar convex face in the robot frame (metres).
#[derive(Debug, Clone, PartialEq)]
pub struct ExportFace {
    pub(crate) kind: SurfaceKind,
    /// Counter-clockwise seen from the side `normal` points to.
    pub(crate) vertices: Vec<[f64; 3]>,
    /// Unit normal, towards the front where `front_known`.
    pub normal: [f64; 3],
    /// Whether the scene knows the face's front (the free space it bounds,
    /// or the outside of a solid); a flat patch has none.
    pub front_known: bool,
}

impl Surfaces {
    /// Every face of `world` (see the module docs). Faces without area
    /// (fewer than three vertices, or no normal) are left out; a valid world
    /// has none. A world without any face is [`ExportError::Empty`].
    pub fn of(world: &World) -> Result<Surfaces, ExportError> {
        let scene = Scene::build(world);
        if scene.faces.is_empty() {
            return Err(ExportError::Empty {
                world: world.name.clone(),
            });
        }
        let names = unique_names(scene.instances.iter().map(|i| i.name.as_str()));
        let mut instances: Vec<InstanceSurfaces> = scene
            .instances
            .iter()
            .zip(names)
            .map(|(i, name)| InstanceSurfaces {
                name,
                source_name: i.name.clone(),
                class: i.class.clone(),
                faces: Vec::new(),
            })
            .collect();
        let frame = &world.frame;
        for f in &scene.faces {
            let Some(inst) = instances.get_mut(f.instance) else {
                continue;
            };
            if f.vertices.len() < 3 || f.normal.norm() == 0.0 {
                continue;
            }
            let (sign, front_known) = match f.front {
                Some(front) => (front.sign, true),
                None => (1.0, false),
            };
            let n = f.normal * sign;
            let mut vertices: Vec<[f64; 3]> = f
                .vertices
                .iter()
                .map(|p| frame.vision_local_point_to_robot([p.x, p.y, p.z]))
                .collect();
            // Newell's normal follows the vertex order; reverse where the
            // front is the other side, so the order is counter-clockwise
            // seen from the front.
            if sign < 0.0 {
                vertices.reverse();
            }
            let normal = frame.vision_local_vector_to_robot([n.x, n.y, n.z]);
            inst.faces.push(ExportFace {
                kind: f.kind,
                vertices,
                normal,
                front_known,
            });
        }
        let surfaces = Surfaces {
            name: sanitize(&world.name),
            instances,
        };
        // Only degenerate faces is no surface either (and a glTF buffer may not be empty).
        if surfaces.face_count() == 0 {
            return Err(ExportError::Empty {
                world: world.name.clone(),
            });
        }
        Ok(surfaces)
    }

    /// Number of faces, all instances.
    pub(crate) fn face_count(&self) -> usize {
        self.instances.iter().map(|i| i.faces.len()).sum()
    }
}

/// Export `world` in `format`: the file's bytes.
pub fn export(world: &World, format: Format) -> Result<Vec<u8>, ExportError> {
    let surfaces = Surfaces::of(world)?;
    match format {
        Format::Sdf => sdf::write(&surfaces),
        Format::Glb => gltf::write(&surfaces),
    }
}

/// `name` with every character other than ASCII letters, digits, `_`, `-`
/// and `.` replaced by `_`; never empty, never starting with `__` (SDF
/// reserves those names).
pub(crate) fn sanitize(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        s = "unnamed".into();
    }
    if s.starts_with("__") {
        s.insert(0, 'n');
    }
    s
}

/// Sanitized names, unique: a repeat gets the first free `_2`, `_3`, ...
/// Names in [`RESERVED`] are taken from the start.
pub(crate) fn unique_names<'a>(names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut used: BTreeSet<String> = RESERVED.iter().map(|s| s.to_string()).collect();
    names
        .map(|n| {
            let base = sanitize(n);
            let mut name = base.clone();
            let mut k = 2usize;
            while used.contains(&name) {
                name = format!("{base}_{k}");
                k += 1;
            }
            used.insert(name.clone());
            name
        })
        .collect()
}

/// Names the SDF world uses itself (its light), so no instance gets them.
pub(crate) const RESERVED: &[&str] = &[sdf::LIGHT_NAME];

/// The material name of a surface kind (both formats).
pub fn kind_name(kind: SurfaceKind) -> &'static str {
    match kind {
        SurfaceKind::Floor => "floor",
        SurfaceKind::Ceiling => "ceiling",
        SurfaceKind::Wall => "wall",
        SurfaceKind::Patch => "patch",
    }
}

/// Surface kinds in the fixed order of the exports.
pub(crate) const KINDS: [SurfaceKind; 4] = [
    SurfaceKind::Floor,
    SurfaceKind::Ceiling,
    SurfaceKind::Wall,
    SurfaceKind::Patch,
];

/// The base colour (linear RGB) of a surface kind: a light grey floor, white
/// ceiling, beige walls, a pale yellow for patches (lights).
pub(crate) fn kind_colour(kind: SurfaceKind) -> [f64; 3] {
    match kind {
        SurfaceKind::Floor => [0.45, 0.45, 0.42],
        SurfaceKind::Ceiling => [0.9, 0.9, 0.9],
        SurfaceKind::Wall => [0.75, 0.7, 0.6],
        SurfaceKind::Patch => [1.0, 0.95, 0.7],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_sanitized_and_unique_in_order() {
        let names = unique_names(
            [
                "molding16",
                "molding16",
                "door?",
                "",
                "__x",
                "a b&c",
                "molding16_2",
                sdf::LIGHT_NAME,
            ]
            .into_iter(),
        );
        assert_eq!(
            names,
            [
                "molding16",
                "molding16_2",
                "door_",
                "unnamed",
                "n__x",
                "a_b_c",
                "molding16_2_2",
                "modelsight_light_2",
            ]
        );
    }
}
