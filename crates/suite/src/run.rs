//! Running a suite's jobs: each on the real simulator with a recorder that
//! digests every tick ([`crate::digest`]), `repeat` times for the
//! determinism check, many at once on a rayon pool; and what the suite
//! keeps of each run ([`ScenarioResult`]).

use crate::digest::{DigestRecorder, StatsDigest};
use crate::error::SuiteError;
use crate::plan::{Job, normalize};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use taskgram_exec::{EndKind, RunEnd, RunOptions, RunReport, Scenario};

/// How a run of the suite ended: as the executor's run ended
/// ([`EndKind`]), or `Error` when the scenario could not be loaded or run.
/// Serialized as the reports write it: `finished`, `timeout`, `diverged`,
/// `interrupted`, `sim_error`, `error`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum End {
    Finished,
    Timeout,
    Diverged,
    Interrupted,
    SimError,
    Error,
}

impl End {
    pub fn as_str(self) -> &'static str {
        match self {
            End::Error => "error",
            End::Finished => EndKind::Finished.as_str(),
            End::Timeout => EndKind::Timeout.as_str(),
            End::Diverged => EndKind::Diverged.as_str(),
            End::Interrupted => EndKind::Interrupted.as_str(),
            End::SimError => EndKind::SimError.as_str(),
        }
    }
}

impl From<EndKind> for End {
    fn from(k: EndKind) -> End {
        match k {
            EndKind::Finished => End::Finished,
            EndKind::Timeout => End::Timeout,
            EndKind::Diverged => End::Diverged,
            EndKind::Interrupted => End::Interrupted,
            EndKind::SimError => End::SimError,
        }
    }
}

impl std::fmt::Display for End {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One realized trace event, as `taskgram run --format json` writes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    pub event: String,
    pub t: f64,
    pub tick: u64,
}

/// Where a realized trace left the predicted language.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Divergence {
    /// Events of the trace that were still a member prefix.
    pub matched: usize,
    /// The events that would have kept it a member.
    pub expected: Vec<String>,
    /// The event that broke it; `None` when the trace ended too early.
    pub got: Option<String>,
}

/// The determinism check of `--repeat N`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RepeatCheck {
    pub runs: usize,
    pub identical: bool,
    /// The first difference found, when not identical.
    pub difference: Option<String>,
}

/// A property of the program checked on one run's realized trace.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PropertyResult {
    pub name: String,
    pub formula: String,
    pub holds: bool,
}

/// Everything the suite reports about one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioResult {
    pub index: usize,
    /// `path` or, for a point of a sweep, `path[i]`.
    pub run: String,
    pub path: String,
    pub variant: Option<usize>,
    /// The values of the sweep's parameters for this run.
    pub params: Option<BTreeMap<String, serde_json::Value>>,
    pub name: Option<String>,
    pub program: Option<String>,
    pub outcome: Option<String>,
    pub point: Option<String>,
    pub member: bool,
    pub divergence: Option<Divergence>,
    /// A realized trace that is not a member is a defect of taskgram.
    pub defect: Option<String>,
    pub expected: Option<String>,
    pub expected_ok: Option<bool>,
    pub passed: bool,
    pub end: End,
    pub message: String,
    pub events: Vec<Event>,
    /// The program's properties checked on the realized trace, in file order.
    #[serde(default)]
    pub properties: Vec<PropertyResult>,
    pub ticks: u64,
    pub sim_secs: f64,
    /// Digest of every recorded tick and event (see [`crate::digest`]).
    pub data_digest: Option<String>,
    pub repeat: Option<RepeatCheck>,
    /// Why the scenario could not run (bad input), rendered.
    pub error: Option<String>,
}

impl ScenarioResult {
    /// A run that did not happen: `message` says why.
    fn bad(job: &Job, message: String) -> ScenarioResult {
        ScenarioResult {
            index: job.index,
            run: job.label(),
            path: job.path.display().to_string(),
            variant: job.variant,
            params: params_json(&job.params),
            name: None,
            program: None,
            outcome: None,
            point: None,
            member: false,
            divergence: None,
            defect: None,
            expected: None,
            expected_ok: None,
            passed: false,
            end: End::Error,
            message: "the scenario could not be loaded".into(),
            events: Vec::new(),
            properties: Vec::new(),
            ticks: 0,
            sim_secs: 0.0,
            data_digest: None,
            repeat: None,
            error: Some(message),
        }
    }

    /// The realized trace, space-separated.
    pub fn trace(&self) -> String {
        self.events
            .iter()
            .map(|e| e.event.as_str())
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// The swept parameters, `key = value, ...`; empty without a sweep.
    pub fn params_text(&self) -> String {
        match &self.params {
            Some(p) => p
                .iter()
                .map(|(k, v)| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join(", "),
            None => String::new(),
        }
    }
}

fn params_json(params: &[(String, toml::Value)]) -> Option<BTreeMap<String, serde_json::Value>> {
    if params.is_empty() {
        return None;
    }
    Some(
        params
            .iter()
            .map(|(k, v)| (k.clone(), serde_json::to_value(v).unwrap_or_default()))
            .collect(),
    )
}

struct Realized {
    report: RunReport,
    recorder: DigestRecorder,
}

fn realize(sc: &Scenario, stop: Option<Arc<AtomicBool>>) -> Result<Realized, String> {
    let mut recorder = DigestRecorder::default();
    let sim = taskgram_exec::Sim::new(&sc.file.world, sc.dir())
        .map_err(|e| format!("{}: {e}", sc.path.display()))?;
    let opts = RunOptions {
        log_every: 1,
        stop,
        // The determinism digest hashes them, a tick at a time.
        keep_samples: true,
    };
    let mut run = taskgram_exec::Run::start(sc, sim, &mut recorder, opts);
    let mut stats = StatsDigest::new();
    loop {
        let ended = run.tick(&mut recorder).is_some();
        for s in run.drain_samples() {
            stats.add(&s);
        }
        if ended {
            break;
        }
    }
    let report = run.finish(&mut recorder);
    recorder.add(stats.finish());
    Ok(Realized { report, recorder })
}

/// The first difference between two runs of the same scenario.
fn difference(a: &Realized, b: &Realized, run: usize) -> Option<String> {
    let (ea, eb) = (&a.report.events, &b.report.events);
    for i in 0..ea.len().max(eb.len()) {
        let same = match (ea.get(i), eb.get(i)) {
            (Some(x), Some(y)) => {
                x.label == y.label
                    && x.tick == y.tick
                    && x.time_secs.to_bits() == y.time_secs.to_bits()
                    && x.detail == y.detail
            }
            _ => false,
        };
        if !same {
            let show = |e: Option<&taskgram_exec::TraceEvent>| match e {
                Some(e) => format!("`{}` at tick {}", e.label, e.tick),
                None => "nothing".into(),
            };
            return Some(format!(
                "run {run} realized a different trace: event {} is {} in run 1 but {} in run {run}",
                i + 1,
                show(ea.get(i)),
                show(eb.get(i))
            ));
        }
    }
    if let Some(tick) = a.recorder.first_difference(&b.recorder) {
        return Some(format!(
            "run {run} recorded different data: the first difference is at tick {tick}"
        ));
    }
    if a.recorder.digest() != b.recorder.digest() {
        return Some(format!(
            "run {run} recorded different data (events or contact statistics)"
        ));
    }
    None
}

/// Where a non-member trace left the language, as `taskgram check` reports it.
/// Where the realized trace left the predicted language, as the executor found it while
/// the run went (no third membership check here).
fn divergence(r: &RunReport) -> Option<Divergence> {
    let d = r.defect_detail.as_ref()?;
    Some(Divergence {
        matched: d.matched,
        expected: d.expected.clone(),
        got: d.event_label().map(str::to_string),
    })
}

/// Run one job `repeat` times and report it.
pub fn run_job(job: &Job, repeat: usize, stop: Option<Arc<AtomicBool>>) -> ScenarioResult {
    if stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed)) {
        return ScenarioResult::bad(job, "not run: the suite was interrupted".into());
    }
    let text = match job.text() {
        Ok(t) => t,
        Err(m) => return ScenarioResult::bad(job, m),
    };
    let sc = match Scenario::from_text(&job.path, text) {
        Ok(sc) => sc,
        Err(e) => {
            let mut m = SuiteError::from_load(e).rendered().trim_end().to_string();
            if !job.params.is_empty() {
                let vals: Vec<String> = job
                    .params
                    .iter()
                    .map(|(k, v)| format!("{k} = {v}"))
                    .collect();
                m.push_str(&format!(
                    "\n(in the run of the sweep with {})",
                    vals.join(", ")
                ));
            }
            return ScenarioResult::bad(job, m);
        }
    };
    let first = match realize(&sc, stop.clone()) {
        Ok(r) => r,
        Err(m) => return ScenarioResult::bad(job, m),
    };
    let mut repeat_check = None;
    if repeat > 1 {
        let mut diff = None;
        for run in 2..=repeat {
            match realize(&sc, stop.clone()) {
                Ok(again) => diff = difference(&first, &again, run),
                Err(m) => diff = Some(format!("run {run} failed: {m}")),
            }
            if diff.is_some() {
                break;
            }
        }
        repeat_check = Some(RepeatCheck {
            runs: repeat,
            identical: diff.is_none(),
            difference: diff,
        });
    }
    let r = &first.report;
    let passed = r.passed() && repeat_check.as_ref().is_none_or(|c| c.identical);
    ScenarioResult {
        index: job.index,
        run: job.label(),
        path: job.path.display().to_string(),
        variant: job.variant,
        params: params_json(&job.params),
        name: Some(sc.name.clone()),
        program: Some(normalize(&sc.program_path)),
        outcome: r.outcome.map(|o| o.as_str().to_string()),
        point: r.point.clone(),
        member: r.member,
        divergence: divergence(r),
        defect: r.defect.clone(),
        expected: r.expectation.as_ref().map(|e| e.expected.clone()),
        expected_ok: r.expectation.as_ref().map(|e| e.ok),
        passed,
        end: r.end.kind().into(),
        message: r.end.describe(),
        events: r
            .events
            .iter()
            .map(|e| Event {
                event: e.label.clone(),
                t: e.time_secs,
                tick: e.tick,
            })
            .collect(),
        properties: r
            .properties
            .iter()
            .map(|p| PropertyResult {
                name: p.name.clone(),
                formula: p.formula.clone(),
                holds: p.holds,
            })
            .collect(),
        ticks: r.ticks,
        sim_secs: r.sim_secs,
        data_digest: Some(first.recorder.digest()),
        repeat: repeat_check,
        error: match &r.end {
            RunEnd::SimError(m) => Some(m.clone()),
            _ => None,
        },
    }
}

/// Run `jobs` on `threads` threads; results come back in the jobs' order.
/// `done` is called as each run finishes (from the worker threads).
pub fn run_jobs(
    jobs: &[&Job],
    threads: usize,
    repeat: usize,
    stop: Option<Arc<AtomicBool>>,
    done: &(dyn Fn(&ScenarioResult) + Sync),
) -> Vec<ScenarioResult> {
    use rayon::prelude::*;
    let one = |job: &&Job| {
        let r = run_job(job, repeat.max(1), stop.clone());
        done(&r);
        r
    };
    // Analysis of large generated grammars recurses; match the main thread's stack.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .stack_size(256 << 20)
        .thread_name(|i| format!("taskgram-test-{i}"))
        .build();
    match pool {
        Ok(pool) => pool.install(|| jobs.par_iter().map(one).collect()),
        Err(_) => jobs.iter().map(one).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_serialize_as_the_reports_have_always_named_them() {
        let all = [
            (End::Finished, "finished"),
            (End::Timeout, "timeout"),
            (End::Diverged, "diverged"),
            (End::Interrupted, "interrupted"),
            (End::SimError, "sim_error"),
            (End::Error, "error"),
        ];
        for (end, name) in all {
            let json = serde_json::to_string(&end).unwrap();
            assert_eq!(json, format!("\"{name}\""));
            assert_eq!(end.as_str(), name);
            assert_eq!(serde_json::from_str::<End>(&json).unwrap(), end);
        }
        assert!(serde_json::from_str::<End>("\"crashed\"").is_err());
    }

    #[test]
    fn an_executor_end_keeps_its_name() {
        for k in [
            EndKind::Finished,
            EndKind::Timeout,
            EndKind::Diverged,
            EndKind::Interrupted,
            EndKind::SimError,
        ] {
            assert_eq!(End::from(k).as_str(), k.as_str());
        }
    }
}
