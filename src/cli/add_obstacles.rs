//! `modelsight world add-obstacles REPORT.json --world W.ron -o W2.ron`: the
//! confirmed tracks of a run's map added to its world as boxes.

use std::path::PathBuf;
use std::process::ExitCode;

use miette::IntoDiagnostic;
use modelsight::config::Document;
use modelsight::map::{add_obstacles, read_report_map};
use modelsight::world::World;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run's report.json (or its directory).
    pub report: PathBuf,
    /// The world the run used (RON).
    #[arg(long)]
    pub world: PathBuf,
    /// Where to write the world with the tracks added.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Only confirmed tracks seen at least this many times.
    #[arg(long, default_value_t = 1)]
    pub min_sightings: u32,
}

pub fn run(a: Args) -> miette::Result<ExitCode> {
    let report = if a.report.is_dir() {
        a.report.join("report.json")
    } else {
        a.report.clone()
    };
    super::check_outputs(&[&report, &a.world], &[Some(&a.output)])?;
    let bytes = modelsight::input::read_limited(&report, 1 << 34).map_err(|e| {
        miette::miette!(
            code = "io::read",
            "cannot read {}: {e}",
            super::shown(&report)
        )
    })?;
    let map = read_report_map(&bytes)
        .map_err(|why| miette::miette!(code = "map::report", "{}: {why}", super::shown(&report)))?;
    let doc = Document::read(&a.world)?;
    let (world, warnings) = World::from_document(&doc)?;
    super::note_warnings(&warnings);
    if world.frame.transform != map.settings.vision_to_robot || world.units != map.settings.units {
        return Err(miette::miette!(
            code = "map::world_frame",
            help = "give the world the run used (its `vision_to_robot` and units place the map)",
            "{} is not the world {} was made with: its vision frame differs",
            super::shown(&a.world),
            super::shown(&report)
        ));
    }
    let added = add_obstacles(
        &super::shown(&a.output),
        &doc.text,
        &world,
        &map.tracks,
        &map.run,
        a.min_sightings,
    )?;
    modelsight::output::write_atomic(&a.output, added.text.as_bytes()).into_diagnostic()?;
    outln!(
        "wrote {}: {} box(es) added from {}",
        super::shown(&a.output),
        added.added.len(),
        super::shown(&report)
    );
    for b in &added.added {
        outln!(
            "  track {} -> `{}`: {:.2} x {:.2} m, {:.2} m high{}",
            b.track,
            b.name,
            b.width_m,
            b.depth_m,
            b.height_m,
            if b.depth_seen {
                ""
            } else {
                " (depth not seen: as deep as wide)"
            }
        );
    }
    if !added.too_few.is_empty() {
        let ids: Vec<String> = added.too_few.iter().map(|t| t.id.to_string()).collect();
        outln!(
            "  left out (fewer than {} sightings): track(s) {}",
            a.min_sightings,
            ids.join(", ")
        );
    }
    for t in &added.gone {
        outln!(
            "  gone (not deleted; check the world): track {} at ({:.3}, {:.3}) m map, ({:.2}, {:.2}) {} vision, last seen at {} ns",
            t.id,
            t.position_m.x,
            t.position_m.y,
            t.position_vision.x,
            t.position_vision.y,
            world.units,
            t.last_stamp_ns
        );
    }
    Ok(ExitCode::SUCCESS)
}
