//! `taskgram run SCENARIO`: run a scenario headless on the simulated arm.

use crate::Format;
use serde_json::json;
use std::io::{self, Write};
use std::path::PathBuf;
use std::time::Instant;
use taskgram_exec::Sim;
use taskgram_exec::{RunOptions, RunReport, Scenario};
use taskgram_record::{Fanout, McapRecorder, Recorder, RerunRecorder};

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

/// Open the requested recordings.
pub fn recorders(cfg: &RunConfig) -> Result<Fanout, crate::InputError> {
    let mut fan = Fanout::default();
    if let Some(p) = &cfg.mcap {
        let r = McapRecorder::create(p).map_err(|e| crate::InputError::Other(e.to_string()))?;
        fan.sinks.push(Box::new(r));
    }
    if let Some(p) = &cfg.rrd {
        let r = RerunRecorder::create(p, "taskgram")
            .map_err(|e| crate::InputError::Other(e.to_string()))?;
        fan.sinks.push(Box::new(r));
    }
    Ok(fan)
}

/// Run in a world built beforehand ([`Scenario::build_sim`], whose errors are bad input), so
/// that no recording is created for a scenario that cannot run.
pub fn execute(
    scenario: &Scenario,
    sim: Sim,
    recorder: &mut dyn Recorder,
    opts: &RunOptions,
) -> Finished {
    let start = Instant::now();
    let report = taskgram_exec::run_with_sim(scenario, sim, recorder, opts);
    Finished {
        report,
        wall_secs: start.elapsed().as_secs_f64(),
    }
}

pub fn report_json(scenario: &Scenario, f: &Finished) -> serde_json::Value {
    let r = &f.report;
    let events: Vec<_> = r
        .events
        .iter()
        .map(|e| json!({"event": e.label, "t": e.time_secs, "tick": e.tick}))
        .collect();
    json!({
        "scenario": scenario.path.display().to_string(),
        "outcome": r.outcome.map(|o| o.as_str()),
        "point": r.point,
        "member": r.member,
        "events": events,
        "expected": r.expectation.as_ref().map(|e| e.expected.clone()),
        "expected_ok": r.expectation.as_ref().map(|e| e.ok),
        "end": r.end.kind().as_str(),
        "message": r.end.describe(),
        "defect": r.defect,
        "recording_error": r.recording_error,
        "sim_secs": r.sim_secs,
        "ticks": r.ticks,
        "wall_secs": f.wall_secs,
        "real_time_factor": r.sim_secs / f.wall_secs.max(1e-9),
    })
}

pub fn print(
    scenario: &Scenario,
    f: &Finished,
    format: Format,
    out: &mut dyn Write,
) -> io::Result<()> {
    let r = &f.report;
    if format == Format::Json {
        return writeln!(out, "{}", report_json(scenario, f));
    }
    writeln!(
        out,
        "scenario {} ({}), program {}, main `{}`",
        scenario.name,
        scenario.path.display(),
        scenario.program_path.display(),
        scenario.program.main_name()
    )?;
    writeln!(out, "  {:>9}  {:>7}  event", "t (s)", "tick")?;
    for e in &r.events {
        writeln!(
            out,
            "  {:>9.3}  {:>7}  {:<12} {}",
            e.time_secs, e.tick, e.label, e.detail
        )?;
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
    writeln!(
        out,
        "simulated {:.3} s in {} ticks, {:.2} s wall, {:.1}× real time",
        r.sim_secs,
        r.ticks,
        f.wall_secs,
        r.sim_secs / f.wall_secs.max(1e-9)
    )
}
