//! The executor: runs a task program against the simulated arm exactly as
//! spec Section 4 describes. Control strategies ([`servo`]) step once per
//! control tick and command the axes they own; goals, invariants and
//! conditions ([`vocab`], [`eval`]) are evaluated every tick with their
//! margins; the interpreter ([`interp`]) expands the grammar by leftmost
//! derivation; [`run`](mod@run) drives the loop, applies faults, detects timeouts and
//! divergence, records the run through a [`taskgram_record::Recorder`], and
//! checks the realized trace against the predicted language.
//!
//! Scenario files are described in [`scenario`]; the vocabulary in
//! `docs/vocabulary.md`.

pub mod channels;
pub mod conflicts;
pub mod end;
pub mod eval;
pub mod interp;
pub mod run;
pub mod scenario;
pub mod servo;
pub mod vocab;

pub use end::EndKind;
pub use interp::TraceEvent;
pub use run::{Defect, NoRecorder, Run, RunEnd, RunOptions, RunReport, run, run_with_sim};
pub use scenario::{LoadError, LoadOptions, Scenario};
/// The simulated world a run steps; built by [`Scenario::build_sim`].
pub use taskgram_sim::Sim;
/// Rapier solver substeps per step, and constraint iterations per substep, when the scenario
/// sets none.
pub use taskgram_sim::{DEFAULT_ITERATIONS_PER_SUBSTEP, DEFAULT_SOLVER_ITERATIONS};
