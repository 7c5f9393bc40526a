//! The binary's integration tests, in one test executable (issue 18): each file beside this
//! one is a module here rather than a test crate of its own, so the binary, the rerun SDK and
//! the recording readers are linked once, not fourteen times. A new file under `tests/`
//! must be listed below (`autotests = false` in Cargo.toml: it is not found on its own).
//! Run one file's tests with `cargo test -p taskgram --test integration FILE::`.

mod architecture;
mod bad_inputs;
mod bench;
mod explain;
mod export;
mod faults;
mod graph;
mod json_schemas;
mod mutation;
mod programs;
mod readme;
mod recording;
mod suite;
mod verify;
mod viewer_screenshot;

/// With `autotests = false` a file under `tests/` that is not declared above would never be
/// compiled nor run: every one must be a module of this executable.
#[test]
fn every_test_file_is_a_module_of_this_executable() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let root = std::fs::read_to_string(dir.join("integration.rs")).unwrap();
    let declared: Vec<&str> = root
        .lines()
        .filter_map(|l| l.strip_prefix("mod ")?.strip_suffix(';'))
        .collect();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        if path.extension().is_some_and(|e| e == "rs") && stem != "integration" {
            assert!(
                declared.contains(&stem),
                "tests/{stem}.rs is not declared in tests/integration.rs: add `mod {stem};`"
            );
        }
    }
}
