//! The bundled scenarios and the suite machinery behind `taskgram test`, run
//! through the library on the real simulator: coverage and its gate, the
//! coverage files' explanations, sweeps, shards and their merge, the
//! determinism check, bad input, and the JUnit report.

use std::path::{Path, PathBuf};
use taskgram_suite::quick_junit::{NonSuccessKind, Report, TestCaseStatus};
use taskgram_suite::report::junit;
use taskgram_suite::{
    Coverage, End, Requirement, ScenarioResult, SuiteConfig, TestReport, Verdict,
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn suite_of(paths: &[&str], shard: Option<&str>, repeat: usize) -> TestReport {
    let cfg = SuiteConfig {
        paths: paths.iter().map(|p| root().join(p)).collect(),
        jobs: 2,
        repeat,
        shard: shard.map(|s| s.parse().unwrap()),
        require_coverage: None,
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
    every_trace_a_scenario_readme_shows_is_realized(&report);
    bundled_suite_meets_every_point_and_a_sixth_of_the_traces(report);
}

/// `(a b)²` written out: `a b a b`.
fn expand_repetitions(trace: &str) -> String {
    const POWERS: [(char, usize); 8] = [
        ('²', 2),
        ('³', 3),
        ('⁴', 4),
        ('⁵', 5),
        ('⁶', 6),
        ('⁷', 7),
        ('⁸', 8),
        ('⁹', 9),
    ];
    let mut out = String::new();
    let mut rest = trace;
    while let Some(open) = rest.find('(') {
        out.push_str(&rest[..open]);
        let Some(close) = rest[open..].find(')').map(|c| open + c) else {
            break;
        };
        let inner = &rest[open + 1..close];
        let after = &rest[close + 1..];
        let power = after
            .chars()
            .next()
            .and_then(|c| POWERS.iter().find(|(p, _)| *p == c));
        match power {
            Some((p, n)) => {
                out.push_str(&vec![inner; *n].join(" "));
                rest = &after[p.len_utf8()..];
            }
            None => {
                out.push_str(&rest[open..=close]);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// Whether `shown` (a README's trace, `…` first for a trace shown by its end) is `realized`.
fn shows(shown: &str, realized: &str) -> bool {
    let shown = expand_repetitions(shown);
    let shown: Vec<&str> = shown.split_whitespace().collect();
    let realized: Vec<&str> = realized.split_whitespace().collect();
    match shown.split_first() {
        Some((&"…", end)) => realized.ends_with(end),
        _ => realized == shown,
    }
}

/// The scenario READMEs' tables name a scenario in their first cell (`` `nominal.toml` ``) and
/// show the trace it realizes in a cell that starts with it in backticks (`` `C_P G_P …` ``, or
/// `` `… C_push_in ¬I_insert` `` for its end): each such trace is the one the run realized.
fn every_trace_a_scenario_readme_shows_is_realized(report: &TestReport) {
    let mut checked = 0;
    let mut wrong = Vec::new();
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    dirs.sort();
    for dir in dirs {
        let Ok(readme) = std::fs::read_to_string(dir.join("README.md")) else {
            continue;
        };
        let dir_name = dir.file_name().unwrap().to_string_lossy().into_owned();
        for (n, line) in readme.lines().enumerate() {
            let Some(rest) = line.strip_prefix("| `") else {
                continue;
            };
            let Some((file, cells)) = rest.split_once("` |") else {
                continue;
            };
            if !file.ends_with(".toml") {
                continue;
            }
            let wanted = format!("{dir_name}/{file}");
            let runs: Vec<&ScenarioResult> = report
                .scenarios
                .iter()
                .filter(|r| r.path.replace('\\', "/").ends_with(&wanted) && r.variant.is_none())
                .collect();
            let place = format!("scenarios/{dir_name}/README.md:{}", n + 1);
            let [run] = runs[..] else {
                wrong.push(format!("{place}: `{file}` is not one run of the suite"));
                continue;
            };
            for cell in cells.split('|') {
                let Some(quoted) = cell.trim().strip_prefix('`') else {
                    continue;
                };
                let Some((trace, _)) = quoted.split_once('`') else {
                    continue;
                };
                let first = trace.trim_start_matches(['…', ' ', '(']);
                if !(first.starts_with("C_") || first.starts_with("G_") || first.starts_with("¬I_"))
                {
                    continue;
                }
                checked += 1;
                if !shows(trace, &run.trace()) {
                    wrong.push(format!(
                        "{place}: `{file}` shows `{trace}`, realizes `{}`",
                        run.trace()
                    ));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // The bundled READMEs show some sixty traces; a table whose form changed would show none.
    assert!(
        checked >= 60,
        "only {checked} traces found in the scenario READMEs"
    );
}

#[test]
fn a_readme_trace_may_repeat_a_part_and_show_only_the_end() {
    assert_eq!(expand_repetitions("(a b)² c"), "a b a b c");
    assert_eq!(expand_repetitions("(a)³"), "a a a");
    assert_eq!(expand_repetitions("x (not a power) y"), "x (not a power) y");
    assert!(shows("… C_turn ¬I_turn", "C_grip G_grip C_turn ¬I_turn"));
    assert!(!shows("… C_turn ¬I_turn", "C_grip G_grip C_turn G_turn"));
    assert!(shows("C_P ¬I_P", "C_P ¬I_P"));
    assert!(!shows("C_P", "C_P ¬I_P"));
    assert!(shows(
        "(C_step G_step ¬in_hole searching)² C_step",
        "C_step G_step ¬in_hole searching C_step G_step ¬in_hole searching C_step"
    ));
}

fn requirement(spec: &str) -> Requirement {
    spec.parse().unwrap_or_else(|e| panic!("{e}"))
}

/// The gate on the bundled suite: every outcome point that can happen is
/// realized (peg-in-hole's and search's coverage files explain three that
/// cannot), and the least covered finite language, preshape's 50
/// interleavings, has 8 of its traces realized: 16 %.
fn bundled_suite_meets_every_point_and_a_sixth_of_the_traces(mut report: TestReport) {
    let peg = report
        .coverage
        .iter()
        .find(|c| c.program.ends_with("peg-in-hole/insert.task"))
        .unwrap();
    assert_eq!(
        peg.explanations.as_deref(),
        Some("scenarios/peg-in-hole/insert.coverage.toml")
            .map(|p| root().join(p))
            .map(|p| taskgram_suite::plan::normalize(&p))
            .as_deref()
    );
    let p = &peg.outcome_points;
    assert_eq!((p.realized, p.predicted, p.impossible), (9, 11, 2));
    let reasons: Vec<(&str, bool)> = p
        .missing
        .iter()
        .map(|m| (m.point.as_str(), m.impossible.is_some()))
        .collect();
    assert_eq!(reasons, [("¬G_insert", true), ("C_chamfer", true)]);
    let t = peg.traces.as_ref().unwrap();
    assert_eq!((t.realized, t.predicted, t.impossible), (9, 13, 2));

    report.require(&requirement("points=100%,traces=16%"));
    let gate = report.coverage_gate.as_ref().unwrap();
    // Two bundled programs are examples of one behaviour each, not suites of their own
    // outcomes: search-else (the else branch, two runs) and sensed/glue (oracle against
    // sensed, two runs). They are below 100 % of their points, and exactly they.
    assert!(!gate.passed, "{gate:#?}");
    assert_eq!(report.verdict(), Verdict::Uncovered);
    let below: Vec<(&str, Vec<&str>)> = gate
        .programs
        .iter()
        .filter_map(|p| {
            let m = p.points.as_ref()?;
            (!m.passed).then(|| {
                let name = p.program.rsplit('/').next().unwrap();
                (name, m.missing.iter().map(String::as_str).collect())
            })
        })
        .collect();
    assert_eq!(
        below,
        [
            (
                "search-else.task",
                vec!["¬I_step", "¬I_insert", "C_step", "C_insert"]
            ),
            (
                "glue.task",
                vec!["¬I_approach", "¬I_press", "C_approach", "C_press", "C_cure"]
            ),
        ],
        "{gate:#?}"
    );
    let gated: Vec<&str> = gate
        .programs
        .iter()
        .filter(|p| p.not_gated.is_none())
        .map(|p| p.program.rsplit('/').next().unwrap())
        .collect();
    // Four of the five programs of scenarios/examples are abstract: not gated.
    assert_eq!(
        gated,
        [
            "search-else.task",
            "fig1.task",
            "insert.task",
            "preshape.task",
            "tighten.task",
            "search.task",
            "glue.task",
            "fig1.task",
            "jaw.task",
            "compliant.task",
            "rigid.task",
            "follow.task",
            "fig1.task"
        ]
    );
    let peg_gate = gate
        .programs
        .iter()
        .find(|g| g.program.ends_with("peg-in-hole/insert.task"))
        .unwrap();
    let m = peg_gate.traces.as_ref().unwrap();
    assert_eq!((m.realized, m.counted), (9, 11));
    assert_eq!(
        m.missing,
        [
            "C_grip G_grip C_insert C_approach ¬I_insert",
            "C_grip G_grip C_insert C_approach G_approach C_chamfer ¬I_insert"
        ]
    );

    report.require(&requirement("traces=17%"));
    let gate = report.coverage_gate.as_ref().unwrap();
    assert!(!gate.passed);
    assert_eq!(report.verdict(), Verdict::Uncovered);
    let below: Vec<&str> = gate
        .programs
        .iter()
        .filter(|p| p.traces.as_ref().is_some_and(|m| !m.passed))
        .map(|p| p.program.rsplit('/').next().unwrap())
        .collect();
    assert_eq!(below, ["preshape.task"]);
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

    // The gate names the one point and the one trace.
    let mut report = report;
    report.require(&requirement("points=100%,traces=80%"));
    assert_eq!(report.verdict(), Verdict::Uncovered);
    let g = &report.coverage_gate.as_ref().unwrap().programs[0];
    let (points, traces) = (g.points.as_ref().unwrap(), g.traces.as_ref().unwrap());
    assert_eq!(
        (points.realized, points.counted, points.passed),
        (6, 7, false)
    );
    assert_eq!(points.missing, ["¬I_Q"]);
    // 6 of 7 is 85.7 %: enough for 80 %.
    assert!(traces.passed, "{traces:?}");
    let mut text = Vec::new();
    taskgram_suite::report::text::write(&report, "", &mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    assert!(
        text.contains("\ncoverage required (points=100%,traces=80%): NOT met\n"),
        "{text}"
    );
    assert!(
        text.contains(
            "scenarios/paper-fig1/fig1.task: outcome points 6 of 7 (85.7 %, BELOW 100 %), \
             traces 6 of 7 (85.7 %)\n    missing outcome points: ¬I_Q\n"
        ),
        "{text}"
    );
    let junit = junit_of(&report);
    let coverage = junit
        .test_suites
        .iter()
        .find(|s| s.name.as_str() == junit::COVERAGE_SUITE)
        .expect("a coverage test suite");
    match &coverage.test_cases[0].status {
        TestCaseStatus::NonSuccess {
            kind: NonSuccessKind::Failure,
            message: Some(m),
            description: Some(d),
            ..
        } => {
            let (m, d) = (m.as_str(), d.as_str());
            assert!(
                m.starts_with("coverage below the requirement: outcome points: 6 of 7"),
                "{m}"
            );
            assert!(d.contains("missing:\n  ¬I_Q"), "{d}");
        }
        other => panic!("not a failure: {other:?}"),
    }
}

/// A copy of figure 1's program in a temporary directory with a coverage
/// file, and the scenarios named run against that copy.
fn fig1_copy_with(coverage_file: &str, scenarios: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let fig1 = root().join("scenarios/paper-fig1");
    std::fs::copy(fig1.join("fig1.task"), dir.path().join("fig1.task")).unwrap();
    std::fs::write(dir.path().join("fig1.coverage.toml"), coverage_file).unwrap();
    // The robot's files (URDF, SRDF) by absolute paths: the copy lives elsewhere.
    let robots = format!("\"{}/", root().join("robots").display());
    for name in scenarios {
        let text = std::fs::read_to_string(fig1.join(name))
            .unwrap()
            .replace("\"../../robots/", &robots);
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    dir
}

#[test]
fn an_explanation_a_run_contradicts_is_reported_and_does_not_count() {
    let dir = fig1_copy_with(
        "[impossible]\n\"¬I_Q\" = \"nothing pushes the tool off the table\"\n\
         C_R = \"the wall is always there\"\n",
        &["q-push.toml"],
    );
    let mut report = suite_of(&[dir.path().to_str().unwrap()], None, 1);
    assert!(
        report.scenarios[0].passed,
        "{}",
        describe(&report.scenarios[0])
    );
    let c = &report.coverage[0];
    let p = &c.outcome_points;
    // ¬I_Q happened: only C_R still counts as impossible.
    assert_eq!((p.realized, p.predicted, p.impossible), (1, 7, 1));
    let q = p.points.iter().find(|q| q.point == "¬I_Q").unwrap();
    assert_eq!(q.runs, 1);
    assert_eq!(
        q.impossible.as_deref(),
        Some("nothing pushes the tool off the table")
    );
    let mut text = Vec::new();
    taskgram_suite::report::text::write(&report, "", &mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    assert!(
        text.contains("¬I_Q is realized by 1 run, yet ")
            && text.contains("the explanation is wrong"),
        "{text}"
    );
    report.require(&requirement("points=100%"));
    let m = report.coverage_gate.as_ref().unwrap().programs[0]
        .points
        .clone()
        .unwrap();
    // 7 predicted, C_R explained: 6 count, ¬I_Q among the realized.
    assert_eq!((m.realized, m.counted), (1, 6));
    // In the program's order of points: success, failures, non-terminations.
    assert_eq!(m.missing, ["success", "¬I_P", "¬I_R", "C_P", "C_Q"]);
}

#[test]
fn a_coverage_file_naming_no_outcome_point_stops_the_suite_at_its_place() {
    let dir = fig1_copy_with("[impossible]\nG_Q = \"typo\"\n", &[]);
    let cfg = SuiteConfig {
        paths: vec![dir.path().to_path_buf()],
        jobs: 1,
        repeat: 1,
        shard: None,
        require_coverage: None,
    };
    let e = taskgram_suite::run_suite(&cfg, None, &|_| {}).unwrap_err();
    let text = e.rendered();
    assert!(text.contains("E0441"), "{text}");
    assert!(
        text.contains("`G_Q` is not an outcome point of the program"),
        "{text}"
    );
    assert!(text.contains("fig1.coverage.toml:2:1"), "{text}");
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
    assert_eq!(
        err,
        "the reports lack shard 1/2: merge the report of every shard"
    );
    // Nor is a shard twice.
    let twice = [shards[0].clone(), shards[1].clone(), shards[0].clone()];
    let err = taskgram_suite::merge(&twice).unwrap_err().to_string();
    assert_eq!(err, "shard 0/2 is in two reports: 0/2 and 0/2");
    // Shards of different splits do not merge.
    let relabel = |(path, text): &(PathBuf, String), from: &str, to: &str| {
        assert!(text.contains(from), "{text}");
        (path.clone(), text.replace(from, to))
    };
    let other_split = [
        shards[0].clone(),
        relabel(
            &shards[1],
            r#""shard":{"index":1,"count":2}"#,
            r#""shard":{"index":1,"count":3}"#,
        ),
    ];
    let err = taskgram_suite::merge(&other_split).unwrap_err().to_string();
    assert_eq!(
        err,
        "0/2 and 1/2 are not shards of one split: shard 0/2 and shard 1/3"
    );
    // Every shard's report must be there, even when together they hold every
    // run: a shard without runs may be a job that failed.
    let of_three = [
        relabel(
            &shards[0],
            r#""shard":{"index":0,"count":2}"#,
            r#""shard":{"index":0,"count":3}"#,
        ),
        relabel(
            &shards[1],
            r#""shard":{"index":1,"count":2}"#,
            r#""shard":{"index":1,"count":3}"#,
        ),
    ];
    let err = taskgram_suite::merge(&of_three).unwrap_err().to_string();
    assert_eq!(
        err,
        "the reports lack shard 2/3: merge the report of every shard"
    );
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
        message.as_deref().is_some_and(|m| m.contains("E0433")),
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
        require_coverage: None,
    };
    let e = taskgram_suite::run_suite(&cfg, None, &|_| {}).unwrap_err();
    assert!(e.rendered().starts_with("error: cannot read `"), "{e}");
    assert!(e.to_string().contains("no/such/dir"), "{e}");
}
