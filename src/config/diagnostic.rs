//! Diagnostics: what is wrong with a file, where, and how to fix it.
//!
//! Checks produce [`Issue`]s that name a place by its *path* in the document
//! (`polyhedra[2].polygons[0].vertices`); [`locate`] turns them into
//! [`Diagnostic`]s with byte spans, lines and columns, using the document's
//! [`SpanIndex`]. A `Diagnostic` renders through miette (source line,
//! underline, help) or as JSON.

use std::fmt;
use std::sync::Arc;

use miette::{LabeledSpan, SourceCode};
use serde::Serialize;

use super::spans::{ByteSpan, SpanIndex};

/// How bad a finding is. Errors make `validate` exit 1; warnings do not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The file cannot be used as it is.
    Error,
    /// The file can be used, but something in it is likely a mistake.
    Warning,
}

/// Where in a document a finding points.
#[derive(Debug, Clone, PartialEq)]
pub enum Anchor {
    /// A value, by its path (`instances[3].class`).
    Path(String),
    /// A struct field's name rather than its value.
    Key(String),
    /// A byte span, when the finder already knows it (e.g. ron's own errors).
    Span(ByteSpan),
}

/// A finding not yet tied to source positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Issue {
    /// Stable machine-readable code, e.g. `world::too_few_vertices`.
    pub(crate) code: &'static str,
    /// Error or warning.
    pub severity: Severity,
    /// What is wrong, in one sentence.
    pub message: String,
    pub(crate) help: Option<String>,
    /// Places to underline: the first is primary; each has a label.
    pub(crate) places: Vec<(Anchor, String)>,
}

impl Issue {
    /// An error with its stable code (`world::too_few_vertices`) and message, at no place yet.
    pub fn error(code: &'static str, message: impl Into<String>) -> Issue {
        Issue {
            code,
            severity: Severity::Error,
            message: message.into(),
            help: None,
            places: Vec::new(),
        }
    }

    pub(crate) fn warning(code: &'static str, message: impl Into<String>) -> Issue {
        Issue {
            code,
            severity: Severity::Warning,
            message: message.into(),
            help: None,
            places: Vec::new(),
        }
    }

    /// Point at the value at `path`.
    pub(crate) fn at(mut self, path: impl Into<String>, label: impl Into<String>) -> Issue {
        self.places.push((Anchor::Path(path.into()), label.into()));
        self
    }

    /// Point at the field name at `path`.
    pub(crate) fn at_key(mut self, path: impl Into<String>, label: impl Into<String>) -> Issue {
        self.places.push((Anchor::Key(path.into()), label.into()));
        self
    }

    /// Point at a byte span of the document.
    pub fn at_span(mut self, span: ByteSpan, label: impl Into<String>) -> Issue {
        self.places.push((Anchor::Span(span), label.into()));
        self
    }

    /// Say what to do about it.
    pub fn help(mut self, help: impl Into<String>) -> Issue {
        self.help = Some(help.into());
        self
    }

    pub(crate) fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// A finding located in a named source file.
#[derive(Debug, Clone)]
pub struct Diagnostic {
    /// Stable machine-readable code, e.g. `world::too_few_vertices`.
    pub code: &'static str,
    /// Error or warning.
    pub severity: Severity,
    /// What is wrong, in one sentence.
    pub message: String,
    /// What to do about it, if anything can be said.
    pub help: Option<String>,
    /// File name as given by the user.
    pub file: String,
    /// 1-based line and column of the primary place (0 when the file has no position).
    pub line: usize,
    /// 1-based column of the primary place (0 when the file has no position).
    pub column: usize,
    labels: Vec<(ByteSpan, String)>,
    source: Arc<String>,
}

/// One diagnostic as `validate --format json` prints it.
#[derive(Debug, Clone, Serialize)]
pub struct DiagnosticJson<'a> {
    pub(crate) file: &'a str,
    pub(crate) line: usize,
    pub(crate) column: usize,
    pub(crate) severity: Severity,
    pub(crate) code: &'a str,
    pub(crate) message: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) help: Option<&'a str>,
}

impl Diagnostic {
    /// The diagnostic as `validate --format json` prints it.
    pub fn to_json(&self) -> DiagnosticJson<'_> {
        DiagnosticJson {
            file: &self.file,
            line: self.line,
            column: self.column,
            severity: self.severity,
            code: self.code,
            message: &self.message,
            help: self.help.as_deref(),
        }
    }

    /// A diagnostic about a file as a whole (cannot read it, unknown kind).
    pub(crate) fn whole_file(file: &str, issue: Issue) -> Diagnostic {
        Diagnostic::new(issue, file, (0, 0), Vec::new(), Arc::new(String::new()))
    }

    fn new(
        issue: Issue,
        file: &str,
        (line, column): (usize, usize),
        labels: Vec<(ByteSpan, String)>,
        source: Arc<String>,
    ) -> Diagnostic {
        Diagnostic {
            code: issue.code,
            severity: issue.severity,
            message: issue.message,
            help: issue.help,
            file: file.to_string(),
            line,
            column,
            labels,
            source,
        }
    }

    /// Labels as (line, column, label) — for tests and plain-text output.
    pub fn places(&self) -> Vec<(usize, usize, &str)> {
        self.labels
            .iter()
            .map(|(s, l)| {
                let (line, col) = line_col(&self.source, s.0);
                (line, col, l.as_str())
            })
            .collect()
    }
}

/// Attach source positions to `issues` found in `source` (named `file`).
pub(crate) fn locate(
    file: &str,
    source: Arc<String>,
    index: &SpanIndex,
    issues: Vec<Issue>,
) -> Vec<Diagnostic> {
    issues
        .into_iter()
        .map(|issue| {
            let labels: Vec<(ByteSpan, String)> = issue
                .places
                .iter()
                .filter_map(|(a, label)| {
                    let span = match a {
                        Anchor::Path(p) => index.lookup(p),
                        Anchor::Key(p) => index.key(p),
                        Anchor::Span(s) => Some(*s),
                    }?;
                    Some((clamp(span, source.len()), label.clone()))
                })
                .collect();
            let at = labels
                .first()
                .map_or((1, 1), |(s, _)| line_col(&source, s.0));
            Diagnostic::new(issue, file, at, labels, source.clone())
        })
        .collect()
}

fn clamp(s: ByteSpan, len: usize) -> ByteSpan {
    let a = s.0.min(len);
    (a, s.1.clamp(a, len))
}

/// 1-based line and column (in characters) of byte offset `at`.
pub(crate) fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..floor_char_boundary(text, at)];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// [`line_col`] of offsets that only increase, in one pass over the text
/// (locating every element of a long list with `line_col` would scan the
/// text from its start for each: quadratic).
pub(crate) struct LineCursor<'a> {
    text: &'a str,
    at: usize,
    line: usize,
    col: usize,
}

impl<'a> LineCursor<'a> {
    pub(crate) fn new(text: &'a str) -> LineCursor<'a> {
        LineCursor {
            text,
            at: 0,
            line: 1,
            col: 1,
        }
    }

    /// The 1-based (line, column) of byte `at`, as [`line_col`] gives it.
    /// An offset before the last one asked starts again from the text's start.
    pub(crate) fn to(&mut self, at: usize) -> (usize, usize) {
        let at = floor_char_boundary(self.text, at.min(self.text.len()));
        if at < self.at {
            *self = LineCursor::new(self.text);
        }
        for c in self.text[self.at..at].chars() {
            if c == '\n' {
                self.line += 1;
                self.col = 1;
            } else {
                self.col += 1;
            }
        }
        self.at = at;
        (self.line, self.col)
    }
}

/// Byte offset of 1-based (line, column).
pub(crate) fn offset_of(text: &str, line: usize, col: usize) -> usize {
    let mut off = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let c = l
                .char_indices()
                .nth(col.saturating_sub(1))
                .map_or(l.len(), |(b, _)| b);
            return off + c;
        }
        off += l.len();
    }
    text.len()
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Longest source line a diagnostic shows as a snippet, in bytes. Longer
/// lines (minified or generated files) are named by line and column only:
/// an underline drawn 65,536 columns in is no help to a reader, and the
/// renderer cannot pad that far (it panics).
pub(crate) const MAX_SHOWN_LINE_BYTES: usize = 1000;

impl Diagnostic {
    /// Some labelled line is too long to show (see [`MAX_SHOWN_LINE_BYTES`]).
    fn too_long_to_show(&self) -> bool {
        self.labels.iter().any(|(span, _)| {
            let text = self.source.as_str();
            let (a, b) = (
                floor_char_boundary(text, span.0.min(text.len())),
                floor_char_boundary(text, span.1.min(text.len())),
            );
            let start = text[..a].rfind('\n').map_or(0, |i| i + 1);
            let end = text[b..].find('\n').map_or(text.len(), |i| b + i);
            end - start > MAX_SHOWN_LINE_BYTES
        })
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)?;
        if self.too_long_to_show() {
            write!(
                f,
                " (at {}:{}:{}; the line is too long to show)",
                self.file, self.line, self.column
            )?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostic {}

impl miette::Diagnostic for Diagnostic {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.code))
    }

    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        if self.labels.is_empty() || self.too_long_to_show() {
            None
        } else {
            Some(self as &dyn SourceCode)
        }
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        if self.labels.is_empty() || self.too_long_to_show() {
            return None;
        }
        Some(Box::new(self.labels.iter().enumerate().map(
            |(i, (s, l))| {
                let label = if l.is_empty() { None } else { Some(l.clone()) };
                if i == 0 {
                    LabeledSpan::new_primary_with_span(label, (s.0, s.1 - s.0))
                } else {
                    LabeledSpan::new_with_span(label, (s.0, s.1 - s.0))
                }
            },
        )))
    }
}

impl SourceCode for Diagnostic {
    fn read_span<'a>(
        &'a self,
        span: &miette::SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn miette::SpanContents<'a> + 'a>, miette::MietteError> {
        // Read from the text, then name the contents after the file so the
        // report header shows `file:line:col`.
        let inner =
            self.source
                .as_str()
                .read_span(span, context_lines_before, context_lines_after)?;
        Ok(Box::new(miette::MietteSpanContents::new_named(
            self.file.clone(),
            inner.data(),
            *inner.span(),
            inner.line(),
            inner.column(),
            inner.line_count(),
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_cursor_gives_what_line_col_gives() {
        let text = "ab\ncé\n\n[1, 2],\n  [3, 4]\nlast";
        let mut cursor = LineCursor::new(text);
        for at in (0..=text.len() + 3).chain([2, 0]) {
            assert_eq!(cursor.to(at), line_col(text, at), "at {at}");
        }
    }
}
