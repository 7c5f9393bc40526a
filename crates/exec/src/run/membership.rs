//! Membership of the realized trace in the predicted language, checked event
//! by event as the run goes (the incremental [`Checker`]), and the one
//! description of where a trace left it: [`Defect`].

use crate::interp::TraceEvent;
use std::fmt;
use taskgram_traces::{Checker, Language, Outcome};

/// Where a realized trace left the predicted language. The interpreter derives its trace
/// from the same grammar the language is predicted from, so a defect is a bug of taskgram,
/// never of the program being run.
#[derive(Debug, Clone, PartialEq)]
pub struct Defect {
    /// Events of the trace the language accepted before it left.
    pub matched: usize,
    /// The labels that would have kept the trace a member there.
    pub expected: Vec<String>,
    /// What the language had no room for.
    pub got: Departure,
}

/// What took a realized trace out of the predicted language.
#[derive(Debug, Clone, PartialEq)]
pub enum Departure {
    /// The event after the `matched` ones.
    Event {
        label: String,
        tick: u64,
        time_secs: f64,
    },
    /// Every event was accepted, but the trace ended with an outcome none of its
    /// derivations gives it.
    Outcome {
        outcome: Outcome,
        /// The outcomes the trace can have.
        possible: Vec<Outcome>,
    },
}

impl Defect {
    /// The number (from 1) of the event that left the language; `None` when the outcome did.
    pub fn event_index(&self) -> Option<usize> {
        matches!(self.got, Departure::Event { .. }).then_some(self.matched + 1)
    }

    /// The label of the event that left the language; `None` when the outcome did.
    pub fn event_label(&self) -> Option<&str> {
        match &self.got {
            Departure::Event { label, .. } => Some(label),
            Departure::Outcome { .. } => None,
        }
    }
}

impl fmt::Display for Defect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let expected = if self.expected.is_empty() {
            "none".to_string()
        } else {
            self.expected.join(", ")
        };
        match &self.got {
            Departure::Event {
                label, time_secs, ..
            } => write!(
                f,
                "event {} `{label}` at t = {time_secs:.3} s left the predicted language (expected one of: {expected})",
                self.matched + 1
            ),
            Departure::Outcome { outcome, possible } => {
                let possible: Vec<&str> = possible.iter().map(|o| o.as_str()).collect();
                let possible = if possible.is_empty() {
                    "none".to_string()
                } else {
                    possible.join(", ")
                };
                write!(
                    f,
                    "the realized trace is not a member with outcome {outcome} (possible outcomes: {possible}; events that could have come next: {expected})"
                )
            }
        }
    }
}

/// The realized trace's membership, as far as it has been fed.
#[derive(Debug)]
pub(crate) struct TraceCheck<'l> {
    lang: &'l Language,
    checker: Checker<'l>,
    defect: Option<Defect>,
}

impl<'l> TraceCheck<'l> {
    pub(crate) fn new(lang: &'l Language) -> TraceCheck<'l> {
        TraceCheck {
            lang,
            checker: Checker::new(lang),
            defect: None,
        }
    }

    /// The labels the language allows next, each once.
    fn expected(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .checker
            .expected()
            .iter()
            .map(|l| self.lang.name(*l).to_string())
            .collect();
        names.dedup();
        names
    }

    /// Takes the trace's next event; once the trace has left the language, nothing more.
    pub(crate) fn feed(&mut self, e: &TraceEvent) {
        if self.defect.is_some()
            || self
                .lang
                .label(&e.label)
                .is_some_and(|l| self.checker.feed(l))
        {
            return;
        }
        self.defect = Some(Defect {
            matched: self.checker.matched(),
            expected: self.expected(),
            got: Departure::Event {
                label: e.label.clone(),
                tick: e.tick,
                time_secs: e.time_secs,
            },
        });
    }

    /// After the last event, with the trace's outcome (`None` for an aborted run, which
    /// has none to check): where the trace left the language, if it did.
    pub(crate) fn finish(mut self, outcome: Option<Outcome>) -> Option<Defect> {
        if self.defect.is_none()
            && let Some(o) = outcome
            && !self.checker.outcomes().contains(&o)
        {
            self.defect = Some(Defect {
                matched: self.checker.matched(),
                expected: self.expected(),
                got: Departure::Outcome {
                    outcome: o,
                    possible: self.checker.outcomes(),
                },
            });
        }
        self.defect
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use taskgram_record::EventKind;

    fn language(text: &str) -> Language {
        let (program, _) = taskgram_language::compile(text).expect("the program compiles");
        Language::new(&program)
    }

    fn event(label: &str, tick: u64) -> TraceEvent {
        TraceEvent {
            label: label.into(),
            kind: EventKind::Start,
            subject: String::new(),
            tick,
            time_secs: tick as f64 * 1e-3,
            detail: String::new(),
            decided_by: None,
        }
    }

    const TWO_STEPS: &str = "task P; task Q;\ngrammar g {\n    start s\n    s -> C_P C_Q\n}\n";

    #[test]
    fn a_member_has_no_defect() {
        let lang = language(TWO_STEPS);
        let mut check = TraceCheck::new(&lang);
        for (i, l) in ["C_P", "G_P", "C_Q", "G_Q"].iter().enumerate() {
            check.feed(&event(l, i as u64));
        }
        assert_eq!(check.finish(Some(Outcome::Success)), None);
    }

    #[test]
    fn an_event_out_of_place_is_described_once_with_what_was_expected() {
        let lang = language(TWO_STEPS);
        let mut check = TraceCheck::new(&lang);
        check.feed(&event("C_P", 0));
        check.feed(&event("C_Q", 1500));
        // Later events do not move the defect.
        check.feed(&event("G_Q", 1600));
        let d = check.finish(Some(Outcome::Success)).expect("a defect");
        assert_eq!(d.matched, 1);
        assert_eq!(d.event_index(), Some(2));
        assert_eq!(d.event_label(), Some("C_Q"));
        assert_eq!(d.expected, ["G_P", "¬I_P"]);
        assert_eq!(
            d.to_string(),
            "event 2 `C_Q` at t = 1.500 s left the predicted language (expected one of: G_P, ¬I_P)"
        );
    }

    #[test]
    fn a_label_the_program_does_not_know_is_a_defect() {
        let lang = language(TWO_STEPS);
        let mut check = TraceCheck::new(&lang);
        check.feed(&event("C_X", 0));
        let d = check.finish(None).expect("a defect");
        assert_eq!(d.matched, 0);
        assert_eq!(d.event_label(), Some("C_X"));
        assert_eq!(d.expected, ["C_P"]);
    }

    #[test]
    fn an_outcome_the_trace_cannot_have_is_a_defect() {
        let lang = language(TWO_STEPS);
        let mut check = TraceCheck::new(&lang);
        check.feed(&event("C_P", 0));
        let d = check.finish(Some(Outcome::Success)).expect("a defect");
        assert_eq!(d.matched, 1);
        assert_eq!(d.event_index(), None);
        assert_eq!(d.event_label(), None);
        assert_eq!(
            d.got,
            Departure::Outcome {
                outcome: Outcome::Success,
                possible: vec![Outcome::Nonterminating]
            }
        );
        assert_eq!(
            d.to_string(),
            "the realized trace is not a member with outcome success (possible outcomes: nonterminating; events that could have come next: G_P, ¬I_P)"
        );
        // Between two servos a trace cannot end at all.
        let mut check = TraceCheck::new(&lang);
        check.feed(&event("C_P", 0));
        check.feed(&event("G_P", 1));
        let d = check.finish(Some(Outcome::Failure)).expect("a defect");
        assert_eq!(
            d.to_string(),
            "the realized trace is not a member with outcome failure (possible outcomes: none; events that could have come next: C_Q)"
        );
    }

    #[test]
    fn an_aborted_run_has_no_outcome_to_check() {
        let lang = language(TWO_STEPS);
        let mut check = TraceCheck::new(&lang);
        check.feed(&event("C_P", 0));
        assert_eq!(check.finish(None), None);
    }
}
