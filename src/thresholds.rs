//! Every constant of the pipeline, named for what it means (`thresholds/*.ron`
//! under `cameras/`, kind `Thresholds`). The Yamabico profile holds the
//! thesis's values; where the thesis's code is lost (its edge-extraction
//! source is missing from the appendix) the value is ours and says so.

use serde::{Deserialize, Serialize};

use crate::camera::Camera;
use crate::config::Issue;

/// A thresholds file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Thresholds", deny_unknown_fields)]
pub struct Thresholds {
    /// The profile's name (`yamabico`).
    pub name: String,
    /// Edge and line extraction (`edges`).
    pub edges: EdgeThresholds,
    /// Model line post-processing (`model_lines`).
    pub model_lines: ModelLineThresholds,
    pub(crate) matching: MatchThresholds,
    /// Obstacle isolation, range and size (`obstacles`).
    pub obstacles: ObstacleThresholds,
    pub(crate) avoidance: AvoidanceThresholds,
    pub(crate) refinement: RefinementThresholds,
    pub(crate) trust: TrustThresholds,
    /// Camera calibration from the model's lines; may be left out (the
    /// shipped values).
    #[serde(default = "calibration_defaults::all")]
    pub(crate) calibration: CalibrationThresholds,
    /// Tracks across a run (`src/map/`); a file without it takes the
    /// shipped values (a file with it gives every field).
    #[serde(default)]
    pub(crate) map: MapThresholds,
}

/// Tracks across a run's frames (`src/map/`): each sighting's uncertainty
/// from the physics of its measurement, the association gate, and when a
/// track counts as confirmed, gone or moving. All ours (the thesis judged
/// each frame alone); the shipped file says where each value comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MapThresholds {
    /// Standard deviation of an obstacle's base row, degrees of view:
    /// carried through the range formula into each sighting's range
    /// uncertainty.
    pub(crate) base_row_sigma_deg: f64,
    /// Standard deviation of an obstacle's side columns, degrees of view
    /// (lateral).
    pub(crate) column_sigma_deg: f64,
    /// `base_row_sigma_deg` for this camera, pixels ([`Thresholds::for_camera`]).
    #[serde(skip)]
    pub(crate) base_row_sigma_px: f64,
    /// `column_sigma_deg` for this camera, pixels.
    #[serde(skip)]
    pub(crate) column_sigma_px: f64,
    /// The logged pose's standard deviation (position per axis, metres;
    /// heading, degrees) before refinement: what a component the image
    /// lines do not constrain keeps.
    pub(crate) pose_sigma_m: f64,
    pub(crate) pose_sigma_deg: f64,
    /// An error common to every sighting of a box (the world model's and
    /// the camera's calibration), metres per axis: fusion does not shrink it.
    pub(crate) systematic_sigma_m: f64,
    /// A sighting joins a track when its squared Mahalanobis distance to
    /// the track (their covariances added) is at most this (chi-square, 2
    /// degrees of freedom).
    pub(crate) gate: f64,
    /// A face seen opposite a track's front face, or at right angles to
    /// it, may be the same box's back or side face (which gives its depth)
    /// when it lies at most this far behind the front face, metres.
    pub(crate) depth_max_m: f64,
    /// N: a track seen fewer times than this is `tentative`.
    pub(crate) confirm_sightings: u32,
    /// M: a track whose front face was wholly in view and in trusted range
    /// in this many frames since it was last seen is `gone`.
    pub(crate) gone_misses: u32,
    /// A sighting that fits no track may continue a recent one that moved
    /// (a person walking): at most this fast, metres per second ...
    pub(crate) max_speed_m_s: f64,
    /// ... seen at most this long before, seconds ...
    pub(crate) link_max_s: f64,
    /// ... and at least this far from where that track was last seen, metres.
    pub(crate) move_min_m: f64,
}

impl Default for MapThresholds {
    /// The shipped values.
    fn default() -> MapThresholds {
        defaults::map()
    }
}

/// When a frame cannot be trusted to say "clear" (or anything else).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TrustThresholds {
    /// Fewer vertical and horizontal image lines than this: the image has
    /// too little structure (black, white, blurred or drowned in noise).
    pub(crate) lines_min: u32,
    /// A smaller share of them explained by the model at the (refined) pose:
    /// the pose or the world is wrong, or the frame is not this camera's view.
    pub(crate) explained_min: f64,
    /// A frame whose measured noise ([`crate::vision::noise_sigma`]) is
    /// above this, grey levels, is not trusted: its edges are the noise's.
    #[serde(default = "defaults::noise_sigma_max")]
    pub(crate) noise_sigma_max: f64,
}

/// Edge regions and line fitting (thesis IV.B, criteria C1-C5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeThresholds {
    /// C1: minimum Sobel gradient magnitude of an edge pixel, in grey levels
    /// (0..255 image, unnormalised 3x3 Sobel; a clean step of s levels gives 4 s).
    pub gradient_magnitude_min: f64,
    /// Hysteresis (as in Canny): edge pixels above this weaker magnitude join
    /// a region when it also holds a pixel above C1, so a soft edge (a box's
    /// base on a glossy floor) stays whole where it dips under C1. At or above
    /// C1: no hysteresis.
    pub(crate) gradient_magnitude_low: f64,
    /// C2: largest gradient-direction difference between neighbouring pixels of one region, degrees.
    pub(crate) direction_difference_max_deg: f64,
    /// C3: largest thickness rho = minor / major axis of the region's equivalent ellipse.
    pub(crate) thickness_max: f64,
    /// C4: fewest pixels in a region that becomes a line, per pixel of C5's
    /// length (a Sobel edge is about two pixels thick).
    pub(crate) pixels_per_length_min: f64,
    /// C5: shortest line, degrees of view (see [`Thresholds::for_camera`]).
    pub(crate) length_min_deg: f64,
    /// C4 for this camera: `pixels_per_length_min` x `length_min_px`, rounded.
    #[serde(skip)]
    pub(crate) pixels_min: u32,
    /// C5 for this camera, pixels.
    #[serde(skip)]
    pub(crate) length_min_px: f64,
    /// C2 for regions (ours): a pixel joins a region, and two regions the
    /// pixel touches merge, only while the region's mean gradient direction
    /// lies within this many times C2 of the pixel's (of the other region's
    /// mean). The pairwise C2 test alone lets direction drift, so a box's side
    /// and top chain into one L-shaped region round a blurred corner; a mean
    /// test at 1 x C2 breaks aliased slanted edges, whose direction wobbles by
    /// more than C2 (see `src/vision/mod.rs`).
    #[serde(default = "defaults::region_direction_factor")]
    pub(crate) region_direction_factor: f64,
    /// Edge thresholds follow the frame's measured noise
    /// ([`crate::vision::noise_sigma`]): C1 is at least this many standard
    /// deviations of one Sobel component of that noise (`sqrt(12) sigma`) ...
    #[serde(default = "defaults::noise_multiple_min")]
    pub(crate) noise_multiple_min: f64,
    /// ... and the hysteresis floor at least this many.
    #[serde(default = "defaults::noise_multiple_low")]
    pub(crate) noise_multiple_low: f64,
    /// A-contrario validation of each fitted line (ours, after LSD): a line
    /// is kept when log10 of its number of false alarms (the expected count
    /// of rectangles as well aligned in a structureless image of this size;
    /// see `src/vision/validate.rs`) is at most this. LSD's is 0.
    #[serde(default = "defaults::nfa_log10_max")]
    pub(crate) nfa_log10_max: f64,
    /// Refits of each region's line to its pixels within
    /// `inlier_distance_px` of the last fit (ours): a region grown round a
    /// bend or a corner then fits its main straight part, not the chord
    /// across the bend. 0: the single moment fit.
    #[serde(default = "defaults::refit_iterations")]
    pub(crate) refit_iterations: u32,
    /// See `refit_iterations`, pixels (the sensor's scale).
    #[serde(default = "defaults::inlier_distance_px")]
    pub(crate) inlier_distance_px: f64,
    /// Regrow wide regions by gradient-orientation coherence (ours, after
    /// LSD; `src/vision/edges/coherent.rs`): a region wider than
    /// `coherent_split_half_width_px` whose largest coherent part holds
    /// less than three quarters of its pixels becomes its straight parts.
    #[serde(default = "defaults::coherent_split")]
    pub coherent_split: bool,
    /// See `coherent_split`: half the width of the region's equivalent
    /// rectangle above which it is regrown, pixels.
    #[serde(default = "defaults::coherent_split_half_width_px")]
    pub(crate) coherent_split_half_width_px: f64,
}

/// Post-processing of projected model lines (thesis V.A.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelLineThresholds {
    /// Model lines shorter than this are dropped, pixels.
    pub length_min_px: f64,
    /// Horizontal segments whose rows differ by less than this merge, pixels.
    pub(crate) merge_row_limit_px: f64,
    /// ... when the next segment starts no more than this far past the end of the first
    /// (the thesis's `xlimit`, negative: a gap of up to 2 px), pixels.
    pub(crate) merge_gap_limit_px: f64,
    /// The horizon search looks at model lines within this angle either
    /// side of the principal point's column, degrees of view (the thesis:
    /// x in (200, 400), 100 px of 1205).
    pub(crate) horizon_window_half_width_deg: f64,
    /// The horizon when no model line crosses the centre window: the row of
    /// the floor at this range, metres (the thesis's `flooredge = 250.0`,
    /// counted from the bottom: 33 m from its camera).
    pub(crate) horizon_default_range_m: f64,
    /// `horizon_window_half_width_deg` for this camera, pixels.
    #[serde(skip)]
    pub(crate) horizon_window_half_width_px: f64,
    /// `horizon_default_range_m`'s row for this camera (top origin; the
    /// camera's horizon when it sees no floor that far).
    #[serde(skip)]
    pub horizon_default_row_px: f64,
}

/// Elimination of image lines the model explains (thesis V.A.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MatchThresholds {
    /// pixdiff: largest distance between an image line and the model line it
    /// matches, degrees of view.
    pub(crate) match_distance_deg: f64,
    /// `match_distance_deg` for this camera, pixels.
    #[serde(skip)]
    pub(crate) match_distance_px: f64,
    /// An image line within this angle of the plumb line through it (the
    /// image column for a level camera; see `vision::orient_to_plumb`) is
    /// vertical, degrees.
    pub(crate) vertical_tolerance_deg: f64,
    /// An image line within this angle of horizontal is horizontal, degrees.
    pub(crate) horizontal_tolerance_deg: f64,
    /// A diagonal image line matches a model diagonal within this angle, degrees.
    pub(crate) diagonal_tolerance_deg: f64,
    /// Image lines this close to the left or right image border are
    /// dropped, degrees of view.
    pub(crate) side_margin_deg: f64,
    /// `side_margin_deg` for this camera, pixels.
    #[serde(skip)]
    pub(crate) side_margin_px: f64,
    /// Image lines this close to the bottom border are dropped, pixels.
    pub(crate) bottom_margin_px: f64,
}

/// Obstacle isolation and measurement (thesis V.A.3, V.B).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleThresholds {
    /// The robot's height, metres: lines wholly above what this height can
    /// reach in the image are kept but marked "not an obstacle". The thesis
    /// used image row 250 (from the bottom), about where the camera's own
    /// height (the top of the robot) projects.
    pub robot_height_m: f64,
    /// A bottom or top line must reach within this angle of both sides, degrees of view.
    pub(crate) side_tolerance_deg: f64,
    /// The top line must lie at least this far above the bottom line, degrees of view.
    pub(crate) top_gap_min_deg: f64,
    /// The right side must lie at least this far right of the left side, degrees of view.
    pub(crate) side_separation_min_deg: f64,
    /// `side_tolerance_deg` for this camera, pixels.
    #[serde(skip)]
    pub(crate) side_tolerance_px: f64,
    /// `top_gap_min_deg` for this camera, pixels.
    #[serde(skip)]
    pub(crate) top_gap_min_px: f64,
    /// `side_separation_min_deg` for this camera, pixels.
    #[serde(skip)]
    pub(crate) side_separation_min_px: f64,
    /// Obstacles farther than this are reported but flagged untrusted, metres.
    pub max_trusted_range_m: f64,
    /// Collinear vertical pieces join into one side when their columns differ
    /// by at most this, pixels ...
    pub(crate) side_join_column_px: f64,
    /// ... and the gap between them is at most this share of the joined length.
    pub(crate) side_join_gap_max: f64,
    /// Two sides pair only if they share at least this share of the shorter one's rows.
    pub(crate) side_overlap_min: f64,
    /// Each side must come down to within this share of the box's height of its base.
    pub(crate) side_reach: f64,
    /// The colour profile between two sides leaves out this many columns next to each, pixels.
    pub(crate) profile_inset_px: f64,
    /// Rows averaged on each side of a candidate step in the profile.
    pub(crate) profile_window_px: f64,
    /// The weakest colour step (RGB distance of the row means) taken as a base or top, grey levels.
    pub(crate) base_step_min: f64,
    /// A base must lie at least this far below the model's visible floor
    /// boundary (and a side reach at least this close to it), pixels.
    pub(crate) floor_margin_px: f64,
    /// Boxes sharing a side whose bases there differ by at most this are one object's faces, pixels.
    pub(crate) face_merge_px: f64,
    /// Two boxes built on the same side line (a turned box's front and side
    /// faces, whose corner it is) are one object when their bases differ by
    /// at most this share of the taller one's height: the side face's base
    /// slants away, so `face_merge_px` is too tight for it.
    #[serde(default = "defaults::corner_base_share")]
    pub(crate) corner_base_share: f64,
    /// A box standing on another (its base within `face_merge_px`, or the
    /// profile window, of the other's top) is one object with it when they
    /// share at least this share of the narrower one's columns.
    #[serde(default = "defaults::stack_overlap_min")]
    pub(crate) stack_overlap_min: f64,
    /// ... and the upper one adds its height only when it is at least this
    /// many times `top_gap_min_px` tall; a thinner one is the lower box's own
    /// top face seen from above (the band between its back and front top edges).
    #[serde(default = "defaults::stacked_height_min_gaps")]
    pub(crate) stacked_height_min_gaps: f64,
    /// Seen from above, a box shows its top face as a band under its top
    /// edge: the front top edge (the top of the front face, whose height is
    /// measured) is looked for within a share of the box's height below the
    /// top found (`top_face_band`), and a base only below that band. The share
    /// is the top face's for the flattest box looked for, this many times as
    /// deep as it is tall ...
    #[serde(default = "defaults::top_face_depth_ratio_max")]
    pub(crate) top_face_depth_ratio_max: f64,
    /// ... and as low as the smallest obstacle, metres, at the nearest floor
    /// the camera sees (its bottom row): from this camera's height and tilt.
    #[serde(default = "defaults::smallest_obstacle_height_m")]
    pub smallest_obstacle_height_m: f64,
    /// An obstacle measured lower than this share of
    /// `smallest_obstacle_height_m` is not one that matters: it is listed in
    /// `not_avoided` as `below_smallest` and not avoided (but an in-path one
    /// keeps the frame from saying the way is clear). The margin is the
    /// height's measurement error, a top or a foot found a few rows off.
    #[serde(default = "defaults::low_obstacle_share")]
    pub(crate) low_obstacle_share: f64,
    /// The top face band's share for this camera (see above).
    #[serde(skip)]
    pub(crate) top_face_band: f64,
    /// The rows of a face used to find a side's column in the frame leave out
    /// this share of the face's height at its top and at its base (clear of
    /// their blur; at least `profile_window_px`).
    #[serde(default = "defaults::face_rows_margin")]
    pub(crate) face_rows_margin: f64,
    /// A base's slant (a face turned against the view) is measured under the
    /// two end parts of the face, split across into this many equal parts.
    #[serde(default = "defaults::base_slant_parts")]
    pub(crate) base_slant_parts: u32,
    /// A side without a partner line has its partner searched in the frame:
    /// first the box's top and base, in a strip just inside the side (past
    /// `profile_inset_px`) this many times `profile_window_px` wide, at least
    /// `side_separation_min_px`.
    #[serde(default = "defaults::side_strip_windows")]
    pub(crate) side_strip_windows: f64,
    /// A spanning horizontal image line within this many rows of a base or
    /// top found in the colour profile gives its row instead (a line fitted
    /// along the edge is more precise than the profile), pixels.
    #[serde(default = "defaults::line_snap_px")]
    pub(crate) line_snap_px: f64,
    /// Base hypotheses (`src/detect/base.rs`): a side is an edge along the
    /// face when its sharpest gradient there (the median over the face's
    /// rows of the largest central difference within 2 px of its column) is
    /// at least this, grey levels.
    #[serde(default = "defaults::side_edge_min")]
    pub(crate) side_edge_min: f64,
    /// ... and at least this many standard deviations of the frame's
    /// measured noise.
    #[serde(default = "defaults::side_edge_noise_multiple")]
    pub(crate) side_edge_noise_multiple: f64,
    /// ... and a row is a foot only if, just below it, that gradient under at
    /// least one such side falls to at most `(1 + R) / 2` of its level along
    /// the face, `R` the floor's Fresnel reflectance at the angle the camera
    /// sees that floor point (the sides end at the foot; below it lie only
    /// their mirror image, at most `R` as strong, and the contact shadow's
    /// soft edge), and never more than this share.
    #[serde(default = "defaults::side_end_max")]
    pub(crate) side_end_max: f64,
    /// A candidate foot within this of the model's floor boundary (or above
    /// it) under the face is the wall's foot, degrees of view.
    #[serde(default = "defaults::wall_foot_band_deg")]
    pub(crate) wall_foot_band_deg: f64,
    /// `wall_foot_band_deg` for this camera, pixels.
    #[serde(skip)]
    pub(crate) wall_foot_band_px: f64,
    /// The floor's refractive index, for `R` (1.5: glazed tile, polished stone, vinyl).
    #[serde(default = "defaults::floor_refractive_index")]
    pub(crate) floor_refractive_index: f64,
    /// The rows "just below": this share of the height above the row, at
    /// least `profile_window_px` and at most `side_end_rows_max_px`.
    #[serde(default = "defaults::side_end_rows_share")]
    pub(crate) side_end_rows_share: f64,
    #[serde(default = "defaults::side_end_rows_max_px")]
    pub(crate) side_end_rows_max_px: f64,
    /// A foot runs from side to side: its step shows in the strips just inside
    /// each side, this share of the face's width (at least
    /// `profile_window_px`) ...
    #[serde(default = "defaults::edge_strip_share")]
    pub(crate) edge_strip_share: f64,
    /// ... each at least this share of the step's strength across the face.
    #[serde(default = "defaults::edge_strip_step_share")]
    pub(crate) edge_strip_step_share: f64,
    /// A near obstacle's side may be a line this close to vertical that
    /// reaches the image's bottom border, degrees (the line finder fits one
    /// line over a top face's receding edge and the vertical edge below it).
    #[serde(default = "defaults::near_side_max_deg")]
    pub(crate) near_side_max_deg: f64,
    /// An obstacle whose foot is out of view lies between this range (the
    /// nearest anything can be ahead of the camera: the robot's front) and
    /// the bottom row's: its lateral extent is what its columns span over
    /// those ranges, metres.
    #[serde(default = "defaults::near_range_min_m")]
    pub(crate) near_range_min_m: f64,
    /// ... and both its sides are sharp edges: the median of their sharpest
    /// gradient over their contrast (a step blurred by a Gaussian of `s` px
    /// gives `erf(1 / (s sqrt 2))`) at least this share of the frame's own
    /// physical edges' (the vertical lines the model explains) ...
    #[serde(default = "defaults::near_side_sharpness_share")]
    pub(crate) near_side_sharpness_share: f64,
    /// ... and at least this; and each is a step, not shading: the contrast
    /// across the columns 3 to 6 px either side at least this share of that
    /// across the columns 9 to 14 px either side (an edge with flat shading
    /// on each hand gives about 1, a linear ramp of light 0.39 whatever thin
    /// seam runs along it).
    #[serde(default = "defaults::near_side_sharpness_min")]
    pub(crate) near_side_sharpness_min: f64,
    #[serde(default = "defaults::near_side_step_share_min")]
    pub(crate) near_side_step_share_min: f64,
    /// A foot ends at the sides: a step that shows beyond both of them (in
    /// strips as wide, just outside) at least this share as strong is the
    /// edge of something wider, a nearer object's top or a line on the floor.
    #[serde(default = "defaults::outside_step_share")]
    pub(crate) outside_step_share: f64,
    /// The floor cue ([`crate::detect::floor_cue`]): a pixel whose
    /// chromaticity (`ln R/G`, `ln B/G`) lies more than this many of the
    /// floor's own spreads from the floor's is not floor.
    #[serde(default = "defaults::floor_chroma_multiple_min")]
    pub(crate) floor_chroma_multiple_min: f64,
    /// ... the least spread assumed (a rendered or very clean floor has
    /// almost none), in units of `ln`.
    #[serde(default = "defaults::floor_chroma_spread_min")]
    pub(crate) floor_chroma_spread_min: f64,
    /// ... a pixel with a channel at or above this level is clipped and has
    /// no chromaticity, grey levels.
    #[serde(default = "defaults::floor_saturated_min")]
    pub(crate) floor_saturated_min: f64,
    /// ... regions are grown over cells this many pixels square ...
    #[serde(default = "defaults::floor_cell_px")]
    pub(crate) floor_cell_px: u32,
    /// ... of which more than this share of pixels are not floor.
    #[serde(default = "defaults::floor_cell_share")]
    pub(crate) floor_cell_share: f64,
}

/// Avoidance (thesis VI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AvoidanceThresholds {
    /// L: the least lateral clearance between the robot's path and an obstacle, metres.
    pub(crate) clearance_m: f64,
    /// Case 3 ("the path bisects the obstacle"): the obstacle's centre lies
    /// within this share of its width of the path (the thesis gives no
    /// number). Only the case reported depends on it: every case gets the
    /// smallest shift that clears everything.
    #[serde(default = "defaults::bisect_share")]
    pub(crate) bisect_share: f64,
}

/// Pose refinement against the model lines (ours; the thesis took the
/// odometry pose as given). See [`crate::detect::refine`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RefinementThresholds {
    /// Most Gauss-Newton iterations; each re-associates image lines with
    /// model lines first. Each costs microseconds, not a model view.
    pub(crate) iterations: u32,
    /// Association gate at the first iteration: an image line pairs with a
    /// model line only if both its endpoints lie this close to the model
    /// line's (re-projected, infinite) line, degrees of view (a pose error
    /// moves the model in the view by an angle).
    pub(crate) gate_start_deg: f64,
    /// The gate at the last iteration, degrees of view; it shrinks linearly
    /// in between, so early iterations can reach a far-off pose and late ones
    /// listen only to lines that really fit.
    pub(crate) gate_end_deg: f64,
    /// `gate_start_deg` for this camera, pixels.
    #[serde(skip)]
    pub(crate) gate_start_px: f64,
    /// `gate_end_deg` for this camera, pixels.
    #[serde(skip)]
    pub(crate) gate_end_px: f64,
    /// Cauchy kernel scale, pixels: an endpoint residual `r` counts with
    /// weight `1 / (1 + (r / scale)^2)`, so a line this far off counts half.
    /// Also the pixel noise assumed when judging which pose components the
    /// lines constrain.
    pub(crate) robust_scale_px: f64,
    /// Largest forward or lateral correction, metres.
    pub(crate) max_position_m: f64,
    /// Largest heading correction, degrees.
    pub(crate) max_heading_deg: f64,
    /// A forward or lateral component whose standard deviation (with
    /// `robust_scale_px` noise per endpoint) exceeds this is held at the
    /// given value: the lines do not constrain it, metres.
    pub(crate) sigma_max_position_m: f64,
    /// The same for the heading, degrees.
    pub(crate) sigma_max_heading_deg: f64,
    /// The coarse start: vertical lines vote for (heading, lateral) within
    /// this many degrees of the given heading ...
    pub(crate) vote_heading_range_deg: f64,
    /// ... and this many metres of the given position (both no further
    /// than the bounds; Gauss-Newton may go on to the bounds) ...
    pub(crate) vote_lateral_range_m: f64,
    /// ... in cells this many degrees wide ...
    pub(crate) vote_heading_step_deg: f64,
    /// ... and this many metres.
    pub(crate) vote_lateral_step_m: f64,
    /// A pair's vote in a cell falls from 1 (lines coincide at the cell's
    /// pose) to 0 at this distance apart, pixels.
    pub(crate) vote_reach_px: f64,
    /// Gauss-Newton runs from this many of the highest vote peaks; the result
    /// that explains the image lines best (agreement) wins.
    pub(crate) starts: u32,
    /// Fewest associated image lines to correct the pose at all.
    pub(crate) lines_min: u32,
    /// Stop when a step moves the pose less than this, metres ...
    pub(crate) converged_position_m: f64,
    /// ... and less than this in heading, degrees.
    pub(crate) converged_heading_deg: f64,
    /// Width of the agreement kernel that decides whether the refined pose is
    /// kept (it must explain the image lines no worse than the given one), pixels.
    pub(crate) agreement_sigma_px: f64,
    /// The refined pose is doubted (`detect` warns "is the pose right?") when
    /// there are at least this many vertical and horizontal image lines ...
    #[serde(default = "defaults::doubt_lines_min")]
    pub(crate) doubt_lines_min: u32,
    /// ... and the model explains a smaller share of them than this at the
    /// refined pose (its agreement over their number).
    #[serde(default = "defaults::doubt_explained_min")]
    pub(crate) doubt_explained_min: f64,
    /// A horizontal image line may lie only on a model line within this
    /// angle of horizontal in the image, degrees (agreement and the
    /// refinement's association; lines seen at a steeper slant are
    /// perspective views of edges that run away from the camera).
    #[serde(default = "defaults::flat_max_deg")]
    pub(crate) flat_max_deg: f64,
}

/// The default of each field added after thresholds files were first
/// written: its value in the shipped profile, so that files written before
/// still load with the behaviour they had.
mod defaults {
    use std::sync::OnceLock;

    use super::Thresholds;

    /// The shipped profile, parsed once. It spells out every field (tested),
    /// so parsing it never falls back on these defaults.
    fn shipped() -> &'static Thresholds {
        static SHIPPED: OnceLock<Thresholds> = OnceLock::new();
        SHIPPED.get_or_init(Thresholds::shipped_file)
    }

    pub(crate) fn region_direction_factor() -> f64 {
        shipped().edges.region_direction_factor
    }
    pub(crate) fn corner_base_share() -> f64 {
        shipped().obstacles.corner_base_share
    }
    pub(crate) fn stack_overlap_min() -> f64 {
        shipped().obstacles.stack_overlap_min
    }
    pub(crate) fn stacked_height_min_gaps() -> f64 {
        shipped().obstacles.stacked_height_min_gaps
    }
    pub(crate) fn face_rows_margin() -> f64 {
        shipped().obstacles.face_rows_margin
    }
    pub(crate) fn base_slant_parts() -> u32 {
        shipped().obstacles.base_slant_parts
    }
    pub(crate) fn side_strip_windows() -> f64 {
        shipped().obstacles.side_strip_windows
    }
    pub(crate) fn line_snap_px() -> f64 {
        shipped().obstacles.line_snap_px
    }
    pub(crate) fn noise_multiple_min() -> f64 {
        shipped().edges.noise_multiple_min
    }
    pub(crate) fn noise_multiple_low() -> f64 {
        shipped().edges.noise_multiple_low
    }
    pub(crate) fn nfa_log10_max() -> f64 {
        shipped().edges.nfa_log10_max
    }
    pub(crate) fn refit_iterations() -> u32 {
        shipped().edges.refit_iterations
    }
    pub(crate) fn inlier_distance_px() -> f64 {
        shipped().edges.inlier_distance_px
    }
    pub(crate) fn coherent_split() -> bool {
        shipped().edges.coherent_split
    }
    pub(crate) fn coherent_split_half_width_px() -> f64 {
        shipped().edges.coherent_split_half_width_px
    }
    pub(crate) fn side_edge_noise_multiple() -> f64 {
        shipped().obstacles.side_edge_noise_multiple
    }
    pub(crate) fn noise_sigma_max() -> f64 {
        shipped().trust.noise_sigma_max
    }
    pub(crate) fn side_edge_min() -> f64 {
        shipped().obstacles.side_edge_min
    }
    pub(crate) fn floor_refractive_index() -> f64 {
        shipped().obstacles.floor_refractive_index
    }
    pub(crate) fn side_end_max() -> f64 {
        shipped().obstacles.side_end_max
    }
    pub(crate) fn wall_foot_band_deg() -> f64 {
        shipped().obstacles.wall_foot_band_deg
    }
    pub(crate) fn top_face_depth_ratio_max() -> f64 {
        shipped().obstacles.top_face_depth_ratio_max
    }
    pub(crate) fn smallest_obstacle_height_m() -> f64 {
        shipped().obstacles.smallest_obstacle_height_m
    }
    pub(crate) fn low_obstacle_share() -> f64 {
        shipped().obstacles.low_obstacle_share
    }
    pub(crate) fn side_end_rows_share() -> f64 {
        shipped().obstacles.side_end_rows_share
    }
    pub(crate) fn side_end_rows_max_px() -> f64 {
        shipped().obstacles.side_end_rows_max_px
    }
    pub(crate) fn edge_strip_share() -> f64 {
        shipped().obstacles.edge_strip_share
    }
    pub(crate) fn near_side_max_deg() -> f64 {
        shipped().obstacles.near_side_max_deg
    }
    pub(crate) fn near_side_sharpness_share() -> f64 {
        shipped().obstacles.near_side_sharpness_share
    }
    pub(crate) fn near_side_sharpness_min() -> f64 {
        shipped().obstacles.near_side_sharpness_min
    }
    pub(crate) fn near_side_step_share_min() -> f64 {
        shipped().obstacles.near_side_step_share_min
    }
    pub(crate) fn near_range_min_m() -> f64 {
        shipped().obstacles.near_range_min_m
    }
    pub(crate) fn outside_step_share() -> f64 {
        shipped().obstacles.outside_step_share
    }
    pub(crate) fn floor_chroma_multiple_min() -> f64 {
        shipped().obstacles.floor_chroma_multiple_min
    }
    pub(crate) fn floor_chroma_spread_min() -> f64 {
        shipped().obstacles.floor_chroma_spread_min
    }
    pub(crate) fn floor_saturated_min() -> f64 {
        shipped().obstacles.floor_saturated_min
    }
    pub(crate) fn floor_cell_px() -> u32 {
        shipped().obstacles.floor_cell_px
    }
    pub(crate) fn floor_cell_share() -> f64 {
        shipped().obstacles.floor_cell_share
    }
    pub(crate) fn edge_strip_step_share() -> f64 {
        shipped().obstacles.edge_strip_step_share
    }
    pub(crate) fn bisect_share() -> f64 {
        shipped().avoidance.bisect_share
    }
    pub(crate) fn doubt_lines_min() -> u32 {
        shipped().refinement.doubt_lines_min
    }
    pub(crate) fn doubt_explained_min() -> f64 {
        shipped().refinement.doubt_explained_min
    }
    pub(crate) fn flat_max_deg() -> f64 {
        shipped().refinement.flat_max_deg
    }
    pub(crate) fn map() -> super::MapThresholds {
        shipped().map.clone()
    }
}

/// What a camera's geometry lets a thresholds file serve
/// ([`Thresholds::camera_fit`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFit {
    /// The focal length the angles of view are turned into pixels with.
    pub focal_px: f64,
    /// The nearest floor in view (the bottom row's range), metres; `None`
    /// when the camera sees no floor.
    pub floor_from_m: Option<f64>,
    /// The farthest floor in view (the top row's range), metres; `None`
    /// when the floor runs on to the horizon in view.
    pub floor_to_m: Option<f64>,
    /// The farthest range at which the smallest obstacle
    /// (`smallest_obstacle_height_m`) is still as tall in the image as the
    /// shortest line (C5), metres.
    pub smallest_seen_to_m: f64,
    /// Where the trusted range falls outside what the camera and the
    /// thresholds can serve: warnings on the thresholds file.
    pub issues: Vec<Issue>,
}

impl CameraFit {
    /// The camera sees no floor nearer than the trusted range: no frame
    /// can say anything of the path (every decision is `unknown`).
    pub(crate) fn serves_nothing(&self, t: &Thresholds) -> bool {
        self.floor_from_m
            .is_none_or(|r| r > t.obstacles.max_trusted_range_m)
    }
}

impl Thresholds {
    /// What `camera` lets these thresholds serve, and warnings where its
    /// geometry puts the trusted range (`obstacles.max_trusted_range_m`)
    /// outside it: the floor seen only beyond it (every frame `unknown`), or
    /// only up to a range short of it, or the smallest obstacle shorter
    /// there than the shortest line the line finder keeps.
    pub fn camera_fit(&self, camera: &Camera) -> CameraFit {
        let t = self.for_camera(camera);
        let o = &t.obstacles;
        let trusted = o.max_trusted_range_m;
        let floor_from_m = camera.range_from_row(camera.height as f64);
        let floor_to_m = camera.range_from_row(0.0);
        let f = 0.5 * (camera.fx + camera.fy);
        let smallest_seen_to_m = f * o.smallest_obstacle_height_m / t.edges.length_min_px.max(1e-9);
        let mut issues = Vec::new();
        let at = "obstacles.max_trusted_range_m";
        match floor_from_m {
            None => issues.push(
                Issue::warning("thresholds::camera_sees_no_floor", format!(
                    "camera `{}` sees no floor (tilted {:.1} deg down from {:.2} m): every frame is `unknown`",
                    camera.name, camera.tilt_down.to_degrees(), camera.height_m
                ))
                .at(at, "no floor in view")
                .help("check the camera's mounting (tilt_down_deg, height)"),
            ),
            Some(r) if r > trusted => issues.push(
                Issue::warning("thresholds::floor_beyond_trusted_range", format!(
                    "camera `{}` sees the floor only from {r:.2} m, beyond the trusted range of {trusted} m: \
                     every frame is `unknown`", camera.name
                ))
                .at(at, "nearer than any floor in view")
                .help("raise max_trusted_range_m, or tilt the camera further down"),
            ),
            _ => {}
        }
        if let Some(far) = floor_to_m.filter(|&far| far < trusted) {
            issues.push(
                Issue::warning("thresholds::floor_ends_before_trusted_range", format!(
                    "camera `{}` sees the floor only up to {far:.2} m (its top row), short of the trusted \
                     range of {trusted} m: obstacles beyond {far:.2} m are never seen", camera.name
                ))
                .at(at, "farther than the floor in view")
                .help(format!("set max_trusted_range_m to {:.1} or less for this camera", far)),
            );
        }
        if smallest_seen_to_m < trusted {
            issues.push(
                Issue::warning("thresholds::smallest_obstacle_unseen", format!(
                    "the smallest obstacle ({} m tall) is shorter in camera `{}`'s image than the shortest \
                     line kept ({:.1} px) beyond {smallest_seen_to_m:.2} m, inside the trusted range of {trusted} m",
                    o.smallest_obstacle_height_m, camera.name, t.edges.length_min_px
                ))
                .at(at, "beyond what the line finder sees")
                .help("lower edges.length_min_deg, or max_trusted_range_m"),
            );
        }
        CameraFit {
            focal_px: f,
            floor_from_m,
            floor_to_m,
            smallest_seen_to_m,
            issues,
        }
    }

    /// The values a camera turned from angles of view (and its geometry)
    /// into pixels, as `(field, value, unit)`, for `validate --camera`.
    /// `self` is resolved ([`Thresholds::for_camera`]).
    pub fn camera_values(&self) -> Vec<(&'static str, f64, &'static str)> {
        let (e, m, mt, o, r) = (
            &self.edges,
            &self.model_lines,
            &self.matching,
            &self.obstacles,
            &self.refinement,
        );
        vec![
            ("edges.length_min", e.length_min_px, "px"),
            ("edges.pixels_min", e.pixels_min as f64, "pixels"),
            (
                "model_lines.horizon_window_half_width",
                m.horizon_window_half_width_px,
                "px",
            ),
            (
                "model_lines.horizon_default_row",
                m.horizon_default_row_px,
                "row",
            ),
            ("matching.match_distance", mt.match_distance_px, "px"),
            ("matching.side_margin", mt.side_margin_px, "px"),
            ("obstacles.side_tolerance", o.side_tolerance_px, "px"),
            ("obstacles.top_gap_min", o.top_gap_min_px, "px"),
            (
                "obstacles.side_separation_min",
                o.side_separation_min_px,
                "px",
            ),
            ("obstacles.wall_foot_band", o.wall_foot_band_px, "px"),
            ("obstacles.top_face_band", o.top_face_band, "of the height"),
            ("refinement.gate_start", r.gate_start_px, "px"),
            ("refinement.gate_end", r.gate_end_px, "px"),
        ]
    }
}

/// The share of a box's image height its top face takes, seen by `camera`:
/// a box `height_m` tall and `depth_ratio` times as deep, its front face at
/// the nearest floor the camera sees (its bottom row, where the share is
/// largest), the top face from the front top edge back. 0 for a box as tall
/// as the camera or taller (no top face in view), or a camera that sees no
/// floor. Exact through the camera's projection of points on its forward
/// axis (`row = cy + fy tan(atan((h - z) / r) - tilt)` without roll).
pub(crate) fn top_face_share(camera: &Camera, height_m: f64, depth_ratio: f64) -> f64 {
    let Some(r) = camera.range_from_row(camera.height as f64) else {
        return 0.0;
    };
    let h = camera.height_m;
    if !(height_m > 0.0 && height_m < h) {
        return 0.0;
    }
    let row = |range: f64, z: f64| {
        camera.cy + camera.fy * (((h - z) / range).atan() - camera.tilt_down).tan()
    };
    let (base, front, back) = (
        row(r, 0.0),
        row(r, height_m),
        row(r + depth_ratio * height_m, height_m),
    );
    let face = base - front;
    if face.is_nan() || face <= 0.0 {
        return 0.0;
    }
    ((front - back) / face).clamp(0.0, 1.0)
}

/// A value's meaningful range: `lo < v <= hi` (or `lo <= v` when `lo_inclusive`).
#[derive(Clone, Copy)]
struct Bound {
    lo: f64,
    lo_inclusive: bool,
    hi: f64,
    what: &'static str,
}

const fn above(lo: f64, hi: f64, what: &'static str) -> Bound {
    Bound {
        lo,
        lo_inclusive: false,
        hi,
        what,
    }
}

const fn from(lo: f64, hi: f64, what: &'static str) -> Bound {
    Bound {
        lo,
        lo_inclusive: true,
        hi,
        what,
    }
}

/// A threshold's path in the file, its value, and its meaningful range.
type Check = (&'static str, f64, Bound);

const DEG: Bound = above(0.0, 45.0, "degrees (0..45]");
const PX: Bound = from(0.0, 1.0e5, "pixels (>= 0)");
const SHARE: Bound = from(0.0, 1.0, "a share [0..1]");
// Angles in the view, turned into this camera's pixels: under a
// right angle either side of the principal point.
const VIEW: Bound = above(0.0, 89.0, "degrees of view (0..89]");
const VIEW0: Bound = from(0.0, 89.0, "degrees of view [0..89]");

impl Thresholds {
    /// Check every value lies in its meaningful range.
    pub(crate) fn validate(&self) -> Vec<Issue> {
        let checks = [
            self.lines_and_matching_checks(),
            self.obstacle_outlines_checks(),
            self.obstacle_evidence_and_trust_checks(),
            self.floor_cue_checks(),
            self.refinement_checks(),
            self.map_checks(),
        ]
        .concat();
        let mut issues: Vec<Issue> = checks
            .iter()
            .filter_map(|(path, v, b)| out_of_range(path, *v, b))
            .collect();
        issues.extend(self.calibration.validate());
        issues
    }

    /// The line finder's, the model lines' and the matching's.
    fn lines_and_matching_checks(&self) -> Vec<Check> {
        let e = &self.edges;
        let m = &self.model_lines;
        let t = &self.matching;
        vec![
            // Largest possible 3x3 Sobel magnitude on a 0..255 image: 4 * 255 * sqrt(2).
            (
                "edges.gradient_magnitude_min",
                e.gradient_magnitude_min,
                above(0.0, 1442.5, "grey levels (0..1442]"),
            ),
            (
                "edges.gradient_magnitude_low",
                e.gradient_magnitude_low,
                above(0.0, 1442.5, "grey levels (0..1442]"),
            ),
            (
                "edges.direction_difference_max_deg",
                e.direction_difference_max_deg,
                above(0.0, 180.0, "degrees (0..180]"),
            ),
            (
                "edges.thickness_max",
                e.thickness_max,
                above(0.0, 1.0, "a ratio (0..1]"),
            ),
            (
                "edges.pixels_per_length_min",
                e.pixels_per_length_min,
                from(0.0, 100.0, "pixels per pixel of length [0..100]"),
            ),
            ("edges.length_min_deg", e.length_min_deg, VIEW),
            // Past 180 deg / C2 the mean test never rejects: the same as no test.
            (
                "edges.region_direction_factor",
                e.region_direction_factor,
                above(0.0, 10.0, "a multiple of C2 (0..10]"),
            ),
            ("model_lines.length_min_px", m.length_min_px, PX),
            (
                "model_lines.merge_row_limit_px",
                m.merge_row_limit_px,
                from(0.0, 100.0, "pixels [0..100]"),
            ),
            (
                "model_lines.merge_gap_limit_px",
                m.merge_gap_limit_px,
                from(-100.0, 100.0, "pixels [-100..100]"),
            ),
            (
                "model_lines.horizon_window_half_width_deg",
                m.horizon_window_half_width_deg,
                VIEW,
            ),
            (
                "model_lines.horizon_default_range_m",
                m.horizon_default_range_m,
                above(0.0, 1.0e4, "metres (> 0)"),
            ),
            ("matching.match_distance_deg", t.match_distance_deg, VIEW),
            (
                "matching.vertical_tolerance_deg",
                t.vertical_tolerance_deg,
                DEG,
            ),
            (
                "matching.horizontal_tolerance_deg",
                t.horizontal_tolerance_deg,
                DEG,
            ),
            (
                "matching.diagonal_tolerance_deg",
                t.diagonal_tolerance_deg,
                DEG,
            ),
            ("matching.side_margin_deg", t.side_margin_deg, VIEW0),
            ("matching.bottom_margin_px", t.bottom_margin_px, PX),
        ]
    }

    /// The obstacle search's: sides, faces and feet.
    fn obstacle_outlines_checks(&self) -> Vec<Check> {
        let o = &self.obstacles;
        vec![
            (
                "obstacles.robot_height_m",
                o.robot_height_m,
                above(0.0, 100.0, "metres (0..100]"),
            ),
            ("obstacles.side_tolerance_deg", o.side_tolerance_deg, VIEW0),
            ("obstacles.top_gap_min_deg", o.top_gap_min_deg, VIEW0),
            (
                "obstacles.side_separation_min_deg",
                o.side_separation_min_deg,
                VIEW0,
            ),
            (
                "obstacles.max_trusted_range_m",
                o.max_trusted_range_m,
                above(0.0, 1.0e4, "metres (> 0)"),
            ),
            ("obstacles.side_join_column_px", o.side_join_column_px, PX),
            ("obstacles.side_join_gap_max", o.side_join_gap_max, SHARE),
            ("obstacles.side_overlap_min", o.side_overlap_min, SHARE),
            ("obstacles.side_reach", o.side_reach, SHARE),
            ("obstacles.profile_inset_px", o.profile_inset_px, PX),
            (
                "obstacles.profile_window_px",
                o.profile_window_px,
                from(1.0, 100.0, "rows [1..100]"),
            ),
            (
                "obstacles.base_step_min",
                o.base_step_min,
                above(0.0, 442.0, "grey levels (0..442]"),
            ),
            ("obstacles.floor_margin_px", o.floor_margin_px, PX),
            ("obstacles.face_merge_px", o.face_merge_px, PX),
            ("obstacles.corner_base_share", o.corner_base_share, SHARE),
            ("obstacles.stack_overlap_min", o.stack_overlap_min, SHARE),
            (
                "obstacles.stacked_height_min_gaps",
                o.stacked_height_min_gaps,
                from(0.0, 100.0, "multiples of top_gap_min_px [0..100]"),
            ),
            (
                "obstacles.top_face_depth_ratio_max",
                o.top_face_depth_ratio_max,
                from(0.0, 100.0, "a ratio [0..100]"),
            ),
            (
                "obstacles.smallest_obstacle_height_m",
                o.smallest_obstacle_height_m,
                above(0.0, 100.0, "metres (0..100]"),
            ),
            (
                "obstacles.low_obstacle_share",
                o.low_obstacle_share,
                from(0.0, 1.0, "a share [0..1]"),
            ),
            // Half the height from each end leaves no rows.
            (
                "obstacles.face_rows_margin",
                o.face_rows_margin,
                from(0.0, 0.5, "a share [0..0.5]"),
            ),
            (
                "obstacles.base_slant_parts",
                o.base_slant_parts as f64,
                from(2.0, 100.0, "parts [2..100]"),
            ),
            (
                "obstacles.side_strip_windows",
                o.side_strip_windows,
                from(0.0, 100.0, "multiples of profile_window_px [0..100]"),
            ),
            ("obstacles.line_snap_px", o.line_snap_px, PX),
            (
                "obstacles.side_edge_min",
                o.side_edge_min,
                from(0.0, 255.0, "grey levels [0..255]"),
            ),
            ("obstacles.side_end_max", o.side_end_max, SHARE),
            ("obstacles.wall_foot_band_deg", o.wall_foot_band_deg, VIEW0),
            (
                "obstacles.floor_refractive_index",
                o.floor_refractive_index,
                from(1.0, 4.0, "a refractive index [1..4]"),
            ),
            (
                "obstacles.side_edge_noise_multiple",
                o.side_edge_noise_multiple,
                from(0.0, 100.0, "standard deviations [0..100]"),
            ),
        ]
    }

    /// The line finder's levels, the frame's trust, the obstacle search's evidence and avoidance.
    fn floor_cue_checks(&self) -> Vec<Check> {
        let o = &self.obstacles;
        vec![
            (
                "obstacles.floor_chroma_multiple_min",
                o.floor_chroma_multiple_min,
                from(0.0, 1000.0, "spreads [0..1000]"),
            ),
            (
                "obstacles.floor_chroma_spread_min",
                o.floor_chroma_spread_min,
                from(1.0e-6, 10.0, "units of ln [1e-6..10]"),
            ),
            (
                "obstacles.floor_saturated_min",
                o.floor_saturated_min,
                from(1.0, 256.0, "grey levels [1..256]"),
            ),
            (
                "obstacles.floor_cell_px",
                o.floor_cell_px as f64,
                from(1.0, 64.0, "pixels [1..64]"),
            ),
            ("obstacles.floor_cell_share", o.floor_cell_share, SHARE),
        ]
    }

    fn obstacle_evidence_and_trust_checks(&self) -> Vec<Check> {
        let e = &self.edges;
        let o = &self.obstacles;
        vec![
            (
                "edges.noise_multiple_min",
                e.noise_multiple_min,
                from(0.0, 100.0, "standard deviations [0..100]"),
            ),
            (
                "edges.noise_multiple_low",
                e.noise_multiple_low,
                from(0.0, 100.0, "standard deviations [0..100]"),
            ),
            (
                "edges.refit_iterations",
                e.refit_iterations as f64,
                from(0.0, 10.0, "refits [0..10]"),
            ),
            (
                "edges.inlier_distance_px",
                e.inlier_distance_px,
                above(0.0, 100.0, "pixels (0..100]"),
            ),
            (
                "edges.coherent_split_half_width_px",
                e.coherent_split_half_width_px,
                from(0.0, 100.0, "pixels [0..100]"),
            ),
            (
                "edges.nfa_log10_max",
                e.nfa_log10_max,
                from(
                    -1000.0,
                    1000.0,
                    "log10 of a number of false alarms [-1000..1000]",
                ),
            ),
            (
                "trust.noise_sigma_max",
                self.trust.noise_sigma_max,
                above(0.0, 255.0, "grey levels (0..255]"),
            ),
            (
                "obstacles.side_end_rows_share",
                o.side_end_rows_share,
                SHARE,
            ),
            ("obstacles.side_end_rows_max_px", o.side_end_rows_max_px, PX),
            // Two strips of half the face are the whole face.
            (
                "obstacles.edge_strip_share",
                o.edge_strip_share,
                from(0.0, 0.5, "a share [0..0.5]"),
            ),
            ("obstacles.outside_step_share", o.outside_step_share, SHARE),
            (
                "obstacles.near_side_max_deg",
                o.near_side_max_deg,
                from(0.0, 45.0, "degrees [0..45]"),
            ),
            (
                "obstacles.near_side_sharpness_min",
                o.near_side_sharpness_min,
                SHARE,
            ),
            (
                "obstacles.near_side_step_share_min",
                o.near_side_step_share_min,
                SHARE,
            ),
            (
                "obstacles.near_side_sharpness_share",
                o.near_side_sharpness_share,
                SHARE,
            ),
            (
                "obstacles.near_range_min_m",
                o.near_range_min_m,
                from(0.0, 100.0, "metres [0..100]"),
            ),
            (
                "obstacles.edge_strip_step_share",
                o.edge_strip_step_share,
                SHARE,
            ),
            (
                "trust.lines_min",
                self.trust.lines_min as f64,
                from(0.0, 1.0e6, "lines (>= 0)"),
            ),
            ("trust.explained_min", self.trust.explained_min, SHARE),
            (
                "avoidance.clearance_m",
                self.avoidance.clearance_m,
                from(0.0, 100.0, "metres [0..100]"),
            ),
            // At half the width every obstacle the path runs through is bisected.
            (
                "avoidance.bisect_share",
                self.avoidance.bisect_share,
                from(0.0, 0.5, "a share [0..0.5]"),
            ),
        ]
    }

    /// The pose refinement's.
    fn refinement_checks(&self) -> Vec<Check> {
        let r = &self.refinement;
        vec![
            (
                "refinement.iterations",
                r.iterations as f64,
                from(0.0, 100.0, "iterations [0..100]"),
            ),
            ("refinement.gate_start_deg", r.gate_start_deg, VIEW),
            (
                "refinement.gate_end_deg",
                r.gate_end_deg,
                above(
                    0.0,
                    r.gate_start_deg.max(0.0),
                    "degrees of view (0..gate_start_deg]",
                ),
            ),
            (
                "refinement.robust_scale_px",
                r.robust_scale_px,
                above(0.0, 100.0, "pixels (0..100]"),
            ),
            (
                "refinement.max_position_m",
                r.max_position_m,
                from(0.0, 10.0, "metres [0..10]"),
            ),
            (
                "refinement.max_heading_deg",
                r.max_heading_deg,
                from(0.0, 45.0, "degrees [0..45]"),
            ),
            (
                "refinement.sigma_max_position_m",
                r.sigma_max_position_m,
                above(0.0, 10.0, "metres (0..10]"),
            ),
            (
                "refinement.sigma_max_heading_deg",
                r.sigma_max_heading_deg,
                above(0.0, 45.0, "degrees (0..45]"),
            ),
            (
                "refinement.vote_heading_range_deg",
                r.vote_heading_range_deg,
                from(0.0, 45.0, "degrees [0..45]"),
            ),
            (
                "refinement.vote_lateral_range_m",
                r.vote_lateral_range_m,
                from(0.0, 10.0, "metres [0..10]"),
            ),
            // Above 1/100 of the range, so the vote grid stays small.
            (
                "refinement.vote_heading_step_deg",
                r.vote_heading_step_deg,
                above(
                    r.vote_heading_range_deg / 100.0,
                    45.0,
                    "degrees (vote_heading_range_deg / 100..45]",
                ),
            ),
            (
                "refinement.vote_lateral_step_m",
                r.vote_lateral_step_m,
                above(
                    r.vote_lateral_range_m / 100.0,
                    10.0,
                    "metres (vote_lateral_range_m / 100..10]",
                ),
            ),
            (
                "refinement.vote_reach_px",
                r.vote_reach_px,
                above(0.0, 100.0, "pixels (0..100]"),
            ),
            (
                "refinement.starts",
                r.starts as f64,
                from(1.0, 100.0, "starts [1..100]"),
            ),
            (
                "refinement.lines_min",
                r.lines_min as f64,
                from(3.0, 1.0e6, "lines (at least 3, one per pose component)"),
            ),
            (
                "refinement.converged_position_m",
                r.converged_position_m,
                from(0.0, 1.0, "metres [0..1]"),
            ),
            (
                "refinement.converged_heading_deg",
                r.converged_heading_deg,
                from(0.0, 10.0, "degrees [0..10]"),
            ),
            (
                "refinement.agreement_sigma_px",
                r.agreement_sigma_px,
                above(0.0, 100.0, "pixels (0..100]"),
            ),
            (
                "refinement.doubt_lines_min",
                r.doubt_lines_min as f64,
                from(0.0, 1.0e6, "lines (>= 0)"),
            ),
            (
                "refinement.doubt_explained_min",
                r.doubt_explained_min,
                SHARE,
            ),
            (
                "refinement.flat_max_deg",
                r.flat_max_deg,
                above(0.0, 45.0, "degrees (0..45]"),
            ),
        ]
    }

    /// The obstacle map's.
    fn map_checks(&self) -> Vec<Check> {
        let mp = &self.map;
        vec![
            ("map.base_row_sigma_deg", mp.base_row_sigma_deg, VIEW),
            ("map.column_sigma_deg", mp.column_sigma_deg, VIEW),
            (
                "map.pose_sigma_m",
                mp.pose_sigma_m,
                above(0.0, 10.0, "metres (0..10]"),
            ),
            (
                "map.pose_sigma_deg",
                mp.pose_sigma_deg,
                above(0.0, 45.0, "degrees (0..45]"),
            ),
            (
                "map.systematic_sigma_m",
                mp.systematic_sigma_m,
                from(0.0, 10.0, "metres [0..10]"),
            ),
            (
                "map.gate",
                mp.gate,
                above(0.0, 1.0e4, "a squared distance (0..10000]"),
            ),
            (
                "map.depth_max_m",
                mp.depth_max_m,
                above(0.0, 100.0, "metres (0..100]"),
            ),
            (
                "map.confirm_sightings",
                mp.confirm_sightings as f64,
                from(1.0, 1.0e6, "sightings (at least 1)"),
            ),
            (
                "map.gone_misses",
                mp.gone_misses as f64,
                from(1.0, 1.0e6, "frames (at least 1)"),
            ),
            (
                "map.max_speed_m_s",
                mp.max_speed_m_s,
                from(0.0, 100.0, "metres per second [0..100]"),
            ),
            (
                "map.link_max_s",
                mp.link_max_s,
                from(0.0, 3600.0, "seconds [0..3600]"),
            ),
            (
                "map.move_min_m",
                mp.move_min_m,
                from(0.0, 100.0, "metres [0..100]"),
            ),
        ]
    }
}

fn out_of_range(path: &str, v: f64, b: &Bound) -> Option<Issue> {
    let lo_ok = if b.lo_inclusive { v >= b.lo } else { v > b.lo };
    if v.is_finite() && lo_ok && v <= b.hi {
        return None;
    }
    let name = path.rsplit('.').next().unwrap_or(path);
    Some(
        Issue::error(
            "thresholds::out_of_range",
            format!("`{name}` = {v} is outside its meaningful range"),
        )
        .at(path, format!("expected {}", b.what))
        .help(format!("`{name}` is in {}", b.what)),
    )
}

/// Calibrating the camera's mounting from the model's lines (`camera
/// calibrate`, `run --check-camera`, `run --track-tilt`; ours, see
/// [`crate::calibrate`] and `docs/calibration.md`). A file may leave the
/// whole section, or any field of it, out: the shipped values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CalibrationThresholds {
    /// Tilt errors searched, degrees either side of the camera file's tilt,
    /// before the fit (a tilt error moves the whole view up or down).
    #[serde(default = "calibration_defaults::tilt_search_deg")]
    pub(crate) tilt_search_deg: f64,
    /// Association gate of the first round, pixels: an image line pairs with
    /// a model line only if both its ends lie this close to it.
    #[serde(default = "calibration_defaults::gate_start_px")]
    pub(crate) gate_start_px: f64,
    /// The gate of the last round, pixels (the rounds narrow evenly).
    #[serde(default = "calibration_defaults::gate_end_px")]
    pub(crate) gate_end_px: f64,
    /// Association rounds, each followed by Gauss-Newton iterations.
    #[serde(default = "calibration_defaults::rounds")]
    pub(crate) rounds: u32,
    /// Gauss-Newton (Levenberg-Marquardt) iterations per round.
    #[serde(default = "calibration_defaults::iterations")]
    pub(crate) iterations: u32,
    /// Largest angle in the image between a paired image and model line, degrees.
    #[serde(default = "calibration_defaults::angle_max_deg")]
    pub(crate) angle_max_deg: f64,
    /// Cauchy scale of a line end's residual, pixels: a line end this far
    /// off counts half.
    #[serde(default = "calibration_defaults::robust_scale_px")]
    pub(crate) robust_scale_px: f64,
    /// The logged pose's error (one standard deviation) in position, metres:
    /// the prior on each frame's pose correction.
    #[serde(default = "calibration_defaults::pose_sigma_m")]
    pub(crate) pose_sigma_m: f64,
    /// The logged pose's heading error, degrees. The only thing that tells
    /// a yawed camera from a turned robot.
    #[serde(default = "calibration_defaults::pose_sigma_deg")]
    pub(crate) pose_sigma_deg: f64,
    /// A frame whose residual is more than this multiple of the median
    /// frame's is an outlier: down-weighted by the square of the excess.
    #[serde(default = "calibration_defaults::outlier_factor")]
    pub(crate) outlier_factor: f64,
    /// A model edge whose image lines sit, on median over the frames, more
    /// than this multiple of the residuals' robust spread to one side of it
    /// is down-weighted (Cauchy's weight of the offset): the image shows it
    /// elsewhere than the model puts it.
    #[serde(default = "calibration_defaults::edge_factor")]
    pub(crate) edge_factor: f64,
    /// Whether edges on the ceiling (where walls meet it, and lamps on it)
    /// take part. In an image they are shading edges between surfaces of
    /// one paint, or glare: they sit a pixel or two off their place, where
    /// the floor's and the walls' edges sit within a fraction of one.
    #[serde(default = "calibration_defaults::ceiling_edges")]
    pub(crate) ceiling_edges: bool,
    /// Fewest image lines a frame must match to take part.
    #[serde(default = "calibration_defaults::lines_min")]
    pub(crate) lines_min: u32,
    /// Largest standard error of an angle (tilt, roll, yaw) that the frames
    /// still constrain, degrees; beyond it the file's value stands.
    #[serde(default = "calibration_defaults::sigma_max_deg")]
    pub(crate) sigma_max_deg: f64,
    /// Largest standard error of the height that the frames constrain, metres.
    #[serde(default = "calibration_defaults::sigma_max_height_m")]
    pub(crate) sigma_max_height_m: f64,
    /// Most frames `run --check-camera` estimates from (spread over the run).
    #[serde(default = "calibration_defaults::check_frames_max")]
    pub(crate) check_frames_max: u32,
    /// `run --check-camera` warns when the run's tilt differs from the
    /// camera file's by more than this, degrees.
    #[serde(default = "calibration_defaults::check_tilt_deg")]
    pub(crate) check_tilt_deg: f64,
    /// ... and its roll by more than this, degrees.
    #[serde(default = "calibration_defaults::check_roll_deg")]
    pub(crate) check_roll_deg: f64,
    /// `run --track-tilt` smooths the frames' tilts over this time,
    /// seconds (the Gaussian kernel's standard deviation).
    #[serde(default = "calibration_defaults::track_window_s")]
    pub(crate) track_window_s: f64,
}

impl Default for CalibrationThresholds {
    /// The shipped profile's values.
    fn default() -> CalibrationThresholds {
        calibration_defaults::all()
    }
}

/// Defaults of the calibration section, field by field: the shipped
/// profile's (which spells every one out, so parsing it never calls these).
mod calibration_defaults {
    use super::CalibrationThresholds;

    fn shipped() -> &'static CalibrationThresholds {
        static SHIPPED: std::sync::OnceLock<CalibrationThresholds> = std::sync::OnceLock::new();
        SHIPPED.get_or_init(|| super::Thresholds::yamabico().calibration)
    }

    pub(crate) fn all() -> CalibrationThresholds {
        shipped().clone()
    }

    macro_rules! field_defaults {
        ($($name:ident: $ty:ty),* $(,)?) => {
            $(pub fn $name() -> $ty {
                shipped().$name
            })*
        };
    }

    field_defaults!(
        tilt_search_deg: f64,
        gate_start_px: f64,
        gate_end_px: f64,
        rounds: u32,
        iterations: u32,
        angle_max_deg: f64,
        robust_scale_px: f64,
        pose_sigma_m: f64,
        pose_sigma_deg: f64,
        outlier_factor: f64,
        edge_factor: f64,
        ceiling_edges: bool,
        lines_min: u32,
        sigma_max_deg: f64,
        sigma_max_height_m: f64,
        check_frames_max: u32,
        check_tilt_deg: f64,
        check_roll_deg: f64,
        track_window_s: f64,
    );
}

impl CalibrationThresholds {
    /// Every value in its meaningful range.
    pub(crate) fn validate(&self) -> Vec<Issue> {
        const DEG: Bound = above(0.0, 45.0, "degrees (0..45]");
        let checks: [(&str, f64, Bound); 18] = [
            (
                "calibration.tilt_search_deg",
                self.tilt_search_deg,
                from(0.0, 20.0, "degrees [0..20]"),
            ),
            (
                "calibration.gate_start_px",
                self.gate_start_px,
                above(0.0, 1000.0, "pixels (0..1000]"),
            ),
            (
                "calibration.gate_end_px",
                self.gate_end_px,
                above(
                    0.0,
                    self.gate_start_px.max(0.0),
                    "pixels (0..gate_start_px]",
                ),
            ),
            (
                "calibration.rounds",
                self.rounds as f64,
                from(1.0, 100.0, "rounds [1..100]"),
            ),
            (
                "calibration.iterations",
                self.iterations as f64,
                from(1.0, 100.0, "iterations [1..100]"),
            ),
            ("calibration.angle_max_deg", self.angle_max_deg, DEG),
            (
                "calibration.robust_scale_px",
                self.robust_scale_px,
                above(0.0, 100.0, "pixels (0..100]"),
            ),
            (
                "calibration.pose_sigma_m",
                self.pose_sigma_m,
                above(0.0, 10.0, "metres (0..10]"),
            ),
            ("calibration.pose_sigma_deg", self.pose_sigma_deg, DEG),
            (
                "calibration.outlier_factor",
                self.outlier_factor,
                from(1.0, 1000.0, "a multiple [1..1000]"),
            ),
            (
                "calibration.edge_factor",
                self.edge_factor,
                above(0.0, 1000.0, "a multiple (0..1000]"),
            ),
            (
                "calibration.lines_min",
                self.lines_min as f64,
                from(3.0, 1.0e6, "lines (at least 3)"),
            ),
            ("calibration.sigma_max_deg", self.sigma_max_deg, DEG),
            (
                "calibration.sigma_max_height_m",
                self.sigma_max_height_m,
                above(0.0, 10.0, "metres (0..10]"),
            ),
            (
                "calibration.check_frames_max",
                self.check_frames_max as f64,
                from(1.0, 1.0e6, "frames [1..1000000]"),
            ),
            ("calibration.check_tilt_deg", self.check_tilt_deg, DEG),
            ("calibration.check_roll_deg", self.check_roll_deg, DEG),
            (
                "calibration.track_window_s",
                self.track_window_s,
                above(0.0, 3600.0, "seconds (0..3600]"),
            ),
        ];
        checks
            .iter()
            .filter_map(|(path, v, b)| out_of_range(path, *v, b))
            .collect()
    }
}

impl Thresholds {
    /// These thresholds for `camera`: every value in degrees of view in
    /// the camera's pixels (`px = f tan(deg)`, `f` the mean of the two focal
    /// lengths: the width in the image of a ray that far off the principal
    /// axis), the default horizon at `horizon_default_range_m`'s row, and the
    /// top face band from the camera's height and tilt. Values in pixels
    /// stay as written: they are the sensor's own scale (the blur of an
    /// edge, a line fit's precision), not a size in the view. Resolving again
    /// (for another camera) starts from the same file values.
    pub fn for_camera(&self, camera: &Camera) -> Thresholds {
        let mut t = self.clone();
        let f = 0.5 * (camera.fx + camera.fy);
        let px = |deg: f64| f * deg.to_radians().tan();
        let e = &mut t.edges;
        e.length_min_px = px(e.length_min_deg);
        e.pixels_min = (e.pixels_per_length_min * e.length_min_px)
            .round()
            .clamp(2.0, 1.0e7) as u32;
        let m = &mut t.model_lines;
        m.horizon_window_half_width_px = px(m.horizon_window_half_width_deg);
        m.horizon_default_row_px = camera
            .row_from_range(m.horizon_default_range_m)
            .unwrap_or_else(|| camera.horizon_row());
        let mt = &mut t.matching;
        mt.match_distance_px = px(mt.match_distance_deg);
        mt.side_margin_px = px(mt.side_margin_deg);
        let o = &mut t.obstacles;
        o.side_tolerance_px = px(o.side_tolerance_deg);
        o.top_gap_min_px = px(o.top_gap_min_deg);
        o.side_separation_min_px = px(o.side_separation_min_deg);
        o.wall_foot_band_px = px(o.wall_foot_band_deg);
        o.top_face_band = top_face_share(
            camera,
            o.smallest_obstacle_height_m,
            o.top_face_depth_ratio_max,
        );
        let r = &mut t.refinement;
        r.gate_start_px = px(r.gate_start_deg);
        r.gate_end_px = px(r.gate_end_deg);
        let mp = &mut t.map;
        mp.base_row_sigma_px = px(mp.base_row_sigma_deg);
        mp.column_sigma_px = px(mp.column_sigma_deg);
        t
    }

    /// These thresholds for a frame whose measured noise is `sigma` grey
    /// levels: the edge and side thresholds raised to the multiples of the
    /// noise the file asks for (never lowered below the file's values, which
    /// are for the quietest sensor it serves).
    pub fn for_noise(&self, sigma: f64) -> Thresholds {
        let mut t = self.clone();
        if !sigma.is_finite() || sigma <= 0.0 {
            return t;
        }
        // One Sobel component of white noise: the kernel's squared weights sum to 12.
        let sobel = 12f64.sqrt() * sigma;
        let e = &mut t.edges;
        e.gradient_magnitude_min = e.gradient_magnitude_min.max(e.noise_multiple_min * sobel);
        e.gradient_magnitude_low = e
            .gradient_magnitude_low
            .max(e.noise_multiple_low * sobel)
            .min(e.gradient_magnitude_min);
        let o = &mut t.obstacles;
        o.side_edge_min = o.side_edge_min.max(o.side_edge_noise_multiple * sigma);
        t
    }

    /// The shipped Yamabico profile (`cameras/yamabico-thresholds.ron`),
    /// compiled in so commands work from any directory.
    /// Resolved for the thesis's camera ([`Camera::thesis`]), as every
    /// command takes it when no camera file says otherwise; the file's own
    /// values are [`Thresholds::shipped_file`].
    pub fn yamabico() -> Thresholds {
        Thresholds::shipped_file().for_camera(&Camera::thesis())
    }

    /// The shipped profile as written (degrees of view not yet in pixels:
    /// see [`Thresholds::for_camera`]).
    pub fn shipped_file() -> Thresholds {
        crate::config::ron_options()
            .from_str(include_str!("../cameras/yamabico-thresholds.ron"))
            .unwrap_or_else(|e| unreachable!("the shipped thresholds file parses (tested): {e}"))
    }

    /// Read and validate a thresholds file.
    pub fn load(
        path: &std::path::Path,
    ) -> Result<(Thresholds, Vec<crate::config::Diagnostic>), crate::config::LoadError> {
        crate::config::load(path)
    }
}

impl crate::config::RonFile for Thresholds {
    const KIND: crate::config::FileKind = crate::config::FileKind::Thresholds;
    type Raw = Thresholds;

    fn check(raw: Thresholds, _base: &std::path::Path) -> (Option<Thresholds>, Vec<Issue>) {
        let issues = raw.validate();
        (Some(raw), issues)
    }
}

#[cfg(test)]
mod load_tests {
    use super::*;

    #[test]
    fn shipped_profile_is_valid() {
        let t = Thresholds::shipped_file();
        assert!(t.validate().is_empty(), "{:?}", t.validate());
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cameras/yamabico-thresholds.ron");
        let (loaded, diags) = Thresholds::load(&path).unwrap();
        assert_eq!(loaded, t);
        assert!(diags.is_empty());
    }

    #[test]
    fn angles_of_view_become_each_cameras_pixels() {
        // The thesis's camera (f = 1205.4 px): the thesis's pixel values.
        let t = Thresholds::yamabico();
        let close = |a: f64, b: f64| (a - b).abs() < 0.01;
        assert!(close(t.obstacles.side_tolerance_px, 10.0));
        assert!(close(t.obstacles.top_gap_min_px, 10.0));
        assert!(close(t.obstacles.side_separation_min_px, 5.0));
        assert!(close(t.matching.match_distance_px, 6.0));
        assert!(close(t.matching.side_margin_px, 20.0));
        assert!(close(t.edges.length_min_px, 20.0));
        assert_eq!(t.edges.pixels_min, 30);
        assert!(close(t.model_lines.horizon_window_half_width_px, 100.0));
        // flooredge: row 250 from the bottom of 486.
        assert!(close(t.model_lines.horizon_default_row_px, 236.0));
        assert!(close(t.refinement.gate_start_px, 10.0) && close(t.refinement.gate_end_px, 4.0));
        // Sensor-scale values are as written.
        assert_eq!(t.obstacles.profile_window_px, 3.0);
        // A 1280 x 720 lens of 80 deg across (f = 640 / tan 40 deg = 762.7 px):
        // the same angles are 763 / 1205.4 of the pixels.
        let mut c = Camera::thesis();
        let f = 640.0 / 40f64.to_radians().tan();
        (c.fx, c.fy, c.cx, c.cy, c.width, c.height) = (f, f, 640.0, 360.0, 1280, 720);
        let w = Thresholds::shipped_file().for_camera(&c);
        let k = f / Camera::thesis().fx;
        assert!((w.obstacles.side_tolerance_px - 10.0 * k).abs() < 0.01);
        assert!((w.model_lines.horizon_window_half_width_px - 100.0 * k).abs() < 0.01);
        assert_eq!(
            w.edges.pixels_min,
            (1.5 * w.edges.length_min_px).round() as u32
        );
        // Resolving twice is resolving once: the file's angles stay.
        assert_eq!(w.for_camera(&Camera::thesis()), t);
    }

    #[test]
    fn the_top_face_band_follows_the_cameras_height_and_tilt() {
        // The thesis's camera sees the floor from 3.67 m; a 25 cm box 40 cm
        // deep there shows its top face as 0.24 of its front face's height
        // (by hand: rows 486 (foot), 405.1 (front top), 385.5 (back top)).
        let c = Camera::thesis();
        let s = top_face_share(&c, 0.25, 1.6);
        assert!((s - 0.2416).abs() < 0.001, "{s}");
        assert!((Thresholds::yamabico().obstacles.top_face_band - s).abs() < 1e-12);
        // 48 in high and 8 deg down, 1280 x 720 at 763 px: the floor from
        // 1.86 m, where the box's rows are 720.1 (foot), 630.8 (front top),
        // 567.7 (back top): a top face 0.71 of the front face.
        let mut tall = c.clone();
        let f = 640.0 / 40f64.to_radians().tan();
        (tall.fx, tall.fy, tall.cx, tall.cy, tall.width, tall.height) =
            (f, f, 640.0, 360.0, 1280, 720);
        (tall.height_m, tall.tilt_down) = (48.0 * 0.0254, 8f64.to_radians());
        let s = top_face_share(&tall, 0.25, 1.6);
        assert!((s - 0.707).abs() < 0.005, "{s}");
        // Taller than the camera: no top face in view.
        assert_eq!(top_face_share(&c, 1.0, 1.6), 0.0);
    }

    #[test]
    fn files_without_the_later_fields_load_as_shipped() {
        // The fields given `#[serde(default)]` (see `defaults`), left out as
        // in a file written before them: the shipped values fill them in.
        let later = [
            "region_direction_factor:",
            "corner_base_share:",
            "stack_overlap_min:",
            "stacked_height_min_gaps:",
            "face_rows_margin:",
            "base_slant_parts:",
            "floor_chroma_multiple_min:",
            "floor_chroma_spread_min:",
            "floor_saturated_min:",
            "floor_cell_px:",
            "floor_cell_share:",
            "side_strip_windows:",
            "line_snap_px:",
            "side_edge_min:",
            "side_edge_noise_multiple:",
            "noise_multiple_min:",
            "noise_multiple_low:",
            "nfa_log10_max:",
            "refit_iterations:",
            "inlier_distance_px:",
            "coherent_split:",
            "coherent_split_half_width_px:",
            "noise_sigma_max:",
            "side_end_max:",
            "wall_foot_band_deg:",
            "top_face_depth_ratio_max:",
            "smallest_obstacle_height_m:",
            "low_obstacle_share:",
            "floor_refractive_index:",
            "side_end_rows_share:",
            "side_end_rows_max_px:",
            "edge_strip_share:",
            "edge_strip_step_share:",
            "outside_step_share:",
            "near_side_max_deg:",
            "near_range_min_m:",
            "near_side_sharpness_min:",
            "near_side_sharpness_share:",
            "near_side_step_share_min:",
            "bisect_share:",
            "doubt_lines_min:",
            "doubt_explained_min:",
            "flat_max_deg:",
        ];
        let shipped = include_str!("../cameras/yamabico-thresholds.ron");
        // The `map` section, added whole after the others, goes whole.
        let map_start = shipped.find("    map: (").unwrap();
        let map_len = shipped[map_start..].find("\n    ),\n").unwrap() + "\n    ),\n".len();
        let without_map = format!(
            "{}{}",
            &shipped[..map_start],
            &shipped[map_start + map_len..]
        );
        let old: String = without_map
            .lines()
            .filter(|l| !later.iter().any(|f| l.trim_start().starts_with(f)))
            .map(|l| format!("{l}\n"))
            .collect();
        // Each is in the shipped file, once: `defaults` reads them from it.
        assert_eq!(
            without_map.lines().count() - old.lines().count(),
            later.len()
        );
        let t: Thresholds = crate::config::ron_options().from_str(&old).unwrap();
        assert_eq!(t, Thresholds::shipped_file());
    }

    #[test]
    fn out_of_range_value_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.ron");
        let text = include_str!("../cameras/yamabico-thresholds.ron")
            .replace("thickness_max: 0.2", "thickness_max: 3.0");
        std::fs::write(&p, text).unwrap();
        let e = Thresholds::load(&p).unwrap_err();
        assert!(e.to_string().contains("bad.ron"), "{e}");
    }

    #[test]
    fn thresholds_follow_the_frames_noise() {
        let t = Thresholds::yamabico();
        // The shipped values hold up to noise of sigma 76 / (11 sqrt(12)) = 1.99.
        for sigma in [0.0, 1.0, 1.99, f64::NAN] {
            let a = t.for_noise(sigma);
            assert_eq!(a.edges, t.edges, "{sigma}");
            assert_eq!(a.obstacles, t.obstacles, "{sigma}");
        }
        // Sigma 5: one Sobel component's noise is sqrt(12) x 5 = 17.3.
        let a = t.for_noise(5.0);
        let sobel = 12f64.sqrt() * 5.0;
        assert!((a.edges.gradient_magnitude_min - 11.0 * sobel).abs() < 1e-9);
        assert!((a.edges.gradient_magnitude_low - 5.8 * sobel).abs() < 1e-9);
        assert!((a.obstacles.side_edge_min - 7.5 * 5.0).abs() < 1e-9);
        assert!(a.edges.gradient_magnitude_low <= a.edges.gradient_magnitude_min);
    }

    #[test]
    fn refinement_gates_must_narrow() {
        let mut t = Thresholds::shipped_file();
        t.refinement.gate_end_deg = t.refinement.gate_start_deg + 0.1;
        let issues = t.validate();
        assert_eq!(issues.len(), 1, "{issues:?}");
        assert!(format!("{issues:?}").contains("gate_end_deg"), "{issues:?}");
        t.refinement.gate_end_deg = 0.19;
        t.refinement.vote_heading_step_deg = 0.0;
        assert_eq!(t.validate().len(), 1);
    }
}
