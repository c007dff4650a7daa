//! Which horizontal step between two sides is the obstacle's foot.
//!
//! Between a box's sides the row profile of the frame holds a step at every
//! horizontal edge: the base, but also every edge of the face itself (a
//! printed label, stripes, a tape band, the ribs of a crate) and of its
//! reflection in a glossy floor. The first step below the top is the base only
//! on a plain face. Here every step is a hypothesis, tested against what a
//! foot on the floor must look like:
//!
//! - **The sides end there.** A face's side edges are the sharp boundary
//!   between the face and what is behind it; at the foot they stop. Below it
//!   the floor holds at most the edges' reflection (fainter, and blurred by
//!   the floor's roughness) and the soft edge of the contact shadow, so the
//!   sharpest gradient across each side column drops. An edge inside the
//!   face leaves the sides as sharp below it as above. [`SideEdges`]
//!   measures, per row, the strongest horizontal gradient within two pixels
//!   of each side's column; a hypothesis passes when, under a side that
//!   is an edge at all (stronger than `side_edge_min`; at its own foot
//!   within a profile window of the row, as a turned face's base slants), the gradient
//!   just below the row falls below its level along the face by at least
//!   half of what a mirror image loses: the floor reflects the face with at
//!   most its Fresnel reflectance `R` at the angle the camera sees that
//!   floor point (a glazed tile of refractive index
//!   `floor_refractive_index`: `R` = 0.35 at 4.4 m, 0.57 at 8.7 m from a
//!   camera 86 cm high, as the ray grazes the floor more), so a foot leaves
//!   at most `R` of the edge below it and an edge inside the face all of it;
//!   the share allowed is the midpoint `(1 + R) / 2`, and never more than
//!   `side_end_max`.
//! - **The step spans the face.** A foot runs from side to side; a label or
//!   a logo is printed inside a margin of bare face. The step must show in
//!   the strips just inside each side (`edge_strip_share` of the face's
//!   width), at least `edge_strip_step_share` of the strongest of them.
//! - **It ends at the sides.** A step that runs on beyond both sides, in
//!   strips as wide just outside them, at least `outside_step_share` as
//!   strong, is the edge of something wider: the top of a nearer object
//!   that hides the foot, a tile seam or tape across the floor.
//! - **It is not the wall's foot.** A step within `wall_foot_band_px` of
//!   the model's floor boundary (or above it) anywhere under the face is
//!   where the model's wall meets the floor, predicted to within matching's
//!   tolerance: the outline of two lines beside a box, a door edge and the
//!   molding, bounds wall, not a face.
//! - **Its reflection is no taller than the object.** Sides that are image
//!   lines may run on below the foot into the floor's mirror image of the
//!   face, which is as tall as the face at most: a row that both sides pass
//!   by more than the height above it is an edge across the face.
//!
//! The first hypothesis from the top that passes them all is the base,
//! unless a nearer object's top comes first: below it the face is out of
//! view, and `isolate` looks for the foot beside the nearer object. When
//! none does (a face as dark as its shadow, a side against a background of
//! its own colour), the one whose sides drop the most among those passing the
//! other two is taken when they drop at all; failing that, the first step, as
//! before, and the consistency tests of `isolate` judge the box.

use image::RgbImage;
use serde::Serialize;

use super::profile::Rows;
use crate::camera::Camera;
use crate::thresholds::ObstacleThresholds;
use crate::view::floor::FloorRegion;

/// The strongest horizontal gradient near a side's column, per row.
#[derive(Debug, Clone)]
pub(crate) struct SideEdges {
    /// First row measured (image row).
    y0: usize,
    /// Per row: the gradient under the left and the right side, grey levels
    /// (the largest central difference of any channel, `|I(x+1) - I(x-1)|`,
    /// over the columns within `REACH_PX` of the side); `None` for a side
    /// that is no edge in the image (the border).
    left: Option<Vec<f64>>,
    right: Option<Vec<f64>>,
}

/// Columns either side of a side's column where its edge may lie: the side's
/// column is a line fit or a profile step, within a pixel or two of the edge.
const REACH_PX: isize = 2;

impl SideEdges {
    /// Rows `y0 .. y1` under columns `xl` and `xr` (`None`: not an edge).
    pub(crate) fn measure(
        frame: &RgbImage,
        xl: Option<f64>,
        xr: Option<f64>,
        y0: f64,
        y1: f64,
    ) -> SideEdges {
        let h = frame.height() as usize;
        let y0 = y0.floor().max(0.0) as usize;
        let y1 = (y1.ceil().max(0.0) as usize).min(h);
        let column = |x: Option<f64>| x.map(|x| side_gradient(frame, x, y0, y1, Channel::Largest));
        SideEdges {
            y0,
            left: column(xl),
            right: column(xr),
        }
    }

    /// How far the sides run on below a row: the smallest share, over the
    /// sides that are edges along the face (median gradient over rows `face`
    /// at least `min`), of the gradient in rows `below` to that median, each
    /// side taking its own foot within `slack` rows of the row (a turned
    /// face's base slants). The smallest: one side may run on below a foot
    /// past its reflection, along the edge of a shadow or of what stands
    /// behind; an edge inside the face leaves both unchanged. `None` when
    /// neither side is an edge there.
    fn end_ratio(&self, face: (f64, f64), below: (f64, f64), slack: f64, min: f64) -> Option<f64> {
        let offsets = (-slack.floor() as i64)..=(slack.floor() as i64);
        [&self.left, &self.right]
            .into_iter()
            .flatten()
            .filter_map(|g| {
                let level = median(self.rows(g, face))?;
                if level < min {
                    return None;
                }
                offsets
                    .clone()
                    .filter_map(|dy| {
                        let dy = dy as f64;
                        mean(self.rows(g, (below.0 + dy, below.1 + dy)))
                    })
                    .min_by(f64::total_cmp)
                    .map(|after| after / level)
            })
            .min_by(f64::total_cmp)
    }

    /// The values of `g` at image rows `lo .. hi` (clamped).
    fn rows<'a>(&self, g: &'a [f64], (lo, hi): (f64, f64)) -> &'a [f64] {
        let rel = |y: f64| ((y.max(0.0) as usize).saturating_sub(self.y0)).min(g.len());
        let (a, b) = (rel(lo.ceil()), rel(hi.floor()));
        if a < b { &g[a..b] } else { &[] }
    }
}

/// Does the vertical edge at column `x` (its gradient within `REACH_PX`,
/// [`side_gradient`]) run on over rows `below` at least `share` as strong
/// as over rows `along` (medians over the rows), where it is at least
/// `min` strong?
pub(crate) fn edge_runs_on(
    frame: &RgbImage,
    x: f64,
    along: (f64, f64),
    below: (f64, f64),
    (share, min): (f64, f64),
) -> bool {
    let h = frame.height() as usize;
    let rows = |(a, b): (f64, f64)| (a.max(0.0) as usize, (b.ceil().max(0.0) as usize).min(h));
    let level = |r: (f64, f64)| {
        let (a, b) = rows(r);
        median(&side_gradient(frame, x, a, b, Channel::Largest))
    };
    match (level(along), level(below)) {
        (Some(a), Some(b)) => a >= min && b >= share * a,
        _ => false,
    }
}

/// How sharp the vertical edge near column `x` is over rows `y0 .. y1`.
/// The edge is taken at the column within `reach` px of `x` whose sharpest
/// gradient ([`side_gradient`], median over the rows) is largest; its
/// sharpness is that gradient over its contrast there (the median over the
/// rows of the largest channel difference between the means of the columns
/// 3 to 6 px either side, clear of the edge's blur). A step blurred by a
/// Gaussian of `s` px gives `erf(1 / (s sqrt 2))`: 0.95 at 0.5 px (the
/// optics), 0.5 at 1.5 px, 0.3 at 3 px (a reflection of a light, the edge of
/// a shadow); a thin line (a tile seam) has little contrast across it.
/// `None` when the contrast is under `min`.
pub(crate) fn edge_sharpness(
    frame: &RgbImage,
    x: f64,
    reach: f64,
    rows: (f64, f64),
    min: f64,
) -> Option<f64> {
    sharpness_in(frame, x, reach, rows, min, Channel::Largest)
}

/// [`edge_sharpness`] or the same reading on luma, whichever is sharper:
/// whether the edge near column `x` is an object's (as sharp as the optics)
/// rather than a shadow's or a reflection's (blurred in luma too).
///
/// A frame decoded from a JPEG holds its colour differences at half
/// resolution (4:2:0 or 4:2:2 chroma) and only its luma at full: an
/// object's edge that differs from its background mostly in colour (a
/// yellow-brown box on a grey floor) is blurred over 4 px in every RGB
/// channel, while its luma step keeps the optics' sharpness. The
/// largest-channel reading alone called such a box's side a shadow's.
pub(crate) fn object_edge_sharpness(
    frame: &RgbImage,
    x: f64,
    reach: f64,
    rows: (f64, f64),
    min: f64,
) -> Option<f64> {
    let at = |channel| sharpness_in(frame, x, reach, rows, min, channel);
    match (at(Channel::Largest), at(Channel::Luma)) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

fn sharpness_in(
    frame: &RgbImage,
    x: f64,
    reach: f64,
    (y0, y1): (f64, f64),
    min: f64,
    channel: Channel,
) -> Option<f64> {
    let (gradient, col) = sharpest_column(frame, x, reach, (y0, y1), channel)?;
    let level = edge_contrast(frame, col, y0, y1, (3, 6), channel)?;
    (level >= min).then(|| gradient / level)
}

/// What a gradient or a contrast across an edge is measured on.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Channel {
    /// The largest of the three channels' differences.
    Largest,
    /// Luma, `0.299 R + 0.587 G + 0.114 B` (Rec. 601, as JPEG codes it).
    Luma,
}

impl Channel {
    /// The difference between pixels `p` and `q` (byte offsets of their red).
    fn diff(self, raw: &[u8], p: usize, q: usize) -> f64 {
        match self {
            Channel::Largest => (0..3)
                .map(|ch| raw[q + ch].abs_diff(raw[p + ch]))
                .max()
                .unwrap_or(0) as f64,
            Channel::Luma => {
                let at = |i: usize| luma([0, 1, 2].map(|ch| raw[i + ch] as f64));
                (at(q) - at(p)).abs()
            }
        }
    }
}

fn luma([r, g, b]: [f64; 3]) -> f64 {
    0.299 * r + 0.587 * g + 0.114 * b
}

/// The column within `reach` px of `x` whose sharpest gradient
/// ([`side_gradient`], median over rows `y0 .. y1`) is largest, and that gradient.
fn sharpest_column(
    frame: &RgbImage,
    x: f64,
    reach: f64,
    (y0, y1): (f64, f64),
    channel: Channel,
) -> Option<(f64, f64)> {
    let h = frame.height() as usize;
    let (a, b) = (y0.max(0.0) as usize, (y1.ceil().max(0.0) as usize).min(h));
    let reach = reach.max(0.0).floor() as isize;
    // Each candidate column's gradient is `side_gradient`'s: per row, the
    // largest difference over the columns within REACH_PX of it. Neighbouring
    // candidates share most of those differences, so each row's are taken
    // once and the windows read from them (the same numbers; this was a
    // quarter of `run_frame` in `perf`).
    let w = frame.width() as isize;
    let first = x.floor() as isize - reach;
    let n = (2 * reach + 1) as usize;
    let (lo, hi) = (
        (first - REACH_PX).max(1),
        (first + 2 * reach + REACH_PX).min(w - 2),
    );
    let raw = frame.as_raw();
    let mut diffs = vec![0.0f64; (hi - lo + 1).max(0) as usize];
    let mut grads: Vec<Vec<f64>> = vec![Vec::with_capacity(b.saturating_sub(a)); n];
    for y in a..b {
        let row = y * w as usize;
        for c in lo..=hi {
            let (p, q) = (3 * (row + c as usize - 1), 3 * (row + c as usize + 1));
            diffs[(c - lo) as usize] = channel.diff(raw, p, q);
        }
        for (k, g) in grads.iter_mut().enumerate() {
            let c = first + k as isize;
            let (wa, wb) = ((c - REACH_PX).max(1), (c + REACH_PX).min(w - 2));
            let best = (wa..=wb).fold(0.0f64, |m, c| m.max(diffs[(c - lo) as usize]));
            g.push(best);
        }
    }
    grads
        .iter()
        .enumerate()
        .filter_map(|(k, g)| {
            let col = x + (k as isize - reach) as f64;
            Some((median(g)?, col))
        })
        // The first of equals: the one nearest the left end, deterministically.
        .fold(None, |best: Option<(f64, f64)>, c| match best {
            Some(b) if b.0 >= c.0 => Some(b),
            _ => Some(c),
        })
}

/// Is the edge near column `x` (within `reach`, rows `y0 .. y1`) a step in
/// colour alone: at its sharpest column, the contrast of the columns 3 to 6
/// px either side (medians over the rows, as [`edge_sharpness`] reads it)
/// at least `min` in the largest channel but under `min` in luma? Shading,
/// shadows and reflected light change luminance; such an edge is a
/// boundary between surfaces of different colour and like luminance.
pub(crate) fn colour_edge(
    frame: &RgbImage,
    x: f64,
    reach: f64,
    (y0, y1): (f64, f64),
    min: f64,
) -> bool {
    let Some(contrast) = contrasts_at_sharpest(frame, x, reach, (y0, y1)) else {
        return false;
    };
    contrast((3, 6), Channel::Largest).is_some_and(|c| c >= min)
        && contrast((3, 6), Channel::Luma).is_some_and(|c| c < min)
}

/// The contrasts across the sharpest column within `reach` of `x` (in the
/// largest channel, as [`edge_sharpness`] finds it): [`edge_contrast`] over
/// a window of columns either side, in a channel. `None` off the frame.
fn contrasts_at_sharpest(
    frame: &RgbImage,
    x: f64,
    reach: f64,
    (y0, y1): (f64, f64),
) -> Option<impl Fn((isize, isize), Channel) -> Option<f64> + '_> {
    let (_, col) = sharpest_column(frame, x, reach, (y0, y1), Channel::Largest)?;
    Some(move |window, channel| edge_contrast(frame, col, y0, y1, window, channel))
}

/// Is the edge near column `x` (within `reach`, rows `y0 .. y1`) a thin
/// line on one surface: at its sharpest column, the columns 3 to 6 px
/// either side differ by at least `min` (the line's own blur reaches into
/// them), while those 9 to 14 px either side differ by less than `min` and
/// by less than half as much ([`step_share`]'s two readings)? Beyond a thin
/// line lies the same surface on both hands: the farther difference is
/// nearly nothing. An edge between two surfaces keeps it (about all of it
/// for flat faces, less where a face or the floor beside it is shaded),
/// and half is the midpoint. One too faint to read is no thin line here.
pub(crate) fn thin_line(
    frame: &RgbImage,
    x: f64,
    reach: f64,
    (y0, y1): (f64, f64),
    min: f64,
) -> bool {
    let Some(contrast) = contrasts_at_sharpest(frame, x, reach, (y0, y1)) else {
        return false;
    };
    match (
        contrast((3, 6), Channel::Largest),
        contrast((9, 14), Channel::Largest),
    ) {
        (Some(near), Some(wide)) => near >= min && wide < min && wide < 0.5 * near,
        _ => false,
    }
}

/// How much of the change across column `x` (within `reach`, rows `y0 ..
/// y1`) is a step there: the contrast between the columns 3 to 6 px either
/// side over that between the columns 9 to 14 px either side (medians over
/// the rows). An object's edge against what stands behind it is a
/// discontinuity with flat shading on each hand: about 1. Shading (a pool
/// of light, vignetting, a penumbra) is smooth: a linear ramp gives 0.39 (9 / 23),
/// whatever thin line (a tile seam) runs along it. `None` when the wider
/// contrast is under `min` (nothing to judge).
pub(crate) fn step_share(
    frame: &RgbImage,
    x: f64,
    reach: f64,
    (y0, y1): (f64, f64),
    min: f64,
) -> Option<f64> {
    let (_, col) = sharpest_column(frame, x, reach, (y0, y1), Channel::Largest)?;
    let near = edge_contrast(frame, col, y0, y1, (3, 6), Channel::Largest)?;
    let wide = edge_contrast(frame, col, y0, y1, (9, 14), Channel::Largest)?;
    (wide >= min).then(|| near / wide)
}

/// The median over rows `y0 .. y1` of the contrast across column `x`: the
/// difference in `channel` between the means of the columns `near` to `far`
/// px either side (see [`edge_sharpness`]); `None` off the frame or over no
/// rows.
fn edge_contrast(
    frame: &RgbImage,
    x: f64,
    y0: f64,
    y1: f64,
    (near, far): (isize, isize),
    channel: Channel,
) -> Option<f64> {
    let (w, h) = (frame.width() as isize, frame.height() as usize);
    let c = x.round() as isize;
    if c - far < 0 || c + far > w {
        return None;
    }
    let (y0, y1) = (y0.max(0.0) as usize, (y1.ceil().max(0.0) as usize).min(h));
    if y1 <= y0 {
        return None;
    }
    let raw = frame.as_raw();
    let contrast: Vec<f64> = (y0..y1)
        .map(|y| {
            let row = y * w as usize;
            let mean = |a: isize, b: isize, ch: usize| {
                (a..b)
                    .map(|x| raw[3 * (row + x as usize) + ch] as f64)
                    .sum::<f64>()
                    / (b - a) as f64
            };
            let means = |a: isize, b: isize| [0, 1, 2].map(|ch| mean(a, b, ch));
            let (after, before) = (means(c + near, c + far), means(c - far, c - near));
            match channel {
                Channel::Largest => (0..3)
                    .map(|ch| (after[ch] - before[ch]).abs())
                    .fold(0.0, f64::max),
                Channel::Luma => (luma(after) - luma(before)).abs(),
            }
        })
        .collect();
    median(&contrast)
}

/// `max over x in [c - REACH, c + REACH] of |I(x+1, y) - I(x-1, y)|` in
/// `channel` for each row `y0 .. y1`, `c` the pixel holding column `x`.
fn side_gradient(frame: &RgbImage, x: f64, y0: usize, y1: usize, channel: Channel) -> Vec<f64> {
    let w = frame.width() as isize;
    let c = x.floor() as isize;
    let (a, b) = ((c - REACH_PX).max(1), (c + REACH_PX).min(w - 2));
    let raw = frame.as_raw();
    (y0..y1)
        .map(|y| {
            let row = y * w as usize;
            let mut best = 0.0f64;
            for x in a..=b {
                let (p, q) = (3 * (row + x as usize - 1), 3 * (row + x as usize + 1));
                best = best.max(channel.diff(raw, p, q));
            }
            best
        })
        .collect()
}

/// The element at `len / 2` of `v` sorted (the upper median); `None` when
/// empty. Selected, not sorted: the same element in linear time (this was a
/// tenth of a whole run in `perf`, `where_sides_end` taking one per row).
fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    let k = s.len() / 2;
    Some(*s.select_nth_unstable_by(k, f64::total_cmp).1)
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// One candidate foot and what the tests made of it (`detect --explain`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BaseHypothesis {
    /// The step's row (top origin) and strength (grey levels).
    pub y: f64,
    /// The step's strength, grey levels.
    pub strength: f64,
    /// How much of the sides' sharpest gradient remains just below the row
    /// (`None`: no side is an edge).
    pub side_end: Option<f64>,
    /// The largest `side_end` a foot there may leave (from the floor's
    /// reflectance at that range).
    pub side_end_max: f64,
    /// Taken as the base.
    pub chosen: bool,
    /// The step shows in the strips along both sides.
    pub spans: bool,
    /// The step runs on beyond both sides, as strong: the edge of something
    /// wider (a nearer object's top, a floor line), not this face's foot.
    pub extends_past: bool,
    /// At or above the model's wall foot under the face.
    pub wall_foot: bool,
    /// A nearer object's top: its sides stand inside the face from this row.
    pub nearer_top: bool,
    /// Both sides (image lines) run on below the row farther than the
    /// height above it.
    pub runs_on: bool,
    /// Found where both sides end, with no colour step there to speak of
    /// (`where_sides_end`); `strength` is the profile's step at the row.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub sides_end_only: bool,
}

impl BaseHypothesis {
    /// Passes every test but the sides' end.
    pub(crate) fn plausible(&self) -> bool {
        self.spans && !self.extends_past && !self.wall_foot && !self.runs_on
    }

    /// Passes every test.
    pub(crate) fn consistent(&self) -> bool {
        self.plausible() && self.side_end.is_none_or(|r| r <= self.side_end_max)
    }
}

/// The unpolarised Fresnel reflectance of a dielectric of refractive index
/// `n` (from air) at incidence `theta` from the normal, radians.
pub(crate) fn fresnel_reflectance(theta: f64, n: f64) -> f64 {
    let (ci, si) = (theta.cos(), theta.sin());
    let st = si / n;
    if st >= 1.0 {
        return 1.0;
    }
    let ct = (1.0 - st * st).sqrt();
    let rs = ((ci - n * ct) / (ci + n * ct)).powi(2);
    let rp = ((ct - n * ci) / (ct + n * ci)).powi(2);
    (0.5 * (rs + rp)).clamp(0.0, 1.0)
}

/// The largest share of a side's gradient that may remain below a foot
/// at image row `y` (see the module's notes).
fn side_end_max(y: f64, camera: Option<&Camera>, t: &ObstacleThresholds) -> f64 {
    mirror_share(y, camera, t).map_or(t.side_end_max, |r| (0.5 * (1.0 + r)).min(t.side_end_max))
}

/// The floor's reflectance `R` where image row `y` meets it: the largest
/// share of a side's gradient its mirror image keeps below a foot there.
/// `None` without a camera, or for a row that sees no floor.
fn mirror_share(y: f64, camera: Option<&Camera>, t: &ObstacleThresholds) -> Option<f64> {
    let range = camera?.range_from_row(y)?;
    // The floor's normal is vertical: incidence is the ray's angle from it.
    Some(fresnel_reflectance(
        (range / camera?.height_m).atan(),
        t.floor_refractive_index,
    ))
}

/// What [`choose`] needs to test the hypotheses of one pair of sides.
pub(crate) struct Face<'a> {
    pub(crate) frame: &'a RgbImage,
    /// The face's columns (the sides').
    pub(crate) left: f64,
    /// The model's visible floor, for the wall's foot.
    pub(crate) floor: Option<&'a FloorRegion>,
    pub(crate) right: f64,
    /// The top row found.
    pub(crate) top: f64,
    /// The sides' lowest ends, when both are image lines (which may run on
    /// into the reflection); `None` otherwise.
    pub(crate) line_ends: Option<f64>,
    pub(crate) edges: &'a SideEdges,
    /// For the range, hence the viewing angle, of a foot's row.
    pub(crate) camera: Option<&'a Camera>,
    /// Do the sides of a nearer object stand inside the face's columns from
    /// this row down (see `isolate::in_front`)? Its top is then the lowest
    /// row of the face in view, and `isolate` looks for the foot beside it.
    pub(crate) nearer_top: &'a dyn Fn(f64) -> bool,
}

/// What [`choose`] made of a pair's steps.
pub(crate) struct BaseChoice {
    /// The foot's row and step strength.
    pub(crate) pick: Option<(f64, f64)>,
    /// The pick passed every test (or is a nearer object's top); otherwise
    /// it is the fallback, for `isolate`'s consistency tests to judge.
    pub(crate) consistent: bool,
    pub(crate) hypotheses: Vec<BaseHypothesis>,
}

/// The base among `steps` (rows and strengths, top to bottom, all within
/// the profile `rows`), and every hypothesis as tested.
pub(crate) fn choose(steps: &[(f64, f64)], f: &Face<'_>, t: &ObstacleThresholds) -> BaseChoice {
    let strips = EdgeStrips::new(f, steps, t);
    let wall_foot = wall_foot(f);
    let mut hyps: Vec<BaseHypothesis> = steps
        .iter()
        // The search may land on one peak twice (see `Rows::steps`).
        .enumerate()
        .filter(|&(k, s)| k == 0 || steps[k - 1].0 != s.0)
        .map(|(_, &(y, strength))| {
            let height = y - f.top;
            // Clear of the step's own blur (the profile window) on each side;
            // along the face from below the top's blur.
            let gap = t.profile_window_px;
            let face = (f.top + (t.face_rows_margin * height).max(gap), y - gap);
            let reach = (t.side_end_rows_share * height).clamp(gap, t.side_end_rows_max_px);
            let below = (y + gap, y + gap + reach);
            BaseHypothesis {
                y,
                strength,
                side_end: f.edges.end_ratio(face, below, gap, t.side_edge_min),
                side_end_max: side_end_max(y, f.camera, t),
                chosen: false,
                spans: strips.spans(y, strength, t),
                extends_past: strips.extends_past(y, strength, t),
                wall_foot: wall_foot.is_some_and(|w| y < w + t.wall_foot_band_px),
                nearer_top: (f.nearer_top)(y),
                runs_on: f
                    .line_ends
                    .is_some_and(|e| e > y + height + t.side_tolerance_px),
                sides_end_only: false,
            }
        })
        .collect();
    // The first consistent one; or, before it, a nearer object's top on the
    // floor, below which the face is out of view (`isolate` finds the foot
    // beside it).
    let consistent = hyps
        .iter()
        .position(|h| h.consistent() || (h.nearer_top && !h.wall_foot))
        .map(|k| clean_foot_below(&hyps, k, f, t).unwrap_or(k));
    // Failing that, the plausible one whose sides drop the most, if they drop.
    let dropping = || {
        (0..hyps.len())
            .filter(|&k| hyps[k].plausible())
            .filter_map(|k| hyps[k].side_end.filter(|&r| r < 1.0).map(|r| (k, r)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    };
    // Failing that, the first step: `isolate`'s consistency tests judge it.
    let chosen = consistent
        .or_else(dropping)
        .or((!hyps.is_empty()).then_some(0));
    if let Some(k) = chosen {
        hyps[k].chosen = true;
    }
    BaseChoice {
        pick: chosen.map(|k| (hyps[k].y, hyps[k].strength)),
        consistent: consistent.is_some(),
        hypotheses: hyps,
    }
}

/// A consistent hypothesis below `k` whose sides end as a foot's must,
/// when `k`'s end doubtfully and the face goes on between the two.
///
/// A foot leaves below it at most the floor's reflectance `R` of the
/// sides' gradient (their mirror image); an edge inside the face leaves all
/// of it; `side_end_max` is the midpoint. So a row that keeps more than `R`
/// passes on the side of doubt: below the last rib of a crate one side
/// weakens (the crate's open structure against what is behind) while
/// staying an edge, and the rib passes as a foot would, 10 to 20 rows above
/// the contact line. Such a doubtful hypothesis yields to the first lower
/// one that passes every test and leaves at most `R`, when the rows between
/// the two are the face, not its mirror image or shadow. That is told by
/// chromaticity, which shading and shadow leave as it is and a mirror image
/// blends: the floor there shows at most `R` of the face over its own
/// colour, so the strip's chromaticity lies at most `R` of the way from the
/// floor's (below the lower row) to the face's (above the doubtful one);
/// the face's own lies all the way. The midpoint decides, as for the sides.
/// (A kraft box's foot over its reflection in a grazing view keeps more
/// than `R` of its sides, which stay sharp on a smooth floor, and the
/// reflection's lower end is a strong step that leaves nothing; in
/// luminance the reflection, darkened by the contact shadow, looks like the
/// face: its chromaticity is the floor's.) `None`: no such hypothesis, no
/// camera to know `R` by, or face and floor of one chromaticity (a grey box
/// on a grey floor keeps the first consistent row, as before).
fn clean_foot_below(
    hyps: &[BaseHypothesis],
    k: usize,
    f: &Face<'_>,
    t: &ObstacleThresholds,
) -> Option<usize> {
    let h = &hyps[k];
    let mirror = |y| mirror_share(y, f.camera, t);
    let r = mirror(h.y)?;
    if h.nearer_top || h.side_end? <= r {
        return None;
    }
    let gap = t.profile_window_px;
    let inset = t.edge_strip_share * (f.right - f.left);
    let cols = (f.left + inset, f.right - inset);
    let colour = |rows: (f64, f64)| chromaticity(mean_colour(f.frame, cols, rows)?);
    let face = colour((
        f.top + (t.face_rows_margin * (h.y - f.top)).max(gap),
        h.y - gap,
    ))?;
    (k + 1..hyps.len()).find(|&j| {
        let l = &hyps[j];
        let strip = (h.y + gap, l.y - gap);
        let floor = (l.y + gap, l.y + gap + (strip.1 - strip.0));
        l.consistent()
            && !l.nearer_top
            && l.side_end.zip(mirror(l.y)).is_some_and(|(e, m)| e <= m)
            && strip.1 - strip.0 >= gap
            && colour(strip)
                .zip(colour(floor))
                .and_then(|(s, g)| share_along(g, face, s))
                .is_some_and(|share| share > 0.5 * (1.0 + r))
    })
}

/// The mean colour of the pixels in columns `cols` and rows `rows`
/// (clamped to the image), linear in the frame's values; `None` when empty.
fn mean_colour(frame: &RgbImage, cols: (f64, f64), rows: (f64, f64)) -> Option<[f64; 3]> {
    let clamp = |v: f64, n: u32| (v.max(0.0) as u32).min(n);
    let (x0, x1) = (
        clamp(cols.0.ceil(), frame.width()),
        clamp(cols.1.floor(), frame.width()),
    );
    let (y0, y1) = (
        clamp(rows.0.ceil(), frame.height()),
        clamp(rows.1.floor(), frame.height()),
    );
    let n = f64::from(x1.saturating_sub(x0)) * f64::from(y1.saturating_sub(y0));
    if n == 0.0 {
        return None;
    }
    let mut sum = [0.0; 3];
    for y in y0..y1 {
        for x in x0..x1 {
            let p = frame.get_pixel(x, y).0;
            for c in 0..3 {
                sum[c] += f64::from(p[c]);
            }
        }
    }
    Some(sum.map(|v| v / n))
}

/// A colour's chromaticity, `c / (r + g + b)`: what shading and shadow
/// leave unchanged (they scale the light), and a mirror image blends.
/// `None` for a colour too dark to have one (a mean under `DARK` grey
/// levels a channel, where noise and the encoder's rounding decide it).
fn chromaticity(c: [f64; 3]) -> Option<[f64; 3]> {
    const DARK: f64 = 8.0;
    let sum: f64 = c.iter().sum();
    (sum >= 3.0 * DARK).then(|| c.map(|v| v / sum))
}

/// How far chromaticity `c` lies from `from` towards `to`, projected on the
/// line through them (0 at `from`, 1 at `to`); `None` when they are less
/// than `MIN_APART` apart (a grey box on a grey floor: the share would be
/// a ratio of the encoder's and the white balance's small errors).
fn share_along(from: [f64; 3], to: [f64; 3], c: [f64; 3]) -> Option<f64> {
    const MIN_APART: f64 = 0.03;
    let d: [f64; 3] = std::array::from_fn(|i| to[i] - from[i]);
    let len2: f64 = d.iter().map(|v| v * v).sum();
    (len2 >= MIN_APART * MIN_APART)
        .then(|| (0..3).map(|i| (c[i] - from[i]) * d[i]).sum::<f64>() / len2)
}

/// The floor boundary's lowest row under the face: the wall's foot.
fn wall_foot(f: &Face<'_>) -> Option<f64> {
    f.floor.map(|fl| {
        (f.left.ceil() as i64..f.right.floor() as i64)
            .map(|c| fl.top_at(c as f64 + 0.5))
            .fold(f64::NEG_INFINITY, f64::max)
    })
}

/// The foot of a face that shows no colour step at its foot: a dark face
/// over its own shadow and its reflection in a glossy floor (a dark box under
/// a ceiling light that is off) meets the floor with a step of a few grey
/// levels, or a gradual ramp, under any noise-safe step threshold. Its sides
/// still end there: above the foot each is the sharp edge between the face
/// and what stands behind, below it only the face's mirror image, at most
/// `R` (the floor's Fresnel reflectance there) as strong, fading with the
/// floor's roughness. The row is where the two sides' gradients fall the
/// most together (the smaller of their two drops, over a profile window
/// above and below, each a share of the side's level along the face above);
/// it is a foot when both sides, not merely one as for a colour step (with
/// no step, nothing else speaks for the row), stay at most `(1 + R) / 2`
/// of their level over the rows below, half the height above or
/// `side_end_rows_max_px` if more, and over the two profile windows just
/// below the row (where a mirror image is at its sharpest), and the row is
/// no wall's foot, no nearer
/// object's top, and no row that a side runs on past farther than the
/// height above it (the caller gives the lower of the sides' line ends as
/// `Face::line_ends`: each side must end there). Rows `lo .. hi`; `None`
/// when no row passes, or a side is the border or no edge.
pub(crate) fn where_sides_end(
    f: &Face<'_>,
    rows: &Rows,
    (lo, hi): (f64, f64),
    t: &ObstacleThresholds,
) -> Option<BaseHypothesis> {
    let (Some(gl), Some(gr)) = (&f.edges.left, &f.edges.right) else {
        return None;
    };
    let gap = t.profile_window_px.max(1.0);
    let level = |g: &[f64], y: f64| {
        let height = y - f.top;
        median(
            f.edges
                .rows(g, (f.top + (t.face_rows_margin * height).max(gap), y - gap)),
        )
        .filter(|&l| l >= t.side_edge_min)
    };
    let drop = |g: &[f64], y: f64| {
        let l = level(g, y)?;
        let above = mean(f.edges.rows(g, (y - gap, y)))?;
        let below = mean(f.edges.rows(g, (y, y + gap)))?;
        Some((above - below) / l)
    };
    let (first, last) = (lo.ceil() as i64, hi.floor() as i64);
    let (y, _) = (first..=last)
        .filter_map(|y| {
            let y = y as f64;
            let d = drop(gl, y)?.min(drop(gr, y)?);
            (d > 0.0).then_some((y, d))
        })
        // The first of equals, deterministically.
        .fold(None, |best: Option<(f64, f64)>, c| match best {
            Some(b) if b.1 >= c.1 => Some(b),
            _ => Some(c),
        })?;
    let height = y - f.top;
    let below = (
        y + gap,
        y + gap + (0.5 * height).max(t.side_end_rows_max_px),
    );
    let ratio = |g: &[f64], rows: (f64, f64)| Some(mean(f.edges.rows(g, rows))? / level(g, y)?);
    // And just below the row, where a mirror image is at its sharpest (the
    // floor's roughness blurs it more the farther from the contact): over
    // the long window alone, a side that runs on for a few rows at full
    // strength (the face going on below a row where the other side's
    // background merely matched the face) averages out under the limit.
    let just_below = (y + gap, y + 3.0 * gap);
    let end = [below, just_below]
        .into_iter()
        .map(|rows| Some(ratio(gl, rows)?.max(ratio(gr, rows)?)))
        .try_fold(0.0f64, |m, r| Some(m.max(r?)))?;
    let max = side_end_max(y, f.camera, t);
    let wall_foot = wall_foot(f).is_some_and(|w| y < w + t.wall_foot_band_px);
    let hypothesis = BaseHypothesis {
        y,
        strength: rows.strongest(y - gap, y + gap, 0.0).map_or(0.0, |s| s.1),
        side_end: Some(end),
        side_end_max: max,
        chosen: true,
        spans: true,
        extends_past: false,
        wall_foot,
        nearer_top: (f.nearer_top)(y),
        runs_on: f
            .line_ends
            .is_some_and(|e| e > y + height + t.side_tolerance_px),
        sides_end_only: true,
    };
    (hypothesis.consistent() && !hypothesis.nearer_top && height >= t.top_gap_min_px)
        .then_some(hypothesis)
}

/// Row profiles of the strips just inside each side, and just outside.
struct EdgeStrips {
    inside: Option<[Rows; 2]>,
    outside: [Option<Rows>; 2],
}

impl EdgeStrips {
    fn new(f: &Face<'_>, steps: &[(f64, f64)], t: &ObstacleThresholds) -> EdgeStrips {
        let (Some(first), Some(last)) = (steps.first(), steps.last()) else {
            return EdgeStrips {
                inside: None,
                outside: [None, None],
            };
        };
        let inset = t.profile_inset_px;
        let inner = (f.right - f.left) - 2.0 * inset;
        let width = (t.edge_strip_share * inner).max(t.profile_window_px);
        let (lo, hi) = (first.0 - t.side_tolerance_px, last.0 + t.side_tolerance_px);
        // `Rows` insets a strip by `inset` at each end: a strip of `width`
        // starting `inset` from a side spans `width + 2 inset`.
        let strip = |a: f64, b: f64| Rows::new(f.frame, a, b, lo, hi, t);
        let span = width + 2.0 * inset;
        // Too narrow a face to split: the whole face is the strip.
        let inside = (2.0 * width < inner)
            .then(|| strip(f.left, f.left + span).zip(strip(f.right - span, f.right)))
            .flatten()
            .map(|(a, b)| [a, b]);
        let frame_w = f.frame.width() as f64;
        let outside = [
            (f.left - span >= 0.0)
                .then(|| strip(f.left - span, f.left))
                .flatten(),
            (f.right + span <= frame_w)
                .then(|| strip(f.right, f.right + span))
                .flatten(),
        ];
        EdgeStrips { inside, outside }
    }

    /// The strongest step within a profile window of row `y` in `r`.
    fn step_at(r: &Rows, y: f64, t: &ObstacleThresholds) -> f64 {
        let w = t.profile_window_px;
        r.strongest(y - w, y + w, 0.0).map_or(0.0, |s| s.1)
    }

    /// Does a step at row `y` (of `strength` across the whole face) show in
    /// both inside strips, each at least `edge_strip_step_share` of that strength?
    fn spans(&self, y: f64, strength: f64, t: &ObstacleThresholds) -> bool {
        let Some(strips) = &self.inside else {
            return true;
        };
        strips
            .iter()
            .all(|r| Self::step_at(r, y, t) >= t.edge_strip_step_share * strength)
    }

    /// Does it run on beyond both sides at least `outside_step_share` as
    /// strong? (Unknown beyond the image's border: no.)
    fn extends_past(&self, y: f64, strength: f64, t: &ObstacleThresholds) -> bool {
        self.outside.iter().all(|r| {
            r.as_ref()
                .is_some_and(|r| Self::step_at(r, y, t) >= t.outside_step_share * strength)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::thresholds::Thresholds;

    fn t() -> ObstacleThresholds {
        Thresholds::yamabico().obstacles
    }

    #[test]
    fn fresnel_reflectance_of_glass_like_floors() {
        // Normal incidence: ((n - 1) / (n + 1))^2 = 0.04 for n = 1.5.
        assert!((fresnel_reflectance(0.0, 1.5) - 0.04).abs() < 1e-12);
        // Brewster's angle: p vanishes, s is 0.148 (Hecht), so R = 0.074.
        let b = 1.5f64.atan();
        assert!((fresnel_reflectance(b, 1.5) - 0.0739).abs() < 5e-4);
        // Grazing: everything is reflected; the angles of the module's notes.
        assert!(fresnel_reflectance(std::f64::consts::FRAC_PI_2 - 1e-9, 1.5) > 0.999);
        let at = |range: f64| fresnel_reflectance((range / 0.8636f64).atan(), 1.5);
        assert!((at(4.4) - 0.35).abs() < 0.01, "{}", at(4.4));
        assert!((at(8.7) - 0.57).abs() < 0.01, "{}", at(8.7));
    }

    /// A 200 x 160 frame: floor grey, a face of `face` colour over columns
    /// 60..140 and rows 40..100 standing on it, with a band of `band` colour
    /// over `band_cols` and rows 60..70, and the face's mirror image below
    /// the foot at `reflect` of its contrast with the floor.
    fn frame(face: [u8; 3], band: [u8; 3], band_cols: (u32, u32), reflect: f64) -> RgbImage {
        let floor = [170.0, 165.0, 150.0];
        RgbImage::from_fn(200, 160, |x, y| {
            let inside = (60..140).contains(&x);
            let c = if inside && (40..100).contains(&y) {
                if (60..70).contains(&y) && (band_cols.0..band_cols.1).contains(&x) {
                    band
                } else {
                    face
                }
            } else if inside && (100..160).contains(&y) {
                // The mirror image of row 199 - y, fading with depth.
                let m = 199 - y;
                let src = if (60..70).contains(&m) && (band_cols.0..band_cols.1).contains(&x) {
                    band
                } else {
                    face
                };
                let k = reflect * (1.0 - (y - 100) as f64 / 60.0);
                let mix = |i: usize| (k * src[i] as f64 + (1.0 - k) * floor[i]).round() as u8;
                [mix(0), mix(1), mix(2)]
            } else {
                floor.map(|v| v as u8)
            };
            image::Rgb(c)
        })
    }

    /// The face between columns 60 and 140 from row 40 of `img`, its row
    /// profile, and the thresholds, handed to `f`.
    fn with_face<R>(
        img: &RgbImage,
        f: impl FnOnce(&Face<'_>, &Rows, &ObstacleThresholds) -> R,
    ) -> R {
        let t = t();
        let rows = Rows::new(img, 60.0, 140.0, 37.0, 160.0, &t).unwrap();
        let edges = SideEdges::measure(img, Some(60.0), Some(140.0), 40.0, 160.0);
        let face = Face {
            frame: img,
            left: 60.0,
            floor: None,
            right: 140.0,
            top: 40.0,
            line_ends: None,
            edges: &edges,
            camera: None,
            nearer_top: &|_| false,
        };
        f(&face, &rows, &t)
    }

    fn choose_in(img: &RgbImage) -> (Option<(f64, f64)>, Vec<BaseHypothesis>) {
        let c = with_face(img, |face, rows, t| {
            choose(&rows.steps(50.0, 150.0, t.base_step_min), face, t)
        });
        (c.pick, c.hypotheses)
    }

    #[test]
    fn a_band_across_the_face_is_not_its_foot() {
        // Tape across the whole face, and a strong reflection (0.6).
        let img = frame([120, 80, 45], [150, 110, 60], (60, 140), 0.6);
        let (chosen, hyps) = choose_in(&img);
        assert!(hyps.len() >= 3, "{hyps:?}");
        let (y, _) = chosen.unwrap();
        assert!((y - 100.0).abs() <= 1.0, "{y}: {hyps:?}");
        // The band's edges were candidates, the sides running on past them
        // (at the band's own contrast with the floor: 90 / 105 levels).
        let band = hyps.iter().find(|h| (h.y - 60.0).abs() <= 1.0).unwrap();
        assert!(band.side_end.unwrap() > band.side_end_max, "{band:?}");
        assert!(!band.consistent() && !band.chosen);
    }

    #[test]
    fn a_label_inside_a_margin_is_not_its_foot() {
        // A dark label inset 20 px from each side: it does not span the face.
        let img = frame([120, 80, 45], [30, 30, 30], (80, 120), 0.3);
        let (chosen, hyps) = choose_in(&img);
        let label = hyps.iter().find(|h| (h.y - 60.0).abs() <= 1.0).unwrap();
        assert!(!label.spans, "{label:?}");
        assert!((chosen.unwrap().0 - 100.0).abs() <= 1.0, "{hyps:?}");
    }

    /// A 646 x 486 frame (the thesis camera's) with a face over columns
    /// 200..300 from row 300 to `strip_from`, then `strip` down to row
    /// 400, then the floor: a crate's last rib and its foot, or a foot and
    /// its mirror image, as [`clean_foot_below`] must tell them apart.
    fn foot_frame(face: [f64; 3], strip: [f64; 3], strip_from: u32) -> RgbImage {
        let floor = [170.0, 165.0, 150.0];
        RgbImage::from_fn(646, 486, |x, y| {
            let c = match ((200..300).contains(&x), y) {
                (true, 300..) if y < strip_from => face,
                (true, 300..400) => strip,
                _ => floor,
            };
            image::Rgb(c.map(|v| v.round() as u8))
        })
    }

    fn hypothesis(
        y: f64,
        side_end: f64,
        camera: &Camera,
        t: &ObstacleThresholds,
    ) -> BaseHypothesis {
        BaseHypothesis {
            y,
            strength: 30.0,
            side_end: Some(side_end),
            side_end_max: side_end_max(y, Some(camera), t),
            chosen: false,
            spans: true,
            extends_past: false,
            wall_foot: false,
            nearer_top: false,
            runs_on: false,
            sides_end_only: false,
        }
    }

    /// Which of a doubtful row 380 (its sides keep `first_end`) and a clean
    /// foot at 400 below it [`clean_foot_below`] takes in `img`.
    fn lower_taken(img: &RgbImage, first_end: f64) -> Option<usize> {
        let t = t();
        let camera = Camera::thesis();
        let edges = SideEdges::measure(img, Some(200.0), Some(300.0), 300.0, 486.0);
        let face = Face {
            frame: img,
            left: 200.0,
            floor: None,
            right: 300.0,
            top: 300.0,
            line_ends: None,
            edges: &edges,
            camera: Some(&camera),
            nearer_top: &|_| false,
        };
        let hyps = [
            hypothesis(380.0, first_end, &camera, &t),
            hypothesis(400.0, 0.1, &camera, &t),
        ];
        assert!(hyps.iter().all(BaseHypothesis::consistent), "{hyps:?}");
        clean_foot_below(&hyps, 0, &face, &t)
    }

    #[test]
    fn a_crates_last_rib_yields_to_its_foot_and_a_foot_to_no_mirror_image() {
        let camera = Camera::thesis();
        let r = mirror_share(380.0, Some(&camera), &t()).unwrap();
        // R = 0.45 at row 380, 5.9 m from a camera 86 cm up: sides that
        // keep 0.65 there pass (under (1 + R) / 2 = 0.73), doubtfully.
        assert!((0.44..0.46).contains(&r), "{r}");
        let red = [180.0, 40.0, 35.0];
        // A red crate: its face goes on, the same red, down to row 400.
        let crate_face = foot_frame(red, [150.0, 33.0, 29.0], 380);
        assert_eq!(lower_taken(&crate_face, 0.65), Some(1));
        // The same doubt, but the strip is the red face's mirror image in
        // the grey floor (R of the face over the floor), darkened to the
        // face's own luminance by the contact shadow: not the face.
        let floor = [170.0, 165.0, 150.0];
        let mirror: [f64; 3] = std::array::from_fn(|i| 0.55 * (r * red[i] + (1.0 - r) * floor[i]));
        let mirrored = foot_frame(red, mirror, 380);
        assert_eq!(lower_taken(&mirrored, 0.65), None);
        // A foot whose sides leave no more than a mirror image may: kept.
        assert_eq!(lower_taken(&crate_face, 0.9 * r), None);
        // A grey face on the grey floor: chromaticity cannot tell, and the
        // first consistent row stays.
        let grey = [90.0, 87.0, 79.0];
        assert_eq!(lower_taken(&foot_frame(grey, grey, 380), 0.65), None);
    }

    #[test]
    fn a_plain_face_is_unchanged() {
        let img = frame([120, 80, 45], [120, 80, 45], (60, 140), 0.4);
        let (chosen, hyps) = choose_in(&img);
        assert_eq!(hyps.iter().filter(|h| h.chosen).count(), 1);
        assert!((chosen.unwrap().0 - 100.0).abs() <= 1.0, "{hyps:?}");
    }

    #[test]
    fn a_step_running_on_past_both_sides_is_not_a_foot() {
        // A nearer object's top at row 70, wider than the face: the step
        // shows beyond both sides.
        let mut img = frame([120, 80, 45], [120, 80, 45], (60, 140), 0.3);
        for y in 70..160 {
            for x in 20..180 {
                img.put_pixel(x, y, image::Rgb([40, 40, 90]));
            }
        }
        let (_, hyps) = choose_in(&img);
        let cut = hyps.iter().find(|h| (h.y - 70.0).abs() <= 1.0).unwrap();
        assert!(cut.extends_past, "{cut:?}");
        assert!(!cut.plausible());
    }

    fn sides_end_in(img: &RgbImage) -> Option<BaseHypothesis> {
        with_face(img, |face, rows, t| {
            where_sides_end(face, rows, (50.0, 150.0), t)
        })
    }

    #[test]
    fn the_foot_where_both_sides_end_and_not_where_one_does() {
        // A face over a faint reflection: both sides end at row 100.
        let img = frame([60, 58, 55], [60, 58, 55], (60, 140), 0.2);
        let foot = sides_end_in(&img).expect("both sides end at the foot");
        assert!((foot.y - 100.0).abs() <= 1.0, "{foot:?}");
        assert!(foot.sides_end_only && foot.side_end.unwrap() <= foot.side_end_max);
        // The same face, but a dark post runs on down past the foot along
        // its right side: that side does not end, so the row is no foot.
        let mut post = img.clone();
        for y in 100..160 {
            for x in 140..150 {
                post.put_pixel(x, y, image::Rgb([30, 30, 30]));
            }
            for x in 130..140 {
                post.put_pixel(x, y, image::Rgb([170, 165, 150]));
            }
        }
        assert_eq!(sides_end_in(&post), None);
    }

    #[test]
    fn no_foot_where_one_sides_background_matches_the_face() {
        // The same face, but from row 85 down what stands beside its right
        // side has the face's own shade (that edge vanishes), and beside its
        // left side a little darker floor (that edge weakens by a tenth).
        // Both sides drop at row 85, and over the long window below it the
        // left side's edge averages under the limit (the face ends 15 rows
        // lower); just below the row it is still nine tenths as strong: the
        // face goes on, so row 85 is no foot.
        let face = [60, 58, 55];
        let mut img = frame(face, face, (60, 140), 0.2);
        for y in 85..100 {
            for x in 140..150 {
                img.put_pixel(x, y, image::Rgb(face));
            }
            for x in 50..60 {
                img.put_pixel(x, y, image::Rgb([160, 155, 141]));
            }
        }
        let foot = sides_end_in(&img);
        assert!(
            foot.is_none_or(|f| (f.y - 100.0).abs() <= 1.0),
            "a foot where the face goes on: {foot:?}"
        );
    }

    #[test]
    fn an_edge_is_a_step_and_a_seam_on_shading_is_not() {
        // Column 50 of three 100 x 40 frames: an edge between flat shades
        // (80 | 180), a ramp of light (2 levels a column), and the same ramp
        // with a dark tile seam along column 50 (which makes it look sharp).
        let paint = |f: &dyn Fn(u32) -> f64| {
            RgbImage::from_fn(100, 40, |x, _| {
                image::Rgb([f(x).clamp(0.0, 255.0) as u8; 3])
            })
        };
        let edge = paint(&|x| if x < 50 { 80.0 } else { 180.0 });
        let ramp = paint(&|x| 60.0 + 2.0 * x as f64);
        let seam = paint(&|x| 60.0 + 2.0 * x as f64 - if x == 50 { 25.0 } else { 0.0 });
        let t = t();
        let share =
            |img: &RgbImage| step_share(img, 50.0, 2.0, (5.0, 35.0), t.side_edge_min).unwrap();
        assert!(share(&edge) > 0.95, "{}", share(&edge));
        // A linear ramp: the ratio of the windows' spans, centres 9 and 23 px apart.
        assert!((share(&ramp) - 9.0 / 23.0).abs() < 0.05, "{}", share(&ramp));
        assert!(
            share(&seam) < t.near_side_step_share_min,
            "{}",
            share(&seam)
        );
        // The seam fools the sharpness alone.
        let sharp =
            |img: &RgbImage| edge_sharpness(img, 50.0, 2.0, (5.0, 35.0), t.side_edge_min).unwrap();
        assert!(sharp(&seam) > t.near_side_sharpness_min, "{}", sharp(&seam));
    }

    #[test]
    fn a_colour_edge_through_jpeg_chroma_is_an_object_edge_and_a_penumbra_is_not() {
        // A yellow-brown box (135, 100, 65) against a grey floor
        // (135, 130, 120): their step is mostly in colour (blue 55 levels,
        // luma 24). JPEG keeps luma at full resolution and colour at half
        // (4:2:0, as most cameras' encoders and PIL's).
        // The step inside a chroma sample (columns 50 and 51 share one).
        const EDGE: u32 = 51;
        let edge = |blur: f64| {
            RgbImage::from_fn(100, 48, |x, _| {
                // The share of box at column x: a step, or a ramp `blur` px wide.
                let u = if blur == 0.0 {
                    f64::from(u8::from(x >= EDGE))
                } else {
                    ((x as f64 + 0.5 - EDGE as f64) / blur + 0.5).clamp(0.0, 1.0)
                };
                let mix = |a: f64, b: f64| (a + (b - a) * u).round() as u8;
                image::Rgb([mix(135.0, 135.0), mix(130.0, 100.0), mix(120.0, 65.0)])
            })
        };
        let jpeg = crate::detect::testutil::jpeg_420;
        let t = t();
        let rows = (4.0, 44.0);
        let x = EDGE as f64;
        let largest = |img: &RgbImage| edge_sharpness(img, x, 2.0, rows, t.side_edge_min).unwrap();
        let object =
            |img: &RgbImage| object_edge_sharpness(img, x, 2.0, rows, t.side_edge_min).unwrap();
        let (step, step_jpeg) = (edge(0.0), jpeg(&edge(0.0)));
        // Without compression both readings see a step.
        assert!(largest(&step) > 0.9 && object(&step) > 0.9);
        // Through JPEG the colour is blurred in every channel; luma is not.
        assert!(largest(&step_jpeg) < 0.75, "{}", largest(&step_jpeg));
        assert!(object(&step_jpeg) > 0.85, "{}", object(&step_jpeg));
        // A penumbra 6 px wide (a shadow's edge) is blurred in luma too:
        // a linear ramp of width w reads 2 / w.
        let ramp = jpeg(&edge(6.0));
        assert!(object(&ramp) < 0.45, "{}", object(&ramp));
    }

    #[test]
    fn a_colour_step_of_the_floors_luminance_is_a_colour_edge_and_a_shadow_is_not() {
        // A light-grey box face (150, 152, 160) against a warmer floor of
        // about its luminance (160, 150, 130): the blue differs by 30
        // levels, luma by 2.4. Its side through 4:2:0 chroma reads far less
        // sharp than an object's edge should, yet it is no shadow's or
        // reflection's edge: those are steps in luminance.
        let t = t();
        let (x, rows) = (51.0, (4.0, 44.0));
        let face = |box_: [u8; 3], floor: [u8; 3], blur: f64| {
            crate::detect::testutil::jpeg_420(&RgbImage::from_fn(100, 48, |c, _| {
                let u = if blur == 0.0 {
                    f64::from(u8::from(c >= 51))
                } else {
                    ((c as f64 + 0.5 - x) / blur + 0.5).clamp(0.0, 1.0)
                };
                let mix = |k: usize| {
                    (f64::from(floor[k]) + (f64::from(box_[k]) - f64::from(floor[k])) * u).round()
                        as u8
                };
                image::Rgb([mix(0), mix(1), mix(2)])
            }))
        };
        let colour = face([150, 152, 160], [160, 150, 130], 0.0);
        let reading = object_edge_sharpness(&colour, x, 2.0, rows, t.side_edge_min).unwrap();
        assert!(reading < 0.75, "{reading}");
        assert!(colour_edge(&colour, x, 2.0, rows, t.side_edge_min));
        // A shadow's edge (the floor darkened by 40%, a 6 px penumbra) and a
        // sharp grey box (a luminance step): neither is a colour edge.
        let shadow = face([96, 90, 78], [160, 150, 130], 6.0);
        assert!(!colour_edge(&shadow, x, 2.0, rows, t.side_edge_min));
        let grey = face([90, 90, 90], [160, 150, 130], 0.0);
        assert!(!colour_edge(&grey, x, 2.0, rows, t.side_edge_min));
        // Too faint in every channel to read: not an edge at all.
        let faint = face([160, 152, 136], [160, 150, 130], 0.0);
        assert!(!colour_edge(&faint, x, 2.0, rows, t.side_edge_min));
    }

    #[test]
    fn a_stroke_is_a_thin_line_and_an_edge_or_a_faint_one_is_not() {
        // A 3 px dark stroke on a light floor; the edge of a darker surface;
        // an edge of 10 levels (under `side_edge_min` everywhere).
        let t = t();
        let paint = |f: &dyn Fn(u32) -> u8| {
            RgbImage::from_fn(100, 48, |x, _| {
                let v = f(x);
                image::Rgb([v, v, v])
            })
        };
        let stroke = paint(&|x| if (50..53).contains(&x) { 40 } else { 160 });
        let edge = paint(&|x| if x >= 51 { 60 } else { 160 });
        let faint = paint(&|x| if x >= 51 { 150 } else { 160 });
        let thin = |img: &RgbImage| thin_line(img, 51.0, 2.0, (4.0, 44.0), t.side_edge_min);
        assert!(thin(&stroke));
        assert!(!thin(&edge));
        assert!(!thin(&faint));
        // An edge of 20 levels whose far side is shaded back towards the
        // near one (a face over its reflection): 20 at 3-6 px, 12 farther.
        let shaded = paint(&|x| match x {
            0..=50 => 160,
            51..=57 => 140,
            _ => 148,
        });
        assert!(!thin(&shaded));
    }
}
