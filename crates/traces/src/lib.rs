//! Predicted traces of task programs (spec Section 3): static analysis of a
//! program's grammar, membership of a trace in the predicted language
//! (decided without enumerating it), bounded streaming enumeration, and the
//! outcome points of a program with a shortest example trace for each (and
//! which of them cannot happen); and properties of the language in LTLf with
//! past operators (`ltl`), verified over every trace (`verify`) or checked on one
//! realized trace (`realized`); and the program as a Recursive Transition Network
//! to draw (`rtn`, with DOT and Mermaid writers).
//!
//! Depends only on `taskgram-language`; knows nothing of simulation.

pub mod analysis;
pub mod automaton;
pub mod distance;
pub mod enumerate;
pub mod generate;
pub mod lang;
pub mod ltl;
pub mod machine;
pub mod points;
pub mod realized;
pub mod rtn;
pub mod verify;

pub use enumerate::Enumerator;
pub use lang::{Label, Language, Outcome, normalize_event};
pub use machine::{Checker, Membership, check};
pub use points::{ImpossiblePoint, OutcomePoint};
pub use rtn::Rtn;

use taskgram_language::{Diagnostic, Program};

/// A program with its compiled language and everything static analysis
/// found out about it.
#[derive(Debug, Clone)]
pub struct Analysis {
    pub language: Language,
    pub facts: analysis::Facts,
    /// Warnings (errors make [`analyse`] fail).
    pub diagnostics: Vec<Diagnostic>,
    /// Every distinct way the program can end (spec Section 3: every point of the
    /// predicted language).
    pub points: Vec<OutcomePoint>,
    /// The points of `points` that cannot happen when the program runs, with why (a
    /// constant goal, invariant or condition rules out an event they need). Each also
    /// has a `W0208` warning.
    pub impossible: Vec<ImpossiblePoint>,
    /// The events that cannot happen when the program runs (constant predicates).
    pub dead: Vec<points::DeadEvent>,
}

/// Analyse a resolved program. Fails with every diagnostic when any of them
/// is an error (such as a derivation loop that reaches no servo).
pub fn analyse(program: &Program) -> Result<Analysis, Vec<Diagnostic>> {
    let language = Language::new(program);
    let (facts, diagnostics) = analysis::analyse(program, &language);
    if diagnostics.iter().any(Diagnostic::is_error) {
        return Err(diagnostics);
    }
    let mut diagnostics = diagnostics;
    let points = points::predicted_points(&language, &facts);
    let dead = points::dead_events(program, &language);
    let impossible = points::impossible_points(&language, &points, &dead);
    for ip in &impossible {
        let cause = dead
            .iter()
            .find(|d| ip.reason.contains(&d.reason))
            .unwrap_or(&dead[0]);
        diagnostics.push(
            Diagnostic::warning(
                "W0208",
                cause.span,
                format!("outcome point `{}` cannot happen", ip.point.name(&language)),
            )
            .with_label(format!("so `{}` never happens", language.name(cause.label)))
            .with_note(format!("{}; coverage does not ask for it", ip.reason)),
        );
    }
    Ok(Analysis {
        language,
        facts,
        diagnostics,
        points,
        impossible,
        dead,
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
    /// Whether an outcome point can happen when the program runs (see
    /// [`Analysis::impossible`]).
    pub fn is_possible(&self, p: OutcomePoint) -> bool {
        !self.impossible.iter().any(|ip| ip.point == p)
    }

    /// Whether a trace of the language can happen when the program runs: none of its
    /// events is ruled out by a constant predicate ([`Analysis::dead`]).
    pub fn trace_can_happen(&self, events: &[Label]) -> bool {
        !events
            .iter()
            .any(|e| self.dead.iter().any(|d| d.label == *e))
    }

    /// The points a suite can realize: [`Analysis::points`] without the impossible ones.
    pub fn possible_points(&self) -> impl Iterator<Item = OutcomePoint> + '_ {
        self.points.iter().copied().filter(|p| self.is_possible(*p))
    }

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
