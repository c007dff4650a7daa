//! Joining the partial reports of a sharded run (`run --shard I/N`) into
//! the report of the whole run, byte for byte what one unsharded run writes:
//! frames are copied as the shards wrote them, in index order, and totals
//! and score are added up again from them. Reports are read as streams,
//! value by value, with every value bounded: memory does not grow with the
//! run, and a device or FIFO given as a report is refused.
//!
//! Where the shards wrote their page and annotated log, the merge writes the
//! whole run's ones too (`super::merge_page`, and the annotated log in `merge_annotated`).

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use super::report::{FrameRecord, FrameTally, ReportHeader, ReportWriter};
use super::spec::Problem;
use crate::output::AtomicFile;

pub(crate) use super::merge_error::MergeError;

/// A partial report given as its directory or as the file itself.
fn report_file(p: &Path) -> PathBuf {
    if p.is_dir() {
        p.join("report.json")
    } else {
        p.to_path_buf()
    }
}

/// The frames of one partial report, as read, in a temporary file: each
/// record its index, its length and its JSON text (a frame of another
/// writer may span lines). So merging holds one frame at a time, whatever
/// the run's length.
struct PartFrames {
    path: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
    count: u64,
    /// Each record's index and log time (the map tracks in log-time order).
    stamps: Vec<(u64, u64)>,
}

impl PartFrames {
    fn create(k: usize) -> std::io::Result<PartFrames> {
        let path =
            std::env::temp_dir().join(format!(".modelsight-merge-{}-{k}.tmp", std::process::id()));
        crate::output::hold_temporary(&path);
        let file = std::fs::File::create(&path)
            .inspect_err(|_| crate::output::release_temporary(&path))?;
        Ok(PartFrames {
            path,
            file: std::io::BufWriter::new(file),
            count: 0,
            stamps: Vec::new(),
        })
    }

    fn push(&mut self, index: u64, stamp_ns: u64, raw: &str) -> std::io::Result<()> {
        self.stamps.push((index, stamp_ns));
        self.file.write_all(&index.to_le_bytes())?;
        self.file.write_all(&(raw.len() as u64).to_le_bytes())?;
        self.file.write_all(raw.as_bytes())?;
        self.count += 1;
        Ok(())
    }

    /// The records, read back in order.
    fn reader(&mut self) -> std::io::Result<PartReader> {
        self.file.flush()?;
        Ok(PartReader {
            file: std::io::BufReader::new(std::fs::File::open(&self.path)?),
            left: self.count,
        })
    }
}

impl Drop for PartFrames {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
        crate::output::release_temporary(&self.path);
    }
}

struct PartReader {
    file: std::io::BufReader<std::fs::File>,
    left: u64,
}

impl PartReader {
    /// The next frame: its index and JSON text.
    fn next(&mut self) -> std::io::Result<Option<(u64, String)>> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        let mut n = [0u8; 8];
        self.file.read_exact(&mut n)?;
        let index = u64::from_le_bytes(n);
        self.file.read_exact(&mut n)?;
        let mut text = vec![0u8; u64::from_le_bytes(n) as usize];
        self.file.read_exact(&mut text)?;
        String::from_utf8(text)
            .map(|t| Some((index, t)))
            .map_err(std::io::Error::other)
    }
}

/// What merging needs of a partial report besides its frames.
struct Part {
    header: ReportHeader,
    problems: Vec<Problem>,
    complete: bool,
    frames: PartFrames,
}

/// Read the partial report `file` (a regular file; bounded value by value,
/// [`super::report::stream_report`]), spooling its frames.
fn read_part(k: usize, file: &Path) -> Result<Part, MergeError> {
    let shown = file.display().to_string();
    let f = crate::input::open_regular(file).map_err(|e| MergeError::Read {
        file: shown.clone(),
        reason: e.to_string(),
    })?;
    let mut frames = PartFrames::create(k).map_err(|e| MergeError::Read {
        file: shown.clone(),
        reason: format!("cannot make a temporary file: {e}"),
    })?;
    let not_partial = |reason: String| MergeError::NotPartial {
        file: shown.clone(),
        reason,
    };
    let rest = super::report::stream_report(f, |raw| {
        let tally: FrameTally = serde_json::from_str(raw.get())
            .map_err(|e| format!("a frame record is not one `run` writes: {e}"))?;
        frames
            .push(tally.index, tally.stamp_ns, raw.get())
            .map_err(|e| format!("cannot spool its frames: {e}"))
    })
    .map_err(not_partial)?;
    let rest: PartRest = super::report::values_as(&rest).map_err(|e| not_partial(e.to_string()))?;
    Ok(Part {
        header: ReportHeader {
            tool: rest.tool,
            shard: rest.shard,
            inputs: rest.inputs,
            settings: rest.settings,
        },
        problems: rest.problems,
        complete: rest.complete,
        frames,
    })
}

/// A partial report's values besides its frames.
#[derive(serde::Deserialize)]
struct PartRest {
    tool: String,
    #[serde(default)]
    shard: Option<super::spec::Shard>,
    inputs: Vec<super::report::InputFile>,
    settings: super::report::Settings,
    problems: Vec<Problem>,
    complete: bool,
}

/// Which outputs besides report.json a merge writes, where the shards have them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MergeOutputs {
    /// `index.html` with its images.
    pub html: bool,
    /// `annotated.mcap`.
    pub annotated: bool,
}

impl Default for MergeOutputs {
    fn default() -> MergeOutputs {
        MergeOutputs {
            html: true,
            annotated: true,
        }
    }
}

/// Merge the partial reports `parts` into `out_dir/report.json`, and their
/// pages and annotated logs, where they have them, into the whole run's.
/// Returns the number of frames. Each part is read once, a value at a
/// time, and its frames are spooled to a temporary file, so memory does
/// not grow with the run. Every output is checked and made before any is
/// put in place.
pub fn merge(parts: &[PathBuf], out_dir: &Path) -> Result<u64, MergeError> {
    merge_with(parts, out_dir, MergeOutputs::default()).map(|m| m.frames)
}

/// What a merge wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Merged {
    /// Frames in the merged report.
    pub frames: u64,
    /// The outputs besides report.json (annotated.mcap, index.html).
    pub written: Vec<PathBuf>,
}

/// [`merge`], writing only the `outputs` asked for besides report.json.
pub fn merge_with(
    parts: &[PathBuf],
    out_dir: &Path,
    outputs: MergeOutputs,
) -> Result<Merged, MergeError> {
    let files: Vec<PathBuf> = parts.iter().map(|p| report_file(p)).collect();
    let mut reports = Vec::new();
    for (k, f) in files.iter().enumerate() {
        reports.push(read_part(k, f)?);
    }
    let (mut header, count, order) = check_shards(&files, &reports)?;
    let by_file = header
        .shard
        .is_some_and(|s| s.by == super::spec::ShardBy::File);
    let mut problems = merged_problems(&reports, &order, &mut header, by_file);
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
    let total: u64 = reports.iter().map(|r| r.frames.count).sum();
    let mut page = if outputs.html {
        super::merge_page::PageMerge::open(&files)?
    } else {
        None
    };
    let mut annotated = if outputs.annotated {
        super::merge_annotated::AnnotatedMerge::open(&files, &header.settings.image_topic, out_dir)?
    } else {
        None
    };
    let floors = log_time_floors(&reports, total);
    let mut in_time = crate::map::order::TimeOrder::<Tracking>::default();
    let mut w = ReportWriter::new(
        super::report::FileSpool::create(out_dir).map_err(werr)?,
        header.settings.map.clone(),
    );
    let mut shards = ShardFrames::open(&mut reports, &order, &files, count, by_file)?;
    for i in 0..total {
        let (k, raw) = shards.next(i, &files)?;
        let tally: FrameTally = serde_json::from_str(&raw).map_err(|e| MergeError::NotPartial {
            file: files[k].display().to_string(),
            reason: format!("a frame record is not one `run` writes: {e}"),
        })?;
        let stamp = if annotated.is_some() {
            Some(super::merge_annotated::stamp_of(&raw).map_err(|reason| {
                MergeError::NotPartial {
                    file: files[k].display().to_string(),
                    reason,
                }
            })?)
        } else {
            None
        };
        let frame = Tracking {
            part: k,
            stamp,
            line: raw,
            tally,
            touched: Vec::new(),
        };
        let floor = floors.get(i as usize).copied().unwrap_or(u64::MAX);
        let stamp_ns = frame.tally.stamp_ns;
        let ready = in_time
            .push(stamp_ns, frame, floor, |f| f.track(&mut w))
            .map_err(werr)?;
        for f in ready {
            f.write(&mut w, &mut page, &mut annotated, &files)
                .map_err(|e| e.or_write(werr))?;
        }
    }
    for f in in_time.finish(|f| f.track(&mut w)).map_err(werr)? {
        f.write(&mut w, &mut page, &mut annotated, &files)
            .map_err(|e| e.or_write(werr))?;
    }
    let mut file = AtomicFile::create(&out).map_err(werr)?;
    let map = w.map();
    let (totals, score, findings) = w
        .finish(&header, &problems, true, &mut file)
        .map_err(werr)?;
    problems.extend(findings);
    let annotated = annotated.map(|a| a.finish(map.as_deref())).transpose()?;
    if let Some(p) = &mut page {
        p.stage(out_dir)?;
    }
    // Everything is made: in place, the page last (it states the annotated log's size).
    let mut written = Vec::new();
    let annotated_bytes = match annotated {
        Some(a) => {
            let path = out_dir.join(super::annotated::FILE_NAME);
            let aerr = |source| MergeError::Write {
                file: path.display().to_string(),
                source,
            };
            a.commit().map_err(aerr)?;
            let bytes = std::fs::metadata(&path).map_err(aerr)?.len();
            written.push(path);
            Some(bytes)
        }
        None => None,
    };
    file.commit().map_err(werr)?;
    if let Some(p) = page {
        let world = run_world(&header.inputs);
        let report = super::report::WrittenReport {
            path: &out,
            header: &header,
            problems: &problems,
            totals: &totals,
            score: score.as_ref(),
            map: map.as_deref().unwrap_or_default(),
            complete: true,
        };
        p.publish(out_dir, &report, annotated_bytes, world.as_ref())?;
        written.push(out_dir.join("index.html"));
    }
    Ok(Merged {
        frames: total,
        written,
    })
}

/// Check that `reports` (read from `files`) are every shard of one run,
/// each once, complete: the first's header, the number of shards, and the
/// reports in shard order.
fn check_shards(
    files: &[PathBuf],
    reports: &[Part],
) -> Result<(ReportHeader, u32, Vec<usize>), MergeError> {
    let shown = |k: usize| files[k].display().to_string();
    let Some(first) = reports.first() else {
        return Err(MergeError::Shards {
            message: "no partial report given".into(),
        });
    };
    let header = first.header.clone();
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
        let h = &r.header;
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
        } else if s.by != header.shard.map_or(s.by, |f| f.by) {
            Some("it is sharded by another rule (--shard-by)".to_string())
        } else if !super::by_file::same_inputs(&h.inputs, &header.inputs) {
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
        if s.index >= count {
            return Err(MergeError::NotPartial {
                file: shown(k),
                reason: format!(
                    "it says it is shard {}/{count}, which does not exist",
                    s.index
                ),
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
    Ok((header, count, seen.into_iter().flatten().collect()))
}

/// The merged run's problems: each shard's file problems once (by file,
/// each log's from the shard that read it, whose inputs also fill in
/// `header`'s hashes); findings about a shard as a whole are left out, to be
/// made again for the whole run.
fn merged_problems(
    reports: &[Part],
    order: &[usize],
    header: &mut ReportHeader,
    by_file: bool,
) -> Vec<Problem> {
    // Every shard read every file, so each lists the same file problems;
    // keep each once, in the order the first shard lists them. Findings
    // about a shard as a whole are made again for the whole run.
    let mut problems: Vec<Problem> = Vec::new();
    for r in reports {
        for p in r.problems.iter().filter(|p| p.code.is_none()) {
            if !problems.contains(p) {
                problems.push(p.clone());
            }
        }
    }
    // File shards read their own logs: each log's problems are its owner's.
    if by_file {
        let in_order = || order.iter().map(|&k| reports[k].header.inputs.as_slice());
        header.inputs = super::by_file::filled_inputs(in_order());
        let logs: Vec<String> = header
            .inputs
            .iter()
            .filter(|i| i.role == "mcap")
            .map(|i| i.file.clone())
            .collect();
        problems = super::by_file::merged_problems(
            order.iter().map(|&k| reports[k].problems.as_slice()),
            &logs,
        );
    }
    problems
}

/// The map is made again over every frame in log-time order, as the
/// unsharded run makes it: frame i may be tracked once every frame after it
/// is logged later than `floors[i]`.
fn log_time_floors(reports: &[Part], total: u64) -> Vec<u64> {
    let mut floors = vec![u64::MAX; total as usize];
    for r in reports {
        for &(index, stamp) in &r.frames.stamps {
            if let Some(f) = floors.get_mut(index as usize) {
                *f = stamp;
            }
        }
    }
    let mut earliest = u64::MAX;
    for f in floors.iter_mut().rev() {
        (*f, earliest) = (earliest, earliest.min(*f));
    }
    floors
}

/// The shards' spooled frames, read in the merged report's order: frame i
/// is the next of shard i mod N (by frame), or the lowest next index (by file).
struct ShardFrames {
    /// (position of the shard's report, its reader), in shard order.
    readers: Vec<(usize, PartReader)>,
    /// Each shard's next frame, read ahead.
    heads: Vec<Option<(u64, String)>>,
    count: u32,
    by_file: bool,
}

fn spool_error(file: &Path) -> impl Fn(std::io::Error) -> MergeError + '_ {
    move |e| MergeError::Read {
        file: file.display().to_string(),
        reason: format!("cannot read its spooled frames back: {e}"),
    }
}

impl ShardFrames {
    fn open(
        reports: &mut [Part],
        order: &[usize],
        files: &[PathBuf],
        count: u32,
        by_file: bool,
    ) -> Result<ShardFrames, MergeError> {
        let mut readers = Vec::new();
        for &k in order {
            let reader = reports[k].frames.reader().map_err(spool_error(&files[k]))?;
            readers.push((k, reader));
        }
        let mut heads = Vec::new();
        for (k, reader) in readers.iter_mut() {
            heads.push(reader.next().map_err(spool_error(&files[*k]))?);
        }
        Ok(ShardFrames {
            readers,
            heads,
            count,
            by_file,
        })
    }

    /// Frame `i` of the merged report: the position of the report it comes
    /// from and its JSON text. Refused when the shards do not hold it there.
    fn next(&mut self, i: u64, files: &[PathBuf]) -> Result<(usize, String), MergeError> {
        let (heads, count) = (&mut self.heads, self.count);
        // By frame, frame i is shard i mod N's; by file, the lowest next.
        let j = if self.by_file {
            (0..heads.len())
                .filter(|&j| heads[j].is_some())
                .min_by_key(|&j| heads[j].as_ref().map(|h| h.0))
                .unwrap_or(0)
        } else {
            (i % count as u64) as usize
        };
        let (k, reader) = &mut self.readers[j];
        let following = reader.next().map_err(spool_error(&files[*k]))?;
        let next = std::mem::replace(&mut heads[j], following);
        let Some((index, raw)) = next else {
            return Err(MergeError::Shards {
                message: format!("frame {i} is missing: the partial reports are not of one run"),
            });
        };
        if !self.by_file && index % count as u64 != i % count as u64 {
            return Err(MergeError::Shards {
                message: format!(
                    "{} holds frame {index}, which belongs to shard {}/{count}, not {}",
                    files[*k].display(),
                    index % count as u64,
                    i % count as u64
                ),
            });
        }
        if index != i {
            return Err(MergeError::Shards {
                message: format!(
                    "frame {i} is {}: the partial reports are not of one run",
                    if index < i { "there twice" } else { "missing" }
                ),
            });
        }
        Ok((*k, raw))
    }
}

/// A frame of a partial report on its way through the merge: tracked in
/// log-time order, then written in the report's order.
struct Tracking {
    part: usize,
    /// Its log time as the annotated log's merge reads it (when it is merged).
    stamp: Option<u64>,
    /// Its JSON text; once tracked, with the merged run's tracks.
    line: String,
    tally: FrameTally,
    /// The tracks it touched, as they stood after it.
    touched: Vec<crate::map::MapTrack>,
}

/// Why a frame could not be written: the report, or another output.
enum WriteFailure {
    Report(std::io::Error),
    Merge(MergeError),
}

impl WriteFailure {
    fn or_write(self, werr: impl FnOnce(std::io::Error) -> MergeError) -> MergeError {
        match self {
            WriteFailure::Report(e) => werr(e),
            WriteFailure::Merge(e) => e,
        }
    }
}

impl Tracking {
    fn track(&mut self, w: &mut ReportWriter<super::report::FileSpool>) -> std::io::Result<()> {
        let (line, touched) = w.track_raw(&self.line, self.tally.index)?;
        (self.line, self.touched) = (line, touched);
        Ok(())
    }

    fn write(
        self,
        w: &mut ReportWriter<super::report::FileSpool>,
        page: &mut Option<super::merge_page::PageMerge>,
        annotated: &mut Option<super::merge_annotated::AnnotatedMerge>,
        files: &[PathBuf],
    ) -> Result<(), WriteFailure> {
        w.write_line(&self.line, &self.tally)
            .map_err(WriteFailure::Report)?;
        if let Some(p) = page {
            // The page takes the frame as the merged report has it.
            let record: FrameRecord = serde_json::from_str(&self.line).map_err(|e| {
                WriteFailure::Merge(MergeError::NotPartial {
                    file: files[self.part].display().to_string(),
                    reason: format!(
                        "frame {}'s record is not one `run` writes: {e}",
                        self.tally.index
                    ),
                })
            })?;
            p.frame(&record);
        }
        if let (Some(a), Some(stamp)) = (annotated, self.stamp) {
            a.frame(self.part, self.tally.index, stamp, &self.touched)
                .map_err(WriteFailure::Merge)?;
        }
        Ok(())
    }
}

/// The world the run used, for the merged page's plan view: the report's
/// `world` input, read again where it is still there with the bytes the run
/// hashed; `None` otherwise (the page is then without its plan view).
fn run_world(inputs: &[super::report::InputFile]) -> Option<crate::world::World> {
    use sha2::{Digest, Sha256};
    let input = inputs.iter().find(|i| i.role == "world")?;
    let path = Path::new(&input.file);
    let bytes = std::fs::read(path).ok()?;
    let hex: String = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    if hex != input.sha256 {
        return None;
    }
    crate::world::World::load(path).ok().map(|(w, _)| w)
}
