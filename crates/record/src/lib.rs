//! Recording a run. This crate defines what a recorder is told about a run
//! (the [`model`]), the [`Recorder`] interface the executor talks to, and
//! the sinks that write it: MCAP (for Foxglove and rerun's importer) and
//! rerun's `.rrd`. The executor never knows which sinks are attached.
//!
//! It depends on nothing else of taskgram, so that the heavy rerun SDK is
//! built once and most edits elsewhere do not rebuild it.
//!
//! # Entry points
//! - [`McapRecorder::create`]: an MCAP file (chunked, zstd, with summary and
//!   indexes) that Foxglove opens without plugins: `foxglove.FrameTransforms`
//!   on `/tf`, `foxglove.SceneUpdate` on `/scene`, `foxglove.Log` on `/log`,
//!   and taskgram's own protobuf channels under `/taskgram/` (see
//!   [`mcap_sink`] for the full list). Program, scenario and URDF are
//!   attachments, the run's header and summary are metadata records.
//! - [`RerunRecorder::create`]: a rerun `.rrd` file with 3D geometry, force
//!   and margin plots, the event log and a blueprint (see [`rerun_sink`]).
//! - [`read_trace`]: the realized trace, program and summary read back from
//!   an MCAP file alone, also from one cut short by a killed process.
//! - [`read_signals`]: every signal of an MCAP recording decoded (wrench,
//!   joints, tool pose, servo commands, predicate margins, events, active
//!   tasks), for `taskgram export --csv`.
//! - [`spawn_viewer`]: starts `rerun FILE` if the viewer is installed.
//! - [`synthetic`]: a made-up run, for tests and benchmarks.
//!
//! Both sinks finish on drop if [`Recorder::finish`] was not called, and
//! `finish` may be called more than once, so an early return, a panic
//! unwinding or an interrupt handler that drops the recorder still leaves
//! closed files holding everything up to that moment.
//!
//! Time in recordings is always simulated time (from 0), never wall-clock.

#[cfg(feature = "mcap")]
pub mod mcap_sink;
pub mod model;
#[cfg(feature = "mcap")]
pub mod proto;
#[cfg(feature = "mcap")]
pub mod read;
#[cfg(feature = "rerun")]
pub mod rerun_sink;
#[cfg(feature = "mcap")]
pub mod signals;
pub mod synthetic;
pub mod threaded;

#[cfg(feature = "mcap")]
pub use mcap_sink::McapRecorder;
pub use model::*;
#[cfg(feature = "mcap")]
pub use read::{RecordedRun, read_trace};
#[cfg(feature = "rerun")]
pub use rerun_sink::{RerunRecorder, spawn_viewer};
#[cfg(feature = "mcap")]
pub use signals::{Signals, ToolPose, read_signals};
pub use threaded::Threaded;

/// Why a recorder could not write, or a recording could not be read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot write recording `{path}`: {message}")]
    Write { path: String, message: String },
    #[error("recording: {0}")]
    Other(String),
    #[error("cannot open `{path}`: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[cfg(feature = "mcap")]
    #[error("MCAP file `{path}`: {source}")]
    Mcap {
        path: String,
        #[source]
        source: mcap::McapError,
    },
    #[error("rerun recording `{path}`: {message}")]
    Rerun { path: String, message: String },
    #[error("MCAP file `{path}`: cannot decode a message on `{topic}`: {message}")]
    Decode {
        path: String,
        topic: String,
        message: String,
    },
    #[error("`{path}` is not an MCAP file (it does not begin with MCAP's magic bytes)")]
    NotMcap { path: String },
    #[error("MCAP file `{path}` holds no taskgram run (no `taskgram.run` metadata record)")]
    NotATaskgramRecording { path: String },
    #[error("`{call}` called before `begin`")]
    NotBegun { call: &'static str },
    #[error(
        "the rerun viewer is not on the PATH; install it with `pip install rerun-sdk==0.36.3` \
         (the viewer must match the SDK version that wrote the file), then run `rerun {path}`"
    )]
    ViewerNotFound { path: String },
    #[error("cannot start the rerun viewer `{viewer}`: {source}")]
    ViewerSpawn {
        viewer: String,
        #[source]
        source: std::io::Error,
    },
}

/// A sink for a run. Calls come in this order: `begin` once, then for each
/// tick any number of `event` calls followed by one `tick` (or none when
/// the tick is not logged), then `finish` once, also when the run ends in
/// an error, a diverging simulation or an interrupt.
pub trait Recorder {
    fn begin(&mut self, header: &RunHeader) -> Result<(), RecordError>;
    fn event(&mut self, event: &EventRecord) -> Result<(), RecordError>;
    fn tick(&mut self, sample: &TickSample) -> Result<(), RecordError>;
    /// [`Recorder::tick`] with the sample handed over, for a recorder that keeps it (one
    /// that sends it to another thread, [`Threaded`]); the others need not implement it.
    fn tick_owned(&mut self, sample: TickSample) -> Result<(), RecordError> {
        self.tick(&sample)
    }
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
