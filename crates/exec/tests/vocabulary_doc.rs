//! `docs/vocabulary.md` and the vocabulary's table cannot disagree: the
//! document's tables are generated from `crates/exec/src/vocab/table.rs`, and
//! this test fails when the file differs from its regenerated self. Run it
//! with `TASKGRAM_UPDATE_DOCS=1` to rewrite the tables (then read the diff).

use std::path::Path;
use taskgram_exec::vocab::doc;

#[test]
fn the_vocabulary_doc_is_generated_from_the_table() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/vocabulary.md");
    let text = std::fs::read_to_string(&path).expect("docs/vocabulary.md is readable");
    let fresh = doc::regenerate(&text).unwrap_or_else(|e| panic!("docs/vocabulary.md: {e}"));
    if fresh == text {
        return;
    }
    if std::env::var_os("TASKGRAM_UPDATE_DOCS").is_some() {
        std::fs::write(&path, &fresh).expect("docs/vocabulary.md is writable");
        return;
    }
    let (line, old, new) = text
        .lines()
        .zip(fresh.lines())
        .enumerate()
        .find(|(_, (a, b))| a != b)
        .map(|(i, (a, b))| (i + 1, a, b))
        .unwrap_or((text.lines().count().min(fresh.lines().count()) + 1, "", ""));
    panic!(
        "docs/vocabulary.md disagrees with the vocabulary's table from line {line}:\n- {old}\n+ {new}\n\
         rewrite its tables with `TASKGRAM_UPDATE_DOCS=1 cargo test -p taskgram-exec --test vocabulary_doc`"
    );
}
