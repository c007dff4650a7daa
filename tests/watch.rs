//! `--watch`: 100 consecutive saves of a world, valid and invalid by turns,
//! written in place, by rename (as editors save) and in two halves with a
//! pause between (a half-written file), give 100 correct outputs from one
//! `validate --watch` process that is still running at the end; `world plan
//! --watch` and `render --watch` write new images on saves of the world and
//! the camera. The time from a save to its output is measured, not asserted
//! (run `cargo test --release --test watch -- --ignored --nocapture` for the
//! figures in BENCHMARKS.md).

mod common;
use common::repo;

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A `modelsight` process whose output lines (stdout and stderr) arrive on
/// a channel. The two streams are not ordered with respect to each other, so
/// lines are looked for among all those since the last [`Watched::mark`].
struct Watched {
    child: Child,
    lines: mpsc::Receiver<String>,
    since_mark: Vec<String>,
}

impl Watched {
    fn start(args: &[&str]) -> Watched {
        let mut child = Command::new(env!("CARGO_BIN_EXE_modelsight"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("NO_COLOR", "1")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let (tx, lines) = mpsc::channel();
        for stream in [
            Box::new(child.stdout.take().unwrap()) as Box<dyn std::io::Read + Send>,
            Box::new(child.stderr.take().unwrap()),
        ] {
            let tx = tx.clone();
            std::thread::spawn(move || {
                for l in BufReader::new(stream).lines() {
                    let Ok(l) = l else { break };
                    if tx.send(l).is_err() {
                        break;
                    }
                }
            });
        }
        Watched {
            child,
            lines,
            since_mark: Vec::new(),
        }
    }

    /// Forget the lines so far (before a save).
    fn mark(&mut self) {
        while let Ok(l) = self.lines.try_recv() {
            self.since_mark.push(l);
        }
        self.since_mark.clear();
    }

    /// Wait (up to 20 s) until a line since the mark contains `want`; that line.
    fn expect(&mut self, want: &str) -> String {
        let deadline = Instant::now() + Duration::from_secs(20);
        loop {
            if let Some(l) = self.since_mark.iter().find(|l| l.contains(want)) {
                return l.clone();
            }
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(l) => self.since_mark.push(l),
                Err(_) => panic!(
                    "no `{want}` in time; since the last save:\n{}",
                    self.since_mark.join("\n")
                ),
            }
        }
    }
}

impl Drop for Watched {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A small world: valid, named `name`; or invalid, with an unknown field
/// `NAME_typo` (so each save's output is told apart from the others').
fn world_text(name: &str, valid: bool) -> String {
    let world = std::fs::read_to_string(repo("tests/data/valid/world.ron")).unwrap();
    let world = world.replace("name: \"valid\"", &format!("name: \"{name}\""));
    if valid {
        world
    } else {
        world.replace(
            "units: inch,",
            &format!("units: inch,\n    {name}_typo: 1,"),
        )
    }
}

/// Save `text` to `path` the `k`-th way: in place, by rename, or in two
/// halves with a pause between (the watcher may see the half file).
fn save(path: &Path, text: &str, k: usize) {
    match k % 3 {
        0 => std::fs::write(path, text).unwrap(),
        1 => {
            let tmp = path.with_extension("ron.tmp");
            std::fs::write(&tmp, text).unwrap();
            std::fs::rename(&tmp, path).unwrap();
        }
        _ => {
            let mut f = std::fs::File::create(path).unwrap();
            let half = text.len() / 2;
            f.write_all(&text.as_bytes()[..half]).unwrap();
            f.flush().unwrap();
            std::thread::sleep(Duration::from_millis(120));
            f.write_all(&text.as_bytes()[half..]).unwrap();
        }
    }
}

/// 100 saves through `validate --watch`; the save-to-output times.
fn hundred_saves(world: &Path, text: impl Fn(&str, bool) -> String) -> Vec<Duration> {
    std::fs::write(world, text("save_start", true)).unwrap();
    let mut w = Watched::start(&["validate", "--watch", world.to_str().unwrap()]);
    w.expect("world `save_start`");
    w.expect("[watch] run 1 done");
    let mut times = Vec::new();
    for k in 0..100 {
        let name = format!("save{k}");
        let valid = k % 2 == 0;
        w.mark();
        save(world, &text(&name, valid), k);
        let t = Instant::now();
        if valid {
            let line = w.expect(&format!("world `{name}`"));
            assert!(line.starts_with("ok   "), "save {k}: {line}");
        } else {
            w.expect(&format!("unknown field `{name}_typo`"));
            w.expect("FAIL");
        }
        times.push(t.elapsed());
        assert!(w.child.try_wait().unwrap().is_none(), "exited at save {k}");
    }
    assert!(w.child.try_wait().unwrap().is_none(), "still watching");
    times
}

#[test]
fn a_hundred_saves_valid_and_invalid_give_a_hundred_correct_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("w.ron");
    let times = hundred_saves(&world, world_text);
    assert_eq!(times.len(), 100);
}

/// The figures for BENCHMARKS.md: the Spanagel world (1264 lines), release build.
#[test]
#[ignore]
fn save_to_output_latency_on_the_spanagel_world() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("spanagel.ron");
    let base = std::fs::read_to_string(repo("worlds/spanagel-5th.ron")).unwrap();
    let text = |name: &str, valid: bool| {
        let t = base.replace("name: \"5th_floor\"", &format!("name: \"{name}\""));
        if valid {
            t
        } else {
            t.replace(
                "units: inch,",
                &format!("units: inch,\n    {name}_typo: 1,"),
            )
        }
    };
    let mut times = hundred_saves(&world, text);
    // The halves-with-a-pause saves include their 120 ms pause: leave them out.
    let mut whole: Vec<Duration> = times
        .iter()
        .enumerate()
        .filter(|(k, _)| k % 3 != 2)
        .map(|(_, t)| *t)
        .collect();
    whole.sort();
    times.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "save to output, {} whole saves: median {:.1} ms, p90 {:.1} ms, max {:.1} ms",
        whole.len(),
        ms(whole[whole.len() / 2]),
        ms(whole[whole.len() * 9 / 10]),
        ms(*whole.last().unwrap())
    );
}

fn wait_for_change(path: &Path, before: &[u8]) -> Vec<u8> {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        if let Ok(now) = std::fs::read(path)
            && now != before
        {
            return now;
        }
        assert!(
            Instant::now() < deadline,
            "{} never changed",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn plan_and_render_draw_again_on_saves_and_keep_going_past_bad_ones() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("hall.ron");
    let camera = dir.path().join("camera.ron");
    let spanagel = std::fs::read_to_string(repo("worlds/spanagel-5th.ron")).unwrap();
    std::fs::write(&world, &spanagel).unwrap();
    let cam = std::fs::read_to_string(repo("cameras/yamabico-jvc.ron")).unwrap();
    std::fs::write(&camera, &cam).unwrap();
    let svg = dir.path().join("plan.svg");
    let mut w = Watched::start(&[
        "world",
        "plan",
        world.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
        "--labels",
        "--watch",
    ]);
    w.expect("[watch] run 1 done");
    let mut before = std::fs::read(&svg).unwrap();
    for k in 0..6 {
        let name = format!("light_{k}");
        w.mark();
        if k % 2 == 0 {
            save(
                &world,
                &spanagel.replace("\"light1\"", &format!("\"{name}\"")),
                k,
            );
            let now = wait_for_change(&svg, &before);
            assert!(String::from_utf8_lossy(&now).contains(&format!(">{name}</text>")));
            before = now;
        } else {
            save(
                &world,
                &spanagel.replace("units: inch,", "units: furlong,"),
                k,
            );
            w.expect("failed; watching");
            assert_eq!(
                std::fs::read(&svg).unwrap(),
                before,
                "a bad save leaves the plan"
            );
        }
    }
    drop(w);
    std::fs::write(&world, &spanagel).unwrap();
    // render: a save of the camera (its tilt) gives a new frame.
    let png = dir.path().join("frame.png");
    let mut w = Watched::start(&[
        "render",
        "--world",
        world.to_str().unwrap(),
        "--camera",
        camera.to_str().unwrap(),
        "--pose",
        "49,100,0",
        "-o",
        png.to_str().unwrap(),
        "--watch",
    ]);
    w.expect("[watch] run 1 done");
    let before = std::fs::read(&png).unwrap();
    w.mark();
    save(
        &camera,
        &cam.replace("tilt_down_deg: 1.83", "tilt_down_deg: 4.0"),
        1,
    );
    wait_for_change(&png, &before);
    w.expect("[watch] run 2 done");
    let _: PathBuf = png;
}
