//! `DIR/index.html`: the run report people look at, beside `report.json`.
//!
//! The page is one file that opens from disk with nothing else fetched:
//! inputs, settings, totals and score from `report.json`, plots as inline
//! SVG (drawn with `plotters`' SVG backend, which writes its text as SVG
//! `<text>`, so no font library is needed), and a table of frames, the
//! worst first, each with a thumbnail of its overlay (`DIR/thumbs/`) linked
//! to the overlay at full size (`DIR/frames/`), both PNG files beside the
//! page with relative paths.
//!
//! Thumbnails are made during the run, as each frame comes, for the frames
//! that matter (misses, false obstacles, skipped frames, frames with
//! obstacles) and a sample of the rest, each kind up to a cap: a run of any
//! length gives a page that opens quickly. Each frame has a level, a hash of
//! its index; a kind over its cap raises the lowest level it keeps by one
//! (and deletes the images of the frames below it), so what is kept is a
//! sample spread over the whole run that depends only on the frames, never
//! on timing: the same inputs give the same bytes. And a shard of the run
//! keeps every frame of its own that the whole run keeps (its frames of a
//! kind are fewer at every level, so its lowest level is no higher), which
//! lets `report merge` make the whole run's page from the shards' images
//! (`super::merge_page`).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

use image::RgbImage;

use crate::camera::Camera;

use super::report::{FrameOutcome, FrameRecord, WrittenReport};
use super::score::FrameScore;
use super::sink::{FrameDetail, FramePrep, FrameSink, Prepared};

/// What the page shows, and which overlays are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HtmlOptions {
    /// Write every frame's full-size overlay to `DIR/frames/`, not only the
    /// frames the page shows.
    pub all_overlays: bool,
    /// At most this many frames with misses, false obstacles or skips get a thumbnail.
    pub problem_frames: usize,
    /// At most this many other frames with obstacles.
    pub obstacle_frames: usize,
    /// At most this many of the remaining frames (a sample).
    pub other_frames: usize,
    /// `DIR/annotated.mcap` is written in this run (its sink finishes
    /// before this one): the page states its size.
    pub annotated: bool,
}

impl Default for HtmlOptions {
    fn default() -> HtmlOptions {
        HtmlOptions {
            all_overlays: false,
            problem_frames: 300,
            obstacle_frames: 200,
            other_frames: 100,
            annotated: false,
        }
    }
}

/// Why the page could not be made.
#[derive(Debug, thiserror::Error)]
pub(crate) enum HtmlError {
    #[error("cannot encode the PNG {file}: {source}")]
    Png {
        file: String,
        source: image::ImageError,
    },
    #[error("cannot draw the plot `{plot}`: {reason}")]
    Plot { plot: String, reason: String },
}

impl From<HtmlError> for std::io::Error {
    fn from(e: HtmlError) -> std::io::Error {
        std::io::Error::other(e)
    }
}

/// The sink that writes `dir/index.html` (and its thumbnails and overlays,
/// drawn through `camera`'s lens onto the frames).
pub fn sink(dir: &Path, options: HtmlOptions, camera: &Camera) -> Box<dyn FrameSink> {
    sink_for(dir, options, camera, None)
}

/// [`sink`], with the plan view of the run on `world` (the map's tracks,
/// the path, the truth; `crate::map::plan::html_section`).
pub fn sink_with_world(
    dir: &Path,
    options: HtmlOptions,
    camera: &Camera,
    world: crate::world::World,
) -> Box<dyn FrameSink> {
    sink_for(dir, options, camera, Some(world))
}

fn sink_for(
    dir: &Path,
    options: HtmlOptions,
    camera: &Camera,
    world: Option<crate::world::World>,
) -> Box<dyn FrameSink> {
    let frames = PageFrames::new(&options);
    let staging = dir.join(format!(".index-images.tmp{}", std::process::id()));
    crate::output::hold_temporary(&staging);
    Box::new(HtmlSink {
        world,
        dir: dir.to_path_buf(),
        options,
        draw: Arc::new(Draw {
            camera: camera.clone(),
            all_overlays: options.all_overlays,
            floors: frames.sample.floors.clone(),
            staging: staging.clone(),
        }),
        frames,
        thumbs: BTreeSet::new(),
        overlays: BTreeSet::new(),
        staging,
        finished: false,
    })
}

/// Width of a thumbnail, pixels (a 640-pixel frame at about a third).
const THUMB_WIDTH: u32 = 240;

/// Where a frame's images go, relative to the page.
pub(super) fn thumb_name(index: u64) -> String {
    format!("thumbs/{index:06}.png")
}
pub(super) fn overlay_name(index: u64) -> String {
    format!("frames/{index:06}.png")
}

/// A frame's level in the sample: the trailing zero bits of a mix of its
/// index (splitmix64's finaliser, a bijection), so about half the frames
/// are at level 0 only, a quarter reach 1, and so on, with no period a
/// run's frames could fall in step with.
fn level(index: u64) -> u32 {
    let mut z = index.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)).trailing_zeros()
}

/// The frames of one kind that keep a thumbnail: those at `floor` or
/// above; over `cap`, the floor rises.
struct Sampler {
    cap: usize,
    floor: u32,
    /// (level, frame index).
    kept: Vec<(u32, u64)>,
}

impl Sampler {
    fn new(cap: usize) -> Sampler {
        Sampler {
            cap,
            floor: 0,
            kept: Vec::new(),
        }
    }

    /// Offer a frame: whether it is kept, and the frames no longer kept.
    fn offer(&mut self, index: u64) -> (bool, Vec<u64>) {
        let l = level(index);
        if self.cap == 0 || l < self.floor {
            return (false, Vec::new());
        }
        self.kept.push((l, index));
        let mut dropped = Vec::new();
        while self.kept.len() > self.cap {
            self.floor += 1;
            let floor = self.floor;
            self.kept.retain(|&(l, i)| {
                let keep = l >= floor;
                if !keep {
                    dropped.push(i);
                }
                keep
            });
        }
        let kept = self.kept.last().is_some_and(|&(_, i)| i == index);
        // Offered and let go at once: it was never kept.
        dropped.retain(|&i| i != index);
        (kept, dropped)
    }
}

/// The frames the page shows, one [`Sampler`] per kind ([`kind_of`]).
pub(super) struct PageSample {
    kinds: [Sampler; 3],
    /// Each kind's floor as it rises, for the workers ([`Floors`]).
    floors: Arc<Floors>,
}

/// Each kind's lowest level kept so far (`u32::MAX` for a kind with no
/// room), which only rises: a frame below it will never be shown, so the
/// workers draw only the frames at or above it, a number that grows with
/// the frames shown, not the frames processed.
pub(super) struct Floors([AtomicU32; 3]);

impl Floors {
    /// Frame `index` of `kind` may still be shown.
    fn may_show(&self, kind: usize, index: u64) -> bool {
        level(index) >= self.0[kind].load(Ordering::Relaxed)
    }
}

impl PageSample {
    pub(super) fn new(options: &HtmlOptions) -> PageSample {
        let kinds = [
            Sampler::new(options.problem_frames),
            Sampler::new(options.obstacle_frames),
            Sampler::new(options.other_frames),
        ];
        let floors =
            Arc::new(Floors(kinds.each_ref().map(|k| {
                AtomicU32::new(if k.cap == 0 { u32::MAX } else { k.floor })
            })));
        PageSample { kinds, floors }
    }

    /// Offer frame `index` of `kind`: whether it is kept, and the frames no longer kept.
    pub(super) fn offer(&mut self, kind: usize, index: u64) -> (bool, Vec<u64>) {
        let offered = self.kinds[kind].offer(index);
        if self.kinds[kind].cap > 0 {
            self.floors.0[kind].store(self.kinds[kind].floor, Ordering::Relaxed);
        }
        offered
    }

    /// The frames kept.
    pub(super) fn kept(&self) -> BTreeSet<u64> {
        self.kinds
            .iter()
            .flat_map(|k| k.kept.iter().map(|&(_, i)| i))
            .collect()
    }
}

/// 0: misses, false obstacles or skipped; 1: obstacles; 2: the rest.
fn kind_of(record: &FrameRecord) -> usize {
    let (skipped, obstacles) = match &record.outcome {
        FrameOutcome::Skipped { .. } => (true, false),
        FrameOutcome::Processed(p) => (false, !p.obstacles.is_empty() || !p.not_avoided.is_empty()),
    };
    kind(skipped, record.truth.as_ref(), obstacles)
}

fn kind(skipped: bool, truth: Option<&FrameScore>, obstacles: bool) -> usize {
    let bad_truth = truth.is_some_and(|t| !t.missed.is_empty() || !t.false_obstacles.is_empty());
    if skipped || bad_truth {
        0
    } else if obstacles {
        1
    } else {
        2
    }
}

struct HtmlSink {
    /// The world, for the plan view.
    world: Option<crate::world::World>,
    dir: PathBuf,
    options: HtmlOptions,
    /// What the workers draw.
    draw: Arc<Draw>,
    /// The frames' records, as the page shows them.
    frames: PageFrames,
    /// Frames with a thumbnail, and frames with a full-size overlay written.
    thumbs: BTreeSet<u64>,
    overlays: BTreeSet<u64>,
    /// Where the images go during the run (`thumbs/`, `frames/` inside):
    /// they replace the previous run's as a whole when the page is written,
    /// and a run that fails halfway leaves the previous page and its images
    /// as they were.
    staging: PathBuf,
    finished: bool,
}

impl Drop for HtmlSink {
    fn drop(&mut self) {
        if !self.finished {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
        crate::output::release_temporary(&self.staging);
    }
}

/// Put the staged image folders in place of the previous run's, each
/// swapped by renames; the previous ones are removed afterwards.
fn swap_in(dir: &Path, staging: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut old = Vec::new();
    for sub in ["thumbs", "frames"] {
        let (live, new) = (dir.join(sub), staging.join(sub));
        if live.is_dir() {
            let aside = dir.join(format!(".{sub}.old{}", std::process::id()));
            crate::output::hold_temporary(&aside);
            std::fs::rename(&live, &aside)?;
            old.push(aside);
        }
        if new.is_dir() {
            std::fs::rename(&new, &live)?;
        }
    }
    Ok(old)
}

/// The frame's overlay, or the frame as logged where it did not get as far
/// as detection; `None` when the image cannot be decoded.
fn picture(detail: &FrameDetail, camera: &Camera) -> Option<RgbImage> {
    if let (Some(frame), Some(view), Some(d)) =
        (&detail.frame, &detail.model_lines, &detail.detections)
    {
        return Some(crate::report::detection_overlay(
            frame,
            camera,
            view,
            detail.floor_region.as_ref(),
            d,
        ));
    }
    if let Some(f) = &detail.frame {
        return Some(f.clone());
    }
    match crate::record::decode_message(detail.message.as_ref()?, None) {
        Ok(crate::record::Decoded::Frame(f)) => Some(f),
        _ => None,
    }
}

/// `image` as a PNG file's bytes (`path` names it in an error).
fn png(image: &RgbImage, path: &Path) -> Result<Vec<u8>, HtmlError> {
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|source| HtmlError::Png {
            file: path.display().to_string(),
            source,
        })?;
    Ok(bytes)
}

fn write_image(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d)?;
    }
    // Plain writes into the staging folder, not atomic ones: an image is
    // one of thousands, and the folders are swapped in whole at the end.
    std::fs::write(path, bytes)
}

/// The page's drawing, done on the worker threads: the overlay and the
/// thumbnail of each frame that may still be shown ([`Floors`]), drawn
/// and PNG-encoded, and only the overlay of the others when every overlay
/// is written. The writer keeps those the sample keeps in the end and
/// drops the rest, so the files are what drawing at the writer would give.
struct Draw {
    /// The run's camera: overlays go through its lens.
    camera: Camera,
    all_overlays: bool,
    floors: Arc<Floors>,
    /// Where the images are staged (named in an error).
    staging: PathBuf,
}

/// A frame's images, PNG files' bytes; `None` where not drawn (or the
/// frame cannot be decoded).
#[derive(Default)]
struct Pictures {
    overlay: Option<Vec<u8>>,
    thumb: Option<Vec<u8>>,
}

impl Draw {
    fn pictures(&self, record: &FrameRecord, detail: &FrameDetail) -> Result<Pictures, HtmlError> {
        let may_show = self.floors.may_show(kind_of(record), record.index);
        if !(may_show || self.all_overlays) {
            return Ok(Pictures::default());
        }
        let Some(full) = picture(detail, &self.camera) else {
            return Ok(Pictures::default());
        };
        let overlay = png(&full, &self.staging.join(overlay_name(record.index)))?;
        let thumb = if may_show {
            let w = THUMB_WIDTH.min(full.width()).max(1);
            let h = ((full.height() as u64 * w as u64) / full.width().max(1) as u64).max(1) as u32;
            let small = super::thumbnail::shrink(&full, w, h);
            Some(png(&small, &self.staging.join(thumb_name(record.index)))?)
        } else {
            None
        };
        Ok(Pictures {
            overlay: Some(overlay),
            thumb,
        })
    }
}

impl FramePrep for Draw {
    fn prepare(&self, record: &FrameRecord, detail: &FrameDetail) -> Prepared {
        Box::new(self.pictures(record, detail))
    }
}

impl FrameSink for HtmlSink {
    fn preparer(&self) -> Option<Arc<dyn FramePrep>> {
        Some(self.draw.clone())
    }

    fn frame_prepared(
        &mut self,
        record: &FrameRecord,
        _detail: &FrameDetail,
        prepared: Prepared,
    ) -> std::io::Result<()> {
        let pictures: Result<Pictures, HtmlError> =
            super::sink::prepared_as(prepared, "index.html")?;
        let (keep, dropped) = self.frames.offer(record);
        for i in dropped {
            self.thumbs.remove(&i);
            let _ = std::fs::remove_file(self.staging.join(thumb_name(i)));
            // With every overlay written, the file stays; only the page's
            // frames are remembered (a set as long as the run's otherwise).
            if self.overlays.remove(&i) && !self.options.all_overlays {
                let _ = std::fs::remove_file(self.staging.join(overlay_name(i)));
            }
        }
        if !(keep || self.options.all_overlays) {
            return Ok(());
        }
        // A frame kept was at or above the floor when it was drawn (the
        // floor only rises), so it was drawn.
        let Pictures { overlay, thumb } = pictures?;
        let Some(overlay) = overlay else {
            return Ok(());
        };
        write_image(&self.staging.join(overlay_name(record.index)), &overlay)?;
        if keep {
            self.overlays.insert(record.index);
            if let Some(thumb) = thumb {
                write_image(&self.staging.join(thumb_name(record.index)), &thumb)?;
                self.thumbs.insert(record.index);
            }
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>, report: &WrittenReport) -> std::io::Result<()> {
        let shown = Shown {
            thumbs: &self.thumbs,
            overlays: &self.overlays,
            kept: self.frames.kept(),
            annotated_bytes: self
                .options
                .annotated
                .then(|| std::fs::metadata(self.dir.join(super::annotated::FILE_NAME)).ok())
                .flatten()
                .map(|m| m.len()),
        };
        publish(
            &self.dir,
            &self.staging,
            report,
            &self.frames,
            &shown,
            self.world.as_ref(),
        )?;
        self.finished = true;
        let _ = std::fs::remove_dir_all(&self.staging);
        if report.header.shard.is_some() {
            // What `report merge` needs to make the whole run's page.
            let (report_sha256, _) = super::scan::sha256_file(report.path)?;
            let o = &self.options;
            let material = super::page_material::Material {
                report_sha256,
                problem_frames: o.problem_frames,
                obstacle_frames: o.obstacle_frames,
                other_frames: o.other_frames,
                all_overlays: o.all_overlays,
                kept: shown.kept.iter().copied().collect(),
                thumbs: shown.thumbs.iter().copied().collect(),
                overlays: shown.overlays.iter().copied().collect(),
            };
            super::page_material::write(&self.dir, &material)?;
        }
        Ok(())
    }
}

/// Write `dir/index.html`, the page of `report` and its `frames` showing
/// `shown`, once the images staged in `staging` (`thumbs/`, `frames/`)
/// have replaced the previous ones.
pub(super) fn publish(
    dir: &Path,
    staging: &Path,
    report: &WrittenReport,
    frames: &PageFrames,
    shown: &Shown,
    world: Option<&crate::world::World>,
) -> std::io::Result<()> {
    // The plan view needs the world the run used (a merged page has none).
    let map = world.map(|w| {
        let listed = &shown.kept;
        let link = |i: u64| {
            if listed.contains(&i) {
                Some(format!("#frame-{i}"))
            } else {
                shown.overlays.contains(&i).then(|| overlay_name(i))
            }
        };
        crate::map::plan::html_section(&frames.plan, report.map, w, &link)
    });
    let page = page(report, frames, shown, map.as_deref())?;
    let old = swap_in(dir, staging)?;
    crate::output::write_atomic(&dir.join("index.html"), page.as_bytes())?;
    for d in &old {
        let _ = std::fs::remove_dir_all(d);
        crate::output::release_temporary(d);
    }
    Ok(())
}

/// Which frames the page lists and which images exist.
pub(super) struct Shown<'a> {
    pub(crate) thumbs: &'a BTreeSet<u64>,
    pub(crate) overlays: &'a BTreeSet<u64>,
    pub(crate) kept: BTreeSet<u64>,
    /// The size of `annotated.mcap` when this run wrote one.
    pub(crate) annotated_bytes: Option<u64>,
}

/// What the page shows of a run's frames, gathered from their records one
/// at a time as the run (or the merge) writes them: the frames the page
/// lists (those [`PageSample`] keeps) with their records, each plot's
/// points (thinned as they come), the counts by range band, the first
/// reason of each skip code, and the plan view's path and truth boxes. Its
/// size is bounded, whatever the run's length.
pub(super) struct PageFrames {
    sample: PageSample,
    /// Frames in the report.
    frames: u64,
    /// The records of the frames the page lists, by index.
    listed: BTreeMap<u64, FrameRecord>,
    /// The earliest frame's log time: the plots' time axis starts there.
    t0: Option<u64>,
    /// Each skip code's first reason and frame.
    reasons: BTreeMap<String, (String, u64)>,
    /// Obstacle ranges and shifts by log time; obstacles and the pose
    /// refinement's corrections (forward, lateral, heading) by frame.
    ranges: Points<u64>,
    shifts: Points<u64>,
    counts: Points<f64>,
    refinement: [Points<f64>; 3],
    /// The matches' signed errors (range, width, height) against the true range.
    errors: [Points<f64>; 3],
    bands: Vec<Band>,
    /// The plan view's path and truth boxes.
    plan: crate::map::plan::PlanFrames,
}

/// A plot's points as they come, at most [`2 * MOST_POINTS`](MOST_POINTS):
/// over that, every second one kept is let go (and the stride doubles), so
/// what is kept stays spread evenly over the whole run.
struct Points<X> {
    stride: u64,
    seen: u64,
    /// (position among the points offered, the point).
    kept: Vec<(u64, (X, f64))>,
}

impl<X: Copy> Points<X> {
    fn new() -> Points<X> {
        Points {
            stride: 1,
            seen: 0,
            kept: Vec::new(),
        }
    }

    fn push(&mut self, x: X, y: f64) {
        let n = self.seen;
        self.seen += 1;
        if !n.is_multiple_of(self.stride) {
            return;
        }
        self.kept.push((n, (x, y)));
        if self.kept.len() > 2 * MOST_POINTS {
            self.stride *= 2;
            let stride = self.stride;
            self.kept.retain(|&(n, _)| n.is_multiple_of(stride));
        }
    }

    fn points(&self, x: impl Fn(X) -> f64) -> Vec<(f64, f64)> {
        self.kept.iter().map(|&(_, (a, y))| (x(a), y)).collect()
    }
}

impl PageFrames {
    pub(super) fn new(options: &HtmlOptions) -> PageFrames {
        PageFrames {
            sample: PageSample::new(options),
            frames: 0,
            listed: BTreeMap::new(),
            t0: None,
            reasons: BTreeMap::new(),
            ranges: Points::new(),
            shifts: Points::new(),
            counts: Points::new(),
            refinement: [Points::new(), Points::new(), Points::new()],
            errors: [Points::new(), Points::new(), Points::new()],
            bands: BANDS
                .iter()
                .map(|_| Band {
                    boxes: 0,
                    found: 0,
                    detections: 0,
                    right: 0,
                })
                .collect(),
            plan: crate::map::plan::PlanFrames::default(),
        }
    }

    /// Offer the report's next frame: whether the page lists it, and the
    /// frames it no longer lists.
    pub(super) fn offer(&mut self, record: &FrameRecord) -> (bool, Vec<u64>) {
        let (keep, dropped) = self.sample.offer(kind_of(record), record.index);
        for i in &dropped {
            self.listed.remove(i);
        }
        if keep {
            let mut listed = record.clone();
            // What the map made frame by frame is not on the page.
            if let FrameOutcome::Processed(p) = &mut listed.outcome {
                p.map_update = Vec::new();
            }
            self.listed.insert(record.index, listed);
        }
        self.add(record);
        (keep, dropped)
    }

    /// The frames the page lists.
    pub(super) fn kept(&self) -> BTreeSet<u64> {
        self.sample.kept()
    }

    /// Seconds from the earliest frame to `stamp_ns`.
    fn seconds(&self, stamp_ns: u64) -> f64 {
        stamp_ns.saturating_sub(self.t0.unwrap_or(0)) as f64 / 1e9
    }

    /// Count `f` into the plots, the bands, the skip reasons and the plan.
    fn add(&mut self, f: &FrameRecord) {
        self.frames += 1;
        self.t0 = Some(self.t0.map_or(f.stamp_ns, |t| t.min(f.stamp_ns)));
        let obstacles = obstacles_of(f);
        match &f.outcome {
            FrameOutcome::Skipped { skipped: s } => {
                self.reasons
                    .entry(s.code.clone())
                    .or_insert((s.reason.clone(), f.index));
            }
            FrameOutcome::Processed(p) => {
                for o in obstacles {
                    self.ranges.push(f.stamp_ns, o.item.range_m);
                }
                if let Some(s) = p.avoidance.shift_m {
                    self.shifts.push(f.stamp_ns, s);
                }
                self.counts.push(f.index as f64, obstacles.len() as f64);
                if let Some(r) = &p.pose_refinement {
                    let i = f.index as f64;
                    self.refinement[0].push(i, 100.0 * r.correction.x);
                    self.refinement[1].push(i, 100.0 * r.correction.y);
                    self.refinement[2].push(i, r.correction.theta_deg());
                }
            }
        }
        if let Some(t) = &f.truth {
            self.add_truth(t, obstacles);
        }
        let boxes = f.truth.as_ref().map_or(&[][..], |t| &t.boxes[..]);
        self.plan.add(f.stamp_ns, pose_used(f), boxes);
    }

    /// Count a frame's `obstacles` against its truth `t` into the bands and
    /// the error plots.
    fn add_truth(
        &mut self,
        t: &FrameScore,
        obstacles: &[crate::map::Tracked<crate::detect::Obstacle>],
    ) {
        for (k, tb) in t.boxes.iter().enumerate() {
            if let Some(i) = band_of(tb.range_m) {
                self.bands[i].boxes += 1;
                if t.matches.iter().any(|m| m.truth == k) {
                    self.bands[i].found += 1;
                }
            }
        }
        for (k, o) in obstacles.iter().enumerate() {
            if let Some(i) = band_of(o.item.range_m) {
                self.bands[i].detections += 1;
                if t.matches.iter().any(|m| m.obstacle == k) {
                    self.bands[i].right += 1;
                }
            }
        }
        for m in &t.matches {
            let (Some(b), Some(o)) = (t.boxes.get(m.truth), obstacles.get(m.obstacle)) else {
                continue;
            };
            let o = &o.item;
            self.errors[0].push(b.range_m, 100.0 * (o.range_m - b.range_m) / b.range_m);
            self.errors[1].push(b.range_m, 100.0 * (o.width_m - b.width_m));
            self.errors[2].push(b.range_m, 100.0 * (o.height_m - b.height_m));
        }
    }
}

/// The robot pose a frame was processed at, for the plan's path: the
/// refined one where refinement was accepted, else the logged one; `None`
/// for a skipped frame.
fn pose_used(f: &FrameRecord) -> Option<crate::frames::Pose2> {
    match &f.outcome {
        FrameOutcome::Processed(p) => Some(match &p.pose_refinement {
            Some(r) if r.accepted => r.robot_pose,
            _ => p.robot_pose,
        }),
        FrameOutcome::Skipped { .. } => None,
    }
}

/// A frame's obstacles (none for a skipped frame).
fn obstacles_of(f: &FrameRecord) -> &[crate::map::Tracked<crate::detect::Obstacle>] {
    match &f.outcome {
        FrameOutcome::Processed(p) => &p.obstacles,
        FrameOutcome::Skipped { .. } => &[],
    }
}

/// Text made safe for HTML, in elements and in quoted attributes.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em;color:#222;max-width:1240px}\
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 7px;text-align:left;vertical-align:top}\
th{background:#f0f0f0}td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\
code{font-size:.85em;word-break:break-all}.plots{display:flex;flex-wrap:wrap;gap:12px}\
figure{margin:0}.bad{background:#fde2e2}.skip{background:#fff2cc}.warn{color:#a00;font-weight:bold}\
img{display:block}small{color:#666}";

/// Range bands of the score by range, metres: `[from, to)`.
const BANDS: [(f64, f64); 5] = [
    (0.0, 4.0),
    (4.0, 6.0),
    (6.0, 8.0),
    (8.0, 10.0),
    (10.0, f64::INFINITY),
];

fn band_name(b: (f64, f64)) -> String {
    if b.1.is_finite() {
        format!("{}-{} m", b.0, b.1)
    } else {
        format!(">{} m", b.0)
    }
}

fn band_of(range_m: f64) -> Option<usize> {
    BANDS.iter().position(|&(a, b)| range_m >= a && range_m < b)
}

/// The page of `report` and its `frames` (with the plan view's section
/// `map`, when there is one).
fn page(
    report: &WrittenReport,
    frames: &PageFrames,
    shown: &Shown,
    map: Option<&str>,
) -> Result<String, HtmlError> {
    let mut h = String::new();
    page_head(&mut h, report);
    inputs_and_settings(&mut h, report, shown);
    summary(&mut h, report);
    skip_reasons(&mut h, frames);
    input_problems(&mut h, report.problems);
    h.push_str("<h2>Over the run</h2>\n<div class=\"plots\">\n");
    for (id, svg) in plots(frames, report.score.is_some())? {
        let _ = writeln!(h, "<figure class=\"plot\" id=\"plot-{id}\">{svg}</figure>");
    }
    h.push_str("</div>\n");
    if report.score.is_some() {
        h.push_str(&band_table(frames));
    }
    if let Some(m) = map {
        h.push_str(m);
    }
    frame_table(&mut h, frames, shown);
    // Optional: the page works without it. It tells a test (and a reader of
    // the DOM) whether every thumbnail loaded.
    h.push_str("<script>window.addEventListener('load',function(){var im=document.images,ok=0;for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)ok++;}document.body.setAttribute('data-images',im.length);document.body.setAttribute('data-images-loaded',ok);});</script>\n");
    h.push_str("</body></html>\n");
    Ok(h)
}

/// The page's head, its title (the manifest or the log) and whether the
/// report is of an interrupted run or of one shard.
fn page_head(h: &mut String, r: &WrittenReport) {
    let inputs = &r.header.inputs;
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
<title>modelsight run: {title}</title><style>{STYLE}</style></head>\n<body>\n<h1>modelsight run: {title}</h1>\n",
        title = escape(
            &inputs
                .iter()
                .find(|i| i.role == "manifest")
                .or_else(|| inputs.iter().find(|i| i.role == "mcap"))
                .map_or("run".to_string(), |i| i.file.clone())
        )
    );
    if !r.complete {
        h.push_str("<p class=\"warn\" id=\"incomplete\">The run was interrupted: this report covers only the frames done.</p>\n");
    }
    if let Some(s) = r.header.shard {
        let what = match s.by {
            super::spec::ShardBy::Frame => "frames whose index",
            super::spec::ShardBy::File => "the logs whose position in the run's list",
        };
        let _ = writeln!(
            h,
            "<p class=\"warn\">Shard {} of {} ({what} modulo {} is {}).</p>",
            s.index, s.count, s.count, s.index
        );
    }
}

/// The input files with their hashes (and the annotated log written
/// beside the page), and the run's settings.
fn inputs_and_settings(h: &mut String, r: &WrittenReport, shown: &Shown) {
    h.push_str("<h2>Inputs</h2>\n<table id=\"inputs\"><tr><th>role</th><th>file</th><th>sha256</th><th>bytes</th></tr>\n");
    for i in &r.header.inputs {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td><code>{}</code></td><td class=\"n\">{}</td></tr>",
            escape(&i.role),
            escape(&i.file),
            escape(&i.sha256),
            i.bytes
        );
    }
    if let Some(n) = shown.annotated_bytes {
        let _ = writeln!(
            h,
            "<tr><td>output</td><td><a href=\"{f}\">{f}</a> (for Foxglove)</td><td></td><td class=\"n\" id=\"annotated-bytes\">{n}</td></tr>",
            f = super::annotated::FILE_NAME
        );
    }
    let s = &r.header.settings;
    let opt_s = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v} s"));
    let _ = writeln!(
        h,
        "</table>\n<table id=\"settings\"><tr><th>tool</th><td>{}</td></tr>\
<tr><th>image topic</th><td>{}</td></tr><tr><th>pose topic</th><td>{} ({} frame)</td></tr>\
<tr><th>max pose gap</th><td>{} ms</td></tr><tr><th>window</th><td>{} to {}</td></tr>\
<tr><th>stride</th><td>{}</td></tr><tr><th>clearance</th><td>{} m</td></tr>\
<tr><th>pose refinement</th><td>{}</td></tr><tr><th>isolation</th><td>{}</td></tr>\
<tr><th>ground truth topic</th><td>{}</td></tr></table>",
        escape(&r.header.tool),
        escape(&s.image_topic),
        escape(&s.pose_topic),
        escape(&s.pose_frame),
        s.max_pose_gap_ms,
        opt_s(s.window_from_s),
        opt_s(s.window_to_s),
        s.stride,
        s.clearance_m,
        if s.refine { "on" } else { "off" },
        escape(&s.method),
        escape(&s.truth_topic),
    );
}

/// The totals and the score, each value with its id, and the matching rule.
fn summary(h: &mut String, r: &WrittenReport) {
    let t = r.totals;
    h.push_str("<h2>Summary</h2>\n<table id=\"summary\">\n");
    let mut row = |label: &str, key: &str, value: String| {
        let _ = writeln!(
            h,
            "<tr><th>{}</th><td class=\"n\" id=\"{}\" data-value=\"{}\">{}</td></tr>",
            escape(label),
            escape(key),
            escape(&value),
            escape(&value)
        );
    };
    row("frames read", "total-frames", t.frames.to_string());
    row("processed", "total-processed", t.processed.to_string());
    row("skipped", "total-skipped", t.skipped.to_string());
    for (code, n) in &t.skipped_by_code {
        row(
            &format!("skipped: {code}"),
            &format!("skipped-{code}"),
            n.to_string(),
        );
    }
    row("obstacles", "total-obstacles", t.obstacles.to_string());
    row(
        "obstacles not avoided",
        "total-not_avoided",
        t.not_avoided.to_string(),
    );
    row("unranged boxes", "total-unranged", t.unranged.to_string());
    for (d, n) in &t.decisions {
        row(
            &format!("decision: {d}"),
            &format!("decision-{d}"),
            n.to_string(),
        );
    }
    row("problems", "total-problems", r.problems.len().to_string());
    if let Some(sc) = r.score {
        row(
            "frames with ground truth",
            "score-frames_with_truth",
            sc.frames_with_truth.to_string(),
        );
        row(
            "truth boxes",
            "score-truth_boxes",
            sc.truth_boxes.to_string(),
        );
        row("detections", "score-detections", sc.detections.to_string());
        row("matched", "score-matched", sc.matched.to_string());
        row("recall", "score-recall", format!("{:.4}", sc.recall));
        row(
            "precision",
            "score-precision",
            format!("{:.4}", sc.precision),
        );
        if let Some(e) = &sc.range_error {
            row(
                "range error (median / p95 / max)",
                "score-range_error",
                format!(
                    "{:.2}% / {:.2}% / {:.2}%",
                    100.0 * e.median,
                    100.0 * e.p95,
                    100.0 * e.max
                ),
            );
        }
        if let Some(e) = &sc.size_error_m {
            row(
                "size error (median / p95 / max)",
                "score-size_error",
                format!(
                    "{:.1} / {:.1} / {:.1} cm",
                    100.0 * e.median,
                    100.0 * e.p95,
                    100.0 * e.max
                ),
            );
        }
    }
    h.push_str("</table>\n");
    if let Some(sc) = r.score {
        let _ = writeln!(
            h,
            "<p><small>Matching rule: {}.</small></p>",
            escape(sc.rule)
        );
    }
}

/// Why frames were skipped: the first reason given for each code.
fn skip_reasons(h: &mut String, frames: &PageFrames) {
    let reasons = &frames.reasons;
    if !reasons.is_empty() {
        h.push_str("<table id=\"skip-reasons\"><tr><th>skip code</th><th>first frame</th><th>reason</th></tr>\n");
        for (code, (reason, index)) in reasons {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td class=\"n\">{index}</td><td>{}</td></tr>",
                escape(code),
                escape(reason)
            );
        }
        h.push_str("</table>\n");
    }
}

/// The problems with the inputs, and the findings about the run.
fn input_problems(h: &mut String, problems: &[super::spec::Problem]) {
    if !problems.is_empty() {
        h.push_str("<h2>Problems with the inputs</h2>\n<table id=\"problems\"><tr><th>file</th><th>topic</th><th>log time (ns)</th><th>reason</th></tr>\n");
        for p in problems {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td><td>{}</td></tr>",
                escape(&p.file),
                escape(p.topic.as_deref().unwrap_or("-")),
                p.log_time.map_or("-".into(), |t| t.to_string()),
                escape(&p.reason)
            );
        }
        h.push_str("</table>\n");
    }
}

/// Recall and precision by range band: truth boxes by their true range,
/// detections by their measured range.
struct Band {
    boxes: u64,
    found: u64,
    detections: u64,
    right: u64,
}

fn ratio(a: u64, b: u64) -> Option<f64> {
    (b > 0).then(|| a as f64 / b as f64)
}

fn band_table(r: &PageFrames) -> String {
    let mut h = String::from(
        "<table id=\"bands\"><tr><th>range</th><th>truth boxes</th><th>recall</th><th>detections</th><th>precision</th></tr>\n",
    );
    let pct = |x: Option<f64>| x.map_or("-".into(), |x| format!("{:.1}%", 100.0 * x));
    for (b, range) in r.bands.iter().zip(BANDS) {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{} ({}/{})</td><td class=\"n\">{}</td><td class=\"n\">{} ({}/{})</td></tr>",
            band_name(range),
            b.boxes,
            pct(ratio(b.found, b.boxes)),
            b.found,
            b.boxes,
            b.detections,
            pct(ratio(b.right, b.detections)),
            b.right,
            b.detections
        );
    }
    h.push_str("</table>\n");
    h
}

/// How bad a frame is, for the frame table's order: misses, false
/// obstacles, skipped, then the rest.
fn severity(f: &FrameRecord) -> u8 {
    let t = f.truth.as_ref();
    if t.is_some_and(|t| !t.missed.is_empty()) {
        0
    } else if t.is_some_and(|t| !t.false_obstacles.is_empty()) {
        1
    } else if matches!(f.outcome, FrameOutcome::Skipped { .. }) {
        2
    } else {
        3
    }
}

fn frame_table(h: &mut String, r: &PageFrames, shown: &Shown) {
    let mut listed: Vec<&FrameRecord> = r.listed.values().collect();
    listed.sort_by_key(|f| (severity(f), f.index));
    let _ = writeln!(
        h,
        "<h2>Frames</h2>\n<p id=\"frames-shown\" data-shown=\"{}\" data-total=\"{}\">Showing {} of {} frames: those with misses, false obstacles or skips and those with obstacles (each up to a cap), and a sample of the rest; the worst first. Each thumbnail links to its full-size overlay (model lines amber, kept image lines magenta, obstacles red with range and size).</p>",
        listed.len(),
        r.frames,
        listed.len(),
        r.frames
    );
    h.push_str("<table id=\"frames\"><tr><th>overlay</th><th>frame</th><th>time</th><th>file</th><th>outcome</th><th>truth</th></tr>\n");
    for f in listed {
        let class = match severity(f) {
            0 | 1 => " class=\"bad\"",
            2 => " class=\"skip\"",
            _ => "",
        };
        let picture = if shown.thumbs.contains(&f.index) {
            let thumb = format!(
                "<img src=\"{}\" alt=\"frame {}\" width=\"{THUMB_WIDTH}\">",
                thumb_name(f.index),
                f.index
            );
            if shown.overlays.contains(&f.index) {
                format!("<a href=\"{}\">{thumb}</a>", overlay_name(f.index))
            } else {
                thumb
            }
        } else {
            "<small>no image</small>".into()
        };
        let outcome = match &f.outcome {
            FrameOutcome::Skipped { skipped: s } => format!(
                "skipped (<b>{}</b>): {}",
                escape(&s.code),
                escape(&s.reason)
            ),
            FrameOutcome::Processed(p) => {
                let mut o = if p.obstacles.is_empty() {
                    "no obstacle".to_string()
                } else {
                    p.obstacles
                        .iter()
                        .map(|o| {
                            let o = &o.item;
                            format!(
                                "{:.2} m, {:.2}&times;{:.2} m",
                                o.range_m, o.width_m, o.height_m
                            )
                        })
                        .collect::<Vec<_>>()
                        .join("<br>")
                };
                if !p.not_avoided.is_empty() {
                    let _ = write!(o, "<br>{} not avoided", p.not_avoided.len());
                }
                if let Some(d) = crate::report::json_name(&p.avoidance.decision) {
                    let _ = write!(o, "<br>decision: {}", escape(&d));
                }
                if let Some(s) = p.avoidance.shift_m.filter(|s| *s != 0.0) {
                    let _ = write!(o, ", shift {:+.2} m (left +)", s);
                }
                o
            }
        };
        let truth = match &f.truth {
            None => "-".to_string(),
            Some(t) => format!(
                "{} box(es), {} matched, {} missed, {} false",
                t.boxes.len(),
                t.matches.len(),
                t.missed.len(),
                t.false_obstacles.len()
            ),
        };
        let _ = writeln!(
            h,
            "<tr{class} id=\"frame-{}\"><td>{picture}</td><td class=\"n\">{}</td><td class=\"n\">{:.2} s</td><td>{}</td><td>{outcome}</td><td>{truth}</td></tr>",
            f.index,
            f.index,
            r.seconds(f.stamp_ns),
            escape(&f.file)
        );
    }
    h.push_str("</table>\n");
}

// Plots.

/// Most points drawn of one series: more are thinned evenly (a page of
/// 10,000 frames stays light; a plot cannot show more anyway).
const MOST_POINTS: usize = 2500;

fn thin(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    if points.len() <= MOST_POINTS {
        return points;
    }
    let step = points.len().div_ceil(MOST_POINTS);
    points.into_iter().step_by(step).collect()
}

#[derive(Clone, Copy, PartialEq)]
enum Mark {
    Line,
    Dots,
}

struct Series {
    name: &'static str,
    colour: plotters::style::RGBColor,
    mark: Mark,
    points: Vec<(f64, f64)>,
}

const PLOT_BLUE: plotters::style::RGBColor = plotters::style::RGBColor(31, 119, 180);
const PLOT_ORANGE: plotters::style::RGBColor = plotters::style::RGBColor(255, 127, 14);
const PLOT_GREEN: plotters::style::RGBColor = plotters::style::RGBColor(44, 160, 44);
const PLOT_RED: plotters::style::RGBColor = plotters::style::RGBColor(214, 39, 40);

/// Each plot's id and SVG (those against the truth when `scored`).
fn plots(r: &PageFrames, scored: bool) -> Result<Vec<(&'static str, String)>, HtmlError> {
    let secs = |t: u64| r.seconds(t);
    let same = |x: f64| x;
    let mut out = Vec::new();
    out.push((
        "range",
        chart(
            "Obstacle range over time",
            "time (s)",
            "range (m)",
            vec![Series {
                name: "obstacle",
                colour: PLOT_RED,
                mark: Mark::Dots,
                points: r.ranges.points(secs),
            }],
        )?,
    ));
    out.push((
        "shift",
        chart(
            "Lateral shift of the path over time",
            "time (s)",
            "shift (m, left +)",
            vec![Series {
                name: "shift",
                colour: PLOT_BLUE,
                mark: Mark::Line,
                points: r.shifts.points(secs),
            }],
        )?,
    ));
    out.push((
        "obstacles",
        chart(
            "Obstacles per frame",
            "frame",
            "obstacles",
            vec![Series {
                name: "obstacles",
                colour: PLOT_RED,
                mark: Mark::Line,
                points: r.counts.points(same),
            }],
        )?,
    ));
    let [forward, lateral, heading] = &r.refinement;
    out.push((
        "refinement",
        chart(
            "Pose refinement per frame",
            "frame",
            "correction (cm, deg)",
            vec![
                Series {
                    name: "forward (cm)",
                    colour: PLOT_BLUE,
                    mark: Mark::Line,
                    points: forward.points(same),
                },
                Series {
                    name: "lateral (cm)",
                    colour: PLOT_ORANGE,
                    mark: Mark::Line,
                    points: lateral.points(same),
                },
                Series {
                    name: "heading (deg)",
                    colour: PLOT_GREEN,
                    mark: Mark::Line,
                    points: heading.points(same),
                },
            ],
        )?,
    ));
    if scored {
        out.push(("bands", band_chart(&r.bands)?));
        let [range_err, width_err, height_err] = &r.errors;
        out.push((
            "range-error",
            chart(
                "Range error against true range",
                "true range (m)",
                "range error (%)",
                vec![Series {
                    name: "match",
                    colour: PLOT_BLUE,
                    mark: Mark::Dots,
                    points: range_err.points(same),
                }],
            )?,
        ));
        out.push((
            "size-error",
            chart(
                "Size error against true range",
                "true range (m)",
                "size error (cm)",
                vec![
                    Series {
                        name: "width",
                        colour: PLOT_ORANGE,
                        mark: Mark::Dots,
                        points: width_err.points(same),
                    },
                    Series {
                        name: "height",
                        colour: PLOT_GREEN,
                        mark: Mark::Dots,
                        points: height_err.points(same),
                    },
                ],
            )?,
        ));
    }
    Ok(out)
}

const PLOT_SIZE: (u32, u32) = (600, 300);

/// The range of `values` with a margin, never empty.
fn span(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    if hi - lo < 1e-9 {
        return (lo - 1.0)..(hi + 1.0);
    }
    let m = 0.05 * (hi - lo);
    (lo - m)..(hi + m)
}

fn plot_error(plot: &str) -> impl Fn(String) -> HtmlError + '_ {
    move |reason| HtmlError::Plot {
        plot: plot.into(),
        reason,
    }
}

fn chart(
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: Vec<Series>,
) -> Result<String, HtmlError> {
    use plotters::prelude::*;
    let series: Vec<Series> = series
        .into_iter()
        .map(|s| Series {
            points: thin(s.points),
            ..s
        })
        .collect();
    let all = || series.iter().flat_map(|s| s.points.iter());
    let xs = span(all().map(|p| p.0));
    let ys = span(all().map(|p| p.1));
    let empty = all().next().is_none();
    let mut svg = String::new();
    let drawn = (|| -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        let root = SVGBackend::with_string(&mut svg, PLOT_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let mut c = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(xs, ys)
            .map_err(e)?;
        c.configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .max_light_lines(1)
            .light_line_style(RGBColor(242, 242, 242))
            .draw()
            .map_err(e)?;
        if empty {
            root.draw(&Text::new(
                "nothing to plot",
                (PLOT_SIZE.0 as i32 / 2 - 50, PLOT_SIZE.1 as i32 / 2),
                ("sans-serif", 14)
                    .into_font()
                    .color(&RGBColor(120, 120, 120)),
            ))
            .map_err(e)?;
        }
        for s in &series {
            let colour = s.colour;
            let drawn = match s.mark {
                Mark::Line => {
                    // Few points: each marked, so that a single one shows.
                    if s.points.len() < 100 {
                        c.draw_series(s.points.iter().map(|&p| Circle::new(p, 2, colour.filled())))
                            .map_err(e)?;
                    }
                    c.draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        colour.stroke_width(2),
                    ))
                    .map_err(e)?
                }
                Mark::Dots => c
                    .draw_series(
                        s.points
                            .iter()
                            .map(|&p| Circle::new(p, 3, colour.mix(0.7).filled())),
                    )
                    .map_err(e)?,
            };
            let mark = s.mark;
            drawn.label(s.name).legend(move |(x, y)| {
                if mark == Mark::Line {
                    PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)).into_dyn()
                } else {
                    Circle::new((x + 8, y), 3, colour.filled()).into_dyn()
                }
            });
        }
        if series.len() > 1 {
            c.configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(e)?;
        }
        root.present().map_err(e)?;
        Ok(())
    })();
    drawn.map_err(plot_error(title))?;
    Ok(svg)
}

/// Recall and precision by range band, as bars.
fn band_chart(bands: &[Band]) -> Result<String, HtmlError> {
    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let title = "Recall and precision by range band";
    let n = bands.len() as f64;
    let mut svg = String::new();
    let drawn = (|| -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        let root = SVGBackend::with_string(&mut svg, PLOT_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let mut c = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(10)
            .y_label_area_size(56)
            // Below zero: room for the band names inside the plot.
            .build_cartesian_2d(0.0..n, -0.12..1.3)
            .map_err(e)?;
        c.configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("fraction")
            .y_label_formatter(&|y| {
                // The margins below 0 and above 100% are room for text, not values.
                if *y < -1e-9 || *y > 1.0 + 1e-9 {
                    String::new()
                } else {
                    format!("{:.0}%", 100.0 * y)
                }
            })
            .max_light_lines(1)
            .light_line_style(RGBColor(242, 242, 242))
            .draw()
            .map_err(e)?;
        let centred = |size: u32| {
            TextStyle::from(("sans-serif", size).into_font())
                .pos(Pos::new(HPos::Center, VPos::Center))
        };
        for (k, (b, range)) in bands.iter().zip(BANDS).enumerate() {
            let x = k as f64;
            for (value, colour, from, to) in [
                (ratio(b.found, b.boxes), PLOT_BLUE, 0.12, 0.48),
                (ratio(b.right, b.detections), PLOT_ORANGE, 0.52, 0.88),
            ] {
                match value {
                    Some(v) => {
                        c.draw_series(std::iter::once(Rectangle::new(
                            [(x + from, 0.0), (x + to, v)],
                            colour.filled(),
                        )))
                        .map_err(e)?;
                        c.plotting_area()
                            .draw(&Text::new(
                                format!("{:.0}%", 100.0 * v),
                                (x + 0.5 * (from + to), v + 0.05),
                                centred(11),
                            ))
                            .map_err(e)?;
                    }
                    None => {
                        c.plotting_area()
                            .draw(&Text::new("-", (x + 0.5 * (from + to), 0.05), centred(11)))
                            .map_err(e)?;
                    }
                }
            }
            c.plotting_area()
                .draw(&Text::new(band_name(range), (x + 0.5, -0.06), centred(12)))
                .map_err(e)?;
        }
        for (name, colour) in [("recall", PLOT_BLUE), ("precision", PLOT_ORANGE)] {
            c.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(e)?
                .label(name)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.filled())
                });
        }
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    })();
    drawn.map_err(plot_error(title))?;
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escape_covers_markup_and_quotes() {
        assert_eq!(
            escape("a<script>&\"'</script>"),
            "a&lt;script&gt;&amp;&quot;&#39;&lt;/script&gt;"
        );
    }

    #[test]
    fn a_sampler_keeps_at_most_its_cap_spread_over_the_frames() {
        let mut s = Sampler::new(10);
        let mut kept = BTreeSet::new();
        for i in 0..1000u64 {
            let (k, dropped) = s.offer(i);
            if k {
                kept.insert(i);
            }
            for d in dropped {
                assert!(kept.remove(&d));
            }
        }
        assert!(kept.len() <= 10 && kept.len() >= 3, "{kept:?}");
        // Over the whole run, not its start.
        assert!(*kept.first().unwrap() < 400, "{kept:?}");
        assert!(*kept.last().unwrap() >= 600, "{kept:?}");
        let again: BTreeSet<u64> = s.kept.iter().map(|&(_, i)| i).collect();
        assert_eq!(kept, again);
        // What is kept is every frame at the final floor or above: the
        // same whatever order the frames came in.
        let mut backwards = Sampler::new(10);
        for i in (0..1000u64).rev() {
            backwards.offer(i);
        }
        let other: BTreeSet<u64> = backwards.kept.iter().map(|&(_, i)| i).collect();
        assert_eq!(kept, other);
    }

    #[test]
    fn a_shard_keeps_every_frame_of_its_own_the_whole_run_keeps() {
        // Kinds spread unevenly (problems in bursts), shards by index
        // modulo 3 and by blocks of the run (as whole files would be).
        let kind = |i: u64| match i % 97 {
            0..=20 => 0,
            21..=60 => 1,
            _ => 2,
        };
        let options = HtmlOptions {
            problem_frames: 40,
            obstacle_frames: 25,
            other_frames: 10,
            ..HtmlOptions::default()
        };
        let n = 5_000u64;
        let mut whole = PageSample::new(&options);
        for i in 0..n {
            whole.offer(kind(i), i);
        }
        let whole = whole.kept();
        assert!(whole.len() > 30 && whole.len() <= 75, "{}", whole.len());
        let modulo = |s: u64| move |i: u64| i % 3 == s;
        let blocks = |s: u64| move |i: u64| i * 3 / n == s;
        for s in 0..3u64 {
            for takes in [
                Box::new(modulo(s)) as Box<dyn Fn(u64) -> bool>,
                Box::new(blocks(s)),
            ] {
                let mut shard = PageSample::new(&options);
                for i in (0..n).filter(|&i| takes(i)) {
                    shard.offer(kind(i), i);
                }
                let shard = shard.kept();
                let missing: Vec<u64> = whole
                    .iter()
                    .copied()
                    .filter(|&i| takes(i) && !shard.contains(&i))
                    .collect();
                assert!(missing.is_empty(), "shard {s}: {missing:?}");
            }
        }
    }

    /// Frame `i` of a long run, as the run holds its record: an obstacle
    /// matched to its truth box, every tenth frame with a miss.
    fn long_frame(i: u64) -> FrameRecord {
        let r = 4.0 + (i % 50) as f64 / 10.0;
        // Each frame's truth names its box, which a person walks past
        // (drawn where frames saw him, so thinned on the plan).
        let square = |x: f64, y: f64| {
            serde_json::json!([{"x": x, "y": y}, {"x": x + 0.4, "y": y},
                {"x": x + 0.4, "y": y + 0.4}, {"x": x, "y": y + 0.4}])
        };
        let b = serde_json::json!({"range_m": r, "lateral_left_m": 0.2,
            "lateral_right_m": -0.2, "width_m": 0.4, "height_m": 0.3,
            "id": format!("box{}", i / 1000), "footprint_m": square(r, -0.2)});
        let walker = serde_json::json!({"range_m": 2.0, "lateral_left_m": 0.2,
            "lateral_right_m": -0.2, "width_m": 0.4, "height_m": 1.7,
            "id": "walker", "moving": true, "footprint_m": square(2.0, i as f64 * 0.01)});
        let pose = serde_json::json!({"x": i as f64 * 0.04, "y": 0.0, "theta_deg": 0.0});
        let edges =
            serde_json::json!({"left": 100.0, "right": 200.0, "top": 100.0, "bottom": 200.0});
        let mut pixel_box = edges.clone();
        pixel_box.as_object_mut().unwrap().extend(
            serde_json::json!({"left_line": null, "right_line": null, "partial": false,
                "bottom_line": null, "top_line": null, "base": {"from": "spanning_line"},
                "base_at_sides": null})
            .as_object()
            .unwrap()
            .clone(),
        );
        let mut obstacle = serde_json::json!({"range_m": r * 1.01, "width_m": 0.41,
            "height_m": 0.3, "lateral_left_m": 0.2, "lateral_right_m": -0.2,
            "beyond_trusted_range": false, "box": pixel_box, "track": null});
        obstacle
            .as_object_mut()
            .unwrap()
            .extend(edges.as_object().unwrap().clone());
        serde_json::from_value(serde_json::json!({
            "index": i, "file": "long.mcap", "topic": "/i",
            "stamp_ns": 1_000_000_000 + i * 100_000_000,
            "pose": {"frame": "robot", "x": i as f64 * 0.04, "y": 0.0, "theta_deg": 0.0},
            "robot_pose": pose,
            "pose_refinement": {"pose": {"frame": "robot", "x": i as f64 * 0.04, "y": 0.0,
                    "theta_deg": 0.0}, "robot_pose": pose,
                "forward_m": 0.01, "lateral_m": -0.01, "theta_deg": 0.1,
                "agreement_given": 1.0, "agreement_refined": 1.0, "lines_scored": 10,
                "iterations": 1, "lines_matched": 10, "held": [], "accepted": true},
            "trust": {"lines_scored": 10, "explained": 1.0, "noise_sigma": 0.5, "unknown": null},
            "obstacles": [obstacle], "not_avoided": [], "unranged": [],
            "clearance_m": 0.5, "cases": [], "decision": "shift", "shift_m": 0.1,
            "message": "", "mml": [], "new_path": null,
            "truth": {"boxes": if i.is_multiple_of(10) { vec![b.clone(), b, walker] } else { vec![b, walker] },
                "matches": [{"truth": 0, "obstacle": 0, "range_error": 0.01,
                    "width_error_m": 0.01, "height_error_m": 0.0}],
                "missed": if i.is_multiple_of(10) { vec![1] } else { vec![] },
                "false_obstacles": []}
        }))
        .unwrap()
    }

    /// A run's `n` frames as the page gathers them.
    fn gathered(n: u64) -> PageFrames {
        let mut frames = PageFrames::new(&HtmlOptions::default());
        for i in 0..n {
            frames.offer(&long_frame(i));
        }
        frames
    }

    #[test]
    fn the_plan_path_takes_the_pose_each_frame_used() {
        let mut f = long_frame(3);
        let FrameOutcome::Processed(p) = &mut f.outcome else {
            unreachable!()
        };
        let refinement = p.pose_refinement.as_mut().unwrap();
        refinement.robot_pose.x = 9.0;
        // Accepted: the refined pose; refused: the logged one.
        assert_eq!(pose_used(&f).map(|p| p.x), Some(9.0));
        let FrameOutcome::Processed(p) = &mut f.outcome else {
            unreachable!()
        };
        p.pose_refinement.as_mut().unwrap().accepted = false;
        assert_eq!(pose_used(&f).map(|p| p.x), Some(0.12));
        let FrameOutcome::Processed(p) = &mut f.outcome else {
            unreachable!()
        };
        p.pose_refinement = None;
        assert_eq!(pose_used(&f).map(|p| p.x), Some(0.12));
        f.outcome = FrameOutcome::Skipped {
            skipped: super::super::report::Skip {
                code: "no_pose".into(),
                reason: "none".into(),
            },
        };
        assert_eq!(pose_used(&f), None);
    }

    #[test]
    fn a_page_of_ten_thousand_frames_stays_small() {
        let frames = gathered(10_000);
        let kept = frames.kept();
        assert!(kept.len() <= 600 && kept.len() > 200, "{}", kept.len());
        assert_eq!(frames.listed.keys().copied().collect::<BTreeSet<_>>(), kept);
        let header: super::super::report::ReportHeader =
            serde_json::from_value(serde_json::json!({
                "tool": "modelsight test", "inputs": [],
                "settings": {"image_topic": "/i", "pose_topic": "/p", "pose_frame": "robot",
                    "max_pose_gap_ms": 100.0, "window_from_s": null, "window_to_s": null,
                    "stride": 1, "clearance_m": 0.5, "refine": true, "method": "multi_object",
                    "truth_topic": "/ground_truth"}
            }))
            .unwrap();
        let totals = super::super::report::Totals {
            frames: 10_000,
            processed: 10_000,
            obstacles: 10_000,
            ..Default::default()
        };
        let spread = crate::report::Spread {
            median: 0.01,
            p95: 0.01,
            max: 0.01,
        };
        let score = super::super::score::RunScore {
            rule: "r",
            frames_with_truth: 10_000,
            truth_boxes: 11_000,
            detections: 10_000,
            matched: 10_000,
            matched_near: 0,
            recall: 0.9,
            precision: 1.0,
            range_error: Some(spread),
            size_error_m: Some(spread),
            map: None,
        };
        let report = WrittenReport {
            path: Path::new("report.json"),
            header: &header,
            problems: &[],
            totals: &totals,
            score: Some(&score),
            map: &[],
            complete: true,
        };
        let page = page(
            &report,
            &frames,
            &Shown {
                thumbs: &kept,
                overlays: &kept,
                kept: kept.clone(),
                annotated_bytes: None,
            },
            None,
        )
        .unwrap();
        assert!(page.len() < 2_000_000, "{} bytes", page.len());
        assert!(page.contains(&format!("Showing {} of 10000 frames", kept.len())));
        // The worst first: a frame with a miss heads the table.
        let first = page.find("id=\"frame-").unwrap() + "id=\"frame-".len();
        let index: u64 = page[first..]
            .split('"')
            .next()
            .and_then(|i| i.parse().ok())
            .unwrap();
        assert_eq!(index % 10, 0, "frame {index} heads the table");
    }

    #[test]
    fn what_the_page_holds_of_a_report_is_bounded_whatever_its_length() {
        // Five times the frames: no more listed or plotted.
        let mut sizes = Vec::new();
        let mut plans = Vec::new();
        for n in [6_000u64, 30_000] {
            let r = gathered(n);
            assert_eq!(r.frames, n);
            sizes.push((r.listed.len(), r.ranges.kept.len(), r.errors[0].kept.len()));
            // The plan: the path and the walker's outlines thinned, each
            // static box once (one named for every thousand frames here).
            let (path, outlines) = r.plan.held();
            assert!(
                path <= crate::map::plan::PATH_POINTS_MAX
                    && outlines
                        <= crate::map::plan::MOVING_OUTLINES_MAX + (n as usize).div_ceil(1000),
                "{n}: {path}, {outlines}"
            );
            plans.push(path);
            // Spread over the whole run: the last range point is near its end.
            let last = r.ranges.points(|t| r.seconds(t)).last().unwrap().0;
            assert!(last > 0.99 * (n - 1) as f64 / 10.0, "{last}");
        }
        for (listed, ranges, errors) in &sizes {
            assert!(*listed <= 600, "{sizes:?}");
            assert!(
                *ranges <= 2 * MOST_POINTS && *errors <= 2 * MOST_POINTS,
                "{sizes:?}"
            );
        }
        assert!(sizes[1].1 > MOST_POINTS, "{sizes:?}");
        assert!(
            plans
                .iter()
                .all(|&p| p > crate::map::plan::PATH_POINTS_MAX / 2),
            "{plans:?}"
        );
    }
}
