//! The registry of diagnostic codes (`docs/errors.md`) and `taskgram
//! explain`: every code the source emits is explained, every explanation is
//! of a code the source emits, and the command prints one or refuses an
//! unknown code with exit 2.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;
use taskgram_language::codes;

fn taskgram(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// The `.rs` files under `dir`, recursively.
fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every `E0123` / `W0123` written in the sources of the crates
/// (`crates/*/src`), with one file that uses it.
fn codes_in_source() -> std::collections::BTreeMap<String, String> {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    for entry in std::fs::read_dir(&crates).unwrap() {
        let src = entry.unwrap().path().join("src");
        if src.is_dir() {
            rust_files(&src, &mut files);
        }
    }
    // The registry's reader and `taskgram explain` name codes as examples, not as diagnostics.
    files.retain(|f| !f.ends_with("language/src/codes.rs") && !f.ends_with("commands/explain.rs"));
    let mut found = std::collections::BTreeMap::new();
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let b = text.as_bytes();
        for i in 0..b.len().saturating_sub(4) {
            let word_start = i == 0 || !b[i - 1].is_ascii_alphanumeric();
            let word_end = b.get(i + 5).is_none_or(|c| !c.is_ascii_alphanumeric());
            let Some(word) = text.get(i..i + 5) else {
                continue;
            };
            if word_start && word_end && codes::is_code(word) {
                found
                    .entry(word.to_string())
                    .or_insert_with(|| file.display().to_string());
            }
        }
    }
    found
}

#[test]
fn every_code_in_the_source_is_explained_and_every_explanation_is_used() {
    let used = codes_in_source();
    assert!(used.len() > 40, "found only {} codes", used.len());
    let registered: BTreeSet<&str> = codes::all().iter().map(|d| d.code).collect();
    let unexplained: Vec<String> = used
        .iter()
        .filter(|(c, _)| !registered.contains(c.as_str()))
        .map(|(c, file)| format!("{c} (in {file})"))
        .collect();
    assert!(
        unexplained.is_empty(),
        "codes used in the source but missing from docs/errors.md: {unexplained:?}"
    );
    let unused: Vec<&str> = registered
        .iter()
        .filter(|c| !used.contains_key(**c))
        .copied()
        .collect();
    assert!(
        unused.is_empty(),
        "codes in docs/errors.md that no source emits: {unused:?}"
    );
}

#[test]
fn explain_prints_the_explanation() {
    let (code, out, err) = taskgram(&["explain", "E0350"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("E0350: parallel branches command the same axis\n\n"),
        "{out}"
    );
    assert!(
        out.contains("s -> (C_A, C_B)"),
        "the example is printed: {out}"
    );
    assert!(out.contains("split the axes") || out.contains("Split the axes"));
    // Lower case and without the letter, as users type it.
    let (code, lower, _) = taskgram(&["explain", "e0350"]);
    assert_eq!((code, lower.as_str()), (0, out.as_str()));
    let (code, bare, _) = taskgram(&["explain", "0350"]);
    assert_eq!((code, bare.as_str()), (0, out.as_str()));
}

#[test]
fn explain_without_a_code_lists_them_all() {
    let (code, out, _) = taskgram(&["explain"]);
    assert_eq!(code, 0);
    for d in codes::all() {
        assert!(
            out.contains(&format!("{}  {}\n", d.code, d.title)),
            "{} is not listed",
            d.code
        );
    }
}

#[test]
fn an_unknown_code_exits_2_with_the_closest_code() {
    let (code, out, err) = taskgram(&["explain", "E9999"]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(out.is_empty());
    assert!(
        err.contains("`E9999` is not a code of taskgram"),
        "says what is wrong: {err}"
    );
    assert!(!err.contains("did you mean"), "nothing is close: {err}");

    // Two digits swapped: the code meant.
    let (code, _, err) = taskgram(&["explain", "E0305"]);
    assert_eq!(code, 2);
    assert!(err.contains("; did you mean `E0350`?"), "{err}");
    // One digit wrong: the first three registered codes one digit away.
    let (code, _, err) = taskgram(&["explain", "W0209"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("did you mean `W0202`, `W0203` or `W0204`?"),
        "{err}"
    );

    let (code, _, err) = taskgram(&["explain", "syntax"]);
    assert_eq!(code, 2);
    assert!(err.contains("codes look like E0350"), "{err}");
}

/// The first fenced block of an explanation: its minimal example.
fn example(text: &str) -> Option<&str> {
    let start = text.find("```\n")? + 4;
    let len = text[start..].find("\n```")?;
    Some(&text[start..start + len])
}

/// The codes a program gets: from the analyser (with `analyse`'s level
/// check), or with the scenario's world (figure 1's table and wall) from the
/// executor's vocabulary, its monitors sensed when `sensed`.
fn codes_of_program(text: &str, with_world: bool, sensed: bool) -> Vec<String> {
    let diagnostics = match taskgram_traces::analyse_source(text) {
        Err(diagnostics) => diagnostics,
        Ok((program, analysis)) if !with_world => {
            let mut d = analysis.diagnostics;
            d.extend(taskgram_exec::vocab::usage::level_warnings(&program));
            d
        }
        Ok(_) => {
            let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
            let dir = tempfile::tempdir().unwrap();
            let nominal =
                std::fs::read_to_string(root.join("scenarios/paper-fig1/nominal.toml")).unwrap();
            // The robot's files (URDF, SRDF) by absolute paths: the copy lives elsewhere.
            let robots = format!("\"{}/", root.join("robots").display());
            // Figure 1's world without its expectation, which names figure 1's events.
            let world = &nominal[..nominal.find("[expect]").expect("nominal expects a trace")];
            let scenario = world
                .replace("\"fig1.task\"", "\"example.task\"")
                .replace("\"../../robots/", &robots);
            std::fs::write(dir.path().join("example.task"), text).unwrap();
            std::fs::write(dir.path().join("example.toml"), scenario).unwrap();
            let options = taskgram_exec::LoadOptions {
                monitors: sensed.then_some(taskgram_exec::vocab::MonitorMode::Sensed),
            };
            match taskgram_exec::Scenario::load_with(&dir.path().join("example.toml"), options) {
                Err(taskgram_exec::LoadError::Diagnostics { diagnostics, .. }) => diagnostics,
                Err(e) => panic!("{e}"),
                Ok(_) => Vec::new(),
            }
        }
    };
    diagnostics.iter().map(|d| d.code.to_string()).collect()
}

/// The examples of the language's and the executor's codes are programs that
/// get exactly that code (the scenario codes' examples are TOML fragments).
#[test]
fn every_program_example_gets_its_code() {
    let mut checked = 0;
    for d in codes::all() {
        let with_world = d.code.starts_with("E03");
        if d.code.starts_with("E04") {
            continue;
        }
        // E0002's example elides its depth.
        if d.code == "E0002" {
            continue;
        }
        let text = example(d.text).unwrap_or_else(|| panic!("{} has no example", d.code));
        // E0360 is the refusal of sensed monitors: its example runs in sensed mode.
        let got = codes_of_program(text, with_world, d.code == "E0360");
        assert!(
            got.iter().any(|c| c == d.code),
            "the example of {} gets {got:?}:\n{text}",
            d.code
        );
        checked += 1;
    }
    assert!(checked > 30, "checked {checked} examples");
}
