//! Outcome points that cannot happen, and why: a program's coverage file.
//!
//! Some ways of ending that the grammar predicts cannot happen physically
//! (a goal implied by another evaluated in the same tick, a guarded move
//! that always ends at its goal). No scenario can realize them, so coverage
//! would never reach 100 %. The user says so, once, beside the program:
//! `insert.task` has `insert.coverage.toml`,
//!
//! ```toml
//! [impossible]
//! "¬G_insert" = "insert's goal is part of push_in's goal, evaluated in the same tick"
//! "C_chamfer" = "the guarded descent always ends at its goal"
//! ```
//!
//! Each key is an outcome point as `taskgram analyse` names it (`!` or
//! `not ` for `¬` also work); each value the reason, which reports print.
//! Points so explained are listed as "cannot happen" and not counted by
//! `--require-coverage`, nor are the traces that end at them. A file that
//! names no outcome point of its program is bad input, with its place.

use crate::error::SuiteError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use taskgram_language::{Diagnostic, Source, Span};
use taskgram_traces::{Analysis, OutcomePoint};
use toml::de::{DeTable, DeValue};

/// The coverage file of a program: `NAME.coverage.toml` beside `NAME.task`.
pub fn coverage_file_of(program: &Path) -> PathBuf {
    program.with_extension("coverage.toml")
}

/// What a program's coverage file says.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Impossible {
    /// The file it was read from.
    pub path: String,
    /// Outcome point (as the program names it) → why it cannot happen.
    pub reasons: BTreeMap<String, String>,
}

impl Impossible {
    pub fn reason(&self, point: &str) -> Option<&str> {
        self.reasons.get(point).map(String::as_str)
    }
}

/// Read the coverage file of the program at `program`, if it has one,
/// checking every point it names against the program's `analysis`.
pub fn load(program: &Path, analysis: &Analysis) -> Result<Option<Impossible>, SuiteError> {
    let path = coverage_file_of(program);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(SuiteError::Read { path, source }),
    };
    let source = Source::new(path.display().to_string(), text.clone());
    parse(&text, analysis)
        .map(|reasons| {
            Some(Impossible {
                path: crate::plan::normalize(&path),
                reasons,
            })
        })
        .map_err(|diags| SuiteError::Diagnostics {
            path: path.clone(),
            rendered: taskgram_language::render_all(&diags, &source, false),
            count: diags.len(),
        })
}

/// The `[impossible]` table of a coverage file's `text`, its keys resolved
/// to the program's point names.
pub fn parse(text: &str, analysis: &Analysis) -> Result<BTreeMap<String, String>, Vec<Diagnostic>> {
    let span = |r: std::ops::Range<usize>| Span::new(r.start, r.end);
    let root = DeTable::parse(text).map_err(|e| {
        vec![Diagnostic::error(
            "E0440",
            e.span().map(span).unwrap_or_default(),
            format!("not a coverage file: {}", e.message()),
        )]
    })?;
    let lang = &analysis.language;
    let names: Vec<String> = analysis.points.iter().map(|p| p.name(lang)).collect();
    let mut diags = Vec::new();
    let mut reasons = BTreeMap::new();
    for (key, value) in root.get_ref() {
        if key.get_ref().as_ref() != "impossible" {
            diags.push(
                Diagnostic::error(
                    "E0440",
                    span(key.span()),
                    format!("unknown key `{}` in a coverage file", key.get_ref()),
                )
                .with_note("a coverage file has one table, `[impossible]`: outcome point = \"why it cannot happen\""),
            );
            continue;
        }
        let DeValue::Table(table) = value.get_ref() else {
            diags.push(Diagnostic::error(
                "E0440",
                span(value.span()),
                "`impossible` must be a table: `[impossible]` then `\"¬G_t\" = \"why it cannot happen\"`",
            ));
            continue;
        };
        for (point, why) in table {
            let written = point.get_ref().as_ref();
            let Some(p) =
                OutcomePoint::parse(lang, written).filter(|p| analysis.points.contains(p))
            else {
                diags.push(
                    Diagnostic::error(
                        "E0441",
                        span(point.span()),
                        format!("`{written}` is not an outcome point of the program"),
                    )
                    .with_note(format!("its outcome points: {}", names.join(", "))),
                );
                continue;
            };
            match why.get_ref() {
                DeValue::String(s) if !s.trim().is_empty() => {
                    reasons.insert(p.name(lang), s.trim().to_string());
                }
                _ => diags.push(Diagnostic::error(
                    "E0440",
                    span(why.span()),
                    format!("say why `{written}` cannot happen, in a string"),
                )),
            }
        }
    }
    if diags.is_empty() {
        Ok(reasons)
    } else {
        Err(diags)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PROGRAM: &str = "task P; task Q;\ngrammar T { start t  t -> C_P C_Q }\nmain T";

    fn analysis() -> Analysis {
        taskgram_traces::analyse_source(PROGRAM)
            .map(|(_, a)| a)
            .unwrap_or_else(|d| panic!("{d:?}"))
    }

    #[test]
    fn points_are_read_in_any_spelling_of_negation() {
        let text = "[impossible]\n\"!I_P\" = \"P cannot fail\"\nC_Q = \"Q always ends\"\n";
        let reasons = parse(text, &analysis()).unwrap();
        let got: Vec<(&str, &str)> = reasons
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        assert_eq!(got, [("C_Q", "Q always ends"), ("¬I_P", "P cannot fail")]);
    }

    #[test]
    fn a_name_that_is_no_outcome_point_is_an_error_at_its_place() {
        let text = "[impossible]\nG_P = \"x\"\n";
        let diags = parse(text, &analysis()).unwrap_err();
        assert_eq!(diags.len(), 1);
        assert_eq!(diags[0].code, "E0441");
        assert_eq!(&text[diags[0].span.start..diags[0].span.end], "G_P");
        assert!(diags[0].notes[0].contains("¬I_Q"), "{:?}", diags[0].notes);
    }

    #[test]
    fn unknown_keys_empty_reasons_and_bad_toml_are_errors() {
        let a = analysis();
        let d = parse("[impossibel]\n", &a).unwrap_err();
        assert_eq!((d[0].code, d[0].span.start), ("E0440", 1));
        let d = parse("[impossible]\nC_P = \"\"\n", &a).unwrap_err();
        assert!(d[0].message.contains("say why `C_P`"), "{}", d[0].message);
        let d = parse("impossible = 3\n", &a).unwrap_err();
        assert!(d[0].message.contains("must be a table"));
        let d = parse("[impossible\n", &a).unwrap_err();
        assert!(d[0].message.starts_with("not a coverage file"));
    }
}
