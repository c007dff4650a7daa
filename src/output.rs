//! Writing output files whole or not at all, and rendering diagnostics.

use std::io::{IsTerminal, Write};
use std::path::Path;

/// Write `bytes` to `path` atomically: into a temporary file beside it, then
/// renamed over it, so a reader never sees half a file and a failure leaves
/// any old file untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Render a diagnostic the way miette shows it: source line, underline, help.
/// Colour only on a terminal (and never with `NO_COLOR`).
pub fn render(d: &dyn miette::Diagnostic) -> String {
    let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let theme = if color {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    };
    let mut s = String::new();
    let _ = miette::GraphicalReportHandler::new_themed(theme)
        .with_width(100)
        .render_report(&mut s, d);
    s
}
