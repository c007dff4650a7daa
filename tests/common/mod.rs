//! The bundled data files, loaded for integration tests.
#![allow(dead_code)] // each test crate uses its own subset

pub mod peers;
pub mod sonar;

use std::path::{Path, PathBuf};

use modelsight::camera::Camera;
use modelsight::thresholds::Thresholds;
use modelsight::view::render::Palette;
use modelsight::world::World;
use proptest::test_runner::{Config as ProptestConfig, RngSeed};

/// The seed the property tests draw from when the environment names none:
/// the one `.cargo/config.toml` sets for every `cargo` command, kept here
/// for a test binary run on its own.
pub const PROPTEST_SEED: u64 = 1993;

/// A property test's settings: `cases` cases from a fixed seed, so that
/// `cargo test` tries the same cases on every run and machine and a
/// property cannot fail CI at random (issue 32). `PROPTEST_CASES` and
/// `PROPTEST_RNG_SEED` choose others for a sweep (FUZZING.md); a failure
/// found then is kept in the test's `.proptest-regressions` file, which
/// runs first on every run.
pub fn proptest_config(cases: u32) -> ProptestConfig {
    // The default reads every PROPTEST_* variable of the environment.
    let env = ProptestConfig::default();
    ProptestConfig {
        cases: if std::env::var_os("PROPTEST_CASES").is_some() {
            env.cases
        } else {
            cases
        },
        rng_seed: match env.rng_seed {
            RngSeed::Random => RngSeed::Fixed(PROPTEST_SEED),
            named => named,
        },
        ..env
    }
}

/// A path inside the repository.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// `worlds/spanagel-5th.ron`.
pub fn world() -> World {
    World::load(&repo("worlds/spanagel-5th.ron"))
        .map(|w| w.0)
        .unwrap_or_else(|e| panic!("{e:?}"))
}

/// `cameras/yamabico-jvc.ron`.
pub fn camera() -> Camera {
    Camera::load(&repo("cameras/yamabico-jvc.ron"))
        .map(|c| c.0)
        .unwrap_or_else(|e| panic!("{e:?}"))
}

/// `cameras/yamabico-thresholds.ron`, in the pixels of [`camera`].
pub fn thresholds() -> Thresholds {
    Thresholds::load(&repo("cameras/yamabico-thresholds.ron"))
        .map(|t| t.0.for_camera(&camera()))
        .unwrap_or_else(|e| panic!("{e:?}"))
}

/// `worlds/spanagel-palette.ron`.
pub fn palette() -> Palette {
    Palette::load(&repo("worlds/spanagel-palette.ron")).unwrap_or_else(|e| panic!("{e:?}"))
}

/// The `modelsight` binary, run from the repository's root, without colour.
pub fn modelsight() -> assert_cmd::Command {
    let mut c = assert_cmd::Command::cargo_bin("modelsight").unwrap();
    c.current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1");
    c
}

/// `modelsight run MCAP --world (Spanagel) --camera (the thesis's) -o DIR` plus `extra`.
pub fn run_command(mcap: &Path, dir: &Path, extra: &[&str]) -> assert_cmd::Command {
    let mut c = modelsight();
    c.arg("run")
        .arg(mcap)
        .args([
            "--world",
            "worlds/spanagel-5th.ron",
            "--camera",
            "cameras/yamabico-jvc.ron",
            "-o",
        ])
        .arg(dir)
        .args(extra);
    c
}

/// `source` rewritten by the official Python writer as `kind` says
/// (`tests/data/mcap/make_hostile_logs.py`: a damaged or reordered copy),
/// into `out`. Fails, saying what to install, without Python's `mcap`.
pub fn hostile_log(source: &Path, out: &Path, kind: &[&str]) {
    let done = peers::python(&["mcap"])
        .arg(repo("tests/data/mcap/make_hostile_logs.py"))
        .arg(source)
        .arg(out)
        .args(kind)
        .output()
        .unwrap_or_else(|e| {
            panic!("the peers' Python cannot be run ({e}): scripts/test installs it")
        });
    assert!(
        done.status.success(),
        "make_hostile_logs.py {kind:?} failed: {}",
        String::from_utf8_lossy(&done.stderr)
    );
}
