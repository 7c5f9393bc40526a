//! Properties of traces (spec Section 7): formulas of LTLf with past operators over a
//! program's events, and their reference semantics, a direct evaluation of a formula on a
//! (trace, outcome) that follows the spec's definitions word for word. The automaton that
//! decides the same thing one event at a time is [`crate::automaton`]; [`crate::verify`]
//! checks a formula against a whole language.

use crate::lang::{Label, Language, Outcome};
use taskgram_language::ast::{self, BinaryOp, OutcomeName, UnaryOp};

/// A formula with its event labels bound to a language.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Formula {
    Const(bool),
    /// True at the last position of a trace with this outcome, and nowhere else.
    Outcome(Outcome),
    /// True at a position holding this event. `None`: a label the program may name (a
    /// declared condition no conditional tests) but never emits: true nowhere.
    Label(Option<Label>),
    Not(Box<Formula>),
    And(Box<Formula>, Box<Formula>),
    Or(Box<Formula>, Box<Formula>),
    Implies(Box<Formula>, Box<Formula>),
    /// Strong next: a next position exists and the formula holds there.
    Next(Box<Formula>),
    Always(Box<Formula>),
    Eventually(Box<Formula>),
    Until(Box<Formula>, Box<Formula>),
    Once(Box<Formula>),
    Historically(Box<Formula>),
    Since(Box<Formula>, Box<Formula>),
}

impl Formula {
    /// Bind a parsed formula's labels to the language's events. The labels were checked
    /// against the program when the formula was compiled (`taskgram_language`); one the
    /// language never interned (an unused condition) becomes `Label(None)`.
    pub fn compile(f: &ast::Formula, lang: &Language) -> Formula {
        let b = |x: &ast::Formula| Box::new(Formula::compile(x, lang));
        match f {
            ast::Formula::Const(v, _) => Formula::Const(*v),
            ast::Formula::Outcome(o, _) => Formula::Outcome(match o {
                OutcomeName::Success => Outcome::Success,
                OutcomeName::Failure => Outcome::Failure,
                OutcomeName::Nonterminating => Outcome::Nonterminating,
            }),
            ast::Formula::Label(n) => Formula::Label(lang.label(&n.text)),
            ast::Formula::Unary { op, arg, .. } => {
                let a = b(arg);
                match op {
                    UnaryOp::Not => Formula::Not(a),
                    UnaryOp::Always => Formula::Always(a),
                    UnaryOp::Eventually => Formula::Eventually(a),
                    UnaryOp::Next => Formula::Next(a),
                    UnaryOp::Once => Formula::Once(a),
                    UnaryOp::Historically => Formula::Historically(a),
                }
            }
            ast::Formula::Binary { op, lhs, rhs, .. } => {
                let (l, r) = (b(lhs), b(rhs));
                match op {
                    BinaryOp::And => Formula::And(l, r),
                    BinaryOp::Or => Formula::Or(l, r),
                    BinaryOp::Implies => Formula::Implies(l, r),
                    BinaryOp::Until => Formula::Until(l, r),
                    BinaryOp::Since => Formula::Since(l, r),
                }
            }
        }
    }

    /// Whether the trace `events` with `outcome` satisfies the formula: evaluated at
    /// position 0, by the spec's definitions (on the empty trace: labels, outcomes,
    /// `next`, `eventually`, `once`, `until`, `since` false; `always`, `historically`
    /// true). The reference the automaton is tested against: it quantifies over positions
    /// as the definitions do, so its cost is the trace's length to the power of the
    /// formula's temporal nesting. Checking real traces is the automaton's job.
    pub fn holds(&self, events: &[Label], outcome: Outcome) -> bool {
        if events.is_empty() {
            self.on_empty()
        } else {
            self.at(events, outcome, 0)
        }
    }

    fn on_empty(&self) -> bool {
        use Formula::*;
        match self {
            Const(b) => *b,
            Outcome(_) | Label(_) | Next(_) | Eventually(_) | Once(_) | Until(..) | Since(..) => {
                false
            }
            Always(_) | Historically(_) => true,
            Not(f) => !f.on_empty(),
            And(a, b) => a.on_empty() && b.on_empty(),
            Or(a, b) => a.on_empty() || b.on_empty(),
            Implies(a, b) => !a.on_empty() || b.on_empty(),
        }
    }

    /// The formula at position `i < n` of a non-empty trace.
    fn at(&self, w: &[Label], o: Outcome, i: usize) -> bool {
        use Formula::*;
        let n = w.len();
        match self {
            Const(b) => *b,
            Outcome(x) => i == n - 1 && *x == o,
            Label(l) => *l == Some(w[i]),
            Not(f) => !f.at(w, o, i),
            And(a, b) => a.at(w, o, i) && b.at(w, o, i),
            Or(a, b) => a.at(w, o, i) || b.at(w, o, i),
            Implies(a, b) => !a.at(w, o, i) || b.at(w, o, i),
            Next(f) => i + 1 < n && f.at(w, o, i + 1),
            Always(f) => (i..n).all(|j| f.at(w, o, j)),
            Eventually(f) => (i..n).any(|j| f.at(w, o, j)),
            Until(a, b) => (i..n).any(|j| b.at(w, o, j) && (i..j).all(|k| a.at(w, o, k))),
            Once(f) => (0..=i).any(|j| f.at(w, o, j)),
            Historically(f) => (0..=i).all(|j| f.at(w, o, j)),
            Since(a, b) => (0..=i).any(|j| b.at(w, o, j) && (j + 1..=i).all(|k| a.at(w, o, k))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A language whose labels are `C_A` (0), `G_A` (1), `¬I_A` (2), `¬G_A` (3).
    fn lang() -> Language {
        let (p, _) = taskgram_language::compile("task A; grammar g { start s s -> C_A }").unwrap();
        Language::new(&p)
    }

    fn f(lang: &Language, text: &str) -> Formula {
        let (p, _) = taskgram_language::compile("task A; grammar g { start s s -> C_A }").unwrap();
        let ast = taskgram_language::compile_formula(&p, text).unwrap();
        Formula::compile(&ast, lang)
    }

    fn w(lang: &Language, text: &str) -> Vec<Label> {
        text.split_whitespace()
            .map(|e| lang.label(e).unwrap())
            .collect()
    }

    use Outcome::{Failure as F, Nonterminating as N, Success as S};

    #[test]
    fn the_empty_trace_follows_the_spec() {
        let l = lang();
        for (text, expected) in [
            ("C_A", false),
            ("success", false),
            ("next true", false),
            ("eventually true", false),
            ("once true", false),
            ("true until true", false),
            ("true since true", false),
            ("always false", true),
            ("historically false", true),
            ("not C_A", true),
            ("not next true", true),
            ("true", true),
        ] {
            assert_eq!(f(&l, text).holds(&[], S), expected, "{text}");
        }
    }

    #[test]
    fn outcomes_hold_at_the_last_position_only() {
        let l = lang();
        let t = w(&l, "C_A G_A");
        assert!(f(&l, "eventually success").holds(&t, S));
        assert!(!f(&l, "success").holds(&t, S), "position 0 is not the last");
        assert!(f(&l, "next success").holds(&t, S));
        assert!(!f(&l, "eventually failure").holds(&t, S));
        assert!(f(&l, "always (¬I_A -> failure)").holds(&w(&l, "C_A ¬I_A"), F));
        assert!(f(&l, "eventually nonterminating").holds(&w(&l, "C_A"), N));
    }

    #[test]
    fn next_is_strong_and_past_operators_look_back() {
        let l = lang();
        let t = w(&l, "C_A G_A");
        assert!(f(&l, "next G_A").holds(&t, S));
        assert!(!f(&l, "next next true").holds(&t, S));
        assert!(f(&l, "always (G_A -> once C_A)").holds(&t, S));
        assert!(!f(&l, "eventually (C_A and once G_A)").holds(&t, S));
        assert!(f(&l, "eventually historically true").holds(&t, S));
        assert!(f(&l, "eventually (G_A since C_A)").holds(&t, S));
        assert!(!f(&l, "eventually (G_A and (C_A since G_A) and not G_A)").holds(&t, S));
        assert!(f(&l, "C_A until G_A").holds(&t, S));
        assert!(!f(&l, "G_A until C_A and G_A").holds(&t, S));
    }
}
