//! The text report of a suite: one line per run (passed runs of a large
//! sweep left out), the reasons of each failure with the realized trace and
//! its times, each sweep's distribution of outcome points, each program's
//! coverage, and a closing count.

use super::{TestReport, failure_reasons, point_or_end};
use crate::coverage::{self, Coverage};
use crate::run::{End, ScenarioResult};
use std::io::{self, Write};

/// A sweep with more runs than this lists only its failed runs one by one.
pub const LIST_SWEEP_RUNS: usize = 50;
/// Text output lists at most this many missing traces per program.
pub const LIST_MISSING_TRACES: usize = 20;

/// `PASS`, `FAIL`, or `ERROR` for a run that did not load.
pub fn status(r: &ScenarioResult) -> &'static str {
    if r.passed {
        "PASS"
    } else if r.end == End::Error {
        "ERROR"
    } else {
        "FAIL"
    }
}

/// The text report; `footer` ends its last line (the wall time, which the
/// report itself does not hold).
pub fn write(report: &TestReport, footer: &str, out: &mut dyn Write) -> io::Result<()> {
    let width = report
        .scenarios
        .iter()
        .map(|s| s.run.chars().count())
        .max()
        .unwrap_or(0)
        .min(60);
    let pw = report
        .scenarios
        .iter()
        .filter_map(|s| s.point.as_ref().map(|p| p.chars().count()))
        .max()
        .unwrap_or(1)
        .clamp(7, 20);
    let big_sweeps: Vec<&str> = report
        .sweeps
        .iter()
        .filter(|s| s.reported > LIST_SWEEP_RUNS)
        .map(|s| s.info.path.as_str())
        .collect();
    for r in &report.scenarios {
        if r.passed && r.variant.is_some() && big_sweeps.contains(&r.path.as_str()) {
            continue;
        }
        let point = r.point.as_deref().unwrap_or("-");
        let line = format!(
            "{:<5}  {:<width$}  {point:<pw$}  {}",
            status(r),
            r.run,
            r.trace()
        );
        writeln!(out, "{}", line.trim_end())?;
        if r.variant.is_some() {
            writeln!(out, "       {}", r.params_text())?;
        }
        if !r.passed {
            for why in failure_reasons(r) {
                for (i, line) in why.lines().enumerate() {
                    writeln!(out, "       {}{line}", if i == 0 { "" } else { "  " })?;
                }
            }
            if !r.events.is_empty() {
                let timed: Vec<String> = r
                    .events
                    .iter()
                    .map(|e| format!("{} at {:.3} s", e.event, e.t))
                    .collect();
                writeln!(out, "       realized: {}", timed.join(", "))?;
            }
        }
    }
    for s in &report.sweeps {
        let shown = if s.reported > LIST_SWEEP_RUNS {
            " (passed runs not listed)"
        } else {
            ""
        };
        writeln!(
            out,
            "\nsweep {}: {} of {} runs over {}{shown}",
            s.info.path,
            s.reported,
            s.info.runs,
            s.info.parameters.join(" × ")
        )?;
        let w = s
            .distribution
            .iter()
            .map(|d| d.point.chars().count())
            .max()
            .unwrap_or(0);
        for d in &s.distribution {
            let pct = 100.0 * d.count as f64 / s.reported.max(1) as f64;
            let runs: Vec<String> = report
                .scenarios
                .iter()
                .filter(|r| {
                    r.path == s.info.path && r.variant.is_some() && point_or_end(r) == d.point
                })
                .filter_map(|r| r.variant.map(|v| v.to_string()))
                .collect();
            let runs = if runs.len() <= 20 {
                let s = if runs.len() == 1 { "" } else { "s" };
                format!("  run{s} {}", runs.join(", "))
            } else {
                String::new()
            };
            writeln!(
                out,
                "  {:<w$}  {:>6} ({pct:>5.1} %){runs}",
                d.point,
                format!("{}/{}", d.count, s.reported),
            )?;
        }
    }
    for c in &report.coverage {
        write_coverage(c, out)?;
    }
    let s = &report.summary;
    let errors = if s.errors > 0 {
        format!(" ({} could not run)", s.errors)
    } else {
        String::new()
    };
    writeln!(
        out,
        "\n{} passed, {} failed{errors}{footer}",
        s.passed, s.failed
    )
}

fn write_coverage(c: &Coverage, out: &mut dyn Write) -> io::Result<()> {
    let p = &c.outcome_points;
    if c.runs == 0 {
        // A program found beside the scenarios that none of them runs: one
        // line is enough to notice it (the JSON report has the details).
        let traces = match &c.traces {
            Some(t) => format!(", {} traces", t.predicted),
            None if c.finite => String::new(),
            None => ", an infinite language".into(),
        };
        return writeln!(
            out,
            "\ncoverage of {} (main `{}`): no scenario runs it ({} outcome points{traces})",
            c.program, c.main, p.predicted
        );
    }
    writeln!(
        out,
        "\ncoverage of {} (main `{}`, {} run{}):",
        c.program,
        c.main,
        c.runs,
        if c.runs == 1 { "" } else { "s" }
    )?;
    writeln!(
        out,
        "  outcome points: {} of {} realized{}",
        p.realized,
        p.predicted,
        if p.missing.is_empty() {
            ""
        } else {
            "; never realized:"
        }
    )?;
    let w = p
        .missing
        .iter()
        .map(|m| m.point.chars().count())
        .max()
        .unwrap_or(0);
    for m in &p.missing {
        let ex = match &m.example {
            Some(e) if e.is_empty() => "ε".to_string(),
            Some(e) => e.join(" "),
            None => "(no example within the search bound)".into(),
        };
        writeln!(out, "    {:<w$}  {:<14}  e.g. {ex}", m.point, m.outcome)?;
    }
    match &c.traces {
        None if c.finite => writeln!(
            out,
            "  traces: more than {} predicted; covered by outcome points only",
            coverage::MAX_TRACES
        )?,
        None => writeln!(
            out,
            "  traces: the language is infinite; covered by outcome points only"
        )?,
        Some(t) => {
            writeln!(
                out,
                "  traces: {} of {} realized{}",
                t.realized,
                t.predicted,
                if t.missing.is_empty() {
                    ""
                } else {
                    "; never realized:"
                }
            )?;
            for m in t.missing.iter().take(LIST_MISSING_TRACES) {
                let events = if m.events.is_empty() {
                    "ε".to_string()
                } else {
                    m.events.join(" ")
                };
                writeln!(
                    out,
                    "    {events}  ({}, outcome point {})",
                    m.outcome, m.point
                )?;
            }
            if t.missing.len() > LIST_MISSING_TRACES {
                writeln!(
                    out,
                    "    ... and {} more (the JSON report lists them all)",
                    t.missing.len() - LIST_MISSING_TRACES
                )?;
            }
        }
    }
    Ok(())
}
