//! The world file format (`worlds/*.ron`), exactly as people write it.
//!
//! ```ron
//! World(
//!     name: "corridor",
//!     units: inch,
//!     vision_to_robot: (rotation_deg: 0.0, translation: (0.0, 0.0), heading_zero: plus_x),
//!     polyhedra: [
//!         Prism(class: "box", fixed: false, obstacle: true,
//!               outline: [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)],
//!               bottom: 0.0, top: 12.0),
//!     ],
//!     instances: [
//!         Instance(name: "box1", class: "box", position: (40.0, 200.0, 0.0)),
//!     ],
//! )
//! ```
//!
//! These types are the file's shape only; [`crate::world::World`] is the
//! checked, expanded model the pipeline uses.

use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::frames::FrameTransform;
use crate::units::Units;

/// A whole world file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "World", deny_unknown_fields)]
pub struct WorldFile {
    /// The world's name (reports and exports name it).
    pub name: String,
    /// Unit of every length in the file.
    pub units: Units,
    /// How the file's (vision) frame maps into the robot's global frame.
    pub vision_to_robot: FrameTransform,
    /// The classes: each a polyhedron written out in full or a prism.
    pub polyhedra: Vec<PolyhedronSpec>,
    /// The placements of those classes (none by default).
    #[serde(default)]
    pub instances: Vec<Instance>,
}

/// A polyhedron written out in full, or a prism shorthand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum PolyhedronSpec {
    /// Written out in full: polygons, vertical edges, ceiling links.
    Polyhedron(Polyhedron),
    /// The prism shorthand: one outline from `bottom` to `top`.
    Prism(Prism),
}

impl PolyhedronSpec {
    pub(crate) fn class(&self) -> &str {
        match self {
            PolyhedronSpec::Polyhedron(p) => &p.class,
            PolyhedronSpec::Prism(p) => &p.class,
        }
    }
}

/// A polyhedron: horizontal polygons joined by vertical edges (thesis IV.A.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Polyhedron {
    /// Class name, unique in the world; instances refer to it.
    pub class: String,
    /// Part of the permanent structure (walls, moldings) rather than movable (doors).
    pub fixed: bool,
    /// A solid obstacle (counter-clockwise polygons) rather than an enclosure (clockwise).
    pub obstacle: bool,
    /// The horizontal polygons, floors and ceilings.
    pub polygons: Vec<Polygon>,
    /// Vertical edges, each from a lower vertex to the vertex above it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vertical_edges: Vec<VerticalEdge>,
    /// Ceiling associations: (floor polygon id, ceiling polygon id).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ceilings: Vec<(String, String)>,
}

/// The prism shorthand: one outline extruded from `bottom` to `top`. Expands to
/// a floor polygon `bottom`, a ceiling polygon `top`, a vertical edge at every
/// outline vertex and the ceiling link between them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Prism {
    /// Class name, unique in the world; instances refer to it.
    pub class: String,
    /// Part of the permanent structure (walls, moldings) rather than movable (doors).
    pub fixed: bool,
    /// A solid obstacle (counter-clockwise outline) rather than an enclosure (clockwise).
    pub obstacle: bool,
    /// The outline's vertices, in the file's units (local to the class).
    pub outline: Vec<Vertex>,
    /// Height of the floor polygon, file units.
    pub bottom: f64,
    /// Height of the ceiling polygon, file units.
    pub top: f64,
}

/// Whether a polygon is a floor or a ceiling of its polyhedron.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// A floor: the polygon the polyhedron stands on.
    Floor,
    /// A ceiling: the polygon over a floor, linked to it in `ceilings`.
    Ceiling,
}

/// A horizontal polygon at height `z` (local to its polyhedron).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Polygon {
    /// Identifier, unique within the polyhedron.
    pub id: String,
    /// Height, in the file's units (local to the polyhedron).
    pub z: f64,
    /// Floor or ceiling.
    pub role: Role,
    /// Declared convex (the thesis's CONVEX flag, kept for the visibility code).
    pub convex: bool,
    /// Vertices in order: clockwise for an enclosure, counter-clockwise for an obstacle.
    pub vertices: Vec<Vertex>,
}

/// A polygon vertex: `(x, y)` or `(x, y, "name")`. A name lets vertical
/// edges refer to the vertex without counting.
#[derive(Debug, Clone, PartialEq)]
pub struct Vertex {
    /// In the file's units, local to the polyhedron.
    pub x: f64,
    /// In the file's units, local to the polyhedron.
    pub y: f64,
    /// Its name (`(x, y, "name")`), for vertical edges to refer to it.
    pub name: Option<String>,
}

/// A vertical edge: `(lower, upper)`.
pub(crate) type VerticalEdge = (VertexRef, VertexRef);

/// A reference to a vertex: by name (`"H1P1V2a"`) or by polygon id and
/// zero-based vertex index (`("P1", 3)`).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum VertexRef {
    /// By vertex name, e.g. `"H1P1V2a"`.
    Name(String),
    /// By polygon id and zero-based vertex index, e.g. `("P1", 3)`.
    Index(String, usize),
}

impl std::fmt::Display for VertexRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            VertexRef::Name(n) => write!(f, "\"{n}\""),
            VertexRef::Index(p, i) => write!(f, "(\"{p}\", {i})"),
        }
    }
}

/// One placement of a polyhedron class in the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instance {
    /// The instance's name, unique in the world.
    pub name: String,
    /// The class it places.
    pub class: String,
    /// Where the pivot point lands in the world, `(x, y, z)`.
    pub position: (f64, f64, f64),
    /// The pivot point in the polyhedron's local coordinates.
    #[serde(default)]
    pub pivot: (f64, f64),
    /// Rotation about the vertical axis through the pivot, degrees,
    /// counter-clockwise seen from above (REP 103). The thesis's legacy
    /// `add_instance` turned clockwise; `import-c` negates it.
    #[serde(default)]
    pub rotation_deg: f64,
}

// --- serde for Vertex and VertexRef: tuples of two shapes -------------------

impl Serialize for Vertex {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        match &self.name {
            None => {
                let mut t = s.serialize_tuple(2)?;
                t.serialize_element(&self.x)?;
                t.serialize_element(&self.y)?;
                t.end()
            }
            Some(n) => {
                let mut t = s.serialize_tuple(3)?;
                t.serialize_element(&self.x)?;
                t.serialize_element(&self.y)?;
                t.serialize_element(n)?;
                t.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for Vertex {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Vertex;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a vertex `(x, y)` or `(x, y, \"name\")`")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vertex, A::Error> {
                let x: f64 = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let y: f64 = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                let name: Option<String> = seq.next_element()?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(4, &self));
                }
                Ok(Vertex { x, y, name })
            }
        }
        d.deserialize_tuple(3, V)
    }
}

impl Serialize for VertexRef {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            VertexRef::Name(n) => s.serialize_str(n),
            VertexRef::Index(p, i) => (p, i).serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for VertexRef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = VertexRef;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a vertex name `\"V1\"` or `(\"polygon id\", vertex index)`")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<VertexRef, E> {
                Ok(VertexRef::Name(v.to_string()))
            }
            fn visit_string<E: de::Error>(self, v: String) -> Result<VertexRef, E> {
                Ok(VertexRef::Name(v))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<VertexRef, A::Error> {
                let p: String = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let i: usize = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(VertexRef::Index(p, i))
            }
        }
        d.deserialize_any(V)
    }
}

/// A RON string literal of `s` (quotes and backslashes escaped), for the
/// writers of world files (`world import-c`, `world from-sonar`).
pub(crate) fn ron_string(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}
