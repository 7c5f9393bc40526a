//! The report of a suite: a pure function of the runs' results (no wall
//! time, no host), so a suite split into shards and merged gives exactly
//! the report of the whole suite. Written as JSON (serde), as text
//! ([`text`]) and as JUnit XML ([`junit`]).

pub mod junit;
pub mod text;

use crate::coverage::{self, Coverage};
use crate::error::SuiteError;
use crate::gate::{CoverageGate, Requirement};
use crate::plan::{Plan, Shard, SweepInfo};
use crate::run::{End, ScenarioResult};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// Sweep distributions: how often each way of ending happened.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    #[serde(flatten)]
    pub info: SweepInfo,
    /// Runs of the sweep in this report (fewer than `runs` in a shard).
    pub reported: usize,
    pub distribution: Vec<PointCount>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointCount {
    /// An outcome point, or `aborted` / `error` for runs without one.
    pub point: String,
    pub outcome: Option<String>,
    pub count: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Summary {
    pub runs: usize,
    pub passed: usize,
    pub failed: usize,
    /// Of the failed: scenarios that could not be loaded or run.
    pub errors: usize,
}

/// The report of `taskgram test` (and of `taskgram merge`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestReport {
    /// The shard this report covers; `None` for the whole suite.
    pub shard: Option<Shard>,
    /// Runs in the whole expansion, all shards together.
    pub total_runs: usize,
    pub expansion: String,
    pub summary: Summary,
    pub scenarios: Vec<ScenarioResult>,
    pub coverage: Vec<Coverage>,
    pub sweeps: Vec<SweepSummary>,
    /// The coverage gate, when one was required ([`TestReport::require`]).
    #[serde(default)]
    pub coverage_gate: Option<CoverageGate>,
}

/// What a report says about the suite as a whole.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Every run passed (and coverage met what was required).
    Passed,
    /// A run failed: not a member, not as expected, not deterministic.
    Failed,
    /// Every run passed, but coverage is below what was required.
    Uncovered,
    /// A scenario could not be loaded: bad input.
    BadInput,
}

impl TestReport {
    /// Assemble the report from results (any order), loading the programs
    /// to measure coverage.
    pub fn assemble(
        shard: Option<Shard>,
        total_runs: usize,
        expansion: String,
        mut scenarios: Vec<ScenarioResult>,
        programs: &[String],
        sweeps: &[SweepInfo],
    ) -> Result<TestReport, SuiteError> {
        scenarios.sort_by_key(|s| s.index);
        let mut all: BTreeSet<String> = programs.iter().cloned().collect();
        all.extend(scenarios.iter().filter_map(|s| s.program.clone()));
        let coverage = coverage::compute(&all.into_iter().collect::<Vec<_>>(), &scenarios)?;
        let sweeps = sweeps
            .iter()
            .map(|info| sweep_summary(info, &scenarios, &coverage))
            .collect();
        let failed = scenarios.iter().filter(|s| !s.passed).count();
        let summary = Summary {
            runs: scenarios.len(),
            passed: scenarios.len() - failed,
            failed,
            errors: scenarios.iter().filter(|s| s.error.is_some()).count(),
        };
        Ok(TestReport {
            shard,
            total_runs,
            expansion,
            summary,
            scenarios,
            coverage,
            sweeps,
            coverage_gate: None,
        })
    }

    /// Gate the report's coverage on `requirement` ([`crate::gate`]): the
    /// verdict is [`Verdict::Uncovered`] when a program falls below it. On
    /// a shard's report this measures the shard's runs only; gate the
    /// merged report instead.
    pub fn require(&mut self, requirement: &Requirement) {
        self.coverage_gate = Some(requirement.gate(&self.coverage));
    }

    /// The report of `shard` of `plan` from the results of its runs.
    pub fn of_plan(
        plan: &Plan,
        shard: Option<Shard>,
        results: Vec<ScenarioResult>,
    ) -> Result<TestReport, SuiteError> {
        TestReport::assemble(
            shard,
            plan.jobs.len(),
            plan.fingerprint.clone(),
            results,
            &plan.programs,
            &plan.sweeps,
        )
    }

    /// Bad input when a scenario could not be loaded, else failed when a run
    /// failed, else uncovered when the coverage gate failed, else passed.
    pub fn verdict(&self) -> Verdict {
        if self.scenarios.iter().any(|s| s.end == End::Error) {
            Verdict::BadInput
        } else if self.summary.failed > 0 {
            Verdict::Failed
        } else if self.coverage_gate.as_ref().is_some_and(|g| !g.passed) {
            Verdict::Uncovered
        } else {
            Verdict::Passed
        }
    }
}

fn sweep_summary(
    info: &SweepInfo,
    scenarios: &[ScenarioResult],
    coverage: &[Coverage],
) -> SweepSummary {
    let runs: Vec<&ScenarioResult> = scenarios
        .iter()
        .filter(|s| s.variant.is_some() && s.path == info.path)
        .collect();
    let mut counts: BTreeMap<(usize, String), (Option<String>, usize)> = BTreeMap::new();
    // Points in the program's order (success first), then runs without one.
    let order = |s: &ScenarioResult| -> usize {
        let program = coverage
            .iter()
            .find(|c| Some(&c.program) == s.program.as_ref());
        match (&s.point, program) {
            (Some(p), Some(c)) => c
                .outcome_points
                .points
                .iter()
                .position(|q| &q.point == p)
                .unwrap_or(usize::MAX - 2),
            (Some(_), None) => usize::MAX - 2,
            (None, _) if s.error.is_some() || s.end == End::Error => usize::MAX,
            (None, _) => usize::MAX - 1,
        }
    };
    for s in &runs {
        let e = counts
            .entry((order(s), point_or_end(s).to_string()))
            .or_insert((s.outcome.clone(), 0));
        e.1 += 1;
    }
    SweepSummary {
        info: info.clone(),
        reported: runs.len(),
        distribution: counts
            .into_iter()
            .map(|((_, point), (outcome, count))| PointCount {
                point,
                outcome,
                count,
            })
            .collect(),
    }
}

/// Where a run counts in a sweep's distribution: its outcome point, or
/// `error` (it did not load) or `aborted` (it stopped without an outcome).
pub fn point_or_end(s: &ScenarioResult) -> &str {
    match (&s.point, s.end) {
        (Some(p), _) => p,
        (None, End::Error) => "error",
        (None, _) => "aborted",
    }
}

/// Why a run failed, in one line each; empty when it passed.
pub fn failure_reasons(r: &ScenarioResult) -> Vec<String> {
    let mut why = Vec::new();
    if let Some(e) = &r.error {
        why.push(e.clone());
        if r.end == End::Error {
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
