//! Why partial reports cannot be merged: the error of `report merge`
//! ([`super::merge`]) and of the merges of its page and annotated log
//! ([`super::merge_page`], `merge_annotated`), in a file of its own so that
//! those use it without using the merge.

/// Why partial reports cannot be merged.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum MergeError {
    #[error("cannot read {file}: {reason}")]
    #[diagnostic(code(merge::read))]
    Read { file: String, reason: String },
    #[error("{file} is not a partial report: {reason}")]
    #[diagnostic(
        code(merge::not_partial),
        help("merge the report.json files that `modelsight run --shard I/N` wrote")
    )]
    NotPartial { file: String, reason: String },
    #[error("{file} is a partial report of other inputs or settings than {first}: {what}")]
    #[diagnostic(
        code(merge::different_run),
        help(
            "every shard must run the same tool version on the same files with the same settings"
        )
    )]
    DifferentRun {
        file: String,
        first: String,
        what: String,
    },
    #[error("{message}")]
    #[diagnostic(
        code(merge::shards),
        help("give each shard 0..N-1 of one run exactly once")
    )]
    Shards { message: String },
    #[error("{file}: {reason}")]
    #[diagnostic(
        code(merge::incomplete),
        help(
            "run that shard again (its outputs are in place once it finishes), or merge without that output (--no-html, --no-annotated)"
        )
    )]
    Incomplete { file: String, reason: String },
    #[error("cannot write {file}: {source}")]
    #[diagnostic(code(merge::write))]
    Write {
        file: String,
        source: std::io::Error,
    },
}
