//! The executor's vocabulary: control strategies and predicates as written
//! in a task's `control`, `goal` and `invariant` fields, checked against
//! the world and compiled into forms the interpreter evaluates every tick.
//! See `docs/vocabulary.md` for the user-facing reference.

use std::collections::{BTreeSet, HashMap};
use taskgram_language::ast::{Arg, Call, Pred, Value};
use taskgram_language::lexer::CmpOp;
use taskgram_language::{CondRef, Diagnostic, Program, Span, TaskId, TaskKind};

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

const SIGNALS: &[(&str, Signal)] = &[
    ("fx", Signal::Force(0)),
    ("fy", Signal::Force(1)),
    ("fz", Signal::Force(2)),
    ("tx", Signal::Torque(0)),
    ("ty", Signal::Torque(1)),
    ("tz", Signal::Torque(2)),
    ("f", Signal::ForceNorm),
    ("t", Signal::TorqueNorm),
    ("fx_sensor", Signal::SensorForce(0)),
    ("fy_sensor", Signal::SensorForce(1)),
    ("fz_sensor", Signal::SensorForce(2)),
    ("tx_sensor", Signal::SensorTorque(0)),
    ("ty_sensor", Signal::SensorTorque(1)),
    ("tz_sensor", Signal::SensorTorque(2)),
    ("x", Signal::Position(0)),
    ("y", Signal::Position(1)),
    ("z", Signal::Position(2)),
    ("vx", Signal::Velocity(0)),
    ("vy", Signal::Velocity(1)),
    ("vz", Signal::Velocity(2)),
    ("speed", Signal::Speed),
    ("elapsed", Signal::Elapsed),
    ("time", Signal::Time),
    ("gripper_width", Signal::GripperWidth),
];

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

/// Compile every task's control, goal and invariant and every condition.
/// `objects` are the names a predicate may refer to. Every problem is a
/// diagnostic with its place in the program.
pub fn compile(program: &Program, objects: &BTreeSet<String>) -> Result<Plans, Vec<Diagnostic>> {
    let mut c = Compiler {
        program,
        objects,
        diags: Vec::new(),
        slots: 0,
        depth: 0,
    };
    let mut tasks = Vec::new();
    for t in &program.tasks {
        let strategy = match &t.kind {
            TaskKind::Primitive(call) => c.strategy(call),
            TaskKind::Composite(_) => None,
            TaskKind::Abstract => {
                c.diags.push(
                    Diagnostic::error("E0300", t.span, format!("task `{}` has no control strategy", t.name))
                        .with_label("an abstract task can be analysed but not run")
                        .with_note("give it a `control` field, e.g. `control move_to(target = [0.4, 0.1, 0.05])`"),
                );
                None
            }
        };
        c.slots = 0;
        let goal = t
            .goal
            .as_ref()
            .map(|p| c.pred(p))
            .unwrap_or(CPred::Const(t.is_composite()));
        let invariant = t
            .invariant
            .as_ref()
            .map(|p| c.pred(p))
            .unwrap_or(CPred::Const(true));
        tasks.push(TaskPlan {
            name: t.name.clone(),
            strategy,
            goal,
            invariant,
            timeout_secs: t.timeout_secs,
        });
    }
    let mut conditions = Vec::new();
    for cond in &program.conditions {
        c.slots = 0;
        conditions.push(match &cond.pred {
            Some(p) => c.pred(p),
            None => {
                c.diags.push(
                    Diagnostic::error(
                        "E0301",
                        cond.span,
                        format!("condition `{}` has no predicate", cond.name),
                    )
                    .with_label("an abstract condition can be analysed but not run")
                    .with_note(format!("write `condition {} = PREDICATE;`", cond.name)),
                );
                CPred::Const(false)
            }
        });
    }
    if c.diags.is_empty() {
        Ok(Plans { tasks, conditions })
    } else {
        Err(c.diags)
    }
}

struct Compiler<'a> {
    program: &'a Program,
    objects: &'a BTreeSet<String>,
    diags: Vec<Diagnostic>,
    slots: usize,
    depth: usize,
}

/// Arguments of a call, by key or position, with the spans for errors.
struct Args<'c> {
    call: &'c Call,
    what: String,
    keys: &'static [&'static str],
    used: Vec<bool>,
}

impl<'c> Args<'c> {
    fn new(
        call: &'c Call,
        what: &str,
        keys: &'static [&'static str],
        diags: &mut Vec<Diagnostic>,
    ) -> Args<'c> {
        let mut seen = HashMap::new();
        for (i, a) in call.args.iter().enumerate() {
            if let Some(k) = &a.key {
                if !keys.contains(&k.text.as_str()) {
                    let mut d = Diagnostic::error(
                        "E0310",
                        k.span,
                        format!("unknown parameter `{}` of {what}", k.text),
                    )
                    .with_label("not a parameter of this strategy or predicate")
                    .with_note(format!("parameters: {}", keys.join(", ")));
                    if let Some(s) =
                        taskgram_language::resolve::suggest(&k.text, keys.iter().copied())
                    {
                        d = d.with_note(format!("did you mean `{s}`?"));
                    }
                    diags.push(d);
                } else if let Some(first) = seen.insert(k.text.clone(), a.span) {
                    diags.push(
                        Diagnostic::error(
                            "E0311",
                            a.span,
                            format!("parameter `{}` given twice", k.text),
                        )
                        .with_secondary(first, "first given here"),
                    );
                }
            } else if i >= keys.len() {
                diags.push(Diagnostic::error(
                    "E0312",
                    a.span,
                    format!("{what} takes at most {} arguments", keys.len()),
                ));
            }
        }
        Args {
            call,
            what: what.to_string(),
            keys,
            used: vec![false; call.args.len()],
        }
    }

    /// The argument for parameter `key`: by name, or by its position when unnamed.
    fn get(&mut self, key: &str) -> Option<&'c Arg> {
        let pos = self.keys.iter().position(|k| *k == key)?;
        for (i, a) in self.call.args.iter().enumerate() {
            let hit = match &a.key {
                Some(k) => k.text == key,
                None => i == pos,
            };
            if hit {
                self.used[i] = true;
                return Some(a);
            }
        }
        None
    }
}

fn value_kind(v: &Value) -> &'static str {
    match v {
        Value::Number(..) => "a number",
        Value::Str(..) => "a string",
        Value::Name(_) => "a name",
        Value::List(..) => "a list",
        Value::Call(_) => "a call",
    }
}

impl Compiler<'_> {
    fn err(&mut self, code: &'static str, span: Span, msg: String) {
        self.diags.push(Diagnostic::error(code, span, msg));
    }

    fn number(
        &mut self,
        args: &mut Args<'_>,
        key: &str,
        default: Option<f64>,
        positive: bool,
    ) -> f64 {
        match args.get(key) {
            Some(a) => match &a.value {
                Value::Number(n, span) => {
                    if !n.is_finite() || (positive && *n <= 0.0) {
                        let want = if positive {
                            "a positive number"
                        } else {
                            "a finite number"
                        };
                        self.err(
                            "E0313",
                            *span,
                            format!("`{key}` of {} must be {want}, not {n}", args.what),
                        );
                    }
                    *n
                }
                v => {
                    let (span, kind) = (v.span(), value_kind(v));
                    self.err(
                        "E0314",
                        span,
                        format!("`{key}` of {} must be a number, not {kind}", args.what),
                    );
                    0.0
                }
            },
            None => match default {
                Some(d) => d,
                None => {
                    let span = args.call.span;
                    let what = args.what.clone();
                    self.err("E0315", span, format!("{what} needs `{key}`"));
                    0.0
                }
            },
        }
    }

    fn vector(&mut self, args: &mut Args<'_>, key: &str, len: Option<usize>) -> Vec<f64> {
        let Some(a) = args.get(key) else {
            let span = args.call.span;
            let what = args.what.clone();
            self.err("E0315", span, format!("{what} needs `{key}`"));
            return vec![0.0; len.unwrap_or(0)];
        };
        match &a.value {
            Value::List(items, span) => {
                let mut out = Vec::new();
                for it in items {
                    match it {
                        Value::Number(n, _) if n.is_finite() => out.push(*n),
                        other => {
                            let s = other.span();
                            self.err(
                                "E0314",
                                s,
                                format!("`{key}` must be a list of finite numbers"),
                            );
                        }
                    }
                }
                if let Some(l) = len
                    && out.len() != l
                {
                    self.err(
                        "E0316",
                        *span,
                        format!(
                            "`{key}` of {} needs {l} numbers, not {}",
                            args.what,
                            items.len()
                        ),
                    );
                    out.resize(l, 0.0);
                }
                out
            }
            v => {
                let (s, kind) = (v.span(), value_kind(v));
                self.err(
                    "E0314",
                    s,
                    format!(
                        "`{key}` of {} must be a list like [0.4, 0.0, 0.1], not {kind}",
                        args.what
                    ),
                );
                vec![0.0; len.unwrap_or(0)]
            }
        }
    }

    fn object(&mut self, name: &str, span: Span) -> String {
        if name != "any" && !self.objects.contains(name) {
            let mut d = Diagnostic::error("E0320", span, format!("unknown object `{name}`"))
                .with_label("no object of this name in the scenario's world");
            let known: Vec<&str> = self.objects.iter().map(String::as_str).collect();
            if let Some(s) = taskgram_language::resolve::suggest(name, known.iter().copied()) {
                d = d.with_note(format!("did you mean `{s}`?"));
            }
            d = d.with_note(format!("objects: {}", known.join(", ")));
            self.diags.push(d);
        }
        name.to_string()
    }

    fn object_arg(&mut self, args: &mut Args<'_>, key: &str, required: bool) -> Option<String> {
        match args.get(key) {
            Some(a) => match &a.value {
                Value::Name(n) => Some(self.object(&n.text, n.span)),
                Value::Str(s, span) => Some(self.object(s, *span)),
                v => {
                    let (s, kind) = (v.span(), value_kind(v));
                    self.err(
                        "E0314",
                        s,
                        format!("`{key}` of {} must name an object, not {kind}", args.what),
                    );
                    None
                }
            },
            None if required => {
                let span = args.call.span;
                let what = args.what.clone();
                self.err("E0315", span, format!("{what} needs `{key}`"));
                None
            }
            None => None,
        }
    }

    fn frame(&mut self, args: &mut Args<'_>) -> TaskFrame {
        match args.get("frame").map(|a| &a.value) {
            None => TaskFrame::World,
            Some(Value::Name(n)) if n.text == "world" => TaskFrame::World,
            Some(Value::Name(n)) if n.text == "tool" => TaskFrame::Tool,
            Some(v) => {
                let s = v.span();
                self.err("E0317", s, "`frame` must be `world` or `tool`".into());
                TaskFrame::World
            }
        }
    }

    fn strategy(&mut self, call: &Call) -> Option<Strategy> {
        let name = call.name.text.as_str();
        let what = format!("`{name}`");
        let before = self.diags.len();
        let s = match name {
            "move_to" | "move_by" => {
                let keys: &'static [&'static str] = if name == "move_to" {
                    &["target", "gain", "max_speed", "frame"]
                } else {
                    &["delta", "gain", "max_speed", "frame"]
                };
                let mut a = Args::new(call, &what, keys, &mut self.diags);
                let relative = name == "move_by";
                let v = self.vector(&mut a, if relative { "delta" } else { "target" }, Some(3));
                let gain = self.number(&mut a, "gain", Some(2.0), true);
                let max_speed = self.number(&mut a, "max_speed", Some(0.1), true);
                let frame = self.frame(&mut a);
                if frame == TaskFrame::Tool && !relative {
                    self.err("E0317", call.span, "`move_to` targets are world coordinates; use `move_by` for tool-frame moves".into());
                }
                let mut axes: [Option<AxisLaw>; 6] = Default::default();
                for i in 0..3 {
                    axes[i] = Some(AxisLaw::Position {
                        target: v[i],
                        relative,
                        gain,
                        max_speed,
                    });
                    axes[i + 3] = Some(AxisLaw::Hold);
                }
                Strategy::Cartesian { frame, axes }
            }
            "comply" => {
                let keys: &'static [&'static str] = &["x", "y", "z", "rx", "ry", "rz", "frame"];
                let mut a = Args::new(call, &what, keys, &mut self.diags);
                let frame = self.frame(&mut a);
                let mut axes: [Option<AxisLaw>; 6] = Default::default();
                for (i, axis) in AXIS_NAMES.iter().enumerate() {
                    if let Some(arg) = a.get(axis) {
                        axes[i] = self.axis_law(&arg.value, axis);
                    }
                }
                if axes.iter().all(Option::is_none) {
                    self.err(
                        "E0315",
                        call.span,
                        "`comply` needs at least one axis, e.g. `comply(z = force(-10))`".into(),
                    );
                }
                Strategy::Cartesian { frame, axes }
            }
            "hold" => {
                let _ = Args::new(call, &what, &[], &mut self.diags);
                Strategy::Cartesian {
                    frame: TaskFrame::World,
                    axes: std::array::from_fn(|_| Some(AxisLaw::Hold)),
                }
            }
            "joint_move" => {
                let mut a = Args::new(call, &what, &["target", "speed", "gain"], &mut self.diags);
                let target = self.vector(&mut a, "target", None);
                let speed = self.number(&mut a, "speed", Some(0.5), true);
                let gain = self.number(&mut a, "gain", Some(3.0), true);
                Strategy::Joint {
                    target,
                    speed,
                    gain,
                }
            }
            "gripper" => {
                let mut a = Args::new(call, &what, &["width", "force"], &mut self.diags);
                let width_m = self.number(&mut a, "width", None, false);
                let force_n = self.number(&mut a, "force", Some(20.0), true);
                if width_m < 0.0 {
                    self.err(
                        "E0313",
                        call.span,
                        "`width` of `gripper` must not be negative".into(),
                    );
                }
                Strategy::Gripper { width_m, force_n }
            }
            other => {
                let known = [
                    "move_to",
                    "move_by",
                    "comply",
                    "hold",
                    "joint_move",
                    "gripper",
                ];
                let mut d = Diagnostic::error(
                    "E0302",
                    call.name.span,
                    format!("unknown control strategy `{other}`"),
                )
                .with_note(format!("strategies: {}", known.join(", ")));
                if let Some(s) = taskgram_language::resolve::suggest(other, known.iter().copied()) {
                    d = d.with_note(format!("did you mean `{s}`?"));
                }
                self.diags.push(d);
                return None;
            }
        };
        (self.diags.len() == before).then_some(s)
    }

    fn axis_law(&mut self, v: &Value, axis: &str) -> Option<AxisLaw> {
        let what = format!("the `{axis}` law");
        match v {
            Value::Name(n) if n.text == "hold" => Some(AxisLaw::Hold),
            Value::Number(n, _) => Some(AxisLaw::Velocity(*n)),
            Value::Call(c) => match c.name.text.as_str() {
                "hold" => Some(AxisLaw::Hold),
                "velocity" => {
                    let mut a = Args::new(c, &what, &["v"], &mut self.diags);
                    Some(AxisLaw::Velocity(self.number(&mut a, "v", None, false)))
                }
                "position" | "offset" => {
                    let mut a =
                        Args::new(c, &what, &["target", "gain", "max_speed"], &mut self.diags);
                    let target = self.number(&mut a, "target", None, false);
                    let gain = self.number(&mut a, "gain", Some(2.0), true);
                    let max_speed = self.number(&mut a, "max_speed", Some(0.1), true);
                    Some(AxisLaw::Position {
                        target,
                        relative: c.name.text == "offset",
                        gain,
                        max_speed,
                    })
                }
                "force" => {
                    let mut a = Args::new(
                        c,
                        &what,
                        &["set", "q", "k", "offset", "max_speed"],
                        &mut self.diags,
                    );
                    let set_n = self.number(&mut a, "set", None, false);
                    let q = self.number(&mut a, "q", Some(2e-4), true);
                    let k = self.number(&mut a, "k", Some(0.0), false);
                    let offset = self.number(&mut a, "offset", Some(0.0), false);
                    let max_speed = self.number(&mut a, "max_speed", Some(0.05), true);
                    if k < 0.0 {
                        self.err("E0313", c.span, "stiffness `k` must not be negative".into());
                    }
                    Some(AxisLaw::Force {
                        set_n,
                        q,
                        k,
                        offset,
                        max_speed,
                    })
                }
                other => {
                    self.err("E0303", c.name.span, format!("unknown axis law `{other}`; use force(...), velocity(...), position(...), offset(...) or hold"));
                    None
                }
            },
            other => {
                let s = other.span();
                self.err("E0303", s, format!("`{axis}` needs a law: force(...), velocity(...), position(...), offset(...) or hold"));
                None
            }
        }
    }

    fn expr(&mut self, v: &Value) -> Expr {
        match v {
            Value::Number(n, _) => Expr::Const(*n),
            Value::Name(n) => match SIGNALS.iter().find(|(s, _)| *s == n.text) {
                Some((_, s)) => Expr::Signal(*s),
                None => {
                    let names: Vec<&str> = SIGNALS.iter().map(|(s, _)| *s).collect();
                    let mut d =
                        Diagnostic::error("E0330", n.span, format!("unknown signal `{}`", n.text))
                            .with_note(format!("signals: {}", names.join(", ")));
                    if let Some(s) =
                        taskgram_language::resolve::suggest(&n.text, names.iter().copied())
                    {
                        d = d.with_note(format!("did you mean `{s}`?"));
                    }
                    self.diags.push(d);
                    Expr::Const(0.0)
                }
            },
            Value::Call(c) => match c.name.text.as_str() {
                "abs" => match c.args.as_slice() {
                    [a] if a.key.is_none() => Expr::Abs(Box::new(self.expr(&a.value))),
                    _ => {
                        self.err("E0312", c.span, "`abs` takes one argument".into());
                        Expr::Const(0.0)
                    }
                },
                "distance" | "contact_force" => {
                    let what = format!("`{}`", c.name.text);
                    let mut a = Args::new(c, &what, &["object"], &mut self.diags);
                    let obj = self.object_arg(&mut a, "object", true).unwrap_or_default();
                    if c.name.text == "distance" {
                        Expr::Distance(obj)
                    } else {
                        Expr::ContactForce(obj)
                    }
                }
                other => {
                    self.err("E0331", c.name.span, format!("unknown function `{other}`; use abs(...), distance(OBJ) or contact_force(OBJ)"));
                    Expr::Const(0.0)
                }
            },
            other => {
                let s = other.span();
                self.err(
                    "E0331",
                    s,
                    "expected a number, a signal or a function".into(),
                );
                Expr::Const(0.0)
            }
        }
    }

    fn pred(&mut self, p: &Pred) -> CPred {
        self.depth += 1;
        if self.depth > 64 {
            self.err(
                "E0340",
                p.span(),
                "predicates refer to each other too deeply (a cycle?)".into(),
            );
            self.depth -= 1;
            return CPred::Const(false);
        }
        let out = match p {
            Pred::Const(b, _) => CPred::Const(*b),
            Pred::Not(a, _) => CPred::Not(Box::new(self.pred(a))),
            Pred::And(a, b, _) => CPred::And(Box::new(self.pred(a)), Box::new(self.pred(b))),
            Pred::Or(a, b, _) => CPred::Or(Box::new(self.pred(a)), Box::new(self.pred(b))),
            Pred::Compare { lhs, op, rhs, .. } => CPred::Cmp {
                lhs: self.expr(lhs),
                op: *op,
                rhs: self.expr(rhs),
            },
            Pred::Against {
                subject,
                object,
                args,
                span,
            } => {
                if !matches!(subject.text.as_str(), "E" | "tool") {
                    self.err(
                        "E0321",
                        subject.span,
                        format!(
                            "`{}` cannot be against anything; the subject is the end effector, `E`",
                            subject.text
                        ),
                    );
                }
                let call = Call {
                    name: subject.clone(),
                    args: args.clone(),
                    span: *span,
                };
                let mut a = Args::new(&call, "`against`", &["force", "dwell"], &mut self.diags);
                let min_force_n = self.number(&mut a, "force", Some(1.0), false);
                let dwell_secs = self.number(&mut a, "dwell", Some(0.0), false);
                let object = self.object(&object.text, object.span);
                let slot = self.slots;
                self.slots += 1;
                CPred::Against {
                    object,
                    min_force_n,
                    dwell_secs,
                    slot,
                }
            }
            Pred::Call(c) => self.pred_call(c),
            Pred::Ref(n) => self.reference(&n.text, n.span),
        };
        self.depth -= 1;
        out
    }

    fn reference(&mut self, name: &str, span: Span) -> CPred {
        let program = self.program;
        if let Some(c) = program.conditions.iter().find(|c| c.name == name) {
            return match &c.pred {
                Some(p) => self.pred(p),
                None => {
                    self.err(
                        "E0301",
                        span,
                        format!("condition `{name}` has no predicate"),
                    );
                    CPred::Const(false)
                }
            };
        }
        for (prefix, goal) in [("G_", true), ("I_", false)] {
            if let Some(t) = name
                .strip_prefix(prefix)
                .and_then(|t| program.task_by_name(t))
            {
                let task = program.task(t);
                let p = if goal { &task.goal } else { &task.invariant };
                return match p {
                    Some(p) => self.pred(p),
                    None => CPred::Const(!goal || task.is_composite()),
                };
            }
        }
        if matches!(name, "contact" | "touching") {
            return CPred::Contact { object: None };
        }
        let mut d = Diagnostic::error("E0332", span, format!("unknown predicate `{name}`"))
            .with_label("not a condition, `G_t`/`I_t`, or a predicate of the vocabulary");
        if SIGNALS.iter().any(|(s, _)| *s == name) {
            d = d.with_note(format!(
                "`{name}` is a signal: compare it, as in `{name} > 5`"
            ));
        }
        self.diags.push(d);
        CPred::Const(false)
    }

    fn pred_call(&mut self, c: &Call) -> CPred {
        let what = format!("`{}`", c.name.text);
        match c.name.text.as_str() {
            "at" => {
                let mut a = Args::new(c, &what, &["target", "tol"], &mut self.diags);
                let t = self.vector(&mut a, "target", Some(3));
                let tol_m = self.number(&mut a, "tol", Some(0.005), true);
                CPred::At {
                    target: [t[0], t[1], t[2]],
                    tol_m,
                }
            }
            "contact" | "touching" => {
                let mut a = Args::new(c, &what, &["object"], &mut self.diags);
                let object = self
                    .object_arg(&mut a, "object", false)
                    .filter(|o| o != "any");
                CPred::Contact { object }
            }
            "path_clear" | "path" => {
                let mut a = Args::new(c, &what, &["object"], &mut self.diags);
                let object = self.object_arg(&mut a, "object", true).unwrap_or_default();
                CPred::PathClear { object }
            }
            "holding" => {
                let mut a = Args::new(c, &what, &["object", "force", "slip"], &mut self.diags);
                let object = self.object_arg(&mut a, "object", true).unwrap_or_default();
                let min_force_n = self.number(&mut a, "force", Some(2.0), false);
                let max_slip_m = self.number(&mut a, "slip", Some(DEFAULT_MAX_SLIP_M), true);
                let slot = self.slots;
                self.slots += 1;
                CPred::Holding {
                    object,
                    min_force_n,
                    max_slip_m,
                    slot,
                }
            }
            "against" => {
                let mut a = Args::new(c, &what, &["object", "force", "dwell"], &mut self.diags);
                let object = self.object_arg(&mut a, "object", true).unwrap_or_default();
                let min_force_n = self.number(&mut a, "force", Some(1.0), false);
                let dwell_secs = self.number(&mut a, "dwell", Some(0.0), false);
                let slot = self.slots;
                self.slots += 1;
                CPred::Against {
                    object,
                    min_force_n,
                    dwell_secs,
                    slot,
                }
            }
            other => {
                let known = ["at", "against", "contact", "path_clear", "holding"];
                let mut d =
                    Diagnostic::error("E0333", c.name.span, format!("unknown predicate `{other}`"))
                        .with_note(format!(
                            "predicates: {}, comparisons such as `abs(fx) < 5`, `E against OBJ`",
                            known.join(", ")
                        ));
                if let Some(s) = taskgram_language::resolve::suggest(other, known.iter().copied()) {
                    d = d.with_note(format!("did you mean `{s}`?"));
                }
                self.diags.push(d);
                CPred::Const(false)
            }
        }
    }
}
