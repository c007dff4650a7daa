//! `run --shard I/N --shard-by file`: each shard takes whole logs, those at
//! positions `I`, `I+N`, ... of the run's file list, for fleets of many logs
//! where a worker should read only its own.
//!
//! Frames are still numbered over the whole run (the merged report is the
//! one of the unsharded run), so a shard must know how many frames each
//! log before its own gives. A log far in time from the shard's own (more
//! than the largest pose gap from all of them, by the chunk times of the
//! summaries) is not read: its summary's message count gives its frames.
//! A log near in time to one of the shard's own, or whose times or count the
//! summary does not give exactly (no summary, a damaged file, a window),
//! is read for its poses and frame count only, since its poses can place
//! the shard's frames: the shard then sees the poses the unsharded run sees.

use std::path::Path;

use super::scan::{self, InputFile};
use super::spec::{Problem, RunSpec, ShardBy};
use crate::record::MessageKind;

/// The hash a file shard gives a log it does not read (its owner gives
/// the real one, and the merge takes that).
pub const NOT_READ: &str = "not read by this shard";

/// Whether `spec` is a file shard.
pub(crate) fn is_file_shard(spec: &RunSpec) -> bool {
    spec.shard.is_some_and(|s| s.by == ShardBy::File)
}

/// Whether `spec`, a file shard, leaves the log `path` to another shard to hash.
pub(crate) fn not_hashed(spec: &RunSpec, path: &Path) -> bool {
    spec.shard.is_some_and(|s| {
        s.by == ShardBy::File
            && spec
                .mcaps
                .iter()
                .enumerate()
                .any(|(k, p)| p == path && !s.takes(0, k))
    })
}

/// What a shard does with one log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FileRole {
    /// One of the shard's own: read whole.
    Own,
    /// Read for its poses (and its frames counted).
    Poses,
    /// Not read: it gives this many frames.
    Count(u64),
}

/// The role of each of `spec`'s logs, `None` unless the run is a file shard.
pub(crate) fn roles(spec: &RunSpec, image_topic: &str) -> Option<Vec<FileRole>> {
    let shard = spec.shard.filter(|s| s.by == ShardBy::File)?;
    let own: Vec<bool> = (0..spec.mcaps.len()).map(|k| shard.takes(0, k)).collect();
    let spans: Vec<Option<(u64, u64)>> = spec.mcaps.iter().map(|p| span(p)).collect();
    let gap = spec.max_pose_gap_ns;
    let near = |j: usize| {
        let Some((a, b)) = spans[j] else {
            return true;
        };
        (0..own.len()).filter(|&k| own[k]).any(|k| match spans[k] {
            None => true,
            Some((c, d)) => a <= d.saturating_add(gap) && c <= b.saturating_add(gap),
        })
    };
    Some(
        (0..spec.mcaps.len())
            .map(|j| {
                if own[j] {
                    return FileRole::Own;
                }
                if near(j) || spec.window_from_s.is_some() || spec.window_to_s.is_some() {
                    return FileRole::Poses;
                }
                // The channels of its summary (a few kilobytes at its end).
                let Some(c) = scan::channels(&spec.mcaps[j])
                    .ok()
                    .filter(|c| c.damaged.is_none())
                else {
                    return FileRole::Poses;
                };
                match c.topics.get(image_topic) {
                    None => FileRole::Count(0),
                    Some(t) if t.kind != Some(MessageKind::Image) => FileRole::Count(0),
                    Some(t) => FileRole::Count(t.messages.div_ceil(spec.stride.max(1) as u64)),
                }
            })
            .collect(),
    )
}

/// The log times a file's messages span, by its summary's chunk index;
/// `None` when it has none.
fn span(path: &Path) -> Option<(u64, u64)> {
    let mut f = std::io::BufReader::new(std::fs::File::open(path).ok()?);
    let size = std::fs::metadata(path).ok()?.len();
    let summary = crate::record::mcap_file::read_summary(&mut f, size).ok()??;
    let start = summary.chunks.iter().map(|c| c.start_ns).min()?;
    let end = summary.chunks.iter().map(|c| c.end_ns).max()?;
    Some((start, end))
}

/// Whether two shards' inputs are of one run: equal, but that a log one
/// shard did not read ([`NOT_READ`]) matches any hash of the same file.
pub(crate) fn same_inputs(a: &[InputFile], b: &[InputFile]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x == y
                || (x.role == y.role
                    && x.file == y.file
                    && (x.sha256 == NOT_READ || y.sha256 == NOT_READ))
        })
}

/// The whole run's inputs from the shards' (of one run, [`same_inputs`]):
/// each log with the hash its owner gave; a log no shard could hash (it
/// cannot be read) is left out, as the unsharded run leaves it out.
pub(crate) fn filled_inputs<'a>(
    shards: impl Iterator<Item = &'a [InputFile]> + Clone,
) -> Vec<InputFile> {
    let Some(first) = shards.clone().next() else {
        return Vec::new();
    };
    (0..first.len())
        .filter_map(|k| {
            shards
                .clone()
                .map(|s| &s[k])
                .find(|i| i.sha256 != NOT_READ)
                .cloned()
        })
        .collect()
}

/// The whole run's problems from file shards' (`shards`, in shard order):
/// each log's problems (its owner's) in the order of the run's `logs`, then
/// the findings over all the logs (`N pose(s) ...`), their counts added up.
pub(crate) fn merged_problems<'a>(
    shards: impl Iterator<Item = &'a [Problem]>,
    logs: &[String],
) -> Vec<Problem> {
    let mut per_file: Vec<(usize, Problem)> = Vec::new();
    let mut over_all: Vec<(u64, String, Problem)> = Vec::new();
    for p in shards.flatten().filter(|p| p.code.is_none()) {
        if let Some(k) = logs.iter().position(|l| *l == p.file) {
            per_file.push((k, p.clone()));
            continue;
        }
        let (n, rest) = match p.reason.split_once(' ') {
            Some((n, rest)) if n.parse::<u64>().is_ok() => (n.parse().unwrap_or(0), rest),
            _ => (0, p.reason.as_str()),
        };
        match over_all
            .iter_mut()
            .find(|(_, r, q)| r == rest && q.file == p.file && q.topic == p.topic)
        {
            Some(entry) => entry.0 += n,
            None => over_all.push((n, rest.to_string(), p.clone())),
        }
    }
    // Stable: a log's problems stay in the order its owner found them.
    per_file.sort_by_key(|(k, _)| *k);
    per_file
        .into_iter()
        .map(|(_, p)| p)
        .chain(over_all.into_iter().map(|(n, rest, p)| {
            if p.reason == rest {
                p
            } else {
                Problem {
                    reason: format!("{n} {rest}"),
                    ..p
                }
            }
        }))
        .collect()
}
