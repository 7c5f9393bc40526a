//! ARCHITECTURE.md stays true: every crate under `crates/` has its
//! paragraph, and the language crates keep to their dependency rules.

use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

#[test]
fn every_crate_is_in_the_code_map() {
    let arch = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().to_string();
        assert!(
            arch.contains(&format!("### `crates/{name}`")),
            "ARCHITECTURE.md has no section for crates/{name}"
        );
    }
}

#[test]
fn language_crates_depend_on_no_simulation_or_recording() {
    for krate in ["language", "traces"] {
        let manifest =
            std::fs::read_to_string(root().join("crates").join(krate).join("Cargo.toml")).unwrap();
        let deps = manifest.split("[dev-dependencies]").next().unwrap();
        for banned in [
            "rapier",
            "rerun",
            "mcap",
            "taskgram-sim",
            "taskgram-exec",
            "taskgram-record",
        ] {
            assert!(!deps.contains(banned), "crates/{krate} depends on {banned}");
        }
    }
    let exec = std::fs::read_to_string(root().join("crates/exec/Cargo.toml")).unwrap();
    assert!(
        !exec.contains("rerun"),
        "the executor must not depend on rerun"
    );
}

#[test]
fn the_suite_depends_on_neither_the_binary_nor_a_recording_sink() {
    let manifest = std::fs::read_to_string(root().join("crates/suite/Cargo.toml")).unwrap();
    let deps = manifest.split("[dev-dependencies]").next().unwrap();
    for line in deps.lines().map(str::trim) {
        let name = line.split(['=', '.', ' ']).next().unwrap_or_default();
        assert!(
            !["taskgram", "rerun", "mcap", "clap", "indicatif", "ctrlc"].contains(&name),
            "crates/suite depends on {name}: `{line}`"
        );
        if name == "taskgram-record" {
            // The workspace declares it without default features: the model and the trait.
            assert!(
                !line.contains("features"),
                "crates/suite turns on recording sinks: `{line}`"
            );
        }
    }
    assert!(
        deps.contains("taskgram-record.workspace = true"),
        "the suite records through `taskgram-record` without its sinks"
    );
}
