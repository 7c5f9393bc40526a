//! Property tests of `verify` (spec Section 7) on random programs and random formulas
//! (past operators, outcomes, the empty trace among the traces):
//!
//! - on finite programs, the automaton agrees with the direct evaluation of the formula
//!   on every trace, and `verify` holds exactly when every trace satisfies the formula;
//!   otherwise its counterexample is a member, violates the formula, and is as short as
//!   the shortest violating trace;
//! - on recursive programs without parallel strings around recursion, `verify` is exact
//!   (no bound) and agrees with bounded enumeration;
//! - on programs with parallel strings around recursion, `verify` explores up to its
//!   bound and agrees with enumeration up to the same bound.

mod common;

use common::{program_strategy, render};
use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use std::cell::Cell;
use taskgram_traces::automaton::Automaton;
use taskgram_traces::ltl::Formula;
use taskgram_traces::verify::{Method, VerifyOptions, parallel_around_recursion, verify};
use taskgram_traces::{Enumerator, Label, Membership, Outcome, analyse_source, check};

/// A random formula, rendered with parentheses around every operand so that the text
/// means this tree whatever the precedences (the parser's precedence has its own tests).
#[derive(Clone, Debug)]
enum F {
    Atom(&'static str),
    Unary(&'static str, Box<F>),
    Binary(&'static str, Box<F>, Box<F>),
}

impl F {
    fn text(&self) -> String {
        match self {
            F::Atom(a) => a.to_string(),
            F::Unary(op, a) => format!("{op} ({})", a.text()),
            F::Binary(op, a, b) => format!("({}) {op} ({})", a.text(), b.text()),
        }
    }
}

fn formula_strategy() -> impl Strategy<Value = F> {
    let labels = [
        "C_A", "G_A", "¬I_A", "C_B", "G_B", "¬I_B", "C_T", "G_T", "¬I_T", "¬G_T", "x", "¬x", "y",
        "¬y", "!I_A",
    ];
    let leaf = prop_oneof![
        6 => prop::sample::select(labels.to_vec()).prop_map(F::Atom),
        2 => prop::sample::select(vec!["success", "failure", "nonterminating"]).prop_map(F::Atom),
        1 => prop::sample::select(vec!["true", "false"]).prop_map(F::Atom),
    ];
    leaf.prop_recursive(3, 10, 2, |inner| {
        prop_oneof![
            (
                prop::sample::select(vec![
                    "not",
                    "always",
                    "eventually",
                    "next",
                    "once",
                    "historically"
                ]),
                inner.clone()
            )
                .prop_map(|(op, a)| F::Unary(op, Box::new(a))),
            (
                prop::sample::select(vec!["and", "or", "->", "until", "since"]),
                inner.clone(),
                inner
            )
                .prop_map(|(op, a, b)| F::Binary(op, Box::new(a), Box::new(b))),
        ]
    })
}

/// A fixed seed: every run checks the same programs (see `reference_semantics.rs`).
fn runner(cases: u32) -> TestRunner {
    let mut config = ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        config.rng_seed = proptest::test_runner::RngSeed::Fixed(16);
    }
    TestRunner::new(config)
}

const OPTS: VerifyOptions = VerifyOptions {
    max_len: 8,
    work_budget: 20_000_000,
};

/// Finite programs with more traces are skipped: the direct evaluation of every trace
/// is the reference, and is slow.
const MAX_TRACES: usize = 3_000;

fn names(a: &taskgram_traces::Analysis, w: &[Label]) -> Vec<String> {
    w.iter().map(|l| a.language.name(*l).to_string()).collect()
}

#[test]
fn verify_agrees_with_the_direct_evaluation_on_every_trace_of_finite_programs() {
    let used = Cell::new(0usize);
    let violated = Cell::new(0usize);
    let with_empty = Cell::new(0usize);
    let large = Cell::new(0usize);
    let strategy = (
        program_strategy(),
        prop::collection::vec(formula_strategy(), 4),
    );
    runner(1500)
        .run(&strategy, |(nts, formulas)| {
            let src = render(&nts);
            let Ok((program, a)) = analyse_source(&src) else {
                return Ok(());
            };
            if !a.facts.finite {
                return Ok(());
            }
            let traces: Vec<(Vec<Label>, Outcome)> = Enumerator::new(&a.language, usize::MAX)
                .take(MAX_TRACES + 1)
                .collect();
            if traces.len() > MAX_TRACES {
                return Ok(());
            }
            used.set(used.get() + 1);
            if traces.len() >= 20 {
                large.set(large.get() + 1);
            }
            if traces.iter().any(|(w, _)| w.is_empty()) {
                with_empty.set(with_empty.get() + 1);
            }
            for f in &formulas {
                let text = f.text();
                let ast = taskgram_language::compile_formula(&program, &text)
                    .map_err(|d| TestCaseError::fail(format!("{text}: {d:?}")))?;
                let formula = Formula::compile(&ast, &a.language);
                let mut aut = Automaton::new(&formula);
                let mut shortest: Option<usize> = None;
                for (w, o) in &traces {
                    let direct = formula.holds(w, *o);
                    let by_automaton = aut.run(w, *o).expect("a small automaton");
                    prop_assert_eq!(
                        by_automaton,
                        direct,
                        "automaton and direct evaluation disagree on {:?} {} for {}\n{}",
                        names(&a, w),
                        o,
                        text,
                        src
                    );
                    if !direct {
                        shortest = Some(shortest.map_or(w.len(), |s| s.min(w.len())));
                    }
                }
                let v = verify(&a.language, &formula, &OPTS).expect("a small automaton");
                prop_assert_eq!(v.bound, None, "a finite language is decided exactly");
                prop_assert_eq!(v.holds, shortest.is_none(), "{}\n{}", text, src);
                if let Some((w, o)) = &v.counterexample {
                    violated.set(violated.get() + 1);
                    let labels: Vec<Option<Label>> = w.iter().copied().map(Some).collect();
                    match check(&a.language, &labels) {
                        Membership::Member(os) => prop_assert!(
                            os.contains(o),
                            "counterexample {:?} is a member, but not with outcome {}",
                            names(&a, w),
                            o
                        ),
                        m => prop_assert!(false, "counterexample {:?} {:?}", names(&a, w), m),
                    }
                    prop_assert!(!formula.holds(w, *o), "counterexample satisfies {}", text);
                    prop_assert_eq!(
                        Some(w.len()),
                        shortest,
                        "not shortest for {}\n{}",
                        text,
                        src
                    );
                }
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    // The properties above test something: enough programs, violations and empty traces.
    eprintln!(
        "{} finite programs ({} with ε, {} with at least 20 traces), {} counterexamples",
        used.get(),
        with_empty.get(),
        large.get(),
        violated.get()
    );
    assert!(
        large.get() >= 50,
        "only {} programs with 20 traces or more",
        large.get()
    );
    assert!(used.get() >= 200, "only {} finite programs", used.get());
    assert!(
        violated.get() >= 200,
        "only {} counterexamples",
        violated.get()
    );
    assert!(
        with_empty.get() >= 5,
        "only {} programs with ε",
        with_empty.get()
    );
}

#[test]
fn verify_is_exact_on_recursive_programs_without_parallel_around_recursion() {
    const N: usize = 7;
    let used = Cell::new(0usize);
    let violated = Cell::new(0usize);
    let strategy = (
        program_strategy(),
        prop::collection::vec(formula_strategy(), 3),
    );
    runner(2500)
        .run(&strategy, |(nts, formulas)| {
            let src = render(&nts);
            let Ok((program, a)) = analyse_source(&src) else {
                return Ok(());
            };
            if a.facts.finite || parallel_around_recursion(&a.language) {
                return Ok(());
            }
            let mut e = Enumerator::new(&a.language, N);
            let traces: Vec<(Vec<Label>, Outcome)> = e.by_ref().collect();
            if e.exhausted() {
                return Ok(());
            }
            used.set(used.get() + 1);
            for f in &formulas {
                let text = f.text();
                let ast = taskgram_language::compile_formula(&program, &text)
                    .map_err(|d| TestCaseError::fail(format!("{text}: {d:?}")))?;
                let formula = Formula::compile(&ast, &a.language);
                let shortest = traces
                    .iter()
                    .filter(|(w, o)| !formula.holds(w, *o))
                    .map(|(w, _)| w.len())
                    .min();
                let v = verify(&a.language, &formula, &OPTS).expect("a small automaton");
                prop_assert_eq!(v.bound, None, "exact: {}\n{}", text, src);
                prop_assert_eq!(v.method, Method::Product);
                match &v.counterexample {
                    None => prop_assert_eq!(shortest, None, "{}\n{}", text, src),
                    Some((w, o)) => {
                        violated.set(violated.get() + 1);
                        let labels: Vec<Option<Label>> = w.iter().copied().map(Some).collect();
                        prop_assert!(
                            matches!(check(&a.language, &labels), Membership::Member(os) if os.contains(o))
                        );
                        prop_assert!(!formula.holds(w, *o));
                        if w.len() <= N {
                            prop_assert_eq!(Some(w.len()), shortest, "{}\n{}", text, src);
                        } else {
                            prop_assert_eq!(shortest, None, "{}\n{}", text, src);
                        }
                    }
                }
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "{} recursive programs, {} counterexamples",
        used.get(),
        violated.get()
    );
    assert!(used.get() >= 60, "only {} recursive programs", used.get());
    assert!(
        violated.get() >= 60,
        "only {} counterexamples",
        violated.get()
    );
}

#[test]
fn verify_explores_parallel_strings_around_recursion_up_to_its_bound() {
    const N: usize = 6;
    let opts = VerifyOptions {
        max_len: N,
        work_budget: 20_000_000,
    };
    let used = Cell::new(0usize);
    let violated = Cell::new(0usize);
    let bounded = Cell::new(0usize);
    let strategy = (
        program_strategy(),
        prop::collection::vec(formula_strategy(), 3),
    );
    runner(600)
        .run(&strategy, |(nts, formulas)| {
            let src = render(&nts);
            let Ok((program, a)) = analyse_source(&src) else {
                return Ok(());
            };
            if !parallel_around_recursion(&a.language) {
                return Ok(());
            }
            let mut e = Enumerator::with_budget(&a.language, N, 2_000_000);
            let traces: Vec<(Vec<Label>, Outcome)> = e.by_ref().collect();
            if e.exhausted() {
                return Ok(());
            }
            used.set(used.get() + 1);
            for f in &formulas {
                let text = f.text();
                let ast = taskgram_language::compile_formula(&program, &text)
                    .map_err(|d| TestCaseError::fail(format!("{text}: {d:?}")))?;
                let formula = Formula::compile(&ast, &a.language);
                let shortest = traces
                    .iter()
                    .filter(|(w, o)| !formula.holds(w, *o))
                    .map(|(w, _)| w.len())
                    .min();
                let v = verify(&a.language, &formula, &opts).expect("a small automaton");
                let explored = matches!(v.method, Method::Exploration { stopped: false, .. });
                prop_assert!(explored, "{:?}", v.method);
                match &v.counterexample {
                    None => {
                        prop_assert_eq!(shortest, None, "{}\n{}", text, src);
                        if v.bound.is_some() {
                            bounded.set(bounded.get() + 1);
                            prop_assert_eq!(v.bound, Some(N));
                        }
                    }
                    Some((w, o)) => {
                        violated.set(violated.get() + 1);
                        prop_assert_eq!(v.bound, None);
                        prop_assert!(!formula.holds(w, *o));
                        prop_assert_eq!(Some(w.len()), shortest, "{}\n{}", text, src);
                        prop_assert!(traces.contains(&(w.clone(), *o)), "not a member");
                    }
                }
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "{} programs with parallel strings around recursion, {} counterexamples, {} bounded answers",
        used.get(),
        violated.get(),
        bounded.get()
    );
    assert!(used.get() >= 60, "only {} programs", used.get());
    assert!(
        violated.get() >= 60,
        "only {} counterexamples",
        violated.get()
    );
    assert!(
        bounded.get() >= 20,
        "only {} bounded answers",
        bounded.get()
    );
}
