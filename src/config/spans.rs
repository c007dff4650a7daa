//! Where each value of a RON document sits in its text.
//!
//! serde and ron tell us *that* a world is wrong ("polygon 3 of polyhedron 7 has
//! two vertices"), but ron keeps no positions once a value is deserialized. To
//! point a diagnostic at the right line and column, we scan the same text once
//! more with this small structural parser and record, for every value, its byte
//! span under a path such as `polyhedra[3].polygons[1].vertices[2]`.
//!
//! The scanner only needs to find value boundaries, so it is forgiving: it never
//! fails, and on malformed input it simply records fewer paths (the syntax error
//! itself is reported by ron, at ron's position).

use std::collections::HashMap;

/// Byte range `[start, end)` in the source text.
pub type ByteSpan = (usize, usize);

/// Path -> span of every value in a RON document.
#[derive(Debug, Default, Clone)]
pub struct SpanIndex {
    spans: HashMap<String, ByteSpan>,
    /// Span of the key (field name) for struct fields, by the field's path.
    keys: HashMap<String, ByteSpan>,
}

impl SpanIndex {
    /// Scan `text` and index it. Never fails.
    pub fn build(text: &str) -> SpanIndex {
        let tokens = tokenize(text);
        let mut p = Scanner {
            text,
            tokens: &tokens,
            pos: 0,
            index: SpanIndex::default(),
        };
        p.value(String::new());
        p.index
    }

    /// The span of the value at `path`, or of its closest recorded ancestor.
    pub fn lookup(&self, path: &str) -> Option<ByteSpan> {
        let mut p = path;
        loop {
            if let Some(s) = self.spans.get(p) {
                return Some(*s);
            }
            match p.rfind(['.', '[']) {
                Some(i) => p = &p[..i],
                None => return self.spans.get("").copied(),
            }
        }
    }

    /// The span of a struct field's name (falls back to the value's span).
    pub fn key(&self, path: &str) -> Option<ByteSpan> {
        self.keys.get(path).copied().or_else(|| self.lookup(path))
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
            b'/' if b.get(i + 1) == Some(&b'*') => {
                // RON block comments nest.
                let mut depth = 0usize;
                while i < b.len() {
                    if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                        depth += 1;
                        i += 2;
                    } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
            }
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
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                i = (i + 1).min(b.len());
                out.push(Token {
                    kind: Tok::Scalar,
                    start,
                    end: i,
                });
            }
            b'\'' => {
                i += 1;
                while i < b.len() && b[i] != b'\'' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                i = (i + 1).min(b.len());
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

struct Scanner<'t> {
    text: &'t str,
    tokens: &'t [Token],
    pos: usize,
    index: SpanIndex,
}

impl Scanner<'_> {
    fn peek(&self, k: usize) -> Option<Token> {
        self.tokens.get(self.pos + k).copied()
    }

    /// Parse one value at the cursor, recording it under `path`; returns its span.
    fn value(&mut self, path: String) -> Option<ByteSpan> {
        let t = self.peek(0)?;
        let span = match t.kind {
            Tok::Scalar => {
                self.pos += 1;
                (t.start, t.end)
            }
            Tok::Ident => {
                self.pos += 1;
                match self.peek(0) {
                    Some(Token {
                        kind: Tok::Open('('),
                        ..
                    }) => {
                        let end = self.group(&path, '(', ')');
                        (t.start, end)
                    }
                    _ => (t.start, t.end),
                }
            }
            Tok::Open(c @ ('(' | '[' | '{')) => {
                let close = match c {
                    '(' => ')',
                    '[' => ']',
                    _ => '}',
                };
                let end = self.group(&path, c, close);
                (t.start, end)
            }
            _ => return None,
        };
        self.index.spans.insert(path, span);
        Some(span)
    }

    /// Parse a bracketed group whose opening token is at the cursor. Returns end byte.
    fn group(&mut self, path: &str, _open: char, close: char) -> usize {
        self.pos += 1; // opening bracket
        let mut n = 0usize;
        loop {
            let Some(t) = self.peek(0) else {
                return self.tokens.last().map_or(0, |t| t.end);
            };
            match t.kind {
                Tok::Close(c) => {
                    self.pos += 1;
                    if c == close {
                        return t.end;
                    }
                    // mismatched bracket: stop here
                    return t.end;
                }
                Tok::Comma => {
                    self.pos += 1;
                    continue;
                }
                _ => {}
            }
            // struct field `name: value` (in parentheses) or map entry `key: value`
            let is_field = t.kind == Tok::Ident
                && matches!(
                    self.peek(1),
                    Some(Token {
                        kind: Tok::Colon,
                        ..
                    })
                )
                && close == ')';
            if is_field {
                let name = self.text_of(t);
                let child = if path.is_empty() {
                    name.clone()
                } else {
                    format!("{path}.{name}")
                };
                self.pos += 2;
                self.index.keys.insert(child.clone(), (t.start, t.end));
                if self.value(child).is_none() {
                    self.pos += 1;
                }
            } else if close == '}' {
                // map: key ':' value; path segment is the key's text
                let key_start = self.pos;
                let key_text = self.peek(0).map(|t| self.text_of(t)).unwrap_or_default();
                let _ = self.value(format!("{path}{{key{n}}}"));
                if matches!(
                    self.peek(0),
                    Some(Token {
                        kind: Tok::Colon,
                        ..
                    })
                ) {
                    self.pos += 1;
                    let child = format!("{path}[{}]", key_text.trim_matches('"'));
                    if self.value(child).is_none() {
                        self.pos += 1;
                    }
                } else if self.pos == key_start {
                    self.pos += 1;
                }
                n += 1;
            } else {
                let child = format!("{path}[{n}]");
                if self.value(child).is_none() {
                    self.pos += 1;
                }
                n += 1;
            }
        }
    }

    fn text_of(&self, t: Token) -> String {
        self.text
            .get(t.start..t.end)
            .unwrap_or_default()
            .to_string()
    }
}
