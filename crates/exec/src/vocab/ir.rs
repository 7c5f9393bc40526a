//! The vocabulary's intermediate representation: what a task's `control`,
//! `goal` and `invariant` compile into, and what the servos ([`crate::servo`])
//! and the evaluator ([`crate::eval`]) run every tick.

use std::collections::BTreeSet;
use taskgram_language::lexer::CmpOp;
use taskgram_language::{CondRef, TaskId};

/// The frame in which a Cartesian strategy's axes are expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskFrame {
    World,
    /// Axes of the tool frame, at the tool point.
    Tool,
}

/// One constraint equation on one task-frame axis.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisLaw {
    /// Keep the axis where it was when the servo started.
    Hold,
    /// A constant velocity (m/s or rad/s).
    Velocity(f64),
    /// Position control `u = PC(Δr)`: `v = gain·(target − r)`, at most `max_speed`.
    /// `target` is absolute (world coordinate) unless `relative`.
    Position {
        target: f64,
        relative: bool,
        gain: f64,
        max_speed: f64,
    },
    /// Force compliance `u = q(kΔr − (f − f_d))`: `f` is the force the tool
    /// applies along the axis, `f_d` the set-point, `Δr` the offset from the
    /// start position plus `offset`.
    Force {
        set_n: f64,
        q: f64,
        k: f64,
        offset: f64,
        max_speed: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // one per task, built once
pub enum Strategy {
    /// Per-axis laws on x, y, z, rx, ry, rz; `None` leaves an axis to others
    /// (and, when nobody commands it, it is held).
    Cartesian {
        frame: TaskFrame,
        axes: [Option<AxisLaw>; 6],
    },
    /// Joint-space move to `target` at most `speed` rad/s per joint.
    Joint {
        target: Vec<f64>,
        speed: f64,
        gain: f64,
    },
    /// Open or close the gripper to `width_m`, squeezing with at most `force_n`.
    Gripper { width_m: f64, force_n: f64 },
}

/// Actuator axes, for the static check that parallel branches do not
/// command the same axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Actuator {
    /// A Cartesian axis (0..6 = x, y, z, rx, ry, rz) in a frame.
    Axis(u8),
    Joints,
    Gripper,
}

/// `holding`'s default bound on how far the object may move in the hand while gripped, m. A
/// grasped peg rocks about 0.2 mm in the fingers when the arm starts and creeps well under a
/// millimetre over a run; one that slides out of the grasp goes further.
pub const DEFAULT_MAX_SLIP_M: f64 = 0.003;

pub const AXIS_NAMES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

impl Strategy {
    /// What the strategy commands. Cartesian axes of different frames are
    /// not independent, so a tool-frame axis claims every axis.
    pub fn actuators(&self) -> BTreeSet<Actuator> {
        match self {
            Strategy::Cartesian { frame, axes } => {
                let mut s = BTreeSet::new();
                for (i, a) in axes.iter().enumerate() {
                    if a.is_some() {
                        match frame {
                            TaskFrame::World => {
                                s.insert(Actuator::Axis(i as u8));
                            }
                            TaskFrame::Tool => s.extend((0..6).map(Actuator::Axis)),
                        }
                    }
                }
                s
            }
            Strategy::Joint { .. } => {
                let mut s: BTreeSet<Actuator> = (0..6).map(Actuator::Axis).collect();
                s.insert(Actuator::Joints);
                s
            }
            Strategy::Gripper { .. } => [Actuator::Gripper].into_iter().collect(),
        }
    }
}

/// A scalar a predicate compares.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    Const(f64),
    Signal(Signal),
    Abs(Box<Expr>),
    /// Distance from the tool to a named object, m.
    Distance(String),
    /// Normal force of the contact between the tool and a named object, N.
    ContactForce(String),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// Force the environment exerts on the tool, world frame, component 0..3.
    Force(usize),
    Torque(usize),
    ForceNorm,
    TorqueNorm,
    /// The same in the sensor frame.
    SensorForce(usize),
    SensorTorque(usize),
    /// Tool position, world frame.
    Position(usize),
    /// Tool velocity, world frame.
    Velocity(usize),
    Speed,
    /// Seconds since the task's servo started.
    Elapsed,
    /// Simulated time, seconds.
    Time,
    GripperWidth,
}

/// A compiled predicate. Nodes that need memory (dwell times) carry an
/// index into the per-instance state.
#[derive(Debug, Clone, PartialEq)]
pub enum CPred {
    Const(bool),
    Not(Box<CPred>),
    And(Box<CPred>, Box<CPred>),
    Or(Box<CPred>, Box<CPred>),
    Cmp {
        lhs: Expr,
        op: CmpOp,
        rhs: Expr,
    },
    /// `E against C`: in contact with `object` with a normal force of at
    /// least `min_force_n`, for at least `dwell_secs`.
    Against {
        object: String,
        min_force_n: f64,
        dwell_secs: f64,
        slot: usize,
    },
    /// Tool within `tol_m` of `target` (world frame).
    At {
        target: [f64; 3],
        tol_m: f64,
    },
    /// Any contact of the tool (with `object`, or with anything).
    Contact {
        object: Option<String>,
    },
    /// The paper's "there exists a collision-free path from r to C".
    PathClear {
        object: String,
    },
    /// Both fingers in contact with `object`, each with at least `min_force_n`, and the
    /// object moving with the hand: since the fingers got that grip, its centre has moved
    /// less than `max_slip_m` in the tool frame.
    Holding {
        object: String,
        min_force_n: f64,
        max_slip_m: f64,
        slot: usize,
    },
}

impl CPred {
    /// Number of state slots the predicate needs.
    pub fn slots(&self) -> usize {
        match self {
            CPred::Not(a) => a.slots(),
            CPred::And(a, b) | CPred::Or(a, b) => a.slots().max(b.slots()),
            CPred::Against { slot, .. } | CPred::Holding { slot, .. } => slot + 1,
            _ => 0,
        }
    }
}

/// Per task: what the executor runs.
#[derive(Debug, Clone)]
pub struct TaskPlan {
    pub name: String,
    /// `None` for a composite task.
    pub strategy: Option<Strategy>,
    pub goal: CPred,
    pub invariant: CPred,
    pub timeout_secs: Option<f64>,
}

/// The program's vocabulary, compiled: one plan per task, one predicate per
/// condition.
#[derive(Debug, Clone)]
pub struct Plans {
    pub tasks: Vec<TaskPlan>,
    pub conditions: Vec<CPred>,
}

impl Plans {
    pub fn task(&self, t: TaskId) -> &TaskPlan {
        &self.tasks[t.0 as usize]
    }

    /// The predicate a conditional tests.
    pub fn condition(&self, c: CondRef) -> &CPred {
        match c {
            CondRef::Named(id) => &self.conditions[id.0 as usize],
            CondRef::Goal(t) => &self.task(t).goal,
            CondRef::Invariant(t) => &self.task(t).invariant,
        }
    }
}
