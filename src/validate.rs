//! `modelsight validate`: tell each file's kind, check its syntax and meaning,
//! and report every problem with its place.

use std::path::Path;

use crate::camera::Camera;
use crate::config::{self, Diagnostic, Document, FileKind, Issue, LoadError, RonFile, Severity};
use crate::run::RunManifest;
use crate::synth::{ImageFormat, Scenario};
use crate::thresholds::Thresholds;
use crate::view::render::{ObstaclesFile, Palette};
use crate::world::World;

/// The outcome for one file.
#[derive(Debug, Clone)]
pub struct FileReport {
    /// The file, as given.
    pub file: String,
    /// What the file is (by its first word: `World(`, `Camera(`, ...); `None` when that cannot be
    /// told.
    pub kind: Option<FileKind>,
    /// Errors first, then warnings.
    pub diagnostics: Vec<Diagnostic>,
    /// One line describing a file that has no errors.
    pub summary: Option<String>,
}

impl FileReport {
    /// How many of the diagnostics are errors.
    pub fn errors(&self) -> usize {
        self.diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count()
    }

    /// How many of the diagnostics are warnings.
    pub fn warnings(&self) -> usize {
        self.diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Warning)
            .count()
    }
}

/// Validate one file on disk.
pub fn validate_path(path: &Path) -> FileReport {
    let doc = match Document::read(path) {
        Ok(d) => d,
        Err(e) => {
            let file = path.display().to_string();
            let (code, help) = match &e {
                LoadError::NotUtf8 { .. } => ("io::not_utf8", "RON files are UTF-8 text"),
                _ => ("io::read", "check the path and permissions"),
            };
            let d = Diagnostic::whole_file(&file, Issue::error(code, e.to_string()).help(help));
            return FileReport {
                file,
                kind: None,
                diagnostics: vec![d],
                summary: None,
            };
        }
    };
    validate_document(&doc, path.parent().unwrap_or(Path::new(".")))
}

/// Validate a document already read; `base` resolves relative paths inside it.
pub fn validate_document(doc: &Document, base: &Path) -> FileReport {
    match doc.kind() {
        None => {
            let issue = Issue::error(
                "validate::unknown_kind",
                "cannot tell what kind of file this is",
            )
            .at_span(
                first_word(doc),
                "expected `World(`, `Camera(`, `Thresholds(`, `Palette(`, `Obstacles(`, `Scenario(` or `Run(` here",
            )
            .help("start the file with its kind: `World(...)`, `Camera(...)` or `Thresholds(...)`");
            report(doc, None, doc.locate(vec![issue]), None)
        }
        Some(FileKind::World) => checked(doc, base, |w: &World| {
            let info = w.info();
            let c = &info.counts;
            format!(
                "world `{}`: {} polyhedra, {} polygons, {} vertices, {} vertical edges, {} ceiling links, {} instances ({})",
                info.name,
                c.polyhedra,
                c.polygons,
                c.vertices,
                c.vertical_edges,
                c.ceilings,
                c.instances,
                info.units
            )
        }),
        Some(FileKind::Camera) => checked(doc, base, |c: &Camera| {
            format!(
                "camera `{}`: {} x {} px, f = {:.1} px, {:.4} m high, tilted {:.2} deg down",
                c.name,
                c.width,
                c.height,
                c.fx,
                c.height_m,
                c.tilt_down.to_degrees()
            ) + &if c.roll != 0.0 || c.yaw != 0.0 {
                format!(
                    ", rolled {:.2} deg, yawed {:.2} deg",
                    c.roll.to_degrees(),
                    c.yaw.to_degrees()
                )
            } else {
                String::new()
            } + if c.distortion.is_some() {
                ", with lens distortion"
            } else {
                ""
            }
        }),
        Some(FileKind::Palette) => checked(doc, base, |p: &Palette| {
            format!("palette `{}`: {} classes", p.name, p.classes.len())
        }),
        Some(FileKind::Obstacles) => checked(doc, base, |o: &ObstaclesFile| {
            format!("obstacles: {} boxes ({})", o.boxes.len(), o.units)
        }),
        Some(FileKind::Scenario) => checked(doc, base, |s: &Scenario| {
            let last = s.frames.last().map_or(0, |f| f.log_time_ns);
            let first = s.frames.first().map_or(0, |f| f.log_time_ns);
            format!(
                "scenario: {} frames over {:.2} s in world `{}`, {} boxes, {} on `{}`",
                s.frames.len(),
                (last - first) as f64 * 1e-9,
                s.world.name,
                s.obstacles.as_ref().map_or(0, |o| o.boxes.len()),
                match s.image {
                    ImageFormat::Raw => "raw rgb8".to_string(),
                    ImageFormat::Jpeg(q) => format!("JPEG q{q}"),
                },
                s.image_topic
            )
        }),
        Some(FileKind::Thresholds) => checked(doc, base, |t: &Thresholds| {
            format!("thresholds `{}`: every value in range", t.name)
        }),
        Some(FileKind::Run) => {
            let mut r = checked(doc, base, |m: &RunManifest| {
                format!(
                    "run manifest: {} MCAP file(s), world {}, camera {}",
                    m.mcap.len(),
                    m.world.display(),
                    m.camera.display()
                )
            });
            // The files it names are checked (loaded, the topics read) once
            // the manifest itself is sound, as `run` checks them.
            if r.errors() == 0
                && let Ok((m, _)) = config::load_document::<RunManifest>(doc, base)
            {
                let found = doc.locate(m.check_inputs());
                if found.iter().any(|d| d.severity == Severity::Error) {
                    r.summary = None;
                }
                r.diagnostics.extend(found);
                r.diagnostics
                    .sort_by_key(|d| (d.severity, d.line, d.column));
            }
            r
        }
    }
}

/// The report of loading `doc` as a `K`: every finding, and `summary` of
/// the value when it loads.
fn checked<K: RonFile>(
    doc: &Document,
    base: &Path,
    summary: impl FnOnce(&K) -> String,
) -> FileReport {
    let (summary, diagnostics) = match config::load_document::<K>(doc, base) {
        Ok((value, warnings)) => (Some(summary(&value)), warnings),
        Err(LoadError::Invalid { diagnostics, .. }) => (None, diagnostics),
        Err(e) => (
            None,
            vec![Diagnostic::whole_file(
                &doc.file,
                Issue::error("io::read", e.to_string()),
            )],
        ),
    };
    report(doc, Some(K::KIND), diagnostics, summary)
}

/// The report for `doc`, its diagnostics ordered errors first, then by place.
fn report(
    doc: &Document,
    kind: Option<FileKind>,
    mut diagnostics: Vec<Diagnostic>,
    summary: Option<String>,
) -> FileReport {
    diagnostics.sort_by_key(|d| (d.severity, d.line, d.column));
    FileReport {
        file: doc.file.clone(),
        kind,
        diagnostics,
        summary,
    }
}

/// The span of the document's first word (after any leading comments), where
/// its kind should be named; the first character when there is no word.
fn first_word(doc: &Document) -> (usize, usize) {
    let start = doc
        .index()
        .lookup("")
        .map_or(0, |s| s.0)
        .min(doc.text.len());
    let rest = doc.text.get(start..).unwrap_or_default();
    let word = rest
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    let len = if word > 0 {
        word
    } else {
        rest.chars().next().map_or(0, char::len_utf8)
    };
    (start, start + len)
}

/// Does `after` mean what `before` means? Both texts are parsed as the kind
/// `before` names (world, camera, ..., or sonar `Segments`) and the values
/// compared; a text that does not parse as its kind (a type error) is
/// compared as plain RON values instead. `Err` says what differs.
/// `world fmt` checks every file it rewrites with this.
pub fn same_meaning(before: &str, after: &str) -> Result<(), String> {
    use crate::camera::CameraFile;
    use crate::run::manifest::RunFile;
    use crate::synth::scenario::ScenarioFile;
    use crate::world::schema::WorldFile;

    fn typed<T: serde::de::DeserializeOwned + PartialEq>(
        a: &str,
        b: &str,
    ) -> Option<Result<(), String>> {
        let opts = config::ron_options();
        let x: T = opts.from_str(a).ok()?;
        Some(match opts.from_str::<T>(b) {
            Ok(y) if x == y => Ok(()),
            Ok(_) => Err("the parsed values differ".into()),
            Err(e) => Err(format!("the new text does not parse: {e}")),
        })
    }
    let doc = Document::from_text("", before);
    let checked = match doc.kind() {
        Some(FileKind::World) => typed::<WorldFile>(before, after),
        Some(FileKind::Camera) => typed::<CameraFile>(before, after),
        Some(FileKind::Thresholds) => typed::<Thresholds>(before, after),
        Some(FileKind::Palette) => typed::<Palette>(before, after),
        Some(FileKind::Obstacles) => typed::<ObstaclesFile>(before, after),
        Some(FileKind::Run) => typed::<RunFile>(before, after),
        Some(FileKind::Scenario) => typed::<ScenarioFile>(before, after),
        None => segments(before, after),
    };
    if let Some(r) = checked {
        return r;
    }
    let opts = config::ron_options();
    match (
        opts.from_str::<ron::Value>(before),
        opts.from_str::<ron::Value>(after),
    ) {
        (Ok(x), Ok(y)) if x == y => Ok(()),
        (Ok(_), Ok(_)) => Err("the parsed values differ".into()),
        (Ok(_), Err(e)) => Err(format!("the new text does not parse: {e}")),
        // Neither parses: the formatter's own token check is all there is.
        (Err(_), _) => Ok(()),
    }
}

/// Sonar segment files: the same segments (coordinates and weights; their
/// ids are positions in the text, which a new layout moves).
fn segments(before: &str, after: &str) -> Option<Result<(), String>> {
    use crate::units::Units;
    use crate::world::sonar::{SegmentFormat, parse_segments};
    let parse = |t: &str| parse_segments(&Document::from_text("", t), SegmentFormat::Ron, Units::M);
    let a = parse(before).ok()?;
    Some(match parse(after) {
        Ok(b)
            if a.len() == b.len()
                && a.iter()
                    .zip(&b)
                    .all(|(p, q)| p.a == q.a && p.b == q.b && p.weight == q.weight) =>
        {
            Ok(())
        }
        Ok(_) => Err("the segments differ".into()),
        Err(e) => Err(format!("the new text does not parse: {e}")),
    })
}
