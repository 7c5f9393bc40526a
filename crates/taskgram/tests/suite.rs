//! `taskgram test` and `taskgram merge` as a user runs them: exit codes,
//! the JSON and JUnit files, option checks. The suite engine itself is
//! tested in `crates/suite/tests`.

use std::path::{Path, PathBuf};
use std::process::Command;
use taskgram_suite::quick_junit::{NonSuccessKind, Report, TestCaseStatus};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn taskgram(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_failing_expectation_exits_1_with_json_and_junit_that_say_why() {
    let junit = std::env::temp_dir().join(format!("taskgram-suite-{}.xml", std::process::id()));
    let (code, stdout, stderr) = taskgram(&[
        "test",
        "tests/data/suite/fail",
        "--format",
        "json",
        "--jobs",
        "1",
        "--junit",
        junit.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let s = &v["scenarios"][0];
    for key in ["path", "outcome", "member", "expected_ok", "events"] {
        assert!(s.get(key).is_some(), "scenario result lacks `{key}`: {s}");
    }
    assert_eq!(s["outcome"], "success");
    assert_eq!(s["member"], true);
    assert_eq!(s["expected_ok"], false);
    assert_eq!(s["events"][0]["event"], "C_P");
    let c = &v["coverage"][0];
    assert_eq!(c["program"], "scenarios/paper-fig1/fig1.task");
    assert_eq!(c["outcome_points"]["predicted"], 7);
    assert_eq!(c["outcome_points"]["realized"], 1);
    assert_eq!(c["outcome_points"]["missing"].as_array().unwrap().len(), 6);
    assert_eq!(c["traces"]["predicted"], 7);
    assert_eq!(c["traces"]["realized"], 1);
    let xml = std::fs::read_to_string(&junit).unwrap();
    let _ = std::fs::remove_file(&junit);
    let junit = Report::deserialize_from_str(&xml).unwrap_or_else(|e| panic!("{e}\n{xml}"));
    assert_eq!(
        (junit.tests, junit.failures, junit.errors),
        (1, 1, 0),
        "{xml}"
    );
    let case = &junit.test_suites[0].test_cases[0];
    match &case.status {
        TestCaseStatus::NonSuccess {
            kind: NonSuccessKind::Failure,
            message: Some(m),
            ..
        } => assert!(m.starts_with("expected outcome point ¬I_Q"), "{xml}"),
        other => panic!("not a failure: {other:?}\n{xml}"),
    }
}

#[test]
fn a_bad_sweep_exits_2_naming_the_parameter_and_its_line() {
    let (code, stdout, stderr) = taskgram(&["test", "tests/data/suite/bad", "--jobs", "1"]);
    assert_eq!(code, 2, "{stdout}{stderr}");
    assert!(stdout.contains("ERROR"), "{stdout}");
    assert!(
        stdout.contains("no element named `door`") && stdout.contains("unknown_parameter.toml:"),
        "{stdout}"
    );
}

#[test]
fn shard_and_repeat_options_are_checked() {
    let (code, _, stderr) = taskgram(&["test", "scenarios", "--shard", "2/2"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("0 <= i < n"), "{stderr}");
    let (code, _, _) = taskgram(&["test", "scenarios", "--repeat", "0"]);
    assert_eq!(code, 2);
    let (code, _, stderr) = taskgram(&["test", "no/such/dir"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("no/such/dir"), "{stderr}");
}

#[test]
fn merge_refuses_a_missing_file_and_what_is_not_a_report() {
    let (code, _, stderr) = taskgram(&["merge", "no/such/report.json"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("error: cannot read `no/such/report.json`"),
        "{stderr}"
    );
    let (code, _, stderr) = taskgram(&["merge", "Cargo.toml"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("Cargo.toml: not a report of `taskgram test --format json`"),
        "{stderr}"
    );
}
