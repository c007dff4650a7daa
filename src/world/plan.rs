//! The world from above as a self-contained SVG, to scale: the plan of
//! `world plan`, of `world diff --plan`, and of the run report's plan view.
//!
//! [`Plan::new`] draws the world; callers then add overlays (paths,
//! ellipses, boxes, robots with their field of view, another world's
//! outlines, legend entries) in either frame, and call [`Plan::to_svg`].
//!
//! The SVG's user unit is one of the world's own units and its axes are
//! the vision frame's, y flipped: a world point `(x, y)` is drawn at
//! `(x, -y)`, so every coordinate in the file can be read back against the
//! world file. Its `width` and `height` are in millimetres at a standard
//! scale (1:N), given with a scale bar. Text is text; numbers are rounded to
//! 4 decimals; the same world and overlays give the same bytes.
//!
//! ```
//! use modelsight::world::World;
//! use modelsight::world::plan::{Frame, Plan, PlanOptions, Style};
//!
//! let (world, _) = World::load(std::path::Path::new("worlds/spanagel-5th.ron"))?;
//! let mut plan = Plan::new(&world, PlanOptions::default());
//! // A box found 5 m ahead of a robot at (4, 1.35) m, in the robot frame.
//! plan.rect(Frame::Robot, [9.2, 1.2], [0.44, 0.30], 0.0, Style::line("#d62728", 0.3), Some("box"))
//!     .path(Frame::Robot, &[[4.0, 1.35], [9.0, 1.35]], Style::line("#1f5fbf", 0.4).dashed(), None);
//! let svg = plan.to_svg();
//! assert!(svg.contains(">box</text>"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fmt::Write as _;

use super::World;
use super::footprint::{DoorState, Footprint, Kind, centroid, footprints, kinds, long_axis};
use super::schema::Role;
use crate::frames::{Pose2, VisionFrame};

/// The frame overlay coordinates are given in: both in metres.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// The vision frame's own axes (as [`World`] holds its geometry).
    Vision,
    /// The robot's global frame (REP 103).
    Robot,
}

/// How an overlay is drawn. Sizes are on paper, in millimetres.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// `#rrggbb`.
    pub(crate) stroke: String,
    pub(crate) fill: Option<String>,
    pub(crate) fill_opacity: f64,
    pub(crate) width_mm: f64,
    pub(crate) dashed: bool,
}

impl Style {
    /// A solid line of `colour`.
    pub fn line(colour: &str, width_mm: f64) -> Style {
        Style {
            stroke: colour.into(),
            fill: None,
            fill_opacity: 0.0,
            width_mm,
            dashed: false,
        }
    }

    /// `self`, dashed.
    pub fn dashed(mut self) -> Style {
        self.dashed = true;
        self
    }

    /// `self`, filled with `colour` at `opacity`.
    pub(crate) fn filled(mut self, colour: &str, opacity: f64) -> Style {
        self.fill = Some(colour.into());
        self.fill_opacity = opacity;
        self
    }
}

/// A camera's field of view on the plan: its half angle (radians), how far
/// it is drawn (metres), and the camera's offset ahead of the robot's centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldOfView {
    /// Half the horizontal angle of view, radians.
    pub half_angle: f64,
    /// How far the field is drawn, metres.
    pub range_m: f64,
    /// The camera's offset ahead of the robot's centre, metres.
    pub forward_m: f64,
}

/// What to draw besides the world.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanOptions {
    /// Name every instance.
    pub labels: bool,
    /// The paper scale 1:N; `None` picks the largest standard scale that
    /// keeps the plan within 800 mm.
    pub scale: Option<f64>,
    /// Fill colours per class (`#rrggbb`), e.g. from a render palette;
    /// classes not named take their kind's colour.
    pub class_colours: std::collections::BTreeMap<String, String>,
}

/// Colours of the plan's layers.
pub mod colours {
    pub(crate) const FLOOR: &str = "#f3f1ea";
    pub(crate) const WALL: &str = "#222222";
    pub(crate) const DOOR: &str = "#9a5b2e";
    pub(crate) const FIXTURE: &str = "#7a7a7a";
    pub(crate) const OBSTACLE: &str = "#d62728";
    /// The robot and its field of view.
    pub const ROBOT: &str = "#1f5fbf";
    pub(crate) const VISION_AXES: &str = "#2ca02c";
    pub(crate) const ROBOT_AXES: &str = "#1f77b4";
}

#[derive(Debug, Clone, PartialEq)]
enum Shape {
    Path {
        points: Vec<[f64; 2]>,
        closed: bool,
    },
    Ellipse {
        centre: [f64; 2],
        radii: [f64; 2],
        angle: f64,
    },
    Robot {
        pose: Pose2,
        fov: Option<FieldOfView>,
    },
}

#[derive(Debug, Clone, PartialEq)]
struct Overlay {
    shape: Shape,
    style: Style,
    label: Option<String>,
    class: String,
    /// A link the overlay leads to, with its tooltip.
    link: Option<(String, String)>,
}

/// A plan being built: the world, then the overlays callers add.
#[derive(Debug, Clone)]
pub struct Plan<'w> {
    world: &'w World,
    options: PlanOptions,
    overlays: Vec<Overlay>,
    legend: Vec<(String, Style)>,
}

/// Standard paper scales, 1:N.
const SCALES: [f64; 14] = [
    1.0, 2.0, 5.0, 10.0, 20.0, 25.0, 50.0, 100.0, 200.0, 250.0, 500.0, 1000.0, 2000.0, 5000.0,
];

impl<'w> Plan<'w> {
    /// A plan of `world` drawn with `options`.
    pub fn new(world: &'w World, options: PlanOptions) -> Plan<'w> {
        Plan {
            world,
            options,
            overlays: Vec::new(),
            legend: Vec::new(),
        }
    }

    fn frame(&self) -> VisionFrame {
        self.world.frame
    }

    /// A point of `frame` (metres) in the vision frame's own axes (metres).
    fn to_local(&self, frame: Frame, p: [f64; 2]) -> [f64; 2] {
        match frame {
            Frame::Vision => p,
            Frame::Robot => {
                let q = self
                    .frame()
                    .robot_to_vision_local(Pose2::new(p[0], p[1], 0.0));
                [q.x, q.y]
            }
        }
    }

    fn angle_to_local(&self, frame: Frame, a: f64) -> f64 {
        match frame {
            Frame::Vision => a,
            Frame::Robot => a - self.frame().transform.rotation_deg.to_radians(),
        }
    }

    fn push(&mut self, shape: Shape, style: Style, label: Option<&str>, class: &str) -> &mut Self {
        self.overlays.push(Overlay {
            shape,
            style,
            label: label.map(str::to_string),
            class: class.into(),
            link: None,
        });
        self
    }

    /// Give the overlay added last the SVG class `class` (what it is, for
    /// styles and scripts; by default its shape's name).
    pub(crate) fn class(&mut self, class: &str) -> &mut Self {
        if let Some(o) = self.overlays.last_mut() {
            o.class = class.into();
        }
        self
    }

    /// Make the overlay added last a link to `href` (an `<a>` around it),
    /// with `title` as its tooltip: a page can lead from the plan to what
    /// an overlay stands for.
    pub(crate) fn link(&mut self, href: &str, title: &str) -> &mut Self {
        if let Some(o) = self.overlays.last_mut() {
            o.link = Some((href.into(), title.into()));
        }
        self
    }

    /// A polyline through `points` (metres, in `frame`).
    pub fn path(
        &mut self,
        frame: Frame,
        points: &[[f64; 2]],
        style: Style,
        label: Option<&str>,
    ) -> &mut Self {
        let points = points.iter().map(|&p| self.to_local(frame, p)).collect();
        self.push(
            Shape::Path {
                points,
                closed: false,
            },
            style,
            label,
            "path",
        )
    }

    /// A closed outline through `points` (metres, in `frame`).
    pub(crate) fn polygon(
        &mut self,
        frame: Frame,
        points: &[[f64; 2]],
        style: Style,
        label: Option<&str>,
    ) -> &mut Self {
        let points = points.iter().map(|&p| self.to_local(frame, p)).collect();
        self.push(
            Shape::Path {
                points,
                closed: true,
            },
            style,
            label,
            "polygon",
        )
    }

    /// An ellipse: centre, semi-axes (metres) and the first axis's angle
    /// (radians, counter-clockwise from the frame's +x), e.g. a position's
    /// uncertainty.
    pub fn ellipse(
        &mut self,
        frame: Frame,
        centre: [f64; 2],
        radii: [f64; 2],
        angle: f64,
        style: Style,
        label: Option<&str>,
    ) -> &mut Self {
        let centre = self.to_local(frame, centre);
        let angle = self.angle_to_local(frame, angle);
        self.push(
            Shape::Ellipse {
                centre,
                radii,
                angle,
            },
            style,
            label,
            "ellipse",
        )
    }

    /// A box seen from above: centre, size (along `yaw`, across it; metres)
    /// and yaw (radians, counter-clockwise from the frame's +x), e.g. an
    /// obstacle found.
    pub fn rect(
        &mut self,
        frame: Frame,
        centre: [f64; 2],
        size: [f64; 2],
        yaw: f64,
        style: Style,
        label: Option<&str>,
    ) -> &mut Self {
        let (s, c) = yaw.sin_cos();
        let (hl, hw) = (size[0] / 2.0, size[1] / 2.0);
        let corners: Vec<[f64; 2]> = [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)]
            .iter()
            .map(|&(u, v)| [centre[0] + c * u - s * v, centre[1] + s * u + c * v])
            .map(|p| self.to_local(frame, p))
            .collect();
        self.push(
            Shape::Path {
                points: corners,
                closed: true,
            },
            style,
            label,
            "box",
        )
    }

    /// The robot at `pose` (metres, heading radians, in `frame`), with the
    /// camera's field of view when given.
    pub fn robot(
        &mut self,
        frame: Frame,
        pose: Pose2,
        fov: Option<FieldOfView>,
        label: Option<&str>,
    ) -> &mut Self {
        let local = match frame {
            Frame::Vision => pose,
            Frame::Robot => self.frame().robot_to_vision_local(pose),
        };
        let style = Style::line(colours::ROBOT, 0.35).filled(colours::ROBOT, 0.15);
        self.push(Shape::Robot { pose: local, fov }, style, label, "robot")
    }

    /// Another world's walls and footprints, in its own robot frame (which
    /// this plan shares): both worlds of a diff on one plan.
    pub fn other_world(&mut self, other: &World, style: Style, label: &str) -> &mut Self {
        for f in footprints(other) {
            let pts: Vec<[f64; 2]> = f
                .points
                .iter()
                .map(|&p| {
                    let r = other
                        .frame
                        .vision_local_to_robot(Pose2::new(p[0], p[1], 0.0));
                    [r.x, r.y]
                })
                .collect();
            let inst = &other.instances[f.instance];
            let name = format!("{label}: {}", inst.name);
            self.polygon(Frame::Robot, &pts, style.clone(), None);
            if let Some(o) = self.overlays.last_mut() {
                o.class = "other-world".into();
                o.label = self.options.labels.then_some(name);
            }
        }
        self.legend(label, style)
    }

    /// A legend entry for overlays drawn in `style`.
    pub fn legend(&mut self, label: &str, style: Style) -> &mut Self {
        self.legend.push((label.into(), style));
        self
    }

    /// The extent of the world (vision frame, metres): min and max corners.
    fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut add = |p: [f64; 2]| {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        };
        for f in footprints(self.world) {
            f.points.iter().for_each(|&p| add(p));
        }
        for o in &self.overlays {
            match &o.shape {
                Shape::Path { points, .. } => points.iter().for_each(|&p| add(p)),
                Shape::Ellipse { centre, radii, .. } => {
                    let r = radii[0].max(radii[1]);
                    add([centre[0] - r, centre[1] - r]);
                    add([centre[0] + r, centre[1] + r]);
                }
                Shape::Robot { pose, fov } => {
                    add([pose.x - 0.3, pose.y - 0.3]);
                    add([pose.x + 0.3, pose.y + 0.3]);
                    if let Some(f) = fov {
                        let cam = [
                            pose.x + f.forward_m * pose.theta.cos(),
                            pose.y + f.forward_m * pose.theta.sin(),
                        ];
                        for k in 0..=8 {
                            let a = pose.theta - f.half_angle + f.half_angle * k as f64 / 4.0;
                            add([cam[0] + f.range_m * a.cos(), cam[1] + f.range_m * a.sin()]);
                        }
                    }
                }
            }
        }
        // The vision origin and the robot origin are drawn too.
        add([0.0, 0.0]);
        let o = self.frame().robot_to_vision_local(Pose2::IDENTITY);
        add([o.x, o.y]);
        if !lo[0].is_finite() {
            return ([-1.0, -1.0], [1.0, 1.0]);
        }
        (lo, hi)
    }

    /// The plan as SVG text.
    pub fn to_svg(&self) -> String {
        Svg::new(self).finish()
    }
}

/// A number for the SVG: at most 4 decimals, no `-0`.
fn n(v: f64) -> String {
    let s = format!("{:.4}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.into()
    }
}

/// Text made safe for XML (and HTML) text and quoted attributes.
pub(crate) fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The colour of a ceiling at `t` in 0..1 (low blue to high orange).
fn ramp(t: f64) -> String {
    const STOPS: [(f64, [f64; 3]); 4] = [
        (0.0, [49.0, 104.0, 142.0]),
        (0.4, [53.0, 183.0, 121.0]),
        (0.7, [253.0, 231.0, 37.0]),
        (1.0, [240.0, 130.0, 40.0]),
    ];
    let t = t.clamp(0.0, 1.0);
    let k = STOPS
        .iter()
        .rposition(|s| s.0 <= t)
        .unwrap_or(0)
        .min(STOPS.len() - 2);
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let f = (t - a.0) / (b.0 - a.0);
    let c: Vec<u8> = (0..3)
        .map(|i| (a.1[i] + (b.1[i] - a.1[i]) * f).round() as u8)
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// A round length near `v` (1, 2 or 5 times a power of ten).
fn nice(v: f64) -> f64 {
    let p = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .rfind(|&x| x <= v)
        .unwrap_or(p)
}

struct Svg<'p, 'w> {
    plan: &'p Plan<'w>,
    out: String,
    /// World units per metre.
    per_m: f64,
    /// World units per millimetre of paper.
    per_mm: f64,
    scale: f64,
    lo: [f64; 2],
    hi: [f64; 2],
}

impl<'p, 'w> Svg<'p, 'w> {
    fn new(plan: &'p Plan<'w>) -> Svg<'p, 'w> {
        let m_per_unit = plan.world.units.metres();
        let (lo, hi) = plan.bounds();
        let extent_m = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-3);
        let scale = plan.options.scale.unwrap_or_else(|| {
            SCALES
                .iter()
                .copied()
                .find(|s| extent_m * 1000.0 / s <= 800.0)
                .unwrap_or(10000.0)
        });
        let per_m = 1.0 / m_per_unit;
        Svg {
            plan,
            out: String::new(),
            per_m,
            per_mm: scale / 1000.0 * per_m,
            scale,
            lo: [lo[0] * per_m, lo[1] * per_m],
            hi: [hi[0] * per_m, hi[1] * per_m],
        }
    }

    /// A vision-frame point (metres) as SVG coordinates (world units, y down).
    fn pt(&self, p: [f64; 2]) -> String {
        format!("{} {}", n(p[0] * self.per_m), n(-p[1] * self.per_m))
    }

    fn d(&self, points: &[[f64; 2]], closed: bool) -> String {
        let mut d = String::new();
        for (k, &p) in points.iter().enumerate() {
            let _ = write!(d, "{}{}", if k == 0 { "M" } else { " L" }, self.pt(p));
        }
        if closed {
            d.push_str(" Z");
        }
        d
    }

    fn style(&self, s: &Style) -> String {
        let mut a = format!(
            "stroke=\"{}\" stroke-width=\"{}\" fill=\"{}\"",
            s.stroke,
            n(s.width_mm * self.per_mm),
            s.fill.as_deref().unwrap_or("none")
        );
        if s.fill.is_some() {
            let _ = write!(a, " fill-opacity=\"{}\"", n(s.fill_opacity));
        }
        if s.dashed {
            let _ = write!(
                a,
                " stroke-dasharray=\"{} {}\"",
                n(2.0 * self.per_mm),
                n(1.2 * self.per_mm)
            );
        }
        a
    }

    fn text(&mut self, x: f64, y: f64, size_mm: f64, anchor: &str, class: &str, s: &str) {
        let _ = writeln!(
            self.out,
            "<text class=\"{class}\" x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{anchor}\">{}</text>",
            n(x),
            n(y),
            n(size_mm * self.per_mm),
            xml(s)
        );
    }

    fn finish(mut self) -> String {
        let w = self.plan.world;
        let mm = self.per_mm;
        let margin = 12.0 * mm;
        let panel = 70.0 * mm;
        let title_h = 14.0 * mm;
        let (x0, x1) = (self.lo[0] - margin, self.hi[0] + margin);
        let (y0, y1) = (-self.hi[1] - margin - title_h, -self.lo[1] + margin);
        let legend_h = (40.0 + 6.0 * 14.0) * mm;
        let (vw, vh) = (x1 - x0 + panel, (y1 - y0).max(legend_h + title_h));
        let _ = writeln!(
            self.out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}mm\" height=\"{}mm\" viewBox=\"{} {} {} {}\" font-family=\"DejaVu Sans, Liberation Sans, Arial, sans-serif\">",
            n(vw / mm),
            n(vh / mm),
            n(x0),
            n(y0),
            n(vw),
            n(vh)
        );
        let _ = writeln!(
            self.out,
            "<title>{} seen from above, 1:{} ({}; vision frame, y up)</title>",
            xml(&w.name),
            n(self.scale),
            w.units
        );
        let _ = writeln!(
            self.out,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
            n(x0),
            n(y0),
            n(vw),
            n(vh)
        );
        let prints = footprints(self.plan.world);
        let kinds = kinds(self.plan.world);
        // Floors (free space), then ceiling cells tinted by height.
        self.floors(&prints, &kinds);
        let heights = self.ceiling_heights();
        self.ceilings(&heights);
        // Walls: the floor polygons' outlines.
        self.walls(&prints, &kinds);
        // Obstacles: doors, fixtures, movable obstacles.
        self.obstacles(&prints, &kinds);
        self.labels(&prints, &kinds);
        self.overlays();
        self.axes();
        self.scale_bar(x0 + margin, y1 - margin / 2.0);
        self.legend_panel(x1, y0, &heights);
        let _ = writeln!(self.out, "</svg>");
        self.out
    }

    /// The enclosures' floor polygons: free space.
    fn floors(&mut self, prints: &[Footprint], kinds: &[(Kind, Option<DoorState>)]) {
        let w = self.plan.world;
        let _ = writeln!(self.out, "<g id=\"floors\">");
        for f in prints
            .iter()
            .filter(|f| kinds[f.instance].0 == Kind::Enclosure)
        {
            let g = &w.polyhedra[w.instances[f.instance].class].polygons[f.polygon];
            if g.role == Role::Floor {
                let _ = writeln!(
                    self.out,
                    "<path class=\"floor\" data-instance=\"{}\" data-polygon=\"{}\" d=\"{}\" fill=\"{}\" stroke=\"none\"/>",
                    xml(&w.instances[f.instance].name),
                    xml(&g.id),
                    self.d(&f.points, true),
                    colours::FLOOR
                );
            }
        }
        let _ = writeln!(self.out, "</g>");
    }

    /// The enclosures' ceiling cells, tinted by height.
    fn ceilings(&mut self, heights: &[f64]) {
        let w = self.plan.world;
        let _ = writeln!(self.out, "<g id=\"ceilings\">");
        for inst in &w.instances {
            let ph = &w.polyhedra[inst.class];
            if ph.obstacle {
                continue;
            }
            for g in ph.polygons.iter().filter(|g| g.role == Role::Ceiling) {
                let z = inst.position[2] + g.z;
                let pts = inst.place_outline(g);
                let _ = writeln!(
                    self.out,
                    "<path class=\"ceiling\" data-instance=\"{}\" data-polygon=\"{}\" data-height=\"{}\" d=\"{}\" fill=\"{}\" fill-opacity=\"0.3\" stroke=\"none\"/>",
                    xml(&inst.name),
                    xml(&g.id),
                    n(z * self.per_m),
                    self.d(&pts, true),
                    self.ceiling_colour(heights, z)
                );
            }
        }
        let _ = writeln!(self.out, "</g>");
    }

    /// The floor polygons' outlines.
    fn walls(&mut self, prints: &[Footprint], kinds: &[(Kind, Option<DoorState>)]) {
        let w = self.plan.world;
        let mm = self.per_mm;
        let _ = writeln!(
            self.out,
            "<g id=\"walls\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"miter\">",
            colours::WALL,
            n(0.6 * mm)
        );
        for f in prints
            .iter()
            .filter(|f| kinds[f.instance].0 == Kind::Enclosure)
        {
            let g = &w.polyhedra[w.instances[f.instance].class].polygons[f.polygon];
            let _ = writeln!(
                self.out,
                "<path class=\"wall\" data-instance=\"{}\" data-polygon=\"{}\" d=\"{}\"/>",
                xml(&w.instances[f.instance].name),
                xml(&g.id),
                self.d(&f.points, true)
            );
        }
        let _ = writeln!(self.out, "</g>");
    }

    /// Doors (with their hinges and an open door's swing), fixtures and
    /// movable obstacles.
    fn obstacles(&mut self, prints: &[Footprint], kinds: &[(Kind, Option<DoorState>)]) {
        let w = self.plan.world;
        let mm = self.per_mm;
        let _ = writeln!(self.out, "<g id=\"obstacles\">");
        for f in prints
            .iter()
            .filter(|f| kinds[f.instance].0 != Kind::Enclosure)
        {
            let inst = &w.instances[f.instance];
            let ph = &w.polyhedra[inst.class];
            let (kind, state) = kinds[f.instance];
            let (class, colour) = match kind {
                Kind::Door => ("door", colours::DOOR),
                Kind::Fixture => ("fixture", colours::FIXTURE),
                _ => ("obstacle", colours::OBSTACLE),
            };
            let colour = self
                .plan
                .options
                .class_colours
                .get(&ph.class)
                .map_or(colour, String::as_str);
            let state_attr = state.map_or(String::new(), |s| {
                format!(
                    " data-state=\"{}\"",
                    if s == DoorState::Closed {
                        "closed"
                    } else {
                        "open"
                    }
                )
            });
            // A flat patch (a ceiling light) is drawn as an outline only.
            let flat = f.z.1 - f.z.0 <= 0.0;
            let _ = writeln!(
                self.out,
                "<path class=\"{class}\" data-instance=\"{}\" data-class=\"{}\" data-polygon=\"{}\"{state_attr} d=\"{}\" fill=\"{}\" fill-opacity=\"{}\" stroke=\"{colour}\" stroke-width=\"{}\"{}/>",
                xml(&inst.name),
                xml(&ph.class),
                xml(&ph.polygons[f.polygon].id),
                self.d(&f.points, true),
                if flat { "none" } else { colour },
                if flat { "0" } else { "0.85" },
                n(0.2 * mm),
                if flat {
                    format!(" stroke-dasharray=\"{} {}\"", n(1.0 * mm), n(0.8 * mm))
                } else {
                    String::new()
                }
            );
            if kind == Kind::Door {
                let hinge = inst.place(inst.pivot, 0.0);
                let _ = writeln!(
                    self.out,
                    "<circle class=\"hinge\" data-instance=\"{}\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\"/>",
                    xml(&inst.name),
                    n(hinge.x * self.per_m),
                    n(-hinge.y * self.per_m),
                    n(0.6 * mm),
                    colours::WALL
                );
                // An open door's swing: an arc from its leaf back to the wall side.
                if state == Some(DoorState::Open)
                    && let Some((a, b, _)) = long_axis(&f.points)
                {
                    let r = dist(a, b) * self.per_m;
                    let _ = writeln!(
                        self.out,
                        "<circle class=\"swing\" data-instance=\"{}\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-dasharray=\"{} {}\"/>",
                        xml(&inst.name),
                        n(hinge.x * self.per_m),
                        n(-hinge.y * self.per_m),
                        n(r),
                        colours::DOOR,
                        n(0.15 * mm),
                        n(1.0 * mm),
                        n(1.0 * mm)
                    );
                }
            }
        }
        let _ = writeln!(self.out, "</g>");
    }

    /// Each instance's name (with `labels`), at an enclosure's first corner
    /// or an obstacle's centre.
    fn labels(&mut self, prints: &[Footprint], kinds: &[(Kind, Option<DoorState>)]) {
        let w = self.plan.world;
        if self.plan.options.labels {
            let _ = writeln!(self.out, "<g id=\"labels\" fill=\"#000000\">");
            let mut done = std::collections::BTreeSet::new();
            for f in prints {
                if !done.insert(f.instance) {
                    continue;
                }
                let c = if kinds[f.instance].0 == Kind::Enclosure {
                    f.points.first().copied().unwrap_or_default()
                } else {
                    centroid(&f.points)
                };
                let name = w.instances[f.instance].name.clone();
                self.text(
                    c[0] * self.per_m,
                    -c[1] * self.per_m,
                    2.0,
                    "middle",
                    "label",
                    &name,
                );
            }
            let _ = writeln!(self.out, "</g>");
        }
    }

    /// Distinct ceiling heights (metres), low to high.
    fn ceiling_heights(&self) -> Vec<f64> {
        let w = self.plan.world;
        let mut hs: Vec<f64> = w
            .instances
            .iter()
            .filter(|i| !w.polyhedra[i.class].obstacle)
            .flat_map(|i| {
                w.polyhedra[i.class]
                    .polygons
                    .iter()
                    .filter(|g| g.role == Role::Ceiling)
                    .map(move |g| i.position[2] + g.z)
            })
            .collect();
        hs.sort_by(f64::total_cmp);
        hs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        hs
    }

    fn ceiling_colour(&self, heights: &[f64], z: f64) -> String {
        match heights {
            [] | [_] => ramp(0.5),
            [lo, .., hi] => ramp((z - lo) / (hi - lo)),
        }
    }

    fn overlays(&mut self) {
        let _ = writeln!(self.out, "<g id=\"overlays\">");
        for o in &self.plan.overlays {
            let style = self.style(&o.style);
            if let Some((href, title)) = &o.link {
                let _ = writeln!(
                    self.out,
                    "<a href=\"{}\"><title>{}</title>",
                    xml(href),
                    xml(title)
                );
            }
            let label_at = match &o.shape {
                Shape::Path { points, closed } => {
                    let _ = writeln!(
                        self.out,
                        "<path class=\"{}\" d=\"{}\" {style} stroke-linejoin=\"round\"/>",
                        o.class,
                        self.d(points, *closed)
                    );
                    points.first().copied()
                }
                Shape::Ellipse {
                    centre,
                    radii,
                    angle,
                } => {
                    let _ = writeln!(
                        self.out,
                        "<ellipse class=\"{}\" cx=\"0\" cy=\"0\" rx=\"{}\" ry=\"{}\" transform=\"translate({}) rotate({})\" {style}/>",
                        o.class,
                        n(radii[0] * self.per_m),
                        n(radii[1] * self.per_m),
                        self.pt(*centre).replace(' ', ","),
                        n(-angle.to_degrees())
                    );
                    Some([centre[0] + radii[0].max(radii[1]), centre[1]])
                }
                Shape::Robot { pose, fov } => {
                    let c = [pose.x, pose.y];
                    if let Some(f) = fov {
                        let cam = [
                            pose.x + f.forward_m * pose.theta.cos(),
                            pose.y + f.forward_m * pose.theta.sin(),
                        ];
                        let ray =
                            |a: f64| [cam[0] + f.range_m * a.cos(), cam[1] + f.range_m * a.sin()];
                        let (l, r) = (
                            ray(pose.theta + f.half_angle),
                            ray(pose.theta - f.half_angle),
                        );
                        let rr = n(f.range_m * self.per_m);
                        let _ = writeln!(
                            self.out,
                            "<path class=\"fov\" d=\"M{} L{} A{rr} {rr} 0 0 1 {} Z\" fill=\"{}\" fill-opacity=\"0.12\" stroke=\"{}\" stroke-width=\"{}\"/>",
                            self.pt(cam),
                            self.pt(l),
                            self.pt(r),
                            colours::ROBOT,
                            colours::ROBOT,
                            n(0.15 * self.per_mm)
                        );
                    }
                    // The robot: a disc of 0.25 m with a heading line.
                    let nose = [
                        pose.x + 0.35 * pose.theta.cos(),
                        pose.y + 0.35 * pose.theta.sin(),
                    ];
                    let _ = writeln!(
                        self.out,
                        "<circle class=\"robot\" cx=\"{}\" cy=\"{}\" r=\"{}\" {style}/>",
                        n(pose.x * self.per_m),
                        n(-pose.y * self.per_m),
                        n(0.25 * self.per_m)
                    );
                    let _ = writeln!(
                        self.out,
                        "<path class=\"heading\" d=\"M{} L{}\" stroke=\"{}\" stroke-width=\"{}\"/>",
                        self.pt(c),
                        self.pt(nose),
                        colours::ROBOT,
                        n(0.4 * self.per_mm)
                    );
                    Some([pose.x + 0.3, pose.y + 0.3])
                }
            };
            if let (Some(l), Some(p)) = (&o.label, label_at) {
                let (x, y) = (p[0] * self.per_m, -p[1] * self.per_m);
                let l = l.clone();
                self.text(x, y, 2.2, "start", "overlay-label", &l);
            }
            if o.link.is_some() {
                let _ = writeln!(self.out, "</a>");
            }
        }
        let _ = writeln!(self.out, "</g>");
    }

    /// The vision frame's axes at its origin, and the robot frame's at its.
    fn axes(&mut self) {
        let len = 15.0 * self.per_mm / self.per_m; // metres
        let _ = writeln!(self.out, "<g id=\"axes\">");
        let origin = self.plan.frame().robot_to_vision_local(Pose2::IDENTITY);
        for (name, o, theta, colour) in [
            ("vision", [0.0, 0.0], 0.0, colours::VISION_AXES),
            (
                "robot",
                [origin.x, origin.y],
                origin.theta,
                colours::ROBOT_AXES,
            ),
        ] {
            for (axis, a) in [("x", theta), ("y", theta + std::f64::consts::FRAC_PI_2)] {
                let tip = [o[0] + len * a.cos(), o[1] + len * a.sin()];
                let _ = writeln!(
                    self.out,
                    "<path class=\"axis\" data-frame=\"{name}\" data-axis=\"{axis}\" d=\"M{} L{}\" stroke=\"{colour}\" stroke-width=\"{}\"/>",
                    self.pt(o),
                    self.pt(tip),
                    n(0.5 * self.per_mm)
                );
                let t = [o[0] + 1.15 * len * a.cos(), o[1] + 1.15 * len * a.sin()];
                self.text(
                    t[0] * self.per_m,
                    -t[1] * self.per_m,
                    2.5,
                    "middle",
                    "axis-label",
                    &format!("{axis} {name}"),
                );
            }
        }
        let _ = writeln!(self.out, "</g>");
    }

    fn scale_bar(&mut self, x: f64, y: f64) {
        let units = self.plan.world.units;
        let len = nice(50.0 * self.per_mm); // world units
        let h = 1.5 * self.per_mm;
        let _ = writeln!(self.out, "<g id=\"scale-bar\">");
        for k in 0..2 {
            let _ = writeln!(
                self.out,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" stroke=\"#000000\" stroke-width=\"{}\"/>",
                n(x + k as f64 * len / 2.0),
                n(y - h),
                n(len / 2.0),
                n(h),
                if k == 0 { "#000000" } else { "#ffffff" },
                n(0.2 * self.per_mm)
            );
        }
        self.text(x, y - 2.0 * h, 2.5, "start", "scale", "0");
        self.text(
            x + len,
            y - 2.0 * h,
            2.5,
            "end",
            "scale",
            &format!("{} {units}", n(len)),
        );
        let metres = len * units.metres();
        self.text(
            x + len + 2.0 * self.per_mm,
            y,
            2.5,
            "start",
            "scale",
            &format!("1:{} ({} m)", n(self.scale), n(metres)),
        );
        let _ = writeln!(self.out, "</g>");
    }

    fn legend_panel(&mut self, x: f64, y: f64, heights: &[f64]) {
        let mm = self.per_mm;
        let w = self.plan.world;
        let x = x + 4.0 * mm;
        let mut y = y + 8.0 * mm;
        let _ = writeln!(self.out, "<g id=\"legend\">");
        let title = format!("{} ({})", w.name, w.units);
        self.text(x, y, 3.5, "start", "title", &title);
        y += 7.0 * mm;
        let mut entries: Vec<(String, String, bool)> = vec![
            ("free space (floor)".into(), colours::FLOOR.into(), true),
            ("wall".into(), colours::WALL.into(), false),
            ("door (dot: hinge)".into(), colours::DOOR.into(), true),
            ("fixture".into(), colours::FIXTURE.into(), true),
            ("obstacle".into(), colours::OBSTACLE.into(), true),
        ];
        let u = w.units;
        for &z in heights {
            let c = self.ceiling_colour(heights, z);
            entries.push((
                format!("ceiling {} {u} ({} m)", n(z * self.per_m), n(z)),
                c,
                true,
            ));
        }
        for (label, colour, filled) in entries {
            let _ = writeln!(
                self.out,
                "<rect class=\"swatch\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" stroke=\"{}\" stroke-width=\"{}\"/>",
                n(x),
                n(y - 2.5 * mm),
                n(5.0 * mm),
                n(3.0 * mm),
                if filled { colour.as_str() } else { "none" },
                if filled { "#666666" } else { colour.as_str() },
                n(if filled { 0.15 } else { 0.6 } * mm)
            );
            self.text(x + 7.0 * mm, y, 2.5, "start", "legend", &label);
            y += 5.0 * mm;
        }
        for (label, style) in &self.plan.legend.clone() {
            let s = self.style(style);
            let _ = writeln!(
                self.out,
                "<path class=\"swatch\" d=\"M{} {} L{} {}\" {s}/>",
                n(x),
                n(y - 1.0 * mm),
                n(x + 5.0 * mm),
                n(y - 1.0 * mm)
            );
            self.text(x + 7.0 * mm, y, 2.5, "start", "legend", label);
            y += 5.0 * mm;
        }
        let _ = writeln!(self.out, "</g>");
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Why a plan could not be rasterised.
#[cfg(feature = "plan-png")]
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum RasterError {
    /// The SVG cannot be parsed back (the words say why).
    #[error("the plan's SVG cannot be read back: {0}")]
    #[diagnostic(code(plan::svg))]
    Svg(String),
    /// The raster would be too large (width, height in pixels).
    #[error("the plan is too large to rasterise ({0} x {1} px)")]
    #[diagnostic(code(plan::size), help("pass a smaller scale (a larger 1:N)"))]
    Size(u32, u32),
}

/// The plan as an RGBA image, `px_per_mm` pixels a millimetre of paper
/// (at most 8000 pixels a side). Text uses the system's fonts.
#[cfg(feature = "plan-png")]
pub fn rasterize(svg: &str, px_per_mm: f64) -> Result<image::RgbaImage, RasterError> {
    use resvg::usvg;
    let fonts = usvg::FontdbResolver::new(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_system_fonts();
        db.set_sans_serif_family("DejaVu Sans");
        db
    });
    let resolvers = usvg::Resolvers {
        font: &fonts,
        ..usvg::Resolvers::default()
    };
    let tree = usvg::Tree::from_str(svg, &usvg::Options::default(), &resolvers)
        .map_err(|e| RasterError::Svg(e.to_string()))?;
    let size = tree.size();
    // usvg sizes are CSS pixels (96 a inch): millimetres are px / 96 * 25.4.
    let k = px_per_mm * 25.4 / 96.0;
    let (w, h) = (
        (size.width() as f64 * k).ceil(),
        (size.height() as f64 * k).ceil(),
    );
    if !(w >= 1.0 && h >= 1.0 && w <= 8000.0 && h <= 8000.0) {
        return Err(RasterError::Size(w as u32, h as u32));
    }
    let (w, h) = (w as u32, h as u32);
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h).ok_or(RasterError::Size(w, h))?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(k as f32, k as f32),
        &mut pixmap.as_mut(),
    );
    image::RgbaImage::from_raw(w, h, pixmap.take()).ok_or(RasterError::Size(w, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_never_negative_zero() {
        assert_eq!(n(-0.00001), "0");
        assert_eq!(n(12.5), "12.5");
        assert_eq!(n(-1.23456), "-1.2346");
        assert_eq!(n(100.0), "100");
        assert_eq!(nice(196.0), 100.0);
        assert_eq!(nice(250.0), 200.0);
        assert_eq!(ramp(0.0), "#31688e");
    }
}
