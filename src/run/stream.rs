//! The reading side of a run: one streaming pass over each file that hashes
//! it, follows the pose topic and the ground truth, and hands each frame of
//! the image topic to the workers, with its pose, once every message up to
//! `max_pose_gap` after it has been read (so the poses around it, and its
//! truth, are known). Frames wait in a short queue meanwhile.
//!
//! When that is, does not depend on the file being written in log-time
//! order: each file is first skimmed for where its messages lie and how
//! early they are ([`TimeMap`]: a chunk's header gives its earliest log
//! time, seeking past its contents), so the reader knows, at every point,
//! the earliest log time anything still unread can have, in this file or
//! the files after it. A frame goes once that is later than the frame's
//! time plus the gap; the poses and truths no frame still to come can use
//! are let go, so memory does not grow with the log.
//!
//! A file whose frames would all wait (written topic by topic: all images,
//! then all poses) would make the queue grow with the log. When it passes
//! [`PENDING_MAX`] frames or [`PENDING_MAX_BYTES`], the file's remaining
//! frames are only noted, and read again in a second pass once every pose
//! is known: the queue stays bounded (the poses are held meanwhile), and
//! the result is what the poses say.

use std::collections::{BTreeMap, VecDeque};
use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::SyncSender;

use crate::frames::Pose2;
use crate::record::mcap_file::TimeMap;
use crate::record::{self, Decoded, GroundTruth, McapMessages, MessageKind, RawMessage};

use super::by_file::FileRole;
use super::scan::{Hashing, reason_of};
use super::spec::{Problem, RunSpec};
use super::sync::{NoPose, PoseTrack, TrackNotes};

/// Frames held while waiting for the log to move past them.
pub(crate) const PENDING_MAX: usize = 256;
/// Bytes of frames held so.
pub(crate) const PENDING_MAX_BYTES: usize = 512 << 20;
/// Messages of one kind of problem listed one by one per topic; more are counted.
const LISTED_PER_TOPIC: usize = 20;

/// One frame, read, with what it needs, waiting for a worker.
pub(crate) struct Job {
    pub(crate) index: u64,
    pub(crate) file: usize,
    pub(crate) message: RawMessage,
    pub(crate) pose: Result<Pose2, NoPose>,
    pub(crate) truth: Option<GroundTruth>,
    /// No frame sent after this one is logged earlier than this (the map
    /// tracks frames in log-time order: [`crate::map::order`]).
    pub(crate) floor: u64,
}

/// The workers went away (the run stops).
pub(crate) struct Disconnected;

/// A file's hash, once read whole.
#[derive(Debug, Clone)]
pub(crate) struct FileHash {
    pub(crate) sha256: String,
    pub(crate) bytes: u64,
}

pub(crate) struct Reader<'a> {
    pub(crate) spec: &'a RunSpec,
    pub(crate) image_topic: &'a str,
    pub(crate) pose_topic: &'a str,
    pub(crate) stop: &'a AtomicBool,
    pub(crate) tx: SyncSender<Job>,
    track: PoseTrack,
    notes: TrackNotes,
    truth: BTreeMap<u64, GroundTruth>,
    next_index: u64,
    problems: Vec<Problem>,
    hashes: Vec<Option<FileHash>>,
    listed: BTreeMap<(usize, String), (usize, u64)>,
    /// Frames waiting for the log to move past them. They wait across the
    /// end of a file: a log split into several files (as rosbag2 splits
    /// one) has the poses after a file's last frames in the next file.
    pending: VecDeque<Pending>,
    pending_bytes: usize,
    /// Each file's [`TimeMap`], skimmed before reading.
    maps: Vec<TimeMap>,
    /// The earliest log time of the files after each one.
    later: Vec<u64>,
    /// A file shard's use of each file (`None`: every file is read whole).
    roles: Option<Vec<super::by_file::FileRole>>,
    /// Reading a file that is not the shard's own: its problems and pose
    /// notes are its owner's to report.
    quiet: bool,
}

/// How often (in messages read) poses and truths no frame can use are let go.
const FORGET_EVERY: u64 = 256;

/// What reading found besides the frames.
pub(crate) struct ReadOutcome {
    pub(crate) problems: Vec<Problem>,
    pub(crate) notes: TrackNotes,
    /// Per file, `None` when it could not be read whole.
    pub(crate) hashes: Vec<Option<FileHash>>,
}

/// A file's frames left for its second pass, once its queue overflowed.
struct Deferred {
    /// (image ordinal, frame index, log time).
    frames: Vec<(u64, u64, u64)>,
    /// The queue overflowed: every later frame of the file is deferred.
    deferring: bool,
    /// The earliest log time of the deferred frames.
    from: u64,
}

/// A frame waiting in the queue.
struct Pending {
    /// The file it is in.
    file: usize,
    index: u64,
    /// Among the file's messages on the image topic.
    ordinal: u64,
    message: RawMessage,
}

impl<'a> Reader<'a> {
    pub(crate) fn new(
        spec: &'a RunSpec,
        image_topic: &'a str,
        pose_topic: &'a str,
        stop: &'a AtomicBool,
        tx: SyncSender<Job>,
    ) -> Reader<'a> {
        Reader {
            spec,
            image_topic,
            pose_topic,
            stop,
            tx,
            track: PoseTrack::default(),
            notes: TrackNotes::default(),
            truth: BTreeMap::new(),
            next_index: 0,
            problems: Vec::new(),
            hashes: Vec::new(),
            listed: BTreeMap::new(),
            pending: VecDeque::new(),
            pending_bytes: 0,
            maps: Vec::new(),
            later: Vec::new(),
            roles: None,
            quiet: false,
        }
    }

    /// Read as a file shard: `roles` says what to do with each file.
    pub(crate) fn with_roles(mut self, roles: Option<Vec<super::by_file::FileRole>>) -> Reader<'a> {
        self.roles = roles;
        self
    }

    fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Every file in turn; ends early when the run is stopped. Consumes the
    /// reader, so the workers' channel closes when it returns.
    pub(crate) fn read_all(mut self) -> ReadOutcome {
        // Skimmed first, every file: a later file may hold earlier messages.
        self.maps = self
            .spec
            .mcaps
            .iter()
            .map(|p| {
                File::open(p)
                    .map(|f| TimeMap::skim(&mut BufReader::new(f)))
                    .unwrap_or_default()
            })
            .collect();
        let mut earliest = u64::MAX;
        self.later = vec![u64::MAX; self.maps.len()];
        for k in (0..self.maps.len()).rev() {
            self.later[k] = earliest;
            earliest = earliest.min(self.maps[k].earliest());
        }
        for (k, path) in self.spec.mcaps.iter().enumerate() {
            if self.stopped() {
                self.hashes.push(None);
                continue;
            }
            let role = self.roles.as_ref().map_or(FileRole::Own, |r| r[k]);
            if let FileRole::Count(n) = role {
                self.next_index += n;
                self.hashes.push(None);
                continue;
            }
            self.quiet = role != FileRole::Own;
            // Disconnected: the run stopped; the file is hashed afterwards.
            let hash = self.read_file(k, path).unwrap_or_default();
            self.quiet = false;
            self.hashes.push(hash);
        }
        if !self.stopped() {
            // The rest waited for poses that never came: what is known decides.
            let _ = self.flush_pending(|_| true, u64::MAX);
        }
        ReadOutcome {
            problems: self.problems,
            notes: self.notes,
            hashes: self.hashes,
        }
    }

    fn problem(&mut self, file: usize, topic: Option<&str>, log_time: Option<u64>, reason: String) {
        if self.quiet {
            return;
        }
        if let Some(t) = topic {
            let e = self.listed.entry((file, t.to_string())).or_default();
            if e.0 >= LISTED_PER_TOPIC {
                e.1 += 1;
                return;
            }
            e.0 += 1;
        }
        self.problems.push(Problem {
            file: self.spec.mcaps[file].display().to_string(),
            topic: topic.map(str::to_string),
            log_time,
            reason,
            code: None,
            help: None,
        });
    }

    /// The earliest log time a message still unread can have, file `k`
    /// being read by `messages` (this file's rest and the files after it).
    fn frontier<R: std::io::Read>(&self, k: usize, messages: &McapMessages<R>) -> u64 {
        let here = self
            .maps
            .get(k)
            .map_or(u64::MAX, |m| messages.earliest_unread(m));
        here.min(self.later.get(k).copied().unwrap_or(u64::MAX))
    }

    /// Hand the waiting frames to the workers, oldest first, while `ready`
    /// says so; no frame not waiting is logged before `unread` (what is
    /// still to read, and frames set aside for a second pass).
    fn flush_pending(
        &mut self,
        ready: impl Fn(&Pending) -> bool,
        unread: u64,
    ) -> Result<(), Disconnected> {
        while let Some(p) = self.pending.pop_front_if(|p| ready(p)) {
            self.pending_bytes -= p.message.data.len();
            let waiting = self.pending.iter().map(|p| p.message.log_time).min();
            let floor = unread.min(waiting.unwrap_or(u64::MAX));
            self.send(p, floor)?;
        }
        Ok(())
    }

    /// Hand the frame to a worker with its pose and truth; no frame sent
    /// after it is logged before `floor`.
    fn send(&mut self, p: Pending, floor: u64) -> Result<(), Disconnected> {
        let t = p.message.log_time;
        let job = Job {
            index: p.index,
            file: p.file,
            pose: self.track.at(t, self.spec.max_pose_gap_ns),
            truth: self.truth.remove(&t),
            message: p.message,
            floor,
        };
        self.tx.send(job).map_err(|_| Disconnected)
    }

    /// Image `this` of file `k` (frame `index`, in the window, at the
    /// stride, this shard's): queued to be sent once every message near its
    /// time is read, or left for the second pass (`later`) once the queue
    /// overflowed.
    fn queue_frame<R: std::io::Read>(
        &mut self,
        k: usize,
        this: u64,
        index: u64,
        m: RawMessage,
        later: &mut Deferred,
        messages: &McapMessages<R>,
    ) -> Result<(), Disconnected> {
        let gap = self.spec.max_pose_gap_ns;
        if later.deferring {
            later.frames.push((this, index, m.log_time));
            later.from = later.from.min(m.log_time);
            return Ok(());
        }
        self.pending_bytes += m.data.len();
        self.pending.push_back(Pending {
            file: k,
            index,
            ordinal: this,
            message: m,
        });
        if self.pending.len() > PENDING_MAX || self.pending_bytes > PENDING_MAX_BYTES {
            // Not in log-time order: earlier files' frames go as
            // they are; this file's are noted and read again later.
            let unread = self.frontier(k, messages).min(later.from);
            self.flush_pending(|p| p.file != k, unread)?;
            later.deferring = true;
            for p in self.pending.drain(..) {
                later.from = later.from.min(p.message.log_time);
                later.frames.push((p.ordinal, p.index, p.message.log_time));
            }
            self.pending_bytes = 0;
        }
        let upcoming = self.frontier(k, messages);
        self.flush_pending(
            |p| p.message.log_time.saturating_add(gap) < upcoming,
            upcoming.min(later.from),
        )
    }

    /// A message of the pose topic of file `k`: into the pose track, or a
    /// problem when it cannot be decoded.
    fn take_pose(&mut self, k: usize, m: &RawMessage) {
        match record::decode_message(m, None) {
            Ok(Decoded::Pose(p)) if self.quiet => {
                self.track
                    .push(m.log_time, p.pose, &mut TrackNotes::default())
            }
            Ok(Decoded::Pose(p)) => self.track.push(m.log_time, p.pose, &mut self.notes),
            Ok(Decoded::Frame(_)) => {}
            Err(reason) => self.problem(
                k,
                Some(&m.topic),
                Some(m.log_time),
                format!("pose not used: {reason}"),
            ),
        }
    }

    /// A message of the ground-truth topic of file `k`: kept by its stamp,
    /// or a problem when it is not JSON ground truth.
    fn take_truth(&mut self, k: usize, m: &RawMessage) {
        if m.message_encoding != "json" {
            let why = format!(
                "ground truth in message encoding `{}`, not json",
                m.message_encoding
            );
            self.problem(k, Some(&m.topic), Some(m.log_time), why);
        } else {
            match GroundTruth::from_json(&m.data) {
                Ok(g) => {
                    self.truth.insert(g.stamp_ns, g);
                }
                Err(reason) => self.problem(
                    k,
                    Some(&m.topic),
                    Some(m.log_time),
                    format!("ground truth not used: {reason}"),
                ),
            }
        }
    }

    /// The problems of file `k` read whole: an image or pose topic it does
    /// not have (`None`), or has with a schema that is not read as such.
    fn check_topic_kinds(&mut self, k: usize, image_ok: Option<bool>, pose_ok: Option<bool>) {
        for (what, seen, topic) in [
            ("image", image_ok, self.image_topic),
            ("pose", pose_ok, self.pose_topic),
        ] {
            match seen {
                None => self.problem(k, None, None, format!("the file has no {what} topic `{topic}`")),
                Some(false) => self.problem(
                    k,
                    None,
                    None,
                    format!("the file's topic `{topic}` has a schema modelsight does not read as {what}s"),
                ),
                Some(true) => {}
            }
        }
    }

    /// Read file `k`, sending its frames. `Ok(None)`: it cannot be read.
    fn read_file(&mut self, k: usize, path: &Path) -> Result<Option<FileHash>, Disconnected> {
        let file = match File::open(path) {
            Ok(f) => f,
            Err(e) => {
                self.problem(k, None, None, format!("cannot open the file: {e}"));
                return Ok(None);
            }
        };
        let gap = self.spec.max_pose_gap_ns;
        let shard = self.spec.shard;
        let mut messages =
            McapMessages::from_reader(path, Hashing::new(BufReader::with_capacity(1 << 20, file)));
        let mut later = Deferred {
            frames: Vec::new(),
            deferring: false,
            from: u64::MAX,
        };
        let mut ordinal = 0u64;
        let mut first_image: Option<u64> = None;
        let mut in_window = 0u64;
        let (mut image_ok, mut pose_ok) = (None::<bool>, None::<bool>);
        let mut seen = 0u64;
        while let Some(m) = messages.next() {
            if self.stopped() {
                break;
            }
            seen += 1;
            if seen.is_multiple_of(FORGET_EVERY) {
                let upcoming = self.frontier(k, &messages);
                let held = self.pending.iter().map(|p| p.message.log_time).min();
                let low = upcoming.min(held.unwrap_or(u64::MAX)).min(later.from);
                self.track.forget_before(low, gap);
                self.truth = self.truth.split_off(&low);
            }
            let m = match m {
                Ok(m) => m,
                Err(e) => {
                    self.problem(k, None, None, reason_of(&e));
                    if e.ends_file() {
                        break;
                    }
                    continue;
                }
            };
            if m.topic == self.image_topic {
                let ok = *image_ok.get_or_insert_with(|| kind_of(&m) == Some(MessageKind::Image));
                if !ok {
                    continue;
                }
                let this = ordinal;
                ordinal += 1;
                let t0 = *first_image.get_or_insert(m.log_time);
                let since = m.log_time.saturating_sub(t0) as f64 / 1e9;
                if self.spec.window_from_s.is_some_and(|f| since < f)
                    || self.spec.window_to_s.is_some_and(|e| since > e)
                {
                    continue;
                }
                let chosen = in_window.is_multiple_of(self.spec.stride as u64);
                in_window += 1;
                if !chosen {
                    continue;
                }
                let index = self.next_index;
                self.next_index += 1;
                if shard.is_some_and(|s| !s.takes(index, k)) {
                    continue;
                }
                self.queue_frame(k, this, index, m, &mut later, &messages)?;
                continue;
            }
            if m.topic == self.pose_topic {
                let ok = *pose_ok.get_or_insert_with(|| kind_of(&m) == Some(MessageKind::Pose));
                if ok {
                    self.take_pose(k, &m);
                }
            } else if m.topic == record::ground_truth::TOPIC {
                self.take_truth(k, &m);
            }
            let upcoming = self.frontier(k, &messages);
            self.flush_pending(
                |p| p.message.log_time.saturating_add(gap) < upcoming,
                upcoming.min(later.from),
            )?;
        }
        if self.stopped() {
            return Ok(None);
        }
        let hash = messages
            .into_inner()
            .finish()
            .map(|(sha256, bytes)| FileHash { sha256, bytes });
        self.check_topic_kinds(k, image_ok, pose_ok);
        if !later.frames.is_empty() {
            self.second_pass(k, path, &later.frames)?;
        }
        match hash {
            Ok(h) => Ok(Some(h)),
            Err(e) => {
                self.problem(
                    k,
                    None,
                    None,
                    format!("cannot read the file to its end: {e}"),
                );
                Ok(None)
            }
        }
    }

    /// Read file `k` again for the frames `deferred` (ordinal, index, log
    /// time), in order.
    fn second_pass(
        &mut self,
        k: usize,
        path: &Path,
        deferred: &[(u64, u64, u64)],
    ) -> Result<(), Disconnected> {
        // The earliest log time of the frames after each, and of the files after this one.
        let mut after = vec![self.later.get(k).copied().unwrap_or(u64::MAX); deferred.len()];
        for i in (0..deferred.len().saturating_sub(1)).rev() {
            after[i] = after[i + 1].min(deferred[i + 1].2);
        }
        let Ok(messages) = McapMessages::open(path) else {
            self.problem(
                k,
                None,
                None,
                "the file could not be opened a second time".into(),
            );
            return Ok(());
        };
        let mut next = deferred.iter().zip(after).peekable();
        let mut ordinal = 0u64;
        for m in messages {
            if self.stopped() || next.peek().is_none() {
                break;
            }
            let m = match m {
                Ok(m) => m,
                // The first pass reported it.
                Err(e) if e.ends_file() => break,
                Err(_) => continue,
            };
            if m.topic != self.image_topic {
                continue;
            }
            let this = ordinal;
            ordinal += 1;
            if let Some(&(&(o, index, _), floor)) = next.peek()
                && o == this
            {
                next.next();
                self.send(
                    Pending {
                        file: k,
                        index,
                        ordinal: this,
                        message: m,
                    },
                    floor,
                )?;
            }
        }
        Ok(())
    }
}

fn kind_of(m: &RawMessage) -> Option<MessageKind> {
    record::classify(&m.schema_name, &m.schema_encoding, &m.message_encoding)
}
