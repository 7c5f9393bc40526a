//! The lexer: source text to tokens. Never fails; bad characters become
//! `Tok::Error` tokens that the parser reports.

use crate::span::Span;

#[derive(Debug, Clone, PartialEq)]
pub enum Tok {
    Ident(String),
    Number(f64),
    Str(String),
    /// `->`
    Arrow,
    /// `|`
    Pipe,
    LParen,
    RParen,
    LBrace,
    RBrace,
    LBracket,
    RBracket,
    Comma,
    Semi,
    Colon,
    /// `=`
    Assign,
    /// `<>` or `◇`
    Diamond,
    /// `¬` or `!`
    Not,
    /// `ε`
    Epsilon,
    Cmp(CmpOp),
    /// `+`, `-`, `*`, `/` between values (a sign directly before a number where no value
    /// ends is part of the number: `set = -10`).
    Arith(ArithOp),
    /// `.`, between an object and its signal (`peg.z`).
    Dot,
    Newline,
    /// A character that starts no token; the string is what was seen.
    Error(String),
    Eof,
}

/// Comparison operators in predicates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

impl CmpOp {
    pub fn as_str(self) -> &'static str {
        match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
            CmpOp::Eq => "==",
            CmpOp::Ne => "!=",
        }
    }
}

/// Arithmetic operators in values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArithOp {
    Add,
    Sub,
    Mul,
    Div,
}

impl ArithOp {
    pub fn as_str(self) -> &'static str {
        match self {
            ArithOp::Add => "+",
            ArithOp::Sub => "-",
            ArithOp::Mul => "*",
            ArithOp::Div => "/",
        }
    }

    /// Binding strength: `*` and `/` bind tighter than `+` and `-`.
    pub fn precedence(self) -> u8 {
        match self {
            ArithOp::Add | ArithOp::Sub => 1,
            ArithOp::Mul | ArithOp::Div => 2,
        }
    }
}

impl Tok {
    /// Whether a value can end with this token, so that a `-` after it is an operator
    /// (`z-0.05`) rather than the sign of a number (`= -0.05`).
    fn ends_value(&self) -> bool {
        matches!(
            self,
            Tok::Ident(_) | Tok::Number(_) | Tok::Str(_) | Tok::RParen | Tok::RBracket
        )
    }

    /// How the token reads in an error message.
    pub fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Number(n) => format!("number `{n}`"),
            Tok::Str(s) => format!("string {s:?}"),
            Tok::Arrow => "`->`".into(),
            Tok::Pipe => "`|`".into(),
            Tok::LParen => "`(`".into(),
            Tok::RParen => "`)`".into(),
            Tok::LBrace => "`{`".into(),
            Tok::RBrace => "`}`".into(),
            Tok::LBracket => "`[`".into(),
            Tok::RBracket => "`]`".into(),
            Tok::Comma => "`,`".into(),
            Tok::Semi => "`;`".into(),
            Tok::Colon => "`:`".into(),
            Tok::Assign => "`=`".into(),
            Tok::Diamond => "`<>`".into(),
            Tok::Not => "`¬`".into(),
            Tok::Epsilon => "`ε`".into(),
            Tok::Cmp(op) => format!("`{}`", op.as_str()),
            Tok::Arith(op) => format!("`{}`", op.as_str()),
            Tok::Dot => "`.`".into(),
            Tok::Newline => "end of line".into(),
            Tok::Error(s) => format!("`{s}`"),
            Tok::Eof => "end of file".into(),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Token {
    pub tok: Tok,
    pub span: Span,
}

/// Split `text` into tokens. The last token is always `Eof`.
pub fn lex(text: &str) -> Vec<Token> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let push = |out: &mut Vec<Token>, tok, s, e| {
        out.push(Token {
            tok,
            span: Span::new(s, e),
        })
    };
    while i < bytes.len() {
        let c = text[i..].chars().next().unwrap_or('\0');
        let start = i;
        let len = c.len_utf8();
        match c {
            '\n' => {
                push(&mut out, Tok::Newline, i, i + 1);
                i += 1;
            }
            c if c.is_whitespace() => i += len,
            '#' => i = skip_line(bytes, i),
            '/' if bytes.get(i + 1) == Some(&b'/') => i = skip_line(bytes, i),
            '-' if bytes.get(i + 1) == Some(&b'>') => {
                push(&mut out, Tok::Arrow, i, i + 2);
                i += 2;
            }
            '<' if bytes.get(i + 1) == Some(&b'>') => {
                push(&mut out, Tok::Diamond, i, i + 2);
                i += 2;
            }
            '<' | '>' | '=' | '!' => {
                let eq = bytes.get(i + 1) == Some(&b'=');
                let tok = match (c, eq) {
                    ('<', false) => Tok::Cmp(CmpOp::Lt),
                    ('<', true) => Tok::Cmp(CmpOp::Le),
                    ('>', false) => Tok::Cmp(CmpOp::Gt),
                    ('>', true) => Tok::Cmp(CmpOp::Ge),
                    ('=', false) => Tok::Assign,
                    ('=', true) => Tok::Cmp(CmpOp::Eq),
                    ('!', false) => Tok::Not,
                    _ => Tok::Cmp(CmpOp::Ne),
                };
                let n = if eq { 2 } else { 1 };
                push(&mut out, tok, i, i + n);
                i += n;
            }
            '◇' => {
                push(&mut out, Tok::Diamond, i, i + len);
                i += len;
            }
            '¬' => {
                push(&mut out, Tok::Not, i, i + len);
                i += len;
            }
            'ε' => {
                push(&mut out, Tok::Epsilon, i, i + len);
                i += len;
            }
            '|' | '(' | ')' | '{' | '}' | '[' | ']' | ',' | ';' | ':' => {
                let tok = match c {
                    '|' => Tok::Pipe,
                    '(' => Tok::LParen,
                    ')' => Tok::RParen,
                    '{' => Tok::LBrace,
                    '}' => Tok::RBrace,
                    '[' => Tok::LBracket,
                    ']' => Tok::RBracket,
                    ',' => Tok::Comma,
                    ';' => Tok::Semi,
                    _ => Tok::Colon,
                };
                push(&mut out, tok, i, i + 1);
                i += 1;
            }
            '"' => {
                let mut j = i + 1;
                while j < bytes.len() && bytes[j] != b'"' && bytes[j] != b'\n' {
                    j += 1;
                }
                if j < bytes.len() && bytes[j] == b'"' {
                    push(&mut out, Tok::Str(text[i + 1..j].to_string()), i, j + 1);
                    i = j + 1;
                } else {
                    push(&mut out, Tok::Error("unterminated string".into()), i, j);
                    i = j;
                }
            }
            c if c.is_ascii_digit()
                || (c == '.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit))
                || ((c == '-' || c == '+')
                    && !out.last().is_some_and(|t: &Token| t.tok.ends_value())
                    && bytes
                        .get(i + 1)
                        .is_some_and(|b| b.is_ascii_digit() || *b == b'.')) =>
            {
                let mut j = i + 1;
                while j < bytes.len() {
                    let b = bytes[j];
                    let exp_sign = (b == b'-' || b == b'+') && matches!(bytes[j - 1], b'e' | b'E');
                    if b.is_ascii_digit()
                        || b == b'.'
                        || b == b'e'
                        || b == b'E'
                        || b == b'_'
                        || exp_sign
                    {
                        j += 1;
                    } else {
                        break;
                    }
                }
                let raw: String = text[i..j].chars().filter(|c| *c != '_').collect();
                match raw.parse::<f64>() {
                    Ok(n) => push(&mut out, Tok::Number(n), i, j),
                    Err(_) => push(&mut out, Tok::Error(text[i..j].to_string()), i, j),
                }
                i = j;
            }
            '+' | '-' | '*' | '/' => {
                let op = match c {
                    '+' => ArithOp::Add,
                    '-' => ArithOp::Sub,
                    '*' => ArithOp::Mul,
                    _ => ArithOp::Div,
                };
                push(&mut out, Tok::Arith(op), i, i + 1);
                i += 1;
            }
            '.' => {
                push(&mut out, Tok::Dot, i, i + 1);
                i += 1;
            }
            c if c.is_ascii_alphabetic() => {
                let mut j = i + 1;
                while j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || bytes[j] == b'_') {
                    j += 1;
                }
                push(&mut out, Tok::Ident(text[i..j].to_string()), i, j);
                i = j;
            }
            other => {
                push(&mut out, Tok::Error(other.to_string()), start, start + len);
                i += len;
            }
        }
    }
    push(&mut out, Tok::Eof, text.len(), text.len());
    out
}

fn skip_line(bytes: &[u8], mut i: usize) -> usize {
    while i < bytes.len() && bytes[i] != b'\n' {
        i += 1;
    }
    i
}
