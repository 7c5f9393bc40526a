//! The text report of a suite: one line per run (passed runs of a large
//! sweep left out), the reasons of each failure with the realized trace and
//! its times, each sweep's distribution of outcome points, each program's
//! coverage, each program's properties on the realized traces (the runs that
//! violate each), the coverage gate if one was required, and a closing count.

use super::{TestReport, failure_reasons, point_or_end};
use crate::coverage::{self, Coverage};
use crate::gate::CoverageGate;
use crate::run::{End, ScenarioResult};
use std::io::{self, Write};

/// A sweep with more runs than this lists only its failed runs one by one.
pub const LIST_SWEEP_RUNS: usize = 50;
/// Text output lists at most this many missing traces per program.
pub const LIST_MISSING_TRACES: usize = 20;
/// A property's line names at most this many runs that violate it.
pub const LIST_VIOLATING_RUNS: usize = 10;
/// The coverage gate names at most this many of a program's missing traces.
pub const GATE_MISSING_TRACES: usize = 5;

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
    write_properties(&report.scenarios, out)?;
    if let Some(g) = &report.coverage_gate {
        write_gate(g, out)?;
    }
    let s = &report.summary;
    let errors = if s.errors > 0 {
        format!(" ({} could not run)", s.errors)
    } else {
        String::new()
    };
    let gate = match &report.coverage_gate {
        Some(g) if g.passed => format!("; coverage {} met", g.required),
        Some(g) => format!("; coverage {} NOT met", g.required),
        None => String::new(),
    };
    writeln!(
        out,
        "\n{} passed, {} failed{errors}{gate}{footer}",
        s.passed, s.failed
    )
}

/// The coverage gate: a line per program, and what is missing where a
/// level is not met.
fn write_gate(g: &CoverageGate, out: &mut dyn Write) -> io::Result<()> {
    writeln!(
        out,
        "\ncoverage required ({}): {}",
        g.required,
        if g.passed { "met" } else { "NOT met" }
    )?;
    for p in &g.programs {
        if let Some(why) = &p.not_gated {
            writeln!(out, "  {}: not gated: {why}", p.program)?;
            continue;
        }
        let measures = [("outcome points", &p.points), ("traces", &p.traces)];
        let mut parts: Vec<String> = measures
            .iter()
            .filter_map(|(what, m)| {
                let m = m.as_ref()?;
                let below = if m.passed {
                    String::new()
                } else {
                    format!(", BELOW {} %", m.required_percent)
                };
                Some(format!(
                    "{what} {} of {} ({:.1} %{below})",
                    m.realized, m.counted, m.percent
                ))
            })
            .collect();
        if let Some(why) = &p.traces_not_gated {
            parts.push(format!("traces not gated ({why})"));
        }
        writeln!(out, "  {}: {}", p.program, parts.join(", "))?;
        for (what, m) in measures {
            let Some(m) = m.as_ref().filter(|m| !m.passed) else {
                continue;
            };
            // Traces are listed under the program's coverage above; a few
            // here say what kind is missing.
            let (limit, sep) = if what == "traces" {
                (GATE_MISSING_TRACES, "; ")
            } else {
                (usize::MAX, ", ")
            };
            let shown: Vec<&str> = m.missing.iter().take(limit).map(String::as_str).collect();
            let more = m.missing.len() - shown.len();
            writeln!(
                out,
                "    missing {what}: {}{}",
                shown.join(sep),
                if more > 0 {
                    format!("{sep}... and {more} more (listed above)")
                } else {
                    String::new()
                }
            )?;
        }
    }
    Ok(())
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
        let nobody = if c.abstract_names.is_empty() {
            "no scenario runs it".to_string()
        } else {
            format!(
                "no scenario can run it (abstract: {})",
                c.abstract_names.join(", ")
            )
        };
        return writeln!(
            out,
            "\ncoverage of {} (main `{}`): {nobody} ({} outcome points{traces})",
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
    let impossible = match (&c.explanations, p.impossible) {
        (Some(file), n) if n > 0 => format!(" ({n} cannot happen, says {file})"),
        _ => String::new(),
    };
    writeln!(
        out,
        "  outcome points: {} of {} realized{impossible}{}",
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
        let ex = match (&m.impossible, &m.example) {
            (Some(why), _) => format!("cannot happen: {why}"),
            (None, Some(e)) if e.is_empty() => "e.g. ε".to_string(),
            (None, Some(e)) => format!("e.g. {}", e.join(" ")),
            (None, None) => "(no example within the search bound)".into(),
        };
        writeln!(out, "    {:<w$}  {:<14}  {ex}", m.point, m.outcome)?;
    }
    for q in p
        .points
        .iter()
        .filter(|q| q.runs > 0 && q.impossible.is_some())
    {
        writeln!(
            out,
            "  {} is realized by {} run{}, yet {} says it cannot happen: the explanation is wrong",
            q.point,
            q.runs,
            if q.runs == 1 { "" } else { "s" },
            c.explanations.as_deref().unwrap_or("the coverage file")
        )?;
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
            let impossible = if t.impossible > 0 {
                format!(" ({} end at points that cannot happen)", t.impossible)
            } else {
                String::new()
            };
            writeln!(
                out,
                "  traces: {} of {} realized{impossible}{}",
                t.realized,
                t.predicted,
                if t.missing.is_empty() {
                    ""
                } else {
                    "; never realized:"
                }
            )?;
            let cannot = |point: &str| {
                p.missing
                    .iter()
                    .any(|m| m.point == point && m.impossible.is_some())
            };
            for m in t.missing.iter().take(LIST_MISSING_TRACES) {
                let events = if m.events.is_empty() {
                    "ε".to_string()
                } else {
                    m.events.join(" ")
                };
                writeln!(
                    out,
                    "    {events}  ({}, outcome point {}{})",
                    m.outcome,
                    m.point,
                    if cannot(&m.point) {
                        ", cannot happen"
                    } else {
                        ""
                    }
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

/// One property of a program over the suite's runs, in the program's order.
struct PropertyRuns<'a> {
    name: &'a str,
    formula: &'a str,
    checked: usize,
    violated: Vec<&'a str>,
}

/// Each program's properties over the runs that checked them: held on every run, or
/// the runs whose realized trace violates it (each a counterexample `taskgram verify`
/// predicts). Programs without properties are left out.
fn write_properties(runs: &[ScenarioResult], out: &mut dyn Write) -> io::Result<()> {
    let mut programs: Vec<(&str, Vec<PropertyRuns>)> = Vec::new();
    for r in runs {
        let Some(program) = r.program.as_deref() else {
            continue;
        };
        if r.properties.is_empty() {
            continue;
        }
        let at = match programs.iter().position(|(p, _)| *p == program) {
            Some(i) => i,
            None => {
                programs.push((program, Vec::new()));
                programs.len() - 1
            }
        };
        let props = &mut programs[at].1;
        for p in &r.properties {
            let at = match props.iter().position(|x| x.name == p.name) {
                Some(i) => i,
                None => {
                    props.push(PropertyRuns {
                        name: &p.name,
                        formula: &p.formula,
                        checked: 0,
                        violated: Vec::new(),
                    });
                    props.len() - 1
                }
            };
            let entry = &mut props[at];
            entry.checked += 1;
            if !p.holds {
                entry.violated.push(&r.run);
            }
        }
    }
    for (program, props) in programs {
        writeln!(
            out,
            "
properties of {program} on the realized traces:"
        )?;
        let w = props
            .iter()
            .map(|p| p.name.chars().count())
            .max()
            .unwrap_or(0);
        for PropertyRuns {
            name,
            formula,
            checked,
            violated,
        } in props
        {
            let verdict = if violated.is_empty() {
                let s = if checked == 1 { "" } else { "s" };
                format!(
                    "holds on {} {checked} run{s}",
                    if checked == 1 { "its" } else { "all" }
                )
            } else {
                let shown: Vec<&str> = violated.iter().take(LIST_VIOLATING_RUNS).copied().collect();
                let more = violated.len() - shown.len();
                let more = if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                };
                format!(
                    "VIOLATED by {} of {checked}: {}{more}",
                    violated.len(),
                    shown.join(", ")
                )
            };
            writeln!(out, "  {name:<w$}  {verdict}  ({formula})")?;
        }
    }
    Ok(())
}
