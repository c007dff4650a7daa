//! `modelsight world info|import-c|export` (and the dispatch of `from-sonar`, `fmt`, `plan`, `diff`)

use std::path::PathBuf;
use std::process::ExitCode;

use miette::IntoDiagnostic;
use modelsight::config::{Document, Severity};
use modelsight::export::{Format, export};
use modelsight::frames::{FrameTransform, HeadingZero};
use modelsight::units::Units;
use modelsight::world::World;
use modelsight::world::legacy::{ImportOptions, import_c};

#[derive(Debug, clap::Subcommand)]
pub enum WorldCommand {
    /// Counts, bounding box and classes of a world.
    Info {
        file: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Convert a legacy C construction file (add_world, add_ph, add_pg, ...) to a RON world.
    #[command(name = "import-c")]
    ImportC {
        /// The legacy `.h` file.
        file: PathBuf,
        /// Where to write the RON world.
        #[arg(short, long)]
        output: PathBuf,
        /// Units of the legacy file (default: its directive, else inch).
        #[arg(long)]
        units: Option<Units>,
        /// Vision-to-robot transform `ROT_DEG,TX,TY,plus_x|plus_y` (default: the file's directive, else identity).
        #[arg(long, allow_hyphen_values = true)]
        vision_to_robot: Option<String>,
    },
    /// A world from sonar-mapped wall segments (thesis VII.B.2): merged, joined into one enclosure, extruded.
    #[command(name = "from-sonar")]
    FromSonar(super::sonar::FromSonarArgs),
    /// The world from above as SVG (and PNG), to scale: floors, walls, doors, ceilings by height, obstacles, poses.
    Plan(super::plan::PlanArgs),
    /// What changed in meaning between two worlds: instances, classes, walls, ceilings, doors; exit 1 when they differ.
    Diff(super::diff::DiffArgs),
    /// The canonical layout of RON files, comments kept; `--check` names the files that would change (exit 1).
    Fmt(super::fmt::FmtArgs),
    /// A world with a run's confirmed tracks (report.json's map) added as boxes; gone tracks listed, not deleted.
    #[command(name = "add-obstacles")]
    AddObstacles(super::add_obstacles::Args),
    /// The world's surfaces (walls, doors, floor, ceilings) as an SDF world for Gazebo or binary glTF 2.0, robot frame, metres.
    Export {
        /// The RON world.
        file: PathBuf,
        /// `sdf`: SDF 1.9, one static model per instance; `gltf`: binary glTF 2.0 (`.glb`).
        #[arg(long, value_enum)]
        format: ExportFormat,
        /// Where to write the file (written whole or not at all).
        #[arg(short, long)]
        output: PathBuf,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    /// SDF 1.9 (XML) for Gazebo.
    Sdf,
    /// Binary glTF 2.0 (`.glb`).
    Gltf,
}

pub fn run(c: WorldCommand) -> miette::Result<ExitCode> {
    match c {
        WorldCommand::FromSonar(a) => super::sonar::run(a),
        WorldCommand::Fmt(a) => super::fmt::run(a),
        WorldCommand::Plan(a) => super::plan::run(a),
        WorldCommand::Diff(a) => super::diff::run(a),
        WorldCommand::AddObstacles(a) => super::add_obstacles::run(a),
        WorldCommand::Info { file, json } => {
            let (world, warnings) = World::load(&file)?;
            super::note_warnings(&warnings);
            let info = world.info();
            if json {
                outln!("{}", serde_json::to_string_pretty(&info).into_diagnostic()?);
            } else {
                let c = &info.counts;
                outln!("world    {} ({})", info.name, super::shown(&file));
                outln!("units    {}", info.units);
                outln!(
                    "counts   {} polyhedra, {} polygons, {} vertices, {} vertical edges, {} ceiling links, {} instances",
                    c.polyhedra,
                    c.polygons,
                    c.vertices,
                    c.vertical_edges,
                    c.ceilings,
                    c.instances
                );
                if let Some(b) = &info.bbox {
                    outln!(
                        "bbox     x {} .. {}, y {} .. {}, z {} .. {} ({})",
                        b.min[0],
                        b.max[0],
                        b.min[1],
                        b.max[1],
                        b.min[2],
                        b.max[2],
                        info.units
                    );
                }
                outln!("classes");
                for (k, n) in &info.classes {
                    outln!("  {k:<24} {n}");
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        WorldCommand::ImportC {
            file,
            output,
            units,
            vision_to_robot,
        } => {
            let vision_to_robot = vision_to_robot
                .map(|s| parse_transform(&s))
                .transpose()
                .map_err(|e| super::usage("usage::vision_to_robot", e.to_string()))?;
            super::check_outputs(&[&file], &[Some(&output)])?;
            let doc = Document::read(&file)?;
            let import = import_c(
                &doc.text,
                &ImportOptions {
                    units,
                    vision_to_robot,
                },
            );
            let diags = doc.locate(import.issues);
            for d in &diags {
                errout!("{}", modelsight::output::render(d));
            }
            let errors = diags
                .iter()
                .filter(|d| d.severity == Severity::Error)
                .count();
            if errors > 0 {
                errln!(
                    "{}: {errors} error(s); nothing written",
                    super::shown(&file)
                );
                return Ok(ExitCode::from(super::Exit::Invalid));
            }
            // Check the result as `validate` would, so a bad import is caught here.
            let out_doc = Document::from_text(super::shown(&output), import.ron.clone());
            if let Err(e) = World::from_document(&out_doc) {
                errout!("{}", modelsight::output::render(&e));
                errln!(
                    "{}: the imported world does not validate; written anyway for inspection",
                    super::shown(&output)
                );
                super::write_output(&output, import.ron.as_bytes())?;
                return Ok(ExitCode::from(super::Exit::Invalid));
            }
            super::write_output(&output, import.ron.as_bytes())?;
            outln!("wrote {}", super::shown(&output));
            Ok(ExitCode::SUCCESS)
        }
        WorldCommand::Export {
            file,
            format,
            output,
        } => {
            super::check_outputs(&[&file], &[Some(&output)])?;
            let (world, warnings) = World::load(&file)?;
            super::note_warnings(&warnings);
            let format = match format {
                ExportFormat::Sdf => Format::Sdf,
                ExportFormat::Gltf => Format::Glb,
            };
            let bytes = export(&world, format)?;
            super::write_output(&output, &bytes)?;
            outln!("wrote {}", super::shown(&output));
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn parse_transform(s: &str) -> Result<FrameTransform, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [r, tx, ty, h] = parts.as_slice() else {
        return Err(format!(
            "--vision-to-robot expects ROT_DEG,TX,TY,plus_x|plus_y, got `{s}`"
        ));
    };
    let nums = super::parse_numbers(&format!("{r},{tx},{ty}"), 3, "--vision-to-robot")?;
    let heading_zero = match *h {
        "plus_x" => HeadingZero::PlusX,
        "plus_y" => HeadingZero::PlusY,
        o => return Err(format!("heading zero axis `{o}` must be plus_x or plus_y")),
    };
    Ok(FrameTransform {
        rotation_deg: nums[0],
        translation: (nums[1], nums[2]),
        heading_zero,
    })
}
