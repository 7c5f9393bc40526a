//! The bundled scenarios and the suite machinery behind `taskgram test`, run
//! through the library on the real simulator: coverage, sweeps, shards and
//! their merge, the determinism check, bad input, and the JUnit report.

use std::path::{Path, PathBuf};
use taskgram_suite::quick_junit::{NonSuccessKind, Report, TestCaseStatus};
use taskgram_suite::report::junit;
use taskgram_suite::{Coverage, End, ScenarioResult, SuiteConfig, TestReport, Verdict};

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
    taskgram_suite::run_suite(&cfg, None, &|_| {}).unwrap_or_else(|e| panic!("{e}"))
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

fn fig1(report: &TestReport) -> &Coverage {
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
    assert_eq!(report.verdict(), Verdict::Passed);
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
    let merged = taskgram_suite::merge(&shards).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        serde_json::to_string(&merged).unwrap(),
        serde_json::to_string(&whole).unwrap(),
        "the merged shards differ from the unsharded sweep"
    );
    // One shard alone is not the suite.
    let err = taskgram_suite::merge(&shards[..1]).unwrap_err().to_string();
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

fn junit_of(report: &TestReport) -> Report {
    let mut xml = Vec::new();
    junit::write(report, &mut xml).unwrap();
    let xml = String::from_utf8(xml).unwrap();
    assert!(
        xml.starts_with(r#"<?xml version="1.0" encoding="UTF-8"?>"#),
        "{xml}"
    );
    // Read back with an XML parser: the file is well-formed JUnit.
    Report::deserialize_from_str(&xml).unwrap_or_else(|e| panic!("{e}\n{xml}"))
}

#[test]
fn a_failing_expectation_is_a_junit_failure_that_says_why() {
    let report = suite_of(&["tests/data/suite/fail"], None, 1);
    assert_eq!(report.verdict(), Verdict::Failed);
    let r = &report.scenarios[0];
    assert_eq!(
        (r.end, r.passed, r.expected_ok),
        (End::Finished, false, Some(false))
    );
    let junit = junit_of(&report);
    assert_eq!(junit.name.as_deref(), Some(junit::NAME));
    assert_eq!((junit.tests, junit.failures, junit.errors), (1, 1, 0));
    let suite = &junit.test_suites[0];
    assert_eq!(suite.name.as_str(), r.path);
    assert_eq!((suite.tests, suite.failures, suite.errors), (1, 1, 0));
    let case = &suite.test_cases[0];
    assert_eq!(case.name.as_str(), r.run);
    assert_eq!(case.classname.as_deref(), Some(r.path.as_str()));
    let TestCaseStatus::NonSuccess {
        kind,
        message,
        description,
        ..
    } = &case.status
    else {
        panic!("a failed run is not a success: {:?}", case.status);
    };
    assert_eq!(*kind, NonSuccessKind::Failure);
    assert_eq!(
        message.as_deref(),
        Some("expected outcome point ¬I_Q, but the run ended at outcome point success")
    );
    assert_eq!(
        description.as_deref(),
        Some("expected outcome point ¬I_Q, but the run ended at outcome point success")
    );
    assert_eq!(
        case.system_out.as_deref(),
        Some("trace: C_P G_P C_Q G_Q C_R G_R\noutcome point: success\nmember: true")
    );
}

#[test]
fn a_bad_sweep_is_a_run_that_did_not_load_naming_the_parameter_and_its_line() {
    let report = suite_of(&["tests/data/suite/bad"], None, 1);
    assert_eq!(report.verdict(), Verdict::BadInput);
    assert_eq!(report.summary.errors, 1);
    let r = &report.scenarios[0];
    assert_eq!(r.end, End::Error);
    let error = r.error.as_deref().unwrap_or_default();
    assert!(
        error.contains("no element named `door`") && error.contains("unknown_parameter.toml:"),
        "{error}"
    );
    let junit = junit_of(&report);
    assert_eq!((junit.tests, junit.failures, junit.errors), (1, 0, 1));
    let case = &junit.test_suites[0].test_cases[0];
    let TestCaseStatus::NonSuccess { kind, message, .. } = &case.status else {
        panic!("{:?}", case.status);
    };
    assert_eq!(*kind, NonSuccessKind::Error);
    assert!(
        message.as_deref().is_some_and(|m| m.contains("E0423")),
        "{message:?}"
    );
    // Nothing ran: no trace to show.
    assert_eq!(case.system_out, None);
}

#[test]
fn a_swept_run_carries_its_parameters_as_junit_properties() {
    let report = suite_of(&["tests/data/suite/sweep/wall_sweep.toml"], Some("1/2"), 1);
    let junit = junit_of(&report);
    let suite = &junit.test_suites[0];
    let props: Vec<(&str, &str)> = suite
        .properties
        .iter()
        .map(|p| (p.name.as_str(), p.value.as_str()))
        .collect();
    assert_eq!(
        props,
        [
            ("sweep.parameters", "world.objects.wall.position.0"),
            ("sweep.runs", "4")
        ]
    );
    let cases: Vec<(&str, Vec<(&str, &str)>)> = suite
        .test_cases
        .iter()
        .map(|c| {
            let p = c
                .properties
                .iter()
                .map(|p| (p.name.as_str(), p.value.as_str()));
            (c.name.as_str(), p.collect())
        })
        .collect();
    let file = suite.name.as_str();
    assert_eq!(
        cases,
        [
            (
                format!("{file}[1]").as_str(),
                vec![("world.objects.wall.position.0", "0.625")]
            ),
            (
                format!("{file}[3]").as_str(),
                vec![("world.objects.wall.position.0", "0.8")]
            ),
        ]
    );
    // The values are also in the run's output, before its trace.
    let out = suite.test_cases[0]
        .system_out
        .as_deref()
        .unwrap_or_default();
    assert!(
        out.starts_with("world.objects.wall.position.0 = 0.625\ntrace: C_P"),
        "{out}"
    );
}

#[test]
fn a_missing_path_stops_the_suite_naming_it() {
    let cfg = SuiteConfig {
        paths: vec![root().join("no/such/dir")],
        jobs: 1,
        repeat: 1,
        shard: None,
    };
    let e = taskgram_suite::run_suite(&cfg, None, &|_| {}).unwrap_err();
    assert!(e.rendered().starts_with("error: cannot read `"), "{e}");
    assert!(e.to_string().contains("no/such/dir"), "{e}");
}
