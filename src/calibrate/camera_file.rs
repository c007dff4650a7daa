//! Writing a calibration into the user's camera file: the same text, with
//! only the estimated fields of `mounting` changed (a field the file left
//! out, such as `roll_deg`, is added after the last one), and comment lines
//! saying where the values came from above `mounting`. Everything else (the
//! other fields, their order, the layout, every comment) is kept byte for
//! byte, so the file stays the user's.

use std::sync::Arc;

use crate::camera::{Camera, CameraFile};
use crate::config::{Document, SpanIndex};

use super::{Calibration, MountParam};

/// The first words of the comment a calibration writes: a later calibration
/// replaces the comment lines that start so, rather than stacking them.
pub const COMMENT_MARK: &str = "Mounting calibrated";

/// Why the calibrated file could not be written.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum EditError {
    /// The mounting comes from a URDF, which calibration does not edit.
    #[error("{file}: the mounting comes from a URDF, which calibration does not edit")]
    #[diagnostic(
        code(calibrate::urdf_mounting),
        help(
            "set the estimates printed above in the URDF's camera joint by hand, or give the camera file a `mounting: (..)`"
        )
    )]
    Urdf {
        /// The camera file, as given.
        file: String,
    },
    /// The camera file has no `mounting` to edit.
    #[error("{file} has no `mounting` to edit")]
    #[diagnostic(code(calibrate::no_mounting))]
    NoMounting {
        /// The camera file, as given.
        file: String,
    },
    /// The edited text would not load (a bug).
    #[error("{file}: the edited camera file would not load: {reason}")]
    #[diagnostic(
        code(calibrate::edit),
        help("this is a bug in modelsight: please report it with the camera file")
    )]
    Broken {
        /// The camera file, as given.
        file: String,
        /// Why it would not load.
        reason: String,
    },
}

/// One replacement of the text: bytes `start..end` become `with`.
struct Edit {
    start: usize,
    end: usize,
    with: String,
}

/// The value written for `p`, in the file's unit for the height.
fn written(p: MountParam, camera: &Camera, file: &CameraFile) -> String {
    let si = p.of(camera);
    if p.is_angle() {
        // A thousandth of a degree: well under any estimate's error.
        format!("{:.3}", si.to_degrees())
    } else {
        // A hundredth of a millimetre in metres, a thousandth of a cm or inch.
        let v = si / file.units.metres();
        match file.units {
            crate::units::Units::M => format!("{v:.5}"),
            _ => format!("{v:.3}"),
        }
    }
}

/// The camera file `doc` with the constrained estimates of `cal` written
/// into its `mounting`, and `comment` (lines without `//`) above it.
pub fn calibrated_text(
    doc: &Document,
    cal: &Calibration,
    comment: &[String],
) -> Result<String, EditError> {
    let file: CameraFile = doc.parse().map_err(|i| EditError::Broken {
        file: doc.file.clone(),
        reason: i.message,
    })?;
    if file.mounting.is_none() {
        return Err(if file.urdf.is_some() {
            EditError::Urdf {
                file: doc.file.clone(),
            }
        } else {
            EditError::NoMounting {
                file: doc.file.clone(),
            }
        });
    }
    let text = doc.text.as_str();
    let index = SpanIndex::build(Arc::new(text.to_string()));
    let Some(mounting_key) = index
        .key("mounting")
        .filter(|&(a, b)| &text[a..b] == "mounting")
    else {
        return Err(EditError::NoMounting {
            file: doc.file.clone(),
        });
    };
    let mut edits = Vec::new();
    let mut added = Vec::new();
    for e in cal.parameters.iter().filter(|e| e.constrained) {
        let p = e.parameter;
        let value = written(p, &cal.camera, &file);
        let path = format!("mounting.{}", p.field());
        match index.key(&path) {
            Some((a, b)) if &text[a..b] == p.field() => {
                let Some((vs, ve)) = index.lookup(&path) else {
                    continue;
                };
                edits.push(Edit {
                    start: vs,
                    end: ve,
                    with: value,
                });
            }
            _ => added.push(format!("{}: {value}", p.field())),
        }
    }
    if !added.is_empty() {
        edits.push(
            insertion(text, &index, &added).ok_or_else(|| EditError::NoMounting {
                file: doc.file.clone(),
            })?,
        );
    }
    edits.push(comment_edit(text, mounting_key.0, comment));
    edits.sort_by_key(|e| std::cmp::Reverse(e.start));
    let mut out = text.to_string();
    for e in edits {
        out.replace_range(e.start..e.end, &e.with);
    }
    // The result must be the same camera but for the mounting's estimates.
    let check = Document::from_text(doc.file.clone(), out.clone());
    let edited: CameraFile = check.parse().map_err(|i| EditError::Broken {
        file: doc.file.clone(),
        reason: i.message,
    })?;
    let same_elsewhere = CameraFile {
        mounting: file.mounting,
        ..edited.clone()
    } == file;
    if !same_elsewhere {
        return Err(EditError::Broken {
            file: doc.file.clone(),
            reason: "a field other than the mounting's changed".into(),
        });
    }
    Ok(out)
}

/// Where and how to add fields the mounting does not spell out: after its
/// last field, on a line of their own if the mounting spans lines (with the
/// indentation of the line its last field is on), else inline.
fn insertion(text: &str, index: &SpanIndex, fields: &[String]) -> Option<Edit> {
    let (start, end) = index.lookup("mounting")?;
    let value = &text[start..end];
    // `Some((..))` or `(..)`: the closing parenthesis of the struct itself.
    let close = if value.starts_with("Some") {
        start + value[..value.len() - 1].rfind(')')?
    } else {
        end - 1
    };
    if text.as_bytes().get(close) != Some(&b')') {
        return None;
    }
    let inner = &text[..close];
    let last = inner.trim_end();
    let multiline = text[start..close].contains('\n');
    if multiline {
        // The line of the last field: its indentation is the fields'.
        let last_line_start = last.rfind('\n').map_or(0, |i| i + 1);
        let indent: String = text[last_line_start..]
            .chars()
            .take_while(|c| *c == ' ' || *c == '\t')
            .collect();
        let comma = if last.ends_with(',') || last.ends_with('(') {
            ""
        } else {
            ","
        };
        let at = last.len();
        let lines: String = fields.iter().map(|f| format!("\n{indent}{f},")).collect();
        Some(Edit {
            start: at,
            end: at,
            with: format!("{comma}{lines}"),
        })
    } else {
        let at = last.len();
        let with = if last.ends_with(',') {
            format!(" {},", fields.join(", "))
        } else if last.ends_with('(') {
            fields.join(", ")
        } else {
            format!(", {}", fields.join(", "))
        };
        Some(Edit {
            start: at,
            end: at,
            with,
        })
    }
}

/// The comment lines above the line where `mounting` starts (at `key`),
/// replacing an earlier calibration's comment there.
fn comment_edit(text: &str, key: usize, comment: &[String]) -> Edit {
    let line_start = text[..key].rfind('\n').map_or(0, |i| i + 1);
    let indent: String = text[line_start..key]
        .chars()
        .take_while(|c| *c == ' ' || *c == '\t')
        .collect();
    let inline = text[line_start..key].trim().is_empty();
    let lines: String = comment
        .iter()
        .map(|c| format!("{indent}// {c}\n"))
        .collect();
    if !inline {
        // `mounting` shares its line with something before it: the comment
        // goes before that line, which the text does not tell apart.
        return Edit {
            start: line_start,
            end: line_start,
            with: lines,
        };
    }
    // An earlier calibration's comment: the run of `//` lines right above,
    // from the one that starts with the mark.
    let mut from = line_start;
    let mut scan = line_start;
    while scan > 0 {
        let prev_start = text[..scan - 1].rfind('\n').map_or(0, |i| i + 1);
        let prev = text[prev_start..scan - 1].trim();
        if !prev.starts_with("//") {
            break;
        }
        if prev
            .trim_start_matches('/')
            .trim_start()
            .starts_with(COMMENT_MARK)
        {
            from = prev_start;
            break;
        }
        scan = prev_start;
    }
    if from != line_start {
        return Edit {
            start: from,
            end: line_start,
            with: lines,
        };
    }
    Edit {
        start: line_start,
        end: line_start,
        with: lines,
    }
}
