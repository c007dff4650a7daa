//! `world plan`: every corner of the Spanagel world where the world file
//! says (the SVG's coordinates parsed back and checked against the file's
//! numbers, placed by this test's own arithmetic), to scale, deterministic,
//! doors open or closed, poses with the camera's field of view, overlays.

mod common;
use common::{modelsight, repo};

use std::collections::BTreeMap;

use modelsight::config::Document;
use modelsight::world::World;
use modelsight::world::plan::{Frame, Plan, PlanOptions, Style};
use modelsight::world::schema::{PolyhedronSpec, WorldFile};

/// One SVG element: its name and attributes.
#[derive(Debug, Clone)]
struct El {
    name: String,
    attrs: BTreeMap<String, String>,
    text: String,
}

fn elements(svg: &str) -> Vec<El> {
    use quick_xml::events::Event;
    let mut r = quick_xml::Reader::from_str(svg);
    let mut out: Vec<El> = Vec::new();
    loop {
        match r.read_event().unwrap() {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) => {
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        let v = a
                            .value
                            .to_string()
                            .replace("&quot;", "\"")
                            .replace("&lt;", "<")
                            .replace("&gt;", ">")
                            .replace("&amp;", "&");
                        (a.key.as_ref().to_string(), v)
                    })
                    .collect();
                out.push(El {
                    name: e.name().as_ref().to_string(),
                    attrs,
                    text: String::new(),
                });
            }
            Event::Text(t) => {
                if let Some(last) = out.last_mut().filter(|_| !t.trim().is_empty()) {
                    last.text.push_str(&t.replace("&amp;", "&"));
                }
            }
            _ => {}
        }
    }
    out
}

/// The points of a path `d` of `M x y L x y ... [Z]`.
fn points(d: &str) -> Vec<[f64; 2]> {
    d.split(['M', 'L'])
        .map(|s| s.trim().trim_end_matches('Z').trim())
        .filter(|s| !s.is_empty())
        .map(|s| {
            let v: Vec<f64> = s.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1]]
        })
        .collect()
}

fn plan_svg(args: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plan.svg");
    modelsight()
        .args(["world", "plan", "worlds/spanagel-5th.ron", "-o"])
        .arg(&out)
        .args(args)
        .assert()
        .success();
    std::fs::read_to_string(&out).unwrap()
}

/// The world file's own numbers: every polygon's vertices (inches) by
/// (class, polygon id), prisms giving their outline as `bottom` and `top`.
fn polygons_of(file: &WorldFile) -> BTreeMap<(String, String), Vec<[f64; 2]>> {
    let mut m = BTreeMap::new();
    for p in &file.polyhedra {
        match p {
            PolyhedronSpec::Prism(pr) => {
                let v: Vec<[f64; 2]> = pr.outline.iter().map(|v| [v.x, v.y]).collect();
                m.insert((pr.class.clone(), "bottom".into()), v.clone());
                m.insert((pr.class.clone(), "top".into()), v);
            }
            PolyhedronSpec::Polyhedron(ph) => {
                for g in &ph.polygons {
                    m.insert(
                        (ph.class.clone(), g.id.clone()),
                        g.vertices.iter().map(|v| [v.x, v.y]).collect(),
                    );
                }
            }
        }
    }
    m
}

#[test]
fn every_corner_of_the_spanagel_plan_is_where_the_world_file_says() {
    let svg = plan_svg(&["--labels"]);
    let file: WorldFile = Document::read(&repo("worlds/spanagel-5th.ron"))
        .unwrap()
        .parse()
        .unwrap();
    let polys = polygons_of(&file);
    // Instances by name (one name is used twice, by two classes).
    let mut by_name: BTreeMap<&str, Vec<&modelsight::world::schema::Instance>> = BTreeMap::new();
    for i in &file.instances {
        by_name.entry(i.name.as_str()).or_default().push(i);
    }
    let mut checked = 0usize;
    let mut seen = std::collections::BTreeSet::new();
    for el in elements(&svg) {
        let (Some(inst), Some(poly), Some(d)) = (
            el.attrs.get("data-instance"),
            el.attrs.get("data-polygon"),
            el.attrs.get("d"),
        ) else {
            continue;
        };
        let got = points(d);
        // Which of the instances of this name has a polygon that fits.
        let candidates = &by_name[inst.as_str()];
        let mut best = f64::INFINITY;
        for i in candidates {
            let Some(local) = polys.get(&(i.class.clone(), poly.clone())) else {
                continue;
            };
            // world = position + R(rotation) (local - pivot), drawn at (x, -y).
            let r = i.rotation_deg.to_radians();
            let want: Vec<[f64; 2]> = local
                .iter()
                .map(|v| {
                    let (dx, dy) = (v[0] - i.pivot.0, v[1] - i.pivot.1);
                    [
                        i.position.0 + r.cos() * dx - r.sin() * dy,
                        -(i.position.1 + r.sin() * dx + r.cos() * dy),
                    ]
                })
                .collect();
            if want.len() != got.len() {
                continue;
            }
            let err = want
                .iter()
                .zip(&got)
                .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
                .fold(0.0, f64::max);
            best = best.min(err);
            if err < 1e-3 {
                seen.insert((i.name.clone(), i.class.clone(), poly.clone()));
            }
        }
        assert!(best < 1e-3, "{inst} {poly}: {best} in off ({d})");
        checked += got.len();
    }
    // Every instance's floor polygons (or its only polygon) are drawn, and
    // the hall's ceilings.
    for i in &file.instances {
        assert!(
            seen.iter().any(|(n, c, _)| n == &i.name && c == &i.class),
            "{} ({}) is not on the plan",
            i.name,
            i.class
        );
    }
    let ceilings = seen
        .iter()
        .filter(|(n, _, p)| n == "hallway" && p != "H1P1")
        .count();
    assert_eq!(ceilings, 63, "the hall's ceiling cells");
    assert!(checked > 1000, "{checked} corners checked");
    // With --labels every instance is named, as text.
    let texts: Vec<String> = elements(&svg)
        .into_iter()
        .filter(|e| e.name == "text")
        .map(|e| e.text)
        .collect();
    for i in &file.instances {
        assert!(texts.contains(&i.name), "no label {}", i.name);
    }
}

#[test]
fn the_plan_is_to_scale_and_deterministic() {
    let a = plan_svg(&[]);
    let b = plan_svg(&[]);
    assert_eq!(a, b, "same world, same bytes");
    let els = elements(&a);
    let svg = &els[0];
    let mm = |k: &str| svg.attrs[k].trim_end_matches("mm").parse::<f64>().unwrap();
    let vb: Vec<f64> = svg.attrs["viewBox"]
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    // Inches on paper: at 1:100, 1 mm of paper is 0.1 m, 3.937 in.
    let title = els.iter().find(|e| e.name == "title").unwrap();
    assert!(title.text.contains("1:100"), "{}", title.text);
    let per_mm = 100.0 / 1000.0 / 0.0254;
    assert!(
        (vb[2] / mm("width") - per_mm).abs() < 1e-3,
        "{} {}",
        vb[2],
        mm("width")
    );
    assert!((vb[3] / mm("height") - per_mm).abs() < 1e-3);
    // The scale bar's two halves together are as long as its label says.
    let bar: Vec<&El> = els
        .iter()
        .filter(|e| e.name == "rect" && e.attrs.get("stroke").is_some_and(|s| s == "#000000"))
        .collect();
    assert_eq!(bar.len(), 2);
    let len: f64 = bar
        .iter()
        .map(|e| e.attrs["width"].parse::<f64>().unwrap())
        .sum();
    assert!(
        els.iter()
            .any(|e| e.name == "text" && e.text == format!("{len} inch")),
        "{len}"
    );
    // Ceilings tinted by height, each height in the legend.
    for h in ["83.8", "84", "86.8", "102", "113.3", "144"] {
        assert!(
            els.iter()
                .any(|e| e.name == "text" && e.text.starts_with(&format!("ceiling {h} inch"))),
            "legend for {h}"
        );
    }
    // Every Spanagel door is closed.
    let doors: Vec<&El> = els
        .iter()
        .filter(|e| e.attrs.get("class").is_some_and(|c| c == "door"))
        .collect();
    assert_eq!(doors.len(), 33);
    assert!(doors.iter().all(|d| d.attrs["data-state"] == "closed"));
}

#[test]
fn a_door_swung_open_is_drawn_open_with_its_swing() {
    let text = std::fs::read_to_string(repo("worlds/spanagel-5th.ron")).unwrap();
    let text = text.replace(
        "Instance(name: \"door512\", class: \"office_door\", position: (-5.3, 861.5, 0.2), pivot: (0.0, 35.5)),",
        "Instance(name: \"door512\", class: \"office_door\", position: (-5.3, 861.5, 0.2), pivot: (0.0, 35.5), rotation_deg: 90.0),",
    );
    let (world, _) = World::from_document(&Document::from_text("w.ron", text)).unwrap();
    let svg = Plan::new(&world, PlanOptions::default()).to_svg();
    let els = elements(&svg);
    let door = els
        .iter()
        .find(|e| e.attrs.get("data-instance").is_some_and(|n| n == "door512") && e.name == "path")
        .unwrap();
    assert_eq!(door.attrs["data-state"], "open");
    let swing = els
        .iter()
        .find(|e| e.attrs.get("class").is_some_and(|c| c == "swing"))
        .unwrap();
    // Centred on the hinge (-5.3, 861.5), as wide as the door (35.5 in).
    assert_eq!(swing.attrs["cx"], "-5.3");
    assert_eq!(swing.attrs["cy"], "-861.5");
    assert_eq!(swing.attrs["r"], "35.5");
    // Rotated 90 deg counter-clockwise about its hinge: the leaf now runs
    // from the hinge towards +x, into the hall.
    let p = points(&door.attrs["d"]);
    let xs: Vec<f64> = p.iter().map(|q| q[0]).collect();
    assert!(xs.iter().all(|&x| (-5.3..=30.3).contains(&x)), "{p:?}");
}

#[test]
fn poses_are_drawn_with_the_cameras_field_of_view() {
    let svg = plan_svg(&[
        "--pose",
        "49,100,0",
        "--pose",
        "30,400,-20",
        "--camera",
        "cameras/yamabico-jvc.ron",
    ]);
    let els = elements(&svg);
    let robots: Vec<&El> = els
        .iter()
        .filter(|e| e.attrs.get("class").is_some_and(|c| c == "robot"))
        .collect();
    assert_eq!(robots.len(), 2);
    assert_eq!(
        (
            robots[0].attrs["cx"].as_str(),
            robots[0].attrs["cy"].as_str()
        ),
        ("49", "-100")
    );
    // 0.25 m in inches.
    assert_eq!(robots[0].attrs["r"], "9.8425");
    let fov: Vec<&El> = els
        .iter()
        .filter(|e| e.attrs.get("class").is_some_and(|c| c == "fov"))
        .collect();
    assert_eq!(fov.len(), 2);
    // The cone of pose 1 looks down the hall (+y, drawn up): its rays end
    // 10 m away, 15 deg (the camera's half angle) either side.
    let p = points(fov[0].attrs["d"].split('A').next().unwrap());
    let (apex, left) = (p[0], p[1]);
    let (dx, dy) = (left[0] - apex[0], -(left[1] - apex[1]));
    assert!((dx.hypot(dy) * 0.0254 - 10.0).abs() < 1e-3, "{p:?}");
    let half = (646.0f64 / 2.0 / 1205.4).atan().to_degrees();
    assert!((dx.atan2(dy).to_degrees() + half).abs() < 1e-3, "{dx} {dy}");
}

#[test]
fn the_plan_builder_takes_overlays_in_either_frame() {
    let world = common::world();
    let mut plan = Plan::new(&world, PlanOptions::default());
    // Robot (10, 1) m is vision (98 in - 1 m, 10 m) = (58.63, 393.70) in.
    plan.rect(
        Frame::Robot,
        [10.0, 1.0],
        [0.4, 0.2],
        0.0,
        Style::line("#ff00ff", 0.3),
        Some("found"),
    )
    .ellipse(
        Frame::Robot,
        [10.0, 1.0],
        [0.1, 0.05],
        0.0,
        Style::line("#00ffff", 0.2),
        None,
    )
    .path(
        Frame::Vision,
        &[[0.0, 0.0], [1.0, 1.0]],
        Style::line("#123456", 0.2).dashed(),
        Some("route"),
    )
    .legend("found obstacle", Style::line("#ff00ff", 0.3));
    let svg = plan.to_svg();
    let els = elements(&svg);
    let rect = els
        .iter()
        .find(|e| e.attrs.get("class").is_some_and(|c| c == "box"))
        .unwrap();
    let p = points(&rect.attrs["d"]);
    let centre = [
        p.iter().map(|q| q[0]).sum::<f64>() / 4.0,
        p.iter().map(|q| q[1]).sum::<f64>() / 4.0,
    ];
    assert!(
        (centre[0] - (98.0 - 1.0 / 0.0254)).abs() < 1e-3,
        "{centre:?}"
    );
    assert!((centre[1] + 10.0 / 0.0254).abs() < 1e-3, "{centre:?}");
    // 0.4 m along robot x is along vision y.
    let ys: Vec<f64> = p.iter().map(|q| q[1]).collect();
    let span =
        ys.iter().cloned().fold(f64::MIN, f64::max) - ys.iter().cloned().fold(f64::MAX, f64::min);
    assert!((span - 0.4 / 0.0254).abs() < 1e-3, "{span}");
    let e = els.iter().find(|e| e.name == "ellipse").unwrap();
    assert_eq!(e.attrs["rx"], "3.937");
    let route = els
        .iter()
        .find(|e| e.attrs.get("class").is_some_and(|c| c == "path"))
        .unwrap();
    assert_eq!(points(&route.attrs["d"])[1], [39.3701, -39.3701]);
    assert!(route.attrs.contains_key("stroke-dasharray"));
    assert!(
        els.iter()
            .any(|e| e.name == "text" && e.text == "found obstacle")
    );
    assert!(els.iter().any(|e| e.name == "text" && e.text == "found"));
}

#[test]
fn the_png_is_the_svg_rasterised() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plan.svg");
    modelsight()
        .args([
            "world",
            "plan",
            "worlds/spanagel-5th.ron",
            "--png",
            "--px-per-mm",
            "2",
            "-o",
        ])
        .arg(&out)
        .assert()
        .success();
    let svg = std::fs::read_to_string(&out).unwrap();
    let els = elements(&svg);
    let w_mm: f64 = els[0].attrs["width"]
        .trim_end_matches("mm")
        .parse()
        .unwrap();
    let img = image::open(dir.path().join("plan.png")).unwrap().to_rgba8();
    assert_eq!(img.width(), (w_mm * 2.0).ceil() as u32);
    // A wall pixel is dark, the background white.
    assert_eq!(img.get_pixel(1, 1).0, [255, 255, 255, 255]);
    assert!(
        img.pixels()
            .any(|p| p.0[0] < 80 && p.0[1] < 80 && p.0[2] < 80)
    );
}

#[test]
fn bad_arguments_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.svg");
    let st = modelsight()
        .args([
            "world",
            "plan",
            "worlds/spanagel-5th.ron",
            "--pose",
            "1,2",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(!out.exists());
    let st = modelsight()
        .args([
            "world",
            "plan",
            "worlds/spanagel-5th.ron",
            "-o",
            "worlds/spanagel-5th.ron",
        ])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
}
