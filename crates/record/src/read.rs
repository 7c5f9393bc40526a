//! Reading a run back from an MCAP recording alone.
//!
//! The reader walks the file linearly (the mcap crate's `LinearReader`,
//! without requiring the end magic) instead of through the summary section,
//! so that it works on a file cut short by a killed process: it keeps every
//! record up to the first one that is incomplete, i.e. everything up to the
//! last complete chunk.

use std::collections::HashMap;
use std::path::Path;

use crate::mcap_sink::{RUN_METADATA, SUMMARY_METADATA, TOPIC_EVENTS};
use crate::{EventKind, EventRecord, RecordError, RunSummary, proto};

/// What a recording says about its run.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedRun {
    pub program_text: String,
    pub scenario_name: String,
    /// The trace events in the order they were recorded.
    pub events: Vec<EventRecord>,
    /// `None` when the recording was cut short before `finish`.
    pub summary: Option<RunSummary>,
    /// The files attached to the recording: (name, contents).
    pub attachments: Vec<(String, String)>,
    /// False when the file ends early (no data-end record): a process was
    /// killed while writing it, or it was truncated since.
    pub complete: bool,
}

/// Reads the realized trace, the program and the summary of a run from
/// the MCAP file at `path`. A file cut short yields what its complete
/// chunks hold, with `complete == false` and usually no summary.
pub fn read_trace(path: &Path) -> Result<RecordedRun, RecordError> {
    let display = path.display().to_string();
    let mut reading = Reading {
        path: &display,
        ..Reading::default()
    };
    let bytes = read_bytes(path)?;
    for_each_record(&display, &bytes, |record| reading.record(record))?;

    let Reading {
        run,
        events,
        summary,
        attachments,
        complete,
        ..
    } = reading;
    let (scenario_name, program_text) = run.ok_or_else(|| RecordError::NotATaskgramRecording {
        path: display.clone(),
    })?;
    Ok(RecordedRun {
        program_text,
        scenario_name,
        events,
        summary,
        attachments,
        complete,
    })
}

/// The whole file at `path`.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, RecordError> {
    std::fs::read(path).map_err(|source| RecordError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Calls `f` on every record of the MCAP file `bytes` (read from `path`),
/// chunks opened, in file order, up to the first record that is incomplete
/// (see the module's documentation). A file that does not start as MCAP is
/// an error.
pub(crate) fn for_each_record(
    path: &str,
    bytes: &[u8],
    mut f: impl FnMut(mcap::records::Record<'_>) -> Result<(), RecordError>,
) -> Result<(), RecordError> {
    let reader = mcap::read::LinearReader::new_with_options(
        bytes,
        mcap::read::Options::IgnoreEndMagic.into(),
    )
    .map_err(|source| RecordError::Mcap {
        path: path.to_owned(),
        source,
    })?;
    for record in reader {
        // An incomplete record is where a cut-short file ends.
        let Ok(record) = record else { break };
        match record {
            mcap::records::Record::Chunk { header, data } => {
                // A chunk whose record is whole but does not decompress is
                // as good as missing; so is everything after it.
                let Ok(chunk) = mcap::read::ChunkReader::new(header, &data) else {
                    break;
                };
                let mut chunk_ok = true;
                for inner in chunk {
                    match inner {
                        Ok(inner) => f(inner)?,
                        Err(_) => {
                            chunk_ok = false;
                            break;
                        }
                    }
                }
                if !chunk_ok {
                    break;
                }
            }
            other => f(other)?,
        }
    }
    Ok(())
}

#[derive(Default)]
struct Reading<'p> {
    path: &'p str,
    /// Channel id → topic.
    topics: HashMap<u16, String>,
    /// (scenario name, program text).
    run: Option<(String, String)>,
    events: Vec<EventRecord>,
    summary: Option<RunSummary>,
    attachments: Vec<(String, String)>,
    complete: bool,
}

impl Reading<'_> {
    fn record(&mut self, record: mcap::records::Record<'_>) -> Result<(), RecordError> {
        use mcap::records::Record;
        match record {
            Record::Channel(channel) => {
                self.topics.insert(channel.id, channel.topic);
            }
            Record::Message { header, data }
                if self.topics.get(&header.channel_id).map(String::as_str)
                    == Some(TOPIC_EVENTS) =>
            {
                self.events.push(self.decode_event(&data)?);
            }
            Record::Attachment { header, data, .. } => {
                self.attachments
                    .push((header.name, String::from_utf8_lossy(&data).into_owned()));
            }
            Record::Metadata(metadata) => {
                let mut pairs = metadata.metadata;
                let mut take = |key: &str| pairs.remove(key).unwrap_or_default();
                match metadata.name.as_str() {
                    RUN_METADATA => self.run = Some((take("scenario_name"), take("program_text"))),
                    SUMMARY_METADATA => {
                        let error = pairs.remove("error");
                        let mut take = |key: &str| pairs.remove(key).unwrap_or_default();
                        self.summary = Some(RunSummary {
                            outcome: take("outcome"),
                            member: take("member") == "true",
                            ticks: take("ticks").parse().unwrap_or(0),
                            sim_secs: take("sim_secs").parse().unwrap_or(0.0),
                            error,
                        });
                    }
                    _ => {}
                }
            }
            Record::DataEnd(_) => self.complete = true,
            _ => {}
        }
        Ok(())
    }

    fn decode_event(&self, data: &[u8]) -> Result<EventRecord, RecordError> {
        let decode_error = |message: String| RecordError::Decode {
            path: self.path.to_owned(),
            topic: TOPIC_EVENTS.to_owned(),
            message,
        };
        let event: proto::TraceEvent =
            prost::Message::decode(data).map_err(|e| decode_error(e.to_string()))?;
        let kind = EventKind::parse(&event.kind)
            .ok_or_else(|| decode_error(format!("unknown event kind `{}`", event.kind)))?;
        Ok(EventRecord {
            label: event.label,
            kind,
            subject: event.subject,
            tick: event.tick,
            time_secs: event.time_secs,
            detail: event.detail,
            margin: (!event.decided_by.is_empty()).then_some(event.margin),
            decided_by: event.decided_by,
        })
    }
}
