//! `modelsight world from-sonar`: a world from sonar-mapped wall segments.

use std::path::PathBuf;
use std::process::ExitCode;

use miette::IntoDiagnostic;
use modelsight::config::Document;
use modelsight::units::Units;
use modelsight::world::sonar::{SegmentFormat, SonarOptions, from_sonar, parse_segments};

/// Lengths are in `--units` (default metres), like the segments.
#[derive(Debug, clap::Args)]
pub struct FromSonarArgs {
    /// Wall segments in the robot's global frame (REP 103): `.csv` (x1,y1,x2,y2[,weight]), `.ron` or `.json`.
    pub segments: PathBuf,
    /// Where to write the world (RON).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Ceiling height.
    #[arg(long)]
    pub height: f64,
    /// Unit of the segments, of every length option and of the world written.
    #[arg(long, default_value = "m")]
    pub units: Units,
    /// Snap every wall to one orthogonal grid (walls meet at right angles, as the thesis assumes).
    #[arg(long)]
    pub orthogonal: bool,
    /// Segments whose ends lie within this distance of one line are one wall [default: 0.05 m].
    #[arg(long)]
    pub snap_tol: Option<f64>,
    /// Segments within this many degrees of one direction may share a line.
    #[arg(long, default_value_t = 10.0)]
    pub angle_tol: f64,
    /// The widest hole filled in as wall, and the farthest a wall is extended to its corner [default: 0.4 m].
    #[arg(long)]
    pub gap_max: Option<f64>,
    /// Holes at least this wide are doorways [default: 0.6 m].
    #[arg(long)]
    pub door_min: Option<f64>,
    /// Holes at most this wide are doorways; wider ones are open sides [default: 2.0 m].
    #[arg(long)]
    pub door_max: Option<f64>,
    /// Height of a doorway's jamb ceiling [default: 84 in, as the Spanagel model's].
    #[arg(long)]
    pub door_height: Option<f64>,
    /// Depth of a doorway's jamb (the wall's thickness) [default: 5.3 in, as the Spanagel model's].
    #[arg(long)]
    pub jamb_depth: Option<f64>,
    /// Close one open side up to this wide with an inferred wall [default: 0, never].
    #[arg(long)]
    pub close_max: Option<f64>,
    /// The world's name.
    #[arg(long, default_value = "sonar_map")]
    pub name: String,
    /// Print the merges, snaps, joins, doorways and the worst residual.
    #[arg(long)]
    pub report: bool,
    /// Also write a palette for `render --palette`: the shipped Spanagel one
    /// with the hall's colours under this world's class.
    #[arg(long)]
    pub palette: Option<PathBuf>,
}

pub fn run(a: FromSonarArgs) -> miette::Result<ExitCode> {
    super::check_outputs(&[&a.segments], &[Some(&a.output), a.palette.as_deref()])?;
    let Some(format) = SegmentFormat::from_path(&a.segments) else {
        return Err(super::usage_with_help(
            "usage::segments_format",
            "name the file .csv, .ron or .json",
            format!(
                "cannot tell the format of {} from its name",
                super::shown(&a.segments)
            ),
        ));
    };
    let k = a.units.metres();
    let mut o = SonarOptions::new(a.height * k);
    o.orthogonal = a.orthogonal;
    o.angle_tol_deg = a.angle_tol;
    let set = |v: Option<f64>, d: &mut f64| {
        if let Some(v) = v {
            *d = v * k;
        }
    };
    set(a.snap_tol, &mut o.snap_tol);
    set(a.gap_max, &mut o.gap_max);
    set(a.door_min, &mut o.door_min);
    set(a.door_max, &mut o.door_max);
    set(a.door_height, &mut o.door_height);
    set(a.jamb_depth, &mut o.jamb_depth);
    set(a.close_max, &mut o.close_max);
    o.name = a.name;
    if let Some((flag, reason)) = o.problems().into_iter().next() {
        return Err(super::usage(
            "usage::sonar_option",
            format!("{flag} {reason}"),
        ));
    }
    let doc = Document::read(&a.segments)?;
    let segments = parse_segments(&doc, format, a.units)?;
    let world = match from_sonar(&segments, &o, a.units, &super::shown(&a.segments)) {
        Ok(w) => w,
        Err(modelsight::world::sonar::SonarError::Invalid { detail, text }) => {
            super::write_output(&a.output, text.as_bytes())?;
            return Err(miette::miette!(
                code = "sonar::invalid_world",
                help = "this is a bug in from-sonar or an input it did not foresee",
                "the generated world does not validate: {detail}; written to {} for inspection",
                super::shown(&a.output)
            ));
        }
        Err(e) => return Err(e.into()),
    };
    if a.report {
        outln!("{}", world.report.to_string().trim_end());
    }
    let palette = a
        .palette
        .as_ref()
        .map(|p| palette_for(&o.name).map(|t| (p, t)))
        .transpose()?;
    super::write_output(&a.output, world.text.as_bytes())?;
    outln!("wrote {}", super::shown(&a.output));
    if let Some((path, text)) = palette {
        super::write_output(path, text.as_bytes())?;
        outln!("wrote {}", super::shown(path));
    }
    Ok(ExitCode::SUCCESS)
}

/// The shipped palette's lighting, default and `box` material, with its hall
/// (`front_hall`) colours under `class`: what `render` needs to shade a
/// generated world as it shades the Spanagel hall.
fn palette_for(class: &str) -> miette::Result<String> {
    use modelsight::view::render::Palette;
    let shipped = modelsight::pipeline::shipped_palette()?;
    let mut classes = std::collections::BTreeMap::new();
    for (from, to) in [("front_hall", class), ("box", "box")] {
        if let Some(m) = shipped.classes.get(from) {
            classes.insert(to.to_string(), m.clone());
        }
    }
    let palette = Palette {
        name: format!("{class} (from the {} palette)", shipped.name),
        classes,
        ..shipped
    };
    let body = ron::ser::to_string_pretty(
        &palette,
        ron::ser::PrettyConfig::default()
            .struct_names(true)
            .extensions(
                ron::extensions::Extensions::IMPLICIT_SOME
                    | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
            ),
    )
    .into_diagnostic()?;
    let text = format!(
        "// Written by `modelsight world from-sonar --palette`: the shipped Spanagel palette's\n// lighting and colours, the hall's under the generated world's class `{class}`.\n{body}\n"
    );
    // It must load as `render` will load it.
    Palette::from_document(&Document::from_text("<palette>", text.clone()))?;
    Ok(text)
}
