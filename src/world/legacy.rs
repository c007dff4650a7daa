//! Import of the thesis's legacy C construction files (the form of `5th.h`):
//! a sequence of `add_world`, `add_ph`, `add_pg`, `add_vertex`, `add_edge`,
//! `add_ceiling` and `add_instance` calls, converted to a RON world.
//!
//! Names (polyhedron classes, polygon and vertex variables, instance names)
//! and comments are kept. The legacy `add_instance` rotation turns clockwise
//! seen from above (its code is `ROT_X = cos r * LX + sin r * LY`); the RON
//! format is counter-clockwise (REP 103), so the importer negates it.
//! Polyhedra that are plain prisms are written with the `Prism` shorthand.
//!
//! A legacy file may carry one directive comment for what C never said:
//! `/* modelsight: units inch; vision_to_robot -90 0.0 98.0 plus_y */`
//! (rotation in degrees, translation x y in the file's units, heading zero axis).

use super::schema::ron_string as quote;
use std::collections::HashMap;
use std::fmt::Write as _;

use crate::config::Issue;
use crate::config::spans::ByteSpan;
use crate::frames::{FrameTransform, HeadingZero};
use crate::units::Units;

/// What the importer needs beyond the C text.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// Override the directive's (or the default inch) units.
    pub units: Option<Units>,
    /// Override the directive's (or the default identity) frame transform.
    pub vision_to_robot: Option<FrameTransform>,
}

/// The result of an import: the RON text, plus problems found on the way
/// (errors mean the RON is incomplete and should not be used).
#[derive(Debug, Clone)]
pub struct Import {
    /// The world as RON text.
    pub ron: String,
    /// Problems found on the way; errors mean the RON is incomplete.
    pub issues: Vec<Issue>,
}

// ---------------------------------------------------------------- lexing ---

#[derive(Debug, Clone, PartialEq)]
enum Tk {
    Ident(String),
    Num(f64, String),
    Str(String),
    Punct(char),
}

#[derive(Debug, Clone)]
struct Token {
    tk: Tk,
    span: ByteSpan,
    line: usize,
}

#[derive(Debug, Clone)]
struct Comment {
    text: String,
    line: usize,
    end_line: usize,
}

fn lex(src: &str) -> (Vec<Token>, Vec<Comment>, Vec<Issue>) {
    let b = src.as_bytes();
    let mut toks = Vec::new();
    let mut comments = Vec::new();
    let mut issues = Vec::new();
    let mut i = 0;
    let mut line = 1;
    while i < b.len() {
        let c = b[i];
        let start = i;
        match c {
            b'\n' => {
                line += 1;
                i += 1;
            }
            b' ' | b'\t' | b'\r' => i += 1,
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let l0 = line;
                i += 2;
                while i < b.len() && !(b[i] == b'*' && b.get(i + 1) == Some(&b'/')) {
                    if b[i] == b'\n' {
                        line += 1;
                    }
                    i += 1;
                }
                if i >= b.len() {
                    issues.push(
                        Issue::error("import::unterminated_comment", "comment is never closed")
                            .at_span((start, (start + 2).min(b.len())), "opened here")
                            .help("close it with `*/`"),
                    );
                }
                let body = &src[start + 2..i.min(b.len())];
                i = (i + 2).min(b.len());
                comments.push(Comment {
                    text: body.to_string(),
                    line: l0,
                    end_line: line,
                });
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                comments.push(Comment {
                    text: src[start + 2..i].to_string(),
                    line,
                    end_line: line,
                });
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                    i += 1;
                }
                if i >= b.len() || b[i] != b'"' {
                    issues.push(
                        Issue::error("import::unterminated_string", "string is never closed")
                            .at_span((start, i), "opened here"),
                    );
                    continue;
                }
                i += 1;
                toks.push(Token {
                    tk: Tk::Str(src[start + 1..i - 1].to_string()),
                    span: (start, i),
                    line,
                });
            }
            _ if c.is_ascii_alphabetic() || c == b'_' => {
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                toks.push(Token {
                    tk: Tk::Ident(src[start..i].to_string()),
                    span: (start, i),
                    line,
                });
            }
            _ if c.is_ascii_digit()
                || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) =>
            {
                while i < b.len() && (b[i].is_ascii_digit() || matches!(b[i], b'.' | b'e' | b'E')) {
                    i += 1;
                }
                let t = &src[start..i];
                match t.parse::<f64>() {
                    Ok(v) => toks.push(Token {
                        tk: Tk::Num(v, t.to_string()),
                        span: (start, i),
                        line,
                    }),
                    Err(_) => issues.push(
                        Issue::error("import::bad_number", format!("`{t}` is not a number"))
                            .at_span((start, i), "here"),
                    ),
                }
            }
            _ => {
                let ch = src[i..].chars().next().unwrap_or(' ');
                toks.push(Token {
                    tk: Tk::Punct(ch),
                    span: (start, start + ch.len_utf8()),
                    line,
                });
                i += ch.len_utf8();
            }
        }
    }
    (toks, comments, issues)
}

// -------------------------------------------------------------- statements ---

#[derive(Debug, Clone)]
enum Arg {
    Num(f64),
    Str(String),
    Ident(String),
}

#[derive(Debug, Clone)]
struct Call {
    target: Option<String>,
    func: String,
    args: Vec<(Arg, ByteSpan)>,
    span: ByteSpan,
    line: usize,
    end_line: usize,
}

const DECLARATION_WORDS: &[&str] = &[
    "WORLD",
    "POLYHEDRON",
    "POLYGON",
    "VERTEX",
    "INSTANCE",
    "int",
    "float",
    "double",
    "return",
    "void",
];

fn statements(toks: &[Token], issues: &mut Vec<Issue>) -> Vec<Call> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        // a statement runs to ';', or is a lone brace
        if matches!(toks[i].tk, Tk::Punct('{') | Tk::Punct('}')) {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < toks.len()
            && !matches!(toks[j].tk, Tk::Punct(';') | Tk::Punct('{') | Tk::Punct('}'))
        {
            j += 1;
        }
        let st = &toks[i..j];
        let ends_with_semicolon = j < toks.len() && toks[j].tk == Tk::Punct(';');
        let span = (
            st.first().map_or(0, |t| t.span.0),
            st.last().map_or(0, |t| t.span.1),
        );
        i = j + 1;
        if st.is_empty() {
            continue;
        }
        if let Tk::Ident(w) = &st[0].tk
            && DECLARATION_WORDS.contains(&w.as_str())
        {
            continue;
        }
        match parse_call(st) {
            Some(mut call) if ends_with_semicolon => {
                call.span = span;
                call.end_line = toks[j].line;
                out.push(call);
            }
            Some(_) => issues.push(
                Issue::error("import::missing_semicolon", "statement does not end with `;`")
                    .at_span(span, "this statement")
                    .help("end each call with `;`"),
            ),
            None => issues.push(
                Issue::error("import::unparseable", "cannot read this statement")
                    .at_span(span, "not a construction call")
                    .help("expected `NAME = add_xxx(...);` or `add_edge/add_ceiling/add_instance(...);`"),
            ),
        }
    }
    out
}

fn parse_call(st: &[Token]) -> Option<Call> {
    let (target, rest) = match st {
        [
            Token {
                tk: Tk::Ident(t), ..
            },
            Token {
                tk: Tk::Punct('='), ..
            },
            rest @ ..,
        ] => (Some(t.clone()), rest),
        _ => (None, st),
    };
    let [
        Token {
            tk: Tk::Ident(func),
            line,
            ..
        },
        Token {
            tk: Tk::Punct('('), ..
        },
        inner @ ..,
        Token {
            tk: Tk::Punct(')'), ..
        },
    ] = rest
    else {
        return None;
    };
    let mut args = Vec::new();
    let mut k = 0;
    while k < inner.len() {
        let neg = inner[k].tk == Tk::Punct('-');
        let t = if neg { inner.get(k + 1)? } else { &inner[k] };
        let span = (inner[k].span.0, t.span.1);
        let arg = match &t.tk {
            Tk::Num(v, _) => Arg::Num(if neg { -v } else { *v }),
            Tk::Str(s) if !neg => Arg::Str(s.clone()),
            Tk::Ident(s) if !neg => Arg::Ident(s.clone()),
            _ => return None,
        };
        args.push((arg, span));
        k += if neg { 2 } else { 1 };
        match inner.get(k) {
            None => {}
            Some(Token {
                tk: Tk::Punct(','), ..
            }) => k += 1,
            _ => return None,
        }
    }
    Some(Call {
        target,
        func: func.clone(),
        args,
        span: (0, 0),
        line: *line,
        end_line: *line,
    })
}

// ------------------------------------------------------------ model build ---

#[derive(Debug, Default)]
struct LVertex {
    var: String,
    x: f64,
    y: f64,
    comments: Comments,
}

#[derive(Debug, Default)]
struct LPolygon {
    var: String,
    z: f64,
    floor: bool,
    convex: bool,
    comments: Comments,
    vertices: Vec<LVertex>,
}

#[derive(Debug, Default)]
struct LPolyhedron {
    class: String,
    fixed: bool,
    obstacle: bool,
    comments: Comments,
    polygons: Vec<LPolygon>,
    edges: Vec<(String, String, Comments)>,
    ceilings: Vec<(String, String, Comments)>,
}

#[derive(Debug, Default)]
struct LInstance {
    name: String,
    class: String,
    pos: [f64; 3],
    pivot: [f64; 2],
    rot_cw_deg: f64,
    comments: Comments,
}

/// Comments attached to one statement.
#[derive(Debug, Default, Clone)]
struct Comments {
    leading: Vec<String>,
    trailing: Vec<String>,
}

impl Comments {
    fn all(&self) -> impl Iterator<Item = &String> {
        self.leading.iter().chain(&self.trailing)
    }
}

/// Convert legacy C construction source to a RON world.
pub fn import_c(src: &str, opts: &ImportOptions) -> Import {
    let (toks, comments, mut issues) = lex(src);
    let calls = statements(&toks, &mut issues);
    let (units, frame) = directive(&comments, &mut issues);
    let units = opts.units.unwrap_or(units);
    let frame = opts.vision_to_robot.unwrap_or(frame);
    let attached = attach_comments(&comments, &calls);
    let mut model = Model::default();
    for (call, com) in calls.iter().zip(attached.calls) {
        model.apply(call, com, &mut issues);
    }
    let ron = write_ron(
        &model.world_name,
        units,
        frame,
        &attached.header,
        &model.phs,
        &model.instances,
        &attached.footer,
    );
    Import { ron, issues }
}

/// The units and frame of the directive comment (`modelsight: ...`), inches
/// and the identity without one.
fn directive(comments: &[Comment], issues: &mut Vec<Issue>) -> (Units, FrameTransform) {
    let mut units = Units::Inch;
    let mut frame = FrameTransform::IDENTITY;
    for c in comments {
        if let Some(d) = c.text.trim().strip_prefix("modelsight:") {
            match parse_directive(d) {
                Ok((u, f)) => {
                    units = u.unwrap_or(units);
                    frame = f.unwrap_or(frame);
                }
                Err(e) => issues.push(Issue::error("import::bad_directive", e).help("write `/* modelsight: units inch; vision_to_robot ROT_DEG TX TY plus_x|plus_y */`")),
            }
        }
    }
    (units, frame)
}

/// The file's comments, each where it belongs.
struct Attached {
    /// Each call's, in the order of the calls.
    calls: Vec<Comments>,
    /// Before the first call.
    header: Vec<String>,
    /// After the last.
    footer: Vec<String>,
}

/// Attach comments: trailing if on a statement's last line, else leading of
/// the next statement (the directive aside).
fn attach_comments(comments: &[Comment], calls: &[Call]) -> Attached {
    let mut attached: Vec<Comments> = vec![Comments::default(); calls.len()];
    let mut header: Vec<String> = Vec::new();
    let mut footer: Vec<String> = Vec::new();
    for c in comments
        .iter()
        .filter(|c| !c.text.trim().starts_with("modelsight:"))
    {
        let text = clean_comment(&c.text);
        if text.is_empty() {
            continue;
        }
        if let Some(k) = calls
            .iter()
            .position(|s| s.end_line == c.line || (s.line <= c.line && c.end_line <= s.end_line))
        {
            attached[k].trailing.push(text);
        } else if let Some(k) = calls.iter().position(|s| s.line > c.end_line) {
            if k == 0 {
                header.push(text)
            } else {
                attached[k].leading.push(text)
            }
        } else {
            footer.push(text);
        }
    }
    Attached {
        calls: attached,
        header,
        footer,
    }
}

/// A call's arguments read by position, and the issues it can raise.
impl Call {
    fn bad(&self, msg: String, help: &str) -> Issue {
        Issue::error("import::bad_call", msg)
            .at_span(self.span, "here")
            .help(help.to_string())
    }

    fn want(&self, n: usize) -> bool {
        self.args.len() == n
    }

    fn num(&self, k: usize) -> Option<f64> {
        match self.args.get(k) {
            Some((Arg::Num(v), _)) => Some(*v),
            _ => None,
        }
    }

    fn ident(&self, k: usize) -> Option<String> {
        match self.args.get(k) {
            Some((Arg::Ident(v), _)) => Some(v.clone()),
            _ => None,
        }
    }

    fn string(&self, k: usize) -> Option<String> {
        match self.args.get(k) {
            Some((Arg::Str(v), _)) => Some(v.clone()),
            _ => None,
        }
    }

    /// Argument `k` names a `what` that was not defined before.
    fn unknown(&self, k: usize, what: &str) -> Issue {
        let name = self.ident(k).unwrap_or_default();
        Issue::error(
            "import::unknown_name",
            format!("`{name}` is not a {what} defined earlier"),
        )
        .at_span(self.args.get(k).map_or(self.span, |a| a.1), "unknown")
        .help("define it with an `add_...` call before using it")
    }

    /// Warn when the length argument `k` is not the length of `name`.
    fn check_len(&self, issues: &mut Vec<Issue>, name: &str, k: usize) {
        if let Some(n) = self.num(k)
            && n as usize != name.len()
        {
            issues.push(
                Issue::warning(
                    "import::length_mismatch",
                    format!(
                        "length argument {n} does not match `\"{name}\"` ({} characters)",
                        name.len()
                    ),
                )
                .at_span(self.args[k].1, "length")
                .help("the legacy code copied this many characters; the full name is kept"),
            );
        }
    }
}

/// The model as the calls build it, with the C variables that name its parts.
struct Model {
    world_name: String,
    phs: Vec<LPolyhedron>,
    /// PH var -> index
    ph_of: HashMap<String, usize>,
    /// PG var -> (ph, pg)
    pg_of: HashMap<String, (usize, usize)>,
    /// V var -> (ph, pg, v)
    v_of: HashMap<String, (usize, usize, usize)>,
    instances: Vec<LInstance>,
    world_var: Option<String>,
}

impl Default for Model {
    fn default() -> Self {
        Model {
            world_name: String::from("imported"),
            phs: Vec::new(),
            ph_of: HashMap::new(),
            pg_of: HashMap::new(),
            v_of: HashMap::new(),
            instances: Vec::new(),
            world_var: None,
        }
    }
}

impl Model {
    /// One construction call, with its comments.
    fn apply(&mut self, call: &Call, com: Comments, issues: &mut Vec<Issue>) {
        match call.func.as_str() {
            "add_world" => self.add_world(call, issues),
            "add_ph" => self.add_ph(call, com, issues),
            "add_pg" => self.add_pg(call, com, issues),
            "add_vertex" => self.add_vertex(call, com, issues),
            "add_edge" => self.add_edge(call, com, issues),
            "add_ceiling" => self.add_ceiling(call, com, issues),
            "add_instance" => self.add_instance(call, com, issues),
            other => issues.push(
                Issue::error("import::unknown_function", format!("`{other}` is not a construction function"))
                    .at_span(call.span, "unknown call")
                    .help("the importer reads add_world, add_ph, add_pg, add_vertex, add_edge, add_ceiling and add_instance"),
            ),
        }
    }

    fn add_world(&mut self, call: &Call, issues: &mut Vec<Issue>) {
        match (call.string(0), call.want(2)) {
            (Some(n), true) => {
                call.check_len(issues, &n, 1);
                self.world_name = n;
                self.world_var = call.target.clone();
            }
            _ => issues.push(call.bad(
                "add_world takes (NAME, LEN)".into(),
                "write `W = add_world(\"name\", LEN);`",
            )),
        }
    }

    fn add_ph(&mut self, call: &Call, com: Comments, issues: &mut Vec<Issue>) {
        match (
            call.target.clone(),
            call.string(0),
            call.num(3),
            call.num(4),
            call.want(5),
        ) {
            (Some(t), Some(class), Some(fixed), Some(obst), true) => {
                call.check_len(issues, &class, 1);
                if self.world_var.is_some() && call.ident(2) != self.world_var {
                    issues.push(call.unknown(2, "world"));
                }
                self.ph_of.insert(t, self.phs.len());
                self.phs.push(LPolyhedron {
                    class,
                    fixed: fixed != 0.0,
                    obstacle: obst != 0.0,
                    comments: com,
                    ..Default::default()
                });
            }
            _ => issues.push(
                call.bad(
                    "add_ph takes (CLASS, LEN, W, FIXED, OBSTACLE) and its result must be assigned"
                        .into(),
                    "write `H1 = add_ph(\"class\", LEN, W, 1, 0);`",
                ),
            ),
        }
    }

    fn add_pg(&mut self, call: &Call, com: Comments, issues: &mut Vec<Issue>) {
        match (
            call.target.clone(),
            call.ident(0),
            call.num(1),
            call.num(2),
            call.num(3),
            call.want(4),
        ) {
            (Some(t), Some(ph), Some(z), Some(floor), Some(convex), true) => {
                match self.ph_of.get(&ph) {
                    Some(&pi) => {
                        self.pg_of
                            .insert(t.clone(), (pi, self.phs[pi].polygons.len()));
                        self.phs[pi].polygons.push(LPolygon {
                            var: t,
                            z,
                            floor: floor != 0.0,
                            convex: convex != 0.0,
                            comments: com,
                            vertices: Vec::new(),
                        });
                    }
                    None => issues.push(call.unknown(0, "polyhedron")),
                }
            }
            _ => issues.push(call.bad(
                "add_pg takes (PH, Z, FLOOR, CONVEX) and its result must be assigned".into(),
                "write `H1P1 = add_pg(H1, 0.0, 1, 0);`",
            )),
        }
    }

    fn add_vertex(&mut self, call: &Call, com: Comments, issues: &mut Vec<Issue>) {
        match (
            call.target.clone(),
            call.ident(0),
            call.num(1),
            call.num(2),
            call.want(3),
        ) {
            (Some(t), Some(pg), Some(x), Some(y), true) => match self.pg_of.get(&pg) {
                Some(&(pi, gi)) => {
                    let vs = &mut self.phs[pi].polygons[gi].vertices;
                    self.v_of.insert(t.clone(), (pi, gi, vs.len()));
                    vs.push(LVertex {
                        var: t,
                        x,
                        y,
                        comments: com,
                    });
                }
                None => issues.push(call.unknown(0, "polygon")),
            },
            _ => issues.push(call.bad(
                "add_vertex takes (PG, X, Y) and its result must be assigned".into(),
                "write `H1P1V1 = add_vertex(H1P1, 0.0, 0.0);`",
            )),
        }
    }

    fn add_edge(&mut self, call: &Call, com: Comments, issues: &mut Vec<Issue>) {
        match (call.ident(0), call.ident(1), call.want(2)) {
            (Some(a), Some(b), true) => match (self.v_of.get(&a), self.v_of.get(&b)) {
                (Some(&(pa, ..)), Some(&(pb, ..))) if pa == pb => {
                    self.phs[pa].edges.push((a, b, com))
                }
                (Some(_), Some(_)) => issues.push(call.bad(
                    format!("`{a}` and `{b}` belong to different polyhedra"),
                    "a vertical edge joins two vertices of one polyhedron",
                )),
                (None, _) => issues.push(call.unknown(0, "vertex")),
                (_, None) => issues.push(call.unknown(1, "vertex")),
            },
            _ => issues.push(call.bad(
                "add_edge takes (LOWER_VERTEX, UPPER_VERTEX)".into(),
                "write `add_edge(H1P1V1, H1P2V1);`",
            )),
        }
    }

    fn add_ceiling(&mut self, call: &Call, com: Comments, issues: &mut Vec<Issue>) {
        match (call.ident(0), call.ident(1), call.want(2)) {
            (Some(a), Some(b), true) => match (self.pg_of.get(&a), self.pg_of.get(&b)) {
                (Some(&(pa, _)), Some(&(pb, _))) if pa == pb => {
                    self.phs[pa].ceilings.push((a, b, com))
                }
                (Some(_), Some(_)) => issues.push(call.bad(
                    format!("`{a}` and `{b}` belong to different polyhedra"),
                    "a ceiling association links two polygons of one polyhedron",
                )),
                (None, _) => issues.push(call.unknown(0, "polygon")),
                (_, None) => issues.push(call.unknown(1, "polygon")),
            },
            _ => issues.push(call.bad(
                "add_ceiling takes (FLOOR_PG, CEILING_PG)".into(),
                "write `add_ceiling(H1P1, H1P2);`",
            )),
        }
    }

    fn add_instance(&mut self, call: &Call, com: Comments, issues: &mut Vec<Issue>) {
        let nums: Option<Vec<f64>> = (3..9).map(|k| call.num(k)).collect();
        match (call.string(0), call.ident(2), nums, call.want(9)) {
            (Some(name), Some(ph), Some(n), true) => match self.ph_of.get(&ph) {
                Some(&pi) => {
                    call.check_len(issues, &name, 1);
                    self.instances.push(LInstance {
                        name,
                        class: self.phs[pi].class.clone(),
                        pos: [n[0], n[1], n[2]],
                        pivot: [n[3], n[4]],
                        rot_cw_deg: n[5],
                        comments: com,
                    });
                }
                None => issues.push(call.unknown(2, "polyhedron")),
            },
            _ => issues.push(call.bad(
                "add_instance takes (NAME, LEN, PH, X, Y, Z, PIVOT_X, PIVOT_Y, ROT)".into(),
                "write `add_instance(\"door1\", 5, H2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);`",
            )),
        }
    }
}

fn parse_directive(d: &str) -> Result<(Option<Units>, Option<FrameTransform>), String> {
    let mut units = None;
    let mut frame = None;
    for part in d.split(';').map(str::trim).filter(|p| !p.is_empty()) {
        let words: Vec<&str> = part.split_whitespace().collect();
        match words.as_slice() {
            ["units", u] => units = Some(u.parse::<Units>()?),
            ["vision_to_robot", r, tx, ty, h] => {
                let f = |s: &str| {
                    s.parse::<f64>()
                        .map_err(|_| format!("`{s}` is not a number"))
                };
                let heading_zero = match *h {
                    "plus_x" => HeadingZero::PlusX,
                    "plus_y" => HeadingZero::PlusY,
                    o => return Err(format!("heading zero axis `{o}` is not plus_x or plus_y")),
                };
                frame = Some(FrameTransform {
                    rotation_deg: f(r)?,
                    translation: (f(tx)?, f(ty)?),
                    heading_zero,
                });
            }
            _ => return Err(format!("cannot read directive `{part}`")),
        }
    }
    Ok((units, frame))
}

/// A C comment's text as one or more `//` lines' content.
fn clean_comment(t: &str) -> String {
    t.lines()
        .map(|l| l.trim().trim_start_matches('*').trim())
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("\n")
}

// ------------------------------------------------------------- RON writer ---

fn num(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v }; // no "-0.0"
    format!("{v:?}")
}

fn comment_lines(out: &mut String, indent: &str, lines: &[String]) {
    for l in lines {
        for part in l.lines() {
            let _ = writeln!(out, "{indent}// {part}");
        }
    }
}

fn trailing(out: &mut String, c: &Comments) {
    if !c.trailing.is_empty() {
        let t = c
            .trailing
            .iter()
            .flat_map(|l| l.lines())
            .collect::<Vec<_>>()
            .join(" / ");
        let _ = write!(out, " // {t}");
    }
}

/// Is this polyhedron exactly a prism: a floor and a ceiling with the same
/// outline, an edge from each floor vertex to the one above, one ceiling link?
fn as_prism(p: &LPolyhedron) -> Option<(&LPolygon, &LPolygon)> {
    let [a, b] = p.polygons.as_slice() else {
        return None;
    };
    let (lo, hi) = if a.z <= b.z { (a, b) } else { (b, a) };
    let same = lo.vertices.len() == hi.vertices.len()
        && lo
            .vertices
            .iter()
            .zip(&hi.vertices)
            .all(|(u, v)| u.x == v.x && u.y == v.y);
    let n = lo.vertices.len();
    let pts: Vec<[f64; 2]> = lo.vertices.iter().map(|v| [v.x, v.y]).collect();
    let convex_ok = lo.convex == super::geometry::is_convex(&pts, 1e-12) && hi.convex == lo.convex;
    let edges_ok = p.edges.len() == n
        && (0..n).all(|i| {
            p.edges
                .iter()
                .any(|(l, u, _)| *l == lo.vertices[i].var && *u == hi.vertices[i].var)
        });
    let ceil_ok = p.ceilings.len() == 1 && p.ceilings[0].0 == lo.var && p.ceilings[0].1 == hi.var;
    (lo.floor && !hi.floor && hi.z > lo.z && same && convex_ok && edges_ok && ceil_ok && n >= 3)
        .then_some((lo, hi))
}

fn write_ron(
    name: &str,
    units: Units,
    frame: FrameTransform,
    header: &[String],
    phs: &[LPolyhedron],
    instances: &[LInstance],
    footer: &[String],
) -> String {
    let mut o = String::new();
    comment_lines(&mut o, "", header);
    let _ = writeln!(
        o,
        "// Imported from a legacy C construction file by `modelsight world import-c`."
    );
    let _ = writeln!(
        o,
        "// Instance rotations are counter-clockwise (the legacy file's clockwise angles, negated)."
    );
    let _ = writeln!(o, "World(");
    let _ = writeln!(o, "    name: {},", quote(name));
    let _ = writeln!(o, "    units: {},", units.name());
    let hz = match frame.heading_zero {
        HeadingZero::PlusX => "plus_x",
        HeadingZero::PlusY => "plus_y",
    };
    let _ = writeln!(
        o,
        "    vision_to_robot: (rotation_deg: {}, translation: ({}, {}), heading_zero: {hz}),",
        num(frame.rotation_deg),
        num(frame.translation.0),
        num(frame.translation.1)
    );
    let _ = writeln!(o, "    polyhedra: [");
    for p in phs {
        comment_lines(&mut o, "        ", &p.comments.leading);
        match as_prism(p) {
            Some((lo, hi)) => write_prism(&mut o, p, lo, hi),
            None => write_polyhedron(&mut o, p),
        }
    }
    let _ = writeln!(o, "    ],");
    let _ = writeln!(o, "    instances: [");
    for i in instances {
        write_instance(&mut o, i);
    }
    let _ = writeln!(o, "    ],");
    let _ = writeln!(o, ")");
    comment_lines(&mut o, "", footer);
    o
}

/// A polyhedron that is a plain prism, in the `Prism` shorthand.
fn write_prism(o: &mut String, p: &LPolyhedron, lo: &LPolygon, hi: &LPolygon) {
    // Comments of folded statements move above the prism.
    let mut folded: Vec<String> = Vec::new();
    for c in p
        .polygons
        .iter()
        .flat_map(|g| std::iter::once(&g.comments).chain(g.vertices.iter().map(|v| &v.comments)))
        .chain(p.edges.iter().map(|e| &e.2))
        .chain(p.ceilings.iter().map(|c| &c.2))
    {
        for l in c.all() {
            if !folded.contains(l) {
                folded.push(l.clone());
            }
        }
    }
    comment_lines(o, "        ", &folded);
    let _ = write!(
        o,
        "        Prism(class: {}, fixed: {}, obstacle: {},",
        quote(&p.class),
        p.fixed,
        p.obstacle
    );
    trailing(o, &p.comments);
    let _ = writeln!(o);
    let outline = lo
        .vertices
        .iter()
        .map(|v| format!("({}, {})", num(v.x), num(v.y)))
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(o, "            outline: [{outline}],");
    let _ = writeln!(o, "            bottom: {}, top: {}),", num(lo.z), num(hi.z));
}

/// A polyhedron in full: its polygons, vertical edges and ceilings.
fn write_polyhedron(o: &mut String, p: &LPolyhedron) {
    let _ = write!(
        o,
        "        Polyhedron(class: {}, fixed: {}, obstacle: {},",
        quote(&p.class),
        p.fixed,
        p.obstacle
    );
    trailing(o, &p.comments);
    let _ = writeln!(o);
    let _ = writeln!(o, "            polygons: [");
    for g in &p.polygons {
        comment_lines(o, "                ", &g.comments.leading);
        let role = if g.floor { "floor" } else { "ceiling" };
        let _ = write!(
            o,
            "                Polygon(id: {}, z: {}, role: {role}, convex: {}, vertices: [",
            quote(&g.var),
            num(g.z),
            g.convex
        );
        trailing(o, &g.comments);
        let _ = writeln!(o);
        for v in &g.vertices {
            comment_lines(o, "                    ", &v.comments.leading);
            let _ = write!(
                o,
                "                    ({}, {}, {}),",
                num(v.x),
                num(v.y),
                quote(&v.var)
            );
            trailing(o, &v.comments);
            let _ = writeln!(o);
        }
        let _ = writeln!(o, "                ]),");
    }
    let _ = writeln!(o, "            ],");
    if !p.edges.is_empty() {
        let _ = writeln!(o, "            vertical_edges: [");
        for (a, b, c) in &p.edges {
            comment_lines(o, "                ", &c.leading);
            let _ = write!(o, "                ({}, {}),", quote(a), quote(b));
            trailing(o, c);
            let _ = writeln!(o);
        }
        let _ = writeln!(o, "            ],");
    }
    if !p.ceilings.is_empty() {
        let _ = writeln!(o, "            ceilings: [");
        for (a, b, c) in &p.ceilings {
            comment_lines(o, "                ", &c.leading);
            let _ = write!(o, "                ({}, {}),", quote(a), quote(b));
            trailing(o, c);
            let _ = writeln!(o);
        }
        let _ = writeln!(o, "            ],");
    }
    let _ = writeln!(o, "        ),");
}

/// An instance, its rotation made counter-clockwise.
fn write_instance(o: &mut String, i: &LInstance) {
    comment_lines(o, "        ", &i.comments.leading);
    let mut fields = format!(
        "name: {}, class: {}, position: ({}, {}, {})",
        quote(&i.name),
        quote(&i.class),
        num(i.pos[0]),
        num(i.pos[1]),
        num(i.pos[2])
    );
    if i.pivot != [0.0, 0.0] {
        let _ = write!(
            fields,
            ", pivot: ({}, {})",
            num(i.pivot[0]),
            num(i.pivot[1])
        );
    }
    if i.rot_cw_deg != 0.0 {
        let _ = write!(fields, ", rotation_deg: {}", num(-i.rot_cw_deg));
    }
    let _ = write!(o, "        Instance({fields}),");
    trailing(o, &i.comments);
    let _ = writeln!(o);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::schema::{PolyhedronSpec, WorldFile};

    const DOOR: &str = r#"
/* modelsight: units inch; vision_to_robot -90 0.0 98.0 plus_y */
W = add_world("tiny", 4);
H2 = add_ph("office_door", 11, W, 0, 1);
H2P1 = add_pg(H2, 0.0, 1, 1);
H2P1V1 = add_vertex(H2P1, 0.0, 0.0);
H2P1V2 = add_vertex(H2P1, 1.75, 0.0);
H2P1V3 = add_vertex(H2P1, 1.75, 35.5);
H2P1V4 = add_vertex(H2P1, 0.0, 35.5);
H2P2 = add_pg(H2, 83.5, 0, 1);
H2P2V1 = add_vertex(H2P2, 0.0, 0.0);
H2P2V2 = add_vertex(H2P2, 1.75, 0.0);
H2P2V3 = add_vertex(H2P2, 1.75, 35.5);
H2P2V4 = add_vertex(H2P2, 0.0, 35.5);
add_edge(H2P1V1, H2P2V1); /* link up vert edges of door */
add_edge(H2P1V2, H2P2V2);
add_edge(H2P1V3, H2P2V3);
add_edge(H2P1V4, H2P2V4);
add_ceiling(H2P1, H2P2);
add_instance("door?", 5, H2, 293.8, 415.65, 0.2, 0.0, 35.5, 90.0);
"#;

    fn parse(ron: &str) -> WorldFile {
        crate::config::ron_options().from_str(ron).unwrap()
    }

    #[test]
    fn door_becomes_prism_with_ccw_rotation() {
        let imp = import_c(DOOR, &ImportOptions::default());
        assert!(imp.issues.is_empty(), "{:?}", imp.issues);
        let w = parse(&imp.ron);
        assert_eq!(w.units, Units::Inch);
        assert_eq!(w.vision_to_robot.rotation_deg, -90.0);
        let PolyhedronSpec::Prism(p) = &w.polyhedra[0] else {
            panic!("expected a prism:\n{}", imp.ron)
        };
        assert_eq!((p.bottom, p.top), (0.0, 83.5));
        assert_eq!(w.instances[0].rotation_deg, -90.0);
        assert_eq!(w.instances[0].pivot, (0.0, 35.5));
        assert!(imp.ron.contains("// link up vert edges of door"));
    }

    #[test]
    fn rotated_door_lands_where_the_legacy_code_put_it() {
        // Legacy make_line: ROT_X = cos r LX + sin r LY; ROT_Y = cos r LY - sin r LX.
        let imp = import_c(DOOR, &ImportOptions::default());
        let w = crate::world::World::build(&parse(&imp.ron));
        let inst = &w.instances[0];
        let m = 0.0254;
        for (lx, ly) in [(0.0, 0.0), (1.75, 0.0), (1.75, 35.5), (0.0, 35.5)] {
            let r = 90.0f64.to_radians();
            let (dx, dy) = (lx - 0.0, ly - 35.5);
            let legacy = (
                293.8 + r.cos() * dx + r.sin() * dy,
                415.65 + r.cos() * dy - r.sin() * dx,
            );
            let p = inst.place([lx * m, ly * m], 0.0);
            assert!(
                (p.x / m - legacy.0).abs() < 1e-9 && (p.y / m - legacy.1).abs() < 1e-9,
                "{lx},{ly}"
            );
        }
    }

    #[test]
    fn bad_statements_are_reported_with_their_line() {
        let src = "W = add_world(\"w\", 1);\nH1 = add_ph(\"a\", 1, W, 1, 0);\nthis is not C;\nH1P1 = add_pg(H9, 0.0, 1, 0);\n";
        let imp = import_c(src, &ImportOptions::default());
        let codes: Vec<_> = imp.issues.iter().map(|i| i.code).collect();
        assert_eq!(codes, ["import::unparseable", "import::unknown_name"]);
        let doc = crate::config::Document::from_text("x.h", src);
        let d = doc.locate(imp.issues);
        assert_eq!((d[0].line, d[0].column), (3, 1));
        assert_eq!((d[1].line, d[1].column), (4, 15));
    }
}
