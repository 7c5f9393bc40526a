//! The work budget: the enumeration, the search for examples and a budgeted checker must
//! end, say that they stopped early, and produce only true members.
//! `parallel_recursion.task` (found by fuzzing: `taskgram traces` on it ran for hours before
//! the work budget) made the unpacked derivation sets grow tenfold per event; with parallel
//! strings packed (issue 18) it lists whole at the default bound, and the budget is tested
//! on it with smaller budgets or longer bounds, on `wide_parallel.task` (a language of tens
//! of millions of traces) at the default budget, and on a grammar whose derivations the
//! machine keeps apart (one stack each) for the checker.

use taskgram_traces::enumerate::{DEFAULT_WORK_BUDGET, complete_bound};
use taskgram_traces::points::shortest_examples;
use taskgram_traces::{Checker, Enumerator, Membership, OutcomePoint, analyse_source, check};

const BLOWUP: &str = include_str!("../../../tests/data/slow/parallel_recursion.task");
const WIDE: &str = include_str!("../../../tests/data/slow/wide_parallel.task");
/// Every `C_A G_A` may be the start of either alternative, and each choice leaves a
/// different pending `C_A` or `C_B` on the stack: 2^k derivations after k of them, all with
/// different futures (the machine keeps one stack per derivation, not Earley's items).
const MIRROR: &str = "task A; task B; grammar g { start s  s -> C_A s C_A | C_A s C_B | eps }";

fn analysed() -> taskgram_traces::Analysis {
    analyse_source(BLOWUP)
        .unwrap_or_else(|d| panic!("{d:#?}"))
        .1
}

fn assert_members(
    lang: &taskgram_traces::Language,
    listed: &[(Vec<taskgram_traces::Label>, taskgram_traces::Outcome)],
) {
    for (w, o) in listed {
        let t: Vec<_> = w.iter().copied().map(Some).collect();
        match check(lang, &t) {
            Membership::Member(os) => assert!(os.contains(o), "{w:?} is a member but not {o}"),
            other => panic!("listed {w:?} is not a member: {other:?}"),
        }
    }
}

#[test]
fn parallel_recursion_lists_whole_at_the_default_bound_within_the_default_budget() {
    let a = analysed();
    let lang = &a.language;
    // The unpacked machine needed 1.25 million units for bound 4 and ran out of the
    // default budget at bound 5; the counts up to 5 are the unpacked machine's (12, 34),
    // at 6 the set equations' (tests/reference_semantics.rs).
    for (bound, traces) in [(4, 12), (5, 34), (6, 100), (10, 41_562)] {
        let mut e = Enumerator::new(lang, bound);
        let listed: Vec<_> = e.by_ref().collect();
        assert!(!e.exhausted(), "bound {bound}: {} units", e.work());
        assert!(e.work() <= DEFAULT_WORK_BUDGET);
        assert!(e.longer_exists());
        assert_eq!(listed.len(), traces, "bound {bound}");
        if bound <= 6 {
            assert_members(lang, &listed);
        } else {
            // Every 100th, to keep the test short.
            let sample: Vec<_> = listed.iter().step_by(100).cloned().collect();
            assert_members(lang, &sample);
        }
    }
}

#[test]
fn the_enumeration_stops_at_its_work_budget_and_lists_only_members() {
    let a = analysed();
    let lang = &a.language;
    let budget = 1_000_000;
    let mut e = Enumerator::with_budget(lang, 10, budget);
    let listed: Vec<_> = e.by_ref().collect();
    assert!(e.exhausted(), "bound 10 takes about 3 million units");
    assert!(e.work() > budget);
    assert_members(lang, &listed);
}

#[test]
fn a_language_of_tens_of_millions_of_traces_spends_the_default_budget() {
    let (_, a) = analyse_source(WIDE).unwrap_or_else(|d| panic!("{d:#?}"));
    let lang = &a.language;
    let mut e = Enumerator::new(lang, 12);
    let mut sample = Vec::new();
    let mut listed = 0usize;
    for t in e.by_ref() {
        if listed.is_multiple_of(100_000) {
            sample.push(t);
        }
        listed += 1;
    }
    assert!(e.exhausted(), "{listed} traces in {} units", e.work());
    assert!(e.work() > DEFAULT_WORK_BUDGET);
    assert!(listed > 1_000_000, "{listed}");
    assert_members(lang, &sample);
}

#[test]
fn a_listing_cut_short_is_a_prefix_of_the_whole_one() {
    let a = analysed();
    let lang = &a.language;
    // Traces of at most 7 events: 293, within about 20,000 units.
    let mut whole = Enumerator::with_budget(lang, 7, u64::MAX);
    let all: Vec<_> = whole.by_ref().collect();
    assert!(!whole.exhausted());
    assert_eq!(all.len(), 293);
    assert_members(lang, &all);
    let mut cut = Enumerator::with_budget(lang, 7, whole.work() / 2);
    let part: Vec<_> = cut.by_ref().collect();
    assert!(cut.exhausted());
    assert!(part.len() < all.len(), "{} of {}", part.len(), all.len());
    assert_eq!(part[..], all[..part.len()]);
}

#[test]
fn the_search_for_examples_ends_and_its_examples_are_members_at_their_points() {
    let a = analysed();
    let lang = &a.language;
    let examples = shortest_examples(lang, &a.points, 200, 200_000);
    assert_eq!(examples.len(), a.points.len());
    let found: Vec<_> = examples
        .iter()
        .filter_map(|(p, w)| Some((*p, w.clone()?)))
        .collect();
    assert!(
        !found.is_empty(),
        "the shortest traces (a few events) are found before the budget"
    );
    for (p, w) in found {
        let t: Vec<_> = w.iter().copied().map(Some).collect();
        let Membership::Member(outcomes) = check(lang, &t) else {
            panic!("example {w:?} of {} is not a member", p.name(lang));
        };
        assert!(
            outcomes
                .iter()
                .any(|o| OutcomePoint::of_trace(lang, &w, *o) == p),
            "example {w:?} does not end at {}",
            p.name(lang)
        );
    }
}

#[test]
fn a_budgeted_checker_refuses_events_once_spent_and_an_unbudgeted_one_never_is() {
    let (_, a) = analyse_source(MIRROR).unwrap_or_else(|d| panic!("{d:#?}"));
    let lang = &a.language;
    let mut budgeted = Checker::with_budget(lang, 500);
    let mut free = Checker::new(lang);
    // Feed the first expected event each time: C_A G_A C_A G_A ... down the recursion.
    let mut fed = 0;
    while fed < 40 && !budgeted.exhausted() {
        let e = budgeted.expected()[0];
        assert!(budgeted.feed(e) || budgeted.exhausted());
        fed += 1;
    }
    assert!(budgeted.exhausted(), "40 events take more than 500 units");
    let e = free.expected()[0];
    assert!(!budgeted.feed(e), "a spent checker takes nothing");
    assert!(free.feed(e));
    assert!(!free.exhausted());
}

#[test]
fn the_longest_bound_that_lists_whole_within_a_budget_is_found() {
    let a = analysed();
    let lang = &a.language;
    // The listings of at most 0 to 9 events take about 0.64 million units together, of at
    // most 10 about 3 million, of at most 11 about 17 million.
    assert_eq!(complete_bound(lang, 10, 2_000_000), Some(9));
    assert_eq!(complete_bound(lang, 10, DEFAULT_WORK_BUDGET), Some(10));
    assert_eq!(complete_bound(lang, 3, u64::MAX), Some(3));
    assert_eq!(complete_bound(lang, 10, 0), None);
    // A finite language lists whole at its longest trace's length.
    let (_, fig1) = analyse_source("task P; task Q; grammar T { start t  t -> C_P C_Q }")
        .unwrap_or_else(|d| panic!("{d:#?}"));
    assert_eq!(
        complete_bound(&fig1.language, usize::MAX, u64::MAX),
        Some(4)
    );
}
