//! Streaming an MCAP file's messages in file order, record by record over
//! a buffered file: memory follows the largest record or chunk, bounded by
//! `MAX_RECORD_BYTES`, whatever the file's length.
//!
//! The records are framed here, not by the `mcap` crate's reader, for what
//! a robot that lost power or a damaged disk leaves behind:
//!
//! - **Lengths** inside every record are checked against the bytes the
//!   record has before anything is parsed or allocated (`record::layout`);
//!   a record's bytes are read as they come, never reserved from its
//!   claimed length.
//! - **A chunk cut short** (the last seconds before a power loss) is
//!   decompressed as a stream (zstd and lz4 frames decode block by block):
//!   every record complete before the cut is kept, and the error that ends
//!   the file says how many bytes of the chunk were lost.
//! - **A chunk whose CRC fails** is reported ([`RecordError::Damaged`],
//!   which does not end the file) and what parses of it is kept, each
//!   message marked ([`RawMessage::damaged`]); reading goes on with the
//!   next record.
//! - The data section's and the summary's CRCs are checked where the writer
//!   stored them (a CRC of 0 means none, as rosbags writes).
//!
//! [`read_summary`] reads a file's summary section (channels, statistics,
//! chunk indexes) from its end, with the same checks.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::records::{Record, op};

use super::layout::{self, Fields};

/// The largest record (a chunk, usually) read, and the largest chunk
/// decompressed: a record that says it is longer is an error, not an
/// allocation. Sixteen raw full-HD frames fit.
pub(crate) const MAX_RECORD_BYTES: usize = 256 << 20;

/// The magic bytes an MCAP file starts and ends with.
const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Why a recorded file, or a message in it, cannot be used.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum RecordError {
    /// The file cannot be opened.
    #[error("cannot open {file}: {source}")]
    #[diagnostic(code(record::open))]
    Open {
        /// The file, as given.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not MCAP, or is cut or damaged so that nothing after this point can be read.
    #[error("{file}: not a readable MCAP file after {messages} message(s): {reason}")]
    #[diagnostic(
        code(record::mcap),
        help("the messages before this point were read; a truncated or damaged log ends here")
    )]
    Mcap {
        /// The file, as given.
        file: String,
        /// Messages read before the point.
        messages: u64,
        /// What is wrong there.
        reason: String,
    },
    /// Damage that does not end the file: reading goes on after it.
    #[error("{file}: {reason}")]
    #[diagnostic(
        code(record::damaged),
        help("what could be read of the damaged part is kept, marked as damaged")
    )]
    Damaged {
        /// The file, as given.
        file: String,
        /// What is damaged (a chunk's CRC, a cut inside a chunk).
        reason: String,
    },
    /// A message that cannot be decoded; the file reads on.
    #[error("{file}: message on `{topic}` at {log_time} ns: {reason}")]
    #[diagnostic(code(record::message))]
    Message {
        /// The file, as given.
        file: String,
        /// The message's topic.
        topic: String,
        /// The message's log time, nanoseconds.
        log_time: u64,
        /// Why it cannot be decoded.
        reason: String,
    },
}

impl RecordError {
    /// Whether nothing more is read from the file after this error.
    pub fn ends_file(&self) -> bool {
        matches!(self, RecordError::Open { .. } | RecordError::Mcap { .. })
    }
}

/// One message as logged, before decoding.
#[derive(Debug, Clone)]
pub struct RawMessage {
    /// The channel's topic (`/camera/image_raw`).
    pub topic: String,
    /// The schema's name (`sensor_msgs/msg/Image`) and encoding (`ros2msg`).
    pub schema_name: String,
    /// The schema's encoding (`ros2msg`, `protobuf`, `jsonschema`).
    pub schema_encoding: String,
    /// The schema's definition as logged (a ROS 2 message text, a
    /// protobuf `FileDescriptorSet`); empty without a schema. Shared by
    /// every message of its channel, so it is not copied per message.
    pub schema_data: Arc<[u8]>,
    /// The message encoding (`cdr`, `protobuf`, `json`).
    pub message_encoding: String,
    /// Log time, nanoseconds.
    pub log_time: u64,
    /// The message's bytes, in `message_encoding`.
    pub data: Vec<u8>,
    /// Set when the message comes from a damaged chunk (its CRC fails, or
    /// the file is cut inside it): what is wrong with the chunk, in words.
    pub damaged: Option<Arc<str>>,
}

/// A schema as logged.
#[derive(Debug, Clone)]
struct SchemaInfo {
    name: String,
    encoding: String,
    data: Arc<[u8]>,
}

/// A channel as logged.
#[derive(Debug, Clone)]
struct ChannelInfo {
    topic: String,
    message_encoding: String,
    schema_id: u16,
}

/// A reader that counts the bytes taken from it and feeds them to the
/// CRC being computed (the data section's, then the summary's).
struct Counted<R> {
    inner: R,
    offset: u64,
    crc: Option<crc32fast::Hasher>,
}

impl<R: Read> Counted<R> {
    /// Up to `n` bytes, as many as the input has: the buffer grows as the
    /// bytes come, so a length claimed by the file is never reserved. Fed
    /// to the CRC being computed.
    fn read_upto(&mut self, n: u64) -> std::io::Result<Vec<u8>> {
        let out = self.read_unhashed(n)?;
        self.hash(&out);
        Ok(out)
    }

    /// [`Counted::read_upto`] without feeding the CRC (the caller decides).
    fn read_unhashed(&mut self, n: u64) -> std::io::Result<Vec<u8>> {
        let mut out = Vec::with_capacity(n.min(1 << 16) as usize);
        (&mut self.inner).take(n).read_to_end(&mut out)?;
        self.offset += out.len() as u64;
        Ok(out)
    }

    fn hash(&mut self, bytes: &[u8]) {
        if let Some(c) = &mut self.crc {
            c.update(bytes);
        }
    }
}

/// A chunk's records, decompressed, being handed out one by one.
struct OpenChunk {
    records: Vec<u8>,
    pos: usize,
    /// Where the chunk record starts in the file.
    offset: u64,
    damaged: Option<Arc<str>>,
    /// The file is cut inside this chunk: (compressed bytes in the file,
    /// compressed bytes the chunk has, its uncompressed size).
    cut: Option<(u64, u64, u64)>,
    /// Messages of this chunk handed out.
    messages: u64,
    /// Where the chunk record ends in the file.
    end: u64,
    /// Records of the chunk handed out (messages or not).
    record: usize,
    /// By record: the earliest log time of the messages from that record on.
    earliest: Vec<u64>,
}

/// By record of a chunk's `records`, the earliest log time of the messages
/// from that record on (`u64::MAX` past the last message).
fn earliest_by_record(records: &[u8]) -> Vec<u64> {
    let mut times = Vec::new();
    let mut at = 0usize;
    while records.len() - at >= 9 {
        let len = u64::from_le_bytes(records[at + 1..at + 9].try_into().unwrap_or([0; 8]));
        if len > (records.len() - at - 9) as u64 {
            break;
        }
        let body = &records[at + 9..at + 9 + len as usize];
        times.push(match (records[at], body.get(6..14)) {
            (op::MESSAGE, Some(t)) => u64::from_le_bytes(t.try_into().unwrap_or([0; 8])),
            _ => u64::MAX,
        });
        at += 9 + len as usize;
    }
    let mut earliest = u64::MAX;
    for t in times.iter_mut().rev() {
        earliest = earliest.min(*t);
        *t = earliest;
    }
    times
}

/// Where reading is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    Magic,
    Data,
    /// After the Data End record: the summary, then the footer.
    Summary,
    Done,
}

/// The messages of one MCAP file, in file order (which need not be
/// log-time order). An error that ends the file ([`RecordError::ends_file`]:
/// truncation, a record longer than `MAX_RECORD_BYTES`, a record whose
/// fields overrun it) is yielded last; what came before it stands. Damage
/// that does not end the file ([`RecordError::Damaged`]) is yielded where
/// it is met, and reading goes on.
pub struct McapMessages<R = BufReader<File>> {
    file: PathBuf,
    input: Counted<R>,
    stage: Stage,
    read: u64,
    schemas: HashMap<u16, SchemaInfo>,
    channels: HashMap<u16, ChannelInfo>,
    chunk: Option<OpenChunk>,
    /// Errors to yield before reading on (a damaged chunk's, after its
    /// messages; the cut that ends the file).
    queued: std::collections::VecDeque<RecordError>,
}

impl McapMessages {
    /// Stream the messages of the MCAP file at `path`, in the file's order. An error here means the
    /// file cannot be opened; what goes wrong later comes as items.
    pub fn open(path: &Path) -> Result<McapMessages, RecordError> {
        let file = File::open(path).map_err(|source| RecordError::Open {
            file: path.display().to_string(),
            source,
        })?;
        Ok(McapMessages::from_reader(path, BufReader::new(file)))
    }
}

impl<R: Read> McapMessages<R> {
    /// The messages of an MCAP stream from any reader; `file` names it in errors.
    pub fn from_reader(file: &Path, reader: R) -> McapMessages<R> {
        McapMessages {
            file: file.to_path_buf(),
            input: Counted {
                inner: reader,
                offset: 0,
                crc: Some(crc32fast::Hasher::new()),
            },
            stage: Stage::Magic,
            read: 0,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            chunk: None,
            queued: std::collections::VecDeque::new(),
        }
    }

    /// The reader, positioned wherever reading stopped.
    pub(crate) fn into_inner(self) -> R {
        self.input.inner
    }

    /// The earliest log time a message of the file not yet handed out can
    /// have, by `map` (this file's [`TimeMap`]): of the chunk being handed
    /// out, its messages still to come (their times are known once it is
    /// decompressed), and of the file after it, what the map says.
    pub(crate) fn earliest_unread(&self, map: &TimeMap) -> u64 {
        match &self.chunk {
            Some(c) => c
                .earliest
                .get(c.record)
                .copied()
                .unwrap_or(u64::MAX)
                .min(map.earliest_from(c.end)),
            None => map.earliest_from(self.input.offset),
        }
    }

    fn fatal(&mut self, reason: String) -> RecordError {
        self.stage = Stage::Done;
        self.chunk = None;
        RecordError::Mcap {
            file: self.file.display().to_string(),
            messages: self.read,
            reason,
        }
    }

    fn damaged(&self, reason: String) -> RecordError {
        RecordError::Damaged {
            file: self.file.display().to_string(),
            reason,
        }
    }

    fn io(&mut self, e: std::io::Error) -> RecordError {
        self.fatal(format!("cannot read the file: {e}"))
    }

    /// A message record's body as a message, with its channel and schema.
    fn message(&self, body: &[u8], damaged: Option<Arc<str>>) -> Result<RawMessage, String> {
        let mut f = Fields::new(body, "Message");
        let channel = f.u16("channel_id")?;
        f.u32("sequence")?;
        let log_time = f.u64("log_time")?;
        f.u64("publish_time")?;
        let data = f.rest().to_vec();
        let ch = self
            .channels
            .get(&channel)
            .ok_or_else(|| format!("a message at {log_time} ns is on channel {channel}, which no Channel record defines"))?;
        let (schema_name, schema_encoding, schema_data) = match self.schemas.get(&ch.schema_id) {
            Some(s) => (s.name.clone(), s.encoding.clone(), s.data.clone()),
            None if ch.schema_id == 0 => (String::new(), String::new(), Arc::from(&[][..])),
            None => {
                return Err(format!(
                    "channel {channel} (`{}`) uses schema {}, which no Schema record defines",
                    ch.topic, ch.schema_id
                ));
            }
        };
        Ok(RawMessage {
            topic: ch.topic.clone(),
            schema_name,
            schema_encoding,
            schema_data,
            message_encoding: ch.message_encoding.clone(),
            log_time,
            data,
            damaged,
        })
    }

    /// Learn a Schema or Channel record (at the top level or in a chunk).
    fn definition(&mut self, opcode: u8, body: &[u8]) -> Result<(), String> {
        match layout::parse(opcode, body)? {
            Record::Schema { header, data } => {
                self.schemas.insert(
                    header.id,
                    SchemaInfo {
                        name: header.name,
                        encoding: header.encoding,
                        data: Arc::from(&data[..]),
                    },
                );
            }
            Record::Channel(c) => {
                self.channels.insert(
                    c.id,
                    ChannelInfo {
                        topic: c.topic,
                        message_encoding: c.message_encoding,
                        schema_id: c.schema_id,
                    },
                );
            }
            _ => {}
        }
        Ok(())
    }

    /// The next record of the open chunk: a message, or `None` when the
    /// chunk is done (then whatever it leaves to report is queued).
    fn next_in_chunk(&mut self) -> Option<Result<RawMessage, RecordError>> {
        loop {
            let c = self.chunk.as_mut()?;
            let left = &c.records[c.pos..];
            let n = left.len() as u64;
            let len = (n >= 9).then(|| u64::from_le_bytes(left[1..9].try_into().unwrap_or([0; 8])));
            let Some(len) = len.filter(|&l| l <= n - 9) else {
                // The chunk's records end here: at its end, at the cut, or
                // where a damaged length overruns it.
                let c = self.chunk.take()?;
                self.finish_chunk(c, n);
                return None;
            };
            let opcode = left[0];
            let body = left[9..9 + len as usize].to_vec();
            c.pos += 9 + len as usize;
            c.record += 1;
            let damaged = c.damaged.clone();
            match opcode {
                op::MESSAGE => match self.message(&body, damaged) {
                    Ok(m) => {
                        self.read += 1;
                        if let Some(c) = self.chunk.as_mut() {
                            c.messages += 1;
                        }
                        return Some(Ok(m));
                    }
                    Err(why) => return Some(Err(self.damaged(why))),
                },
                op::SCHEMA | op::CHANNEL => {
                    if let Err(why) = self.definition(opcode, &body) {
                        return Some(Err(self.damaged(why)));
                    }
                }
                // Nothing else belongs in a chunk; skipped.
                _ => {}
            }
        }
    }

    /// A chunk's records are all handed out; `left` bytes of them did not
    /// form a record.
    fn finish_chunk(&mut self, c: OpenChunk, left: u64) {
        let at = c.offset;
        if let Some((have, whole, size)) = c.cut {
            let kept = c.pos as u64;
            let lost = size.saturating_sub(kept);
            let e = self.fatal(format!(
                "the file is cut inside the chunk at byte {at} ({have} of its {whole} compressed bytes are in the file): its first {} message(s) are kept, {lost} of its {size} bytes of records are lost",
                c.messages
            ));
            self.queued.push_back(e);
            return;
        }
        if left > 0 && c.damaged.is_none() {
            let e = self.damaged(format!(
                "the chunk at byte {at} ends with {left} byte(s) that are not a whole record (damaged): its {} message(s) before them are kept",
                c.messages
            ));
            self.queued.push_back(e);
        }
    }

    /// Open the chunk whose record (`body`, `truncated` when the file ends
    /// inside it) starts at `offset`. Errors are queued.
    fn open_chunk(&mut self, body: Vec<u8>, offset: u64, claimed: u64, truncated: bool) {
        let mut f = Fields::new(&body, "Chunk");
        let header = (|| -> Result<(u64, u32, String, u64), String> {
            f.u64("message_start_time")?;
            f.u64("message_end_time")?;
            let size = f.u64("uncompressed_size")?;
            let crc = f.u32("uncompressed_crc")?;
            let compression = f.string("compression")?.to_string();
            let records_len = f.u64("records length")?;
            Ok((size, crc, compression, records_len))
        })();
        let (size, crc, compression, records_len) = match header {
            Ok(h) => h,
            Err(why) => {
                let e = if truncated {
                    self.fatal(format!(
                        "the file is cut inside the header of the chunk at byte {offset}: {why}"
                    ))
                } else {
                    self.damaged(format!(
                        "the chunk at byte {offset} is damaged ({why}): skipped"
                    ))
                };
                self.queued.push_back(e);
                return;
            }
        };
        let stored = f.rest();
        if !truncated && stored.len() as u64 != records_len {
            let e = self.damaged(format!(
                "the chunk at byte {offset} says its records are {records_len} bytes, and it holds {}: skipped",
                stored.len()
            ));
            self.queued.push_back(e);
            return;
        }
        if size > MAX_RECORD_BYTES as u64 {
            let e = self.damaged(format!(
                "the chunk at byte {offset} says it holds {size} bytes of records, more than the {MAX_RECORD_BYTES} byte limit: skipped"
            ));
            self.queued.push_back(e);
            return;
        }
        let (records, stopped) = match decompress(&compression, stored, size) {
            Ok(r) => r,
            Err(why) => {
                let e = self.damaged(format!("the chunk at byte {offset}: {why}: skipped"));
                self.queued.push_back(e);
                return;
            }
        };
        let mut damaged: Option<Arc<str>> = None;
        if truncated {
            damaged = Some(Arc::from(format!(
                "the file is cut inside this chunk (at byte {offset}); its CRC cannot be checked"
            )));
        } else if let Some(why) = stopped {
            damaged = Some(Arc::from(format!(
                "the chunk at byte {offset} does not decompress whole ({why})"
            )));
        } else if records.len() as u64 != size {
            damaged = Some(Arc::from(format!(
                "the chunk at byte {offset} decompresses to {} bytes, not the {size} it says",
                records.len()
            )));
        } else if crc != 0 && crc32fast::hash(&records) != crc {
            damaged = Some(Arc::from(format!(
                "the chunk at byte {offset} fails its CRC (stored {crc:#010x}, computed {:#010x})",
                crc32fast::hash(&records)
            )));
        }
        if let (Some(why), false) = (&damaged, truncated) {
            let e = self.damaged(format!(
                "{why}: what parses of it is kept, its frames marked `damaged`"
            ));
            self.queued.push_back(e);
        }
        self.chunk = Some(OpenChunk {
            earliest: earliest_by_record(&records),
            records,
            pos: 0,
            offset,
            damaged,
            cut: truncated.then(|| {
                let header = 8 + 8 + 8 + 4 + 4 + compression.len() as u64 + 8;
                (stored.len() as u64, claimed.saturating_sub(header), size)
            }),
            messages: 0,
            end: offset.saturating_add(9).saturating_add(claimed),
            record: 0,
        });
    }

    /// Read the next top-level record and act on it; a message comes back
    /// as `Some`, other records as `None` (read on).
    fn next_record(&mut self) -> Result<Option<RawMessage>, RecordError> {
        let at = self.input.offset;
        let head = self.input.read_unhashed(9).map_err(|e| self.io(e))?;
        if head.is_empty() {
            return Err(self.fatal(match self.stage {
                Stage::Summary => "the file ends without its footer (cut short?)".into(),
                _ => format!(
                    "the file ends at byte {at} without its data-end record, summary or footer (cut short?)"
                ),
            }));
        }
        if head.len() < 9 {
            return Err(self.fatal(format!(
                "the file is cut inside a record's header at byte {at}"
            )));
        }
        let opcode = head[0];
        let len = u64::from_le_bytes(head[1..9].try_into().unwrap_or([0; 8]));
        if len > MAX_RECORD_BYTES as u64 {
            return Err(self.fatal(format!(
                "a {} record at byte {at} says it is {len} bytes long, more than the {MAX_RECORD_BYTES} byte limit",
                layout::name(opcode)
            )));
        }
        match opcode {
            op::DATA_END => return self.data_end(at, len).map(|()| None),
            op::FOOTER => return self.footer(&head, at, len).map(|()| None),
            _ => self.input.hash(&head),
        }
        let body = self.input.read_upto(len).map_err(|e| self.io(e))?;
        let truncated = (body.len() as u64) < len;
        if opcode == op::CHUNK {
            self.open_chunk(body, at, len, truncated);
            return Ok(None);
        }
        if truncated {
            return Err(self.fatal(format!(
                "the file is cut inside a {} record at byte {at}: {} of its {len} bytes are in the file",
                layout::name(opcode),
                body.len()
            )));
        }
        match opcode {
            op::MESSAGE => match self.message(&body, None) {
                Ok(m) => {
                    self.read += 1;
                    return Ok(Some(m));
                }
                Err(why) => return Err(self.damaged(why)),
            },
            op::SCHEMA | op::CHANNEL => {
                if let Err(why) = self.definition(opcode, &body) {
                    // Without its definition the channel's messages cannot
                    // be read; the rest can.
                    return Err(self.damaged(format!("a record at byte {at}: {why}")));
                }
            }
            _ => layout::check(opcode, &body)
                .map_err(|why| self.fatal(format!("a record at byte {at}: {why}")))?,
        }
        Ok(None)
    }

    /// The Data End record (its head read): the data section's CRC, which
    /// covers every byte before this record, then the summary's begins.
    fn data_end(&mut self, at: u64, len: u64) -> Result<(), RecordError> {
        let computed = self.input.crc.take().map(|c| c.finalize());
        let body = self.input.read_unhashed(len).map_err(|e| self.io(e))?;
        if (body.len() as u64) < len {
            return Err(self.fatal(format!(
                "the file is cut inside the data-end record at byte {at}"
            )));
        }
        let stored = Fields::new(&body, "Data End")
            .u32("data_section_crc")
            .map_err(|e| self.fatal(e))?;
        self.stage = Stage::Summary;
        self.input.crc = Some(crc32fast::Hasher::new());
        match computed {
            Some(c) if stored != 0 && c != stored => Err(self.damaged(format!(
                "the data section fails its CRC (stored {stored:#010x}, computed {c:#010x}): some record before byte {at} is damaged"
            ))),
            _ => Ok(()),
        }
    }

    /// The Footer record (its head read): the summary's CRC, which covers
    /// the summary section and the footer up to the CRC; then the magic.
    fn footer(&mut self, head: &[u8], at: u64, len: u64) -> Result<(), RecordError> {
        let summary = self.stage == Stage::Summary;
        self.input.hash(head);
        let body = self.input.read_unhashed(len).map_err(|e| self.io(e))?;
        let mut f = Fields::new(&body, "Footer");
        let stored = (|| -> Result<u32, String> {
            f.u64("summary_start")?;
            f.u64("summary_offset_start")?;
            f.u32("summary_crc")
        })()
        .map_err(|e| {
            self.fatal(format!(
                "the file is cut inside its footer at byte {at} ({e})"
            ))
        })?;
        self.input.hash(&body[..16]);
        let computed = self.input.crc.take().map(|c| c.finalize());
        let magic = self.input.read_unhashed(8).map_err(|e| self.io(e))?;
        self.stage = Stage::Done;
        if magic != MAGIC {
            return Err(self.fatal(
                "the file does not end with the MCAP magic after its footer (cut short?)".into(),
            ));
        }
        match computed {
            Some(c) if summary && stored != 0 && c != stored => Err(self.damaged(format!(
                "the summary section fails its CRC (stored {stored:#010x}, computed {c:#010x}): the file's index is damaged (its messages were read in full)"
            ))),
            _ => Ok(()),
        }
    }
}

/// Decompress a chunk's records (`compression` as the chunk names it) into
/// at most `size` bytes, as a stream: a chunk cut short gives what its
/// complete blocks hold. Returns the bytes and, when decompression stopped
/// early, why. `Err` for a compression not read.
fn decompress(
    compression: &str,
    stored: &[u8],
    size: u64,
) -> Result<(Vec<u8>, Option<String>), String> {
    // Grown as the output comes: `size` is the file's claim.
    let mut out = Vec::with_capacity((stored.len() as u64).min(size).min(1 << 24) as usize);
    let result = match compression {
        "" => {
            out.extend_from_slice(&stored[..(size.min(stored.len() as u64)) as usize]);
            Ok(())
        }
        "zstd" => zstd::stream::read::Decoder::with_buffer(stored)
            .and_then(|d| d.take(size).read_to_end(&mut out).map(|_| ())),
        "lz4" => {
            lz4::Decoder::new(stored).and_then(|d| d.take(size).read_to_end(&mut out).map(|_| ()))
        }
        other => {
            return Err(format!(
                "compression `{other}` is not one modelsight reads (zstd, lz4 or none)"
            ));
        }
    };
    Ok((out, result.err().map(|e| e.to_string())))
}

impl<R: Read> Iterator for McapMessages<R> {
    type Item = Result<RawMessage, RecordError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(e) = self.queued.pop_front() {
                return Some(Err(e));
            }
            if self.chunk.is_some() {
                match self.next_in_chunk() {
                    Some(item) => return Some(item),
                    None => continue,
                }
            }
            match self.stage {
                Stage::Done => return None,
                Stage::Magic => {
                    let m = match self.input.read_upto(8) {
                        Ok(m) => m,
                        Err(e) => return Some(Err(self.io(e))),
                    };
                    if m != MAGIC {
                        return Some(Err(self.fatal(
                            "it does not start with the MCAP magic (is it an MCAP file?)".into(),
                        )));
                    }
                    self.stage = Stage::Data;
                }
                Stage::Data | Stage::Summary => match self.next_record() {
                    Ok(Some(m)) => return Some(Ok(m)),
                    Ok(None) => {}
                    Err(e) => return Some(Err(e)),
                },
            }
        }
    }
}

/// A file's summary section, as far as runs use it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    pub(crate) channels: Vec<SummaryChannel>,
    /// Messages per channel id, from the Statistics record (when there is one).
    pub(crate) message_counts: Option<std::collections::BTreeMap<u16, u64>>,
    /// Every chunk, from the Chunk Index records, in file order.
    pub(crate) chunks: Vec<ChunkSpan>,
}

/// A channel as the summary lists it, with its schema's name and encoding.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct SummaryChannel {
    pub(crate) id: u16,
    pub(crate) topic: String,
    pub(crate) message_encoding: String,
    pub(crate) schema_name: String,
    pub(crate) schema_encoding: String,
}

/// Where a chunk lies in its file and the log times of its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ChunkSpan {
    /// The chunk record's first byte, and its length with its opcode and length.
    pub(crate) offset: u64,
    pub(crate) length: u64,
    pub(crate) start_ns: u64,
    pub(crate) end_ns: u64,
}

/// Read the summary section of an MCAP file of `size` bytes from its end
/// (the footer names where it starts). `Ok(None)` for a file without one
/// (an unfinished recording, or a writer that wrote none); `Err` says what
/// is wrong with a summary that is there. Every record is checked as the
/// streaming reader checks it, and the summary's CRC where stored.
pub fn read_summary<R: Read + std::io::Seek>(
    reader: &mut R,
    size: u64,
) -> Result<Option<Summary>, String> {
    use std::io::SeekFrom;
    const FOOTER: u64 = 9 + 20;
    if size < 8 + FOOTER + 8 {
        return Ok(None);
    }
    let io = |e: std::io::Error| format!("cannot read the file: {e}");
    let footer_at = size - 8 - FOOTER;
    reader.seek(SeekFrom::Start(footer_at)).map_err(io)?;
    let mut tail = [0u8; (FOOTER + 8) as usize];
    reader.read_exact(&mut tail).map_err(io)?;
    if &tail[FOOTER as usize..] != MAGIC
        || tail[0] != op::FOOTER
        || tail[1..9] != 20u64.to_le_bytes()
    {
        return Ok(None);
    }
    let mut f = Fields::new(&tail[9..29], "Footer");
    let start = f.u64("summary_start")?;
    f.u64("summary_offset_start")?;
    let stored = f.u32("summary_crc")?;
    if start == 0 {
        return Ok(None);
    }
    if start < 8 || start > footer_at {
        return Err(format!(
            "the footer says the summary starts at byte {start}, outside the file's {size} bytes before it"
        ));
    }
    reader.seek(SeekFrom::Start(start)).map_err(io)?;
    let mut input = Counted {
        inner: reader.take(footer_at - start),
        offset: start,
        crc: Some(crc32fast::Hasher::new()),
    };
    let mut out = Summary::default();
    let mut schemas: HashMap<u16, (String, String)> = HashMap::new();
    let mut channels = Vec::new();
    while input.offset < footer_at {
        let at = input.offset;
        let head = input.read_upto(9).map_err(io)?;
        let len = match head[..] {
            [_, a, b, c, d, e, g, h, i] => u64::from_le_bytes([a, b, c, d, e, g, h, i]),
            _ => {
                return Err(format!(
                    "the summary is cut inside a record's header at byte {at}"
                ));
            }
        };
        if len > (footer_at - input.offset).min(MAX_RECORD_BYTES as u64) {
            return Err(format!(
                "a {} record of the summary at byte {at} says it is {len} bytes long, more than the summary holds",
                layout::name(head[0])
            ));
        }
        let body = input.read_upto(len).map_err(io)?;
        match layout::parse(head[0], &body).map_err(|e| format!("the summary at byte {at}: {e}"))? {
            Record::Schema { header, .. } => {
                schemas.insert(header.id, (header.name, header.encoding));
            }
            Record::Channel(c) => channels.push(c),
            Record::Statistics(s) => out.message_counts = Some(s.channel_message_counts),
            Record::ChunkIndex(c) => out.chunks.push(ChunkSpan {
                offset: c.chunk_start_offset,
                length: c.chunk_length,
                start_ns: c.message_start_time,
                end_ns: c.message_end_time,
            }),
            _ => {}
        }
    }
    if let Some(mut crc) = input.crc.take() {
        crc.update(&tail[..9 + 16]);
        let computed = crc.finalize();
        if stored != 0 && computed != stored {
            return Err(format!(
                "the summary section fails its CRC (stored {stored:#010x}, computed {computed:#010x})"
            ));
        }
    }
    out.channels = channels
        .into_iter()
        .map(|c| {
            let (schema_name, schema_encoding) =
                schemas.get(&c.schema_id).cloned().unwrap_or_default();
            SummaryChannel {
                id: c.id,
                topic: c.topic,
                message_encoding: c.message_encoding,
                schema_name,
                schema_encoding,
            }
        })
        .collect();
    out.chunks.sort_by_key(|c| c.offset);
    Ok(Some(out))
}

/// When the messages of a file may come, by where they lie in it: for each
/// part of the file (a chunk, or a run of messages outside chunks), the
/// earliest log time of any message in that part or after it. With it, a
/// reader that has read a file up to some byte knows the earliest log time
/// anything still unread can have ([`TimeMap::earliest_from`]), whatever
/// the order the file was written in.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TimeMap {
    /// (the part's end offset, the earliest log time from that part on), in
    /// file order; the times never decrease.
    parts: Vec<(u64, u64)>,
}

/// Messages outside chunks are taken in runs of this many, each run one
/// part of a [`TimeMap`] (it stays small for a file of millions).
const TIME_MAP_RUN: usize = 128;

impl TimeMap {
    /// Skim a file's records for their times, seeking past their contents:
    /// a chunk's header gives its messages' earliest log time, a message
    /// outside chunks its own. Stops at the end of the data, or where the
    /// file is cut or damaged (the stream stops there too).
    pub fn skim<R: Read + std::io::Seek>(reader: &mut R) -> TimeMap {
        use std::io::SeekFrom;
        let mut parts: Vec<(u64, u64)> = Vec::new();
        let mut magic = [0u8; 8];
        if reader.seek(SeekFrom::Start(0)).is_err()
            || reader.read_exact(&mut magic).is_err()
            || &magic != MAGIC
        {
            return TimeMap::default();
        }
        let mut at = 8u64;
        // The run of messages being gathered: (its earliest time, count).
        let mut run: Option<(u64, usize)> = None;
        let mut head = [0u8; 9];
        loop {
            if reader.read_exact(&mut head).is_err() {
                break;
            }
            let opcode = head[0];
            let len = u64::from_le_bytes(head[1..9].try_into().unwrap_or([0; 8]));
            let end = at.saturating_add(9).saturating_add(len);
            // The first bytes of the body: a chunk's start time, or a
            // message's log time (after its channel id and sequence).
            let mut first = [0u8; 14];
            let want = match opcode {
                op::CHUNK => 8,
                op::MESSAGE => 14,
                _ => 0,
            };
            let got = if want as u64 <= len && reader.read_exact(&mut first[..want]).is_ok() {
                want
            } else {
                0
            };
            let time = |b: &[u8]| u64::from_le_bytes(b.try_into().unwrap_or([0; 8]));
            match opcode {
                op::CHUNK => {
                    if let Some((t, _)) = run.take() {
                        parts.push((at, t));
                    }
                    // A header that cannot be read holds everything back
                    // until the chunk is read (time 0).
                    parts.push((end, if got == 8 { time(&first[..8]) } else { 0 }));
                }
                op::MESSAGE => {
                    let t = if got == 14 { time(&first[6..14]) } else { 0 };
                    let (lo, n) = run.map_or((t, 0), |(lo, n)| (lo.min(t), n));
                    if n + 1 >= TIME_MAP_RUN {
                        parts.push((end, lo));
                        run = None;
                    } else {
                        run = Some((lo, n + 1));
                    }
                }
                op::DATA_END | op::FOOTER => break,
                _ => {
                    if let Some((t, _)) = run.take() {
                        parts.push((at, t));
                    }
                }
            }
            if reader.seek(SeekFrom::Start(end)).is_err() {
                break;
            }
            at = end;
        }
        if let Some((t, _)) = run {
            parts.push((at, t));
        }
        // Earliest from each part on.
        let mut earliest = u64::MAX;
        for p in parts.iter_mut().rev() {
            earliest = earliest.min(p.1);
            p.1 = earliest;
        }
        TimeMap { parts }
    }

    /// The earliest log time a message of the file can have once every byte
    /// before `done` is read (and its messages handed out); `u64::MAX` when
    /// nothing is left.
    pub fn earliest_from(&self, done: u64) -> u64 {
        let k = self.parts.partition_point(|&(end, _)| end <= done);
        self.parts.get(k).map_or(u64::MAX, |p| p.1)
    }

    /// The earliest log time of any message of the file.
    pub(crate) fn earliest(&self) -> u64 {
        self.earliest_from(0)
    }
}
