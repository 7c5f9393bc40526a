//! The resolved program: every name bound to a task, condition, grammar or
//! nonterminal, with ids instead of strings. Produced by [`crate::resolve`].

use crate::ast::{Call, Formula, Level, Pred};
use crate::span::Span;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TaskId(pub u32);
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ConditionId(pub u32);
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GrammarId(pub u32);
/// A nonterminal, unique across all grammars of a program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NtId(pub u32);

#[derive(Debug, Clone)]
pub struct Program {
    pub tasks: Vec<Task>,
    pub conditions: Vec<Condition>,
    pub grammars: Vec<Grammar>,
    pub nonterminals: Vec<Nonterminal>,
    pub main: Main,
    /// `property NAME = FORMULA;` items, in file order (spec Section 7).
    pub properties: Vec<Property>,
}

/// A property of the program: a formula every trace must satisfy. Its labels are ones
/// the program can emit ([`Program::event_labels`]).
#[derive(Debug, Clone)]
pub struct Property {
    pub name: String,
    /// The name's span.
    pub span: Span,
    pub formula: Formula,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Main {
    Grammar(GrammarId),
    Task(TaskId),
}

#[derive(Debug, Clone)]
pub enum TaskKind {
    /// `task NAME;`, or a task with no `control` field: enough for analysis.
    Abstract,
    /// A servo of the executor's vocabulary.
    Primitive(Call),
    /// `control grammar NAME`.
    Composite(GrammarId),
}

/// A task `(G_t, C_t, I_t)`.
#[derive(Debug, Clone)]
pub struct Task {
    pub name: String,
    pub span: Span,
    pub kind: TaskKind,
    pub goal: Option<Pred>,
    pub invariant: Option<Pred>,
    pub level: Level,
    /// Whether the level was written, or is the default (immediate for a
    /// servo, tactical for a composite).
    pub level_explicit: bool,
    pub timeout_secs: Option<f64>,
}

impl Task {
    pub fn is_composite(&self) -> bool {
        matches!(self.kind, TaskKind::Composite(_))
    }
}

#[derive(Debug, Clone)]
pub struct Condition {
    pub name: String,
    pub span: Span,
    pub pred: Option<Pred>,
}

#[derive(Debug, Clone)]
pub struct Grammar {
    pub name: String,
    pub span: Span,
    pub start: NtId,
    /// This grammar's nonterminals, in order of first definition.
    pub nonterminals: Vec<NtId>,
}

#[derive(Debug, Clone)]
pub struct Nonterminal {
    pub name: String,
    pub grammar: GrammarId,
    /// The first production's left side.
    pub span: Span,
    pub alts: Vec<Alt>,
}

#[derive(Debug, Clone)]
pub struct Alt {
    /// Empty for `eps`.
    pub elements: Vec<Element>,
    pub span: Span,
}

/// What a condition `σ` of `(σ ◇ β)` refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CondRef {
    Named(ConditionId),
    Goal(TaskId),
    Invariant(TaskId),
}

#[derive(Debug, Clone)]
pub enum Element {
    Nonterminal(NtId, Span),
    Servo(TaskId, Span),
    /// `(σ <> β)`, or `(σ <> β else γ)` with `else_body`.
    Conditional {
        cond: CondRef,
        body: Alt,
        else_body: Option<Alt>,
        span: Span,
    },
    Parallel(Vec<Alt>, Span),
}

impl Element {
    pub fn span(&self) -> Span {
        match self {
            Element::Nonterminal(_, s)
            | Element::Servo(_, s)
            | Element::Conditional { span: s, .. }
            | Element::Parallel(_, s) => *s,
        }
    }
}

impl Program {
    pub fn task(&self, id: TaskId) -> &Task {
        &self.tasks[id.0 as usize]
    }

    pub fn nonterminal(&self, id: NtId) -> &Nonterminal {
        &self.nonterminals[id.0 as usize]
    }

    pub fn grammar(&self, id: GrammarId) -> &Grammar {
        &self.grammars[id.0 as usize]
    }

    pub fn task_by_name(&self, name: &str) -> Option<TaskId> {
        self.tasks
            .iter()
            .position(|t| t.name == name)
            .map(|i| TaskId(i as u32))
    }

    pub fn main_name(&self) -> &str {
        match self.main {
            Main::Grammar(g) => &self.grammar(g).name,
            Main::Task(t) => &self.task(t).name,
        }
    }

    /// Every event label the program can emit, as traces spell them: `C_t`, `G_t`,
    /// `¬I_t`, `¬G_t` of every task, `σ` and `¬σ` of every declared condition, and `I_t`
    /// where a conditional tests a task's invariant. The labels a property may name.
    pub fn event_labels(&self) -> std::collections::BTreeSet<String> {
        let mut out = std::collections::BTreeSet::new();
        for t in &self.tasks {
            for prefix in ["C_", "G_", "¬I_", "¬G_"] {
                out.insert(format!("{prefix}{}", t.name));
            }
        }
        for c in &self.conditions {
            out.insert(c.name.clone());
            out.insert(format!("¬{}", c.name));
        }
        fn conds(
            elems: &[Element],
            program: &Program,
            out: &mut std::collections::BTreeSet<String>,
        ) {
            for e in elems {
                match e {
                    Element::Conditional {
                        cond,
                        body,
                        else_body,
                        ..
                    } => {
                        let name = program.cond_name(*cond);
                        out.insert(format!("¬{name}"));
                        out.insert(name);
                        conds(&body.elements, program, out);
                        if let Some(b) = else_body {
                            conds(&b.elements, program, out);
                        }
                    }
                    Element::Parallel(bs, _) => {
                        for b in bs {
                            conds(&b.elements, program, out);
                        }
                    }
                    Element::Nonterminal(..) | Element::Servo(..) => {}
                }
            }
        }
        for nt in &self.nonterminals {
            for a in &nt.alts {
                conds(&a.elements, self, &mut out);
            }
        }
        out
    }

    /// The event label of a condition being true (`σ`, `G_t`, `I_t`).
    pub fn cond_name(&self, c: CondRef) -> String {
        match c {
            CondRef::Named(id) => self.conditions[id.0 as usize].name.clone(),
            CondRef::Goal(t) => format!("G_{}", self.task(t).name),
            CondRef::Invariant(t) => format!("I_{}", self.task(t).name),
        }
    }
}
