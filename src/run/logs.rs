//! The logs a run reads: regular files, the image and pose topics chosen
//! from their channels, and an image message decoded as a frame.

use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::record::{self, Decoded, MessageKind};

use super::scan;
use super::spec::{RunError, RunSpec};

/// Refuse logs that are not regular files, before anything is made: a log
/// is read as a file (skimmed, then streamed), and a FIFO would block the
/// first open forever and could not be read twice, a device has no end.
pub fn check_logs(mcaps: &[PathBuf]) -> Result<(), RunError> {
    for f in mcaps {
        if let Ok(meta) = std::fs::metadata(f)
            && !meta.is_file()
        {
            return Err(RunError::Input {
                file: f.display().to_string(),
                source: std::io::Error::other(format!(
                    "it is {}, not a regular file: `run` reads a log as a file (twice: once for when its messages come, once for them); copy the log to a file first",
                    crate::input::kind_of(&meta)
                )),
            });
        }
    }
    Ok(())
}

/// The image and pose topics of `spec`'s files (each file's summary, or a
/// read through one without), and how many frames the image topic logs.
pub(crate) fn open_topics(spec: &RunSpec) -> Result<(String, String, u64), RunError> {
    // The topics, from each file's summary (or a read through one without).
    let mut unreadable = Vec::new();
    let mut found: Vec<scan::Channels> = Vec::new();
    for f in &spec.mcaps {
        match scan::channels(f) {
            Ok(c) => {
                if c.topics.is_empty()
                    && let Some(why) = &c.damaged
                {
                    unreadable.push(format!("{}: {why}", f.display()));
                }
                found.push(c);
            }
            Err(e) => unreadable.push(format!("{}: cannot open the file: {e}", f.display())),
        }
    }
    let listed: Vec<&BTreeMap<String, scan::ChannelInfo>> =
        found.iter().map(|c| &c.topics).collect();
    if listed.iter().all(|t| t.is_empty()) {
        return Err(RunError::Unreadable {
            files: if unreadable.is_empty() {
                "the files hold no messages".into()
            } else {
                unreadable.join("; ")
            },
        });
    }
    let image_topic = choose_topic(&listed, MessageKind::Image, spec.image_topic.as_deref())?;
    let pose_topic = choose_topic(&listed, MessageKind::Pose, spec.pose_topic.as_deref())?;
    let logged_frames: u64 = listed
        .iter()
        .filter_map(|t| t.get(&image_topic))
        .map(|c| c.messages)
        .sum();
    Ok((image_topic, pose_topic, logged_frames))
}

/// The topic of `kind` to use: the one named (which must exist and be
/// decodable), or the only one there is.
pub(crate) fn choose_topic(
    files: &[&BTreeMap<String, scan::ChannelInfo>],
    kind: MessageKind,
    named: Option<&str>,
) -> Result<String, RunError> {
    let what = match kind {
        MessageKind::Image => "image",
        MessageKind::Pose => "pose",
    };
    let flag = format!("--{what}-topic");
    // Every topic of every file, with its schema (the first file's, where files differ).
    let mut all: BTreeMap<&str, &scan::ChannelInfo> = BTreeMap::new();
    for topics in files {
        for (t, c) in topics.iter() {
            all.entry(t.as_str()).or_insert(c);
        }
    }
    let candidates: Vec<(&str, &scan::ChannelInfo)> = all
        .iter()
        .filter(|(_, c)| c.kind == Some(kind))
        .map(|(t, c)| (*t, *c))
        .collect();
    let list = |v: &[(&str, &scan::ChannelInfo)]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.iter()
                .map(|(t, c)| format!("`{t}` ({}, {} messages)", c.schema_name, c.messages))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    let supported = match kind {
        MessageKind::Image => {
            "sensor_msgs/msg/Image, sensor_msgs/msg/CompressedImage, foxglove.RawImage, foxglove.CompressedImage"
        }
        MessageKind::Pose => {
            "geometry_msgs/msg/PoseStamped, geometry_msgs/msg/PoseWithCovarianceStamped, nav_msgs/msg/Odometry, foxglove.PoseInFrame"
        }
    };
    match named {
        Some(name) => match all.get(name) {
            Some(c) if c.kind == Some(kind) => Ok(name.to_string()),
            Some(c) => Err(RunError::Topic {
                message: format!(
                    "the {what} topic `{name}` has schema `{}` ({} / {}), which modelsight does not read as {what}s",
                    c.schema_name, c.schema_encoding, c.message_encoding
                ),
                help: format!(
                    "{what} schemas read: {supported}; {what} topics in the files: {}",
                    list(&candidates)
                ),
            }),
            None => Err(RunError::Topic {
                message: format!("no file has the {what} topic `{name}`"),
                help: format!("{what} topics in the files: {}", list(&candidates)),
            }),
        },
        None => match candidates.as_slice() {
            [(t, _)] => Ok(t.to_string()),
            [] => Err(RunError::Topic {
                message: format!("the files have no {what} topic modelsight reads"),
                help: format!(
                    "{what} schemas read: {supported}; topics in the files: {}",
                    list(&all.iter().map(|(t, c)| (*t, *c)).collect::<Vec<_>>())
                ),
            }),
            many => Err(RunError::Topic {
                message: format!(
                    "the files have {} {what} topics; choose one with {flag}",
                    many.len()
                ),
                help: format!("{what} topics: {}", list(many)),
            }),
        },
    }
}

/// An image message decoded whole, at the camera's size, or why not.
pub(crate) fn decode_frame(
    message: &record::RawMessage,
    camera: &crate::camera::Camera,
) -> Result<image::RgbImage, String> {
    match record::decode_message(message, Some((camera.width, camera.height)))? {
        Decoded::Frame(f) => Ok(f),
        Decoded::Pose(_) => Err("the message is a pose, not an image".into()),
    }
}
