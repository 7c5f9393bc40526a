//! `taskgram verify` end to end (spec Section 7): the paper's program in text and JSON,
//! exit codes, an exact answer for recursion and a bounded one for a parallel string
//! around recursion, and bad formulas reported with their place.

use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Exit code, stdout, stderr.
fn taskgram(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .args(args)
        .current_dir(repo())
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const FIG1: &str = "scenarios/paper-fig1/fig1.task";

#[test]
fn the_paper_program_holds_its_properties_and_may_not_succeed() {
    let (code, out, err) = taskgram(&["verify", FIG1]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("property `slide_after_touch`: always (C_R -> once G_Q)\n  holds"),
        "{out}"
    );
    assert!(
        out.contains("property `q_fails_cleanly`: always (¬I_Q -> failure)\n  holds"),
        "{out}"
    );
    assert!(out.contains("2 of 2 properties hold"), "{out}");

    let (code, out, err) = taskgram(&["verify", FIG1, "--property", "eventually success"]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        out.contains(
            "--property 1: eventually success\n  does not hold: a shortest counterexample (1 event):\n    C_P\n  outcome nonterminating (outcome point C_P)"
        ),
        "{out}"
    );
    assert!(out.contains("2 of 3 properties hold"), "{out}");
}

#[test]
fn the_json_report_is_exactly_the_spec_s() {
    let (code, out, _) = taskgram(&[
        "verify",
        FIG1,
        "--property",
        "eventually success",
        "--format",
        "json",
    ]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        v,
        json!({"properties": [
            {"name": "slide_after_touch", "formula": "always (C_R -> once G_Q)", "holds": true,
             "counterexample": null, "bound": null},
            {"name": "q_fails_cleanly", "formula": "always (¬I_Q -> failure)", "holds": true,
             "counterexample": null, "bound": null},
            {"name": null, "formula": "eventually success", "holds": false,
             "counterexample": {"events": ["C_P"], "outcome": "nonterminating"}, "bound": null},
        ]})
    );
}

fn program(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn recursion_is_exact_and_parallel_around_recursion_is_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let rec = program(
        &dir,
        "rec.task",
        "task A; condition more; grammar g { start s  s -> C_A (more <> s) }
         property every_goal_after_a_start = always (G_A -> once C_A);",
    );
    let (code, out, err) = taskgram(&["verify", &rec, "--format", "json"]);
    assert_eq!(code, 0, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["properties"][0]["holds"], true);
    assert_eq!(v["properties"][0]["bound"], serde_json::Value::Null);
    assert!(!err.contains("note:"), "{err}");

    let par = program(
        &dir,
        "par.task",
        "task A; task B; task C; condition more;
         grammar g { start s  s -> (C_A, t)  t -> C_B (more <> t) C_C }
         property c_after_b = always (C_C -> once G_B);",
    );
    let (code, out, err) = taskgram(&["verify", &par, "--max-len", "6", "--format", "json"]);
    assert_eq!(code, 0, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["properties"][0]["holds"], true);
    assert_eq!(v["properties"][0]["bound"], 6);
    assert!(
        err.contains(
            "note: property `c_after_b` was checked on the traces of at most 6 events only"
        ),
        "{err}"
    );
    let (_, out, _) = taskgram(&["verify", &par, "--max-len", "6"]);
    assert!(
        out.contains("holds for every trace of at most 6 events; longer ones were not checked"),
        "{out}"
    );
}

#[test]
fn a_bad_formula_is_reported_at_its_place_in_the_argument() {
    let (code, out, err) = taskgram(&["verify", FIG1, "--property", "always (C_S -> once G_Q)"]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty(), "{out}");
    assert!(
        err.contains("[E0150] Error: unknown event `C_S` in a property"),
        "{err}"
    );
    assert!(err.contains("--property 1:1:9"), "{err}");
    assert!(err.contains("did you mean `C_P`?"), "{err}");

    let (code, _, err) = taskgram(&[
        "verify",
        FIG1,
        "--property",
        "true",
        "--property",
        "always (C_R",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("[E0007] Error: unbalanced parentheses"),
        "{err}"
    );
    assert!(err.contains("--property 2:1:8"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_program_without_properties_needs_one_given() {
    let (code, out, err) = taskgram(&["verify", "scenarios/examples/insert.task"]);
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(err.contains("has no property to verify"), "{err}");
}

#[test]
fn help_teaches_the_formulas_with_the_paper_s_examples() {
    let (code, out, _) = taskgram(&["verify", "--help"]);
    assert_eq!(code, 0);
    for needle in [
        "property slide_after_touch = always (C_R -> once G_Q);",
        "taskgram verify scenarios/paper-fig1/fig1.task --property \"eventually success\"",
        "once φ",
        "--max-len",
        "Exit status: 0 when every property holds, 1 when one does not, 2 bad input.",
    ] {
        assert!(out.contains(needle), "{needle}\n{out}");
    }
}

/// `run`, `trace` and `test` check the realized trace against the program's properties
/// (spec Section 7): figure 1's push during Q realizes `C_P G_P C_Q ¬I_Q`, which satisfies
/// the two properties that hold for every trace and violates `eventually success`, which
/// `verify` says does not hold. The violation is reported; the run still passes (it is a
/// predicted trace and the one the scenario expects).
#[test]
fn realized_traces_are_checked_against_the_properties() {
    let scenario = "tests/data/properties/q-push.toml";
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("run.mcap");
    let mcap = mcap.to_str().unwrap();
    let (code, out, err) = taskgram(&["run", scenario, "--format", "json", "--mcap", mcap]);
    assert_eq!(code, 0, "{out}{err}");
    let run: serde_json::Value = serde_json::from_str(&out).unwrap();
    let trace: Vec<&str> = run["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["event"].as_str().unwrap())
        .collect();
    assert_eq!(trace, ["C_P", "G_P", "C_Q", "¬I_Q"]);
    assert_eq!(
        run["properties"],
        json!([
            {"name": "slide_after_touch", "formula": "always (C_R -> once G_Q)", "holds": true},
            {"name": "q_fails_cleanly", "formula": "always (¬I_Q -> failure)", "holds": true},
            {"name": "ends_in_success", "formula": "eventually success", "holds": false},
        ])
    );

    // The MCAP's summary carries the verdicts: `trace` reads them back (by name).
    let (code, out, err) = taskgram(&["trace", mcap, "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let read: serde_json::Value = serde_json::from_str(&out).unwrap();
    let names: Vec<(&str, bool)> = read["summary"]["properties"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["name"].as_str().unwrap(), p["holds"].as_bool().unwrap()))
        .collect();
    assert_eq!(
        names,
        [
            ("ends_in_success", false),
            ("q_fails_cleanly", true),
            ("slide_after_touch", true)
        ]
    );
    let (code, out, err) = taskgram(&["trace", mcap]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("properties: the realized trace violates 1 of 3:\n  ends_in_success: eventually success\n"),
        "{out}"
    );

    // The suite names, per property, the runs that violate it.
    let (code, out, err) = taskgram(&["test", "tests/data/properties"]);
    assert_eq!(code, 0, "{out}{err}");
    let section = out
        .split("\nproperties of ")
        .nth(1)
        .unwrap_or_else(|| panic!("no properties section: {out}"));
    assert!(
        section.starts_with("tests/data/properties/fig1-props.task on the realized traces:\n"),
        "{section}"
    );
    assert!(
        section.contains("  ends_in_success    VIOLATED by 1 of 1: tests/data/properties/q-push.toml  (eventually success)\n"),
        "{section}"
    );
    assert!(
        section.contains("  slide_after_touch  holds on its 1 run  (always (C_R -> once G_Q))\n"),
        "{section}"
    );
}

/// Object names only a world can decide: `analyse` alone accepts `walll`, `analyse
/// --scenario` checks it against that scenario's objects and points at it.
#[test]
fn analyse_with_a_scenario_checks_object_names() {
    let text = std::fs::read_to_string(repo().join(FIG1))
        .unwrap()
        .replace("E against wall(force = 3)", "E against walll(force = 3)");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("walll.task");
    std::fs::write(&file, &text).unwrap();
    let file = file.to_str().unwrap();
    let (code, _, err) = taskgram(&["analyse", file]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = taskgram(&[
        "analyse",
        file,
        "--scenario",
        "scenarios/paper-fig1/nominal.toml",
    ]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("[E0320]") && err.contains("walll"), "{err}");
    assert!(err.contains("did you mean `wall`?"), "{err}");
    let (code, _, err) = taskgram(&[
        "analyse",
        FIG1,
        "--scenario",
        "scenarios/paper-fig1/nominal.toml",
    ]);
    assert_eq!(code, 0, "{err}");
}
