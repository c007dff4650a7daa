//! `DIR/annotated.mcap`: a run as Foxglove opens it, with no layout work
//! beyond choosing panels (issue 9).
//!
//! For every frame the run gave the sinks, at the image's log time:
//!
//! - the image message exactly as logged (same topic, schema, encodings and
//!   bytes), so the Image panel shows what the robot saw;
//! - `ANNOTATIONS_TOPIC`, `foxglove.ImageAnnotations` in the image's
//!   pixels: the model lines, the image lines kept as obstacle outline
//!   candidates, each obstacle's box with its range and size, obstacles left
//!   out of avoidance and unranged boxes; a skipped frame gets its reason;
//! - `SCENE_TOPIC`, `foxglove.SceneUpdate`: each obstacle as a cube in
//!   `BASE_FRAME`, and the shifted path when the decision is to shift
//!   (every update first deletes the previous frame's entities);
//! - `MAP_TOPIC`, `foxglove.SceneUpdate`: the map's tracks in
//!   `MAP_FRAME`, fixed in the world while the robot drives: each track a
//!   frame touched, as it stands after that frame (entity `track/ID`: its
//!   footprint as a box coloured by status, its 95% ellipse as a flat
//!   cylinder, a label), and every track as the run ends at the last frame's
//!   log time (from the report's `map`);
//! - `POSE_TOPIC`, `foxglove.PoseInFrame`: the pose the frame was
//!   processed at (the refined one when refinement was accepted, else the
//!   logged one) in `MAP_FRAME`, the robot's global frame;
//! - `TRANSFORMS_TOPIC`, `foxglove.FrameTransform`: `map -> base_link`
//!   from that pose and `base_link -> camera` from the camera's mounting,
//!   repeated every frame so that seeking anywhere finds both.
//!
//! The file is written to a temporary file beside it and renamed when the
//! run finishes: it appears whole or not at all. The same inputs give the
//! same bytes: the writer's library field has no version, zstd runs on one
//! thread, channels are added in a fixed order (the images' as they first
//! appear, which is log order), and every timestamp is a log time.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use foxglove::Encode;
use foxglove::messages as fg;
use nalgebra::{Rotation3, UnitQuaternion};

use super::report::{FrameOutcome, FrameRecord, ProcessedFrame};
use super::sink::{FrameDetail, FramePrep, FrameSink, Prepared};
use crate::camera::Camera;
use crate::detect::{Decision, Detections, Obstacle};
use crate::output::AtomicFile;
use crate::pixel::Pixel;
use crate::record::RawMessage;

/// The file's name in the run's directory.
pub const FILE_NAME: &str = "annotated.mcap";
/// `foxglove.ImageAnnotations`, in the image's pixels.
pub(crate) const ANNOTATIONS_TOPIC: &str = "/modelsight/annotations";
/// `foxglove.SceneUpdate`: obstacles and the shifted path, in [`BASE_FRAME`].
pub(crate) const SCENE_TOPIC: &str = "/modelsight/scene";
/// `foxglove.SceneUpdate`: the map's tracks, in [`MAP_FRAME`].
pub(crate) const MAP_TOPIC: &str = "/modelsight/map";
/// `foxglove.PoseInFrame`: the pose used, in [`MAP_FRAME`].
pub(crate) const POSE_TOPIC: &str = "/modelsight/pose";
/// `foxglove.FrameTransform`: `map -> base_link`, `base_link -> camera`.
pub(crate) const TRANSFORMS_TOPIC: &str = "/modelsight/transforms";
/// The robot's global frame (metres, REP 103), the poses' frame.
pub(crate) const MAP_FRAME: &str = "map";
/// The robot's body frame: x forward, y left, z up, origin on the floor.
pub(crate) const BASE_FRAME: &str = "base_link";
/// The camera's optical frame (z forward, x right, y down), what
/// `modelsight synth` names its images' `frame_id`.
pub(crate) const CAMERA_FRAME: &str = "camera";

/// Obstacles are measured on their front face only; the cube drawn for one
/// is this deep behind that face (a slab marking the face, not a guess at
/// the box's depth).
pub(crate) const OBSTACLE_DEPTH_M: f64 = 0.05;
/// How far ahead of the farthest obstacle the shifted path is drawn, metres.
const PATH_BEYOND_M: f64 = 1.0;

/// Why the annotated file cannot be started.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum AnnotatedError {
    /// The file cannot be created or written.
    #[error("cannot write {file}: {source}")]
    #[diagnostic(code(run::annotated))]
    Create {
        /// The annotated log's path.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The MCAP writer failed.
    #[error("cannot write {file}: {reason}")]
    #[diagnostic(code(run::annotated))]
    Mcap {
        /// The annotated log's path.
        file: String,
        /// Why.
        reason: String,
    },
}

/// The annotated MCAP's sink for [`super::execute_with`]: it writes
/// `dir/`[`FILE_NAME`] for `camera` (whose mounting places the camera on
/// the robot).
pub fn sink(dir: &Path, camera: &Camera) -> Result<Box<dyn FrameSink>, AnnotatedError> {
    std::fs::create_dir_all(dir).map_err(|source| AnnotatedError::Create {
        file: dir.display().to_string(),
        source,
    })?;
    Ok(Box::new(AnnotatedSink::create(
        &dir.join(FILE_NAME),
        camera,
    )?))
}

/// The channel ids of the annotation topics.
#[derive(Clone, Copy)]
struct Channels {
    annotations: u16,
    scene: u16,
    map: u16,
    pose: u16,
    transforms: u16,
}

/// The logged identity of an image channel: topic, schema name, schema
/// encoding, schema data, message encoding.
type ImageChannelKey = (String, String, String, Arc<[u8]>, String);

/// Writes `annotated.mcap` frame by frame: each frame's messages are made
/// and encoded on the worker threads (`Annotator`), and written (and
/// zstd-compressed) by a thread of the file's own (`LogThread`), in log
/// order, so neither is on the run's writer thread.
pub(crate) struct AnnotatedSink {
    annotator: Arc<Annotator>,
    log: LogThread,
    /// The last image's log time: the final map is written at it.
    last_log_time: Option<u64>,
}

/// What a frame's messages are made from.
struct Annotator {
    channels: Channels,
    /// `base_link -> camera`, from the mounting.
    camera_mount: (fg::Vector3, fg::Quaternion),
    /// The camera's forward offset, for the cubes (ranges are from the optical centre).
    camera_forward_m: f64,
    /// The camera: the image annotations go through its lens.
    camera: Camera,
}

/// A frame's part of the file: the image as logged, then each annotation
/// message (channel, encoded bytes), in the order written, at `log_time`
/// (the final map is such a part without an image).
struct FrameMessages {
    log_time: u64,
    image: Option<RawMessage>,
    messages: Vec<(u16, Vec<u8>)>,
    /// Where in `messages` the frame's map update goes: the map is tracked
    /// on the run's writer thread, after the workers made the rest.
    map_at: Option<usize>,
}

/// Frames queued for the file's thread.
const LOG_QUEUE: usize = 16;

/// The thread that writes the file, fed frame by frame in log order.
struct LogThread {
    tx: Option<std::sync::mpsc::SyncSender<FrameMessages>>,
    thread: Option<std::thread::JoinHandle<std::io::Result<AtomicFile>>>,
}

impl LogThread {
    fn start(mut log: AnnotatedLog) -> Result<LogThread, AnnotatedError> {
        let path = log.path.display().to_string();
        let (tx, rx) = std::sync::mpsc::sync_channel::<FrameMessages>(LOG_QUEUE);
        let thread = std::thread::Builder::new()
            .name("annotated.mcap".into())
            .spawn(move || {
                // An error ends the thread: the next frame sent finds out.
                for f in rx {
                    if let Some(image) = &f.image {
                        log.copy_image(image)?;
                    }
                    for (channel, data) in &f.messages {
                        log.write(*channel, f.log_time, data)?;
                    }
                }
                log.close()
            })
            .map_err(|source| AnnotatedError::Create { file: path, source })?;
        Ok(LogThread {
            tx: Some(tx),
            thread: Some(thread),
        })
    }

    /// Wait for the thread to end (the queue closed): the file, or why not.
    fn join(&mut self) -> std::io::Result<AtomicFile> {
        self.tx = None;
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(other("the thread writing annotated.mcap failed")),
            None => Err(other("annotated.mcap is already closed")),
        }
    }

    fn send(&mut self, f: FrameMessages) -> std::io::Result<()> {
        let sent = self.tx.as_ref().map(|tx| tx.send(f).is_ok());
        match sent {
            Some(true) => Ok(()),
            // The thread stopped on an error: that error.
            _ => self.join().and(Err(other("annotated.mcap stopped early"))),
        }
    }
}

impl Drop for LogThread {
    fn drop(&mut self) {
        // The temporary file goes before the sink is gone.
        if self.thread.is_some() {
            let _ = self.join();
        }
    }
}

/// The file itself, message by message: what a run's sink and `report
/// merge` (which copies the shards' messages, [`super::merge_annotated`])
/// write alike, so that both give the same bytes for the same messages.
pub(super) struct AnnotatedLog {
    path: PathBuf,
    writer: mcap::Writer<AtomicFile>,
    channels: Channels,
    /// Image channels as they first appear (few: linear search is enough).
    images: Vec<(ImageChannelKey, u16)>,
    /// The next sequence number of each channel.
    sequence: HashMap<u16, u32>,
}

fn other(e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

impl AnnotatedLog {
    /// Start writing `path` (into a temporary file beside it), with the
    /// annotation topics' channels.
    pub(super) fn create(path: &Path) -> Result<AnnotatedLog, AnnotatedError> {
        let file = path.display().to_string();
        let out = AtomicFile::create(path).map_err(|source| AnnotatedError::Create {
            file: file.clone(),
            source,
        })?;
        let mcap_err = |e: mcap::McapError| AnnotatedError::Mcap {
            file: file.clone(),
            reason: e.to_string(),
        };
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .library("modelsight")
            .compression_threads(0)
            .create(out)
            .map_err(mcap_err)?;
        let no_metadata = std::collections::BTreeMap::new();
        let mut channel = |topic: &str, schema: Option<foxglove::Schema>| {
            let (name, encoding, data) = schema
                .map(|s| (s.name, s.encoding, s.data))
                .unwrap_or_default();
            let schema_id = writer.add_schema(&name, &encoding, &data)?;
            writer.add_channel(schema_id, topic, "protobuf", &no_metadata)
        };
        let channels = Channels {
            annotations: channel(ANNOTATIONS_TOPIC, fg::ImageAnnotations::get_schema())
                .map_err(mcap_err)?,
            scene: channel(SCENE_TOPIC, fg::SceneUpdate::get_schema()).map_err(mcap_err)?,
            map: channel(MAP_TOPIC, fg::SceneUpdate::get_schema()).map_err(mcap_err)?,
            pose: channel(POSE_TOPIC, fg::PoseInFrame::get_schema()).map_err(mcap_err)?,
            transforms: channel(TRANSFORMS_TOPIC, fg::FrameTransform::get_schema())
                .map_err(mcap_err)?,
        };
        Ok(AnnotatedLog {
            path: path.to_path_buf(),
            writer,
            channels,
            images: Vec::new(),
            sequence: HashMap::new(),
        })
    }

    /// Write the map's tracks `tracks` (a frame's touched ones, or the whole
    /// map at the end) at `log_time` on [`MAP_TOPIC`].
    pub(super) fn write_map(
        &mut self,
        log_time: u64,
        tracks: &[crate::map::MapTrack],
    ) -> std::io::Result<()> {
        let (channel, buf) = map_message(self.channels.map, log_time, tracks)?;
        self.write(channel, log_time, &buf)
    }

    /// The channel of an annotation topic.
    pub(super) fn annotation_channel(&self, topic: &str) -> Option<u16> {
        let c = &self.channels;
        [
            (ANNOTATIONS_TOPIC, c.annotations),
            (SCENE_TOPIC, c.scene),
            (POSE_TOPIC, c.pose),
            (TRANSFORMS_TOPIC, c.transforms),
        ]
        .into_iter()
        .find_map(|(t, id)| (t == topic).then_some(id))
    }

    pub(super) fn write(
        &mut self,
        channel_id: u16,
        log_time: u64,
        data: &[u8],
    ) -> std::io::Result<()> {
        let seq = self.sequence.entry(channel_id).or_insert(0);
        let sequence = *seq;
        *seq = seq.wrapping_add(1);
        self.writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id,
                    sequence,
                    log_time,
                    publish_time: log_time,
                },
                data,
            )
            .map_err(|e| other(format!("{}: {e}", self.path.display())))
    }

    /// The image as logged, on a channel like its own.
    pub(super) fn copy_image(&mut self, m: &RawMessage) -> std::io::Result<()> {
        let key: ImageChannelKey = (
            m.topic.clone(),
            m.schema_name.clone(),
            m.schema_encoding.clone(),
            m.schema_data.clone(),
            m.message_encoding.clone(),
        );
        let id = match self.images.iter().find(|(k, _)| *k == key) {
            Some((_, id)) => *id,
            None => {
                let schema_id = if m.schema_name.is_empty() {
                    // Schema id 0: a channel without a schema, as it was logged.
                    0
                } else {
                    self.writer
                        .add_schema(&m.schema_name, &m.schema_encoding, &m.schema_data)
                        .map_err(other)?
                };
                let id = self
                    .writer
                    .add_channel(
                        schema_id,
                        &m.topic,
                        &m.message_encoding,
                        &std::collections::BTreeMap::new(),
                    )
                    .map_err(other)?;
                self.images.push((key, id));
                id
            }
        };
        self.write(id, m.log_time, &m.data)
    }

    /// End the file: summary and footer written, flushed, not yet in place
    /// (commit the file returned).
    pub(super) fn close(self) -> std::io::Result<AtomicFile> {
        let AnnotatedLog {
            path, mut writer, ..
        } = self;
        let what = |e: mcap::McapError| other(format!("{}: {e}", path.display()));
        writer.finish().map_err(what)?;
        let mut file = writer.into_inner();
        file.flush()?;
        Ok(file)
    }
}

impl AnnotatedSink {
    /// Start writing `path` (into a temporary file beside it).
    pub(crate) fn create(path: &Path, camera: &Camera) -> Result<AnnotatedSink, AnnotatedError> {
        let log = AnnotatedLog::create(path)?;
        // The transform's rotation is the camera's orientation in base_link:
        // the inverse (transpose) of the robot-to-optical rotation.
        let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(
            &camera.robot_to_optical().transpose(),
        ));
        let camera_mount = (
            fg::Vector3 {
                x: camera.forward_m,
                y: camera.lateral_m,
                z: camera.height_m,
            },
            fg::Quaternion {
                x: r.i,
                y: r.j,
                z: r.k,
                w: r.w,
            },
        );
        Ok(AnnotatedSink {
            annotator: Arc::new(Annotator {
                channels: log.channels,
                camera_mount,
                camera_forward_m: camera.forward_m,
                camera: camera.clone(),
            }),
            log: LogThread::start(log)?,
            last_log_time: None,
        })
    }
}

/// The map's tracks `tracks` at `log_time`, encoded for `channel_id`.
fn map_message(
    channel_id: u16,
    log_time: u64,
    tracks: &[crate::map::MapTrack],
) -> std::io::Result<(u16, Vec<u8>)> {
    encoded(channel_id, &map_update(timestamp(log_time), tracks))
}

fn encoded<M: Encode>(channel_id: u16, m: &M) -> std::io::Result<(u16, Vec<u8>)> {
    let mut buf = Vec::with_capacity(m.encoded_len().unwrap_or(256));
    m.encode(&mut buf).map_err(other)?;
    Ok((channel_id, buf))
}

/// The Foxglove timestamp of a log time; `None` past the year 2106, which
/// Foxglove's unsigned 32-bit seconds cannot hold. The messages then go
/// without one: their MCAP log time (64-bit) still places them, and a
/// strange clock in the input does not stop the run.
fn timestamp(ns: u64) -> Option<fg::Timestamp> {
    let seconds = u32::try_from(ns / 1_000_000_000).ok()?;
    fg::Timestamp::new_checked(seconds, (ns % 1_000_000_000) as u32)
}

fn color(r: f64, g: f64, b: f64, a: f64) -> fg::Color {
    fg::Color { r, g, b, a }
}

const MODEL_LINE: (f64, f64, f64, f64) = (0.25, 0.55, 1.0, 1.0);
const KEPT_LINE: (f64, f64, f64, f64) = (0.2, 0.9, 0.3, 1.0);
const OBSTACLE: (f64, f64, f64, f64) = (1.0, 0.2, 0.15, 1.0);
const NOT_AVOIDED: (f64, f64, f64, f64) = (1.0, 0.65, 0.0, 1.0);
const UNRANGED: (f64, f64, f64, f64) = (0.7, 0.7, 0.7, 1.0);
const TEXT_BACKGROUND: (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.6);
const PATH: (f64, f64, f64, f64) = (0.1, 0.8, 1.0, 1.0);

fn rgba(c: (f64, f64, f64, f64)) -> Option<fg::Color> {
    Some(color(c.0, c.1, c.2, c.3))
}

// Pixel coordinates go over as they are: modelsight's pixels (crate::pixel)
// and Foxglove's ImageAnnotations share one convention, the origin at the
// top-left *corner* of the top-left pixel, so pixel (i, j)'s centre is at
// (i + 0.5, j + 0.5) in both, and no half-pixel shift is needed.
fn point(x: f64, y: f64) -> fg::Point2 {
    fg::Point2 { x, y }
}

fn points_annotation(
    ts: Option<fg::Timestamp>,
    kind: fg::points_annotation::Type,
    points: Vec<fg::Point2>,
    c: (f64, f64, f64, f64),
    thickness: f64,
) -> fg::PointsAnnotation {
    fg::PointsAnnotation {
        timestamp: ts,
        r#type: kind as i32,
        points,
        outline_color: rgba(c),
        thickness,
        ..Default::default()
    }
}

/// A box (`[left, top, right, bottom]`) as a closed polyline: top-left,
/// top-right, bottom-right, bottom-left.
/// The outline of an ideal-image box, through the lens: a closed loop.
fn box_loop(
    ts: Option<fg::Timestamp>,
    camera: &Camera,
    [left, top, right, bottom]: [f64; 4],
    c: (f64, f64, f64, f64),
) -> fg::PointsAnnotation {
    let corner = |x, y| Pixel { x, y };
    let corners = [
        corner(left, top),
        corner(right, top),
        corner(right, bottom),
        corner(left, bottom),
    ];
    let mut loop_points = Vec::new();
    for k in 0..4 {
        let side = camera.observed_polyline(corners[k], corners[(k + 1) % 4]);
        // Each side's last point is the next side's first.
        let n = side.len() - 1;
        loop_points.extend(side[..n].iter().map(|p| point(p.x, p.y)));
    }
    points_annotation(
        ts,
        fg::points_annotation::Type::LineLoop,
        loop_points,
        c,
        2.0,
    )
}

fn text(
    ts: Option<fg::Timestamp>,
    x: f64,
    y: f64,
    s: String,
    c: (f64, f64, f64, f64),
) -> fg::TextAnnotation {
    fg::TextAnnotation {
        timestamp: ts,
        position: Some(point(x, y)),
        text: s,
        font_size: 14.0,
        text_color: rgba(c),
        background_color: rgba(TEXT_BACKGROUND),
        ..Default::default()
    }
}

/// An obstacle's label: range, then width x height.
fn obstacle_label(o: &Obstacle) -> String {
    format!(
        "{:.2} m, {:.2} x {:.2} m{}",
        o.range_m,
        o.width_m,
        o.height_m,
        if o.beyond_trusted_range {
            " (rough)"
        } else {
            ""
        }
    )
}

/// The line list (pairs of points) of the ideal segment `a`-`b` as
/// `camera`'s lens bends it: one chord without distortion, several with.
fn lens_segments(camera: &Camera, a: Pixel, b: Pixel) -> impl Iterator<Item = fg::Point2> {
    let curve = camera.observed_polyline(a, b);
    (1..curve.len()).flat_map(move |k| {
        [
            point(curve[k - 1].x, curve[k - 1].y),
            point(curve[k].x, curve[k].y),
        ]
    })
}

/// What the image panel draws over a processed frame: the model view, the
/// undistorted image lines and the boxes are in the ideal pinhole image,
/// so each goes through `camera`'s lens onto the frame as logged.
fn annotations(
    ts: Option<fg::Timestamp>,
    detail: &FrameDetail,
    d: &Detections,
    camera: &Camera,
) -> fg::ImageAnnotations {
    use fg::points_annotation::Type;
    let mut points = Vec::new();
    let mut texts = Vec::new();
    if let Some(view) = &detail.model_lines {
        let segments: Vec<fg::Point2> = view
            .vertical
            .iter()
            .chain(&view.horizontal)
            .flat_map(|l| lens_segments(camera, l.p1, l.p2))
            .collect();
        if !segments.is_empty() {
            points.push(points_annotation(
                ts,
                Type::LineList,
                segments,
                MODEL_LINE,
                1.0,
            ));
        }
    }
    let kept: Vec<fg::Point2> = d
        .image_lines
        .iter()
        .filter(|l| l.kept())
        .flat_map(|l| lens_segments(camera, l.line.p1, l.line.p2))
        .collect();
    if !kept.is_empty() {
        points.push(points_annotation(ts, Type::LineList, kept, KEPT_LINE, 2.0));
    }
    let mut boxed = |o: &Obstacle, c, suffix: &str| {
        points.push(box_loop(ts, camera, [o.left, o.top, o.right, o.bottom], c));
        let (left, top) = camera.distort(o.left, o.top);
        texts.push(text(
            ts,
            left,
            (top - 18.0).max(0.0),
            format!("{}{suffix}", obstacle_label(o)),
            c,
        ));
    };
    for o in &d.obstacles {
        boxed(o, OBSTACLE, "");
    }
    for n in &d.not_avoided {
        let why = crate::report::json_name(&n.reason).unwrap_or_default();
        boxed(&n.obstacle, NOT_AVOIDED, &format!(" (not avoided: {why})"));
    }
    for u in &d.unranged {
        let b = &u.pixel_box;
        points.push(box_loop(
            ts,
            camera,
            [b.left, b.top, b.right, b.bottom],
            UNRANGED,
        ));
    }
    texts.push(text(
        ts,
        4.0,
        4.0,
        d.avoidance.message.clone(),
        (1.0, 1.0, 1.0, 1.0),
    ));
    fg::ImageAnnotations {
        timestamp: ts,
        points,
        texts,
        ..Default::default()
    }
}

fn yaw_quaternion(theta_rad: f64) -> fg::Quaternion {
    let (s, c) = (theta_rad / 2.0).sin_cos();
    fg::Quaternion {
        x: 0.0,
        y: 0.0,
        z: s,
        w: c,
    }
}

fn identity_pose(x: f64, y: f64, z: f64) -> fg::Pose {
    fg::Pose {
        position: Some(fg::Vector3 { x, y, z }),
        orientation: Some(yaw_quaternion(0.0)),
    }
}

/// The robot-frame box of an obstacle: centre and size (x forward, y left, z up).
pub(crate) fn obstacle_cube(o: &Obstacle, camera_forward_m: f64) -> ([f64; 3], [f64; 3]) {
    let front = camera_forward_m + o.range_m;
    (
        [
            front + OBSTACLE_DEPTH_M / 2.0,
            (o.lateral_left_m + o.lateral_right_m) / 2.0,
            o.height_m / 2.0,
        ],
        [
            OBSTACLE_DEPTH_M,
            (o.lateral_left_m - o.lateral_right_m).abs(),
            o.height_m,
        ],
    )
}

impl Annotator {
    /// The 3-D scene of a processed frame (after deleting the last one's).
    fn scene(&self, ts: Option<fg::Timestamp>, p: &ProcessedFrame) -> fg::SceneUpdate {
        let deletions = vec![fg::SceneEntityDeletion {
            timestamp: ts,
            r#type: fg::scene_entity_deletion::Type::All as i32,
            id: String::new(),
        }];
        let mut entities = Vec::new();
        let all = p
            .obstacles
            .iter()
            .map(|o| (&o.item, OBSTACLE))
            .chain(p.not_avoided.iter().map(|n| (&n.obstacle, NOT_AVOIDED)));
        let mut farthest: f64 = 0.0;
        for (k, (o, c)) in all.enumerate() {
            let (centre, size) = obstacle_cube(o, self.camera_forward_m);
            farthest = farthest.max(centre[0] + size[0] / 2.0);
            entities.push(fg::SceneEntity {
                timestamp: ts,
                frame_id: BASE_FRAME.into(),
                id: format!("obstacle/{k}"),
                cubes: vec![fg::CubePrimitive {
                    pose: Some(identity_pose(centre[0], centre[1], centre[2])),
                    size: Some(fg::Vector3 {
                        x: size[0],
                        y: size[1],
                        z: size[2],
                    }),
                    color: Some(color(c.0, c.1, c.2, 0.7)),
                }],
                texts: vec![fg::TextPrimitive {
                    pose: Some(identity_pose(centre[0], centre[1], o.height_m + 0.15)),
                    billboard: true,
                    font_size: 14.0,
                    scale_invariant: true,
                    color: rgba((1.0, 1.0, 1.0, 1.0)),
                    text: obstacle_label(o),
                }],
                ..Default::default()
            });
        }
        if p.avoidance.decision == Decision::Shift
            && let Some(shift) = p.avoidance.shift_m
        {
            // The shifted path: parallel to the current one, `shift` to the
            // left (REP 103), from the robot to past the farthest obstacle.
            let z = 0.01;
            entities.push(fg::SceneEntity {
                timestamp: ts,
                frame_id: BASE_FRAME.into(),
                id: "path".into(),
                lines: vec![fg::LinePrimitive {
                    r#type: fg::line_primitive::Type::LineStrip as i32,
                    pose: Some(identity_pose(0.0, 0.0, 0.0)),
                    thickness: 0.04,
                    scale_invariant: false,
                    points: vec![
                        fg::Point3 {
                            x: 0.0,
                            y: shift,
                            z,
                        },
                        fg::Point3 {
                            x: farthest + PATH_BEYOND_M,
                            y: shift,
                            z,
                        },
                    ],
                    color: rgba(PATH),
                    ..Default::default()
                }],
                ..Default::default()
            });
        }
        fg::SceneUpdate {
            deletions,
            entities,
        }
    }
}

/// A track's colour by status (as the plan view draws it).
fn track_colour(s: crate::map::TrackStatus) -> (f64, f64, f64, f64) {
    use crate::map::TrackStatus::*;
    match s {
        Confirmed => (0.84, 0.15, 0.16, 0.8),
        Tentative => (0.55, 0.55, 0.55, 0.5),
        Gone => (0.48, 0.2, 0.58, 0.5),
        Moving => (1.0, 0.5, 0.05, 0.8),
    }
}

/// The map's tracks as scene entities in [`MAP_FRAME`] (replacing the
/// entities of the same ids).
pub(crate) fn map_update(
    ts: Option<fg::Timestamp>,
    tracks: &[crate::map::MapTrack],
) -> fg::SceneUpdate {
    let entities = tracks
        .iter()
        .map(|t| {
            let c = track_colour(t.status);
            let facing = t.facing_deg.to_radians();
            let depth = t.depth_m.unwrap_or(crate::map::plan::FACE_SLAB_M);
            // The footprint stands behind its front face.
            let (cx, cy) = (
                t.position_m.x - 0.5 * depth * facing.cos(),
                t.position_m.y - 0.5 * depth * facing.sin(),
            );
            let (radii, angle) = crate::map::plan::ellipse_95(t.cov_m2);
            let status = crate::map::plan::status_name(t.status);
            fg::SceneEntity {
                timestamp: ts,
                frame_id: MAP_FRAME.into(),
                id: format!("track/{}", t.id),
                cubes: vec![fg::CubePrimitive {
                    pose: Some(fg::Pose {
                        position: Some(fg::Vector3 {
                            x: cx,
                            y: cy,
                            z: t.height_m / 2.0,
                        }),
                        orientation: Some(yaw_quaternion(facing)),
                    }),
                    size: Some(fg::Vector3 {
                        x: depth,
                        y: t.width_m,
                        z: t.height_m,
                    }),
                    color: Some(color(c.0, c.1, c.2, c.3)),
                }],
                cylinders: vec![fg::CylinderPrimitive {
                    pose: Some(fg::Pose {
                        position: Some(fg::Vector3 {
                            x: t.position_m.x,
                            y: t.position_m.y,
                            z: 0.002,
                        }),
                        orientation: Some(yaw_quaternion(angle)),
                    }),
                    size: Some(fg::Vector3 {
                        x: 2.0 * radii[0],
                        y: 2.0 * radii[1],
                        z: 0.002,
                    }),
                    bottom_scale: 1.0,
                    top_scale: 1.0,
                    color: Some(color(c.0, c.1, c.2, 0.35)),
                }],
                texts: vec![fg::TextPrimitive {
                    pose: Some(identity_pose(
                        t.position_m.x,
                        t.position_m.y,
                        t.height_m + 0.15,
                    )),
                    billboard: true,
                    font_size: 12.0,
                    scale_invariant: true,
                    color: rgba((1.0, 1.0, 1.0, 1.0)),
                    text: format!("track {} ({status}, {})", t.id, t.sightings),
                }],
                ..Default::default()
            }
        })
        .collect();
    fg::SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

impl Annotator {
    /// The frame's annotation messages, encoded, in the order written, and
    /// where its map update goes among them (a processed frame's).
    #[allow(clippy::type_complexity)]
    fn messages(
        &self,
        record: &FrameRecord,
        detail: &FrameDetail,
        t: u64,
    ) -> std::io::Result<(Vec<(u16, Vec<u8>)>, Option<usize>)> {
        let mut out = Vec::with_capacity(5);
        let ts = timestamp(t);
        let channels = (
            self.channels.annotations,
            self.channels.scene,
            self.channels.pose,
            self.channels.transforms,
        );
        let p = match &record.outcome {
            FrameOutcome::Processed(p) => p,
            FrameOutcome::Skipped { skipped } => {
                let a = fg::ImageAnnotations {
                    timestamp: ts,
                    texts: vec![text(
                        ts,
                        4.0,
                        4.0,
                        format!("skipped ({}): {}", skipped.code, skipped.reason),
                        (1.0, 1.0, 1.0, 1.0),
                    )],
                    ..Default::default()
                };
                out.push(encoded(channels.0, &a)?);
                // Clear the last frame's obstacles: nothing is known now.
                let clear = fg::SceneUpdate {
                    deletions: vec![fg::SceneEntityDeletion {
                        timestamp: ts,
                        r#type: fg::scene_entity_deletion::Type::All as i32,
                        id: String::new(),
                    }],
                    entities: Vec::new(),
                };
                out.push(encoded(channels.1, &clear)?);
                return Ok((out, None));
            }
        };
        if let Some(d) = &detail.detections {
            let a = annotations(ts, detail, d, &self.camera);
            out.push(encoded(channels.0, &a)?);
        }
        let scene = self.scene(ts, p);
        out.push(encoded(channels.1, &scene)?);
        // The map update follows the scene (the writer adds it).
        let map_at = Some(out.len());

        // The pose the frame was processed at.
        let used = match &p.pose_refinement {
            Some(r) if r.accepted => r.robot_pose,
            _ => p.robot_pose,
        };
        let theta = used.theta;
        let pose = fg::Pose {
            position: Some(fg::Vector3 {
                x: used.x,
                y: used.y,
                z: 0.0,
            }),
            orientation: Some(yaw_quaternion(theta)),
        };
        out.push(encoded(
            channels.2,
            &fg::PoseInFrame {
                timestamp: ts,
                frame_id: MAP_FRAME.into(),
                pose: Some(pose),
            },
        )?);
        let robot = fg::FrameTransform {
            timestamp: ts,
            parent_frame_id: MAP_FRAME.into(),
            child_frame_id: BASE_FRAME.into(),
            translation: pose.position,
            rotation: pose.orientation,
        };
        let mount = fg::FrameTransform {
            timestamp: ts,
            parent_frame_id: BASE_FRAME.into(),
            child_frame_id: CAMERA_FRAME.into(),
            translation: Some(self.camera_mount.0),
            rotation: Some(self.camera_mount.1),
        };
        out.push(encoded(channels.3, &robot)?);
        out.push(encoded(channels.3, &mount)?);
        Ok((out, map_at))
    }

    /// The frame's part of the file; `None` for a frame without a message.
    fn frame_messages(
        &self,
        record: &FrameRecord,
        detail: &FrameDetail,
    ) -> Option<std::io::Result<FrameMessages>> {
        let image = detail.message.as_ref()?;
        Some(
            self.messages(record, detail, image.log_time)
                .map(|(messages, map_at)| FrameMessages {
                    log_time: image.log_time,
                    image: Some(image.clone()),
                    messages,
                    map_at,
                }),
        )
    }
}

impl FramePrep for Annotator {
    fn prepare(&self, record: &FrameRecord, detail: &FrameDetail) -> Prepared {
        Box::new(self.frame_messages(record, detail))
    }
}

impl FrameSink for AnnotatedSink {
    fn preparer(&self) -> Option<Arc<dyn FramePrep>> {
        Some(self.annotator.clone())
    }

    fn frame_prepared(
        &mut self,
        record: &FrameRecord,
        _detail: &FrameDetail,
        prepared: Prepared,
    ) -> std::io::Result<()> {
        let made: Option<std::io::Result<FrameMessages>> =
            super::sink::prepared_as(prepared, FILE_NAME)?;
        let Some(f) = made else {
            return Ok(());
        };
        let mut f = f?;
        let t = f.log_time;
        self.last_log_time = Some(self.last_log_time.map_or(t, |l| l.max(t)));
        // The tracks the frame touched, as tracked since the workers made
        // the rest of its messages.
        if let (Some(at), FrameOutcome::Processed(p)) = (f.map_at, &record.outcome)
            && !p.map_update.is_empty()
        {
            let m = map_message(self.annotator.channels.map, t, &p.map_update)?;
            f.messages.insert(at, m);
        }
        self.log.send(f)
    }

    fn finish(mut self: Box<Self>, report: &super::report::WrittenReport) -> std::io::Result<()> {
        // The map as the run ends, at the last frame's time.
        if let Some(t) = self.last_log_time
            && !report.map.is_empty()
        {
            self.log.send(FrameMessages {
                log_time: t,
                image: None,
                messages: vec![map_message(self.annotator.channels.map, t, report.map)?],
                map_at: None,
            })?;
        }
        self.log.join()?.commit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detect::PixelBox;

    #[test]
    fn timestamps_split_log_times_and_refuse_what_foxglove_cannot_hold() {
        let t = timestamp(1_765_000_000_123_456_789).unwrap();
        assert_eq!((t.sec(), t.nsec()), (1_765_000_000, 123_456_789));
        assert!(timestamp(u64::MAX).is_none());
    }

    #[test]
    fn a_cube_stands_behind_the_front_face_between_the_lateral_edges() {
        let b = PixelBox {
            left: 100.0,
            right: 200.0,
            top: 50.0,
            bottom: 300.0,
            left_line: None,
            right_line: None,
            partial: false,
            near: false,
            behind: false,
            doubtful_foot: false,
            bottom_line: None,
            top_line: None,
            base: crate::detect::BaseEvidence::SpanningLine,
            base_at_sides: None,
            side_face: None,
        };
        let o = Obstacle {
            range_m: 4.0,
            width_m: 0.5,
            height_m: 0.4,
            lateral_left_m: 0.3,
            lateral_right_m: -0.2,
            left: b.left,
            right: b.right,
            top: b.top,
            bottom: b.bottom,
            beyond_trusted_range: false,
            near: false,
            yaw_deg: None,
            side_width_m: None,
            pixel_box: b,
        };
        let (centre, size) = obstacle_cube(&o, 0.1);
        let near = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        // The front face at the camera's offset plus the range.
        assert!(
            near(centre, [4.1 + OBSTACLE_DEPTH_M / 2.0, 0.05, 0.2]),
            "{centre:?}"
        );
        assert!(near(size, [OBSTACLE_DEPTH_M, 0.5, 0.4]), "{size:?}");
        assert_eq!(obstacle_label(&o), "4.00 m, 0.50 x 0.40 m");
    }
}
