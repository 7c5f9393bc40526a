//! Any text as a scenario file: loading and validation never panic. The
//! scenario sits beside the paper's program so that a `program = "fig1.task"`
//! in the input reads a real program.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use taskgram_exec::Scenario;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper-fig1/fuzz.toml");
    let _ = Scenario::from_text(&path, text.to_string());
});
