//! Binary glTF 2.0 (`.glb`): one node per world instance, named like the
//! SDF model, with one mesh whose primitives are that instance's faces, one
//! primitive per surface kind (material `floor`, `ceiling`, `wall`, `patch`).
//!
//! Axes: glTF is Y-up by specification (x right, y up, z towards the
//! viewer, metres), the robot frame Z-up, so positions and normals go over
//! as glTF `(x, y, z) = (robot x, robot z, -robot y)`: a proper rotation of
//! -90 degrees about x, which keeps every winding. Nodes carry no transform:
//! vertices are in world coordinates.
//!
//! Each face is a triangle fan (the faces are convex), its vertices its own
//! (flat shading: one normal per face). Triangles are wound
//! counter-clockwise seen from the face's front (free space, or the outside
//! of a solid) and normals point there, but every material is double-sided:
//! a viewer looks at the building from outside as well as from inside, a
//! wall of the model is a single sheet with no back face of its own, and a
//! flat patch (a ceiling light) has no front at all.
//!
//! The binary chunk holds, per primitive: positions (`f32` x 3), normals
//! (`f32` x 3), indices (`u32`), each in its own buffer view; every piece is
//! a multiple of 4 bytes, so all stay aligned. Position accessors carry
//! their `min` and `max`, as the specification requires.

use std::borrow::Cow;
use std::collections::BTreeMap;

use gltf_json as json;
use json::validation::{Checked, USize64};

use super::{ExportError, ExportFace, KINDS, Surfaces, kind_colour, kind_name};
use crate::view::scene::SurfaceKind;

/// A robot-frame point (or direction) in glTF axes (see the module docs).
pub(crate) fn gltf_from_robot(p: [f64; 3]) -> [f32; 3] {
    // `+ 0.0` turns a `-0.0` into `0.0`.
    [p[0] as f32 + 0.0, p[2] as f32 + 0.0, -(p[1] as f32) + 0.0]
}

/// The inverse of `gltf_from_robot` (for reading an export back).
pub fn robot_from_gltf(p: [f32; 3]) -> [f64; 3] {
    [p[0] as f64, -(p[2] as f64), p[1] as f64]
}

/// The `.glb` bytes of `s`.
pub(crate) fn write(s: &Surfaces) -> Result<Vec<u8>, ExportError> {
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(format!("modelsight {}", env!("CARGO_PKG_VERSION"))),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut bin: Vec<u8> = Vec::new();
    let buffer = root.push(json::Buffer {
        byte_length: USize64(0), // set below
        name: None,
        uri: None,
        extensions: None,
        extras: Default::default(),
    });

    // Materials: the kinds the world uses, in the fixed order.
    let used: Vec<SurfaceKind> = KINDS
        .into_iter()
        .filter(|k| {
            s.instances
                .iter()
                .any(|i| i.faces.iter().any(|f| f.kind == *k))
        })
        .collect();
    let mut materials = BTreeMap::new();
    for (k, kind) in used.iter().enumerate() {
        let c = kind_colour(*kind);
        root.push(json::Material {
            name: Some(kind_name(*kind).into()),
            double_sided: true,
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor([
                    c[0] as f32,
                    c[1] as f32,
                    c[2] as f32,
                    1.0,
                ]),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(0.9),
                ..Default::default()
            },
            ..Default::default()
        });
        materials.insert(kind_name(*kind), k as u32);
    }

    let mut nodes = Vec::new();
    for inst in &s.instances {
        let mut primitives = Vec::new();
        for kind in KINDS {
            let faces: Vec<&ExportFace> = inst.faces.iter().filter(|f| f.kind == kind).collect();
            if faces.is_empty() {
                continue;
            }
            let (positions, normals, indices) = triangles(&faces);
            let material = materials.get(kind_name(kind)).map(|&m| json::Index::new(m));
            let pos = push_vec3(&mut root, &mut bin, buffer, &positions, true);
            let nor = push_vec3(&mut root, &mut bin, buffer, &normals, false);
            let idx = push_indices(&mut root, &mut bin, buffer, &indices);
            let mut attributes = BTreeMap::new();
            attributes.insert(Checked::Valid(json::mesh::Semantic::Positions), pos);
            attributes.insert(Checked::Valid(json::mesh::Semantic::Normals), nor);
            primitives.push(json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: Some(idx),
                material,
                mode: Checked::Valid(json::mesh::Mode::Triangles),
                targets: None,
            });
        }
        // A mesh needs a primitive; an instance without faces is a bare node.
        let mesh = (!primitives.is_empty()).then(|| {
            root.push(json::Mesh {
                extensions: None,
                extras: Default::default(),
                name: Some(inst.name.clone()),
                primitives,
                weights: None,
            })
        });
        nodes.push(root.push(json::Node {
            mesh,
            name: Some(inst.name.clone()),
            ..Default::default()
        }));
    }
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some(s.name.clone()),
        nodes,
    });
    root.scene = Some(scene);
    root.buffers[0].byte_length = USize64::from(bin.len());

    let json_bytes =
        json::serialize::to_vec(&root).map_err(|e| ExportError::Gltf(e.to_string()))?;
    let glb = ::gltf::binary::Glb {
        header: ::gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0, // the writer computes it
        },
        json: Cow::Owned(json_bytes),
        bin: Some(Cow::Owned(bin)),
    };
    glb.to_vec().map_err(|e| ExportError::Gltf(e.to_string()))
}

/// Triangle fans of `faces`: positions, normals (glTF axes), indices.
fn triangles(faces: &[&ExportFace]) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>) {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut indices = Vec::new();
    for f in faces {
        let base = positions.len() as u32;
        let n = unit(gltf_from_robot(f.normal));
        for v in &f.vertices {
            positions.push(gltf_from_robot(*v));
            normals.push(n);
        }
        for i in 1..f.vertices.len().saturating_sub(1) as u32 {
            indices.extend_from_slice(&[base, base + i, base + i + 1]);
        }
    }
    (positions, normals, indices)
}

/// `v` renormalised in `f32` (the validator checks unit length in `f32`).
fn unit(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if l > 0.0 {
        [v[0] / l + 0.0, v[1] / l + 0.0, v[2] / l + 0.0]
    } else {
        v
    }
}

fn push_view(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    buffer: json::Index<json::Buffer>,
    bytes: &[u8],
    target: json::buffer::Target,
) -> json::Index<json::buffer::View> {
    let offset = bin.len();
    bin.extend_from_slice(bytes);
    // Every piece is a whole number of 4-byte values; pad anyway, should that change.
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    root.push(json::buffer::View {
        buffer,
        byte_length: USize64::from(bytes.len()),
        byte_offset: Some(USize64::from(offset)),
        byte_stride: None,
        name: None,
        target: Some(Checked::Valid(target)),
        extensions: None,
        extras: Default::default(),
    })
}

fn push_vec3(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    buffer: json::Index<json::Buffer>,
    values: &[[f32; 3]],
    bounds: bool,
) -> json::Index<json::Accessor> {
    let bytes: Vec<u8> = values
        .iter()
        .flat_map(|v| v.iter().flat_map(|c| c.to_le_bytes()))
        .collect();
    let view = push_view(root, bin, buffer, &bytes, json::buffer::Target::ArrayBuffer);
    let (min, max) = if bounds {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for v in values {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        (
            Some(json::Value::from(lo.to_vec())),
            Some(json::Value::from(hi.to_vec())),
        )
    } else {
        (None, None)
    };
    root.push(json::Accessor {
        buffer_view: Some(view),
        byte_offset: None,
        count: USize64::from(values.len()),
        component_type: Checked::Valid(json::accessor::GenericComponentType(
            json::accessor::ComponentType::F32,
        )),
        extensions: None,
        extras: Default::default(),
        type_: Checked::Valid(json::accessor::Type::Vec3),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    })
}

fn push_indices(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    buffer: json::Index<json::Buffer>,
    indices: &[u32],
) -> json::Index<json::Accessor> {
    let bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
    let view = push_view(
        root,
        bin,
        buffer,
        &bytes,
        json::buffer::Target::ElementArrayBuffer,
    );
    root.push(json::Accessor {
        buffer_view: Some(view),
        byte_offset: None,
        count: USize64::from(indices.len()),
        component_type: Checked::Valid(json::accessor::GenericComponentType(
            json::accessor::ComponentType::U32,
        )),
        extensions: None,
        extras: Default::default(),
        type_: Checked::Valid(json::accessor::Type::Scalar),
        min: None,
        max: None,
        name: None,
        normalized: false,
        sparse: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_go_over_as_the_module_says() {
        assert_eq!(gltf_from_robot([1.0, 2.0, 3.0]), [1.0, 3.0, -2.0]);
        assert_eq!(robot_from_gltf([1.0, 3.0, -2.0]), [1.0, 2.0, 3.0]);
        // No negative zero.
        let z = gltf_from_robot([0.0, 0.0, 0.0]);
        assert!(z.iter().all(|c| c.to_bits() == 0), "{z:?}");
    }

    #[test]
    fn a_fan_keeps_the_winding() {
        let f = ExportFace {
            kind: SurfaceKind::Floor,
            vertices: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            normal: [0.0, 0.0, 1.0],
            front_known: true,
        };
        let (p, n, i) = triangles(&[&f]);
        assert_eq!(i, [0, 1, 2, 0, 2, 3]);
        assert_eq!(n[0], [0.0, 1.0, 0.0]);
        // Counter-clockwise around the glTF normal (+y): (b - a) x (c - a) . n > 0.
        let (a, b, c) = (p[0], p[1], p[2]);
        let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let cy = e1[2] * e2[0] - e1[0] * e2[2];
        assert!(cy > 0.0);
    }
}
