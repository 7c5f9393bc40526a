//! The vocabulary, said once: every control strategy, axis law, task frame,
//! predicate, value function and signal, with its parameters (in positional
//! order), their defaults, units and one line of documentation each.
//!
//! The binder (`bind.rs`) checks a call's arguments against these rows and
//! fills in their defaults, the compiler (`compile.rs`) turns a bound call
//! into the IR by the row's id, the "did you mean" hints and the lists in
//! error messages come from the rows' names, and the tables of
//! `docs/vocabulary.md` are generated from them ([`super::doc`]). A new
//! strategy, law, frame, predicate, function or signal is a new row (with
//! the id the compiler handles or the value it compiles to); a new property of
//! every row is a new field.

use super::ir::{DEFAULT_MAX_SLIP_M, ObjectSignal, Signal};
use std::f64::consts::PI;
pub use taskgram_sim::Bounds;
use taskgram_sim::ObjectSpec;

/// What a parameter takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamKind {
    /// A number within the bounds.
    Number(Bounds),
    /// A list of numbers, each within the bounds: exactly that many when `Some`.
    Numbers(Option<usize>, Bounds),
    /// The name of an object of the world (a name or a string).
    Object,
    /// A task frame: the name of a row of [`FRAMES`].
    Frame,
    /// An axis law: a row of [`LAWS`], a bare number (a velocity) or `hold`.
    Law,
    /// A value: a number, a signal or a function of values.
    Value,
    /// `true` or `false`.
    Bool,
}

// The bounds of the numbers a program gives the servos and predicates: finite, and short of
// what no arm, sensor or gripper does (a typo such as `gain = 3e5` or `set = -1e308` is an
// error with the range, not a run that diverges).

/// A place or a displacement, m: within the simulated world.
const COORDINATE_M: Bounds = ObjectSpec::POSITION_M;
/// A joint position, rad (or m for a prismatic joint).
const JOINT_POSITION: Bounds = Bounds::symmetric(
    20.0,
    "more than three turns either way is beyond any arm's joints",
);
/// A position gain, 1/s.
const GAIN_PER_S: Bounds = Bounds::above(
    0.0,
    100.0,
    "at 100 1/s the loop's time constant is 10 ms, ten steps at 1 ms; a stiffer one overshoots",
);
/// A speed limit, m/s.
const SPEED_MPS: Bounds = Bounds::above(0.0, 5.0, "no industrial arm's tool moves faster");
/// A velocity, m/s.
const VELOCITY_MPS: Bounds = Bounds::symmetric(5.0, "no industrial arm's tool moves faster");
/// A joint speed limit, rad/s.
const JOINT_SPEED_RADPS: Bounds = Bounds::above(
    0.0,
    10.0,
    "industrial arms' joints turn slower, a UR5e's at π rad/s",
);
/// A force set-point, N.
const FORCE_N: Bounds = Bounds::symmetric(1000.0, "wrist F/T sensors measure less");
/// The least force a predicate asks for, N.
const THRESHOLD_N: Bounds = Bounds::closed(0.0, 1000.0, "wrist F/T sensors measure less");
/// An admittance gain, (m/s)/N.
const ADMITTANCE: Bounds = Bounds::above(
    0.0,
    0.01,
    "twenty times the gain at which a stiff contact oscillates at a 1 ms step",
);
/// A stiffness, N/m.
const STIFFNESS_NPM: Bounds =
    Bounds::closed(0.0, 1e6, "as stiff as the arm pressing on a fixed table is");
/// A distance tolerance, m.
const TOLERANCE_M: Bounds = Bounds::above(0.0, 1.0, "");
/// How long a condition must have held, s.
const DWELL_SECS: Bounds = Bounds::closed(0.0, 3600.0, "an hour, the longest run");
/// An opening of the gripper, m.
const WIDTH_M: Bounds = Bounds::closed(0.0, 1.0, "no gripper opens wider");
/// How far a held object may move in the hand, m.
const SLIP_M: Bounds = Bounds::above(0.0, 1.0, "");
/// A grip force, N.
const GRIP_FORCE_N: Bounds = Bounds::above(0.0, 1000.0, "grippers squeeze with less");
/// A rotation's angle, rad: at most half a turn either way.
const ROTATION_RAD: Bounds = Bounds::symmetric(
    MAX_ROTATION_RAD,
    "a rotation vector's angle is at most half a turn; a larger number is most likely in degrees",
);
/// An angular velocity, rad/s.
const ROTATION_RATE_RADPS: Bounds = Bounds::symmetric(
    MAX_ROTATION_SPEED_RADPS,
    "half a turn a second, as fast as the bundled arm's wrist joints go; a larger number is most likely in degrees per second",
);
/// A rotation's rate limit, rad/s.
const ROTATION_SPEED_RADPS: Bounds = Bounds::above(
    0.0,
    MAX_ROTATION_SPEED_RADPS,
    "half a turn a second, as fast as the bundled arm's wrist joints go; a larger number is most likely in degrees per second",
);
/// A torque set-point, N·m.
const TORQUE_NM: Bounds = Bounds::symmetric(100.0, "wrist F/T sensors measure less");
/// A torque law's admittance gain, (rad/s)/(N·m).
const TORQUE_ADMITTANCE: Bounds = Bounds::above(
    0.0,
    2.0,
    "twenty times the default; a stiffer loop oscillates against a stiff contact at a 1 ms step",
);
/// A rotational stiffness, N·m/rad.
const ROT_STIFFNESS_NMPRAD: Bounds = Bounds::closed(0.0, 1e4, "stiffer than the arm's own wrist");
/// A damping, N·s/m: `force`'s `q` is `1/damping`, at most 0.01 (m/s)/N.
const DAMPING_NSPM: Bounds = Bounds::closed(
    100.0,
    1e9,
    "`force`'s `q = 1/damping` is at most 0.01 (m/s)/N",
);
/// A rotational damping, N·m·s/rad: a torque law's `q = 1/damping` is at most 2 (rad/s)/(N·m).
const ROT_DAMPING: Bounds = Bounds::closed(
    0.5,
    1e9,
    "a torque law's `q = 1/damping` is at most 2 (rad/s)/(N·m)",
);
/// An angle tolerance, rad.
const ANGLE_TOL_RAD: Bounds = Bounds::above(0.0, PI, "");
/// The cut-off of a contact force's low-pass, Hz: as the wrist sensor's `lowpass_hz` is bounded
/// at the default 1 ms step.
const FILTER_CUTOFF_HZ: Bounds = Bounds::closed(
    0.1,
    500.0,
    "from a time constant of 1.6 s to the Nyquist frequency of a 1 ms step, above which the filter filters nothing",
);
/// How far the gripper's width may be from an object's nominal width, m.
const WIDTH_TOL_M: Bounds = Bounds::above(0.0, 1.0, "no gripper opens wider");

/// What an absent parameter means.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamDefault {
    /// It must be given.
    Required,
    /// Nothing: the row's documentation says what its absence means.
    Absent,
    Number(f64),
    Bool(bool),
    /// A name (a frame, `any` object).
    Name(&'static str),
}

/// One parameter of a strategy, law, predicate or function.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamDef {
    pub name: &'static str,
    pub kind: ParamKind,
    pub default: ParamDefault,
    /// SI unit of a number (`""` for none).
    pub unit: &'static str,
    pub doc: &'static str,
}

impl ParamDef {
    const fn required(
        name: &'static str,
        kind: ParamKind,
        unit: &'static str,
        doc: &'static str,
    ) -> ParamDef {
        ParamDef {
            name,
            kind,
            default: ParamDefault::Required,
            unit,
            doc,
        }
    }

    const fn number(
        name: &'static str,
        range: Bounds,
        default: f64,
        unit: &'static str,
        doc: &'static str,
    ) -> ParamDef {
        ParamDef {
            name,
            kind: ParamKind::Number(range),
            default: ParamDefault::Number(default),
            unit,
            doc,
        }
    }

    const fn flag(name: &'static str, doc: &'static str) -> ParamDef {
        ParamDef {
            name,
            kind: ParamKind::Bool,
            default: ParamDefault::Bool(false),
            unit: "",
            doc,
        }
    }

    const fn optional(
        name: &'static str,
        kind: ParamKind,
        default: ParamDefault,
        doc: &'static str,
    ) -> ParamDef {
        ParamDef {
            name,
            kind,
            default,
            unit: "",
            doc,
        }
    }
}

/// What a predicate, function or signal reads: what a real robot can compute, or only what the
/// simulator knows. `docs/vocabulary.md` marks every row; sensed mode refuses the oracle ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Knowledge {
    /// Computable on a real robot: from the joint encoders, the wrist F/T sensor (filtered,
    /// biased and noisy as the scenario says), the gripper's width and force, and the cell's
    /// model (the objects' nominal poses and shapes).
    Sensed,
    /// The simulator's truth, with a sensed form that sensed mode evaluates instead (said here).
    SensedForm(&'static str),
    /// The simulator's truth alone: sensed mode refuses it and suggests the alternative.
    Oracle { alternative: &'static str },
}

impl Knowledge {
    pub fn is_oracle(self) -> bool {
        self != Knowledge::Sensed
    }

    /// `sensed`, `oracle` or `oracle (sensed form)`, for listings.
    pub fn as_str(self) -> &'static str {
        match self {
            Knowledge::Sensed => "sensed",
            Knowledge::SensedForm(_) => "oracle (sensed form)",
            Knowledge::Oracle { .. } => "oracle",
        }
    }
}

/// Which strategy a row is, for the compiler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrategyId {
    MoveTo,
    MoveBy,
    Comply,
    Hold,
    JointMove,
    Gripper,
}

/// A control strategy: what a task's `control` may name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrategyDef {
    pub name: &'static str,
    pub id: StrategyId,
    pub params: &'static [ParamDef],
    /// The axes it commands.
    pub owns: &'static str,
    pub doc: &'static str,
}

/// Which axis law a row is, for the compiler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LawId {
    Force,
    Impedance,
    Velocity,
    Position,
    Offset,
    Hold,
    Free,
}

/// A constraint equation on one axis of `comply`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawDef {
    pub name: &'static str,
    pub id: LawId,
    /// Its parameters on a translation axis (x, y, z): metres, m/s, N.
    pub params: &'static [ParamDef],
    /// The same parameters, in the same order, on a rotation axis (rx, ry, rz): radians,
    /// rad/s, N·m, with defaults of their own.
    pub rotation: &'static [ParamDef],
    /// Whether it may be written as a bare name (`z = hold`).
    pub bare: bool,
    pub doc: &'static str,
}

/// Which frame a row is, for the compiler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameId {
    World,
    Tool,
    Start,
    /// Any object of the world, by its name: the row is not looked up by its own name.
    Object,
}

/// A task frame: the axes a Cartesian strategy's laws are expressed in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameDef {
    /// What the user writes (`OBJ` for the object row: an object's name).
    pub name: &'static str,
    pub id: FrameId,
    pub doc: &'static str,
}

/// Which predicate a row is, for the compiler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PredicateId {
    At,
    Against,
    Contact,
    PathClear,
    Holding,
}

/// A predicate of the vocabulary, beside comparisons and the connectives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredicateDef {
    pub name: &'static str,
    pub id: PredicateId,
    /// Other names it answers to.
    pub aliases: &'static [&'static str],
    pub params: &'static [ParamDef],
    /// Whether it may be written as a bare name (`invariant not contact`).
    pub bare: bool,
    /// Whether it is also written `E NAME OBJ(…)`: its first parameter, an object, after
    /// the name, the others in the parentheses.
    pub infix: bool,
    /// When it is true.
    pub doc: &'static str,
    /// Its margin, in its own units.
    pub margin: &'static str,
    pub knowledge: Knowledge,
}

/// Which value function a row is, for the compiler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FunctionId {
    Abs,
    Distance,
    ContactForce,
    Start,
}

/// A function in a value expression (`abs(fx) < 5`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FunctionDef {
    pub name: &'static str,
    pub id: FunctionId,
    pub params: &'static [ParamDef],
    /// Unit of its value (`""`: that of its argument).
    pub unit: &'static str,
    pub doc: &'static str,
    pub knowledge: Knowledge,
}

/// A scalar the robot reads every tick, named in a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignalDef {
    /// As written; `OBJ.x` for a signal of a named object (`peg.x`).
    pub name: &'static str,
    pub signal: Signal,
    pub unit: &'static str,
    pub doc: &'static str,
    pub knowledge: Knowledge,
}

const GAIN: ParamDef = ParamDef::number(
    "gain",
    GAIN_PER_S,
    2.0,
    "1/s",
    "position gain: the commanded speed per metre of error",
);
const MAX_SPEED: ParamDef = ParamDef::number(
    "max_speed",
    SPEED_MPS,
    0.1,
    "m/s",
    "speed limit of each axis",
);
const FRAME: ParamDef = ParamDef::optional(
    "frame",
    ParamKind::Frame,
    ParamDefault::Name("world"),
    "the frame of the axes",
);

/// `comply`'s law on one axis.
const fn axis(name: &'static str, doc: &'static str) -> ParamDef {
    ParamDef::optional(name, ParamKind::Law, ParamDefault::Absent, doc)
}

/// `OBJ`, the object a predicate or function is about.
const OBJECT: ParamDef = ParamDef::required("object", ParamKind::Object, "", "the object");

/// How long a contact's force must have held when `dwell` is not given (and `raw` is not
/// true), s: longer than the one-step impact spike a stiff arm makes when it meets a surface.
pub const DEFAULT_DWELL_SECS: f64 = 0.005;

/// `contact()`'s threshold in sensed mode when `force` is not given, N: the wrist's force is
/// never exactly zero there (noise, a bias), so "touching" needs a floor.
pub const SENSED_CONTACT_FLOOR_N: f64 = 1.0;

const DWELL: ParamDef = ParamDef::optional(
    "dwell",
    ParamKind::Number(DWELL_SECS),
    ParamDefault::Absent,
    "how long the force must have held, counting only ticks at or above the threshold; 0.005 (5 ms) when not given, 0 with `raw = true`",
);
const FILTER_HZ: ParamDef = ParamDef::optional(
    "filter_hz",
    ParamKind::Number(FILTER_CUTOFF_HZ),
    ParamDefault::Absent,
    "cut-off of the first-order low-pass the force goes through, Hz; when not given, the wrist sensor's `lowpass_hz` (in sensed mode, no filter beyond the sensor's own)",
);
const RAW: ParamDef = ParamDef::flag(
    "raw",
    "`true`: the solver's force as it is each tick, unfiltered, and no dwell unless given (oracle mode only)",
);

/// `OBJ2 against OBJ`, `contact(OBJ, OBJ2)`: the contacts of objects (a held peg and the
/// hole's bottom), which the simulator knows and no sensor of a cell measures.
pub const OBJECT_CONTACTS: Knowledge = Knowledge::Oracle {
    alternative: "`E against OBJ(force = …)`: the wrist's force along `OBJ`'s nominal surface normal, which a held object pressing on `OBJ` also makes",
};

const SENSED_AGAINST: &str = "the wrist's force (filtered, biased and noisy as the sensor is) along the outward normal of `OBJ`'s nominal surface at the tool point: what the tool presses onto where the cell's model puts `OBJ`, friction and other contacts included";
const NOT_SENSED_OBJECT: &str = "the tool's `x`, `y`, `z`: a held object moves with the tool";

pub static STRATEGIES: &[StrategyDef] = &[
    StrategyDef {
        name: "move_to",
        id: StrategyId::MoveTo,
        params: &[
            ParamDef::required(
                "target",
                ParamKind::Numbers(Some(3), COORDINATE_M),
                "m",
                "where the tool point goes, `[x, y, z]` in the world frame",
            ),
            GAIN,
            MAX_SPEED,
            ParamDef::optional(
                "frame",
                ParamKind::Frame,
                ParamDefault::Name("world"),
                "only `world`: targets are world coordinates",
            ),
        ],
        owns: "x y z, holds rx ry rz",
        doc: "position control `u = PC(Δr)`: `v = gain·(target − r)`, each axis at most `max_speed`",
    },
    StrategyDef {
        name: "move_by",
        id: StrategyId::MoveBy,
        params: &[
            ParamDef::required(
                "delta",
                ParamKind::Numbers(Some(3), COORDINATE_M),
                "m",
                "how far the tool point goes from where the servo started, `[dx, dy, dz]` in `frame`",
            ),
            GAIN,
            MAX_SPEED,
            FRAME,
        ],
        owns: "as `move_to`",
        doc: "the same, to the start pose plus `delta`",
    },
    StrategyDef {
        name: "comply",
        id: StrategyId::Comply,
        params: &[
            axis("x", "the law along x (at least one axis must be given)"),
            axis("y", "the law along y"),
            axis("z", "the law along z"),
            axis("rx", "the law about x"),
            axis("ry", "the law about y"),
            axis("rz", "the law about z"),
            FRAME,
        ],
        owns: "the axes given",
        doc: "one constraint equation per axis, the paper's `C_R`; axes not given are left to others",
    },
    StrategyDef {
        name: "hold",
        id: StrategyId::Hold,
        params: &[],
        owns: "all six",
        doc: "keep the tool where it is",
    },
    StrategyDef {
        name: "joint_move",
        id: StrategyId::JointMove,
        params: &[
            ParamDef::required(
                "target",
                ParamKind::Numbers(None, JOINT_POSITION),
                "rad",
                "the joints' goal positions, in the URDF's joint order",
            ),
            ParamDef::number(
                "speed",
                JOINT_SPEED_RADPS,
                0.5,
                "rad/s",
                "speed limit of each joint",
            ),
            ParamDef::number(
                "gain",
                GAIN_PER_S,
                3.0,
                "1/s",
                "position gain: the commanded speed per radian of error",
            ),
        ],
        owns: "all",
        doc: "joint-space move, each joint at most `speed`",
    },
    StrategyDef {
        name: "gripper",
        id: StrategyId::Gripper,
        params: &[
            ParamDef::required(
                "width",
                ParamKind::Number(WIDTH_M),
                "m",
                "the opening between the fingers, or at a revolute jaw's tip",
            ),
            ParamDef::number(
                "force",
                GRIP_FORCE_N,
                20.0,
                "N",
                "the most each finger squeezes with",
            ),
        ],
        owns: "the gripper",
        doc: "open or close the fingers (or the jaw) to `width`, no faster than their URDF velocity limit, squeezing with at most `force` (and their effort limit); a width their joint limits do not allow is E0421",
    },
];

const LAW_MAX_SPEED: ParamDef = ParamDef::number("max_speed", SPEED_MPS, 0.1, "m/s", "speed limit");

/// The fastest a rotation law may turn the tool, rad/s: half a turn a second, as fast as the
/// bundled arm's wrist joints go. A larger number in a rotation law is most likely in degrees
/// per second.
pub const MAX_ROTATION_SPEED_RADPS: f64 = PI;
/// The largest angle a rotation law takes, rad: a rotation vector's angle is at most half a
/// turn. A larger number is most likely in degrees.
pub const MAX_ROTATION_RAD: f64 = PI;

/// The default admittance gain of a force law on a translation axis, (m/s)/N.
pub const FORCE_Q: f64 = 2e-4;
/// The default admittance gain of a torque law (a force law on a rotation axis), (rad/s)/(N·m).
/// A 3° misalignment of a peg pressed with 10 N at a 15 mm lever meets 0.15 N·m; this turns
/// the tool at 15 mrad/s for it. It is stable against rotational contact stiffness up to about
/// 2000 N·m/rad at a 1 ms step.
pub const TORQUE_Q: f64 = 0.1;

const ROT_GAIN: ParamDef = ParamDef::number(
    "gain",
    GAIN_PER_S,
    2.0,
    "1/s",
    "position gain: the commanded rate per radian of error",
);
const ROT_MAX_SPEED: ParamDef = ParamDef::number(
    "max_speed",
    ROTATION_SPEED_RADPS,
    0.5,
    "rad/s",
    "rate limit",
);
const FORCE_MAX_SPEED: ParamDef =
    ParamDef::number("max_speed", SPEED_MPS, 0.05, "m/s", "speed limit");
const TORQUE_MAX_SPEED: ParamDef = ParamDef::number(
    "max_speed",
    ROTATION_SPEED_RADPS,
    0.3,
    "rad/s",
    "rate limit",
);
const FORCE_OFFSET: ParamDef = ParamDef::number(
    "offset",
    COORDINATE_M,
    0.0,
    "m",
    "where the stiffness pulls, from the start position",
);
const TORQUE_OFFSET: ParamDef = ParamDef::number(
    "offset",
    ROTATION_RAD,
    0.0,
    "rad",
    "where the stiffness pulls, from the start orientation",
);

/// In this order in messages: "use force(...), impedance(...), velocity(...), … or hold".
pub static LAWS: &[LawDef] = &[
    LawDef {
        name: "force",
        id: LawId::Force,
        params: &[
            ParamDef::required(
                "set",
                ParamKind::Number(FORCE_N),
                "N",
                "the set-point `f_d`: the force the tool applies along the axis (`set = -10` on z presses down with 10 N)",
            ),
            ParamDef::number(
                "q",
                ADMITTANCE,
                FORCE_Q,
                "(m/s)/N",
                "admittance gain; above about 5e-4 a stiff contact oscillates at a 1 ms step",
            ),
            ParamDef::number(
                "k",
                STIFFNESS_NPM,
                0.0,
                "N/m",
                "stiffness toward the start position plus `offset`",
            ),
            FORCE_OFFSET,
            FORCE_MAX_SPEED,
        ],
        rotation: &[
            ParamDef::required(
                "set",
                ParamKind::Number(TORQUE_NM),
                "N·m",
                "the set-point `τ_d`: the torque the tool applies about the axis, at the tool point (`rz = force(0.5)` turns the tool about z until it meets 0.5 N·m)",
            ),
            ParamDef::number(
                "q",
                TORQUE_ADMITTANCE,
                TORQUE_Q,
                "(rad/s)/(N·m)",
                "admittance gain",
            ),
            ParamDef::number(
                "k",
                ROT_STIFFNESS_NMPRAD,
                0.0,
                "N·m/rad",
                "rotational stiffness toward the start orientation plus `offset`",
            ),
            TORQUE_OFFSET,
            TORQUE_MAX_SPEED,
        ],
        bare: false,
        doc: "force compliance `u = q(kΔr − (f − set))`: `f` is the force the tool applies along the axis, `Δr` the offset from the start position plus `offset`; on a rotation axis the torque law `ω = q(kΔθ − (τ − set))`, `τ` the torque the tool applies about the tool point, `Δθ` the rotation from the start orientation plus `offset`. In free space (`f = 0`, `k = 0`) it moves at `q·|set|`",
    },
    LawDef {
        name: "impedance",
        id: LawId::Impedance,
        params: &[
            ParamDef::required(
                "stiffness",
                ParamKind::Number(STIFFNESS_NPM),
                "N/m",
                "the spring `K` toward the start position plus `offset` (0: a pure damper)",
            ),
            ParamDef::number(
                "damping",
                DAMPING_NSPM,
                1.0 / FORCE_Q,
                "N·s/m",
                "the damper `B`: `force`'s `q` is `1/B`",
            ),
            ParamDef::number(
                "set",
                FORCE_N,
                0.0,
                "N",
                "the force the tool applies at rest where the spring is relaxed",
            ),
            FORCE_OFFSET,
            FORCE_MAX_SPEED,
        ],
        rotation: &[
            ParamDef::required(
                "stiffness",
                ParamKind::Number(ROT_STIFFNESS_NMPRAD),
                "N·m/rad",
                "the rotational spring toward the start orientation plus `offset`",
            ),
            ParamDef::number(
                "damping",
                ROT_DAMPING,
                1.0 / TORQUE_Q,
                "N·m·s/rad",
                "the rotational damper: `force`'s `q` is `1/damping`",
            ),
            ParamDef::number(
                "set",
                TORQUE_NM,
                0.0,
                "N·m",
                "the torque the tool applies at rest where the spring is relaxed",
            ),
            TORQUE_OFFSET,
            TORQUE_MAX_SPEED,
        ],
        bare: false,
        doc: "the same law said as a spring and a damper: `f − set = K·Δr − B·v`, i.e. `force(set, q = 1/B, k = K)`",
    },
    LawDef {
        name: "velocity",
        id: LawId::Velocity,
        params: &[ParamDef::required(
            "v",
            ParamKind::Number(VELOCITY_MPS),
            "m/s",
            "the velocity",
        )],
        rotation: &[ParamDef::required(
            "v",
            ParamKind::Number(ROTATION_RATE_RADPS),
            "rad/s",
            "the angular velocity",
        )],
        bare: false,
        doc: "a constant velocity; a bare number (`x = 0.02`) is the same",
    },
    LawDef {
        name: "position",
        id: LawId::Position,
        params: &[
            ParamDef::required(
                "target",
                ParamKind::Number(COORDINATE_M),
                "m",
                "the coordinate to reach, in the frame",
            ),
            GAIN,
            LAW_MAX_SPEED,
        ],
        rotation: &[
            ParamDef::required(
                "target",
                ParamKind::Number(ROTATION_RAD),
                "rad",
                "the component about this axis of the rotation from the frame's reference orientation",
            ),
            ROT_GAIN,
            ROT_MAX_SPEED,
        ],
        bare: false,
        doc: "position control `v = gain·(target − r)` to a coordinate of the frame; in `tool` and `start`, whose origin is the tool, measured from the start as `offset`. On a rotation axis `r` is the rotation from the frame's reference orientation (the frame's axes turned a half-turn about x: the tool pointing along the frame's −z) as a rotation vector in the frame's axes",
    },
    LawDef {
        name: "offset",
        id: LawId::Offset,
        params: &[
            ParamDef::required(
                "target",
                ParamKind::Number(COORDINATE_M),
                "m",
                "how far from the start position",
            ),
            GAIN,
            LAW_MAX_SPEED,
        ],
        rotation: &[
            ParamDef::required(
                "target",
                ParamKind::Number(ROTATION_RAD),
                "rad",
                "how far to turn from the start orientation",
            ),
            ROT_GAIN,
            ROT_MAX_SPEED,
        ],
        bare: false,
        doc: "position control to the start position plus `target`; on a rotation axis, to the start orientation turned by `target` about the axis (the rotation since the start, as a rotation vector in the frame's axes, servoed to `target`)",
    },
    LawDef {
        name: "hold",
        id: LawId::Hold,
        params: &[],
        rotation: &[],
        bare: true,
        doc: "keep the axis still (`hold` or `hold()`)",
    },
    LawDef {
        name: "free",
        id: LawId::Free,
        params: &[],
        rotation: &[],
        bare: true,
        doc: "release the axis: neither commanded nor held, it goes where the rest of the task takes it (`rz = free` lets a five-joint arm turn about z while it presses down); only in `comply`",
    },
];

pub static FRAMES: &[FrameDef] = &[
    FrameDef {
        name: "world",
        id: FrameId::World,
        doc: "the world's axes and origin",
    },
    FrameDef {
        name: "tool",
        id: FrameId::Tool,
        doc: "the tool frame as it is now, every tick: its axes turn with the tool, its origin is the tool point",
    },
    FrameDef {
        name: "start",
        id: FrameId::Start,
        doc: "the tool frame frozen when the servo started",
    },
    FrameDef {
        name: "OBJ",
        id: FrameId::Object,
        doc: "the frame of the world object named `OBJ` (its centre and axes), read every tick, so it follows an object that moves (a held one too); one removed by a fault keeps the pose it had when the servo started (the world's, if it was gone already)",
    },
];

/// In this order in messages.
pub static PREDICATES: &[PredicateDef] = &[
    PredicateDef {
        name: "at",
        id: PredicateId::At,
        aliases: &[],
        params: &[
            ParamDef {
                name: "target",
                kind: ParamKind::Numbers(Some(3), COORDINATE_M),
                default: ParamDefault::Absent,
                unit: "m",
                doc: "the point, `[x, y, z]` in the world frame",
            },
            ParamDef {
                name: "rpy",
                kind: ParamKind::Numbers(Some(3), ROTATION_RAD),
                default: ParamDefault::Absent,
                unit: "rad",
                doc: "the tool's orientation, `[roll, pitch, yaw]` in the world frame (as the signals `roll pitch yaw`)",
            },
            ParamDef::number("tol", TOLERANCE_M, 0.005, "m", "how close to `target`"),
            ParamDef::number(
                "angle_tol",
                ANGLE_TOL_RAD,
                0.01,
                "rad",
                "how close to `rpy`: the angle of the rotation between the two orientations",
            ),
        ],
        bare: false,
        infix: false,
        doc: "the tool point is within `tol` of `target` and the tool's orientation within `angle_tol` of `rpy`; give either or both",
        margin: "the smaller of tol − distance (m) and angle_tol − angle (rad), of those given",
        knowledge: Knowledge::Sensed,
    },
    PredicateDef {
        name: "against",
        id: PredicateId::Against,
        aliases: &[],
        params: &[
            OBJECT,
            ParamDef::number("force", THRESHOLD_N, 1.0, "N", "the least normal force"),
            DWELL,
            FILTER_HZ,
            RAW,
        ],
        bare: false,
        infix: true,
        doc: "the tool touches `OBJ` with a normal force of at least `force`, low-passed as the wrist sensor is, for at least `dwell`; `OBJ2 against OBJ`: the object `OBJ2` (a held peg) touches `OBJ` so (oracle only)",
        margin: "the smaller of the force and its low-passed value − threshold",
        knowledge: Knowledge::SensedForm(SENSED_AGAINST),
    },
    PredicateDef {
        name: "contact",
        id: PredicateId::Contact,
        aliases: &["touching"],
        params: &[
            ParamDef::optional(
                "object",
                ParamKind::Object,
                ParamDefault::Name("any"),
                "the object; `any`: anything",
            ),
            ParamDef::optional(
                "other",
                ParamKind::Object,
                ParamDefault::Absent,
                "with two objects, what `object` touches (`any`: anything but the robot)",
            ),
            ParamDef::optional(
                "force",
                ParamKind::Number(THRESHOLD_N),
                ParamDefault::Absent,
                "the least normal force; any force when not given (in sensed mode, 1 N above the wrist's zero)",
            ),
            DWELL,
            FILTER_HZ,
            RAW,
        ],
        bare: true,
        infix: false,
        doc: "the tool touches `OBJ` (anything when left out), for at least `dwell`; `contact(OBJ, OBJ2)`: `OBJ` touches `OBJ2` (oracle only)",
        margin: "the normal force − threshold",
        knowledge: Knowledge::SensedForm(
            "the wrist's force along `OBJ`'s nominal surface normal at the tool point (for `any`, its magnitude) is at least `force`",
        ),
    },
    PredicateDef {
        name: "path_clear",
        id: PredicateId::PathClear,
        aliases: &["path"],
        params: &[OBJECT],
        bare: false,
        infix: false,
        doc: "a straight sweep of the tool toward `OBJ` hits nothing else first (the paper's \"there exists a collision-free path from r to C\")",
        margin: "±1",
        knowledge: Knowledge::Oracle {
            alternative: "none that a run could sense: plan the path against the cell's model before the run, and guard the move with `not contact()`",
        },
    },
    PredicateDef {
        name: "holding",
        id: PredicateId::Holding,
        aliases: &[],
        params: &[
            OBJECT,
            ParamDef::number(
                "force",
                THRESHOLD_N,
                2.0,
                "N",
                "the least normal force of each finger",
            ),
            ParamDef::number(
                "slip",
                SLIP_M,
                DEFAULT_MAX_SLIP_M,
                "m",
                "how far `OBJ` may move in the hand (a grasped peg rocks about 0.2 mm when the arm starts; one that slides in the fingers goes further); oracle mode",
            ),
            ParamDef::number(
                "width_tol",
                WIDTH_TOL_M,
                0.003,
                "m",
                "sensed mode: how far the gripper's width may be from `OBJ`'s nominal width across the fingers",
            ),
        ],
        bare: false,
        infix: false,
        doc: "both fingers touch `OBJ`, each with at least `force`, and `OBJ` moves with the hand: since the fingers got that grip, its centre has moved less than `slip` in the tool frame",
        margin: "the smaller of weakest finger force − threshold and `slip` − distance moved",
        knowledge: Knowledge::SensedForm(
            "the gripper squeezes with at least `force` (`gripper_force`) at a width within `width_tol` of `OBJ`'s nominal width across the fingers; an object sliding along the fingers is not sensed",
        ),
    },
];

/// In this order in messages.
pub static FUNCTIONS: &[FunctionDef] = &[
    FunctionDef {
        name: "abs",
        id: FunctionId::Abs,
        params: &[ParamDef::required("v", ParamKind::Value, "", "a value")],
        unit: "",
        doc: "the absolute value of `v`",
        knowledge: Knowledge::Sensed,
    },
    FunctionDef {
        name: "start",
        id: FunctionId::Start,
        params: &[ParamDef::required("v", ParamKind::Value, "", "a value")],
        unit: "",
        doc: "the value `v` had when the task's servo started (`goal z < start(z) - 0.05`: 5 cm below where the task began)",
        knowledge: Knowledge::Sensed,
    },
    FunctionDef {
        name: "distance",
        id: FunctionId::Distance,
        params: &[OBJECT],
        unit: "m",
        doc: "the distance from the tool to `OBJ`",
        knowledge: Knowledge::Oracle {
            alternative: "compare the tool's position with the cell's model, as in `z > 0.05`",
        },
    },
    FunctionDef {
        name: "contact_force",
        id: FunctionId::ContactForce,
        params: &[OBJECT, FILTER_HZ, RAW],
        unit: "N",
        doc: "the normal force of the tool's contact with `OBJ` (0 when apart), low-passed as the wrist sensor is",
        knowledge: Knowledge::SensedForm(SENSED_AGAINST),
    },
];

/// In this order in messages.
pub static SIGNALS: &[SignalDef] = &[
    SignalDef {
        name: "fx",
        signal: Signal::Force(0),
        unit: "N",
        doc: "force the environment exerts on the tool along world x, as the wrist F/T sensor reads it (low-passed, biased and noisy as `[world.sensor]` says; so are all the forces and torques below)",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "fy",
        signal: Signal::Force(1),
        unit: "N",
        doc: "the same along world y",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "fz",
        signal: Signal::Force(2),
        unit: "N",
        doc: "the same along world z (pressing down on a table reads `fz > 0`)",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "tx",
        signal: Signal::Torque(0),
        unit: "N·m",
        doc: "torque the environment exerts on the tool about the tool point, about world x",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "ty",
        signal: Signal::Torque(1),
        unit: "N·m",
        doc: "the same about world y",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "tz",
        signal: Signal::Torque(2),
        unit: "N·m",
        doc: "the same about world z",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "f",
        signal: Signal::ForceNorm,
        unit: "N",
        doc: "the magnitude of the force",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "t",
        signal: Signal::TorqueNorm,
        unit: "N·m",
        doc: "the magnitude of the torque about the tool point",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "fx_sensor",
        signal: Signal::SensorForce(0),
        unit: "N",
        doc: "`fx` in the F/T sensor's frame",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "fy_sensor",
        signal: Signal::SensorForce(1),
        unit: "N",
        doc: "`fy` in the F/T sensor's frame",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "fz_sensor",
        signal: Signal::SensorForce(2),
        unit: "N",
        doc: "`fz` in the F/T sensor's frame",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "tx_sensor",
        signal: Signal::SensorTorque(0),
        unit: "N·m",
        doc: "torque about the sensor's origin, along the F/T sensor's x",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "ty_sensor",
        signal: Signal::SensorTorque(1),
        unit: "N·m",
        doc: "the same along the sensor's y",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "tz_sensor",
        signal: Signal::SensorTorque(2),
        unit: "N·m",
        doc: "the same along the sensor's z",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "x",
        signal: Signal::Position(0),
        unit: "m",
        doc: "the tool point's position, world frame",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "y",
        signal: Signal::Position(1),
        unit: "m",
        doc: "the same along y",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "z",
        signal: Signal::Position(2),
        unit: "m",
        doc: "the same along z",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "vx",
        signal: Signal::Velocity(0),
        unit: "m/s",
        doc: "the tool point's velocity, world frame",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "vy",
        signal: Signal::Velocity(1),
        unit: "m/s",
        doc: "the same along y",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "vz",
        signal: Signal::Velocity(2),
        unit: "m/s",
        doc: "the same along z",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "speed",
        signal: Signal::Speed,
        unit: "m/s",
        doc: "the magnitude of the velocity",
        knowledge: Knowledge::Sensed,
    },
    // Orientation (issue 14).
    SignalDef {
        name: "roll",
        signal: Signal::Orientation(0),
        unit: "rad",
        doc: "the tool's orientation, world frame, in the URDF's fixed-axis convention `R = Rz(yaw)·Ry(pitch)·Rx(roll)`: the turn about world x",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "pitch",
        signal: Signal::Orientation(1),
        unit: "rad",
        doc: "the same: the turn about world y, in [−π/2, π/2]",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "yaw",
        signal: Signal::Orientation(2),
        unit: "rad",
        doc: "the same: the turn about world z",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "wx",
        signal: Signal::AngularVelocity(0),
        unit: "rad/s",
        doc: "the tool's angular velocity about world x",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "wy",
        signal: Signal::AngularVelocity(1),
        unit: "rad/s",
        doc: "the same about world y",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "wz",
        signal: Signal::AngularVelocity(2),
        unit: "rad/s",
        doc: "the same about world z",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "tilt",
        signal: Signal::Tilt,
        unit: "rad",
        doc: "the angle between the tool's z axis and the world's −z (0: pointing straight down)",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "elapsed",
        signal: Signal::Elapsed,
        unit: "s",
        doc: "time since the task's servo started",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "time",
        signal: Signal::Time,
        unit: "s",
        doc: "simulated time since the run started",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "gripper_width",
        signal: Signal::GripperWidth,
        unit: "m",
        doc: "the opening between the fingers, or at a revolute jaw's tip (`2·r·sin(Δθ/2)`, docs/scenarios.md), as `gripper` takes it",
        knowledge: Knowledge::Sensed,
    },
    // Issue 15: the gripper's force, and the signals of named objects.
    SignalDef {
        name: "gripper_force",
        signal: Signal::GripperForce,
        unit: "N",
        doc: "the smaller of the two fingers' squeezing forces, as a gripper's motor current gives it (0 without a gripper)",
        knowledge: Knowledge::Sensed,
    },
    SignalDef {
        name: "OBJ.x",
        signal: Signal::Object(ObjectSignal::Position(0)),
        unit: "m",
        doc: "the centre of the object `OBJ` (`peg.x`), world frame, where the simulation has it",
        knowledge: Knowledge::Oracle {
            alternative: NOT_SENSED_OBJECT,
        },
    },
    SignalDef {
        name: "OBJ.y",
        signal: Signal::Object(ObjectSignal::Position(1)),
        unit: "m",
        doc: "the same along y",
        knowledge: Knowledge::Oracle {
            alternative: NOT_SENSED_OBJECT,
        },
    },
    SignalDef {
        name: "OBJ.z",
        signal: Signal::Object(ObjectSignal::Position(2)),
        unit: "m",
        doc: "the same along z",
        knowledge: Knowledge::Oracle {
            alternative: NOT_SENSED_OBJECT,
        },
    },
    SignalDef {
        name: "OBJ.tilt",
        signal: Signal::Object(ObjectSignal::Tilt),
        unit: "rad",
        doc: "the angle between `OBJ`'s z axis and world +z (0 for an object standing as its spec places an upright one)",
        knowledge: Knowledge::Oracle {
            alternative: NOT_SENSED_OBJECT,
        },
    },
];

pub fn strategy(name: &str) -> Option<&'static StrategyDef> {
    STRATEGIES.iter().find(|d| d.name == name)
}

pub fn law(name: &str) -> Option<&'static LawDef> {
    LAWS.iter().find(|d| d.name == name)
}

/// A frame by its name (`world`, `tool`, `start`); an object's name is not a row's.
pub fn frame(name: &str) -> Option<&'static FrameDef> {
    FRAMES
        .iter()
        .find(|d| d.id != FrameId::Object && d.name == name)
}

/// By its name or an alias.
pub fn predicate(name: &str) -> Option<&'static PredicateDef> {
    PREDICATES
        .iter()
        .find(|d| d.name == name || d.aliases.contains(&name))
}

pub fn function(name: &str) -> Option<&'static FunctionDef> {
    FUNCTIONS.iter().find(|d| d.name == name)
}

/// A signal of the tool or the world (`fz`), not of a named object.
pub fn signal(name: &str) -> Option<&'static SignalDef> {
    SIGNALS
        .iter()
        .find(|d| d.name == name && !d.name.contains('.'))
}

/// A signal of a named object by its field (`z` of `peg.z`).
pub fn object_signal(field: &str) -> Option<&'static SignalDef> {
    SIGNALS
        .iter()
        .find(|d| d.name.strip_prefix("OBJ.") == Some(field))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn all_params() -> impl Iterator<Item = (&'static str, &'static ParamDef)> {
        let s = STRATEGIES
            .iter()
            .flat_map(|d| d.params.iter().map(move |p| (d.name, p)));
        let l = LAWS
            .iter()
            .flat_map(|d| d.params.iter().chain(d.rotation).map(move |p| (d.name, p)));
        let p = PREDICATES
            .iter()
            .flat_map(|d| d.params.iter().map(move |p| (d.name, p)));
        let f = FUNCTIONS
            .iter()
            .flat_map(|d| d.params.iter().map(move |p| (d.name, p)));
        s.chain(l).chain(p).chain(f)
    }

    #[test]
    fn names_are_unique_within_each_table() {
        fn unique<'a>(what: &str, names: impl Iterator<Item = &'a str>) {
            let mut seen = BTreeSet::new();
            for n in names {
                assert!(seen.insert(n), "{what} `{n}` is defined twice");
            }
        }
        unique("strategy", STRATEGIES.iter().map(|d| d.name));
        unique("law", LAWS.iter().map(|d| d.name));
        unique("frame", FRAMES.iter().map(|d| d.name));
        unique(
            "predicate",
            PREDICATES
                .iter()
                .flat_map(|d| std::iter::once(d.name).chain(d.aliases.iter().copied())),
        );
        unique("function", FUNCTIONS.iter().map(|d| d.name));
        unique("signal", SIGNALS.iter().map(|d| d.name));
        for d in STRATEGIES {
            unique(d.name, d.params.iter().map(|p| p.name));
        }
        for d in LAWS {
            unique(d.name, d.params.iter().map(|p| p.name));
            unique(d.name, d.rotation.iter().map(|p| p.name));
        }
        for d in PREDICATES {
            unique(d.name, d.params.iter().map(|p| p.name));
        }
    }

    #[test]
    fn defaults_fit_their_parameters() {
        for (of, p) in all_params() {
            match (p.kind, p.default) {
                (ParamKind::Number(range), ParamDefault::Number(d)) => {
                    assert!(
                        range.contains(d),
                        "the default of `{}` of `{of}` is outside its range",
                        p.name
                    );
                }
                (ParamKind::Frame, ParamDefault::Name(n)) => {
                    assert!(
                        frame(n).is_some(),
                        "`{of}`'s default frame `{n}` is no frame"
                    )
                }
                (ParamKind::Object, ParamDefault::Name(n)) => assert_eq!(n, "any"),
                (ParamKind::Bool, ParamDefault::Bool(_)) => {}
                (_, ParamDefault::Required | ParamDefault::Absent) => {}
                (kind, default) => {
                    panic!(
                        "`{}` of `{of}`: a {kind:?} cannot default to {default:?}",
                        p.name
                    )
                }
            }
        }
    }

    #[test]
    fn a_law_takes_the_same_parameters_in_the_same_order_on_every_axis() {
        for d in LAWS {
            let names = |ps: &[ParamDef]| ps.iter().map(|p| p.name).collect::<Vec<_>>();
            assert_eq!(names(d.params), names(d.rotation), "law `{}`", d.name);
            for (t, r) in d.params.iter().zip(d.rotation) {
                assert_eq!(
                    t.default == ParamDefault::Required,
                    r.default == ParamDefault::Required,
                    "`{}` of `{}` is required on one kind of axis only",
                    t.name,
                    d.name
                );
            }
        }
    }

    #[test]
    fn every_rotation_number_has_a_rotational_unit() {
        for d in LAWS {
            for p in d.rotation {
                assert!(
                    !matches!(p.unit, "m" | "m/s" | "N" | "N/m" | "(m/s)/N" | "N·s/m"),
                    "`{}` of `{}` on a rotation axis has the translational unit {}",
                    p.name,
                    d.name,
                    p.unit
                );
            }
        }
    }

    #[test]
    fn bare_rows_take_no_required_parameter() {
        for d in LAWS.iter().filter(|d| d.bare) {
            assert!(
                d.params.is_empty(),
                "bare law `{}` takes parameters",
                d.name
            );
        }
        for d in PREDICATES.iter().filter(|d| d.bare) {
            assert!(
                d.params.iter().all(|p| p.default != ParamDefault::Required),
                "bare predicate `{}` needs a parameter",
                d.name
            );
        }
        for d in PREDICATES.iter().filter(|d| d.infix) {
            assert_eq!(d.params.first().map(|p| p.kind), Some(ParamKind::Object));
        }
    }
}
