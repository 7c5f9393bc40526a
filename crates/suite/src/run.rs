//! Regression suites (`taskgram test`, `taskgram merge`): find scenario
//! files, expand their sweeps into runs in a fixed order, run them in
//! parallel, check each realized trace (membership, expectation, and with
//! `--repeat` determinism), and measure trace coverage per program.
//!
//! The report is a pure function of the runs' results: it carries no wall
//! time, so a suite split into shards and merged gives exactly the report
//! of the whole suite.

pub mod coverage;
pub mod digest;

use crate::input::{self, InputError};
use crate::sweep::{self, Sweep};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use taskgram_exec::{RunEnd, RunOptions, RunReport, Scenario};
use toml::Table;

pub use coverage::Coverage;
use digest::DigestRecorder;

/// One part of a suite split for an array job: the runs whose index is
/// `index` modulo `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// `i/n` with `0 <= i < n`.
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("`{s}` is not a shard: write i/n with 0 <= i < n, e.g. 0/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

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
}

/// One run of the expansion: a scenario file, or one point of its sweep.
#[derive(Debug, Clone)]
pub struct Job {
    /// Position in the whole expansion (all files, all sweep points).
    pub index: usize,
    pub path: PathBuf,
    /// The point of the file's sweep, if it has one.
    pub variant: Option<usize>,
    pub params: Vec<(String, toml::Value)>,
    source: JobSource,
}

#[derive(Debug, Clone)]
enum JobSource {
    Text(String),
    Sweep {
        base: Arc<Table>,
        sweep: Arc<Sweep>,
    },
    /// The file cannot be expanded; the message says why.
    Bad(String),
}

impl Job {
    /// How reports name the run: the path, and for a sweep the point's
    /// number within the file, `wall_sweep.toml[3]`.
    pub fn label(&self) -> String {
        label(&self.path.display().to_string(), self.variant)
    }

    fn text(&self) -> Result<String, String> {
        match &self.source {
            JobSource::Text(t) => Ok(t.clone()),
            JobSource::Sweep { base, sweep } => Ok(sweep.text(base, self.variant.unwrap_or(0))),
            JobSource::Bad(m) => Err(m.clone()),
        }
    }
}

fn label(path: &str, variant: Option<usize>) -> String {
    match variant {
        Some(v) => format!("{path}[{v}]"),
        None => path.to_string(),
    }
}

/// A swept scenario file in the expansion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepInfo {
    pub path: String,
    /// The parameters, in the order of the product (the last varies fastest).
    pub parameters: Vec<String>,
    /// Runs in the whole sweep (all shards).
    pub runs: usize,
}

/// The expansion of a suite: every run, in order, before sharding.
#[derive(Debug, Clone)]
pub struct Plan {
    pub jobs: Vec<Job>,
    pub sweeps: Vec<SweepInfo>,
    /// Programs found among the paths (`*.task`), whether or not a scenario
    /// runs them: coverage lists them all.
    pub programs: Vec<String>,
    /// Identifies the expansion, so that `merge` refuses shards of
    /// different suites.
    pub fingerprint: String,
}

/// Find the scenario files and programs under `paths`. A file named
/// explicitly is always a scenario; in a directory (searched recursively,
/// in name order, skipping hidden directories and `target`), a `.toml`
/// file is one unless it parses and has neither `program` nor `world`
/// (so `Cargo.toml` and other configuration is left alone).
pub fn discover(paths: &[PathBuf]) -> Result<(Vec<PathBuf>, Vec<PathBuf>), InputError> {
    let mut scenarios = Vec::new();
    let mut programs = Vec::new();
    for p in paths {
        let meta = std::fs::metadata(p).map_err(|source| InputError::Read {
            path: p.clone(),
            source,
        })?;
        if meta.is_dir() {
            walk(p, &mut scenarios, &mut programs)?;
        } else if p.extension().is_some_and(|e| e == "task") {
            programs.push(p.clone());
        } else {
            scenarios.push(p.clone());
        }
    }
    let dedup = |v: &mut Vec<PathBuf>| {
        let mut seen = BTreeSet::new();
        v.retain(|p| seen.insert(normalize(p)));
    };
    dedup(&mut scenarios);
    dedup(&mut programs);
    Ok((scenarios, programs))
}

fn walk(
    dir: &Path,
    scenarios: &mut Vec<PathBuf>,
    programs: &mut Vec<PathBuf>,
) -> Result<(), InputError> {
    let read_err = |source| InputError::Read {
        path: dir.to_path_buf(),
        source,
    };
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(read_err)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .map_err(read_err)?;
    entries.sort();
    for p in entries {
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if p.is_dir() {
            if !name.starts_with('.') && name != "target" {
                walk(&p, scenarios, programs)?;
            }
        } else if name.ends_with(".task") {
            programs.push(p);
        } else if name.ends_with(".toml") && looks_like_scenario(&p) {
            scenarios.push(p);
        }
    }
    Ok(())
}

fn looks_like_scenario(p: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(p) else {
        return true;
    };
    match toml::from_str::<Table>(&text) {
        Ok(t) => t.contains_key("program") || t.contains_key("world"),
        Err(_) => true,
    }
}

/// A path with `.` and `a/..` removed, without touching the file system:
/// the key under which coverage groups the runs of one program.
pub fn normalize(p: &Path) -> String {
    let mut out: Vec<Component> = Vec::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    let p: PathBuf = out.iter().collect();
    if p.as_os_str().is_empty() {
        ".".into()
    } else {
        p.display().to_string()
    }
}

/// Expand the suite under `paths` into its runs.
pub fn plan(paths: &[PathBuf]) -> Result<Plan, InputError> {
    let (files, programs) = discover(paths)?;
    let mut jobs = Vec::new();
    let mut sweeps = Vec::new();
    let mut fp = digest::Fingerprint::new();
    for path in files {
        let mut push = |variant, params: Vec<(String, toml::Value)>, source| {
            let index = jobs.len();
            fp.add(&label(&path.display().to_string(), variant));
            for (k, v) in &params {
                fp.add(&format!("{k}={v}"));
            }
            jobs.push(Job {
                index,
                path: path.clone(),
                variant,
                params,
                source,
            });
        };
        let text = match input::read(&path) {
            Ok(t) => t,
            Err(e) => {
                push(None, Vec::new(), JobSource::Bad(e.to_string()));
                continue;
            }
        };
        // A file that is not TOML is reported by the scenario loader, with its place.
        let Ok(table) = toml::from_str::<Table>(&text) else {
            push(None, Vec::new(), JobSource::Text(text));
            continue;
        };
        match sweep::parse(&text, &table) {
            Ok(None) => push(None, Vec::new(), JobSource::Text(text)),
            Ok(Some(s)) => {
                sweeps.push(SweepInfo {
                    path: path.display().to_string(),
                    parameters: s.params.iter().map(|p| p.key.clone()).collect(),
                    runs: s.len(),
                });
                let base = Arc::new(table);
                let s = Arc::new(s);
                for i in 0..s.len() {
                    let source = JobSource::Sweep {
                        base: base.clone(),
                        sweep: s.clone(),
                    };
                    push(Some(i), s.point(i), source);
                }
            }
            Err(diags) => {
                let source = taskgram_language::Source::new(path.display().to_string(), text);
                let rendered = taskgram_language::render_all(&diags, &source, false);
                push(
                    None,
                    Vec::new(),
                    JobSource::Bad(rendered.trim_end().to_string()),
                );
            }
        }
    }
    Ok(Plan {
        jobs,
        sweeps,
        programs: programs.iter().map(|p| normalize(p)).collect(),
        fingerprint: fp.finish(),
    })
}

impl Plan {
    /// The runs of one shard (all of them without one).
    pub fn select(&self, shard: Option<Shard>) -> Vec<&Job> {
        self.jobs
            .iter()
            .filter(|j| shard.is_none_or(|s| j.index % s.count == s.index))
            .collect()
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
    /// `finished`, `timeout`, `diverged`, `interrupted`, `sim_error`, or
    /// `error` when the scenario could not be loaded.
    pub end: String,
    pub message: String,
    pub events: Vec<Event>,
    pub ticks: u64,
    pub sim_secs: f64,
    /// Digest of every recorded tick and event (see `suite::digest`).
    pub data_digest: Option<String>,
    pub repeat: Option<RepeatCheck>,
    /// Why the scenario could not run (bad input), rendered.
    pub error: Option<String>,
}

impl ScenarioResult {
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
            end: "error".into(),
            message: "the scenario could not be loaded".into(),
            events: Vec::new(),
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
    let mut stats = digest::StatsDigest::new();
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

/// Run one job `repeat` times and report it.
pub fn run_job(job: &Job, repeat: usize, stop: Option<Arc<AtomicBool>>) -> ScenarioResult {
    if stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed)) {
        return ScenarioResult::bad(job, "not run: the suite was interrupted".into());
    }
    let text = match job.text() {
        Ok(t) => t,
        Err(m) => return ScenarioResult::bad(job, m),
    };
    let sc = match input::load_scenario_text(&job.path, text, false) {
        Ok(sc) => sc,
        Err(e) => {
            let mut m = e.to_string().trim_end().to_string();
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
    let lang = &sc.analysis.language;
    let divergence = if r.member || r.outcome.is_none() {
        None
    } else {
        let labels: Vec<_> = r.events.iter().map(|e| lang.label(&e.label)).collect();
        match taskgram_traces::check(lang, &labels) {
            taskgram_traces::Membership::NotMember {
                matched,
                expected,
                got,
            } => Some(Divergence {
                matched,
                expected: expected.iter().map(|l| lang.name(*l).to_string()).collect(),
                got: got.and_then(|i| r.events.get(i)).map(|e| e.label.clone()),
            }),
            // Every event matched but the outcome is not one the language gives it.
            taskgram_traces::Membership::Member(_) => Some(Divergence {
                matched: r.events.len(),
                expected: Vec::new(),
                got: None,
            }),
        }
    };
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
        divergence,
        defect: r.defect.clone(),
        expected: r.expectation.as_ref().map(|e| e.expected.clone()),
        expected_ok: r.expectation.as_ref().map(|e| e.ok),
        passed,
        end: crate::commands::run::end_kind(&r.end).into(),
        message: crate::commands::run::end_text(&r.end),
        events: r
            .events
            .iter()
            .map(|e| Event {
                event: e.label.clone(),
                t: e.time_secs,
                tick: e.tick,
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
    ) -> Result<TestReport, InputError> {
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
        })
    }

    /// Exit status: 2 when a scenario could not be loaded, 1 when one
    /// failed, else 0.
    pub fn exit_code(&self) -> i32 {
        if self
            .scenarios
            .iter()
            .any(|s| s.end == "error" && s.error.is_some())
        {
            crate::exit::BAD_INPUT
        } else if self.summary.failed > 0 {
            crate::exit::FAIL
        } else {
            crate::exit::OK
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
            (None, _) if s.error.is_some() || s.end == "error" => usize::MAX,
            (None, _) => usize::MAX - 1,
        }
    };
    for s in &runs {
        let name = match (&s.point, s.end.as_str()) {
            (Some(p), _) => p.clone(),
            (None, "error") => "error".into(),
            (None, _) => "aborted".into(),
        };
        let e = counts
            .entry((order(s), name))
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

/// Plan, run and report a suite: what `taskgram test` does, without the
/// printing. `done` is called as each run finishes.
pub fn run_suite(
    cfg: &SuiteConfig,
    stop: Option<Arc<AtomicBool>>,
    done: &(dyn Fn(&ScenarioResult) + Sync),
) -> Result<TestReport, InputError> {
    let plan = plan(&cfg.paths)?;
    let jobs = plan.select(cfg.shard);
    let results = run_jobs(&jobs, cfg.jobs, cfg.repeat, stop, done);
    TestReport::assemble(
        cfg.shard,
        plan.jobs.len(),
        plan.fingerprint.clone(),
        results,
        &plan.programs,
        &plan.sweeps,
    )
}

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

/// Merge the saved reports of shards (`taskgram test --shard i/n --format
/// json`) into the report of the whole suite, recomputing coverage and
/// sweep distributions. The shards must come from the same expansion and
/// together hold every run exactly once.
pub fn merge(reports: &[(PathBuf, String)]) -> Result<TestReport, InputError> {
    let mut saved = Vec::new();
    for (path, text) in reports {
        let r: SavedReport = serde_json::from_str(text).map_err(|e| {
            InputError::Other(format!(
                "{}: not a report of `taskgram test --format json`: {e}",
                path.display()
            ))
        })?;
        saved.push((path, r));
    }
    let Some((first_path, first)) = saved.first() else {
        return Err(InputError::Other("merge needs at least one report".into()));
    };
    let mut results: BTreeMap<usize, ScenarioResult> = BTreeMap::new();
    let mut programs = BTreeSet::new();
    for (path, r) in &saved {
        if r.expansion != first.expansion
            || r.total_runs != first.total_runs
            || r.sweeps != first.sweeps
        {
            return Err(InputError::Other(format!(
                "{} and {} are reports of different suites (their expansions differ)",
                first_path.display(),
                path.display()
            )));
        }
        programs.extend(r.coverage.iter().map(|c| c.program.clone()));
        for s in &r.scenarios {
            if s.index >= r.total_runs {
                return Err(InputError::Other(format!(
                    "{}: run {} is outside the suite's {} runs",
                    path.display(),
                    s.index,
                    r.total_runs
                )));
            }
            if results.insert(s.index, s.clone()).is_some() {
                return Err(InputError::Other(format!(
                    "{}: run {} (`{}`) is in more than one report{}",
                    path.display(),
                    s.index,
                    s.run,
                    r.shard
                        .map(|sh| format!(" (this is shard {sh})"))
                        .unwrap_or_default()
                )));
            }
        }
    }
    let missing: Vec<usize> = (0..first.total_runs)
        .filter(|i| !results.contains_key(i))
        .collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        let count = first.shard.map(|s| s.count);
        return Err(InputError::Other(format!(
            "the reports lack {} of the suite's {} runs (runs {}{}){}",
            missing.len(),
            first.total_runs,
            shown.join(", "),
            if missing.len() > 10 { ", ..." } else { "" },
            match count {
                Some(n) => {
                    let have: BTreeSet<usize> = saved
                        .iter()
                        .filter_map(|(_, r)| r.shard.map(|s| s.index))
                        .collect();
                    let lack: Vec<String> = (0..n)
                        .filter(|i| !have.contains(i))
                        .map(|i| format!("{i}/{n}"))
                        .collect();
                    format!("; missing shards: {}", lack.join(", "))
                }
                None => String::new(),
            }
        )));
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
