//! `world fmt`: the canonical layout of every RON file kind modelsight
//! reads (worlds, cameras, thresholds, palettes, obstacles, run manifests,
//! scenarios, sonar segments), keeping every comment where it belongs.
//!
//! The layout only ever changes whitespace, where a line breaks and the
//! trailing commas of broken containers; every other token (numbers as
//! written, strings, names) is printed as read. [`format_text`] checks that
//! on its own output before returning it (token by token, comments in
//! order), so a bug in the layout cannot change a file's meaning silently;
//! `modelsight::validate::same_meaning` checks the parsed values as well.
//!
//! The rules, in order:
//! - The top-level struct breaks one field a line; so does any struct that
//!   is a field's value when it does not fit or holds a comment.
//! - A struct that is an item of a list (`Polygon(..)`, `Prism(..)`) breaks
//!   as a *record*: its plain fields fill the first line after its name, each
//!   list-valued field takes a line of its own, and a lone last list of flat
//!   items opens at the end of the first line (`vertices: [`), closed by `])`.
//! - A flat value (a tuple or struct of plain values, such as a vertex, an
//!   instance or a colour) never breaks: a world's instances stay one a line.
//! - Lists the file kind prefers one item a line always break (a world's
//!   polyhedra, polygons, vertices, vertical edges, ceilings and instances;
//!   the boxes of obstacles and scenarios; palette classes; sonar segments);
//!   others stay on one row while they fit in 100 columns.
//! - Own-line comments stay above what follows them, same-line comments stay
//!   after what precedes them; one blank line between items is kept.

use crate::config::FileKind;
use crate::config::spans::{skip_block_comment, skip_quoted};

/// Where the layout breaks for one file kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Style {
    /// Columns a line may take before a container breaks.
    pub(crate) width: usize,
    /// Fields whose lists always break, one item a line.
    pub(crate) break_lists: &'static [&'static str],
    /// Structs that always break (as records when they are list items).
    pub(crate) break_structs: &'static [&'static str],
}

impl Style {
    /// The layout a file kind prefers; `None` (an unknown kind) gets the
    /// plain rules.
    pub(crate) fn of(kind: Option<FileKind>) -> Style {
        const PLAIN: Style = Style {
            width: 100,
            break_lists: &[],
            break_structs: &[],
        };
        match kind {
            Some(FileKind::World) => Style {
                break_lists: &[
                    "polyhedra",
                    "polygons",
                    "vertices",
                    "vertical_edges",
                    "ceilings",
                    "instances",
                ],
                break_structs: &["Polyhedron", "Prism", "Polygon"],
                ..PLAIN
            },
            Some(FileKind::Obstacles | FileKind::Scenario) => Style {
                break_lists: &["boxes"],
                ..PLAIN
            },
            Some(FileKind::Palette) => Style {
                break_lists: &["classes"],
                ..PLAIN
            },
            Some(_) => PLAIN,
            None => PLAIN,
        }
    }

    /// The style of a document's text: its kind as its first word names it
    /// (`Segments(` is the sonar segments file, which breaks its list).
    pub(crate) fn of_text(text: &str) -> Style {
        let doc = crate::config::Document::from_text("", text);
        match doc.kind() {
            Some(k) => Style::of(Some(k)),
            None if first_word(text) == Some("Segments") => Style {
                break_lists: &["segments"],
                ..Style::of(None)
            },
            None => Style::of(None),
        }
    }
}

/// Why a text cannot be formatted: it is not RON this formatter can read.
/// `offset` is a byte offset into the text.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct FmtError {
    /// Byte offset into the text where formatting stopped.
    pub offset: usize,
    /// What is wrong there.
    pub message: String,
}

/// The canonical layout of `text` in its kind's `Style`.
pub fn format_text(text: &str) -> Result<String, FmtError> {
    // The byte-order mark goes before the kind is read: the output has none,
    // and a kind read past it but not without it would format the output in
    // another style (the fuzzer found a world whose lists broke only on the
    // second pass).
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    format_with(text, Style::of_text(text))
}

/// The canonical layout of `text` in `style`. The output is checked to hold
/// the same tokens (trailing commas aside) and the same comments, in order.
pub(crate) fn format_with(text: &str, style: Style) -> Result<String, FmtError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let toks = lex(text)?;
    let doc = Parser {
        text,
        toks: &toks,
        at: 0,
        depth: 0,
    }
    .document()?;
    let mut out = String::new();
    Printer {
        style,
        out: &mut out,
    }
    .document(&doc);
    let (a, b) = (
        significant(text, &toks),
        lex(&out).map(|t| significant(&out, &t)),
    );
    match b {
        Ok(b) if a == b => Ok(out),
        _ => Err(FmtError {
            offset: 0,
            message: "the layout would change the file's tokens or comments (a formatter bug); the file is left as it is".into(),
        }),
    }
}

/// The tokens that carry meaning, and the comments, in order: what the
/// layout must keep. A comma before a closing bracket is dropped (the
/// layout adds or removes those); comments are compared by their text.
fn significant<'t>(text: &'t str, toks: &[Tok]) -> Vec<&'t str> {
    let mut v: Vec<&str> = Vec::with_capacity(toks.len());
    let code: Vec<&Tok> = toks.iter().filter(|t| t.kind != K::Comment).collect();
    for (i, t) in code.iter().enumerate() {
        if t.kind == K::Comma
            && code
                .get(i + 1)
                .is_some_and(|n| matches!(n.kind, K::Close(_)))
        {
            continue;
        }
        v.push(&text[t.start..t.end]);
    }
    v.push("\u{0}comments");
    v.extend(
        toks.iter()
            .filter(|t| t.kind == K::Comment)
            .map(|t| text[t.start..t.end].trim_end()),
    );
    v
}

fn first_word(text: &str) -> Option<&str> {
    let toks = lex(text).ok()?;
    let t = toks
        .iter()
        .find(|t| !matches!(t.kind, K::Comment | K::Attr))?;
    (t.kind == K::Word).then(|| &text[t.start..t.end])
}

// ------------------------------------------------------------------ lexer ---

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum K {
    Open(u8),
    Close(u8),
    Comma,
    Colon,
    /// Identifiers, numbers, `true`, `inf`: one word.
    Word,
    /// String, byte string, raw string and char literals.
    Str,
    Comment,
    /// `#![enable(..)]`
    Attr,
}

#[derive(Debug, Clone, Copy)]
struct Tok {
    kind: K,
    start: usize,
    end: usize,
    /// Nothing but whitespace before it on its line.
    own_line: bool,
    /// A blank line before it.
    blank_before: bool,
    /// Line of its start (0-based).
    line: usize,
}

fn lex(text: &str) -> Result<Vec<Tok>, FmtError> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut line) = (0usize, 0usize);
    let mut line_start_clean = true; // only whitespace since the last newline
    let mut newlines = 0usize; // newlines since the last token
    let err = |offset: usize, message: &str| FmtError {
        offset,
        message: message.into(),
    };
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            line += 1;
            newlines += 1;
            line_start_clean = true;
            i += 1;
            continue;
        }
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let start_line = line;
        let kind = match c {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                K::Comment
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let (end, closed) = skip_block_comment(b, i);
                if !closed {
                    return Err(err(start, "unterminated block comment"));
                }
                line += text[i..end].matches('\n').count();
                i = end;
                K::Comment
            }
            b'#' if b.get(i + 1) == Some(&b'!') => {
                i = attr_end(b, i, &mut line)
                    .ok_or_else(|| err(start, "unterminated attribute `#![..]`"))?;
                K::Attr
            }
            b'(' | b'[' | b'{' => {
                i += 1;
                K::Open(c)
            }
            b')' | b']' | b'}' => {
                i += 1;
                K::Close(c)
            }
            b',' => {
                i += 1;
                K::Comma
            }
            b':' => {
                i += 1;
                K::Colon
            }
            b'"' | b'\'' | b'b' if c != b'b' || matches!(b.get(i + 1), Some(b'"' | b'\'')) => {
                let q = if c == b'b' { i + 1 } else { i };
                let (end, closed) = skip_quoted(b, q);
                if !closed {
                    return Err(err(start, "unterminated string"));
                }
                line += text[i..end].matches('\n').count();
                i = end;
                K::Str
            }
            b'r' | b'b' if raw_string_start(b, i).is_some() => {
                let (hashes, open) = raw_string_start(b, i).unwrap_or((0, i));
                i = raw_string_end(b, open, hashes, &mut line)
                    .ok_or_else(|| err(start, "unterminated raw string"))?;
                K::Str
            }
            c if c.is_ascii_alphanumeric() || matches!(c, b'_' | b'-' | b'+' | b'.') => {
                while i < b.len()
                    && (b[i].is_ascii_alphanumeric()
                        || matches!(b[i], b'_' | b'-' | b'+' | b'.' | b'#'))
                {
                    i += 1;
                }
                K::Word
            }
            _ if c >= 0x80 => {
                i = unicode_word_end(text, i);
                K::Word
            }
            _ => {
                let ch = text[i..].chars().next().unwrap_or('?');
                return Err(err(start, &format!("unexpected character {ch:?}")));
            }
        };
        out.push(Tok {
            kind,
            start,
            end: i,
            own_line: line_start_clean,
            blank_before: newlines >= 2,
            line: start_line,
        });
        line_start_clean = false;
        newlines = 0;
    }
    Ok(out)
}

/// Just past the `]` of the attribute `#![..]` at `i`, its line breaks
/// counted into `line`; `None` if it does not end.
fn attr_end(b: &[u8], mut i: usize, line: &mut usize) -> Option<usize> {
    while i < b.len() && b[i] != b']' {
        if b[i] == b'\n' {
            *line += 1;
        }
        i += 1;
    }
    (i < b.len()).then_some(i + 1)
}

/// Just past a raw string whose opening quote is at `open`, after `hashes`
/// hashes, its line breaks counted into `line`; `None` if it does not end.
fn raw_string_end(b: &[u8], open: usize, hashes: usize, line: &mut usize) -> Option<usize> {
    let mut j = open + 1;
    loop {
        if j >= b.len() {
            return None;
        }
        if b[j] == b'\n' {
            *line += 1;
        }
        if b[j] == b'"'
            && b[j + 1..]
                .iter()
                .take(hashes)
                .filter(|&&h| h == b'#')
                .count()
                == hashes
        {
            return Some(j + 1 + hashes);
        }
        j += 1;
    }
}

/// Just past a word that starts at `i` with a non-ASCII identifier
/// character.
fn unicode_word_end(text: &str, mut i: usize) -> usize {
    let b = text.as_bytes();
    let ch = text[i..].chars().next().map_or(1, char::len_utf8);
    i += ch;
    while i < b.len() && (b[i] >= 0x80 || b[i].is_ascii_alphanumeric() || b[i] == b'_') {
        i += 1;
    }
    i
}

/// `r"`, `r#"`, `br#"`: (number of hashes, index of the opening quote).
fn raw_string_start(b: &[u8], i: usize) -> Option<(usize, usize)> {
    let mut j = i;
    if b.get(j) == Some(&b'b') {
        j += 1;
    }
    if b.get(j) != Some(&b'r') {
        return None;
    }
    j += 1;
    let mut hashes = 0;
    while b.get(j) == Some(&b'#') {
        hashes += 1;
        j += 1;
    }
    (b.get(j) == Some(&b'"')).then_some((hashes, j))
}

// ----------------------------------------------------------------- parser ---

#[derive(Debug, Clone)]
struct Comment {
    text: String,
    blank_before: bool,
}

#[derive(Debug, Clone)]
enum Value {
    Atom(String),
    Group(Group),
}

#[derive(Debug, Clone)]
struct Group {
    name: Option<String>,
    open: u8,
    items: Vec<Item>,
    /// Comments on the opening bracket's line.
    after_open: Vec<Comment>,
    /// Own-line comments after the last item.
    before_close: Vec<Comment>,
    trailing_comma: bool,
}

#[derive(Debug, Clone)]
struct Item {
    leading: Vec<Comment>,
    blank_before: bool,
    key: Option<String>,
    value: Value,
    /// Comments on the item's last line, after it.
    trailing: Vec<Comment>,
}

struct Document {
    head: Vec<Comment>,
    /// A blank line between the head comments and the value.
    value_blank: bool,
    value: Value,
    /// The value's own trailing comments (same line as its end).
    value_trailing: Vec<Comment>,
    tail: Vec<Comment>,
}

struct Parser<'a> {
    text: &'a str,
    toks: &'a [Tok],
    at: usize,
    /// Containers open around the current token.
    depth: usize,
}

/// Deepest nesting formatted (ron's own parser stops at 128 too): deeper
/// input is refused rather than risking the stack.
const MAX_DEPTH: usize = 128;

impl Parser<'_> {
    fn peek(&self) -> Option<Tok> {
        self.toks.get(self.at).copied()
    }

    fn text_of(&self, t: Tok) -> String {
        self.text[t.start..t.end].trim_end().to_string()
    }

    fn error(&self, message: &str) -> FmtError {
        FmtError {
            offset: self.peek().map_or(self.text.len(), |t| t.start),
            message: message.into(),
        }
    }

    /// Comments from here on, while they are comments.
    fn comments(&mut self) -> Vec<Comment> {
        let mut v = Vec::new();
        while let Some(t) = self.peek().filter(|t| t.kind == K::Comment) {
            v.push(Comment {
                text: self.text_of(t),
                blank_before: t.blank_before,
            });
            self.at += 1;
        }
        v
    }

    /// Comments on line `line` (right after a token ending there).
    fn same_line_comments(&mut self, line: usize) -> Vec<Comment> {
        let mut v = Vec::new();
        while let Some(t) = self
            .peek()
            .filter(|t| t.kind == K::Comment && !t.own_line && t.line == line)
        {
            v.push(Comment {
                text: self.text_of(t),
                blank_before: false,
            });
            self.at += 1;
        }
        v
    }

    fn last_line(&self) -> usize {
        self.at
            .checked_sub(1)
            .and_then(|i| self.toks.get(i))
            .map_or(0, |t| {
                t.line + self.text[t.start..t.end].matches('\n').count()
            })
    }

    fn document(mut self) -> Result<Document, FmtError> {
        let mut head = Vec::new();
        loop {
            head.extend(self.comments());
            match self.peek() {
                Some(t) if t.kind == K::Attr => {
                    head.push(Comment {
                        text: self.text_of(t),
                        blank_before: t.blank_before,
                    });
                    self.at += 1;
                }
                _ => break,
            }
        }
        if self.peek().is_none() {
            return Err(self.error("the file holds no value"));
        }
        let value_blank = self.peek().is_some_and(|t| t.blank_before);
        let mut inner = Vec::new();
        let value = self.value(&mut inner)?;
        head.extend(inner);
        let value_trailing = self.same_line_comments(self.last_line());
        let tail = self.comments();
        if self.peek().is_some() {
            return Err(self.error("unexpected text after the file's value"));
        }
        Ok(Document {
            head,
            value_blank,
            value,
            value_trailing,
            tail,
        })
    }

    /// One value. Comments inside it before its first token (or between a
    /// name and its bracket) go to `moved`, to stand above it.
    fn value(&mut self, moved: &mut Vec<Comment>) -> Result<Value, FmtError> {
        moved.extend(self.comments());
        let Some(t) = self.peek() else {
            return Err(self.error("a value is missing here"));
        };
        match t.kind {
            K::Word => {
                self.at += 1;
                let save = self.at;
                let between = self.comments();
                if let Some(o) = self.peek().filter(|o| matches!(o.kind, K::Open(b'(')))
                    && (between.is_empty() || o.start > t.end)
                {
                    moved.extend(between);
                    let mut g = self.group(o)?;
                    g.name = Some(self.text_of(t));
                    return Ok(Value::Group(g));
                }
                self.at = save;
                Ok(Value::Atom(self.text_of(t)))
            }
            K::Str => {
                self.at += 1;
                Ok(Value::Atom(self.text[t.start..t.end].to_string()))
            }
            K::Open(_) => Ok(Value::Group(self.group(t)?)),
            _ => Err(self.error("a value is expected here")),
        }
    }

    fn group(&mut self, open: Tok) -> Result<Group, FmtError> {
        let K::Open(o) = open.kind else {
            return Err(self.error("a bracket is expected here"));
        };
        let close = match o {
            b'(' => b')',
            b'[' => b']',
            _ => b'}',
        };
        if self.depth >= MAX_DEPTH {
            return Err(self.error(&format!("nested deeper than {MAX_DEPTH} brackets")));
        }
        self.depth += 1;
        let g = self.group_items(open, o, close);
        self.depth -= 1;
        g
    }

    fn group_items(&mut self, open: Tok, o: u8, close: u8) -> Result<Group, FmtError> {
        self.at += 1;
        let after_open = self.same_line_comments(open.line);
        let mut g = Group {
            name: None,
            open: o,
            items: Vec::new(),
            after_open,
            before_close: Vec::new(),
            trailing_comma: false,
        };
        // Own-line comments between a value and its comma stand above the next item.
        let mut carried: Vec<Comment> = Vec::new();
        loop {
            let mut leading = std::mem::take(&mut carried);
            leading.extend(self.comments());
            let Some(t) = self.peek() else {
                return Err(FmtError {
                    offset: open.start,
                    message: format!("this `{}` is never closed", o as char),
                });
            };
            if t.kind == K::Close(close) {
                g.before_close = leading;
                self.at += 1;
                return Ok(g);
            }
            if let K::Close(c) = t.kind {
                return Err(self.error(&format!("`{}` closes a `{}`", c as char, o as char)));
            }
            let blank_before = leading.first().map_or(t.blank_before, |c| c.blank_before);
            // `key: value` (a struct field or a map entry)?
            let mut key = None;
            if matches!(t.kind, K::Word | K::Str) {
                let save = self.at;
                self.at += 1;
                let between = self.comments();
                if self.peek().is_some_and(|c| c.kind == K::Colon) {
                    self.at += 1;
                    leading.extend(between);
                    key = Some(self.text_of(t));
                } else {
                    self.at = save;
                }
            }
            let value = if key.is_none() && o == b'{' {
                // Map entries with a non-plain key: `(1, 2): v`.
                let k = self.value(&mut leading)?;
                leading.extend(self.comments());
                if self.peek().is_some_and(|c| c.kind == K::Colon) {
                    self.at += 1;
                    key = Some(inline_string(&k).ok_or_else(|| {
                        self.error("a map key with comments inside cannot be formatted")
                    })?);
                    self.value(&mut leading)?
                } else {
                    k
                }
            } else {
                self.value(&mut leading)?
            };
            let mut trailing = self.same_line_comments(self.last_line());
            let save = self.at;
            let between = self.comments();
            if self.peek().is_some_and(|c| c.kind == K::Comma) {
                carried = between;
            } else {
                self.at = save;
            }
            let mut comma = false;
            if self.peek().is_some_and(|c| c.kind == K::Comma) {
                let line = self.peek().map_or(0, |c| c.line);
                self.at += 1;
                comma = true;
                let after = self.same_line_comments(line);
                // Nothing can follow a line comment on its line: comments
                // after a comma on a later line stand above the next item.
                if !carried.is_empty() || trailing.iter().any(|c| c.text.starts_with("//")) {
                    carried.extend(after);
                } else {
                    trailing.extend(after);
                }
            }
            g.items.push(Item {
                leading,
                blank_before,
                key,
                value,
                trailing,
            });
            if !comma {
                let rest = self.comments();
                match self.peek() {
                    Some(c) if c.kind == K::Close(close) => {
                        g.before_close = rest;
                        self.at += 1;
                        return Ok(g);
                    }
                    Some(Tok {
                        kind: K::Close(c), ..
                    }) => {
                        return Err(
                            self.error(&format!("`{}` closes a `{}`", c as char, o as char))
                        );
                    }
                    Some(_) => return Err(self.error("a comma is missing before this")),
                    None => {
                        return Err(FmtError {
                            offset: open.start,
                            message: format!("this `{}` is never closed", o as char),
                        });
                    }
                }
            }
            g.trailing_comma = true;
            // A comma followed by the close: `trailing_comma` stays; any
            // other item resets it on the next round.
            if !self.peek().is_some_and(|c| c.kind == K::Close(close)) {
                g.trailing_comma = false;
            }
        }
    }
}

// ---------------------------------------------------------------- printer ---

/// The one-line form of `v`, if it has no comments anywhere inside.
fn inline(v: &Value, out: &mut String) -> Option<()> {
    match v {
        Value::Atom(a) => {
            out.push_str(a);
            Some(())
        }
        Value::Group(g) => {
            if !g.after_open.is_empty() || !g.before_close.is_empty() {
                return None;
            }
            if let Some(n) = &g.name {
                out.push_str(n);
            }
            out.push(g.open as char);
            for (k, it) in g.items.iter().enumerate() {
                if !it.leading.is_empty() || !it.trailing.is_empty() {
                    return None;
                }
                if k > 0 {
                    out.push_str(", ");
                }
                if let Some(key) = &it.key {
                    out.push_str(key);
                    out.push_str(": ");
                }
                inline(&it.value, out)?;
            }
            // `(x,)` is a one-element tuple: keep its comma.
            if g.trailing_comma && g.items.len() == 1 && g.open == b'(' && g.items[0].key.is_none()
            {
                out.push(',');
            }
            out.push(close_of(g.open));
            Some(())
        }
    }
}

fn close_of(open: u8) -> char {
    match open {
        b'(' => ')',
        b'[' => ']',
        _ => '}',
    }
}

fn inline_string(v: &Value) -> Option<String> {
    let mut s = String::new();
    inline(v, &mut s).map(|()| s)
}

/// A group of plain values only (atoms, or groups of atoms): a vertex, an
/// instance, a colour. Flat values never break.
fn is_flat(v: &Value) -> bool {
    match v {
        Value::Atom(_) => true,
        Value::Group(g) => {
            g.open == b'('
                && g.items.iter().all(|it| match &it.value {
                    Value::Atom(_) => true,
                    Value::Group(h) => {
                        h.open == b'(' && h.items.iter().all(|x| matches!(x.value, Value::Atom(_)))
                    }
                })
        }
    }
}

fn is_list(v: &Value) -> bool {
    matches!(v, Value::Group(g) if g.open != b'(')
}

struct Printer<'o> {
    style: Style,
    out: &'o mut String,
}

impl Printer<'_> {
    fn document(&mut self, d: &Document) {
        for (k, c) in d.head.iter().enumerate() {
            if k > 0 && c.blank_before {
                self.out.push('\n');
            }
            self.out.push_str(&c.text);
            self.out.push('\n');
        }
        if !d.head.is_empty() && d.value_blank {
            self.out.push('\n');
        }
        self.value(&d.value, None, 0, Context::Top);
        self.trailing(&d.value_trailing);
        self.out.push('\n');
        for c in &d.tail {
            if c.blank_before {
                self.out.push('\n');
            }
            self.out.push_str(&c.text);
            self.out.push('\n');
        }
    }

    fn trailing(&mut self, cs: &[Comment]) {
        for c in cs {
            self.out.push(' ');
            self.out.push_str(&c.text);
        }
    }

    fn newline(&mut self, indent: usize) {
        // No trailing spaces on any line.
        while self.out.ends_with(' ') {
            self.out.pop();
        }
        self.out.push('\n');
        self.out.extend(std::iter::repeat_n(' ', indent));
    }

    fn column(&self) -> usize {
        let line = self.out.rsplit('\n').next().unwrap_or("");
        line.chars().count()
    }

    /// Must `v` break whatever the width, as the item of field `key`?
    fn forced(&self, v: &Value, key: Option<&str>) -> bool {
        let Value::Group(g) = v else { return false };
        (is_list(v)
            && key.is_some_and(|k| self.style.break_lists.contains(&k))
            && !g.items.is_empty())
            || g.name
                .as_deref()
                .is_some_and(|n| self.style.break_structs.contains(&n))
            || g.items
                .iter()
                .any(|it| self.forced(&it.value, it.key.as_deref()))
    }

    /// The value's one-line form, when it may stand on one line from the
    /// current column (`extra` columns follow it: a comma).
    fn try_inline(&self, v: &Value, key: Option<&str>, extra: usize) -> Option<String> {
        if self.forced(v, key) {
            return None;
        }
        let s = inline_string(v)?;
        (is_flat(v) || self.column() + s.chars().count() + extra <= self.style.width).then_some(s)
    }

    fn value(&mut self, v: &Value, key: Option<&str>, indent: usize, ctx: Context) {
        let extra = usize::from(ctx != Context::Top);
        // A file's top-level struct breaks one field a line however short.
        let top_struct = ctx == Context::Top
            && matches!(v, Value::Group(g) if g.items.iter().any(|it| it.key.is_some()));
        if !top_struct && let Some(s) = self.try_inline(v, key, extra) {
            self.out.push_str(&s);
            return;
        }
        let Value::Group(g) = v else {
            unreachable!("an atom is always inline")
        };
        let structlike = g.items.iter().any(|it| it.key.is_some()) && g.open == b'(';
        if ctx == Context::ListItem && structlike {
            self.record(g, indent);
        } else {
            self.vertical(g, indent);
        }
    }

    fn open(&mut self, g: &Group) {
        if let Some(n) = &g.name {
            self.out.push_str(n);
        }
        self.out.push(g.open as char);
        self.trailing(&g.after_open);
    }

    fn leading(&mut self, cs: &[Comment], indent: usize) {
        for c in cs {
            self.out.push_str(&c.text);
            self.newline(indent);
        }
    }

    /// Items of `g` one a line at `indent + 4`, then the close at `indent`.
    fn items(&mut self, g: &Group, indent: usize) {
        let inner = indent + 4;
        for (k, it) in g.items.iter().enumerate() {
            self.newline(inner);
            if k > 0 && it.blank_before {
                self.newline(inner);
            }
            self.leading(&it.leading, inner);
            self.key(it.key.as_deref());
            let ctx = if it.key.is_some() {
                Context::Field
            } else {
                Context::ListItem
            };
            self.value(&it.value, it.key.as_deref(), inner, ctx);
            self.out.push(',');
            self.trailing(&it.trailing);
        }
        if !g.before_close.is_empty() {
            self.newline(inner);
            self.comment_lines(&g.before_close, inner);
        }
        self.newline(indent);
        self.out.push(close_of(g.open));
    }

    fn vertical(&mut self, g: &Group, indent: usize) {
        self.open(g);
        self.items(g, indent);
    }

    /// A struct in a list: plain fields fill lines, list fields take their
    /// own, a lone last list of flat items opens on the first line.
    fn record(&mut self, g: &Group, indent: usize) {
        let inner = indent + 4;
        self.open(g);
        let lists = g.items.iter().filter(|it| is_list(&it.value)).count();
        let n = g.items.len();
        // May the current line take another field? (Not after a comment.)
        let mut line_open = g.after_open.is_empty();
        // Nothing written on the current line yet (after `Name(` or the indent).
        let mut fresh = true;
        // The current line is a new one, at the indent.
        let mut at_start = false;
        for (k, it) in g.items.iter().enumerate() {
            let last = k + 1 == n;
            if !it.leading.is_empty() || (it.blank_before && k > 0) {
                self.newline(inner);
                if it.blank_before && k > 0 {
                    self.newline(inner);
                }
                self.leading(&it.leading, inner);
                (fresh, at_start, line_open) = (true, true, true);
            }
            let key = it.key.as_deref();
            let list = is_list(&it.value);
            let hug = list
                && last
                && lists == 1
                && it.trailing.is_empty()
                && g.before_close.is_empty()
                && matches!(&it.value, Value::Group(h) if h.items.iter().all(|x| is_flat(&x.value)))
                && self.try_inline(&it.value, key, 2).is_none();
            if hug && let Value::Group(h) = &it.value {
                if !line_open {
                    self.newline(inner);
                } else if !fresh {
                    self.out.push(' ');
                }
                self.key(key);
                self.open(h);
                self.items(h, indent);
                self.out.push(')');
                return;
            }
            let plain = if list {
                None
            } else {
                self.try_inline(&it.value, key, 0).map(|s| match key {
                    Some(k) => format!("{k}: {s}"),
                    None => s,
                })
            };
            let closes_line = match plain {
                Some(s) => {
                    // A space before it and a comma after it must fit.
                    let room = self.column() + s.chars().count() + 2 <= self.style.width;
                    if !line_open || (!fresh && !room) {
                        self.newline(inner);
                    } else if !fresh {
                        self.out.push(' ');
                    }
                    self.out.push_str(&s);
                    !it.trailing.is_empty() || (last && !g.before_close.is_empty())
                }
                None => {
                    // A list, or a value that breaks: a line of its own.
                    if !at_start {
                        self.newline(inner);
                    }
                    self.key(key);
                    self.value(&it.value, key, inner, Context::Field);
                    true
                }
            };
            if !last || closes_line {
                self.out.push(',');
            }
            self.trailing(&it.trailing);
            line_open = !closes_line;
            fresh = false;
            at_start = false;
        }
        if !g.before_close.is_empty() {
            self.newline(inner);
            self.comment_lines(&g.before_close, inner);
            line_open = false;
        }
        if !line_open {
            self.newline(indent);
        }
        self.out.push(')');
    }

    fn key(&mut self, key: Option<&str>) {
        if let Some(k) = key {
            self.out.push_str(k);
            self.out.push_str(": ");
        }
    }

    /// Comments one a line at `indent`, the cursor left after the last.
    fn comment_lines(&mut self, cs: &[Comment], indent: usize) {
        for (k, c) in cs.iter().enumerate() {
            self.out.push_str(&c.text);
            if k + 1 < cs.len() {
                self.newline(indent);
            }
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Context {
    Top,
    Field,
    ListItem,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(s: &str) -> String {
        format_text(s).unwrap_or_else(|e| panic!("{e}: {s}"))
    }

    #[test]
    fn a_world_takes_the_house_layout() {
        let messy = r#"// head
World(name: "w", units: inch, vision_to_robot: (rotation_deg: 0.0, translation: (0.0, 0.0), heading_zero: plus_x),
 polyhedra: [Prism(class: "box", fixed: false, obstacle: true, outline: [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)], bottom: 0.0, top: 12.0),
 Polyhedron(class: "block", fixed: true, obstacle: true, polygons: [Polygon(id: "P1", z: 0.0, role: floor, convex: true, vertices: [(0.0, 0.0, "A1"), (10.0, 0.0, "A2"), // second
 (10.0, 10.0, "A3"), (0.0, 10.0, "A4")])], vertical_edges: [("A1", "A1")], ceilings: [("P1", "P1")])],
 instances: [Instance(name: "box1", class: "box", position: (40.0, 200.0, 0.0), rotation_deg: 30.0)])
"#;
        let want = r#"// head
World(
    name: "w",
    units: inch,
    vision_to_robot: (rotation_deg: 0.0, translation: (0.0, 0.0), heading_zero: plus_x),
    polyhedra: [
        Prism(class: "box", fixed: false, obstacle: true,
            outline: [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)],
            bottom: 0.0, top: 12.0),
        Polyhedron(class: "block", fixed: true, obstacle: true,
            polygons: [
                Polygon(id: "P1", z: 0.0, role: floor, convex: true, vertices: [
                    (0.0, 0.0, "A1"),
                    (10.0, 0.0, "A2"), // second
                    (10.0, 10.0, "A3"),
                    (0.0, 10.0, "A4"),
                ]),
            ],
            vertical_edges: [
                ("A1", "A1"),
            ],
            ceilings: [
                ("P1", "P1"),
            ],
        ),
    ],
    instances: [
        Instance(name: "box1", class: "box", position: (40.0, 200.0, 0.0), rotation_deg: 30.0),
    ],
)
"#;
        assert_eq!(fmt(messy), want);
        assert_eq!(fmt(want), want, "idempotent");
    }

    #[test]
    fn comments_stay_where_they_belong() {
        let src = "// first\nCamera( // after open\n    // before name\n    name: \"c\", // after name\n    mounting: (height: 1.0, /* inline */ tilt_down_deg: 2.0),\n    // at the end\n)\n// tail\n";
        let out = fmt(src);
        assert_eq!(fmt(&out), out);
        for c in [
            "// first",
            "// after open",
            "// before name",
            "// after name",
            "/* inline */",
            "// at the end",
            "// tail",
        ] {
            assert_eq!(out.matches(c).count(), 1, "{c} in\n{out}");
        }
        assert!(out.contains("name: \"c\", // after name\n"), "{out}");
        assert!(out.contains("Camera( // after open\n"), "{out}");
    }

    #[test]
    fn numbers_and_one_tuples_are_kept_as_written() {
        let out = fmt("Obstacles(units: m, boxes: [], t: (1e3,), n: 0x1F, f: -.5)");
        assert!(
            out.contains("(1e3,)") && out.contains("0x1F") && out.contains("-.5"),
            "{out}"
        );
    }

    /// A world's layout whatever stands before its name: the kind is read
    /// past a byte-order mark (which the output drops) and past nested block
    /// comments (as RON reads them), so the output formats to itself.
    #[test]
    fn the_kind_is_read_past_a_byte_order_mark_and_nested_comments() {
        let world = "World(name: \"w\", vertical_edges: [(\"A1\", \"B1\"), (\"A2\", \"B2\")])\n";
        let broken = "    vertical_edges: [\n        (\"A1\", \"B1\"),\n";
        for text in [
            format!("\u{feff}// c\n{world}"),
            format!("/* a /* b */ c */\n{world}"),
        ] {
            let once = fmt(&text);
            assert!(once.contains(broken), "not a world's layout:\n{once}");
            assert_eq!(fmt(&once), once, "not idempotent from {text:?}");
        }
    }

    #[test]
    fn deep_nesting_is_refused_not_a_stack_overflow() {
        let deep = format!("World(a: {}{})", "[".repeat(100_000), "]".repeat(100_000));
        let e = format_text(&deep).unwrap_err();
        assert!(e.message.contains("nested deeper"), "{e:?}");
        let ok = format!("World(a: {}{})", "[".repeat(100), "]".repeat(100));
        assert!(format_text(&ok).is_ok());
    }

    #[test]
    fn syntax_errors_are_located() {
        let e = format_text("World(name: \"a\" units: m)").unwrap_err();
        assert_eq!(e.offset, 16, "{e:?}");
        let e = format_text("World(name: [1, 2)").unwrap_err();
        assert!(e.message.contains("closes"), "{e:?}");
        assert!(format_text("World(name: \"a").is_err());
        assert!(format_text("").is_err());
    }
}
