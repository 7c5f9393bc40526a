//! `taskgram trace RECORDING.mcap`: the realized trace recovered from a
//! recording alone, and `taskgram check --recording`: that trace checked
//! against the program stored inside the recording.

use crate::Format;
use crate::input::{InputError, Loaded, load_program_text};
use serde_json::json;
use std::io::{self, Write};
use std::path::Path;
use taskgram_record::{EventKind, RecordedRun};

pub fn read(path: &Path) -> Result<RecordedRun, InputError> {
    taskgram_record::read_trace(path).map_err(|e| InputError::Other(e.to_string()))
}

/// The trace events of a recording (timeout notes are not trace events).
pub fn events(run: &RecordedRun) -> Vec<&taskgram_record::EventRecord> {
    run.events
        .iter()
        .filter(|e| e.kind != EventKind::Timeout)
        .collect()
}

pub fn print(
    path: &Path,
    run: &RecordedRun,
    format: Format,
    out: &mut dyn Write,
) -> io::Result<()> {
    let evs = events(run);
    match format {
        Format::Json => {
            let events: Vec<_> = evs
                .iter()
                .map(|e| json!({"event": e.label, "t": e.time_secs, "tick": e.tick}))
                .collect();
            let summary = run.summary.as_ref().map(|s| json!({"outcome": s.outcome, "member": s.member, "ticks": s.ticks, "sim_secs": s.sim_secs, "error": s.error}));
            writeln!(
                out,
                "{}",
                json!({"recording": path.display().to_string(), "scenario": run.scenario_name, "complete": run.complete, "events": events, "summary": summary})
            )
        }
        Format::Text => {
            writeln!(
                out,
                "recording {} of scenario {}",
                path.display(),
                run.scenario_name
            )?;
            for e in &evs {
                writeln!(out, "  {:>9.3}  {:>7}  {}", e.time_secs, e.tick, e.label)?;
            }
            match &run.summary {
                Some(s) => writeln!(
                    out,
                    "outcome recorded: {} (member: {}), {} ticks, {:.3} s",
                    s.outcome, s.member, s.ticks, s.sim_secs
                )?,
                None => writeln!(out, "no summary: the recording was cut short")?,
            }
            if !run.complete {
                writeln!(
                    out,
                    "note: the file is incomplete (cut short); this is the trace up to its last complete chunk"
                )?;
            }
            Ok(())
        }
    }
}

/// The program stored in the recording, analysed.
pub fn program(path: &Path, run: &RecordedRun, color: bool) -> Result<Loaded, InputError> {
    let name = path.with_extension("task");
    load_program_text(&name, run.program_text.clone(), color)
}
