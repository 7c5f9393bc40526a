//! Membership of very long traces in bounded memory: the checker's arena of
//! configurations is compacted to what is live, so a million-event trace of
//! a recursive program does not keep every configuration it ever passed.

use taskgram_traces::machine::CHECKER_ARENA_LIMIT;
use taskgram_traces::{Checker, Outcome, analyse_source};

/// Two nested recursions side by side: `a` climbs and descends a sawtooth
/// while `b` climbs one step per tooth, so the parallel string passes through
/// about a million distinct (depth of a, depth of b) configurations, while
/// only a few thousand are live at any time.
const TWO_COUNTERS: &str = "task A; task B; task C; task D;
grammar g {
    start s
    s -> (a, b)
    a -> C_A a C_B a | eps
    b -> C_C b C_D b | eps
}";

#[test]
fn a_million_event_trace_is_checked_with_a_bounded_arena() {
    let (_, analysis) = analyse_source(TWO_COUNTERS).unwrap_or_else(|d| panic!("{d:#?}"));
    let lang = &analysis.language;
    let l = |name: &str| lang.label(name).unwrap();
    let [ca, ga, cb, gb, cc, gc, cd, gd] =
        ["C_A", "G_A", "C_B", "G_B", "C_C", "G_C", "C_D", "G_D"].map(l);
    let (rounds, tooth) = (1000, 250);
    let mut checker = Checker::new(lang);
    let mut largest = 0;
    let mut fed = 0usize;
    let mut feed = |checker: &mut Checker<'_>, pair: [_; 2]| {
        for e in pair {
            assert!(checker.feed(e), "event {fed} was refused");
            fed += 1;
            largest = largest.max(checker.arena_size());
        }
    };
    for _ in 0..rounds {
        feed(&mut checker, [cc, gc]);
        for _ in 0..tooth {
            feed(&mut checker, [ca, ga]);
        }
        for _ in 0..tooth {
            feed(&mut checker, [cb, gb]);
        }
    }
    for _ in 0..rounds {
        feed(&mut checker, [cd, gd]);
    }
    assert!(fed >= 1_000_000, "only {fed} events");
    assert_eq!(checker.outcomes(), vec![Outcome::Success]);
    // Without compaction the arena would hold over a million configurations.
    assert!(
        checker.compactions() >= 10,
        "{} compactions",
        checker.compactions()
    );
    assert!(
        largest <= CHECKER_ARENA_LIMIT,
        "the arena grew to {largest} configurations (limit {CHECKER_ARENA_LIMIT})"
    );
}
