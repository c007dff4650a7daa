//! Poses as CSV text (`x,y,theta_deg` a line; `compose` takes six numbers),
//! read from any stream in bounded lines: what `modelsight frames` reads on
//! standard input, as a library reader.
//!
//! Blank lines and `#` comments are skipped; so is a UTF-8 byte-order mark
//! before the first line, and a first line of column names (a header such
//! as `x,y,theta_deg`). A line of numbers with a typo (`49,1000,1O`) is an
//! error, never taken for a header.

use std::io::BufRead;

/// Longest line read, bytes: a stream with no newline (`< /dev/zero`) is
/// an error, not an unbounded allocation.
pub(crate) const MAX_LINE_BYTES: usize = 64 * 1024;

/// A line that gave no pose.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvError {
    /// 1-based line number.
    pub line: usize,
    /// What is wrong with the line.
    pub message: String,
    /// Nothing after this can be read (an overlong line, a read error).
    pub(crate) fatal: bool,
}

/// Parse `a,b,c` into exactly `n` finite numbers; `what` names them in the error.
pub fn parse_numbers(s: &str, n: usize, what: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != n {
        return Err(format!(
            "expected {what} as {n} comma-separated numbers, got `{s}`"
        ));
    }
    parts
        .iter()
        .map(|p| match p.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("`{p}` in `{s}` is not a finite number")),
        })
        .collect()
}

/// A CSV header: exactly `n` column names (identifiers such as `x` or
/// `theta_deg`).
pub(crate) fn is_header(line: &str, n: usize) -> bool {
    let names: Vec<&str> = line.split(',').map(str::trim).collect();
    names.len() == n
        && names.iter().all(|f| {
            f.chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && f.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
}

/// Poses of `n` numbers a line from `reader`: each item is a pose with its
/// line number, or the error of a bad line (reading goes on past it, unless
/// it is `fatal`).
pub struct PoseCsv<R> {
    reader: R,
    n: usize,
    line: usize,
    /// No pose or header line seen yet.
    first: bool,
    done: bool,
    buf: Vec<u8>,
}

impl<R: BufRead> PoseCsv<R> {
    /// Read poses of `n` numbers a line from `reader`.
    pub fn new(reader: R, n: usize) -> PoseCsv<R> {
        PoseCsv {
            reader,
            n,
            line: 0,
            first: true,
            done: false,
            buf: Vec::new(),
        }
    }
}

impl<R: BufRead> Iterator for PoseCsv<R> {
    type Item = Result<(usize, Vec<f64>), CsvError>;

    fn next(&mut self) -> Option<Self::Item> {
        while !self.done {
            self.line += 1;
            let line = self.line;
            let fatal = |message: String| CsvError {
                line,
                message,
                fatal: true,
            };
            self.buf.clear();
            let read = match std::io::Read::take(&mut self.reader, MAX_LINE_BYTES as u64 + 1)
                .read_until(b'\n', &mut self.buf)
            {
                Ok(n) => n,
                Err(e) => {
                    self.done = true;
                    return Some(Err(fatal(format!("cannot read: {e}"))));
                }
            };
            if read == 0 {
                self.done = true;
                break;
            }
            if self.buf.len() > MAX_LINE_BYTES && self.buf.last() != Some(&b'\n') {
                self.done = true;
                return Some(Err(fatal(format!(
                    "longer than {MAX_LINE_BYTES} bytes; stopped reading"
                ))));
            }
            let Ok(text) = std::str::from_utf8(&self.buf) else {
                return Some(Err(CsvError {
                    line,
                    message: "not UTF-8 text".into(),
                    fatal: false,
                }));
            };
            let text = if line == 1 {
                text.strip_prefix('\u{feff}').unwrap_or(text)
            } else {
                text
            };
            let t = text.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            if std::mem::take(&mut self.first) && is_header(t, self.n) {
                continue;
            }
            return Some(
                parse_numbers(t, self.n, "a pose")
                    .map(|v| (line, v))
                    .map_err(|message| CsvError {
                        line,
                        message,
                        fatal: false,
                    }),
            );
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &[u8], n: usize) -> Vec<Result<(usize, Vec<f64>), CsvError>> {
        PoseCsv::new(text, n).collect()
    }

    #[test]
    fn headers_comments_and_a_bom_are_skipped() {
        let r = read(
            "\u{feff}x,y,theta_deg\n# a comment\n\n1,2,3\n 4 , 5 , 6 \n".as_bytes(),
            3,
        );
        assert_eq!(
            r,
            vec![Ok((4, vec![1.0, 2.0, 3.0])), Ok((5, vec![4.0, 5.0, 6.0]))]
        );
    }

    #[test]
    fn a_typo_on_the_first_line_is_an_error_not_a_header() {
        let r = read(b"49,1000,1O\n1,2,3\n", 3);
        assert!(matches!(&r[0], Err(e) if e.line == 1 && e.message.contains("`1O`") && !e.fatal));
        assert_eq!(r[1], Ok((2, vec![1.0, 2.0, 3.0])));
        // Only the first line can be a header.
        let r = read(b"1,2,3\nx,y,theta\n", 3);
        assert!(r[1].is_err());
    }

    #[test]
    fn an_endless_line_stops_the_reader() {
        let zeros = std::io::BufReader::new(std::io::repeat(0));
        let r: Vec<_> = PoseCsv::new(zeros, 3).collect();
        assert_eq!(r.len(), 1);
        assert!(matches!(&r[0], Err(e) if e.fatal && e.message.contains("longer than")));
    }

    #[test]
    fn bad_bytes_and_counts_are_errors_and_reading_goes_on() {
        let r = read(b"\xff\xfe\n1,2\n1,2,nan\n7,8,9", 3);
        assert_eq!(r.len(), 4);
        assert!(r[..3].iter().all(|x| matches!(x, Err(e) if !e.fatal)));
        assert_eq!(r[3], Ok((4, vec![7.0, 8.0, 9.0])));
    }
}
