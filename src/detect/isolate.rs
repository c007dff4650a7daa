//! Obstacle isolation (thesis V.A.2-3; `isolate_object` L5667-5816,
//! `iso_object` L5538-5602, `horz_check` L5604-5665).
//!
//! Both methods work on the kept lines. A vertical line's column is the mean
//! of its ends' columns. A horizontal line *spans* a pair of sides when its
//! left end is within `side_tolerance_px` of the left side and its right end
//! within it of the right side (the code's `horz_check`). Rows are top-origin:
//! the thesis's "lowest" line has the largest row here.
//!
//! - [`IsolationMethod::SingleObject`] (prose V.A.2): the left-most vertical
//!   obstacle line is the left side; the closest vertical obstacle line to its
//!   right, more than `side_separation_min_px` away, is the right side. The
//!   bottom is the lowest spanning horizontal line, the top the lowest spanning
//!   one at least `top_gap_min_px` above the bottom. Differences from the code:
//!   with no right side the code kept a sentinel at column 626, we report no
//!   object; with no top line the code used row 250 from the bottom, we use
//!   the sides' highest end (and their lowest end for a missing bottom, as the
//!   code did).
//! - [`IsolationMethod::MultiObject`] (prose V.A.3): verticals sorted left to
//!   right and horizontals bottom to top, once. From each vertical, look at the
//!   next ones until one has a spanning horizontal (obstacle) line between
//!   them; that pair is an object, and the search continues after its right
//!   side. If none pairs, move to the next vertical. The code's loop body is
//!   lost from the OCR and the surviving part stopped at the first object
//!   (`i = vcnt + 1`); the prose continues, and so do we. The prose asks only
//!   for a horizontal line between the two; the top is the lowest spanning
//!   line at least `top_gap_min_px` above the bottom, else the sides' highest end.

use serde::Serialize;

use super::classify::ClassifiedLine;
use crate::thresholds::ObstacleThresholds;
use crate::vision::{ImageLine, Orientation};

/// Which thesis method pairs the lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum IsolationMethod {
    /// At most one object: the left-most vertical and its nearest right neighbour.
    SingleObject,
    /// Any number of objects, from sorted lines.
    #[default]
    MultiObject,
}

/// An obstacle's box in the image, pixels, top-left origin, and the lines
/// (indices into the classified lines) it was built from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PixelBox {
    pub left: f64,
    pub right: f64,
    pub top: f64,
    pub bottom: f64,
    pub left_line: usize,
    pub right_line: usize,
    pub bottom_line: Option<usize>,
    pub top_line: Option<usize>,
}

/// Obstacle boxes from the classified lines.
pub fn isolate(
    lines: &[ClassifiedLine],
    method: IsolationMethod,
    t: &ObstacleThresholds,
) -> Vec<PixelBox> {
    match method {
        IsolationMethod::SingleObject => single(lines, t).into_iter().collect(),
        IsolationMethod::MultiObject => multi(lines, t),
    }
}

fn column(l: &ImageLine) -> f64 {
    0.5 * (l.p1.x + l.p2.x)
}

fn row(l: &ImageLine) -> f64 {
    0.5 * (l.p1.y + l.p2.y)
}

/// Indices of kept lines of one orientation; `obstacle_only` drops lines above the robot.
fn kept(lines: &[ClassifiedLine], o: Orientation, obstacle_only: bool) -> Vec<usize> {
    (0..lines.len())
        .filter(|&i| {
            lines[i].kept()
                && lines[i].line.orientation == o
                && (!obstacle_only || lines[i].obstacle)
        })
        .collect()
}

fn spans(h: &ImageLine, left: f64, right: f64, tol: f64) -> bool {
    let (a, b) = if h.p1.x <= h.p2.x {
        (h.p1.x, h.p2.x)
    } else {
        (h.p2.x, h.p1.x)
    };
    (a - left).abs() <= tol && (right - b).abs() <= tol
}

/// Complete a box from its two sides and the horizontals (sorted bottom to
/// top) that may bound it; `need_bottom` makes a missing bottom line fatal.
fn make_box(
    lines: &[ClassifiedLine],
    li: usize,
    ri: usize,
    horizontals: &[usize],
    t: &ObstacleThresholds,
    need_bottom: bool,
) -> Option<PixelBox> {
    let (l, r) = (&lines[li].line, &lines[ri].line);
    let (left, right) = (column(l), column(r));
    let spanning: Vec<usize> = horizontals
        .iter()
        .copied()
        .filter(|&h| spans(&lines[h].line, left, right, t.side_tolerance_px))
        .collect();
    let bottom_line = spanning.first().copied();
    if need_bottom && bottom_line.is_none() {
        return None;
    }
    let bottom = bottom_line.map_or(l.bottom_y().max(r.bottom_y()), |b| row(&lines[b].line));
    let top_line = spanning
        .iter()
        .copied()
        .find(|&h| bottom - row(&lines[h].line) >= t.top_gap_min_px);
    let top = top_line.map_or(l.top_y().min(r.top_y()), |h| row(&lines[h].line));
    Some(PixelBox {
        left,
        right,
        top,
        bottom,
        left_line: li,
        right_line: ri,
        bottom_line,
        top_line,
    })
}

/// Horizontals sorted bottom to top (largest row first); ties by column, then index.
fn sorted_horizontals(lines: &[ClassifiedLine], obstacle_only: bool) -> Vec<usize> {
    let mut h = kept(lines, Orientation::Horizontal, obstacle_only);
    h.sort_by(|&a, &b| {
        row(&lines[b].line)
            .total_cmp(&row(&lines[a].line))
            .then(column(&lines[a].line).total_cmp(&column(&lines[b].line)))
            .then(a.cmp(&b))
    });
    h
}

fn single(lines: &[ClassifiedLine], t: &ObstacleThresholds) -> Option<PixelBox> {
    let v = kept(lines, Orientation::Vertical, true);
    let li = v
        .iter()
        .copied()
        .min_by(|&a, &b| column(&lines[a].line).total_cmp(&column(&lines[b].line)))?;
    let left = column(&lines[li].line);
    let ri = v
        .iter()
        .copied()
        .filter(|&i| column(&lines[i].line) > left + t.side_separation_min_px)
        .min_by(|&a, &b| column(&lines[a].line).total_cmp(&column(&lines[b].line)))?;
    // The code did not require the horizontals to be obstacle lines here.
    make_box(lines, li, ri, &sorted_horizontals(lines, false), t, false)
}

fn multi(lines: &[ClassifiedLine], t: &ObstacleThresholds) -> Vec<PixelBox> {
    let mut v = kept(lines, Orientation::Vertical, true);
    v.sort_by(|&a, &b| {
        column(&lines[a].line)
            .total_cmp(&column(&lines[b].line))
            .then(a.cmp(&b))
    });
    let h = sorted_horizontals(lines, true);
    let mut out = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let left = column(&lines[v[i]].line);
        let found = (i + 1..v.len()).find_map(|j| {
            if column(&lines[v[j]].line) <= left + t.side_separation_min_px {
                return None;
            }
            make_box(lines, v[i], v[j], &h, t, true).map(|b| (j, b))
        });
        match found {
            Some((j, b)) => {
                out.push(b);
                i = j + 1;
            }
            None => i += 1,
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::classify::Fate;
    use super::super::testutil::*;
    use super::*;
    use crate::thresholds::Thresholds;

    fn classified(lines: Vec<ImageLine>) -> Vec<ClassifiedLine> {
        lines
            .into_iter()
            .map(|line| ClassifiedLine {
                line,
                fate: Fate::Kept,
                obstacle: true,
            })
            .collect()
    }

    fn t() -> ObstacleThresholds {
        Thresholds::yamabico().obstacles
    }

    #[test]
    fn one_box_by_both_methods() {
        let c = classified(box_lines(206.0, 276.0, 332.0, 438.0));
        for m in [IsolationMethod::SingleObject, IsolationMethod::MultiObject] {
            let b = isolate(&c, m, &t());
            assert_eq!(b.len(), 1, "{m:?}");
            let b = &b[0];
            assert_eq!(
                (b.left, b.right, b.top, b.bottom),
                (206.0, 276.0, 332.0, 438.0),
                "{m:?}"
            );
            assert_eq!(
                (b.left_line, b.right_line, b.bottom_line, b.top_line),
                (0, 1, Some(2), Some(3))
            );
        }
    }

    #[test]
    fn multi_object_finds_every_box_single_only_the_first() {
        let mut lines = box_lines(100.0, 160.0, 300.0, 360.0);
        lines.extend(box_lines(400.0, 470.0, 280.0, 330.0));
        lines.extend(box_lines(250.0, 300.0, 320.0, 400.0));
        let c = classified(lines);
        let b = isolate(&c, IsolationMethod::MultiObject, &t());
        let got: Vec<(f64, f64)> = b.iter().map(|b| (b.left, b.right)).collect();
        assert_eq!(got, vec![(100.0, 160.0), (250.0, 300.0), (400.0, 470.0)]);
        assert_eq!(b[1].bottom, 400.0);
        let s = isolate(&c, IsolationMethod::SingleObject, &t());
        assert_eq!(s.len(), 1);
        assert_eq!((s[0].left, s[0].right), (100.0, 160.0));
    }

    #[test]
    fn nothing_left_means_no_obstacle() {
        assert!(isolate(&[], IsolationMethod::MultiObject, &t()).is_empty());
        assert!(isolate(&[], IsolationMethod::SingleObject, &t()).is_empty());
        // Two verticals with no horizontal between them: no object for the multi method.
        let c = classified(vec![
            line(100.0, 300.0, 100.0, 400.0),
            line(200.0, 300.0, 200.0, 400.0),
        ]);
        assert!(isolate(&c, IsolationMethod::MultiObject, &t()).is_empty());
        // The single method needs no horizontal; its bottom and top come from the sides.
        let s = isolate(&c, IsolationMethod::SingleObject, &t());
        assert_eq!(
            (s[0].top, s[0].bottom, s[0].bottom_line),
            (300.0, 400.0, None)
        );
    }

    #[test]
    fn horizontal_must_reach_both_sides_and_top_must_be_high_enough() {
        // Bottom line 12 px short of the right side (tolerance 10): no bottom.
        let c = classified(vec![
            line(100.0, 300.0, 100.0, 400.0),
            line(200.0, 300.0, 200.0, 400.0),
            line(100.0, 400.0, 188.0, 400.0),
        ]);
        assert!(isolate(&c, IsolationMethod::MultiObject, &t()).is_empty());
        // A second spanning line only 6 px above the bottom is not the top.
        let c = classified(vec![
            line(100.0, 300.0, 100.0, 400.0),
            line(200.0, 300.0, 200.0, 400.0),
            line(95.0, 400.0, 205.0, 400.0),
            line(100.0, 394.0, 200.0, 394.0),
        ]);
        let b = isolate(&c, IsolationMethod::MultiObject, &t());
        assert_eq!(b[0].top_line, None);
        assert_eq!(b[0].top, 300.0);
    }

    #[test]
    fn lines_above_the_robot_or_not_kept_are_ignored() {
        let mut c = classified(box_lines(100.0, 160.0, 300.0, 360.0));
        c[0].obstacle = false;
        assert!(isolate(&c, IsolationMethod::MultiObject, &t()).is_empty());
        let mut c = classified(box_lines(100.0, 160.0, 300.0, 360.0));
        c[1].fate = Fate::Matched { model: 3 };
        assert!(isolate(&c, IsolationMethod::MultiObject, &t()).is_empty());
    }

    #[test]
    fn sides_closer_than_the_separation_do_not_pair() {
        // Two edges of one thick post, 4 px apart, then the real right side.
        let c = classified(vec![
            line(100.0, 300.0, 100.0, 400.0),
            line(104.0, 300.0, 104.0, 400.0),
            line(180.0, 300.0, 180.0, 400.0),
            line(100.0, 400.0, 180.0, 400.0),
        ]);
        let s = isolate(&c, IsolationMethod::SingleObject, &t());
        assert_eq!((s[0].left, s[0].right), (100.0, 180.0));
    }
}
