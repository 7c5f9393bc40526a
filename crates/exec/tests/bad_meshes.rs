//! The bad mesh objects and fixtures of the corpus (`tests/data/bad/scenario/object_mesh_*.toml`,
//! `fixture_*.toml`) are refused by the scenario loader with the code, place and message their
//! `# expect:` line says, as `taskgram run` reports them (`crates/taskgram/tests/bad_inputs.rs` runs the whole
//! corpus through the binary; this checks the loader without building it).

use std::path::{Path, PathBuf};

use taskgram_exec::{LoadError, Scenario};

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/bad/scenario");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("the corpus")
        .map(|e| e.expect("entry").path())
        .filter(|p| {
            p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                (n.starts_with("object_mesh_") || n.starts_with("fixture_")) && n.ends_with(".toml")
            })
        })
        .collect();
    files.sort();
    files
}

/// Whether `line` starts with the first piece of `pattern` and holds the others in order
/// (`…` separates the pieces), as the corpus runner matches.
fn matches(line: &str, pattern: &str) -> bool {
    let mut pieces = pattern.split('…');
    let Some(mut rest) = line.strip_prefix(pieces.next().unwrap_or("")) else {
        return false;
    };
    for p in pieces {
        match rest.find(p) {
            Some(i) => rest = &rest[i + p.len()..],
            None => return false,
        }
    }
    true
}

#[test]
fn each_bad_mesh_object_and_fixture_is_refused_at_its_place_with_its_message() {
    let files = corpus();
    assert!(files.len() >= 10, "{files:?}");
    for f in files {
        let text = std::fs::read_to_string(&f).expect("read");
        let expect = text
            .lines()
            .find_map(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{}: no expect line", f.display()));
        let mut parts = expect.splitn(3, ' ');
        let (code, place, message) = (
            parts.next().unwrap_or(""),
            parts.next().unwrap_or(""),
            parts.next().unwrap_or(""),
        );
        let Err(LoadError::Diagnostics { file, diagnostics }) = Scenario::load(&f) else {
            panic!("{}: not refused with diagnostics", f.display());
        };
        let d = &diagnostics[0];
        let (line, column) = file.line_col(d.span.start);
        let found = format!("{} {line}:{column} {}", d.code, d.message);
        println!("{}: {found}", f.display());
        assert_eq!(
            (d.code, format!("{line}:{column}")),
            (code, place.to_string()),
            "{}: {found}",
            f.display()
        );
        assert!(matches(&d.message, message), "{}: {found}", f.display());
    }
}
