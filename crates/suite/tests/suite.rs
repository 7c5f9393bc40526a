//! The bundled scenarios and the suite machinery of `taskgram test`, run
//! through the same library calls as the command, on the real simulator.

use std::path::{Path, PathBuf};
use std::process::Command;
use taskgram::suite::{self, ScenarioResult, SuiteConfig, TestReport};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn suite_of(paths: &[&str], shard: Option<&str>, repeat: usize) -> TestReport {
    let cfg = SuiteConfig {
        paths: paths.iter().map(|p| root().join(p)).collect(),
        jobs: 2,
        repeat,
        shard: shard.map(|s| s.parse().unwrap()),
    };
    suite::run_suite(&cfg, None, &|_| {}).unwrap_or_else(|e| panic!("{e}"))
}

fn describe(r: &ScenarioResult) -> String {
    format!(
        "{}: {} point {:?} member {} expected {:?} ok {:?} error {:?}",
        r.run,
        r.trace(),
        r.point,
        r.member,
        r.expected,
        r.expected_ok,
        r.error
    )
}

fn fig1(report: &TestReport) -> &suite::Coverage {
    report
        .coverage
        .iter()
        .find(|c| c.program.ends_with("paper-fig1/fig1.task"))
        .expect("the figure-1 program is in the coverage report")
}

#[test]
fn every_bundled_scenario_passes_and_figure_1_is_covered() {
    let report = suite_of(&["scenarios"], None, 1);
    let failed: Vec<String> = report
        .scenarios
        .iter()
        .filter(|r| !r.passed)
        .map(describe)
        .collect();
    assert!(
        failed.is_empty(),
        "failing bundled scenarios:\n{}",
        failed.join("\n")
    );
    assert_eq!(report.exit_code(), 0);
    let c = fig1(&report);
    let traces = c.traces.as_ref().expect("figure 1 has a finite language");
    assert_eq!(
        (traces.realized, traces.predicted),
        (7, 7),
        "never realized: {:?}",
        traces.missing
    );
    assert_eq!(
        (c.outcome_points.realized, c.outcome_points.predicted),
        (7, 7)
    );
}

#[test]
fn leaving_out_one_fault_scenario_names_exactly_its_trace_and_point() {
    // Every figure-1 scenario but the one that breaks Q's invariant.
    let dir = root().join("scenarios/paper-fig1");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml") && n != "q-push.toml")
        .map(|n| format!("scenarios/paper-fig1/{n}"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 6, "{files:?}");
    let paths: Vec<&str> = files.iter().map(String::as_str).collect();
    let report = suite_of(&paths, None, 1);
    assert!(report.scenarios.iter().all(|r| r.passed));
    let c = fig1(&report);
    let t = c.traces.as_ref().unwrap();
    assert_eq!((t.realized, t.predicted), (6, 7));
    assert_eq!(t.missing.len(), 1);
    assert_eq!(t.missing[0].events, ["C_P", "G_P", "C_Q", "¬I_Q"]);
    assert_eq!(t.missing[0].point, "¬I_Q");
    assert_eq!(t.missing[0].outcome, "failure");
    let p = &c.outcome_points;
    assert_eq!((p.realized, p.predicted), (6, 7));
    assert_eq!(p.missing.len(), 1);
    assert_eq!(p.missing[0].point, "¬I_Q");
    assert_eq!(
        p.missing[0].example.as_deref(),
        Some(&["C_P", "G_P", "C_Q", "¬I_Q"].map(String::from)[..])
    );
}

#[test]
fn coverage_of_two_real_runs_lists_the_five_traces_never_realized() {
    let report = suite_of(
        &["scenarios/paper-fig1/nominal.toml", "tests/data/suite/pass"],
        None,
        1,
    );
    assert!(
        report.scenarios.iter().all(|r| r.passed),
        "{:#?}",
        report.scenarios
    );
    let c = fig1(&report);
    let t = c.traces.as_ref().unwrap();
    assert_eq!((t.realized, t.predicted), (2, 7));
    let missing: Vec<String> = t
        .missing
        .iter()
        .map(|m| format!("{} ({})", m.events.join(" "), m.point))
        .collect();
    assert_eq!(
        missing,
        [
            "C_P (C_P)",
            "C_P ¬I_P (¬I_P)",
            "C_P G_P C_Q (C_Q)",
            "C_P G_P C_Q ¬I_Q (¬I_Q)",
            "C_P G_P C_Q G_Q C_R ¬I_R (¬I_R)",
        ]
    );
    let points: Vec<&str> = c
        .outcome_points
        .missing
        .iter()
        .map(|m| m.point.as_str())
        .collect();
    assert_eq!(points.len(), 5);
    for p in ["C_P", "¬I_P", "C_Q", "¬I_Q", "¬I_R"] {
        assert!(points.contains(&p), "{points:?}");
    }
}

#[test]
fn wall_sweep_ends_by_position_and_two_shards_merge_to_the_whole() {
    let sweep = "tests/data/suite/sweep/wall_sweep.toml";
    let whole = suite_of(&[sweep], None, 1);
    let by_position: Vec<(String, String)> = whole
        .scenarios
        .iter()
        .map(|r| {
            let params = r.params.as_ref().expect("a swept run has its parameters");
            (
                params["world.objects.wall.position.0"].to_string(),
                r.point.clone().unwrap_or_default(),
            )
        })
        .collect();
    let expect = |x: &str, p: &str| (x.to_string(), p.to_string());
    assert_eq!(
        by_position,
        [
            expect("0.5", "¬I_P"),
            expect("0.625", "success"),
            expect("0.7", "success"),
            expect("0.8", "C_R"),
        ]
    );
    let dist: Vec<(String, usize)> = whole.sweeps[0]
        .distribution
        .iter()
        .map(|d| (d.point.clone(), d.count))
        .collect();
    assert_eq!(
        dist,
        [("success".into(), 2), ("¬I_P".into(), 1), ("C_R".into(), 1)]
    );

    let shards: Vec<(PathBuf, String)> = ["0/2", "1/2"]
        .iter()
        .map(|s| {
            let r = suite_of(&[sweep], Some(s), 1);
            assert_eq!(r.scenarios.len(), 2);
            (PathBuf::from(s), serde_json::to_string(&r).unwrap())
        })
        .collect();
    let merged = suite::merge(&shards).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        serde_json::to_string(&merged).unwrap(),
        serde_json::to_string(&whole).unwrap(),
        "the merged shards differ from the unsharded sweep"
    );
    // One shard alone is not the suite.
    let err = suite::merge(&shards[..1]).unwrap_err().to_string();
    assert!(err.contains("missing shards: 1/2"), "{err}");
}

#[test]
fn repeat_2_finds_the_nominal_run_identical() {
    let report = suite_of(&["scenarios/paper-fig1/nominal.toml"], None, 2);
    let r = &report.scenarios[0];
    let check = r.repeat.as_ref().expect("--repeat 2 reports its check");
    assert!(check.identical, "{:?}", check.difference);
    assert_eq!(check.runs, 2);
    assert!(r.passed);
    assert!(
        r.data_digest
            .as_deref()
            .is_some_and(|d| d.starts_with("fnv1a64:"))
    );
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
    assert!(
        xml.contains(r#"tests="1" failures="1" errors="0""#),
        "{xml}"
    );
    assert!(
        xml.contains("<failure message=\"expected outcome point ¬I_Q"),
        "{xml}"
    );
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
