//! Diagnostics: errors and warnings with a place, rendered as rustc does
//! (file, line, column, the source line and a caret).

use crate::span::{Source, Span};

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    Warning,
    Error,
}

/// A secondary place that helps explain a diagnostic.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

/// One problem found in a source text.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    /// A stable short code (`E0101`, `W0204`), for tests and documentation.
    pub code: &'static str,
    pub message: String,
    pub span: Span,
    /// The text under the caret; defaults to `message` when empty.
    pub label: String,
    pub secondary: Vec<Label>,
    pub notes: Vec<String>,
}

impl Diagnostic {
    pub fn error(code: &'static str, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            span,
            label: String::new(),
            secondary: Vec::new(),
            notes: Vec::new(),
        }
    }

    pub fn warning(code: &'static str, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, span, message)
        }
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Diagnostic {
        self.label = label.into();
        self
    }

    pub fn with_secondary(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.secondary.push(Label {
            span,
            message: message.into(),
        });
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Diagnostic {
        self.notes.push(note.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// `file:line:col: error[E0101]: message`, the one-line form used in
    /// logs and in JSON output.
    pub fn headline(&self, source: &Source) -> String {
        let (line, col) = source.line_col(self.span.start);
        format!(
            "{}:{}:{}: {}[{}]: {}",
            source.name,
            line,
            col,
            self.severity_word(),
            self.code,
            self.message
        )
    }

    fn severity_word(&self) -> &'static str {
        match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }

    /// Render with the source line and a caret under the place. Spans are byte ranges;
    /// [`Source::char_range`] turns them into the character indices ariadne counts in, so
    /// the column it prints and the caret's place are the ones an editor shows, whatever
    /// characters the line holds.
    pub fn render(&self, source: &Source, color: bool) -> String {
        use ariadne::{Config, IndexType, Label as ALabel, Report, ReportKind};
        let kind = match self.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
        };
        let name = source.name.clone();
        let label = if self.label.is_empty() {
            self.message.clone()
        } else {
            self.label.clone()
        };
        let at = |span: Span| (name.clone(), source.char_range(span));
        let mut report = Report::build(kind, at(self.span))
            .with_config(
                Config::default()
                    .with_color(color)
                    .with_index_type(IndexType::Char),
            )
            .with_code(self.code)
            .with_message(&self.message)
            .with_label(ALabel::new(at(self.span)).with_message(label));
        for l in &self.secondary {
            report = report.with_label(ALabel::new(at(l.span)).with_message(&l.message));
        }
        for n in &self.notes {
            report = report.with_note(n);
        }
        let mut out = Vec::new();
        let text = lines_as_counted(&source.text);
        let cache = (name.clone(), ariadne::Source::from(text.as_ref()));
        if report.finish().write(cache, &mut out).is_err() {
            // Rendering into memory cannot fail in practice; fall back to the headline.
            return self.headline(source);
        }
        String::from_utf8_lossy(&out).into_owned()
    }
}

/// The text with the characters ariadne would take for line ends, but [`Source`] (and
/// rustc, toml, editors) do not, shown as spaces: a lone `\r`, vertical tab, form feed,
/// U+0085, U+2028, U+2029. One character for one, so character indices stay; the line
/// numbers of the report then agree with [`Diagnostic::headline`].
fn lines_as_counted(text: &str) -> std::borrow::Cow<'_, str> {
    let exotic = |c: char| {
        matches!(
            c,
            '\r' | '\x0B' | '\x0C' | '\u{85}' | '\u{2028}' | '\u{2029}'
        )
    };
    if !text.contains(exotic) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        let crlf = c == '\r' && chars.peek() == Some(&'\n');
        out.push(if exotic(c) && !crlf { ' ' } else { c });
    }
    std::borrow::Cow::Owned(out)
}

/// Render a list of diagnostics, errors and warnings in source order.
pub fn render_all(diags: &[Diagnostic], source: &Source, color: bool) -> String {
    let mut sorted: Vec<&Diagnostic> = diags.iter().collect();
    sorted.sort_by_key(|d| (d.span.start, std::cmp::Reverse(d.severity)));
    sorted.iter().map(|d| d.render(source, color)).collect()
}
