//! Obstacles in the world: the obstacles of a run's frames associated into
//! tracks on the floor of the map, each with the uncertainty its sightings
//! leave (`tracker`), scored against ground truth (`score`), drawn on the
//! world's plan (`plan`), and added to the world as boxes (`add`).
//!
//! Each frame's obstacles become `Sighting`s where the pipeline ran
//! (`sighting`: the physics of the measurement gives each its covariance),
//! and each frame that can be trusted gets its `View` (the floor it could
//! see, `view`). Both go into the frame's record in `report.json`, and the
//! tracker reads them back from there ([`Tracker::take_line`]): the run, a
//! shard and `report merge` track from the same bytes, so a sharded run's
//! merged map is the unsharded run's. Each obstacle's `track` in the record
//! is filled in as the frame is written.
//!
//! Docs: `docs/map.md`.

mod add;
pub(crate) mod order;
pub(crate) mod plan;
pub(crate) mod score;
pub(crate) mod sighting;
pub(crate) mod track;
pub(crate) mod tracker;
pub(crate) mod view;

use serde::{Deserialize, Serialize};

use crate::record::TruthBox;

pub use add::{AddError, Added, AddedBox, ReportMap, add_obstacles, read_report_map};
pub(crate) use score::MapScore;
pub(crate) use sighting::{NearHull, Sighting, near_hull, pose_covariance, pose_used, sighting};
pub(crate) use track::{MapTrack, TrackStatus};
pub use tracker::{FrameInput, Item, MapSettings, Tracker};
pub(crate) use view::View;

/// An obstacle of a frame record with what the map made of it: its
/// sighting (or a near obstacle's hull) and its track. Serialises as the
/// obstacle's own fields followed by `sighting` / `near_hull_m` (when there
/// is one) and `track` (always: `null` when it has none).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Tracked<T> {
    #[serde(flatten)]
    pub(crate) item: T,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) sighting: Option<Sighting>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) near_hull_m: Option<NearHull>,
    pub(crate) track: Option<u32>,
}

impl<T> Tracked<T> {
    /// An obstacle the map does not take (too far to be trusted).
    pub(crate) fn untracked(item: T) -> Tracked<T> {
        Tracked {
            item,
            sighting: None,
            near_hull_m: None,
            track: None,
        }
    }
}

impl<T> std::ops::Deref for Tracked<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.item
    }
}

/// What the tracker reads of a frame record (`report.json`'s frame line).
#[derive(Debug, Clone, Deserialize)]
pub(crate) struct FrameObs {
    pub(crate) index: u64,
    pub(crate) stamp_ns: u64,
    #[serde(default)]
    pub(crate) obstacles: Vec<ObsItem>,
    #[serde(default)]
    pub(crate) not_avoided: Vec<ObsItem>,
    #[serde(default)]
    pub(crate) view_m: Option<View>,
    #[serde(default)]
    pub(crate) truth: Option<TruthObs>,
}

/// An obstacle as the tracker reads it back.
#[derive(Debug, Clone, Deserialize)]
pub(crate) struct ObsItem {
    pub(crate) width_m: f64,
    pub(crate) height_m: f64,
    #[serde(default)]
    pub(crate) sighting: Option<Sighting>,
    #[serde(default)]
    pub(crate) near_hull_m: Option<NearHull>,
}

/// A frame's truth as the tracker reads it: the boxes and which obstacle
/// (index into `obstacles`) matched which box.
#[derive(Debug, Clone, Deserialize)]
pub(crate) struct TruthObs {
    pub(crate) boxes: Vec<TruthBox>,
    #[serde(default)]
    pub(crate) matches: Vec<MatchObs>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
pub(crate) struct MatchObs {
    pub(crate) truth: usize,
    pub(crate) obstacle: usize,
}

/// The key whose values [`Tracker::take_line`] fills in. It appears in a
/// frame record once per [`Tracked`] obstacle (`obstacles`, then
/// `not_avoided`) and nowhere else; inside a JSON string a `"` is always
/// escaped, so the text `"track":` can only be that key.
const TRACK_KEY: &str = "\"track\":";

/// `line` with the value after each `"track":` replaced by `ids`' in turn;
/// `None` when their numbers differ.
pub(crate) fn fill_tracks(line: &str, ids: &[Option<u32>]) -> Option<String> {
    let mut out = String::with_capacity(line.len() + 4 * ids.len());
    let mut rest = line;
    let mut next = ids.iter();
    while let Some(i) = rest.find(TRACK_KEY) {
        let (head, tail) = rest.split_at(i + TRACK_KEY.len());
        out.push_str(head);
        // The value: `null` or digits.
        let len = if tail.starts_with("null") {
            4
        } else {
            tail.bytes().take_while(u8::is_ascii_digit).count()
        };
        if len == 0 {
            return None;
        }
        match next.next()? {
            Some(id) => out.push_str(&id.to_string()),
            None => out.push_str("null"),
        }
        rest = &tail[len..];
    }
    if next.next().is_some() {
        return None;
    }
    out.push_str(rest);
    Some(out)
}

/// A writer that passes report text on with each `"track":` value in
/// `aliases` replaced by what it maps to (line by line: a frame record is
/// one line).
pub(crate) struct RenameTracks<'a> {
    out: &'a mut dyn std::io::Write,
    aliases: &'a std::collections::BTreeMap<u32, u32>,
    line: Vec<u8>,
}

impl<'a> RenameTracks<'a> {
    pub(crate) fn new(
        out: &'a mut dyn std::io::Write,
        aliases: &'a std::collections::BTreeMap<u32, u32>,
    ) -> Self {
        RenameTracks {
            out,
            aliases,
            line: Vec::new(),
        }
    }

    fn flush_line(&mut self) -> std::io::Result<()> {
        let text = String::from_utf8_lossy(&self.line);
        let renamed = rename_tracks(&text, self.aliases);
        self.out.write_all(renamed.as_bytes())?;
        self.line.clear();
        Ok(())
    }

    /// Write out what is left (the last line without its newline).
    pub(crate) fn finish(mut self) -> std::io::Result<()> {
        self.flush_line()?;
        self.out.flush()
    }
}

impl std::io::Write for RenameTracks<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        for part in buf.split_inclusive(|&b| b == b'\n') {
            self.line.extend_from_slice(part);
            if part.ends_with(b"\n") {
                self.flush_line()?;
            }
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// `line` with each `"track":N` whose N is in `aliases` naming what it maps to.
pub(crate) fn rename_tracks(line: &str, aliases: &std::collections::BTreeMap<u32, u32>) -> String {
    let mut out = String::with_capacity(line.len());
    let mut rest = line;
    while let Some(i) = rest.find(TRACK_KEY) {
        let (head, tail) = rest.split_at(i + TRACK_KEY.len());
        out.push_str(head);
        let len = tail.bytes().take_while(u8::is_ascii_digit).count();
        match tail[..len]
            .parse::<u32>()
            .ok()
            .and_then(|n| aliases.get(&n))
        {
            Some(to) => out.push_str(&to.to_string()),
            None => out.push_str(&tail[..len]),
        }
        rest = &tail[len..];
    }
    out.push_str(rest);
    out
}

/// What [`Tracker::take_line`] gives back.
#[derive(Debug, Clone)]
pub struct Taken {
    /// The frame record with its obstacles' tracks filled in.
    pub(crate) line: String,
    /// Each tracked obstacle's track (`obstacles`, then `not_avoided`).
    pub(crate) ids: Vec<Option<u32>>,
    /// The tracks this frame touched, as they now stand.
    pub(crate) touched: Vec<MapTrack>,
}

impl Tracker {
    /// Track the frame record `line` (one frame's JSON, as `report.json`
    /// holds it) and fill in its tracks. `Err` says why the line is not a
    /// frame record the tracker can read.
    pub fn take_line(&mut self, line: &str) -> Result<Taken, String> {
        let f: FrameObs = serde_json::from_str(line).map_err(|e| e.to_string())?;
        let truth_of = |k: usize| -> Option<&TruthBox> {
            let t = f.truth.as_ref()?;
            let m = t.matches.iter().find(|m| m.obstacle == k)?;
            t.boxes.get(m.truth)
        };
        let items: Vec<Item> = f
            .obstacles
            .iter()
            .enumerate()
            .map(|(k, o)| (o, truth_of(k)))
            .chain(f.not_avoided.iter().map(|o| (o, None)))
            .map(|(o, truth)| Item {
                sighting: o.sighting.as_ref(),
                near: o.near_hull_m.as_ref(),
                width_m: o.width_m,
                height_m: o.height_m,
                truth,
            })
            .collect();
        let input = FrameInput {
            index: f.index,
            stamp_ns: f.stamp_ns,
            items,
            view: f.view_m.as_ref(),
            has_truth: f.truth.is_some(),
            truth_boxes: f.truth.as_ref().map_or(&[], |t| &t.boxes),
        };
        let (ids, touched) = self.frame(&input);
        let line = fill_tracks(line, &ids).ok_or_else(|| {
            format!(
                "the frame has {} obstacle(s) but not as many `track` fields",
                ids.len()
            )
        })?;
        Ok(Taken { line, ids, touched })
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod fill_tests {
    use super::*;

    #[test]
    fn tracks_are_filled_in_order_and_strings_are_left_alone() {
        let line = r#"{"file":"a\"track\":1.mcap","obstacles":[{"w":1,"track":null},{"track":12}],"not_avoided":[{"track":null}]}"#;
        let out = fill_tracks(line, &[Some(3), None, Some(40)]).unwrap();
        assert_eq!(
            out,
            r#"{"file":"a\"track\":1.mcap","obstacles":[{"w":1,"track":3},{"track":null}],"not_avoided":[{"track":40}]}"#
        );
        assert!(fill_tracks(line, &[Some(1)]).is_none());
        assert!(fill_tracks(line, &[None, None, None, None]).is_none());
    }

    #[test]
    fn merged_tracks_are_renamed_across_writes_split_anywhere() {
        let aliases = std::collections::BTreeMap::from([(7, 2), (12, 2)]);
        let text = "{\"track\":7},{\"track\":null}\n{\"track\":12,\"x\":\"a\"},{\"track\":70}\n{\"track\":1}";
        let want = "{\"track\":2},{\"track\":null}\n{\"track\":2,\"x\":\"a\"},{\"track\":70}\n{\"track\":1}";
        for cut in 0..text.len() {
            let mut out = Vec::new();
            let mut w = RenameTracks::new(&mut out, &aliases);
            use std::io::Write;
            w.write_all(&text.as_bytes()[..cut]).unwrap();
            w.write_all(&text.as_bytes()[cut..]).unwrap();
            w.finish().unwrap();
            assert_eq!(String::from_utf8(out).unwrap(), want, "cut at {cut}");
        }
    }
}
