//! Predicted traces of task programs (spec Section 3): static analysis of a
//! program's grammar, membership of a trace in the predicted language
//! (decided without enumerating it), bounded streaming enumeration, and the
//! outcome points of a program with a shortest example trace for each.
//!
//! Depends only on `taskgram-language`; knows nothing of simulation.

pub mod analysis;
pub mod enumerate;
pub mod generate;
pub mod lang;
pub mod machine;
pub mod points;

pub use enumerate::Enumerator;
pub use lang::{Label, Language, Outcome, normalize_event};
pub use machine::{Checker, Membership, check};
pub use points::OutcomePoint;

use taskgram_language::{Diagnostic, Program};

/// A program with its compiled language and everything static analysis
/// found out about it.
#[derive(Debug, Clone)]
pub struct Analysis {
    pub language: Language,
    pub facts: analysis::Facts,
    /// Warnings (errors make [`analyse`] fail).
    pub diagnostics: Vec<Diagnostic>,
    /// Every distinct way the program can end.
    pub points: Vec<OutcomePoint>,
}

/// Analyse a resolved program. Fails with every diagnostic when any of them
/// is an error (such as a derivation loop that reaches no servo).
pub fn analyse(program: &Program) -> Result<Analysis, Vec<Diagnostic>> {
    let language = Language::new(program);
    let (facts, diagnostics) = analysis::analyse(program, &language);
    if diagnostics.iter().any(Diagnostic::is_error) {
        return Err(diagnostics);
    }
    let points = points::predicted_points(&language, &facts);
    Ok(Analysis {
        language,
        facts,
        diagnostics,
        points,
    })
}

/// Compile source text and analyse it: the usual entry point.
pub fn analyse_source(text: &str) -> Result<(Program, Analysis), Vec<Diagnostic>> {
    let (program, mut warnings) = taskgram_language::compile_partial(text);
    let Some(program) = program else {
        return Err(warnings);
    };
    if warnings.iter().any(Diagnostic::is_error) {
        // Still report the analyser's errors (derivation loops) in the same
        // run; its warnings could be artefacts of what did not resolve.
        let language = Language::new(&program);
        let (_, diags) = analysis::analyse(&program, &language);
        warnings.extend(diags.into_iter().filter(Diagnostic::is_error));
        return Err(warnings);
    }
    match analyse(&program) {
        Ok(mut a) => {
            warnings.append(&mut a.diagnostics);
            a.diagnostics = warnings;
            Ok((program, a))
        }
        Err(mut errs) => {
            warnings.append(&mut errs);
            Err(warnings)
        }
    }
}

impl Analysis {
    /// Parse a whitespace-separated trace such as `C_P G_P C_Q`; events the
    /// program does not know become `None`.
    pub fn parse_trace(&self, text: &str) -> Vec<(String, Option<Label>)> {
        split_events(text)
            .into_iter()
            .map(|e| {
                let l = self.language.label(&e);
                (normalize_event(&e), l)
            })
            .collect()
    }
}

/// Split a written trace into events. Separators are whitespace and commas;
/// `not X` is one event.
pub fn split_events(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut words = text
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|w| !w.is_empty());
    while let Some(w) = words.next() {
        if w == "not" || w == "¬" || w == "!" {
            if let Some(next) = words.next() {
                out.push(format!("¬{next}"));
            }
        } else {
            out.push(w.to_string());
        }
    }
    out
}
