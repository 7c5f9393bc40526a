//! `taskgram analyse FILE`: static analysis and outcome points.

use crate::Format;
use crate::commands::traces::point_examples;
use crate::input::Loaded;
use serde_json::json;
use std::io::{self, Write};

pub fn run(loaded: &Loaded, format: Format, out: &mut dyn Write) -> io::Result<()> {
    let a = &loaded.analysis;
    let lang = &a.language;
    let examples = point_examples(loaded);
    match format {
        Format::Json => {
            let points: Vec<_> = examples
                .iter()
                .map(|(p, ex)| {
                    json!({
                        "point": p.name(lang),
                        "outcome": p.outcome().as_str(),
                        "possible": a.is_possible(*p),
                        "example": ex.as_ref().map(|w| w.iter().map(|l| lang.name(*l)).collect::<Vec<_>>()),
                    })
                })
                .collect();
            let diagnostics: Vec<_> = a
                .diagnostics
                .iter()
                .map(|d| {
                    let (line, column) = loaded.source.line_col(d.span.start);
                    json!({
                        "severity": if d.is_error() { "error" } else { "warning" },
                        "code": d.code,
                        "message": d.message,
                        "file": loaded.source.name,
                        "line": line,
                        "column": column,
                    })
                })
                .collect();
            writeln!(
                out,
                "{}",
                json!({"main": lang.main_name, "finite": a.facts.finite, "outcome_points": points, "diagnostics": diagnostics})
            )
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
            crate::commands::traces::write_point_table(a, &examples, out)?;
            Ok(())
        }
    }
}
