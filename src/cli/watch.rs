//! `--watch`: run a command again on every save of a file it read, through
//! the operating system's file events (notify), debounced.
//!
//! The directories of the files read are watched, not the files: editors
//! save by writing a new file and renaming it over the old one, which ends
//! a watch on the file itself. Each run reads the files afresh, so a file
//! caught half written or invalid is reported like any other error, and the
//! next save runs again. Runs until interrupted.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::mpsc;
use std::time::Duration;

use notify_debouncer_mini::notify::{self, RecursiveMode};
use notify_debouncer_mini::{Config, DebounceEventResult, DebouncedEventBatch, new_debouncer_opt};

/// Events closer together than this are one save (an editor's write,
/// truncate and rename, or a write in pieces); well under the 200 ms a
/// re-run may take after a save.
const QUIET: Duration = Duration::from_millis(40);

/// Where a path is, for comparing it with event paths (absolute, links in
/// its directory resolved; the file itself may be missing mid-save).
fn key(p: &Path) -> PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    match (abs.parent(), abs.file_name()) {
        (Some(d), Some(n)) => std::fs::canonicalize(d)
            .unwrap_or_else(|_| d.to_path_buf())
            .join(n),
        _ => abs,
    }
}

/// Run `once`, then again after every save of any of the files `inputs`
/// names (asked again after each run: a camera may name another URDF).
/// A run's error is shown and the watch goes on.
pub fn watch(
    inputs: impl Fn() -> Vec<PathBuf>,
    once: impl Fn() -> miette::Result<ExitCode>,
) -> miette::Result<ExitCode> {
    let (tx, rx) = mpsc::channel::<DebounceEventResult>();
    let config = Config::default()
        .with_timeout(QUIET)
        .with_batch_mode(false)
        // Only changes: the runs' own reads must not wake the watch.
        .with_notify_config(
            notify::Config::default().with_event_kinds(notify::EventKindMask::CORE),
        );
    let mut debouncer = new_debouncer_opt::<_, notify::RecommendedWatcher>(config, tx)
        .map_err(|e| miette::miette!(code = "watch::start", "cannot watch files: {e}"))?;
    let mut watched: BTreeSet<PathBuf> = BTreeSet::new();
    // Watch before each run: a save during the run is then queued, not lost.
    let mut watch_dirs = |files: &BTreeSet<PathBuf>| {
        for f in files {
            let dir = f
                .parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
            if watched.insert(dir.clone())
                && let Err(e) = debouncer.watcher().watch(&dir, RecursiveMode::NonRecursive)
            {
                errln!("[watch] cannot watch {}: {e}", dir.display());
            }
        }
    };
    let mut files: BTreeSet<PathBuf> = inputs().iter().map(|p| key(p)).collect();
    let mut run = 0usize;
    let mut changed: Vec<PathBuf> = Vec::new();
    loop {
        watch_dirs(&files);
        run += 1;
        let why = if changed.is_empty() {
            String::new()
        } else {
            format!(
                " after a save of {}",
                changed
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        errln!("[watch] run {run}{why}");
        match once() {
            Ok(code) if code == ExitCode::SUCCESS => errln!("[watch] run {run} done; watching"),
            Ok(_) => errln!("[watch] run {run} found problems; watching"),
            Err(report) => {
                errout!("{}", modelsight::output::render(report.as_ref()));
                errln!("[watch] run {run} failed; watching");
            }
        }
        // The files read may have changed (a camera naming another URDF).
        files = inputs().iter().map(|p| key(p)).collect();
        watch_dirs(&files);
        changed = wait(&rx, &files)?;
    }
}

/// Block until an event names one of `files`; the files it names.
fn wait(
    rx: &mpsc::Receiver<DebounceEventResult>,
    files: &BTreeSet<PathBuf>,
) -> miette::Result<Vec<PathBuf>> {
    loop {
        let batch = rx
            .recv()
            .map_err(|_| miette::miette!(code = "watch::stopped", "the file watcher stopped"))?;
        match batch {
            Ok(DebouncedEventBatch::Events(events)) => {
                let mut hit: Vec<PathBuf> = events
                    .iter()
                    .map(|e| key(&e.path))
                    .filter(|p| files.contains(p))
                    .collect();
                hit.sort();
                hit.dedup();
                if !hit.is_empty() {
                    return Ok(hit);
                }
            }
            // The system dropped events: anything may have changed.
            Ok(_) => return Ok(files.iter().cloned().collect()),
            Err(e) => errln!("[watch] {e}"),
        }
    }
}
