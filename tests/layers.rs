//! The library's modules form layers that only point down (issues 11, 30):
//! a module may use only modules of lower layers. This test reads every path
//! into the crate in the library's code (`crate::a::X`, grouped imports
//! `use crate::{a::X, b::{Y}}`, paths in expressions, `super::` climbing to
//! the crate root; comments, doc examples and strings aside) and fails on any
//! that points sideways or up, naming the file and line, so that a new cycle
//! cannot creep in. The binary's tree (`src/main.rs`, `src/cli/`) sits above
//! every layer and reaches the library by its public paths (`modelsight::`);
//! those must name a module of [`LAYERS`] or an item the crate root
//! re-exports. Inside every top-level module directory, library and CLI
//! alike, the files below `mod.rs` use each other without a cycle
//! ([`sibling_files_do_not_use_each_other_in_a_cycle`]).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Bottom first. A module's layer is its index here; modules of one layer
/// are independent of each other.
///
/// Model subtraction is two branches that meet in `detect`: the image's
/// (a log message or file decoded and checked whole by `input`, then
/// `vision`'s image lines) and the model's (`world` and `camera` at a pose
/// from `frames`, then `view`'s model lines). Neither branch imports the
/// other: `vision` and `view` share a layer, both above `input` and `pixel`,
/// and `record` (reading logs) needs only `input` and `frames`, below both.
const LAYERS: &[&[&str]] = &[
    // Plumbing and conventions every layer may use: bounded reading and
    // image decoding, units, pixel coordinates.
    &["input", "units", "pixel"],
    &["output", "draw", "config"],
    // Poses and frames.
    &["frames"],
    // What the files describe; recorded runs read back (frames and poses
    // from logs).
    &["world", "camera", "record"],
    // The thresholds, in angles and metres, sized in pixels for a camera.
    &["thresholds"],
    // The two branches side by side: the model view (and the renderer, its
    // test and demo tool), and image lines.
    &["view", "vision"],
    // The world's surfaces as SDF and glTF (from the scene).
    &["export"],
    // Where the branches meet: matching, isolation, range and size,
    // avoidance, pose refinement.
    &["detect"],
    // One frame through every stage; loading a scene.
    &["pipeline"],
    // The camera's mounting estimated from the model's lines.
    &["calibrate"],
    // Synthetic recorded runs: scenarios rendered and written as MCAP.
    &["synth"],
    // What runs write.
    &["report"],
    // Obstacles in the world: tracks across frames, their plan, worlds from them.
    &["map"],
    // Recorded runs: the pipeline over MCAP logs, their reports.
    &["run"],
    // Checking files as the `validate` command does.
    &["validate"],
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `text` with comments, string and character literals blanked out (line
/// breaks kept, so line numbers stay), leaving only code.
fn code_only(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |ch: char, out: &mut String| out.push(if ch == '\n' { '\n' } else { ' ' });
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                blank(c[i], &mut out);
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            // Block comments nest.
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(c[i], &mut out);
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && matches!(next, Some('"' | '#'))
            && (i == 0 || !(c[i - 1].is_alphanumeric() || c[i - 1] == '_'))
        {
            // A raw string: r"...", r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (1..=hashes).all(|h| c.get(j + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            for &ch in &c[i..j.min(c.len())] {
                blank(ch, &mut out);
            }
            i = j;
        } else if c[i] == '"' {
            blank(c[i], &mut out);
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    blank(c[i], &mut out);
                    i += 1;
                }
                if i < c.len() {
                    blank(c[i], &mut out);
                    i += 1;
                }
            }
            if i < c.len() {
                blank(c[i], &mut out);
                i += 1;
            }
        } else if c[i] == '\'' {
            // A character literal ('x', '\n', '\u{..}'), or a lifetime.
            let end = if next == Some('\\') {
                (i + 2..c.len()).find(|&j| c[j] == '\'')
            } else if c.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => {
                    for &ch in &c[i..=e] {
                        blank(ch, &mut out);
                    }
                    i = e + 1;
                }
                None => {
                    out.push(c[i]);
                    i += 1;
                }
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    /// `::`
    Path,
    Sym(char),
}

/// The tokens of code (see [`code_only`]), each with its line number.
fn tokens(code: &str) -> Vec<(usize, Tok)> {
    let mut out = Vec::new();
    for (n, line) in code.lines().enumerate() {
        let c: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < c.len() {
            if c[i].is_alphabetic() || c[i] == '_' {
                let s = i;
                while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                    i += 1;
                }
                out.push((n + 1, Tok::Ident(c[s..i].iter().collect())));
            } else if c[i] == ':' && c.get(i + 1) == Some(&':') {
                out.push((n + 1, Tok::Path));
                i += 2;
            } else {
                if !c[i].is_whitespace() {
                    out.push((n + 1, Tok::Sym(c[i])));
                }
                i += 1;
            }
        }
    }
    out
}

/// Which crate a path starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Root {
    /// The crate the file belongs to (`crate::`, `super::` to the top).
    Own,
    /// The library, named from the binary (`modelsight::`).
    Library,
}

/// A path into a crate: where it starts, its first two segments from the
/// crate root (`["vision", "edges"]`), and its line.
#[derive(Debug, Clone, PartialEq)]
struct Use {
    line: usize,
    root: Root,
    segments: Vec<String>,
}

/// Read a path after its prefix at `toks[*i]`: segments, `{ groups }`
/// (each item a path of its own), `*`. Pushes one [`Use`] per path, cut to
/// two segments.
fn read_path(
    toks: &[(usize, Tok)],
    i: &mut usize,
    root: Root,
    prefix: Vec<String>,
    out: &mut Vec<Use>,
) {
    let mut segments = prefix;
    let mut line = toks.get(*i).map_or(0, |t| t.0);
    loop {
        match toks.get(*i) {
            Some((l, Tok::Ident(name))) => {
                if name != "self" {
                    if segments.len() < 2 {
                        line = *l;
                    }
                    segments.push(name.clone());
                }
                *i += 1;
                if toks.get(*i).map(|t| &t.1) == Some(&Tok::Path) {
                    *i += 1;
                    continue;
                }
                break;
            }
            Some((_, Tok::Sym('{'))) => {
                *i += 1;
                loop {
                    read_path(toks, i, root, segments.clone(), out);
                    // Skip the rest of the item (`as name`) to its `,` or `}`.
                    let mut depth = 0;
                    while let Some((_, t)) = toks.get(*i) {
                        match t {
                            Tok::Sym('{') => depth += 1,
                            Tok::Sym('}') if depth == 0 => break,
                            Tok::Sym('}') => depth -= 1,
                            Tok::Sym(',') if depth == 0 => break,
                            _ => {}
                        }
                        *i += 1;
                    }
                    match toks.get(*i) {
                        Some((_, Tok::Sym(','))) => {
                            *i += 1;
                            if toks.get(*i).map(|t| &t.1) == Some(&Tok::Sym('}')) {
                                *i += 1;
                                return;
                            }
                        }
                        Some(_) => {
                            *i += 1;
                            return;
                        }
                        None => return,
                    }
                }
            }
            _ => break,
        }
    }
    if !segments.is_empty() {
        segments.truncate(2);
        out.push(Use {
            line,
            root,
            segments,
        });
    }
}

/// Every path into a crate in `text`, the code of a file whose module is
/// `module` (`["world", "sonar"]` for src/world/sonar/mod.rs, `[]` for the
/// crate root). `binary`: the file is the binary's, so `modelsight::` names
/// the library. Inline modules (`mod tests { use super::*; }`) are followed,
/// so `super::` climbs from where it is written.
fn uses(text: &str, module: &[String], binary: bool) -> Vec<Use> {
    let toks = tokens(&code_only(text));
    let mut out = Vec::new();
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    while i < toks.len() {
        let after_path = i > 0 && toks[i - 1].1 == Tok::Path;
        let starts_path = toks.get(i + 1).map(|t| &t.1) == Some(&Tok::Path);
        match &toks[i].1 {
            Tok::Ident(k) if k == "mod" => {
                if let (Some((_, Tok::Ident(name))), Some((_, Tok::Sym('{')))) =
                    (toks.get(i + 1), toks.get(i + 2))
                {
                    inline.push((name.clone(), depth));
                    depth += 1;
                    i += 3;
                    continue;
                }
            }
            Tok::Sym('{') => depth += 1,
            Tok::Sym('}') => {
                depth = depth.saturating_sub(1);
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
            }
            Tok::Ident(k) if k == "crate" && starts_path && !after_path => {
                i += 2;
                read_path(&toks, &mut i, Root::Own, Vec::new(), &mut out);
                continue;
            }
            Tok::Ident(k) if k == "modelsight" && binary && starts_path && !after_path => {
                i += 2;
                read_path(&toks, &mut i, Root::Library, Vec::new(), &mut out);
                continue;
            }
            Tok::Ident(k) if k == "super" && starts_path && !after_path => {
                let mut here: Vec<String> = module
                    .iter()
                    .cloned()
                    .chain(inline.iter().map(|(n, _)| n.clone()))
                    .collect();
                while toks.get(i).map(|t| &t.1) == Some(&Tok::Ident("super".into()))
                    && toks.get(i + 1).map(|t| &t.1) == Some(&Tok::Path)
                {
                    here.pop();
                    i += 2;
                }
                read_path(&toks, &mut i, Root::Own, here, &mut out);
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// The module path of a file below `src/`: `world/sonar/write.rs` is
/// `["world", "sonar", "write"]`, `world/mod.rs` `["world"]`, `lib.rs` `[]`.
fn module_of(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_string());
    }
    parts
}

fn is_binary(rel: &Path) -> bool {
    rel == Path::new("main.rs") || rel.starts_with("cli")
}

/// Every file below `src/`: its path from there and its text.
fn sources() -> Vec<(PathBuf, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    files
        .into_iter()
        .map(|f| {
            let text = std::fs::read_to_string(&f).unwrap();
            (f.strip_prefix(&src).unwrap().to_path_buf(), text)
        })
        .collect()
}

/// The names the crate root re-exports (`pub use a::{X, Y};` in lib.rs).
fn root_exports(lib: &str) -> BTreeSet<String> {
    let code = code_only(lib);
    let mut names = BTreeSet::new();
    let mut rest = code.as_str();
    while let Some(i) = rest.find("pub use ") {
        let end = rest[i..].find(';').map_or(rest.len(), |e| i + e);
        for (_, t) in tokens(&rest[i + "pub use ".len()..end]) {
            if let Tok::Ident(n) = t {
                names.insert(n);
            }
        }
        rest = &rest[end..];
    }
    names
}

/// What is wrong with the layering of these files: paths that point up or
/// sideways, and modules in no layer.
fn layering_errors(files: &[(PathBuf, String)], exports: &BTreeSet<String>) -> Vec<String> {
    let mut wrong = Vec::new();
    for (rel, text) in files {
        let module = module_of(rel);
        let binary = is_binary(rel);
        let top = module.first().cloned().unwrap_or_default();
        let from = if binary {
            // The binary's tree is above every layer.
            Some(LAYERS.len())
        } else if top.is_empty() {
            // The crate root declares and re-exports every module.
            None
        } else {
            match layer(&top) {
                Some(l) => Some(l),
                None => {
                    wrong.push(format!(
                        "src/{}: module `{top}` is in no layer",
                        rel.display()
                    ));
                    continue;
                }
            }
        };
        for u in uses(text, &module, binary) {
            let to = &u.segments[0];
            let at = format!("src/{}:{}", rel.display(), u.line);
            match (binary, u.root) {
                // The binary's own paths (`crate::cli::...`) stay in its tree.
                (true, Root::Own) => {
                    if to != "cli" {
                        wrong.push(format!("{at}: `crate::{to}` is not in the binary's tree"));
                    }
                }
                (true, Root::Library) => {
                    if layer(to).is_none() && !exports.contains(to) {
                        wrong.push(format!(
                            "{at}: `modelsight::{to}` is neither a module in a layer nor a re-export of the crate root"
                        ));
                    }
                }
                (false, _) => {
                    let Some(from) = from else { continue };
                    if *to == top {
                        continue;
                    }
                    match layer(to) {
                        Some(l) if l < from => {}
                        Some(_) => {
                            wrong.push(format!("{at}: `{top}` uses `{to}`, which is not below it"))
                        }
                        None => wrong.push(format!("{at}: `crate::{to}` is in no layer")),
                    }
                }
            }
        }
    }
    wrong
}

#[test]
fn modules_only_use_lower_layers() {
    let files = sources();
    let lib = &files
        .iter()
        .find(|(r, _)| r == Path::new("lib.rs"))
        .unwrap()
        .1;
    let wrong = layering_errors(&files, &root_exports(lib));
    assert!(
        wrong.is_empty(),
        "layers that point up or sideways (or modules to add to LAYERS):\n{}",
        wrong.join("\n")
    );
}

#[test]
fn every_module_is_in_one_layer() {
    let all: Vec<&str> = LAYERS.iter().flat_map(|l| l.iter().copied()).collect();
    let unique: BTreeSet<&str> = all.iter().copied().collect();
    assert_eq!(all.len(), unique.len(), "a module is in two layers");
    for (rel, _) in sources() {
        let module = module_of(&rel);
        if let Some(top) = module.first().filter(|_| !is_binary(&rel)) {
            assert!(
                layer(top).is_some(),
                "src/{}: `{top}` is in no layer",
                rel.display()
            );
        }
    }
}

/// Modules whose files still use each other in a cycle, each waiting for
/// its own change: none now. Add an entry only with the change that will
/// remove it; the test holds every other module. (What the files of `run`,
/// `map` and `detect` share has a file of its own: `run/spec.rs`,
/// `run/sink.rs`, `run/logs.rs`, `run/merge_error.rs`,
/// `run/page_material.rs`, `run/scan.rs`'s `InputFile`, `map/track.rs`,
/// and `detect/profile.rs`'s `Rows`, which `isolate` and `base` both read.)
const CYCLES_PENDING: &[&str] = &[];

/// The edges between the files below `mod.rs` of every module directory:
/// `dir -> file -> files it uses`. A file uses a sibling when one of its
/// paths (`super::x::..`, `crate::top::x::..`) names it.
fn sibling_edges(
    files: &[(PathBuf, String)],
) -> BTreeMap<Vec<String>, BTreeMap<String, BTreeSet<String>>> {
    let mut children: BTreeMap<Vec<String>, BTreeSet<String>> = BTreeMap::new();
    for (rel, _) in files {
        let mut m = module_of(rel);
        if is_binary(rel) {
            m.insert(0, "<bin>".into());
        }
        if rel.file_name().is_some_and(|f| f != "mod.rs") && m.len() >= 2 {
            let name = m.pop().unwrap();
            children.entry(m).or_default().insert(name);
        }
    }
    let mut edges: BTreeMap<Vec<String>, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for (rel, text) in files {
        let binary = is_binary(rel);
        let module = module_of(rel);
        if module.len() != 2 || rel.file_name().is_some_and(|f| f == "mod.rs") {
            continue;
        }
        let key = if binary {
            vec!["<bin>".to_string(), module[0].clone()]
        } else {
            vec![module[0].clone()]
        };
        let Some(siblings) = children.get(&key) else {
            continue;
        };
        for u in uses(text, &module, binary) {
            if u.root == Root::Own
                && u.segments.len() == 2
                && u.segments[0] == module[0]
                && u.segments[1] != module[1]
                && siblings.contains(&u.segments[1])
            {
                edges
                    .entry(key.clone())
                    .or_default()
                    .entry(module[1].clone())
                    .or_default()
                    .insert(u.segments[1].clone());
            }
        }
    }
    edges
}

/// A cycle in `graph`, as the files on it, if there is one.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == n) {
            return Some(path[i..].to_vec());
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|n| visit(n, graph, &mut Vec::new(), &mut done))
}

#[test]
fn sibling_files_do_not_use_each_other_in_a_cycle() {
    let mut cycles = Vec::new();
    for (dir, graph) in sibling_edges(&sources()) {
        if CYCLES_PENDING.contains(&dir.join("/").as_str()) {
            continue;
        }
        if let Some(c) = find_cycle(&graph) {
            let dir = dir.join("/").replace("<bin>/", "");
            cycles.push(format!("src/{dir}: {} -> {}", c.join(" -> "), c[0]));
        }
    }
    assert!(
        cycles.is_empty(),
        "files of one module that use each other in a cycle (move what they share to a file of its own):\n{}",
        cycles.join("\n")
    );
}

/// Modules whose `mod.rs` shares nothing with the files below it: those
/// files use each other (without a cycle), never an item of `mod.rs`, so
/// no arrow inside the module runs back up to it (`run/mod.rs` is the
/// orchestrator; what its files share is in `run/spec.rs`, `run/sink.rs`,
/// `run/logs.rs`).
const MOD_RS_ABOVE_ITS_FILES: &[&str] = &["run"];

#[test]
fn files_below_mod_rs_use_none_of_its_items() {
    let files = sources();
    let mut below: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (rel, _) in &files {
        let m = module_of(rel);
        if !is_binary(rel) && m.len() >= 2 && MOD_RS_ABOVE_ITS_FILES.contains(&m[0].as_str()) {
            below.entry(m[0].clone()).or_default().insert(m[1].clone());
        }
    }
    let mut up = Vec::new();
    for (rel, text) in &files {
        let module = module_of(rel);
        if is_binary(rel) || module.len() != 2 || rel.file_name().is_some_and(|f| f == "mod.rs") {
            continue;
        }
        let Some(siblings) = below.get(&module[0]) else {
            continue;
        };
        for u in uses(text, &module, false) {
            if u.root == Root::Own
                && u.segments.len() >= 2
                && u.segments[0] == module[0]
                && !siblings.contains(&u.segments[1])
            {
                up.push(format!(
                    "src/{}:{}: {}",
                    rel.display(),
                    u.line,
                    u.segments.join("::")
                ));
            }
        }
    }
    assert!(
        up.is_empty(),
        "files that use an item of their mod.rs (move it to a file of its own):\n{}",
        up.join("\n")
    );
}

fn segs(s: &[&str]) -> Vec<String> {
    s.iter().map(|x| x.to_string()).collect()
}

fn found(text: &str, module: &[&str], binary: bool) -> Vec<(usize, Root, Vec<String>)> {
    uses(text, &segs(module), binary)
        .into_iter()
        .map(|u| (u.line, u.root, u.segments))
        .collect()
}

#[test]
fn the_scanner_sees_paths_and_skips_comments_and_strings() {
    let text = "use crate::view::Pixel;\n// crate::report in a comment\nlet x = crate::detect::a(); // crate::cli\n/// [`crate::pipeline`]\nlet s = \"crate::run\"; let c = '\"'; let r = r#\"crate::map\"#;\n/* crate::a /* crate::b */ */ crate::units::M\n";
    assert_eq!(
        found(text, &["vision"], false),
        vec![
            (1, Root::Own, segs(&["view", "Pixel"])),
            (3, Root::Own, segs(&["detect", "a"])),
            (6, Root::Own, segs(&["units", "M"])),
        ]
    );
}

#[test]
fn the_scanner_reads_grouped_imports() {
    let text = "use crate::{a::X, b::{Y, Z as W}, c,\n    d::{self, e::F},\n};\nuse crate::run::{html::{page}, report::R};\n";
    assert_eq!(
        found(text, &["vision"], false),
        vec![
            (1, Root::Own, segs(&["a", "X"])),
            (1, Root::Own, segs(&["b", "Y"])),
            (1, Root::Own, segs(&["b", "Z"])),
            (1, Root::Own, segs(&["c"])),
            (2, Root::Own, segs(&["d"])),
            (2, Root::Own, segs(&["d", "e"])),
            (4, Root::Own, segs(&["run", "html"])),
            (4, Root::Own, segs(&["run", "report"])),
        ]
    );
}

#[test]
fn the_scanner_climbs_super_from_where_it_is_written() {
    // In src/record/ros2.rs: `super::` is record; in its inline tests
    // module it is ros2 itself; two steps from record reach the root.
    let text = "use super::message::A;\nfn f() { super::super::vision::decode(); }\nmod tests {\n    use super::*;\n    use super::super::pixels::B;\n}\nuse super::{foxglove, layout::C};\n";
    assert_eq!(
        found(text, &["record", "ros2"], false),
        vec![
            (1, Root::Own, segs(&["record", "message"])),
            (2, Root::Own, segs(&["vision", "decode"])),
            (4, Root::Own, segs(&["record", "ros2"])),
            (5, Root::Own, segs(&["record", "pixels"])),
            (7, Root::Own, segs(&["record", "foxglove"])),
            (7, Root::Own, segs(&["record", "layout"])),
        ]
    );
}

#[test]
fn the_binary_reaches_the_library_by_name() {
    let text = "use modelsight::{run::Args, Camera};\nlet c = crate::cli::usage();\n$crate::cli::write_stdout(x);\n";
    assert_eq!(
        found(text, &["cli", "run"], true),
        vec![
            (1, Root::Library, segs(&["run", "Args"])),
            (1, Root::Library, segs(&["Camera"])),
            (2, Root::Own, segs(&["cli", "usage"])),
            (3, Root::Own, segs(&["cli", "write_stdout"])),
        ]
    );
}

/// The check itself, on made-up files: a wrong-way import in a group, in an
/// expression and through `super::` is found; the right way passes.
#[test]
fn wrong_way_imports_fail() {
    let exports: BTreeSet<String> = ["Camera".to_string()].into();
    let file = |p: &str, t: &str| (PathBuf::from(p), t.to_string());
    let good = [
        file(
            "vision/edges.rs",
            "use crate::{pixel::Pixel, input::load_rgb};",
        ),
        file(
            "record/ros2.rs",
            "fn f() { crate::input::decode_rgb(b, f, None) }",
        ),
        file("cli/detect.rs", "use modelsight::{detect::detect, Camera};"),
    ];
    assert_eq!(layering_errors(&good, &exports), Vec::<String>::new());
    let bad = [
        file(
            "vision/edges.rs",
            "use crate::{pixel::Pixel, view::ModelLine};",
        ),
        file(
            "record/ros2.rs",
            "fn f() {\n    crate::vision::decode_rgb(b, f, None)\n}",
        ),
        file("view/mod.rs", "mod tests { use super::super::vision::X; }"),
        file(
            "cli/detect.rs",
            "use modelsight::{Nothing, detect::detect};",
        ),
    ];
    assert_eq!(
        layering_errors(&bad, &exports),
        vec![
            "src/vision/edges.rs:1: `vision` uses `view`, which is not below it",
            "src/record/ros2.rs:2: `record` uses `vision`, which is not below it",
            "src/view/mod.rs:1: `view` uses `vision`, which is not below it",
            "src/cli/detect.rs:1: `modelsight::Nothing` is neither a module in a layer nor a re-export of the crate root",
        ]
    );
}

#[test]
fn a_cycle_between_sibling_files_is_found() {
    let file = |p: &str, t: &str| (PathBuf::from(p), t.to_string());
    let files = [
        file("record/mod.rs", "mod message; mod ros2; mod decoded;"),
        file("record/message.rs", "use super::{ros2, decoded::D};"),
        file("record/ros2.rs", "use crate::record::message::planar_pose;"),
        file("record/decoded.rs", ""),
    ];
    let edges = sibling_edges(&files);
    let graph = &edges[&segs(&["record"])];
    assert_eq!(find_cycle(graph), Some(segs(&["message", "ros2"])));
    let files = [
        file("record/message.rs", "use super::{ros2, decoded::D};"),
        file("record/ros2.rs", "use super::decoded::planar_pose;"),
        file("record/decoded.rs", ""),
    ];
    assert_eq!(find_cycle(&sibling_edges(&files)[&segs(&["record"])]), None);
}
