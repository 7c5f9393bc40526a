//! `taskgram test [PATHS...]` and `taskgram merge REPORTS...`: arguments to
//! a configuration, the suite engine ([`taskgram_suite`]) to run or merge,
//! then the reports it asks for: text or JSON on stdout, `--output` JSON,
//! `--junit` XML. A progress bar on a terminal, Ctrl-C, the wall time and
//! the process environment (`--shard auto`) belong here; everything the
//! report says comes from the suite.

use crate::input::InputError;
use crate::{Format, exit};
use std::collections::BTreeMap;
use std::io::{self, IsTerminal, Write};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;
use taskgram_suite::report::{junit, text};
use taskgram_suite::scheduler::{self, FromScheduler};
use taskgram_suite::{Requirement, ScenarioResult, Shard, SuiteConfig, TestReport, Verdict};

/// `taskgram test --help`, after the options.
pub const TEST_HELP: &str = "Examples:\n  \
taskgram test scenarios/\n  \
taskgram test scenarios/ --jobs 2 --junit report.xml\n  \
taskgram test scenarios/paper-fig1/nominal.toml --repeat 2\n  \
taskgram test sweeps/ --shard 0/4 --output shard0.json && taskgram merge shard*.json\n  \
taskgram test scenarios/ --shard auto --output shard-$SLURM_ARRAY_TASK_ID.json\n  \
taskgram test scenarios/ --require-coverage points=100%,traces=80%\n\n\
A scenario's [sweep] table names parameters to vary; docs/testing.md has Slurm, Kubernetes and \
GitHub Actions examples.\n\
Exit status: 0 all passed; 1 a run failed (not a member, not as expected, not deterministic) or \
coverage is below --require-coverage; 2 bad input.";

/// `taskgram merge --help`, after the options.
pub const MERGE_HELP: &str = "Examples:\n  \
taskgram merge shard-*.json --output all.json --junit all.xml\n  \
taskgram merge shard-*.json --require-coverage points=100%\n\n\
The reports must be the shards of one split (i/n with the same n), each shard once and every \
shard there; run merge where the shards ran (coverage reloads the programs).\n\
Exit status: 0 all passed; 1 a run failed or coverage is below --require-coverage; 2 bad input \
(a missing, duplicated or foreign report).";

/// What `--require-coverage` does, for `--help` (test and merge alike).
const REQUIRE_COVERAGE_HELP: &str = "Exit 1 when a program's coverage is below the level: \
points=N% (outcome points realized), traces=N% (predicted traces realized, finite languages \
only), or both, comma-separated. The outcome points a program's coverage file (NAME.coverage.toml \
beside NAME.task) explains as impossible do not count, nor the traces ending at them; programs \
with abstract tasks (that cannot run) are not gated. The report names what is missing.";

#[derive(Debug, Clone)]
pub struct TestConfig {
    pub suite: SuiteConfig,
    pub report: ReportConfig,
    /// Where `--shard auto` found the shard.
    pub from_scheduler: Option<FromScheduler>,
}

/// `--shard`: `i/n`, or `auto` for the scheduler's variables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardArg {
    Fixed(Shard),
    Auto,
}

impl std::str::FromStr for ShardArg {
    type Err = String;

    fn from_str(s: &str) -> Result<ShardArg, String> {
        if s.trim() == "auto" {
            Ok(ShardArg::Auto)
        } else {
            s.parse()
                .map(ShardArg::Fixed)
                .map_err(|e| format!("{e}, or auto"))
        }
    }
}

/// What to do with a report, for both `test` and `merge`.
#[derive(Debug, Clone)]
pub struct ReportConfig {
    pub format: Format,
    /// Also write the JSON report here.
    pub output: Option<PathBuf>,
    /// Also write a JUnit XML report here.
    pub junit: Option<PathBuf>,
    /// Gate the report's coverage.
    pub require_coverage: Option<Requirement>,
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
    /// `auto` takes i and n from the scheduler: SLURM_ARRAY_TASK_ID and
    /// SLURM_ARRAY_TASK_COUNT (Slurm), JOB_COMPLETION_INDEX with --shard-count
    /// or TASKGRAM_SHARD_COUNT (Kubernetes), TEST_SHARD_INDEX and
    /// TEST_TOTAL_SHARDS (Bazel, touching TEST_SHARD_STATUS_FILE).
    #[arg(long, value_name = "i/n|auto")]
    pub shard: Option<ShardArg>,
    /// With --shard auto: the number of shards, where the scheduler does not
    /// say it (a Kubernetes Indexed Job's completions).
    #[arg(long, value_name = "N", requires = "shard", value_parser = clap::value_parser!(u64).range(1..))]
    pub shard_count: Option<u64>,
    #[arg(long, value_name = "SPEC", long_help = REQUIRE_COVERAGE_HELP, help = "Exit 1 when coverage is below SPEC: points=N%, traces=N% or both, e.g. points=100%,traces=80%")]
    pub require_coverage: Option<Requirement>,
}

impl TestArgs {
    /// The configuration, `--shard auto` read from the scheduler's variables
    /// in `env` (the process environment, or a test's).
    pub fn config(&self, env: &BTreeMap<String, String>) -> Result<TestConfig, InputError> {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let count = self.shard_count.map(|n| n as usize);
        let (shard, from_scheduler) = match self.shard {
            None => (None, None),
            Some(ShardArg::Fixed(s)) => {
                if count.is_some_and(|n| n != s.count) {
                    return Err(InputError::Other(format!(
                        "--shard {s} and --shard-count {} disagree; --shard-count is for --shard auto",
                        count.unwrap_or_default()
                    )));
                }
                (Some(s), None)
            }
            Some(ShardArg::Auto) => {
                let found = scheduler::shard_from(env, count)?;
                (Some(found.shard), Some(found))
            }
        };
        if let (Some(s), Some(_)) = (shard, self.require_coverage) {
            return Err(InputError::Other(format!(
                "--require-coverage with --shard {s}: one shard covers only part of the suite; \
                 give --require-coverage to `taskgram merge` of the shards' reports"
            )));
        }
        Ok(TestConfig {
            suite: SuiteConfig {
                paths: self.paths.clone(),
                jobs: self.jobs.map_or(cores, |j| j as usize),
                repeat: self.repeat as usize,
                shard,
                require_coverage: self.require_coverage,
            },
            report: ReportConfig {
                format: self.format,
                output: self.output.clone(),
                junit: self.junit.clone(),
                require_coverage: self.require_coverage,
            },
            from_scheduler,
        })
    }
}

/// The scheduler variables of the process environment, for `--shard auto`.
pub fn scheduler_env() -> BTreeMap<String, String> {
    scheduler::VARIABLES
        .iter()
        .filter_map(|name| Some((name.to_string(), std::env::var(name).ok()?)))
        .collect()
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
    #[arg(long, value_name = "SPEC", long_help = REQUIRE_COVERAGE_HELP, help = "Exit 1 when coverage is below SPEC: points=N%, traces=N% or both, e.g. points=100%,traces=80%")]
    pub require_coverage: Option<Requirement>,
}

impl MergeArgs {
    pub fn config(&self) -> ReportConfig {
        ReportConfig {
            format: self.format,
            output: self.output.clone(),
            junit: self.junit.clone(),
            require_coverage: self.require_coverage,
        }
    }
}

/// `taskgram test` from its arguments; Ctrl-C stops the runs cleanly and
/// reports what ran.
pub fn main(args: &TestArgs, out: &mut dyn Write) -> Result<i32, InputError> {
    let cfg = args.config(&scheduler_env())?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    run(&cfg, Some(stop), out)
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
    if let Some(status) = cfg
        .from_scheduler
        .as_ref()
        .and_then(|f| f.status_file.as_ref())
    {
        // Bazel's sign that the test runner shards: the file exists.
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(status)
            .map_err(|e| {
                InputError::Other(format!(
                    "cannot touch TEST_SHARD_STATUS_FILE `{}`: {e}",
                    status.display()
                ))
            })?;
    }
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
    let mut report = TestReport::of_plan(&plan, suite.shard, results)?;
    if let Some(r) = &suite.require_coverage {
        report.require(r);
    }
    let footer = format!(
        " in {:.1} s ({} job{}{})",
        start.elapsed().as_secs_f64(),
        suite.jobs,
        if suite.jobs == 1 { "" } else { "s" },
        match (suite.shard, &cfg.from_scheduler) {
            (Some(s), Some(f)) => format!(
                ", shard {s} of a suite of {} runs, from {} ({})",
                plan.jobs.len(),
                f.scheduler,
                f.variables
            ),
            (Some(s), None) => format!(", shard {s} of a suite of {} runs", plan.jobs.len()),
            (None, _) => String::new(),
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
    let mut report = taskgram_suite::merge_files(reports)?;
    if let Some(r) = &cfg.require_coverage {
        report.require(r);
    }
    write_reports(&report, cfg, "", out)?;
    Ok(exit_code(&report))
}

/// 2 when a scenario could not be loaded, 1 when a run failed or coverage
/// is below the requirement, else 0.
pub fn exit_code(report: &TestReport) -> i32 {
    match report.verdict() {
        Verdict::Passed => exit::OK,
        Verdict::Failed | Verdict::Uncovered => exit::FAIL,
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
