//! The independent peers some tests check modelsight against: the official
//! Python MCAP libraries, headless Chromium, Gazebo's SDF parser, the Khronos
//! glTF validator, and the photoreal dev set beside the repository.
//!
//! A test that needs one is `#[ignore = "needs <peer>: scripts/test"]`, so a
//! plain `cargo test` lists it as ignored instead of failing on a machine
//! without the peer. `scripts/test` installs every peer and runs these tests
//! too; run by hand (`cargo test -- --ignored`) where a peer is missing, each
//! helper here fails saying what is missing and that `scripts/test` installs it.
//! Nothing here installs or downloads anything.

use std::path::PathBuf;
use std::process::Command;

use super::repo;

/// Where to get every peer.
const SETUP: &str = "scripts/test installs it and runs this test";

/// The Python that has the peer libraries: `$MODELSIGHT_PYTHON` (scripts/test
/// points it at its virtual environment in the target directory), else
/// `python3` from the PATH.
pub fn python_program() -> String {
    std::env::var("MODELSIGHT_PYTHON")
        .ok()
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| "python3".into())
}

/// That Python, after checking that it imports every module in `modules`.
pub fn python(modules: &[&str]) -> Command {
    let program = python_program();
    let mut probe = Command::new(&program);
    if !modules.is_empty() {
        probe.args(["-c", &format!("import {}", modules.join(", "))]);
    } else {
        probe.arg("--version");
    }
    match probe.output() {
        Ok(o) if o.status.success() => Command::new(program),
        Ok(o) => panic!(
            "{program} cannot import {} ({}): {SETUP}",
            modules.join(", "),
            String::from_utf8_lossy(&o.stderr).trim()
        ),
        Err(e) => panic!("{program} cannot be run ({e}): {SETUP}"),
    }
}

/// A program from the PATH, after checking that `program --version` runs.
pub fn program(program: &str, what: &str) -> Command {
    match Command::new(program).arg("--version").output() {
        Ok(o) if o.status.success() => Command::new(program),
        Ok(o) => panic!(
            "{program} --version failed ({}): {what} is needed; {SETUP}",
            String::from_utf8_lossy(&o.stderr).trim()
        ),
        Err(e) => panic!("{program} cannot be run ({e}): {what} is needed; {SETUP}"),
    }
}

/// The directory of the glTF validator's node package, once `npm ci` (run
/// by scripts/test) has installed it.
pub fn gltf_validator_dir() -> PathBuf {
    let dir = repo("tests/data/export/node");
    assert!(
        dir.join("node_modules/gltf-validator").is_dir(),
        "the Khronos glTF validator is not installed in {} (`npm ci` there): {SETUP}",
        dir.display()
    );
    dir
}

/// The photoreal dev set: `$MODELSIGHT_DEV_SET`, else `../shared/dev-set`
/// beside the repository. Fails when it is not there: the dev-set
/// regression test must not pass without it.
pub fn dev_set() -> PathBuf {
    let dir = std::env::var_os("MODELSIGHT_DEV_SET")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo("../shared/dev-set"));
    assert!(
        dir.join("dev_jpeg.mcap").is_file() && dir.join("score.py").is_file(),
        "no dev set at {} (dev_jpeg.mcap and score.py): put the shared folder beside \
         the repository as ../shared, or set MODELSIGHT_DEV_SET",
        dir.display()
    );
    dir
}
