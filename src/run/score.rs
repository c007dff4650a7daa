//! Scoring detections against ground truth, the rule the dev set's
//! `score.py` uses: a detection matches a truth box when its range is within
//! 15% of the box's and its lateral centre within 0.25 m; each box takes the
//! unused detection nearest it in range, boxes in the order the truth lists
//! them, and each detection matches at most one box.

use serde::{Deserialize, Serialize};

use crate::detect::Obstacle;
use crate::record::TruthBox;
pub(crate) use crate::report::Spread;

/// An obstacle's measures, in the truth's terms.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Measured {
    pub(crate) measures: TruthBox,
    /// The obstacle is near (its foot below the image): its range and height
    /// are upper bounds, not measurements.
    pub(crate) near: bool,
}

/// What `o` measured.
pub(crate) fn measures(o: &Obstacle) -> Measured {
    Measured {
        measures: TruthBox {
            range_m: o.range_m,
            lateral_left_m: o.lateral_left_m,
            lateral_right_m: o.lateral_right_m,
            width_m: o.width_m,
            height_m: o.height_m,
            // `partial` is the truth's (the border cuts the box); what
            // scoring needs of a detection is `near`.
            partial: false,
            id: None,
            position_m: None,
            moving: false,
            footprint_m: None,
        },
        near: o.near,
    }
}

/// The matching rule, as the report states it.
pub(crate) const RULE: &str = "a detection matches a truth box when its range is within 15% of the box's and its lateral centre within 0.25 m (a near detection, whose range is an upper bound, when the box is no farther than 15% past that bound; its range and size errors are not counted); each box takes the unused detection nearest in range (boxes in truth order), each detection matches at most one box; a skipped frame's boxes are missed";

/// Largest relative range difference of a match.
pub(crate) const RANGE_TOLERANCE: f64 = 0.15;
/// Largest lateral-centre difference of a match, metres.
pub(crate) const LATERAL_TOLERANCE_M: f64 = 0.25;

/// One frame against its truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FrameScore {
    pub(crate) boxes: Vec<TruthBox>,
    pub(crate) matches: Vec<Match>,
    /// Truth boxes no detection matched (indices into `boxes`).
    pub(crate) missed: Vec<usize>,
    /// Obstacles that match no box (indices into the frame's `obstacles`).
    pub(crate) false_obstacles: Vec<usize>,
}

/// A truth box and the obstacle that matched it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Match {
    /// Index into the truth's boxes.
    pub(crate) truth: usize,
    /// Index into the frame's obstacles.
    pub(crate) obstacle: usize,
    /// |range - true range| / true range.
    pub(crate) range_error: f64,
    /// |width - true width|, |height - true height|, metres.
    pub(crate) width_error_m: f64,
    pub(crate) height_error_m: f64,
    /// The obstacle was near: its range and height were bounds, and these
    /// errors are left out of the run's range and size errors.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub(crate) near: bool,
}

impl FrameScore {
    /// Match the measured `obstacles` ([`measures`]) to `boxes` by [`RULE`].
    pub(crate) fn of(boxes: &[TruthBox], obstacles: &[Measured]) -> FrameScore {
        let mut used = vec![false; obstacles.len()];
        let mut matches = Vec::new();
        let mut missed = Vec::new();
        // How far `o`'s range is from the box's: a near obstacle's range is
        // an upper bound, met by any box at or inside it.
        let off = |o: &Measured, b: &TruthBox| {
            let r = o.measures.range_m;
            if o.near {
                (b.range_m - r).max(0.0)
            } else {
                (r - b.range_m).abs()
            }
        };
        for (t, b) in boxes.iter().enumerate() {
            let centre = 0.5 * (b.lateral_left_m + b.lateral_right_m);
            let best = obstacles
                .iter()
                .enumerate()
                .filter(|(k, o)| {
                    let m = &o.measures;
                    let lat = 0.5 * (m.lateral_left_m + m.lateral_right_m);
                    !used[*k]
                        && off(o, b) / b.range_m <= RANGE_TOLERANCE
                        && (lat - centre).abs() <= LATERAL_TOLERANCE_M
                })
                // The first of equally near ones, as score.py's strict `<`.
                .min_by(|(_, x), (_, y)| off(x, b).total_cmp(&off(y, b)));
            match best {
                Some((k, o)) => {
                    used[k] = true;
                    let m = &o.measures;
                    matches.push(Match {
                        truth: t,
                        obstacle: k,
                        range_error: (m.range_m - b.range_m).abs() / b.range_m,
                        width_error_m: (m.width_m - b.width_m).abs(),
                        height_error_m: (m.height_m - b.height_m).abs(),
                        near: o.near,
                    });
                }
                None => missed.push(t),
            }
        }
        FrameScore {
            boxes: boxes.to_vec(),
            matches,
            missed,
            false_obstacles: (0..obstacles.len()).filter(|k| !used[*k]).collect(),
        }
    }

    /// A frame that was not processed: every box missed.
    pub(crate) fn skipped(boxes: &[TruthBox]) -> FrameScore {
        FrameScore {
            boxes: boxes.to_vec(),
            matches: Vec::new(),
            missed: (0..boxes.len()).collect(),
            false_obstacles: Vec::new(),
        }
    }
}

/// A run's score over its frames with truth.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunScore {
    pub(crate) rule: &'static str,
    pub(crate) frames_with_truth: u64,
    pub truth_boxes: u64,
    /// Obstacles reported in frames with truth.
    pub detections: u64,
    pub matched: u64,
    /// Of those, matches by a near obstacle (its range an upper bound), not
    /// in the range and size errors.
    pub(crate) matched_near: u64,
    /// matched / truth_boxes (1 when there are no boxes).
    pub recall: f64,
    /// matched / detections (1 when there are no detections).
    pub precision: f64,
    /// Relative range error of the matches: median, 95th percentile (the
    /// value at rank floor(0.95 (n - 1)) of the sorted errors, as score.py),
    /// largest. `None` without matches.
    pub range_error: Option<Spread>,
    /// Absolute width and height errors of the matches together, metres.
    pub size_error_m: Option<Spread>,
    /// The map's tracks against the truth (when the run made a map).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) map: Option<crate::map::MapScore>,
}

/// Values kept for their median and p95: every one up to [`Sample::MOST`],
/// then an evenly spread sample (over that, every second one kept is let
/// go and the stride doubles), so a run's memory does not grow with its
/// length; the largest is always exact.
#[derive(Debug, Clone, Default)]
struct Sample {
    stride: u64,
    seen: u64,
    kept: Vec<(u64, f64)>,
    max: Option<f64>,
}

impl Sample {
    /// Every value is kept up to this many (far more than a day's matches).
    const MOST: usize = 1 << 20;

    fn push(&mut self, v: f64) {
        let n = self.seen;
        self.seen += 1;
        self.max = Some(
            self.max
                .map_or(v, |m| if v.total_cmp(&m).is_gt() { v } else { m }),
        );
        let stride = self.stride.max(1);
        if !n.is_multiple_of(stride) {
            return;
        }
        self.kept.push((n, v));
        if self.kept.len() > Self::MOST {
            self.stride = stride * 2;
            let s = self.stride;
            self.kept.retain(|&(n, _)| n.is_multiple_of(s));
        }
    }

    fn spread(self) -> Option<Spread> {
        let max = self.max;
        Spread::of(self.kept.into_iter().map(|(_, v)| v).collect()).map(|s| Spread {
            max: max.unwrap_or(s.max),
            ..s
        })
    }
}

/// Adds frames up into a [`RunScore`].
#[derive(Debug, Clone, Default)]
pub(crate) struct ScoreSum {
    frames: u64,
    boxes: u64,
    detections: u64,
    matched: u64,
    matched_near: u64,
    range: Sample,
    size: Sample,
}

impl ScoreSum {
    /// One frame's score; `detections` is the frame's obstacle count.
    pub(crate) fn add(&mut self, s: &FrameScore, detections: usize) {
        self.frames += 1;
        self.boxes += s.boxes.len() as u64;
        self.detections += detections as u64;
        for m in &s.matches {
            self.matched += 1;
            if m.near {
                self.matched_near += 1;
                continue;
            }
            self.range.push(m.range_error);
            self.size.push(m.width_error_m);
            self.size.push(m.height_error_m);
        }
    }

    /// `None` when no frame had truth.
    pub(crate) fn finish(self) -> Option<RunScore> {
        if self.frames == 0 {
            return None;
        }
        let matched = self.matched;
        let ratio = |a: u64, b: u64| if b == 0 { 1.0 } else { a as f64 / b as f64 };
        Some(RunScore {
            rule: RULE,
            frames_with_truth: self.frames,
            truth_boxes: self.boxes,
            detections: self.detections,
            matched,
            matched_near: self.matched_near,
            recall: ratio(matched, self.boxes),
            precision: ratio(matched, self.detections),
            range_error: self.range.spread(),
            size_error_m: self.size.spread(),
            map: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spread_is_exact_up_to_a_million_values_and_bounded_past_them() {
        let mut few = Sample::default();
        let values: Vec<f64> = (0..1001).map(|k| ((k * 7919) % 1001) as f64).collect();
        for &v in &values {
            few.push(v);
        }
        assert_eq!(few.spread(), Spread::of(values));
        let mut many = Sample::default();
        let n = 3 * Sample::MOST as u64;
        for k in 0..n {
            many.push(((k * 7919) % n) as f64);
        }
        assert!(many.kept.len() <= Sample::MOST);
        let s = many.spread().unwrap();
        assert_eq!(s.max, (n - 1) as f64);
        // An even sample of a uniform spread: within a fraction of a percent.
        assert!((s.median / (n as f64 / 2.0) - 1.0).abs() < 0.01, "{s:?}");
        assert!((s.p95 / (0.95 * n as f64) - 1.0).abs() < 0.01, "{s:?}");
    }

    fn truth(range_m: f64, centre: f64) -> TruthBox {
        TruthBox {
            range_m,
            lateral_left_m: centre + 0.2,
            lateral_right_m: centre - 0.2,
            width_m: 0.4,
            height_m: 0.3,
            partial: false,
            id: None,
            position_m: None,
            moving: false,
            footprint_m: None,
        }
    }

    fn obstacle(range_m: f64, centre: f64, width_m: f64) -> Measured {
        Measured {
            measures: TruthBox {
                range_m,
                lateral_left_m: centre + width_m / 2.0,
                lateral_right_m: centre - width_m / 2.0,
                width_m,
                height_m: 0.3,
                partial: false,
                id: None,
                position_m: None,
                moving: false,
                footprint_m: None,
            },
            near: false,
        }
    }

    fn near(bound_m: f64, centre: f64) -> Measured {
        Measured {
            near: true,
            ..obstacle(bound_m, centre, 0.4)
        }
    }

    #[test]
    fn a_near_obstacle_matches_a_box_inside_its_bound_and_adds_no_range_error() {
        // The bottom row's floor at 3.67 m: a box at 3.0 m is 18% inside
        // that bound (no match as a measured range), and within it as a bound.
        let boxes = [truth(3.0, 0.1)];
        assert_eq!(
            FrameScore::of(&boxes, &[obstacle(3.67, 0.1, 0.4)]).missed,
            [0]
        );
        let s = FrameScore::of(&boxes, &[near(3.67, 0.1)]);
        assert_eq!(s.matches.len(), 1);
        assert!(s.matches[0].near);
        // Past the bound by more than 15%, or beside it: no match.
        assert_eq!(
            FrameScore::of(&[truth(4.5, 0.1)], &[near(3.67, 0.1)]).missed,
            [0]
        );
        assert_eq!(FrameScore::of(&boxes, &[near(3.67, 0.4)]).missed, [0]);
        // A run: the near match counts for recall and precision, not errors.
        let mut sum = ScoreSum::default();
        sum.add(&s, 1);
        sum.add(
            &FrameScore::of(&[truth(5.0, 0.0)], &[obstacle(5.1, 0.0, 0.4)]),
            1,
        );
        let r = sum.finish().unwrap();
        assert_eq!((r.matched, r.matched_near, r.detections), (2, 1, 2));
        assert!((r.range_error.unwrap().max - 0.02).abs() < 1e-12);
    }

    #[test]
    fn a_box_takes_the_nearest_unused_detection_within_the_tolerances() {
        let boxes = [truth(4.0, 0.0), truth(4.1, 0.1)];
        // 4.5 m is 12.5% off (within 15%); 4.05 m is nearer for the first box.
        let obs = [
            obstacle(4.5, 0.0, 0.4),
            obstacle(4.05, 0.05, 0.5),
            obstacle(9.0, 0.0, 0.4),
        ];
        let s = FrameScore::of(&boxes, &obs);
        assert_eq!(s.matches.len(), 2);
        assert_eq!((s.matches[0].truth, s.matches[0].obstacle), (0, 1));
        assert_eq!((s.matches[1].truth, s.matches[1].obstacle), (1, 0));
        assert!((s.matches[0].range_error - 0.0125).abs() < 1e-12);
        assert!((s.matches[0].width_error_m - 0.1).abs() < 1e-12);
        assert_eq!(s.false_obstacles, [2]);
        assert!(s.missed.is_empty());
    }

    #[test]
    fn range_and_lateral_tolerances_are_inclusive_and_exclusive_beyond() {
        let boxes = [truth(4.0, 0.0)];
        assert_eq!(
            FrameScore::of(&boxes, &[obstacle(4.6, 0.0, 0.4)])
                .matches
                .len(),
            1
        );
        assert_eq!(
            FrameScore::of(&boxes, &[obstacle(4.61, 0.0, 0.4)]).missed,
            [0]
        );
        assert_eq!(
            FrameScore::of(&boxes, &[obstacle(4.0, 0.26, 0.4)]).missed,
            [0]
        );
        assert_eq!(
            FrameScore::of(&boxes, &[obstacle(4.0, -0.24, 0.4)])
                .matches
                .len(),
            1
        );
    }

    #[test]
    fn the_run_score_follows_score_py() {
        let mut sum = ScoreSum::default();
        let boxes = [truth(4.0, 0.0)];
        for r in [4.0, 4.04, 4.08, 4.2] {
            sum.add(&FrameScore::of(&boxes, &[obstacle(r, 0.0, 0.4)]), 1);
        }
        sum.add(&FrameScore::skipped(&boxes), 0);
        sum.add(&FrameScore::of(&[], &[obstacle(5.0, 0.0, 0.4)]), 1);
        let s = sum.finish().unwrap();
        assert_eq!((s.truth_boxes, s.matched, s.detections), (5, 4, 5));
        assert!((s.recall - 0.8).abs() < 1e-12 && (s.precision - 0.8).abs() < 1e-12);
        let r = s.range_error.unwrap();
        // Errors 0, 1%, 2%, 5%: median 1.5%, p95 at rank floor(0.95 * 3) = 2.
        assert!((r.median - 0.015).abs() < 1e-12, "{r:?}");
        assert!((r.p95 - 0.02).abs() < 1e-12 && (r.max - 0.05).abs() < 1e-12);
        assert!(ScoreSum::default().finish().is_none());
    }
}
