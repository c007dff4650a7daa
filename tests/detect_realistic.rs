//! Detection outside the comfort zone of frames modelsight renders square
//! to the hall: the effects that broke it on photoreal frames, each built
//! into an image on purpose (a soft base over a floor reflection, a side
//! crossing a dark baseboard, a shading ramp between two boxes, a missing
//! base, degenerate pairings), and rendered frames from off-centre and
//! turned robots, of turned boxes, and blurred. Expectations come from the
//! geometry (the camera's range formula, the boxes' corners), never from the
//! pipeline's own output.

mod common;
use common::repo;

use image::{Rgb, RgbImage};
use modelsight::camera::Camera;
use modelsight::detect::{
    Decision, DetectParams, IsolationMethod, PairOutcome, PairRejection, PairSearch, SideSpan,
    detect, robot_height_row,
};
use modelsight::frames::FramedPose;
use modelsight::frames::Pose2;
use modelsight::pipeline::{Setup, UnknownReason, run_frame};
use modelsight::thresholds::Thresholds;
use modelsight::view::render::{ObstaclesFile, Sensor, render, scene_with_boxes};
use modelsight::view::scene::Scene;
use modelsight::vision::{LineParams, image_lines};

const INCH: f64 = 0.0254;

// ---------------------------------------------------------------------------
// Constructed frames: a pale floor, a dark wall band, boxes painted on.

/// A box face in the image: columns, the base row for `range_m`, the top row
/// for `height_m` (pinhole, the thesis camera), and its colour.
struct Face {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    colour: [f64; 3],
}

fn face(c: &Camera, range_m: f64, centre_m: f64, width_m: f64, height_m: f64) -> Face {
    let bottom = c.row_from_range(range_m).unwrap();
    let top = bottom - height_m * c.fy / range_m;
    let half = 0.5 * width_m * c.fx / range_m;
    let x = c.cx - centre_m * c.fx / range_m;
    Face {
        left: x - half,
        right: x + half,
        top,
        bottom,
        colour: [105.0, 81.0, 56.0],
    }
}

/// Paint a frame: floor below row `wall_foot` (pale grey, brightening down
/// the image like light pooling on a glossy floor), wall above it (with a
/// dark baseboard band just above the foot), then each face with, below its
/// base, the floor's mirror image of it: the box's colour mixed with the
/// floor's, fading out over the box's own height. `blur` smooths the result
/// with a box filter of that radius (0: none).
fn paint(c: &Camera, faces: &[Face], wall_foot: f64, blur: usize) -> RgbImage {
    let mut img = RgbImage::from_fn(c.width, c.height, |x, y| {
        let (_px, py) = (x as f64 + 0.5, y as f64 + 0.5);
        if py < wall_foot - 12.0 {
            Rgb([150, 148, 140])
        } else if py < wall_foot {
            Rgb([45, 42, 40]) // baseboard
        } else {
            let v = (150.0 + 0.15 * (py - wall_foot)).min(255.0) as u8;
            Rgb([v, v.saturating_sub(4), v.saturating_sub(12)])
        }
    });
    for f in faces {
        let h = f.bottom - f.top;
        for y in 0..c.height {
            for x in 0..c.width {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                if px < f.left || px >= f.right {
                    continue;
                }
                let p = img.get_pixel_mut(x, y);
                if py >= f.top && py < f.bottom {
                    *p = Rgb(f.colour.map(|v| v as u8));
                } else if py >= f.bottom && py < f.bottom + h {
                    // The reflection: half box, half floor at the base, fading.
                    let k = 0.55 * (1.0 - (py - f.bottom) / h);
                    for ch in 0..3 {
                        let floor = p.0[ch] as f64;
                        p.0[ch] = (k * f.colour[ch] + (1.0 - k) * floor).round() as u8;
                    }
                }
            }
        }
    }
    if blur > 0 {
        img = box_blur(&img, blur);
    }
    img
}

fn box_blur(img: &RgbImage, r: usize) -> RgbImage {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let r = r as i64;
    RgbImage::from_fn(img.width(), img.height(), |x, y| {
        let mut s = [0u32; 3];
        let mut n = 0;
        for dy in -r..=r {
            for dx in -r..=r {
                let (xx, yy) = (
                    (x as i64 + dx).clamp(0, w - 1),
                    (y as i64 + dy).clamp(0, h - 1),
                );
                let p = img.get_pixel(xx as u32, yy as u32);
                for (acc, v) in s.iter_mut().zip(p.0) {
                    *acc += v as u32;
                }
                n += 1;
            }
        }
        Rgb(s.map(|v| ((v + n / 2) / n) as u8))
    })
}

fn run_lines(c: &Camera, img: &RgbImage) -> modelsight::detect::Detections {
    let d = run_lines_with(c, img, false);
    assert!(
        d.pair_trials.is_empty(),
        "pairs are listed only when asked for"
    );
    d
}

fn run_lines_with(c: &Camera, img: &RgbImage, explain: bool) -> modelsight::detect::Detections {
    let t = Thresholds::yamabico();
    let lines = image_lines(img, &LineParams::from_thresholds(&t));
    let horizon = robot_height_row(
        c,
        t.obstacles.robot_height_m,
        t.obstacles.max_trusted_range_m,
    );
    detect(
        &lines,
        &[],
        &DetectParams {
            camera: c,
            thresholds: &t,
            horizon_row: horizon,
            floor: None,
            frame: Some(img),
            method: IsolationMethod::MultiObject,
            robot_pose: Some(Pose2::IDENTITY),
            lateral_limits: None,
            explain,
        },
    )
}

fn assert_box(d: &modelsight::detect::Detections, range_m: f64, width_m: f64, height_m: f64) {
    let o = d
        .obstacles
        .iter()
        .find(|o| ((o.range_m - range_m) / range_m).abs() < 0.1)
        .unwrap_or_else(|| panic!("no obstacle near {range_m} m: {:?}", summary(d)));
    assert!(
        ((o.range_m - range_m) / range_m).abs() < 0.02,
        "range {:.3} vs {range_m}: {:?}",
        o.range_m,
        summary(d)
    );
    assert!(
        (o.width_m - width_m).abs() < 0.015,
        "width {:.3} vs {width_m}",
        o.width_m
    );
    assert!(
        (o.height_m - height_m).abs() < 0.015,
        "height {:.3} vs {height_m}",
        o.height_m
    );
}

fn summary(d: &modelsight::detect::Detections) -> Vec<String> {
    d.obstacles
        .iter()
        .map(|o| format!("{:.3} m {:.3} x {:.3}", o.range_m, o.width_m, o.height_m))
        .collect()
}

#[test]
fn a_soft_base_over_a_floor_reflection_is_ranged_from_the_contact_line() {
    // The base is a step of only 6 grey levels (brown face against its own
    // paler reflection), blurred over three rows; the reflection below is
    // long and holds stronger steps than the base. The thesis's lowest
    // spanning line, or the strongest step, would range the box metres off.
    let c = common::camera();
    let f = face(&c, 5.0, 0.05, 0.29, 0.44);
    let img = paint(&c, &[f], 240.0, 1);
    let d = run_lines(&c, &img);
    assert_eq!(d.obstacles.len(), 1, "{:?}", summary(&d));
    assert_box(&d, 5.0, 0.29, 0.44);
}

#[test]
fn a_side_broken_by_a_dark_baseboard_is_one_side() {
    // A far, tall box whose sides cross the wall's dark baseboard: there the
    // side's gradient flips sign and the line finder breaks it in two.
    let c = common::camera();
    let mut f = face(&c, 8.5, -0.2, 0.35, 0.6);
    f.colour = [150.0, 120.0, 80.0];
    let foot = f.top + 0.5 * (f.bottom - f.top);
    let img = paint(&c, &[f], foot, 0);
    let d = run_lines(&c, &img);
    assert_eq!(d.obstacles.len(), 1, "{:?}", summary(&d));
    assert_box(&d, 8.5, 0.35, 0.6);
}

#[test]
fn a_side_that_begins_against_a_baseboard_of_the_face_s_own_shade_reaches_up_to_the_top() {
    // A box in front of a tall dark baseboard (15 cm at 5 m: 35 px) whose
    // grey is the face's own: the face differs from it only in hue, so the
    // line finder (on grey) sees neither side above the baseboard's foot,
    // and both lines begin 25 px below the face's top. The face is there
    // all the way up in colour: the frame search finds its top above the
    // lines' start, where the background changes (baseboard to floor).
    let c = common::camera();
    let mut f = face(&c, 5.0, 0.1, 0.3, 0.4);
    f.colour = [60.0, 36.0, 34.0];
    let foot = (f.top + 25.0).round();
    let board = foot - 35.0;
    let grey = |p: [f64; 3]| 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
    assert!((grey(f.colour) - grey([45.0, 42.0, 40.0])).abs() < 0.5);
    let mut img = paint(&c, &[f], foot, 0);
    let f = face(&c, 5.0, 0.1, 0.3, 0.4);
    for y in 0..c.height {
        let py = y as f64 + 0.5;
        if py < board || py >= foot {
            continue;
        }
        for x in 0..c.width {
            let px = x as f64 + 0.5;
            if py >= f.top && px >= f.left && px < f.right {
                continue;
            }
            img.put_pixel(x, y, Rgb([45, 42, 40]));
        }
    }
    let d = run_lines(&c, &img);
    assert_eq!(d.obstacles.len(), 1, "{:?}", summary(&d));
    assert_box(&d, 5.0, 0.3, 0.4);
}

#[test]
fn the_floor_between_two_boxes_is_no_box() {
    // Two boxes at different ranges side by side; between them, the pale
    // floor brightens smoothly down the image. That ramp is no base, and the
    // gap is no obstacle.
    let c = common::camera();
    let near = face(&c, 5.0, 0.3, 0.3, 0.4);
    let far = face(&c, 7.0, -0.15, 0.35, 0.45);
    let img = paint(&c, &[near, far], 240.0, 1);
    let d = run_lines(&c, &img);
    assert_eq!(d.obstacles.len(), 2, "{:?}", summary(&d));
    assert_box(&d, 5.0, 0.3, 0.4);
    assert_box(&d, 7.0, 0.35, 0.45);
}

#[test]
fn a_dark_face_over_its_own_shadow_is_ranged_where_its_sides_end() {
    // A dark box under a ceiling light that is off: its face meets a floor
    // in its own shadow, as dark at the contact line and brightening over
    // the box's height, so the foot is no colour step at all (a ramp of
    // about one grey level a row, under any noise-safe step threshold).
    // The shadow's edges are a penumbra, blurred over 8 px across. The
    // sides, sharp edges along the face, end at the foot: that is its row.
    let c = common::camera();
    let mut f = face(&c, 4.7, 0.1, 0.29, 0.44);
    f.colour = [48.0, 46.0, 44.0];
    let mut img = paint(&c, &[], 240.0, 0);
    let h = f.bottom - f.top;
    let penumbra = 4.0;
    for y in 0..c.height {
        for x in 0..c.width {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let p = img.get_pixel_mut(x, y);
            if py >= f.top && py < f.bottom && px >= f.left && px < f.right {
                *p = Rgb(f.colour.map(|v| v as u8));
            } else if py >= f.bottom && py < f.bottom + h {
                // How much of the shadow: whole inside, a linear penumbra
                // across each side, fading over the box's height.
                let across = ((px - (f.left - penumbra)) / (2.0 * penumbra))
                    .min(((f.right + penumbra) - px) / (2.0 * penumbra))
                    .clamp(0.0, 1.0);
                let k = across * (1.0 - (py - f.bottom) / h);
                for ch in 0..3 {
                    let floor = p.0[ch] as f64;
                    p.0[ch] = (k * f.colour[ch] + (1.0 - k) * floor).round() as u8;
                }
            }
        }
    }
    let d = run_lines(&c, &img);
    assert_eq!(d.obstacles.len(), 1, "{:?}", summary(&d));
    assert_box(&d, 4.7, 0.29, 0.44);
}

#[test]
fn a_box_without_a_base_in_view_is_near_not_ranged_from_another_line() {
    // A face that runs off the bottom of the image (no base, no reflection):
    // no range from some other line; a `near` obstacle, nearer than the
    // floor at the bottom row (3.67 m), whose lateral extent covers its
    // columns at every range out to that.
    let c = common::camera();
    let mut f = face(&c, 5.0, 0.0, 0.3, 0.4);
    f.bottom = c.height as f64 + 10.0;
    let img = paint(&c, &[f], 240.0, 0);
    let d = run_lines(&c, &img);
    assert_eq!(d.obstacles.len(), 1, "{:?}", summary(&d));
    let o = &d.obstacles[0];
    let bottom = c.range_from_row(c.height as f64).unwrap();
    assert!(
        o.near && (o.range_m - bottom).abs() < 1e-9,
        "{:?}",
        summary(&d)
    );
    // Drawn centred on the path: its extent straddles it.
    assert!(o.lateral_left_m > 0.0 && o.lateral_right_m < 0.0);
}

#[test]
fn degenerate_pairings_make_no_obstacle() {
    // Two vertical strokes that share no rows (rows 100-150 and 380-450),
    // and two verticals under a horizontal stroke above them: no box has
    // those as its sides, and none may come out with a negative height.
    let c = common::camera();
    let mut img = paint(&c, &[], 240.0, 0);
    let dark = Rgb([40, 30, 20]);
    for y in 100..150 {
        for x in 200..203 {
            img.put_pixel(x, y, dark);
        }
    }
    for y in 380..450 {
        for x in 300..303 {
            img.put_pixel(x, y, dark);
        }
    }
    for x in 400..520 {
        for y in 300..303 {
            img.put_pixel(x, y, dark);
        }
    }
    for y in 320..420 {
        for x in [410u32, 411, 412, 505, 506, 507] {
            img.put_pixel(x, y, dark);
        }
    }
    let d = run_lines(&c, &img);
    assert!(d.obstacles.is_empty(), "{:?}", summary(&d));
    assert!(d.obstacles.iter().all(|o| o.height_m > 0.0));
    // Asked for, the pairings tried say why: the inner edges of the two
    // verticals under the stroke (columns 413 and 505) bound no face, as
    // no colour step runs across where they begin.
    let explained = run_lines_with(&c, &img, true);
    assert_eq!(
        explained.obstacles, d.obstacles,
        "explaining changes nothing"
    );
    assert_eq!(explained.unranged, d.unranged);
    let pair = explained
        .pair_trials
        .iter()
        .find(|p| {
            let x = |s: &Option<SideSpan>| s.map(|s| s.x);
            p.search == PairSearch::Lines
                && x(&p.left).is_some_and(|x| (x - 413.0).abs() < 1.5)
                && x(&p.right).is_some_and(|x| (x - 505.0).abs() < 1.5)
        })
        .unwrap_or_else(|| panic!("no trial of the two verticals: {:?}", explained.pair_trials));
    assert_eq!(
        pair.outcome,
        PairOutcome::Rejected {
            why: PairRejection::NoTopStep
        }
    );
}

#[test]
fn sides_that_share_no_rows_are_listed_as_such_when_asked() {
    // Two dark strokes on the floor, at rows 300-340 and 400-460: both reach
    // the floor, but no object has them as its sides. `--explain` says so.
    let c = common::camera();
    let mut img = paint(&c, &[], 240.0, 0);
    let dark = Rgb([40, 30, 20]);
    for (x0, rows) in [(200u32, 300..340), (320, 400..460)] {
        for y in rows {
            for x in x0..x0 + 3 {
                img.put_pixel(x, y, dark);
            }
        }
    }
    let d = run_lines_with(&c, &img, true);
    assert!(d.obstacles.is_empty(), "{:?}", summary(&d));
    let x = |s: &Option<SideSpan>| s.map_or(f64::NAN, |s| s.x);
    let across: Vec<_> = d
        .pair_trials
        .iter()
        .filter(|p| p.search == PairSearch::Lines && x(&p.left) < 260.0 && x(&p.right) > 260.0)
        .collect();
    assert!(!across.is_empty(), "{:?}", d.pair_trials);
    for p in across {
        assert_eq!(
            p.outcome,
            PairOutcome::Rejected {
                why: PairRejection::NoSharedRows
            },
            "{p:?}"
        );
    }
}

/// A box whose left side the line finder sees only in part, under a far
/// object (farther down the hall, higher in the image) spanning the column of
/// its right side. Left of the box, from 40% of its height down to its base,
/// the floor is 9 grey levels paler than the box in every channel: a step
/// below the hysteresis floor (40, a 10-level step), so no edge pixels, but
/// above the colour profiles' 8 levels. The left side line is only the upper
/// part, the pair of sides has a short side, and the box's left edge is
/// found only in the frame, searched from its right side. No reflection is
/// painted under the box (it would carry the left side on below the base).
/// With `shadow`, a strip 9 levels darker than the floor lies right of the
/// box, ending 12 rows above its base: an outline the frame search completes
/// on that hand too, and that the line finder does not see either.
fn box_under_a_far_object(shadow: bool) -> (Camera, RgbImage, Face) {
    let c = common::camera();
    let near = face(&c, 6.0, 0.3, 0.5, 0.35);
    // 16 m away, 0.6 m wide, straight ahead: its columns cover the near
    // box's right side, its rows (and its reflection) lie above the box.
    let mut far = face(&c, 16.0, 0.0, 0.6, 0.3);
    far.colour = [70.0, 60.0, 50.0];
    assert!(far.left < near.right && far.right > near.right);
    assert!(far.bottom + (far.bottom - far.top) < near.top - 5.0);
    let mut img = paint(&c, &[far], 240.0, 0);
    let (left, right) = (near.left.round() as u32, near.right.round() as u32);
    let (top, bottom) = (near.top.round() as u32, near.bottom.round() as u32);
    let paler = Rgb(near.colour.map(|v| v as u8 + 9));
    for y in (near.top + 0.4 * (near.bottom - near.top)) as u32..bottom {
        for x in 0..left {
            img.put_pixel(x, y, paler);
        }
    }
    if shadow {
        for y in top..bottom - 12 {
            for x in right..right + 12 {
                let p = img.get_pixel_mut(x, y);
                p.0 = p.0.map(|v| v - 9);
            }
        }
    }
    for y in top..bottom {
        for x in left..right {
            img.put_pixel(x, y, Rgb(near.colour.map(|v| v as u8)));
        }
    }
    let near = Face {
        left: left as f64,
        right: right as f64,
        top: top as f64,
        bottom: bottom as f64,
        ..near
    };
    (c, img, near)
}

/// The box of [`box_under_a_far_object`] is found, ranged and measured.
fn assert_box_under_a_far_object(shadow: bool) {
    let (c, img, near) = box_under_a_far_object(shadow);
    let d = run_lines(&c, &img);
    // Asked for, the pairings tried show the box's outline, completed from
    // a partner found in the frame (its left edge makes no line).
    let explained = run_lines_with(&c, &img, true);
    assert_eq!(
        explained.obstacles, d.obstacles,
        "explaining changes nothing"
    );
    let outline = explained.pair_trials.iter().find(|p| match p.outcome {
        PairOutcome::Outline { outline: o } => {
            p.search != PairSearch::Lines
                && (o.left - near.left).abs() < 3.0
                && (o.right - near.right).abs() < 3.0
        }
        _ => false,
    });
    assert!(
        outline.is_some(),
        "no frame-search outline of the box: {:?}",
        explained.pair_trials
    );
    let range = c.range_from_row(near.bottom).unwrap();
    let width = (near.right - near.left) * range / c.fx;
    let height = (near.bottom - near.top) * range / c.fy;
    assert_box(&d, range, width, height);
}

#[test]
fn a_far_object_above_a_box_does_not_hide_its_side_from_the_frame_search() {
    // Before: any box found in a side's columns counted as its box, whatever
    // its rows, so the right side's partner was never searched for.
    assert_box_under_a_far_object(false);
}

#[test]
fn a_step_beside_a_side_on_the_wrong_hand_does_not_hide_the_box() {
    // Before: the first hand that completed an outline (the shadow's, right
    // of the side) ended the search, and the box on the other hand was lost.
    assert_box_under_a_far_object(true);
}

// ---------------------------------------------------------------------------
// Rendered frames: the Spanagel model with boxes, from poses off the centre
// line and turned, boxes turned, frames blurred.

/// The Spanagel hall, its camera and thresholds: frames rendered from a pose
/// and run through the whole pipeline at that pose (refined).
struct Hall {
    world: modelsight::world::World,
    scene: Scene,
    camera: Camera,
    thresholds: Thresholds,
}

impl Hall {
    fn new() -> Hall {
        let world = common::world();
        Hall {
            scene: Scene::build(&world),
            world,
            camera: common::camera(),
            thresholds: common::thresholds(),
        }
    }

    /// A frame with `boxes` (or the empty hall), noise sigma 2, from `pose`.
    fn render(
        &self,
        boxes: Option<&ObstaclesFile>,
        pose: FramedPose,
        blur: f64,
        seed: u64,
    ) -> RgbImage {
        render(
            &scene_with_boxes(&self.world, boxes),
            &self.camera,
            pose.body_in_world(&self.world).unwrap(),
            &common::palette(),
            &Sensor {
                noise_sigma: 2.0,
                blur_sigma_px: blur,
                seed,
            },
        )
    }

    fn detect(&self, pose: FramedPose, frame: &RgbImage) -> modelsight::report::DetectReport {
        let setup = Setup {
            world: &self.world,
            scene: &self.scene,
            camera: &self.camera,
            thresholds: &self.thresholds,
            method: IsolationMethod::MultiObject,
            refine: true,
            explain: false,
        };
        run_frame(&setup, pose, frame, "rendered").unwrap().0
    }
}

/// What a box is, seen from a pose: the face nearest the robot, its nearest
/// point's forward distance, its width, and its corners' lateral positions.
struct Truth {
    range_m: f64,
    width_m: f64,
    height_m: f64,
}

fn truth(b: &modelsight::view::render::BoxObstacle, pose: (f64, f64, f64)) -> Truth {
    let (xr, yr, th) = (pose.0, pose.1, pose.2.to_radians());
    // Heading counter-clockwise from vision +y: forward (-sin, cos).
    let fwd = (-th.sin(), th.cos());
    let yaw = b.yaw_deg.to_radians();
    let (u, v) = ((yaw.cos(), yaw.sin()), (-yaw.sin(), yaw.cos()));
    let (hl, hw) = (b.size.0 / 2.0, b.size.1 / 2.0);
    let corner = |a: f64, c: f64| {
        (
            b.centre.0 + a * u.0 + c * v.0,
            b.centre.1 + a * u.1 + c * v.1,
        )
    };
    let forward = |p: (f64, f64)| ((p.0 - xr) * fwd.0 + (p.1 - yr) * fwd.1) * INCH;
    // The two faces across the length axis (at c = -hw and +hw): the nearer one is in front.
    let faces = [
        (corner(-hl, -hw), corner(hl, -hw)),
        (corner(-hl, hw), corner(hl, hw)),
    ];
    let (p, q) = faces
        .iter()
        .copied()
        .min_by(|a, b| (forward(a.0) + forward(a.1)).total_cmp(&(forward(b.0) + forward(b.1))))
        .unwrap();
    Truth {
        range_m: forward(p).min(forward(q)),
        width_m: b.size.0 * INCH,
        height_m: b.size.2 * INCH,
    }
}

fn scenario(text: &str) -> ObstaclesFile {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("boxes.ron");
    std::fs::write(&p, text).unwrap();
    ObstaclesFile::load(&p).unwrap()
}

/// Render `boxes` from `pose` (vision frame, inches and degrees), detect
/// with the pose as given, and check every box: range within 2%, width
/// within `width_tol` m, height within 1.5 cm, and no other obstacle.
fn check_rendered(boxes: &str, pose: (f64, f64, f64), blur: f64, width_tol: f64) {
    let hall = Hall::new();
    let obstacles = scenario(boxes);
    let view_pose = FramedPose::vision(pose.0, pose.1, pose.2);
    let frame = hall.render(Some(&obstacles), view_pose, blur, 11);
    let report = hall.detect(view_pose, &frame);
    let d = &report.detections;
    assert!(report.trust.unknown.is_none(), "{:?}", report.trust);
    let found = summary(d);
    assert_eq!(
        d.obstacles.len(),
        obstacles.boxes.len(),
        "{pose:?}: {found:?}"
    );
    for b in &obstacles.boxes {
        let t = truth(b, pose);
        let o = d
            .obstacles
            .iter()
            .min_by(|a, c| {
                (a.range_m - t.range_m)
                    .abs()
                    .total_cmp(&(c.range_m - t.range_m).abs())
            })
            .unwrap();
        let what = format!("{} from {pose:?}: found {found:?}", b.name);
        assert!(
            ((o.range_m - t.range_m) / t.range_m).abs() < 0.02,
            "range {:.3} vs {:.3}: {what}",
            o.range_m,
            t.range_m
        );
        assert!(
            (o.width_m - t.width_m).abs() < width_tol,
            "width {:.3} vs {:.3}: {what}",
            o.width_m,
            t.width_m
        );
        assert!(
            (o.height_m - t.height_m).abs() < 0.015,
            "height {:.3} vs {:.3}: {what}",
            o.height_m,
            t.height_m
        );
    }
}

const TWO_BOXES: &str = r#"Obstacles(units: inch, boxes: [
    Box(name: "a", centre: (22.0, 300.0), size: (16.0, 12.0, 14.0)),
    Box(name: "b", centre: (50.0, 380.0), size: (14.0, 12.0, 18.0)),
])"#;

#[test]
fn robots_off_the_centre_line_and_turned_find_every_box() {
    // 0.86 m left of the centre line (0.38 m from the wall), 0.28 m right,
    // and turned 5 deg either way.
    for pose in [
        (15.0, 100.0, 0.0),
        (60.0, 110.0, 0.0),
        (49.0, 100.0, 5.0),
        (40.0, 100.0, -5.0),
    ] {
        check_rendered(TWO_BOXES, pose, 0.0, 0.015);
    }
}

#[test]
fn turned_boxes_are_ranged_to_the_nearest_point_of_their_front_face() {
    check_rendered(
        r#"Obstacles(units: inch, boxes: [
            Box(name: "t10", centre: (49.0, 300.0), size: (16.0, 12.0, 14.0), yaw_deg: 10.0),
        ])"#,
        (49.0, 100.0, 0.0),
        0.0,
        0.015,
    );
    // At 20 deg the face's extent across the view is cos(20 deg) of its
    // width (2.4 cm short for this 40.6 cm face); the width is the distance
    // between the feet of its sides, each at its own range.
    check_rendered(
        r#"Obstacles(units: inch, boxes: [
            Box(name: "t20", centre: (40.0, 320.0), size: (16.0, 12.0, 14.0), yaw_deg: -20.0),
        ])"#,
        (49.0, 100.0, 0.0),
        0.0,
        0.015,
    );
    check_rendered(
        r#"Obstacles(units: inch, boxes: [
            Box(name: "t20", centre: (56.0, 300.0), size: (18.0, 12.0, 14.0), yaw_deg: 20.0),
        ])"#,
        (49.0, 100.0, 0.0),
        0.0,
        0.015,
    );
}

#[test]
fn blurred_frames_still_give_every_box() {
    check_rendered(TWO_BOXES, (49.0, 100.0, 0.0), 1.5, 0.015);
    check_rendered(
        &std::fs::read_to_string(repo("tests/data/scenarios/two-boxes.ron")).unwrap(),
        (49.0, 100.0, 0.0),
        1.5,
        0.015,
    );
}

// ---------------------------------------------------------------------------
// Frames that cannot be trusted.

#[test]
fn a_frame_that_cannot_be_trusted_never_says_clear() {
    let hall = Hall::new();
    let pose = FramedPose::vision(49.0, 100.0, 0.0);
    let (w, h) = (hall.camera.width, hall.camera.height);
    let black = RgbImage::new(w, h);
    let white = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    // Seeded uniform noise.
    let mut s = 12345u64;
    let noise = RgbImage::from_fn(w, h, |_, _| {
        let mut px = [0u8; 3];
        for p in px.iter_mut() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *p = (s >> 56) as u8;
        }
        Rgb(px)
    });
    for (name, frame) in [("black", &black), ("white", &white), ("noise", &noise)] {
        let r = hall.detect(pose, frame);
        assert_eq!(
            r.detections.avoidance.decision,
            Decision::Unknown,
            "{name}: {}",
            r.detections.avoidance.message
        );
        assert!(r.trust.unknown.is_some(), "{name}");
        assert!(r.detections.avoidance.shift_m.is_none());
    }
    // The empty hall is clear, and trusted.
    let empty = hall.render(None, pose, 0.0, 5);
    let r = hall.detect(pose, &empty);
    assert!(r.trust.unknown.is_none(), "{:?}", r.trust);
    assert_eq!(r.detections.avoidance.decision, Decision::NoChange);
    assert!(r.detections.obstacles.is_empty());
    // Seen from a pose turned 80 deg away, the same frame is not this view.
    let r = hall.detect(FramedPose::vision(49.0, 100.0, 80.0), &empty);
    assert_eq!(
        r.trust.unknown,
        Some(UnknownReason::ModelExplainsTooLittle),
        "{:?}",
        r.trust
    );
}

#[test]
fn a_box_cut_by_the_image_border_is_partial_with_its_visible_extent() {
    // A box 0.74 to 1.14 m left of the path at 3.9 m: the view's edge
    // (15 deg either side) cuts it at 3.91 tan(15 deg) = 1.05 m.
    let hall = Hall::new();
    let obstacles = scenario(
        r#"Obstacles(units: inch, boxes: [
            Box(name: "cut", centre: (12.0, 260.0), size: (16.0, 12.0, 14.0)),
        ])"#,
    );
    let pose = FramedPose::vision(49.0, 100.0, 0.0);
    let frame = hall.render(Some(&obstacles), pose, 0.0, 3);
    let r = hall.detect(pose, &frame);
    let d = &r.detections;
    assert_eq!(d.obstacles.len(), 1, "{:?}", summary(d));
    let o = &d.obstacles[0];
    let t = truth(&obstacles.boxes[0], (49.0, 100.0, 0.0));
    assert!(
        ((o.range_m - t.range_m) / t.range_m).abs() < 0.02,
        "{:.3} vs {:.3}",
        o.range_m,
        t.range_m
    );
    assert!(o.pixel_box.partial, "the box runs out of view");
    // Its inner edge where the box is; its outer edge at the view's edge.
    let edge = t.range_m * (hall.camera.cx / hall.camera.fx);
    assert!(
        (o.lateral_right_m - (49.0 - 20.0) * INCH).abs() < 0.015,
        "{}",
        o.lateral_right_m
    );
    assert!(
        (o.lateral_left_m - edge).abs() < 0.02,
        "{} vs {edge}",
        o.lateral_left_m
    );
    assert!((o.height_m - t.height_m).abs() < 0.015, "{}", o.height_m);
}

// ---------------------------------------------------------------------------
// A box whose foot a nearer box hides (the demo run's `by_the_wall`, frames
// 31-37): a small box turned 6 deg against a side wall at 6.6-7.1 m, its
// lower part behind the top of a taller box 3 m ahead. The row where the
// near box's top cuts the far box's face is no foot: the far box is ranged
// from its foot where that shows beside the near box, or not ranged at all.

/// The far box against the left wall (`mirror`: the right wall, the scene
/// mirrored across the hall), turned `yaw_deg`, seen from `y` inches down
/// the hall; the near box hides its foot. With `found`, the far box must be
/// ranged within 2% and sized within 1.5 cm; in any case no obstacle may be
/// reported with a range off the far box's by 2% or more, and any obstacle
/// is the far box or the near box as `near` (its base is below the view).
fn check_hidden_foot(mirror: bool, yaw_deg: f64, y: f64, found: bool) {
    let m = |x: f64| if mirror { 98.0 - x } else { x };
    let s = if mirror { -1.0 } else { 1.0 };
    let boxes = format!(
        r#"Obstacles(units: inch, boxes: [
            Box(name: "near", centre: ({}, 440.0), size: (12.0, 10.0, 20.0)),
            Box(name: "far", centre: ({}, 600.0), size: (10.0, 12.0, 12.0), yaw_deg: {}),
        ])"#,
        m(30.0),
        m(14.0),
        s * yaw_deg
    );
    let pose = (m(51.4), y, s * 0.9);
    let hall = Hall::new();
    let obstacles = scenario(&boxes);
    let view_pose = FramedPose::vision(pose.0, pose.1, pose.2);
    let frame = hall.render(Some(&obstacles), view_pose, 0.0, 11);
    let report = hall.detect(view_pose, &frame);
    let d = &report.detections;
    let t = truth(&obstacles.boxes[1], pose);
    let what = format!(
        "mirror {mirror}, yaw {yaw_deg}, y {y}: truth {:.3} m, found {:?}, unranged {:?}",
        t.range_m,
        summary(d),
        d.unranged.iter().map(|u| u.reason).collect::<Vec<_>>()
    );
    // The near box, 2.8 m ahead, has its foot below the view: if reported,
    // it is `near`, nearer than the bottom row's floor, and its lateral
    // extent holds the near box's (at any range).
    let near_truth = truth(&obstacles.boxes[0], pose);
    let bottom = hall
        .camera
        .range_from_row(hall.camera.height as f64)
        .unwrap();
    assert!(near_truth.range_m < bottom);
    let (nl, nr) = (
        (pose.0 - (m(30.0) - 6.0)) * INCH,
        (pose.0 - (m(30.0) + 6.0)) * INCH,
    );
    for o in d.obstacles.iter().filter(|o| o.near) {
        assert!(
            o.lateral_left_m >= nl.max(nr) - 0.05 && o.lateral_right_m <= nl.min(nr) + 0.05,
            "near {:+.2} .. {:+.2}: {what}",
            o.lateral_right_m,
            o.lateral_left_m
        );
    }
    let far: Vec<_> = d
        .obstacles
        .iter()
        .chain(d.not_avoided.iter().map(|n| &n.obstacle))
        .filter(|o| !o.near)
        .collect();
    for o in &far {
        assert!(
            ((o.range_m - t.range_m) / t.range_m).abs() < 0.02,
            "range {:.3}: {what}",
            o.range_m
        );
    }
    if found {
        assert_eq!(far.len(), 1, "{what}");
        let o = far[0];
        assert!(
            (o.width_m - t.width_m).abs() < 0.015,
            "width {:.3}: {what}",
            o.width_m
        );
        assert!(
            (o.height_m - t.height_m).abs() < 0.015,
            "height {:.3}: {what}",
            o.height_m
        );
    } else {
        // Not ranged: then it is told apart, with its reason.
        assert!(
            !far.is_empty()
                || d.unranged
                    .iter()
                    .any(|u| u.reason == modelsight::detect::UnrangedReason::BaseHidden),
            "{what}"
        );
    }
}

#[test]
fn a_box_whose_foot_a_nearer_box_hides_is_ranged_from_the_foot_in_view_or_not_at_all() {
    for mirror in [false, true] {
        // Turned 6 deg, its nearer end hidden: 7.1 m (the foot hidden but
        // for a sliver too narrow to profile), 6.9, 6.8 and 6.6 m (the
        // farther end's foot in view beside the near box).
        check_hidden_foot(mirror, 6.0, 314.0, false);
        for y in [320.7, 326.9, 333.1] {
            check_hidden_foot(mirror, 6.0, y, true);
        }
        // Turned the other way: at 7.3 m its foot is hidden from side to
        // side (its sides end at the near box's top edge, a line running
        // on past its side); at 6.6 m it shows.
        check_hidden_foot(mirror, -6.0, 307.2, false);
        check_hidden_foot(mirror, -6.0, 333.1, true);
    }
}

// ---------------------------------------------------------------------------
// Near obstacles: the thesis camera sees the floor from 3.67 m out (its
// bottom row, r = h / tan(1.83 deg + atan(243 / 1205))); a box nearer than
// that has its foot out of view. It must be reported as `near`, with that
// range as an upper bound and a lateral extent that holds at any range from
// the robot's front out to it, and never give "no path alteration" when it
// stands in the path.

#[test]
fn a_box_whose_foot_is_below_the_image_is_near_and_blocks_the_path() {
    let hall = Hall::new();
    let bottom = hall
        .camera
        .range_from_row(hall.camera.height as f64)
        .unwrap();
    assert!((bottom - 3.674).abs() < 0.01, "{bottom}");
    // 18 x 14 in, 24 in tall, its front face 2.9-3.4 m ahead (behind the
    // 3.67 m line all of it is out of view below); centred on the path and
    // 8 in to the right.
    for (x, y) in [(49.0, 228.0), (41.0, 222.0), (49.0, 243.0)] {
        let obstacles = scenario(&format!(
            r#"Obstacles(units: inch, boxes: [
                Box(name: "near", centre: ({x}, {y}), size: (18.0, 14.0, 24.0)),
            ])"#
        ));
        let pose = FramedPose::vision(49.0, 100.0, 0.0);
        let frame = hall.render(Some(&obstacles), pose, 0.0, 5);
        let r = hall.detect(pose, &frame);
        let d = &r.detections;
        let t = truth(&obstacles.boxes[0], (49.0, 100.0, 0.0));
        assert!(t.range_m < bottom);
        let what = format!(
            "box at ({x}, {y}): truth {:.2} m, found {:?}",
            t.range_m,
            summary(d)
        );
        let near: Vec<_> = d.obstacles.iter().filter(|o| o.near).collect();
        assert_eq!(near.len(), 1, "{what}");
        let o = near[0];
        assert!((o.range_m - bottom).abs() < 1e-6, "{what}");
        assert!(o.width_m >= t.width_m - 0.01, "an upper bound: {what}");
        // The true edges, robot frame (left positive), lie inside the extent.
        let (left, right) = ((49.0 - (x - 9.0)) * INCH, (49.0 - (x + 9.0)) * INCH);
        assert!(
            o.lateral_left_m >= left - 0.01 && o.lateral_right_m <= right + 0.01,
            "{what}"
        );
        assert_ne!(
            d.avoidance.decision,
            modelsight::detect::Decision::NoChange,
            "{what}"
        );
    }
}

/// A box turned far enough that one side face shows beside the front face
/// (three vertical edges): its yaw and both faces' widths are reported,
/// the yaw within 2 deg and the widths within 2 cm of the box's own
/// (40.6 cm front, 30.5 cm deep), whichever way it is turned.
#[test]
fn a_turned_box_with_three_edges_in_view_reports_its_yaw_and_both_widths() {
    let hall = Hall::new();
    let pose = FramedPose::vision(49.0, 100.0, 0.0);
    for yaw in [-30.0, -20.0, 25.0] {
        let obstacles = scenario(&format!(
            r#"Obstacles(units: inch, boxes: [
                Box(name: "t", centre: (40.0, 320.0), size: (16.0, 12.0, 14.0), yaw_deg: {yaw}),
            ])"#
        ));
        let frame = hall.render(Some(&obstacles), pose, 0.0, 3);
        let report = hall.detect(pose, &frame);
        let d = &report.detections;
        assert_eq!(d.obstacles.len(), 1, "yaw {yaw}: {:?}", summary(d));
        let o = &d.obstacles[0];
        let got = o.yaw_deg.unwrap_or_else(|| panic!("yaw {yaw}: no yaw"));
        assert!((got - yaw).abs() < 2.0, "yaw {yaw}: {got:.2}");
        assert!(
            (o.width_m - 16.0 * INCH).abs() < 0.02,
            "yaw {yaw}: front {:.3}",
            o.width_m
        );
        let side = o.side_width_m.unwrap();
        assert!(
            (side - 12.0 * INCH).abs() < 0.02,
            "yaw {yaw}: side {side:.3}"
        );
    }
    // Square to the view no side face shows: no yaw is claimed.
    let square = scenario(
        r#"Obstacles(units: inch, boxes: [Box(name: "s", centre: (49.0, 320.0), size: (16.0, 12.0, 14.0))])"#,
    );
    let frame = hall.render(Some(&square), pose, 0.0, 3);
    let d = hall.detect(pose, &frame).detections;
    assert_eq!(d.obstacles.len(), 1);
    assert_eq!(d.obstacles[0].yaw_deg, None);
}

// ---------------------------------------------------------------------------
// The floor cue on photoreal frames (tests/data/photoreal/README.md: the
// variety renderer's frames and truth, JPEG q85).

/// A kraft box 3.2 m ahead, cut by the image's bottom, and a frame with only
/// a brown coir mat on the floor 5.3 m ahead. Whatever the lines find, the
/// floor cue sees the box as a region the floor's colour does not explain,
/// standing up, reaching the bottom, over the box's columns (310.0..478.4 in
/// the renderer's truth); with no image line at all, detection says
/// `unknown` there, not "no path alteration". The mat is flat: the frame
/// with it says "no path alteration", and the cue finds nothing.
#[test]
fn the_floor_cue_sees_a_box_cut_by_the_bottom_by_its_colour_and_not_a_mat() {
    use modelsight::detect::unexplained_region;
    let hall = Hall::new();
    let load = |name: &str| {
        image::open(repo(&format!("tests/data/photoreal/{name}")))
            .unwrap()
            .to_rgb8()
    };
    let boxed = load("near-box-seed5151-019.jpg");
    let pose = FramedPose::vision(49.36, 738.92, 1.786);
    let report = hall.detect(pose, &boxed);
    let r = unexplained_region(
        &boxed,
        &report.floor_region,
        &hall.camera,
        &hall.thresholds,
        &[],
    )
    .expect("the box's region");
    assert!(r.reaches_bottom, "{r:?}");
    assert!(
        (r.rect.left - 310.0).abs() <= 8.0 && (r.rect.right - 478.4).abs() <= 8.0,
        "{r:?}"
    );
    assert!(
        (r.width_ratio - 1.0).abs() < 0.1 && r.flat_ratio < 0.6,
        "{r:?}"
    );
    // The lines missed it: nothing but the frame and the floor region.
    let p = DetectParams {
        camera: &hall.camera,
        thresholds: &hall.thresholds,
        horizon_row: hall.camera.height as f64 / 2.0,
        floor: Some(&report.floor_region),
        frame: Some(&boxed),
        method: IsolationMethod::MultiObject,
        robot_pose: None,
        lateral_limits: None,
        explain: false,
    };
    let blind = detect(&[], &[], &p);
    assert_eq!(
        blind.avoidance.decision,
        Decision::Unknown,
        "{}",
        blind.avoidance.message
    );
    assert!(
        blind.avoidance.message.contains("nearer than 3.6"),
        "{}",
        blind.avoidance.message
    );

    let mat = load("coir-mat-seed2718-017.jpg");
    let report = hall.detect(FramedPose::vision(48.3942, 1445.7657, 1.1784), &mat);
    assert!(report.detections.obstacles.is_empty());
    assert_eq!(
        report.detections.avoidance.decision,
        Decision::NoChange,
        "{}",
        report.detections.avoidance.message
    );
    assert_eq!(
        unexplained_region(
            &mat,
            &report.floor_region,
            &hall.camera,
            &hall.thresholds,
            &[]
        ),
        None
    );
}
