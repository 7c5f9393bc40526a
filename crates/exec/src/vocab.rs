//! The executor's vocabulary: control strategies and predicates as written
//! in a task's `control`, `goal` and `invariant` fields, checked against
//! the world and compiled into forms the interpreter evaluates every tick.
//!
//! Four rooms: the IR the servos and the evaluator run (`ir`: [`Strategy`],
//! [`AxisLaw`], [`CPred`], [`Expr`], [`Signal`]); the [`table`] of every
//! strategy, law, frame, predicate, function and signal with its parameters,
//! defaults, units and documentation; the binder that checks a call's
//! arguments against its row; and the compiler ([`compile`]). The tables of
//! `docs/vocabulary.md`, the user-facing reference, are generated from the
//! table ([`doc`]).

mod bind;
mod compile;
pub mod doc;
mod ir;
pub mod table;
pub mod usage;

pub use compile::{Cell, Objects, check, compile};
pub use ir::{
    AXIS_NAMES, Actuator, AxisLaw, Body, CPred, Channel, DEFAULT_MAX_SLIP_M, Expr, Leaf, Measure,
    MonitorMode, ObjectSignal, Plans, Reading, Signal, Strategy, TaskFrame, TaskPlan,
    reference_orientation,
};
