//! What can stop a suite as a whole: a path that cannot be read, a program
//! (or its coverage file) that does not load (coverage needs it), reports
//! that do not merge, a shard the scheduler's variables do not give.
//! A scenario that does not load stops nothing: it is a run that failed
//! ([`crate::End::Error`]), with the message [`SuiteError::rendered`] gives.

use crate::plan::Shard;
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    #[error("cannot read `{}`: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A program or scenario with errors; `rendered` holds its diagnostics
    /// with their places, ready to print (without colour).
    #[error("`{}` has {count} error{}", path.display(), plural(*count))]
    Diagnostics {
        path: PathBuf,
        rendered: String,
        count: usize,
    },
    #[error("{}: not a report of `taskgram test --format json`: {source}", path.display())]
    NotAReport {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    #[error("merge needs at least one report")]
    NoReports,
    #[error(
        "{} and {} are reports of different suites (their expansions differ)",
        first.display(),
        other.display()
    )]
    DifferentSuites { first: PathBuf, other: PathBuf },
    #[error("{}: run {index} is outside the suite's {total_runs} runs", path.display())]
    RunOutOfRange {
        path: PathBuf,
        index: usize,
        total_runs: usize,
    },
    #[error(
        "{}: run {index} (`{run}`) is in more than one report{}",
        path.display(),
        shard.map(|sh| format!(" (this is shard {sh})")).unwrap_or_default()
    )]
    DuplicateRun {
        path: PathBuf,
        index: usize,
        run: String,
        /// The shard of the report that held it again, if it was one.
        shard: Option<Shard>,
    },
    #[error("{}", missing_runs(missing, *total_runs))]
    MissingRuns {
        missing: Vec<usize>,
        total_runs: usize,
    },
    #[error(
        "{} and {} are not shards of one split: {} and {}",
        first.display(),
        other.display(),
        split(*first_shard),
        split(*other_shard)
    )]
    DifferentSplits {
        first: PathBuf,
        first_shard: Option<Shard>,
        other: PathBuf,
        other_shard: Option<Shard>,
    },
    #[error("shard {shard} is in two reports: {} and {}", first.display(), other.display())]
    DuplicateShard {
        shard: Shard,
        first: PathBuf,
        other: PathBuf,
    },
    #[error(
        "the reports lack shard{} {}: merge the report of every shard",
        plural(missing.len()),
        list(missing)
    )]
    MissingShards { missing: Vec<Shard> },
    #[error(
        "--shard auto: no scheduler's variables are set; looked for SLURM_ARRAY_TASK_ID with \
         SLURM_ARRAY_TASK_COUNT (a Slurm job array), JOB_COMPLETION_INDEX with --shard-count or \
         TASKGRAM_SHARD_COUNT (a Kubernetes Indexed Job), TEST_SHARD_INDEX with TEST_TOTAL_SHARDS \
         (Bazel); elsewhere give --shard i/n"
    )]
    NoScheduler,
    #[error("--shard auto ({scheduler}): {problem}")]
    SchedulerShard {
        scheduler: &'static str,
        problem: String,
    },
}

impl SuiteError {
    /// The error as the command line prints it: the diagnostics, if any,
    /// then `error: ` and the message.
    pub fn rendered(&self) -> String {
        match self {
            SuiteError::Diagnostics { rendered, .. } => format!("{rendered}error: {self}"),
            _ => format!("error: {self}"),
        }
    }

    /// A scenario's [`taskgram_exec::LoadError`], its diagnostics rendered.
    pub fn from_load(e: taskgram_exec::LoadError) -> SuiteError {
        use taskgram_exec::LoadError;
        match e {
            LoadError::Io { path, source } => SuiteError::Read { path, source },
            LoadError::Diagnostics { file, diagnostics } => SuiteError::Diagnostics {
                path: PathBuf::from(&file.name),
                rendered: taskgram_language::render_all(&diagnostics, &file, false),
                count: diagnostics.iter().filter(|d| d.is_error()).count(),
            },
        }
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

fn missing_runs(missing: &[usize], total_runs: usize) -> String {
    let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
    format!(
        "the reports lack {} of the suite's {total_runs} runs (runs {}{})",
        missing.len(),
        shown.join(", "),
        if missing.len() > 10 { ", ..." } else { "" },
    )
}

fn split(shard: Option<Shard>) -> String {
    match shard {
        Some(s) => format!("shard {s}"),
        None => "the whole suite".into(),
    }
}

fn list(shards: &[Shard]) -> String {
    let shown: Vec<String> = shards.iter().take(10).map(Shard::to_string).collect();
    format!(
        "{}{}",
        shown.join(", "),
        if shards.len() > 10 { ", ..." } else { "" }
    )
}
