//! `taskgram test [PATHS...]` and `taskgram merge REPORTS...`: run a suite
//! of scenarios (see [`crate::suite`]) and print what it found: each run's
//! realized trace, membership, expectation and outcome point, the
//! distribution of outcome points over each sweep, and the trace coverage
//! of each program.

use crate::Format;
use crate::input::InputError;
use crate::suite::{self, Coverage, ScenarioResult, SuiteConfig, TestReport};
use std::io::{self, IsTerminal, Write};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// `taskgram test --help`, after the options.
pub const TEST_HELP: &str = "Examples:\n  \
taskgram test scenarios/\n  \
taskgram test scenarios/ --jobs 2 --junit report.xml\n  \
taskgram test scenarios/paper-fig1/nominal.toml --repeat 2\n  \
taskgram test sweeps/ --shard 0/4 --output shard0.json && taskgram merge shard*.json\n\n\
A scenario's [sweep] table names parameters to vary (see docs/testing.md).\n\
Exit status: 0 all passed; 1 a run failed (not a member, not as expected, not deterministic); \
2 bad input.";

/// A sweep with more runs than this lists only its failed runs one by one.
pub const LIST_SWEEP_RUNS: usize = 50;
/// Text output lists at most this many missing traces per program.
pub const LIST_MISSING_TRACES: usize = 20;

#[derive(Debug, Clone)]
pub struct TestConfig {
    pub suite: SuiteConfig,
    pub format: Format,
    /// Also write the JSON report here.
    pub output: Option<PathBuf>,
    /// Also write a JUnit XML report here.
    pub junit: Option<PathBuf>,
}

/// What to do with a report, for both `test` and `merge`.
#[derive(Debug, Clone)]
pub struct ReportConfig {
    pub format: Format,
    pub output: Option<PathBuf>,
    pub junit: Option<PathBuf>,
}

/// The arguments of `taskgram test`.
#[derive(Debug, Clone, clap::Args)]
pub struct TestArgs {
    /// Scenario files (.toml) and directories to search for them
    /// recursively; `.task` files found are included in the coverage report.
    #[arg(default_value = "scenarios")]
    pub paths: Vec<PathBuf>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Also write a JUnit XML report to FILE.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Also write the JSON report to FILE (what `taskgram merge` reads).
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Runs at once; default: the number of cores.
    #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub jobs: Option<u64>,
    /// Run each scenario N times; fail on any difference in the realized
    /// trace (events, ticks, times) or in the recorded per-tick data.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub repeat: u64,
    /// Run only the runs whose index is i modulo n (0 <= i < n), for one
    /// node of an array job; merge the shards' --output with `taskgram merge`.
    #[arg(long, value_name = "i/n")]
    pub shard: Option<suite::Shard>,
}

impl TestArgs {
    pub fn config(&self) -> TestConfig {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        TestConfig {
            suite: SuiteConfig {
                paths: self.paths.clone(),
                jobs: self.jobs.map_or(cores, |j| j as usize),
                repeat: self.repeat as usize,
                shard: self.shard,
            },
            format: self.format,
            output: self.output.clone(),
            junit: self.junit.clone(),
        }
    }
}

/// The arguments of `taskgram merge`.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// Reports written by `taskgram test --shard i/n --output FILE`.
    #[arg(required = true)]
    pub reports: Vec<PathBuf>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Also write a JUnit XML report to FILE.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Also write the merged JSON report to FILE.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// `taskgram test` from its arguments; Ctrl-C stops the runs cleanly and
/// reports what ran.
pub fn main(args: &TestArgs, out: &mut dyn Write) -> Result<i32, InputError> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::Relaxed));
    run(&args.config(), Some(stop), out)
}

/// `taskgram merge` from its arguments.
pub fn merge_main(args: &MergeArgs, out: &mut dyn Write) -> Result<i32, InputError> {
    let cfg = ReportConfig {
        format: args.format,
        output: args.output.clone(),
        junit: args.junit.clone(),
    };
    merge(&args.reports, &cfg, out)
}

/// Run the suite, write the reports; returns the exit status.
pub fn run(
    cfg: &TestConfig,
    stop: Option<Arc<AtomicBool>>,
    out: &mut dyn Write,
) -> Result<i32, InputError> {
    let start = Instant::now();
    let plan = suite::plan(&cfg.suite.paths)?;
    let jobs = plan.select(cfg.suite.shard);
    let bar = if io::stderr().is_terminal() {
        indicatif::ProgressBar::new(jobs.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} runs  {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let failed = std::sync::atomic::AtomicUsize::new(0);
    let done = |r: &ScenarioResult| {
        if !r.passed {
            let n = failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            bar.set_message(format!("{n} failed"));
        }
        bar.inc(1);
    };
    let results = suite::run_jobs(&jobs, cfg.suite.jobs, cfg.suite.repeat, stop, &done);
    bar.finish_and_clear();
    let report = TestReport::assemble(
        cfg.suite.shard,
        plan.jobs.len(),
        plan.fingerprint.clone(),
        results,
        &plan.programs,
        &plan.sweeps,
    )?;
    let footer = format!(
        " in {:.1} s ({} job{}{})",
        start.elapsed().as_secs_f64(),
        cfg.suite.jobs,
        if cfg.suite.jobs == 1 { "" } else { "s" },
        match cfg.suite.shard {
            Some(s) => format!(", shard {s} of a suite of {} runs", plan.jobs.len()),
            None => String::new(),
        }
    );
    write_reports(
        &report,
        &ReportConfig {
            format: cfg.format,
            output: cfg.output.clone(),
            junit: cfg.junit.clone(),
        },
        &footer,
        out,
    )?;
    Ok(report.exit_code())
}

/// `taskgram merge`: merge shard reports into the report of the whole suite.
pub fn merge(
    reports: &[PathBuf],
    cfg: &ReportConfig,
    out: &mut dyn Write,
) -> Result<i32, InputError> {
    let mut texts = Vec::new();
    for p in reports {
        texts.push((p.clone(), crate::input::read(p)?));
    }
    let report = suite::merge(&texts)?;
    write_reports(&report, cfg, "", out)?;
    Ok(report.exit_code())
}

fn write_reports(
    report: &TestReport,
    cfg: &ReportConfig,
    footer: &str,
    out: &mut dyn Write,
) -> Result<(), InputError> {
    let io = |what: String| move |e: io::Error| InputError::Other(format!("{what}: {e}"));
    let json = serde_json::to_string(report)
        .map_err(|e| InputError::Other(format!("writing the report: {e}")))?;
    if let Some(p) = &cfg.output {
        std::fs::write(p, format!("{json}\n")).map_err(io(format!("writing `{}`", p.display())))?;
    }
    if let Some(p) = &cfg.junit {
        let mut xml = Vec::new();
        write_junit(report, &mut xml).map_err(io("writing JUnit".into()))?;
        std::fs::write(p, xml).map_err(io(format!("writing `{}`", p.display())))?;
    }
    match cfg.format {
        Format::Json => writeln!(out, "{json}"),
        Format::Text => write_text(report, footer, out),
    }
    .map_err(io("writing output".into()))
}

/// Why a run failed, in one line each; empty when it passed.
pub fn failure_reasons(r: &ScenarioResult) -> Vec<String> {
    let mut why = Vec::new();
    if let Some(e) = &r.error {
        why.push(e.clone());
        if r.end == "error" {
            return why;
        }
    }
    if r.outcome.is_none() {
        why.push(format!("the run was aborted: {}", r.message));
    } else if !r.member {
        let mut s = String::from("NOT a member of the predicted language");
        if let Some(d) = &r.divergence {
            let prefix: Vec<&str> = r.events[..d.matched.min(r.events.len())]
                .iter()
                .map(|e| e.event.as_str())
                .collect();
            let prefix = if prefix.is_empty() {
                "at the start".to_string()
            } else {
                format!("after `{}`", prefix.join(" "))
            };
            let expected = if d.expected.is_empty() {
                "no more events".to_string()
            } else {
                d.expected.join(", ")
            };
            match &d.got {
                Some(g) => s.push_str(&format!(
                    ": {prefix} it expected one of {expected}, got `{g}`"
                )),
                None => s.push_str(&format!(
                    ": {prefix} it ended with outcome {}, but the language expected {expected}",
                    r.outcome.as_deref().unwrap_or("none")
                )),
            }
        }
        s.push_str(" (a defect of taskgram)");
        why.push(s);
    }
    if r.expected_ok == Some(false) {
        why.push(format!(
            "expected {}, but the run ended at outcome point {}",
            r.expected.as_deref().unwrap_or("?"),
            r.point.as_deref().unwrap_or("(none)")
        ));
    }
    if let Some(c) = &r.repeat
        && !c.identical
    {
        why.push(format!(
            "not deterministic over {} runs: {}",
            c.runs,
            c.difference.as_deref().unwrap_or("the runs differ")
        ));
    }
    why
}

fn params_text(r: &ScenarioResult) -> String {
    match &r.params {
        Some(p) => p
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", "),
        None => String::new(),
    }
}

fn status(r: &ScenarioResult) -> &'static str {
    if r.passed {
        "PASS"
    } else if r.end == "error" {
        "ERROR"
    } else {
        "FAIL"
    }
}

/// The text report.
pub fn write_text(report: &TestReport, footer: &str, out: &mut dyn Write) -> io::Result<()> {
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
            writeln!(out, "       {}", params_text(r))?;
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
                    r.path == s.info.path
                        && r.variant.is_some()
                        && (r.point.as_deref() == Some(d.point.as_str())
                            || (r.point.is_none() && (d.point == "error") == (r.end == "error")))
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
            suite::coverage::MAX_TRACES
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

/// Text safe inside an XML attribute or element: escaped, and without the
/// control characters XML 1.0 forbids.
fn xml(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\t' | '\n' | '\r' => o.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => {}
            c => o.push(c),
        }
    }
    o
}

/// A JUnit XML report: one `<testsuite>` per scenario file, one
/// `<testcase>` per run; a failed run has a `<failure>`, one that could not
/// be loaded an `<error>`.
pub fn write_junit(report: &TestReport, out: &mut dyn Write) -> io::Result<()> {
    let s = &report.summary;
    writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(
        out,
        r#"<testsuites name="taskgram test" tests="{}" failures="{}" errors="{}">"#,
        s.runs,
        s.failed - s.errors,
        s.errors
    )?;
    let mut files: Vec<&str> = report.scenarios.iter().map(|r| r.path.as_str()).collect();
    files.dedup();
    for file in files {
        let runs: Vec<&ScenarioResult> =
            report.scenarios.iter().filter(|r| r.path == file).collect();
        let errors = runs.iter().filter(|r| r.end == "error").count();
        let failures = runs.iter().filter(|r| !r.passed).count() - errors;
        writeln!(
            out,
            r#"  <testsuite name="{}" tests="{}" failures="{failures}" errors="{errors}">"#,
            xml(file),
            runs.len()
        )?;
        for r in runs {
            writeln!(
                out,
                r#"    <testcase name="{}" classname="{}">"#,
                xml(&r.run),
                xml(file)
            )?;
            if !r.passed {
                let why = failure_reasons(r);
                let tag = if r.end == "error" { "error" } else { "failure" };
                let first = why
                    .first()
                    .and_then(|w| w.lines().next())
                    .unwrap_or("failed");
                writeln!(
                    out,
                    r#"      <{tag} message="{}">{}</{tag}>"#,
                    xml(first),
                    xml(&why.join("\n"))
                )?;
            }
            let mut sys = Vec::new();
            if r.params.is_some() {
                sys.push(params_text(r));
            }
            if r.end != "error" {
                sys.push(format!(
                    "trace: {}\noutcome point: {}\nmember: {}",
                    r.trace(),
                    r.point.as_deref().unwrap_or("-"),
                    r.member
                ));
            }
            if !sys.is_empty() {
                writeln!(
                    out,
                    "      <system-out>{}</system-out>",
                    xml(&sys.join("\n"))
                )?;
            }
            writeln!(out, "    </testcase>")?;
        }
        writeln!(out, "  </testsuite>")?;
    }
    writeln!(out, "</testsuites>")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xml_escapes_markup_and_drops_forbidden_characters() {
        assert_eq!(
            xml("a<b & \"c\" 'd'>\u{1}e\n"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;e\n"
        );
        assert_eq!(xml("¬I_Q"), "¬I_Q");
    }
}
