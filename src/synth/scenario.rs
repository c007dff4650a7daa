//! The scenario file (`Scenario(...)`): what a synthetic run shows and how
//! it is logged. Loading one reads the world, camera, palette and obstacle
//! files it names (relative to the scenario file), checks every number, and
//! plans the frames: each one's log time and true pose.
//!
//! ```ron
//! Scenario(
//!     world: "../worlds/spanagel-5th.ron",
//!     camera: "../cameras/yamabico-jvc.ron",
//!     // palette: "my-palette.ron",          // default: the shipped Spanagel palette
//!     obstacles: Inline(units: inch, boxes: [
//!         Box(name: "crate", centre: (30.0, 300.0), size: (12.0, 18.0, 14.0), yaw_deg: 3.0),
//!     ]),                                      // or File("boxes.ron"), or left out: no boxes
//!     units: inch,                             // of the path's x and y
//!     frame: vision,                           // the path's axes: vision or robot
//!     path: Waypoints(
//!         poses: [(49.0, 100.0, 0.0), (50.0, 400.0, 1.0)],   // (x, y, heading deg)
//!         speed_m_s: 0.4,
//!         rate_hz: 5.0,
//!     ),
//!     // or: path: Timed(poses: [(t_s: 0.0, x: 49.0, y: 100.0, theta_deg: 0.0), ..]),
//!     pose_noise: (sigma_m: 0.01, sigma_deg: 0.2),   // the reported pose's error
//!     // a stretch of worse pose error: from_s..to_s, sigmas instead of pose_noise's
//!     pose_bursts: [(from_s: 10.0, to_s: 14.0, sigma_m: 0.05, sigma_deg: 1.0)],
//!     // boxes that move: `jump` to each key's place at its time, or `walk`
//!     // straight from key to key (standing at the first before it, the last after)
//!     motions: [Motion(box: "crate", between: jump, keys: [(t_s: 20.0, centre: (60.0, 310.0))])],
//!     seed: 7,
//!     sensor: (noise: 2.0, blur_px: 0.45),
//!     image: Jpeg(85),                         // or Raw
//!     start_ns: 1700000000000000000,
//!     topics: (pose: "/robot/pose"),           // image: default by format
//!     // The camera as really mounted, where it differs from the camera
//!     // file (lengths in `units`); default: as the file says.
//!     true_mount: (height: 35.0, tilt_down_deg: 2.8, roll_deg: 0.8,
//!                  rock: (amplitude_deg: 0.5, frequency_hz: 1.0)),
//! )
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::camera::Camera;
use crate::config::{Diagnostic, FileKind, Issue, LoadError, RonFile};
use crate::frames::{FramedPose, Pose2, PoseFrame, normalize_angle};
use crate::pipeline::shipped_palette;
use crate::record::ground_truth;
use crate::units::Units;
use crate::view::render::{BoxObstacle, ObstaclesFile, Palette};
use crate::world::World;

use super::ros2::MAX_STAMP_NS;

/// The most frames one scenario may plan: a run of an hour at 25 Hz fits,
/// a typo in a rate does not.
pub(crate) const MAX_FRAMES: u64 = 100_000;

/// The default image topic of raw frames.
pub(crate) const RAW_IMAGE_TOPIC: &str = "/camera/image_raw";
/// The default image topic of JPEG frames (image_transport's name).
pub(crate) const COMPRESSED_IMAGE_TOPIC: &str = "/camera/image_raw/compressed";
/// The default pose topic.
pub(crate) const POSE_TOPIC: &str = "/robot/pose";

/// A scenario file as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename = "Scenario", deny_unknown_fields)]
pub struct ScenarioFile {
    /// The world file (RON), relative to the scenario file.
    pub(crate) world: String,
    /// The camera file (RON), relative to the scenario file.
    pub(crate) camera: String,
    /// A palette file; default: the Spanagel palette modelsight ships.
    #[serde(default)]
    pub(crate) palette: Option<String>,
    /// The boxes on the floor; default: none.
    #[serde(default)]
    pub(crate) obstacles: Option<ObstaclesSource>,
    /// The unit of the path's x and y (whatever its frame), and of
    /// `true_mount`'s lengths.
    pub(crate) units: Units,
    /// The axes of the path: `vision` (the world's vision frame, headings
    /// from its `heading_zero` axis) or `robot` (the robot's global frame,
    /// headings from +x); default `vision`.
    #[serde(default)]
    pub(crate) frame: PoseFrame,
    /// Where the robot is when each frame is taken.
    pub(crate) path: PathSpec,
    /// How far the *reported* pose is from the true one; default: exact.
    #[serde(default)]
    pub(crate) pose_noise: Option<PoseNoise>,
    /// Stretches of the run whose reported pose errs more (or less): their
    /// sigmas replace `pose_noise`'s; default none.
    #[serde(default)]
    pub(crate) pose_bursts: Vec<PoseBurst>,
    /// Boxes that move during the run; default none.
    #[serde(default)]
    pub(crate) motions: Vec<Motion>,
    /// Seed of the pose noise and the sensor noise (the same seed gives the
    /// same file, byte for byte).
    #[serde(default)]
    pub(crate) seed: u64,
    /// Sensor effects, as `render --noise --blur` applies them; default none.
    #[serde(default)]
    pub(crate) sensor: SensorSpec,
    /// How frames are logged; default `Raw`.
    #[serde(default)]
    pub(crate) image: ImageFormat,
    /// Log time of the first frame, nanoseconds (default 0).
    #[serde(default)]
    pub(crate) start_ns: u64,
    /// Topic names.
    #[serde(default)]
    pub(crate) topics: Topics,
    /// The camera's mounting as it really is, where it differs from what
    /// the camera file says: frames are rendered (and their truth made)
    /// with it, while a run of the log is given the camera file. Default:
    /// the camera file's mounting.
    #[serde(default)]
    pub(crate) true_mount: Option<TrueMount>,
}

/// The true mounting: each field left out is the camera file's. Lengths
/// are in the scenario's `units`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TrueMount {
    #[serde(default)]
    pub(crate) height: Option<f64>,
    #[serde(default)]
    pub(crate) tilt_down_deg: Option<f64>,
    #[serde(default)]
    pub(crate) roll_deg: Option<f64>,
    #[serde(default)]
    pub(crate) yaw_deg: Option<f64>,
    #[serde(default)]
    pub(crate) forward: Option<f64>,
    #[serde(default)]
    pub(crate) lateral: Option<f64>,
    /// The tilt rocking as the robot drives: `tilt + amplitude sin(2 pi f t +
    /// phase)`, `t` from the first frame.
    #[serde(default)]
    pub(crate) rock: Option<Rock>,
}

/// A sinusoidal rocking of the tilt.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Rock {
    pub(crate) amplitude_deg: f64,
    pub(crate) frequency_hz: f64,
    #[serde(default)]
    pub(crate) phase_deg: f64,
}

/// Boxes inline, or an obstacles file (`Obstacles(...)`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub(crate) enum ObstaclesSource {
    /// An obstacles file, relative to the scenario file.
    File(String),
    /// Boxes written in the scenario, as in an obstacles file.
    Inline {
        /// Unit of every length of the boxes.
        units: Units,
        boxes: Vec<BoxObstacle>,
    },
}

/// The robot's path.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub(crate) enum PathSpec {
    /// Poses `(x, y, heading_deg)` driven through in order at a constant
    /// speed, a frame every `1 / rate_hz` seconds from the first pose until
    /// the last is reached. Along each leg the position moves in a straight
    /// line and the heading turns evenly (the shorter way) from one
    /// waypoint's heading to the next: a robot can drive turned a little
    /// against its track.
    Waypoints {
        poses: Vec<(f64, f64, f64)>,
        /// Speed along the track, m/s.
        speed_m_s: f64,
        /// Frame rate, Hz.
        rate_hz: f64,
    },
    /// One frame per pose, at its time.
    Timed { poses: Vec<TimedPose> },
}

/// A pose with the time of its frame.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TimedPose {
    /// Seconds after `start_ns`; strictly increasing along the list.
    pub(crate) t_s: f64,
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) theta_deg: f64,
}

/// Gaussian error of the reported pose, drawn anew for every frame: x and
/// y (robot frame) each with `sigma_m`, the heading with `sigma_deg`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PoseNoise {
    pub(crate) sigma_m: f64,
    pub(crate) sigma_deg: f64,
}

/// A stretch of time (`from_s <= t < to_s`, seconds after `start_ns`)
/// whose reported poses have these sigmas instead of `pose_noise`'s.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PoseBurst {
    pub(crate) from_s: f64,
    pub(crate) to_s: f64,
    pub(crate) sigma_m: f64,
    pub(crate) sigma_deg: f64,
}

/// A box of `obstacles` that moves.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename = "Motion", deny_unknown_fields)]
pub(crate) struct Motion {
    /// The box's name.
    #[serde(rename = "box")]
    pub(crate) box_name: String,
    /// How it gets from one key to the next.
    pub(crate) between: Between,
    /// Where it is at given times, in time order.
    pub(crate) keys: Vec<MotionKey>,
}

/// How a moving box gets from one key to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Between {
    /// It stands where its `Box` puts it until the first key's time, then
    /// at each key's place from that key's time on: a box moved while
    /// nobody looked. Each place is another box for the ground truth
    /// (`name`, then `name@1`, `name@2`, ...).
    Jump,
    /// It moves straight at constant speed from each key to the next (its
    /// yaw turning evenly), standing at the first key before its time and
    /// at the last after: a person walking. The ground truth marks it
    /// `moving` while it moves.
    Walk,
}

/// Where a moving box is at `t_s` seconds after `start_ns`: its centre, in
/// the obstacles' units and the vision frame, and its yaw (degrees,
/// default 0).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MotionKey {
    pub(crate) t_s: f64,
    pub(crate) centre: (f64, f64),
    #[serde(default)]
    pub(crate) yaw_deg: f64,
}

/// Sensor effects of the renderer.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SensorSpec {
    /// Gaussian noise, standard deviation in grey levels (0..255).
    #[serde(default)]
    pub(crate) noise: f64,
    /// Gaussian blur, standard deviation in pixels (0..20).
    #[serde(default)]
    pub(crate) blur_px: f64,
}

/// How frames are logged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
pub enum ImageFormat {
    /// `sensor_msgs/msg/Image`, `rgb8`.
    #[default]
    Raw,
    /// `sensor_msgs/msg/CompressedImage`, JPEG of this quality (1..100).
    Jpeg(u8),
}

/// Topic names; each left out takes its default.
#[derive(Debug, Clone, PartialEq, Eq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Topics {
    /// Default `/camera/image_raw` (raw) or `/camera/image_raw/compressed` (JPEG).
    #[serde(default)]
    pub(crate) image: Option<String>,
    /// Default `/robot/pose`.
    #[serde(default)]
    pub(crate) pose: Option<String>,
}

/// One planned frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedFrame {
    /// Log time, nanoseconds.
    pub(crate) log_time_ns: u64,
    /// Seconds after the scenario's `start_ns`.
    pub(crate) t_s: f64,
    /// The true pose, in the vision frame's own axes (metres, radians from
    /// vision +x): the frame the world geometry is built in.
    pub(crate) body: Pose2,
}

/// A scenario, loaded: its files read and its frames planned.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub(crate) world: World,
    pub(crate) camera: Camera,
    pub(crate) palette: Palette,
    pub(crate) obstacles: Option<ObstaclesFile>,
    /// Every frame of the run, in time order, with its true and reported pose.
    pub frames: Vec<PlannedFrame>,
    pub(crate) pose_noise: PoseNoise,
    pub(crate) pose_bursts: Vec<PoseBurst>,
    /// Moving boxes, by their index in `obstacles`.
    pub(crate) motions: Vec<(usize, Motion)>,
    pub(crate) seed: u64,
    pub(crate) sensor: SensorSpec,
    pub(crate) image: ImageFormat,
    /// The image topic written (the scenario's `image_topic`).
    pub image_topic: String,
    /// The pose topic written (the scenario's `pose_topic`).
    pub pose_topic: String,
    /// The camera as really mounted (`true_mount`), before any rocking;
    /// `None`: as `camera` says.
    pub(crate) true_camera: Option<Camera>,
    /// The true tilt's rocking, if any.
    pub(crate) rock: Option<Rock>,
    /// Every file the scenario read (world, camera, and palette and
    /// obstacles files when named), resolved against the scenario's directory.
    pub inputs: Vec<PathBuf>,
    /// Warnings of the files the scenario names, located in those files.
    pub file_warnings: Vec<Diagnostic>,
}

impl Scenario {
    /// Read, check and plan a scenario file.
    pub fn load(path: &Path) -> Result<(Scenario, Vec<Diagnostic>), LoadError> {
        crate::config::load(path)
    }

    /// The camera as mounted when `frame` is taken: the true mounting, its
    /// tilt rocked to the frame's time.
    pub(crate) fn camera_at(&self, frame: &PlannedFrame) -> Camera {
        let mounted = self.true_camera.as_ref().unwrap_or(&self.camera);
        let Some(r) = self.rock else {
            return mounted.clone();
        };
        let t0 = self.frames.first().map_or(0, |f| f.log_time_ns);
        let t = frame.log_time_ns.saturating_sub(t0) as f64 * 1e-9;
        let swing = r.amplitude_deg.to_radians()
            * (std::f64::consts::TAU * r.frequency_hz * t + r.phase_deg.to_radians()).sin();
        Camera {
            tilt_down: mounted.tilt_down + swing,
            ..mounted.clone()
        }
    }

    /// The reported pose's sigmas at `t_s`: a burst's, or `pose_noise`'s.
    pub(crate) fn pose_noise_at(&self, t_s: f64) -> PoseNoise {
        self.pose_bursts
            .iter()
            .find(|b| t_s >= b.from_s && t_s < b.to_s)
            .map_or(self.pose_noise, |b| PoseNoise {
                sigma_m: b.sigma_m,
                sigma_deg: b.sigma_deg,
            })
    }

    /// The boxes as they stand at `t_s`, each with its identity for the
    /// ground truth and whether it is moving then. `None` without boxes.
    pub(crate) fn boxes_at(&self, t_s: f64) -> Option<(ObstaclesFile, Vec<PlacedBox>)> {
        let o = self.obstacles.as_ref()?;
        let mut file = o.clone();
        let mut placed: Vec<PlacedBox> = o
            .boxes
            .iter()
            .map(|b| PlacedBox {
                id: b.name.clone(),
                moving: false,
            })
            .collect();
        for (k, m) in &self.motions {
            let (Some(b), Some(p)) = (file.boxes.get_mut(*k), placed.get_mut(*k)) else {
                continue;
            };
            let keys = &m.keys;
            match m.between {
                Between::Jump => {
                    if let Some(i) = keys.iter().rposition(|key| key.t_s <= t_s) {
                        b.centre = keys[i].centre;
                        b.yaw_deg = keys[i].yaw_deg;
                        p.id = format!("{}@{}", b.name, i + 1);
                    }
                }
                Between::Walk => {
                    let next = keys.iter().position(|key| key.t_s > t_s);
                    let (c, yaw, moving) = match next {
                        Some(0) | None => {
                            let key = if next.is_none() {
                                keys.last()
                            } else {
                                keys.first()
                            };
                            let Some(key) = key else { continue };
                            (key.centre, key.yaw_deg, false)
                        }
                        Some(i) => {
                            let (a, z) = (keys[i - 1], keys[i]);
                            let u = (t_s - a.t_s) / (z.t_s - a.t_s);
                            let turn =
                                normalize_angle((z.yaw_deg - a.yaw_deg).to_radians()).to_degrees();
                            (
                                (
                                    a.centre.0 + u * (z.centre.0 - a.centre.0),
                                    a.centre.1 + u * (z.centre.1 - a.centre.1),
                                ),
                                a.yaw_deg + u * turn,
                                a.centre != z.centre,
                            )
                        }
                    };
                    b.centre = c;
                    b.yaw_deg = yaw;
                    p.moving = moving;
                }
            }
        }
        Some((file, placed))
    }
}

/// A box's identity in a frame's ground truth.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct PlacedBox {
    /// Its name, or `name@k` at the k-th place a `jump` motion puts it.
    pub(crate) id: String,
    /// A `walk` motion is moving it.
    pub(crate) moving: bool,
}

/// The camera `camera` mounted as `m` says (lengths in `units`), or a
/// finding at `true_mount` for a value out of range.
fn true_camera(c: &mut Checker, camera: &Camera, units: Units, m: &TrueMount) -> Option<Camera> {
    let unit = units.metres();
    let mut ok = true;
    let mut length = |c: &mut Checker, field: &str, v: Option<f64>, lo: f64, hi: f64| {
        v.map(|v| {
            ok &= c.range(&format!("true_mount.{field}"), v * unit, lo, hi, "m");
            v * unit
        })
    };
    let height = length(c, "height", m.height, 1e-3, 100.0);
    let forward = length(c, "forward", m.forward, -100.0, 100.0);
    let lateral = length(c, "lateral", m.lateral, -100.0, 100.0);
    let mut angle = |c: &mut Checker, field: &str, v: Option<f64>| {
        v.map(|v| {
            ok &= c.range(&format!("true_mount.{field}"), v, -45.0, 45.0, "deg");
            v.to_radians()
        })
    };
    let tilt = angle(c, "tilt_down_deg", m.tilt_down_deg);
    let roll = angle(c, "roll_deg", m.roll_deg);
    let yaw = angle(c, "yaw_deg", m.yaw_deg);
    if let Some(r) = m.rock {
        ok &= c.range(
            "true_mount.rock.amplitude_deg",
            r.amplitude_deg,
            0.0,
            10.0,
            "deg",
        );
        ok &= c.range(
            "true_mount.rock.frequency_hz",
            r.frequency_hz,
            0.0,
            1e3,
            "Hz",
        );
        ok &= c.range(
            "true_mount.rock.phase_deg",
            r.phase_deg,
            -360.0,
            360.0,
            "deg",
        );
    }
    ok.then(|| Camera {
        height_m: height.unwrap_or(camera.height_m),
        forward_m: forward.unwrap_or(camera.forward_m),
        lateral_m: lateral.unwrap_or(camera.lateral_m),
        tilt_down: tilt.unwrap_or(camera.tilt_down),
        roll: roll.unwrap_or(camera.roll),
        yaw: yaw.unwrap_or(camera.yaw),
        ..camera.clone()
    })
}

/// Largest pose-noise sigmas accepted: beyond them a "reported pose" has
/// nothing to do with the true one.
const MAX_SIGMA_M: f64 = 10.0;
const MAX_SIGMA_DEG: f64 = 180.0;

/// Largest coordinate of a path, metres (a sanity bound: a world is a building).
const MAX_COORD_M: f64 = 1e6;

/// Findings gathered while checking, and the helpers that add them.
struct Checker {
    issues: Vec<Issue>,
}

impl Checker {
    fn error(&mut self, code: &'static str, path: &str, label: &str, message: String, help: &str) {
        self.issues.push(
            Issue::error(code, message)
                .at(path.to_string(), label.to_string())
                .help(help.to_string()),
        );
    }

    /// `value` is finite and within `lo..=hi`.
    fn range(&mut self, path: &str, value: f64, lo: f64, hi: f64, unit: &str) -> bool {
        let ok = value.is_finite() && (lo..=hi).contains(&value);
        if !ok {
            self.error(
                "scenario::out_of_range",
                path,
                "out of range",
                format!("`{path}` = {value} is not a number in {lo}..={hi} {unit}"),
                &format!("give `{path}` as a finite number from {lo} to {hi} {unit}"),
            );
        }
        ok
    }

    /// Load a file the scenario names, or say at `field` why it does not load.
    fn file<T>(
        &mut self,
        field: &str,
        kind: &str,
        path: &Path,
        load: impl FnOnce(&Path) -> Result<T, LoadError>,
    ) -> Option<T> {
        match load(path) {
            Ok(v) => Some(v),
            Err(e) => {
                let why = match &e {
                    LoadError::Invalid { diagnostics, .. } => diagnostics.first().map_or_else(
                        || e.to_string(),
                        |d| format!("{} ({}:{}:{})", d.message, d.file, d.line, d.column),
                    ),
                    _ => e.to_string(),
                };
                self.error(
                    "scenario::file",
                    field,
                    &format!("this {kind} file"),
                    format!("the {kind} file {} does not load: {why}", path.display()),
                    &format!(
                        "`modelsight validate {}` shows every problem; paths are relative to the scenario file",
                        path.display()
                    ),
                );
                None
            }
        }
    }
}

impl RonFile for Scenario {
    const KIND: FileKind = FileKind::Scenario;
    type Raw = ScenarioFile;

    fn check(raw: ScenarioFile, base: &Path) -> (Option<Scenario>, Vec<Issue>) {
        let mut c = Checker { issues: Vec::new() };
        let mut inputs = Vec::new();
        let mut file_warnings = Vec::new();

        let world_path = base.join(&raw.world);
        let world = c.file("world", "world", &world_path, World::load);
        inputs.push(world_path);
        let camera_path = base.join(&raw.camera);
        let camera = c.file("camera", "camera", &camera_path, Camera::load);
        inputs.push(camera_path);
        let palette = match &raw.palette {
            Some(p) => {
                let path = base.join(p);
                let palette = c.file("palette", "palette", &path, Palette::load);
                inputs.push(path);
                palette
            }
            None => c.file(
                "palette",
                "built-in palette",
                Path::new("<built-in>"),
                |_| shipped_palette(),
            ),
        };
        let obstacles = check_obstacles(&mut c, &raw, base, &mut inputs);
        let (world, world_warnings) = world.unzip();
        let (camera, camera_warnings) = camera.unzip();
        let (true_camera, mount_ok) = match (&camera, &raw.true_mount) {
            (Some(cam), Some(m)) => match true_camera(&mut c, cam, raw.units, m) {
                Some(t) => (Some(t), true),
                None => (None, false),
            },
            _ => (None, true),
        };
        file_warnings.extend(world_warnings.into_iter().flatten());
        file_warnings.extend(camera_warnings.into_iter().flatten());

        let sensor_ok = c.range("sensor.noise", raw.sensor.noise, 0.0, 255.0, "grey levels")
            & c.range("sensor.blur_px", raw.sensor.blur_px, 0.0, 20.0, "px");
        let noise = raw.pose_noise.unwrap_or_default();
        let noise_ok = check_pose_noise(&mut c, &raw, &noise);
        let motions = check_motions(
            &mut c,
            &raw.motions,
            obstacles.as_ref().and_then(Option::as_ref),
        );
        if let ImageFormat::Jpeg(q) = raw.image
            && !(1..=100).contains(&q)
        {
            c.error(
                "scenario::jpeg_quality",
                "image",
                "quality",
                format!("JPEG quality {q} is outside 1..=100"),
                "write e.g. `image: Jpeg(85)`",
            );
        }
        let image_topic = raw.topics.image.clone().unwrap_or_else(|| {
            match raw.image {
                ImageFormat::Raw => RAW_IMAGE_TOPIC,
                ImageFormat::Jpeg(_) => COMPRESSED_IMAGE_TOPIC,
            }
            .to_string()
        });
        let pose_topic = raw
            .topics
            .pose
            .clone()
            .unwrap_or_else(|| POSE_TOPIC.to_string());
        let topics_ok = check_topics(&mut c, &image_topic, &pose_topic);

        // The path needs the world (its frame, its floor) to be planned.
        let frames = match (&world, &obstacles) {
            (Some(w), Some(o)) => plan(&mut c, &raw, w, o.as_ref()),
            _ => None,
        };

        let value = match (world, camera, palette, obstacles, frames, motions) {
            (
                Some(world),
                Some(camera),
                Some(palette),
                Some(obstacles),
                Some(frames),
                Some(motions),
            ) if sensor_ok && noise_ok && topics_ok && mount_ok => {
                let s = Scenario {
                    world,
                    camera,
                    palette,
                    obstacles,
                    frames,
                    pose_noise: noise,
                    pose_bursts: raw.pose_bursts.clone(),
                    motions,
                    seed: raw.seed,
                    sensor: raw.sensor,
                    image: raw.image,
                    image_topic,
                    pose_topic,
                    true_camera,
                    rock: raw.true_mount.and_then(|m| m.rock),
                    inputs,
                    file_warnings,
                };
                // A moving box must not run into the robot.
                check_moving_boxes(&mut c, &s).then_some(s)
            }
            _ => None,
        };
        (value, c.issues)
    }
}

/// The scenario's obstacles: none, a file (added to `inputs`), or inline
/// boxes checked as an obstacles file is, their findings placed inside
/// `obstacles`. `None` after an error.
fn check_obstacles(
    c: &mut Checker,
    raw: &ScenarioFile,
    base: &Path,
    inputs: &mut Vec<PathBuf>,
) -> Option<Option<ObstaclesFile>> {
    match &raw.obstacles {
        None => Some(None),
        Some(ObstaclesSource::File(p)) => {
            let path = base.join(p);
            let o = c.file("obstacles", "obstacles", &path, ObstaclesFile::load);
            inputs.push(path);
            o.map(Some)
        }
        Some(ObstaclesSource::Inline { units, boxes }) => {
            let file = ObstaclesFile {
                units: *units,
                boxes: boxes.clone(),
            };
            // The obstacles file's own checks, placed inside `obstacles`.
            let (checked, issues) = <ObstaclesFile as RonFile>::check(file, base);
            let bad = issues.iter().any(Issue::is_error);
            c.issues.extend(issues.into_iter().map(|mut i| {
                for (a, _) in &mut i.places {
                    if let crate::config::Anchor::Path(p) = a {
                        *p = format!("obstacles.{p}");
                    }
                }
                i
            }));
            if bad { None } else { checked.map(Some) }
        }
    }
}

/// The pose noise and its bursts are within their ranges.
fn check_pose_noise(c: &mut Checker, raw: &ScenarioFile, noise: &PoseNoise) -> bool {
    let noise_ok = c.range("pose_noise.sigma_m", noise.sigma_m, 0.0, MAX_SIGMA_M, "m")
        & c.range(
            "pose_noise.sigma_deg",
            noise.sigma_deg,
            0.0,
            MAX_SIGMA_DEG,
            "deg",
        );
    let mut bursts_ok = true;
    for (k, b) in raw.pose_bursts.iter().enumerate() {
        let at = |f: &str| format!("pose_bursts[{k}].{f}");
        bursts_ok &= c.range(&at("sigma_m"), b.sigma_m, 0.0, MAX_SIGMA_M, "m")
            & c.range(&at("sigma_deg"), b.sigma_deg, 0.0, MAX_SIGMA_DEG, "deg")
            & c.range(&at("from_s"), b.from_s, 0.0, 1e9, "s")
            & c.range(&at("to_s"), b.to_s, b.from_s.max(0.0), 1e9, "s");
    }
    noise_ok & bursts_ok
}

/// Each motion names a box of the scenario once, with keys whose times
/// increase and whose numbers are finite; `None` after an error.
fn check_motions(
    c: &mut Checker,
    motions: &[Motion],
    obstacles: Option<&ObstaclesFile>,
) -> Option<Vec<(usize, Motion)>> {
    let before = c.issues.len();
    let mut out: Vec<(usize, Motion)> = Vec::new();
    for (k, m) in motions.iter().enumerate() {
        let at = format!("motions[{k}]");
        let found = obstacles.and_then(|o| o.boxes.iter().position(|b| b.name == m.box_name));
        let Some(index) = found else {
            c.error(
                "scenario::motion_box",
                &format!("{at}.box"),
                "no such box",
                format!(
                    "motion {k} moves the box `{}`, which the scenario does not have",
                    m.box_name
                ),
                "name one of the boxes of `obstacles`",
            );
            continue;
        };
        if out.iter().any(|(i, _)| *i == index) {
            c.error(
                "scenario::motion_box",
                &format!("{at}.box"),
                "moved twice",
                format!("the box `{}` has more than one motion", m.box_name),
                "give each moving box one motion, with all its keys",
            );
            continue;
        }
        if m.keys.is_empty() {
            c.error(
                "scenario::motion_keys",
                &format!("{at}.keys"),
                "no keys",
                format!("motion {k} has no keys"),
                "give at least one `(t_s: .., centre: (.., ..))`",
            );
            continue;
        }
        let mut last = f64::NEG_INFINITY;
        for (j, key) in m.keys.iter().enumerate() {
            let at = format!("{at}.keys[{j}]");
            if !(key.t_s.is_finite() && key.t_s >= 0.0 && key.t_s > last) {
                c.error(
                    "scenario::time",
                    &format!("{at}.t_s"),
                    "this time",
                    format!(
                        "time {} s is not finite, not >= 0, or not after the key before",
                        key.t_s
                    ),
                    "times are finite seconds after `start_ns`, strictly increasing",
                );
            }
            last = key.t_s;
            let ok = [key.centre.0, key.centre.1, key.yaw_deg]
                .iter()
                .all(|v| v.is_finite() && v.abs() <= MAX_COORD_M);
            if !ok {
                c.error(
                    "scenario::motion_keys",
                    &at,
                    "this key",
                    "a key's centre or yaw is not finite or not of a sane size".into(),
                    "give the centre in the obstacles' units and the yaw in degrees",
                );
            }
        }
        out.push((index, m.clone()));
    }
    (c.issues.len() == before).then_some(out)
}

/// No frame's true pose stands inside a box where the motions put it then.
fn check_moving_boxes(c: &mut Checker, s: &Scenario) -> bool {
    if s.motions.is_empty() {
        return true;
    }
    for f in &s.frames {
        let Some((boxes, _)) = s.boxes_at(f.t_s) else {
            return true;
        };
        if let Some(b) = inside_box(Some(&boxes), f.body) {
            c.error(
                "scenario::in_box",
                "motions",
                "runs into the robot",
                format!(
                    "at {:.3} s the moving box `{}` stands where the robot is",
                    f.t_s, b.name
                ),
                "change the motion's keys or the path",
            );
            return false;
        }
    }
    true
}

/// Topics are ROS names (a `/`, then no blanks) and distinct.
fn check_topics(c: &mut Checker, image: &str, pose: &str) -> bool {
    let mut ok = true;
    for (field, t) in [("topics.image", image), ("topics.pose", pose)] {
        if !t.starts_with('/') || t.len() < 2 || t.chars().any(char::is_whitespace) {
            c.error(
                "scenario::topic",
                field,
                "not a topic name",
                format!("`{t}` is not an absolute ROS topic name"),
                "a topic starts with `/` and has no blanks, e.g. `/robot/pose`",
            );
            ok = false;
        }
    }
    if image == pose || image == ground_truth::TOPIC || pose == ground_truth::TOPIC {
        c.error(
            "scenario::topic",
            "topics",
            "topics clash",
            format!(
                "the image topic `{image}`, the pose topic `{pose}` and `{}` must all differ",
                ground_truth::TOPIC
            ),
            "give each stream its own topic",
        );
        ok = false;
    }
    ok
}

/// The body pose of a path pose given in the scenario's units and frame.
fn body_of(raw: &ScenarioFile, world: &World, x: f64, y: f64, theta_deg: f64) -> Option<Pose2> {
    let m = raw.units.metres();
    let pose = match raw.frame {
        // A vision pose is in the world's units.
        PoseFrame::Vision => {
            let k = m / world.units.metres();
            FramedPose::vision(x * k, y * k, theta_deg)
        }
        PoseFrame::Robot => FramedPose::robot(x * m, y * m, theta_deg),
    };
    pose.body_in_world(world).ok().filter(Pose2::is_finite)
}

/// Every number of a path pose finite and of a sane size?
fn pose_numbers_ok(c: &mut Checker, path: &str, m: f64, x: f64, y: f64, theta_deg: f64) -> bool {
    let ok = [x * m, y * m]
        .iter()
        .all(|v| v.is_finite() && v.abs() <= MAX_COORD_M)
        && theta_deg.is_finite()
        && theta_deg.abs() <= 1e6;
    if !ok {
        c.error(
            "scenario::pose",
            path,
            "this pose",
            format!("the pose ({x}, {y}, {theta_deg} deg) is not finite or not of a sane size"),
            "x and y are finite and within 1000 km, the heading finite degrees",
        );
    }
    ok
}

/// The box a body position stands inside, if any.
fn inside_box(o: Option<&ObstaclesFile>, p: Pose2) -> Option<&BoxObstacle> {
    let o = o?;
    let m = o.units.metres();
    o.boxes.iter().find(|b| {
        let (s, cs) = b.yaw_deg.to_radians().sin_cos();
        let (dx, dy) = (p.x - b.centre.0 * m, p.y - b.centre.1 * m);
        let (u, v) = (cs * dx + s * dy, -s * dx + cs * dy);
        u.abs() <= b.size.0 * m / 2.0 && v.abs() <= b.size.1 * m / 2.0
    })
}

/// A frame pose stands on the floor and in no box; else an error at `at`.
fn check_standing(
    c: &mut Checker,
    world: &World,
    obstacles: Option<&ObstaclesFile>,
    at: &str,
    what: &str,
    body: Pose2,
) -> bool {
    if !world.on_floor(body.x, body.y) {
        c.error(
            "scenario::off_floor",
            at,
            "off the floor",
            format!("{what} is not on the floor of world `{}`", world.name),
            "every pose of the path stands on a floor polygon of the world (check the units and the frame)",
        );
        return false;
    }
    if let Some(b) = inside_box(obstacles, body) {
        c.error(
            "scenario::in_box",
            at,
            "inside a box",
            format!("{what} is inside the box `{}`", b.name),
            "move the path or the box: the robot cannot stand inside an obstacle",
        );
        return false;
    }
    true
}

/// The error for a path with no pose; `help` says how to write one.
fn empty_path(c: &mut Checker, help: &str) {
    c.error(
        "scenario::empty_path",
        "path.poses",
        "no poses",
        "the path has no pose".into(),
        help,
    );
}

/// The frames of a timed path: each pose at its time, checked (times
/// increasing, numbers in range, standing on the floor clear of walls and
/// boxes). `None` when the path is empty or too long.
fn timed_path(
    c: &mut Checker,
    raw: &ScenarioFile,
    world: &World,
    obstacles: Option<&ObstaclesFile>,
    poses: &[TimedPose],
) -> Option<Vec<(f64, Pose2)>> {
    let m = raw.units.metres();
    if poses.is_empty() {
        empty_path(
            c,
            "give at least one `(t_s: .., x: .., y: .., theta_deg: ..)`",
        );
        return None;
    }
    if poses.len() as u64 > MAX_FRAMES {
        c.error(
            "scenario::too_many_frames",
            "path.poses",
            "too many",
            format!("{} poses are more than {MAX_FRAMES} frames", poses.len()),
            "split the run into several scenarios",
        );
        return None;
    }
    let mut out = Vec::with_capacity(poses.len());
    let mut last_t = f64::NEG_INFINITY;
    for (k, p) in poses.iter().enumerate() {
        let at = format!("path.poses[{k}]");
        if !(p.t_s.is_finite() && p.t_s >= 0.0 && p.t_s > last_t) {
            c.error(
                "scenario::time",
                &format!("{at}.t_s"),
                "this time",
                format!(
                    "time {} s is not finite, not >= 0, or not after the pose before",
                    p.t_s
                ),
                "times are finite seconds after `start_ns`, strictly increasing",
            );
            continue;
        }
        last_t = p.t_s;
        if !pose_numbers_ok(c, &at, m, p.x, p.y, p.theta_deg) {
            continue;
        }
        let Some(b) = body_of(raw, world, p.x, p.y, p.theta_deg) else {
            continue;
        };
        if check_standing(c, world, obstacles, &at, &format!("pose {k}"), b) {
            out.push((p.t_s, b));
        }
    }
    Some(out)
}

/// Plan every frame: its log time and true pose. `None` after an error.
fn plan(
    c: &mut Checker,
    raw: &ScenarioFile,
    world: &World,
    obstacles: Option<&ObstaclesFile>,
) -> Option<Vec<PlannedFrame>> {
    let m = raw.units.metres();
    let before = c.issues.len();
    let times_and_poses: Vec<(f64, Pose2)> = match &raw.path {
        PathSpec::Waypoints {
            poses,
            speed_m_s,
            rate_hz,
        } => {
            let speed_ok = c.range("path.speed_m_s", *speed_m_s, 1e-6, 1e3, "m/s");
            let rate_ok = c.range("path.rate_hz", *rate_hz, 1e-6, 1e6, "Hz");
            if poses.is_empty() {
                empty_path(c, "give at least one waypoint `(x, y, heading_deg)`");
                return None;
            }
            let mut bodies = Vec::with_capacity(poses.len());
            for (k, &(x, y, th)) in poses.iter().enumerate() {
                let at = format!("path.poses[{k}]");
                if !pose_numbers_ok(c, &at, m, x, y, th) {
                    continue;
                }
                let Some(b) = body_of(raw, world, x, y, th) else {
                    continue;
                };
                check_standing(c, world, obstacles, &at, &format!("waypoint {k}"), b);
                bodies.push(b);
            }
            if c.issues.len() > before || !(speed_ok && rate_ok) {
                return None;
            }
            let planned = waypoint_frames(c, &bodies, *speed_m_s, *rate_hz)?;
            // A leg between two good waypoints may still cross a wall or a box.
            let mut reported_leg = None;
            for &(t, body, leg) in &planned {
                if reported_leg != Some(leg) {
                    let at = format!("path.poses[{}]", (leg + 1).min(poses.len() - 1));
                    let what = format!("the frame at {t:.3} s on the leg to waypoint {}", leg + 1);
                    if !check_standing(c, world, obstacles, &at, &what, body) {
                        reported_leg = Some(leg);
                    }
                }
            }
            planned.into_iter().map(|(t, b, _)| (t, b)).collect()
        }
        PathSpec::Timed { poses } => timed_path(c, raw, world, obstacles, poses)?,
    };
    if c.issues.len() > before {
        return None;
    }
    let mut frames = Vec::with_capacity(times_and_poses.len());
    for (t, body) in times_and_poses {
        let offset = (t * 1e9).round();
        let log = raw.start_ns as f64 + offset;
        // `log` is never NaN: times are finite (an overflow is infinite, and too late).
        if log > MAX_STAMP_NS as f64 {
            c.error(
                "scenario::time",
                "start_ns",
                "too late",
                format!(
                    "the run ends at {log:.0} ns, past what a ROS 2 stamp holds ({MAX_STAMP_NS} ns)"
                ),
                "start earlier or make the run shorter",
            );
            return None;
        }
        frames.push(PlannedFrame {
            log_time_ns: raw.start_ns + offset as u64,
            t_s: offset / 1e9,
            body,
        });
    }
    Some(frames)
}

/// Frames along waypoints (body poses) at `speed` m/s, `rate` Hz, each as
/// (time s, pose, index of its leg); the frame count is checked before any
/// is made.
fn waypoint_frames(
    c: &mut Checker,
    bodies: &[Pose2],
    speed: f64,
    rate: f64,
) -> Option<Vec<(f64, Pose2, usize)>> {
    let lengths: Vec<f64> = bodies
        .windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .collect();
    let total: f64 = lengths.iter().sum();
    let duration = total / speed;
    // The last frame is the one at or just before the end (a hair of
    // rounding allowed, so a run of exactly 10 s at 5 Hz has 51 frames).
    let count = (duration * rate + 1e-9).floor() + 1.0;
    if !(count.is_finite() && count <= MAX_FRAMES as f64) {
        c.error(
            "scenario::too_many_frames",
            "path",
            "this path",
            format!(
                "the path is {total:.1} m long: {duration:.1} s at {speed} m/s, {count:.0} frames at {rate} Hz, more than {MAX_FRAMES}"
            ),
            "shorten the path, or raise the speed or lower the rate",
        );
        return None;
    }
    let mut out = Vec::with_capacity(count as usize);
    let mut leg = 0usize;
    let mut leg_start = 0.0;
    for k in 0..count as u64 {
        let t = k as f64 / rate;
        let s = (speed * t).min(total);
        // Walk to the leg holding distance s (frames only move forward).
        while leg < lengths.len() && leg_start + lengths[leg] < s {
            leg_start += lengths[leg];
            leg += 1;
        }
        let pose = match (bodies.get(leg), bodies.get(leg + 1), lengths.get(leg)) {
            (Some(a), Some(b), Some(&len)) => {
                let u = if len > 0.0 {
                    ((s - leg_start) / len).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                let turn = normalize_angle(b.theta - a.theta);
                Pose2::new(
                    a.x + u * (b.x - a.x),
                    a.y + u * (b.y - a.y),
                    normalize_angle(a.theta + u * turn),
                )
            }
            _ => *bodies.last()?,
        };
        out.push((t, pose, leg));
    }
    Some(out)
}
