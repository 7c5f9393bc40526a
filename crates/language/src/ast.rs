//! The syntax tree of a `.task` file, exactly as written. Every node has a span.

use crate::lexer::{ArithOp, CmpOp};
use crate::span::Span;
use std::fmt;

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
    Property(PropertyDecl),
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
    /// `lhs OP rhs`: `x - 0.3994`, `2 * 5`.
    Binary {
        op: ArithOp,
        lhs: Box<Value>,
        rhs: Box<Value>,
        span: Span,
    },
    /// `-v` (a minus before a number literal is part of the number).
    Neg(Box<Value>, Span),
    /// `OBJ.FIELD`: a signal of a named object, `peg.z`.
    Field {
        object: Name,
        field: Name,
        span: Span,
    },
}

impl Value {
    pub fn span(&self) -> Span {
        match self {
            Value::Number(_, s)
            | Value::Str(_, s)
            | Value::List(_, s)
            | Value::Neg(_, s)
            | Value::Binary { span: s, .. }
            | Value::Field { span: s, .. } => *s,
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
    /// `(σ <> β)`, or `(σ <> β else γ)` with `else_body`.
    Conditional {
        cond: Name,
        body: Alt,
        else_body: Option<Alt>,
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

// Printing, as a program would write it: how events name the sub-predicate that decided
// them. Arithmetic is parenthesized only where precedence needs it.

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

impl fmt::Display for Arg {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.key {
            Some(k) => write!(f, "{k} = {}", self.value),
            None => write!(f, "{}", self.value),
        }
    }
}

fn write_args(f: &mut fmt::Formatter<'_>, args: &[Arg]) -> fmt::Result {
    for (i, a) in args.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        write!(f, "{a}")?;
    }
    Ok(())
}

impl fmt::Display for Call {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}(", self.name)?;
        write_args(f, &self.args)?;
        f.write_str(")")
    }
}

impl Value {
    /// How tightly the value binds: an operand of lower precedence than its operator needs
    /// parentheses.
    fn precedence(&self) -> u8 {
        match self {
            Value::Binary { op, .. } => op.precedence(),
            Value::Neg(..) => 3,
            _ => 4,
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Number(n, _) => write!(f, "{n}"),
            Value::Str(s, _) => write!(f, "{s:?}"),
            Value::Name(n) => write!(f, "{n}"),
            Value::List(items, _) => {
                f.write_str("[")?;
                for (i, v) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{v}")?;
                }
                f.write_str("]")
            }
            Value::Call(c) => write!(f, "{c}"),
            Value::Binary { op, lhs, rhs, .. } => {
                let p = op.precedence();
                // `a - (b - c)`, `a / (b * c)`: the right operand of `-` and `/` keeps its
                // parentheses at equal precedence.
                let right_needs = rhs.precedence() < p
                    || (rhs.precedence() == p && matches!(op, ArithOp::Sub | ArithOp::Div));
                if lhs.precedence() < p {
                    write!(f, "({lhs})")?;
                } else {
                    write!(f, "{lhs}")?;
                }
                write!(f, " {} ", op.as_str())?;
                if right_needs {
                    write!(f, "({rhs})")
                } else {
                    write!(f, "{rhs}")
                }
            }
            Value::Neg(v, _) => {
                if v.precedence() < 3 {
                    write!(f, "-({v})")
                } else {
                    write!(f, "-{v}")
                }
            }
            Value::Field { object, field, .. } => write!(f, "{object}.{field}"),
        }
    }
}

impl Pred {
    fn precedence(&self) -> u8 {
        match self {
            Pred::Or(..) => 1,
            Pred::And(..) => 2,
            Pred::Not(..) => 3,
            _ => 4,
        }
    }
}

impl fmt::Display for Pred {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let operand = |f: &mut fmt::Formatter<'_>, p: &Pred, min: u8| {
            if p.precedence() < min {
                write!(f, "({p})")
            } else {
                write!(f, "{p}")
            }
        };
        match self {
            Pred::Const(b, _) => write!(f, "{b}"),
            Pred::Not(p, _) => {
                f.write_str("not ")?;
                operand(f, p, 3)
            }
            Pred::And(a, b, _) => {
                operand(f, a, 2)?;
                f.write_str(" and ")?;
                operand(f, b, 3)
            }
            Pred::Or(a, b, _) => {
                operand(f, a, 1)?;
                f.write_str(" or ")?;
                operand(f, b, 2)
            }
            Pred::Compare { lhs, op, rhs, .. } => write!(f, "{lhs} {} {rhs}", op.as_str()),
            Pred::Against {
                subject,
                object,
                args,
                ..
            } => {
                write!(f, "{subject} against {object}")?;
                if !args.is_empty() {
                    f.write_str("(")?;
                    write_args(f, args)?;
                    f.write_str(")")?;
                }
                Ok(())
            }
            Pred::Call(c) => write!(f, "{c}"),
            Pred::Ref(n) => write!(f, "{n}"),
        }
    }
}

/// `property NAME = FORMULA;` (spec Section 7).
#[derive(Debug, Clone, PartialEq)]
pub struct PropertyDecl {
    pub name: Name,
    pub formula: Formula,
    pub span: Span,
}

/// How a trace ends, as a formula names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OutcomeName {
    Success,
    Failure,
    Nonterminating,
}

impl OutcomeName {
    pub fn as_str(self) -> &'static str {
        match self {
            OutcomeName::Success => "success",
            OutcomeName::Failure => "failure",
            OutcomeName::Nonterminating => "nonterminating",
        }
    }
}

/// The one-place operators of a formula: `not` and the temporal ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    Not,
    Always,
    Eventually,
    /// Strong next: there is a next position, and the formula holds there.
    Next,
    Once,
    Historically,
}

impl UnaryOp {
    pub const ALL: [UnaryOp; 6] = [
        UnaryOp::Not,
        UnaryOp::Always,
        UnaryOp::Eventually,
        UnaryOp::Next,
        UnaryOp::Once,
        UnaryOp::Historically,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            UnaryOp::Not => "not",
            UnaryOp::Always => "always",
            UnaryOp::Eventually => "eventually",
            UnaryOp::Next => "next",
            UnaryOp::Once => "once",
            UnaryOp::Historically => "historically",
        }
    }
}

/// The two-place operators of a formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    And,
    Or,
    /// `->`, right-associative.
    Implies,
    /// Right-associative.
    Until,
    /// Right-associative.
    Since,
}

impl BinaryOp {
    pub fn as_str(self) -> &'static str {
        match self {
            BinaryOp::And => "and",
            BinaryOp::Or => "or",
            BinaryOp::Implies => "->",
            BinaryOp::Until => "until",
            BinaryOp::Since => "since",
        }
    }
}

/// A formula of LTLf with past operators over a program's traces (spec Section 7).
#[derive(Debug, Clone, PartialEq)]
pub enum Formula {
    Const(bool, Span),
    /// `success`, `failure`, `nonterminating`: true at the last position of a trace
    /// with that outcome.
    Outcome(OutcomeName, Span),
    /// An event label, spelled as traces spell it: `C_P`, `G_P`, `¬I_Q`, `¬G_T`, `σ`, `¬σ`
    /// (`!I_Q` is read as `¬I_Q`). The span covers the `¬`.
    Label(Name),
    Unary {
        op: UnaryOp,
        arg: Box<Formula>,
        span: Span,
    },
    Binary {
        op: BinaryOp,
        lhs: Box<Formula>,
        rhs: Box<Formula>,
        span: Span,
    },
}

impl Formula {
    pub fn span(&self) -> Span {
        match self {
            Formula::Const(_, s) | Formula::Outcome(_, s) => *s,
            Formula::Label(n) => n.span,
            Formula::Unary { span, .. } | Formula::Binary { span, .. } => *span,
        }
    }

    /// Every event label of the formula, in order of appearance.
    pub fn labels(&self) -> Vec<&Name> {
        let mut out = Vec::new();
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            match f {
                Formula::Label(n) => out.push(n),
                Formula::Unary { arg, .. } => stack.push(arg),
                Formula::Binary { lhs, rhs, .. } => {
                    stack.push(rhs);
                    stack.push(lhs);
                }
                Formula::Const(..) | Formula::Outcome(..) => {}
            }
        }
        out
    }
}

/// The words a formula reads as operators and constants: a condition with one of these
/// names can be referred to in a property only negated (`¬next`).
pub const FORMULA_KEYWORDS: [&str; 15] = [
    "not",
    "always",
    "eventually",
    "next",
    "once",
    "historically",
    "until",
    "since",
    "and",
    "or",
    "true",
    "false",
    "success",
    "failure",
    "nonterminating",
];

impl Formula {
    /// Binding strength, as the grammar of spec Section 7 nests them: `->` (1) < `or` (2)
    /// < `and` (3) < `until`/`since` (4) < the unary operators (5) < atoms (6).
    fn precedence(&self) -> u8 {
        match self {
            Formula::Binary { op, .. } => match op {
                BinaryOp::Implies => 1,
                BinaryOp::Or => 2,
                BinaryOp::And => 3,
                BinaryOp::Until | BinaryOp::Since => 4,
            },
            Formula::Unary { .. } => 5,
            _ => 6,
        }
    }

    fn write(&self, f: &mut fmt::Formatter<'_>, at_least: u8) -> fmt::Result {
        let paren = self.precedence() < at_least;
        if paren {
            f.write_str("(")?;
        }
        match self {
            Formula::Const(b, _) => f.write_str(if *b { "true" } else { "false" })?,
            Formula::Outcome(o, _) => f.write_str(o.as_str())?,
            Formula::Label(n) => f.write_str(&n.text)?,
            Formula::Unary { op, arg, .. } => {
                write!(f, "{} ", op.as_str())?;
                arg.write(f, 5)?;
            }
            Formula::Binary { op, lhs, rhs, .. } => {
                // Left operand one level up for the left-associative `and`/`or`, right
                // operand one level up for the right-associative rest.
                let (l, r) = match op {
                    BinaryOp::Implies => (2, 1),
                    BinaryOp::Or => (2, 3),
                    BinaryOp::And => (3, 4),
                    BinaryOp::Until | BinaryOp::Since => (5, 4),
                };
                lhs.write(f, l)?;
                write!(f, " {} ", op.as_str())?;
                rhs.write(f, r)?;
            }
        }
        if paren {
            f.write_str(")")?;
        }
        Ok(())
    }
}

/// The formula with as few parentheses as its reading needs, negation of labels as `¬`:
/// parsing the text gives the same formula back.
impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write(f, 0)
    }
}
