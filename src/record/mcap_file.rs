//! Streaming an MCAP file's messages in file order (the `mcap` crate's
//! blocking reader over a buffered file): memory follows the largest record
//! or chunk, bounded by [`MAX_RECORD_BYTES`], whatever the file's length.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use mcap::sans_io::LinearReaderOptions;

/// The largest record (a chunk, usually) read: a record that says it is
/// longer is an error, not an allocation. Sixteen raw full-HD frames fit.
pub const MAX_RECORD_BYTES: usize = 256 << 20;

/// Why a recorded file, or a message in it, cannot be used.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum RecordError {
    #[error("cannot open {file}: {source}")]
    #[diagnostic(code(record::open))]
    Open {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}: not a readable MCAP file after {messages} message(s): {reason}")]
    #[diagnostic(
        code(record::mcap),
        help("the messages before this point were read; a truncated or damaged log ends here")
    )]
    Mcap {
        file: String,
        messages: u64,
        reason: String,
    },
    #[error("{file}: message on `{topic}` at {log_time} ns: {reason}")]
    #[diagnostic(code(record::message))]
    Message {
        file: String,
        topic: String,
        log_time: u64,
        reason: String,
    },
}

/// One message as logged, before decoding.
#[derive(Debug, Clone)]
pub struct RawMessage {
    pub topic: String,
    /// The schema's name (`sensor_msgs/msg/Image`) and encoding (`ros2msg`).
    pub schema_name: String,
    pub schema_encoding: String,
    /// The schema's definition as logged (a ROS 2 message text, a
    /// protobuf `FileDescriptorSet`); empty without a schema. Shared by
    /// every message of its channel, so it is not copied per message.
    pub schema_data: std::sync::Arc<[u8]>,
    /// The message encoding (`cdr`, `protobuf`, `json`).
    pub message_encoding: String,
    /// Log time, nanoseconds.
    pub log_time: u64,
    pub data: Vec<u8>,
}

/// The messages of one MCAP file, in file order (which need not be
/// log-time order). After the first error
/// (truncation, a bad CRC, a record longer than [`MAX_RECORD_BYTES`]) it
/// yields that error and ends: what came before it stands. A chunk whose
/// CRC is wrong yields none of its messages.
pub struct McapMessages<R = BufReader<File>> {
    file: PathBuf,
    reader: mcap::io::MessageReader<R>,
    read: u64,
    done: bool,
    /// Each schema's data, by schema id, shared by the messages that use it.
    schemas: std::collections::HashMap<u16, std::sync::Arc<[u8]>>,
}

impl McapMessages {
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
        // CRCs are checked wherever the writer stored one (a CRC of 0 means
        // none, as rosbags writes). A chunk is checked before any of its
        // messages is yielded, so a damaged chunk yields nothing; that
        // buffers the decompressed chunk, which the record length limit
        // also bounds.
        let options = LinearReaderOptions::default()
            .with_record_length_limit(MAX_RECORD_BYTES)
            .with_prevalidate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true);
        McapMessages {
            file: file.to_path_buf(),
            reader: mcap::io::MessageReader::new_with_options(reader, options),
            read: 0,
            done: false,
            schemas: std::collections::HashMap::new(),
        }
    }

    /// The file, as given.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Messages read so far.
    pub fn messages_read(&self) -> u64 {
        self.read
    }

    /// The reader, positioned wherever reading stopped.
    pub fn into_inner(self) -> R {
        self.reader.into_inner()
    }
}

impl<R: Read> Iterator for McapMessages<R> {
    type Item = Result<RawMessage, RecordError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.reader.next()? {
            Ok(m) => {
                self.read += 1;
                let (schema_name, schema_encoding, schema_data) = match m.channel.schema.as_ref() {
                    Some(s) => (
                        s.name.clone(),
                        s.encoding.clone(),
                        self.schemas
                            .entry(s.id)
                            .or_insert_with(|| std::sync::Arc::from(&s.data[..]))
                            .clone(),
                    ),
                    None => (String::new(), String::new(), std::sync::Arc::from(&[][..])),
                };
                Some(Ok(RawMessage {
                    topic: m.channel.topic.clone(),
                    schema_name,
                    schema_encoding,
                    schema_data,
                    message_encoding: m.channel.message_encoding.clone(),
                    log_time: m.log_time,
                    data: m.data.into_owned(),
                }))
            }
            Err(e) => {
                self.done = true;
                Some(Err(RecordError::Mcap {
                    file: self.file.display().to_string(),
                    messages: self.read,
                    reason: e.to_string(),
                }))
            }
        }
    }
}
