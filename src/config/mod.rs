//! Loading RON data files: reading, telling their kind, deserializing with
//! errors at their true position, and locating later semantic findings.
//!
//! Every data file starts with its kind as the top-level struct name:
//! `World(...)`, `Camera(...)`, `Thresholds(...)`, `Palette(...)`,
//! `Obstacles(...)`, `Scenario(...)` or `Run(...)`.

pub(crate) mod diagnostic;
pub(crate) mod ron_file;
pub(crate) mod spans;

use std::path::Path;
use std::sync::{Arc, OnceLock};

use ron::extensions::Extensions;
use serde::de::DeserializeOwned;

pub use diagnostic::{Anchor, Diagnostic, Issue, Severity};
pub use ron_file::{RonFile, load, load_document};
pub(crate) use spans::SpanIndex;

/// What a data file describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A world (`worlds/*.ron`).
    World,
    /// A camera (`cameras/*.ron`).
    Camera,
    /// Detection thresholds (`cameras/*-thresholds.ron`).
    Thresholds,
    /// Materials for `render` (`worlds/*-palette.ron`).
    Palette,
    /// Box obstacles for `render --obstacles`.
    Obstacles,
    /// A recorded run's manifest (`runs/*.ron`).
    Run,
    /// A synthetic run for `synth`.
    Scenario,
}

impl FileKind {
    /// The kind's name in messages (`world`, `run manifest`, ...).
    pub fn name(self) -> &'static str {
        match self {
            FileKind::World => "world",
            FileKind::Camera => "camera",
            FileKind::Thresholds => "thresholds",
            FileKind::Palette => "palette",
            FileKind::Obstacles => "obstacles",
            FileKind::Run => "run manifest",
            FileKind::Scenario => "scenario",
        }
    }
}

/// The text of one data file. Its span index is built only when a finding
/// needs locating, so loading a clean file costs no second scan.
#[derive(Debug, Clone)]
pub struct Document {
    /// The file's name as the user gave it.
    pub file: String,
    /// The file's whole text.
    pub text: Arc<String>,
    index: OnceLock<SpanIndex>,
}

/// Read failures that happen before there is any text to point into.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum LoadError {
    /// The file cannot be read.
    #[error("cannot read {file}: {source}")]
    #[diagnostic(code(io::read))]
    Read {
        /// The file, as given.
        file: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The file is not UTF-8 text.
    #[error("{file} is not UTF-8 text")]
    #[diagnostic(
        code(io::not_utf8),
        help("RON files are UTF-8 text; is this a binary file?")
    )]
    NotUtf8 {
        /// The file, as given.
        file: String,
    },
    /// The text is read but is not a valid file of its kind.
    #[error("{file}: {} error(s)", .diagnostics.iter().filter(|d| d.severity == Severity::Error).count())]
    #[diagnostic(code(validate::invalid))]
    Invalid {
        /// The file, as given.
        file: String,
        /// Every finding, errors and warnings, each at its place in the file.
        #[related]
        diagnostics: Vec<Diagnostic>,
    },
}

/// Largest data file we agree to read (a world of the Spanagel size is ~200 KiB).
pub(crate) const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

impl Document {
    /// Read `path` as UTF-8 text.
    pub fn read(path: &Path) -> Result<Document, LoadError> {
        let file = path.display().to_string();
        let bytes =
            crate::input::read_limited(path, MAX_FILE_BYTES).map_err(|source| LoadError::Read {
                file: file.clone(),
                source,
            })?;
        let mut text =
            String::from_utf8(bytes).map_err(|_| LoadError::NotUtf8 { file: file.clone() })?;
        // Editors on Windows may start UTF-8 files with a byte-order mark;
        // it is not RON. (Positions in diagnostics count from after it, as
        // editors show them.)
        if text.starts_with('\u{feff}') {
            text.drain(..'\u{feff}'.len_utf8());
        }
        Ok(Document::from_text(file, text))
    }

    /// A document of `text`, named `file` in messages (nothing is read).
    pub fn from_text(file: impl Into<String>, text: impl Into<String>) -> Document {
        Document {
            file: file.into(),
            text: Arc::new(text.into()),
            index: OnceLock::new(),
        }
    }

    /// The path -> span index of the text (built on first use).
    pub fn index(&self) -> &SpanIndex {
        self.index
            .get_or_init(|| SpanIndex::build(self.text.clone()))
    }

    /// The kind named by the top-level struct, if any.
    pub fn kind(&self) -> Option<FileKind> {
        match first_identifier(&self.text)? {
            "World" => Some(FileKind::World),
            "Camera" => Some(FileKind::Camera),
            "Thresholds" => Some(FileKind::Thresholds),
            "Palette" => Some(FileKind::Palette),
            "Obstacles" => Some(FileKind::Obstacles),
            "Run" => Some(FileKind::Run),
            "Scenario" => Some(FileKind::Scenario),
            _ => None,
        }
    }

    /// Deserialize the whole document; a syntax or type error comes back
    /// as an [`Issue`] at ron's position, with a "did you mean" hint for
    /// misspelt field and variant names.
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, Issue> {
        ron_options()
            .from_str::<T>(&self.text)
            .map_err(|e| ron_issue(&self.text, e))
    }

    /// Locate findings in this document.
    pub fn locate(&self, issues: Vec<Issue>) -> Vec<Diagnostic> {
        if issues.is_empty() {
            return Vec::new();
        }
        // Findings at a byte position (syntax errors) need no span index;
        // building one for a file that did not even parse (a 60 MB run of
        // `[`) would cost gigabytes.
        let by_path = issues
            .iter()
            .flat_map(|i| &i.places)
            .any(|(a, _)| !matches!(a, Anchor::Span(_)));
        let empty;
        let index = if by_path {
            self.index()
        } else {
            empty = SpanIndex::build(Arc::new(String::new()));
            &empty
        };
        diagnostic::locate(&self.file, self.text.clone(), index, issues)
    }
}

/// The RON dialect of modelsight files: `Some` may be left out, and an enum
/// variant wrapping a struct is written `Prism(class: ..)` rather than `Prism((class: ..))`.
pub fn ron_options() -> ron::Options {
    ron::Options::default()
        .with_default_extension(Extensions::IMPLICIT_SOME | Extensions::UNWRAP_VARIANT_NEWTYPES)
}

fn first_identifier(text: &str) -> Option<&str> {
    let mut rest = text;
    loop {
        rest = rest.trim_start();
        if let Some(r) = rest.strip_prefix("//") {
            rest = r.split_once('\n').map_or("", |(_, r)| r);
        } else if rest.starts_with("/*") {
            // Block comments nest in RON, as the lexer of `spans` reads them.
            let (end, _) = spans::skip_block_comment(rest.as_bytes(), 0);
            rest = &rest[end..];
        } else if rest.starts_with("#!") {
            // RON attribute such as #![enable(implicit_some)]
            rest = rest.split_once(']').map_or("", |(_, r)| r);
        } else {
            break;
        }
    }
    let end = rest
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    if end == 0 { None } else { Some(&rest[..end]) }
}

/// Turn ron's error into an issue at its span, with a helpful hint.
fn ron_issue(text: &str, e: ron::error::SpannedError) -> Issue {
    use ron::error::Error as E;
    let mut start = diagnostic::offset_of(text, e.span.start.line, e.span.start.col);
    // ron places an out-of-range integer after its sign (`-15` at `15`): include the sign.
    if matches!(e.code, E::IntegerOutOfBounds)
        && start > 0
        && matches!(text.as_bytes().get(start - 1), Some(b'-' | b'+'))
    {
        start -= 1;
    }
    let mut end = diagnostic::offset_of(text, e.span.end.line, e.span.end.col);
    if end <= start {
        end = next_token_end(text, start);
    }
    let (code, help): (&'static str, Option<String>) = match &e.code {
        E::NoSuchStructField {
            expected, found, ..
        } => (
            "ron::unknown_field",
            Some(suggest(found, expected, "field")),
        ),
        E::NoSuchEnumVariant {
            expected, found, ..
        } => (
            "ron::unknown_variant",
            Some(suggest(found, expected, "value")),
        ),
        E::MissingStructField { field, .. } => (
            "ron::missing_field",
            Some(format!("add `{field}: ...` to this struct")),
        ),
        E::DuplicateStructField { field, .. } => (
            "ron::duplicate_field",
            Some(format!("remove one of the `{field}` fields")),
        ),
        // A value of the wrong kind where the format wants another: a type error.
        E::ExpectedStructName(_)
        | E::InvalidValueForType { .. }
        | E::ExpectedDifferentLength { .. }
        | E::ExpectedDifferentStructName { .. }
        | E::ExpectedBoolean
        | E::ExpectedFloat
        | E::ExpectedInteger
        | E::ExpectedString
        | E::ExpectedChar
        | E::ExpectedArray
        | E::ExpectedMap
        | E::ExpectedOption
        | E::ExpectedUnit
        | E::ExpectedStructLike
        | E::ExpectedNamedStructLike(_)
        | E::IntegerOutOfBounds => ("ron::type", None),
        E::Message(_) => ("ron::type", None),
        _ => ("ron::syntax", None),
    };
    let mut message = e.code.to_string();
    if let E::NoSuchStructField {
        outer: Some(o),
        found,
        ..
    } = &e.code
    {
        message = format!("unknown field `{found}` in `{o}`");
    }
    let mut issue = Issue::error(code, message).at_span((start, end), "here");
    if let Some(h) = help {
        issue = issue.help(h);
    }
    issue
}

/// A span covering at least one token after `start`, so the underline is visible.
fn next_token_end(text: &str, start: usize) -> usize {
    let rest = &text[start.min(text.len())..];
    let n = rest
        .char_indices()
        .find(|(_, c)| c.is_whitespace() || matches!(c, ',' | ')' | ']' | '}' | ':'))
        .map_or(rest.len(), |(i, _)| i);
    start + n.max(rest.chars().next().map_or(0, char::len_utf8))
}

/// "did you mean `x`?" when a candidate is close, else the list of allowed names.
/// A pixel field that is now an angle of view (`x_px` where `x_deg` is
/// expected: thresholds files before issue 33) says how to convert it.
pub(crate) fn suggest(found: &str, expected: &[&str], what: &str) -> String {
    if let Some(stem) = found.strip_suffix("_px") {
        let deg = format!("{stem}_deg");
        if expected.contains(&deg.as_str()) {
            return format!(
                "`{found}` is now `{deg}`, an angle of view that each camera turns into its own \
                 pixels (px = f tan(deg)): for the thesis's camera, f = 1205.4 px, \
                 deg = atan(px / 1205.4), so 10 px is 0.4753 deg"
            );
        }
    }
    let best = expected
        .iter()
        .map(|c| (strsim::normalized_damerau_levenshtein(found, c), *c))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    match best {
        Some((score, c)) if score >= 0.5 => format!("did you mean `{c}`?"),
        _ if expected.is_empty() => format!("this struct takes no {what}s"),
        _ => format!(
            "expected one of: {}",
            expected
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}
