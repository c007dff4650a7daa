//! `modelsight world fmt FILES... [--check]`: the canonical layout of RON
//! files (see [`modelsight::world::fmt`]).

use std::path::PathBuf;
use std::process::ExitCode;

use miette::IntoDiagnostic;
use modelsight::config::{Document, Issue};
use modelsight::world::fmt::format_text;

#[derive(Debug, clap::Args)]
pub struct FmtArgs {
    /// RON files of any kind modelsight reads (worlds, cameras, thresholds,
    /// palettes, obstacles, run manifests, scenarios, sonar segments).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Change nothing: name the files that would change, and exit 1 if any would.
    #[arg(long)]
    pub check: bool,
}

/// What became of one file.
enum Outcome {
    Same,
    Changed,
    Failed,
}

pub fn run(a: FmtArgs) -> miette::Result<ExitCode> {
    let (mut changed, mut failed) = (0usize, 0usize);
    for f in &a.files {
        match one(f, a.check)? {
            Outcome::Same => {}
            Outcome::Changed => changed += 1,
            Outcome::Failed => failed += 1,
        }
    }
    let n = a.files.len();
    if a.check {
        if changed > 0 || failed > 0 {
            errln!(
                "{changed} of {n} file(s) would be reformatted{}; run `modelsight world fmt` on them",
                if failed > 0 {
                    format!(", {failed} cannot be read or formatted")
                } else {
                    String::new()
                }
            );
        }
    } else if failed > 0 {
        errln!("{failed} of {n} file(s) cannot be read or formatted; the others are done");
    }
    let bad = failed > 0 || (a.check && changed > 0);
    Ok(ExitCode::from(if bad {
        super::Exit::Invalid
    } else {
        super::Exit::Ok
    }))
}

fn one(path: &std::path::Path, check: bool) -> miette::Result<Outcome> {
    let doc = match Document::read(path) {
        Ok(d) => d,
        Err(e) => {
            errout!("{}", modelsight::output::render(&e));
            return Ok(Outcome::Failed);
        }
    };
    let formatted = match format_text(&doc.text) {
        Ok(t) => t,
        Err(e) => {
            let end = doc.text[e.offset.min(doc.text.len())..]
                .chars()
                .next()
                .map_or(e.offset, |c| e.offset + c.len_utf8());
            let issue = Issue::error("fmt::syntax", e.message.clone())
                .at_span((e.offset, end), "here")
                .help(
                    "fix the file's syntax (`modelsight validate` says more); nothing was changed",
                );
            for d in doc.locate(vec![issue]) {
                errout!("{}", modelsight::output::render(&d));
            }
            return Ok(Outcome::Failed);
        }
    };
    if let Err(why) = modelsight::validate::same_meaning(&doc.text, &formatted) {
        errln!(
            "error: {}: the new layout would change what the file means ({why}); a formatter bug, nothing was changed",
            doc.file
        );
        return Ok(Outcome::Failed);
    }
    if formatted == *doc.text {
        return Ok(Outcome::Same);
    }
    let line = doc
        .text
        .lines()
        .zip(formatted.lines())
        .position(|(x, y)| x != y)
        .unwrap_or_else(|| doc.text.lines().count().min(formatted.lines().count()))
        + 1;
    if check {
        outln!("would reformat {} (from line {line})", doc.file);
    } else {
        modelsight::output::write_atomic(path, formatted.as_bytes()).into_diagnostic()?;
        outln!("formatted {}", doc.file);
    }
    Ok(Outcome::Changed)
}
