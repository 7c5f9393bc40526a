//! Any text given to the parser and analyser: never a panic, never a stack
//! overflow; diagnostics render; for programs that analyse, every enumerated
//! trace is a member with its outcome (the law the property tests check),
//! and an arbitrary trace built from the input is decided without a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use taskgram_language::{Source, render_all};
use taskgram_traces::{Checker, Enumerator, Membership, analyse_source, check};

/// Work allowed to the enumeration and to the byte-driven checker (units of
/// `Machine::with_budget`, a fraction of a microsecond each).
const WORK: u64 = 2_000_000;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let source = Source::new("fuzz.task", text.as_ref());
    let (_program, analysis) = match analyse_source(&text) {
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
    for (trace, outcome) in Enumerator::with_budget(lang, 8, WORK).take(64) {
        let t: Vec<_> = trace.iter().copied().map(Some).collect();
        match check(lang, &t) {
            Membership::Member(outcomes) => assert!(outcomes.contains(&outcome)),
            other => panic!("an enumerated trace is not a member: {other:?}"),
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
