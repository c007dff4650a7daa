//! `world add-obstacles`: a world with a run's confirmed tracks added as
//! boxes, so that running the same log against it explains them.
//!
//! Each confirmed track seen at least `min_sightings` times becomes a
//! `Prism` of its own class (its footprint: the front face's width, the
//! depth where the run saw a face at right angles to it or opposite it,
//! else as deep as it is wide, a guess its comment says; its height) and an
//! instance of it standing where the track is, both preceded by a comment
//! naming the run and the track. The text is added before the closing
//! brackets of the world's `polyhedra` and `instances` lists, the file is
//! laid out as `world fmt` lays it out (every comment kept), and the result
//! must validate. `gone` tracks are listed, never deleted: whether the
//! model's own obstacle there has really gone is for a person to decide.

use crate::config::Document;
use crate::world::World;
use crate::world::fmt::format_text;

use super::track::{MapTrack, TrackStatus};

/// Why the world could not be made.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum AddError {
    /// The file has no list of that name to add to.
    #[error("{file} has no `{list}` list to add to")]
    #[diagnostic(code(map::add_list), help("is it a world file (`World(...)`)?"))]
    NoList {
        /// The file, as given.
        file: String,
        /// The list (`polyhedra`, `instances`).
        list: &'static str,
    },
    /// The world with the boxes added cannot be laid out (the words say why).
    #[error("the world with the tracks added does not lay out: {0}")]
    #[diagnostic(code(map::add_format))]
    Format(String),
    /// The world with the boxes added does not validate (the words say why).
    #[error("the world with the tracks added does not validate: {0}")]
    #[diagnostic(
        code(map::add_invalid),
        help(
            "a track may stand inside a wall or overlap the model's own obstacles; leave it out with a higher --min-sightings"
        )
    )]
    Invalid(String),
}

/// A track made a box.
#[derive(Debug, Clone, PartialEq)]
pub struct AddedBox {
    /// The map track the box comes from.
    pub track: u32,
    /// The class and the instance (the same name).
    pub name: String,
    /// Footprint (depth, width) and height, metres; the depth was seen.
    pub depth_m: f64,
    /// Whether the track's depth was seen; otherwise the depth is the default.
    pub depth_seen: bool,
    /// The footprint's width, metres.
    pub width_m: f64,
    /// The box's height, metres.
    pub height_m: f64,
}

/// What [`add_obstacles`] made.
#[derive(Debug, Clone)]
pub struct Added {
    /// The new world file's text.
    pub text: String,
    /// Each box added, in track order.
    pub added: Vec<AddedBox>,
    /// Gone tracks (listed, not deleted).
    pub gone: Vec<MapTrack>,
    /// Confirmed tracks left out for too few sightings.
    pub too_few: Vec<MapTrack>,
}

/// What `world add-obstacles` reads of a report: the run's name (its
/// manifest, else its first log), the world frame its map is in, and the map.
#[derive(Debug, Clone)]
pub struct ReportMap {
    /// The run's name (its manifest, else its first log).
    pub run: String,
    /// The map's settings, with the world frame the tracks are in.
    pub settings: super::MapSettings,
    /// The map's tracks.
    pub tracks: Vec<MapTrack>,
}

/// Read the map of `report.json`'s bytes; `Err` says why there is none.
pub fn read_report_map(bytes: &[u8]) -> Result<ReportMap, String> {
    #[derive(serde::Deserialize)]
    struct Input {
        role: String,
        file: String,
    }
    #[derive(serde::Deserialize)]
    struct Settings {
        #[serde(default)]
        map: Option<super::MapSettings>,
    }
    #[derive(serde::Deserialize)]
    struct View {
        inputs: Vec<Input>,
        settings: Settings,
        #[serde(default)]
        map: Option<Vec<MapTrack>>,
    }
    let v: View = serde_json::from_slice(bytes)
        .map_err(|e| format!("it is not a report modelsight can read: {e}"))?;
    let (Some(settings), Some(tracks)) = (v.settings.map, v.map) else {
        return Err("it has no map (a report made before runs made maps?)".into());
    };
    let run = v
        .inputs
        .iter()
        .find(|i| i.role == "manifest")
        .or_else(|| v.inputs.iter().find(|i| i.role == "mcap"))
        .map_or_else(|| "run".to_string(), |i| i.file.clone());
    Ok(ReportMap {
        run,
        settings,
        tracks,
    })
}

/// A name of letters, digits and `_` from `s`.
fn identifier(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    while out.contains("__") {
        out = out.replace("__", "_");
    }
    out.trim_matches('_').to_string()
}

/// A number in the world's units, to a hundredth.
fn num(v: f64) -> String {
    let s = format!("{:.2}", v);
    if s == "-0.00" { "0.00".into() } else { s }
}

/// Where to insert before the closing bracket of the list at `path`, and
/// whether its last item needs a comma first.
fn insertion(doc: &Document, text: &str, path: &str) -> Option<(usize, bool)> {
    let (start, end) = doc.index().lookup(path)?;
    let list = text.get(start..end)?;
    if !(list.starts_with('[') && list.ends_with(']')) {
        return None;
    }
    // The last token before `]`, comments and blanks aside.
    let inner = &list[1..list.len() - 1];
    let code: String = inner
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let last = code.trim_end().chars().last();
    Some((end - 1, last.is_some_and(|c| c != ',')))
}

/// `world_text` (the world `world` was loaded from, named `file`) with the
/// confirmed tracks of `tracks` seen at least `min_sightings` times added
/// as boxes; `run` names the run in the comments.
pub fn add_obstacles(
    file: &str,
    world_text: &str,
    world: &World,
    tracks: &[MapTrack],
    run: &str,
    min_sightings: u32,
) -> Result<Added, AddError> {
    let doc = Document::from_text(file, world_text);
    let m = world.units.metres();
    let prefix = {
        let p = identifier(
            std::path::Path::new(run)
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or(run),
        );
        if p.is_empty() { "run".to_string() } else { p }
    };
    let taken = |name: &str| {
        world.polyhedra.iter().any(|p| p.class == name)
            || world.instances.iter().any(|i| i.name == name)
    };
    let mut classes = String::new();
    let mut instances = String::new();
    let mut added = Vec::new();
    let mut too_few = Vec::new();
    for t in tracks.iter().filter(|t| t.status == TrackStatus::Confirmed) {
        if t.sightings < min_sightings {
            too_few.push(t.clone());
            continue;
        }
        let mut name = format!("{prefix}_track_{}", t.id);
        let mut k = 2;
        while taken(&name) {
            name = format!("{prefix}_track_{}_{k}", t.id);
            k += 1;
        }
        let (depth, seen) = match t.depth_m {
            Some(d) if d > 0.0 => (d, true),
            _ => (t.width_m, false),
        };
        // The footprint's centre lies half its depth behind the front face.
        let facing = t.facing_deg.to_radians();
        let centre = crate::frames::Pose2::new(
            t.position_m.x - 0.5 * depth * facing.cos(),
            t.position_m.y - 0.5 * depth * facing.sin(),
            facing,
        );
        let local = world.frame.robot_to_vision_local(centre);
        let (d, w, h) = (depth / m, t.width_m / m, t.height_m / m);
        let sigma_cm = 100.0 * (t.cov_m2[0][0] + t.cov_m2[1][1]).max(0.0).sqrt();
        classes.push_str(&format!(
            "\n        // Track {} of the run {run}: seen {} times, the front face's centre to +/- {:.1} cm;\n        // {:.2} m wide, {:.2} m high, {}.\n        Prism(class: \"{name}\", fixed: false, obstacle: true, outline: [(0.0, 0.0), ({}, 0.0), ({}, {}), (0.0, {})], bottom: 0.0, top: {}),",
            t.id,
            t.sightings,
            sigma_cm,
            t.width_m,
            t.height_m,
            if seen {
                format!("{depth:.2} m deep (seen)")
            } else {
                "as deep as it is wide (its depth was not seen)".to_string()
            },
            num(d),
            num(d),
            num(w),
            num(w),
            num(h),
        ));
        instances.push_str(&format!(
            "\n        // Track {} of the run {run}.\n        Instance(name: \"{name}\", class: \"{name}\", position: ({}, {}, 0.0), pivot: ({}, {}), rotation_deg: {}),",
            t.id,
            num(local.x / m),
            num(local.y / m),
            num(d / 2.0),
            num(w / 2.0),
            num(local.theta.to_degrees()),
        ));
        added.push(AddedBox {
            track: t.id,
            name,
            depth_m: depth,
            depth_seen: seen,
            width_m: t.width_m,
            height_m: t.height_m,
        });
    }
    let gone: Vec<MapTrack> = tracks
        .iter()
        .filter(|t| t.status == TrackStatus::Gone)
        .cloned()
        .collect();
    let mut text = world_text.to_string();
    if !added.is_empty() {
        // The later list first, so the earlier one's position holds.
        let mut edits = Vec::new();
        for (list, body) in [("polyhedra", &classes), ("instances", &instances)] {
            let (at, comma) = insertion(&doc, world_text, list).ok_or(AddError::NoList {
                file: file.into(),
                list,
            })?;
            edits.push((at, comma, body));
        }
        edits.sort_by_key(|e| std::cmp::Reverse(e.0));
        for (at, comma, body) in edits {
            let insert = format!("{}{body}\n    ", if comma { "," } else { "" });
            text.insert_str(at, &insert);
        }
        text = format_text(&text).map_err(|e| AddError::Format(e.to_string()))?;
        let out = Document::from_text(file, text.clone());
        World::from_document(&out).map_err(|e| AddError::Invalid(e.to_string()))?;
    }
    Ok(Added {
        text,
        added,
        gone,
        too_few,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_identifiers() {
        assert_eq!(identifier("hallway-demo.ron"), "hallway_demo_ron");
        assert_eq!(identifier("--A b--"), "a_b");
        assert_eq!(num(-0.001), "0.00");
    }
}
