//! The map against the ground truth: boxes found as exactly one track,
//! duplicate and false tracks, the tracks' position error beside the single
//! sightings', and how often a track's 95% ellipse holds the truth.
//!
//! The rule ([`RULE`]): frame scoring matches each sighting to a truth box
//! (or none); a track belongs to the box most of its sightings matched (the
//! first id of equals), or to none when more matched nothing. The tracks
//! that count are `confirmed` and `gone` ones; `tentative` and `moving` ones
//! are counted apart. A static box (one the truth never says is moving) is
//! found once when exactly one counted track belongs to it, duplicated when
//! more do, missed when none does; a counted track belonging to no static box
//! is false (one belonging to a moving box is a walker made static). A
//! track's error is the distance from its position to its box's true
//! front-face centre (the median of the truth's positions in the frames whose
//! sightings matched); its ellipse holds the truth when
//! `e^T P^-1 e <= 5.991` (chi-square, 2 degrees of freedom, 95%).

use std::collections::BTreeMap;

use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

use super::track::{MapTrack, TrackStatus};
use crate::record::Xy;
use crate::report::Spread;

pub(crate) const RULE: &str = "a track belongs to the truth box most of its sightings matched (none if more matched nothing); confirmed and gone tracks count, tentative and moving ones apart; a static box is found once with exactly one counted track, duplicated with more, missed with none; a counted track of no static box is false; the error is to the box's true front-face centre, the 95% ellipse holds the truth when e^T P^-1 e <= 5.991";

/// Chi-square's 95% quantile with 2 degrees of freedom.
pub(crate) const CHI2_95_2DOF: f64 = 5.991;

/// A track with what the score needs of its sightings.
#[derive(Debug, Clone)]
pub(crate) struct ScoredTrack {
    pub(crate) entry: MapTrack,
    pub(crate) status: TrackStatus,
    /// (truth id, sightings that matched it, it is a moving box, its true positions).
    pub(crate) votes: Vec<(String, u32, bool, Vec<Xy>)>,
    pub(crate) unmatched: u32,
}

/// The map's score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapScore {
    pub(crate) rule: String,
    /// Static truth boxes in the frames with truth.
    pub boxes: u32,
    pub found_once: u32,
    pub duplicated: u32,
    pub missed: u32,
    /// Counted tracks of no static box (a walker made static aside).
    pub false_tracks: u32,
    /// Moving truth boxes, and counted (static) tracks that belong to one.
    pub(crate) moving_boxes: u32,
    pub moving_as_static: u32,
    /// Tracks by status.
    pub confirmed: u32,
    pub gone: u32,
    pub tentative: u32,
    pub moving: u32,
    /// Counted tracks of a static box: distance to its truth, metres.
    pub position_error_m: Option<Spread>,
    /// Every sighting matched to a static box with a true position: its
    /// distance to that position, metres (to set beside the tracks').
    pub sighting_error_m: Option<Spread>,
    /// Share of those tracks whose 95% ellipse holds the truth.
    pub ellipse_95: Option<f64>,
    /// Each static box and the tracks that belong to it.
    pub per_box: Vec<BoxTracks>,
}

/// A truth box and its tracks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoxTracks {
    pub id: String,
    pub(crate) moving: bool,
    /// Every track (any status) that belongs to it.
    pub tracks: Vec<TrackRef>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackRef {
    pub id: u32,
    pub status: TrackStatus,
    /// Distance to the truth, metres, and whether the 95% ellipse holds it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) error_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub in_ellipse: Option<bool>,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

impl MapScore {
    /// Score `tracks` against the truth boxes seen (`truth`: id -> moving).
    pub(crate) fn of(
        tracks: &[ScoredTrack],
        truth: &BTreeMap<String, bool>,
        sighting_errors: Vec<f64>,
    ) -> MapScore {
        let mut per_box: BTreeMap<&str, BoxTracks> = truth
            .iter()
            .map(|(id, &moving)| {
                (
                    id.as_str(),
                    BoxTracks {
                        id: id.clone(),
                        moving,
                        tracks: Vec::new(),
                    },
                )
            })
            .collect();
        let counted = |s: TrackStatus| matches!(s, TrackStatus::Confirmed | TrackStatus::Gone);
        let mut false_tracks = 0;
        let mut moving_as_static = 0;
        let mut errors = Vec::new();
        let mut held = 0u32;
        let mut by_status = [0u32; 4];
        for t in tracks {
            by_status[match t.status {
                TrackStatus::Confirmed => 0,
                TrackStatus::Gone => 1,
                TrackStatus::Tentative => 2,
                TrackStatus::Moving => 3,
            }] += 1;
            // The box most of its sightings matched (the first id of equals).
            let best = t
                .votes
                .iter()
                .fold(None::<&(String, u32, bool, Vec<Xy>)>, |b, v| match b {
                    Some(b) if b.1 >= v.1 => Some(b),
                    _ => Some(v),
                })
                .filter(|b| b.1 >= t.unmatched);
            let Some((id, _, _, at)) = best else {
                if counted(t.status) {
                    false_tracks += 1;
                }
                continue;
            };
            let Some(entry) = per_box.get_mut(id.as_str()) else {
                continue;
            };
            let mut r = TrackRef {
                id: t.entry.id,
                status: t.status,
                error_m: None,
                in_ellipse: None,
            };
            if entry.moving {
                if counted(t.status) {
                    moving_as_static += 1;
                }
            } else if counted(t.status)
                && let (Some(x), Some(y)) = (
                    median(at.iter().map(|p| p.x).collect()),
                    median(at.iter().map(|p| p.y).collect()),
                )
            {
                let e = Vector2::new(t.entry.position_m.x - x, t.entry.position_m.y - y);
                let c = t.entry.cov_m2;
                let p = Matrix2::new(c[0][0], c[0][1], c[1][0], c[1][1]);
                let inside = p
                    .try_inverse()
                    .is_some_and(|inv| e.dot(&(inv * e)) <= CHI2_95_2DOF);
                errors.push(e.norm());
                held += u32::from(inside);
                r.error_m = Some(e.norm());
                r.in_ellipse = Some(inside);
            }
            entry.tracks.push(r);
        }
        let (mut found_once, mut duplicated, mut missed, mut boxes, mut moving_boxes) =
            (0, 0, 0, 0, 0);
        for b in per_box.values() {
            if b.moving {
                moving_boxes += 1;
                continue;
            }
            boxes += 1;
            match b.tracks.iter().filter(|t| counted(t.status)).count() {
                0 => missed += 1,
                1 => found_once += 1,
                _ => duplicated += 1,
            }
        }
        let n = errors.len();
        MapScore {
            rule: RULE.into(),
            boxes,
            found_once,
            duplicated,
            missed,
            false_tracks,
            moving_boxes,
            moving_as_static,
            confirmed: by_status[0],
            gone: by_status[1],
            tentative: by_status[2],
            moving: by_status[3],
            position_error_m: Spread::of(errors),
            sighting_error_m: Spread::of(sighting_errors),
            ellipse_95: (n > 0).then(|| held as f64 / n as f64),
            per_box: per_box.into_values().collect(),
        }
    }
}
