//! The model view (thesis IV.A.2, modelgraphics.h / modelvisibility.h): the
//! world projected into the camera from a pose, with hidden lines removed.

use nalgebra::Point3;
use serde::Serialize;

/// A point in the image, pixels: origin top-left, x right, y down, sub-pixel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pixel {
    pub x: f64,
    pub y: f64,
}

/// Where a model line came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineSource {
    /// Instance name.
    pub instance: String,
    /// Polyhedron class.
    pub class: String,
    /// Polygon id and vertex index of the edge's first end (for a polygon edge
    /// from vertex i to i + 1, or the lower end of a vertical edge).
    pub polygon: String,
    pub vertex: usize,
    /// A wall edge between floor and ceiling cells, rather than a polygon edge.
    pub kind: EdgeKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EdgeKind {
    /// An edge of a horizontal polygon.
    Horizontal,
    /// A vertical edge.
    Vertical,
}

/// One visible (part of a) model edge in the image.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelLine {
    pub p1: Pixel,
    pub p2: Pixel,
    /// Vertical in the world (a vertical edge), whatever its image slope.
    pub vertical: bool,
    /// Image length, pixels.
    pub length_px: f64,
    pub source: LineSource,
    /// The visible part's 3-D endpoints in the robot frame, metres.
    pub p1_robot: Point3<f64>,
    pub p2_robot: Point3<f64>,
}
