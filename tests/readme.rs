//! The documentation's examples are real, so README.md and docs/*.md cannot
//! drift from the code:
//! - every RON block validates with no errors (and the thresholds example is
//!   the shipped profile);
//! - every shell block (```` ```sh ````, ```` ```bash ````) runs with bash and
//!   succeeds, and every ```` ```console ```` block's `$ ` commands print
//!   what the block shows;
//! - every relative link points at a file that exists, and every `#anchor`
//!   at a heading of its page.
//!
//! Commands run in a scratch copy of the bundled data (`runs/`, `worlds/`,
//! `cameras/`), one directory per page, blocks in page order, with
//! `modelsight` the binary this test was built with; `cargo run [--release]
//! -- ARGS` runs it too. `scripts/test` and `cargo test` are the suite
//! itself and are not run from inside it. A block the test must not run
//! says why in an HTML comment on the line before it:
//! `<!-- docs-test: skip: REASON -->`; `<!-- docs-test: env NAME=VALUE ... -->`
//! sets variables for the block (a batch system's, for instance), and
//! `<!-- docs-test: exit N -->` expects the block to end with exit code N (a
//! command whose exit code is its answer). Every block names its language,
//! so that no command hides in an untagged one (`text` for what is neither
//! data nor a command).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use modelsight::config::Document;
use modelsight::validate::validate_document;

/// A fenced block of a page.
struct Block {
    page: String,
    /// 1-based line of the opening fence.
    line: usize,
    /// The fence's info string: `ron`, `sh`, `console`, ...
    lang: String,
    text: String,
    /// The `docs-test:` comment on the line before, if any.
    directive: Option<String>,
}

impl Block {
    fn at(&self) -> String {
        format!("{}:{}", self.page, self.line)
    }
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every page under docs/, by path from the repository root.
fn pages() -> Vec<String> {
    let mut pages = vec!["README.md".to_string()];
    let mut docs: Vec<String> = std::fs::read_dir(root().join("docs"))
        .expect("docs/ exists")
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    docs.sort();
    pages.extend(docs);
    pages
}

fn read(page: &str) -> String {
    std::fs::read_to_string(root().join(page)).unwrap_or_else(|e| panic!("{page}: {e}"))
}

fn blocks(page: &str) -> Vec<Block> {
    let text = read(page);
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let Some(info) = lines[i].strip_prefix("```") else {
            i += 1;
            continue;
        };
        let start = i;
        let lang = info.trim().to_string();
        let mut body = Vec::new();
        i += 1;
        while i < lines.len() && !lines[i].starts_with("```") {
            body.push(lines[i]);
            i += 1;
        }
        assert!(i < lines.len(), "{page}:{}: unclosed block", start + 1);
        let directive = start
            .checked_sub(1)
            .map(|p| lines[p].trim())
            .and_then(|l| l.strip_prefix("<!-- docs-test:"))
            .map(|l| {
                l.strip_suffix("-->")
                    .unwrap_or_else(|| panic!("{page}:{start}: unclosed docs-test comment"))
                    .trim()
                    .to_string()
            });
        out.push(Block {
            page: page.to_string(),
            line: start + 1,
            lang,
            text: body.join("\n") + "\n",
            directive,
        });
        i += 1;
    }
    out
}

#[test]
fn ron_examples_validate() {
    let all: Vec<Block> = pages()
        .iter()
        .flat_map(|p| blocks(p))
        .filter(|b| b.lang == "ron")
        .collect();
    let mut kinds = Vec::new();
    for b in &all {
        let doc = Document::from_text(b.at(), b.text.clone());
        let r = validate_document(&doc, Path::new("."));
        let msgs: Vec<_> = r
            .diagnostics
            .iter()
            .map(|d| format!("{}:{} {} {}", d.line, d.column, d.code, d.message))
            .collect();
        assert_eq!(r.errors(), 0, "{} has errors: {msgs:#?}", b.at());
        kinds.push(r.kind.map(|k| k.name()));
    }
    for k in ["world", "camera", "thresholds"] {
        assert!(kinds.contains(&Some(k)), "the docs show no {k} example");
    }
    // The thresholds example is the shipped profile, value for value (as
    // written: angles and metres, before any camera sizes them in pixels).
    let shipped = modelsight::thresholds::Thresholds::shipped_file();
    let shown: Vec<modelsight::thresholds::Thresholds> = all
        .iter()
        .filter(|b| b.text.trim_start().starts_with("Thresholds("))
        .map(|b| modelsight::config::ron_options().from_str(&b.text).unwrap())
        .collect();
    assert_eq!(shown.len(), 1);
    assert_eq!(
        shown[0], shipped,
        "the docs' thresholds differ from the shipped profile"
    );
}

/// Defined before every block: `cargo run` runs the binary under test, and
/// the suite's own commands are not run from inside it.
const PRELUDE: &str = r#"
cargo() {
    if [ "${1-}" = run ]; then
        shift
        while [ $# -gt 0 ] && [ "$1" != -- ]; do
            case $1 in
            --release | --quiet | -q | --locked) shift ;;
            *) echo "docs test: 'cargo run $1' is not understood" >&2; return 97 ;;
            esac
        done
        [ $# -gt 0 ] && shift
        modelsight "$@"
    elif [ "${1-}" = test ]; then
        echo "docs test: not run from inside the suite: cargo $*" >&2
    else
        echo "docs test: 'cargo $*' is not run here: mark the block <!-- docs-test: skip: REASON -->" >&2
        return 97
    fi
}
scripts/test() { echo "docs test: not run from inside the suite: scripts/test $*" >&2; }
"#;

/// A page's scratch directory, with a fresh copy of the bundled data and
/// `bin/modelsight`.
fn scratch(page: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("docs")
        .join(page.replace('/', "_"));
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(dir.join("bin")).unwrap();
    for data in ["runs", "worlds", "cameras"] {
        let st = Command::new("cp")
            .arg("-R")
            .arg(root().join(data))
            .arg(&dir)
            .status()
            .unwrap();
        assert!(st.success(), "copying {data}");
    }
    std::os::unix::fs::symlink(env!("CARGO_BIN_EXE_modelsight"), dir.join("bin/modelsight"))
        .unwrap();
    dir
}

/// Runs `script` with bash in `dir`, `modelsight` first on the PATH.
fn bash(dir: &Path, env: &[(String, String)], script: &str) -> std::process::Output {
    let path = format!(
        "{}:{}",
        dir.join("bin").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new("bash")
        .arg("-c")
        .arg(format!("{PRELUDE}\nset -euo pipefail\n{script}"))
        .current_dir(dir)
        .env("PATH", path)
        .env("NO_COLOR", "1")
        .envs(env.iter().map(|(k, v)| (k, v)))
        .output()
        .expect("bash runs")
}

/// Every shell and console block of `page`, in order; the failures.
fn run_page(page: &str) -> Vec<String> {
    let runnable: Vec<Block> = blocks(page)
        .into_iter()
        .filter(|b| matches!(b.lang.as_str(), "sh" | "bash" | "console"))
        .collect();
    let mut failures = Vec::new();
    if runnable.is_empty() {
        return failures;
    }
    let dir = scratch(page);
    for b in &runnable {
        let mut env = Vec::new();
        let mut exit = 0;
        match b.directive.as_deref() {
            Some(d) if d.starts_with("skip:") => {
                assert!(
                    d["skip:".len()..].trim().len() > 10,
                    "{}: a skipped block says why",
                    b.at()
                );
                continue;
            }
            Some(d) if d.starts_with("env ") => {
                for kv in d["env ".len()..].split_whitespace() {
                    let (k, v) = kv
                        .split_once('=')
                        .unwrap_or_else(|| panic!("{}: env NAME=VALUE", b.at()));
                    env.push((k.to_string(), v.to_string()));
                }
            }
            Some(d) if d.starts_with("exit ") => {
                exit = d["exit ".len()..]
                    .trim()
                    .parse()
                    .unwrap_or_else(|_| panic!("{}: exit N", b.at()));
            }
            Some(d) => panic!("{}: unknown docs-test comment {d:?}", b.at()),
            None => {}
        }
        if b.lang == "console" {
            failures.extend(run_console(&dir, &env, b));
            continue;
        }
        let started = std::time::Instant::now();
        let out = bash(&dir, &env, &b.text);
        eprintln!("{}: {:.1} s", b.at(), started.elapsed().as_secs_f64());
        if out.status.code() != Some(exit) {
            failures.push(format!(
                "{}: the block ended with {}, not exit code {exit}:\n{}\n{}{}",
                b.at(),
                out.status,
                b.text,
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
    }
    failures
}

/// A console block: `$ COMMAND` lines (a trailing `\` continues one), each
/// followed by exactly what it prints on standard output.
fn run_console(dir: &Path, env: &[(String, String)], b: &Block) -> Vec<String> {
    let mut steps: Vec<(String, String)> = Vec::new();
    let mut continued = false;
    for line in b.text.lines() {
        if let Some(cmd) = line.strip_prefix("$ ") {
            steps.push((cmd.to_string(), String::new()));
        } else if continued {
            let last = steps.last_mut().unwrap();
            last.0.push('\n');
            last.0.push_str(line);
        } else {
            let last = steps
                .last_mut()
                .unwrap_or_else(|| panic!("{}: output before any `$ ` command", b.at()));
            last.1.push_str(line);
            last.1.push('\n');
        }
        continued = line.ends_with('\\');
    }
    let mut failures = Vec::new();
    for (cmd, want) in steps {
        let out = bash(dir, env, &cmd);
        let got = String::from_utf8_lossy(&out.stdout);
        if !out.status.success() || got != want {
            failures.push(format!(
                "{}: `{cmd}` ({}) printed\n{got}instead of\n{want}{}",
                b.at(),
                out.status,
                String::from_utf8_lossy(&out.stderr)
            ));
        }
    }
    failures
}

#[test]
fn every_block_names_its_language() {
    let untagged: Vec<String> = pages()
        .iter()
        .flat_map(|p| blocks(p))
        .filter(|b| b.lang.is_empty())
        .map(|b| b.at())
        .collect();
    assert!(
        untagged.is_empty(),
        "blocks without a language (```sh to run, ```text for neither data nor a command): {untagged:?}"
    );
}

#[test]
fn shell_examples_run() {
    // Pages in parallel (both cores), their blocks in order.
    let failures: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = pages()
            .into_iter()
            .map(|p| s.spawn(move || run_page(&p)))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// GitHub's anchor of a heading: lower case, punctuation but `-` and `_`
/// dropped, spaces as `-`.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a page's headings (outside code blocks).
fn anchors(page: &str) -> Vec<String> {
    let mut inside = false;
    let mut out = Vec::new();
    for line in read(page).lines() {
        if line.starts_with("```") {
            inside = !inside;
        } else if !inside && line.starts_with('#') {
            out.push(anchor(line.trim_start_matches('#')));
        }
    }
    out
}

/// `a/../b` as `b`: a path within the repository, without going to the disk.
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            std::path::Component::ParentDir if out.file_name().is_some() => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}

#[test]
fn links_point_at_files_and_headings_that_exist() {
    let mut broken = Vec::new();
    let mut linked: BTreeMap<String, usize> = BTreeMap::new();
    for page in pages() {
        let text = read(&page);
        let base = Path::new(&page).parent().unwrap().to_path_buf();
        let mut inside = false;
        for (n, line) in text.lines().enumerate() {
            if line.starts_with("```") {
                inside = !inside;
            }
            if inside {
                continue;
            }
            for part in line.split("](").skip(1) {
                let Some(target) = part.split(')').next() else {
                    continue;
                };
                if target.contains("://") || target.starts_with("mailto:") {
                    continue;
                }
                let (file, frag) = match target.split_once('#') {
                    Some((f, a)) => (f, Some(a)),
                    None => (target, None),
                };
                let file_path = if file.is_empty() {
                    PathBuf::from(&page)
                } else {
                    normalize(&base.join(file))
                };
                let at = format!("{page}:{}", n + 1);
                if !root().join(&file_path).exists() {
                    broken.push(format!("{at}: {target}: no such file"));
                    continue;
                }
                *linked
                    .entry(file_path.to_string_lossy().into_owned())
                    .or_default() += 1;
                if let Some(a) = frag {
                    let p = file_path.to_string_lossy().into_owned();
                    if p.ends_with(".md") && !anchors(&p).iter().any(|h| h == a) {
                        broken.push(format!("{at}: {target}: no heading #{a} in {p}"));
                    }
                }
            }
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
    // Every page is reachable from somewhere.
    for page in pages().iter().skip(1) {
        assert!(linked.contains_key(page), "nothing links to {page}");
    }
}

/// CI runs exactly the README's test command: the second line of its first
/// block, word for word, as a command of `.ci/run`.
#[test]
fn ci_runs_the_readmes_test_command() {
    let first = blocks("README.md")
        .into_iter()
        .find(|b| b.lang == "sh")
        .expect("README.md opens with a sh block of its two commands");
    let commands: Vec<&str> = first
        .text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .collect();
    assert_eq!(
        commands.len(),
        2,
        "{}: two commands: {commands:?}",
        first.at()
    );
    let ci = read(".ci/run");
    assert!(
        ci.lines().any(|l| l.trim() == commands[1]),
        ".ci/run does not run the README's test command `{}` as it stands",
        commands[1]
    );
}
