//! Run manifests (`runs/*.ron`): what a recorded run reads and how, so that
//! a run is one file anyone can re-run. Paths are relative to the manifest.
//!
//! ```ron
//! Run(
//!     mcap: ["hallway-demo.mcap"],
//!     world: "../worlds/spanagel-5th.ron",
//!     camera: "../cameras/yamabico-jvc.ron",
//!     // Optional from here on.
//!     thresholds: "../cameras/yamabico-thresholds.ron",
//!     image_topic: "/camera/image_raw/compressed",
//!     pose_topic: "/robot/pose",
//!     pose_frame: robot,
//!     max_pose_gap_ms: 100.0,
//!     window: (from_s: 0.0, to_s: 30.0),
//!     stride: 1,
//!     clearance_m: 0.5,
//!     refine: true,
//! )
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::config::{FileKind, Issue, RonFile};
use crate::frames::PoseFrame;

/// A manifest as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename = "Run")]
pub struct RunFile {
    /// The MCAP file(s), processed in this order.
    pub(crate) mcap: Vec<String>,
    pub(crate) world: String,
    pub(crate) camera: String,
    #[serde(default)]
    pub(crate) thresholds: Option<String>,
    /// Found when the files have exactly one image (pose) topic.
    #[serde(default)]
    pub(crate) image_topic: Option<String>,
    #[serde(default)]
    pub(crate) pose_topic: Option<String>,
    /// The frame the logged poses are in: `robot` (metres, REP 103; the
    /// default) or `vision` (the world's frame and units).
    #[serde(default = "robot")]
    pub(crate) pose_frame: PoseFrame,
    #[serde(default = "default_gap_ms")]
    pub(crate) max_pose_gap_ms: f64,
    #[serde(default)]
    pub(crate) window: Option<Window>,
    #[serde(default = "one")]
    pub(crate) stride: u32,
    /// Overrides the thresholds' `avoidance.clearance_m`.
    #[serde(default)]
    pub(crate) clearance_m: Option<f64>,
    #[serde(default = "yes")]
    pub(crate) refine: bool,
}

/// A time window, seconds from each file's first image; either end open.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Window {
    #[serde(default)]
    pub(crate) from_s: Option<f64>,
    #[serde(default)]
    pub(crate) to_s: Option<f64>,
}

/// `a/b/../c` as `a/c`, without touching the file system (a `..` after a
/// link would be wrong, so only a plain name before it is removed), so that
/// reports name `worlds/x.ron` rather than `runs/../worlds/x.ron`.
fn tidy(p: &Path) -> PathBuf {
    use std::path::Component;
    let mut out: Vec<Component> = Vec::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir
                if matches!(out.last(), Some(Component::Normal(_)))
                    && !out.iter().collect::<PathBuf>().is_symlink() =>
            {
                out.pop();
            }
            other => out.push(other),
        }
    }
    if out.is_empty() {
        PathBuf::from(".")
    } else {
        out.iter().collect()
    }
}

fn robot() -> PoseFrame {
    PoseFrame::Robot
}
fn default_gap_ms() -> f64 {
    super::spec::DEFAULT_MAX_POSE_GAP_NS as f64 / 1e6
}
fn one() -> u32 {
    1
}
fn yes() -> bool {
    true
}

/// A manifest with its paths resolved from its directory and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct RunManifest {
    pub(crate) mcap: Vec<PathBuf>,
    /// The world file, resolved from the manifest's directory.
    pub world: PathBuf,
    /// The camera file, resolved from the manifest's directory.
    pub camera: PathBuf,
    /// The thresholds file, resolved; `None`: the shipped Yamabico profile.
    pub thresholds: Option<PathBuf>,
    pub(crate) image_topic: Option<String>,
    pub(crate) pose_topic: Option<String>,
    pub(crate) pose_frame: PoseFrame,
    pub(crate) max_pose_gap_ns: u64,
    pub(crate) window: Option<Window>,
    pub(crate) stride: u32,
    pub(crate) clearance_m: Option<f64>,
    pub(crate) refine: bool,
}

/// The largest pose gap a manifest may allow: a minute.
const MAX_GAP_MS: f64 = 60_000.0;

/// `rel` (the manifest's `field`, naming `what`) joined to the manifest's
/// directory `base`; an issue when it is not a regular file that exists.
fn resolve_input(
    base: &Path,
    field: String,
    rel: &str,
    what: &str,
    issues: &mut Vec<Issue>,
) -> PathBuf {
    let p = tidy(&base.join(rel));
    if let Ok(meta) = std::fs::metadata(&p)
        && !meta.is_file()
    {
        issues.push(
            Issue::error(
                "run::not_a_file",
                format!(
                    "{what} `{rel}` is {}, not a regular file",
                    crate::input::kind_of(&meta)
                ),
            )
            .at(field, "not a file")
            .help("name the file itself: a run reads its inputs as files (an MCAP log twice: once for when its messages come, once for them)"),
        );
    } else if !p.is_file() {
        issues.push(
            Issue::error(
                "run::missing_file",
                format!("{what} `{rel}` does not exist"),
            )
            .at(field, "not found")
            .help(format!(
                "paths in a manifest are relative to its directory ({})",
                if base.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    base
                }
                .display()
            )),
        );
    }
    p
}

/// The issues with a manifest's numbers and topics: a pose gap, stride,
/// clearance or window out of range, an empty topic.
fn check_settings(raw: &RunFile, issues: &mut Vec<Issue>) {
    let gap = raw.max_pose_gap_ms;
    if !(gap.is_finite() && (0.0..=MAX_GAP_MS).contains(&gap)) {
        issues.push(
            Issue::error(
                "run::out_of_range",
                format!("`max_pose_gap_ms` = {gap} is outside 0..{MAX_GAP_MS}"),
            )
            .at("max_pose_gap_ms", "out of range"),
        );
    }
    if raw.stride == 0 {
        issues.push(
            Issue::error(
                "run::out_of_range",
                "`stride` = 0: every k-th frame needs k >= 1",
            )
            .at("stride", "zero"),
        );
    }
    if let Some(c) = raw.clearance_m
        && !(c.is_finite() && (0.0..=10.0).contains(&c))
    {
        issues.push(
            Issue::error(
                "run::out_of_range",
                format!("`clearance_m` = {c} is outside 0..10 m"),
            )
            .at("clearance_m", "out of range"),
        );
    }
    if let Some(w) = raw.window {
        for (name, v) in [("from_s", w.from_s), ("to_s", w.to_s)] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                issues.push(
                    Issue::error(
                        "run::out_of_range",
                        format!("`window.{name}` = {v} is not a time from the first frame"),
                    )
                    .at(format!("window.{name}"), "not a time >= 0"),
                );
            }
        }
        if let (Some(a), Some(b)) = (w.from_s, w.to_s)
            && a > b
        {
            issues.push(
                Issue::error(
                    "run::empty_window",
                    format!("the window ends ({b} s) before it starts ({a} s)"),
                )
                .at("window", "empty"),
            );
        }
    }
    for (field, t) in [
        ("image_topic", &raw.image_topic),
        ("pose_topic", &raw.pose_topic),
    ] {
        if t.as_deref().is_some_and(str::is_empty) {
            issues.push(
                Issue::error("run::topic", format!("`{field}` is empty"))
                    .at(field, "empty")
                    .help("leave it out to find the topic, or name it: \"/camera/image_raw\""),
            );
        }
    }
}

impl RonFile for RunManifest {
    const KIND: FileKind = FileKind::Run;
    type Raw = RunFile;

    fn check(raw: RunFile, base: &Path) -> (Option<RunManifest>, Vec<Issue>) {
        let mut issues = Vec::new();
        let mut resolve = |field: String, rel: &str, what: &str| {
            resolve_input(base, field, rel, what, &mut issues)
        };
        let mcap: Vec<PathBuf> = raw
            .mcap
            .iter()
            .enumerate()
            .map(|(k, f)| resolve(format!("mcap[{k}]"), f, "the MCAP file"))
            .collect();
        let world = resolve("world".into(), &raw.world, "the world");
        let camera = resolve("camera".into(), &raw.camera, "the camera");
        let thresholds = raw
            .thresholds
            .as_deref()
            .map(|t| resolve("thresholds".into(), t, "the thresholds file"));
        if raw.mcap.is_empty() {
            issues.push(
                Issue::error("run::no_mcap", "the manifest names no MCAP file")
                    .at("mcap", "empty")
                    .help("list the recorded files: `mcap: [\"run.mcap\"]`"),
            );
        }
        check_settings(&raw, &mut issues);
        let gap = raw.max_pose_gap_ms;
        let m = RunManifest {
            mcap,
            world,
            camera,
            thresholds,
            image_topic: raw.image_topic,
            pose_topic: raw.pose_topic,
            pose_frame: raw.pose_frame,
            max_pose_gap_ns: (gap.clamp(0.0, MAX_GAP_MS) * 1e6).round() as u64,
            window: raw.window,
            stride: raw.stride,
            clearance_m: raw.clearance_m,
            refine: raw.refine,
        };
        (Some(m), issues)
    }
}

impl RunManifest {
    /// The run this manifest describes (the world, camera and thresholds
    /// are loaded by the caller).
    pub fn spec(&self) -> super::spec::RunSpec {
        let mut s = super::spec::RunSpec::new(self.mcap.clone());
        s.image_topic = self.image_topic.clone();
        s.pose_topic = self.pose_topic.clone();
        s.pose_frame = self.pose_frame;
        s.max_pose_gap_ns = self.max_pose_gap_ns;
        s.window_from_s = self.window.and_then(|w| w.from_s);
        s.window_to_s = self.window.and_then(|w| w.to_s);
        s.stride = self.stride;
        s.clearance_m = self.clearance_m;
        s.refine = self.refine;
        s
    }

    /// What `run` checks of a manifest's inputs before it starts, found by
    /// loading the files it names (as `validate` reports them): the world,
    /// the camera and the thresholds must load (each error is one at its
    /// field); of the MCAP files, each named topic must exist in a file and
    /// have a schema modelsight reads, a topic left out must be
    /// unambiguous, and some file must be readable. Files that cannot be
    /// read are findings too.
    pub(crate) fn check_inputs(&self) -> Vec<Issue> {
        let mut issues = self.check_scene_files();
        issues.extend(self.check_topics());
        issues
    }

    /// The world, camera and thresholds named load, or an error at their field.
    fn check_scene_files(&self) -> Vec<Issue> {
        let mut issues = Vec::new();
        let mut file =
            |field: &str,
             kind: &str,
             path: &Path,
             load: &dyn Fn(&Path) -> Result<(), crate::config::LoadError>| {
                if !path.is_file() {
                    return; // found by the manifest's own checks
                }
                if let Err(e) = load(path) {
                    let why = match &e {
                        crate::config::LoadError::Invalid { diagnostics, .. } => {
                            diagnostics.first().map_or_else(
                                || e.to_string(),
                                |d| format!("{} ({}:{}:{})", d.message, d.file, d.line, d.column),
                            )
                        }
                        _ => e.to_string(),
                    };
                    issues.push(
                        Issue::error(
                            "run::file",
                            format!("the {kind} file {} does not load: {why}", path.display()),
                        )
                        .at(field, format!("this {kind} file"))
                        .help(format!(
                            "`run` refuses it; `modelsight validate {}` shows every problem",
                            path.display()
                        )),
                    );
                }
            };
        file("world", "world", &self.world, &|p| {
            crate::world::World::load(p).map(|_| ())
        });
        file("camera", "camera", &self.camera, &|p| {
            crate::camera::Camera::load(p).map(|_| ())
        });
        if let Some(t) = &self.thresholds {
            file("thresholds", "thresholds", t, &|p| {
                crate::thresholds::Thresholds::load(p).map(|_| ())
            });
        }
        issues
    }

    /// Problems with the topics the manifest names, found by reading its
    /// MCAP files (as the run's first pass does).
    fn check_topics(&self) -> Vec<Issue> {
        let mut issues = Vec::new();
        let mut listed = Vec::new();
        for (k, f) in self.mcap.iter().enumerate() {
            if !f.is_file() {
                continue;
            }
            match super::scan::channels(f) {
                Ok(c) => {
                    if let Some(why) = &c.damaged {
                        issues.push(
                            Issue::warning("run::damaged_mcap", why.clone())
                                .at(format!("mcap[{k}]"), "damaged"),
                        );
                    }
                    listed.push(c.topics);
                }
                Err(e) => issues.push(
                    Issue::error(
                        "run::unreadable_mcap",
                        format!("cannot read {}: {e}", f.display()),
                    )
                    .at(format!("mcap[{k}]"), "unreadable"),
                ),
            }
        }
        if listed.iter().all(|t| t.is_empty()) {
            if !listed.is_empty() {
                // As `run` refuses it: there is nothing to run on.
                issues.push(
                    Issue::error(
                        "run::unreadable",
                        "no message can be read from the manifest's MCAP files",
                    )
                    .at("mcap", "no messages")
                    .help("are these MCAP files? a damaged file's messages before the damage are still used"),
                );
            }
            return issues;
        }
        let read: Vec<&std::collections::BTreeMap<String, super::scan::ChannelInfo>> =
            listed.iter().collect();
        for (kind, named, field) in [
            (
                crate::record::MessageKind::Image,
                &self.image_topic,
                "image_topic",
            ),
            (
                crate::record::MessageKind::Pose,
                &self.pose_topic,
                "pose_topic",
            ),
        ] {
            if let Err(e) = super::logs::choose_topic(&read, kind, named.as_deref()) {
                let super::spec::RunError::Topic { message, help } = e else {
                    continue;
                };
                let issue = Issue::error("run::topic", message).help(help);
                issues.push(if named.is_some() {
                    issue.at(field, "this topic")
                } else {
                    issue.at("mcap", "in these files")
                });
            }
        }
        issues
    }
}
