//! Planar polygon geometry used by validation and the model builder.
//! Coordinates are (x right, y up) seen from above; positive signed area is
//! counter-clockwise.

/// Shoelace signed area: positive for counter-clockwise vertex order.
pub fn signed_area(pts: &[[f64; 2]]) -> f64 {
    let n = pts.len();
    if n < 3 {
        return 0.0;
    }
    let mut a = 0.0;
    for i in 0..n {
        let p = pts[i];
        let q = pts[(i + 1) % n];
        a += p[0] * q[1] - q[0] * p[1];
    }
    a * 0.5
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn on_segment(p: [f64; 2], q: [f64; 2], r: [f64; 2], eps: f64) -> bool {
    r[0] >= p[0].min(q[0]) - eps
        && r[0] <= p[0].max(q[0]) + eps
        && r[1] >= p[1].min(q[1]) - eps
        && r[1] <= p[1].max(q[1]) + eps
}

/// Do closed segments `a0-a1` and `b0-b1` touch or cross?
pub(crate) fn segments_intersect(
    a0: [f64; 2],
    a1: [f64; 2],
    b0: [f64; 2],
    b1: [f64; 2],
    eps: f64,
) -> bool {
    let d1 = cross(b0, b1, a0);
    let d2 = cross(b0, b1, a1);
    let d3 = cross(a0, a1, b0);
    let d4 = cross(a0, a1, b1);
    if ((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps))
        && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps))
    {
        return true;
    }
    (d1.abs() <= eps && on_segment(b0, b1, a0, eps))
        || (d2.abs() <= eps && on_segment(b0, b1, a1, eps))
        || (d3.abs() <= eps && on_segment(a0, a1, b0, eps))
        || (d4.abs() <= eps && on_segment(a0, a1, b1, eps))
}

/// The first pair of non-adjacent edges `(i, j)` that touch or cross, where
/// edge `i` runs from vertex `i` to vertex `i + 1`. Edges sharing a vertex
/// are skipped; a polygon that doubles back along itself is caught by its
/// zero-length or overlapping non-adjacent edges.
pub(crate) fn self_intersection(pts: &[[f64; 2]], eps: f64) -> Option<(usize, usize)> {
    let n = pts.len();
    if n < 4 {
        return None;
    }
    // Bounding boxes first: the Spanagel floor has ~250 vertices, so the
    // quadratic scan is cheap, but skipping far pairs keeps it tight.
    for i in 0..n {
        let a0 = pts[i];
        let a1 = pts[(i + 1) % n];
        for j in (i + 2)..n {
            if i == 0 && j == n - 1 {
                continue; // adjacent through the closing edge
            }
            let b0 = pts[j];
            let b1 = pts[(j + 1) % n];
            if a0[0].max(a1[0]) + eps < b0[0].min(b1[0])
                || b0[0].max(b1[0]) + eps < a0[0].min(a1[0])
                || a0[1].max(a1[1]) + eps < b0[1].min(b1[1])
                || b0[1].max(b1[1]) + eps < a0[1].min(a1[1])
            {
                continue;
            }
            if segments_intersect(a0, a1, b0, b1, eps) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Convex (collinear vertices allowed), judged with the polygon's own winding.
pub(crate) fn is_convex(pts: &[[f64; 2]], eps: f64) -> bool {
    let n = pts.len();
    if n < 3 {
        return false;
    }
    let sign = signed_area(pts).signum();
    (0..n).all(|i| cross(pts[i], pts[(i + 1) % n], pts[(i + 2) % n]) * sign >= -eps)
}

/// Is `p` inside the polygon (even-odd rule)? Points on the boundary count as inside.
pub fn contains(pts: &[[f64; 2]], p: [f64; 2], eps: f64) -> bool {
    let n = pts.len();
    let mut inside = false;
    for i in 0..n {
        let a = pts[i];
        let b = pts[(i + 1) % n];
        if cross(a, b, p).abs() <= eps && on_segment(a, b, p, eps) {
            return true;
        }
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE_CCW: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

    #[test]
    fn area_sign_follows_winding() {
        assert_eq!(signed_area(&SQUARE_CCW), 1.0);
        let mut cw = SQUARE_CCW;
        cw.reverse();
        assert_eq!(signed_area(&cw), -1.0);
    }

    #[test]
    fn bowtie_self_intersects() {
        let bowtie = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(self_intersection(&bowtie, 1e-9).is_some());
        assert!(self_intersection(&SQUARE_CCW, 1e-9).is_none());
    }

    #[test]
    fn convexity_and_containment() {
        assert!(is_convex(&SQUARE_CCW, 1e-9));
        let l_shape = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        assert!(!is_convex(&l_shape, 1e-9));
        assert!(contains(&l_shape, [0.5, 1.5], 1e-9));
        assert!(!contains(&l_shape, [1.5, 1.5], 1e-9));
        assert!(contains(&l_shape, [2.0, 0.5], 1e-9));
    }
}
