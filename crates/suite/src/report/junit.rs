//! The report as JUnit XML for CI dashboards, through `quick-junit` (which
//! escapes the text and drops what XML cannot hold): one `<testsuite>` per
//! scenario file, one `<testcase>` per run (a sweep's runs are
//! `file.toml[i]`, with their parameters as properties); a failed run has a
//! `<failure>` with its reasons, one that could not be loaded an `<error>`;
//! the trace, the outcome point and membership are in `<system-out>`.
//! A coverage gate adds a `<testsuite name="coverage">` with a `<testcase>`
//! per program: a `<failure>` naming what is missing when it is below the
//! level, `<skipped>` when it is not gated.

use super::{TestReport, failure_reasons};
use crate::gate::{CoverageGate, ProgramGate};
use crate::run::{End, ScenarioResult};
use quick_junit::{NonSuccessKind, Property, Report, TestCase, TestCaseStatus, TestSuite};

/// The name of the `<testsuites>` element.
pub const NAME: &str = "taskgram test";

/// The JUnit model of a report.
pub fn report(report: &TestReport) -> Report {
    let mut junit = Report::new(NAME);
    let mut files: Vec<&str> = report.scenarios.iter().map(|r| r.path.as_str()).collect();
    files.dedup();
    for file in files {
        let mut suite = TestSuite::new(file);
        if let Some(s) = report.sweeps.iter().find(|s| s.info.path == file) {
            suite.add_property(Property::new(
                "sweep.parameters",
                s.info.parameters.join(", "),
            ));
            suite.add_property(Property::new("sweep.runs", s.info.runs.to_string()));
        }
        suite.add_test_cases(
            report
                .scenarios
                .iter()
                .filter(|r| r.path == file)
                .map(|r| test_case(r, file)),
        );
        junit.add_test_suite(suite);
    }
    if let Some(g) = &report.coverage_gate {
        junit.add_test_suite(gate_suite(g));
    }
    junit
}

/// The name of the coverage gate's `<testsuite>`.
pub const COVERAGE_SUITE: &str = "coverage";

fn gate_suite(g: &CoverageGate) -> TestSuite {
    let mut suite = TestSuite::new(COVERAGE_SUITE);
    suite.add_property(Property::new("coverage.required", g.required.as_str()));
    suite.add_test_cases(g.programs.iter().map(gate_case));
    suite
}

fn gate_case(p: &ProgramGate) -> TestCase {
    let mut shortfalls = Vec::new();
    let mut lines = Vec::new();
    for (what, m) in [("outcome points", &p.points), ("traces", &p.traces)] {
        let Some(m) = m else { continue };
        let line = format!(
            "{what}: {} of {} ({:.1} %), required {} %",
            m.realized, m.counted, m.percent, m.required_percent
        );
        if !m.passed {
            shortfalls.push(line.clone());
            lines.push(format!("{line}; missing:\n  {}", m.missing.join("\n  ")));
        } else {
            lines.push(line);
        }
    }
    if let Some(why) = &p.traces_not_gated {
        lines.push(format!("traces not gated: {why}"));
    }
    let status = if let Some(why) = &p.not_gated {
        let mut s = TestCaseStatus::skipped();
        s.set_message(format!("not gated: {why}"));
        s
    } else if shortfalls.is_empty() {
        TestCaseStatus::success()
    } else {
        let mut s = TestCaseStatus::non_success(NonSuccessKind::Failure);
        s.set_message(format!(
            "coverage below the requirement: {}",
            shortfalls.join("; ")
        ))
        .set_description(lines.join("\n"));
        s
    };
    let mut case = TestCase::new(p.program.as_str(), status);
    case.set_classname(COVERAGE_SUITE);
    // A failure's description already holds the lines.
    if shortfalls.is_empty() && !lines.is_empty() {
        case.set_system_out(lines.join("\n"));
    }
    case
}

fn test_case(r: &ScenarioResult, file: &str) -> TestCase {
    let status = if r.passed {
        TestCaseStatus::success()
    } else {
        let kind = if r.end == End::Error {
            NonSuccessKind::Error
        } else {
            NonSuccessKind::Failure
        };
        let why = failure_reasons(r);
        let first = why
            .first()
            .and_then(|w| w.lines().next())
            .unwrap_or("failed");
        let mut status = TestCaseStatus::non_success(kind);
        status.set_message(first).set_description(why.join("\n"));
        status
    };
    let mut case = TestCase::new(r.run.as_str(), status);
    case.set_classname(file);
    for (key, value) in r.params.iter().flatten() {
        case.add_property(Property::new(key.as_str(), value.to_string()));
    }
    let mut out = Vec::new();
    if r.params.is_some() {
        out.push(r.params_text());
    }
    if r.end != End::Error {
        out.push(format!(
            "trace: {}\noutcome point: {}\nmember: {}",
            r.trace(),
            r.point.as_deref().unwrap_or("-"),
            r.member
        ));
    }
    if !out.is_empty() {
        case.set_system_out(out.join("\n"));
    }
    case
}

/// Write the report as JUnit XML.
pub fn write(
    report: &TestReport,
    out: impl std::io::Write,
) -> Result<(), quick_junit::SerializeError> {
    self::report(report).serialize(out)
}
