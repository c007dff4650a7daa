//! `scripts/test`, the README's test command, up to the point where it
//! would install or build anything: it fails without the dev set, names the
//! Debian packages that are missing (found by their commands) in one
//! `sudo apt-get install` line and exits 2 when it is not root, and as root
//! hands exactly those packages to `apt-get`.
//!
//! Each case runs the script with a PATH of its own: every program of the
//! real PATH except the peers, `id` and `apt-get`, plus stand-ins (small
//! shell scripts) for the peers a case has, an `id` that says who runs it
//! and an `apt-get` that only writes down how it was called. The target
//! directory is a temporary one, so that nothing of the real build (the
//! Python environment in it) is touched.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::repo;

/// Every package the script checks for, in its order.
const ALL_PACKAGES: &str =
    "python3 python3-venv chromium g++ pkg-config libsdformat-dev nodejs npm";

/// Programs of the real PATH left out of a case's PATH: the peers, and the
/// commands the cases stand in for.
fn hidden(name: &str) -> bool {
    matches!(
        name,
        "chromium"
            | "chromium-browser"
            | "node"
            | "nodejs"
            | "npm"
            | "npx"
            | "g++"
            | "pkg-config"
            | "id"
            | "apt-get"
            | "sudo"
    ) || name.starts_with("python")
        || name.starts_with("pip")
        || name.starts_with("g++-")
        || name.ends_with("-pkg-config")
}

struct Case {
    dir: tempfile::TempDir,
}

impl Case {
    /// A case run by user `uid`, with none of the peers.
    fn new(uid: u32) -> Case {
        let dir = tempfile::tempdir().unwrap();
        let bin = dir.path().join("bin");
        std::fs::create_dir(&bin).unwrap();
        let path = std::env::var_os("PATH").unwrap();
        for d in std::env::split_paths(&path) {
            let Ok(entries) = std::fs::read_dir(&d) else {
                continue;
            };
            for e in entries.flatten() {
                let name = e.file_name();
                let Some(n) = name.to_str() else { continue };
                let link = bin.join(n);
                // The first of a name on the PATH wins, as it does for the shell.
                if hidden(n) || link.symlink_metadata().is_ok() {
                    continue;
                }
                let is_program = std::fs::metadata(e.path())
                    .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
                    .unwrap_or(false);
                if is_program {
                    std::os::unix::fs::symlink(e.path(), link).unwrap();
                }
            }
        }
        let case = Case { dir };
        case.program(
            "id",
            &format!("[ \"$1\" = -u ] && echo {uid} || echo uid={uid}"),
        );
        // A dev set as the script checks for it (the files' contents are
        // not read before the tests).
        let dev = case.dev_set();
        std::fs::create_dir(&dev).unwrap();
        std::fs::write(dev.join("dev_jpeg.mcap"), b"").unwrap();
        std::fs::write(dev.join("score.py"), b"").unwrap();
        case
    }

    fn dev_set(&self) -> PathBuf {
        self.dir.path().join("dev-set")
    }

    /// A stand-in `name` on the case's PATH that runs `body` (sh).
    fn program(&self, name: &str, body: &str) {
        let path = self.dir.path().join("bin").join(name);
        std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    }

    /// Stand-ins for every peer but libsdformat (pkg-config finds no
    /// `sdformat12`).
    fn with_peers_but_sdformat(&self) {
        for p in ["python3", "chromium", "g++", "node", "npm"] {
            self.program(p, "exit 0");
        }
        self.program("pkg-config", "[ \"$1\" = --exists ] && exit 1; exit 0");
    }

    /// An `apt-get` that writes its arguments to `apt-get.log`, and fails
    /// on `install` (so the script stops there).
    fn with_apt_get(&self) -> PathBuf {
        let log = self.dir.path().join("apt-get.log");
        self.program(
            "apt-get",
            &format!(
                "echo \"DEBIAN_FRONTEND=$DEBIAN_FRONTEND $*\" >> '{}'\n[ \"$1\" = install ] && exit 3; exit 0",
                log.display()
            ),
        );
        log
    }

    fn run(&self, dev_set: &Path) -> Output {
        Command::new(repo("scripts/test"))
            .current_dir(self.dir.path())
            .env("PATH", self.dir.path().join("bin"))
            .env("CARGO_TARGET_DIR", self.dir.path().join("target"))
            .env("MODELSIGHT_DEV_SET", dev_set)
            .env_remove("MODELSIGHT_PYTHON")
            .env_remove("DEBIAN_FRONTEND")
            .output()
            .unwrap()
    }
}

fn text(out: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Nothing past the checks ran: the script's steps each begin with `== `.
fn assert_nothing_ran(stdout: &str, stderr: &str, case: &Case) {
    assert!(
        !stdout.contains("== ") && !stderr.contains("== "),
        "a step ran:\n{stdout}\n{stderr}"
    );
    assert!(
        !case.dir.path().join("target/peers").exists(),
        "the peers' directory was made"
    );
}

#[test]
fn without_the_dev_set_it_fails_saying_where_it_looked_before_anything_else() {
    let case = Case::new(1000);
    let absent = case.dir.path().join("no-dev-set");
    let out = case.run(&absent);
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        stderr.contains(&format!("The dev set is not at {}", absent.display())),
        "{stderr}"
    );
    assert!(stderr.contains("MODELSIGHT_DEV_SET"), "{stderr}");
    // Not the package line: the dev set is checked first.
    assert!(!stderr.contains("apt-get"), "{stderr}");
    assert_nothing_ran(&stdout, &stderr, &case);
}

/// Runs `case` and checks that it stopped before any step, exit code 2,
/// with one `sudo apt-get install` line, for exactly `packages`.
fn assert_refused_naming(case: &Case, packages: &str) {
    let out = case.run(&case.dev_set());
    let (stdout, stderr) = text(&out);
    assert_eq!(out.status.code(), Some(2), "{stdout}\n{stderr}");
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("apt-get install"))
        .collect();
    assert_eq!(
        lines,
        [format!("  sudo apt-get install -y {packages}")],
        "{stderr}"
    );
    assert_nothing_ran(&stdout, &stderr, case);
}

#[test]
fn not_root_with_no_peers_it_prints_one_sudo_line_for_every_package_and_exits_2() {
    let case = Case::new(1000);
    let log = case.with_apt_get();
    assert_refused_naming(&case, ALL_PACKAGES);
    assert!(!log.exists(), "apt-get ran without root");
}

#[test]
fn not_root_it_names_only_the_packages_whose_commands_are_missing() {
    let case = Case::new(1000);
    case.with_peers_but_sdformat();
    assert_refused_naming(&case, "libsdformat-dev");
}

#[test]
fn as_root_it_installs_exactly_the_missing_packages_with_apt_get() {
    let case = Case::new(0);
    let log = case.with_apt_get();
    let out = case.run(&case.dev_set());
    let (stdout, stderr) = text(&out);
    // The stand-in apt-get fails the install, and the script stops there.
    assert_eq!(out.status.code(), Some(3), "{stdout}\n{stderr}");
    assert!(!stderr.contains("sudo"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(&log).unwrap(),
        format!(
            "DEBIAN_FRONTEND= update -qq\nDEBIAN_FRONTEND=noninteractive install -y -qq {ALL_PACKAGES}\n"
        )
    );
    assert!(
        !case.dir.path().join("target/peers").exists(),
        "went on past a failed install"
    );
}

#[test]
fn as_root_without_apt_get_it_prints_the_line_and_exits_2() {
    let case = Case::new(0);
    case.with_peers_but_sdformat();
    assert_refused_naming(&case, "libsdformat-dev");
}
