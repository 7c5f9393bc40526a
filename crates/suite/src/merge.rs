//! Merging the saved reports of shards (`taskgram test --shard i/n --format
//! json`) into the report of the whole suite.

use crate::error::SuiteError;
use crate::plan::{Shard, SweepInfo};
use crate::report::TestReport;
use crate::run::ScenarioResult;
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

/// The parts of a saved report that `merge` needs.
#[derive(Debug, Deserialize)]
struct SavedReport {
    shard: Option<Shard>,
    total_runs: usize,
    expansion: String,
    scenarios: Vec<ScenarioResult>,
    coverage: Vec<SavedCoverage>,
    sweeps: Vec<SweepInfo>,
}

#[derive(Debug, Deserialize)]
struct SavedCoverage {
    program: String,
}

/// Read the reports at `paths` and [`merge`] them.
pub fn merge_files(paths: &[PathBuf]) -> Result<TestReport, SuiteError> {
    let mut texts = Vec::new();
    for path in paths {
        let text = std::fs::read_to_string(path).map_err(|source| SuiteError::Read {
            path: path.clone(),
            source,
        })?;
        texts.push((path.clone(), text));
    }
    merge(&texts)
}

/// Merge saved reports, each with the path it was read from, recomputing
/// coverage and sweep distributions. The shards must come from the same
/// expansion and the same split (`i/n` with one `n`), each shard once and
/// every shard there, and together hold every run exactly once. The merged
/// report has no coverage gate: apply one with [`TestReport::require`].
pub fn merge(reports: &[(PathBuf, String)]) -> Result<TestReport, SuiteError> {
    let mut saved = Vec::new();
    for (path, text) in reports {
        let r: SavedReport =
            serde_json::from_str(text).map_err(|source| SuiteError::NotAReport {
                path: path.clone(),
                source,
            })?;
        saved.push((path, r));
    }
    let Some((first_path, first)) = saved.first() else {
        return Err(SuiteError::NoReports);
    };
    for (path, r) in &saved {
        if r.expansion != first.expansion
            || r.total_runs != first.total_runs
            || r.sweeps != first.sweeps
        {
            return Err(SuiteError::DifferentSuites {
                first: (*first_path).clone(),
                other: (*path).clone(),
            });
        }
    }
    check_shards(&saved)?;
    let mut results: BTreeMap<usize, ScenarioResult> = BTreeMap::new();
    let mut programs = BTreeSet::new();
    for (path, r) in &saved {
        programs.extend(r.coverage.iter().map(|c| c.program.clone()));
        for s in &r.scenarios {
            if s.index >= r.total_runs {
                return Err(SuiteError::RunOutOfRange {
                    path: (*path).clone(),
                    index: s.index,
                    total_runs: r.total_runs,
                });
            }
            if results.insert(s.index, s.clone()).is_some() {
                return Err(SuiteError::DuplicateRun {
                    path: (*path).clone(),
                    index: s.index,
                    run: s.run.clone(),
                    shard: r.shard,
                });
            }
        }
    }
    let missing: Vec<usize> = (0..first.total_runs)
        .filter(|i| !results.contains_key(i))
        .collect();
    if !missing.is_empty() {
        return Err(SuiteError::MissingRuns {
            missing,
            total_runs: first.total_runs,
        });
    }
    TestReport::assemble(
        None,
        first.total_runs,
        first.expansion.clone(),
        results.into_values().collect(),
        &programs.into_iter().collect::<Vec<_>>(),
        &first.sweeps,
    )
}

/// Shards of one split (`i/n` with the same `n`, or one whole report),
/// each once, all of them: a shard whose report is missing is refused even
/// when it had no runs, since its job may have failed.
fn check_shards(saved: &[(&PathBuf, SavedReport)]) -> Result<(), SuiteError> {
    let (first_path, first) = &saved[0];
    let mut seen: BTreeMap<usize, &PathBuf> = BTreeMap::new();
    for (path, r) in saved {
        let split = |s: Option<Shard>| s.map(|s| s.count);
        if split(r.shard) != split(first.shard) {
            return Err(SuiteError::DifferentSplits {
                first: (*first_path).clone(),
                first_shard: first.shard,
                other: (*path).clone(),
                other_shard: r.shard,
            });
        }
        if let Some(shard) = r.shard
            && let Some(earlier) = seen.insert(shard.index, path)
        {
            return Err(SuiteError::DuplicateShard {
                shard,
                first: earlier.clone(),
                other: (*path).clone(),
            });
        }
    }
    if let Some(count) = first.shard.map(|s| s.count) {
        let missing: Vec<Shard> = (0..count)
            .filter(|i| !seen.contains_key(i))
            .map(|index| Shard { index, count })
            .collect();
        if !missing.is_empty() {
            return Err(SuiteError::MissingShards { missing });
        }
    }
    Ok(())
}
