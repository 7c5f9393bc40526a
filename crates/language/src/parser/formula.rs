//! Properties: temporal-logic formulas over the trace's events.

use super::{Bail, PResult, Parser};
use crate::ast::*;
use crate::diagnostic::Diagnostic;
use crate::lexer::{Tok, Token};

impl Parser {
    /// `property NAME = FORMULA;`
    pub(super) fn property(&mut self) -> PResult<PropertyDecl> {
        let kw = self.bump().span;
        let name = self.name("a property name")?;
        self.refuse_keyword(&name, "a property");
        self.skip_newlines();
        self.expect(Tok::Assign, "`=` after the property's name")?;
        let formula = self.formula()?;
        self.skip_newlines();
        match self.peek() {
            Tok::Semi => {
                let end = self.bump().span;
                Ok(PropertyDecl {
                    name,
                    formula,
                    span: kw.to(end),
                })
            }
            Tok::RParen => Err(self.unmatched_paren()),
            _ => Err(self.formula_ended("`;` after the property's formula")),
        }
    }

    /// A formula that is the whole input (`--property`).
    pub(super) fn formula_alone(&mut self) -> PResult<Formula> {
        self.skip_newlines();
        let f = self.formula()?;
        self.skip_newlines();
        if *self.peek() == Tok::Semi {
            self.bump();
            self.skip_newlines();
        }
        match self.peek() {
            Tok::Eof => Ok(f),
            Tok::RParen => Err(self.unmatched_paren()),
            _ => Err(self.formula_ended("the end of the formula")),
        }
    }

    /// After a whole formula, something that cannot continue it.
    pub(super) fn formula_ended(&mut self, expected: &str) -> Bail {
        let starts_formula = matches!(self.peek(), Tok::Ident(_) | Tok::Not | Tok::LParen);
        let b = self.error_here(expected);
        if starts_formula && let Some(d) = self.diags.last_mut() {
            d.notes.push(
                "formulas are combined with `and`, `or`, `->`, `until` or `since`".to_string(),
            );
        }
        b
    }

    pub(super) fn unmatched_paren(&mut self) -> Bail {
        let span = self.span();
        self.diags.push(
            Diagnostic::error(
                "E0007",
                span,
                "unbalanced parentheses: this `)` closes nothing",
            )
            .with_label("no `(` to match"),
        );
        Bail
    }

    /// `formula := implication`; newlines are insignificant inside a formula.
    pub(super) fn formula(&mut self) -> PResult<Formula> {
        self.enter()?;
        let f = self.implication()?;
        self.leave();
        Ok(f)
    }

    pub(super) fn binary(op: BinaryOp, lhs: Formula, rhs: Formula) -> Formula {
        let span = lhs.span().to(rhs.span());
        Formula::Binary {
            op,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
            span,
        }
    }

    pub(super) fn at_word(&mut self, word: &str) -> bool {
        self.skip_newlines();
        self.is_ident(word)
    }

    // implication := disjunction [ "->" implication ]   (right-associative)

    pub(super) fn implication(&mut self) -> PResult<Formula> {
        let lhs = self.disjunction()?;
        self.skip_newlines();
        if *self.peek() != Tok::Arrow {
            return Ok(lhs);
        }
        self.bump();
        self.enter()?;
        let rhs = self.implication()?;
        self.leave();
        Ok(Self::binary(BinaryOp::Implies, lhs, rhs))
    }

    // disjunction := conjunction { "or" conjunction }

    pub(super) fn disjunction(&mut self) -> PResult<Formula> {
        let mut lhs = self.conjunction()?;
        while self.at_word("or") {
            self.bump();
            let rhs = self.conjunction()?;
            lhs = Self::binary(BinaryOp::Or, lhs, rhs);
        }
        Ok(lhs)
    }

    // conjunction := temporal { "and" temporal }

    pub(super) fn conjunction(&mut self) -> PResult<Formula> {
        let mut lhs = self.temporal()?;
        while self.at_word("and") {
            self.bump();
            let rhs = self.temporal()?;
            lhs = Self::binary(BinaryOp::And, lhs, rhs);
        }
        Ok(lhs)
    }

    // temporal := unary [ ("until" | "since") temporal ]   (right-associative)

    pub(super) fn temporal(&mut self) -> PResult<Formula> {
        let lhs = self.formula_unary()?;
        let op = if self.at_word("until") {
            BinaryOp::Until
        } else if self.at_word("since") {
            BinaryOp::Since
        } else {
            return Ok(lhs);
        };
        self.bump();
        self.enter()?;
        let rhs = self.temporal()?;
        self.leave();
        Ok(Self::binary(op, lhs, rhs))
    }

    // unary := OP unary | "(" formula ")" | "true" | "false" | OUTCOME | LABEL

    pub(super) fn formula_unary(&mut self) -> PResult<Formula> {
        const EXPECTED: &str = "a formula (an event label such as `C_P` or `¬I_Q`, `success`, `true`, `not`, `always`, `(`...)";
        self.skip_newlines();
        match self.peek().clone() {
            Tok::Ident(word) => {
                if let Some(op) = UnaryOp::ALL.into_iter().find(|op| op.as_str() == word) {
                    let start = self.bump().span;
                    self.enter()?;
                    let arg = self.formula_unary()?;
                    self.leave();
                    let span = start.to(arg.span());
                    return Ok(Formula::Unary {
                        op,
                        arg: Box::new(arg),
                        span,
                    });
                }
                let outcome = match word.as_str() {
                    "success" => Some(OutcomeName::Success),
                    "failure" => Some(OutcomeName::Failure),
                    "nonterminating" => Some(OutcomeName::Nonterminating),
                    _ => None,
                };
                if let Some(o) = outcome {
                    return Ok(Formula::Outcome(o, self.bump().span));
                }
                match word.as_str() {
                    "true" | "false" => Ok(Formula::Const(word == "true", self.bump().span)),
                    "and" | "or" | "until" | "since" => Err(self.error_here(EXPECTED)),
                    _ => {
                        let span = self.bump().span;
                        Ok(Formula::Label(Name { text: word, span }))
                    }
                }
            }
            Tok::Not => {
                let not = self.span();
                let next = self.toks.get(self.pos + 1).cloned();
                match next {
                    Some(Token {
                        tok: Tok::Ident(name),
                        span,
                    }) if span.start == not.end => {
                        self.bump();
                        self.bump();
                        Ok(Formula::Label(Name {
                            text: format!("¬{name}"),
                            span: not.to(span),
                        }))
                    }
                    _ => {
                        self.diags.push(
                            Diagnostic::error(
                                "E0008",
                                not,
                                "`¬` in a formula is part of an event label, written directly before its name",
                            )
                            .with_label("not directly before a name")
                            .with_note("`¬I_Q` is the event of `Q`'s invariant breaking; to negate a formula write `not`, as in `not eventually C_R`"),
                        );
                        Err(Bail)
                    }
                }
            }
            Tok::LParen => {
                let open = self.bump().span;
                let inner = self.formula()?;
                self.skip_newlines();
                if *self.peek() == Tok::RParen {
                    self.bump();
                    return Ok(inner);
                }
                let here = self.span();
                let found = self.peek().describe();
                self.diags.push(
                    Diagnostic::error(
                        "E0007",
                        open,
                        "unbalanced parentheses: this `(` is not closed",
                    )
                    .with_label("not closed")
                    .with_secondary(here, format!("expected `)` before {found}")),
                );
                Err(Bail)
            }
            _ => Err(self.error_here(EXPECTED)),
        }
    }
}
