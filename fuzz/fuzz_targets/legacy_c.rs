//! The legacy C importer (`modelsight world import-c`): lexing, statements,
//! directives and the RON it writes, on arbitrary text.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modelsight::config::Document;
use modelsight::world::legacy::{ImportOptions, import_c};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let import = import_c(&text, &ImportOptions::default());
    let doc = Document::from_text("fuzz.h", text.into_owned());
    let _ = doc.locate(import.issues);
});
