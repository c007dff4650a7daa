//! modelsight: model-based obstacle detection for a mobile robot's single
//! camera, after DeClue's 1993 NPS thesis on Yamabico-11.
//!
//! Data flows one way: `config` (RON files) -> `world` / `camera` /
//! `thresholds` -> model view -> image lines -> detections -> reports.
//! This crate is a library first; the `modelsight` binary is a thin CLI over it.
//!
//! The crate root re-exports what a program needs to run the pipeline:
//! load a scene's files ([`SceneFiles`]), build its surfaces once
//! ([`LoadedScene::scene`]), decode a frame with the limits every command
//! applies ([`load_rgb`]), and run every stage on it ([`run_frame`]), which
//! returns a [`DetectReport`] that serialises to the `detect` command's
//! JSON. The stages are usable one by one: [`view_scene`] (the model view),
//! [`image_lines`], [`detect()`](fn@detect) (matching, isolation, range, size,
//! avoidance).
//!
//! ```
//! use modelsight::{FramedPose, IsolationMethod, SceneFiles, load_rgb, run_frame};
//! use std::path::Path;
//!
//! let files = SceneFiles::new(
//!     Path::new("worlds/spanagel-5th.ron"),
//!     Path::new("cameras/yamabico-jvc.ron"),
//! );
//! let loaded = files.load()?; // warnings are in `loaded.warnings`
//! let scene = loaded.scene(); // once per world
//! let setup = loaded.setup(&scene, IsolationMethod::MultiObject, true);
//! let size = (loaded.camera.width, loaded.camera.height);
//! let frame = load_rgb(Path::new("runs/synthetic/hall-two-boxes.png"), Some(size))?;
//! // The pose in the world's vision frame: inches, heading from the hall's axis.
//! let pose = FramedPose::vision(49.0, 100.0, 0.0);
//! let (report, _timings) = run_frame(&setup, pose, &frame, "hall-two-boxes.png")?;
//! for o in &report.detections.obstacles {
//!     println!("{:.2} m ahead, {:.2} x {:.2} m", o.range_m, o.width_m, o.height_m);
//! }
//! assert_eq!(report.detections.obstacles.len(), 2);
//! let json = serde_json::to_string_pretty(&report)?; // what `detect --json` writes
//! # assert!(json.contains("\"obstacles\""));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Modules, bottom layer first (each uses only the ones before it; a test,
//! `tests/layers.rs`, holds that): [`input`] (bounded reads, image
//! decoding), [`units`], [`pixel`]; [`output`], [`draw`], [`config`];
//! [`frames`]; [`world`], [`camera`], [`record`]; [`thresholds`]; then the
//! two branches of model subtraction side by side, the model's [`view`] and
//! the image's [`vision`], independent of each other; [`export`];
//! [`detect`](mod@detect), where the branches meet; [`pipeline`];
//! [`calibrate`]; [`synth`]; [`report`]; [`map`]; [`run`]; [`validate`].
//! The renderer ([`view::render`]) stays in the library rather than behind
//! a feature: it costs no dependency, and the tests, the `render` command
//! and synthetic runs all need it.
//!
//! Cargo features: `cli` (default) builds the `modelsight` binary and turns
//! on the two below; `export` ([`export`]: SDF and glTF, with gltf and
//! quick-xml); `plan-png` (`world::plan::rasterize`, with resvg and the
//! system's fonts). A program that only detects obstacles or reads logs
//! depends on `modelsight = { default-features = false }`, without clap,
//! indicatif, notify or those crates.

// No function of the library over `too-many-lines-threshold` (clippy.toml)
// lines: a long one is split along the steps its comments name. Test
// code is exempt (a scenario's table reads best whole).
#![cfg_attr(not(test), warn(clippy::too_many_lines))]

pub mod calibrate;
pub mod camera;
pub mod config;
pub mod detect;
pub mod draw;
#[cfg(feature = "export")]
pub mod export;
pub mod frames;
pub mod input;
pub mod map;
pub mod output;
pub mod pipeline;
pub mod pixel;
pub mod record;
pub mod report;
pub mod run;
pub mod synth;
pub mod thresholds;
pub mod units;
pub mod validate;
pub mod view;
pub mod vision;
pub mod world;

pub use camera::Camera;
pub use config::{Diagnostic, LoadError};
pub use detect::{Detections, IsolationMethod, Obstacle, detect};
pub use frames::{FramedPose, Pose2, PoseFrame};
pub use pipeline::{
    DetectReport, LoadedScene, PipelineError, SceneFiles, Setup, StageTimings, run_frame,
};
pub use pixel::Pixel;
pub use report::detection_overlay;
pub use thresholds::Thresholds;
pub use view::scene::Scene;
pub use view::{ModelLine, ModelView, view_scene};
pub use vision::{ImageLine, LineExtractor, LineParams, image_lines, load_rgb};
pub use world::World;
