//! `taskgram test [PATHS...]` and `taskgram merge REPORTS...`: arguments to
//! a configuration, the suite engine ([`taskgram_suite`]) to run or merge,
//! then the reports it asks for: text or JSON on stdout, `--output` JSON,
//! `--junit` XML. A progress bar on a terminal, Ctrl-C and the wall time
//! belong here; everything the report says comes from the suite.

use crate::input::InputError;
use crate::{Format, exit};
use std::io::{self, IsTerminal, Write};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;
use taskgram_suite::report::{junit, text};
use taskgram_suite::{ScenarioResult, Shard, SuiteConfig, TestReport, Verdict};

/// `taskgram test --help`, after the options.
pub const TEST_HELP: &str = "Examples:\n  \
taskgram test scenarios/\n  \
taskgram test scenarios/ --jobs 2 --junit report.xml\n  \
taskgram test scenarios/paper-fig1/nominal.toml --repeat 2\n  \
taskgram test sweeps/ --shard 0/4 --output shard0.json && taskgram merge shard*.json\n\n\
A scenario's [sweep] table names parameters to vary (see docs/testing.md).\n\
Exit status: 0 all passed; 1 a run failed (not a member, not as expected, not deterministic); \
2 bad input.";

#[derive(Debug, Clone)]
pub struct TestConfig {
    pub suite: SuiteConfig,
    pub report: ReportConfig,
}

/// What to do with a report, for both `test` and `merge`.
#[derive(Debug, Clone)]
pub struct ReportConfig {
    pub format: Format,
    /// Also write the JSON report here.
    pub output: Option<PathBuf>,
    /// Also write a JUnit XML report here.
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
    pub shard: Option<Shard>,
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
            report: ReportConfig {
                format: self.format,
                output: self.output.clone(),
                junit: self.junit.clone(),
            },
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

impl MergeArgs {
    pub fn config(&self) -> ReportConfig {
        ReportConfig {
            format: self.format,
            output: self.output.clone(),
            junit: self.junit.clone(),
        }
    }
}

/// `taskgram test` from its arguments; Ctrl-C stops the runs cleanly and
/// reports what ran.
pub fn main(args: &TestArgs, out: &mut dyn Write) -> Result<i32, InputError> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    run(&args.config(), Some(stop), out)
}

/// `taskgram merge` from its arguments.
pub fn merge_main(args: &MergeArgs, out: &mut dyn Write) -> Result<i32, InputError> {
    merge(&args.reports, &args.config(), out)
}

/// Run the suite, write the reports; returns the exit status.
pub fn run(
    cfg: &TestConfig,
    stop: Option<Arc<AtomicBool>>,
    out: &mut dyn Write,
) -> Result<i32, InputError> {
    let start = Instant::now();
    let suite = &cfg.suite;
    let plan = taskgram_suite::plan(&suite.paths)?;
    let jobs = plan.select(suite.shard);
    let bar = progress_bar(jobs.len());
    let failed = AtomicUsize::new(0);
    let done = |r: &ScenarioResult| {
        if !r.passed {
            let n = failed.fetch_add(1, Ordering::Relaxed) + 1;
            bar.set_message(format!("{n} failed"));
        }
        bar.inc(1);
    };
    let results = taskgram_suite::run_jobs(&jobs, suite.jobs, suite.repeat, stop, &done);
    bar.finish_and_clear();
    let report = TestReport::of_plan(&plan, suite.shard, results)?;
    let footer = format!(
        " in {:.1} s ({} job{}{})",
        start.elapsed().as_secs_f64(),
        suite.jobs,
        if suite.jobs == 1 { "" } else { "s" },
        match suite.shard {
            Some(s) => format!(", shard {s} of a suite of {} runs", plan.jobs.len()),
            None => String::new(),
        }
    );
    write_reports(&report, &cfg.report, &footer, out)?;
    Ok(exit_code(&report))
}

/// `taskgram merge`: merge shard reports into the report of the whole suite.
pub fn merge(
    reports: &[PathBuf],
    cfg: &ReportConfig,
    out: &mut dyn Write,
) -> Result<i32, InputError> {
    let report = taskgram_suite::merge_files(reports)?;
    write_reports(&report, cfg, "", out)?;
    Ok(exit_code(&report))
}

/// 2 when a scenario could not be loaded, 1 when a run failed, else 0.
pub fn exit_code(report: &TestReport) -> i32 {
    match report.verdict() {
        Verdict::Passed => exit::OK,
        Verdict::Failed => exit::FAIL,
        Verdict::BadInput => exit::BAD_INPUT,
    }
}

/// On a terminal, runs done and failed so far; elsewhere nothing.
fn progress_bar(runs: usize) -> indicatif::ProgressBar {
    let bar = if io::stderr().is_terminal() {
        indicatif::ProgressBar::new(runs as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} runs  {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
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
        junit::write(report, &mut xml)
            .map_err(|e| InputError::Other(format!("writing JUnit: {e}")))?;
        std::fs::write(p, xml).map_err(io(format!("writing `{}`", p.display())))?;
    }
    match cfg.format {
        Format::Json => writeln!(out, "{json}"),
        Format::Text => text::write(report, footer, out),
    }
    .map_err(io("writing output".into()))
}
