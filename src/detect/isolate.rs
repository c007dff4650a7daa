//! Obstacle isolation (thesis V.A.2-3; `isolate_object` L5667-5816,
//! `iso_object` L5538-5602, `horz_check` L5604-5665).
//!
//! Both methods work on the kept vertical lines that reach the visible floor
//! (an obstacle standing on the floor has sides that come down to it), after
//! joining collinear fragments: a box's side breaks where it crosses a dark
//! baseboard behind it (the gradient flips sign there), and the pieces are
//! one side. A side's column is the mean of its ends' columns. Rows are
//! top-origin: the thesis's "lowest" line has the largest row here.
//!
//! - [`IsolationMethod::SingleObject`] (prose V.A.2): the left-most side and
//!   the closest side to its right, more than `side_separation_min_px` away.
//! - [`IsolationMethod::MultiObject`] (prose V.A.3): sides sorted left to
//!   right; each looks at the sides to its right until one completes a
//!   consistent box with it. The code's loop body is lost from the OCR and
//!   the surviving part stopped at the first object (`i = vcnt + 1`); the
//!   prose continues, and so do we, but unlike the prose a box found does not
//!   hide the sides between its two: they may belong to a nearer or farther
//!   object at other rows (a box before a far door). A side that stands
//!   across the rows two sides share *blocks* that pair (it is an edge inside
//!   the box). A side left without a partner gets one searched in the frame
//!   (a side too faint for the line finder), or the image border (a box
//!   running out of view: `partial`). Boxes of one object then merge (a
//!   turned box's two faces at its corner, a face found twice, a box with its
//!   own top face above it).
//!
//! Completing a box from two sides (`complete`): the thesis took the lowest
//! horizontal image line reaching both sides as the base. On a glossy floor
//! the base is often too faint for the line finder, and another line (the
//! box's top, a tile seam, the far floor edge) became the base, with a range
//! metres off. Here the base is searched in the frame itself, between the
//! sides (see [`super::profile`]), with the thesis's spanning lines as the
//! fallback when no frame is given. Then the box must be consistent: a base
//! on visible floor (below the model's floor region boundary), a top above
//! it, both sides sharing rows and reaching down to the base, and not both
//! running on below it farther than the box is tall (longer than its
//! reflection). A nearer object whose sides stand inside the box's columns
//! from its base down, while a side of the box runs on below that row (or a
//! horizontal line at that row crosses the whole face and runs on past a
//! side), has its top there and hides the foot: the foot is then taken
//! where it shows beside the near object, or the box is not ranged. A pair that
//! gives a box failing these becomes an [`Unranged`] box with its reason,
//! never an obstacle.

use image::RgbImage;
use serde::{Deserialize, Serialize};

pub use super::base::BaseHypothesis;
use super::base::{self, SideEdges};
use super::classify::ClassifiedLine;
use super::profile::{PAST_STEP_ROWS, Rows, Steps, column_means};
use crate::thresholds::ObstacleThresholds;
use crate::view::floor::FloorRegion;
use crate::vision::{ImageLine, Orientation};

/// Which thesis method pairs the lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum IsolationMethod {
    /// At most one object: the left-most side and its nearest right neighbour.
    SingleObject,
    /// Any number of objects, from sorted lines.
    #[default]
    MultiObject,
}

/// An obstacle's box in the image, pixels, top-left origin, and the lines
/// (indices into the classified lines) it was built from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PixelBox {
    pub(crate) left: f64,
    pub(crate) right: f64,
    pub(crate) top: f64,
    pub(crate) bottom: f64,
    /// The (first) line of each side; `None` for a side found in the frame's
    /// colour profile (or the image border) rather than as an image line.
    pub(crate) left_line: Option<usize>,
    pub(crate) right_line: Option<usize>,
    /// One side is the image border: the box runs on out of view, and only
    /// its visible extent is measured.
    pub partial: bool,
    /// Its foot is below the image ([`BaseEvidence::OutOfView`]): the
    /// bottom is the image's bottom row, and the obstacle is nearer than
    /// the floor seen there.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub(crate) near: bool,
    /// The row first found as its foot was a nearer object's top (the sides
    /// of that object stand inside its columns): it stands behind that
    /// object, not on it, so the two are never one stack.
    #[serde(skip)]
    pub(crate) behind: bool,
    /// Its foot is a fallback ([`BaseEvidence::ColourStep`] only): no step
    /// between the sides passed every test of a foot, and the one taken does
    /// not even span the face (one side's strip lacks it). One of the sides
    /// is then likely not this object's: [`isolate`] looks for the other
    /// side in the frame, inside the outline, before keeping it.
    #[serde(skip)]
    pub(crate) doubtful_foot: bool,
    /// The spanning horizontal line taken as the base or top, if one was.
    pub(crate) bottom_line: Option<usize>,
    pub(crate) top_line: Option<usize>,
    /// How the base was found.
    pub(crate) base: BaseEvidence,
    /// The base's row under the left and the right side, where the frame
    /// shows it: a face turned against the view has a slanted base, its
    /// nearer end lower in the image. Measured as the first colour step near
    /// `bottom` under each end third of the face, extrapolated to the sides.
    /// `None` for a partial box, a face too narrow to split, or no step.
    pub(crate) base_at_sides: Option<[f64; 2]>,
    /// A turned box's other face, seen beside this (its front) face and
    /// sharing a side with it: three vertical edges of one box.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) side_face: Option<SideFace>,
}

/// The far end of a turned box's side face: the face beside the front face,
/// from their shared corner edge out to this column.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct SideFace {
    /// The side face's outer edge, pixels.
    pub(crate) column: f64,
    /// It lies right of the front face (else left).
    pub(crate) right: bool,
}

/// Where a box's base row came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "from")]
pub enum BaseEvidence {
    /// A colour step in the frame between the sides, of this strength (grey levels).
    ColourStep {
        /// The step's strength, grey levels.
        strength: f64,
    },
    /// A horizontal image line reaching both sides (the thesis's bottom line).
    SpanningLine,
    /// Below the image: both sides run down out of view, and no foot in
    /// view is consistent. The box's bottom is the image's bottom row, and
    /// the obstacle is `near`: nearer than the floor seen there.
    OutOfView,
}

/// A box that two sides outline but that cannot be an obstacle on the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unranged {
    #[serde(flatten)]
    pub(crate) pixel_box: PixelBox,
    /// Why it cannot be an obstacle on the floor.
    pub reason: UnrangedReason,
}

/// Why a box was not ranged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnrangedReason {
    /// Its base lies above the visible floor (on a wall, or the floor's far edge).
    BaseOffFloor,
    /// Its base is at or above the camera's horizon: no floor can be there.
    BaseAboveHorizon,
    /// A side stops well above the base (the two lines are not one object's sides).
    SideShort,
    /// Its top is not above its base.
    NoHeight,
    /// Image lines the model explains lie inside it: the model is seen
    /// through it, so nothing stands in front of the model there.
    ModelSeenThrough,
    /// A nearer object stands in front of its foot (its sides stand inside
    /// the box's columns, beginning at the base found and running on below
    /// it): the row found is that object's top, and the foot is not in view
    /// beside it either.
    BaseHidden,
    /// Both sides run on below the base farther than the box is tall: longer
    /// than its reflection in the floor can be (a mirror image is as tall as
    /// the box), so the row found is no foot (an edge across another
    /// object's face, or shading on it).
    SidesPastBase,
}

/// A box's side: one or more collinear kept vertical lines.
#[derive(Debug, Clone, PartialEq)]
struct Side {
    /// Column, pixels (length-weighted mean of its lines' columns).
    x: f64,
    top: f64,
    bottom: f64,
    /// Line indices, top to bottom.
    lines: Vec<usize>,
    /// The top row of each piece (a joined side may start at any of them:
    /// a piece above may be a collinear line of something behind the box).
    piece_tops: Vec<f64>,
    /// Not a line: the image border.
    border: bool,
    /// It runs down to the image's bottom border: the object's foot may be
    /// out of view (a near obstacle).
    to_bottom: bool,
    /// A slanted line taken as a near obstacle's side: it pairs only with
    /// another side running down out of view, and blocks no pair.
    slanted: bool,
}

impl Side {
    /// The side of one image line (index `k`) at column `x` over rows
    /// `(top, bottom)`, before any other line joins it.
    fn of_line(x: f64, (top, bottom): (f64, f64), k: usize) -> Side {
        Side {
            x,
            top,
            bottom,
            lines: vec![k],
            piece_tops: vec![top],
            border: false,
            to_bottom: false,
            slanted: false,
        }
    }
}

/// What isolation can look at besides the lines.
#[derive(Debug, Clone, Copy)]
pub struct Evidence<'a> {
    /// The frame, for the base search; `None`: lines only (the thesis's way).
    pub(crate) frame: Option<&'a RgbImage>,
    /// Where the floor is visible; `None`: no floor test.
    pub(crate) floor: Option<&'a FloorRegion>,
    /// The camera's horizon row: no floor at or above it.
    pub(crate) horizon_row: f64,
    /// The camera, for the range of a row (the base hypotheses' viewing
    /// angle); `None`: no camera-dependent tests.
    pub(crate) camera: Option<&'a crate::camera::Camera>,
    /// How sharp this frame's physical edges are: the median sharpness
    /// (`base::edge_sharpness`) of the vertical image lines the model
    /// explains (door frames, wall corners: real edges, blurred only by the
    /// optics and the frame's own blur). `None`: measured by [`isolate`]
    /// from the lines when a frame is given.
    pub(crate) edge_sharpness: Option<f64>,
}

/// One pairing of two sides that isolation tried, and what came of it
/// (`detect --explain`): most pairs end in no box and leave no other trace
/// in a report, which makes a missed box hard to read without this.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairTrial {
    /// How the two sides were found.
    pub search: PairSearch,
    /// The sides as paired (`None`: the partner searched for was not found).
    pub left: Option<SideSpan>,
    /// The right side as paired (`None`: the partner searched for was not found).
    pub right: Option<SideSpan>,
    /// What the pair gave (flattened: `outcome` and its field).
    #[serde(flatten)]
    pub outcome: PairOutcome,
    /// Every candidate foot tested between the two sides, top to bottom
    /// (see `src/detect/base.rs`); empty when none was.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub bases: Vec<BaseHypothesis>,
}

/// How a pair's sides were found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PairSearch {
    /// Two sides from image lines.
    Lines,
    /// A side's partner searched in the frame on its right, or on its left
    /// (the side had none among the lines, or one on one hand only).
    FrameRight,
    /// A side's partner searched in the frame on its left.
    FrameLeft,
}

/// A side's column and rows, pixels (top-left origin).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SideSpan {
    /// The side's column, pixels from the left edge.
    pub x: f64,
    /// Its top row, pixels from the top edge.
    pub top: f64,
    /// Its bottom row, pixels from the top edge.
    pub bottom: f64,
    /// The image border, standing for a side out of view.
    pub border: bool,
}

impl SideSpan {
    fn of(s: &Side) -> SideSpan {
        SideSpan {
            x: s.x,
            top: s.top,
            bottom: s.bottom,
            border: s.border,
        }
    }
}

/// What a pair gave.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "outcome")]
pub enum PairOutcome {
    /// An outline (before the faces of one object merge, and before it is
    /// measured, which may still put it beyond the trusted range).
    Outline {
        /// The outline's rectangle.
        outline: PixelRect,
    },
    /// An outline that is no consistent obstacle (listed in `unranged`
    /// unless a box found covers it).
    Unranged {
        /// Why it is no consistent obstacle.
        reason: UnrangedReason,
    },
    /// No outline.
    Rejected {
        /// Why the sides outline no box.
        why: PairRejection,
    },
}

impl PixelBox {
    /// Its extent alone.
    pub(crate) fn rect(&self) -> PixelRect {
        PixelRect {
            left: self.left,
            right: self.right,
            top: self.top,
            bottom: self.bottom,
        }
    }
}

/// An image rectangle, pixels (top-left origin).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PixelRect {
    /// Left column, pixels from the image's left edge.
    pub left: f64,
    /// Right column, pixels from the image's left edge.
    pub right: f64,
    /// Top row, pixels from the image's top edge.
    pub top: f64,
    /// Bottom row, pixels from the image's top edge.
    pub bottom: f64,
}

/// Why two sides outline no box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PairRejection {
    /// They share fewer than `side_overlap_min` of the shorter side's rows.
    NoSharedRows,
    /// The lower side's top leaves no room for a base above the sides' ends.
    NoRoomForBase,
    /// The face between them is too narrow for a colour profile.
    FaceTooNarrow,
    /// No colour step where a side begins: the two bound no face (the gap
    /// between two boxes, a side and a door edge behind it).
    NoTopStep,
    /// No colour step of `base_step_min` below the top, down to the sides' ends.
    NoBaseStep,
    /// Lines only (no frame): no horizontal line spans the two.
    NoSpanningLine,
    /// A side stands between the two across their shared rows: an edge
    /// inside a box, so the pair is not one face.
    SideBetween,
    /// The frame shows no partner beside the side (no top and base in the
    /// strip next to it, or no sharp colour step across the face's rows).
    NoPartnerInFrame,
    /// The side bounds a box on the other hand already: on this one only
    /// the image border (a face running out of view) is taken.
    OnlyBorderTaken,
}

/// Why `complete` gave no box.
enum Fail {
    Rejected(PairRejection),
    Unranged(Box<Unranged>),
}

impl Fail {
    fn unranged(self) -> Option<Box<Unranged>> {
        match self {
            Fail::Rejected(_) => None,
            Fail::Unranged(u) => Some(u),
        }
    }
}

/// The trials, when asked for (built only then).
struct Trials(Option<Vec<PairTrial>>);

impl Trials {
    fn note(
        &mut self,
        search: PairSearch,
        sides: [Option<&Side>; 2],
        outcome: impl FnOnce() -> PairOutcome,
    ) {
        if let Some(v) = &mut self.0 {
            v.push(PairTrial {
                search,
                left: sides[0].map(SideSpan::of),
                right: sides[1].map(SideSpan::of),
                outcome: outcome(),
                bases: Vec::new(),
            });
        }
    }

    /// [`Trials::note`] of what `complete` gave for `l` and `r`.
    fn completed(
        &mut self,
        search: PairSearch,
        l: &Side,
        r: &Side,
        res: &Result<PixelBox, Fail>,
        bases: Vec<BaseHypothesis>,
    ) {
        self.note(search, [Some(l), Some(r)], || match res {
            Ok(b) => PairOutcome::Outline { outline: b.rect() },
            Err(Fail::Rejected(why)) => PairOutcome::Rejected { why: *why },
            Err(Fail::Unranged(u)) => PairOutcome::Unranged { reason: u.reason },
        });
        if let Some(last) = self.0.as_mut().and_then(|v| v.last_mut()) {
            last.bases = bases;
        }
    }
}

/// Obstacle boxes from the classified lines, and the outlined boxes that are
/// not consistent obstacles.
pub fn isolate(
    lines: &[ClassifiedLine],
    method: IsolationMethod,
    t: &ObstacleThresholds,
    ev: &Evidence<'_>,
) -> (Vec<PixelBox>, Vec<Unranged>) {
    let (boxes, unranged, _) = isolate_with(lines, method, t, ev, Trials(None));
    (boxes, unranged)
}

/// [`isolate`], and with `explain` every pair it tried with what came of
/// it, in the order tried (none without: the list is not built).
pub fn isolate_explained(
    lines: &[ClassifiedLine],
    method: IsolationMethod,
    t: &ObstacleThresholds,
    ev: &Evidence<'_>,
    explain: bool,
) -> (Vec<PixelBox>, Vec<Unranged>, Vec<PairTrial>) {
    let trials = Trials(explain.then(Vec::new));
    let (boxes, unranged, trials) = isolate_with(lines, method, t, ev, trials);
    (boxes, unranged, trials.0.unwrap_or_default())
}

/// What every pair search of one frame reads: the classified lines, the
/// sides found among them, the kept horizontal (bottom to top) and vertical
/// lines, the thresholds and the evidence.
#[derive(Clone, Copy)]
struct Search<'a> {
    lines: &'a [ClassifiedLine],
    sides: &'a [Side],
    h: &'a [usize],
    v: &'a [usize],
    t: &'a ObstacleThresholds,
    ev: &'a Evidence<'a>,
}

/// What the pair searches found so far: the boxes, the outlines rejected
/// with a reason to report, and which sides bound a box on their right (as
/// its left side) or left.
#[derive(Default)]
struct Found {
    boxes: Vec<PixelBox>,
    rejected: Vec<Unranged>,
    as_left: Vec<bool>,
    as_right: Vec<bool>,
}

/// The thesis's single-object search: the leftmost side and the first side
/// far enough right of it.
fn pair_first_sides(s: Search<'_>, found: &mut Found, trials: &mut Trials) {
    let Search {
        lines,
        sides,
        h,
        v,
        t,
        ev,
    } = s;
    let Found {
        boxes, rejected, ..
    } = found;
    if let Some(l) = sides.first()
        && let Some(r) = sides.iter().find(|r| r.x > l.x + t.side_separation_min_px)
    {
        let (res, bases) = complete(lines, l, r, (h, v), t, ev);
        trials.completed(PairSearch::Lines, l, r, &res, bases);
        match res {
            Ok(b) => boxes.push(b),
            Err(f) => rejected.extend(f.unranged().map(|u| *u)),
        }
    }
}

/// The multi-object search: each side with its nearest partner to the right
/// that completes an outline.
fn pair_sides(s: Search<'_>, found: &mut Found, trials: &mut Trials) {
    let Search {
        lines,
        sides,
        h,
        v,
        t,
        ev,
    } = s;
    let Found {
        boxes,
        rejected,
        as_left,
        as_right,
    } = found;
    *as_left = vec![false; sides.len()];
    *as_right = vec![false; sides.len()];
    let mut i = 0;
    while i < sides.len() {
        let mut first_reject = None;
        let mut found = None;
        for j in i + 1..sides.len() {
            if sides[j].x <= sides[i].x + t.side_separation_min_px {
                continue;
            }
            // A slanted side is a near obstacle's, or nothing.
            if (sides[i].slanted || sides[j].slanted) && !(sides[i].to_bottom && sides[j].to_bottom)
            {
                continue;
            }
            // A side standing between the two across their shared rows
            // is an edge inside the box: the pair is not one face.
            // (A turned box's corner, or tape on its face, splits it
            // into faces that share sides; `merge_faces` joins them.)
            let pair = [Some(&sides[i]), Some(&sides[j])];
            if (i + 1..j).any(|k| blocks(&sides[k], &sides[i], &sides[j], t)) {
                trials.note(PairSearch::Lines, pair, || PairOutcome::Rejected {
                    why: PairRejection::SideBetween,
                });
                continue;
            }
            let (res, bases) = complete(lines, &sides[i], &sides[j], (h, v), t, ev);
            trials.completed(PairSearch::Lines, &sides[i], &sides[j], &res, bases);
            match res {
                Ok(b) => {
                    found = Some((j, b));
                    break;
                }
                Err(f) => {
                    if first_reject.is_none() {
                        first_reject = f.unranged();
                    }
                }
            }
        }
        // Every side gets its nearest partner: a pair found does not
        // hide the sides between them, which may belong to a nearer or
        // farther object at other rows (a box before a far door).
        match found {
            Some((j, b)) => {
                as_left[i] = true;
                as_right[j] = true;
                boxes.push(b);
            }
            None => rejected.extend(first_reject.map(|u: Box<Unranged>| *u)),
        }
        i += 1;
    }
}

/// A side left without a partner: the other side may be too faint for the
/// line finder (a box against a background of its own brightness), or out
/// of view. Look for it in the frame, next to the side on either hand. A
/// side that bounds a box on one hand only (a turned box's corner, whose
/// side face was paired) may still have a face running out of view on
/// the other: there only the image border is taken (a partial box).
fn pair_in_frame(s: Search<'_>, frame: &RgbImage, found: &mut Found, trials: &mut Trials) {
    let Search {
        lines,
        sides,
        h,
        v,
        t,
        ev,
    } = s;
    let Found {
        boxes,
        rejected,
        as_left,
        as_right,
    } = found;
    // A box explains a side that stands in its columns and shares most of
    // its rows (as two sides of one object do): a box found higher up,
    // at the end of the hall, says nothing of a side below it.
    let covered = |s: &Side, boxes: &[PixelBox]| {
        boxes.iter().any(|b| {
            s.x >= b.left - t.side_join_column_px
                && s.x <= b.right + t.side_join_column_px
                && share_rows((s.top, s.bottom), (b.top, b.bottom), t)
        })
    };
    for (k, side) in sides.iter().enumerate() {
        // A slanted side pairs only with another side out of view.
        if side.slanted {
            continue;
        }
        let used = |v: &Vec<bool>| v.get(k).copied().unwrap_or(false);
        let border_only = covered(side, boxes);
        if border_only && used(as_left) == used(as_right) {
            continue;
        }
        // Both hands are searched: a step beside the side on the wrong
        // hand (a shadow, the floor's reflection of a wall) can complete a
        // narrow outline too. The side bounds one face, so of two
        // outlines the wider (the face the side's line was found on) is kept.
        let mut found: Option<PixelBox> = None;
        for hand in [1.0, -1.0] {
            if border_only && used(if hand > 0.0 { as_left } else { as_right }) {
                continue;
            }
            let search = if hand > 0.0 {
                PairSearch::FrameRight
            } else {
                PairSearch::FrameLeft
            };
            let Some(other) = other_side(frame, side, hand, ev.horizon_row, t) else {
                let alone = if hand > 0.0 {
                    [Some(side), None]
                } else {
                    [None, Some(side)]
                };
                trials.note(search, alone, || PairOutcome::Rejected {
                    why: PairRejection::NoPartnerInFrame,
                });
                continue;
            };
            let (l, r) = if hand > 0.0 {
                (side, &other)
            } else {
                (&other, side)
            };
            if border_only && !other.border {
                trials.note(search, [Some(l), Some(r)], || PairOutcome::Rejected {
                    why: PairRejection::OnlyBorderTaken,
                });
                continue;
            }
            let (res, bases) = complete(lines, l, r, (h, v), t, ev);
            trials.completed(search, l, r, &res, bases);
            match res {
                Ok(b) => {
                    if found
                        .as_ref()
                        .is_none_or(|f| b.right - b.left > f.right - f.left)
                    {
                        found = Some(b);
                    }
                }
                // An outline whose foot a nearer object hides, or whose
                // sides run on past its base, is reported with its reason.
                Err(Fail::Unranged(u))
                    if matches!(
                        u.reason,
                        UnrangedReason::BaseHidden | UnrangedReason::SidesPastBase
                    ) =>
                {
                    if !rejected.iter().any(|v| v.pixel_box == u.pixel_box) {
                        rejected.push(*u)
                    }
                }
                Err(_) => {}
            }
        }
        boxes.extend(found);
    }
}

/// A doubtful foot (see `PixelBox::doubtful_foot`): the step taken does
/// not reach one side, so that side may be a line of something beside
/// the object (a nearer box's edge, a door's) and the object's own side
/// too faint or too short for the line finder. Look for it in the frame,
/// inward from each of the sides that are lines; an outline there whose
/// foot is no longer doubtful is the object.
fn retry_doubtful_feet(
    s: Search<'_>,
    frame: &RgbImage,
    boxes: &mut [PixelBox],
    trials: &mut Trials,
) {
    let Search {
        lines,
        sides,
        h,
        v,
        t,
        ev,
    } = s;
    for b in boxes.iter_mut().filter(|b| b.doubtful_foot) {
        let mut best: Option<PixelBox> = None;
        for (line, hand) in [(b.left_line, 1.0), (b.right_line, -1.0)] {
            let Some(side) = line.and_then(|i| sides.iter().find(|s| s.lines.first() == Some(&i)))
            else {
                continue;
            };
            let Some(other) = other_side(frame, side, hand, ev.horizon_row, t) else {
                continue;
            };
            let inside = if hand > 0.0 {
                other.x < b.right - t.side_join_column_px
            } else {
                other.x > b.left + t.side_join_column_px
            };
            if other.border || !inside {
                continue;
            }
            let (l, r, search) = if hand > 0.0 {
                (side, &other, PairSearch::FrameRight)
            } else {
                (&other, side, PairSearch::FrameLeft)
            };
            let (res, bases) = complete(lines, l, r, (h, v), t, ev);
            trials.completed(search, l, r, &res, bases);
            if let Ok(n) = res
                && !n.doubtful_foot
                && best
                    .as_ref()
                    .is_none_or(|f| n.right - n.left > f.right - f.left)
            {
                best = Some(n);
            }
        }
        if let Some(n) = best {
            *b = n;
        }
    }
}

fn isolate_with(
    lines: &[ClassifiedLine],
    method: IsolationMethod,
    t: &ObstacleThresholds,
    ev: &Evidence<'_>,
    mut trials: Trials,
) -> (Vec<PixelBox>, Vec<Unranged>, Trials) {
    let measured;
    let ev = match (ev.edge_sharpness, ev.frame) {
        (None, Some(frame)) => {
            measured = Evidence {
                edge_sharpness: frame_edge_sharpness(frame, lines, t),
                ..*ev
            };
            &measured
        }
        _ => ev,
    };
    let sides = sides(lines, t, ev);
    let h = sorted_horizontals(lines);
    // Every kept vertical line, for the tests of a nearer object in front.
    let v = kept_obstacle_lines(lines, Orientation::Vertical);
    let search = Search {
        lines,
        sides: &sides,
        h: &h,
        v: &v,
        t,
        ev,
    };
    let mut found = Found::default();
    match method {
        IsolationMethod::SingleObject => pair_first_sides(search, &mut found, &mut trials),
        IsolationMethod::MultiObject => pair_sides(search, &mut found, &mut trials),
    }
    if let (IsolationMethod::MultiObject, Some(frame)) = (method, ev.frame) {
        pair_in_frame(search, frame, &mut found, &mut trials);
        retry_doubtful_feet(search, frame, &mut found.boxes, &mut trials);
    }
    let Found {
        boxes,
        mut rejected,
        ..
    } = found;
    let boxes = merge_faces(boxes, t, ev.camera);
    let boxes = match ev.frame {
        Some(frame) => join_split_faces(boxes, frame, t),
        None => boxes,
    };
    let boxes = without_hidden(boxes, t);
    let boxes = without_below_feet(boxes, t);
    // A rejected outline that a found box covers is that box seen wrongly.
    rejected.retain(|u| {
        !boxes
            .iter()
            .any(|b| u.pixel_box.left < b.right && u.pixel_box.right > b.left)
    });
    (boxes, rejected, trials)
}

/// [`Evidence::edge_sharpness`]: the median sharpness of the vertical image
/// lines the model explains that are steps, each over its rows; `None` with
/// none.
///
/// A step blurred by the optics reads at most 1 (`base::edge_sharpness`);
/// an edge that reads above 1 is no step but a thin line along it (a door
/// frame's dark trim, a wall corner's shadow seam): its gradient is the
/// line's, its contrast the small one between the shades either side, so it
/// says nothing about how the frame blurs a step. Taking those in (door
/// frames are most of a corridor's explained verticals) set the reference
/// at the cap whatever the frame's blur, and a JPEG frame's object sides,
/// steps blurred by the compression too, fell short of it.
fn frame_edge_sharpness(
    frame: &RgbImage,
    lines: &[ClassifiedLine],
    t: &ObstacleThresholds,
) -> Option<f64> {
    let mut v: Vec<f64> = lines
        .iter()
        .filter(|c| {
            matches!(c.fate, super::classify::Fate::Matched { .. })
                && c.line.orientation == Orientation::Vertical
        })
        .filter_map(|c| {
            let l = &c.line;
            let rows = (l.top_y(), l.bottom_y());
            base::edge_sharpness(
                frame,
                column(l),
                t.side_join_column_px,
                rows,
                t.side_edge_min,
            )
        })
        .filter(|&v| v <= 1.0)
        .collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// Do the row spans `a` and `b` (top, bottom) share at least
/// `side_overlap_min` of the shorter one's rows, as two sides of one object do?
fn share_rows(a: (f64, f64), b: (f64, f64), t: &ObstacleThresholds) -> bool {
    let shared = a.1.min(b.1) - a.0.max(b.0);
    let shorter = (a.1 - a.0).min(b.1 - b.0);
    shared >= t.side_overlap_min * shorter
}

/// Does side `k` stand across the rows that sides `l` and `r` share?
fn blocks(k: &Side, l: &Side, r: &Side, t: &ObstacleThresholds) -> bool {
    if k.slanted || k.x <= l.x + t.side_separation_min_px || k.x >= r.x - t.side_separation_min_px {
        return false;
    }
    let (top, bottom) = (l.top.max(r.top), l.bottom.min(r.bottom));
    let shared = bottom - top;
    shared > 0.0 && k.bottom.min(bottom) - k.top.max(top) >= t.side_overlap_min * shared
}

/// Whether `upper`, standing on `lower`'s top, lies within the top face
/// `lower` shows `camera`: a box whose top is below the camera shows its
/// top face from its front top edge up to its back top edge, whose row
/// follows from the box's range and height (from its rows) and a depth of
/// at most `top_face_depth_ratio_max` times its height, the flattest box
/// looked for. From a tall mount tilted down that band is a fifth of a near
/// box's image height or more, far more than a fixed pixel count.
fn within_top_face(
    camera: &crate::camera::Camera,
    upper: &PixelBox,
    lower: &PixelBox,
    t: &ObstacleThresholds,
) -> bool {
    let Some(range) = camera.range_from_row(lower.bottom) else {
        return false;
    };
    let height = camera.height_at_range(lower.top, range);
    let h = camera.height_m;
    if !(height > 0.0 && height < h) {
        return false;
    }
    let depth = t.top_face_depth_ratio_max * height;
    let back =
        camera.cy + camera.fy * (((h - height) / (range + depth)).atan() - camera.tilt_down).tan();
    upper.top >= back - t.side_tolerance_px
}

/// Boxes of one object merge: two that overlap or touch in columns and meet
/// the floor within `face_merge_px` rows of each other (one face found from
/// two pairs of sides, or split by tape), and two that share a side line
/// (a turned box's front and side faces, whose corner it is; the side face's
/// base slants away, so its bases may differ by up to `corner_base_share` of
/// the object's height). The merged box spans the wider face's columns (the
/// front face, which the width is measured across) and reaches down to the
/// lower base (the object's nearest point).
fn merge_faces(
    mut boxes: Vec<PixelBox>,
    t: &ObstacleThresholds,
    camera: Option<&crate::camera::Camera>,
) -> Vec<PixelBox> {
    boxes.sort_by(|a, b| a.left.total_cmp(&b.left).then(a.right.total_cmp(&b.right)));
    let mut out: Vec<PixelBox> = Vec::new();
    for b in boxes {
        let same = out.iter().position(|o| {
            let touching = b.left <= o.right + t.side_join_column_px
                && o.left <= b.right + t.side_join_column_px;
            let shared_side = (o.right_line.is_some() && o.right_line == b.left_line)
                || (o.left_line.is_some() && o.left_line == b.right_line);
            let height = (o.bottom - o.top).max(b.bottom - b.top);
            touching
                && ((o.bottom - b.bottom).abs() <= t.face_merge_px
                    || (shared_side && (o.bottom - b.bottom).abs() <= t.corner_base_share * height))
        });
        // One standing on the other (its base on the other's top) is one
        // object too: a stack, or a box's own top face seen from above
        // (bounded by the back and front top edges, a thin box on the box).
        let stacked = out.iter().position(|o| {
            let overlap = b.right.min(o.right) - b.left.max(o.left);
            let narrower = (b.right - b.left).min(o.right - o.left);
            let (upper, lower) = if b.bottom < o.bottom {
                (&b, o)
            } else {
                (o, &b)
            };
            overlap >= t.stack_overlap_min * narrower
                && !upper.behind
                && (upper.bottom - lower.top).abs() <= t.face_merge_px.max(t.profile_window_px)
        });
        if same.is_none()
            && let Some(k) = stacked
        {
            let o = &mut out[k];
            let (upper, lower) = if b.bottom < o.bottom {
                (b, o.clone())
            } else {
                (o.clone(), b)
            };
            // A top face band adds nothing; a box stacked on top adds its height.
            let band = upper.bottom - upper.top < t.stacked_height_min_gaps * t.top_gap_min_px
                || camera.is_some_and(|c| within_top_face(c, &upper, &lower, t));
            let mut merged = lower;
            if !band {
                merged.top = upper.top;
                merged.top_line = upper.top_line;
            }
            merged.partial |= upper.partial;
            merged.near |= upper.near;
            *o = merged;
            continue;
        }
        let Some(k) = same else {
            out.push(b);
            continue;
        };
        let o = &mut out[k];
        let corner = (o.right_line.is_some() && o.right_line == b.left_line)
            || (o.left_line.is_some() && o.left_line == b.right_line);
        let (lower, wider) = {
            let wider = if b.right - b.left > o.right - o.left {
                b.clone()
            } else {
                o.clone()
            };
            let lower = if b.bottom > o.bottom {
                b.clone()
            } else {
                o.clone()
            };
            // Two faces of one box meet at its nearest vertical edge, and each
            // face's foot rises from that corner's foot as it recedes: no face
            // of the box reaches lower in the image than the corner's foot on
            // the wider face. A "side face" whose step lies lower than that
            // is floor in front of the box (a mat's edge), not its foot.
            // (`corner_foot` is `None` unless the two share a side.)
            let lower = match corner_foot(&wider, &lower) {
                Some(foot) if lower.bottom > foot + t.face_merge_px => wider.clone(),
                _ => lower,
            };
            (lower, wider)
        };
        // Two faces meeting at a corner (a turned box's front and side): the
        // height is the wider face's, whose top edge is level across it; a
        // side face's top edge recedes, so its far end stands higher in the
        // image. Two parts of one face: the higher top.
        let (top, top_line) = if corner {
            (wider.top, wider.top_line)
        } else if b.top < o.top {
            (b.top, b.top_line)
        } else {
            (o.top, o.top_line)
        };
        let partial = o.partial || b.partial;
        // The narrower of two corner faces is the side face: keep where its
        // outer edge stands.
        let side_face = if corner {
            let narrower = if b.right - b.left > o.right - o.left {
                &*o
            } else {
                &b
            };
            let right = narrower.left >= wider.left;
            Some(SideFace {
                column: if right { narrower.right } else { narrower.left },
                right,
            })
        } else {
            wider.side_face
        };
        *o = PixelBox {
            left: wider.left,
            right: wider.right,
            left_line: wider.left_line,
            right_line: wider.right_line,
            top,
            top_line,
            bottom: lower.bottom,
            bottom_line: lower.bottom_line,
            base: lower.base,
            base_at_sides: wider.base_at_sides,
            side_face,
            partial,
            near: lower.near,
            behind: lower.behind,
            doubtful_foot: lower.doubtful_foot,
        };
    }
    out
}

/// The foot of face `wider` at the side it shares with `other` (a turned
/// box's corner), from its base measured at its two ends
/// ([`PixelBox::base_at_sides`]); `None` when they share no side or the base
/// was not measured there.
fn corner_foot(wider: &PixelBox, other: &PixelBox) -> Option<f64> {
    let [left, right] = wider.base_at_sides?;
    if wider.left_line.is_some() && wider.left_line == other.right_line {
        Some(left)
    } else if wider.right_line.is_some() && wider.right_line == other.left_line {
        Some(right)
    } else {
        None
    }
}

/// An opaque object hides what stands behind it: an outline that lies within
/// another's columns and rows, with its foot higher in the image (farther on
/// the floor), cannot be an object behind that one, which would be out of
/// view; it is a marking on the nearer one's face (a label, a printed
/// panel, a crate's ribs). An outline whose own foot is doubtful hides nothing.
fn without_hidden(boxes: Vec<PixelBox>, t: &ObstacleThresholds) -> Vec<PixelBox> {
    let tol = t.side_join_column_px;
    let hidden = |b: &PixelBox, boxes: &[PixelBox]| {
        boxes.iter().any(|o| {
            !o.doubtful_foot
                && b.left >= o.left - tol
                && b.right <= o.right + tol
                && b.top >= o.top - tol
                && b.bottom < o.bottom - t.face_merge_px
        })
    };
    without(boxes, hidden)
}

/// `boxes` less those `drop` picks, each judged against all of them
/// (before any is dropped).
fn without(boxes: Vec<PixelBox>, drop: impl Fn(&PixelBox, &[PixelBox]) -> bool) -> Vec<PixelBox> {
    let keep: Vec<bool> = boxes.iter().map(|b| !drop(b, &boxes)).collect();
    boxes
        .into_iter()
        .zip(keep)
        .filter_map(|(b, k)| k.then_some(b))
        .collect()
}

/// One face split by vertical edges of its own (a printed panel's, a
/// label's, each found as a side) is two outlines side by side, their feet
/// on one row: joined when their feet lie within `face_merge_px` rows, the
/// gap between them is no wider than the wider of the two, and the
/// foot's step runs on across the gap (the strongest step within a profile
/// window of the feet's row, at least half the weaker foot's and
/// `base_step_min`): the face goes on there down to the floor. Two objects
/// side by side show the floor between them, which runs on past their feet's
/// row without a step. Outlines with a foot not their own (near, behind a
/// nearer object) or a side face are left alone.
fn join_split_faces(
    mut boxes: Vec<PixelBox>,
    frame: &RgbImage,
    t: &ObstacleThresholds,
) -> Vec<PixelBox> {
    let strength = |b: &PixelBox| match b.base {
        BaseEvidence::ColourStep { strength } => Some(strength),
        _ => None,
    };
    let plain = |b: &PixelBox| !b.near && !b.behind && !b.partial && b.side_face.is_none();
    boxes.sort_by(|a, b| a.left.total_cmp(&b.left).then(a.right.total_cmp(&b.right)));
    let mut out: Vec<PixelBox> = Vec::new();
    for b in boxes {
        let split = out.iter().rposition(|a| {
            let gap = b.left - a.right;
            let wider = (a.right - a.left).max(b.right - b.left);
            let (Some(sa), Some(sb)) = (strength(a), strength(&b)) else {
                return false;
            };
            if !(plain(a) && plain(&b))
                || (a.bottom - b.bottom).abs() > t.face_merge_px
                || gap <= t.side_join_column_px
                || gap > wider
            {
                return false;
            }
            let foot = 0.5 * (a.bottom + b.bottom);
            let w = t.profile_window_px;
            let min = t.base_step_min.max(0.5 * sa.min(sb));
            Rows::new(frame, a.right, b.left, foot - 3.0 * w, foot + 3.0 * w, t)
                .and_then(|rows| rows.strongest(foot - w, foot + w, min))
                .is_some()
        });
        match split {
            Some(k) => {
                let a = &mut out[k];
                let wider_b = b.right - b.left > a.right - a.left;
                let base_at_sides = a
                    .base_at_sides
                    .zip(b.base_at_sides)
                    .map(|(l, r)| [l[0], r[1]]);
                let joined = PixelBox {
                    left: a.left,
                    right: b.right,
                    top: a.top.min(b.top),
                    bottom: a.bottom.max(b.bottom),
                    left_line: a.left_line,
                    right_line: b.right_line,
                    doubtful_foot: a.doubtful_foot && b.doubtful_foot,
                    base_at_sides,
                    ..if wider_b { b } else { a.clone() }
                };
                *a = joined;
            }
            None => out.push(b),
        }
    }
    out
}

/// Below an object's foot lies the floor, with the object's mirror image
/// and its shadow, each as wide as the object: an outline less than half
/// as wide as an object found, within its columns, whose top is that
/// object's foot row (within `side_tolerance_px`), is a strip of them (the
/// strip between a dark box's reflected side and its shadow's edge), when
/// the object's foot is its own, seen between its sides. (A nearer object
/// standing there would hide that foot: its top would be the far one's
/// foot, found as a nearer object's top, `behind`, which this leaves
/// alone. An outline as wide may be an object whose top meets the foot of
/// a false outline above, its own top face read as a face: kept.)
fn without_below_feet(boxes: Vec<PixelBox>, t: &ObstacleThresholds) -> Vec<PixelBox> {
    let tol = t.side_tolerance_px;
    let below_foot = |b: &PixelBox, boxes: &[PixelBox]| {
        boxes.iter().any(|o| {
            !o.behind
                && !o.near
                && !o.doubtful_foot
                && b.right - b.left < 0.5 * (o.right - o.left)
                && b.left >= o.left - tol
                && b.right <= o.right + tol
                && (b.top - o.bottom).abs() <= tol
        })
    };
    without(boxes, below_foot)
}

fn column(l: &ImageLine) -> f64 {
    0.5 * (l.p1.x + l.p2.x)
}

fn row(l: &ImageLine) -> f64 {
    0.5 * (l.p1.y + l.p2.y)
}

/// Indices of the kept obstacle lines of one orientation.
fn kept_obstacle_lines(lines: &[ClassifiedLine], o: Orientation) -> Vec<usize> {
    (0..lines.len())
        .filter(|&i| lines[i].kept() && lines[i].line.orientation == o && lines[i].obstacle)
        .collect()
}

/// The sides: kept vertical obstacle lines, collinear fragments joined,
/// sorted left to right; only those reaching the visible floor.
fn sides(lines: &[ClassifiedLine], t: &ObstacleThresholds, ev: &Evidence<'_>) -> Vec<Side> {
    let mut v = kept_obstacle_lines(lines, Orientation::Vertical);
    v.sort_by(|&a, &b| {
        lines[a]
            .line
            .top_y()
            .total_cmp(&lines[b].line.top_y())
            .then(a.cmp(&b))
    });
    let mut sides: Vec<Side> = Vec::new();
    for i in v {
        let l = &lines[i].line;
        let (x, top, bottom) = (column(l), l.top_y(), l.bottom_y());
        // Join the side above this piece when it is in line and the gap is
        // small next to the side's length.
        let join = sides.iter().position(|s| {
            let gap = top - s.bottom;
            // Overlapping pieces (one side found twice) join too.
            (s.x - x).abs() <= t.side_join_column_px
                && gap >= -(bottom - top).min(s.bottom - s.top)
                && gap <= t.side_join_gap_max * (bottom - s.top)
        });
        match join {
            Some(k) => {
                let s = &mut sides[k];
                let (la, lb) = (s.bottom - s.top, bottom - top);
                s.x = (s.x * la + x * lb) / (la + lb).max(1e-9);
                s.bottom = s.bottom.max(bottom);
                s.top = s.top.min(top);
                s.lines.push(i);
                s.piece_tops.push(top);
            }
            None => sides.push(Side::of_line(x, (top, bottom), i)),
        }
    }
    // A near obstacle's sides run down out of view. Its vertical edges are
    // short in view below its top face, and the line finder may fit one line
    // over a side edge of the top face (receding, slanted) and the vertical
    // edge below it: a line within `near_side_max_deg` of vertical that
    // reaches the bottom border is a side too, at its lower end's column.
    if let Some(h) = ev.frame.map(|f| f.height() as f64) {
        // At the bottom of the frame as taken: through the lens (a barrel
        // lens bows the bottom border of the ideal image outward, a
        // pincushion one inward).
        let reaches = |x: f64, y: f64| {
            let y = ev.camera.map_or(y, |c| c.distort(x, y).1);
            y >= h - t.side_tolerance_px
        };
        for s in &mut sides {
            s.to_bottom = reaches(s.x, s.bottom);
        }
        let slant_max = t.near_side_max_deg.to_radians().tan();
        for (i, c) in lines.iter().enumerate() {
            let l = &c.line;
            if !(c.kept() && c.obstacle && l.orientation == Orientation::Diagonal) {
                continue;
            }
            let (lower, upper) = if l.p1.y >= l.p2.y {
                (l.p1, l.p2)
            } else {
                (l.p2, l.p1)
            };
            let dy = lower.y - upper.y;
            if !reaches(lower.x, lower.y) || dy <= 0.0 || (lower.x - upper.x).abs() > slant_max * dy
            {
                continue;
            }
            if sides
                .iter()
                .any(|s| s.to_bottom && (s.x - lower.x).abs() <= t.side_join_column_px)
            {
                continue;
            }
            sides.push(Side {
                x: lower.x,
                top: upper.y,
                bottom: lower.y,
                lines: vec![i],
                piece_tops: vec![upper.y],
                border: false,
                to_bottom: true,
                slanted: true,
            });
        }
    }
    if let Some(f) = ev.floor {
        sides.retain(|s| f.contains(s.x, s.bottom, t.floor_margin_px));
    }
    sides.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.lines[0].cmp(&b.lines[0])));
    sides
}

/// Kept horizontal obstacle lines sorted bottom to top; ties by column, then index.
fn sorted_horizontals(lines: &[ClassifiedLine]) -> Vec<usize> {
    let mut h = kept_obstacle_lines(lines, Orientation::Horizontal);
    h.sort_by(|&a, &b| {
        row(&lines[b].line)
            .total_cmp(&row(&lines[a].line))
            .then(column(&lines[a].line).total_cmp(&column(&lines[b].line)))
            .then(a.cmp(&b))
    });
    h
}

/// The column of a box's left (`hand` < 0) or right edge: the first sharp
/// colour step across the face's rows, walking out from the face's inside
/// over `side_tolerance_px` either side of the line found there.
fn face_edge(
    frame: &RgbImage,
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    hand: f64,
    t: &ObstacleThresholds,
) -> Option<f64> {
    let x = if hand < 0.0 { left } else { right };
    let margin = (t.face_rows_margin * (bottom - top)).max(t.profile_window_px);
    let (y0, y1) = ((top + margin).ceil(), (bottom - margin).floor());
    let half = 0.5 * (right - left);
    let reach = t.side_tolerance_px.min(half);
    let (x0, x1) = (
        (x - reach).floor().max(0.0),
        (x + reach).ceil().min(frame.width() as f64),
    );
    let w = t.profile_window_px.max(1.0) as usize;
    // Sanity: two rows at least, and room for a step's window either side.
    if y1 - y0 < 2.0 || x1 - x0 < (2 * w + 1) as f64 {
        return None;
    }
    let cols = column_means(frame, x0 as usize, x1 as usize, y0 as usize, y1 as usize);
    let steps = Steps::new(&cols, w);
    let strengths = steps.strengths();
    if strengths.is_empty() {
        return None;
    }
    let n = cols.len();
    // Boundaries from the face's inside outward; the first sharp one, at its
    // peak within a window outward (a blurred edge rises over a few columns),
    // located on the raw steps as the base and top are.
    let ks: Vec<usize> = if hand < 0.0 {
        (w..=n - w).rev().collect()
    } else {
        (w..=n - w).collect()
    };
    let k = ks
        .into_iter()
        .find(|&k| strengths[k - w] >= t.base_step_min)?;
    let (lo, hi) = if hand < 0.0 {
        (k.saturating_sub(2 * w), k)
    } else {
        (k, k + 2 * w)
    };
    steps.strongest(lo, hi).map(|s| x0 + s.at)
}

/// The first sharp colour step across rows `y0 .. y1`, walking from column
/// `start` toward the image border on `hand`'s side (> 0: right): the
/// first boundary whose strength reaches `base_step_min`, at the strongest
/// step within a window beyond it. `None` when there is none before the
/// border.
///
/// The answer is the one a profile from `start` to the border gives, but
/// the profile is taken over a span that doubles until the answer no longer
/// depends on where the span ends (a boundary's strength depends on the
/// samples two windows either side of it), so the cost follows the distance
/// to the edge rather than to the border (most of `isolate`'s time on
/// photoreal frames went to profiles across the whole frame).
fn first_edge_outward(
    frame: &RgbImage,
    start: f64,
    hand: f64,
    (y0, y1): (usize, usize),
    w: usize,
    t: &ObstacleThresholds,
) -> Option<f64> {
    let width = frame.width() as usize;
    let sharp = |s: &[f64], k: usize| s[k - w] >= t.base_step_min;
    // The last of the strongest in `span` (as `max_by` picks).
    let peak = |s: &[f64], span: std::ops::RangeInclusive<usize>| {
        span.max_by(|&p, &q| s[p - w].total_cmp(&s[q - w]))
    };
    // Columns `[a, b)` of the profile to the border: `[start, width)` on
    // the right, `[0, ceil(start))` on the left.
    let (a, b) = if hand > 0.0 {
        (start as usize, width)
    } else {
        (0, (start.ceil() as usize).min(width))
    };
    let total = b.saturating_sub(a);
    // The first span only sets the cost, never the answer (see above).
    let mut span = (16 * w).max(64);
    loop {
        let len = span.min(total);
        if len < 2 * w {
            return None;
        }
        let whole = len == total;
        if hand > 0.0 {
            let cols = column_means(frame, a, a + len, y0, y1);
            let steps = Steps::new(&cols, w);
            let s = steps.strengths();
            // Boundaries whose strength a longer profile would not change.
            let exact = if whole {
                len - w
            } else {
                len.saturating_sub(2 * w)
            };
            if let Some(k) = (w..=exact).find(|&k| sharp(s, k)) {
                let hi = (k + 2 * w).min(total - w);
                if hi <= exact {
                    return peak(s, k..=hi).map(|k| start.floor() + k as f64);
                }
            } else if whole {
                return None;
            }
        } else {
            // Profile columns `[o, b)`; index `k` here is `o + k` in the
            // profile from column 0.
            let o = b - len;
            let cols = column_means(frame, o, b, y0, y1);
            let steps = Steps::new(&cols, w);
            let s = steps.strengths();
            let exact = if o == 0 { w } else { 2 * w };
            if let Some(k) = (exact..=len - w).rev().find(|&k| sharp(s, k)) {
                let lo = (o + k).saturating_sub(2 * w).max(w);
                if lo >= o + exact {
                    return peak(s, lo - o..=k).map(|k| (o + k) as f64);
                }
            } else if whole {
                return None;
            }
        }
        span *= 2;
    }
}

/// The other side of a box one of whose sides is `side`, searched in the
/// frame on its right (`hand` > 0) or left: the box's top and base from a
/// narrow strip just inside it, then the first sharp colour step across the
/// rows of the face. The image border when the face runs out of view.
fn other_side(
    frame: &RgbImage,
    side: &Side,
    hand: f64,
    horizon_row: f64,
    t: &ObstacleThresholds,
) -> Option<Side> {
    let width = frame.width() as f64;
    let strip = t
        .side_separation_min_px
        .max(t.side_strip_windows * t.profile_window_px);
    let inner = side.x + hand * (t.profile_inset_px + strip);
    let (a, b) = if hand > 0.0 {
        (side.x, inner)
    } else {
        (inner, side.x)
    };
    if a < 0.0 || b > width {
        return None;
    }
    // The side's line may begin below the face's top: where the edge ran
    // against something of the face's own shade (a baseboard behind the
    // box), the line finder saw no edge. The strip just inside the side is
    // the face all the way up, so with no step where the line begins, the
    // face's top is the first step above it, within the side's own length
    // (a box is not hidden along more of its side than is seen). Only where
    // the background changes where the line begins (a step there in as wide
    // a strip just outside the side): that change is what made the edge
    // visible, not the object's own top. And only below the horizon, where
    // what stands behind a box's side is the floor or a wall's foot, whose
    // baseboard ends in such a change; above it a wall's features (a door
    // frame's trim) run along a side's column and begin anywhere.
    let reach = side.bottom - side.top;
    let (oa, ob) = if hand > 0.0 {
        (2.0 * side.x - inner, side.x)
    } else {
        (side.x, 2.0 * side.x - inner)
    };
    let background_changes = || {
        let y = (
            side.top - t.side_tolerance_px,
            side.top + t.side_tolerance_px,
        );
        Rows::new(frame, oa, ob, y.0, y.1, t)
            .and_then(|o| o.strongest(y.0, y.1, t.base_step_min))
            .is_some()
    };
    let rows_from = |y0: f64| Rows::new(frame, a, b, y0, side.bottom + t.side_tolerance_px, t);
    let at_line = rows_from(side.top - t.side_tolerance_px)?;
    let tops = at_line.tops(side.piece_tops.iter().copied(), f64::INFINITY, t);
    let (rows, tops) = if tops.is_empty() {
        if side.top <= horizon_row || oa < 0.0 || ob > width || !background_changes() {
            return None;
        }
        let rows = rows_from(side.top - t.side_tolerance_px - reach)?;
        let (top, _) = *rows
            .steps(side.top - reach, side.top, t.base_step_min)
            .last()?;
        (rows, vec![top])
    } else {
        (at_line, tops)
    };
    // Past the top face's band (`top_face_band` of the side's height, as in
    // `complete`): its front edge is no base.
    let base_under = |top: f64| {
        rows.first(
            top + t.top_gap_min_px.max(t.top_face_band * (side.bottom - top)),
            side.bottom + t.side_tolerance_px,
            t.base_step_min,
        )
        .map(|(base, _)| (top, base))
    };
    // Each piece top with a step, lowest first, as `face_rows` tries them: a
    // piece may begin at the face's foot (the edge of its reflection, where
    // the line finder broke the side), and no base lies under that one.
    let (top, base) = tops.iter().find_map(|&top| base_under(top))?;
    // The face's rows, clear of the top's and the base's blur.
    let margin = (t.face_rows_margin * (base - top)).max(t.profile_window_px);
    let (y0, y1) = ((top + margin).ceil(), (base - margin).floor());
    // Sanity, as in `face_edge`.
    if y1 - y0 < 2.0 {
        return None;
    }
    let w = t.profile_window_px.max(1.0) as usize;
    let start = side.x + hand * (t.profile_inset_px + t.side_separation_min_px);
    let (x0, x1) = if hand > 0.0 {
        (start, width)
    } else {
        (0.0, start)
    };
    if x0 < 0.0 || x1 - x0 < (2 * w) as f64 {
        return None;
    }
    let x = match first_edge_outward(frame, start, hand, (y0 as usize, y1 as usize), w, t) {
        Some(x) => x,
        // No edge before the border: the box runs out of view.
        None => {
            return Some(Side {
                x: if hand > 0.0 { width } else { 0.0 },
                top,
                bottom: base + t.side_tolerance_px,
                lines: vec![],
                piece_tops: vec![top],
                border: true,
                to_bottom: false,
                slanted: false,
            });
        }
    };
    Some(Side {
        x,
        top,
        bottom: base,
        lines: vec![],
        piece_tops: vec![top],
        border: false,
        to_bottom: false,
        slanted: false,
    })
}

/// [`PixelBox::base_at_sides`]: the first colour step within
/// `side_tolerance_px` of `bottom` under the left and the right end part of
/// the face split into `base_slant_parts` (thirds as shipped; the base was
/// found the same way across the whole face: the first step, not the
/// strongest, because of the floor's reflection), and the line through the
/// two extrapolated to the sides.
fn base_at_sides(
    frame: &RgbImage,
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    t: &ObstacleThresholds,
) -> Option<[f64; 2]> {
    // At least two parts (validated; guarded as the windows are).
    let parts = t.base_slant_parts.max(2) as f64;
    let part = (right - left) / parts;
    // Sanity: never above the middle of the box.
    let band = t.side_tolerance_px.min(0.5 * (bottom - top));
    let at = |a: f64, b: f64| {
        Rows::new(frame, a, b, bottom - band, bottom + band, t)?
            .first(bottom - band, bottom + band, t.base_step_min)
            .map(|(y, _)| y)
    };
    let (yl, yr) = (at(left, left + part)?, at(right - part, right)?);
    // The end parts' centres are `parts - 1` parts apart, half a part in from the sides.
    let slope = (yr - yl) / ((parts - 1.0) * part);
    Some([yl - slope * 0.5 * part, yr + slope * 0.5 * part])
}

fn spans(h: &ImageLine, left: f64, right: f64, tol: f64) -> bool {
    let (a, b) = if h.p1.x <= h.p2.x {
        (h.p1.x, h.p2.x)
    } else {
        (h.p2.x, h.p1.x)
    };
    (a - left).abs() <= tol && (right - b).abs() <= tol
}

/// A pair's face as the search for its top and foot reads it.
#[derive(Clone, Copy)]
struct PairFace<'a> {
    frame: &'a RgbImage,
    /// The frame's row profile between the sides.
    rows: &'a Rows,
    lines: &'a [ClassifiedLine],
    /// The vertical lines' indices (for nearer objects in front).
    verticals: &'a [usize],
    /// The left and the right side.
    sides: (&'a Side, &'a Side),
    /// The rows a foot may lie in, `lo .. hi`.
    foot_rows: (f64, f64),
    /// The rows of horizontal image lines across at least half the face,
    /// where its top edge may be: only in `complete`'s retry below the
    /// model seen through an outline (empty otherwise).
    top_lines: &'a [f64],
}

impl PairFace<'_> {
    /// Does a nearer object's side stand in front of the foot at row `y`
    /// of the face from `top` between columns `cols` ([`in_front`])?
    fn nearer_top(&self, cols: (f64, f64), (top, y): (f64, f64), t: &ObstacleThresholds) -> bool {
        let (lines, sides) = (self.lines, self.sides);
        !in_front(
            lines,
            self.verticals,
            Some(self.frame),
            sides,
            cols,
            (top, y),
            t,
        )
        .is_empty()
    }
}

/// The top and the foot of the face between sides `l` and `r` in the
/// frame's row profile `rows` (`lo .. hi`: where a foot may lie), and its
/// step's strength, leaving the candidate feet tested in `bases`.
///
/// Tops are the sides' piece tops that have a colour step (a piece above
/// the box's own top is a collinear line of something behind it). Each is
/// tried from the lowest up, with the candidate feet below it
/// ([`base::choose`]): the lowest top under which some foot is plausible
/// wins. A piece may begin below the face's own top (the edge of its
/// reflection at the foot): then no foot under it is plausible, and a higher
/// top is tried. Failing every top, the lowest, with its fallback foot, for
/// the consistency tests of [`complete`] to judge.
fn face_rows(
    face: &PairFace<'_>,
    t: &ObstacleThresholds,
    ev: &Evidence<'_>,
    bases: &mut Vec<BaseHypothesis>,
) -> Result<FaceRows, Fail> {
    let PairFace {
        frame,
        rows,
        sides: (l, r),
        foot_rows: (lo, hi),
        top_lines,
        ..
    } = *face;
    let (left, right) = (l.x, r.x);
    // Where a side's line begins, or (in `complete`'s retry) a line runs
    // across the face.
    let tops = candidate_tops(rows, (l, r), top_lines, hi, t);
    // No colour step where a side begins: the two lines bound no face
    // (the gap between two boxes, a box's side and a door edge behind it).
    if tops.is_empty() {
        return Err(Fail::Rejected(PairRejection::NoTopStep));
    }
    let lines_both = !l.lines.is_empty() && !r.lines.is_empty();
    let fallback = foot_under_tops(face, &tops, t, ev);
    // Both sides run down out of view and no foot in view is consistent:
    // the foot is below the image, nearer than its bottom row's floor.
    let near = l.to_bottom
        && r.to_bottom
        && fallback.as_ref().is_none_or(|f| !f.1.consistent)
        && NearSide::object_sides(frame, (l, r), tops[0], t, ev);
    if near {
        if let Some((_, choice)) = fallback {
            *bases = choice.hypotheses;
        }
        return Ok(FaceRows {
            top: tops[0],
            bottom: frame.height() as f64,
            base: BaseEvidence::OutOfView,
        });
    }
    // Where both sides end between rows `lo .. hi` under `top`, with no
    // step to speak of (`base::where_sides_end`), the sides sharp object
    // edges above it (as a near object's must be).
    let sharp_min = sharp_min(t, ev);
    let sides_end = |top: f64, (lo, hi): (f64, f64)| {
        let lo = lo.max(top + t.top_gap_min_px);
        let edges = SideEdges::measure(
            frame,
            Some(l.x),
            Some(r.x),
            top,
            hi + 0.5 * (hi - top) + t.profile_window_px + t.side_end_rows_max_px + 1.0,
        );
        let nearer_top = |y: f64| face.nearer_top((left, right), (top, y), t);
        let face = base::Face {
            frame,
            left,
            floor: ev.floor,
            right,
            top,
            // With no step, each side must end there: neither may run on
            // past the mirror image's reach (the lower end, not the higher).
            line_ends: Some(l.bottom.max(r.bottom)),
            edges: &edges,
            camera: ev.camera,
            nearer_top: &nearer_top,
        };
        let foot = base::where_sides_end(&face, rows, (lo, hi), t)?;
        let margin = (t.face_rows_margin * (foot.y - top)).max(t.profile_window_px);
        let face_rows = (top + margin, foot.y - t.profile_window_px);
        let sharp = |s: &Side| {
            base::edge_sharpness(frame, s.x, t.side_tolerance_px, face_rows, t.side_edge_min)
                .is_some_and(|v| v >= sharp_min)
        };
        (sharp(l) && sharp(r)).then_some(foot)
    };
    let found = |top: f64,
                 foot: base::BaseHypothesis,
                 prior: Option<base::BaseChoice>,
                 bases: &mut Vec<BaseHypothesis>| {
        if let Some(choice) = prior {
            *bases = choice.hypotheses;
            bases.iter_mut().for_each(|h| h.chosen = false);
        }
        bases.push(foot);
        Ok(FaceRows {
            top,
            bottom: foot.y,
            base: BaseEvidence::ColourStep {
                strength: foot.strength,
            },
        })
    };
    // No step is a consistent foot, and the sides are image lines (edges the
    // line finder saw along the face, not steps the profile search found):
    // where they both end is the foot.
    if fallback.as_ref().is_none_or(|f| !f.1.consistent) && lines_both {
        for &top in &tops {
            if let Some(foot) = sides_end(top, (lo, hi)) {
                return found(top, foot, fallback.map(|f| f.1), bases);
            }
        }
    }
    // A consistent step whose face holds, low down, the object's own mirror
    // image (a dark face over its dark reflection: the step taken is where
    // the reflection meets the lit floor): both sides end higher up, and
    // below that row they are blurred next to above it (`below_mirror`'s
    // test), over no more rows than the object is tall.
    if let Some((top, choice)) = &fallback
        && choice.consistent
        && lines_both
        && let Some(y) = choice
            .hypotheses
            .iter()
            .find(|h| h.chosen && !h.nearer_top)
            .map(|h| h.y)
        && let Some(foot) = sides_end(*top, (lo, y - 2.0 * t.profile_window_px))
        && y - foot.y <= foot.y - top
        && mirror_between(frame, (l, r), (*top, foot.y, [y, y]), t)
    {
        let top = *top;
        return found(top, foot, fallback.map(|f| f.1), bases);
    }
    let Some((top, choice)) = fallback else {
        return Err(Fail::Rejected(PairRejection::NoBaseStep));
    };
    *bases = choice.hypotheses;
    match choice.pick {
        Some((bottom, strength)) => Ok(FaceRows {
            top,
            bottom,
            base: BaseEvidence::ColourStep { strength },
        }),
        None => Err(Fail::Rejected(PairRejection::NoBaseStep)),
    }
}

/// A pair's candidate tops, lowest first ([`Rows::tops`]): where a side's
/// line begins or (in `complete`'s retries) a line runs across the face
/// (`top_lines`), with a colour step there. A line across the face where a
/// side's line begins is its top edge even where the profile's step is
/// faint (a light-grey face against the lit floor beyond it): two cues
/// agree on the row.
fn candidate_tops(
    rows: &Rows,
    (l, r): (&Side, &Side),
    top_lines: &[f64],
    hi: f64,
    t: &ObstacleThresholds,
) -> Vec<f64> {
    let starts = || l.piece_tops.iter().chain(&r.piece_tops);
    let mut tops = rows.tops(starts().chain(top_lines).copied(), hi, t);
    let tol = t.side_tolerance_px;
    for &y in top_lines {
        let at_a_start = starts().any(|&p| (p - y).abs() <= tol);
        if at_a_start && y + t.top_gap_min_px < hi && tops.iter().all(|&u| (u - y).abs() > tol) {
            tops.push(y);
        }
    }
    tops.sort_by(|a, b| b.total_cmp(a));
    tops
}

/// [`face_rows`]' search over the candidate tops, lowest first: each top's
/// candidate feet ([`base::choose`]), until a top with a consistent or a
/// plausible foot; the first consistent choice, or the first top's, as the
/// fallback.
fn foot_under_tops(
    face: &PairFace<'_>,
    tops: &[f64],
    t: &ObstacleThresholds,
    ev: &Evidence<'_>,
) -> Option<(f64, base::BaseChoice)> {
    let PairFace {
        frame,
        rows,
        sides: (l, r),
        foot_rows: (lo, hi),
        ..
    } = *face;
    let (left, right) = (l.x, r.x);
    let lines_both = !l.lines.is_empty() && !r.lines.is_empty();
    let mut fallback: Option<(f64, base::BaseChoice)> = None;
    for &top in tops {
        if below_mirror(frame, (l, r), tops, top, t) {
            continue;
        }
        // Every step below the top is a hypothesis for the foot (see
        // `super::base`): a face's own edges (a label, tape, a crate's
        // ribs) come first, and on a glossy floor the reflection below
        // holds steps stronger than the contact line.
        let steps = rows.steps(lo.max(top + t.top_gap_min_px), hi, t.base_step_min);
        let Some(last) = steps.last() else {
            continue;
        };
        let edges = SideEdges::measure(
            frame,
            (!l.border).then_some(l.x),
            (!r.border).then_some(r.x),
            top,
            last.0 + t.profile_window_px + t.side_end_rows_max_px + 1.0,
        );
        let nearer_top = |y: f64| face.nearer_top((left, right), (top, y), t);
        let face = base::Face {
            frame,
            left,
            floor: ev.floor,
            right,
            top,
            line_ends: lines_both.then(|| l.bottom.min(r.bottom)),
            edges: &edges,
            camera: ev.camera,
            nearer_top: &nearer_top,
        };
        let choice = base::choose(&steps, &face, t);
        // A higher top only when no foot under this one is plausible at all.
        let done = choice.consistent || choice.hypotheses.iter().any(|h| h.plausible());
        if fallback.is_none() || choice.consistent {
            fallback = Some((top, choice));
        }
        if done {
            break;
        }
    }
    fallback
}

/// How sharp a near object's sides must be: as sharp as the frame's own
/// physical edges, or nearly. (An ideal step has sharpness 1; a thin dark
/// trim along an edge, as a door frame has, reads above it.)
fn sharp_min(t: &ObstacleThresholds, ev: &Evidence<'_>) -> f64 {
    ev.edge_sharpness.map_or(t.near_side_sharpness_min, |r| {
        (t.near_side_sharpness_share * r.min(1.0)).max(t.near_side_sharpness_min)
    })
}

/// How side `s` of a near pair reads below the face's top `top` (over its
/// lower half, the vertical edge below a top face). See [`face_rows`] on
/// near objects.
#[derive(Clone, Copy, Debug, PartialEq)]
enum NearSide {
    /// A step as sharp as the frame's object edges: an object's side.
    Sharp,
    /// A step in colour alone: its luma contrast is under `side_edge_min`
    /// while a channel's is not. The sharpness test is there to tell an
    /// object's edge from a shadow's or a reflected light's, and those are
    /// edges in luminance; a colour edge is neither, and its sharpness says
    /// little: a frame decoded from a JPEG holds its colour at half
    /// resolution, which spreads a colour step over about 4 px whatever the
    /// optics (an ideal one reads about 0.7, `base`'s test), and a low
    /// contrast's coarser quantization spreads it more.
    Colour,
    /// Blurred, no step, or nothing to read: not an object's side.
    Not,
}

impl NearSide {
    /// Do two sides read as a near object's? Both sharp, or one sharp and
    /// the other a colour edge: a pair of colour edges alone (an object of
    /// the floor's very luminance) is left to the other cues.
    fn both_object_edges(a: NearSide, b: NearSide) -> bool {
        use NearSide::{Colour, Sharp};
        matches!((a, b), (Sharp, Sharp) | (Sharp, Colour) | (Colour, Sharp))
    }

    /// Are sides `l` and `r` below the face's top `top` a near object's
    /// ([`NearSide::both_object_edges`] of each one's [`near_side`])? An
    /// object's sides are edges as sharp as the optics; the edges of a
    /// light's reflection or a shadow running down the floor are blurred by
    /// the floor's roughness or the penumbra. The side's column is a line's
    /// (a slanted one's lower end): the edge lies within `side_tolerance_px`
    /// of it. As sharp as the frame's own physical edges, or nearly (an
    /// ideal step has sharpness 1; a thin dark trim along an edge, as a door
    /// frame has, reads above it).
    fn object_sides(
        frame: &RgbImage,
        (l, r): (&Side, &Side),
        top: f64,
        t: &ObstacleThresholds,
        ev: &Evidence<'_>,
    ) -> bool {
        let sharp_min = sharp_min(t, ev);
        let read = |s: &Side| near_side(frame, s, top, sharp_min, t);
        NearSide::both_object_edges(read(l), read(r))
    }
}

fn near_side(
    frame: &RgbImage,
    s: &Side,
    top: f64,
    sharp_min: f64,
    t: &ObstacleThresholds,
) -> NearSide {
    let rows = (0.5 * (s.top.max(top) + s.bottom), s.bottom);
    let (reach, min) = (t.side_tolerance_px, t.side_edge_min);
    let Some(sharpness) = base::object_edge_sharpness(frame, s.x, reach, rows, min) else {
        return NearSide::Not;
    };
    // A step rather than a line along the side or shading across it.
    match base::step_share(frame, s.x, reach, rows, min) {
        Some(v) if v < t.near_side_step_share_min => NearSide::Not,
        _ if sharpness >= sharp_min => NearSide::Sharp,
        // A colour edge must show its step: a share read, not just none against it.
        Some(_) if base::colour_edge(frame, s.x, reach, rows, min) => NearSide::Colour,
        _ => NearSide::Not,
    }
}

/// Is `top`, one of a pair's candidate tops with another above it, the foot
/// of the object above with its mirror image in a glossy floor below? Both
/// sides (image lines) then run on from the object into the image, and the
/// piece below holds a face-like band with a step at each end, but the
/// floor's roughness blurs what it mirrors: below this top both sides are
/// less sharp ([`base::edge_sharpness`]) than `near_side_sharpness_share`
/// of what they are above it, over at most the height above (a mirror image
/// is no taller than the object). A box's sides under a collinear edge of
/// something behind it are object edges as sharp as that edge; one
/// blurred side alone is a shadow's or a background's edge.
fn below_mirror(
    frame: &RgbImage,
    (l, r): (&Side, &Side),
    tops: &[f64],
    top: f64,
    t: &ObstacleThresholds,
) -> bool {
    let Some(higher) = tops
        .iter()
        .copied()
        .filter(|&u| u < top - t.top_gap_min_px)
        .max_by(f64::total_cmp)
    else {
        return false;
    };
    let below = |s: &Side| (2.0 * top - higher).min(s.bottom);
    !l.lines.is_empty()
        && !r.lines.is_empty()
        && mirror_between(frame, (l, r), (higher, top, [below(l), below(r)]), t)
}

/// Are both sides blurred over rows `foot .. below` (each side's own end
/// row, left then right) next to `top .. foot` (less sharp than
/// `near_side_sharpness_share` of it, as in [`below_mirror`]): the mirror
/// image of the face above `foot`?
fn mirror_between(
    frame: &RgbImage,
    (l, r): (&Side, &Side),
    (top, foot, below): (f64, f64, [f64; 2]),
    t: &ObstacleThresholds,
) -> bool {
    let gap = t.profile_window_px;
    let blurred = |s: &Side, below: f64| {
        let sharpness =
            |rows| base::edge_sharpness(frame, s.x, t.side_tolerance_px, rows, t.side_edge_min);
        match (
            sharpness((top + gap, foot - gap)),
            sharpness((foot + gap, below - gap)),
        ) {
            (Some(a), Some(b)) => b < t.near_side_sharpness_share * a,
            _ => false,
        }
    };
    blurred(l, below[0]) && blurred(r, below[1])
}

/// A face's top and foot rows, and how the foot was found.
struct FaceRows {
    top: f64,
    bottom: f64,
    base: BaseEvidence,
}

/// Complete a box from two sides: base, top, and the consistency tests.
/// `Err(Fail::Rejected)`: no outline at all (the sides are not a box);
/// `Err(Fail::Unranged)`: an outline that is not a consistent obstacle.
fn complete(
    lines: &[ClassifiedLine],
    l: &Side,
    r: &Side,
    (horizontals, verticals): (&[usize], &[usize]),
    t: &ObstacleThresholds,
    ev: &Evidence<'_>,
) -> (Result<PixelBox, Fail>, Vec<BaseHypothesis>) {
    let mut bases = Vec::new();
    let res = complete_with(
        lines,
        l,
        r,
        (horizontals, verticals, &[]),
        t,
        ev,
        &mut bases,
    );
    // The model seen through an outline whose top was set where a side's
    // line begins far up (a collinear edge behind joined to it): a face
    // before a background as light as itself (a white box before a lit
    // wall) shows its sides as lines only low down, against the floor, and
    // its top edge as a horizontal line across it. Again below the model
    // lines seen, with those lines (and only those) as tops.
    if let Err(Fail::Unranged(u)) = &res
        && u.reason == UnrangedReason::ModelSeenThrough
        && let Some(below) = seen_through_below(lines, &u.pixel_box, t)
    {
        // Only a line across the face is its top here: where a side's line
        // begins below the model seen may be anything's (the floor between
        // an object's side and an edge far behind has both).
        let cut = |s: &Side| Side {
            top: s.top.max(below),
            piece_tops: Vec::new(),
            ..s.clone()
        };
        let (l2, r2) = (cut(l), cut(r));
        let across: Vec<f64> = rows_across(lines, horizontals, (l, r))
            .filter(|&y| y >= below)
            .collect();
        let mut retried = Vec::new();
        let hv = (horizontals, verticals, across.as_slice());
        let again = complete_with(lines, &l2, &r2, hv, t, ev, &mut retried);
        if again.is_ok() {
            return (again, retried);
        }
    }
    // No colour step where either side's line begins, and a horizontal line
    // across the face there or above: a face as light as what stands behind
    // its upper part (a light-grey box before the far floor's lit stretch)
    // shows its sides as lines only lower down, or its top's step too faint
    // for the profile, and its top edge as that line. Again with the sides reaching up to it, and those lines (and
    // only those) as tops: each no higher above the sides' lines than they
    // are long (a face the line finder saw less than half of is not
    // completed from a line above it), and the face's foot one that passes
    // every test (no fallback: inside a plastic crate, a rib's line above
    // two bars makes a face of neither). Neither side may be a thin line on
    // one surface (a stroke) rather than an edge between two.
    if let Err(Fail::Rejected(PairRejection::NoTopStep)) = &res
        && !l.lines.is_empty()
        && !r.lines.is_empty()
        && ev.frame.is_some_and(|f| sides_not_thin_lines(f, (l, r), t))
    {
        let begins = l.top.min(r.top);
        let reach = (l.bottom - l.top).min(r.bottom - r.top);
        let above: Vec<f64> = rows_across(lines, horizontals, (l, r))
            .filter(|&y| y <= begins + t.side_tolerance_px && y >= begins - reach)
            .collect();
        if let Some(&highest) = above.iter().min_by(|a, b| a.total_cmp(b)) {
            // The sides' own starts stay as piece tops: they showed no step,
            // but a line across at one is the top ([`face_rows`]).
            let up = |s: &Side| Side {
                top: highest.min(s.top),
                piece_tops: vec![s.top],
                ..s.clone()
            };
            let (l2, r2) = (up(l), up(r));
            let mut retried = Vec::new();
            let hv = (horizontals, verticals, above.as_slice());
            let again = complete_with(lines, &l2, &r2, hv, t, ev, &mut retried);
            if again.is_ok() && retried.iter().any(|h| h.chosen && h.consistent()) {
                return (again, retried);
            }
        }
    }
    (res, bases)
}

/// Is neither side, over its lines' rows, a thin line on one surface (a
/// stroke, a seam: [`base::thin_line`])? A side too faint to tell passes.
fn sides_not_thin_lines(frame: &RgbImage, (l, r): (&Side, &Side), t: &ObstacleThresholds) -> bool {
    [l, r].iter().all(|s| {
        let rows = (s.top, s.bottom);
        !base::thin_line(frame, s.x, t.side_tolerance_px, rows, t.side_edge_min)
    })
}

/// The rows of the horizontal image lines (`horizontals`) that run across
/// at least half the face between sides `l` and `r`: where its top edge may be.
fn rows_across<'a>(
    lines: &'a [ClassifiedLine],
    horizontals: &'a [usize],
    (l, r): (&Side, &Side),
) -> impl Iterator<Item = f64> + 'a {
    let (left, right) = (l.x, r.x);
    horizontals
        .iter()
        .map(|&h| &lines[h].line)
        .filter(move |v| {
            let (a, b) = (v.p1.x.min(v.p2.x), v.p1.x.max(v.p2.x));
            b.min(right) - a.max(left) >= 0.5 * (right - left)
        })
        .map(row)
}

/// The lowest row reached by any model-explained image line inside `b`
/// (the same inside as `ranged`'s seen-through test, but lines of any
/// length there: the retry's face must begin below all of them), plus a
/// line snap; `None` when there is none or it leaves no room above the
/// foot.
fn seen_through_below(
    lines: &[ClassifiedLine],
    b: &PixelBox,
    t: &ObstacleThresholds,
) -> Option<f64> {
    let interior = interior(b.left, b.right, b.top, b.bottom, t);
    let y = lines
        .iter()
        .filter(|c| {
            matches!(c.fate, super::classify::Fate::Matched { .. })
                && length_inside(&c.line, &interior) > 0.0
        })
        .map(|c| c.line.p1.y.max(c.line.p2.y).min(interior.bottom))
        .fold(f64::NEG_INFINITY, f64::max);
    let below = y + t.line_snap_px;
    (y.is_finite() && below + t.top_gap_min_px < b.bottom).then_some(below)
}

/// An outline's top and foot rows, the horizontal lines (if any) they lie
/// along, and what shows the foot.
struct OutlineRows {
    bottom: f64,
    top: f64,
    bottom_line: Option<usize>,
    top_line: Option<usize>,
    base: BaseEvidence,
}

/// The rows of a pair's outline from the frame: its top and its foot
/// ([`face_rows`]), the top moved down to the front top edge when the box's
/// top face shows, and each snapped to a horizontal image line along it;
/// with the lines they were snapped to and the foot's evidence.
fn outline_rows_in_frame(
    frame: &RgbImage,
    (lines, verticals, spanning, across): (&[ClassifiedLine], &[usize], &[usize], &[f64]),
    (l, r): (&Side, &Side),
    (upper, lo, hi): (f64, f64, f64),
    t: &ObstacleThresholds,
    ev: &Evidence<'_>,
    bases: &mut Vec<BaseHypothesis>,
) -> Result<OutlineRows, Fail> {
    let (left, right) = (l.x, r.x);
    let line_near = |y: f64| {
        spanning
            .iter()
            .copied()
            .filter(|&h| (row(&lines[h].line) - y).abs() <= t.line_snap_px)
            .min_by(|&a, &b| {
                (row(&lines[a].line) - y)
                    .abs()
                    .total_cmp(&(row(&lines[b].line) - y).abs())
            })
    };
    let Some(rows) = Rows::new(frame, left, right, upper - t.side_tolerance_px, hi, t) else {
        return Err(Fail::Rejected(PairRejection::FaceTooNarrow));
    };
    let face = PairFace {
        frame,
        rows: &rows,
        lines,
        verticals,
        sides: (l, r),
        foot_rows: (lo, hi),
        top_lines: across,
    };
    let FaceRows { top, bottom, base } = face_rows(&face, t, ev, bases)?;
    // Seen from above its top, a box shows its top face as a band
    // between the back and the front top edges; the height is the
    // front face's, so the top is the band's lower edge: the lowest
    // step within `top_face_band` of the box's height below the top found.
    let band = (t.top_face_band * (bottom - top)).max(t.profile_window_px);
    let mut front = top;
    let mut y = top + PAST_STEP_ROWS;
    while let Some((f, _)) = rows.first(
        y,
        (top + band).min(bottom - t.top_gap_min_px),
        t.base_step_min,
    ) {
        front = f;
        // Always forward: a step's refined position may lie a little
        // before where the search started.
        y = f.max(y) + PAST_STEP_ROWS;
    }
    // A line fit across the whole face lower in the band is the
    // front top edge too, where the two faces' shades differ too
    // little for the profile's step (one box's faces under one
    // light): from a tall mount the top face is a fifth of the
    // box's image height at 3.5 m.
    let band_end = (top + band).min(bottom - t.top_gap_min_px);
    if let Some(y) = spanning
        .iter()
        .map(|&h| row(&lines[h].line))
        .filter(|&y| y > front + PAST_STEP_ROWS && y < band_end)
        .max_by(f64::total_cmp)
    {
        front = y;
    }
    let top = front;
    // A line fit along the same edge is more precise than the profile.
    let bl = line_near(bottom);
    let tl = line_near(top);
    Ok(OutlineRows {
        bottom: bl.map_or(bottom, |h| row(&lines[h].line)),
        top: tl.map_or(top, |h| row(&lines[h].line)),
        bottom_line: bl,
        top_line: tl,
        base,
    })
}

/// [`complete`] of one pair, leaving the base hypotheses tested in
/// `bases`; `across`: rows of lines across the face to take as tops too
/// (its retry below the model seen through an outline).
fn complete_with(
    lines: &[ClassifiedLine],
    l: &Side,
    r: &Side,
    (horizontals, verticals, across): (&[usize], &[usize], &[f64]),
    t: &ObstacleThresholds,
    ev: &Evidence<'_>,
    bases: &mut Vec<BaseHypothesis>,
) -> Result<PixelBox, Fail> {
    let (left, right) = (l.x, r.x);
    let no = |why| Err(Fail::Rejected(why));
    // The sides must share rows: two verticals at different heights are not one object.
    if !share_rows((l.top, l.bottom), (r.top, r.bottom), t) {
        return no(PairRejection::NoSharedRows);
    }
    let spanning: Vec<usize> = horizontals
        .iter()
        .copied()
        .filter(|&h| spans(&lines[h].line, left, right, t.side_tolerance_px))
        .collect();
    let upper = l.top.min(r.top);
    // The base: between the lower of the sides' tops (plus the least height)
    // and a little below the lower of their bottoms (sides may run on into
    // the floor's reflection of the box, so the base may lie above both).
    let lo = l.top.max(r.top) + t.top_gap_min_px;
    let hi = l.bottom.max(r.bottom) + t.side_tolerance_px;
    if hi <= lo {
        return no(PairRejection::NoRoomForBase);
    }
    let (bottom, top, bottom_line, top_line, base) = match ev.frame {
        Some(frame) => {
            let o = outline_rows_in_frame(
                frame,
                (lines, verticals, &spanning, across),
                (l, r),
                (upper, lo, hi),
                t,
                ev,
                bases,
            )?;
            (o.bottom, o.top, o.bottom_line, o.top_line, o.base)
        }
        None => {
            let Some(&b) = spanning.first() else {
                return no(PairRejection::NoSpanningLine);
            };
            let bottom = row(&lines[b].line);
            // The lowest spanning line high enough above the base is the top.
            let tl = spanning
                .iter()
                .copied()
                .find(|&h| bottom - row(&lines[h].line) >= t.top_gap_min_px);
            let top = tl.map_or(upper, |h| row(&lines[h].line));
            (bottom, top, Some(b), tl, BaseEvidence::SpanningLine)
        }
    };
    // Each side's column, measured in the frame across the face's rows: the
    // first sharp step walking out from the face (a box turned or off to one
    // side shows a side face beyond its front face's edge, and the line
    // finder may have fitted one line over both edges; the width is the
    // front face's).
    let (left, right) = match ev.frame {
        Some(frame) if !l.border && !r.border => (
            face_edge(frame, left, right, top, bottom, -1.0, t).unwrap_or(left),
            face_edge(frame, left, right, top, bottom, 1.0, t).unwrap_or(right),
        ),
        _ => (left, right),
    };
    // A nearer object in front of the foot, and a side of the box's own
    // running on below the row found (its end more than `face_merge_px`
    // lower: another foot row): that row is the near object's top, which
    // cuts the face (sides that both end at the row end at the floor, the
    // near object's top being just below). The foot may still show beside
    // the near object, under a side that runs on; if not, the box is not
    // ranged.
    let front = in_front(
        lines,
        verticals,
        ev.frame,
        (l, r),
        (left, right),
        (top, bottom),
        t,
    );
    let reach = [l, r].map(|s| reach_down(lines, verticals, s, bottom, t));
    let runs_on = |k: usize| reach[k] > bottom + t.face_merge_px;
    // Or the row is a horizontal image line across the whole face that runs
    // on past a side: the near object's top edge (a foot ends at the sides).
    let tol = t.side_tolerance_px;
    let cut_across = horizontals.iter().any(|&h| {
        let v = &lines[h].line;
        let (a, b) = (v.p1.x.min(v.p2.x), v.p1.x.max(v.p2.x));
        (row(v) - bottom).abs() <= tol
            && a <= left + tol
            && b >= right - tol
            && (a < left - tol || b > right + tol)
    });
    let hidden_row =
        (!front.is_empty() && (runs_on(0) || runs_on(1) || cut_across)).then_some(bottom);
    // The foot taken is a nearer object's top (`base::choose`): this stands
    // behind that object, never on it.
    let on_nearer_top = bases.iter().any(|h| h.chosen && h.nearer_top);
    // A fallback foot taken (no consistent one: a chosen step that does not
    // span the face cannot be consistent) that misses one side; a foot out
    // of view or beside a nearer object is no such fallback.
    let doubtful_foot = !matches!(base, BaseEvidence::OutOfView)
        && bases.iter().any(|h| h.chosen && !h.spans && !h.nearer_top);
    let (bottom, bottom_line, base, hidden, doubtful_foot) = match (hidden_row, ev.frame) {
        (None, _) => (bottom, bottom_line, base, false, doubtful_foot),
        (Some(_), Some(frame)) => {
            match visible_foot(frame, reach, (left, right), bottom, &front, t) {
                Some((y, strength)) => {
                    (y, None, BaseEvidence::ColourStep { strength }, false, false)
                }
                None => (bottom, bottom_line, base, true, false),
            }
        }
        (Some(_), None) => (bottom, bottom_line, base, true, false),
    };
    let partial = l.border || r.border;
    // The slant is measured across the whole face, which is hidden in part.
    let near = matches!(base, BaseEvidence::OutOfView);
    let base_at_sides = match ev.frame {
        Some(frame) if !partial && !near && hidden_row.is_none() => {
            base_at_sides(frame, left, right, top, bottom, t)
        }
        _ => None,
    };
    let pixel_box = PixelBox {
        left,
        right,
        top,
        bottom,
        left_line: l.lines.first().copied(),
        right_line: r.lines.first().copied(),
        partial,
        near,
        behind: hidden_row.is_some() || on_nearer_top,
        doubtful_foot,
        bottom_line,
        top_line,
        base,
        base_at_sides,
        side_face: None,
    };
    ranged(pixel_box, lines, (l, r), (hidden, hidden_row), t, ev)
}

/// The outline of a pair as a box, unless it cannot be ranged: its foot is
/// hidden by a nearer object (`hidden`, the row `hidden_row` cut by it),
/// above the horizon or off the visible floor, it has no height, the model
/// is seen through it, a side stops short of the foot, or both run on past
/// it farther than a mirror image reaches.
fn ranged(
    pixel_box: PixelBox,
    lines: &[ClassifiedLine],
    (l, r): (&Side, &Side),
    (hidden, hidden_row): (bool, Option<f64>),
    t: &ObstacleThresholds,
    ev: &Evidence<'_>,
) -> Result<PixelBox, Fail> {
    let PixelBox {
        left,
        right,
        top,
        bottom,
        ..
    } = pixel_box;
    let reject = |reason| {
        Err(Fail::Unranged(Box::new(Unranged {
            pixel_box: pixel_box.clone(),
            reason,
        })))
    };
    if hidden {
        return reject(UnrangedReason::BaseHidden);
    }
    if bottom <= ev.horizon_row {
        return reject(UnrangedReason::BaseAboveHorizon);
    }
    // The whole base lies on visible floor: in every column it spans, an
    // obstacle standing on the floor is nearer (lower in the image) than the
    // floor's far boundary behind it (a door edge and a wall's foot are not).
    if let Some(f) = ev.floor {
        let lowest_boundary = (left.ceil() as i64..right.floor() as i64)
            .map(|c| f.top_at(c as f64 + 0.5))
            .fold(f64::NEG_INFINITY, f64::max);
        if bottom < lowest_boundary + t.floor_margin_px {
            return reject(UnrangedReason::BaseOffFloor);
        }
    }
    if bottom - top < t.top_gap_min_px {
        return reject(UnrangedReason::NoHeight);
    }
    // An obstacle hides what the model has behind it: an image line that a
    // model line explains, running across the box's inside, says nothing
    // stands there. What counts is the length inside (a model edge crossing
    // the box, a molding behind a gap between two boxes, may end outside it).
    let interior = interior(left, right, top, bottom, t);
    let seen_through = lines.iter().any(|c| {
        matches!(c.fate, super::classify::Fate::Matched { .. })
            && length_inside(&c.line, &interior) >= t.side_reach * (bottom - top).min(right - left)
    });
    if seen_through {
        return reject(UnrangedReason::ModelSeenThrough);
    }
    let reach = t.side_reach * (bottom - top);
    // A side that ends where a nearer object's top hides it is not short.
    // Nor is one whose edge the frame shows on down to the foot, at least
    // half as strong as along its line and as sharp (by
    // `near_side_sharpness_share`): the line finder lost it where the
    // face's shade nears what stands behind (a print's dark panel against a
    // dark background, a JPEG's blurred colour). A line of an edge inside
    // the face (a print's) has no edge below its end.
    let edge_on = |s: &Side| {
        let Some(frame) = ev.frame else {
            return false;
        };
        let gap = t.profile_window_px;
        let (along, below) = (
            (s.top.max(top) + gap, s.bottom - gap),
            (s.bottom, bottom - gap),
        );
        let at =
            |rows| base::edge_sharpness(frame, s.x, t.side_tolerance_px, rows, t.side_edge_min);
        base::edge_runs_on(frame, s.x, along, below, (0.5, t.side_edge_min))
            && match (at(along), at(below)) {
                (Some(a), Some(b)) => b >= t.near_side_sharpness_share * a,
                _ => false,
            }
    };
    let short = |s: &Side| {
        s.bottom < bottom - reach
            && !hidden_row.is_some_and(|h| (s.bottom - h).abs() <= t.side_tolerance_px)
            && (s.lines.is_empty() || !edge_on(s))
    };
    if short(l) || short(r) {
        return reject(UnrangedReason::SideShort);
    }
    // Only image lines run on: a side found in the frame (or the border)
    // ends where its own search put the base.
    let run_on = bottom + (bottom - top) + t.side_tolerance_px;
    let lines_both = !l.lines.is_empty() && !r.lines.is_empty();
    if lines_both && l.bottom.min(r.bottom) > run_on {
        return reject(UnrangedReason::SidesPastBase);
    }
    Ok(pixel_box)
}

/// An outline's inside, clear of its edges by the floor margin or the
/// profile's inset: where a model line seen says nothing stands there.
fn interior(left: f64, right: f64, top: f64, bottom: f64, t: &ObstacleThresholds) -> PixelRect {
    let m = t.floor_margin_px.max(t.profile_inset_px);
    PixelRect {
        left: left + m,
        right: right - m,
        top: top + m,
        bottom: bottom - m,
    }
}

/// The length of line `l` inside rectangle `r` (Liang-Barsky clipping), pixels.
fn length_inside(l: &ImageLine, r: &PixelRect) -> f64 {
    let (x0, y0) = (l.p1.x, l.p1.y);
    let (dx, dy) = (l.p2.x - x0, l.p2.y - y0);
    let (mut a, mut b) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, x0 - r.left),
        (dx, r.right - x0),
        (-dy, y0 - r.top),
        (dy, r.bottom - y0),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return 0.0;
            }
        } else if p < 0.0 {
            a = a.max(q / p);
        } else {
            b = b.min(q / p);
        }
    }
    // A NaN end (a degenerate line) gives nothing inside, as does an empty span.
    if b.partial_cmp(&a) != Some(std::cmp::Ordering::Greater) {
        return 0.0;
    }
    (b - a) * dx.hypot(dy)
}

/// The columns, left to right, of obstacle sides standing in front of a
/// box's foot: kept vertical lines, not the box's own, inside its columns
/// (not in line with its sides: farther than `side_join_column_px` from
/// them), that begin at its base (from `side_tolerance_px` above it to the
/// box's own height below it) and run on below it farther than the box is
/// tall, longer than its reflection in the floor can be. They are the sides
/// of a nearer object, whose top may hide the box's foot. With the frame,
/// each must be an edge between two surfaces: a contrast of at least
/// `side_edge_min` between the columns 3 to 6 px either side (as
/// [`base::edge_sharpness`] reads it). A tile's seam running on below the
/// box's mirror image is a thin line on one floor, with no contrast across
/// it but its own. (Not a step share against the columns farther out: the
/// corner between a near box's front face and a narrow side face reads
/// 0.3 there, the farther columns lying beyond the side face.)
fn in_front(
    lines: &[ClassifiedLine],
    verticals: &[usize],
    frame: Option<&RgbImage>,
    (l, r): (&Side, &Side),
    (left, right): (f64, f64),
    (top, bottom): (f64, f64),
    t: &ObstacleThresholds,
) -> Vec<f64> {
    let height = bottom - top;
    let mut cols: Vec<f64> = verticals
        .iter()
        .filter(|k| !l.lines.contains(k) && !r.lines.contains(k))
        .map(|&k| &lines[k].line)
        .filter(|v| {
            let x = column(v);
            x > left + t.side_join_column_px
                && x < right - t.side_join_column_px
                && v.top_y() >= bottom - t.side_tolerance_px
                && v.top_y() <= bottom + height
                && v.bottom_y() >= bottom + height
        })
        .filter(|v| {
            frame.is_none_or(|f| {
                let rows = (v.top_y(), v.bottom_y());
                base::edge_sharpness(f, column(v), t.side_tolerance_px, rows, t.side_edge_min)
                    .is_some()
            })
        })
        .map(column)
        .collect();
    cols.sort_by(f64::total_cmp);
    cols
}

/// How far down a side reaches, for a box whose base was found at row
/// `base`: a side of image lines, to its lowest end; a side found in the
/// frame (which ends where its own search put the base), to the lowest end
/// of a kept vertical obstacle line in line with it (within
/// `side_join_column_px`) that stands across that row: the edge the frame
/// showed is that line's. The image border reaches nowhere below its own row.
fn reach_down(
    lines: &[ClassifiedLine],
    verticals: &[usize],
    s: &Side,
    base: f64,
    t: &ObstacleThresholds,
) -> f64 {
    if s.border || !s.lines.is_empty() {
        return s.bottom;
    }
    verticals
        .iter()
        .map(|&k| &lines[k].line)
        .filter(|v| (column(v) - s.x).abs() <= t.side_join_column_px)
        .filter(|v| v.top_y() <= base && v.bottom_y() >= base)
        .map(|v| v.bottom_y())
        .fold(s.bottom, f64::max)
}

/// The foot of a box whose base row `hidden` is a nearer object's top
/// (`front`: that object's sides, [`in_front`]), where it is in view: beside
/// the outermost of those sides, under a side of the box's own that reaches
/// (`reach`, [`reach_down`], left and right) more than `face_merge_px` below
/// the hidden row (the foot shows there), the first colour step within
/// `side_tolerance_px` of where that side ends. Of the two hands, the lower
/// foot (the face's nearer end), with its strength; `None` when neither
/// shows the foot (no side runs on, or the strip beside the near object is
/// too narrow to profile).
fn visible_foot(
    frame: &RgbImage,
    reach: [f64; 2],
    (left, right): (f64, f64),
    hidden: f64,
    front: &[f64],
    t: &ObstacleThresholds,
) -> Option<(f64, f64)> {
    let (&first, &last) = (front.first()?, front.last()?);
    let mut best: Option<(f64, f64)> = None;
    for (end, a, b) in [(reach[0], left, first), (reach[1], last, right)] {
        if end <= hidden + t.face_merge_px {
            continue;
        }
        let lo = (hidden + PAST_STEP_ROWS).max(end - t.side_tolerance_px);
        let hi = end + t.side_tolerance_px;
        let Some(rows) = Rows::new(frame, a, b, lo, hi, t) else {
            continue;
        };
        if let Some((y, s)) = rows.first(lo, hi, t.base_step_min)
            && best.is_none_or(|(by, _)| y > by)
        {
            best = Some((y, s));
        }
    }
    best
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

    /// Lines only (the thesis's way): no frame, no floor region.
    fn iso(c: &[ClassifiedLine], m: IsolationMethod) -> Vec<PixelBox> {
        let ev = Evidence {
            frame: None,
            floor: None,
            horizon_row: 0.0,
            camera: None,
            edge_sharpness: None,
        };
        isolate(c, m, &t(), &ev).0
    }

    #[test]
    fn one_box_by_both_methods() {
        let c = classified(box_lines(206.0, 276.0, 332.0, 438.0));
        for m in [IsolationMethod::SingleObject, IsolationMethod::MultiObject] {
            let b = iso(&c, m);
            assert_eq!(b.len(), 1, "{m:?}");
            let b = &b[0];
            assert_eq!(
                (b.left, b.right, b.top, b.bottom),
                (206.0, 276.0, 332.0, 438.0),
                "{m:?}"
            );
            assert_eq!(
                (b.left_line, b.right_line, b.bottom_line, b.top_line),
                (Some(0), Some(1), Some(2), Some(3))
            );
        }
    }

    #[test]
    fn multi_object_finds_every_box_single_only_the_first() {
        let mut lines = box_lines(100.0, 160.0, 300.0, 360.0);
        lines.extend(box_lines(400.0, 470.0, 280.0, 330.0));
        lines.extend(box_lines(250.0, 300.0, 320.0, 400.0));
        let c = classified(lines);
        let b = iso(&c, IsolationMethod::MultiObject);
        let got: Vec<(f64, f64)> = b.iter().map(|b| (b.left, b.right)).collect();
        assert_eq!(got, vec![(100.0, 160.0), (250.0, 300.0), (400.0, 470.0)]);
        assert_eq!(b[1].bottom, 400.0);
        let s = iso(&c, IsolationMethod::SingleObject);
        assert_eq!(s.len(), 1);
        assert_eq!((s[0].left, s[0].right), (100.0, 160.0));
    }

    #[test]
    fn nothing_left_means_no_obstacle() {
        assert!(iso(&[], IsolationMethod::MultiObject).is_empty());
        assert!(iso(&[], IsolationMethod::SingleObject).is_empty());
        // Two verticals with no horizontal between them: no object for the multi method.
        let c = classified(vec![
            line(100.0, 300.0, 100.0, 400.0),
            line(200.0, 300.0, 200.0, 400.0),
        ]);
        assert!(iso(&c, IsolationMethod::MultiObject).is_empty());
        // Nor for the single method: without a base there is no range, and no
        // obstacle (the thesis's code took the sides' lowest end as the base).
        assert!(iso(&c, IsolationMethod::SingleObject).is_empty());
    }

    #[test]
    fn horizontal_must_reach_both_sides_and_top_must_be_high_enough() {
        // Bottom line 12 px short of the right side (tolerance 10): no bottom.
        let c = classified(vec![
            line(100.0, 300.0, 100.0, 400.0),
            line(200.0, 300.0, 200.0, 400.0),
            line(100.0, 400.0, 188.0, 400.0),
        ]);
        assert!(iso(&c, IsolationMethod::MultiObject).is_empty());
        // A second spanning line only 6 px above the bottom is not the top.
        let c = classified(vec![
            line(100.0, 300.0, 100.0, 400.0),
            line(200.0, 300.0, 200.0, 400.0),
            line(95.0, 400.0, 205.0, 400.0),
            line(100.0, 394.0, 200.0, 394.0),
        ]);
        let b = iso(&c, IsolationMethod::MultiObject);
        assert_eq!(b[0].top_line, None);
        assert_eq!(b[0].top, 300.0);
    }

    #[test]
    fn the_frame_s_edge_sharpness_is_taken_from_its_steps_not_its_trims() {
        // Two wall corners (steps from grey 100 to 160 over a 2 px ramp)
        // and three door frames (a 2 px dark trim on a faint step, 120 to
        // 140), all explained by the model. The trims read far above a
        // step's at most 1; the frame's sharpness is the corners'.
        let step = |x: i64, c: i64| match x - c {
            ..=-1 => 100.0,
            0 => 115.0,
            1 => 145.0,
            _ => 160.0,
        };
        let trim = |x: i64, c: i64| match x - c {
            0 | 1 => 40.0,
            d if d < 0 => 120.0,
            _ => 140.0,
        };
        let (corners, doors) = ([30_i64, 90], [150_i64, 210, 270]);
        let frame = RgbImage::from_fn(320, 100, |x, _| {
            let x = x as i64;
            let v = if x < 60 {
                step(x, corners[0])
            } else if x < 120 {
                step(x, corners[1])
            } else {
                let c = doors.iter().copied().min_by_key(|c| (x - c).abs()).unwrap();
                trim(x, c)
            };
            image::Rgb([v as u8; 3])
        });
        let t = t();
        let mut lines = classified(
            corners
                .iter()
                .chain(&doors)
                .map(|&c| line(c as f64 + 0.5, 10.0, c as f64 + 0.5, 90.0))
                .collect(),
        );
        for l in &mut lines {
            l.fate = Fate::Matched { model: 1 };
        }
        let reading = |c: i64| {
            base::edge_sharpness(
                &frame,
                c as f64 + 0.5,
                t.side_join_column_px,
                (10.0, 90.0),
                t.side_edge_min,
            )
            .unwrap()
        };
        let corner = reading(corners[0]);
        assert!(corner < 1.0 && (reading(corners[1]) - corner).abs() < 1e-12);
        assert!(doors.iter().all(|&c| reading(c) > 1.0));
        let r = frame_edge_sharpness(&frame, &lines, &t).unwrap();
        assert!((r - corner).abs() < 1e-12, "{r} vs the corners' {corner}");
    }

    #[test]
    fn a_tiles_seam_below_a_box_is_no_nearer_objects_side_and_a_step_is() {
        // A box's face (columns 340-410, rows 240-327) over a grey floor; a
        // vertical line (line 2) from row 389 down out of view inside its
        // columns, at column 362: a thin seam on one floor (a pixel 28
        // levels darker: under `side_edge_min` across it), or the edge of a
        // nearer object of another shade (its right hand darker).
        let paint = |seam: bool| {
            RgbImage::from_fn(646, 486, |x, y| {
                let face = (340..410).contains(&x) && (240..327).contains(&y);
                image::Rgb(if face {
                    [30, 30, 32]
                } else if y >= 389 && seam && x == 362 {
                    [112, 112, 112]
                } else if y >= 389 && !seam && x >= 362 {
                    [70, 66, 60]
                } else {
                    [140, 140, 138]
                })
            })
        };
        let lines = classified(vec![
            line(340.0, 240.0, 340.0, 327.0),
            line(410.0, 240.0, 410.0, 327.0),
            line(362.0, 389.0, 362.0, 485.0),
        ]);
        let (l, r) = (
            Side::of_line(340.0, (240.0, 327.0), 0),
            Side::of_line(410.0, (240.0, 327.0), 1),
        );
        let t = t();
        let front = |frame: Option<&RgbImage>| {
            in_front(
                &lines,
                &[0, 1, 2],
                frame,
                (&l, &r),
                (340.0, 410.0),
                (240.0, 327.0),
                &t,
            )
        };
        // From the lines alone both are a nearer object's side.
        assert_eq!(front(None), vec![362.0]);
        assert_eq!(front(Some(&paint(false))), vec![362.0]);
        assert!(front(Some(&paint(true))).is_empty());
    }

    #[test]
    fn a_near_face_with_one_side_in_colour_alone_is_near_and_a_light_streak_is_not() {
        // A light-grey face (columns 201-360, from row 300 down out of
        // view) on a warm floor of its own luminance, through JPEG's 4:2:0
        // chroma: its left side is a step in colour alone, its right side
        // stands against a darker floor (a luminance step). The left side
        // lies inside a chroma sample (columns 200 and 201 share one).
        let floor = |x: u32| {
            if x < 280 {
                [160, 150, 130]
            } else {
                [110, 104, 92]
            }
        };
        let paint = |left_blur: f64| {
            crate::detect::testutil::jpeg_420(&RgbImage::from_fn(646, 486, |x, y| {
                let f = floor(x);
                if y < 300 || x >= 360 {
                    return image::Rgb(f);
                }
                // The face's share at column x: a sharp left side, or a ramp.
                let u = if left_blur == 0.0 {
                    f64::from(u8::from(x >= 201))
                } else {
                    ((x as f64 + 0.5 - 201.0) / left_blur + 0.5).clamp(0.0, 1.0)
                };
                let face = if left_blur == 0.0 {
                    [150, 152, 160]
                } else {
                    [225, 220, 210]
                };
                image::Rgb([0, 1, 2].map(|k| {
                    (f64::from(f[k]) + (f64::from(face[k]) - f64::from(f[k])) * u).round() as u8
                }))
            }))
        };
        let side = |x: f64| Side {
            to_bottom: true,
            ..Side::of_line(x, (300.0, 486.0), 0)
        };
        let t = t();
        let sharp_min = 0.66;
        let read = |frame: &RgbImage| {
            let (l, r) = (side(201.0), side(360.0));
            (
                near_side(frame, &l, 300.0, sharp_min, &t),
                near_side(frame, &r, 300.0, sharp_min, &t),
            )
        };
        let (l, r) = read(&paint(0.0));
        assert_eq!((l, r), (NearSide::Colour, NearSide::Sharp));
        assert!(NearSide::both_object_edges(l, r));
        // The same face's left side as a light's streak on the floor
        // (brighter, its edge blurred over 8 px): a luminance edge too
        // blurred for an object's, so no near object.
        let (l, r) = read(&paint(8.0));
        assert_eq!(l, NearSide::Not);
        assert!(!NearSide::both_object_edges(l, r));
        // Two colour edges alone are not enough.
        assert!(!NearSide::both_object_edges(
            NearSide::Colour,
            NearSide::Colour
        ));
    }

    #[test]
    fn a_side_is_followed_up_past_its_line_only_below_the_horizon() {
        // A face (rows 100-200, columns 100-160) of a hue on a dark band
        // (rows 90-125) of its own grey, floor below: its left side's line
        // begins at row 125, where the background changes. Below the
        // horizon the face's top is found above the line's start; above it
        // (a wall's feature) the line's start is all there is.
        // (`Rows::tops` finds no step within `side_tolerance_px` of row 125.)
        let frame = RgbImage::from_fn(320, 260, |x, y| {
            let face = (100..160).contains(&x) && (100..200).contains(&y);
            image::Rgb(if face {
                [60, 36, 34]
            } else if (90..125).contains(&y) {
                [45, 42, 40]
            } else if y >= 125 {
                [150, 146, 138]
            } else {
                [150, 148, 140]
            })
        });
        let side = Side::of_line(100.0, (125.0, 200.0), 0);
        let t = t();
        let below = other_side(&frame, &side, 1.0, 50.0, &t).unwrap();
        assert!((below.top - 100.0).abs() <= 1.0, "{}", below.top);
        assert!((below.x - 160.0).abs() <= 1.0, "{}", below.x);
        assert!(other_side(&frame, &side, 1.0, 130.0, &t).is_none());
        // Nothing changes outside where the line begins: no reason the line
        // finder missed the side above it, so no top is looked for there.
        let plain = RgbImage::from_fn(320, 260, |x, y| {
            let face = (100..160).contains(&x) && (100..200).contains(&y);
            image::Rgb(if face { [60, 36, 34] } else { [150, 146, 138] })
        });
        assert!(other_side(&plain, &side, 1.0, 50.0, &t).is_none());
    }

    #[test]
    fn a_side_face_reaches_no_lower_than_the_corners_foot() {
        // A front face (columns 357-419, foot at row 321.3 at its left end)
        // and a narrower face beside it sharing its left side's line.
        let front = PixelBox {
            left_line: Some(17),
            right_line: Some(56),
            base_at_sides: Some([321.3, 322.0]),
            ..crate::detect::testutil::pixel_box(357.0, 419.0, 240.0, 322.0)
        };
        let beside = |bottom: f64| PixelBox {
            left_line: Some(3),
            right_line: Some(17),
            ..crate::detect::testutil::pixel_box(305.0, 357.0, 250.0, bottom)
        };
        let t = t();
        let merged = |bottom: f64| {
            let out = merge_faces(vec![front.clone(), beside(bottom)], &t, None);
            assert_eq!(out.len(), 1, "{out:?}");
            out[0].clone()
        };
        // A turned box's side face: its step at most `face_merge_px` under
        // the corner's foot; the box reaches down to it.
        let turned = merged(324.0);
        assert_eq!(
            (turned.bottom, turned.left, turned.right),
            (324.0, 357.0, 419.0)
        );
        assert_eq!(turned.side_face.map(|f| f.column), Some(305.0));
        // A step 10 px under the corner's foot is the floor in front of the
        // box (a mat's edge): the foot stays the front face's.
        let on_a_mat = merged(332.0);
        assert_eq!(on_a_mat.bottom, 322.0);
        assert_eq!(on_a_mat.base_at_sides, Some([321.3, 322.0]));
    }

    #[test]
    fn a_side_broken_at_the_foot_is_followed_from_the_face_top() {
        // A face (rows 100-200, columns 100-160) over its reflection, which
        // fades into the pale floor by row 240. The line finder broke its left
        // side at the foot: one piece along the face (from row 100), one
        // along the reflection (from row 200). The lower piece's top is a
        // colour step too (the foot), but no base lies under it; the face's
        // own top, the higher piece's, has the foot under it.
        let frame = RgbImage::from_fn(320, 260, |x, y| {
            let cols = (100..160).contains(&x);
            image::Rgb(if cols && (100..200).contains(&y) {
                [110, 80, 50]
            } else if cols && (200..240).contains(&y) {
                // Fading into the floor: no step at its lower end.
                let f = (y - 200) as f64 / 40.0;
                let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
                [mix(95.0, 150.0), mix(88.0, 146.0), mix(80.0, 138.0)]
            } else {
                [150, 146, 138]
            })
        });
        let side = Side {
            x: 100.0,
            top: 100.0,
            bottom: 240.0,
            lines: vec![0, 1],
            piece_tops: vec![100.0, 200.0],
            border: false,
            to_bottom: false,
            slanted: false,
        };
        let t = t();
        let other = other_side(&frame, &side, 1.0, 50.0, &t).expect("the face's other side");
        assert!((other.top - 100.0).abs() <= 1.0, "{}", other.top);
        assert!((other.bottom - 200.0).abs() <= 1.5, "{}", other.bottom);
        assert!((other.x - 160.0).abs() <= 1.0, "{}", other.x);
    }

    #[test]
    fn lines_above_the_robot_or_not_kept_are_ignored() {
        let mut c = classified(box_lines(100.0, 160.0, 300.0, 360.0));
        c[0].obstacle = false;
        assert!(iso(&c, IsolationMethod::MultiObject).is_empty());
        let mut c = classified(box_lines(100.0, 160.0, 300.0, 360.0));
        c[1].fate = Fate::Matched { model: 3 };
        assert!(iso(&c, IsolationMethod::MultiObject).is_empty());
    }

    #[test]
    fn sides_running_on_past_the_base_farther_than_the_box_is_tall_bound_no_box() {
        // Two edges running from row 200 to 400 with lines across them at
        // rows 200 and 250: the "box" between is 50 px tall, but both sides
        // run on 150 px below its base, farther than any reflection of it
        // (as tall as the box): the row is no foot (an edge across a
        // nearer object's face).
        let c = classified(vec![
            line(100.0, 200.0, 100.0, 400.0),
            line(160.0, 200.0, 160.0, 400.0),
            line(100.0, 250.0, 160.0, 250.0),
            line(100.0, 200.0, 160.0, 200.0),
        ]);
        let ev = Evidence {
            frame: None,
            floor: None,
            horizon_row: 0.0,
            camera: None,
            edge_sharpness: None,
        };
        let (boxes, rejected) = isolate(&c, IsolationMethod::MultiObject, &t(), &ev);
        assert!(boxes.is_empty(), "{boxes:?}");
        assert_eq!(rejected.len(), 1);
        assert_eq!(rejected[0].reason, UnrangedReason::SidesPastBase);
        // Running on by less than the box's height (a reflection): a box.
        let c = classified(vec![
            line(100.0, 200.0, 100.0, 290.0),
            line(160.0, 200.0, 160.0, 290.0),
            line(100.0, 250.0, 160.0, 250.0),
            line(100.0, 200.0, 160.0, 200.0),
        ]);
        let (boxes, _) = isolate(&c, IsolationMethod::MultiObject, &t(), &ev);
        assert_eq!(boxes.len(), 1);
        assert_eq!((boxes[0].top, boxes[0].bottom), (200.0, 250.0));
    }

    #[test]
    fn length_inside_a_rectangle() {
        let r = PixelRect {
            left: 10.0,
            right: 20.0,
            top: 0.0,
            bottom: 10.0,
        };
        // Crossing the whole width, half inside, wholly outside, on a border.
        assert!((length_inside(&line(0.0, 5.0, 30.0, 5.0), &r) - 10.0).abs() < 1e-9);
        let diag = length_inside(&line(15.0, 5.0, 25.0, 15.0), &r);
        assert!((diag - 5.0 * 2f64.sqrt()).abs() < 1e-9, "{diag}");
        assert_eq!(length_inside(&line(0.0, 20.0, 30.0, 20.0), &r), 0.0);
        assert_eq!(length_inside(&line(30.0, 5.0, 40.0, 5.0), &r), 0.0);
        assert!((length_inside(&line(12.0, 2.0, 18.0, 8.0), &r) - 6.0 * 2f64.sqrt()).abs() < 1e-9);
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
        let s = iso(&c, IsolationMethod::SingleObject);
        assert_eq!((s[0].left, s[0].right), (100.0, 180.0));
    }

    #[test]
    fn a_face_whose_side_joins_an_edge_far_behind_is_found_below_the_model_seen() {
        // A white face (235) on a lighter floor (200), columns 150..260,
        // rows 300..400; above it, far behind, a darker door (120) over
        // rows 100..220 whose left edge is collinear with the face's left
        // side, and a model line matched across it at row 200. The face's
        // sides show as lines only low down (rows 340.. and 320..), its
        // top edge as a line across most of it.
        let frame = painted(&[(150, 260, 100, 220, 120), (150, 260, 300, 400, 235)]);
        let mut c = classified(vec![
            line(150.0, 100.0, 150.0, 220.0),
            line(150.0, 340.0, 150.0, 400.0),
            line(260.0, 320.0, 260.0, 400.0),
            line(150.0, 300.0, 240.0, 300.0),
            line(150.0, 200.0, 260.0, 200.0),
        ]);
        c[4].fate = Fate::Matched { model: 0 };
        let b = iso_in(&frame, &c);
        assert_eq!(b.len(), 1, "{b:?}");
        assert!((b[0].top - 300.0).abs() <= 1.5, "{:?}", b[0]);
        assert!((b[0].bottom - 400.0).abs() <= 1.5, "{:?}", b[0]);
        // Without the line across the face, nothing says where it begins:
        // the outline from the door's top, which the model is seen
        // through, stays unranged.
        c.remove(3);
        let ev = frame_only(&frame);
        let (boxes, rejected) = isolate(&c, IsolationMethod::MultiObject, &t(), &ev);
        assert!(boxes.is_empty(), "{boxes:?}");
        assert!(
            rejected
                .iter()
                .any(|u| u.reason == UnrangedReason::ModelSeenThrough),
            "{rejected:?}"
        );
    }

    #[test]
    fn a_face_whose_sides_show_only_low_down_is_found_from_its_top_line() {
        // A grey face (150) on a lighter floor (200), columns 150..260, rows
        // 300..400; beside its upper part the floor is as dark as the face
        // (a darker stretch of it), so its sides show as lines only from
        // row 340 down, and its top edge as a line across.
        let paint = |top: u32| {
            painted(&[
                (100, 150, top, 340, 150),
                (260, 310, top, 340, 150),
                (150, 260, top, 400, 150),
            ])
        };
        let (l, r) = (
            Side::of_line(150.0, (340.0, 400.0), 0),
            Side::of_line(260.0, (340.0, 400.0), 1),
        );
        let t = t();
        let pair = |frame: &RgbImage, across: Option<f64>| {
            let mut v = vec![
                line(150.0, 340.0, 150.0, 400.0),
                line(260.0, 340.0, 260.0, 400.0),
            ];
            v.extend(across.map(|y| line(152.0, y, 258.0, y)));
            let c = classified(v);
            let ev = frame_only(frame);
            let h = sorted_horizontals(&c);
            complete(&c, &l, &r, (&h, &[0, 1]), &t, &ev).0
        };
        let frame = paint(300);
        let Ok(b) = pair(&frame, Some(300.0)) else {
            panic!("no box from the line across");
        };
        assert!((b.top - 300.0).abs() <= 1.5, "{b:?}");
        assert!((b.bottom - 400.0).abs() <= 1.5, "{b:?}");
        // Without the line across, no step where the sides begin: no face.
        assert!(matches!(
            pair(&frame, None),
            Err(Fail::Rejected(PairRejection::NoTopStep))
        ));
        // A line across higher above the sides' lines than they are long
        // (rows 340..400) is not taken as the top.
        assert!(pair(&paint(270), Some(270.0)).is_err());
        // Sides from the face's top (row 340 here) and a line across there,
        // where the floor beyond is nearly the face's grey (3 levels in
        // each channel: under `base_step_min` as the profile reads a step,
        // over the three channels): the line is the top.
        let faint = painted(&[(150, 260, 290, 340, 153), (150, 260, 340, 400, 150)]);
        assert!(matches!(
            pair(&faint, None),
            Err(Fail::Rejected(PairRejection::NoTopStep))
        ));
        let Ok(b) = pair(&faint, Some(340.0)) else {
            panic!("no box from the line across at the sides' start");
        };
        assert!((b.top - 340.0).abs() <= 1.5, "{b:?}");
        assert!((b.bottom - 400.0).abs() <= 1.5, "{b:?}");
    }

    /// A light frame with dark faces painted on: `(left, right, top, bottom, grey)`.
    fn painted(faces: &[(u32, u32, u32, u32, u8)]) -> RgbImage {
        RgbImage::from_fn(646, 486, |x, y| {
            let v = faces
                .iter()
                .find(|f| (f.0..f.1).contains(&x) && (f.2..f.3).contains(&y))
                .map_or(200, |f| f.4);
            image::Rgb([v, v, v])
        })
    }

    fn iso_in(frame: &RgbImage, c: &[ClassifiedLine]) -> Vec<PixelBox> {
        isolate(c, IsolationMethod::MultiObject, &t(), &frame_only(frame)).0
    }

    /// The frame alone: no floor region, no camera.
    fn frame_only(frame: &RgbImage) -> Evidence<'_> {
        Evidence {
            frame: Some(frame),
            floor: None,
            horizon_row: 0.0,
            camera: None,
            edge_sharpness: None,
        }
    }

    #[test]
    fn a_foot_that_misses_one_side_is_looked_for_inside_the_outline() {
        // A nearer box (columns 229-289, foot at row 376) and a black box
        // behind it to the right (373-479, foot at 354) whose left edge the
        // line finder missed. The nearer box's right side pairs with the
        // black box's right side first; the step at 354 does not reach the
        // left side of that outline (bare floor there): the black box's own
        // left side is the frame's edge at 373.
        let frame = painted(&[(229, 289, 289, 376, 90), (373, 479, 285, 354, 45)]);
        let c = classified(vec![
            line(229.0, 289.0, 229.0, 376.0),
            line(289.0, 284.0, 289.0, 392.0),
            line(479.0, 284.0, 479.0, 353.0),
        ]);
        let mut b = iso_in(&frame, &c);
        b.sort_by(|p, q| p.left.total_cmp(&q.left));
        let found: Vec<_> = b
            .iter()
            .map(|b| (b.left.round(), b.right.round(), b.bottom.round()))
            .collect();
        assert_eq!(found.len(), 2, "{b:?}");
        assert!(
            (found[0].0 - 229.0).abs() <= 1.0 && (found[0].1 - 289.0).abs() <= 1.0,
            "{found:?}"
        );
        assert!(
            (found[1].0 - 373.0).abs() <= 1.0 && (found[1].1 - 479.0).abs() <= 1.0,
            "{found:?}"
        );
        assert!((found[1].2 - 354.0).abs() <= 1.0, "{found:?}");
        assert!(b.iter().all(|b| !b.doubtful_foot));
    }

    #[test]
    fn a_label_inside_a_face_is_no_object_behind_it() {
        // A box (200-300, rows 250-380) with a white label (220-280, rows
        // 290-315) whose edges the line finder saw as a small outline with a
        // foot higher in the image: out of view behind the box if it were an
        // object; it is a marking on the face.
        let frame = painted(&[(200, 300, 250, 380, 90)]);
        let mut frame = frame;
        for y in 290..315 {
            for x in 220..280 {
                frame.put_pixel(x, y, image::Rgb([235, 235, 235]));
            }
        }
        let c = classified(vec![
            line(200.0, 250.0, 200.0, 380.0),
            line(300.0, 250.0, 300.0, 380.0),
            line(220.0, 290.0, 220.0, 315.0),
            line(280.0, 290.0, 280.0, 315.0),
        ]);
        let b = iso_in(&frame, &c);
        assert_eq!(b.len(), 1, "{b:?}");
        assert_eq!((b[0].left.round(), b[0].right.round()), (200.0, 300.0));
        assert!((b[0].bottom - 380.0).abs() <= 1.0, "{b:?}");
    }

    #[test]
    fn only_a_trusted_outline_hides_what_lies_inside_it() {
        let outer = pixel_box(100.0, 200.0, 50.0, 300.0);
        let label = pixel_box(120.0, 180.0, 150.0, 200.0);
        // Its top above the outer's: a farther object seen over it.
        let above = pixel_box(120.0, 180.0, 20.0, 200.0);
        let kept = without_hidden(vec![outer.clone(), label.clone(), above.clone()], &t());
        assert_eq!(kept, vec![outer.clone(), above]);
        let doubtful = PixelBox {
            doubtful_foot: true,
            ..outer
        };
        assert_eq!(
            without_hidden(vec![doubtful.clone(), label.clone()], &t()),
            vec![doubtful, label]
        );
    }

    #[test]
    fn a_side_line_lost_above_the_foot_is_not_short_where_the_frame_shows_its_edge() {
        // A face (90 on the floor's 200), columns 200..300, rows 300..400,
        // with a dark print (30) over columns 230..270, rows 320..360 (whose
        // edges a search of the frame from either side meets first); the
        // line finder saw the face's left side only over rows 300..340.
        let c = classified(vec![
            line(200.0, 300.0, 200.0, 340.0),
            line(300.0, 300.0, 300.0, 400.0),
            line(200.0, 400.0, 300.0, 400.0),
            line(200.0, 300.0, 300.0, 300.0),
        ]);
        let whole = painted(&[(230, 270, 320, 360, 30), (200, 300, 300, 400, 90)]);
        let b = iso_in(&whole, &c);
        assert_eq!(b.len(), 1, "{b:?}");
        assert_eq!((b[0].left.round(), b[0].right.round()), (200.0, 300.0));
        assert!((b[0].bottom - 400.0).abs() <= 1.0, "{b:?}");
        // Where the frame has no edge below the line's end (the face's left
        // part stops at row 340), the side is short: no object between.
        let stepped = painted(&[
            (230, 270, 320, 360, 30),
            (200, 300, 300, 340, 90),
            (230, 300, 340, 400, 90),
        ]);
        let ev = Evidence {
            frame: Some(&stepped),
            floor: None,
            horizon_row: 0.0,
            camera: None,
            edge_sharpness: None,
        };
        let (boxes, _) = isolate(&c, IsolationMethod::MultiObject, &t(), &ev);
        assert!(
            boxes
                .iter()
                .all(|b| b.left.round() != 200.0 || b.bottom < 390.0),
            "{boxes:?}"
        );
    }

    #[test]
    fn one_face_split_by_its_print_is_joined_and_two_objects_are_not() {
        let t = t();
        let step = |b: PixelBox| PixelBox {
            base: BaseEvidence::ColourStep { strength: 110.0 },
            ..b
        };
        let (left, right) = (
            step(pixel_box(200.0, 250.0, 300.0, 400.0)),
            step(pixel_box(290.0, 330.0, 300.0, 400.0)),
        );
        // One face (90 on the floor's 200) with a print across its middle
        // columns, whose edges bounded the two outlines: the foot's step
        // runs on under the print.
        let printed = painted(&[(200, 330, 300, 400, 90), (250, 290, 320, 370, 30)]);
        let joined = join_split_faces(vec![left.clone(), right.clone()], &printed, &t);
        assert_eq!(joined.len(), 1, "{joined:?}");
        assert_eq!((joined[0].left, joined[0].right), (200.0, 330.0));
        // Two boxes with the floor between them: no step there.
        let apart = painted(&[(200, 250, 300, 400, 90), (290, 330, 300, 400, 90)]);
        assert_eq!(
            join_split_faces(vec![left.clone(), right.clone()], &apart, &t).len(),
            2
        );
        // Feet on different rows: two objects at different ranges.
        let lower = PixelBox {
            bottom: 420.0,
            ..right.clone()
        };
        assert_eq!(join_split_faces(vec![left, lower], &printed, &t).len(), 2);
    }

    #[test]
    fn a_narrow_strip_from_a_feet_row_down_is_its_mirror_image_or_shadow() {
        let t = t();
        let tol = t.side_tolerance_px;
        let object = pixel_box(200.0, 270.0, 300.0, 400.0);
        // From the foot row down, at its right side: a strip of its mirror
        // image and shadow.
        let strip = pixel_box(265.0, 270.0 + 0.9 * tol, 400.0 + 0.5 * tol, 480.0);
        assert_eq!(
            without_below_feet(vec![object.clone(), strip.clone()], &t),
            vec![object.clone()]
        );
        // Starting lower than the foot, past the columns, or as wide as
        // half the object: kept.
        for kept in [
            pixel_box(265.0, 270.0, 400.0 + 2.0 * tol, 480.0),
            pixel_box(265.0, 270.0 + 2.0 * tol, 400.0, 480.0),
            pixel_box(220.0, 255.0, 400.0, 480.0),
        ] {
            let v = vec![object.clone(), kept];
            assert_eq!(without_below_feet(v.clone(), &t), v);
        }
        // Below a foot that is not the object's own (a nearer object's top,
        // the image's bottom, a doubtful step), nothing is told.
        for foot in [
            PixelBox {
                behind: true,
                ..object.clone()
            },
            PixelBox {
                near: true,
                ..object.clone()
            },
            PixelBox {
                doubtful_foot: true,
                ..object.clone()
            },
        ] {
            let v = vec![foot, strip.clone()];
            assert_eq!(without_below_feet(v.clone(), &t), v);
        }
    }

    #[test]
    fn a_side_piece_below_a_foot_is_the_mirror_image_when_it_is_blurred() {
        // A grey face (columns 100-160, rows 100-200) and below it either
        // its mirror image, as strong at the foot and blurred over 7 px
        // across by the floor's roughness, or a second sharp face (a box
        // standing in front, seen at the same columns).
        let paint = |blurred: bool| {
            let sharp = RgbImage::from_fn(300, 320, |x, y| {
                let inside = (100..160).contains(&x);
                let v = if inside && (100..200).contains(&y) {
                    75.0
                } else if inside && (200..300).contains(&y) {
                    let k = 0.85 * (1.0 - (y - 200) as f64 / 100.0);
                    k * 75.0 + (1.0 - k) * 200.0
                } else {
                    200.0
                };
                image::Rgb([v as u8; 3])
            });
            RgbImage::from_fn(300, 320, |x, y| {
                if !blurred || y < 200 {
                    return *sharp.get_pixel(x, y);
                }
                let n = (x.saturating_sub(3)..(x + 4).min(300)).count() as u32;
                let sum: u32 = (x.saturating_sub(3)..(x + 4).min(300))
                    .map(|xx| sharp.get_pixel(xx, y).0[0] as u32)
                    .sum();
                image::Rgb([((sum + n / 2) / n) as u8; 3])
            })
        };
        let side = |x: f64| Side {
            x,
            top: 100.0,
            bottom: 300.0,
            lines: vec![0, 1],
            piece_tops: vec![100.0, 200.0],
            border: false,
            to_bottom: false,
            slanted: false,
        };
        let (l, r) = (side(100.0), side(160.0));
        let tops = [200.0, 100.0];
        let t = t();
        assert!(below_mirror(&paint(true), (&l, &r), &tops, 200.0, &t));
        // The highest top has nothing above it to be the mirror image of.
        assert!(!below_mirror(&paint(true), (&l, &r), &tops, 100.0, &t));
        assert!(!below_mirror(&paint(false), (&l, &r), &tops, 200.0, &t));
    }

    #[test]
    fn a_dark_face_over_its_dark_mirror_image_stands_where_the_sides_sharpness_ends() {
        // A dark face (columns 100-160, rows 100-200) over its mirror image
        // in the floor, nearly as dark (3 levels: no step at the foot) and
        // blurred by the floor's roughness, down to row 240, where the lit
        // floor begins with a strong step. The side lines run on through
        // the mirror image. The foot is row 200, not 240.
        let sharp = painted(&[(100, 160, 100, 200, 50), (100, 160, 200, 240, 53)]);
        let frame = RgbImage::from_fn(646, 486, |x, y| {
            if !(200..240).contains(&y) {
                return *sharp.get_pixel(x, y);
            }
            let cols = x.saturating_sub(3)..(x + 4).min(646);
            let n = cols.clone().count() as u32;
            let sum: u32 = cols.map(|xx| sharp.get_pixel(xx, y).0[0] as u32).sum();
            image::Rgb([((sum + n / 2) / n) as u8; 3])
        });
        let c = classified(vec![
            line(100.0, 100.0, 100.0, 240.0),
            line(160.0, 100.0, 160.0, 240.0),
        ]);
        let b = iso_in(&frame, &c);
        assert_eq!(b.len(), 1, "{b:?}");
        assert!((b[0].bottom - 200.0).abs() <= 1.5, "{b:?}");
        assert!((b[0].top - 100.0).abs() <= 1.5, "{b:?}");
    }
}
