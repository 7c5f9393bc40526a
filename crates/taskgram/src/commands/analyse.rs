//! `taskgram analyse FILE`: static analysis and outcome points.

use crate::Format;
use crate::commands::traces::point_examples;
use crate::input::Loaded;
use serde::Serialize;
use std::io::{self, Write};

/// `taskgram analyse --format json` (`docs/schemas/analyse.schema.json`).
#[derive(Debug, Clone, Serialize)]
pub struct AnalyseJson<'a> {
    pub main: &'a str,
    pub finite: bool,
    pub outcome_points: Vec<PointJson<'a>>,
    pub diagnostics: Vec<DiagnosticJson<'a>>,
}

/// An outcome point with a shortest trace that ends there.
#[derive(Debug, Clone, Serialize)]
pub struct PointJson<'a> {
    pub point: String,
    pub outcome: &'static str,
    /// `None` when the search gave up within its bounds.
    pub example: Option<Vec<&'a str>>,
}

/// A warning (or error) of the analysis, with its place.
#[derive(Debug, Clone, Serialize)]
pub struct DiagnosticJson<'a> {
    /// `error` or `warning`.
    pub severity: &'static str,
    /// `W0204`; `taskgram explain CODE` says more.
    pub code: &'static str,
    pub message: &'a str,
    pub file: &'a str,
    /// 1-based.
    pub line: usize,
    /// 1-based, in characters.
    pub column: usize,
}

pub fn run(loaded: &Loaded, format: Format, out: &mut dyn Write) -> io::Result<()> {
    let a = &loaded.analysis;
    let lang = &a.language;
    let examples = point_examples(loaded);
    match format {
        Format::Json => {
            let json = AnalyseJson {
                main: &lang.main_name,
                finite: a.facts.finite,
                outcome_points: examples
                    .iter()
                    .map(|(p, ex)| PointJson {
                        point: p.name(lang),
                        outcome: p.outcome().as_str(),
                        example: ex
                            .as_ref()
                            .map(|w| w.iter().map(|l| lang.name(*l)).collect()),
                    })
                    .collect(),
                diagnostics: a
                    .diagnostics
                    .iter()
                    .map(|d| {
                        let (line, column) = loaded.source.line_col(d.span.start);
                        DiagnosticJson {
                            severity: if d.is_error() { "error" } else { "warning" },
                            code: d.code,
                            message: &d.message,
                            file: &loaded.source.name,
                            line,
                            column,
                        }
                    })
                    .collect(),
            };
            serde_json::to_writer(&mut *out, &json)?;
            writeln!(out)
        }
        Format::Text => {
            writeln!(
                out,
                "{}: main `{}`, {} language, {} outcome points, {} warnings",
                loaded.source.name,
                lang.main_name,
                if a.facts.finite { "finite" } else { "infinite" },
                examples.len(),
                a.diagnostics.len()
            )?;
            crate::commands::traces::write_point_table(lang, &examples, out)?;
            Ok(())
        }
    }
}
