//! Recursive-descent parser with error recovery: it never panics, and it
//! reports every syntax error it can find in one pass.

use crate::ast::*;
use crate::diagnostic::Diagnostic;
use crate::lexer::{ArithOp, Tok, Token, lex};
use crate::span::Span;

/// Nesting deeper than this is refused, so that no later recursive pass can
/// overflow the stack on hostile input.
pub const MAX_NESTING: usize = 128;

/// Parse a whole file. The tree holds everything that parsed; the
/// diagnostics hold every syntax error.
pub fn parse(text: &str) -> (File, Vec<Diagnostic>) {
    let mut p = Parser {
        toks: lex(text),
        pos: 0,
        diags: Vec::new(),
        depth: 0,
    };
    let file = p.file();
    let mut diags = p.diags;
    // Past a nesting error the parser skipped the rest of the input; what it
    // said after that ("not closed") would only repeat it.
    if let Some(i) = diags.iter().position(|d| d.code == "E0002") {
        diags.truncate(i + 1);
    }
    (file, diags)
}

/// Parse a formula given on its own, such as a `--property` argument: the whole text is
/// one formula (a trailing `;` is allowed). Labels are not checked here; see
/// [`crate::compile_formula`].
pub fn parse_formula(text: &str) -> (Option<Formula>, Vec<Diagnostic>) {
    let mut p = Parser {
        toks: lex(text),
        pos: 0,
        diags: Vec::new(),
        depth: 0,
    };
    let formula = p.formula_alone().ok();
    let mut diags = p.diags;
    if let Some(i) = diags.iter().position(|d| d.code == "E0002") {
        diags.truncate(i + 1);
    }
    match formula {
        Some(f) if diags.is_empty() => (Some(f), diags),
        _ => (None, diags),
    }
}

struct Parser {
    toks: Vec<Token>,
    pos: usize,
    diags: Vec<Diagnostic>,
    depth: usize,
}

/// A syntax error already reported; the caller recovers.
struct Bail;

type PResult<T> = Result<T, Bail>;

const ITEM_KEYWORDS: [&str; 5] = ["task", "condition", "grammar", "main", "property"];
/// Words that cannot name a task, condition, grammar, nonterminal or property (spec
/// Section 2). `main` is not among them: a grammar may be called `main`.
pub const RESERVED: [&str; 2] = ["else", "property"];
const FIELD_KEYWORDS: [&str; 5] = ["control", "goal", "invariant", "level", "timeout"];

impl Parser {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].tok
    }

    fn peek_at(&self, n: usize) -> &Tok {
        let i = (self.pos + n).min(self.toks.len() - 1);
        &self.toks[i].tok
    }

    fn span(&self) -> Span {
        self.toks[self.pos].span
    }

    fn prev_span(&self) -> Span {
        self.toks[self.pos.saturating_sub(1)].span
    }

    fn bump(&mut self) -> Token {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    fn skip_newlines(&mut self) {
        while *self.peek() == Tok::Newline {
            self.bump();
        }
    }

    /// The next token that is not a newline, without consuming anything.
    fn peek_past_newlines(&self) -> &Tok {
        let mut i = self.pos;
        while self.toks[i].tok == Tok::Newline && i + 1 < self.toks.len() {
            i += 1;
        }
        &self.toks[i].tok
    }

    fn is_ident(&self, word: &str) -> bool {
        matches!(self.peek(), Tok::Ident(s) if s == word)
    }

    fn error_here(&mut self, expected: &str) -> Bail {
        let tok = self.peek().clone();
        let span = self.span();
        let msg = match &tok {
            Tok::Error(s) if s == "unterminated string" => "unterminated string".to_string(),
            Tok::Error(s) => format!("unexpected character `{s}`; expected {expected}"),
            _ => format!("expected {expected}, found {}", tok.describe()),
        };
        self.diags
            .push(Diagnostic::error("E0001", span, msg).with_label(format!("expected {expected}")));
        Bail
    }

    fn expect(&mut self, tok: Tok, what: &str) -> PResult<Span> {
        if *self.peek() == tok {
            Ok(self.bump().span)
        } else {
            Err(self.error_here(what))
        }
    }

    fn name(&mut self, what: &str) -> PResult<Name> {
        match self.peek().clone() {
            Tok::Ident(text) => {
                let span = self.bump().span;
                Ok(Name { text, span })
            }
            _ => Err(self.error_here(what)),
        }
    }

    fn enter(&mut self) -> PResult<()> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            let span = self.span();
            self.diags.push(Diagnostic::error(
                "E0002",
                span,
                format!("nesting deeper than {MAX_NESTING} levels"),
            ));
            // Skip the rest of the input: anything after this is unreliable.
            self.pos = self.toks.len() - 1;
            return Err(Bail);
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.depth -= 1;
    }

    fn file(&mut self) -> File {
        let mut file = File::default();
        loop {
            self.skip_newlines();
            if *self.peek() == Tok::Eof {
                break;
            }
            let start = self.pos;
            match self.item() {
                Ok(item) => file.items.push(item),
                Err(Bail) => self.recover_to_item(start),
            }
        }
        file
    }

    /// Skip to the next token that starts an item at the line start or after `;`/`}`.
    fn recover_to_item(&mut self, start: usize) {
        self.depth = 0;
        if self.pos == start {
            self.bump();
        }
        let mut depth = 0i32;
        loop {
            match self.peek() {
                Tok::Eof => return,
                Tok::LBrace => depth += 1,
                Tok::RBrace => {
                    depth -= 1;
                    if depth <= 0 {
                        self.bump();
                        if depth < 0 {
                            continue;
                        }
                        return;
                    }
                }
                Tok::Ident(s) if depth <= 0 && ITEM_KEYWORDS.contains(&s.as_str()) => {
                    let prev = &self.toks[self.pos.saturating_sub(1)].tok;
                    if matches!(prev, Tok::Newline | Tok::Semi | Tok::RBrace) {
                        return;
                    }
                }
                _ => {}
            }
            self.bump();
        }
    }

    fn item(&mut self) -> PResult<Item> {
        match self.peek() {
            Tok::Ident(s) if s == "task" => self.task().map(Item::Task),
            Tok::Ident(s) if s == "condition" => self.condition().map(Item::Condition),
            Tok::Ident(s) if s == "grammar" => self.grammar().map(Item::Grammar),
            Tok::Ident(s) if s == "property" => self.property().map(Item::Property),
            Tok::Ident(s) if s == "main" => {
                let kw = self.bump().span;
                let name = self.name("a grammar or task name after `main`")?;
                if *self.peek() == Tok::Semi {
                    self.bump();
                }
                Ok(Item::Main(MainDecl {
                    span: kw.to(name.span),
                    name,
                }))
            }
            _ => Err(self.error_here("`task`, `condition`, `grammar`, `main` or `property`")),
        }
    }

    /// A keyword used as the name of something: an error, but the parse goes on, so that
    /// the rest of the file is checked too.
    fn refuse_keyword(&mut self, name: &Name, what: &str) {
        if RESERVED.contains(&name.text.as_str()) {
            self.diags.push(
                Diagnostic::error(
                    "E0005",
                    name.span,
                    format!("`{}` is a keyword: it cannot name {what}", name.text),
                )
                .with_label("a keyword, not a name")
                .with_note(
                    "`else` and `property` are words of the task language; choose another name",
                ),
            );
        }
    }

    fn task(&mut self) -> PResult<TaskDecl> {
        let kw = self.bump().span;
        let name = self.name("a task name")?;
        self.refuse_keyword(&name, "a task");
        self.skip_newlines();
        match self.peek() {
            Tok::Semi => {
                let end = self.bump().span;
                Ok(TaskDecl {
                    name,
                    span: kw.to(end),
                    is_abstract: true,
                    fields: Vec::new(),
                })
            }
            Tok::LBrace => {
                self.bump();
                let fields = self.fields();
                let end = self.expect(Tok::RBrace, "`}` closing the task")?;
                Ok(TaskDecl {
                    name,
                    span: kw.to(end),
                    is_abstract: false,
                    fields,
                })
            }
            _ => Err(self.error_here("`;` or `{` after the task name")),
        }
    }

    fn fields(&mut self) -> Vec<Field> {
        let mut fields = Vec::new();
        loop {
            while matches!(self.peek(), Tok::Newline | Tok::Semi) {
                self.bump();
            }
            if matches!(self.peek(), Tok::RBrace | Tok::Eof) {
                return fields;
            }
            if let Tok::Ident(s) = self.peek()
                && ITEM_KEYWORDS.contains(&s.as_str())
                && !FIELD_KEYWORDS.contains(&s.as_str())
            {
                // A missing `}`: let the caller report it.
                return fields;
            }
            match self.field() {
                Ok(f) => {
                    fields.push(f);
                    // Fields may also follow each other on one line: their
                    // keywords are unambiguous.
                    let next_is_field = matches!(self.peek(), Tok::Ident(s) if FIELD_KEYWORDS.contains(&s.as_str()));
                    if !next_is_field
                        && !matches!(
                            self.peek(),
                            Tok::Newline | Tok::Semi | Tok::RBrace | Tok::Eof
                        )
                    {
                        let _ = self.error_here("`;`, a new line or `}` after the field");
                        self.recover_field();
                    }
                }
                Err(Bail) => self.recover_field(),
            }
        }
    }

    fn recover_field(&mut self) {
        self.depth = 0;
        let mut depth = 0i32;
        loop {
            match self.peek() {
                Tok::Eof => return,
                Tok::LParen | Tok::LBracket => depth += 1,
                Tok::RParen | Tok::RBracket => depth -= 1,
                Tok::RBrace if depth <= 0 => return,
                Tok::Newline | Tok::Semi if depth <= 0 => return,
                _ => {}
            }
            self.bump();
        }
    }

    fn field(&mut self) -> PResult<Field> {
        let kw_tok = self.peek().clone();
        let keyword = self.span();
        let Tok::Ident(kw) = kw_tok else {
            return Err(
                self.error_here("a field (`control`, `goal`, `invariant`, `level` or `timeout`)")
            );
        };
        let kind = match kw.as_str() {
            "control" => {
                self.bump();
                if self.is_ident("grammar") {
                    self.bump();
                    FieldKind::Control(Control::Grammar(self.name("a grammar name")?))
                } else {
                    FieldKind::Control(Control::Strategy(self.call("a control strategy")?))
                }
            }
            "goal" => {
                self.bump();
                FieldKind::Goal(self.pred()?)
            }
            "invariant" => {
                self.bump();
                FieldKind::Invariant(self.pred()?)
            }
            "level" => {
                self.bump();
                let level = match self.peek() {
                    Tok::Ident(s) if s == "immediate" => Level::Immediate,
                    Tok::Ident(s) if s == "tactical" => Level::Tactical,
                    Tok::Ident(s) if s == "strategic" => Level::Strategic,
                    _ => return Err(self.error_here("`immediate`, `tactical` or `strategic`")),
                };
                self.bump();
                FieldKind::Level(level)
            }
            "timeout" => {
                self.bump();
                // A sign after the keyword is the number's (the lexer cannot tell `timeout -4`
                // from `z -4`): the resolver then says what is wrong with a negative timeout.
                let sign = match *self.peek() {
                    Tok::Arith(ArithOp::Sub) if matches!(self.peek_at(1), Tok::Number(_)) => {
                        self.bump();
                        -1.0
                    }
                    _ => 1.0,
                };
                match *self.peek() {
                    Tok::Number(n) => {
                        self.bump();
                        FieldKind::Timeout(sign * n)
                    }
                    _ => return Err(self.error_here("a number of seconds")),
                }
            }
            _ => {
                return Err(self
                    .error_here("a field (`control`, `goal`, `invariant`, `level` or `timeout`)"));
            }
        };
        Ok(Field {
            kind,
            keyword,
            span: keyword.to(self.prev_span()),
        })
    }

    /// `NAME` or `NAME(args)`.
    fn call(&mut self, what: &str) -> PResult<Call> {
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

    fn args(&mut self) -> PResult<Vec<Arg>> {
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
    fn value(&mut self) -> PResult<Value> {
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

    fn term(&mut self) -> PResult<Value> {
        let mut lhs = self.unary_value()?;
        while let Tok::Arith(op @ (ArithOp::Mul | ArithOp::Div)) = *self.peek() {
            self.bump();
            let rhs = self.unary_value()?;
            lhs = binary(op, lhs, rhs);
        }
        Ok(lhs)
    }

    fn unary_value(&mut self) -> PResult<Value> {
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

    fn primary(&mut self) -> PResult<Value> {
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
    fn paren_opens_value(&self) -> bool {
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
    fn pred(&mut self) -> PResult<Pred> {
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

    fn conj(&mut self) -> PResult<Pred> {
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

    fn unary(&mut self) -> PResult<Pred> {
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

    fn atom(&mut self) -> PResult<Pred> {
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

    fn condition(&mut self) -> PResult<ConditionDecl> {
        let kw = self.bump().span;
        let name = self.name("a condition name")?;
        self.refuse_keyword(&name, "a condition");
        let pred = if *self.peek() == Tok::Assign {
            self.bump();
            self.skip_newlines();
            Some(self.pred()?)
        } else {
            None
        };
        let end = self.expect(Tok::Semi, "`;` after the condition")?;
        Ok(ConditionDecl {
            name,
            pred,
            span: kw.to(end),
        })
    }

    fn grammar(&mut self) -> PResult<GrammarDecl> {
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
    fn recover_production(&mut self) {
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

    fn production(&mut self) -> PResult<Production> {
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

    fn else_without_conditional(&mut self, note: &str) -> Bail {
        let span = self.span();
        self.diags.push(
            Diagnostic::error("E0006", span, "`else` without a conditional")
                .with_label("no `(σ <> β` before this `else`")
                .with_note(note.to_string()),
        );
        Bail
    }

    fn element(&mut self) -> PResult<Element> {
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

    /// `property NAME = FORMULA;`
    fn property(&mut self) -> PResult<PropertyDecl> {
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
    fn formula_alone(&mut self) -> PResult<Formula> {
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
    fn formula_ended(&mut self, expected: &str) -> Bail {
        let starts_formula = matches!(self.peek(), Tok::Ident(_) | Tok::Not | Tok::LParen);
        let b = self.error_here(expected);
        if starts_formula && let Some(d) = self.diags.last_mut() {
            d.notes.push(
                "formulas are combined with `and`, `or`, `->`, `until` or `since`".to_string(),
            );
        }
        b
    }

    fn unmatched_paren(&mut self) -> Bail {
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
    fn formula(&mut self) -> PResult<Formula> {
        self.enter()?;
        let f = self.implication()?;
        self.leave();
        Ok(f)
    }

    fn binary(op: BinaryOp, lhs: Formula, rhs: Formula) -> Formula {
        let span = lhs.span().to(rhs.span());
        Formula::Binary {
            op,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
            span,
        }
    }

    fn at_word(&mut self, word: &str) -> bool {
        self.skip_newlines();
        self.is_ident(word)
    }

    // implication := disjunction [ "->" implication ]   (right-associative)
    fn implication(&mut self) -> PResult<Formula> {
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
    fn disjunction(&mut self) -> PResult<Formula> {
        let mut lhs = self.conjunction()?;
        while self.at_word("or") {
            self.bump();
            let rhs = self.conjunction()?;
            lhs = Self::binary(BinaryOp::Or, lhs, rhs);
        }
        Ok(lhs)
    }

    // conjunction := temporal { "and" temporal }
    fn conjunction(&mut self) -> PResult<Formula> {
        let mut lhs = self.temporal()?;
        while self.at_word("and") {
            self.bump();
            let rhs = self.temporal()?;
            lhs = Self::binary(BinaryOp::And, lhs, rhs);
        }
        Ok(lhs)
    }

    // temporal := unary [ ("until" | "since") temporal ]   (right-associative)
    fn temporal(&mut self) -> PResult<Formula> {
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
    fn formula_unary(&mut self) -> PResult<Formula> {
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

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum AltEnd {
    Production,
    Paren,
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
