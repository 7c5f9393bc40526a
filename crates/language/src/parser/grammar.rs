//! Grammars: productions, alternatives and their elements (sequences, conditionals,
//! parallel strings, nested tasks).

use super::{Bail, ITEM_KEYWORDS, PResult, Parser, RESERVED};
use crate::ast::*;
use crate::diagnostic::Diagnostic;
use crate::lexer::Tok;

impl Parser {
    pub(super) fn grammar(&mut self) -> PResult<GrammarDecl> {
        let kw = self.bump().span;
        let name = self.name("a grammar name")?;
        self.refuse_keyword(&name, "a grammar");
        self.skip_newlines();
        self.expect(Tok::LBrace, "`{` opening the grammar")?;
        self.skip_newlines();
        let mut start = None;
        if self.is_ident("start") {
            self.bump();
            match self.name("the start nonterminal after `start`") {
                Ok(n) => {
                    self.refuse_keyword(&n, "a nonterminal");
                    start = Some(n);
                }
                Err(Bail) => self.recover_production(),
            }
            if *self.peek() == Tok::Semi {
                self.bump();
            }
        } else {
            let span = self.span();
            self.diags.push(
                Diagnostic::error(
                    "E0003",
                    span,
                    format!("grammar `{}` has no `start` line", name.text),
                )
                .with_label("expected `start NAME` here")
                .with_note("a grammar opens with `start NAME`, naming its start nonterminal"),
            );
        }
        let mut productions = Vec::new();
        let mut recovered = false;
        loop {
            self.skip_newlines();
            while *self.peek() == Tok::Semi {
                self.bump();
                self.skip_newlines();
            }
            match self.peek() {
                Tok::RBrace => break,
                Tok::Eof => {
                    let span = self.span();
                    self.diags.push(
                        Diagnostic::error(
                            "E0001",
                            span,
                            format!("grammar `{}` is not closed", name.text),
                        )
                        .with_secondary(kw.to(name.span), "the grammar opens here"),
                    );
                    return Ok(GrammarDecl {
                        name,
                        start,
                        productions,
                        span: kw.to(span),
                        recovered: true,
                    });
                }
                Tok::Ident(s)
                    if ITEM_KEYWORDS.contains(&s.as_str()) && *self.peek_at(1) != Tok::Arrow =>
                {
                    let span = self.span();
                    self.diags.push(
                        Diagnostic::error(
                            "E0001",
                            span,
                            format!("grammar `{}` is not closed", name.text),
                        )
                        .with_label("expected `}` before this")
                        .with_secondary(kw.to(name.span), "the grammar opens here"),
                    );
                    return Ok(GrammarDecl {
                        name,
                        start,
                        span: kw.to(self.prev_span()),
                        productions,
                        recovered: true,
                    });
                }
                _ => {}
            }
            match self.production() {
                Ok(p) => productions.push(p),
                Err(Bail) => {
                    recovered = true;
                    self.recover_production();
                }
            }
        }
        let end = self.bump().span;
        Ok(GrammarDecl {
            name,
            start,
            productions,
            span: kw.to(end),
            recovered,
        })
    }

    /// Skip to the start of the next production (`NAME ->`) or the grammar's `}`.
    pub(super) fn recover_production(&mut self) {
        self.depth = 0;
        let mut depth = 0i32;
        loop {
            match self.peek() {
                Tok::Eof => return,
                Tok::LParen => depth += 1,
                Tok::RParen => depth -= 1,
                Tok::RBrace if depth <= 0 => return,
                Tok::Ident(_) if *self.peek_at(1) == Tok::Arrow => return,
                _ => {}
            }
            self.bump();
        }
    }

    pub(super) fn production(&mut self) -> PResult<Production> {
        let lhs = self.name("a production `NAME -> ...`")?;
        self.refuse_keyword(&lhs, "a nonterminal");
        self.skip_newlines();
        self.expect(Tok::Arrow, "`->`")?;
        let mut alts = vec![self.alt(AltEnd::Production)?];
        while *self.peek_past_newlines() == Tok::Pipe {
            self.skip_newlines();
            self.bump();
            alts.push(self.alt(AltEnd::Production)?);
        }
        let span = lhs.span.to(self.prev_span());
        Ok(Production { lhs, alts, span })
    }

    fn alt(&mut self, end: AltEnd) -> PResult<Alt> {
        self.skip_newlines();
        let start = self.span();
        if matches!(self.peek(), Tok::Epsilon) || self.is_ident("eps") {
            let span = self.bump().span;
            return Ok(Alt {
                elements: Vec::new(),
                span,
            });
        }
        let mut elements = Vec::new();
        loop {
            // Inside parentheses newlines are insignificant; at production
            // level a newline may end the production, which is decided by
            // whether the next name is followed by `->`.
            let next = if end == AltEnd::Paren {
                self.skip_newlines();
                self.peek().clone()
            } else {
                self.peek_past_newlines().clone()
            };
            let is_production_start = |p: &Parser| {
                let mut i = p.pos;
                while p.toks[i].tok == Tok::Newline {
                    i += 1;
                }
                p.toks.get(i + 1).is_some_and(|t| t.tok == Tok::Arrow)
            };
            let stop = match &next {
                Tok::Pipe | Tok::RBrace | Tok::Eof | Tok::Semi => true,
                Tok::RParen | Tok::Comma => end == AltEnd::Paren || end == AltEnd::Production,
                // The else branch of a conditional: the caller takes it.
                Tok::Ident(word)
                    if word == "else" && end == AltEnd::Paren && !is_production_start(self) =>
                {
                    true
                }
                Tok::Ident(word) if word == "else" && !is_production_start(self) => {
                    self.skip_newlines();
                    return Err(self.else_without_conditional(
                        "`else` belongs inside a conditional: `(σ <> β else γ)`",
                    ));
                }
                Tok::Ident(word) => {
                    // Look past newlines for `NAME ->`, or for an item
                    // keyword at the start of a line (a missing `}`).
                    let mut i = self.pos;
                    while self.toks[i].tok == Tok::Newline {
                        i += 1;
                    }
                    let line_start = i == 0 || self.toks[i - 1].tok == Tok::Newline;
                    self.toks.get(i + 1).is_some_and(|t| t.tok == Tok::Arrow)
                        || (end == AltEnd::Production
                            && line_start
                            && ITEM_KEYWORDS.contains(&word.as_str())
                            && matches!(self.toks.get(i + 1).map(|t| &t.tok), Some(Tok::Ident(_))))
                }
                _ => false,
            };
            if stop {
                break;
            }
            self.skip_newlines();
            elements.push(self.element()?);
        }
        if elements.is_empty() {
            return Err(self.error_here("a production body (names, `C_t`, `(...)` or `eps`)"));
        }
        let span = start.to(self.prev_span());
        Ok(Alt { elements, span })
    }

    pub(super) fn else_without_conditional(&mut self, note: &str) -> Bail {
        let span = self.span();
        self.diags.push(
            Diagnostic::error("E0006", span, "`else` without a conditional")
                .with_label("no `(σ <> β` before this `else`")
                .with_note(note.to_string()),
        );
        Bail
    }

    pub(super) fn element(&mut self) -> PResult<Element> {
        match self.peek().clone() {
            Tok::Ident(text) => {
                let span = self.bump().span;
                let name = Name { text, span };
                if RESERVED.contains(&name.text.as_str()) {
                    self.refuse_keyword(&name, "a nonterminal");
                    return Err(Bail);
                }
                Ok(Element::Name(name))
            }
            Tok::Not => {
                let start = self.bump().span;
                let name = self.name("a name after `¬`")?;
                let span = start.to(name.span);
                Ok(Element::Negated(name, span))
            }
            Tok::LParen => {
                self.enter()?;
                let start = self.bump().span;
                self.skip_newlines();
                let is_cond = matches!(self.peek(), Tok::Ident(_)) && {
                    let mut i = self.pos + 1;
                    while self.toks[i].tok == Tok::Newline {
                        i += 1;
                    }
                    self.toks[i].tok == Tok::Diamond
                };
                let el = if is_cond {
                    let cond = self.name("a condition")?;
                    self.skip_newlines();
                    self.bump(); // the diamond
                    let body = self.alt(AltEnd::Paren)?;
                    self.skip_newlines();
                    let else_body = if self.is_ident("else") {
                        self.bump();
                        let b = self.alt(AltEnd::Paren)?;
                        self.skip_newlines();
                        Some(b)
                    } else {
                        None
                    };
                    if self.is_ident("else") {
                        return Err(self.else_without_conditional(
                            "a conditional has at most one `else`: `(σ <> β else γ)`; for more cases nest them: `(σ <> β else (τ <> γ else δ))`",
                        ));
                    }
                    if *self.peek() == Tok::Comma {
                        let span = self.span();
                        self.diags.push(Diagnostic::error(
                            "E0004",
                            span,
                            "a conditional `(σ <> β)` has one body; for a parallel string write `(β1, β2)`",
                        ));
                        return Err(Bail);
                    }
                    let end = self.expect(Tok::RParen, "`)` closing the conditional")?;
                    Element::Conditional {
                        cond,
                        body,
                        else_body,
                        span: start.to(end),
                    }
                } else {
                    let mut branches = vec![self.alt(AltEnd::Paren)?];
                    self.skip_newlines();
                    while *self.peek() == Tok::Comma {
                        self.bump();
                        branches.push(self.alt(AltEnd::Paren)?);
                        self.skip_newlines();
                    }
                    if self.is_ident("else") {
                        return Err(self.else_without_conditional(
                            "this is a parallel string; an else branch belongs to a conditional `(σ <> β else γ)`",
                        ));
                    }
                    let end = self.expect(Tok::RParen, "`,` or `)` in a parallel string")?;
                    let span = start.to(end);
                    if branches.len() < 2 {
                        self.diags.push(
                            Diagnostic::error(
                                "E0004",
                                span,
                                "a parallel string needs at least two branches",
                            )
                            .with_note("write `(β1, β2)` for parallel, `(σ <> β)` for a conditional; plain parentheses do not group"),
                        );
                    }
                    Element::Parallel(branches, span)
                };
                self.leave();
                Ok(el)
            }
            _ => Err(self.error_here("a name, `C_t`, `(` or the end of the production")),
        }
    }

    // ---- properties (spec Section 7) ----
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum AltEnd {
    Production,
    Paren,
}
