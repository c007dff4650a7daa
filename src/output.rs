//! Writing output files whole or not at all, and rendering diagnostics.
//!
//! Every temporary file or folder a command makes beside its outputs is
//! held in one list (`hold_temporary`) from before it is made until it is
//! renamed into place or removed, so that a command stopped by a signal
//! removes them all ([`remove_temporaries`]) even when it quits at once.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temporary files and folders that exist (or are about to).
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn temporaries() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic elsewhere while holding the list leaves it as it was: usable.
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner())
}

/// Note `path` as a temporary file or folder, before it is made.
pub(crate) fn hold_temporary(path: &Path) {
    temporaries().push(path.to_path_buf());
}

/// `path` is renamed into place or removed: no longer temporary.
pub(crate) fn release_temporary(path: &Path) {
    let mut t = temporaries();
    if let Some(k) = t.iter().rposition(|p| p == path) {
        t.swap_remove(k);
    }
}

/// Remove every temporary file and folder still held (a command stopped by
/// a signal, quitting at once). Safe to call from any thread.
pub fn remove_temporaries() {
    for p in temporaries().drain(..) {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.is_dir() => {
                let _ = std::fs::remove_dir_all(&p);
            }
            Ok(_) => {
                let _ = std::fs::remove_file(&p);
            }
            Err(_) => {}
        }
    }
}

/// An output path that would destroy something: an input of the same
/// command, or another of its outputs.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum OutputClash {
    /// The output path is an input of the same command.
    #[error("{output} is also an input of this command: writing it would destroy the input")]
    #[diagnostic(code(usage::output_is_input), help("write the output to another path"))]
    IsInput {
        /// The path, as given.
        output: String,
    },
    /// Two outputs of the command are given the same path.
    #[error("{output} is given for two outputs of this command: one would overwrite the other")]
    #[diagnostic(code(usage::output_twice), help("give each output its own path"))]
    Twice {
        /// The path, as given.
        output: String,
    },
}

/// Refuse outputs that are inputs, or that name one file twice. Paths are
/// compared as files (the same inode through another name, a link or a
/// relative path is the same file), or, for outputs that do not exist
/// yet, by their absolute location.
pub fn check_outputs(inputs: &[&Path], outputs: &[&Path]) -> Result<(), OutputClash> {
    let shown = |p: &Path| p.display().to_string();
    for (k, o) in outputs.iter().enumerate() {
        if inputs.iter().any(|i| same_file(i, o)) {
            return Err(OutputClash::IsInput { output: shown(o) });
        }
        if outputs[..k].iter().any(|p| same_file(p, o)) {
            return Err(OutputClash::Twice { output: shown(o) });
        }
    }
    Ok(())
}

/// Do `a` and `b` name the same file?
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return (x.dev(), x.ino()) == (y.dev(), y.ino());
        }
    }
    match (absolute(a), absolute(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// The absolute location of `p`, whose file may not exist yet: its
/// directory resolved (links and `..`), then its name.
fn absolute(p: &Path) -> Option<std::path::PathBuf> {
    if let Ok(c) = std::fs::canonicalize(p) {
        return Some(c);
    }
    let name = p.file_name()?;
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(dir).ok()?.join(name))
}

/// Write `bytes` to `path` atomically: into a temporary file beside it, then
/// renamed over it, so a reader never sees half a file and a failure leaves
/// any old file untouched.
///
/// Refused: a path that is a device, FIFO, socket or directory (renaming
/// over `/dev/null` as root would replace the device node with a file), and
/// a read-only file (a rename would replace it even so, where the directory
/// is writable: the file's mode says it is not to be changed).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}

/// A file written piece by piece that appears whole or not at all: the
/// bytes go to a temporary file beside `path`, which [`AtomicFile::commit`]
/// renames over it. Dropped without a commit (an error, a panic, an early
/// return), the temporary file is removed and any old file stays as it was.
/// The same refusals as [`write_atomic`] apply.
pub(crate) struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    pub(crate) fn create(path: &Path) -> std::io::Result<AtomicFile> {
        refuse_special(path)?;
        let tmp = temporary_beside(path);
        hold_temporary(&tmp);
        let file = std::fs::File::create(&tmp).inspect_err(|_| release_temporary(&tmp))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp,
            file: Some(std::io::BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The file being written (an error once committed: the type allows no
    /// write after `commit`, which takes it, so this is never reached).
    fn open(&mut self) -> std::io::Result<&mut std::io::BufWriter<std::fs::File>> {
        self.file
            .as_mut()
            .ok_or_else(|| std::io::Error::other("the file is already committed"))
    }

    /// Flush, sync and rename the file into place.
    pub(crate) fn commit(mut self) -> std::io::Result<()> {
        let Some(file) = self.file.take() else {
            return Err(std::io::Error::other("the file is already committed"));
        };
        let result = (|| {
            let f = file.into_inner().map_err(|e| e.into_error())?;
            f.sync_all()?;
            std::fs::rename(&self.tmp, &self.path)
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        release_temporary(&self.tmp);
        result
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.open()?.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.open()?.flush()
    }
}

/// Seeking flushes the buffer first (as `BufWriter` does), so a writer that
/// goes back to patch what it wrote (an MCAP writer's summary offsets) can
/// write through an `AtomicFile` too.
impl std::io::Seek for AtomicFile {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.open()?.seek(pos)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
            release_temporary(&self.tmp);
        }
    }
}

/// Refuse to replace what is not a regular, writable file.
fn refuse_special(path: &Path) -> std::io::Result<()> {
    if let Ok(meta) = std::fs::metadata(path) {
        if !meta.is_file() {
            return Err(std::io::Error::other(format!(
                "{} exists and is not a regular file (a device, FIFO, socket or directory): refusing to replace it",
                path.display()
            )));
        }
        if meta.permissions().readonly() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::PermissionDenied,
                format!("{} is read-only: refusing to replace it", path.display()),
            ));
        }
    }
    Ok(())
}

/// A temporary name beside `path` (same directory, so a rename is atomic).
fn temporary_beside(path: &Path) -> std::path::PathBuf {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dir.join(format!(".{name}.tmp{}", std::process::id()))
}

/// [`write_atomic`] for output a writer makes that must seek (an MCAP
/// writer goes back to fix its summary offsets): `write` fills a buffered
/// temporary file, and only when it succeeds is the file synced and renamed
/// over `path`. On any error the temporary file is removed and `path` is
/// untouched. Errors of `write` come back as they are.
pub fn write_atomic_with<T, E: From<std::io::Error>>(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> Result<T, E>,
) -> Result<T, E> {
    refuse_special(path)?;
    let tmp = temporary_beside(path);
    hold_temporary(&tmp);
    let result: Result<T, E> = (|| {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        let value = write(&mut f)?;
        let f = f.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        Ok(value)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    release_temporary(&tmp);
    result
}

/// Render a diagnostic the way miette shows it: source line, underline, help.
/// Colour only on a terminal (and never with `NO_COLOR`).
pub fn render(d: &dyn miette::Diagnostic) -> String {
    let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let theme = if color {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    };
    let mut s = String::new();
    let _ = miette::GraphicalReportHandler::new_themed(theme)
        .with_width(100)
        .render_report(&mut s, d);
    s
}
