//! The `modelsight` binary: `validate` exit codes and output formats,
//! `world info` against counts taken from the legacy source, `--help` everywhere.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The binary, run from the repository root so relative paths read as a user types them.
fn modelsight() -> Command {
    let mut c = Command::cargo_bin("modelsight").unwrap();
    c.current_dir(root()).env("NO_COLOR", "1");
    c
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = modelsight().args(args).output().unwrap();
    (
        out.status.code().expect("exited normally"),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// 1-based (line, column) just after marker `/*@tag*/` (see tests/validate.rs).
fn marker(text: &str, tag: &str) -> (usize, usize) {
    let m = format!("/*@{tag}*/");
    let at = text.find(&m).unwrap() + m.len();
    let before = &text[..at];
    (
        before.matches('\n').count() + 1,
        before.rsplit('\n').next().unwrap().chars().count() + 1,
    )
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap()
}

/// Every `*.ron` directly under `dir` (relative to the root), sorted.
fn ron_files(dir: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .map(|p| format!("{dir}/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    v.sort();
    v
}

// ------------------------------------------------------------ exit codes ---

#[test]
fn validate_exit_0_for_valid_files_and_files_with_only_warnings() {
    for f in [
        "tests/data/valid/world.ron",
        "tests/data/broken/warn-unused-class.ron",
        "tests/data/broken/warn-stacked-instances.ron",
    ] {
        let (code, stdout, _) = run(&["validate", f]);
        assert_eq!(code, 0, "{f}");
        assert!(
            stdout.starts_with(&format!("ok   {f}: ")),
            "one summary line: {stdout}"
        );
        assert_eq!(stdout.lines().count(), 1);
    }
}

#[test]
fn validate_exit_1_for_any_error() {
    for f in [
        "tests/data/broken/edge-downward.ron",
        "tests/data/broken/not-utf8.ron",
        "tests/data/broken/no-such-file.ron",
    ] {
        let (code, stdout, _) = run(&["validate", f]);
        assert_eq!(code, 1, "{f}");
        assert!(stdout.starts_with(&format!("FAIL {f}: ")), "{stdout}");
    }
    // one bad file among good ones still fails, and every file is reported
    let (code, stdout, _) = run(&[
        "validate",
        "tests/data/valid/world.ron",
        "tests/data/broken/camera-tilt.ron",
        "cameras/yamabico-jvc.ron",
    ]);
    assert_eq!(code, 1);
    assert_eq!(stdout.lines().count(), 3, "{stdout}");
}

#[test]
fn validate_exit_2_for_usage_errors() {
    for args in [
        &["validate"][..],
        &["validate", "--bogus", "tests/data/valid/world.ron"],
        &["validate", "--format", "yaml", "tests/data/valid/world.ron"],
        &["no-such-command"],
        &[],
    ] {
        let (code, _, stderr) = run(args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(!stderr.is_empty(), "{args:?} explains itself");
    }
}

// --------------------------------------------------------------- formats ---

#[test]
fn validate_json_diagnostics() {
    let files = [
        "tests/data/broken/several-problems.ron",
        "tests/data/broken/warn-reused-name.ron",
    ];
    let (code, stdout, _) = run(&["validate", "--format", "json", files[0], files[1]]);
    assert_eq!(code, 1);
    let v: Value = serde_json::from_str(&stdout).expect("stdout is JSON");
    let all = v.as_array().expect("an array");
    // several-problems.ron: 5 errors at markers @1..@5; warn-reused-name.ron: 1 warning at @.
    let text = read(files[0]);
    let expected: Vec<(&str, &str, (usize, usize), &str)> = vec![
        (
            files[0],
            "world::too_few_vertices",
            marker(&text, "1"),
            "error",
        ),
        (files[0], "world::winding", marker(&text, "2"), "error"),
        (
            files[0],
            "world::duplicate_edge",
            marker(&text, "3"),
            "error",
        ),
        (
            files[0],
            "world::unknown_class",
            marker(&text, "4"),
            "error",
        ),
        (files[0], "world::non_finite", marker(&text, "5"), "error"),
        (
            files[1],
            "world::instance_name_reused",
            marker(&read(files[1]), ""),
            "warning",
        ),
    ];
    assert_eq!(all.len(), expected.len(), "{stdout}");
    for (file, code, (line, col), sev) in expected {
        let d = all
            .iter()
            .find(|d| d["code"] == code && d["file"] == file)
            .unwrap_or_else(|| panic!("no {code} for {file} in {stdout}"));
        assert_eq!(d["line"].as_u64(), Some(line as u64), "{code}");
        assert_eq!(d["column"].as_u64(), Some(col as u64), "{code}");
        assert_eq!(d["severity"], sev, "{code}");
        assert!(
            d["message"].as_str().is_some_and(|m| !m.is_empty()),
            "{code}"
        );
    }
}

#[test]
fn validate_json_for_a_valid_file_is_an_empty_array() {
    let (code, stdout, _) = run(&["validate", "--format", "json", "tests/data/valid/world.ron"]);
    assert_eq!(code, 0);
    assert_eq!(
        serde_json::from_str::<Value>(&stdout).unwrap(),
        serde_json::json!([])
    );
}

#[test]
fn validate_human_output_shows_place_source_line_underline_and_help() {
    let f = "tests/data/broken/edge-missing-vertex-name.ron";
    let text = read(f);
    let (line, col) = marker(&text, "");
    let (code, _, stderr) = run(&["validate", f]);
    assert_eq!(code, 1);
    assert!(stderr.contains("world::unknown_vertex"), "{stderr}");
    assert!(
        stderr.contains(&format!("[{f}:{line}:{col}]")),
        "file:line:col header:\n{stderr}"
    );
    assert!(stderr.contains("help: did you mean `B4`?"), "{stderr}");
    // The source line is shown after its number and a gutter, and the next line
    // underlines it starting at the marked column.
    let src = text.lines().nth(line - 1).unwrap();
    let lines: Vec<&str> = stderr.lines().collect();
    let k = lines
        .iter()
        .position(|l| l.trim_start().starts_with(&format!("{line} ")) && l.ends_with(src))
        .unwrap_or_else(|| panic!("source line {line} not shown:\n{stderr}"));
    let shown: Vec<char> = lines[k].chars().collect();
    let gutter = shown.len() - src.chars().count();
    let under: Vec<char> = lines[k + 1].chars().collect();
    let first = under
        .iter()
        .position(|c| matches!(c, '─' | '┬' | '^'))
        .expect("an underline");
    assert_eq!(
        first,
        gutter + col - 1,
        "underline starts at the column:\n{}\n{}",
        lines[k],
        lines[k + 1]
    );
}

#[test]
fn validate_passes_on_every_data_file_in_the_repo() {
    let mut files = ron_files("worlds");
    files.extend(ron_files("cameras"));
    assert!(files.len() >= 3, "{files:?}");
    let mut args = vec!["validate"];
    args.extend(files.iter().map(String::as_str));
    let (code, stdout, stderr) = run(&args);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    for f in &files {
        assert!(
            stdout
                .lines()
                .any(|l| l.starts_with(&format!("ok   {f}: "))),
            "{f}:\n{stdout}"
        );
    }
}

// ------------------------------------------------------------ world info ---

/// The legacy source with its `/* */` comments removed (comments quote calls).
fn legacy_code() -> String {
    let s = read("worlds/legacy/spanagel-5th.h");
    let mut out = String::new();
    let mut rest = s.as_str();
    while let Some(i) = rest.find("/*") {
        out.push_str(&rest[..i]);
        rest = &rest[i + 2..];
        rest = &rest[rest.find("*/").unwrap() + 2..];
    }
    out.push_str(rest);
    out
}

/// Arguments of `f(...)` in a statement line, split at commas.
fn args_of<'a>(line: &'a str, f: &str) -> Vec<&'a str> {
    let open = line.find(&format!("{f}(")).unwrap() + f.len() + 1;
    let close = line.rfind(')').unwrap();
    line[open..close].split(',').map(str::trim).collect()
}

fn num(s: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|_| panic!("`{s}` is not a number"))
}

#[test]
fn world_info_json_matches_the_legacy_source() {
    let code = legacy_code();
    let count = |f: &str| code.matches(&format!("{f}(")).count();

    // An independent reading of the legacy file: polygons (z) and vertices by
    // variable, then every instance's vertices placed by the legacy formula
    // (LOCAL = V - PIVOT; ROT_X = cos r LX + sin r LY; ROT_Y = cos r LY - sin r LX).
    let mut ph_class: HashMap<String, String> = HashMap::new();
    let mut pg: HashMap<String, (String, f64)> = HashMap::new(); // pg var -> (ph var, z)
    let mut verts: HashMap<String, Vec<(f64, f64, f64)>> = HashMap::new(); // ph var -> (x, y, z)
    let mut classes: BTreeMap<String, u64> = BTreeMap::new();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for line in code.lines().map(str::trim) {
        let var = line.split('=').next().unwrap().trim().to_string();
        if line.contains("add_ph(") {
            let a = args_of(line, "add_ph");
            let class = a[0].trim_matches('"').to_string();
            classes.insert(class.clone(), 0);
            ph_class.insert(var, class);
        } else if line.contains("add_pg(") {
            let a = args_of(line, "add_pg");
            pg.insert(var, (a[0].to_string(), num(a[1])));
        } else if line.contains("add_vertex(") {
            let a = args_of(line, "add_vertex");
            let (ph, z) = pg[a[0]].clone();
            verts.entry(ph).or_default().push((num(a[1]), num(a[2]), z));
        } else if line.starts_with("add_instance(") {
            let a = args_of(line, "add_instance");
            *classes.get_mut(&ph_class[a[2]]).unwrap() += 1;
            let [x, y, z, px, py, rot] = [a[3], a[4], a[5], a[6], a[7], a[8]].map(num);
            let r = rot.to_radians();
            for &(vx, vy, vz) in &verts[a[2]] {
                let (lx, ly) = (vx - px, vy - py);
                let p = [
                    x + r.cos() * lx + r.sin() * ly,
                    y + r.cos() * ly - r.sin() * lx,
                    z + vz,
                ];
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
    }
    assert_eq!(classes.values().sum::<u64>(), count("add_instance") as u64);

    let (status, stdout, stderr) = run(&["world", "info", "worlds/spanagel-5th.ron", "--json"]);
    assert_eq!(status, 0, "{stderr}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["units"], "inch");
    let c = &v["counts"];
    for (key, f) in [
        ("polyhedra", "add_ph"),
        ("polygons", "add_pg"),
        ("vertices", "add_vertex"),
        ("vertical_edges", "add_edge"),
        ("ceilings", "add_ceiling"),
        ("instances", "add_instance"),
    ] {
        assert_eq!(
            c[key].as_u64(),
            Some(count(f) as u64),
            "{key} vs {f}( in the legacy source"
        );
    }
    // The thesis's H1..H48.
    assert_eq!(c["polyhedra"], 48);

    let bbox = |k: &str| -> Vec<f64> {
        v["bbox"][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (min, max) = (bbox("min"), bbox("max"));
    for k in 0..3 {
        assert!(
            (min[k] - lo[k]).abs() < 1e-6,
            "bbox min[{k}] {} vs {}",
            min[k],
            lo[k]
        );
        assert!(
            (max[k] - hi[k]).abs() < 1e-6,
            "bbox max[{k}] {} vs {}",
            max[k],
            hi[k]
        );
    }
    // What the thesis's hallway says: rooms reach x = -244.1 west and 449.9 east,
    // the hall starts at y = 0, and the room ceilings (144 in) are the highest,
    // above the main ceiling (102 in) and the elevator lobby's (113.3 in).
    assert_eq!((min[0], max[0]), (-244.1, 449.9));
    assert_eq!((min[1], min[2]), (0.0, 0.0));
    assert_eq!(max[2], 144.0);
    let h1_heights: Vec<f64> = pg
        .values()
        .filter(|(ph, _)| ph == "H1")
        .map(|&(_, z)| z)
        .collect();
    for z in [102.0, 113.3, 144.0] {
        assert!(h1_heights.contains(&z), "H1 has a polygon at z = {z}");
    }

    let got: BTreeMap<String, u64> = v["classes"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, n)| (k.clone(), n.as_u64().unwrap()))
        .collect();
    assert_eq!(got, classes);
    assert_eq!(got["office_door"], 21);
    assert_eq!(got["light"], 8);
}

#[test]
fn world_info_text_and_refusal_of_a_broken_world() {
    let (code, stdout, _) = run(&["world", "info", "tests/data/valid/world.ron"]);
    assert_eq!(code, 0);
    // 2 polyhedra; the prism expands to 2 polygons of 4 vertices; the block has 2 of 4.
    assert!(
        stdout.contains(
            "2 polyhedra, 4 polygons, 16 vertices, 8 vertical edges, 2 ceiling links, 2 instances"
        ),
        "{stdout}"
    );
    let (code, _, stderr) = run(&["world", "info", "tests/data/broken/edge-duplicate.ron"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("world::duplicate_edge"), "{stderr}");
}

// ------------------------------------------------------------------ help ---

/// Subcommand names listed under `Commands:` in a help text.
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|n| n != "help")
        .collect()
}

#[test]
fn help_works_on_every_subcommand() {
    let mut seen: Vec<String> = Vec::new();
    let mut todo: Vec<Vec<String>> = vec![vec![]];
    while let Some(path) = todo.pop() {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        let (code, stdout, stderr) = run(&args);
        assert_eq!(code, 0, "{args:?}: {stderr}");
        let usage = ["modelsight"]
            .into_iter()
            .chain(path.iter().map(String::as_str))
            .collect::<Vec<_>>()
            .join(" ");
        assert!(
            stdout.contains(&format!("Usage: {usage}")),
            "{args:?}:\n{stdout}"
        );
        for s in subcommands(&stdout) {
            let mut p = path.clone();
            p.push(s);
            todo.push(p);
        }
        seen.push(path.join(" "));
    }
    for want in [
        "validate",
        "world info",
        "world import-c",
        "frames vision-to-robot",
        "frames robot-to-vision",
        "frames compose",
        "frames inverse",
        "camera range",
        "camera size",
    ] {
        assert!(
            seen.iter().any(|s| s == want),
            "`{want} --help` was not reached; saw {seen:?}"
        );
    }
}
