//! Regression suites of scenarios, the engine of `taskgram test` and
//! `taskgram merge`, usable without the command line.
//!
//! [`plan`](mod@plan) finds the scenario files under some paths, expands
//! their sweeps ([`sweep`]) into runs in a fixed order and selects a shard;
//! [`run`] runs them on a rayon pool, checks each realized trace
//! (membership, expectation, and with `repeat` determinism through
//! [`digest`]); [`report`] assembles a report that is a pure function of the
//! runs' results, with the trace coverage of each program ([`coverage`]), so
//! a suite split into shards and [merged](mod@merge) gives exactly the report
//! of the whole suite; [`gate`] measures that coverage against a required
//! level, with the outcome points a program's coverage file explains as
//! impossible ([`impossible`]) left out. Reports are written as JSON (serde), text
//! ([`report::text`]) or JUnit XML ([`report::junit`]).
//!
//! ```no_run
//! use taskgram_suite::{SuiteConfig, Verdict, run_suite};
//! let cfg = SuiteConfig {
//!     paths: vec!["scenarios".into()],
//!     jobs: 2,
//!     repeat: 1,
//!     shard: None,
//!     require_coverage: Some("points=100%".parse().unwrap()),
//! };
//! let report = run_suite(&cfg, None, &|_| {}).unwrap();
//! assert_eq!(report.verdict(), Verdict::Passed);
//! ```
//!
//! Depends on the executor and the recording model only (`taskgram-record`
//! without its sinks): never on the binary, never on rerun or MCAP. Nothing
//! here prints; the writers take the output they write to.

pub mod coverage;
pub mod digest;
pub mod error;
pub mod gate;
pub mod impossible;
pub mod merge;
pub mod plan;
pub mod report;
pub mod run;
pub mod scheduler;
pub mod sweep;

pub use coverage::Coverage;
pub use error::SuiteError;
pub use gate::Requirement;
pub use merge::{merge, merge_files};
pub use plan::{Job, Plan, Shard, SweepInfo, plan};
pub use quick_junit;
pub use report::{TestReport, Verdict};
pub use run::{End, ScenarioResult, run_job, run_jobs};

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// How to run a suite.
#[derive(Debug, Clone)]
pub struct SuiteConfig {
    /// Scenario files and directories to search for them.
    pub paths: Vec<PathBuf>,
    /// Runs at once (at least 1).
    pub jobs: usize,
    /// Run each scenario this many times and require identical results.
    pub repeat: usize,
    pub shard: Option<Shard>,
    /// Gate the report's coverage ([`gate`]). With a shard it measures
    /// the shard's runs only: gate the merged report instead.
    pub require_coverage: Option<Requirement>,
}

/// Plan, run and report a suite: what `taskgram test` does, without the
/// printing. `stop`, once set from another thread (Ctrl-C), interrupts the
/// runs under way and leaves the others unrun; `done` is called as each run
/// finishes.
pub fn run_suite(
    cfg: &SuiteConfig,
    stop: Option<Arc<AtomicBool>>,
    done: &(dyn Fn(&ScenarioResult) + Sync),
) -> Result<TestReport, SuiteError> {
    let plan = plan(&cfg.paths)?;
    let jobs = plan.select(cfg.shard);
    let results = run_jobs(&jobs, cfg.jobs, cfg.repeat, stop, done);
    let mut report = TestReport::of_plan(&plan, cfg.shard, results)?;
    if let Some(r) = &cfg.require_coverage {
        report.require(r);
    }
    Ok(report)
}
