//! Recording a run. This crate defines what a recorder is told about a run
//! (the [`model`]), the [`Recorder`] interface the executor talks to, and
//! the sinks that write it: MCAP (for Foxglove and rerun's importer) and
//! rerun's `.rrd`. The executor never knows which sinks are attached.
//!
//! It depends on nothing else of taskgram, so that the heavy rerun SDK is
//! built once and most edits elsewhere do not rebuild it.

pub mod model;

pub use model::*;

/// Why a recorder could not write.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot write recording `{path}`: {message}")]
    Write { path: String, message: String },
    #[error("recording: {0}")]
    Other(String),
}

/// A sink for a run. Calls come in this order: `begin` once, then for each
/// tick any number of `event` calls followed by one `tick` (or none when
/// the tick is not logged), then `finish` once, also when the run ends in
/// an error, a diverging simulation or an interrupt.
pub trait Recorder {
    fn begin(&mut self, header: &RunHeader) -> Result<(), RecordError>;
    fn event(&mut self, event: &EventRecord) -> Result<(), RecordError>;
    fn tick(&mut self, sample: &TickSample) -> Result<(), RecordError>;
    /// Close the files properly; after this the recorder is done.
    fn finish(&mut self, summary: &RunSummary) -> Result<(), RecordError>;
}

/// Several recorders behind one: every call goes to each, in order.
#[derive(Default)]
pub struct Fanout {
    pub sinks: Vec<Box<dyn Recorder + Send>>,
}

impl std::fmt::Debug for Fanout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Fanout({} sinks)", self.sinks.len())
    }
}

impl Recorder for Fanout {
    fn begin(&mut self, header: &RunHeader) -> Result<(), RecordError> {
        self.sinks.iter_mut().try_for_each(|s| s.begin(header))
    }
    fn event(&mut self, event: &EventRecord) -> Result<(), RecordError> {
        self.sinks.iter_mut().try_for_each(|s| s.event(event))
    }
    fn tick(&mut self, sample: &TickSample) -> Result<(), RecordError> {
        self.sinks.iter_mut().try_for_each(|s| s.tick(sample))
    }
    fn finish(&mut self, summary: &RunSummary) -> Result<(), RecordError> {
        // Finish every sink even if one fails, so no file is left open.
        let mut first = Ok(());
        for s in &mut self.sinks {
            let r = s.finish(summary);
            if first.is_ok() {
                first = r;
            }
        }
        first
    }
}
