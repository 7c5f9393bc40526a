//! What a program's goals, invariants and conditions read, found in its syntax alone (no
//! world needed): every use of a predicate, function or signal of the vocabulary with its
//! place, whether a real robot could compute it ([`Knowledge`]) and what it speaks of
//! ([`Scope`]). `taskgram analyse` lists the uses, and checks each task's declared level
//! against them as the paper's Section 3.5 describes: an immediate task speaks of the tool
//! and the world, a tactical task of a held object and its environment, a strategic task of
//! objects alone.

use super::table::{self, FunctionId, Knowledge, OBJECT_CONTACTS as OBJECTS_ORACLE, PredicateId};
use taskgram_language::ast::{Level, Pred, Value};
use taskgram_language::{Diagnostic, Program, Span};

/// What a predicate or signal speaks of, for the level check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Scope {
    /// The tool (end effector) and the world: wrist forces, the tool's pose, `E against OBJ`.
    Tool,
    /// The hand and what it holds: `holding`, the gripper's width and force.
    Hand,
    /// Objects and their environment: `peg against hole_base`, `peg.z`.
    Objects,
    /// Nothing in particular: time, numbers.
    Neutral,
}

impl Scope {
    fn describe(self) -> &'static str {
        match self {
            Scope::Tool => "the tool",
            Scope::Hand => "the hand",
            Scope::Objects => "objects",
            Scope::Neutral => "nothing in particular",
        }
    }
}

/// One use of the vocabulary in a program.
#[derive(Debug, Clone, PartialEq)]
pub struct Use {
    /// The row's name as the table has it: `against`, `contact`, `fz`, `OBJ.z`, `start`.
    pub name: &'static str,
    /// How the program wrote it: `peg against hole_base`, `peg.z`.
    pub written: String,
    pub knowledge: Knowledge,
    pub scope: Scope,
    pub span: Span,
    /// The task (or condition) whose field holds it, and the field: `goal`, `invariant`,
    /// `condition`.
    pub owner: String,
    pub field: &'static str,
}

/// Every use of the vocabulary in the program's goals, invariants and conditions, in the
/// order they are written (a task's goal, then its invariant; then the conditions). A
/// reference to a condition or to `G_t`/`I_t` is not followed: the uses are listed where
/// they are written.
pub fn uses(program: &Program) -> Vec<Use> {
    let mut out = Vec::new();
    for t in &program.tasks {
        for (field, pred) in [("goal", &t.goal), ("invariant", &t.invariant)] {
            if let Some(p) = pred {
                let mut w = Walker {
                    owner: &t.name,
                    field,
                    out: &mut out,
                };
                w.pred(p);
            }
        }
    }
    for c in &program.conditions {
        if let Some(p) = &c.pred {
            Walker {
                owner: &c.name,
                field: "condition",
                out: &mut out,
            }
            .pred(p);
        }
    }
    out
}

/// The level check: for each task whose level is written, a warning at every use (once per
/// name) that speaks of something its level does not. Invariants of composites are
/// inherited downward regardless; this only says what a task's own predicates speak of.
pub fn level_warnings(program: &Program) -> Vec<Diagnostic> {
    let all = uses(program);
    let mut out = Vec::new();
    for t in program.tasks.iter().filter(|t| t.level_explicit) {
        let mut warned: Vec<&str> = Vec::new();
        for u in all
            .iter()
            .filter(|u| u.owner == t.name && u.field != "condition")
        {
            let (fits, should) = match t.level {
                Level::Immediate => (
                    u.scope != Scope::Objects,
                    "an immediate task speaks of the tool and the world: make the task tactical, or say it of the tool (`E against OBJ`, `z`)",
                ),
                Level::Tactical => (
                    u.scope != Scope::Tool,
                    "a tactical task speaks of the held object and its environment: say it of the object (`peg against hole_base`, `peg.z`), or make the task immediate",
                ),
                Level::Strategic => (
                    matches!(u.scope, Scope::Objects | Scope::Neutral),
                    "a strategic task speaks of objects alone, whatever holds them: `peg against hole_base`, `peg.z`",
                ),
            };
            if fits || warned.contains(&u.name) {
                continue;
            }
            warned.push(u.name);
            out.push(
                Diagnostic::warning(
                    "W0360",
                    u.span,
                    format!(
                        "task `{}` is {}, but its {} `{}` speaks of {}",
                        t.name,
                        t.level.as_str(),
                        u.field,
                        u.written,
                        u.scope.describe()
                    ),
                )
                .with_label(format!("speaks of {}", u.scope.describe()))
                .with_note(format!("{should} (paper, Section 3.5)")),
            );
        }
    }
    out
}

struct Walker<'a> {
    owner: &'a str,
    field: &'static str,
    out: &'a mut Vec<Use>,
}

impl Walker<'_> {
    fn push(&mut self, name: &'static str, written: String, k: Knowledge, s: Scope, span: Span) {
        self.out.push(Use {
            name,
            written,
            knowledge: k,
            scope: s,
            span,
            owner: self.owner.to_string(),
            field: self.field,
        });
    }

    fn pred(&mut self, p: &Pred) {
        match p {
            Pred::Const(..) => {}
            Pred::Not(a, _) => self.pred(a),
            Pred::And(a, b, _) | Pred::Or(a, b, _) => {
                self.pred(a);
                self.pred(b);
            }
            Pred::Compare { lhs, rhs, .. } => {
                self.value(lhs);
                self.value(rhs);
            }
            Pred::Against { subject, span, .. } => {
                if let Some(def) = table::predicate("against") {
                    let of_tool = matches!(subject.text.as_str(), "E" | "tool");
                    let (k, s) = if of_tool {
                        (def.knowledge, Scope::Tool)
                    } else {
                        (OBJECTS_ORACLE, Scope::Objects)
                    };
                    self.push(def.name, p.to_string(), k, s, *span);
                }
            }
            Pred::Call(c) => {
                if let Some(def) = table::predicate(&c.name.text) {
                    let (k, s) = match def.id {
                        PredicateId::At | PredicateId::PathClear => (def.knowledge, Scope::Tool),
                        PredicateId::Against => (def.knowledge, Scope::Tool),
                        PredicateId::Holding => (def.knowledge, Scope::Hand),
                        // `contact(OBJ, OBJ2)`: two objects.
                        PredicateId::Contact if c.args.len() >= 2 && c.args[1].key.is_none() => {
                            (OBJECTS_ORACLE, Scope::Objects)
                        }
                        PredicateId::Contact
                            if c.args
                                .iter()
                                .any(|a| a.key.as_ref().is_some_and(|k| k.text == "other")) =>
                        {
                            (OBJECTS_ORACLE, Scope::Objects)
                        }
                        PredicateId::Contact => (def.knowledge, Scope::Tool),
                    };
                    self.push(def.name, p.to_string(), k, s, c.span);
                }
                for a in &c.args {
                    self.value(&a.value);
                }
            }
            Pred::Ref(n) => {
                if let Some(def) = table::predicate(&n.text).filter(|d| d.bare) {
                    self.push(def.name, n.text.clone(), def.knowledge, Scope::Tool, n.span);
                }
            }
        }
    }

    fn value(&mut self, v: &Value) {
        match v {
            Value::Name(n) => {
                if let Some(def) = table::signal(&n.text) {
                    self.push(
                        def.name,
                        n.text.clone(),
                        def.knowledge,
                        scope_of_signal(def.signal),
                        n.span,
                    );
                }
            }
            Value::Field { field, span, .. } => {
                if let Some(def) = table::object_signal(&field.text) {
                    self.push(
                        def.name,
                        v.to_string(),
                        def.knowledge,
                        Scope::Objects,
                        *span,
                    );
                }
            }
            Value::Call(c) => {
                if let Some(def) = table::function(&c.name.text) {
                    let scope = match def.id {
                        FunctionId::Distance | FunctionId::ContactForce => Some(Scope::Tool),
                        // Of their argument, listed on its own.
                        FunctionId::Abs | FunctionId::Start => None,
                    };
                    if let Some(s) = scope {
                        self.push(def.name, v.to_string(), def.knowledge, s, c.span);
                    }
                }
                for a in &c.args {
                    self.value(&a.value);
                }
            }
            Value::Neg(a, _) => self.value(a),
            Value::Binary { lhs, rhs, .. } => {
                self.value(lhs);
                self.value(rhs);
            }
            Value::List(items, _) => items.iter().for_each(|i| self.value(i)),
            Value::Number(..) | Value::Str(..) => {}
        }
    }
}

fn scope_of_signal(s: super::ir::Signal) -> Scope {
    use super::ir::Signal as S;
    match s {
        S::Force(_)
        | S::Torque(_)
        | S::ForceNorm
        | S::TorqueNorm
        | S::SensorForce(_)
        | S::SensorTorque(_)
        | S::Position(_)
        | S::Velocity(_)
        | S::Speed
        | S::Orientation(_)
        | S::AngularVelocity(_)
        | S::Tilt => Scope::Tool,
        S::GripperWidth | S::GripperForce => Scope::Hand,
        S::Object(_) => Scope::Objects,
        S::Elapsed | S::Time => Scope::Neutral,
    }
}
