//! `DIR/index.html` opened in a real browser (headless Chromium, installed
//! by scripts/test): the page is not blank, every image loads, every plot is
//! there and the summary says what report.json says; input text is escaped;
//! the page is the same bytes for the same inputs.

use std::path::Path;

mod common;
use common::{peers, repo, run_command};
use serde_json::Value;

/// `run MCAP --world --camera -o DIR` plus `extra`; any exit code but 2.
fn run(mcap: &Path, dir: &Path, extra: &[&str]) {
    let out = run_command(mcap, dir, extra).output().unwrap();
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "run failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn report(dir: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap()
}

fn browser(extra: &[&str], page: &Path) -> std::process::Output {
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    let out = peers::program("chromium", "headless Chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            // The page's load handler runs before the DOM is dumped.
            "--virtual-time-budget=5000",
            "--window-size=1280,2000",
        ])
        .args(extra)
        .arg(url)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The value of `attr="..."` on the element with `id`, in the dumped DOM.
fn attribute(dom: &str, id: &str, attr: &str) -> Option<String> {
    let at = dom.find(&format!("id=\"{id}\""))?;
    let start = dom[..at].rfind('<')?;
    let end = at + dom[at..].find('>')?;
    let tag = &dom[start..end];
    let key = format!("{attr}=\"");
    let v = tag.find(&key)? + key.len();
    Some(tag[v..v + tag[v..].find('"')?].to_string())
}

fn body_attribute(dom: &str, attr: &str) -> Option<String> {
    let start = dom.find("<body")?;
    let tag = &dom[start..start + dom[start..].find('>')?];
    let key = format!("{attr}=\"");
    let v = tag.find(&key)? + key.len();
    Some(tag[v..v + tag[v..].find('"')?].to_string())
}

/// Every `src="..."` of an `<img>` in `html`.
fn image_sources(html: &str) -> Vec<String> {
    html.split("<img ")
        .skip(1)
        .filter_map(|t| {
            let v = t.find("src=\"")? + 5;
            Some(t[v..v + t[v..].find('"')?].to_string())
        })
        .collect()
}

/// What every page must pass: the browser draws something, loads every
/// image, has the plots, and shows report.json's numbers.
fn check_page(dir: &Path, plots: &[&str]) -> String {
    let page = dir.join("index.html");
    let html = std::fs::read_to_string(&page).unwrap();
    let r = report(dir);

    let shot = dir.join("screenshot.png");
    browser(&[&format!("--screenshot={}", shot.display())], &page);
    let img = image::open(&shot)
        .expect("the screenshot decodes")
        .to_rgb8();
    let mut colours = std::collections::HashSet::new();
    let mut inked = 0usize;
    for p in img.pixels() {
        colours.insert(p.0);
        if p.0 != [255, 255, 255] {
            inked += 1;
        }
    }
    let total = (img.width() * img.height()) as usize;
    assert!(
        colours.len() > 100 && inked * 20 > total,
        "the page looks blank: {} colours, {inked} of {total} pixels not white",
        colours.len()
    );

    let dom = String::from_utf8(browser(&["--dump-dom"], &page).stdout).unwrap();
    let images: usize = body_attribute(&dom, "data-images")
        .expect("the load handler ran")
        .parse()
        .unwrap();
    let loaded: usize = body_attribute(&dom, "data-images-loaded")
        .unwrap()
        .parse()
        .unwrap();
    assert!(images > 0, "no thumbnails on the page");
    assert_eq!(loaded, images, "only {loaded} of {images} images loaded");
    let sources = image_sources(&html);
    assert_eq!(sources.len(), images);
    for s in &sources {
        assert!(
            !s.contains("://") && !s.starts_with('/'),
            "not relative: {s}"
        );
        image::open(dir.join(s)).unwrap_or_else(|e| panic!("{s}: {e}"));
    }
    for p in plots {
        let id = format!("id=\"plot-{p}\"");
        let at = dom.find(&id).unwrap_or_else(|| panic!("plot {p} missing"));
        assert!(
            dom[at..].trim_start_matches(&id).contains("<svg"),
            "plot {p} has no SVG"
        );
    }
    assert_eq!(
        dom.matches("class=\"plot\"").count(),
        plots.len(),
        "unexpected plots"
    );
    // Nothing fetched from elsewhere (the SVG namespace is a name, not a fetch).
    let external = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    assert!(
        !external.contains("http:") && !external.contains("https:"),
        "the page links out"
    );
    assert!(!html.contains("<script src"), "the page loads a script");
    assert!(!html.contains("<link"), "the page loads a stylesheet");

    let t = &r["totals"];
    let shown = |id: &str| {
        attribute(&dom, id, "data-value").unwrap_or_else(|| panic!("no #{id} in the page"))
    };
    for k in [
        "frames",
        "processed",
        "skipped",
        "obstacles",
        "not_avoided",
        "unranged",
    ] {
        assert_eq!(shown(&format!("total-{k}")), t[k].to_string(), "{k}");
    }
    for (code, n) in t["skipped_by_code"].as_object().unwrap() {
        assert_eq!(shown(&format!("skipped-{code}")), n.to_string(), "{code}");
    }
    for (d, n) in t["decisions"].as_object().unwrap() {
        assert_eq!(shown(&format!("decision-{d}")), n.to_string(), "{d}");
    }
    assert_eq!(
        shown("total-problems"),
        r["problems"].as_array().unwrap().len().to_string()
    );
    if let Some(s) = r["score"].as_object() {
        for k in ["truth_boxes", "detections", "matched"] {
            assert_eq!(shown(&format!("score-{k}")), s[k].to_string(), "{k}");
        }
        for k in ["recall", "precision"] {
            let v: f64 = shown(&format!("score-{k}")).parse().unwrap();
            assert!((v - s[k].as_f64().unwrap()).abs() < 1e-4, "{k}");
        }
    }
    let frames = r["frames"].as_array().unwrap().len();
    assert_eq!(
        attribute(&dom, "frames-shown", "data-total").unwrap(),
        frames.to_string()
    );
    dom
}

const ALL_PLOTS: &[&str] = &[
    "range",
    "shift",
    "obstacles",
    "refinement",
    "bands",
    "range-error",
    "size-error",
];

#[test]
#[ignore = "needs chromium: scripts/test"]
fn a_run_with_ground_truth_gives_a_page_with_every_plot_and_thumbnail() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("dev8");
    run(&repo("tests/data/mcap/run_dev8.mcap"), &dir, &[]);
    let dom = check_page(&dir, ALL_PLOTS);
    // Eight frames: all shown, each linked to its full-size overlay.
    assert_eq!(attribute(&dom, "frames-shown", "data-shown").unwrap(), "8");
    for i in 0..8 {
        assert!(dom.contains(&format!("href=\"frames/{i:06}.png\"")));
    }
}

#[test]
fn the_same_inputs_give_the_same_page_and_every_frame_its_overlay() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("dev8");
    run(&repo("tests/data/mcap/run_dev8.mcap"), &dir, &[]);
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for i in 0..8 {
        let overlay = dir.join(format!("frames/{i:06}.png"));
        assert!(overlay.exists(), "{} missing", overlay.display());
        assert!(html.contains(&format!("href=\"frames/{i:06}.png\"")));
    }
    let full = image::open(dir.join("frames/000000.png")).unwrap();
    let thumb = image::open(dir.join("thumbs/000000.png")).unwrap();
    assert!(thumb.width() < full.width() && thumb.height() < full.height());

    // The same inputs give the same page, byte for byte.
    let again = tmp.path().join("again");
    run(&repo("tests/data/mcap/run_dev8.mcap"), &again, &[]);
    assert!(
        std::fs::read(dir.join("index.html")).unwrap()
            == std::fs::read(again.join("index.html")).unwrap(),
        "index.html differs between two runs of the same inputs"
    );
    assert_eq!(
        std::fs::read(dir.join("thumbs/000003.png")).unwrap(),
        std::fs::read(again.join("thumbs/000003.png")).unwrap()
    );
}

#[test]
#[ignore = "needs chromium: scripts/test"]
fn skipped_frames_come_first_with_their_reasons() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("broken");
    run(
        &repo("tests/data/mcap/run_broken.mcap"),
        &dir,
        &["--pose-topic", "/robot/pose"],
    );
    let dom = check_page(&dir, &["range", "shift", "obstacles", "refinement"]);
    let r = report(&dir);
    assert!(r["totals"]["skipped"].as_u64().unwrap() > 0);
    // The skipped frames are listed before the processed one.
    let frames = dom.find("id=\"frames\"").unwrap();
    let first_processed = r["frames"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f.get("skipped").is_none())
        .unwrap()["index"]
        .as_u64()
        .unwrap();
    let processed_at = dom[frames..]
        .find(&format!("id=\"frame-{first_processed}\""))
        .unwrap();
    for f in r["frames"].as_array().unwrap() {
        if let Some(s) = f.get("skipped") {
            let at = dom[frames..]
                .find(&format!("id=\"frame-{}\"", f["index"]))
                .unwrap();
            assert!(
                at < processed_at,
                "a skipped frame is listed after a processed one"
            );
            let code = s["code"].as_str().unwrap();
            assert!(dom.contains(&format!("id=\"skipped-{code}\"")));
        }
    }
    assert!(dom.contains("id=\"problems\""));
}

/// `run` over a copy of the dev set's eight frames whose file name is
/// markup, into `tmp/out`: the page's text.
fn run_with_markup_in_the_name(tmp: &Path) -> String {
    let name = tmp.join("a<script>alert(1)&b.mcap");
    std::fs::copy(repo("tests/data/mcap/run_dev8.mcap"), &name).unwrap();
    let dir = tmp.join("out");
    run(&name, &dir, &[]);
    std::fs::read_to_string(dir.join("index.html")).unwrap()
}

#[test]
fn text_from_the_inputs_is_escaped() {
    let tmp = tempfile::tempdir().unwrap();
    let html = run_with_markup_in_the_name(tmp.path());
    assert!(
        !html.contains("<script>alert"),
        "a file name was not escaped"
    );
    assert!(html.contains("a&lt;script&gt;alert(1)&amp;b.mcap"));
    // One script only: the page's own.
    assert_eq!(html.matches("<script").count(), 1);
}

#[test]
#[ignore = "needs chromium: scripts/test"]
fn the_browser_sees_escaped_text_as_text() {
    let tmp = tempfile::tempdir().unwrap();
    run_with_markup_in_the_name(tmp.path());
    let page = tmp.path().join("out/index.html");
    let dom = String::from_utf8(browser(&["--dump-dom"], &page).stdout).unwrap();
    assert!(!dom.contains("<script>alert"));
    assert_eq!(dom.matches("<script").count(), 1);
}

#[test]
fn no_html_writes_no_page_and_overlays_writes_every_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let none = tmp.path().join("none");
    run(
        &repo("tests/data/mcap/run_dev8.mcap"),
        &none,
        &["--no-html"],
    );
    assert!(none.join("report.json").exists());
    assert!(!none.join("index.html").exists() && !none.join("thumbs").exists());

    let all = tmp.path().join("all");
    run(
        &repo("tests/data/mcap/run_broken.mcap"),
        &all,
        &["--pose-topic", "/robot/pose", "--overlays"],
    );
    let r = report(&all);
    // Every frame has its image: the frame of the wrong size and the one
    // without a pose as logged, the processed one with its overlay.
    let overlays = std::fs::read_dir(all.join("frames")).unwrap().count();
    assert_eq!(overlays, r["frames"].as_array().unwrap().len());
}
