//! `taskgram run SCENARIO`: run a scenario headless on the simulated arm.

use crate::Format;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::io::{self, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use taskgram_exec::Sim;
use taskgram_exec::{Run, RunOptions, RunReport, Scenario, TraceEvent};
use taskgram_record::{
    EventRecord, Fanout, McapRecorder, PropertyVerdict, RecordError, Recorder, RerunRecorder,
    RunHeader, RunSummary, Threaded, TickSample,
};

#[derive(Debug, Clone)]
pub struct RunConfig {
    pub scenario: PathBuf,
    pub format: Format,
    pub mcap: Option<PathBuf>,
    pub rrd: Option<PathBuf>,
    pub spawn: bool,
    pub log_every: u64,
}

/// Everything a finished run reports, with the wall time it took.
#[derive(Debug)]
pub struct Finished {
    pub report: RunReport,
    pub wall_secs: f64,
}

/// The recordings a run writes: none, or its MCAP and `.rrd` files on a thread of their own
/// ([`Threaded`]), so that encoding and writing them overlaps the simulation.
#[derive(Debug, Default)]
pub struct Recordings {
    recorder: Option<Threaded>,
}

impl Recordings {
    /// Whether no file is recorded (a run then logs no tick at all).
    pub fn is_empty(&self) -> bool {
        self.recorder.is_none()
    }
}

impl Recorder for Recordings {
    fn begin(&mut self, header: &RunHeader) -> Result<(), RecordError> {
        self.recorder.as_mut().map_or(Ok(()), |r| r.begin(header))
    }
    fn event(&mut self, event: &EventRecord) -> Result<(), RecordError> {
        self.recorder.as_mut().map_or(Ok(()), |r| r.event(event))
    }
    fn tick(&mut self, sample: &TickSample) -> Result<(), RecordError> {
        self.recorder.as_mut().map_or(Ok(()), |r| r.tick(sample))
    }
    fn tick_owned(&mut self, sample: TickSample) -> Result<(), RecordError> {
        self.recorder
            .as_mut()
            .map_or(Ok(()), |r| r.tick_owned(sample))
    }
    fn finish(&mut self, summary: &RunSummary) -> Result<(), RecordError> {
        self.recorder.as_mut().map_or(Ok(()), |r| r.finish(summary))
    }
}

/// Open the requested recordings.
pub fn recorders(cfg: &RunConfig) -> Result<Recordings, crate::InputError> {
    let other = |e: RecordError| crate::InputError::Other(e.to_string());
    let mut fan = Fanout::default();
    if let Some(p) = &cfg.mcap {
        fan.sinks
            .push(Box::new(McapRecorder::create(p).map_err(other)?));
    }
    if let Some(p) = &cfg.rrd {
        fan.sinks.push(Box::new(
            RerunRecorder::create(p, "taskgram").map_err(other)?,
        ));
    }
    if fan.sinks.is_empty() {
        return Ok(Recordings::default());
    }
    Ok(Recordings {
        recorder: Some(Threaded::spawn(fan).map_err(other)?),
    })
}

/// Run in a world built beforehand ([`Scenario::build_sim`], whose errors are bad input), so
/// that no recording is created for a scenario that cannot run.
pub fn execute(
    scenario: &Scenario,
    sim: Sim,
    recorder: &mut dyn Recorder,
    opts: &RunOptions,
) -> Finished {
    execute_showing_progress(scenario, sim, recorder, opts, false)
}

/// How long a run is silent before its progress shows.
const PROGRESS_AFTER: Duration = Duration::from_secs(2);
/// Control ticks between two looks at the wall clock (0.2 s simulated at the default step).
const PROGRESS_EVERY_TICKS: u64 = 200;

/// [`execute`], and with `progress` (`taskgram run` when stderr is a terminal) a run still
/// going after [`PROGRESS_AFTER`] shows on stderr its simulated time against `max_sim_secs`
/// and its real-time factor. The wall clock is read for that display only: the run is the
/// same tick for tick.
pub fn execute_showing_progress(
    scenario: &Scenario,
    sim: Sim,
    recorder: &mut dyn Recorder,
    opts: &RunOptions,
    progress: bool,
) -> Finished {
    let start = Instant::now();
    let mut run = Run::start(scenario, sim, recorder, opts.clone());
    let mut bar: Option<ProgressBar> = None;
    while run.tick(recorder).is_none() {
        let sim = run.sim();
        if !progress || !sim.tick().is_multiple_of(PROGRESS_EVERY_TICKS) {
            continue;
        }
        let wall = start.elapsed();
        if wall < PROGRESS_AFTER {
            continue;
        }
        let max_secs = scenario.file.run.max_sim_secs;
        let bar = bar.get_or_insert_with(|| progress_bar(max_secs));
        bar.set_position(millis(sim.time_secs()));
        bar.set_message(format!(
            "{:.1} of at most {max_secs} s simulated, {:.1}× real time",
            sim.time_secs(),
            sim.time_secs() / wall.as_secs_f64()
        ));
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let report = run.finish(recorder);
    Finished {
        report,
        wall_secs: start.elapsed().as_secs_f64(),
    }
}

#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // display only
fn millis(secs: f64) -> u64 {
    (secs * 1000.0).max(0.0) as u64
}

fn progress_bar(max_secs: f64) -> ProgressBar {
    let bar = ProgressBar::new(millis(max_secs));
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// `taskgram run --format json` (`docs/schemas/run.schema.json`).
#[derive(Debug, Clone, Serialize)]
pub struct RunJson<'a> {
    /// The scenario file, as given.
    pub scenario: String,
    /// The scenario's name (its file stem).
    pub name: &'a str,
    /// The program file the scenario runs.
    pub program: String,
    /// The program's `main`.
    pub main: &'a str,
    /// How the monitors read the world: `oracle` or `sensed`.
    pub monitors: &'static str,
    /// `None` when the run was aborted before an outcome.
    pub outcome: Option<&'static str>,
    pub point: Option<&'a str>,
    pub member: bool,
    /// Set when the realized trace is not a member: a defect of taskgram.
    pub defect: Option<&'a str>,
    /// The scenario's `[expect]`, as written.
    pub expected: Option<&'a str>,
    pub expected_ok: Option<bool>,
    /// `finished`, `timeout`, `diverged`, `interrupted` or `sim_error`.
    pub end: &'static str,
    pub message: String,
    pub events: Vec<EventJson<'a>>,
    /// The program's properties checked on the realized trace, in file order (empty
    /// when the program has none or the run was aborted).
    pub properties: Vec<PropertyJson<'a>>,
    pub ticks: u64,
    pub sim_secs: f64,
    pub wall_secs: f64,
    pub real_time_factor: f64,
    /// Why a recording is incomplete, if one is.
    pub recording_error: Option<&'a str>,
}

/// A property of the program checked on the realized trace.
#[derive(Debug, Clone, Serialize)]
pub struct PropertyJson<'a> {
    pub name: &'a str,
    pub formula: &'a str,
    /// Whether the realized trace satisfies it.
    pub holds: bool,
}

impl<'a> From<&'a PropertyVerdict> for PropertyJson<'a> {
    fn from(p: &'a PropertyVerdict) -> Self {
        PropertyJson {
            name: &p.name,
            formula: &p.formula,
            holds: p.holds,
        }
    }
}

/// One realized trace event, in `taskgram run` and `taskgram trace` (and
/// what `taskgram check --trace-file` reads back).
#[derive(Debug, Clone, Serialize)]
pub struct EventJson<'a> {
    pub event: &'a str,
    /// Simulated seconds from the start of the run.
    pub t: f64,
    pub tick: u64,
    /// Which predicate flipped, by how much; may be empty.
    pub detail: &'a str,
    /// For a goal, invariant or condition event: the sub-predicate that
    /// decided it, as the program writes it (`abs(fx) < 6`).
    pub decided_by: Option<&'a str>,
    /// That sub-predicate's margin at the event, in its own units (positive
    /// when it holds; `None` without `decided_by`, or when it read NaN).
    pub margin: Option<f64>,
}

impl<'a> From<&'a TraceEvent> for EventJson<'a> {
    fn from(e: &'a TraceEvent) -> Self {
        EventJson {
            event: &e.label,
            t: e.time_secs,
            tick: e.tick,
            detail: &e.detail,
            decided_by: e.decided_by.as_ref().map(|d| d.predicate.as_str()),
            margin: e
                .decided_by
                .as_ref()
                .map(|d| d.margin)
                .filter(|m| m.is_finite()),
        }
    }
}

impl<'a> From<&'a EventRecord> for EventJson<'a> {
    fn from(e: &'a EventRecord) -> Self {
        EventJson {
            event: &e.label,
            t: e.time_secs,
            tick: e.tick,
            detail: &e.detail,
            decided_by: (!e.decided_by.is_empty()).then_some(e.decided_by.as_str()),
            margin: e.margin.filter(|m| m.is_finite()),
        }
    }
}

impl<'a> RunJson<'a> {
    pub fn new(scenario: &'a Scenario, f: &'a Finished) -> Self {
        let r = &f.report;
        RunJson {
            scenario: scenario.path.display().to_string(),
            name: &scenario.name,
            program: scenario.program_path.display().to_string(),
            main: scenario.program.main_name(),
            monitors: scenario.plans.mode.as_str(),
            outcome: r.outcome.map(|o| o.as_str()),
            point: r.point.as_deref(),
            member: r.member,
            defect: r.defect.as_deref(),
            expected: r.expectation.as_ref().map(|e| e.expected.as_str()),
            expected_ok: r.expectation.as_ref().map(|e| e.ok),
            end: r.end.kind().as_str(),
            message: r.end.describe(),
            events: r.events.iter().map(EventJson::from).collect(),
            properties: r.properties.iter().map(PropertyJson::from).collect(),
            ticks: r.ticks,
            sim_secs: r.sim_secs,
            wall_secs: f.wall_secs,
            real_time_factor: r.sim_secs / f.wall_secs.max(1e-9),
            recording_error: r.recording_error.as_deref(),
        }
    }
}

pub fn print(
    scenario: &Scenario,
    f: &Finished,
    format: Format,
    out: &mut dyn Write,
) -> io::Result<()> {
    let r = &f.report;
    if format == Format::Json {
        serde_json::to_writer(&mut *out, &RunJson::new(scenario, f))?;
        return writeln!(out);
    }
    writeln!(
        out,
        "scenario {} ({}), program {}, main `{}`, {} monitors",
        scenario.name,
        scenario.path.display(),
        scenario.program_path.display(),
        scenario.program.main_name(),
        scenario.plans.mode.as_str()
    )?;
    writeln!(out, "  {:>9}  {:>7}  event", "t (s)", "tick")?;
    for e in &r.events {
        let line = format!(
            "  {:>9.3}  {:>7}  {:<12} {}",
            e.time_secs, e.tick, e.label, e.detail
        );
        writeln!(out, "{}", line.trim_end())?;
    }
    writeln!(out, "end: {}", r.end.describe())?;
    match (&r.outcome, &r.point) {
        (Some(o), Some(p)) => writeln!(out, "outcome: {o} (outcome point {p})")?,
        _ => writeln!(out, "outcome: none (the run was aborted)")?,
    }
    let trace = r.trace().join(" ");
    if r.member {
        writeln!(out, "member of the predicted language: yes ({trace})")?;
    } else if let Some(d) = &r.defect {
        writeln!(
            out,
            "member of the predicted language: NO, a defect of taskgram: {d}"
        )?;
    } else {
        writeln!(
            out,
            "member of the predicted language: no trace outcome ({trace})"
        )?;
    }
    if let Some(e) = &r.expectation {
        writeln!(
            out,
            "expected {}: {}",
            e.expected,
            if e.ok { "matches" } else { "DOES NOT MATCH" }
        )?;
    }
    print_properties(&r.properties, out)?;
    writeln!(
        out,
        "simulated {:.3} s in {} ticks, {:.2} s wall, {:.1}× real time",
        r.sim_secs,
        r.ticks,
        f.wall_secs,
        r.sim_secs / f.wall_secs.max(1e-9)
    )
}

/// The properties' verdicts on the realized trace: one line when all hold, else the
/// violated ones, each with its formula.
pub fn print_properties(properties: &[PropertyVerdict], out: &mut dyn Write) -> io::Result<()> {
    if properties.is_empty() {
        return Ok(());
    }
    let violated: Vec<&PropertyVerdict> = properties.iter().filter(|p| !p.holds).collect();
    if violated.is_empty() {
        return writeln!(
            out,
            "properties: the realized trace satisfies all {}",
            properties.len()
        );
    }
    writeln!(
        out,
        "properties: the realized trace violates {} of {}:",
        violated.len(),
        properties.len()
    )?;
    for p in violated {
        writeln!(out, "  {}: {}", p.name, p.formula)?;
    }
    Ok(())
}
