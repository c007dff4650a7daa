//! What a file holds, before a run reads it: its channels (topic, schema,
//! encodings, message count), for choosing the image and pose topics and
//! for `validate`. An indexed file says so in its summary section, read by
//! seeking to the end; a file without one (an unfinished recording) is read
//! through once.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::record::{self, McapMessages, MessageKind};

/// An input file and its sha256 (as a report's header lists it).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct InputFile {
    /// `world`, `camera`, `camera_urdf`, `thresholds`, `manifest` or `mcap`.
    pub(crate) role: String,
    /// As given (manifest paths joined to the manifest's directory).
    pub(crate) file: String,
    pub(crate) sha256: String,
    pub(crate) bytes: u64,
}

/// What one channel (topic) of a file is.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub(crate) struct ChannelInfo {
    pub(crate) schema_name: String,
    pub(crate) schema_encoding: String,
    pub(crate) message_encoding: String,
    /// `None` for a schema modelsight cannot decode.
    #[serde(skip)]
    pub(crate) kind: Option<MessageKind>,
    pub(crate) messages: u64,
}

/// A file's channels by topic (sorted: nothing depends on channel ids).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Channels {
    pub(crate) topics: BTreeMap<String, ChannelInfo>,
    /// Why the file could not be read to its end, when it could not.
    pub(crate) damaged: Option<String>,
}

/// A reading error in words, without the file's name (a problem has it).
pub(crate) fn reason_of(e: &record::RecordError) -> String {
    match e {
        record::RecordError::Mcap {
            messages, reason, ..
        } => format!("not a readable MCAP file after {messages} message(s): {reason}"),
        record::RecordError::Open { source, .. } => format!("cannot open the file: {source}"),
        record::RecordError::Message { reason, .. }
        | record::RecordError::Damaged { reason, .. } => reason.clone(),
    }
}

/// The channels of the MCAP file at `path`: from its summary when it has
/// one, otherwise by reading it through. `Err` when it cannot be opened.
pub(crate) fn channels(path: &Path) -> std::io::Result<Channels> {
    if let Some(c) = summary_channels(path) {
        return Ok(c);
    }
    let mut out = Channels::default();
    // The first damage read past: when the file then ends, that is usually
    // why (a record refused), not the missing end the reader stops at.
    let mut first_damage: Option<String> = None;
    for m in McapMessages::open(path).map_err(|e| match e {
        record::RecordError::Open { source, .. } => source,
        other => std::io::Error::other(other.to_string()),
    })? {
        match m {
            Ok(m) => {
                let c = out
                    .topics
                    .entry(m.topic.clone())
                    .or_insert_with(|| ChannelInfo {
                        kind: record::classify(
                            &m.schema_name,
                            &m.schema_encoding,
                            &m.message_encoding,
                        ),
                        schema_name: m.schema_name,
                        schema_encoding: m.schema_encoding,
                        message_encoding: m.message_encoding,
                        messages: 0,
                    });
                c.messages += 1;
            }
            Err(e) if e.ends_file() => {
                let end = reason_of(&e);
                out.damaged = Some(match first_damage.take() {
                    Some(first) => format!("{first}; then {end}"),
                    None => end,
                });
                break;
            }
            // Damage read past (a chunk's CRC): the channels are still listed.
            Err(e) => {
                first_damage.get_or_insert_with(|| reason_of(&e));
            }
        }
    }
    Ok(out)
}

/// The channels a file's summary lists, with the message counts of its
/// statistics; `None` for a file without a summary (or a damaged one).
fn summary_channels(path: &Path) -> Option<Channels> {
    let mut file = File::open(path).ok()?;
    let size = file.metadata().ok()?.len();
    let summary = record::mcap_file::read_summary(&mut file, size).ok()??;
    // Without statistics the counts are unknown: read the file instead.
    let counts = summary.message_counts.as_ref()?;
    let mut topics: BTreeMap<String, ChannelInfo> = BTreeMap::new();
    for ch in &summary.channels {
        let n = counts.get(&ch.id).copied().unwrap_or(0);
        if n == 0 {
            continue;
        }
        let c = topics
            .entry(ch.topic.clone())
            .or_insert_with(|| ChannelInfo {
                kind: record::classify(&ch.schema_name, &ch.schema_encoding, &ch.message_encoding),
                schema_name: ch.schema_name.clone(),
                schema_encoding: ch.schema_encoding.clone(),
                message_encoding: ch.message_encoding.clone(),
                messages: 0,
            });
        c.messages += n;
    }
    Some(Channels {
        topics,
        damaged: None,
    })
}

/// A reader that hashes what passes through it.
pub(crate) struct Hashing<R> {
    pub(crate) inner: R,
    pub(crate) hash: Sha256,
    pub(crate) bytes: u64,
}

impl<R> Hashing<R> {
    pub(crate) fn new(inner: R) -> Hashing<R> {
        Hashing {
            inner,
            hash: Sha256::new(),
            bytes: 0,
        }
    }
}

impl<R: Read> Read for Hashing<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.hash.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }
}

impl<R: Read> Hashing<R> {
    /// Hash whatever is left, and give the whole stream's sha256 and length.
    pub(crate) fn finish(mut self) -> std::io::Result<(String, u64)> {
        std::io::copy(&mut self, &mut std::io::sink())?;
        Ok((hex(&self.hash.finalize()), self.bytes))
    }
}

/// Hex digits of a digest.
pub(crate) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The sha256 and length of a whole file, streamed.
pub(crate) fn sha256_file(path: &Path) -> std::io::Result<(String, u64)> {
    Hashing::new(BufReader::new(File::open(path)?)).finish()
}
