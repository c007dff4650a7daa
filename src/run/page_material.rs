//! What a shard's page is made of besides its report, left beside its
//! `index.html` for `report merge` ([`super::merge_page`]): written by the
//! page ([`super::html`]), read by the merge.

use std::path::Path;

use serde::{Deserialize, Serialize};

/// The file a shard's page leaves for `report merge`, beside `index.html`.
pub(crate) const MATERIAL: &str = "page-material.json";

/// Page material is a few numbers per frame shown: anything much larger
/// is not page material.
pub(super) const MATERIAL_MAX_BYTES: u64 = 16 << 20;

/// What a shard's page is made of, besides its report.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct Material {
    /// The sha256 of the `report.json` the page was made with.
    pub(super) report_sha256: String,
    pub(super) problem_frames: usize,
    pub(super) obstacle_frames: usize,
    pub(super) other_frames: usize,
    pub(super) all_overlays: bool,
    /// The frames the shard's sample kept, ascending.
    pub(super) kept: Vec<u64>,
    /// Those with a thumbnail (`thumbs/`) and a full-size overlay
    /// (`frames/`): a frame whose image cannot be decoded has neither.
    pub(super) thumbs: Vec<u64>,
    pub(super) overlays: Vec<u64>,
}

/// Write `dir/`[`MATERIAL`]: what the shard page just written there is made of.
pub(super) fn write(dir: &Path, material: &Material) -> std::io::Result<()> {
    let text = serde_json::to_string(material).map_err(std::io::Error::other)?;
    crate::output::write_atomic(&dir.join(MATERIAL), format!("{text}\n").as_bytes())
}
