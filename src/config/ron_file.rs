//! The one loading path shared by every kind of data file: read the text,
//! deserialize it, check it, locate the findings, and hand back the value
//! with its warnings or every finding as a [`LoadError`].

use std::path::Path;

use serde::de::DeserializeOwned;

use super::{Diagnostic, Document, FileKind, Issue, LoadError, Severity};

/// A kind of data file: what its text deserializes to, and how that is
/// checked and turned into the value the rest of modelsight uses.
pub trait RonFile: Sized {
    /// The kind, as the file's top-level struct name tells it.
    const KIND: FileKind;
    /// The file as written.
    type Raw: DeserializeOwned;

    /// Every finding in `raw`, in the order found, and the value when it can
    /// be built. `base` is the file's directory (relative paths inside the
    /// file are resolved from it). A value returned alongside an error is
    /// discarded: a file with an error does not load.
    fn check(raw: Self::Raw, base: &Path) -> (Option<Self>, Vec<Issue>);
}

/// Read `path` and load it as a `K` (see [`load_document`]); relative paths
/// inside the file are resolved from its directory.
pub fn load<K: RonFile>(path: &Path) -> Result<(K, Vec<Diagnostic>), LoadError> {
    let doc = Document::read(path)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_document(&doc, &base)
}

/// Parse, check and build a document already read. A file without errors
/// gives its value and its warnings; otherwise every finding, located and
/// ordered errors first, comes back in [`LoadError::Invalid`]. A syntax or
/// type error stops at parsing and is the only finding.
pub fn load_document<K: RonFile>(
    doc: &Document,
    base: &Path,
) -> Result<(K, Vec<Diagnostic>), LoadError> {
    let raw: K::Raw = doc.parse().map_err(|issue| LoadError::Invalid {
        file: doc.file.clone(),
        diagnostics: doc.locate(vec![issue]),
    })?;
    let (value, issues) = K::check(raw, base);
    let mut diagnostics = doc.locate(issues);
    diagnostics.sort_by_key(|d| d.severity);
    match value {
        Some(v) if !diagnostics.iter().any(|d| d.severity == Severity::Error) => {
            Ok((v, diagnostics))
        }
        _ => Err(LoadError::Invalid {
            file: doc.file.clone(),
            diagnostics,
        }),
    }
}
