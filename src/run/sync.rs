//! Giving each camera frame the robot's pose at its time: the poses of one
//! topic, sorted by log time, interpolated between the two that bracket the
//! frame (heading on the circle).
//!
//! Frames and poses are paired by *log time* (when the recorder received
//! them), the time a frame's report gives as `stamp_ns`: both clocks are the
//! recorder's, so they agree even when a sensor's header clock does not.

use crate::frames::{Pose2, normalize_angle};

/// The poses of one topic, by log time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PoseTrack {
    /// Sorted by time, one pose per time.
    poses: Vec<(u64, Pose2)>,
}

/// What sorting the logged poses found: both are warnings, not errors (the
/// track is still usable), and the report lists them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TrackNotes {
    /// Poses logged earlier than the one before them in the file.
    pub out_of_order: u64,
    /// Poses at a time another pose already has (the first in the file is kept).
    pub duplicates: u64,
}

/// Why a frame has no pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NoPose {
    /// The topic has no usable pose at all.
    Empty,
    /// The nearest pose is `gap_ns` away, more than the gap allowed.
    TooFar { gap_ns: u64 },
}

impl NoPose {
    pub fn describe(self, max_gap_ns: u64) -> String {
        match self {
            NoPose::Empty => "the pose topic has no usable pose".to_string(),
            NoPose::TooFar { gap_ns } => format!(
                "the nearest pose is {:.1} ms away, more than max_pose_gap ({:.1} ms)",
                gap_ns as f64 / 1e6,
                max_gap_ns as f64 / 1e6
            ),
        }
    }
}

impl PoseTrack {
    /// A track from poses in file order (as [`PoseTrack::push`] makes it).
    pub fn from_logged(poses: Vec<(u64, Pose2)>) -> (PoseTrack, TrackNotes) {
        let mut track = PoseTrack::default();
        let mut notes = TrackNotes::default();
        for (t, p) in poses {
            track.push(t, p, &mut notes);
        }
        (track, notes)
    }

    /// Add a pose as logged (in file order): at the end when it is the
    /// latest, otherwise in its place, counted in `notes`; a pose at a time
    /// already held is dropped and counted.
    pub fn push(&mut self, t: u64, pose: Pose2, notes: &mut TrackNotes) {
        match self.poses.last() {
            Some(&(last, _)) if t < last => {
                notes.out_of_order += 1;
                let at = self.poses.partition_point(|p| p.0 < t);
                if self.poses[at].0 == t {
                    notes.duplicates += 1;
                } else {
                    self.poses.insert(at, (t, pose));
                }
            }
            Some(&(last, _)) if t == last => notes.duplicates += 1,
            _ => self.poses.push((t, pose)),
        }
    }

    pub fn len(&self) -> usize {
        self.poses.len()
    }

    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }

    /// The pose at `t`: interpolated between the poses before and after it
    /// (linear in position, the shorter way round in heading); held at the
    /// nearest one beyond either end (never extrapolated). `None`-like
    /// [`NoPose`] when the nearest pose is more than `max_gap_ns` away.
    pub fn at(&self, t: u64, max_gap_ns: u64) -> Result<Pose2, NoPose> {
        let after = self.poses.partition_point(|p| p.0 < t);
        let before = after.checked_sub(1).map(|k| self.poses[k]);
        let next = self.poses.get(after).copied();
        let gap = |p: Option<(u64, Pose2)>| p.map(|(pt, _)| pt.abs_diff(t));
        let Some(nearest) = gap(before).into_iter().chain(gap(next)).min() else {
            return Err(NoPose::Empty);
        };
        if nearest > max_gap_ns {
            return Err(NoPose::TooFar { gap_ns: nearest });
        }
        Ok(match (before, next) {
            (Some((t0, p0)), Some((t1, p1))) if t1 > t0 => {
                let s = (t - t0) as f64 / (t1 - t0) as f64;
                let dtheta = normalize_angle(p1.theta - p0.theta);
                Pose2::new(
                    p0.x + s * (p1.x - p0.x),
                    p0.y + s * (p1.y - p0.y),
                    normalize_angle(p0.theta + s * dtheta),
                )
            }
            (_, Some((_, p))) | (Some((_, p)), None) => p,
            (None, None) => return Err(NoPose::Empty),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const MS: u64 = 1_000_000;

    fn track(p: &[(u64, f64, f64, f64)]) -> PoseTrack {
        PoseTrack::from_logged(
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
    fn a_gap_is_measured_to_the_nearer_pose_on_either_side() {
        // Poses 1 s apart: a frame 50 ms after the first is 50 ms from a pose.
        let t = track(&[(0, 0.0, 0.0, 0.0), (1000 * MS, 1.0, 0.0, 0.0)]);
        assert!(t.at(50 * MS, 100 * MS).is_ok());
        assert!(t.at(950 * MS, 100 * MS).is_ok());
        assert_eq!(
            t.at(500 * MS, 100 * MS),
            Err(NoPose::TooFar { gap_ns: 500 * MS })
        );
    }

    #[test]
    fn poses_pushed_in_file_order_make_the_same_track() {
        let logged = [(20, 2.0), (10, 1.0), (20, 9.0), (30, 3.0), (10, 7.0)];
        let mut t = PoseTrack::default();
        let mut notes = TrackNotes::default();
        for (time, x) in logged {
            t.push(time, Pose2::new(x, 0.0, 0.0), &mut notes);
        }
        let (sorted, n) = PoseTrack::from_logged(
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
        let (t, notes) = PoseTrack::from_logged(vec![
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
        assert_eq!(t.len(), 3);
        assert_eq!(t.at(20, 0).unwrap().x, 2.0);
        assert_eq!(t.at(15, 10).unwrap().x, 1.5);
    }
}
