//! Any text given to the parser and analyser: never a panic, never a stack
//! overflow; diagnostics render; for programs that analyse, every enumerated
//! trace is a member with its outcome (the law the property tests check),
//! and an arbitrary trace built from the input is decided without a panic.
//! The input's last line is also read as a formula (`--property`): for a
//! program that analyses, the automaton agrees with the direct evaluation on
//! the enumerated traces, and a counterexample of `verify` is a member that
//! violates the formula.

#![no_main]

use libfuzzer_sys::fuzz_target;
use taskgram_language::{Source, render_all};
use taskgram_traces::automaton::Automaton;
use taskgram_traces::ltl::Formula;
use taskgram_traces::verify::{VerifyOptions, verify};
use taskgram_traces::{Checker, Enumerator, Membership, analyse_source, check};

/// Work allowed to the enumeration and to the byte-driven checker (units of
/// `Machine::with_budget`, a fraction of a microsecond each).
const WORK: u64 = 2_000_000;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let source = Source::new("fuzz.task", text.as_ref());
    // The formula parser on its own, on any text.
    let line = text.lines().last().unwrap_or("");
    let _ = taskgram_language::parser::parse_formula(line);
    let (program, analysis) = match analyse_source(&text) {
        Ok(ok) => ok,
        Err(diags) => {
            let _ = render_all(&diags, &source, false);
            return;
        }
    };
    let _ = render_all(&analysis.diagnostics, &source, false);
    let lang = &analysis.language;
    // Bounded work: parallel strings around recursion make the derivation sets of some
    // small programs grow exponentially, which would trip libFuzzer's timeout.
    let traces: Vec<_> = Enumerator::with_budget(lang, 8, WORK).take(64).collect();
    for (trace, outcome) in &traces {
        let t: Vec<_> = trace.iter().copied().map(Some).collect();
        match check(lang, &t) {
            Membership::Member(outcomes) => assert!(outcomes.contains(outcome)),
            other => panic!("an enumerated trace is not a member: {other:?}"),
        }
    }
    // Short formulas only: the automaton of a long one may legitimately be huge.
    if line.len() <= 120
        && let Ok(ast) = taskgram_language::compile_formula(&program, line)
    {
        let formula = Formula::compile(&ast, lang);
        let mut aut = Automaton::new(&formula);
        for (trace, outcome) in &traces {
            if let Ok(v) = aut.run(trace, *outcome) {
                assert_eq!(
                    v,
                    formula.holds(trace, *outcome),
                    "automaton and direct evaluation disagree"
                );
            }
        }
        let opts = VerifyOptions {
            max_len: 6,
            work_budget: WORK,
        };
        if let Ok(v) = verify(lang, &formula, &opts)
            && let Some((w, o)) = &v.counterexample
        {
            assert!(
                !formula.holds(w, *o),
                "the counterexample satisfies the formula"
            );
            let t: Vec<_> = w.iter().copied().map(Some).collect();
            assert!(
                matches!(check(lang, &t), Membership::Member(os) if os.contains(o)),
                "the counterexample is not a member"
            );
        }
    }
    // A trace chosen by the input's bytes among the events the program knows.
    let n = lang.label_count();
    if n > 0 {
        let mut checker = Checker::with_budget(lang, WORK);
        for b in data.iter().take(256) {
            let expected = checker.expected();
            let pick = if expected.is_empty() || b % 4 == 0 {
                None
            } else {
                Some(expected[*b as usize % expected.len()])
            };
            match pick {
                Some(l) => {
                    let fed = checker.feed(l);
                    if checker.exhausted() {
                        break;
                    }
                    assert!(fed, "an expected event was refused");
                }
                None => break,
            }
        }
        let _ = checker.outcomes();
    }
});
