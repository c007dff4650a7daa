//! The annotated log of a sharded run: `report merge` writes the
//! `annotated.mcap` the unsharded run writes, from the shards' ones.
//!
//! A run's annotated log holds, frame after frame, the frame's image as
//! logged and then its annotations. So a shard's file is its frames' groups
//! in its report's order, each opened by a message on the run's image topic
//! at the frame's log time. The merge reads every shard's file as a stream,
//! and for each merged frame copies the next group of the shard that holds
//! it, through the writer the run uses ([`super::annotated::AnnotatedLog`]):
//! channels are made in the same order, sequence numbers counted again,
//! so the bytes are those of the unsharded run. A group that is not where
//! the shard's report says (another frame's time, the file cut short,
//! damaged, or frames left over) refuses the shard.

use std::path::{Path, PathBuf};

use super::annotated::{AnnotatedLog, FILE_NAME, MAP_TOPIC, SCENE_TOPIC};
use super::merge_error::MergeError;
use super::merge_page::dir_of;
use crate::output::AtomicFile;
use crate::record::{McapMessages, RawMessage};

/// One shard's annotated log, read a group at a time.
struct Part {
    file: PathBuf,
    messages: McapMessages,
    /// The next message, read ahead (a group ends where the next begins).
    next: Option<RawMessage>,
    frames: u64,
}

impl Part {
    fn read(&mut self) -> Result<Option<RawMessage>, MergeError> {
        match self.messages.next() {
            None => Ok(None),
            Some(Ok(m)) if m.damaged.is_none() => Ok(Some(m)),
            Some(Ok(m)) => Err(incomplete(
                &self.file,
                format!("it is damaged: {}", m.damaged.unwrap_or_default()),
            )),
            Some(Err(e)) => Err(incomplete(
                &self.file,
                format!("it cannot be read whole: {e}"),
            )),
        }
    }
}

fn incomplete(file: &Path, reason: String) -> MergeError {
    MergeError::Incomplete {
        file: file.display().to_string(),
        reason,
    }
}

/// The log time of a frame record, as the report has it.
pub(super) fn stamp_of(raw: &str) -> Result<u64, String> {
    #[derive(serde::Deserialize)]
    struct Stamp {
        stamp_ns: u64,
    }
    serde_json::from_str::<Stamp>(raw)
        .map(|s| s.stamp_ns)
        .map_err(|e| format!("a frame record has no log time: {e}"))
}

/// The merged annotated log being written.
pub(super) struct AnnotatedMerge {
    parts: Vec<Part>,
    image_topic: String,
    out: AnnotatedLog,
    out_path: PathBuf,
    /// The last frame's log time: the final map is written at it.
    last_log_time: Option<u64>,
}

impl AnnotatedMerge {
    /// The annotated log beside each of `reports` (the shards' report.json
    /// files), opened, and the merged one started in `out_dir`; `None` when
    /// no shard wrote one. A shard without one, while others have theirs,
    /// is refused.
    pub(super) fn open(
        reports: &[PathBuf],
        image_topic: &str,
        out_dir: &Path,
    ) -> Result<Option<AnnotatedMerge>, MergeError> {
        let files: Vec<PathBuf> = reports.iter().map(|r| dir_of(r).join(FILE_NAME)).collect();
        let Some(with) = files.iter().find(|f| f.exists()) else {
            return Ok(None);
        };
        let mut parts = Vec::new();
        for f in &files {
            let messages = match crate::input::open_regular(f) {
                Ok(file) => McapMessages::from_reader(f, std::io::BufReader::new(file)),
                Err(e) => {
                    let reason = if e.kind() == std::io::ErrorKind::NotFound {
                        format!(
                            "the shard's annotated log does not exist, while {} does: the shard ran with --no-annotated or did not finish",
                            with.display()
                        )
                    } else {
                        format!("cannot read it: {e}")
                    };
                    return Err(incomplete(f, reason));
                }
            };
            let mut part = Part {
                file: f.clone(),
                messages,
                next: None,
                frames: 0,
            };
            part.next = part.read()?;
            if let Some(m) = &part.next
                && m.topic != image_topic
            {
                return Err(incomplete(
                    f,
                    format!(
                        "its first message is on `{}`, not the image topic `{image_topic}`: it is not an annotated log `run` writes",
                        m.topic
                    ),
                ));
            }
            parts.push(part);
        }
        let out_path = out_dir.join(FILE_NAME);
        let out = AnnotatedLog::create(&out_path).map_err(|e| MergeError::Write {
            file: out_path.display().to_string(),
            source: std::io::Error::other(e.to_string()),
        })?;
        Ok(Some(AnnotatedMerge {
            parts,
            image_topic: image_topic.to_string(),
            out,
            out_path,
            last_log_time: None,
        }))
    }

    /// Copy the group of frame `index`, logged at `stamp_ns`, from part `k`.
    /// Frame `index` (at `stamp_ns`), shard `k`'s, copied; the shard's own
    /// map messages (its part of the run's map) give way to `map`, the
    /// tracks the merged map's frame touched, written where the run writes
    /// them (after the frame's scene).
    pub(super) fn frame(
        &mut self,
        k: usize,
        index: u64,
        stamp_ns: u64,
        map: &[crate::map::MapTrack],
    ) -> Result<(), MergeError> {
        let out_path = &self.out_path;
        let out_file = |source| MergeError::Write {
            file: out_path.display().to_string(),
            source,
        };
        let part = &mut self.parts[k];
        let Some(image) = part.next.take() else {
            return Err(incomplete(
                &part.file,
                format!(
                    "it ends after {} frame(s), before frame {index}: it was cut short",
                    part.frames
                ),
            ));
        };
        if image.log_time != stamp_ns {
            return Err(incomplete(
                &part.file,
                format!(
                    "its frame {} is at log time {} ns, where the shard's report has frame {index} at {stamp_ns} ns: it is not of this report",
                    part.frames, image.log_time
                ),
            ));
        }
        part.frames += 1;
        self.out.copy_image(&image).map_err(out_file)?;
        self.last_log_time = Some(self.last_log_time.map_or(stamp_ns, |t| t.max(stamp_ns)));
        loop {
            let part = &mut self.parts[k];
            let Some(m) = part.read()? else {
                break;
            };
            if m.topic == self.image_topic {
                part.next = Some(m);
                break;
            }
            if m.topic == MAP_TOPIC {
                continue;
            }
            let Some(channel) = self.out.annotation_channel(&m.topic) else {
                return Err(incomplete(
                    &part.file,
                    format!(
                        "it has messages on `{}`, which `run` does not write",
                        m.topic
                    ),
                ));
            };
            self.out
                .write(channel, m.log_time, &m.data)
                .map_err(out_file)?;
            if m.topic == SCENE_TOPIC && !map.is_empty() {
                self.out.write_map(m.log_time, map).map_err(out_file)?;
            }
        }
        Ok(())
    }

    /// Every shard's log copied whole: the merged file, ended, to commit.
    /// (`map`: the merged run's map, written at the last frame's time as
    /// the run writes it.)
    pub(super) fn finish(
        mut self,
        map: Option<&[crate::map::MapTrack]>,
    ) -> Result<AtomicFile, MergeError> {
        for p in &self.parts {
            if p.next.is_some() {
                return Err(incomplete(
                    &p.file,
                    format!(
                        "it has more frames than the shard's report ({}): it is not of this report",
                        p.frames
                    ),
                ));
            }
        }
        let file = self.out_path.display().to_string();
        if let (Some(t), Some(map)) = (self.last_log_time, map)
            && !map.is_empty()
        {
            self.out
                .write_map(t, map)
                .map_err(|source| MergeError::Write {
                    file: file.clone(),
                    source,
                })?;
        }
        self.out
            .close()
            .map_err(|source| MergeError::Write { file, source })
    }
}
