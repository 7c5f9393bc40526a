//! `taskgram test` and `taskgram merge` as a user runs them: exit codes,
//! the JSON and JUnit files, option checks, `--shard auto` under the
//! variables a scheduler sets, the coverage gate. The suite engine itself is
//! tested in `crates/suite/tests`.

use std::path::{Path, PathBuf};
use std::process::Command;
use taskgram_suite::quick_junit::{NonSuccessKind, Report, TestCaseStatus};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn taskgram(args: &[&str]) -> (i32, String, String) {
    taskgram_with(args, &[])
}

/// `taskgram ARGS` with the scheduler variables `env` and no others (the
/// tests may themselves run inside a scheduler's job).
fn taskgram_with(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_taskgram"));
    for v in taskgram_suite::scheduler::VARIABLES {
        cmd.env_remove(v);
    }
    let out = cmd
        .args(args)
        .envs(env.iter().copied())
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

/// The JSON report on stdout, without what differs between a shard and the
/// whole (nothing, once merged).
fn json(stdout: &str) -> serde_json::Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"))
}

#[test]
fn a_slurm_array_of_four_merges_to_the_unsharded_report() {
    let dir = tempfile::tempdir().unwrap();
    let suite = "scenarios/paper-fig1";
    let mut reports = Vec::new();
    for id in ["0", "1", "2", "3"] {
        let out = dir.path().join(format!("shard-{id}.json"));
        let (code, stdout, stderr) = taskgram_with(
            &[
                "test",
                suite,
                "--shard",
                "auto",
                "--jobs",
                "2",
                "--output",
                out.to_str().unwrap(),
            ],
            &[("SLURM_ARRAY_TASK_ID", id), ("SLURM_ARRAY_TASK_COUNT", "4")],
        );
        assert_eq!(code, 0, "{stdout}{stderr}");
        assert!(
            stdout.contains(&format!(
                "shard {id}/4 of a suite of 7 runs, from Slurm (SLURM_ARRAY_TASK_ID={id} \
                 SLURM_ARRAY_TASK_COUNT=4)"
            )),
            "{stdout}"
        );
        let shard = json(&std::fs::read_to_string(&out).unwrap());
        assert_eq!(shard["shard"]["index"], id.parse::<u64>().unwrap());
        assert_eq!(shard["shard"]["count"], 4);
        reports.push(out.to_str().unwrap().to_string());
    }
    let gate = ["--require-coverage", "points=100%,traces=100%"];
    let mut merge = vec!["merge", "--format", "json"];
    merge.extend(reports.iter().map(String::as_str));
    merge.extend(gate);
    let (code, merged, stderr) = taskgram(&merge);
    assert_eq!(code, 0, "{merged}{stderr}");
    let mut whole = vec!["test", suite, "--jobs", "2", "--format", "json"];
    whole.extend(gate);
    let (code, unsharded, stderr) = taskgram(&whole);
    assert_eq!(code, 0, "{unsharded}{stderr}");
    let (merged, unsharded) = (json(&merged), json(&unsharded));
    assert_eq!(merged["summary"]["runs"], 7);
    assert_eq!(merged["coverage_gate"]["passed"], true);
    assert_eq!(
        merged, unsharded,
        "the merged Slurm shards differ from the unsharded suite"
    );

    // A shard missing, or one given twice, is refused by name.
    let (code, _, stderr) = taskgram(&["merge", &reports[0], &reports[1], &reports[3]]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("error: the reports lack shard 2/4: merge the report of every shard"),
        "{stderr}"
    );
    let (code, _, stderr) = taskgram(&[
        "merge",
        &reports[0],
        &reports[1],
        &reports[2],
        &reports[3],
        &reports[1],
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains(&format!(
            "error: shard 1/4 is in two reports: {} and {}",
            reports[1], reports[1]
        )),
        "{stderr}"
    );
}

#[test]
fn shard_auto_without_scheduler_variables_is_bad_input_naming_them() {
    let (code, stdout, stderr) = taskgram(&["test", "scenarios/examples", "--shard", "auto"]);
    assert_eq!(code, 2, "{stdout}{stderr}");
    assert!(stdout.is_empty(), "{stdout}");
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "JOB_COMPLETION_INDEX",
        "--shard-count",
        "TASKGRAM_SHARD_COUNT",
        "TEST_SHARD_INDEX",
        "TEST_TOTAL_SHARDS",
    ] {
        assert!(stderr.contains(v), "`{v}` not named: {stderr}");
    }
    // Kubernetes gives the index only.
    let (code, _, stderr) = taskgram_with(
        &["test", "scenarios/examples", "--shard", "auto"],
        &[("JOB_COMPLETION_INDEX", "1")],
    );
    assert_eq!(code, 2);
    assert!(stderr.contains("give --shard-count N"), "{stderr}");
    let (code, _, stderr) = taskgram_with(
        &["test", "scenarios/examples", "--shard", "auto"],
        &[
            ("SLURM_ARRAY_TASK_ID", "one"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ],
    );
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--shard auto (Slurm): SLURM_ARRAY_TASK_ID=`one` is not a whole number"),
        "{stderr}"
    );
}

/// `scenarios/examples` holds programs only (abstract ones, which no
/// scenario can run): a suite of no runs, so these cost no simulation.
#[test]
fn shard_auto_reads_kubernetes_and_bazel_and_touches_bazels_status_file() {
    let (code, stdout, stderr) = taskgram_with(
        &[
            "test",
            "scenarios/examples",
            "--shard",
            "auto",
            "--shard-count",
            "3",
            "--format",
            "json",
        ],
        &[("JOB_COMPLETION_INDEX", "2")],
    );
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert_eq!(
        json(&stdout)["shard"],
        serde_json::json!({"index": 2, "count": 3})
    );
    let (code, stdout, stderr) = taskgram_with(
        &[
            "test",
            "scenarios/examples",
            "--shard",
            "auto",
            "--format",
            "json",
        ],
        &[("JOB_COMPLETION_INDEX", "0"), ("TASKGRAM_SHARD_COUNT", "2")],
    );
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert_eq!(
        json(&stdout)["shard"],
        serde_json::json!({"index": 0, "count": 2})
    );

    let dir = tempfile::tempdir().unwrap();
    let status = dir.path().join("shard-status");
    let (code, stdout, stderr) = taskgram_with(
        &[
            "test",
            "scenarios/examples",
            "--shard",
            "auto",
            "--format",
            "json",
        ],
        &[
            ("TEST_SHARD_INDEX", "1"),
            ("TEST_TOTAL_SHARDS", "2"),
            ("TEST_SHARD_STATUS_FILE", status.to_str().unwrap()),
        ],
    );
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert_eq!(
        json(&stdout)["shard"],
        serde_json::json!({"index": 1, "count": 2})
    );
    assert!(status.exists(), "TEST_SHARD_STATUS_FILE was not touched");
}

#[test]
fn require_coverage_fails_naming_the_point_of_the_scenario_left_out() {
    // Figure 1 without the scenario that breaks Q's invariant.
    let mut args = vec!["test", "scenarios/paper-fig1/fig1.task"];
    let files: Vec<String> = [
        "nominal",
        "p-obstacle",
        "p-unreachable",
        "q-no-table",
        "r-block",
        "r-no-wall",
    ]
    .iter()
    .map(|n| format!("scenarios/paper-fig1/{n}.toml"))
    .collect();
    args.extend(files.iter().map(String::as_str));
    args.extend([
        "--jobs",
        "2",
        "--require-coverage",
        "points=100%,traces=80%",
    ]);
    let (code, stdout, stderr) = taskgram(&args);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(
        stdout.contains("6 passed, 0 failed; coverage points=100%,traces=80% NOT met"),
        "{stdout}"
    );
    assert!(
        stdout.contains(
            "  scenarios/paper-fig1/fig1.task: outcome points 6 of 7 (85.7 %, BELOW 100 %), \
             traces 6 of 7 (85.7 %)\n    missing outcome points: ¬I_Q\n"
        ),
        "{stdout}"
    );
}

#[test]
fn malformed_coverage_requirements_are_bad_input() {
    for (spec, says) in [
        ("points=abc", "`abc` is not a percentage"),
        ("points=120%", "120% is not between 0% and 100%"),
        ("foo=1%", "unknown measure `foo`"),
    ] {
        for command in ["test", "merge"] {
            let path = if command == "test" {
                "scenarios/examples"
            } else {
                "no-such.json"
            };
            let (code, stdout, stderr) = taskgram(&[command, path, "--require-coverage", spec]);
            assert_eq!(code, 2, "{command} {spec}: {stdout}{stderr}");
            assert!(
                stderr.contains(&format!(
                    "invalid value '{spec}' for '--require-coverage <SPEC>': {says}"
                )),
                "{command} {spec}: {stderr}"
            );
        }
    }
    let (code, _, stderr) = taskgram(&[
        "test",
        "scenarios/examples",
        "--shard",
        "0/2",
        "--require-coverage",
        "points=100%",
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("give --require-coverage to `taskgram merge`"),
        "{stderr}"
    );
}
