//! Byte spans into source text, and line/column lookup.
//!
//! Every span of this workspace is a byte range (the lexer's, and toml's for
//! scenario files), and a byte range from a library need not fall on
//! character boundaries (toml points *into* a multi-byte character it
//! refuses). [`Source`] is the one place that turns a span into what people
//! and the renderer count: characters. Lines end at `\n` only (a `\r\n` is
//! one line end), as rustc, toml and editors count them.

/// A half-open byte range `start..end` into one source text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

/// A source text with a name (usually its path), able to turn byte offsets
/// into 1-based line and column numbers.
#[derive(Debug, Clone)]
pub struct Source {
    pub name: String,
    pub text: String,
    line_starts: Vec<usize>,
}

impl Source {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Source {
        let text = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Source {
            name: name.into(),
            text,
            line_starts,
        }
    }

    /// 1-based line and column (in characters, as an editor shows it) of a byte offset.
    /// An offset inside a character is that character's; one past the end is the end.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = self.at_eof(self.text.floor_char_boundary(offset));
        let line = match self.line_starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = self.line_starts[line];
        let col = self.text[start..offset].chars().count();
        (line + 1, col + 1)
    }

    /// A span as the whole characters it touches, clamped to the text: a start inside a
    /// character moves back to it, an end inside one moves past it.
    pub fn char_aligned(&self, span: Span) -> Span {
        let end = self.text.ceil_char_boundary(span.end.max(span.start));
        let start = self.text.floor_char_boundary(span.start.min(end));
        let start = self.at_eof(start);
        Span::new(start, end.max(start))
    }

    /// The end of a text that ends with a line end is the end of its last line (where an
    /// editor puts "unexpected end of file"), not the start of a line that is not there.
    fn at_eof(&self, offset: usize) -> usize {
        if offset != self.text.len() {
            offset
        } else if self.text.ends_with("\r\n") {
            offset - 2
        } else if self.text.ends_with('\n') {
            offset - 1
        } else {
            offset
        }
    }

    /// The character indices of a span (see [`Source::char_aligned`]), what the renderer
    /// counts in. An empty span covers the character after it, if any, so that it has a
    /// caret to draw.
    pub fn char_range(&self, span: Span) -> std::ops::Range<usize> {
        let Span { start, mut end } = self.char_aligned(span);
        if start == end && end < self.text.len() {
            end = self.text.ceil_char_boundary(end + 1);
        }
        let start_char = self.text[..start].chars().count();
        start_char..start_char + self.text[start..end].chars().count()
    }

    /// The text of a span.
    pub fn slice(&self, span: Span) -> &str {
        self.text.get(span.start..span.end).unwrap_or("")
    }
}
