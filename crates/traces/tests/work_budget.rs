//! Parallel strings around recursion make the derivation sets of a small program grow
//! exponentially with the trace; the enumeration, the search for examples and a budgeted
//! checker must end, say that they stopped early, and produce only true members.
//! (`taskgram traces` on this program, found by fuzzing, ran for hours before the work
//! budget.)

use taskgram_traces::enumerate::complete_bound;
use taskgram_traces::points::shortest_examples;
use taskgram_traces::{Checker, Enumerator, Membership, OutcomePoint, analyse_source, check};

const BLOWUP: &str = include_str!("../../../tests/data/slow/parallel_recursion.task");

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
fn the_enumeration_stops_at_its_work_budget_and_lists_only_members() {
    let a = analysed();
    let lang = &a.language;
    let budget = 1_000_000;
    let mut e = Enumerator::with_budget(lang, 10, budget);
    let listed: Vec<_> = e.by_ref().collect();
    assert!(e.exhausted(), "bound 10 takes far more than {budget} units");
    assert!(e.work() > budget);
    assert_members(lang, &listed);
}

#[test]
fn a_listing_cut_short_is_a_prefix_of_the_whole_one() {
    let a = analysed();
    let lang = &a.language;
    // Traces of at most 4 events: 12, within about 1.3 million units.
    let mut whole = Enumerator::with_budget(lang, 4, u64::MAX);
    let all: Vec<_> = whole.by_ref().collect();
    assert!(!whole.exhausted());
    assert_eq!(all.len(), 12);
    assert_members(lang, &all);
    let mut cut = Enumerator::with_budget(lang, 4, whole.work() / 2);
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
    let a = analysed();
    let lang = &a.language;
    let mut budgeted = Checker::with_budget(lang, 500);
    let mut free = Checker::new(lang);
    // Feed the first expected event each time: C_A, C_A, ... down the recursion.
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
    // Every trace of at most 4 events takes about 1.3 million units, of at most 5 about 39 million.
    assert_eq!(complete_bound(lang, 10, 2_000_000), Some(4));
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
