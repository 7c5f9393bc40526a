//! The compiler: each task's `control` into a [`Strategy`], its `goal` and
//! `invariant` and every condition into [`CPred`]s. Names are looked up in the
//! table ([`super::table`]), arguments bound by [`super::bind`], objects checked
//! against the cell. In sensed mode the predicates that have a sensed form compile to
//! it and those that read only the simulator's truth are refused.
//!
//! This room holds the cell, the driver and the compiler's shared state; the strategies
//! and their laws are compiled in `compile/control.rs`, expressions in `compile/expr.rs`,
//! predicates in `compile/pred.rs`.

mod control;
mod expr;
mod pred;

use super::bind::{Binder, did_you_mean};
use super::ir::{CPred, Channel, Measure, MonitorMode, Plans, TaskPlan};
use super::table::DEFAULT_DWELL_SECS;
use std::collections::BTreeMap;
use taskgram_language::ast::{Call, Name};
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

/// A call with no arguments, for a name written alone (`z = hold`, `not contact`).
fn bare_call(name: &Name) -> Call {
    Call {
        name: name.clone(),
        args: Vec::new(),
        span: name.span,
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
}
