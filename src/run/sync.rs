//! Giving each camera frame the robot's pose at its time: the poses of one
//! topic, by log time, interpolated between the two that bracket the
//! frame (heading on the circle).
//!
//! Frames and poses are paired by *log time* (when the recorder received
//! them), the time a frame's report gives as `stamp_ns`: both clocks are the
//! recorder's, so they agree even when a sensor's header clock does not.
//!
//! A frame's pose depends only on the poses within `max_pose_gap` of it
//! (and, for the words of a frame without one, the last pose before it):
//! so once every message up to `max_pose_gap` after a frame has been read,
//! its pose is known, whatever order the file holds its messages in, and
//! poses long before every frame still to come can be let go
//! ([`PoseTrack::forget_before`]).

use std::collections::BTreeMap;

use crate::frames::{Pose2, normalize_angle};

/// The poses of one topic, by log time.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct PoseTrack {
    /// One pose per time.
    poses: BTreeMap<u64, Pose2>,
    /// The latest time pushed, for noting poses out of order.
    latest: Option<u64>,
}

/// What sorting the logged poses found: both are warnings, not errors (the
/// track is still usable), and the report lists them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct TrackNotes {
    /// Poses logged earlier than the one before them in the file.
    pub(crate) out_of_order: u64,
    /// Poses at a time another pose already has (the first in the file is kept).
    pub(crate) duplicates: u64,
}

/// Why a frame has no pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum NoPose {
    /// No pose before the frame, nor within the gap after it.
    Empty,
    /// None within the gap; the last one before the frame is `gap_ns` earlier.
    TooFar { gap_ns: u64 },
}

impl NoPose {
    pub(crate) fn describe(self, max_gap_ns: u64) -> String {
        let gap = max_gap_ns as f64 / 1e6;
        match self {
            NoPose::Empty => format!(
                "the pose topic has no usable pose before the frame nor within max_pose_gap ({gap:.1} ms) after it"
            ),
            NoPose::TooFar { gap_ns } => format!(
                "no pose within max_pose_gap ({gap:.1} ms): the last one before the frame is {:.1} ms earlier",
                gap_ns as f64 / 1e6
            ),
        }
    }
}

impl PoseTrack {
    /// Add a pose as logged (in file order); one earlier than the latest
    /// so far is counted in `notes`, and one at a time already held is
    /// dropped and counted.
    pub(crate) fn push(&mut self, t: u64, pose: Pose2, notes: &mut TrackNotes) {
        if self.latest.is_some_and(|l| t < l) {
            notes.out_of_order += 1;
        }
        self.latest = Some(self.latest.map_or(t, |l| l.max(t)));
        match self.poses.entry(t) {
            std::collections::btree_map::Entry::Occupied(_) => notes.duplicates += 1,
            std::collections::btree_map::Entry::Vacant(v) => {
                v.insert(pose);
            }
        }
    }

    /// Let go of the poses no frame at or after `t` can use (those more
    /// than `max_gap_ns` before it), but the last of them (a later frame
    /// without a pose names how long before it that one was).
    pub(crate) fn forget_before(&mut self, t: u64, max_gap_ns: u64) {
        let cut = t.saturating_sub(max_gap_ns);
        if let Some((&keep, _)) = self.poses.range(..cut).next_back() {
            self.poses = self.poses.split_off(&keep);
        }
    }

    /// The pose at `t`: interpolated between the latest pose at or before
    /// it and the earliest at or after it when both are within
    /// `max_gap_ns` (linear in position, the shorter way round in heading);
    /// held at the one that is, when only one is (never extrapolated, and
    /// never interpolated across a gap in the poses wider than the gap
    /// allowed). `NoPose` when none is within `max_gap_ns`.
    pub(crate) fn at(&self, t: u64, max_gap_ns: u64) -> Result<Pose2, NoPose> {
        let before = self
            .poses
            .range(t.saturating_sub(max_gap_ns)..=t)
            .next_back()
            .map(|(&k, &p)| (k, p));
        let after = self
            .poses
            .range(t..=t.saturating_add(max_gap_ns))
            .next()
            .map(|(&k, &p)| (k, p));
        Ok(match (before, after) {
            (Some((t0, p0)), Some((t1, p1))) if t1 > t0 => {
                let s = (t - t0) as f64 / (t1 - t0) as f64;
                let dtheta = normalize_angle(p1.theta - p0.theta);
                Pose2::new(
                    p0.x + s * (p1.x - p0.x),
                    p0.y + s * (p1.y - p0.y),
                    normalize_angle(p0.theta + s * dtheta),
                )
            }
            (Some((_, p)), _) | (None, Some((_, p))) => p,
            (None, None) => {
                return Err(match self.poses.range(..t).next_back() {
                    Some((&tb, _)) => NoPose::TooFar { gap_ns: t - tb },
                    None => NoPose::Empty,
                });
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const MS: u64 = 1_000_000;

    /// A track from poses in file order (as [`PoseTrack::push`] makes it).
    fn from_logged(poses: Vec<(u64, Pose2)>) -> (PoseTrack, TrackNotes) {
        let mut track = PoseTrack::default();
        let mut notes = TrackNotes::default();
        for (t, p) in poses {
            track.push(t, p, &mut notes);
        }
        (track, notes)
    }

    fn track(p: &[(u64, f64, f64, f64)]) -> PoseTrack {
        from_logged(
            p.iter()
                .map(|&(t, x, y, th)| (t, Pose2::new(x, y, th)))
                .collect(),
        )
        .0
    }

    #[test]
    fn a_frame_between_two_poses_gets_their_interpolation() {
        let t = track(&[(0, 0.0, 0.0, 0.0), (100 * MS, 1.0, 2.0, 0.2)]);
        let p = t.at(25 * MS, 100 * MS).unwrap();
        assert!((p.x - 0.25).abs() < 1e-12 && (p.y - 0.5).abs() < 1e-12);
        assert!((p.theta - 0.05).abs() < 1e-12);
        // Exactly on a pose: that pose.
        assert_eq!(t.at(100 * MS, 0).unwrap(), Pose2::new(1.0, 2.0, 0.2));
    }

    #[test]
    fn heading_is_interpolated_the_short_way_across_pi() {
        // From +179 deg to -179 deg is 2 deg through 180, not 358 back through 0.
        let a = 179f64.to_radians();
        let t = track(&[(0, 0.0, 0.0, a), (10 * MS, 0.0, 0.0, -a)]);
        let mid = t.at(5 * MS, 100 * MS).unwrap().theta;
        assert!((mid.abs() - PI).abs() < 1e-9, "{}", mid.to_degrees());
        let quarter = t.at(2_500_000, 100 * MS).unwrap().theta;
        assert!(
            (quarter.to_degrees() - 179.5).abs() < 1e-9,
            "{}",
            quarter.to_degrees()
        );
    }

    #[test]
    fn beyond_the_ends_the_nearest_pose_is_held_within_the_gap() {
        let t = track(&[(100 * MS, 1.0, 0.0, 0.0), (200 * MS, 2.0, 0.0, 0.0)]);
        assert_eq!(t.at(150 * MS, 100 * MS).unwrap().x, 1.5);
        assert_eq!(t.at(250 * MS, 100 * MS).unwrap().x, 2.0);
        assert_eq!(t.at(20 * MS, 100 * MS).unwrap().x, 1.0);
        assert_eq!(
            t.at(301 * MS, 100 * MS),
            Err(NoPose::TooFar { gap_ns: 101 * MS })
        );
        // Exactly max_pose_gap away is near enough.
        assert_eq!(t.at(0, 100 * MS).unwrap().x, 1.0);
        assert_eq!(PoseTrack::default().at(5, 100 * MS), Err(NoPose::Empty));
    }

    #[test]
    fn across_a_gap_in_the_poses_wider_than_allowed_the_near_pose_is_held() {
        // Poses 1 s apart: a frame 50 ms after the first is 50 ms from a
        // pose, and gets that pose (nothing is known of the motion over the
        // gap, so nothing is interpolated across it).
        let t = track(&[(0, 0.0, 0.0, 0.0), (1000 * MS, 1.0, 0.0, 0.0)]);
        assert_eq!(t.at(50 * MS, 100 * MS).unwrap().x, 0.0);
        assert_eq!(t.at(950 * MS, 100 * MS).unwrap().x, 1.0);
        assert_eq!(
            t.at(500 * MS, 100 * MS),
            Err(NoPose::TooFar { gap_ns: 500 * MS })
        );
    }

    #[test]
    fn poses_long_before_every_frame_to_come_are_let_go_but_the_last() {
        let mut t = track(&[
            (0, 0.0, 0.0, 0.0),
            (100 * MS, 1.0, 0.0, 0.0),
            (200 * MS, 2.0, 0.0, 0.0),
            (300 * MS, 3.0, 0.0, 0.0),
        ]);
        let before: Vec<_> = [250, 400, 1000]
            .iter()
            .map(|&f| t.at(f * MS, 100 * MS))
            .collect();
        t.forget_before(250 * MS, 100 * MS);
        // 0 and 100 ms go, but 100 ms is the last before 150 ms: kept.
        assert_eq!(t.poses.len(), 3);
        let after: Vec<_> = [250, 400, 1000]
            .iter()
            .map(|&f| t.at(f * MS, 100 * MS))
            .collect();
        assert_eq!(before, after);
    }

    #[test]
    fn poses_pushed_in_file_order_make_the_same_track() {
        let logged = [(20, 2.0), (10, 1.0), (20, 9.0), (30, 3.0), (10, 7.0)];
        let mut t = PoseTrack::default();
        let mut notes = TrackNotes::default();
        for (time, x) in logged {
            t.push(time, Pose2::new(x, 0.0, 0.0), &mut notes);
        }
        let (sorted, n) = from_logged(
            logged
                .iter()
                .map(|&(time, x)| (time, Pose2::new(x, 0.0, 0.0)))
                .collect(),
        );
        assert_eq!(t, sorted);
        assert_eq!(
            notes,
            TrackNotes {
                out_of_order: 2,
                duplicates: 2
            }
        );
        assert_eq!(n.duplicates, 2);
    }

    #[test]
    fn poses_out_of_order_are_sorted_and_duplicates_keep_the_first() {
        let (t, notes) = from_logged(vec![
            (20, Pose2::new(2.0, 0.0, 0.0)),
            (10, Pose2::new(1.0, 0.0, 0.0)),
            (20, Pose2::new(9.0, 0.0, 0.0)),
            (30, Pose2::new(3.0, 0.0, 0.0)),
        ]);
        assert_eq!(
            notes,
            TrackNotes {
                out_of_order: 1,
                duplicates: 1
            }
        );
        assert_eq!(t.poses.len(), 3);
        assert_eq!(t.at(20, 0).unwrap().x, 2.0);
        assert_eq!(t.at(15, 10).unwrap().x, 1.5);
    }
}
