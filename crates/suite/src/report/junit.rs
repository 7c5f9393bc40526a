//! The report as JUnit XML for CI dashboards, through `quick-junit` (which
//! escapes the text and drops what XML cannot hold): one `<testsuite>` per
//! scenario file, one `<testcase>` per run (a sweep's runs are
//! `file.toml[i]`, with their parameters as properties); a failed run has a
//! `<failure>` with its reasons, one that could not be loaded an `<error>`;
//! the trace, the outcome point and membership are in `<system-out>`.

use super::{TestReport, failure_reasons};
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
    junit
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
