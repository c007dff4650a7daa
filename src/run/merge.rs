//! Joining the partial reports of a sharded run (`run --shard I/N`) into
//! the report of the whole run, byte for byte what one unsharded run writes:
//! frames are copied as the shards wrote them, in index order, and totals
//! and score are added up again from them.

use std::path::{Path, PathBuf};

use super::Problem;
use super::report::{FrameTally, ReadReport, ReportWriter};
use crate::output::AtomicFile;

/// Why partial reports cannot be merged.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum MergeError {
    #[error("cannot read {file}: {reason}")]
    #[diagnostic(code(merge::read))]
    Read { file: String, reason: String },
    #[error("{file} is not a partial report: {reason}")]
    #[diagnostic(
        code(merge::not_partial),
        help("merge the report.json files that `modelsight run --shard I/N` wrote")
    )]
    NotPartial { file: String, reason: String },
    #[error("{file} is a partial report of other inputs or settings than {first}: {what}")]
    #[diagnostic(
        code(merge::different_run),
        help(
            "every shard must run the same tool version on the same files with the same settings"
        )
    )]
    DifferentRun {
        file: String,
        first: String,
        what: String,
    },
    #[error("{message}")]
    #[diagnostic(
        code(merge::shards),
        help("give each shard 0..N-1 of one run exactly once")
    )]
    Shards { message: String },
    #[error("cannot write {file}: {source}")]
    #[diagnostic(code(merge::write))]
    Write {
        file: String,
        source: std::io::Error,
    },
}

/// A partial report given as its directory or as the file itself.
fn report_file(p: &Path) -> PathBuf {
    if p.is_dir() {
        p.join("report.json")
    } else {
        p.to_path_buf()
    }
}

/// Merge the partial reports `parts` into `out_dir/report.json`. Returns
/// the number of frames.
pub fn merge(parts: &[PathBuf], out_dir: &Path) -> Result<u64, MergeError> {
    let files: Vec<PathBuf> = parts.iter().map(|p| report_file(p)).collect();
    let mut texts = Vec::new();
    for f in &files {
        let text = crate::input::read_limited(f, 1 << 34).map_err(|e| MergeError::Read {
            file: f.display().to_string(),
            reason: e.to_string(),
        })?;
        let text = String::from_utf8(text).map_err(|_| MergeError::NotPartial {
            file: f.display().to_string(),
            reason: "it is not UTF-8 text".into(),
        })?;
        texts.push(text);
    }
    let mut reports = Vec::new();
    for (f, t) in files.iter().zip(&texts) {
        let r: ReadReport = serde_json::from_str(t).map_err(|e| MergeError::NotPartial {
            file: f.display().to_string(),
            reason: e.to_string(),
        })?;
        reports.push(r);
    }
    let shown = |k: usize| files[k].display().to_string();
    let Some(first) = reports.first() else {
        return Err(MergeError::Shards {
            message: "no partial report given".into(),
        });
    };
    let mut header = first.header();
    let count = match header.shard {
        Some(s) => s.count,
        None => {
            return Err(MergeError::NotPartial {
                file: shown(0),
                reason: "it is the report of a whole run (it has no `shard`)".into(),
            });
        }
    };
    let mut seen: Vec<Option<usize>> = vec![None; count as usize];
    for (k, r) in reports.iter().enumerate() {
        let h = r.header();
        let Some(s) = h.shard else {
            return Err(MergeError::NotPartial {
                file: shown(k),
                reason: "it is the report of a whole run (it has no `shard`)".into(),
            });
        };
        if !r.complete {
            return Err(MergeError::NotPartial {
                file: shown(k),
                reason: format!(
                    "shard {}/{} was interrupted (`complete: false`): run it again",
                    s.index, s.count
                ),
            });
        }
        let what = if s.count != count {
            Some(format!(
                "it is shard {}/{}, the first is one of {count}",
                s.index, s.count
            ))
        } else if h.tool != header.tool {
            Some(format!("`{}` made it, `{}` the first", h.tool, header.tool))
        } else if h.inputs != header.inputs {
            Some("its input files or their sha256 differ".to_string())
        } else if h.settings != header.settings {
            Some("its settings differ".to_string())
        } else {
            None
        };
        if let Some(what) = what {
            return Err(MergeError::DifferentRun {
                file: shown(k),
                first: shown(0),
                what,
            });
        }
        if let Some(j) = seen[s.index as usize] {
            return Err(MergeError::Shards {
                message: format!(
                    "{} and {} are both shard {}/{count}",
                    shown(j),
                    shown(k),
                    s.index
                ),
            });
        }
        seen[s.index as usize] = Some(k);
    }
    let missing: Vec<String> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(i, _)| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Shards {
            message: format!("shard(s) {} missing", missing.join(", ")),
        });
    }

    // Every frame with its tally, by index.
    let mut frames = Vec::new();
    for (k, r) in reports.iter().enumerate() {
        let Some(s) = r.shard else {
            continue; // every report was checked to be a shard above
        };
        for raw in &r.frames {
            let tally: FrameTally =
                serde_json::from_str(raw.get()).map_err(|e| MergeError::NotPartial {
                    file: shown(k),
                    reason: format!("a frame record is not one `run` writes: {e}"),
                })?;
            if tally.index % count as u64 != s.index as u64 {
                return Err(MergeError::Shards {
                    message: format!(
                        "{} holds frame {}, which belongs to shard {}/{count}, not {}",
                        shown(k),
                        tally.index,
                        tally.index % count as u64,
                        s.index
                    ),
                });
            }
            frames.push((tally, raw.get()));
        }
    }
    frames.sort_by_key(|(t, _)| t.index);
    for (i, (t, _)) in frames.iter().enumerate() {
        if t.index != i as u64 {
            return Err(MergeError::Shards {
                message: format!(
                    "frame {} is {}: the partial reports are not of one run",
                    i,
                    if t.index < i as u64 {
                        "there twice"
                    } else {
                        "missing"
                    }
                ),
            });
        }
    }
    // Every shard read every file, so each lists the same file problems;
    // keep each once, in the order the first shard lists them.
    let mut problems: Vec<Problem> = Vec::new();
    for r in &reports {
        // Findings about a shard as a whole are made again for the whole run.
        for p in r.problems.iter().filter(|p| p.code.is_none()) {
            if !problems.contains(p) {
                problems.push(p.clone());
            }
        }
    }

    header.shard = None;
    std::fs::create_dir_all(out_dir).map_err(|source| MergeError::Write {
        file: out_dir.display().to_string(),
        source,
    })?;
    let out = out_dir.join("report.json");
    let werr = |source| MergeError::Write {
        file: out.display().to_string(),
        source,
    };
    let mut w = ReportWriter::new(Vec::new());
    for (tally, raw) in &frames {
        w.raw_frame(raw, tally).map_err(werr)?;
    }
    let mut file = AtomicFile::create(&out).map_err(werr)?;
    w.finish(&header, &problems, true, &mut file)
        .map_err(werr)?;
    file.commit().map_err(werr)?;
    Ok(frames.len() as u64)
}
