//! Recursive-descent parser with error recovery: it never panics, and it
//! reports every syntax error it can find in one pass.

mod expr;
mod formula;
mod grammar;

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
}
