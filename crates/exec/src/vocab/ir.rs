//! The vocabulary's intermediate representation: what a task's `control`,
//! `goal` and `invariant` compile into, and what the servos ([`crate::servo`])
//! and the evaluator ([`crate::eval`]) run every tick.

use std::collections::BTreeSet;
use taskgram_language::lexer::{ArithOp, CmpOp};
use taskgram_language::{CondRef, TaskId};
use taskgram_sim::ObjectSpec;
use taskgram_sim::nalgebra::{UnitQuaternion, Vector3};

/// The frame in which a Cartesian strategy's axes are expressed, and in which its task's goal
/// and invariant read the signals that follow the frame (forces, torques, velocities).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TaskFrame {
    /// The world's axes, origin at the world's.
    World,
    /// The tool frame as it is now, every tick: its axes turn with the tool, its origin is the
    /// tool point.
    Tool,
    /// The tool frame frozen when the servo started (axes and origin).
    Start,
    /// A world object's frame (its centre and axes), read every tick from the simulation: it
    /// follows an object that moves, a held one included. An object that leaves the world (a
    /// `remove` fault) keeps the pose it had when the servo started (the world's, if it was
    /// gone already).
    Object(String),
}

/// One constraint equation on one task-frame axis. On a rotation axis (rx, ry, rz) the same
/// laws take radians, rad/s and N·m where a translation takes metres, m/s and N.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisLaw {
    /// Keep the axis where it was when the servo started.
    Hold,
    /// Release the axis: the task neither commands nor holds it (`comply(rz = free)`).
    Free,
    /// A constant velocity (m/s or rad/s).
    Velocity(f64),
    /// Position control `u = PC(Δr)`: `v = gain·(target − r)`, at most `max_speed`.
    /// `target` is a coordinate of the frame unless `relative` (then it is measured from the
    /// start). On a rotation axis `r` is a component of a rotation vector (axis × angle) in the
    /// frame's axes: the rotation since the start when `relative`, else the rotation from the
    /// frame's reference orientation (see [`reference_orientation`]).
    Position {
        target: f64,
        relative: bool,
        gain: f64,
        max_speed: f64,
    },
    /// Force compliance `u = q(kΔr − (f − f_d))`: `f` is the force (torque about the tool
    /// point, on a rotation axis) the tool applies along the axis, `f_d = set` the set-point,
    /// `Δr` the offset from the start position (rotation) plus `offset`.
    Force {
        set: f64,
        q: f64,
        k: f64,
        offset: f64,
        max_speed: f64,
    },
}

/// The orientation from which an absolute rotation `position(θ)` is measured in a frame that
/// does not start at the tool (`world`, an object): the frame's axes turned a half-turn about
/// its x, so that the tool's z points along the frame's −z, into a surface lying in the frame's
/// xy plane. `rx = position(0), ry = position(0)` then holds the tool perpendicular to that
/// surface (in the world frame: pointing straight down, `tilt` 0).
pub fn reference_orientation(world_from_frame: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    world_from_frame * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
}

#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // one per task, built once
pub enum Strategy {
    /// Per-axis laws on x, y, z, rx, ry, rz; `None` leaves an axis to others
    /// (and, when nobody commands it, it is held). A law marked in `held_if_able` is an
    /// implicit hold (`move_to`'s orientation, `hold()`): it ranks below the laws the program
    /// gave, which the arm does first (see [`crate::servo`]).
    Cartesian {
        frame: TaskFrame,
        axes: [Option<AxisLaw>; 6],
        held_if_able: [bool; 6],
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
    /// not independent, so an axis of any frame but the world's claims every axis.
    pub fn actuators(&self) -> BTreeSet<Actuator> {
        match self {
            Strategy::Cartesian { frame, axes, .. } => {
                let mut s = BTreeSet::new();
                for (i, a) in axes.iter().enumerate() {
                    if a.is_some() {
                        match frame {
                            TaskFrame::World => {
                                s.insert(Actuator::Axis(i as u8));
                            }
                            TaskFrame::Tool | TaskFrame::Start | TaskFrame::Object(_) => {
                                s.extend((0..6).map(Actuator::Axis));
                            }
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

/// How a run's monitors read the world: with the simulator's truth allowed (the default), or
/// only from what a real robot senses (`[monitors] mode = "sensed"`, `taskgram run --sensed`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MonitorMode {
    /// Predicates may read the simulator's truth (per-object contact forces, objects' poses).
    #[default]
    Oracle,
    /// Predicates read only the joint encoders, the wrist F/T sensor (filtered, biased and
    /// noisy as the scenario says), the gripper's width and force, and the cell's model.
    Sensed,
}

impl MonitorMode {
    pub fn as_str(self) -> &'static str {
        match self {
            MonitorMode::Oracle => "oracle",
            MonitorMode::Sensed => "sensed",
        }
    }
}

/// What a contact is between: the tool (the links beyond the wrist sensor) or a named object.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Body {
    Tool,
    Object(String),
}

/// What a contact channel measures.
#[derive(Debug, Clone, PartialEq)]
pub enum Measure {
    /// The solver's normal force between `subject` and `object` (anything but the robot when
    /// `None`; for the tool, anything): the simulator's truth.
    Contact {
        subject: Body,
        object: Option<String>,
    },
    /// The wrist's force along the outward normal of `object`'s nominal surface at the tool
    /// point (the force the tool presses onto that surface with), or, for `None`, the
    /// magnitude of the wrist's force: what a real robot senses.
    Wrist { object: Option<Box<ObjectSpec>> },
}

/// A force the run reads every tick for the monitors and passes through a first-order
/// low-pass of `filter_hz` (none: as measured), from the run's first tick on, as the wrist
/// sensor does: a one-tick impact spreads into a bump of a tenth of its height at 20 Hz.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    pub measure: Measure,
    pub filter_hz: Option<f64>,
}

/// A channel's reading at one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reading {
    /// As measured this tick, N (0 when apart).
    pub raw_n: f64,
    /// Low-passed, N.
    pub filtered_n: f64,
    /// Whether the bodies touch this tick (for a wrist channel: whether its force is positive).
    pub touching: bool,
}

/// A signal of a named object, read from the simulator (its actual pose).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectSignal {
    /// The object's centre, world frame, component 0..3, m.
    Position(usize),
    /// The angle between the object's z axis and world +z, rad.
    Tilt,
}

/// A scalar a predicate compares.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    Const(f64),
    Signal(Signal),
    Abs(Box<Expr>),
    Neg(Box<Expr>),
    Arith(ArithOp, Box<Expr>, Box<Expr>),
    /// The value `expr` had when the task's servo started (`start(z)`), kept in `slot` of the
    /// predicate's state.
    Start {
        expr: Box<Expr>,
        slot: usize,
    },
    /// Distance from the tool to a named object, m.
    Distance(String),
    /// The force of a contact channel, N: low-passed, or as measured when `raw`.
    ContactForce {
        channel: usize,
        raw: bool,
    },
    /// A signal of a named object.
    Object {
        object: String,
        signal: ObjectSignal,
    },
}

/// A scalar read every tick. The components of forces, torques and velocities follow the frame
/// of the task whose goal or invariant reads them (the world's for conditions and composites);
/// positions, orientations and norms do not.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// Force the environment exerts on the tool, component 0..3 in the task frame.
    Force(usize),
    /// Torque the environment exerts on the tool about the tool point, in the task frame.
    Torque(usize),
    ForceNorm,
    /// The torque's magnitude, about the tool point.
    TorqueNorm,
    /// Force in the sensor frame.
    SensorForce(usize),
    /// Torque about the sensor origin, in the sensor frame.
    SensorTorque(usize),
    /// Tool position, world frame.
    Position(usize),
    /// Tool velocity, in the task frame.
    Velocity(usize),
    Speed,
    /// Tool orientation: roll, pitch, yaw (0..3), world frame, the URDF's fixed-axis convention.
    Orientation(usize),
    /// Tool angular velocity, in the task frame.
    AngularVelocity(usize),
    /// Angle between the tool's z axis and the world's −z.
    Tilt,
    /// Seconds since the task's servo started.
    Elapsed,
    /// Simulated time, seconds.
    Time,
    GripperWidth,
    /// The smaller of the two fingers' squeezing forces, N.
    GripperForce,
    /// A signal of a named object (`OBJ.z`): compiled to [`Expr::Object`], never evaluated alone.
    Object(ObjectSignal),
}

/// A sub-predicate as the program wrote it, for saying which part decided a goal or an
/// invariant: `abs(fx) < 6`, with the quantity it reads (`abs(fx)`, N).
#[derive(Debug, Clone, PartialEq)]
pub struct Leaf {
    /// The sub-predicate, printed as a program writes it.
    pub text: String,
    /// What it measures and the unit: `("abs(fx)", "N")`, `("force", "N")`; `None` when it
    /// reads nothing but its truth (`path_clear(wall)`, `true`).
    pub reads: Option<(String, &'static str)>,
}

/// A compiled predicate. Nodes that need memory (dwell times) carry an
/// index into the per-instance state; every leaf carries its [`Leaf`].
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
        leaf: Leaf,
    },
    /// A contact channel's force at least `min_force_n` for at least `dwell_secs` (`E against
    /// C`, `contact()`). Unless `raw`, a tick counts only when both the force and its
    /// low-passed value reach the threshold; `raw` counts the force as measured. For an oracle
    /// channel the bodies must also touch.
    Force {
        channel: usize,
        min_force_n: f64,
        dwell_secs: f64,
        raw: bool,
        slot: usize,
        leaf: Leaf,
    },
    /// Tool point within `tol_m` of `target` and tool orientation within `angle_tol_rad` of the
    /// roll-pitch-yaw `rpy` (world frame); at least one of the two is given.
    At {
        target: Option<[f64; 3]>,
        tol_m: f64,
        rpy: Option<[f64; 3]>,
        angle_tol_rad: f64,
        leaf: Leaf,
    },
    /// The paper's "there exists a collision-free path from r to C".
    PathClear {
        object: String,
        leaf: Leaf,
    },
    /// Both fingers in contact with `object`, each with at least `min_force_n`, and the
    /// object moving with the hand: since the fingers got that grip, its centre has moved
    /// less than `max_slip_m` in the tool frame.
    Holding {
        object: String,
        min_force_n: f64,
        max_slip_m: f64,
        slot: usize,
        leaf: Leaf,
    },
    /// Sensed `holding`: the gripper squeezes with at least `min_force_n` at a width within
    /// `width_tol_m` of `object`'s nominal width across the fingers.
    GripSensed {
        object: Box<ObjectSpec>,
        width_tol_m: f64,
        min_force_n: f64,
        leaf: Leaf,
    },
}

impl CPred {
    /// Number of state slots the predicate needs.
    pub fn slots(&self) -> usize {
        match self {
            CPred::Not(a) => a.slots(),
            CPred::And(a, b) | CPred::Or(a, b) => a.slots().max(b.slots()),
            CPred::Force { slot, .. } | CPred::Holding { slot, .. } => slot + 1,
            CPred::Cmp { lhs, rhs, .. } => lhs.slots().max(rhs.slots()),
            _ => 0,
        }
    }

    /// Calls `f` on every value the predicate compares.
    pub fn for_each_expr<'a>(&'a self, f: &mut impl FnMut(&'a Expr)) {
        match self {
            CPred::Not(a) => a.for_each_expr(f),
            CPred::And(a, b) | CPred::Or(a, b) => {
                a.for_each_expr(f);
                b.for_each_expr(f);
            }
            CPred::Cmp { lhs, rhs, .. } => {
                lhs.for_each(f);
                rhs.for_each(f);
            }
            _ => {}
        }
    }
}

impl Expr {
    fn slots(&self) -> usize {
        let mut n = 0;
        self.for_each(&mut |e| {
            if let Expr::Start { slot, .. } = e {
                n = n.max(slot + 1);
            }
        });
        n
    }

    /// Calls `f` on this value and every value inside it, outermost first.
    pub fn for_each<'a>(&'a self, f: &mut impl FnMut(&'a Expr)) {
        f(self);
        match self {
            Expr::Abs(a) | Expr::Neg(a) | Expr::Start { expr: a, .. } => a.for_each(f),
            Expr::Arith(_, a, b) => {
                a.for_each(f);
                b.for_each(f);
            }
            _ => {}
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
    /// The forces the predicates read, each once.
    pub channels: Vec<Channel>,
    /// How the monitors were compiled.
    pub mode: MonitorMode,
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
