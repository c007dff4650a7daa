//! The library's modules form layers that only point down (issue 11): a
//! module may use only modules of lower layers. This test reads every
//! `crate::` path in the library's code (comments and doc links aside) and
//! fails on any that points sideways or up, naming the file and line, so
//! that a new cycle cannot creep in.

use std::path::Path;

/// Bottom first. A module's layer is its index here.
const LAYERS: &[&[&str]] = &[
    // Plumbing and conventions every layer may use.
    &["input", "units", "pixel"],
    &["output", "draw", "config"],
    // Poses and frames.
    &["frames"],
    // What the files describe.
    &["world", "camera"],
    // The thresholds, in angles and metres, sized in pixels for a camera.
    &["thresholds"],
    // The model view (and the renderer, its test and demo tool).
    &["view"],
    // The world's surfaces as SDF and glTF (from the scene).
    &["export"],
    // Image lines.
    &["vision"],
    // Recorded runs read back (frames and poses from logs).
    &["record"],
    // Matching, isolation, range and size, avoidance, pose refinement.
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

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `(line number, module)` of every `crate::module` in code (not comments).
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        };
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push((n + 1, name));
            }
            rest = after;
        }
    }
    out
}

#[test]
fn modules_only_use_lower_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut wrong = Vec::new();
    let mut unknown = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        // The binary and the crate root sit above every layer.
        if matches!(top.as_str(), "main" | "lib" | "cli") {
            continue;
        }
        let Some(from) = layer(&top) else {
            unknown.push(format!("{}: module `{top}` is in no layer", rel.display()));
            continue;
        };
        let text = std::fs::read_to_string(f).unwrap();
        for (line, to) in crate_paths(&text) {
            if to == top {
                continue;
            }
            match layer(&to) {
                Some(l) if l < from => {}
                Some(_) => wrong.push(format!(
                    "src/{}:{line}: `{top}` uses `{to}`, which is not below it",
                    rel.display()
                )),
                None => unknown.push(format!(
                    "src/{}:{line}: `crate::{to}` is in no layer",
                    rel.display()
                )),
            }
        }
    }
    assert!(
        unknown.is_empty(),
        "add these to LAYERS:\n{}",
        unknown.join("\n")
    );
    assert!(
        wrong.is_empty(),
        "layers that point up or sideways:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_scanner_sees_paths_and_skips_comments() {
    let text = "use crate::view::Pixel;\n// crate::report in a comment\nlet x = crate::detect::a(); // crate::cli\n/// [`crate::pipeline`]\n";
    let found: Vec<(usize, String)> = crate_paths(text);
    assert_eq!(
        found,
        vec![(1, "view".to_string()), (3, "detect".to_string())]
    );
}
