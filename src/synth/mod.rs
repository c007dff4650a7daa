//! Synthetic recorded runs (issue 8): a path of poses through a world,
//! boxes on the floor, each frame rendered by [`crate::view::render`], all
//! written as the MCAP file a ROS 2 robot could have recorded.
//!
//! A scenario file ([`Scenario`], `Scenario(...)` RON) says what to show;
//! [`synthesize`] writes, for every planned frame at its log time `t`:
//!
//! - the image, on the image topic: `sensor_msgs/msg/Image` (`rgb8`) or
//!   `sensor_msgs/msg/CompressedImage` (JPEG), as the scenario's `image` says;
//! - the *reported* pose, on the pose topic: `geometry_msgs/msg/PoseStamped`
//!   in frame `map` (the robot's global frame, metres, REP 103), the true pose
//!   plus the scenario's seeded Gaussian pose noise;
//! - the ground truth on [`ground_truth::TOPIC`] (JSON): the boxes visible
//!   from the *true* pose (`truth`).
//!
//! Messages are CDR (`ros2msg` schemas with the full definitions, see
//! `ros2`); header stamps equal log and publish times. The file is zstd
//! chunked and fully determined by the scenario: the writer's library field
//! is `modelsight` without a version, compression runs on one thread (zstd's
//! multi-threaded output differs from its single-threaded one, and the
//! default thread count is the machine's), and every random draw comes from
//! the scenario's seed.

pub(crate) mod ros2;
pub(crate) mod scenario;
pub(crate) mod truth;

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use crate::frames::Pose2;
use crate::record::ground_truth::{self, GroundTruth};
use crate::record::ros2::{COMPRESSED_IMAGE, IMAGE, POSE_STAMPED};
use crate::view::render::{Sensor, SplitMix64, add_boxes, render};
use crate::view::scene::Scene;

pub(crate) use ros2::EncodeError;
pub use scenario::{ImageFormat, PlannedFrame, Scenario, ScenarioFile};

/// The frame id of the images' headers (the camera's optical frame).
pub(crate) const CAMERA_FRAME_ID: &str = "camera";
/// The frame id of the poses' headers: the robot's global frame.
pub(crate) const MAP_FRAME_ID: &str = "map";

/// Why a run could not be written.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum SynthError {
    /// A message cannot be encoded.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Encode(#[from] EncodeError),
    /// The MCAP file cannot be written.
    #[error("cannot write the MCAP file: {reason}")]
    #[diagnostic(code(synth::mcap))]
    Mcap {
        /// Why.
        reason: String,
    },
    /// A frame cannot be encoded as JPEG.
    #[error("cannot encode frame {frame} as JPEG: {reason}")]
    #[diagnostic(code(synth::jpeg))]
    Jpeg {
        /// The frame's index, from 0.
        frame: usize,
        /// Why.
        reason: String,
    },
    /// A file cannot be written.
    #[error("cannot write the run: {0}")]
    #[diagnostic(code(io::write))]
    Io(#[from] std::io::Error),
}

impl From<mcap::McapError> for SynthError {
    fn from(e: mcap::McapError) -> SynthError {
        SynthError::Mcap {
            reason: e.to_string(),
        }
    }
}

/// What a run holds, once written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SynthSummary {
    /// Camera frames written.
    pub frames: usize,
    /// Truth boxes over all frames (a box seen in ten frames counts ten).
    pub boxes_seen: usize,
    /// Log times of the first and last frame, nanoseconds.
    pub first_ns: u64,
    /// Log time of the last frame, nanoseconds.
    pub last_ns: u64,
}

/// A 64-bit mix of the seed and a stream number: the seed of one stream
/// of draws (frame `k`'s sensor noise), independent of the others.
fn stream_seed(seed: u64, stream: u64) -> u64 {
    SplitMix64(seed ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03)).next_u64()
}

/// The pose the robot reports for the true pose `body` at `t_s`: in its
/// global frame (metres, radians), plus the scenario's noise then (a
/// burst's, or `pose_noise`'s) drawn from `rng`.
fn reported_pose(s: &Scenario, body: Pose2, t_s: f64, rng: &mut SplitMix64) -> Pose2 {
    let truth = s.world.frame.vision_local_to_robot(body);
    let n = s.pose_noise_at(t_s);
    if n.sigma_m == 0.0 && n.sigma_deg == 0.0 {
        return truth;
    }
    let (dx, dy) = rng.gaussian_pair();
    let (dth, _) = rng.gaussian_pair();
    Pose2::new(
        truth.x + n.sigma_m * dx,
        truth.y + n.sigma_m * dy,
        crate::frames::normalize_angle(truth.theta + n.sigma_deg.to_radians() * dth),
    )
}

/// Render every frame of `s` and write the run to `out` as MCAP.
pub fn synthesize<W: Write + Seek>(s: &Scenario, out: W) -> Result<SynthSummary, SynthError> {
    let world_scene = Scene::build(&s.world);
    let first_box_instance = world_scene.instances.len();
    let mut scene = world_scene.clone();
    if let Some(o) = &s.obstacles {
        add_boxes(&mut scene, &o.boxes, o.units);
    }
    let options = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("ros2")
        .library("modelsight")
        .compression_threads(0);
    let mut w = options.create(out)?;
    let (image_channel, pose_channel, truth_channel) = add_channels(&mut w, s)?;

    let mut pose_rng = SplitMix64(stream_seed(s.seed, u64::MAX));
    let mut boxes_seen = 0;
    let mut jpeg = Vec::new();
    for (k, f) in s.frames.iter().enumerate() {
        let t = f.log_time_ns;
        let sensor = Sensor {
            noise_sigma: s.sensor.noise,
            blur_sigma_px: s.sensor.blur_px,
            seed: stream_seed(s.seed, k as u64),
        };
        // Rendered as the camera is really mounted at that moment; the
        // camera file (`s.camera`) is what a run of the log is given.
        let camera = s.camera_at(f);
        // Boxes that move stand where their motions put them now.
        let placed = s.boxes_at(f.t_s);
        if !s.motions.is_empty()
            && let Some((o, _)) = &placed
        {
            scene = world_scene.clone();
            add_boxes(&mut scene, &o.boxes, o.units);
        }
        let img = render(&scene, &camera, f.body, &s.palette, &sensor);
        let image_msg = image_message(s, k, t, &img, &mut jpeg)?;
        let reported = reported_pose(s, f.body, f.t_s, &mut pose_rng);
        let pose_msg = ros2::pose_stamped(t, MAP_FRAME_ID, reported)?;
        let boxes = match &placed {
            Some((o, ids)) => truth::visible_boxes(
                &scene,
                first_box_instance,
                o,
                ids,
                &camera,
                &s.world.frame,
                f.body,
            ),
            None => Vec::new(),
        };
        boxes_seen += boxes.len();
        let true_pose = s.world.frame.vision_local_to_robot(f.body);
        let truth = GroundTruth {
            stamp_ns: t,
            pose_m: Some(true_pose),
            boxes,
        };
        let truth_msg = serde_json::to_vec(&truth).map_err(|e| SynthError::Mcap {
            reason: format!("ground truth of frame {k}: {e}"),
        })?;
        let sequence = u32::try_from(k).unwrap_or(u32::MAX);
        for (channel_id, data) in [
            (image_channel, &image_msg),
            (pose_channel, &pose_msg),
            (truth_channel, &truth_msg),
        ] {
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id,
                    sequence,
                    log_time: t,
                    publish_time: t,
                },
                data,
            )?;
        }
    }
    w.finish()?;
    Ok(SynthSummary {
        frames: s.frames.len(),
        boxes_seen,
        first_ns: s.frames.first().map_or(0, |f| f.log_time_ns),
        last_ns: s.frames.last().map_or(0, |f| f.log_time_ns),
    })
}

/// The schemas and channels of a synthetic log: images, poses, ground
/// truth (their ids, in that order).
fn add_channels<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    s: &Scenario,
) -> Result<(u16, u16, u16), SynthError> {
    let image_schema = match s.image {
        ImageFormat::Raw => IMAGE,
        ImageFormat::Jpeg(_) => COMPRESSED_IMAGE,
    };
    let schema_text = |name: &str| ros2::schema(name).unwrap_or_default();
    let no_metadata = BTreeMap::new();
    let image_schema_id = w.add_schema(
        image_schema,
        "ros2msg",
        schema_text(image_schema).as_bytes(),
    )?;
    let pose_schema_id = w.add_schema(
        POSE_STAMPED,
        "ros2msg",
        schema_text(POSE_STAMPED).as_bytes(),
    )?;
    let truth_schema_id = w.add_schema(
        ground_truth::SCHEMA_NAME,
        "jsonschema",
        ground_truth::JSON_SCHEMA.as_bytes(),
    )?;
    let image_channel = w.add_channel(image_schema_id, &s.image_topic, "cdr", &no_metadata)?;
    let pose_channel = w.add_channel(pose_schema_id, &s.pose_topic, "cdr", &no_metadata)?;
    let truth_channel =
        w.add_channel(truth_schema_id, ground_truth::TOPIC, "json", &no_metadata)?;
    Ok((image_channel, pose_channel, truth_channel))
}

/// Frame `k`'s image message at `t`, raw or JPEG (encoded into `jpeg`,
/// kept from frame to frame).
fn image_message(
    s: &Scenario,
    k: usize,
    t: u64,
    img: &image::RgbImage,
    jpeg: &mut Vec<u8>,
) -> Result<Vec<u8>, SynthError> {
    let msg = match s.image {
        ImageFormat::Raw => {
            ros2::image_rgb8(t, CAMERA_FRAME_ID, img.width(), img.height(), img.as_raw())?
        }
        ImageFormat::Jpeg(q) => {
            jpeg.clear();
            image::codecs::jpeg::JpegEncoder::new_with_quality(&mut *jpeg, q)
                .encode_image(img)
                .map_err(|e| SynthError::Jpeg {
                    frame: k,
                    reason: e.to_string(),
                })?;
            ros2::compressed_image(t, CAMERA_FRAME_ID, "jpeg", jpeg)?
        }
    };
    Ok(msg)
}
