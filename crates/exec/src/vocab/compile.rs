//! The compiler: each task's `control` into a [`Strategy`], its `goal` and
//! `invariant` and every condition into [`CPred`]s. Names are looked up in the
//! table ([`super::table`]), arguments bound by [`super::bind`], objects checked
//! against the world.

use super::bind::{Binder, did_you_mean, frame_list, or_list};
use super::ir::{AXIS_NAMES, AxisLaw, CPred, Expr, Plans, Strategy, TaskFrame, TaskPlan};
use super::table::{
    self, FrameId, FunctionId, LawDef, LawId, PredicateDef, PredicateId, StrategyId,
};
use std::collections::BTreeSet;
use taskgram_language::ast::{Call, Name, Pred, Value};
use taskgram_language::{Diagnostic, Program, Span, TaskKind};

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
        if name != "any" && !self.objects.contains(name) {
            let d = Diagnostic::error("E0320", span, format!("unknown object `{name}`"))
                .with_label("no object of this name in the scenario's world");
            let known: Vec<&str> = self.objects.iter().map(String::as_str).collect();
            let d = did_you_mean(d, name, known.iter().copied())
                .with_note(format!("objects: {}", known.join(", ")));
            self.diags.push(d);
        }
        name.to_string()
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
                Strategy::Cartesian { frame, axes }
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
                Strategy::Cartesian { frame, axes }
            }
            StrategyId::Hold => Strategy::Cartesian {
                frame: TaskFrame::World,
                axes: std::array::from_fn(|_| Some(AxisLaw::Hold)),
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
            Some(FrameId::Object) | None if self.objects.contains(name) => {
                TaskFrame::Object(name.to_string())
            }
            Some(FrameId::Object) | None => {
                let names: Vec<&str> = table::FRAMES
                    .iter()
                    .filter(|f| f.id != FrameId::Object)
                    .map(|f| f.name)
                    .chain(self.objects.iter().map(String::as_str))
                    .collect();
                let d = Diagnostic::error("E0317", span, format!("unknown frame `{name}`"))
                    .with_label("neither a frame nor an object of the scenario's world")
                    .with_note(format!("`frame` must be {}", frame_list()));
                let objects: Vec<&str> = self.objects.iter().map(String::as_str).collect();
                let d = d.with_note(format!("objects: {}", objects.join(", ")));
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
            Value::Name(n) => match table::signal(&n.text) {
                Some(s) => Expr::Signal(s.signal),
                None => {
                    let names = || table::SIGNALS.iter().map(|s| s.name);
                    let d =
                        Diagnostic::error("E0330", n.span, format!("unknown signal `{}`", n.text))
                            .with_note(format!(
                                "signals: {}",
                                names().collect::<Vec<_>>().join(", ")
                            ));
                    self.diags.push(did_you_mean(d, &n.text, names()));
                    Expr::Const(0.0)
                }
            },
            Value::Call(c) => {
                let Some(def) = table::function(&c.name.text) else {
                    let usage: Vec<String> = table::FUNCTIONS
                        .iter()
                        .map(|f| {
                            let params: Vec<&str> = f
                                .params
                                .iter()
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
                    // One value, by position: `abs(fx)`.
                    FunctionId::Abs => match c.args.as_slice() {
                        [a] if a.key.is_none() => Expr::Abs(Box::new(self.expr(&a.value))),
                        _ => {
                            self.err(
                                "E0312",
                                c.span,
                                format!("`{}` takes one argument", def.name),
                            );
                            Expr::Const(0.0)
                        }
                    },
                    FunctionId::Distance | FunctionId::ContactForce => {
                        let what = format!("`{}`", def.name);
                        let mut a = Binder::new(c, &what, def.params, &mut self.diags);
                        let obj = self.object_arg(&mut a, "object").unwrap_or_default();
                        a.finish(&mut self.diags);
                        if def.id == FunctionId::Distance {
                            Expr::Distance(obj)
                        } else {
                            Expr::ContactForce(obj)
                        }
                    }
                }
            }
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
            // `E against OBJ(force, dwell)`: the object after the name, the rest in parentheses.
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
                let def = table::predicate("against").expect("`against` is in the table");
                let call = Call {
                    name: subject.clone(),
                    args: args.clone(),
                    span: *span,
                };
                let what = format!("`{}`", def.name);
                let mut a = Binder::new(&call, &what, &def.params[1..], &mut self.diags);
                let object = self.object(&object.text, object.span);
                let p = self.against(&mut a, object);
                a.finish(&mut self.diags);
                p
            }
            Pred::Call(c) => self.pred_call(c),
            Pred::Ref(n) => self.reference(&n.text, n.span),
        };
        self.depth -= 1;
        out
    }

    /// `against`'s threshold and dwell, once the object is known (written either way).
    fn against(&mut self, a: &mut Binder<'_>, object: String) -> CPred {
        CPred::Against {
            object,
            min_force_n: a.number("force", &mut self.diags),
            dwell_secs: a.number("dwell", &mut self.diags),
            slot: self.slot(),
        }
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
        if let Some(def) = table::predicate(name).filter(|d| d.bare) {
            let call = bare_call(&Name {
                text: name.to_string(),
                span,
            });
            return self.predicate(&call, def);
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

    fn pred_call(&mut self, c: &Call) -> CPred {
        match table::predicate(&c.name.text) {
            Some(def) => self.predicate(c, def),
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
    fn at(&mut self, a: &mut Binder<'_>, c: &Call) -> CPred {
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
        CPred::At {
            target,
            tol_m: a.number("tol", &mut self.diags),
            rpy,
            angle_tol_rad: a.number("angle_tol", &mut self.diags),
        }
    }

    /// A predicate of the table, called by its name or an alias.
    fn predicate(&mut self, c: &Call, def: &'static PredicateDef) -> CPred {
        let what = format!("`{}`", c.name.text);
        let mut a = Binder::new(c, &what, def.params, &mut self.diags);
        let p = match def.id {
            PredicateId::At => self.at(&mut a, c),
            PredicateId::Contact => CPred::Contact {
                object: self.object_arg(&mut a, "object").filter(|o| o != "any"),
            },
            PredicateId::PathClear => CPred::PathClear {
                object: self.object_arg(&mut a, "object").unwrap_or_default(),
            },
            PredicateId::Holding => CPred::Holding {
                object: self.object_arg(&mut a, "object").unwrap_or_default(),
                min_force_n: a.number("force", &mut self.diags),
                max_slip_m: a.number("slip", &mut self.diags),
                slot: self.slot(),
            },
            PredicateId::Against => {
                let object = self.object_arg(&mut a, "object").unwrap_or_default();
                self.against(&mut a, object)
            }
        };
        a.finish(&mut self.diags);
        p
    }
}
