//! Trace coverage of a program by a suite: which of its outcome points, and
//! for a finite language which of its predicted traces, some run realized.
//! What was never realized is listed with a shortest example, so the user
//! knows which fault scenario to write next, or with the reason it cannot
//! happen when the program's coverage file ([`crate::impossible`]) or the
//! analysis (a constant predicate, `W0208`) gives one.

use crate::error::SuiteError;
use crate::impossible::{self, Impossible};
use crate::run::ScenarioResult;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use taskgram_language::{Program, TaskKind};
use taskgram_traces::points::{EXAMPLE_MAX_LEN, EXAMPLE_MAX_NODES};
use taskgram_traces::{Analysis, Enumerator, OutcomePoint};

/// A finite language with more traces than this is covered by outcome
/// points only (its `traces` is `None`, as for an infinite one).
pub const MAX_TRACES: usize = 100_000;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coverage {
    pub program: String,
    pub main: String,
    pub finite: bool,
    /// Runs of this program in the report (members or not).
    pub runs: usize,
    /// Tasks without a control strategy and conditions without a predicate:
    /// a program with any can be analysed but not run, so no scenario can
    /// cover it.
    #[serde(default)]
    pub abstract_names: Vec<String>,
    /// The program's coverage file, when it has one: the outcome points
    /// that cannot happen, with the reason.
    #[serde(default)]
    pub explanations: Option<String>,
    pub outcome_points: PointCoverage,
    /// `None` when the language is infinite (or too large to list).
    pub traces: Option<TraceCoverage>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointCoverage {
    pub predicted: usize,
    pub realized: usize,
    /// Points never realized that the coverage file explains as impossible.
    #[serde(default)]
    pub impossible: usize,
    /// Every predicted point, in the program's order, with how many member
    /// runs ended there.
    pub points: Vec<PointRuns>,
    pub missing: Vec<MissingPoint>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointRuns {
    pub point: String,
    pub outcome: String,
    pub runs: usize,
    /// Why the point cannot happen, when the coverage file says it cannot
    /// (with `runs > 0` the explanation is wrong).
    #[serde(default)]
    pub impossible: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MissingPoint {
    pub point: String,
    pub outcome: String,
    /// A shortest trace that ends there (`None` if the search gave up).
    pub example: Option<Vec<String>>,
    /// Why it cannot happen, from the program's coverage file.
    #[serde(default)]
    pub impossible: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceCoverage {
    pub predicted: usize,
    pub realized: usize,
    /// Traces never realized that end at a point explained as impossible.
    #[serde(default)]
    pub impossible: usize,
    /// The traces never realized, shortest first.
    pub missing: Vec<MissingTrace>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MissingTrace {
    pub events: Vec<String>,
    pub outcome: String,
    pub point: String,
}

/// Coverage of each program (normalized paths, in order) by the results.
/// Only member runs realize anything: a trace outside the language covers
/// nothing of it.
pub fn compute(
    programs: &[String],
    results: &[ScenarioResult],
) -> Result<Vec<Coverage>, SuiteError> {
    programs
        .iter()
        .map(|p| {
            let runs: Vec<&ScenarioResult> = results
                .iter()
                .filter(|r| r.program.as_deref() == Some(p.as_str()))
                .collect();
            of_program(p, &runs)
        })
        .collect()
}

/// Read, parse, resolve and analyse a `.task` file.
fn load_program(path: &Path) -> Result<(Program, Analysis), SuiteError> {
    let text = std::fs::read_to_string(path).map_err(|source| SuiteError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    taskgram_traces::analyse_source(&text).map_err(|diags| {
        let source = taskgram_language::Source::new(path.display().to_string(), text);
        SuiteError::Diagnostics {
            path: path.to_path_buf(),
            rendered: taskgram_language::render_all(&diags, &source, false),
            count: diags.iter().filter(|d| d.is_error()).count(),
        }
    })
}

/// The tasks and conditions of `program` that cannot run (see
/// [`Coverage::abstract_names`]).
fn abstract_names(program: &Program) -> Vec<String> {
    let tasks = program
        .tasks
        .iter()
        .filter(|t| matches!(t.kind, TaskKind::Abstract))
        .map(|t| t.name.clone());
    let conditions = program
        .conditions
        .iter()
        .filter(|c| c.pred.is_none())
        .map(|c| c.name.clone());
    tasks.chain(conditions).collect()
}

fn of_program(path: &str, runs: &[&ScenarioResult]) -> Result<Coverage, SuiteError> {
    let (program, a) = &load_program(Path::new(path))?;
    let explained = impossible::load(Path::new(path), a)?;
    let lang = &a.language;
    // A point is explained as impossible by the program's coverage file, or
    // by the analysis itself (a constant predicate rules it out, `W0208`).
    let why = |point: &str| {
        explained
            .as_ref()
            .and_then(|e: &Impossible| e.reason(point))
            .map(str::to_string)
            .or_else(|| {
                a.impossible
                    .iter()
                    .find(|ip| ip.point.name(lang) == point)
                    .map(|ip| format!("{} (W0208)", ip.reason))
            })
    };
    let members: Vec<&&ScenarioResult> = runs.iter().filter(|r| r.member).collect();
    let mut point_runs: BTreeMap<&str, usize> = BTreeMap::new();
    for r in &members {
        if let Some(p) = &r.point {
            *point_runs.entry(p.as_str()).or_default() += 1;
        }
    }
    let points: Vec<PointRuns> = a
        .points
        .iter()
        .map(|p| {
            let name = p.name(lang);
            PointRuns {
                runs: point_runs.get(name.as_str()).copied().unwrap_or(0),
                impossible: why(&name),
                point: name,
                outcome: p.outcome().as_str().into(),
            }
        })
        .collect();
    let unrealized: Vec<OutcomePoint> = a
        .points
        .iter()
        .zip(&points)
        .filter(|(_, c)| c.runs == 0)
        .map(|(p, _)| *p)
        .collect();
    let examples = taskgram_traces::points::shortest_examples(
        lang,
        &unrealized,
        EXAMPLE_MAX_LEN,
        EXAMPLE_MAX_NODES,
    );
    let missing_points: Vec<MissingPoint> = examples
        .into_iter()
        .map(|(p, ex)| {
            let point = p.name(lang);
            MissingPoint {
                impossible: why(&point),
                point,
                outcome: p.outcome().as_str().into(),
                example: ex.map(|w| w.iter().map(|l| lang.name(*l).to_string()).collect()),
            }
        })
        .collect();
    // An explanation that a run contradicts does not count: its point is as
    // possible as any other.
    let cannot_happen: BTreeSet<String> = missing_points
        .iter()
        .filter(|m| m.impossible.is_some())
        .map(|m| m.point.clone())
        .collect();
    let impossible_points = cannot_happen.len();
    let outcome_points = PointCoverage {
        predicted: points.len(),
        realized: points.iter().filter(|p| p.runs > 0).count(),
        impossible: impossible_points,
        points,
        missing: missing_points,
    };

    let traces = if a.facts.finite {
        let realized: BTreeSet<(Vec<String>, String)> = members
            .iter()
            .filter_map(|r| {
                let o = r.outcome.clone()?;
                Some((r.events.iter().map(|e| e.event.clone()).collect(), o))
            })
            .collect();
        let mut predicted = 0usize;
        let mut hit = 0usize;
        let mut missing = Vec::new();
        let mut too_many = false;
        let mut listing = Enumerator::new(lang, usize::MAX);
        for (w, o) in listing.by_ref() {
            predicted += 1;
            if predicted > MAX_TRACES {
                too_many = true;
                break;
            }
            let events: Vec<String> = w.iter().map(|l| lang.name(*l).to_string()).collect();
            let key = (events, o.as_str().to_string());
            if realized.contains(&key) {
                hit += 1;
            } else {
                missing.push(MissingTrace {
                    point: OutcomePoint::of_trace(lang, &w, o).name(lang),
                    events: key.0,
                    outcome: key.1,
                });
            }
        }
        // A listing cut short by its work limit is as unknown as one too long to keep.
        too_many |= listing.exhausted();
        missing.sort_by(|a, b| {
            (a.events.len(), &a.events, &a.outcome).cmp(&(b.events.len(), &b.events, &b.outcome))
        });
        (!too_many).then_some(TraceCoverage {
            predicted,
            realized: hit,
            impossible: missing
                .iter()
                .filter(|m| cannot_happen.contains(&m.point))
                .count(),
            missing,
        })
    } else {
        None
    };
    Ok(Coverage {
        program: path.to_string(),
        main: lang.main_name.clone(),
        finite: a.facts.finite,
        runs: runs.len(),
        abstract_names: abstract_names(program),
        explanations: explained.as_ref().map(|e| e.path.clone()),
        outcome_points,
        traces,
    })
}
