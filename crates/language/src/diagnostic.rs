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

    /// Render with the source line and a caret under the place.
    pub fn render(&self, source: &Source, color: bool) -> String {
        use ariadne::{Config, IndexType, Label as ALabel, Report, ReportKind};
        let kind = match self.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
        };
        let name = source.name.clone();
        let range = |s: Span| {
            let end = s.end.max(s.start).min(source.text.len());
            let start = s.start.min(end);
            // ariadne wants a non-empty range to draw a caret.
            if start == end && end < source.text.len() {
                start..end + 1
            } else {
                start..end
            }
        };
        let label = if self.label.is_empty() {
            self.message.clone()
        } else {
            self.label.clone()
        };
        let mut report = Report::build(kind, (name.clone(), range(self.span)))
            .with_config(
                Config::default()
                    .with_color(color)
                    .with_index_type(IndexType::Byte),
            )
            .with_code(self.code)
            .with_message(&self.message)
            .with_label(ALabel::new((name.clone(), range(self.span))).with_message(label));
        for l in &self.secondary {
            report = report
                .with_label(ALabel::new((name.clone(), range(l.span))).with_message(&l.message));
        }
        for n in &self.notes {
            report = report.with_note(n);
        }
        let mut out = Vec::new();
        let cache = (name, ariadne::Source::from(source.text.as_str()));
        if report.finish().write(cache, &mut out).is_err() {
            // Rendering into memory cannot fail in practice; fall back to the headline.
            return self.headline(source);
        }
        String::from_utf8_lossy(&out).into_owned()
    }
}

/// Render a list of diagnostics, errors and warnings in source order.
pub fn render_all(diags: &[Diagnostic], source: &Source, color: bool) -> String {
    let mut sorted: Vec<&Diagnostic> = diags.iter().collect();
    sorted.sort_by_key(|d| (d.span.start, std::cmp::Reverse(d.severity)));
    sorted.iter().map(|d| d.render(source, color)).collect()
}
