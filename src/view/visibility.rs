//! Exact hidden-line removal (object space, no sampling).
//!
//! A point `P` of an edge is hidden by a planar convex face `F` exactly when
//! the ray from the optical centre `O` to `P` crosses `F` before reaching `P`:
//! (1) `P` lies strictly on the far side of `F`'s plane from `O`, and (2) `P`
//! lies strictly inside the pyramid with apex `O` over `F`, the intersection of
//! the half-spaces bounded by the planes through `O` and each side of `F`.
//! Along an edge `P(t) = A + t (B - A)` every one of these conditions is a
//! linear inequality in `t`, so the hidden part of an edge behind one face is
//! a single interval found without dividing by any depth. The visible parts
//! are the edge's clipped range minus the union of those intervals over all
//! faces. Faces are first clipped to the near plane (what lies nearer than the
//! near clip is not seen and hides nothing, as in the renderer) and culled by
//! the view volume and by image bounding boxes.
//!
//! Strict inequalities with a tolerance of [`EPS_M`] keep an edge on the
//! boundary of a face (a wall's top edge, a jamb edge) visible against the
//! faces it bounds. The result is exact to that tolerance, far below a pixel.

use nalgebra::Vector3;

use super::project::{CameraView, HalfSpace, clip_range, clip_to_frustum};
use super::scene::Scene;

/// Tolerance of the plane tests, metres.
pub const EPS_M: f64 = 1e-9;

/// A face made ready for one view.
#[derive(Debug, Clone)]
pub struct PreparedFace {
    /// The face plane, oriented so that the optical centre is on its positive side.
    pub plane: HalfSpace,
    /// Planes through the optical centre and each side, positive inside.
    pub sides: Vec<HalfSpace>,
    /// Image bounding box of the near-clipped face: (x0, y0, x1, y1), pixels.
    pub bbox: [f64; 4],
    /// Near-clipped vertices, optical frame.
    pub vertices: Vec<Vector3<f64>>,
    /// Index into [`Scene::faces`].
    pub face: usize,
}

/// Every face of `scene` that can hide something in this view.
pub fn prepare_faces(scene: &Scene, view: &CameraView) -> Vec<PreparedFace> {
    let frustum = view.frustum();
    let near = frustum[0];
    let mut out = Vec::new();
    let mut poly: Vec<Vector3<f64>> = Vec::new();
    for (fi, f) in scene.faces.iter().enumerate() {
        poly.clear();
        poly.extend(f.vertices.iter().map(|p| view.to_optical(p)));
        // Culled when wholly outside one plane of the view volume.
        if frustum.iter().any(|h| poly.iter().all(|p| h.eval(p) < 0.0)) {
            continue;
        }
        let clipped = clip_polygon(&poly, &near);
        if clipped.len() < 3 {
            continue;
        }
        let Some(prepared) = prepare_one(clipped, view, fi) else {
            continue;
        };
        out.push(prepared);
    }
    out
}

fn prepare_one(v: Vec<Vector3<f64>>, view: &CameraView, face: usize) -> Option<PreparedFace> {
    // Newell's normal: robust for any planar polygon.
    let n = v.len();
    let mut normal = Vector3::zeros();
    let mut centroid = Vector3::zeros();
    for i in 0..n {
        let (p, q) = (v[i], v[(i + 1) % n]);
        normal += Vector3::new(
            (p.y - q.y) * (p.z + q.z),
            (p.z - q.z) * (p.x + q.x),
            (p.x - q.x) * (p.y + q.y),
        );
        centroid += p;
    }
    centroid /= n as f64;
    let len = normal.norm();
    if len == 0.0 || !len.is_finite() {
        return None;
    }
    let normal = normal / len;
    let d = -normal.dot(&centroid);
    // Seen edge-on (the optical centre in the face's plane): it hides nothing.
    if d.abs() <= EPS_M {
        return None;
    }
    let plane = if d > 0.0 {
        HalfSpace { n: normal, d }
    } else {
        HalfSpace { n: -normal, d: -d }
    };
    let mut sides = Vec::with_capacity(n);
    for i in 0..n {
        let m = v[i].cross(&v[(i + 1) % n]);
        let ml = m.norm();
        if ml == 0.0 {
            continue; // a side pointing at the optical centre, or repeated vertex
        }
        let m = m / ml;
        let h = if m.dot(&centroid) >= 0.0 {
            HalfSpace { n: m, d: 0.0 }
        } else {
            HalfSpace { n: -m, d: 0.0 }
        };
        sides.push(h);
    }
    let mut bbox = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in &v {
        let (x, y) = view.project(p);
        bbox = [
            bbox[0].min(x),
            bbox[1].min(y),
            bbox[2].max(x),
            bbox[3].max(y),
        ];
    }
    Some(PreparedFace {
        plane,
        sides,
        bbox,
        vertices: v,
        face,
    })
}

/// Sutherland-Hodgman: the part of a convex polygon in the half-space.
pub fn clip_polygon(poly: &[Vector3<f64>], h: &HalfSpace) -> Vec<Vector3<f64>> {
    let n = poly.len();
    if poly.iter().all(|p| h.eval(p) >= 0.0) {
        return poly.to_vec();
    }
    let mut out = Vec::with_capacity(n + 2);
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (fp, fq) = (h.eval(&p), h.eval(&q));
        if fp >= 0.0 {
            out.push(p);
        }
        if (fp >= 0.0) != (fq >= 0.0) {
            let t = fp / (fp - fq);
            out.push(p + (q - p) * t);
        }
    }
    out
}

/// The visible parameter ranges of the segment `a`-`b` (optical frame):
/// clipped to the view volume, minus everything the faces hide.
pub fn visible_ranges(
    view: &CameraView,
    faces: &[PreparedFace],
    a: &Vector3<f64>,
    b: &Vector3<f64>,
) -> Vec<(f64, f64)> {
    let frustum = view.frustum();
    let Some((t0, t1)) = clip_to_frustum(&frustum, a, b) else {
        return Vec::new();
    };
    let pa = a + (b - a) * t0;
    let pb = a + (b - a) * t1;
    let (xa, ya) = view.project(&pa);
    let (xb, yb) = view.project(&pb);
    let ebox = [xa.min(xb), ya.min(yb), xa.max(xb), ya.max(yb)];
    let mut hidden: Vec<(f64, f64)> = Vec::new();
    for f in faces {
        if f.bbox[0] > ebox[2] || f.bbox[2] < ebox[0] || f.bbox[1] > ebox[3] || f.bbox[3] < ebox[1]
        {
            continue;
        }
        if let Some(r) = hidden_by(f, a, b, t0, t1) {
            hidden.push(r);
        }
    }
    subtract(t0, t1, hidden)
}

/// The interval of `t` in `[t0, t1]` hidden by one face.
fn hidden_by(
    f: &PreparedFace,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    t0: f64,
    t1: f64,
) -> Option<(f64, f64)> {
    // Behind the plane: plane(P) < -EPS, i.e. the half-space -plane - EPS >= 0.
    let behind = HalfSpace {
        n: -f.plane.n,
        d: -f.plane.d - EPS_M,
    };
    if behind.eval(a) < 0.0 && behind.eval(b) < 0.0 {
        return None;
    }
    let mut r = clip_range(&behind, a, b, t0, t1)?;
    for s in &f.sides {
        let inside = HalfSpace {
            n: s.n,
            d: s.d - EPS_M,
        };
        r = clip_range(&inside, a, b, r.0, r.1)?;
    }
    Some(r)
}

/// `[t0, t1]` minus the union of `hidden`.
fn subtract(t0: f64, t1: f64, mut hidden: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    hidden.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    let mut cur = t0;
    for (h0, h1) in hidden {
        if h0 > cur {
            out.push((cur, h0.min(t1)));
        }
        cur = cur.max(h1);
        if cur >= t1 {
            break;
        }
    }
    if cur < t1 {
        out.push((cur, t1));
    }
    out.retain(|(s, e)| e > s);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subtract_unions_overlaps() {
        let v = subtract(
            0.0,
            1.0,
            vec![(0.5, 0.7), (0.1, 0.2), (0.15, 0.3), (0.9, 1.5)],
        );
        assert_eq!(v, vec![(0.0, 0.1), (0.3, 0.5), (0.7, 0.9)]);
        assert!(subtract(0.0, 1.0, vec![(-1.0, 2.0)]).is_empty());
    }
}
