//! Any text given to the parser and analyser: never a panic, never a stack
//! overflow; diagnostics render; for programs that analyse, every enumerated
//! trace is a member with its outcome (the law the property tests check),
//! and an arbitrary trace built from the input is decided without a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use taskgram_language::{Source, render_all};
use taskgram_traces::{Checker, Enumerator, Membership, analyse_source, check};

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
    for (trace, outcome) in Enumerator::new(lang, 8).take(64) {
        let t: Vec<_> = trace.iter().copied().map(Some).collect();
        match check(lang, &t) {
            Membership::Member(outcomes) => assert!(outcomes.contains(&outcome)),
            other => panic!("an enumerated trace is not a member: {other:?}"),
        }
    }
    // A trace chosen by the input's bytes among the events the program knows.
    let n = lang.label_count();
    if n > 0 {
        let mut checker = Checker::new(lang);
        for b in data.iter().take(256) {
            let expected = checker.expected();
            let pick = if expected.is_empty() || b % 4 == 0 {
                None
            } else {
                Some(expected[*b as usize % expected.len()])
            };
            match pick {
                Some(l) => assert!(checker.feed(l), "an expected event was refused"),
                None => break,
            }
        }
        let _ = checker.outcomes();
    }
});
