//! The tracker on simulated sightings: boxes on an open floor seen from a
//! driven path through the camera model, each base row and side column off
//! by Gaussian pixel noise and each logged pose off by Gaussian pose noise
//! of the sizes the thresholds assume. What comes out is checked against
//! what statistics says it must be: one track per box, errors shrinking
//! with fusion, 95% ellipses that hold the truth about 95% of the time.

use nalgebra::Matrix3;

use super::sighting::pose_covariance_of;
use super::*;
use crate::camera::Camera;
use crate::detect::{Obstacle, PixelBox};
use crate::frames::Pose2;
use crate::record::Xy;
use crate::thresholds::MapThresholds;
use crate::view::floor::FloorRegion;
use crate::view::render::SplitMix64;

fn camera() -> Camera {
    crate::camera::tests::yamabico()
}

/// The shipped map thresholds, without the systematic term: the
/// simulation has no error common to a box's sightings, so the ellipses
/// are checked against the noise it does have.
fn thresholds() -> MapThresholds {
    MapThresholds {
        systematic_sigma_m: 0.0,
        ..crate::thresholds::Thresholds::yamabico().map
    }
}

fn settings() -> MapSettings {
    MapSettings {
        thresholds: thresholds(),
        vision_to_robot: crate::frames::FrameTransform::IDENTITY,
        units: crate::units::Units::M,
    }
}

/// A box's face on the floor: its centre, width, and the outward normal's
/// direction (radians, map frame).
#[derive(Debug, Clone, Copy)]
struct BoxFace {
    centre: [f64; 2],
    width: f64,
    facing: f64,
}

impl BoxFace {
    /// Its feet, left then right as seen from the side it faces.
    fn feet(&self) -> [[f64; 2]; 2] {
        // Left to right as seen: the normal turned a quarter turn left.
        let f = [-self.facing.sin(), self.facing.cos()];
        let h = self.width / 2.0;
        [
            [self.centre[0] - f[0] * h, self.centre[1] - f[1] * h],
            [self.centre[0] + f[0] * h, self.centre[1] + f[1] * h],
        ]
    }
}

/// The obstacle the camera at the true pose `at` measures for `face`, its
/// rows and columns off by `rng`'s noise of `sigma_px`; `None` when the face
/// is not wholly in view within trusted range.
fn observe(
    cam: &Camera,
    at: Pose2,
    face: &BoxFace,
    rng: &mut SplitMix64,
    sigma_px: f64,
) -> Option<Obstacle> {
    let (s, c) = at.theta.sin_cos();
    let local = |p: [f64; 2]| {
        let (dx, dy) = (p[0] - at.x, p[1] - at.y);
        (c * dx + s * dy, -s * dx + c * dy)
    };
    let [l, r] = face.feet().map(local);
    let (rl, rr) = (l.0 - cam.forward_m, r.0 - cam.forward_m);
    if rl.min(rr) < 1.5 || rl.max(rr) > 10.0 {
        return None;
    }
    let col = |p: (f64, f64), range: f64| {
        cam.cx - (p.1 - cam.lateral_m) * cam.fx / super::sighting::tests::depth(cam, range)
    };
    let (cl, cr) = (col(l, rl), col(r, rr));
    if cl < 20.0 || cr > cam.width as f64 - 20.0 || cl >= cr {
        return None;
    }
    let (yl, yr) = (cam.row_from_range(rl)?, cam.row_from_range(rr)?);
    let mut noise = || rng.gaussian_pair().0 * sigma_px;
    let (cl, cr) = (cl + noise(), cr + noise());
    let turned = (rl - rr).abs() > 0.02;
    let (yl, yr) = if turned {
        (yl + noise(), yr + noise())
    } else {
        // Seen square: one base row for the face, at its centre's range
        // (the sighting model's; a face turned so little that its feet's
        // rows agree within 2 cm is measured as one row there).
        let y = 0.5 * (yl + yr) + noise();
        (y, y)
    };
    let bottom = yl.max(yr);
    let range = cam.range_from_row(bottom)?;
    let (ll, lr) = if turned {
        (
            cam.lateral_at_range(cl, cam.range_from_row(yl)?),
            cam.lateral_at_range(cr, cam.range_from_row(yr)?),
        )
    } else {
        (
            cam.lateral_at_range(cl, range),
            cam.lateral_at_range(cr, range),
        )
    };
    let b = PixelBox {
        left: cl,
        right: cr,
        top: bottom - 40.0,
        bottom,
        left_line: None,
        right_line: None,
        partial: false,
        near: false,
        behind: false,
        bottom_line: None,
        top_line: None,
        base: crate::detect::BaseEvidence::SpanningLine,
        base_at_sides: turned.then_some([yl, yr]),
        side_face: None,
        doubtful_foot: false,
    };
    Some(Obstacle {
        range_m: range,
        width_m: face.width,
        height_m: 0.3,
        lateral_left_m: ll,
        lateral_right_m: lr,
        left: cl,
        right: cr,
        top: b.top,
        bottom,
        beyond_trusted_range: false,
        near: false,
        yaw_deg: None,
        side_width_m: None,
        pixel_box: b,
    })
}

/// The open floor seen from everywhere: a frame's visible floor reaches
/// the horizon in every column.
fn open_floor(cam: &Camera) -> FloorRegion {
    FloorRegion {
        width: cam.width,
        height: cam.height,
        top: vec![cam.horizon_row(); cam.width as usize],
    }
}

/// A simulated run: frames at `poses` (true, map frame), each seeing the
/// faces `faces(k)` returns for frame k (with a truth id), the logged pose
/// off by the thresholds' pose sigmas. Returns the tracker and, per box id,
/// the track ids its sightings went to.
fn drive(
    seed: u64,
    poses: &[Pose2],
    faces: &dyn Fn(usize) -> Vec<(String, BoxFace, bool)>,
) -> (Tracker, std::collections::BTreeMap<String, Vec<u32>>) {
    let t = thresholds();
    drive_noised(seed, poses, faces, &|_| (t.pose_sigma_m, t.pose_sigma_deg))
}

/// [`drive`], frame k's logged pose off by `noise(k)` (sigma metres,
/// sigma degrees), and its sightings' pose covariance that noise's.
fn drive_noised(
    seed: u64,
    poses: &[Pose2],
    faces: &dyn Fn(usize) -> Vec<(String, BoxFace, bool)>,
    noise: &dyn Fn(usize) -> (f64, f64),
) -> (Tracker, std::collections::BTreeMap<String, Vec<u32>>) {
    drive_scaled(seed, poses, faces, noise, 1.0)
}

/// [`drive_noised`], each sighting's covariance scaled by `cov_scale` (1:
/// the noise the simulation draws; else a sighting model that is wrong).
fn drive_scaled(
    seed: u64,
    poses: &[Pose2],
    faces: &dyn Fn(usize) -> Vec<(String, BoxFace, bool)>,
    noise: &dyn Fn(usize) -> (f64, f64),
    cov_scale: f64,
) -> (Tracker, std::collections::BTreeMap<String, Vec<u32>>) {
    let cam = camera();
    let mut rng = SplitMix64(seed);
    let mut tracker = Tracker::new(settings());
    let region = open_floor(&cam);
    let mut seen: std::collections::BTreeMap<String, Vec<u32>> = Default::default();
    for (k, &truth) in poses.iter().enumerate() {
        let (sigma_m, sigma_deg) = noise(k);
        let t = MapThresholds {
            pose_sigma_m: sigma_m,
            pose_sigma_deg: sigma_deg,
            ..thresholds()
        };
        let (dx, dy) = rng.gaussian_pair();
        let (dth, _) = rng.gaussian_pair();
        let logged = Pose2::new(
            truth.x + t.pose_sigma_m * dx,
            truth.y + t.pose_sigma_m * dy,
            truth.theta + t.pose_sigma_deg.to_radians() * dth,
        );
        let cov = pose_covariance(None, &t);
        let mut sightings = Vec::new();
        let mut boxes = Vec::new();
        for (id, face, moving) in faces(k) {
            let Some(o) = observe(&cam, truth, &face, &mut rng, t.base_row_sigma_px) else {
                continue;
            };
            let Some(mut s) = sighting(&o, &cam, logged, &cov, &t) else {
                continue;
            };
            for v in s.cov_m2.iter_mut().flatten() {
                *v *= cov_scale;
            }
            boxes.push(TruthBox {
                range_m: o.range_m,
                lateral_left_m: o.lateral_left_m,
                lateral_right_m: o.lateral_right_m,
                width_m: face.width,
                height_m: 0.3,
                partial: false,
                id: Some(id),
                position_m: Some(Xy {
                    x: face.centre[0],
                    y: face.centre[1],
                }),
                moving,
                footprint_m: None,
            });
            sightings.push((s, face.width));
        }
        let view = View::of(&region, &cam, logged, 10.0, 20.0);
        let items: Vec<Item> = sightings
            .iter()
            .zip(&boxes)
            .map(|((s, w), b)| Item {
                sighting: Some(s),
                near: None,
                width_m: *w,
                height_m: 0.3,
                truth: Some(b),
            })
            .collect();
        let input = FrameInput {
            index: k as u64,
            stamp_ns: 1_000_000_000 + k as u64 * 200_000_000,
            items,
            view: view.as_ref(),
            has_truth: true,
            truth_boxes: &boxes,
        };
        let (ids, _) = tracker.frame(&input);
        for (b, id) in boxes.iter().zip(ids) {
            if let (Some(name), Some(id)) = (&b.id, id) {
                seen.entry(name.clone()).or_default().push(id);
            }
        }
    }
    (tracker, seen)
}

/// Down a hall along +x from 0 to `length` m at 8 cm a frame (0.4 m/s at
/// 5 Hz), weaving a little.
fn straight(length: f64) -> Vec<Pose2> {
    let n = (length / 0.08) as usize;
    (0..n)
        .map(|k| {
            let x = k as f64 * 0.08;
            Pose2::new(x, 0.05 * (x / 3.0).sin(), 0.01 * (x / 2.0).cos())
        })
        .collect()
}

/// Out along +x for `length` metres ([`straight`]), then back facing -x:
/// the poses and how many are on the way out.
fn out_and_back(length: f64) -> (Vec<Pose2>, usize) {
    let mut poses = straight(length);
    let back: Vec<Pose2> = poses
        .iter()
        .rev()
        .map(|p| Pose2::new(p.x + 7.0, -p.y, p.theta + std::f64::consts::PI))
        .collect();
    let out_len = poses.len();
    poses.extend(back);
    (poses, out_len)
}

fn hall_boxes() -> Vec<(String, BoxFace, bool)> {
    let face = |x: f64, y: f64, w: f64, turn_deg: f64| BoxFace {
        centre: [x, y],
        width: w,
        facing: std::f64::consts::PI + turn_deg.to_radians(),
    };
    vec![
        ("a".into(), face(6.0, 0.6, 0.35, 0.0), false),
        ("b".into(), face(7.5, -0.5, 0.45, 25.0), false),
        ("c".into(), face(9.0, 0.1, 0.30, -30.0), false),
        ("d".into(), face(10.5, -0.7, 0.40, 0.0), false),
        ("e".into(), face(12.0, 0.55, 0.30, 15.0), false),
        ("f".into(), face(13.0, -0.2, 0.35, 0.0), false),
    ]
}

#[test]
fn each_box_is_one_track_and_the_ellipses_hold_the_truth_about_95_percent_of_the_time() {
    let poses = straight(11.0);
    let boxes = hall_boxes();
    let mut held = 0usize;
    let mut tracks_scored = 0usize;
    let mut track_errors = Vec::new();
    let mut sighting_errors = Vec::new();
    for seed in 0..30u64 {
        let (tracker, seen) = drive(seed, &poses, &|_| boxes.clone());
        let score = tracker.score().unwrap();
        assert_eq!(score.boxes, 6, "seed {seed}");
        assert_eq!(score.found_once, 6, "seed {seed}: {score:?}");
        assert_eq!(score.false_tracks, 0, "seed {seed}");
        assert_eq!(score.confirmed, 6, "seed {seed}: {:?}", tracker.tracks());
        // Frames name a merged track by the one it joined (report.json is
        // rewritten so).
        let resolve = |i: u32| tracker.aliases().get(&i).copied().unwrap_or(i);
        for (id, ids) in &seen {
            let ids: Vec<u32> = ids.iter().map(|&i| resolve(i)).collect();
            let first = ids[0];
            let others = ids.iter().filter(|&&i| i != first).count();
            // A stray sighting (beyond the 99.9% gate) may start a
            // tentative track, rarely: at most two of a box's ~80.
            assert!(others <= 2, "seed {seed}, box {id}: {ids:?}");
        }
        for b in &score.per_box {
            for t in &b.tracks {
                if let (Some(e), Some(inside)) = (t.error_m, t.in_ellipse) {
                    track_errors.push(e);
                    held += usize::from(inside);
                    tracks_scored += 1;
                }
            }
        }
        let s = score.sighting_error_m.unwrap();
        sighting_errors.push(s.median);
    }
    let share = held as f64 / tracks_scored as f64;
    // 180 tracks: a binomial 95% has a standard deviation of 1.6 points.
    assert!((0.90..=0.99).contains(&share), "{share} of {tracks_scored}");
    track_errors.sort_by(f64::total_cmp);
    sighting_errors.sort_by(f64::total_cmp);
    let median = track_errors[track_errors.len() / 2];
    let p95 = track_errors[(0.95 * (track_errors.len() - 1) as f64) as usize];
    let sighting_median = sighting_errors[sighting_errors.len() / 2];
    assert!(median < 0.01, "track median {median}");
    assert!(p95 < 0.025, "track p95 {p95}");
    assert!(
        median < sighting_median / 2.0,
        "tracks {median} vs single sightings {sighting_median}"
    );
}

/// Six boxes down the hall at places, widths and turns drawn from `seed`:
/// 1.3 m apart along it (and up to 0.4 m more), anywhere across its middle
/// 1.6 m, 25 to 50 cm wide, turned up to 30 degrees either way.
fn random_boxes(seed: u64) -> Vec<(String, BoxFace, bool)> {
    let mut rng = SplitMix64(seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    (0..6)
        .map(|k| {
            let centre = [5.5 + 1.3 * k as f64 + 0.4 * u(), -0.8 + 1.6 * u()];
            let width = 0.25 + 0.25 * u();
            let turn = (60.0 * u() - 30.0).to_radians();
            let face = BoxFace {
                centre,
                width,
                facing: std::f64::consts::PI + turn,
            };
            (format!("box{k}"), face, false)
        })
        .collect()
}

/// The tracks of `seeds` runs down the hall past [`random_boxes`] whose
/// 95% ellipse holds their box's true position, and the tracks scored, the
/// tracker told each sighting's covariance times `cov_scale`.
fn ellipse_coverage(seeds: std::ops::Range<u64>, cov_scale: f64) -> (usize, usize) {
    let poses = straight(11.0);
    let t = thresholds();
    let noise = |_| (t.pose_sigma_m, t.pose_sigma_deg);
    let (mut held, mut scored) = (0, 0);
    for seed in seeds {
        let boxes = random_boxes(seed);
        let (tracker, _) = drive_scaled(seed, &poses, &|_| boxes.clone(), &noise, cov_scale);
        let score = tracker.score().expect("frames with truth");
        for t in score.per_box.iter().flat_map(|b| &b.tracks) {
            if let Some(inside) = t.in_ellipse {
                held += usize::from(inside);
                scored += 1;
            }
        }
    }
    (held, scored)
}

/// The 95% ellipses' calibration: over 100 runs (seeds 1000 to 1099) of six
/// boxes each, placed and turned at random, every sighting drawn with the
/// noise the sighting model states (rows, columns, the logged pose), the
/// share of tracks whose ellipse holds the truth is 95% within binomial
/// tolerance (3.5 standard deviations of a share of 95% over that many
/// tracks). The check can fail: told the sightings' covariance is twice
/// what it is, the ellipses hold the truth too often (chi-square 2 dof
/// within 11.98: 99.75%); told half, too rarely (within 3.0: 78%).
#[test]
fn the_95_percent_ellipses_hold_the_truth_in_95_percent_of_many_tracks() {
    let band = |scored: usize| {
        let sd = (0.95 * 0.05 / scored as f64).sqrt();
        (0.95 - 3.5 * sd, 0.95 + 3.5 * sd)
    };
    let seeds = 1000..1100;
    let (held, scored) = ellipse_coverage(seeds.clone(), 1.0);
    assert!(scored >= 590, "{scored} tracks scored");
    let (lo, hi) = band(scored);
    let share = held as f64 / scored as f64;
    eprintln!("95% ellipses: {held} of {scored} tracks ({share:.4}), band {lo:.4}..{hi:.4}");
    assert!((lo..=hi).contains(&share), "{held} of {scored}: {share}");
    for (scale, beyond) in [(2.0, true), (0.5, false)] {
        let (held, scored) = ellipse_coverage(seeds.clone(), scale);
        let share = held as f64 / scored as f64;
        let (lo, hi) = band(scored);
        eprintln!("  covariance x{scale}: {held} of {scored} ({share:.4})");
        assert!(
            if beyond { share > hi } else { share < lo },
            "covariance x{scale}: {held} of {scored} ({share}) should leave {lo}..{hi}"
        );
    }
}

#[test]
fn a_walker_is_a_moving_track_never_a_static_one() {
    let poses = straight(8.0);
    // Across the hall and away at 0.7 m/s, 6 m ahead at the start.
    let walker = |k: usize| {
        let t = k as f64 * 0.2;
        let v = [0.6, -0.35];
        vec![(
            "walker".to_string(),
            BoxFace {
                centre: [6.0 + v[0] * t, 0.8 + v[1] * t],
                width: 0.36,
                facing: std::f64::consts::PI,
            },
            true,
        )]
    };
    for seed in 0..10 {
        let (tracker, seen) = drive(seed, &poses, &walker);
        let tracks = tracker.tracks();
        let ids = &seen["walker"];
        assert!(ids.len() > 20, "{}", ids.len());
        for t in tracks.iter().filter(|t| ids.contains(&t.id)) {
            assert!(
                matches!(t.status, TrackStatus::Moving | TrackStatus::Tentative),
                "seed {seed}: {t:?}"
            );
        }
        let main = tracks.iter().max_by_key(|t| t.sightings).unwrap();
        assert_eq!(main.status, TrackStatus::Moving, "seed {seed}");
        let v = main.velocity_m_s.unwrap();
        assert!(
            (v.x - 0.6).abs() < 0.15 && (v.y + 0.35).abs() < 0.15,
            "{v:?}"
        );
        let score = tracker.score().unwrap();
        assert_eq!(score.moving_as_static, 0);
        assert_eq!(score.moving_boxes, 1);
    }
}

#[test]
fn a_box_moved_while_in_view_is_one_gone_track_and_one_new_one() {
    let poses = straight(6.0);
    let moved_at = poses.len() / 3;
    let faces = move |k: usize| {
        let (name, y) = if k < moved_at {
            ("box", 0.3)
        } else {
            ("box@1", -0.6)
        };
        vec![(
            name.to_string(),
            BoxFace {
                centre: [9.0, y],
                width: 0.35,
                facing: std::f64::consts::PI,
            },
            false,
        )]
    };
    let (tracker, seen) = drive(3, &poses, &faces);
    let tracks = tracker.tracks();
    let old = seen["box"][0];
    let new = seen["box@1"][0];
    assert_ne!(old, new);
    let status = |id: u32| tracks.iter().find(|t| t.id == id).unwrap().status;
    assert_eq!(status(old), TrackStatus::Gone, "{tracks:?}");
    assert_eq!(status(new), TrackStatus::Confirmed);
    let score = tracker.score().unwrap();
    assert_eq!(
        (score.found_once, score.duplicated, score.missed),
        (2, 0, 0)
    );
}

#[test]
fn the_back_face_seen_on_the_way_back_gives_the_depth_not_another_track() {
    // Out along +x to 6 m, then back facing -x; a box 0.4 m deep at 9.5 m.
    let (poses, out_len) = out_and_back(6.0);
    let depth = 0.4;
    let faces = move |k: usize| {
        let front = BoxFace {
            centre: [9.5, 0.2],
            width: 0.35,
            facing: std::f64::consts::PI,
        };
        let rear = BoxFace {
            centre: [9.5 + depth, 0.2],
            width: 0.35,
            facing: 0.0,
        };
        vec![(
            "box".to_string(),
            if k < out_len { front } else { rear },
            false,
        )]
    };
    let (tracker, seen) = drive(5, &poses, &faces);
    let ids = &seen["box"];
    assert!(ids.iter().all(|&i| i == ids[0]), "{ids:?}");
    let t = &tracker.tracks()[0];
    assert_eq!(t.status, TrackStatus::Confirmed);
    let d = t.depth_m.unwrap();
    assert!((d - depth).abs() < 0.03, "depth {d}");
    // The front face's centre is where it was.
    assert!((t.position_m.x - 9.5).abs() < 0.02, "{t:?}");
}

#[test]
fn a_back_face_that_started_its_own_track_joins_the_box_it_is_the_back_of() {
    // As above, but the rear face's first three sightings put it 15 cm
    // nearer than it is (a base row on the wrong edge): the track takes a
    // depth that the true rear face's sightings do not fit, so they start a
    // track of their own, which joins the front's once both are sure (the
    // same width, opposite facing, in line across, a box's depth behind,
    // never seen in one frame).
    let (poses, out_len) = out_and_back(6.0);
    let depth = 0.4;
    let faces = move |k: usize| {
        let face = if k < out_len {
            BoxFace {
                centre: [9.5, 0.2],
                width: 0.35,
                facing: std::f64::consts::PI,
            }
        } else {
            // The first rear sightings are those the robot sees first.
            let wrong = (out_len..out_len + 3).contains(&k);
            BoxFace {
                centre: [9.5 + if wrong { depth - 0.15 } else { depth }, 0.2],
                width: 0.35,
                facing: 0.0,
            }
        };
        vec![("box".to_string(), face, false)]
    };
    let (tracker, seen) = drive(5, &poses, &faces);
    let resolve = |i: u32| tracker.aliases().get(&i).copied().unwrap_or(i);
    let ids: Vec<u32> = seen["box"].iter().map(|&i| resolve(i)).collect();
    let tracks = tracker.tracks();
    let counted: Vec<&MapTrack> = tracks
        .iter()
        .filter(|t| t.status != TrackStatus::Tentative)
        .collect();
    assert_eq!(counted.len(), 1, "{:?}", tracker.tracks());
    let t = counted[0];
    // Every sighting but the last few (a young rear track not yet sure) is
    // the one track's.
    let others = ids.iter().filter(|&&i| i != t.id).count();
    assert!(others < 3, "{ids:?}");
    assert_eq!(t.status, TrackStatus::Confirmed);
    let d = t.depth_m.unwrap();
    assert!((d - depth).abs() < 0.03, "depth {d}");
    assert!((t.position_m.x - 9.5).abs() < 0.02, "{t:?}");
    let score = tracker.score().unwrap();
    assert_eq!((score.found_once, score.false_tracks), (1, 0), "{score:?}");
}

#[test]
fn pose_covariance_after_refinement_is_what_the_lines_constrain() {
    // Information of 1/(1 cm)^2 in lateral and 1/(0.05 deg)^2 in heading,
    // forward held: those two come from the lines, forward keeps the prior.
    let t = thresholds();
    let mut info = Matrix3::zeros();
    info[(1, 1)] = 1.0 / 0.01f64.powi(2);
    info[(2, 2)] = 1.0 / 0.05f64.to_radians().powi(2);
    let small = [0.0, 0.005, 0.1f64.to_radians()];
    let c = pose_covariance_of(&info, [true, false, false], small, &t);
    assert!((c[(1, 1)].sqrt() - 0.01).abs() < 1e-12);
    assert!((c[(2, 2)].sqrt() - 0.05f64.to_radians()).abs() < 1e-12);
    assert!((c[(0, 0)].sqrt() - t.pose_sigma_m).abs() < 1e-12);
    // A heading corrected by 1 deg (five of its 0.2 deg sigmas): the held
    // forward component is believed to 5 cm, not 1 cm.
    let big = [0.0, 0.005, 1f64.to_radians()];
    let c = pose_covariance_of(&info, [true, false, false], big, &t);
    assert!((c[(0, 0)].sqrt() - 5.0 * t.pose_sigma_m).abs() < 1e-9);
    assert_eq!(pose_covariance(None, &t)[(0, 0)], t.pose_sigma_m.powi(2));
}

/// The bundled long scenario (`runs/hallway-long-scenario.ron`: 373 frames,
/// six boxes three of them turned, the pose-error burst, `crate_d` moved
/// while the robot is at the far end, the walker) on its own path, its
/// boxes where its motions put them at each frame, seen through the camera
/// model with simulated detections (the sightings' noise the thresholds
/// assume; no occlusion, no rendering: the rendered run is BENCHMARKS.md's).
/// The logged pose errs as the scenario says (the burst's 4 cm and 1 deg),
/// and the sightings' pose covariance is that error's, as refinement's
/// would be. The track-level targets, over 12 seeds.
#[test]
fn the_long_scenario_s_boxes_are_one_track_each_the_moved_one_gone_and_new_the_walker_moving() {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let (sc, _) =
        crate::synth::scenario::Scenario::load(&repo.join("runs/hallway-long-scenario.ron"))
            .expect("the bundled long scenario loads");
    assert!(sc.frames.len() >= 300, "{} frames", sc.frames.len());
    let frame = sc.world.frame;
    let to_map = |x: f64, y: f64| {
        let p = frame.vision_local_to_robot(Pose2::new(x, y, 0.0));
        [p.x, p.y]
    };
    let poses: Vec<Pose2> = sc
        .frames
        .iter()
        .map(|f| frame.vision_local_to_robot(f.body))
        .collect();
    // Each box's face that looks at the robot most squarely, as the truth
    // gives it (`synth::truth`), in the map frame.
    let faces_at = |k: usize| -> Vec<(String, BoxFace, bool)> {
        let heading = [poses[k].theta.cos(), poses[k].theta.sin()];
        let Some((file, placed)) = sc.boxes_at(sc.frames[k].t_s) else {
            return Vec::new();
        };
        let m = file.units.metres();
        file.boxes
            .iter()
            .zip(placed)
            .map(|(b, id)| {
                let (sy, cy) = b.yaw_deg.to_radians().sin_cos();
                let (hl, hw) = (b.size.0 * m / 2.0, b.size.1 * m / 2.0);
                let (cx, cy0) = (b.centre.0 * m, b.centre.1 * m);
                let corner = |u: f64, v: f64| {
                    to_map(
                        cx + u * hl * cy - v * hw * sy,
                        cy0 + u * hl * sy + v * hw * cy,
                    )
                };
                let corners = [
                    corner(1.0, 1.0),
                    corner(1.0, -1.0),
                    corner(-1.0, -1.0),
                    corner(-1.0, 1.0),
                ];
                let centre = to_map(cx, cy0);
                let face = (0..4)
                    .map(|i| {
                        let (a, z) = (corners[i], corners[(i + 1) % 4]);
                        let mid = [(a[0] + z[0]) / 2.0, (a[1] + z[1]) / 2.0];
                        let out = [mid[0] - centre[0], mid[1] - centre[1]];
                        let norm = out[0].hypot(out[1]);
                        let squarely = (out[0] * heading[0] + out[1] * heading[1]) / norm;
                        let width = (z[0] - a[0]).hypot(z[1] - a[1]);
                        let face = BoxFace {
                            centre: mid,
                            width,
                            facing: out[1].atan2(out[0]),
                        };
                        (squarely, face)
                    })
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .map(|(_, f)| f)
                    .expect("four faces");
                (id.id, face, id.moving)
            })
            .collect()
    };
    let noise = |k: usize| {
        let n = sc.pose_noise_at(sc.frames[k].t_s);
        (n.sigma_m, n.sigma_deg)
    };
    let (mut held, mut scored) = (0usize, 0usize);
    let (mut track_errors, mut sighting_medians) = (Vec::new(), Vec::new());
    for seed in 0..12u64 {
        let (tracker, seen) = drive_noised(seed, &poses, &faces_at, &noise);
        let tracks = tracker.tracks();
        let score = tracker.score().unwrap();
        let names: Vec<&str> = score.per_box.iter().map(|b| b.id.as_str()).collect();
        // crate_d at its two places counts as two boxes.
        assert_eq!(score.boxes, 7, "seed {seed}: {names:?}");
        assert_eq!(
            (
                score.found_once,
                score.duplicated,
                score.missed,
                score.false_tracks
            ),
            (7, 0, 0, 0),
            "seed {seed}: {score:?}"
        );
        // The moved box: its old place's track gone, one new track confirmed.
        let resolve = |i: u32| tracker.aliases().get(&i).copied().unwrap_or(i);
        let status = |name: &str| {
            let id = resolve(seen[name][0]);
            tracks.iter().find(|t| t.id == id).unwrap().status
        };
        assert_eq!(
            status("crate_d"),
            TrackStatus::Gone,
            "seed {seed}: {tracks:?}"
        );
        assert_eq!(status("crate_d@1"), TrackStatus::Confirmed, "seed {seed}");
        // The walker: a moving track, never a static one (its first few
        // sightings, 8 m off, before its motion shows against their noise,
        // are continued where their own fitted motion takes it).
        assert_eq!(score.moving_boxes, 1, "seed {seed}");
        assert_eq!(score.moving_as_static, 0, "seed {seed}: {score:?}");
        let walker: Vec<u32> = seen["walker"].iter().map(|&i| resolve(i)).collect();
        assert!(
            tracks
                .iter()
                .any(|t| walker.contains(&t.id) && t.status == TrackStatus::Moving),
            "seed {seed}: {tracks:?}"
        );
        for t in tracks.iter().filter(|t| walker.contains(&t.id)) {
            assert_ne!(t.status, TrackStatus::Confirmed, "seed {seed}: {t:?}");
        }
        for b in &score.per_box {
            for t in &b.tracks {
                if let (Some(e), Some(inside)) = (t.error_m, t.in_ellipse) {
                    track_errors.push(e);
                    held += usize::from(inside);
                    scored += 1;
                }
            }
        }
        sighting_medians.push(score.sighting_error_m.unwrap().median);
    }
    let spread = crate::report::Spread::of(track_errors).unwrap();
    let sightings = crate::report::Spread::of(sighting_medians).unwrap();
    eprintln!(
        "long scenario, 12 seeds: track error median {:.4} p95 {:.4} max {:.4} m; single sightings' median {:.4} m; 95% ellipses {held} of {scored}",
        spread.median, spread.p95, spread.max, sightings.median
    );
    assert!(spread.median <= 0.02, "track median {}", spread.median);
    assert!(spread.p95 <= 0.05, "track p95 {}", spread.p95);
    assert!(
        spread.median < sightings.median,
        "tracks {} vs single sightings {}",
        spread.median,
        sightings.median
    );
    // 84 tracks: a 95% binomial share has a standard deviation of 2.4 points.
    let share = held as f64 / scored as f64;
    assert!((0.85..=1.0).contains(&share), "{share} of {scored}");
}

#[test]
fn a_near_obstacle_keeps_a_standing_track_but_does_not_bring_back_a_gone_one() {
    // Box `a` stands throughout; box `b` is taken away a third of the way
    // down the path, and its place stays in view until it is gone.
    let poses = straight(6.0);
    let away_at = poses.len() / 3;
    let face = |y: f64| BoxFace {
        centre: [9.0, y],
        width: 0.35,
        facing: std::f64::consts::PI,
    };
    let faces = move |k: usize| {
        let mut v = vec![("a".to_string(), face(-0.5), false)];
        if k < away_at {
            v.push(("b".to_string(), face(0.4), false));
        }
        v
    };
    let (mut tracker, seen) = drive(7, &poses, &faces);
    let (a, b) = (seen["a"][0], seen["b"][0]);
    let find =
        |tracker: &Tracker, id: u32| tracker.tracks().into_iter().find(|t| t.id == id).unwrap();
    assert_eq!(find(&tracker, a).status, TrackStatus::Confirmed);
    assert_eq!(find(&tracker, b).status, TrackStatus::Gone);
    let near_a = find(&tracker, a).near_sightings;
    // Then an obstacle with its foot out of view over each place.
    let hull = |y: f64| {
        NearHull(vec![
            [8.7, y - 0.3],
            [9.3, y - 0.3],
            [9.3, y + 0.3],
            [8.7, y + 0.3],
        ])
    };
    let (ha, hb) = (hull(-0.5), hull(0.4));
    let item = |h| Item {
        sighting: None,
        near: Some(h),
        width_m: 0.35,
        height_m: 0.3,
        truth: None,
    };
    let input = FrameInput {
        index: poses.len() as u64,
        stamp_ns: 1_000_000_000 + poses.len() as u64 * 200_000_000,
        items: vec![item(&ha), item(&hb)],
        view: None,
        has_truth: false,
        truth_boxes: &[],
    };
    let (ids, _) = tracker.frame(&input);
    assert_eq!(ids, vec![Some(a), None]);
    assert_eq!(find(&tracker, a).near_sightings, near_a + 1);
    assert_eq!(find(&tracker, b).status, TrackStatus::Gone);
}
