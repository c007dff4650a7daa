//! The run on the world's plan (index.html's plan view), drawn with the
//! plan builder of `world plan` ([`crate::world::plan`]): the world to
//! scale, the robot's path coloured by time, each track's footprint with its
//! 95% ellipse (to scale: a centimetre is a centimetre) linking to the
//! frames that saw it, and the ground truth's boxes outlined.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use nalgebra::{Matrix2, SymmetricEigen};

use super::score::CHI2_95_2DOF;
use super::track::{MapTrack, TrackStatus};
use crate::frames::Pose2;
use crate::record::ground_truth::TruthBox;
use crate::world::World;
use crate::world::plan::{Frame, Plan, PlanOptions, Style, xml};

/// How deep a track's footprint is drawn when no depth is known, metres:
/// a slab marking the front face (as the annotated log's cubes are).
pub(crate) const FACE_SLAB_M: f64 = 0.05;

/// A truth box to outline: its id, its footprint's corners (map frame,
/// metres) and whether it moves.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TruthOutline {
    pub(crate) id: String,
    pub(crate) corners: Vec<[f64; 2]>,
    pub(crate) moving: bool,
}

/// What the plan shows besides the world.
pub(crate) struct RunPlan<'a> {
    pub(crate) tracks: &'a [MapTrack],
    /// The robot's path: seconds since the first frame, and the map-frame
    /// position of each frame, in time order.
    pub(crate) path: &'a [(f64, [f64; 2])],
    pub(crate) truth: &'a [TruthOutline],
    /// Where a track leads to.
    pub(crate) track_href: &'a dyn Fn(u32) -> String,
}

/// Colour and dashing of a track by its status.
pub(crate) fn status_style(s: TrackStatus) -> Style {
    match s {
        TrackStatus::Confirmed => Style::line("#d62728", 0.3).filled("#d62728", 0.6),
        TrackStatus::Tentative => Style::line("#8c8c8c", 0.25).dashed(),
        TrackStatus::Gone => Style::line("#7b3294", 0.3).dashed(),
        TrackStatus::Moving => Style::line("#ff7f0e", 0.3).filled("#ff7f0e", 0.4),
    }
}

pub(crate) fn status_name(s: TrackStatus) -> &'static str {
    match s {
        TrackStatus::Confirmed => "confirmed",
        TrackStatus::Tentative => "tentative",
        TrackStatus::Gone => "gone",
        TrackStatus::Moving => "moving",
    }
}

/// The colour of time `u` in 0..1 along the path: dark blue at the start,
/// through green, to yellow at the end.
pub(crate) fn time_colour(u: f64) -> String {
    const STOPS: [[f64; 3]; 3] = [
        [33.0, 49.0, 140.0],
        [33.0, 160.0, 120.0],
        [240.0, 210.0, 30.0],
    ];
    let u = u.clamp(0.0, 1.0) * 2.0;
    let k = (u.floor() as usize).min(1);
    let f = u - k as f64;
    let c: Vec<u8> = (0..3)
        .map(|i| (STOPS[k][i] + (STOPS[k + 1][i] - STOPS[k][i]) * f).round() as u8)
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The 95% ellipse of a covariance: semi-axes (metres) and the first
/// axis's angle (radians, counter-clockwise from +x).
pub(crate) fn ellipse_95(cov: [[f64; 2]; 2]) -> ([f64; 2], f64) {
    let m = Matrix2::new(cov[0][0], cov[0][1], cov[1][0], cov[1][1]);
    let e = SymmetricEigen::new(m);
    let (i, j) = if e.eigenvalues[0] >= e.eigenvalues[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    let r = |l: f64| (CHI2_95_2DOF * l.max(0.0)).sqrt();
    let v = e.eigenvectors.column(i);
    ([r(e.eigenvalues[i]), r(e.eigenvalues[j])], v[1].atan2(v[0]))
}

/// Segments of the path drawn at most (a page size choice).
const PATH_SEGMENTS_MAX: usize = 400;

/// The plan as SVG text.
pub(crate) fn run_plan_svg(world: &World, p: &RunPlan) -> String {
    let mut plan = Plan::new(world, PlanOptions::default());
    // The path, coloured by time.
    let n = p.path.len();
    if n >= 2 {
        let (t0, t1) = (p.path[0].0, p.path[n - 1].0);
        let step = n.div_ceil(PATH_SEGMENTS_MAX).max(1);
        let mut k = 0;
        while k + 1 < n {
            let j = (k + step).min(n - 1);
            let u = if t1 > t0 {
                (0.5 * (p.path[k].0 + p.path[j].0) - t0) / (t1 - t0)
            } else {
                0.0
            };
            let pts: Vec<[f64; 2]> = p.path[k..=j].iter().map(|q| q.1).collect();
            plan.path(Frame::Robot, &pts, Style::line(&time_colour(u), 0.5), None)
                .class("robot-path");
            k = j;
        }
        plan.legend(
            &format!("robot path, 0 s (blue) to {:.0} s (yellow)", t1 - t0),
            Style::line(&time_colour(0.5), 0.5),
        );
    }
    for t in p.truth {
        let style = if t.moving {
            Style::line("#2ca02c", 0.15).dashed()
        } else {
            Style::line("#2ca02c", 0.3).dashed()
        };
        plan.polygon(Frame::Robot, &t.corners, style, None)
            .class(if t.moving {
                "truth-box moving"
            } else {
                "truth-box"
            });
    }
    if !p.truth.is_empty() {
        plan.legend("ground truth box", Style::line("#2ca02c", 0.3).dashed());
    }
    for tr in p.tracks {
        let style = status_style(tr.status);
        let facing = tr.facing_deg.to_radians();
        let depth = tr.depth_m.unwrap_or(FACE_SLAB_M);
        // The footprint stands behind its front face, away from the viewer.
        let centre = [
            tr.position_m.x - 0.5 * depth * facing.cos(),
            tr.position_m.y - 0.5 * depth * facing.sin(),
        ];
        let href = (p.track_href)(tr.id);
        let sigma_cm = 100.0 * (tr.cov_m2[0][0] + tr.cov_m2[1][1]).max(0.0).sqrt();
        let title = format!(
            "track {}: {}, {} sighting(s), {:.2} m wide, position +/- {:.1} cm",
            tr.id,
            status_name(tr.status),
            tr.sightings,
            tr.width_m,
            sigma_cm
        );
        plan.rect(
            Frame::Robot,
            centre,
            [depth, tr.width_m.max(0.01)],
            facing,
            style.clone(),
            None,
        )
        .class(&format!("track {}", status_name(tr.status)))
        .link(&href, &title);
        let (radii, angle) = ellipse_95(tr.cov_m2);
        plan.ellipse(
            Frame::Robot,
            [tr.position_m.x, tr.position_m.y],
            radii,
            angle,
            Style::line(&style.stroke, 0.15),
            None,
        )
        .class("track-ellipse")
        .link(&href, &title);
        if let Some(v) = tr.velocity_m_s {
            plan.path(
                Frame::Robot,
                &[
                    [tr.position_m.x, tr.position_m.y],
                    [tr.position_m.x + v.x, tr.position_m.y + v.y],
                ],
                Style::line(&style.stroke, 0.3),
                None,
            )
            .class("track-velocity");
        }
    }
    for s in [
        TrackStatus::Confirmed,
        TrackStatus::Tentative,
        TrackStatus::Gone,
        TrackStatus::Moving,
    ] {
        if p.tracks.iter().any(|t| t.status == s) {
            plan.legend(
                &format!("{} track (95% ellipse to scale)", status_name(s)),
                status_style(s),
            );
        }
    }
    plan.to_svg()
}

/// Frames listed by a track in the table, at most (a page size choice).
const TRACK_FRAMES_LISTED: usize = 24;

/// Path points kept at most (the path is thinned evenly past this).
pub(crate) const PATH_POINTS_MAX: usize = 4 * PATH_SEGMENTS_MAX;

/// Outlines of moving truth boxes kept at most (thinned evenly past this).
pub(crate) const MOVING_OUTLINES_MAX: usize = 200;

/// What the plan view gathers of a report's frames, read one at a time:
/// the path and the truth boxes, thinned so its size is bounded whatever
/// the run's length.
pub(crate) struct PlanFrames {
    t0: Option<u64>,
    /// (frame stamp, map-frame position) of the pose each frame used.
    path: Vec<(u64, (u64, [f64; 2]))>,
    path_stride: u64,
    path_seen: u64,
    static_truth: BTreeMap<String, TruthOutline>,
    moving_truth: Vec<(u64, TruthOutline)>,
    moving_stride: u64,
    moving_seen: u64,
}

impl Default for PlanFrames {
    fn default() -> Self {
        PlanFrames {
            t0: None,
            path: Vec::new(),
            path_stride: 1,
            path_seen: 0,
            static_truth: BTreeMap::new(),
            moving_truth: Vec::new(),
            moving_stride: 1,
            moving_seen: 0,
        }
    }
}

/// Keep every `stride`-th item offered; past `most`, every second kept one
/// goes and the stride doubles.
fn thin<T>(kept: &mut Vec<(u64, T)>, stride: &mut u64, seen: &mut u64, item: T, most: usize) {
    let n = *seen;
    *seen += 1;
    if !n.is_multiple_of(*stride) {
        return;
    }
    kept.push((n, item));
    if kept.len() > most {
        *stride *= 2;
        let s = *stride;
        kept.retain(|(n, _)| n.is_multiple_of(s));
    }
}

impl PlanFrames {
    /// The path points and truth outlines held (what grows with the run).
    #[cfg(test)]
    pub(crate) fn held(&self) -> (usize, usize) {
        (
            self.path.len(),
            self.static_truth.len() + self.moving_truth.len(),
        )
    }

    /// One frame of a run: its log time, the robot pose it used (the
    /// refined one where refinement was accepted; `None` for a frame not
    /// processed) and its ground-truth boxes.
    pub(crate) fn add(&mut self, stamp_ns: u64, pose_used: Option<Pose2>, truth: &[TruthBox]) {
        self.t0 = Some(self.t0.map_or(stamp_ns, |t| t.min(stamp_ns)));
        if let Some(p) = pose_used {
            thin(
                &mut self.path,
                &mut self.path_stride,
                &mut self.path_seen,
                (stamp_ns, [p.x, p.y]),
                PATH_POINTS_MAX,
            );
        }
        for b in truth {
            let (Some(id), Some(fp)) = (&b.id, &b.footprint_m) else {
                continue;
            };
            let outline = TruthOutline {
                id: id.clone(),
                corners: fp.iter().map(|p| [p.x, p.y]).collect(),
                moving: b.moving,
            };
            // A moving box is drawn where frames saw it; a static one once.
            if b.moving {
                thin(
                    &mut self.moving_truth,
                    &mut self.moving_stride,
                    &mut self.moving_seen,
                    outline,
                    MOVING_OUTLINES_MAX,
                );
            } else {
                self.static_truth.entry(id.clone()).or_insert(outline);
            }
        }
    }
}

/// The plan view's part of index.html, from the report's frames (gathered
/// in `frames`) and map, on the world
/// the run used: a heading, the plan (inline SVG) and the table of tracks,
/// each row `id="track-N"` (what the plan's tracks link to) listing the
/// frames that saw it, each linked where `frame_link` gives a target.
pub(crate) fn html_section(
    frames: &PlanFrames,
    map: &[MapTrack],
    world: &World,
    frame_link: &dyn Fn(u64) -> Option<String>,
) -> String {
    let t0 = frames.t0.unwrap_or(0);
    let secs = |ns: u64| ns.saturating_sub(t0) as f64 / 1e9;
    let path: Vec<(f64, [f64; 2])> = frames
        .path
        .iter()
        .map(|&(_, (stamp, p))| (secs(stamp), p))
        .collect();
    let truth: Vec<TruthOutline> = frames
        .static_truth
        .values()
        .cloned()
        .chain(frames.moving_truth.iter().map(|(_, t)| t.clone()))
        .collect();
    let href = |id: u32| format!("#track-{id}");
    let svg = run_plan_svg(
        world,
        &RunPlan {
            tracks: map,
            path: &path,
            truth: &truth,
            track_href: &href,
        },
    );
    let mut h = String::new();
    let counts = [
        TrackStatus::Confirmed,
        TrackStatus::Tentative,
        TrackStatus::Gone,
        TrackStatus::Moving,
    ]
    .map(|s| map.iter().filter(|t| t.status == s).count());
    let _ = writeln!(
        h,
        "<h2>Map</h2>\n<p id=\"map-summary\" data-tracks=\"{}\">{} track(s): {} confirmed, {} tentative, {} gone, {} moving. The plan is to scale (the 95% ellipses too: zoom in); each track links to its row below, which lists the frames that saw it.</p>",
        map.len(),
        map.len(),
        counts[0],
        counts[1],
        counts[2],
        counts[3]
    );
    let _ = writeln!(
        h,
        "<figure id=\"plan\" style=\"overflow:auto;max-height:80vh;border:1px solid #ccc\">{svg}</figure>"
    );
    h.push_str("<table id=\"tracks\"><tr><th>track</th><th>status</th><th>position (m, map)</th><th>&sigma; (cm)</th><th>width &times; height (m)</th><th>sightings</th><th>seen (s)</th><th>frames</th></tr>\n");
    for t in map {
        let sx = t.cov_m2[0][0].max(0.0).sqrt() * 100.0;
        let sy = t.cov_m2[1][1].max(0.0).sqrt() * 100.0;
        let mut frames: Vec<String> = t
            .frames
            .iter()
            .take(TRACK_FRAMES_LISTED)
            .map(|&i| match frame_link(i) {
                Some(to) => format!("<a href=\"{}\">{i}</a>", xml(&to)),
                None => i.to_string(),
            })
            .collect();
        if t.frames.len() > TRACK_FRAMES_LISTED {
            frames.push(format!("and {} more", t.frames.len() - TRACK_FRAMES_LISTED));
        }
        let _ = writeln!(
            h,
            "<tr id=\"track-{id}\" data-status=\"{st}\"><td class=\"n\">{id}</td><td>{st}</td><td class=\"n\">{:.3}, {:.3}</td><td class=\"n\">{sx:.1}, {sy:.1}</td><td class=\"n\">{:.2} &times; {:.2}</td><td class=\"n\">{}{}</td><td class=\"n\">{:.1} to {:.1}</td><td>{}</td></tr>",
            t.position_m.x,
            t.position_m.y,
            t.width_m,
            t.height_m,
            t.sightings,
            if t.near_sightings > 0 {
                format!(" (+{} near)", t.near_sightings)
            } else {
                String::new()
            },
            secs(t.first_stamp_ns),
            secs(t.last_stamp_ns),
            frames.join(", "),
            id = t.id,
            st = status_name(t.status),
        );
    }
    h.push_str("</table>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ellipse_of_a_diagonal_covariance_lies_on_its_axes() {
        let ([a, b], angle) = ellipse_95([[0.04, 0.0], [0.0, 0.01]]);
        assert!((a - (CHI2_95_2DOF * 0.04).sqrt()).abs() < 1e-12);
        assert!((b - (CHI2_95_2DOF * 0.01).sqrt()).abs() < 1e-12);
        assert!(angle.sin().abs() < 1e-12);
        // Correlated: the long axis on the diagonal.
        let (_, angle) = ellipse_95([[0.02, 0.015], [0.015, 0.02]]);
        assert!(
            (angle.rem_euclid(std::f64::consts::PI) - std::f64::consts::FRAC_PI_4).abs() < 1e-9
        );
        assert_eq!(time_colour(0.0), "#21318c");
        assert_eq!(time_colour(1.0), "#f0d21e");
    }
    /// One frame as the plan takes it: its log time, the pose it used at
    /// `at`, a static crate and (with `walker`) a person walking past.
    fn frame(i: u64, at: [f64; 2], walker: bool) -> (u64, Option<Pose2>, Vec<TruthBox>) {
        let square = |x: f64, y: f64| {
            serde_json::json!([{"x": x, "y": y}, {"x": x + 0.3, "y": y},
                {"x": x + 0.3, "y": y + 0.3}, {"x": x, "y": y + 0.3}])
        };
        let mut boxes = vec![serde_json::json!({"range_m": 3.0, "lateral_left_m": 0.2,
            "lateral_right_m": -0.2, "width_m": 0.3, "height_m": 0.3, "id": "crate",
            "footprint_m": square(5.0, 1.0)})];
        if walker {
            boxes.push(serde_json::json!({"range_m": 2.0, "lateral_left_m": 0.2,
                "lateral_right_m": -0.2, "width_m": 0.3, "height_m": 1.7, "id": "walker",
                "moving": true, "footprint_m": square(i as f64 * 0.01, -1.0)}));
        }
        let pose = Pose2::new(at[0], at[1], 0.0);
        (
            1_000_000_000 + i * 100_000_000,
            Some(pose),
            serde_json::from_value(serde_json::Value::Array(boxes)).unwrap(),
        )
    }

    #[test]
    fn the_path_goes_through_the_processed_frames_and_each_static_box_is_kept_once() {
        let mut p = PlanFrames::default();
        for (i, at) in [[1.1, 0.1], [2.0, 0.0], [3.0, 0.0]].into_iter().enumerate() {
            let (stamp, pose, boxes) = frame(i as u64, at, false);
            p.add(stamp, pose, &boxes);
        }
        // A frame not processed has no pose: no point on the path.
        p.add(1_300_000_000, None, &[]);
        let path: Vec<[f64; 2]> = p.path.iter().map(|&(_, (_, q))| q).collect();
        assert_eq!(path, [[1.1, 0.1], [2.0, 0.0], [3.0, 0.0]]);
        assert_eq!(p.held(), (3, 1));
        assert_eq!(p.t0, Some(1_000_000_000));
    }

    #[test]
    fn what_the_plan_holds_is_bounded_and_spread_over_the_run() {
        let mut held = Vec::new();
        for n in [5_000u64, 50_000] {
            let mut p = PlanFrames::default();
            for i in 0..n {
                let (stamp, pose, boxes) = frame(i, [i as f64 * 0.01, 0.0], true);
                p.add(stamp, pose, &boxes);
            }
            let (path, outlines) = p.held();
            assert!(path <= PATH_POINTS_MAX, "{path}");
            // One static box, the walker's outlines thinned.
            assert!(outlines <= 1 + MOVING_OUTLINES_MAX, "{outlines}");
            // Spread over the whole run: the last point kept is within one
            // stride of its end.
            let last = p.path.last().unwrap().1.1[0];
            assert!(
                last >= (n - 1 - p.path_stride) as f64 * 0.01 - 1e-9,
                "{last}"
            );
            held.push((path, outlines));
        }
        // Ten times the frames, no more held: the thinning keeps between half
        // the bound and the bound.
        assert!(held.iter().all(|h| h.0 > PATH_POINTS_MAX / 2), "{held:?}");
    }
}
