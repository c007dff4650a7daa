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
//! near clip is not seen and hides nothing, as in the renderer).
//!
//! Strict inequalities with a tolerance of `EPS_M` (1e-9 m) keep an edge on the
//! boundary of a face (a wall's top edge, a jamb edge) visible against the
//! faces it bounds; gaps narrower than `SEAM_T` between hidden intervals (the
//! seams between faces sharing a side) are closed. The result is exact to
//! micrometres, far below a pixel.
//!
//! Culling, none of which changes the result:
//! - faces wholly outside the view volume, seen edge-on, or with every edge
//!   of the scene on the optical centre's side of their plane (the floor);
//! - back faces of solid prisms (a ray reaching behind one has already
//!   entered the solid through a front face), and, when the camera stands in
//!   an enclosure's free space, that enclosure's back faces (a ray leaving
//!   the free space does so through a front face). This assumes the ceiling
//!   cells cover the floor polygon, as in the thesis's models; a floor area
//!   with no cell has walls but no ceiling over it;
//! - per edge, faces whose image bounding box misses the edge's, or whose
//!   nearest point is farther than the edge's farthest (small faces are found
//!   through image tiles, big ones nearest first); and the search stops at
//!   the first face that hides the whole edge.

use nalgebra::Vector3;

use super::project::{CameraView, HalfSpace, clip_to_frustum};
use super::scene::{Closed, Scene};

/// Tolerance of the plane tests, metres.
pub(crate) const EPS_M: f64 = 1e-9;

/// A face made ready for one view.
#[derive(Debug, Clone)]
pub(crate) struct PreparedFace {
    /// The face plane, oriented so that the optical centre is on its positive side.
    pub(crate) plane: HalfSpace,
    /// Planes through the optical centre and each side, positive inside.
    pub(crate) sides: Vec<HalfSpace>,
    /// Image bounding box of the near-clipped face: (x0, y0, x1, y1), pixels.
    pub(crate) bbox: [f64; 4],
    /// Least depth (optical z) of the clipped face: it can hide nothing nearer.
    pub(crate) zmin: f64,
}

/// Which of the culls that do not change the result to apply (all, normally;
/// tests switch them off to check that claim).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Culling {
    /// Faces with every edge of the scene on the camera's side of their plane.
    pub by_bounds: bool,
    /// Back faces of solids and of the camera's closed free space.
    pub back_faces: bool,
}

impl Default for Culling {
    fn default() -> Culling {
        Culling {
            by_bounds: true,
            back_faces: true,
        }
    }
}

/// Every face of `scene` that can hide something in this view, with a
/// choice of culls.
pub(crate) fn prepare_faces_with(
    scene: &Scene,
    view: &CameraView,
    culling: Culling,
) -> Vec<PreparedFace> {
    let frustum = view.frustum();
    let near = frustum[0];
    let mut out = Vec::new();
    let mut poly: Vec<Vector3<f64>> = Vec::new();
    let bounds = scene.edge_bounds();
    let o = view.centre;
    let free = scene.free_space_at(&o);
    for f in &scene.faces {
        // A face hides a point only if the point lies beyond its plane from the
        // optical centre: cull faces with every edge of the scene on the near side
        // (the floor, seen from above), and faces seen exactly edge-on.
        let side = f.normal.dot(&o.coords) + f.offset;
        if side.abs() <= EPS_M {
            continue;
        }
        if let Some((lo, hi)) = bounds.filter(|_| culling.by_bounds) {
            let sg = side.signum();
            let mut least = sg * f.offset;
            for k in 0..3 {
                let w = sg * f.normal[k];
                least += (w * lo[k]).min(w * hi[k]);
            }
            if least >= -EPS_M {
                continue;
            }
        }
        // Back faces of a closed solid hide nothing its front faces do not;
        // nor do the back faces of the free space the camera stands in.
        if let Some(front) = f.front.as_ref().filter(|_| culling.back_faces) {
            let culls = match front.closed {
                Closed::Solid => true,
                Closed::FreeSpace(space) => free == Some(space),
            };
            if culls && side * front.sign <= 0.0 {
                continue;
            }
        }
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
        let Some(prepared) = prepare_one(clipped, view) else {
            continue;
        };
        out.push(prepared);
    }
    out
}

fn prepare_one(v: Vec<Vector3<f64>>, view: &CameraView) -> Option<PreparedFace> {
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
    let zmin = v.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    Some(PreparedFace {
        plane,
        sides,
        bbox,
        zmin,
    })
}

/// Sutherland-Hodgman: the part of a convex polygon in the half-space.
pub(crate) fn clip_polygon(poly: &[Vector3<f64>], h: &HalfSpace) -> Vec<Vector3<f64>> {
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

/// Side of the square image tiles that bin the faces, pixels.
const TILE_PX: f64 = 32.0;
/// Faces whose bounding box covers more tiles than this are not binned.
const BIG_TILES: usize = 12;

/// The prepared faces of one view, binned by image tile so that an edge
/// meets only the faces whose bounding boxes share a tile with it.
#[derive(Debug, Clone)]
pub struct Occluders {
    pub(crate) faces: Vec<PreparedFace>,
    /// Per face: image bounding box and least depth, packed for the inner loop.
    boxes: Vec<[f64; 5]>,
    cols: usize,
    rows: usize,
    bins: Vec<Vec<u32>>,
    /// Faces spanning more than [`BIG_TILES`] tiles, tested once per edge
    /// rather than met again in every tile, nearest first.
    big: Vec<u32>,
    /// Per face, the last query that looked at it (dedupes faces met in several tiles).
    stamp: Vec<u32>,
    query: u32,
    /// Scratch: the hidden intervals of the edge being queried.
    hidden: Vec<(f64, f64)>,
}

impl Occluders {
    /// The occluders of `scene`'s faces for `view`, with every cull that leaves the result
    /// unchanged.
    pub fn new(scene: &Scene, view: &CameraView) -> Occluders {
        Occluders::with_culling(scene, view, Culling::default())
    }

    /// The same with the culls `culling` chooses (to measure what each saves).
    pub fn with_culling(scene: &Scene, view: &CameraView, culling: Culling) -> Occluders {
        let faces = prepare_faces_with(scene, view, culling);
        let cols = ((view.width / TILE_PX).ceil() as usize).max(1);
        let rows = ((view.height / TILE_PX).ceil() as usize).max(1);
        let mut bins: Vec<Vec<u32>> = vec![Vec::new(); cols * rows];
        let mut big: Vec<u32> = Vec::new();
        for (k, f) in faces.iter().enumerate() {
            let (c0, c1) = tile_span(f.bbox[0], f.bbox[2], cols);
            let (r0, r1) = tile_span(f.bbox[1], f.bbox[3], rows);
            if (c1 - c0 + 1) * (r1 - r0 + 1) > BIG_TILES {
                big.push(k as u32);
                continue;
            }
            for r in r0..=r1 {
                for c in c0..=c1 {
                    if let Some(b) = bins.get_mut(r * cols + c) {
                        b.push(k as u32);
                    }
                }
            }
        }
        // Nearest first, so that a query stops at the first face beyond its edge.
        big.sort_by(|a, b| {
            let za = faces.get(*a as usize).map_or(f64::INFINITY, |f| f.zmin);
            let zb = faces.get(*b as usize).map_or(f64::INFINITY, |f| f.zmin);
            za.total_cmp(&zb)
        });
        let n = faces.len();
        let boxes = faces
            .iter()
            .map(|f| [f.bbox[0], f.bbox[1], f.bbox[2], f.bbox[3], f.zmin])
            .collect();
        Occluders {
            faces,
            boxes,
            cols,
            rows,
            bins,
            big,
            stamp: vec![0; n],
            query: 0,
            hidden: Vec::new(),
        }
    }

    /// The visible parameter ranges of the segment `a`-`b` (optical frame):
    /// clipped to the view volume, minus everything the faces hide.
    pub fn visible_ranges(
        &mut self,
        view: &CameraView,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
    ) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        self.visible_ranges_into(view, a, b, &mut out);
        out
    }

    /// [`Occluders::visible_ranges`] into `out` (cleared first): no
    /// allocation per edge once the buffers have grown.
    pub(crate) fn visible_ranges_into(
        &mut self,
        view: &CameraView,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        out: &mut Vec<(f64, f64)>,
    ) {
        out.clear();
        let frustum = view.frustum();
        let Some((t0, t1)) = clip_to_frustum(&frustum, a, b) else {
            return;
        };
        let pa = a + (b - a) * t0;
        let pb = a + (b - a) * t1;
        let zmax = pa.z.max(pb.z);
        let (xa, ya) = view.project(&pa);
        let (xb, yb) = view.project(&pb);
        let ebox = [xa.min(xb), ya.min(yb), xa.max(xb), ya.max(yb)];
        self.query = self.query.wrapping_add(1);
        if self.query == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.query = 1;
        }
        let hidden = &mut self.hidden;
        hidden.clear();
        for &k in &self.big {
            let k = k as usize;
            let Some(bx) = self.boxes.get(k) else {
                continue;
            };
            if bx[4] >= zmax {
                break;
            }
            if bx[0] > ebox[2] || bx[2] < ebox[0] || bx[1] > ebox[3] || bx[3] < ebox[1] {
                continue;
            }
            if let Some(h) = self.faces.get(k).and_then(|f| hidden_by(f, a, b, t0, t1)) {
                // Wholly hidden by one face (a room's lines behind its wall): done.
                if h.0 <= t0 && h.1 >= t1 {
                    return;
                }
                hidden.push(h);
            }
        }
        // Walk the tile rows the segment crosses, and in each the columns it spans there.
        let (r0, r1) = tile_span(ebox[1], ebox[3], self.rows);
        for r in r0..=r1 {
            let (y0, y1) = (r as f64 * TILE_PX, (r + 1) as f64 * TILE_PX);
            let (x0, x1) = if (yb - ya).abs() < 1e-12 {
                (ebox[0], ebox[2])
            } else {
                let s0 = ((y0 - ya) / (yb - ya)).clamp(0.0, 1.0);
                let s1 = ((y1 - ya) / (yb - ya)).clamp(0.0, 1.0);
                let (u0, u1) = (xa + (xb - xa) * s0, xa + (xb - xa) * s1);
                (u0.min(u1), u0.max(u1))
            };
            let (c0, c1) = tile_span(x0, x1, self.cols);
            for c in c0..=c1 {
                let Some(bin) = self.bins.get(r * self.cols + c) else {
                    continue;
                };
                for &k in bin {
                    let k = k as usize;
                    let (Some(bx), Some(st)) = (self.boxes.get(k), self.stamp.get_mut(k)) else {
                        continue;
                    };
                    if *st == self.query {
                        continue;
                    }
                    *st = self.query;
                    if bx[4] >= zmax
                        || bx[0] > ebox[2]
                        || bx[2] < ebox[0]
                        || bx[1] > ebox[3]
                        || bx[3] < ebox[1]
                    {
                        continue;
                    }
                    if let Some(h) = self.faces.get(k).and_then(|f| hidden_by(f, a, b, t0, t1)) {
                        if h.0 <= t0 && h.1 >= t1 {
                            return;
                        }
                        hidden.push(h);
                    }
                }
            }
        }
        subtract(t0, t1, hidden, out);
    }
}

/// The tiles `[first, last]` covering `[lo, hi]` pixels, clamped to `0..n`.
fn tile_span(lo: f64, hi: f64, n: usize) -> (usize, usize) {
    let max = (n - 1) as f64;
    // Clamped first, truncation is the floor (and a NaN goes to tile 0, as
    // `floor` then `clamp` sent it); `floor` is a libm call on baseline
    // x86-64, and this runs for every edge and face of every view.
    let a = (lo / TILE_PX).clamp(0.0, max) as usize;
    let b = (hi / TILE_PX).clamp(0.0, max) as usize;
    (a, b.max(a))
}

/// The interval of `t` in `[t0, t1]` hidden by one face.
fn hidden_by(
    f: &PreparedFace,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    t0: f64,
    t1: f64,
) -> Option<(f64, f64)> {
    let mut r = (t0, t1);
    // Beyond the plane: -(n . p + d) - EPS >= 0.
    let fa = -(f.plane.n.dot(a) + f.plane.d) - EPS_M;
    let fb = -(f.plane.n.dot(b) + f.plane.d) - EPS_M;
    narrow(fa, fb, &mut r)?;
    // Strictly inside every side plane of the pyramid.
    for s in &f.sides {
        narrow(s.n.dot(a) + s.d - EPS_M, s.n.dot(b) + s.d - EPS_M, &mut r)?;
    }
    Some(r)
}

/// Narrow `r` to where the linear function with values `fa` at t = 0 and
/// `fb` at t = 1 is non-negative; `None` when nothing is left.
fn narrow(fa: f64, fb: f64, r: &mut (f64, f64)) -> Option<()> {
    if fa >= 0.0 && fb >= 0.0 {
        return Some(());
    }
    if fa < 0.0 && fb < 0.0 {
        return None;
    }
    let root = fa / (fa - fb);
    if fa < 0.0 {
        r.0 = r.0.max(root);
    } else {
        r.1 = r.1.min(root);
    }
    (r.0 < r.1).then_some(())
}

/// Relative edge length below which a gap between hidden intervals is a seam
/// (1e-7 of a 60 m edge is 6 micrometres).
const SEAM_T: f64 = 1e-7;

/// `[t0, t1]` minus the union of `hidden` (sorted here), into `out` (cleared first).
fn subtract(t0: f64, t1: f64, hidden: &mut [(f64, f64)], out: &mut Vec<(f64, f64)>) {
    out.clear();
    hidden.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut cur = t0;
    for &(h0, h1) in hidden.iter() {
        // Gaps narrower than SEAM_T are seams between faces that share a side
        // (the strict tests leave EPS_M slivers there), not openings.
        if h0 > cur + SEAM_T {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tile_spans_are_the_floors_of_the_clamped_ends() {
        let floor_span = |lo: f64, hi: f64, n: usize| {
            let max = (n - 1) as f64;
            let a = (lo / TILE_PX).floor().clamp(0.0, max);
            let b = (hi / TILE_PX).floor().clamp(0.0, max);
            (a as usize, b.max(a) as usize)
        };
        let v = [
            f64::NEG_INFINITY,
            -1e300,
            -33.0,
            -32.0,
            -0.5,
            -0.0,
            0.0,
            0.5,
            31.999,
            32.0,
            63.9,
            64.0,
            500.0,
            645.9,
            646.0,
            700.0,
            1e300,
            f64::INFINITY,
            f64::NAN,
        ];
        for &lo in &v {
            for &hi in &v {
                for n in [1, 2, 21] {
                    assert_eq!(tile_span(lo, hi, n), floor_span(lo, hi, n), "{lo} {hi} {n}");
                }
            }
        }
        assert_eq!(tile_span(40.0, 100.0, 21), (1, 3));
    }

    #[test]
    fn subtract_unions_overlaps() {
        let mut v = Vec::new();
        let mut hidden = [(0.5, 0.7), (0.1, 0.2), (0.15, 0.3), (0.9, 1.5)];
        subtract(0.0, 1.0, &mut hidden, &mut v);
        assert_eq!(v, vec![(0.0, 0.1), (0.3, 0.5), (0.7, 0.9)]);
        subtract(0.0, 1.0, &mut [(-1.0, 2.0)], &mut v);
        assert!(v.is_empty());
    }
}
