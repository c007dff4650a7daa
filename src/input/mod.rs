//! Reading input files within bounds: every read of a user-named file goes
//! through [`read_limited`], so no input hangs the tool or makes it allocate
//! without limit, whatever the path names.
//!
//! - A regular file larger than the limit is refused before it is read.
//! - A FIFO is opened without blocking, so one that no program writes to
//!   reads as empty instead of hanging the tool; one that is being written
//!   is read like a stream.
//! - Streams (FIFOs, character devices such as `/dev/zero`, standard input)
//!   are read up to the limit and refused past it.
//! - Directories are refused with their own message.
//!
//! [`jpeg`] tells a whole JPEG from one cut short or damaged; `rgb`
//! decodes a frame and checks it is whole 8-bit RGB.

pub mod jpeg;
pub(crate) mod rgb;

pub use rgb::{InputError, check_rgb, decode_rgb, load_rgb};

use std::io::Read;
use std::path::Path;

/// Read all of `path`, at most `limit` bytes. The error says what was wrong
/// in words a user can act on (too large, a directory, cannot open).
pub fn read_limited(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    if meta.is_dir() {
        return Err(std::io::Error::other("it is a directory, not a file"));
    }
    if meta.is_file() && meta.len() > limit {
        return Err(too_large(format!("file is {} bytes", meta.len()), limit));
    }
    let mut file = open_nonblocking(path)?;
    let mut bytes = Vec::new();
    (&mut file).take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(
            "it goes on past that (a device or a stream?)".into(),
            limit,
        ));
    }
    Ok(bytes)
}

/// Open `path` for reading as a regular file: a directory, FIFO, socket
/// or device is refused with its own words (a reader that needs a file's
/// length or reads it twice would otherwise wait on a FIFO forever, or read
/// `/dev/zero` without end).
pub(crate) fn open_regular(path: &Path) -> std::io::Result<std::fs::File> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::other(format!(
            "it is {}, not a regular file",
            kind_of(&meta)
        )));
    }
    std::fs::File::open(path)
}

/// What a path that is not a regular file is, in words.
pub fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
    }
    if t.is_file() { "a file" } else { "not a file" }
}

fn too_large(what: String, limit: u64) -> std::io::Error {
    std::io::Error::other(format!(
        "{what}, more than the {limit} byte limit for this kind of input"
    ))
}

/// Open for reading. On Unix the open does not wait for a FIFO's writer
/// (`O_NONBLOCK`), and reads then block as usual (the flag is cleared), so a
/// FIFO with no writer reads as end of file at once.
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        use std::os::unix::io::AsRawFd;
        let file = std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NONBLOCK)
            .open(path)?;
        let fd = file.as_raw_fd();
        // SAFETY: fcntl on a descriptor this function owns, with the
        // documented F_GETFL/F_SETFL arguments.
        unsafe {
            let flags = libc::fcntl(fd, libc::F_GETFL);
            if flags >= 0 {
                libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK);
            }
        }
        Ok(file)
    }
    #[cfg(not(unix))]
    {
        std::fs::File::open(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_files_within_the_limit_are_read_whole() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        std::fs::write(&p, b"hello").unwrap();
        assert_eq!(read_limited(&p, 5).unwrap(), b"hello");
        let e = read_limited(&p, 4).unwrap_err().to_string();
        assert!(
            e.contains("file is 5 bytes") && e.contains("4 byte limit"),
            "{e}"
        );
    }

    #[test]
    fn directories_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_limited(dir.path(), 100).unwrap_err().to_string();
        assert!(e.contains("directory"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn endless_devices_stop_at_the_limit() {
        let e = read_limited(Path::new("/dev/zero"), 1 << 16)
            .unwrap_err()
            .to_string();
        assert!(e.contains("goes on past"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_with_no_writer_reads_as_empty_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("fifo");
        let c = std::ffi::CString::new(p.to_str().unwrap()).unwrap();
        // SAFETY: mkfifo with a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        assert_eq!(read_limited(&p, 100).unwrap(), b"");
    }
}
