//! The compiler: each task's `control` into a [`Strategy`], its `goal` and
//! `invariant` and every condition into [`CPred`]s. Names are looked up in the
//! table ([`super::table`]), arguments bound by [`super::bind`], objects checked
//! against the cell. In sensed mode the predicates that have a sensed form compile to
//! it and those that read only the simulator's truth are refused.

use super::bind::{Binder, did_you_mean, frame_list, or_list};
use super::ir::{
    AXIS_NAMES, AxisLaw, Body, CPred, Channel, Expr, Leaf, Measure, MonitorMode, Plans, Signal,
    Strategy, TaskFrame, TaskPlan,
};
use super::table::{
    self, DEFAULT_DWELL_SECS, FrameId, FunctionId, Knowledge, LawDef, LawId, PredicateDef,
    PredicateId, SENSED_CONTACT_FLOOR_N, StrategyId,
};
use std::collections::BTreeMap;
use taskgram_language::ast::{Call, Name, Pred, Value};
use taskgram_language::lexer::ArithOp;
use taskgram_language::{Diagnostic, Program, Span, TaskKind};
use taskgram_sim::{ObjectSpec, WorldSpec};

/// The objects a program's names are checked against.
#[derive(Debug, Clone)]
pub enum Objects {
    /// No world to decide: every name is taken for an object (the check without a scenario,
    /// [`check`]). The object-dependent checks say nothing.
    Any,
    /// The world's objects, and those faults add, as the cell's model has them (nominal
    /// shapes and poses).
    Named(BTreeMap<String, ObjectSpec>),
}

impl Default for Objects {
    fn default() -> Objects {
        Objects::Named(BTreeMap::new())
    }
}

impl Objects {
    /// Whether `name` may be an object: in the world, or any name without one.
    pub fn admits(&self, name: &str) -> bool {
        match self {
            Objects::Any => true,
            Objects::Named(m) => m.contains_key(name),
        }
    }

    /// The cell model's shape of an object of the world; `None` without a world.
    pub fn get(&self, name: &str) -> Option<&ObjectSpec> {
        match self {
            Objects::Any => None,
            Objects::Named(m) => m.get(name),
        }
    }

    /// The world's object names (none without a world).
    fn names(&self) -> Vec<&str> {
        match self {
            Objects::Any => Vec::new(),
            Objects::Named(m) => m.keys().map(String::as_str).collect(),
        }
    }
}

/// What the compiler knows of the cell a program runs in: its objects, how the monitors
/// read the world, and the wrist sensor's low-pass (which oracle contact forces share).
#[derive(Debug, Clone, Default)]
pub struct Cell {
    pub objects: Objects,
    pub mode: MonitorMode,
    pub wrist_lowpass_hz: Option<f64>,
}

impl Cell {
    /// The world's objects, and those `added` later (by faults), as the model of the cell.
    pub fn of_world<'a>(
        world: &'a WorldSpec,
        added: impl IntoIterator<Item = &'a ObjectSpec>,
        mode: MonitorMode,
    ) -> Cell {
        let objects = world
            .all_objects()
            .chain(added)
            .map(|o| (o.name.clone(), o.clone()))
            .collect();
        Cell {
            objects: Objects::Named(objects),
            mode,
            wrist_lowpass_hz: world.sensor.lowpass_hz,
        }
    }

    /// A cell of unit boxes at the origin with these names, oracle mode: for checking a
    /// program's names when the shapes do not matter.
    pub fn of_names<'a>(names: impl IntoIterator<Item = &'a str>) -> Cell {
        Cell {
            objects: Objects::Named(
                names
                    .into_iter()
                    .map(|n| {
                        (
                            n.to_string(),
                            ObjectSpec::fixed_box(n, [1.0, 1.0, 1.0], [0.0, 0.0, 0.0]),
                        )
                    })
                    .collect(),
            ),
            ..Cell::default()
        }
    }

    /// No world: any name is an object, oracle mode (the scenario, not the program, asks
    /// for sensed monitors), no wrist filter.
    pub fn any() -> Cell {
        Cell {
            objects: Objects::Any,
            ..Cell::default()
        }
    }

    fn names(&self) -> Vec<&str> {
        self.objects.names()
    }
}

/// Whether abstract tasks and conditions (no `control`, no predicate) are refused: a run
/// needs them concrete, a check of what is written does not.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Need {
    Run,
    Check,
}

/// Check a program against the vocabulary in `cell` without running it: every diagnostic
/// [`compile`] gives, and the parallel-axis check of [`crate::conflicts`], except that an
/// abstract task or condition is no error (it can be analysed). With [`Cell::any`] this is
/// the check without a world: object names are not checked.
pub fn check(program: &Program, cell: &Cell) -> Vec<Diagnostic> {
    match compile_for(program, cell, Need::Check) {
        Ok(plans) => crate::conflicts::check(program, &plans),
        Err(diags) => diags,
    }
}

/// Compile every task's control, goal and invariant and every condition for `cell`. Every
/// problem is a diagnostic with its place in the program.
pub fn compile(program: &Program, cell: &Cell) -> Result<Plans, Vec<Diagnostic>> {
    compile_for(program, cell, Need::Run)
}

fn compile_for(program: &Program, cell: &Cell, need: Need) -> Result<Plans, Vec<Diagnostic>> {
    let mut c = Compiler {
        program,
        cell,
        need,
        diags: Vec::new(),
        slots: 0,
        depth: 0,
        channels: Vec::new(),
    };
    let mut tasks = Vec::new();
    for t in &program.tasks {
        let strategy = match &t.kind {
            TaskKind::Primitive(call) => c.strategy(call),
            TaskKind::Composite(_) => None,
            TaskKind::Abstract if need == Need::Check => None,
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
            None if need == Need::Check => CPred::Const(false),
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
        Ok(Plans {
            tasks,
            conditions,
            channels: c.channels,
            mode: cell.mode,
        })
    } else {
        Err(c.diags)
    }
}

struct Compiler<'a> {
    program: &'a Program,
    cell: &'a Cell,
    need: Need,
    diags: Vec<Diagnostic>,
    /// The contact forces the predicates read, each once.
    channels: Vec<Channel>,
    /// State slots handed out in the predicate being compiled.
    slots: usize,
    /// How deep references between predicates go.
    depth: usize,
}

/// "force(...), velocity(...), position(...), offset(...) or hold", for messages.
fn law_list() -> String {
    let laws: Vec<String> = table::LAWS
        .iter()
        .map(|l| {
            if l.bare {
                l.name.to_string()
            } else {
                format!("{}(...)", l.name)
            }
        })
        .collect();
    or_list(&laws)
}

/// A call with no arguments, for a name written alone (`z = hold`, `not contact`).
fn bare_call(name: &Name) -> Call {
    Call {
        name: name.clone(),
        args: Vec::new(),
        span: name.span,
    }
}

/// A `position` law in a frame whose origin is the tool (`tool`, `start`) has no coordinate
/// but the distance from the start: it is measured from the start, as `offset` is.
/// Whether a value is the law `free` (bare or called).
fn is_free(v: &Value) -> bool {
    match v {
        Value::Name(n) => n.text == "free",
        Value::Call(c) => c.name.text == "free",
        _ => false,
    }
}

fn measured_in(law: AxisLaw, frame: &TaskFrame) -> AxisLaw {
    match (law, frame) {
        (
            AxisLaw::Position {
                target,
                gain,
                max_speed,
                ..
            },
            TaskFrame::Tool | TaskFrame::Start,
        ) => AxisLaw::Position {
            target,
            relative: true,
            gain,
            max_speed,
        },
        (law, _) => law,
    }
}

impl Compiler<'_> {
    fn err(&mut self, code: &'static str, span: Span, msg: String) {
        self.diags.push(Diagnostic::error(code, span, msg));
    }

    fn slot(&mut self) -> usize {
        self.slots += 1;
        self.slots - 1
    }

    /// An object of the world (or `any`).
    fn object(&mut self, name: &str, span: Span) -> String {
        if name != "any" && !self.cell.objects.admits(name) {
            let d = Diagnostic::error("E0320", span, format!("unknown object `{name}`"))
                .with_label("no object of this name in the scenario's world");
            let known = self.cell.names();
            let d = did_you_mean(d, name, known.iter().copied())
                .with_note(format!("objects: {}", known.join(", ")));
            self.diags.push(d);
        }
        name.to_string()
    }

    /// The index of a channel, added once.
    fn channel(&mut self, measure: Measure, filter_hz: Option<f64>) -> usize {
        let ch = Channel { measure, filter_hz };
        match self.channels.iter().position(|c| *c == ch) {
            Some(i) => i,
            None => {
                self.channels.push(ch);
                self.channels.len() - 1
            }
        }
    }

    /// In sensed mode, refuses what only the simulator knows (`what`, at `span`), with the
    /// sensed alternative. Returns whether the run may read it.
    fn oracle_allowed(&mut self, span: Span, what: &str, alternative: &str) -> bool {
        if self.cell.mode == MonitorMode::Oracle {
            return true;
        }
        self.diags.push(
            Diagnostic::error(
                "E0360",
                span,
                format!("{what} reads the simulator's truth, which sensed monitors cannot use"),
            )
            .with_label("not computable on a real robot")
            .with_note(format!("sensed alternative: {alternative}")),
        );
        false
    }

    /// The cell model's shape of an object the program named (already checked to exist).
    fn nominal(&self, object: &str) -> Option<Box<ObjectSpec>> {
        self.cell.objects.get(object).cloned().map(Box::new)
    }

    /// What a force predicate's `filter_hz`, `raw` and `dwell` say, with the mode's defaults:
    /// (filter, raw, dwell). In sensed mode `raw` is refused: there is no unfiltered force.
    fn force_options(&mut self, a: &mut Binder<'_>, with_dwell: bool) -> (Option<f64>, bool, f64) {
        let filter_hz = a.number_if_given("filter_hz", &mut self.diags);
        let (raw, raw_span) = a.flag("raw", &mut self.diags);
        if raw && let Some(span) = raw_span {
            self.oracle_allowed(
                span,
                "`raw = true`",
                "none: the wrist sensor's filter is part of what a real robot reads; give `dwell = 0` to count every tick",
            );
        }
        // A value (`contact_force`) has no dwell: only the predicates count ticks.
        let dwell = if with_dwell {
            a.number_if_given("dwell", &mut self.diags)
        } else {
            None
        }
        .unwrap_or(if raw { 0.0 } else { DEFAULT_DWELL_SECS });
        let filter = match self.cell.mode {
            _ if raw => None,
            MonitorMode::Oracle => filter_hz.or(self.cell.wrist_lowpass_hz),
            MonitorMode::Sensed => filter_hz,
        };
        (filter, raw, dwell)
    }

    /// An object parameter, looked up in the world.
    fn object_arg(&mut self, a: &mut Binder<'_>, key: &str) -> Option<String> {
        let (name, span) = a.object(key, &mut self.diags)?;
        Some(self.object(name, span))
    }

    fn strategy(&mut self, call: &Call) -> Option<Strategy> {
        let Some(def) = table::strategy(&call.name.text) else {
            let names = || table::STRATEGIES.iter().map(|d| d.name);
            let d = Diagnostic::error(
                "E0302",
                call.name.span,
                format!("unknown control strategy `{}`", call.name.text),
            )
            .with_note(format!(
                "strategies: {}",
                names().collect::<Vec<_>>().join(", ")
            ));
            self.diags.push(did_you_mean(d, &call.name.text, names()));
            return None;
        };
        if def.id != StrategyId::Comply
            && let Some(arg) = call.args.iter().find(|arg| is_free(&arg.value))
        {
            let axis = arg.key.as_ref().map_or("an axis", |k| k.text.as_str());
            let d = Diagnostic::error(
                "E0319",
                arg.span,
                format!("`{}` has no axis to release: `free` is a law of `comply`'s axes", def.name),
            )
            .with_label(format!("`{axis} = free` given to `{}`", def.name))
            .with_note(format!(
                "`{}` owns its axes as a whole; to let an axis go, write the task with `comply`, e.g. `comply(x = offset(0.1), y = hold, z = hold, rz = free)`",
                def.name
            ));
            self.diags.push(d);
            return None;
        }
        let what = format!("`{}`", def.name);
        let before = self.diags.len();
        let mut a = Binder::new(call, &what, def.params, &mut self.diags);
        let s = match def.id {
            StrategyId::MoveTo | StrategyId::MoveBy => {
                let relative = def.id == StrategyId::MoveBy;
                let v = a.numbers(if relative { "delta" } else { "target" }, &mut self.diags);
                let gain = a.number("gain", &mut self.diags);
                let max_speed = a.number("max_speed", &mut self.diags);
                let frame = self.frame(&mut a);
                if frame != TaskFrame::World && !relative {
                    self.err("E0317", call.span, "`move_to` targets are world coordinates; use `move_by` for moves in another frame".into());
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
                Strategy::Cartesian {
                    frame,
                    axes,
                    held_if_able: [false, false, false, true, true, true],
                }
            }
            StrategyId::Comply => {
                let frame = self.frame(&mut a);
                let mut axes: [Option<AxisLaw>; 6] = Default::default();
                for (i, axis) in AXIS_NAMES.iter().enumerate() {
                    if let Some(arg) = a.arg(axis) {
                        axes[i] = self
                            .axis_law(&arg.value, axis, i >= 3)
                            .map(|law| measured_in(law, &frame));
                    }
                }
                if AXIS_NAMES.iter().all(|axis| a.arg(axis).is_none()) {
                    self.err(
                        "E0315",
                        call.span,
                        "`comply` needs at least one axis, e.g. `comply(z = force(-10))`".into(),
                    );
                }
                Strategy::Cartesian {
                    frame,
                    axes,
                    held_if_able: [false; 6],
                }
            }
            StrategyId::Hold => Strategy::Cartesian {
                frame: TaskFrame::World,
                axes: std::array::from_fn(|_| Some(AxisLaw::Hold)),
                held_if_able: [true; 6],
            },
            StrategyId::JointMove => Strategy::Joint {
                target: a.numbers("target", &mut self.diags),
                speed: a.number("speed", &mut self.diags),
                gain: a.number("gain", &mut self.diags),
            },
            StrategyId::Gripper => Strategy::Gripper {
                width_m: a.number("width", &mut self.diags),
                force_n: a.number("force", &mut self.diags),
            },
        };
        a.finish(&mut self.diags);
        (self.diags.len() == before).then_some(s)
    }

    /// The `frame` argument: a frame of the table or an object of the world.
    fn frame(&mut self, a: &mut Binder<'_>) -> TaskFrame {
        let Some((name, span)) = a.frame(&mut self.diags) else {
            return TaskFrame::World;
        };
        match table::frame(name).map(|f| f.id) {
            Some(FrameId::World) => TaskFrame::World,
            Some(FrameId::Tool) => TaskFrame::Tool,
            Some(FrameId::Start) => TaskFrame::Start,
            Some(FrameId::Object) | None if self.cell.objects.admits(name) => {
                TaskFrame::Object(name.to_string())
            }
            Some(FrameId::Object) | None => {
                let names: Vec<&str> = table::FRAMES
                    .iter()
                    .filter(|f| f.id != FrameId::Object)
                    .map(|f| f.name)
                    .chain(self.cell.names())
                    .collect();
                let d = Diagnostic::error("E0317", span, format!("unknown frame `{name}`"))
                    .with_label("neither a frame nor an object of the scenario's world")
                    .with_note(format!("`frame` must be {}", frame_list()));
                let d = d.with_note(format!("objects: {}", self.cell.names().join(", ")));
                self.diags.push(did_you_mean(d, name, names));
                TaskFrame::World
            }
        }
    }

    /// The law of one axis; `rotation` for rx, ry, rz, whose parameters have units (and
    /// defaults) of their own.
    fn axis_law(&mut self, v: &Value, axis: &str, rotation: bool) -> Option<AxisLaw> {
        let call = match v {
            Value::Number(n, span) => {
                // A bare number is `velocity(n)`: on a rotation axis it has the same bounds.
                let def = table::law("velocity").expect("`velocity` is in the table");
                let params = if rotation { def.rotation } else { def.params };
                let call = Call {
                    name: Name {
                        text: def.name.to_string(),
                        span: *span,
                    },
                    args: vec![taskgram_language::ast::Arg {
                        key: None,
                        value: Value::Number(*n, *span),
                        span: *span,
                    }],
                    span: *span,
                };
                let what = format!("the `{axis}` law");
                let mut a = Binder::new(&call, &what, params, &mut self.diags);
                let v = a.number("v", &mut self.diags);
                a.finish(&mut self.diags);
                return Some(AxisLaw::Velocity(v));
            }
            Value::Call(c) => c.clone(),
            Value::Name(n) if table::law(&n.text).is_some_and(|d| d.bare) => bare_call(n),
            other => {
                let s = other.span();
                self.err("E0303", s, format!("`{axis}` needs a law: {}", law_list()));
                return None;
            }
        };
        let Some(def) = table::law(&call.name.text) else {
            let d = Diagnostic::error(
                "E0303",
                call.name.span,
                format!("unknown axis law `{}`; use {}", call.name.text, law_list()),
            );
            self.diags.push(did_you_mean(
                d,
                &call.name.text,
                table::LAWS.iter().map(|l| l.name),
            ));
            return None;
        };
        Some(self.law(&call, def, axis, rotation))
    }

    fn law(&mut self, call: &Call, def: &'static LawDef, axis: &str, rotation: bool) -> AxisLaw {
        let what = format!("the `{axis}` law");
        let params = if rotation { def.rotation } else { def.params };
        let mut a = Binder::new(call, &what, params, &mut self.diags);
        let law = match def.id {
            LawId::Hold => AxisLaw::Hold,
            LawId::Free => AxisLaw::Free,
            LawId::Velocity => AxisLaw::Velocity(a.number("v", &mut self.diags)),
            LawId::Position | LawId::Offset => AxisLaw::Position {
                target: a.number("target", &mut self.diags),
                relative: def.id == LawId::Offset,
                gain: a.number("gain", &mut self.diags),
                max_speed: a.number("max_speed", &mut self.diags),
            },
            LawId::Force => AxisLaw::Force {
                set: a.number("set", &mut self.diags),
                q: a.number("q", &mut self.diags),
                k: a.number("k", &mut self.diags),
                offset: a.number("offset", &mut self.diags),
                max_speed: a.number("max_speed", &mut self.diags),
            },
            // `f − set = K·Δr − B·v` is `v = (1/B)(K·Δr − (f − set))`.
            LawId::Impedance => {
                let k = a.number("stiffness", &mut self.diags);
                let damping = a.number("damping", &mut self.diags);
                AxisLaw::Force {
                    set: a.number("set", &mut self.diags),
                    q: 1.0 / damping,
                    k,
                    offset: a.number("offset", &mut self.diags),
                    max_speed: a.number("max_speed", &mut self.diags),
                }
            }
        };
        a.finish(&mut self.diags);
        law
    }

    fn expr(&mut self, v: &Value) -> Expr {
        match v {
            Value::Number(n, _) => Expr::Const(*n),
            Value::Neg(a, _) => Expr::Neg(Box::new(self.expr(a))),
            Value::Binary { op, lhs, rhs, .. } => {
                Expr::Arith(*op, Box::new(self.expr(lhs)), Box::new(self.expr(rhs)))
            }
            Value::Name(n) => match table::signal(&n.text) {
                Some(s) => Expr::Signal(s.signal),
                None => {
                    let names = || table::SIGNALS.iter().map(|s| s.name);
                    let mut d =
                        Diagnostic::error("E0330", n.span, format!("unknown signal `{}`", n.text))
                            .with_note(format!(
                                "signals: {}",
                                names().collect::<Vec<_>>().join(", ")
                            ));
                    if self.cell.objects.get(&n.text).is_some() {
                        d = d.with_note(format!(
                            "`{0}` is an object: name one of its signals, as in `{0}.z`",
                            n.text
                        ));
                    }
                    self.diags.push(did_you_mean(d, &n.text, names()));
                    Expr::Const(0.0)
                }
            },
            Value::Field {
                object,
                field,
                span,
            } => self.object_signal(object, field, *span),
            Value::Call(c) => self.function(c),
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

    /// `OBJ.FIELD`: a signal of a named object.
    fn object_signal(&mut self, object: &Name, field: &Name, span: Span) -> Expr {
        let obj = self.object(&object.text, object.span);
        let Some(def) = table::object_signal(&field.text) else {
            let fields = || {
                table::SIGNALS
                    .iter()
                    .filter_map(|d| d.name.strip_prefix("OBJ."))
            };
            let d = Diagnostic::error(
                "E0323",
                field.span,
                format!("`{}` is not a signal of an object", field.text),
            )
            .with_note(format!(
                "an object's signals: {}",
                fields()
                    .map(|f| format!("`{}.{f}`", object.text))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            self.diags.push(did_you_mean(d, &field.text, fields()));
            return Expr::Const(0.0);
        };
        if let Knowledge::Oracle { alternative } = def.knowledge {
            self.oracle_allowed(
                span,
                &format!("`{}.{}`", object.text, field.text),
                alternative,
            );
        }
        match def.signal {
            Signal::Object(signal) => Expr::Object {
                object: obj,
                signal,
            },
            // The table's `OBJ.` rows are all object signals (a test of the table checks it).
            _ => Expr::Const(0.0),
        }
    }

    fn function(&mut self, c: &Call) -> Expr {
        let Some(def) = table::function(&c.name.text) else {
            let usage: Vec<String> = table::FUNCTIONS
                .iter()
                .map(|f| {
                    let params: Vec<&str> = f
                        .params
                        .iter()
                        .filter(|p| p.default == table::ParamDefault::Required)
                        .map(|p| match p.kind {
                            table::ParamKind::Object => "OBJ",
                            _ => "...",
                        })
                        .collect();
                    format!("{}({})", f.name, params.join(", "))
                })
                .collect();
            self.err(
                "E0331",
                c.name.span,
                format!(
                    "unknown function `{}`; use {}",
                    c.name.text,
                    or_list(&usage)
                ),
            );
            return Expr::Const(0.0);
        };
        match def.id {
            // One value, by position: `abs(fx)`, `start(z)`.
            FunctionId::Abs | FunctionId::Start => match c.args.as_slice() {
                [a] if a.key.is_none() => {
                    let inner = Box::new(self.expr(&a.value));
                    if def.id == FunctionId::Abs {
                        Expr::Abs(inner)
                    } else {
                        Expr::Start {
                            expr: inner,
                            slot: self.slot(),
                        }
                    }
                }
                _ => {
                    self.err(
                        "E0312",
                        c.span,
                        format!("`{}` takes one argument", def.name),
                    );
                    Expr::Const(0.0)
                }
            },
            FunctionId::Distance => {
                let what = format!("`{}`", def.name);
                let mut a = Binder::new(c, &what, def.params, &mut self.diags);
                let obj = self.object_arg(&mut a, "object").unwrap_or_default();
                a.finish(&mut self.diags);
                if let Knowledge::Oracle { alternative } = def.knowledge {
                    self.oracle_allowed(c.span, &format!("`{}`", def.name), alternative);
                }
                Expr::Distance(obj)
            }
            FunctionId::ContactForce => {
                let what = format!("`{}`", def.name);
                let mut a = Binder::new(c, &what, def.params, &mut self.diags);
                let obj = self.object_arg(&mut a, "object").unwrap_or_default();
                let (filter, raw, _) = self.force_options(&mut a, false);
                a.finish(&mut self.diags);
                let measure = match self.cell.mode {
                    MonitorMode::Oracle => Measure::Contact {
                        subject: Body::Tool,
                        object: Some(obj.clone()),
                    },
                    MonitorMode::Sensed => Measure::Wrist {
                        object: self.nominal(&obj),
                    },
                };
                Expr::ContactForce {
                    channel: self.channel(measure, filter),
                    raw,
                }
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
            Pred::Compare { lhs, op, rhs, .. } => {
                // The side that is not a number is what the comparison reads.
                let read = if matches!(lhs, Value::Number(..)) {
                    rhs
                } else {
                    lhs
                };
                CPred::Cmp {
                    lhs: self.expr(lhs),
                    op: *op,
                    rhs: self.expr(rhs),
                    leaf: Leaf {
                        text: p.to_string(),
                        reads: Some((read.to_string(), unit_of(read))),
                    },
                }
            }
            // `E against OBJ(force, dwell)`: the object after the name, the rest in parentheses.
            Pred::Against {
                subject,
                object,
                args,
                span,
            } => {
                let def = table::predicate("against").expect("`against` is in the table");
                let subject_body = if matches!(subject.text.as_str(), "E" | "tool") {
                    Some(Body::Tool)
                } else if self.cell.objects.admits(&subject.text) {
                    Some(Body::Object(subject.text.clone()))
                } else {
                    let known = self.cell.names();
                    let d = Diagnostic::error(
                        "E0321",
                        subject.span,
                        format!(
                            "`{}` cannot be against anything: it is neither the end effector nor an object",
                            subject.text
                        ),
                    )
                    .with_note("the subject is the end effector, `E`, or an object of the world (a held peg: `peg against hole_base`)");
                    self.diags.push(did_you_mean(d, &subject.text, known));
                    None
                };
                let call = Call {
                    name: subject.clone(),
                    args: args.clone(),
                    span: *span,
                };
                let what = format!("`{}`", def.name);
                let mut a = Binder::new(&call, &what, &def.params[1..], &mut self.diags);
                let target = self.object(&object.text, object.span);
                let leaf = Leaf {
                    text: p.to_string(),
                    reads: Some(("force".into(), "N")),
                };
                let p = match subject_body {
                    Some(Body::Object(s)) => {
                        self.object_pair(&s, &target, subject.span.to(object.span));
                        self.oracle_allowed(
                            *span,
                            &format!("`{s} against {target}`"),
                            &oracle_alternative(table::OBJECT_CONTACTS, &target),
                        );
                        self.force(&mut a, Body::Object(s), Some(target), Some(1.0), leaf)
                    }
                    _ => self.force(&mut a, Body::Tool, Some(target), Some(1.0), leaf),
                };
                a.finish(&mut self.diags);
                p
            }
            Pred::Call(c) => self.pred_call(c, p),
            Pred::Ref(n) => self.reference(&n.text, n.span),
        };
        self.depth -= 1;
        out
    }

    /// `OBJ against OBJ2`, `contact(OBJ, OBJ2)`: two different objects.
    fn object_pair(&mut self, a: &str, b: &str, place: Span) {
        if a == b {
            self.diags.push(
                Diagnostic::error(
                    "E0322",
                    place,
                    format!("`{a}` cannot touch itself"),
                )
                .with_label("the same object on both sides")
                .with_note(format!(
                    "name what `{a}` touches, as in `{a} against hole_base`, or the tool: `E against {a}`"
                )),
            );
        }
    }

    /// A force predicate (`against`, `contact`) on a channel between `subject` and `object`:
    /// its threshold (`force`, or `default_n` when not given), dwell, filter and `raw`, as the
    /// mode measures them.
    fn force(
        &mut self,
        a: &mut Binder<'_>,
        subject: Body,
        object: Option<String>,
        default_n: Option<f64>,
        leaf: Leaf,
    ) -> CPred {
        let given = a.number_if_given("force", &mut self.diags);
        let (filter, raw, dwell) = self.force_options(a, true);
        let (measure, floor) = match (self.cell.mode, &subject) {
            (MonitorMode::Sensed, Body::Tool) => (
                Measure::Wrist {
                    object: object.as_deref().and_then(|o| self.nominal(o)),
                },
                SENSED_CONTACT_FLOOR_N,
            ),
            _ => (Measure::Contact { subject, object }, 0.0),
        };
        CPred::Force {
            channel: self.channel(measure, filter),
            min_force_n: given.or(default_n).unwrap_or(floor),
            dwell_secs: dwell,
            raw,
            slot: self.slot(),
            leaf,
        }
    }

    fn reference(&mut self, name: &str, span: Span) -> CPred {
        let program = self.program;
        if let Some(c) = program.conditions.iter().find(|c| c.name == name) {
            return match &c.pred {
                Some(p) => self.pred(p),
                None if self.need == Need::Check => CPred::Const(false),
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
        if let Some(def) = table::predicate(name).filter(|d| d.bare) {
            let call = bare_call(&Name {
                text: name.to_string(),
                span,
            });
            return self.predicate(&call, def, name.to_string());
        }
        let mut d = Diagnostic::error("E0332", span, format!("unknown predicate `{name}`"))
            .with_label("not a condition, `G_t`/`I_t`, or a predicate of the vocabulary");
        if table::signal(name).is_some() {
            d = d.with_note(format!(
                "`{name}` is a signal: compare it, as in `{name} > 5`"
            ));
        }
        self.diags.push(d);
        CPred::Const(false)
    }

    fn pred_call(&mut self, c: &Call, p: &Pred) -> CPred {
        match table::predicate(&c.name.text) {
            Some(def) => self.predicate(c, def, p.to_string()),
            None => {
                let names = || table::PREDICATES.iter().map(|d| d.name);
                let d = Diagnostic::error(
                    "E0333",
                    c.name.span,
                    format!("unknown predicate `{}`", c.name.text),
                )
                .with_note(format!(
                    "predicates: {}, comparisons such as `abs(fx) < 5`, `E against OBJ`",
                    names().collect::<Vec<_>>().join(", ")
                ));
                self.diags.push(did_you_mean(d, &c.name.text, names()));
                CPred::Const(false)
            }
        }
    }

    /// `at(target, rpy, tol, angle_tol)`: a position, an orientation or both, and no
    /// tolerance for a part not given.
    fn at(&mut self, a: &mut Binder<'_>, c: &Call, text: String) -> CPred {
        let part = |a: &mut Binder<'_>, key: &str, diags: &mut Vec<Diagnostic>| {
            a.arg(key).is_some().then(|| {
                let v = a.numbers(key, diags);
                [v[0], v[1], v[2]]
            })
        };
        let target = part(a, "target", &mut self.diags);
        let rpy = part(a, "rpy", &mut self.diags);
        if target.is_none() && rpy.is_none() {
            self.diags.push(
                Diagnostic::error("E0315", c.span, "`at` needs `target`, `rpy` or both")
                    .with_note("e.g. `at(target = [0.5, 0.1, 0.05])`, `at(rpy = [3.1416, 0, 0], angle_tol = 0.005)`"),
            );
        }
        for (tol, of) in [("tol", "target"), ("angle_tol", "rpy")] {
            if let Some(arg) = a.arg(tol)
                && a.arg(of).is_none()
            {
                self.diags.push(
                    Diagnostic::error(
                        "E0318",
                        arg.span,
                        format!("`{tol}` of `at` without `{of}`: there is nothing for it to bound"),
                    )
                    .with_note(format!("give `{of}` too, or leave `{tol}` out")),
                );
            }
        }
        // What the leaf reads: the distance or the angle, whichever part is given; with both
        // the two are in different units, and the leaf reports only its truth and margin.
        let reads = match (target, rpy) {
            (Some(_), None) => Some(("distance".to_string(), "m")),
            (None, Some(_)) => Some(("angle".to_string(), "rad")),
            _ => None,
        };
        CPred::At {
            target,
            tol_m: a.number("tol", &mut self.diags),
            rpy,
            angle_tol_rad: a.number("angle_tol", &mut self.diags),
            leaf: Leaf { text, reads },
        }
    }

    /// A predicate of the table, called by its name or an alias; `text` is how the program
    /// wrote it.
    fn predicate(&mut self, c: &Call, def: &'static PredicateDef, text: String) -> CPred {
        let what = format!("`{}`", c.name.text);
        let mut a = Binder::new(c, &what, def.params, &mut self.diags);
        let leaf = |reads: Option<(&str, &'static str)>| Leaf {
            text: text.clone(),
            reads: reads.map(|(q, u)| (q.to_string(), u)),
        };
        let p = match def.id {
            PredicateId::At => self.at(&mut a, c, text.clone()),
            PredicateId::Contact => {
                let object = self.object_arg(&mut a, "object").filter(|o| o != "any");
                let other = self.object_arg(&mut a, "other");
                let leaf = leaf(Some(("force", "N")));
                match (object, other) {
                    (Some(o), Some(other)) => {
                        self.object_pair(&o, &other, c.span);
                        self.oracle_allowed(
                            c.span,
                            &format!("`contact({o}, {other})`"),
                            &oracle_alternative(table::OBJECT_CONTACTS, &other),
                        );
                        let other = (other != "any").then_some(other);
                        self.force(&mut a, Body::Object(o), other, None, leaf)
                    }
                    (None, Some(_)) => {
                        self.err(
                            "E0322",
                            c.span,
                            "`contact(any, OBJ)`: name the object that touches, as in `contact(peg, hole_base)`".into(),
                        );
                        CPred::Const(false)
                    }
                    (object, None) => self.force(&mut a, Body::Tool, object, None, leaf),
                }
            }
            PredicateId::PathClear => {
                let object = self.object_arg(&mut a, "object").unwrap_or_default();
                if let Knowledge::Oracle { alternative } = def.knowledge {
                    self.oracle_allowed(c.span, &format!("`{}`", def.name), alternative);
                }
                CPred::PathClear {
                    object,
                    leaf: leaf(None),
                }
            }
            PredicateId::Holding => {
                let object = self.object_arg(&mut a, "object").unwrap_or_default();
                let min_force_n = a.number("force", &mut self.diags);
                let max_slip_m = a.number("slip", &mut self.diags);
                let width_tol_m = a.number("width_tol", &mut self.diags);
                match (self.cell.mode, self.nominal(&object)) {
                    (MonitorMode::Sensed, Some(spec)) => CPred::GripSensed {
                        object: spec,
                        width_tol_m,
                        min_force_n,
                        leaf: leaf(Some(("gripper_force", "N"))),
                    },
                    _ => CPred::Holding {
                        object,
                        min_force_n,
                        max_slip_m,
                        slot: self.slot(),
                        leaf: leaf(Some(("weakest finger force", "N"))),
                    },
                }
            }
            PredicateId::Against => {
                let object = self.object_arg(&mut a, "object").unwrap_or_default();
                self.force(
                    &mut a,
                    Body::Tool,
                    Some(object),
                    Some(1.0),
                    leaf(Some(("force", "N"))),
                )
            }
        };
        a.finish(&mut self.diags);
        p
    }
}

/// A row's sensed alternative, with `OBJ` replaced by the object the program named.
fn oracle_alternative(k: Knowledge, object: &str) -> String {
    match k {
        Knowledge::Oracle { alternative } => alternative.replace("OBJ", object),
        Knowledge::SensedForm(s) => s.replace("OBJ", object),
        Knowledge::Sensed => String::new(),
    }
}

/// The unit of a value as far as the table says it: a signal's, a function's (or its
/// argument's), kept by `abs`, negation, sums and products with a number.
fn unit_of(v: &Value) -> &'static str {
    match v {
        Value::Name(n) => table::signal(&n.text).map_or("", |s| s.unit),
        Value::Field { field, .. } => table::object_signal(&field.text).map_or("", |s| s.unit),
        Value::Call(c) => match table::function(&c.name.text) {
            Some(f) if !f.unit.is_empty() => f.unit,
            Some(_) => c.args.first().map_or("", |a| unit_of(&a.value)),
            None => "",
        },
        Value::Neg(a, _) => unit_of(a),
        Value::Binary { op, lhs, rhs, .. } => {
            let (l, r) = (unit_of(lhs), unit_of(rhs));
            match op {
                ArithOp::Add | ArithOp::Sub => {
                    if l.is_empty() {
                        r
                    } else {
                        l
                    }
                }
                ArithOp::Mul | ArithOp::Div => match (&**lhs, &**rhs) {
                    (_, Value::Number(..)) => l,
                    (Value::Number(..), _) if *op == ArithOp::Mul => r,
                    _ => "",
                },
            }
        }
        _ => "",
    }
}
