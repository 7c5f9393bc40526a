//! Values (numbers, names, calls, arithmetic) and predicates over them.

use super::{Bail, PResult, Parser};
use crate::ast::*;
use crate::diagnostic::Diagnostic;
use crate::lexer::{ArithOp, Tok};
use crate::span::Span;

impl Parser {
    /// `NAME` or `NAME(args)`.
    pub(super) fn call(&mut self, what: &str) -> PResult<Call> {
        let name = self.name(what)?;
        let mut args = Vec::new();
        let mut span = name.span;
        if *self.peek() == Tok::LParen {
            self.enter()?;
            self.bump();
            args = self.args()?;
            span = span.to(self.expect(Tok::RParen, "`)` closing the arguments")?);
            self.leave();
        }
        Ok(Call { name, args, span })
    }

    pub(super) fn args(&mut self) -> PResult<Vec<Arg>> {
        let mut args = Vec::new();
        loop {
            self.skip_newlines();
            if *self.peek() == Tok::RParen {
                return Ok(args);
            }
            let start = self.span();
            let key = if matches!(self.peek(), Tok::Ident(_))
                && matches!(self.peek_at(1), Tok::Assign | Tok::Colon)
            {
                let k = self.name("a parameter name")?;
                self.bump();
                Some(k)
            } else {
                None
            };
            self.skip_newlines();
            let value = self.value()?;
            args.push(Arg {
                span: start.to(value.span()),
                key,
                value,
            });
            self.skip_newlines();
            match self.peek() {
                Tok::Comma => {
                    self.bump();
                }
                Tok::RParen => return Ok(args),
                _ => return Err(self.error_here("`,` or `)`")),
            }
        }
    }

    // value := term (('+' | '-') term)*      (left-associative)
    // term  := unary (('*' | '/') unary)*
    // unary := ('-' | '+') unary | primary

    pub(super) fn value(&mut self) -> PResult<Value> {
        self.enter()?;
        let mut lhs = self.term()?;
        while let Tok::Arith(op @ (ArithOp::Add | ArithOp::Sub)) = *self.peek() {
            self.bump();
            let rhs = self.term()?;
            lhs = binary(op, lhs, rhs);
        }
        self.leave();
        Ok(lhs)
    }

    pub(super) fn term(&mut self) -> PResult<Value> {
        let mut lhs = self.unary_value()?;
        while let Tok::Arith(op @ (ArithOp::Mul | ArithOp::Div)) = *self.peek() {
            self.bump();
            let rhs = self.unary_value()?;
            lhs = binary(op, lhs, rhs);
        }
        Ok(lhs)
    }

    pub(super) fn unary_value(&mut self) -> PResult<Value> {
        let Tok::Arith(op @ (ArithOp::Add | ArithOp::Sub)) = *self.peek() else {
            return self.primary();
        };
        self.enter()?;
        let start = self.bump().span;
        let inner = self.unary_value()?;
        self.leave();
        let span = start.to(inner.span());
        Ok(match (op, inner) {
            (ArithOp::Add, v) => v,
            // `- 10` is the number -10, so that arguments written so stay numbers.
            (_, Value::Number(n, _)) => Value::Number(-n, span),
            (_, v) => Value::Neg(Box::new(v), span),
        })
    }

    pub(super) fn primary(&mut self) -> PResult<Value> {
        match self.peek().clone() {
            Tok::LParen => {
                self.enter()?;
                let start = self.bump().span;
                self.skip_newlines();
                let inner = self.value()?;
                self.skip_newlines();
                let end = self.expect(Tok::RParen, "`)`")?;
                self.leave();
                // The parentheses belong to the value's place, not to its meaning.
                Ok(with_span(inner, start.to(end)))
            }
            Tok::Ident(_) if *self.peek_at(1) == Tok::Dot => {
                let object = self.name("an object")?;
                self.bump();
                let field = self.name("a signal of the object, as in `peg.z`")?;
                let span = object.span.to(field.span);
                Ok(Value::Field {
                    object,
                    field,
                    span,
                })
            }
            Tok::Number(n) => Ok(Value::Number(n, self.bump().span)),
            Tok::Str(s) => Ok(Value::Str(s, self.bump().span)),
            Tok::LBracket => {
                self.enter()?;
                let start = self.bump().span;
                let mut items = Vec::new();
                loop {
                    self.skip_newlines();
                    if *self.peek() == Tok::RBracket {
                        break;
                    }
                    items.push(self.value()?);
                    self.skip_newlines();
                    match self.peek() {
                        Tok::Comma => {
                            self.bump();
                        }
                        Tok::RBracket => break,
                        _ => return Err(self.error_here("`,` or `]`")),
                    }
                }
                let end = self.bump().span;
                self.leave();
                Ok(Value::List(items, start.to(end)))
            }
            Tok::Ident(_) => {
                if *self.peek_at(1) == Tok::LParen {
                    Ok(Value::Call(self.call("a name")?))
                } else {
                    Ok(Value::Name(self.name("a name")?))
                }
            }
            _ => Err(self.error_here("a value (number, string, name, list or call)")),
        }
    }

    /// Whether the `(` here opens a value rather than a predicate: its matching `)` is
    /// followed by a comparison or an arithmetic operator, as in `(x - 0.3) * 2 < 1`.
    pub(super) fn paren_opens_value(&self) -> bool {
        let close = self.toks[self.pos..]
            .iter()
            .scan(0usize, |d, t| {
                match t.tok {
                    Tok::LParen => *d += 1,
                    Tok::RParen => *d -= 1,
                    _ => {}
                }
                Some(*d)
            })
            .position(|d| d == 0);
        match close {
            Some(i) => matches!(self.peek_at(i + 1), Tok::Cmp(_) | Tok::Arith(_)),
            None => false,
        }
    }

    // pred := conj ('or' conj)*

    pub(super) fn pred(&mut self) -> PResult<Pred> {
        self.enter()?;
        let mut lhs = self.conj()?;
        while matches!(self.peek_past_newlines(), Tok::Ident(s) if s == "or") {
            self.skip_newlines();
            self.bump();
            self.skip_newlines();
            let rhs = self.conj()?;
            let span = lhs.span().to(rhs.span());
            lhs = Pred::Or(Box::new(lhs), Box::new(rhs), span);
        }
        self.leave();
        Ok(lhs)
    }

    pub(super) fn conj(&mut self) -> PResult<Pred> {
        let mut lhs = self.unary()?;
        while matches!(self.peek_past_newlines(), Tok::Ident(s) if s == "and") {
            self.skip_newlines();
            self.bump();
            self.skip_newlines();
            let rhs = self.unary()?;
            let span = lhs.span().to(rhs.span());
            lhs = Pred::And(Box::new(lhs), Box::new(rhs), span);
        }
        Ok(lhs)
    }

    pub(super) fn unary(&mut self) -> PResult<Pred> {
        let is_not = matches!(self.peek(), Tok::Not) || self.is_ident("not");
        if is_not {
            self.enter()?;
            let start = self.bump().span;
            let inner = self.unary()?;
            self.leave();
            let span = start.to(inner.span());
            return Ok(Pred::Not(Box::new(inner), span));
        }
        self.atom()
    }

    pub(super) fn atom(&mut self) -> PResult<Pred> {
        match self.peek().clone() {
            Tok::LParen if !self.paren_opens_value() => {
                self.bump();
                self.skip_newlines();
                let inner = self.pred()?;
                self.skip_newlines();
                self.expect(Tok::RParen, "`)`")?;
                Ok(inner)
            }
            Tok::Ident(s)
                if (s == "true" || s == "false") && !matches!(self.peek_at(1), Tok::Cmp(_)) =>
            {
                let span = self.bump().span;
                Ok(Pred::Const(s == "true", span))
            }
            Tok::Ident(_) if matches!(self.peek_at(1), Tok::Ident(s) if s == "against") => {
                let subject = self.name("a name")?;
                self.bump();
                let object = self.name("the object the subject is against")?;
                let mut span = subject.span.to(object.span);
                let mut args = Vec::new();
                if *self.peek() == Tok::LParen {
                    self.enter()?;
                    self.bump();
                    args = self.args()?;
                    span = span.to(self.expect(Tok::RParen, "`)`")?);
                    self.leave();
                }
                Ok(Pred::Against {
                    subject,
                    object,
                    args,
                    span,
                })
            }
            Tok::Ident(_) | Tok::Number(_) | Tok::Arith(_) | Tok::LParen => {
                let lhs = self.value()?;
                if let Tok::Cmp(op) = *self.peek() {
                    self.bump();
                    let rhs = self.value()?;
                    let span = lhs.span().to(rhs.span());
                    return Ok(Pred::Compare { lhs, op, rhs, span });
                }
                match lhs {
                    Value::Call(c) => Ok(Pred::Call(c)),
                    Value::Name(n) => Ok(Pred::Ref(n)),
                    other => {
                        let span = other.span();
                        let what = match other {
                            Value::Number(..) => "a number",
                            _ => "a value",
                        };
                        self.diags.push(Diagnostic::error(
                            "E0001",
                            span,
                            format!("{what} is not a predicate; compare it, as in `fz > 5`"),
                        ));
                        Err(Bail)
                    }
                }
            }
            _ => Err(self.error_here("a predicate")),
        }
    }
}

fn binary(op: ArithOp, lhs: Value, rhs: Value) -> Value {
    let span = lhs.span().to(rhs.span());
    Value::Binary {
        op,
        lhs: Box::new(lhs),
        rhs: Box::new(rhs),
        span,
    }
}

/// `v` with its place widened to `span` (the parentheses around it).
fn with_span(v: Value, span: Span) -> Value {
    match v {
        Value::Number(n, _) => Value::Number(n, span),
        Value::Str(t, _) => Value::Str(t, span),
        Value::List(items, _) => Value::List(items, span),
        Value::Neg(inner, _) => Value::Neg(inner, span),
        Value::Binary { op, lhs, rhs, .. } => Value::Binary { op, lhs, rhs, span },
        // Names, calls and fields keep their own place: the span of a name is its text.
        other => other,
    }
}
