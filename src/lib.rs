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
//! // Written whole or not at all, and the overlay `detect -o` draws.
//! let out = tempfile::tempdir()?;
//! modelsight::write_atomic(&out.path().join("detections.json"), json.as_bytes())?;
//! let overlay = modelsight::detection_overlay(
//!     &frame,
//!     &loaded.camera,
//!     &report.model_lines,
//!     Some(&report.floor_region),
//!     &report.detections,
//! );
//! assert_eq!(overlay.dimensions(), frame.dimensions());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Reading a log ([`McapMessages`], streamed message by message, and
//! [`decode_message`], which gives camera frames and robot poses alike):
//!
//! ```
//! use modelsight::{Decoded, McapMessages, MessageKind, classify, decode_message};
//!
//! let log = concat!(env!("CARGO_MANIFEST_DIR"), "/runs/hallway-demo.mcap");
//! let (mut frames, mut poses) = (0, 0);
//! for m in McapMessages::open(log.as_ref())? {
//!     let m = m?;
//!     let Some(kind) = classify(&m.schema_name, &m.schema_encoding, &m.message_encoding) else {
//!         continue; // ground truth, or a channel nothing here decodes
//!     };
//!     match decode_message(&m, None)? {
//!         Decoded::Frame(image) => {
//!             assert_eq!(kind, MessageKind::Image);
//!             assert_eq!(image.dimensions(), (646, 486));
//!             frames += 1;
//!         }
//!         // The robot's pose in its global frame: metres, radians (REP 103).
//!         Decoded::Pose(p) => {
//!             assert!(p.pose.is_finite());
//!             poses += 1;
//!         }
//!     }
//! }
//! assert_eq!((frames, poses), (51, 51));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Running a batch ([`execute`] over a [`RunSpec`]: every frame of the logs
//! paired with its pose and run through the pipeline) writes `report.json`
//! and `timings.json` atomically, and returns the totals; [`run::FrameSink`]s
//! given to [`run::execute_with`] see every frame as well (the HTML page,
//! the annotated log):
//!
//! ```
//! use modelsight::{RunSpec, SceneFiles, Silent, execute};
//! use std::path::Path;
//! use std::sync::atomic::AtomicBool;
//!
//! let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
//! let scene = SceneFiles::new(
//!     &repo.join("worlds/spanagel-5th.ron"),
//!     &repo.join("cameras/yamabico-jvc.ron"),
//! )
//! .load()?;
//! let spec = RunSpec::new(vec![repo.join("tests/data/mcap/run_dev8.mcap")]);
//! let out = tempfile::tempdir()?;
//! let never = AtomicBool::new(false); // set it (from a signal) to stop early
//! let summary = execute(&spec, &scene, out.path(), &Silent, &never)?;
//! assert!(summary.complete);
//! assert_eq!(summary.report, out.path().join("report.json"));
//! assert_eq!(summary.totals.frames, 8);
//! let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary.report)?)?;
//! assert_eq!(report["frames"].as_array().map(Vec::len), Some(8));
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
#![warn(missing_docs)]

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
pub use frames::{FramedPose, Pose2, PoseFrame, StampedPose};
pub use output::write_atomic;
pub use pipeline::{
    DetectReport, LoadedScene, PipelineError, SceneFiles, Setup, StageTimings, run_frame,
};
pub use pixel::Pixel;
pub use record::{Decoded, McapMessages, MessageKind, RawMessage, classify, decode_message};
pub use report::detection_overlay;
pub use run::{RunError, RunSpec, RunSummary, Silent, execute};
pub use thresholds::Thresholds;
pub use view::scene::Scene;
pub use view::{ModelLine, ModelView, view_scene};
pub use vision::{ImageLine, LineExtractor, LineParams, image_lines, load_rgb};
pub use world::World;
