//! `taskgram trace RECORDING.mcap`: the realized trace recovered from a
//! recording alone, and `taskgram check --recording`: that trace checked
//! against the program stored inside the recording.

use crate::Format;
use crate::commands::run::{EventJson, PropertyJson, print_properties};
use crate::input::{InputError, Loaded, load_program_text};
use serde::Serialize;
use std::io::{self, Write};
use std::path::Path;
use taskgram_record::{EventKind, RecordedRun, RunSummary};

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

/// `taskgram trace --format json` (`docs/schemas/trace.schema.json`).
#[derive(Debug, Clone, Serialize)]
pub struct TraceJson<'a> {
    /// The file, as given.
    pub recording: String,
    pub scenario: &'a str,
    /// False when the file was cut short (no data-end record).
    pub complete: bool,
    /// The trace events (timeout notes left out), in order.
    pub events: Vec<EventJson<'a>>,
    /// `None` when the recording ends before the run's summary.
    pub summary: Option<SummaryJson<'a>>,
}

/// The run's summary as the recording stored it.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryJson<'a> {
    /// `success`, `failure`, `nonterminating` or `aborted`.
    pub outcome: &'a str,
    pub member: bool,
    pub ticks: u64,
    pub sim_secs: f64,
    /// Why the run stopped early, if it did.
    pub error: Option<&'a str>,
    /// The program's properties as the run checked them, sorted by name.
    pub properties: Vec<PropertyJson<'a>>,
}

impl<'a> SummaryJson<'a> {
    fn new(s: &'a RunSummary) -> Self {
        SummaryJson {
            outcome: &s.outcome,
            member: s.member,
            ticks: s.ticks,
            sim_secs: s.sim_secs,
            error: s.error.as_deref(),
            properties: s.properties.iter().map(PropertyJson::from).collect(),
        }
    }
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
            let json = TraceJson {
                recording: path.display().to_string(),
                scenario: &run.scenario_name,
                complete: run.complete,
                events: evs.iter().map(|e| EventJson::from(*e)).collect(),
                summary: run.summary.as_ref().map(SummaryJson::new),
            };
            serde_json::to_writer(&mut *out, &json)?;
            writeln!(out)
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
            if let Some(s) = &run.summary {
                print_properties(&s.properties, out)?;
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
