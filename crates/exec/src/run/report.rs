//! The run's report: what happened (the trace, how it ended, its outcome
//! point), whether the trace is in the predicted language, whether it met the
//! scenario's expectation, and the per-tick samples tests and benchmarks read.

use super::RunEnd;
use super::membership::Defect;
use crate::eval::Sensed;
use crate::interp::TraceEvent;
use crate::scenario::Scenario;
use taskgram_traces::{Outcome, OutcomePoint};

/// Whether the run met the scenario's expectation.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectationResult {
    /// What the scenario expected, as written ("trace C_P G_P", "point ¬I_Q").
    pub expected: String,
    pub ok: bool,
}

#[derive(Debug, Clone)]
pub struct RunReport {
    pub scenario: String,
    pub events: Vec<TraceEvent>,
    pub end: RunEnd,
    /// `None` when the run was aborted (divergence, interrupt, error).
    pub outcome: Option<Outcome>,
    /// The outcome point of the realized trace.
    pub point: Option<String>,
    /// Whether the realized trace is in the predicted language.
    pub member: bool,
    /// When not a member: where it left the language (a defect of taskgram), as text.
    pub defect: Option<String>,
    /// The same, structured: the events matched, the labels expected, what came instead.
    pub defect_detail: Option<Defect>,
    pub expectation: Option<ExpectationResult>,
    /// The program's properties checked on the realized trace, in file order (empty when
    /// it has none, or the run ended without an outcome). A violation does not fail the
    /// run: a member violates only a property that `taskgram verify` says does not hold,
    /// and is then one of its counterexamples.
    pub properties: Vec<taskgram_record::PropertyVerdict>,
    pub ticks: u64,
    pub sim_secs: f64,
    /// Tool–object normal force and position samples, for control-quality checks.
    pub stats: RunStats,
    /// The first error a recorder reported. The run goes on without stopping
    /// for it; the recordings may be incomplete from that point.
    pub recording_error: Option<String>,
}

/// Per-tick samples the tests and the README's numbers use.
#[derive(Debug, Clone, Default)]
pub struct RunStats {
    /// (time, task running, fz applied to the environment (N), contacts by object name)
    pub samples: Vec<StatSample>,
}

#[derive(Debug, Clone)]
pub struct StatSample {
    pub time_secs: f64,
    pub tasks: Vec<String>,
    pub force_world_n: [f64; 3],
    pub tool_position: [f64; 3],
    pub contacts: Vec<(String, f64)>,
}

impl StatSample {
    /// This tick's sample, with the names of the running tasks.
    pub(crate) fn of(sensed: &Sensed, tasks: Vec<String>) -> StatSample {
        StatSample {
            time_secs: sensed.time_secs,
            tasks,
            force_world_n: sensed.force_world_n.into(),
            tool_position: sensed.tool_position().into(),
            contacts: sensed
                .contacts
                .iter()
                .map(|c| (c.object.clone(), c.normal_force_n))
                .collect(),
        }
    }
}

impl RunReport {
    /// Whether the run passes: a member that meets its expectation.
    pub fn passed(&self) -> bool {
        self.member && self.outcome.is_some() && self.expectation.as_ref().is_none_or(|e| e.ok)
    }

    /// The properties the realized trace violates.
    pub fn violated(&self) -> impl Iterator<Item = &taskgram_record::PropertyVerdict> {
        self.properties.iter().filter(|p| !p.holds)
    }

    pub fn trace(&self) -> Vec<String> {
        self.events.iter().map(|e| e.label.clone()).collect()
    }
}

/// Whether the realized trace meets what the scenario expects, if it expects anything.
pub(crate) fn expectation(
    scenario: &Scenario,
    events: &[TraceEvent],
    outcome: Option<Outcome>,
    point: Option<&str>,
) -> Option<ExpectationResult> {
    let e = &scenario.file.expect;
    let lang = &scenario.analysis.language;
    if let Some(t) = &e.trace {
        let want: Vec<String> = taskgram_traces::split_events(t)
            .iter()
            .map(|x| taskgram_traces::normalize_event(x))
            .collect();
        let got: Vec<String> = events.iter().map(|e| e.label.clone()).collect();
        return Some(ExpectationResult {
            expected: format!("trace {}", want.join(" ")),
            ok: want == got && outcome.is_some(),
        });
    }
    if let Some(p) = &e.point {
        let want = OutcomePoint::parse(lang, p).map(|p| p.name(lang));
        return Some(ExpectationResult {
            expected: format!("outcome point {}", want.clone().unwrap_or_default()),
            ok: want.as_deref() == point,
        });
    }
    if let Some(o) = &e.outcome {
        return Some(ExpectationResult {
            expected: format!("outcome {o}"),
            ok: outcome.map(|x| x.as_str()) == Some(o.as_str()),
        });
    }
    None
}
