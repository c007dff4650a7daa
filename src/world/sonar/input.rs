//! Reading sonar wall segments: CSV, RON or JSON, every finding located.
//!
//! - **CSV**: one segment a line, `x1,y1,x2,y2[,weight]`; blank lines, `#`
//!   comments and one header line (a first line that is not numbers) are
//!   allowed. A segment's id is its line number.
//! - **RON**: `Segments(segments: [(x1, y1, x2, y2), (x1, y1, x2, y2, weight), ...])`,
//!   or the bare list. A segment's id is the line (and column) it starts on.
//! - **JSON**: `{"segments": [[x1, y1, x2, y2], ...]}`, or the bare array;
//!   ids as for RON.
//!
//! Coordinates are in the robot's global frame (REP 103) in the unit the
//! caller names; they come back in metres.

use serde::Deserialize;

use crate::config::{Document, Issue, LoadError};
use crate::units::Units;

/// Where a segment was written: its 1-based line, and column for RON and
/// JSON (several segments may share a line there).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SegmentId {
    /// 1-based line of the segment in its file.
    pub line: usize,
    /// 0 for CSV (a line holds one segment).
    pub column: usize,
}

impl std::fmt::Display for SegmentId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.column == 0 {
            write!(f, "line {}", self.line)
        } else {
            write!(f, "line {}:{}", self.line, self.column)
        }
    }
}

/// One wall segment seen by sonar, robot frame, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SonarSegment {
    /// One end (robot frame, metres).
    pub a: [f64; 2],
    /// The other end (robot frame, metres).
    pub b: [f64; 2],
    /// Confidence weight (1 when the file gives none); scales the segment's
    /// mass in every fit.
    pub weight: f64,
    /// Where the segment was written.
    pub id: SegmentId,
}

impl SonarSegment {
    pub(crate) fn length(&self) -> f64 {
        (self.b[0] - self.a[0]).hypot(self.b[1] - self.a[1])
    }
}

/// The input formats, chosen by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentFormat {
    /// `x1,y1,x2,y2[,weight]` a line (`.csv`).
    Csv,
    /// RON `Segments(segments: [(x1, y1, x2, y2), ...])` (`.ron`).
    Ron,
    /// JSON `{"segments": [[x1, y1, x2, y2], ...]}` or the bare list (`.json`).
    Json,
}

impl SegmentFormat {
    /// The format a file name implies (`.csv`, `.ron`, `.json`).
    pub fn from_path(p: &std::path::Path) -> Option<SegmentFormat> {
        match p.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "csv" | "txt" => Some(SegmentFormat::Csv),
            "ron" => Some(SegmentFormat::Ron),
            "json" => Some(SegmentFormat::Json),
            _ => None,
        }
    }
}

/// Largest coordinate magnitude accepted, metres: a building map is at most a
/// few kilometres across; beyond this a number is a unit mistake or garbage.
pub(crate) const MAX_COORD_M: f64 = 1.0e5;
/// Shortest segment accepted, metres (sonar resolution is centimetres).
pub(crate) const MIN_LENGTH_M: f64 = 1.0e-4;
/// Most segments one file may hold.
pub(crate) const MAX_SEGMENTS: usize = 5_000_000;
/// Stop collecting findings after this many (the file is clearly wrong).
const MAX_FINDINGS: usize = 50;

/// Parse and check every segment of `doc`; lengths in `units`, returned in
/// metres. All findings come back located, or the segments.
pub fn parse_segments(
    doc: &Document,
    format: SegmentFormat,
    units: Units,
) -> Result<Vec<SonarSegment>, LoadError> {
    let invalid = |mut issues: Vec<Issue>| {
        // In the order of the file, whichever phase found them.
        issues.sort_by_key(|i| match i.places.first() {
            Some((crate::config::Anchor::Span(s), _)) => s.0,
            _ => 0,
        });
        LoadError::Invalid {
            file: doc.file.clone(),
            diagnostics: doc.locate(issues),
        }
    };
    let (raw, mut issues) = match format {
        SegmentFormat::Csv => parse_csv(&doc.text),
        SegmentFormat::Ron => parse_structured(doc, false).map_err(invalid)?,
        SegmentFormat::Json => parse_structured(doc, true).map_err(invalid)?,
    };
    let m = units.metres();
    let mut out = Vec::with_capacity(raw.len());
    if raw.is_empty() && issues.is_empty() {
        issues.push(
            Issue::error("sonar::no_segments", "the file holds no segments")
                .help("one segment a line: x1,y1,x2,y2[,weight]"),
        );
    }
    if raw.len() > MAX_SEGMENTS {
        issues.push(Issue::error(
            "sonar::too_many_segments",
            format!(
                "{} segments; at most {MAX_SEGMENTS} are accepted",
                raw.len()
            ),
        ));
        return Err(invalid(issues));
    }
    for r in raw {
        if issues.len() >= MAX_FINDINGS {
            break;
        }
        let here = |i: Issue| i.at_span(r.span, "this segment");
        let v = r.values;
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            issues.push(here(Issue::error(
                "sonar::not_finite",
                format!(
                    "segment at {} has a non-finite {} ({})",
                    r.id, FIELD_NAMES[k], v[k]
                ),
            )));
            continue;
        }
        let seg = SonarSegment {
            a: [v[0] * m, v[1] * m],
            b: [v[2] * m, v[3] * m],
            weight: v[4],
            id: r.id,
        };
        if let Some(k) = v[..4].iter().position(|x| (x * m).abs() > MAX_COORD_M) {
            issues.push(here(
                Issue::error(
                    "sonar::absurd_coordinate",
                    format!(
                        "segment at {} has {} = {} {}, beyond {} km",
                        r.id,
                        FIELD_NAMES[k],
                        v[k],
                        units,
                        MAX_COORD_M / 1000.0
                    ),
                )
                .help("is --units right? (the default is m)"),
            ));
            continue;
        }
        if seg.length() < MIN_LENGTH_M {
            issues.push(here(Issue::error(
                "sonar::zero_length",
                format!(
                    "segment at {} has zero length (its ends are {} {units} apart)",
                    r.id,
                    seg.length() / m
                ),
            )));
            continue;
        }
        if seg.weight <= 0.0 || seg.weight > 1.0e6 {
            issues.push(here(
                Issue::error(
                    "sonar::bad_weight",
                    format!("segment at {} has weight {}", r.id, seg.weight),
                )
                .help("a weight is a positive confidence, 1 by default"),
            ));
            continue;
        }
        out.push(seg);
    }
    if issues.is_empty() {
        Ok(out)
    } else {
        Err(invalid(issues))
    }
}

const FIELD_NAMES: [&str; 5] = ["x1", "y1", "x2", "y2", "weight"];

/// A segment as read, before checking.
struct RawSegment {
    values: [f64; 5],
    id: SegmentId,
    span: (usize, usize),
}

// ------------------------------------------------------------------ CSV ---

fn parse_csv(text: &str) -> (Vec<RawSegment>, Vec<Issue>) {
    let mut out = Vec::new();
    let mut issues = Vec::new();
    let mut seen_data_or_header = false;
    let mut offset = 0;
    for (i, raw_line) in text.split_inclusive('\n').enumerate() {
        let start = offset;
        offset += raw_line.len();
        let line = raw_line.trim_end_matches(['\n', '\r']);
        let content = match line.find('#') {
            Some(k) => &line[..k],
            None => line,
        };
        if content.trim().is_empty() {
            continue;
        }
        let fields: Vec<(usize, &str)> = split_fields(content);
        let numbers: Vec<Option<f64>> = fields.iter().map(|(_, f)| parse_number(f)).collect();
        if !seen_data_or_header && numbers.iter().any(Option::is_none) {
            // The header line: names, not numbers.
            seen_data_or_header = true;
            continue;
        }
        seen_data_or_header = true;
        let id = SegmentId {
            line: i + 1,
            column: 0,
        };
        let span = (start, start + content.trim_end().len());
        if fields.len() != 4 && fields.len() != 5 {
            issues.push(
                Issue::error(
                    "sonar::field_count",
                    format!(
                        "line {} has {} field(s); a segment is x1,y1,x2,y2[,weight]",
                        i + 1,
                        fields.len()
                    ),
                )
                .at_span(span, "this line"),
            );
        } else if let Some(k) = numbers.iter().position(Option::is_none) {
            let (col, f) = fields[k];
            issues.push(
                Issue::error(
                    "sonar::not_a_number",
                    format!(
                        "{} on line {} is `{}`, not a number",
                        FIELD_NAMES[k],
                        i + 1,
                        f
                    ),
                )
                .at_span((start + col, start + col + f.len().max(1)), "here"),
            );
        } else {
            let mut values = [0.0, 0.0, 0.0, 0.0, 1.0];
            for (k, v) in numbers.iter().enumerate() {
                values[k] = v.unwrap_or(f64::NAN);
            }
            out.push(RawSegment { values, id, span });
        }
        if issues.len() >= MAX_FINDINGS {
            break;
        }
    }
    (out, issues)
}

/// Comma-separated fields with their byte offsets, trimmed.
fn split_fields(s: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut at = 0;
    for f in s.split(',') {
        let lead = f.len() - f.trim_start().len();
        out.push((at + lead, f.trim()));
        at += f.len() + 1;
    }
    out
}

/// A decimal number; `nan` and `inf` parse (and are then refused as not finite).
fn parse_number(s: &str) -> Option<f64> {
    s.parse::<f64>().ok()
}

// ----------------------------------------------------------- RON / JSON ---

/// A segment in RON or JSON: a tuple of four or five numbers, or named fields.
#[derive(Deserialize)]
#[serde(untagged)]
enum SegmentSpec {
    Four(f64, f64, f64, f64),
    Five(f64, f64, f64, f64, f64),
    Named {
        x1: f64,
        y1: f64,
        x2: f64,
        y2: f64,
        #[serde(default)]
        weight: Option<f64>,
    },
}

impl SegmentSpec {
    fn values(&self) -> [f64; 5] {
        match *self {
            SegmentSpec::Four(a, b, c, d) => [a, b, c, d, 1.0],
            SegmentSpec::Five(a, b, c, d, w) => [a, b, c, d, w],
            SegmentSpec::Named {
                x1,
                y1,
                x2,
                y2,
                weight,
            } => [x1, y1, x2, y2, weight.unwrap_or(1.0)],
        }
    }
}

#[derive(Deserialize)]
#[serde(rename = "Segments", deny_unknown_fields)]
struct SegmentsFile {
    segments: Vec<SegmentSpec>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum SegmentsDoc {
    File(SegmentsFile),
    List(Vec<SegmentSpec>),
}

fn parse_structured(
    doc: &Document,
    json: bool,
) -> Result<(Vec<RawSegment>, Vec<Issue>), Vec<Issue>> {
    let specs: Vec<SegmentSpec> = if json {
        match serde_json::from_str::<SegmentsDoc>(&doc.text) {
            Ok(SegmentsDoc::File(f)) => f.segments,
            Ok(SegmentsDoc::List(l)) => l,
            Err(e) => {
                let at = crate::config::diagnostic::offset_of(&doc.text, e.line(), e.column());
                let msg = if e.is_data() {
                    format!(
                        "{e}; expected {{\"segments\": [[x1, y1, x2, y2], ...]}} or a bare array of segments"
                    )
                } else {
                    e.to_string()
                };
                return Err(vec![
                    Issue::error("sonar::json", msg).at_span((at, at + 1), "here"),
                ]);
            }
        }
    } else {
        let trimmed = strip_ron_comments_start(&doc.text);
        let parsed = if trimmed.starts_with('[') {
            doc.parse::<Vec<SegmentSpec>>()
        } else {
            doc.parse::<SegmentsFile>().map(|f| f.segments)
        };
        parsed.map_err(|i| vec![i])?
    };
    let starts = element_starts(&doc.text, json);
    let mut out = Vec::with_capacity(specs.len());
    // The elements' starts increase: one pass locates them all.
    let mut lines = crate::config::diagnostic::LineCursor::new(&doc.text);
    for (k, s) in specs.iter().enumerate() {
        let (id, span) = match starts.get(k) {
            Some(&(at, end)) => {
                let (line, column) = lines.to(at);
                (SegmentId { line, column }, (at, end))
            }
            None => (
                SegmentId {
                    line: 0,
                    column: k + 1,
                },
                (0, 0),
            ),
        };
        out.push(RawSegment {
            values: s.values(),
            id,
            span,
        });
    }
    Ok((out, Vec::new()))
}

/// The text after leading whitespace and comments.
fn strip_ron_comments_start(t: &str) -> &str {
    let mut s = t.trim_start();
    loop {
        if let Some(r) = s.strip_prefix("//") {
            s = r.split_once('\n').map_or("", |x| x.1).trim_start();
        } else if let Some(r) = s.strip_prefix("/*") {
            s = r.split_once("*/").map_or("", |x| x.1).trim_start();
        } else {
            return s;
        }
    }
}

/// Byte spans of the elements of the segment list: the top-level list, or
/// the list after the `segments` key. A light scan that skips strings and
/// comments; it only places findings, the parse above decides what is valid.
fn element_starts(text: &str, json: bool) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut depth = 0usize;
    let mut list_depth = None;
    let mut after_key = false;
    let mut out = Vec::new();
    let mut elem_start: Option<usize> = None;
    while i < b.len() {
        let c = b[i];
        match c {
            b'"' => {
                let s = i;
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                if text.get(s + 1..i) == Some("segments") {
                    after_key = true;
                }
            }
            b'/' if !json && b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if !json && b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                    i += 1;
                }
                i += 1;
            }
            b'[' | b'(' | b'{' => {
                if list_depth.is_none() && c == b'[' && (depth == 0 || after_key) {
                    list_depth = Some(depth + 1);
                } else if Some(depth) == list_depth && elem_start.is_none() {
                    elem_start = Some(i);
                }
                depth += 1;
            }
            b']' | b')' | b'}' => {
                depth = depth.saturating_sub(1);
                if Some(depth + 1) == list_depth && c == b']' {
                    break;
                }
                if Some(depth) == list_depth
                    && let Some(s) = elem_start.take()
                {
                    out.push((s, i + 1));
                }
            }
            _ if !json && list_depth.is_none() && text[i..].starts_with("segments") => {
                after_key = true;
                i += "segments".len() - 1;
            }
            _ => {}
        }
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csv(text: &str) -> Result<Vec<SonarSegment>, LoadError> {
        parse_segments(
            &Document::from_text("walls.csv", text),
            SegmentFormat::Csv,
            Units::M,
        )
    }

    fn messages(e: LoadError) -> Vec<(usize, usize, String)> {
        match e {
            LoadError::Invalid { diagnostics, .. } => diagnostics
                .into_iter()
                .map(|d| (d.line, d.column, d.message))
                .collect(),
            other => panic!("{other}"),
        }
    }

    #[test]
    fn csv_with_header_comments_and_weights() {
        let s =
            csv("# sonar map\nx1,y1,x2,y2,weight\n0,0,1,0\n\n1,0,1,2,0.5 # east wall\n").unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].id.line, 3);
        assert_eq!(s[1].id.line, 5);
        assert_eq!(s[1].b, [1.0, 2.0]);
        assert_eq!(s[1].weight, 0.5);
        assert_eq!(s[0].weight, 1.0);
    }

    #[test]
    fn csv_findings_are_located() {
        let e =
            messages(csv("0,0,1,0\n0,0,0,0\n1,nan,2,2\n3,x,4,4\n1,2,3\n9e9,0,1,0\n").unwrap_err());
        let lines: Vec<usize> = e.iter().map(|m| m.0).collect();
        assert_eq!(lines, vec![2, 3, 4, 5, 6], "in file order: {e:?}");
        assert!(
            e.iter()
                .any(|m| m.0 == 4 && m.1 == 3 && m.2.contains("`x`")),
            "{e:?}"
        );
        assert!(e.iter().any(|m| m.2.contains("zero length")));
        assert!(e.iter().any(|m| m.2.contains("non-finite y1")));
        assert!(e.iter().any(|m| m.2.contains("beyond")));
    }

    #[test]
    fn units_scale_to_metres() {
        let s = parse_segments(
            &Document::from_text("w.csv", "0,0,100,0\n"),
            SegmentFormat::Csv,
            Units::Inch,
        )
        .unwrap();
        assert!((s[0].b[0] - 2.54).abs() < 1e-12);
    }

    #[test]
    fn ron_and_json_give_line_ids() {
        let ron = "// map\nSegments(segments: [\n    (0.0, 0.0, 1.0, 0.0),\n    (1.0, 0.0, 1.0, 2.0, 0.5),\n])\n";
        let s = parse_segments(
            &Document::from_text("w.ron", ron),
            SegmentFormat::Ron,
            Units::M,
        )
        .unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].id.line, s[1].id.line), (3, 4));
        let bare = "[(0.0, 0.0, 1.0, 0.0), (x1: 1.0, y1: 0.0, x2: 1.0, y2: 2.0)]";
        let s = parse_segments(
            &Document::from_text("w.ron", bare),
            SegmentFormat::Ron,
            Units::M,
        )
        .unwrap();
        assert_eq!(s[1].id.column, 24);
        let json = "{\"segments\": [\n [0, 0, 1, 0],\n {\"x1\": 1, \"y1\": 0, \"x2\": 1, \"y2\": 2, \"weight\": 2}\n]}";
        let s = parse_segments(
            &Document::from_text("w.json", json),
            SegmentFormat::Json,
            Units::M,
        )
        .unwrap();
        assert_eq!((s[0].id.line, s[1].id.line), (2, 3));
        assert_eq!(s[1].weight, 2.0);
    }

    #[test]
    fn ron_nan_and_json_syntax_are_located() {
        let ron = "Segments(segments: [\n    (0.0, 0.0, 1.0, 0.0),\n    (NaN, 0.0, 1.0, 2.0),\n])";
        let e = messages(
            parse_segments(
                &Document::from_text("w.ron", ron),
                SegmentFormat::Ron,
                Units::M,
            )
            .unwrap_err(),
        );
        assert_eq!((e[0].0, e[0].1), (3, 5), "{e:?}");
        let e = messages(
            parse_segments(
                &Document::from_text("w.json", "[[0, 0, 1, 0],\n [0, 0, 1"),
                SegmentFormat::Json,
                Units::M,
            )
            .unwrap_err(),
        );
        assert_eq!(e[0].0, 2, "{e:?}");
        let e = messages(
            parse_segments(
                &Document::from_text("w.csv", "# nothing\n"),
                SegmentFormat::Csv,
                Units::M,
            )
            .unwrap_err(),
        );
        assert!(e[0].2.contains("no segments"));
    }
}
