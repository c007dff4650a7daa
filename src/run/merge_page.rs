//! The page of a sharded run: `report merge` writes the `index.html` the
//! unsharded run writes, from the merged report and the shards' images.
//!
//! The page is made of `report.json` and of the images of the frames it
//! shows. Which frames those are depends only on the frames' records
//! ([`super::html`]'s sample), and a shard keeps the images of every frame of
//! its own that the whole run shows (and some more). So each shard leaves,
//! beside its page, [`MATERIAL`]: which frames it kept, which have a
//! thumbnail and an overlay, with the page's settings and the hash of the
//! report it was made with. The merge offers the merged frames to the same
//! sample, takes each chosen frame's images from the shard that kept it, and
//! writes the page as a run does: no image is decoded or drawn again, and
//! memory holds the page's frames, whatever the run's length.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use super::html::{self, HtmlOptions, PageFrames, Shown};
use super::merge_error::MergeError;
pub(crate) use super::page_material::MATERIAL;
use super::page_material::{MATERIAL_MAX_BYTES, Material};
use super::report::{FrameRecord, WrittenReport};

/// One shard's page material, read and checked.
struct Part {
    dir: PathBuf,
    material: Material,
}

/// The merged page being made: the shards' material and what the page
/// shows of the merged frames.
pub(super) struct PageMerge {
    parts: Vec<Part>,
    options: HtmlOptions,
    frames: PageFrames,
    /// Where the chosen images are gathered before they go in place.
    staging: Option<PathBuf>,
}

fn incomplete(file: &Path, reason: impl Into<String>) -> MergeError {
    MergeError::Incomplete {
        file: file.display().to_string(),
        reason: reason.into(),
    }
}

/// The directory a partial report is in.
pub(super) fn dir_of(report: &Path) -> PathBuf {
    match report.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

impl PageMerge {
    /// The page material beside each of `reports` (the shards' report.json
    /// files, in the order given), or `None` when no shard wrote a page.
    /// A shard without it, or with material of another report or other
    /// page settings than the first, is refused.
    pub(super) fn open(reports: &[PathBuf]) -> Result<Option<PageMerge>, MergeError> {
        let dirs: Vec<PathBuf> = reports.iter().map(|r| dir_of(r)).collect();
        let has_page = |d: &Path| d.join("index.html").exists() || d.join(MATERIAL).exists();
        let Some(with) = dirs.iter().position(|d| has_page(d)) else {
            return Ok(None);
        };
        let mut parts: Vec<Part> = Vec::new();
        for (dir, report) in dirs.iter().zip(reports) {
            let file = dir.join(MATERIAL);
            let why = |what: &str| {
                format!(
                    "{what}, while {} has its page: the shard's page is missing or was not finished",
                    dirs[with].join("index.html").display()
                )
            };
            if !dir.join("index.html").is_file() {
                return Err(incomplete(
                    &dir.join("index.html"),
                    why("the shard's page does not exist"),
                ));
            }
            let text = match crate::input::read_limited(&file, MATERIAL_MAX_BYTES) {
                Ok(t) => String::from_utf8_lossy(&t).into_owned(),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    return Err(incomplete(
                        &file,
                        why("the page material `report merge` needs does not exist"),
                    ));
                }
                Err(e) => return Err(incomplete(&file, format!("cannot read it: {e}"))),
            };
            let material: Material = serde_json::from_str(&text).map_err(|e| {
                incomplete(&file, format!("it is not page material `run` writes: {e}"))
            })?;
            let (sha, _) = super::scan::sha256_file(report).map_err(|e| MergeError::Read {
                file: report.display().to_string(),
                reason: e.to_string(),
            })?;
            if sha != material.report_sha256 {
                return Err(incomplete(
                    &file,
                    format!(
                        "it was made with another report than {} (an earlier run's page?)",
                        report.display()
                    ),
                ));
            }
            if let Some(first) = parts.first() {
                let f = &first.material;
                let m = &material;
                if (
                    f.problem_frames,
                    f.obstacle_frames,
                    f.other_frames,
                    f.all_overlays,
                ) != (
                    m.problem_frames,
                    m.obstacle_frames,
                    m.other_frames,
                    m.all_overlays,
                ) {
                    return Err(incomplete(
                        &file,
                        format!(
                            "its page settings differ from {}'s (--overlays given to some shards only?)",
                            first.dir.join(MATERIAL).display()
                        ),
                    ));
                }
            }
            for (sub, frames, name) in [
                (
                    "thumbs",
                    &material.thumbs,
                    html::thumb_name as fn(u64) -> String,
                ),
                ("frames", &material.overlays, html::overlay_name),
            ] {
                if let Some(i) = frames.iter().find(|&&i| !dir.join(name(i)).is_file()) {
                    return Err(incomplete(
                        &dir.join(name(*i)),
                        format!("the image of frame {i} in the shard's {sub}/ is missing"),
                    ));
                }
            }
            parts.push(Part {
                dir: dir.clone(),
                material,
            });
        }
        let m = &parts[0].material;
        let options = HtmlOptions {
            all_overlays: m.all_overlays,
            problem_frames: m.problem_frames,
            obstacle_frames: m.obstacle_frames,
            other_frames: m.other_frames,
            annotated: false,
        };
        Ok(Some(PageMerge {
            frames: PageFrames::new(&options),
            parts,
            options,
            staging: None,
        }))
    }

    /// The next merged frame, in index order (as the merged report has it).
    pub(super) fn frame(&mut self, record: &FrameRecord) {
        self.frames.offer(record);
    }

    /// Gather the images of the frames the page shows (of every frame, with
    /// `--overlays`) into a staging folder in `out_dir`. Refused when a
    /// shard did not keep a frame the whole run shows.
    pub(super) fn stage(&mut self, out_dir: &Path) -> Result<(), MergeError> {
        let staging = out_dir.join(format!(".index-images.tmp{}", std::process::id()));
        crate::output::hold_temporary(&staging);
        self.staging = Some(staging.clone());
        let werr = |file: &Path| {
            let file = file.display().to_string();
            move |source| MergeError::Write { file, source }
        };
        std::fs::create_dir_all(&staging).map_err(werr(&staging))?;
        for i in self.frames.kept() {
            let Some(p) = self
                .parts
                .iter()
                .find(|p| p.material.kept.binary_search(&i).is_ok())
            else {
                return Err(MergeError::Shards {
                    message: format!(
                        "no shard's page kept frame {i}, which the whole run's page shows: were the shards' pages made by another version?"
                    ),
                });
            };
            let m = &p.material;
            for (frames, name) in [
                (&m.thumbs, html::thumb_name as fn(u64) -> String),
                (&m.overlays, html::overlay_name),
            ] {
                if frames.binary_search(&i).is_ok() {
                    place(&p.dir.join(name(i)), &staging.join(name(i)))?;
                }
            }
        }
        if self.options.all_overlays {
            // Every frame's overlay, from each shard's frames/.
            for p in &self.parts {
                let from = p.dir.join("frames");
                let list = match std::fs::read_dir(&from) {
                    Ok(l) => l,
                    // No frame of the shard could be drawn.
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                    Err(e) => {
                        return Err(MergeError::Read {
                            file: from.display().to_string(),
                            reason: e.to_string(),
                        });
                    }
                };
                for entry in list {
                    let entry = entry.map_err(|e| MergeError::Read {
                        file: from.display().to_string(),
                        reason: e.to_string(),
                    })?;
                    let name = entry.file_name();
                    let to = staging.join("frames").join(&name);
                    if name.to_string_lossy().ends_with(".png") && !to.exists() {
                        place(&entry.path(), &to)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Write `out_dir/index.html` for the merged `report` (written), the
    /// staged images put in place first. `annotated_bytes`: the size of
    /// the merged annotated.mcap, when one is written.
    pub(super) fn publish(
        mut self,
        out_dir: &Path,
        report: &WrittenReport,
        annotated_bytes: Option<u64>,
        world: Option<&crate::world::World>,
    ) -> Result<(), MergeError> {
        let Some(staging) = self.staging.take() else {
            return Err(MergeError::Shards {
                message: "the page's images were not gathered".into(),
            });
        };
        let listed = |sets: fn(&Material) -> &Vec<u64>| -> BTreeSet<u64> {
            let kept = self.frames.kept();
            self.parts
                .iter()
                .flat_map(|p| sets(&p.material).iter().copied())
                .filter(|i| kept.contains(i))
                .collect()
        };
        let thumbs = listed(|m| &m.thumbs);
        let overlays = listed(|m| &m.overlays);
        let shown = Shown {
            thumbs: &thumbs,
            overlays: &overlays,
            kept: self.frames.kept(),
            annotated_bytes,
        };
        let page = out_dir.join("index.html");
        let done = html::publish(out_dir, &staging, report, &self.frames, &shown, world);
        let _ = std::fs::remove_dir_all(&staging);
        crate::output::release_temporary(&staging);
        done.map_err(|source| MergeError::Write {
            file: page.display().to_string(),
            source,
        })?;
        Ok(())
    }
}

impl Drop for PageMerge {
    fn drop(&mut self) {
        if let Some(s) = self.staging.take() {
            let _ = std::fs::remove_dir_all(&s);
            crate::output::release_temporary(&s);
        }
    }
}

/// `from` at `to`: a hard link where the file system allows (the shard's
/// images are replaced, never changed, by a later run), else a copy.
fn place(from: &Path, to: &Path) -> Result<(), MergeError> {
    if let Some(d) = to.parent() {
        std::fs::create_dir_all(d).map_err(|source| MergeError::Write {
            file: d.display().to_string(),
            source,
        })?;
    }
    if std::fs::hard_link(from, to).is_ok() {
        return Ok(());
    }
    std::fs::copy(from, to)
        .map(|_| ())
        .map_err(|e| incomplete(from, format!("cannot copy it into the merged page: {e}")))
}
