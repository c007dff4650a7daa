//! `report.json`: a run's inputs, settings, one record per frame in log
//! order, the problems met, totals and (with ground truth) the score.
//!
//! Frames are written one JSON object per line as they are processed, so a
//! long run never holds its report in memory, and `report merge` can copy a
//! shard's frames as they are: the merged report is byte for byte the one an
//! unsharded run writes. The file appears whole when the run ends (a
//! temporary file renamed), or not at all.

use std::collections::BTreeMap;
use std::io::Write;

use serde::{Deserialize, Serialize};

use crate::detect::{Avoidance, NotAvoided, Obstacle, Unranged};
use crate::frames::{FramedPose, Pose2};
use crate::map::{MapSettings, MapTrack, Tracked, Tracker, View};
use crate::pipeline::{FrameTrust, Refinement};

pub(crate) use super::scan::InputFile;
use super::score::{FrameScore, RunScore, ScoreSum};
use super::spec::{Problem, Shard};

/// Everything a report says before its frames. Two partial reports of one
/// run have equal headers but for `shard`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportHeader {
    /// `modelsight` and its version.
    pub(crate) tool: String,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub(crate) shard: Option<Shard>,
    pub(crate) inputs: Vec<InputFile>,
    pub(crate) settings: Settings,
}

/// How the run was made, as far as it changes the result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Settings {
    pub(crate) image_topic: String,
    pub(crate) pose_topic: String,
    /// `robot` or `vision`: the frame the logged poses are in.
    pub(crate) pose_frame: String,
    pub(crate) max_pose_gap_ms: f64,
    /// Seconds from each file's first image; `None` for no bound.
    pub(crate) window_from_s: Option<f64>,
    pub(crate) window_to_s: Option<f64>,
    /// Every `stride`-th frame (after the window) is processed.
    pub(crate) stride: u32,
    pub(crate) clearance_m: f64,
    pub(crate) refine: bool,
    /// What the run used of the camera's mounting beyond the camera file
    /// (`--check-camera`, `--track-tilt`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) mounting: Option<super::spec::MountingSettings>,
    /// `multi_object` or `single_object`.
    pub(crate) method: String,
    /// The ground-truth topic looked for.
    pub(crate) truth_topic: String,
    /// How the map's tracks are made (the thresholds' `map` and the
    /// world's frame); absent from reports made before the map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) map: Option<MapSettings>,
}

/// One frame's record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameRecord {
    /// Position among the run's frames (after window and stride): what
    /// shards split by and merging orders by.
    pub index: u64,
    pub(crate) file: String,
    pub(crate) topic: String,
    /// The image's log time, nanoseconds.
    pub(crate) stamp_ns: u64,
    /// Set when the image comes from a damaged chunk of the log (its CRC
    /// fails, or the file is cut inside it): what is wrong with the chunk.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) damaged: Option<String>,
    #[serde(flatten)]
    pub(crate) outcome: FrameOutcome,
    /// The frame against its ground truth, when the log has it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) truth: Option<FrameScore>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub(crate) enum FrameOutcome {
    Processed(Box<ProcessedFrame>),
    Skipped { skipped: Skip },
}

/// Why a frame was not processed.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct Skip {
    /// `no_pose`, `pose_gap`, `image` or `pipeline`.
    pub(crate) code: String,
    pub(crate) reason: String,
}

/// What the pipeline made of a frame: the same objects and field names as
/// `detect --json` (`obstacles`, `unranged`, `shift_m`, `decision`, `mml`, ...).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ProcessedFrame {
    /// The pose the log gives at the frame's time (interpolated), in the
    /// vision frame (world units, degrees) and the robot frame (metres).
    pub(crate) pose: FramedPose,
    #[serde(with = "crate::frames::deg")]
    pub(crate) robot_pose: Pose2,
    pub(crate) pose_refinement: Option<Refinement>,
    /// The tilt the frame was ranged with (`--track-tilt`), degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) tilt_used_deg: Option<f64>,
    pub(crate) trust: FrameTrust,
    /// Each with its sighting on the map and its track ([`Tracked`]).
    pub(crate) obstacles: Vec<Tracked<Obstacle>>,
    pub(crate) not_avoided: Vec<Tracked<NotAvoided>>,
    pub(crate) unranged: Vec<Unranged>,
    #[serde(flatten)]
    pub(crate) avoidance: Avoidance,
    /// The floor the frame could see within trusted range (a trusted frame).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) view_m: Option<View>,
    /// The tracks this frame touched, as they stood after it (for the
    /// outputs drawn frame by frame; the report's `map` has the final ones).
    #[serde(skip)]
    pub(crate) map_update: Vec<MapTrack>,
}

/// The few fields of a frame record that totals are made of, read back
/// from a partial report (everything else is copied as written).
#[derive(Debug, Clone, Default, Deserialize)]
pub(crate) struct FrameTally {
    pub(crate) index: u64,
    #[serde(default)]
    pub(crate) stamp_ns: u64,
    #[serde(default)]
    pub(crate) skipped: Option<Skip>,
    #[serde(default)]
    pub(crate) obstacles: Vec<serde::de::IgnoredAny>,
    #[serde(default)]
    pub(crate) not_avoided: Vec<serde::de::IgnoredAny>,
    #[serde(default)]
    pub(crate) unranged: Vec<serde::de::IgnoredAny>,
    #[serde(default)]
    pub(crate) decision: Option<String>,
    #[serde(default)]
    pub(crate) truth: Option<FrameScore>,
    #[serde(default)]
    pub(crate) trust: Option<TrustTally>,
}

/// What totals need of a frame's `trust`.
#[derive(Debug, Clone, Default, Deserialize)]
pub(crate) struct TrustTally {
    /// The reason's name (`pose_in_wall`, `too_little_structure`, ...).
    #[serde(default)]
    pub(crate) unknown: Option<String>,
    #[serde(default)]
    pub(crate) other_frame_trusted: Option<bool>,
}

impl FrameRecord {
    /// What totals need of this record (as [`FrameTally`] reads it back).
    pub(crate) fn tally(&self) -> FrameTally {
        let mut t = FrameTally {
            index: self.index,
            truth: self.truth.clone(),
            ..FrameTally::default()
        };
        match &self.outcome {
            FrameOutcome::Skipped { skipped } => t.skipped = Some(skipped.clone()),
            FrameOutcome::Processed(p) => {
                let n = |k: usize| vec![serde::de::IgnoredAny; k];
                t.obstacles = n(p.obstacles.len());
                t.not_avoided = n(p.not_avoided.len());
                t.unranged = n(p.unranged.len());
                t.decision = crate::report::json_name(&p.avoidance.decision);
                t.trust = Some(TrustTally {
                    unknown: p.trust.unknown.and_then(|u| crate::report::json_name(&u)),
                    other_frame_trusted: p.trust.other_frame_trusted,
                });
            }
        }
        t
    }
}

/// A run's totals.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Totals {
    /// Frames in the report (image messages inside the window, at the stride).
    pub frames: u64,
    /// Frames processed (decided, `unknown` included).
    pub processed: u64,
    /// Frames skipped (`skipped_by_code` says why).
    pub skipped: u64,
    /// Skipped frames by reason code.
    pub skipped_by_code: BTreeMap<String, u64>,
    /// Obstacles found over all processed frames.
    pub obstacles: u64,
    pub(crate) not_avoided: u64,
    pub(crate) unranged: u64,
    /// Processed frames by decision (`no_change`, `shift`, ...).
    pub(crate) decisions: BTreeMap<String, u64>,
}

/// Adds frame tallies up.
#[derive(Debug, Clone, Default)]
pub(crate) struct TotalsSum {
    totals: Totals,
    score: ScoreSum,
    poses: PoseTrustSum,
}

/// Processed frames whose pose made them untrusted, by reason, and the
/// sample of them tried in the other frame.
#[derive(Debug, Clone, Default)]
struct PoseTrustSum {
    by_reason: BTreeMap<String, u64>,
    tried: u64,
    trusted_other: u64,
}

/// The code of the problem a run lists when most of its frames are
/// untrusted because of their pose.
pub(crate) const UNTRUSTED_POSES: &str = "run::untrusted_poses";

impl PoseTrustSum {
    fn add(&mut self, t: &TrustTally) {
        let Some(why) = &t.unknown else {
            return;
        };
        if why == "too_little_structure" {
            return;
        }
        *self.by_reason.entry(why.clone()).or_default() += 1;
        if let Some(ok) = t.other_frame_trusted {
            self.tried += 1;
            self.trusted_other += ok as u64;
        }
    }

    /// The problem to list when most of `processed` frames are untrusted
    /// because of their pose (given in `frame`), with what probably is wrong.
    fn problem(&self, processed: u64, frame: &str) -> Option<Problem> {
        let untrusted: u64 = self.by_reason.values().sum();
        if processed == 0 || untrusted * 2 <= processed {
            return None;
        }
        let other = if frame == "vision" { "robot" } else { "vision" };
        let reasons = self
            .by_reason
            .iter()
            .map(|(r, n)| format!("{r} {n}"))
            .collect::<Vec<_>>()
            .join(", ");
        let reason = format!(
            "{untrusted} of {processed} processed frames are untrusted because of their pose ({reasons}): the poses (read in the {frame} frame), the world or the camera are probably wrong"
        );
        let help = if self.tried > 0 && self.trusted_other * 2 >= self.tried {
            format!(
                "the poses look like {other}-frame poses: read so, {} of {} frames tried are trusted; run with `--frame {other}` (`pose_frame: {other}` in a manifest)",
                self.trusted_other, self.tried
            )
        } else {
            format!(
                "reading the poses in the {other} frame does not help ({} of {} frames tried are trusted so): check that the world is the building the robot drove in, that the camera file is this camera's (mounting, focal length, distortion), and that the pose topic gives the robot's pose in the world's frame",
                self.trusted_other, self.tried
            )
        };
        Some(Problem {
            file: String::new(),
            topic: None,
            log_time: None,
            reason,
            code: Some(UNTRUSTED_POSES.into()),
            help: Some(help),
        })
    }
}

impl TotalsSum {
    pub(crate) fn add(&mut self, f: &FrameTally) {
        let t = &mut self.totals;
        t.frames += 1;
        match &f.skipped {
            Some(s) => {
                t.skipped += 1;
                *t.skipped_by_code.entry(s.code.clone()).or_default() += 1;
            }
            None => {
                t.processed += 1;
                t.obstacles += f.obstacles.len() as u64;
                t.not_avoided += f.not_avoided.len() as u64;
                t.unranged += f.unranged.len() as u64;
                if let Some(d) = &f.decision {
                    *t.decisions.entry(d.clone()).or_default() += 1;
                }
            }
        }
        if let Some(s) = &f.truth {
            self.score.add(s, f.obstacles.len());
        }
        if let Some(t) = &f.trust {
            self.poses.add(t);
        }
    }

    /// The totals, the score, and the findings about the run as a whole
    /// (most frames untrusted because of the pose `frame` they were read in).
    pub(crate) fn finish(self, frame: &str) -> (Totals, Option<RunScore>, Vec<Problem>) {
        let findings = self
            .poses
            .problem(self.totals.processed, frame)
            .into_iter()
            .collect();
        (self.totals, self.score.finish(), findings)
    }
}

/// A report as it was just written, besides its frames, as the run (or
/// the merge) that wrote it holds it: what the outputs finished after the
/// report (the page, the annotated log's last map) are made of, so none of
/// them reads `report.json` back.
#[derive(Debug, Clone, Copy)]
pub struct WrittenReport<'a> {
    /// Where it was written.
    pub path: &'a std::path::Path,
    pub(crate) header: &'a ReportHeader,
    /// Its problems: the inputs' first, then the findings about the run as
    /// a whole ([`ReportWriter::finish`]).
    pub(crate) problems: &'a [Problem],
    pub(crate) totals: &'a Totals,
    pub(crate) score: Option<&'a RunScore>,
    /// The map's final tracks (empty without a map).
    pub(crate) map: &'a [MapTrack],
    pub(crate) complete: bool,
}

/// Where frame records wait until the report is written whole: the header
/// (which names the hashes of files still being read) comes first in the
/// report, so frames are spooled and copied in behind it at the end.
pub(crate) trait Spool: Write {
    /// Copy what was written into `out`, from the start.
    fn copy_to(self, out: &mut dyn Write) -> std::io::Result<()>;
}

impl Spool for Vec<u8> {
    fn copy_to(self, out: &mut dyn Write) -> std::io::Result<()> {
        out.write_all(&self)
    }
}

/// A spool in a hidden temporary file (removed when dropped), so frames of a
/// long run never stay in memory.
pub(crate) struct FileSpool {
    path: std::path::PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
}

impl FileSpool {
    /// A spool in `dir`, beside the report.
    pub(crate) fn create(dir: &std::path::Path) -> std::io::Result<FileSpool> {
        let path = dir.join(format!(".report.frames.tmp{}", std::process::id()));
        crate::output::hold_temporary(&path);
        let file = std::fs::File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(&path)
            .inspect_err(|_| crate::output::release_temporary(&path))?;
        Ok(FileSpool {
            path,
            file: Some(std::io::BufWriter::with_capacity(1 << 16, file)),
        })
    }
}

impl FileSpool {
    fn open(&mut self) -> std::io::Result<&mut std::io::BufWriter<std::fs::File>> {
        self.file
            .as_mut()
            .ok_or_else(|| std::io::Error::other("the spool is already copied"))
    }
}

impl Write for FileSpool {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.open()?.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.open()?.flush()
    }
}

impl Spool for FileSpool {
    fn copy_to(mut self, out: &mut dyn Write) -> std::io::Result<()> {
        use std::io::{Seek, SeekFrom};
        let Some(w) = self.file.take() else {
            return Err(std::io::Error::other("the spool is already copied"));
        };
        let copied = (|| {
            let mut f = w.into_inner().map_err(|e| e.into_error())?;
            f.seek(SeekFrom::Start(0))?;
            std::io::copy(&mut std::io::BufReader::new(f), out).map(|_| ())
        })();
        // Removed whether or not the copy worked.
        let _ = std::fs::remove_file(&self.path);
        crate::output::release_temporary(&self.path);
        copied
    }
}

impl Drop for FileSpool {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.path);
            crate::output::release_temporary(&self.path);
        }
    }
}

/// Writes a report: frames as they come (into a [`Spool`]), then the whole
/// file: header, frames, problems, totals, score. Every report, sharded,
/// merged or whole, goes through this, so equal contents are equal bytes.
pub(crate) struct ReportWriter<S: Spool> {
    spool: S,
    frames: u64,
    sum: TotalsSum,
    /// The map's tracks, made as frames are written (with map settings).
    tracker: Option<Tracker>,
}

impl<S: Spool> ReportWriter<S> {
    /// A writer whose frames are tracked into a map when `map` is given.
    pub(crate) fn new(spool: S, map: Option<MapSettings>) -> ReportWriter<S> {
        ReportWriter {
            spool,
            frames: 0,
            sum: TotalsSum::default(),
            tracker: map.map(Tracker::new),
        }
    }

    /// A frame as processed, tracked (its obstacles' `track` and its
    /// `map_update` filled in) where this writer makes a map: its line,
    /// for [`ReportWriter::write_line`]. Frames are tracked in log-time
    /// order (`crate::map::order`); they are written in the order they came.
    pub(crate) fn track(&mut self, f: &mut FrameRecord) -> std::io::Result<String> {
        let line = serde_json::to_string(f).map_err(std::io::Error::other)?;
        let Some(tracker) = &mut self.tracker else {
            return Ok(line);
        };
        let taken = tracker.take_line(&line).map_err(std::io::Error::other)?;
        if let FrameOutcome::Processed(p) = &mut f.outcome {
            let mut ids = taken.ids.iter().copied();
            for o in &mut p.obstacles {
                o.track = ids.next().flatten();
            }
            for o in &mut p.not_avoided {
                o.track = ids.next().flatten();
            }
            p.map_update = taken.touched;
        }
        Ok(taken.line)
    }

    /// A frame as another report wrote it (`line` is its JSON text),
    /// tracked again where this writer makes a map (its `track` fields
    /// rewritten): a merged report's tracks are those of the whole run.
    /// Returns its line and the tracks it touched, as they now stand.
    pub(crate) fn track_raw(
        &mut self,
        line: &str,
        index: u64,
    ) -> std::io::Result<(String, Vec<MapTrack>)> {
        match &mut self.tracker {
            Some(tracker) => {
                let taken = tracker
                    .take_line(line)
                    .map_err(|e| std::io::Error::other(format!("frame {index}: {e}")))?;
                Ok((taken.line, taken.touched))
            }
            None => Ok((line.to_string(), Vec::new())),
        }
    }

    /// Write a frame's line (as [`ReportWriter::track`] or
    /// [`ReportWriter::track_raw`] gave it), frames in the report's order.
    pub(crate) fn write_line(&mut self, line: &str, tally: &FrameTally) -> std::io::Result<()> {
        let sep = if self.frames == 0 { "" } else { "," };
        write!(self.spool, "{sep}\n    {line}")?;
        self.frames += 1;
        self.sum.add(tally);
        Ok(())
    }

    /// The map as it stands (what [`ReportWriter::finish`] writes), when
    /// this writer makes one.
    pub(crate) fn map(&self) -> Option<Vec<MapTrack>> {
        self.tracker.as_ref().map(Tracker::tracks)
    }

    /// Write the report into `out`: `header`, the frames, `problems` and
    /// the findings about the run as a whole, the totals and score made of
    /// the frames, and whether the run is `complete`. Returns the totals,
    /// the score and the findings (which the report lists after `problems`).
    pub(crate) fn finish(
        self,
        header: &ReportHeader,
        problems: &[Problem],
        complete: bool,
        out: &mut dyn Write,
    ) -> std::io::Result<(Totals, Option<RunScore>, Vec<Problem>)> {
        let (totals, mut score, findings) = self.sum.finish(&header.settings.pose_frame);
        let all: Vec<Problem> = problems.iter().chain(&findings).cloned().collect();
        let problems = &all[..];
        let map = self.tracker.as_ref().map(Tracker::tracks);
        if let (Some(s), Some(t)) = (&mut score, &self.tracker) {
            s.map = t.score();
        }
        let h = serde_json::to_string_pretty(header).map_err(std::io::Error::other)?;
        // The header object without its closing brace, then the frames.
        let open = h.strip_suffix("\n}").unwrap_or(&h);
        write!(out, "{open},\n  \"frames\": [")?;
        let aliases = self
            .tracker
            .as_ref()
            .map(|t| t.aliases().clone())
            .unwrap_or_default();
        if aliases.is_empty() {
            self.spool.copy_to(out)?;
        } else {
            // Frames written before two tracks were found to be one name
            // the one merged away: they name the one it joined.
            let mut renaming = crate::map::RenameTracks::new(out, &aliases);
            self.spool.copy_to(&mut renaming)?;
            renaming.finish()?;
        }
        #[derive(Serialize)]
        struct End<'a> {
            problems: &'a [Problem],
            totals: &'a Totals,
            #[serde(skip_serializing_if = "Option::is_none")]
            map: Option<Vec<MapTrack>>,
            score: Option<RunScore>,
            complete: bool,
        }
        let end = serde_json::to_string_pretty(&End {
            problems,
            totals: &totals,
            map,
            score: score.clone(),
            complete,
        })
        .map_err(std::io::Error::other)?;
        let close = if self.frames == 0 { "]" } else { "\n  ]" };
        let body = end.strip_prefix("{").unwrap_or(&end);
        writeln!(out, "{close},{body}")?;
        Ok((totals, score, findings))
    }
}

/// The most bytes one value of a report read back may take: a frame, or
/// one of the fields around the frames (the inputs, the problems, ...).
/// A report is read value by value ([`stream_report`]), so a long run's
/// report never has to fit in memory, and no file makes the reader hold
/// more than this at once.
pub(crate) const MAX_REPORT_VALUE_BYTES: u64 = 64 << 20;

/// The top-level values [`stream_report`] gives back besides the frames,
/// as `T` (a struct of the fields the caller needs; serde ignores the rest).
pub(crate) fn values_as<T: serde::de::DeserializeOwned>(
    values: &BTreeMap<String, Box<serde_json::value::RawValue>>,
) -> serde_json::Result<T> {
    let object = values
        .iter()
        .map(|(k, raw)| format!("{}:{}", serde_json::Value::from(k.as_str()), raw.get()))
        .collect::<Vec<_>>()
        .join(",");
    serde_json::from_str(&format!("{{{object}}}"))
}

/// A reader that counts the bytes since the last reset and fails past a limit.
struct Counting<R> {
    inner: R,
    since: std::rc::Rc<std::cell::Cell<u64>>,
}

impl<R: std::io::Read> std::io::Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        let total = self.since.get() + n as u64;
        self.since.set(total);
        if total > MAX_REPORT_VALUE_BYTES {
            return Err(std::io::Error::other(format!(
                "one of its values is longer than {MAX_REPORT_VALUE_BYTES} bytes: it is not a report `run` wrote"
            )));
        }
        Ok(n)
    }
}

/// Read a report (`report.json` as `ReportWriter` writes it) from
/// `reader` value by value: each frame is handed to `frame` as its JSON
/// text, in order, and the other top-level values come back by name (as
/// JSON text, to be parsed into what the caller needs). `Err` says what is
/// wrong, in words.
pub fn stream_report<R: std::io::Read>(
    reader: R,
    mut frame: impl FnMut(&serde_json::value::RawValue) -> Result<(), String>,
) -> Result<BTreeMap<String, Box<serde_json::value::RawValue>>, String> {
    use serde::de::{DeserializeSeed, Error as _, MapAccess, SeqAccess, Visitor};
    type Raw = Box<serde_json::value::RawValue>;
    let since = std::rc::Rc::new(std::cell::Cell::new(0u64));
    let counting = Counting {
        inner: std::io::BufReader::with_capacity(1 << 16, reader),
        since: since.clone(),
    };

    struct Frames<'a, F> {
        frame: &'a mut F,
        since: &'a std::cell::Cell<u64>,
    }
    impl<'de, F: FnMut(&serde_json::value::RawValue) -> Result<(), String>> DeserializeSeed<'de>
        for Frames<'_, F>
    {
        type Value = ();
        fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
            d.deserialize_seq(self)
        }
    }
    impl<'de, F: FnMut(&serde_json::value::RawValue) -> Result<(), String>> Visitor<'de>
        for Frames<'_, F>
    {
        type Value = ();
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("an array of frame records")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
            loop {
                self.since.set(0);
                let Some(v) = seq.next_element::<Raw>()? else {
                    return Ok(());
                };
                (self.frame)(&v).map_err(A::Error::custom)?;
            }
        }
    }

    struct Top<'a, F> {
        frame: &'a mut F,
        since: &'a std::cell::Cell<u64>,
    }
    impl<'de, F: FnMut(&serde_json::value::RawValue) -> Result<(), String>> Visitor<'de>
        for Top<'_, F>
    {
        type Value = BTreeMap<String, Raw>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a report object")
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            loop {
                self.since.set(0);
                let Some(key) = map.next_key::<String>()? else {
                    return Ok(out);
                };
                if key == "frames" {
                    map.next_value_seed(Frames {
                        frame: &mut *self.frame,
                        since: self.since,
                    })?;
                } else {
                    let v: Raw = map.next_value()?;
                    out.insert(key, v);
                }
            }
        }
    }

    let mut de = serde_json::Deserializer::from_reader(counting);
    let out = serde::Deserializer::deserialize_map(
        &mut de,
        Top {
            frame: &mut frame,
            since: &since,
        },
    )
    .map_err(|e| e.to_string())?;
    since.set(0);
    de.end().map_err(|e| e.to_string())?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(index: u64, unknown: Option<&str>, other: Option<bool>) -> FrameTally {
        FrameTally {
            index,
            decision: Some(
                if unknown.is_some() {
                    "unknown"
                } else {
                    "no_change"
                }
                .into(),
            ),
            trust: Some(TrustTally {
                unknown: unknown.map(str::to_string),
                other_frame_trusted: other,
            }),
            ..FrameTally::default()
        }
    }

    #[test]
    fn most_frames_untrusted_by_their_pose_is_a_finding_naming_the_frame_that_fits() {
        let mut sum = TotalsSum::default();
        for k in 0..10 {
            let other = (k % 4 == 0).then_some(true);
            sum.add(&frame(k, (k < 8).then_some("pose_in_wall"), other));
        }
        let (_, _, findings) = sum.finish("vision");
        let [p] = &findings[..] else {
            panic!("{findings:?}");
        };
        assert_eq!(p.code.as_deref(), Some(UNTRUSTED_POSES));
        assert!(
            p.reason.starts_with("8 of 10 processed frames"),
            "{}",
            p.reason
        );
        let help = p.help.as_deref().unwrap();
        assert!(
            help.contains("`--frame robot`") && help.contains("2 of 2 frames tried"),
            "{help}"
        );
    }

    #[test]
    fn when_the_other_frame_does_not_help_the_finding_says_what_to_check() {
        let mut sum = TotalsSum::default();
        for k in 0..4 {
            sum.add(&frame(k, Some("pose_doubtful"), Some(k == 0)));
        }
        let (_, _, findings) = sum.finish("robot");
        let help = findings[0].help.as_deref().unwrap();
        assert!(
            help.contains("reading the poses in the vision frame does not help (1 of 4"),
            "{help}"
        );
    }

    #[test]
    fn frames_untrusted_for_their_content_or_a_minority_are_no_finding() {
        let mut sum = TotalsSum::default();
        for k in 0..10 {
            sum.add(&frame(k, Some("too_little_structure"), None));
        }
        assert!(sum.finish("robot").2.is_empty());
        let mut sum = TotalsSum::default();
        for k in 0..10 {
            sum.add(&frame(k, (k < 5).then_some("pose_off_floor"), None));
        }
        assert!(sum.finish("robot").2.is_empty());
    }
}
