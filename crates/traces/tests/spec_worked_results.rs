//! The worked results of spec Section 3: the analyser's output must equal these sets.

use std::collections::BTreeSet;
use taskgram_traces::{Enumerator, Membership, Outcome, analyse_source, check};

fn language(src: &str, max_len: usize) -> BTreeSet<(String, Outcome)> {
    let (_, a) = analyse_source(src).unwrap_or_else(|d| panic!("{d:#?}"));
    let lang = &a.language;
    let mut out = BTreeSet::new();
    for (w, o) in Enumerator::new(lang, max_len) {
        let text: Vec<&str> = w.iter().map(|l| lang.name(*l)).collect();
        assert!(out.insert((text.join(" "), o)), "duplicate {text:?} {o}");
    }
    out
}

fn set(items: &[(&str, Outcome)]) -> BTreeSet<(String, Outcome)> {
    items.iter().map(|(w, o)| (w.to_string(), *o)).collect()
}

use Outcome::{Failure as F, Nonterminating as N, Success as S};

const FIG1: &str = "task P;  task Q;  task R;
grammar T {
    start t1
    t1 -> C_P t2
    t2 -> C_Q t3
    t3 -> C_R
}";

#[test]
fn paper_grammar_gives_the_seven_traces_of_equation_2() {
    assert_eq!(
        language(FIG1, 100),
        set(&[
            ("C_P", N),
            ("C_P ¬I_P", F),
            ("C_P G_P C_Q", N),
            ("C_P G_P C_Q ¬I_Q", F),
            ("C_P G_P C_Q G_Q C_R", N),
            ("C_P G_P C_Q G_Q C_R ¬I_R", F),
            ("C_P G_P C_Q G_Q C_R G_R", S),
        ])
    );
}

#[test]
fn conditional_gives_four_traces() {
    let src = "task A; condition holding; grammar g { start s  s -> (holding <> C_A) }";
    assert_eq!(
        language(src, 100),
        set(&[
            ("¬holding", S),
            ("holding C_A", N),
            ("holding C_A ¬I_A", F),
            ("holding C_A G_A", S),
        ])
    );
}

#[test]
fn conditional_with_else_gives_six_traces() {
    let src = "task A; task B; condition c; grammar g { start s  s -> (c <> C_A else C_B) }";
    assert_eq!(
        language(src, 100),
        set(&[
            ("c C_A G_A", S),
            ("¬c C_B G_B", S),
            ("c C_A ¬I_A", F),
            ("¬c C_B ¬I_B", F),
            ("c C_A", N),
            ("¬c C_B", N),
        ])
    );
}

#[test]
fn parallel_of_two_servos_gives_38_traces() {
    let src = "task A; task B; grammar g { start s  s -> (C_A, C_B) }";
    let l = language(src, 100);
    assert_eq!(l.len(), 38);
    let count = |o| l.iter().filter(|(_, x)| *x == o).count();
    assert_eq!((count(S), count(F), count(N)), (6, 18, 14));
    // Each branch keeps its own order (departure 2 from the paper).
    assert!(l.iter().all(|(w, _)| {
        let ev: Vec<&str> = w.split(' ').collect();
        let pos = |e: &str| ev.iter().position(|x| *x == e);
        pos("G_A").is_none_or(|g| pos("C_A").is_some_and(|c| c < g))
    }));
    assert!(l.contains(&("C_A C_B G_B ¬I_A".to_string(), F)));
    assert!(l.contains(&("C_B C_A ¬I_A".to_string(), N)));
}

#[test]
fn composite_task_inherits_its_invariant() {
    let src = "task A;
        task T { control grammar inner }
        grammar inner { start s  s -> C_A }
        main T";
    assert_eq!(
        language(src, 100),
        set(&[
            ("C_T C_A", N),
            ("C_T C_A ¬I_A", F),
            ("C_T C_A ¬I_T", F),
            ("C_T C_A G_A ¬G_T", F),
            ("C_T C_A G_A G_T", S),
        ])
    );
}

#[test]
fn recursion_is_infinite_and_bounded_enumeration_is_exact() {
    let src = "task A; condition more; grammar g { start s  s -> C_A (more <> s) }";
    let (_, a) = analyse_source(src).unwrap();
    assert!(!a.facts.finite);
    let l = language(src, 7);
    assert_eq!(l.len(), 7, "{l:#?}");
    assert!(l.iter().all(|(w, _)| w.split(' ').count() <= 7));
}

#[test]
fn membership_agrees_with_the_worked_results() {
    let (_, a) = analyse_source(FIG1).unwrap();
    let t = |s: &str| {
        a.parse_trace(s)
            .into_iter()
            .map(|(_, l)| l)
            .collect::<Vec<_>>()
    };
    assert_eq!(
        check(&a.language, &t("C_P G_P C_Q")),
        Membership::Member(vec![N])
    );
    assert_eq!(
        check(&a.language, &t("C_P !I_P")),
        Membership::Member(vec![F])
    );
    match check(&a.language, &t("C_P G_P C_R")) {
        Membership::NotMember {
            matched,
            expected,
            got,
        } => {
            assert_eq!(matched, 2);
            assert_eq!(got, Some(2));
            let names: Vec<&str> = expected.iter().map(|l| a.language.name(*l)).collect();
            assert_eq!(names, vec!["C_Q"]);
        }
        m => panic!("{m:?}"),
    }
    match check(&a.language, &t("C_P G_P")) {
        Membership::NotMember {
            matched: 2,
            got: None,
            ..
        } => {}
        m => panic!("{m:?}"),
    }
}
