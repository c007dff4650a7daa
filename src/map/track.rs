//! A track of the map as the report lists it (`map`), and its state: what
//! the tracker makes ([`super::tracker`]) and its score, its plan and the
//! worlds made from it read ([`super::score`], [`super::plan`],
//! [`super::add`]).

use serde::{Deserialize, Serialize};

use crate::record::Xy;

/// A track's state at the end of the run (or as it stands).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackStatus {
    Confirmed,
    Tentative,
    Gone,
    Moving,
}

/// One track as the report lists it (`map`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapTrack {
    pub id: u32,
    pub(crate) status: TrackStatus,
    /// The centre of the footprint's front face, map frame (metres, REP 103);
    /// for a moving track, where it was last seen.
    pub position_m: Xy,
    /// The same point in the world's vision frame and units.
    pub position_vision: Xy,
    /// Its covariance, square metres, map frame.
    pub(crate) cov_m2: [[f64; 2]; 2],
    /// The front face's width and the box's height, metres.
    pub(crate) width_m: f64,
    pub(crate) height_m: f64,
    /// The footprint's depth behind the front face, where a face at right
    /// angles to it or opposite it was seen too.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) depth_m: Option<f64>,
    /// The front face's outward normal, degrees counter-clockwise from the
    /// map's +x (towards where it was seen from).
    pub(crate) facing_deg: f64,
    /// A moving track's velocity, metres per second (map frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) velocity_m_s: Option<Xy>,
    /// Sightings fused.
    pub(crate) sightings: u32,
    /// Frames where only a near obstacle (no position) stood over it.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub(crate) near_sightings: u32,
    /// Frames since it was last seen whose view held its front face.
    pub(crate) misses: u32,
    pub(crate) first_stamp_ns: u64,
    pub last_stamp_ns: u64,
    /// The frames (indices) that saw it (left out of a frame's
    /// `map_update`, so a long run's report does not grow with its square).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) frames: Vec<u64>,
}

fn is_zero(v: &u32) -> bool {
    *v == 0
}
