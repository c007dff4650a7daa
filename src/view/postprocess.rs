//! The thesis's post-processing of projected model lines (filter_model_lines,
//! combine_horzmodel_lines; chapter V.A.1), with the constants of
//! [`ModelLineThresholds`].

use super::{ModelLine, Pixel};
use crate::thresholds::ModelLineThresholds;

/// Drop lines shorter than `length_min_px` or entirely outside the window
/// `[left, top, right, bottom]` of the ideal image the frame shows (the
/// image itself without lens distortion, [`crate::camera::Camera::ideal_bounds`]). The thesis's code tests only the x-extent of
/// non-vertical lines and the y-extent of vertical ones; its prose says "length
/// less than two pixels", which we follow.
pub(crate) fn filter_lines(
    lines: Vec<ModelLine>,
    [left, top, right, bottom]: [f64; 4],
    t: &ModelLineThresholds,
) -> Vec<ModelLine> {
    lines
        .into_iter()
        .filter(|l| l.length_px >= t.length_min_px)
        .filter(|l| {
            let (x0, x1) = (l.p1.x.min(l.p2.x), l.p1.x.max(l.p2.x));
            let (y0, y1) = (l.p1.y.min(l.p2.y), l.p1.y.max(l.p2.y));
            x1 >= left && x0 <= right && y1 >= top && y0 <= bottom
        })
        .collect()
}

/// Merge collinear adjacent non-vertical segments (combine_horzmodel_lines).
///
/// Two segments merge when each one's endpoints lie within
/// `merge_row_limit_px` of the other's line (the thesis compares rows,
/// `fabs(Y1 - Y1) < ylimit`, which is the same thing for horizontal lines) and
/// the gap between them along the line is at most `-merge_gap_limit_px`
/// (overlapping segments always merge). The thesis's printed comparisons
/// (`mdh2->X2 < mdh1->X2` with `xlimit = -2.0`) would only ever shrink a line
/// and set no maximum gap, which looks like a sign slip; we implement what
/// its prose says, "adjacent model lines are combined", with a 2 px gap.
pub(crate) fn combine_horizontal(lines: Vec<ModelLine>, t: &ModelLineThresholds) -> Vec<ModelLine> {
    // The thesis's order, exactly (the result depends on it): each line in
    // turn takes every later line that merges with it, and passes repeat
    // until one merges nothing. A few hundred raw lines make that tens of
    // thousands of pairs a pass, so each pair is first tested on a packed
    // copy of the bounding boxes (the quick reject `merge` starts with, the
    // same comparisons on the same numbers), and a merged-away line is
    // marked dead rather than removed.
    let max_gap = -t.merge_gap_limit_px;
    let reach = max_gap.max(0.0) + t.merge_row_limit_px;
    let mut lines: Vec<Option<ModelLine>> = lines.into_iter().map(Some).collect();
    let mut boxes: Vec<[f64; 4]> = lines.iter().flatten().map(bounds).collect();
    loop {
        let mut merged_any = false;
        for i in 0..lines.len() {
            let Some(mut a) = lines[i].take() else {
                continue;
            };
            for j in i + 1..lines.len() {
                if !near(&boxes[i], &boxes[j], reach) {
                    continue;
                }
                let Some(b) = &lines[j] else {
                    continue;
                };
                if let Some(m) = merge(&a, b, t.merge_row_limit_px, max_gap) {
                    boxes[i] = bounds(&m);
                    a = m;
                    lines[j] = None;
                    merged_any = true;
                }
            }
            lines[i] = Some(a);
        }
        if !merged_any {
            return lines.into_iter().flatten().collect();
        }
        // Drop the dead before the next pass.
        let (kept, kept_boxes) = lines
            .into_iter()
            .zip(boxes)
            .filter(|(l, _)| l.is_some())
            .unzip();
        (lines, boxes) = (kept, kept_boxes);
    }
}

/// A line's bounding box (x0, x1, y0, y1), as `merge` computes it.
fn bounds(l: &ModelLine) -> [f64; 4] {
    [
        l.p1.x.min(l.p2.x),
        l.p1.x.max(l.p2.x),
        l.p1.y.min(l.p2.y),
        l.p1.y.max(l.p2.y),
    ]
}

/// Whether boxes `a` and `b` (see [`bounds`]) pass `merge`'s quick reject.
#[inline]
fn near(a: &[f64; 4], b: &[f64; 4], reach: f64) -> bool {
    !(b[0] > a[1] + reach || a[0] > b[1] + reach || b[2] > a[3] + reach || a[2] > b[3] + reach)
}

/// Perpendicular distance of `p` from the line through `a`, `b`.
fn distance_to_line(a: Pixel, b: Pixel, p: Pixel) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len = dx.hypot(dy);
    if len == 0.0 {
        return (p.x - a.x).hypot(p.y - a.y);
    }
    ((p.x - a.x) * dy - (p.y - a.y) * dx).abs() / len
}

fn merge(a: &ModelLine, b: &ModelLine, row_limit: f64, max_gap: f64) -> Option<ModelLine> {
    if a.vertical || b.vertical {
        return None;
    }
    // Quick reject: bounding boxes farther apart than the gap and row limits allow.
    let reach = max_gap.max(0.0) + row_limit;
    if !near(&bounds(a), &bounds(b), reach) {
        return None;
    }
    let close = |l: &ModelLine, p: Pixel| distance_to_line(l.p1, l.p2, p) < row_limit;
    if !(close(a, b.p1) && close(a, b.p2) && close(b, a.p1) && close(b, a.p2)) {
        return None;
    }
    // Positions along the longer line's direction.
    let base = if a.length_px >= b.length_px { a } else { b };
    let (dx, dy) = (base.p2.x - base.p1.x, base.p2.y - base.p1.y);
    let len = dx.hypot(dy);
    if len == 0.0 {
        return None;
    }
    let s = |p: Pixel| ((p.x - base.p1.x) * dx + (p.y - base.p1.y) * dy) / len;
    let (a0, a1) = (s(a.p1).min(s(a.p2)), s(a.p1).max(s(a.p2)));
    let (b0, b1) = (s(b.p1).min(s(b.p2)), s(b.p1).max(s(b.p2)));
    let gap = (b0 - a1).max(a0 - b1);
    if gap > max_gap {
        return None;
    }
    // The two extreme endpoints, with their 3-D points.
    let ends = [
        (a.p1, a.p1_robot),
        (a.p2, a.p2_robot),
        (b.p1, b.p1_robot),
        (b.p2, b.p2_robot),
    ];
    let lo = ends.iter().min_by(|x, y| s(x.0).total_cmp(&s(y.0)))?;
    let hi = ends.iter().max_by(|x, y| s(x.0).total_cmp(&s(y.0)))?;
    let mut m = base.clone();
    let (mut p1, mut p2) = (*lo, *hi);
    if p2.0.x < p1.0.x {
        std::mem::swap(&mut p1, &mut p2);
    }
    m.p1 = p1.0;
    m.p2 = p2.0;
    m.p1_robot = p1.1;
    m.p2_robot = p2.1;
    m.length_px = (m.p2.x - m.p1.x).hypot(m.p2.y - m.p1.y);
    Some(m)
}

/// The floor-wall "horizon": the lowest non-vertical model line across the
/// centre of the image. Returns the row (top origin) and whether a model line
/// gave it (else the default row).
///
/// The thesis (filter_model_lines) takes the mean row of every non-vertical
/// line overlapping columns (200, 400) and keeps the lowest, starting from
/// `flooredge = 250` (bottom origin). A mean row says little for a long
/// slanted floor-wall edge, so we take the lowest point of each line *within*
/// the window `cx +- horizon_window_half_width_px`; for a horizontal line both
/// readings agree. Rows count from the top here, so "lowest" is the largest row.
pub(crate) fn horizon_row(lines: &[ModelLine], cx: f64, t: &ModelLineThresholds) -> (f64, bool) {
    let (w0, w1) = (
        cx - t.horizon_window_half_width_px,
        cx + t.horizon_window_half_width_px,
    );
    let mut row = t.horizon_default_row_px;
    let mut found = false;
    for l in lines.iter().filter(|l| !l.vertical) {
        let (a, b) = if l.p1.x <= l.p2.x {
            (l.p1, l.p2)
        } else {
            (l.p2, l.p1)
        };
        let (x0, x1) = (a.x.max(w0), b.x.min(w1));
        if x0 > x1 {
            continue;
        }
        let at = |x: f64| {
            if b.x == a.x {
                a.y.max(b.y)
            } else {
                a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x)
            }
        };
        let low = at(x0).max(at(x1));
        if low > row {
            row = low;
            found = true;
        }
    }
    (row, found)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::{EdgeKind, LineSource};
    use nalgebra::Point3;

    fn thresholds() -> ModelLineThresholds {
        ModelLineThresholds {
            length_min_px: 2.0,
            merge_row_limit_px: 1.0,
            merge_gap_limit_px: -2.0,
            horizon_window_half_width_deg: 4.7424,
            horizon_default_range_m: 33.04,
            horizon_window_half_width_px: 100.0,
            horizon_default_row_px: 236.0,
        }
    }

    fn line(x1: f64, y1: f64, x2: f64, y2: f64, vertical: bool) -> ModelLine {
        ModelLine {
            p1: Pixel { x: x1, y: y1 },
            p2: Pixel { x: x2, y: y2 },
            vertical,
            length_px: (x2 - x1).hypot(y2 - y1),
            source: LineSource {
                instance: "i".into(),
                class: "c".into(),
                polygon: "p".into(),
                vertex: 0,
                kind: EdgeKind::Horizontal,
            },
            p1_robot: Point3::new(x1, 0.0, 0.0),
            p2_robot: Point3::new(x2, 0.0, 0.0),
        }
    }

    #[test]
    fn short_and_outside_lines_are_dropped() {
        let t = thresholds();
        let kept = filter_lines(
            vec![
                line(10.0, 10.0, 11.5, 10.0, false),
                line(10.0, 10.0, 30.0, 10.0, false),
                line(700.0, 10.0, 720.0, 10.0, false),
                line(5.0, 5.0, 5.0, 8.0, true),
            ],
            [0.0, 0.0, 646.0, 486.0],
            &t,
        );
        assert_eq!(kept.len(), 2);
        assert!(kept.iter().all(|l| l.length_px >= 2.0 && l.p1.x < 646.0));
    }

    #[test]
    fn adjacent_collinear_segments_merge_and_far_ones_do_not() {
        let t = thresholds();
        // gap 1.5 px, rows 0.5 px apart: merge into 10..61.5
        let out = combine_horizontal(
            vec![
                line(10.0, 100.0, 40.0, 100.0, false),
                line(41.5, 100.5, 61.5, 100.5, false),
            ],
            &t,
        );
        assert_eq!(out.len(), 1);
        assert!((out[0].p1.x - 10.0).abs() < 1e-12 && (out[0].p2.x - 61.5).abs() < 1e-12);
        assert_eq!(out[0].p2_robot.x, 61.5);
        // gap 3 px: stays apart; rows 1.5 px apart: stays apart; verticals never merge
        assert_eq!(
            combine_horizontal(
                vec![
                    line(10.0, 100.0, 40.0, 100.0, false),
                    line(43.0, 100.0, 60.0, 100.0, false)
                ],
                &t
            )
            .len(),
            2
        );
        assert_eq!(
            combine_horizontal(
                vec![
                    line(10.0, 100.0, 40.0, 100.0, false),
                    line(20.0, 101.5, 60.0, 101.5, false)
                ],
                &t
            )
            .len(),
            2
        );
        assert_eq!(
            combine_horizontal(
                vec![
                    line(10.0, 10.0, 10.0, 40.0, true),
                    line(10.0, 41.0, 10.0, 60.0, true)
                ],
                &t
            )
            .len(),
            2
        );
        // overlap merges; three in a row merge into one
        let out = combine_horizontal(
            vec![
                line(50.0, 10.0, 70.0, 10.0, false),
                line(10.0, 10.0, 30.0, 10.0, false),
                line(29.0, 10.0, 51.0, 10.0, false),
            ],
            &t,
        );
        assert_eq!(out.len(), 1);
        assert_eq!((out[0].p1.x, out[0].p2.x), (10.0, 70.0));
    }

    /// The thesis's loop as written (remove each merged line, rescan): the
    /// packed-box version must give the same lines in the same order.
    fn combine_reference(mut lines: Vec<ModelLine>, t: &ModelLineThresholds) -> Vec<ModelLine> {
        let max_gap = -t.merge_gap_limit_px;
        loop {
            let mut merged_any = false;
            let mut i = 0;
            while i < lines.len() {
                let mut j = i + 1;
                while j < lines.len() {
                    if let Some(m) = merge(&lines[i], &lines[j], t.merge_row_limit_px, max_gap) {
                        lines[i] = m;
                        lines.remove(j);
                        merged_any = true;
                    } else {
                        j += 1;
                    }
                }
                i += 1;
            }
            if !merged_any {
                return lines;
            }
        }
    }

    #[test]
    fn combining_gives_the_reference_loops_lines_in_its_order() {
        let t = thresholds();
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move |n: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * n
        };
        let mut merges = 0;
        for case in 0..300 {
            // Short segments on a few rows, slightly slanted, some
            // vertical, so that chains of merges (and merges of merged
            // lines in later passes) happen.
            let n = 1 + case % 60;
            let lines: Vec<ModelLine> = (0..n)
                .map(|_| {
                    let y = (next(6.0).floor()) * 3.0 + next(0.8);
                    let x = next(200.0);
                    let len = 1.0 + next(25.0);
                    let slope = next(0.02) - 0.01;
                    let (x2, y2) = if next(1.0) < 0.5 {
                        (x + len, y + slope * len)
                    } else {
                        (x - len, y - slope * len)
                    };
                    line(x, y, x2, y2, next(1.0) < 0.1)
                })
                .collect();
            let want = combine_reference(lines.clone(), &t);
            merges += n - want.len();
            assert_eq!(combine_horizontal(lines, &t), want, "case {case}");
        }
        assert!(
            merges > 1000,
            "only {merges} merges: the test exercises little"
        );
    }

    #[test]
    fn horizon_is_the_lowest_line_across_the_centre() {
        let t = thresholds();
        let lines = vec![
            line(250.0, 240.0, 400.0, 240.0, false), // across the centre
            line(0.0, 300.0, 100.0, 300.0, false),   // low but outside the window
            line(300.0, 230.0, 300.0, 480.0, true),  // vertical: ignored
            line(300.0, 250.0, 350.0, 260.0, false), // lowest point 260 at x = 350
        ];
        let (row, found) = horizon_row(&lines, 323.0, &t);
        assert!(found && (row - 260.0).abs() < 1e-12);
        let (row, found) = horizon_row(&lines[1..3], 323.0, &t);
        assert!(!found && row == 236.0);
    }
}
