//! The first pass over a run's files: what channels each holds, every pose
//! of every pose topic, the ground truth, and each file's sha256, read in one
//! stream (the second pass, which processes the frames, needs the poses on
//! both sides of each frame, and a file may log its topics in any order).
//! Poses and ground truth are small (tens of bytes a message); images are
//! not kept.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::frames::Pose2;
use crate::record::{self, Decoded, GroundTruth, McapMessages, MessageKind, RawMessage};

use super::Problem;

/// What one channel (topic) of a file is.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ChannelInfo {
    pub schema_name: String,
    pub schema_encoding: String,
    pub message_encoding: String,
    /// `None` for a schema modelsight cannot decode.
    #[serde(skip)]
    pub kind: Option<MessageKind>,
    pub messages: u64,
}

/// One input file after the first pass.
#[derive(Debug, Clone)]
pub struct FileScan {
    /// The file as given.
    pub file: PathBuf,
    pub sha256: String,
    pub bytes: u64,
    /// By topic (sorted, so nothing depends on the file's channel ids).
    pub channels: BTreeMap<String, ChannelInfo>,
    /// Every decoded pose of every pose topic, in file order, by log time.
    pub poses: BTreeMap<String, Vec<(u64, Pose2)>>,
    /// Ground truth by the image log time it describes.
    pub truth: BTreeMap<u64, GroundTruth>,
    /// The log time of every image of each image topic, in file order
    /// (8 bytes a frame: where a time window starts, how many frames there are).
    pub image_times: BTreeMap<String, Vec<u64>>,
    /// Messages that could not be decoded, and where reading stopped early.
    pub problems: Vec<Problem>,
    /// Whether the file was read to its end.
    pub complete: bool,
}

/// Messages of one kind of problem listed one by one; more are counted.
const LISTED_PER_TOPIC: usize = 20;

/// A reader that hashes what passes through it.
struct Hashing<R> {
    inner: R,
    hash: Sha256,
    bytes: u64,
}

impl<R: Read> Read for Hashing<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.hash.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }
}

/// A reading error in words, without the file's name (a [`Problem`] has it).
pub(crate) fn reason_of(e: &record::RecordError) -> String {
    match e {
        record::RecordError::Mcap {
            messages, reason, ..
        } => format!("not a readable MCAP file after {messages} message(s): {reason}"),
        record::RecordError::Open { source, .. } => format!("cannot open the file: {source}"),
        record::RecordError::Message { reason, .. } => reason.clone(),
    }
}

/// Hex digits of a digest.
pub(crate) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The sha256 of a whole file, streamed.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    let mut h = Hashing {
        inner: BufReader::new(File::open(path)?),
        hash: Sha256::new(),
        bytes: 0,
    };
    std::io::copy(&mut h, &mut std::io::sink())?;
    Ok(hex(&h.hash.finalize()))
}

/// Read `path` once. `Err` only when it cannot be opened at all; a damaged
/// file gives what was read before the damage, with a problem saying where.
pub fn scan(path: &Path, truth_topic: &str) -> Result<FileScan, std::io::Error> {
    let file = File::open(path)?;
    let reader = Hashing {
        inner: BufReader::with_capacity(1 << 20, file),
        hash: Sha256::new(),
        bytes: 0,
    };
    let shown = path.display().to_string();
    let mut messages = McapMessages::from_reader(path, reader);
    let mut s = FileScan {
        file: path.to_path_buf(),
        sha256: String::new(),
        bytes: 0,
        channels: BTreeMap::new(),
        poses: BTreeMap::new(),
        truth: BTreeMap::new(),
        image_times: BTreeMap::new(),
        problems: Vec::new(),
        complete: true,
    };
    let mut listed: BTreeMap<String, (usize, u64)> = BTreeMap::new();
    let mut note = |s: &mut FileScan, m: &RawMessage, reason: String| {
        let e = listed.entry(m.topic.clone()).or_default();
        if e.0 < LISTED_PER_TOPIC {
            e.0 += 1;
            s.problems.push(Problem {
                file: shown.clone(),
                topic: Some(m.topic.clone()),
                log_time: Some(m.log_time),
                reason,
            });
        } else {
            e.1 += 1;
        }
    };
    for m in messages.by_ref() {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                s.complete = false;
                s.problems.push(Problem {
                    file: shown.clone(),
                    topic: None,
                    log_time: None,
                    reason: reason_of(&e),
                });
                break;
            }
        };
        let kind = record::classify(&m.schema_name, &m.schema_encoding, &m.message_encoding);
        let ch = s
            .channels
            .entry(m.topic.clone())
            .or_insert_with(|| ChannelInfo {
                schema_name: m.schema_name.clone(),
                schema_encoding: m.schema_encoding.clone(),
                message_encoding: m.message_encoding.clone(),
                kind,
                messages: 0,
            });
        ch.messages += 1;
        match kind {
            Some(MessageKind::Image) => {
                s.image_times
                    .entry(m.topic.clone())
                    .or_default()
                    .push(m.log_time);
            }
            Some(MessageKind::Pose) => match record::decode_message(&m, None) {
                Ok(Decoded::Pose(p)) => s
                    .poses
                    .entry(m.topic.clone())
                    .or_default()
                    .push((m.log_time, p.pose)),
                Ok(Decoded::Frame(_)) => {}
                Err(reason) => note(&mut s, &m, format!("pose not used: {reason}")),
            },
            None if m.topic == truth_topic => {
                if m.message_encoding != "json" {
                    note(
                        &mut s,
                        &m,
                        format!(
                            "ground truth in message encoding `{}`, not json",
                            m.message_encoding
                        ),
                    );
                    continue;
                }
                match GroundTruth::from_json(&m.data) {
                    Ok(g) => {
                        s.truth.insert(g.stamp_ns, g);
                    }
                    Err(reason) => note(&mut s, &m, format!("ground truth not used: {reason}")),
                }
            }
            None => {}
        }
    }
    for (topic, (_, more)) in listed {
        if more > 0 {
            s.problems.push(Problem {
                file: shown.clone(),
                topic: Some(topic),
                log_time: None,
                reason: format!("and {more} more message(s) like those above"),
            });
        }
    }
    // Hash the rest of a file whose reading stopped early, so the hash is
    // always the whole file's.
    let mut rest = messages.into_inner();
    std::io::copy(&mut rest, &mut std::io::sink())?;
    s.sha256 = hex(&rest.hash.finalize());
    s.bytes = rest.bytes;
    Ok(s)
}
