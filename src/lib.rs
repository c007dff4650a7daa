//! modelsight: model-based obstacle detection for a mobile robot's single
//! camera, after DeClue's 1993 NPS thesis on Yamabico-11.
//!
//! Data flows one way: `config` (RON files) -> `world` / `camera` /
//! `thresholds` -> model view -> image lines -> detections -> reports.
//! This crate is a library first; the `modelsight` binary is a thin CLI over it.

pub mod camera;
pub mod config;
pub mod detect;
pub mod draw;
pub mod frames;
pub mod input;
pub mod output;
pub mod pipeline;
pub mod pixel;
pub mod report;
pub mod thresholds;
pub mod units;
pub mod validate;
pub mod view;
pub mod vision;
pub mod world;
