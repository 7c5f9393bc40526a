//! The corpus of bad inputs under `tests/data/bad/`: each file says, in an
//! `expect:` line (`// expect:` in `.task` files, `# expect:` in TOML), the
//! diagnostic it must produce:
//!
//! - `expect: CODE LINE:COL MESSAGE`: the error is at LINE:COL of this file;
//! - `expect: CODE FILE:LINE:COL MESSAGE`: it is in FILE, a file name (the
//!   program a scenario loads, or this file);
//! - `expect: - FILE MESSAGE`: an error with no line to point at, whose
//!   message names FILE.
//!
//! MESSAGE is the start of the message; `…` in it stands for any text (the
//! absolute paths in messages about URDF files). `task/` is run with
//! `taskgram traces`; every `.toml` of `scenario/` and `urdf/` (the `.urdf`
//! files are what those load) with `taskgram run --mcap --rrd`. Every one
//! must exit with code 2, print no backtrace, write nothing to stdout, and
//! leave no recording file behind.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Expect {
    code: String,
    /// `LINE:COL`, or `FILE:LINE:COL` for a place in another file.
    place: String,
    message: String,
}

fn expectations(text: &str) -> Vec<Expect> {
    text.lines()
        .filter_map(|l| {
            let l = l.trim_start_matches(['/', '#', '<', '!', '-', ' ']);
            let rest = l.strip_prefix("expect: ")?;
            let mut parts = rest.splitn(3, ' ');
            Some(Expect {
                code: parts.next()?.to_string(),
                place: parts.next()?.to_string(),
                message: parts.next().unwrap_or("").trim().to_string(),
            })
        })
        .collect()
}

/// Whether `line` starts with the first piece of `pattern` and holds the
/// others in order (`…` separates the pieces).
fn matches(line: &str, pattern: &str) -> bool {
    let mut pieces = pattern.split('…');
    let Some(rest) = line.strip_prefix(pieces.next().unwrap_or("")) else {
        return false;
    };
    let mut rest = rest;
    for p in pieces {
        match rest.find(p) {
            Some(i) => rest = &rest[i + p.len()..],
            None => return false,
        }
    }
    true
}

fn run_corpus(dir: &str, args: &[&str], record: bool) -> usize {
    let dir = repo().join("tests/data/bad").join(dir);
    let ext = if record { "toml" } else { "task" };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == ext))
        .collect();
    files.sort();
    let out_dir = std::env::temp_dir().join(format!("taskgram-bad-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).unwrap();
    let mut failures = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let exp = expectations(&text);
        assert!(!exp.is_empty(), "{} has no `expect:` line", f.display());
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let mcap = out_dir.join(format!("{name}.mcap"));
        let rrd = out_dir.join(format!("{name}.rrd"));
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_taskgram"));
        cmd.args(args).arg(f).env("NO_COLOR", "1");
        if record {
            cmd.arg("--mcap").arg(&mcap).arg("--rrd").arg(&rrd);
        }
        let out = cmd.output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let mut problems = Vec::new();
        if out.status.code() != Some(2) {
            problems.push(format!("exit code {:?}, not 2", out.status.code()));
        }
        if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
            problems.push("a panic".to_string());
        }
        if !out.stdout.is_empty() {
            problems.push("output on stdout".to_string());
        }
        for p in [&mcap, &rrd] {
            if p.exists() {
                problems.push(format!("left a recording `{}`", p.display()));
            }
        }
        for e in exp.iter().filter(|e| e.code == "-") {
            let found = stderr.contains(&e.place)
                && stderr.lines().any(|l| {
                    l.strip_prefix("error: ").is_some_and(|m| {
                        (0..m.len()).any(|i| m.is_char_boundary(i) && matches(&m[i..], &e.message))
                    })
                });
            if !found {
                problems.push(format!("no `error: …{}` naming {}", e.message, e.place));
            }
        }
        for e in exp.iter().filter(|e| e.code != "-") {
            // The rendered report: `[CODE] Error: MESSAGE` then `╭─[ FILE:LINE:COL ]`.
            let marker = format!("[{}] Error: ", e.code);
            let place = if e.place.matches(':').count() >= 2 {
                format!("{} ]", e.place)
            } else {
                format!("{name}:{} ]", e.place)
            };
            let found = stderr.split(&marker).skip(1).any(|report| {
                let first = report.lines().next().unwrap_or("");
                matches(first, &e.message)
                    && report
                        .lines()
                        .take(3)
                        .any(|l| l.contains(&format!("/{place}")))
            });
            if !found {
                problems.push(format!("no `{marker}{}` at {place}", e.message));
            }
        }
        if !problems.is_empty() {
            failures.push(format!("{name}: {}\n{stderr}", problems.join("; ")));
        }
    }
    let _ = std::fs::remove_dir_all(&out_dir);
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    files.len()
}

#[test]
fn bad_task_files_are_reported_with_their_place() {
    let n = run_corpus("task", &["traces"], false);
    assert!(n >= 30, "only {n} bad .task files");
}

#[test]
fn bad_task_files_are_refused_by_graph_with_their_place() {
    let n = run_corpus("task", &["graph"], false);
    assert!(n >= 30, "only {n} bad .task files");
}

/// The program commands other than `traces` and `graph` load a program the same way, the
/// vocabulary check without a scenario included: each bad file exits 2 at its place.
#[test]
fn bad_task_files_are_refused_by_analyse_check_and_verify_with_their_place() {
    for args in [&["analyse"][..], &["verify"], &["check", "--trace", "C_P"]] {
        let n = run_corpus("task", args, false);
        assert!(n >= 30, "only {n} bad .task files");
    }
}

#[test]
fn bad_scenarios_are_reported_with_their_place_and_record_nothing() {
    let n = run_corpus("scenario", &["run"], true);
    assert!(n >= 25, "only {n} bad scenarios");
}

#[test]
fn bad_urdfs_are_reported_with_file_and_element_and_record_nothing() {
    let n = run_corpus("urdf", &["run"], true);
    assert!(n >= 10, "only {n} scenarios with a bad URDF");
}

#[test]
fn the_expectation_matcher_reads_places_and_wildcards() {
    let e = &expectations("# expect: E0420 9:8 cannot load the robot: …/cycle.urdf: joint")[0];
    assert_eq!((e.code.as_str(), e.place.as_str()), ("E0420", "9:8"));
    assert!(matches(
        "cannot load the robot: /x/y/cycle.urdf: joint `j2` closes",
        &e.message
    ));
    assert!(!matches(
        "cannot load the robot: /x/y/other.urdf: joint",
        &e.message
    ));
}
