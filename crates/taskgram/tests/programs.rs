//! Data-driven: every program under `tests/data/programs/` beside snapshots
//! of what `taskgram traces` and `taskgram analyse --format json` print (and
//! `taskgram verify`, for a program with properties).
//! Update with `INSTA_UPDATE=always cargo test -p taskgram --test integration programs::`
//! and review the diff.

use std::path::Path;
use taskgram::Format;
use taskgram::commands::{analyse, traces, verify};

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
        work_limit: traces::DEFAULT_WORK_LIMIT,
        format: Format::Text,
    };
    traces::run(&loaded, &cfg, &mut out, &mut err).unwrap();
    out.extend_from_slice(b"\n--- warnings ---\n");
    out.extend_from_slice(loaded.warnings(false).as_bytes());
    out.extend_from_slice(b"\n--- analyse --format json ---\n");
    analyse::run(&loaded, Format::Json, &mut out).unwrap();
    if !loaded.program.properties.is_empty() {
        out.extend_from_slice(b"\n--- verify ---\n");
        let cfg = verify::VerifyConfig {
            properties: Vec::new(),
            max_len: traces::DEFAULT_INFINITE_MAX_LEN,
            work_limit: traces::DEFAULT_WORK_LIMIT,
            format: Format::Text,
        };
        let mut err = Vec::new();
        verify::run(&loaded, &cfg, false, &mut out, &mut err).unwrap();
        out.extend_from_slice(&err);
    }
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

/// `taskgram traces` on a program whose listing needs more work than its limit allows: it
/// stops at its work limit, says so in the listing, in the JSON and on stderr, and exits
/// normally.
#[test]
fn traces_stops_at_its_work_limit_and_says_so() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/slow/parallel_recursion.task");
    let loaded = taskgram::load_program(&path, false).unwrap_or_else(|e| panic!("{e}"));
    for format in [Format::Text, Format::Json] {
        let cfg = traces::TracesConfig {
            max_len: None,
            limit: traces::DEFAULT_LIMIT,
            // Enough for every trace of at most 9 events (about 0.64 million units for the
            // listings of 0 to 9 together), not 10 (about 3 million).
            work_limit: 2_000_000,
            format,
        };
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let summary = traces::run(&loaded, &cfg, &mut out, &mut err).unwrap();
        assert!(summary.exhausted && summary.truncated, "{summary:?}");
        assert_eq!(summary.complete_max_len, Some(9), "{summary:?}");
        assert!(!summary.limit_hit);
        let out = String::from_utf8(out).unwrap();
        let err = String::from_utf8(err).unwrap();
        assert!(err.contains("reached its work limit of 2000000"), "{err}");
        assert!(
            err.contains("`--max-len 9` lists every trace of at most 9 events"),
            "{err}"
        );
        match format {
            Format::Text => assert!(
                out.contains("stopped at the work limit (2000000), so members of at most 10 events may be missing")
                    && out.contains("the traces of at most 9 events can be listed whole within the limit: --max-len 9"),
                "{out}"
            ),
            Format::Json => {
                let v: serde_json::Value = serde_json::from_str(&out).unwrap();
                assert_eq!(v["exhausted"], true);
                assert_eq!(v["truncated"], true);
                assert_eq!(v["complete_max_len"], 9);
            }
        }
    }
}
