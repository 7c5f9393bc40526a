//! The program's properties checked on one trace (spec Section 7: `run` and `test`
//! check the realized trace): each formula's automaton stepped through the trace's
//! events, with the reference evaluation of [`Formula::holds`] for a formula whose
//! automaton grows past its bound.

use crate::automaton::Automaton;
use crate::lang::{Label, Language, Outcome};
use crate::ltl::Formula;
use taskgram_language::Program;

/// One property's verdict on one trace.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TraceVerdict {
    pub name: String,
    /// As `taskgram verify` prints it.
    pub formula: String,
    pub holds: bool,
}

/// Every property of `program`, in file order, checked on `events` ending with `outcome`.
pub fn check_properties(
    program: &Program,
    lang: &Language,
    events: &[Label],
    outcome: Outcome,
) -> Vec<TraceVerdict> {
    program
        .properties
        .iter()
        .map(|p| {
            let formula = Formula::compile(&p.formula, lang);
            let holds = Automaton::new(&formula)
                .run(events, outcome)
                .unwrap_or_else(|_| formula.holds(events, outcome));
            TraceVerdict {
                name: p.name.clone(),
                formula: p.formula.to_string(),
                holds,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analyse_source;

    const PROGRAM: &str = "
task P;  task Q;  task R;
grammar T {
    start t1
    t1 -> C_P t2
    t2 -> C_Q t3
    t3 -> C_R
}
property slide_after_touch = always (C_R -> once G_Q);
property q_fails_cleanly = always (¬I_Q -> failure);
property ends_well = eventually success;
";

    fn verdicts(trace: &str, outcome: Outcome) -> Vec<(String, bool)> {
        let (program, analysis) = analyse_source(PROGRAM).expect("compiles");
        let lang = &analysis.language;
        let events: Vec<Label> = crate::split_events(trace)
            .iter()
            .map(|e| lang.label(&crate::normalize_event(e)).expect("a label"))
            .collect();
        check_properties(&program, lang, &events, outcome)
            .into_iter()
            .map(|v| (v.name, v.holds))
            .collect()
    }

    #[test]
    fn properties_are_decided_on_the_trace_in_file_order() {
        let v = verdicts("C_P G_P C_Q G_Q C_R G_R", Outcome::Success);
        assert_eq!(
            v,
            [
                ("slide_after_touch".into(), true),
                ("q_fails_cleanly".into(), true),
                ("ends_well".into(), true),
            ]
        );
        // A failure of Q: the first two hold, `eventually success` is violated.
        let v = verdicts("C_P G_P C_Q ¬I_Q", Outcome::Failure);
        assert_eq!(
            v.iter().map(|x| x.1).collect::<Vec<_>>(),
            [true, true, false]
        );
        // Q never ends: nonterminating violates `eventually success` only.
        let v = verdicts("C_P G_P C_Q", Outcome::Nonterminating);
        assert_eq!(
            v.iter().map(|x| x.1).collect::<Vec<_>>(),
            [true, true, false]
        );
    }

    #[test]
    fn the_automaton_agrees_with_the_reference_evaluation() {
        let (program, analysis) = analyse_source(PROGRAM).expect("compiles");
        let lang = &analysis.language;
        for (trace, outcome) in [
            ("C_P ¬I_P", Outcome::Failure),
            ("C_P G_P C_Q ¬I_Q", Outcome::Failure),
            ("C_P G_P C_Q G_Q C_R ¬I_R", Outcome::Failure),
            ("C_P", Outcome::Nonterminating),
        ] {
            let events: Vec<Label> = crate::split_events(trace)
                .iter()
                .map(|e| lang.label(&crate::normalize_event(e)).expect("a label"))
                .collect();
            for (v, p) in check_properties(&program, lang, &events, outcome)
                .iter()
                .zip(&program.properties)
            {
                let f = Formula::compile(&p.formula, lang);
                assert_eq!(v.holds, f.holds(&events, outcome), "{} on {trace}", v.name);
            }
        }
    }
}
