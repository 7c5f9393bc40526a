//! Data-driven: every program under `tests/data/programs/` beside snapshots
//! of what `taskgram traces` and `taskgram analyse --format json` print.
//! Update with `INSTA_UPDATE=always cargo test -p taskgram --test programs`
//! and review the diff.

use std::path::Path;
use taskgram::Format;
use taskgram::commands::{analyse, traces};

fn render(path: &Path) -> String {
    let loaded = taskgram::load_program(path, false).unwrap_or_else(|e| panic!("{e}"));
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let loaded = taskgram::input::Loaded {
        source: taskgram_language::Source::new(name, loaded.source.text.clone()),
        ..loaded
    };
    let mut out = Vec::new();
    let mut err = Vec::new();
    let cfg = traces::TracesConfig {
        max_len: Some(8),
        limit: 200,
        format: Format::Text,
    };
    traces::run(&loaded, &cfg, &mut out, &mut err).unwrap();
    out.extend_from_slice(b"\n--- warnings ---\n");
    out.extend_from_slice(loaded.warnings(false).as_bytes());
    out.extend_from_slice(b"\n--- analyse --format json ---\n");
    analyse::run(&loaded, Format::Json, &mut out).unwrap();
    String::from_utf8(out).unwrap()
}

#[test]
fn programs_match_their_snapshots() {
    insta::glob!("../../../tests/data/programs", "*.task", |path| {
        insta::with_settings!({
            snapshot_path => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/programs/snapshots"),
            prepend_module_to_snapshot => false,
            omit_expression => true,
        }, {
            insta::assert_snapshot!(render(path));
        });
    });
}
