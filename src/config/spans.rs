//! Where each value of a RON document sits in its text.
//!
//! serde and ron tell us *that* a world is wrong ("polygon 3 of polyhedron 7 has
//! two vertices"), but ron keeps no positions once a value is deserialized. To
//! point a diagnostic at the right line and column, we tokenize the same text
//! once more and resolve a path such as `polyhedra[3].polygons[1].vertices[2]`
//! to the byte span of that value, walking only the containers on the path
//! (each bracket knows its partner, so siblings are skipped in one step).
//!
//! The walk is forgiving: it never fails, and when a path cannot be followed
//! all the way (malformed input, or a value the file left to its default) it
//! answers with the closest ancestor that exists.

use std::sync::Arc;

/// Byte range `[start, end)` in the source text.
pub(crate) type ByteSpan = (usize, usize);

/// A tokenized RON document that resolves paths to spans.
#[derive(Debug, Clone)]
pub struct SpanIndex {
    text: Arc<String>,
    tokens: Vec<Token>,
    /// For each opening bracket token, the index of its closing partner
    /// (`tokens.len()` when unclosed); unused for other tokens.
    partner: Vec<usize>,
}

/// One step of a path.
#[derive(Debug, Clone, PartialEq)]
enum Seg<'a> {
    Field(&'a str),
    Index(usize),
}

fn parse_path(path: &str) -> Vec<Seg<'_>> {
    let mut segs = Vec::new();
    let mut rest = path;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix('.') {
            rest = r;
        } else if let Some(r) = rest.strip_prefix('[') {
            let end = r.find(']').unwrap_or(r.len());
            let inner = &r[..end];
            segs.push(match inner.parse::<usize>() {
                Ok(n) => Seg::Index(n),
                Err(_) => Seg::Field(inner.trim_matches('"')),
            });
            rest = r.get(end + 1..).unwrap_or("");
        } else {
            let end = rest.find(['.', '[']).unwrap_or(rest.len());
            segs.push(Seg::Field(&rest[..end]));
            rest = &rest[end..];
        }
    }
    segs
}

impl SpanIndex {
    /// Tokenize `text`. Never fails.
    pub(crate) fn build(text: Arc<String>) -> SpanIndex {
        let tokens = tokenize(&text);
        let mut partner = vec![0; tokens.len()];
        let mut stack: Vec<usize> = Vec::new();
        for (i, t) in tokens.iter().enumerate() {
            match t.kind {
                Tok::Open(_) => stack.push(i),
                Tok::Close(_) => {
                    if let Some(o) = stack.pop() {
                        partner[o] = i;
                    }
                }
                _ => {}
            }
        }
        for o in stack {
            partner[o] = tokens.len();
        }
        SpanIndex {
            text,
            tokens,
            partner,
        }
    }

    /// The span of the value at `path`, or of its closest ancestor found.
    pub fn lookup(&self, path: &str) -> Option<ByteSpan> {
        self.resolve(path).map(|(v, _)| v)
    }

    /// The span of a struct field's name (falls back to the value's span).
    pub(crate) fn key(&self, path: &str) -> Option<ByteSpan> {
        self.resolve(path).map(|(v, k)| k.unwrap_or(v))
    }

    /// (value span, key span if the last step was a struct field) along `path`.
    fn resolve(&self, path: &str) -> Option<(ByteSpan, Option<ByteSpan>)> {
        let mut at = self.first_value()?;
        let mut best = (self.value_span(at), None);
        for seg in parse_path(path) {
            let Some((child, key)) = self.container(at).and_then(|c| self.child(c, &seg)) else {
                return Some((best.0, None));
            };
            at = child;
            best = (self.value_span(at), key);
        }
        Some(best)
    }

    fn first_value(&self) -> Option<usize> {
        (!self.tokens.is_empty()).then_some(0)
    }

    fn tok(&self, i: usize) -> Option<Token> {
        self.tokens.get(i).copied()
    }

    fn text_of(&self, t: Token) -> &str {
        self.text.get(t.start..t.end).unwrap_or_default()
    }

    /// The opening bracket of the value at `i`, if it is a container
    /// (`(..)`, `[..]`, `{..}`, or `Name(..)`).
    fn container(&self, i: usize) -> Option<usize> {
        match self.tok(i)?.kind {
            Tok::Open(_) => Some(i),
            Tok::Ident if matches!(self.tok(i + 1)?.kind, Tok::Open('(')) => Some(i + 1),
            _ => None,
        }
    }

    /// Token index just past the value starting at `i`.
    fn skip_value(&self, i: usize) -> usize {
        match self.container(i) {
            Some(o) => self.partner[o] + 1,
            None => i + 1,
        }
    }

    fn value_span(&self, i: usize) -> ByteSpan {
        let Some(t) = self.tok(i) else {
            return (self.text.len(), self.text.len());
        };
        let end = match self.container(i) {
            Some(o) => self.tok(self.partner[o]).map_or(self.text.len(), |t| t.end),
            None => t.end,
        };
        (t.start, end)
    }

    /// The child `seg` of the container opened at token `open`.
    fn child(&self, open: usize, seg: &Seg<'_>) -> Option<(usize, Option<ByteSpan>)> {
        let close = self.partner[open];
        let is_map = matches!(self.tokens[open].kind, Tok::Open('{'));
        let mut j = open + 1;
        let mut n = 0usize;
        let mut first_element: Option<usize> = None;
        while j < close {
            let t = self.tok(j)?;
            if matches!(t.kind, Tok::Comma) {
                j += 1;
                continue;
            }
            let has_colon = matches!(self.tok(j + 1).map(|t| t.kind), Some(Tok::Colon));
            if has_colon && (t.kind == Tok::Ident || is_map) {
                // `name: value` (struct field) or `key: value` (map entry)
                let value = j + 2;
                if let Seg::Field(name) = seg
                    && self.text_of(t).trim_matches('"') == *name
                    && value < close
                {
                    return Some((value, Some((t.start, t.end))));
                }
                j = self.skip_value(value);
                continue;
            }
            first_element.get_or_insert(j);
            if *seg == Seg::Index(n) {
                return Some((j, None));
            }
            n += 1;
            j = self.skip_value(j);
        }
        // `Some(( .. ))` and newtype wrappers: look inside the single element.
        match (seg, first_element) {
            (Seg::Field(_), Some(e)) if n == 1 => {
                self.container(e).and_then(|c| self.child(c, seg))
            }
            _ => None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok {
    Open(char),
    Close(char),
    Comma,
    Colon,
    Ident,
    Scalar,
}

#[derive(Debug, Clone, Copy)]
struct Token {
    kind: Tok,
    start: usize,
    end: usize,
}

fn tokenize(text: &str) -> Vec<Token> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let start = i;
        match c {
            b' ' | b'\t' | b'\r' | b'\n' => i += 1,
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => i = skip_block_comment(b, i).0,
            b'(' | b'[' | b'{' => {
                out.push(Token {
                    kind: Tok::Open(c as char),
                    start,
                    end: i + 1,
                });
                i += 1;
            }
            b')' | b']' | b'}' => {
                out.push(Token {
                    kind: Tok::Close(c as char),
                    start,
                    end: i + 1,
                });
                i += 1;
            }
            b',' => {
                out.push(Token {
                    kind: Tok::Comma,
                    start,
                    end: i + 1,
                });
                i += 1;
            }
            b':' => {
                out.push(Token {
                    kind: Tok::Colon,
                    start,
                    end: i + 1,
                });
                i += 1;
            }
            b'"' | b'\'' => {
                i = skip_quoted(b, i).0;
                out.push(Token {
                    kind: Tok::Scalar,
                    start,
                    end: i,
                });
            }
            b'r' if matches!(b.get(i + 1), Some(b'"') | Some(b'#')) => {
                // raw string r#"..."#
                let mut j = i + 1;
                let mut hashes = 0;
                while j < b.len() && b[j] == b'#' {
                    hashes += 1;
                    j += 1;
                }
                if j < b.len() && b[j] == b'"' {
                    j += 1;
                    'outer: while j < b.len() {
                        if b[j] == b'"' {
                            let mut k = 0;
                            while k < hashes && j + 1 + k < b.len() && b[j + 1 + k] == b'#' {
                                k += 1;
                            }
                            if k == hashes {
                                j += 1 + hashes;
                                break 'outer;
                            }
                        }
                        j += 1;
                    }
                    out.push(Token {
                        kind: Tok::Scalar,
                        start,
                        end: j.min(b.len()),
                    });
                    i = j;
                } else {
                    i = lex_word(b, i, &mut out);
                }
            }
            _ => {
                if c.is_ascii_alphanumeric() || c == b'_' || c == b'-' || c == b'+' || c == b'.' {
                    i = lex_word(b, i, &mut out);
                } else {
                    i += 1; // stray byte: skip (ron reports it)
                }
            }
        }
    }
    out
}

/// Skip a block comment starting at the `/*` at `b[i]` (RON's nest): the
/// index past it, and whether it was closed before the end of the text.
pub(crate) fn skip_block_comment(b: &[u8], mut i: usize) -> (usize, bool) {
    let mut depth = 0usize;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            depth += 1;
            i += 2;
        } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
            depth -= 1;
            i += 2;
            if depth == 0 {
                return (i, true);
            }
        } else {
            i += 1;
        }
    }
    (i, false)
}

/// Skip a string or char literal starting at the quote `b[i]`: the index
/// past it (the end of the text when it is never closed), and whether it was
/// closed.
pub(crate) fn skip_quoted(b: &[u8], mut i: usize) -> (usize, bool) {
    let quote = b[i];
    i += 1;
    while i < b.len() && b[i] != quote {
        if b[i] == b'\\' {
            i += 1;
        }
        i += 1;
    }
    ((i + 1).min(b.len()), i < b.len())
}

fn lex_word(b: &[u8], start: usize, out: &mut Vec<Token>) -> usize {
    let mut i = start;
    while i < b.len() && (b[i].is_ascii_alphanumeric() || matches!(b[i], b'_' | b'-' | b'+' | b'.'))
    {
        i += 1;
    }
    let word = &b[start..i];
    let is_ident = (word[0].is_ascii_alphabetic() || word[0] == b'_')
        && !matches!(word, b"true" | b"false" | b"inf" | b"NaN");
    out.push(Token {
        kind: if is_ident { Tok::Ident } else { Tok::Scalar },
        start,
        end: i,
    });
    i
}
