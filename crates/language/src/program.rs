//! The resolved program: every name bound to a task, condition, grammar or
//! nonterminal, with ids instead of strings. Produced by [`crate::resolve`].

use crate::ast::{Call, Level, Pred};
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
    Conditional {
        cond: CondRef,
        body: Alt,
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

    /// The event label of a condition being true (`σ`, `G_t`, `I_t`).
    pub fn cond_name(&self, c: CondRef) -> String {
        match c {
            CondRef::Named(id) => self.conditions[id.0 as usize].name.clone(),
            CondRef::Goal(t) => format!("G_{}", self.task(t).name),
            CondRef::Invariant(t) => format!("I_{}", self.task(t).name),
        }
    }
}
