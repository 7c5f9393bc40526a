//! The syntax tree of a `.task` file, exactly as written. Every node has a span.

use crate::lexer::CmpOp;
use crate::span::Span;

#[derive(Debug, Clone, PartialEq)]
pub struct Name {
    pub text: String,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    pub items: Vec<Item>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    Task(TaskDecl),
    Condition(ConditionDecl),
    Grammar(GrammarDecl),
    Main(MainDecl),
}

/// The level of a task in the hierarchy of the paper's Section 3.5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    Immediate,
    Tactical,
    Strategic,
}

impl Level {
    pub fn as_str(self) -> &'static str {
        match self {
            Level::Immediate => "immediate",
            Level::Tactical => "tactical",
            Level::Strategic => "strategic",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct TaskDecl {
    pub name: Name,
    pub span: Span,
    /// `task NAME;` with no fields block.
    pub is_abstract: bool,
    pub fields: Vec<Field>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum FieldKind {
    Control(Control),
    Goal(Pred),
    Invariant(Pred),
    Level(Level),
    Timeout(f64),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub kind: FieldKind,
    /// The keyword's span.
    pub keyword: Span,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Control {
    /// `control grammar NAME`: a composite task.
    Grammar(Name),
    /// `control STRATEGY(params)`: a servo of the executor's vocabulary.
    Strategy(Call),
}

/// `NAME(arg, key = value, ...)`; the parentheses are optional when there
/// are no arguments.
#[derive(Debug, Clone, PartialEq)]
pub struct Call {
    pub name: Name,
    pub args: Vec<Arg>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Arg {
    pub key: Option<Name>,
    pub value: Value,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Number(f64, Span),
    Str(String, Span),
    Name(Name),
    List(Vec<Value>, Span),
    Call(Call),
}

impl Value {
    pub fn span(&self) -> Span {
        match self {
            Value::Number(_, s) | Value::Str(_, s) | Value::List(_, s) => *s,
            Value::Name(n) => n.span,
            Value::Call(c) => c.span,
        }
    }
}

/// A predicate: goals, invariants and conditions.
#[derive(Debug, Clone, PartialEq)]
pub enum Pred {
    Const(bool, Span),
    Not(Box<Pred>, Span),
    And(Box<Pred>, Box<Pred>, Span),
    Or(Box<Pred>, Box<Pred>, Span),
    /// `lhs OP rhs`, e.g. `fz > 5` or `abs(fx) < 2`.
    Compare {
        lhs: Value,
        op: CmpOp,
        rhs: Value,
        span: Span,
    },
    /// `subject against object [(args)]`, the paper's `E against C`.
    Against {
        subject: Name,
        object: Name,
        args: Vec<Arg>,
        span: Span,
    },
    /// `NAME(args)`, a predicate of the executor's vocabulary.
    Call(Call),
    /// A bare name: a declared condition, or `G_t` / `I_t` of a task.
    Ref(Name),
}

impl Pred {
    pub fn span(&self) -> Span {
        match self {
            Pred::Const(_, s)
            | Pred::Not(_, s)
            | Pred::And(_, _, s)
            | Pred::Or(_, _, s)
            | Pred::Compare { span: s, .. }
            | Pred::Against { span: s, .. } => *s,
            Pred::Call(c) => c.span,
            Pred::Ref(n) => n.span,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ConditionDecl {
    pub name: Name,
    pub pred: Option<Pred>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct GrammarDecl {
    pub name: Name,
    pub start: Option<Name>,
    pub productions: Vec<Production>,
    pub span: Span,
    /// Some production did not parse: references into this grammar may
    /// fail only because of that, so the resolver does not report them.
    pub recovered: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Production {
    pub lhs: Name,
    pub alts: Vec<Alt>,
    pub span: Span,
}

/// One alternative: `eps`, or a non-empty string of elements.
#[derive(Debug, Clone, PartialEq)]
pub struct Alt {
    /// Empty for `eps` / `ε`.
    pub elements: Vec<Element>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Element {
    /// A nonterminal, a `C_t`, or (an error) a sensory predicate.
    Name(Name),
    /// `¬x` / `!x` standing in a production: always an error, kept so the
    /// resolver can say why.
    Negated(Name, Span),
    Parallel(Vec<Alt>, Span),
    Conditional {
        cond: Name,
        body: Alt,
        span: Span,
    },
}

impl Element {
    pub fn span(&self) -> Span {
        match self {
            Element::Name(n) => n.span,
            Element::Negated(_, s)
            | Element::Parallel(_, s)
            | Element::Conditional { span: s, .. } => *s,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct MainDecl {
    pub name: Name,
    pub span: Span,
}
