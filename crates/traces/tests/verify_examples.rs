//! `verify` on the programs of spec Section 7 and issue 16: the paper's program, a
//! recursive one decided exactly, a parallel string around recursion decided up to a
//! bound.

use taskgram_traces::ltl::Formula;
use taskgram_traces::verify::{Method, Verdict, VerifyOptions, verify};
use taskgram_traces::{Outcome, analyse_source};

const OPTS: VerifyOptions = VerifyOptions {
    max_len: 10,
    work_budget: 20_000_000,
};

/// The verdict, with the counterexample's events by name.
fn check(src: &str, formula: &str) -> (Verdict, Option<(String, Outcome)>) {
    let (program, a) = analyse_source(src).unwrap_or_else(|d| panic!("{d:#?}"));
    let ast = taskgram_language::compile_formula(&program, formula)
        .unwrap_or_else(|d| panic!("{formula}: {d:#?}"));
    let v = verify(&a.language, &Formula::compile(&ast, &a.language), &OPTS).unwrap();
    let cex = v.counterexample.as_ref().map(|(w, o)| {
        let names: Vec<&str> = w.iter().map(|l| a.language.name(*l)).collect();
        (names.join(" "), *o)
    });
    (v, cex)
}

const FIG1: &str = "task P;  task Q;  task R;
grammar T {
    start t1
    t1 -> C_P t2
    t2 -> C_Q t3
    t3 -> C_R
}";

#[test]
fn the_paper_program_slides_only_after_touching_and_fails_cleanly() {
    for f in ["always (C_R -> once G_Q)", "always (¬I_Q -> failure)"] {
        let (v, cex) = check(FIG1, f);
        assert!(v.holds, "{f}: {cex:?}");
        assert_eq!((v.bound, v.method), (None, Method::Product), "{f}");
    }
}

#[test]
fn the_paper_program_need_not_succeed_and_the_counterexample_is_c_p() {
    let (v, cex) = check(FIG1, "eventually success");
    assert!(!v.holds);
    assert_eq!(cex, Some(("C_P".to_string(), Outcome::Nonterminating)));
    assert_eq!(v.bound, None);
}

#[test]
fn a_shortest_counterexample_is_found_deep_in_the_paper_program() {
    // Only the traces that reach R can break this: the shortest is 5 events.
    let (v, cex) = check(FIG1, "always not C_R");
    assert!(!v.holds);
    assert_eq!(
        cex,
        Some(("C_P G_P C_Q G_Q C_R".to_string(), Outcome::Nonterminating))
    );
}

const RECURSIVE: &str = "task A; condition more; grammar g { start s  s -> C_A (more <> s) }";

#[test]
fn a_recursive_program_gets_an_exact_answer_for_a_property_of_every_length() {
    // Every `G_A` follows a `C_A`, at any depth of the recursion.
    let (v, cex) = check(
        RECURSIVE,
        "always (G_A -> once C_A) and always (more -> once G_A)",
    );
    assert!(v.holds, "{cex:?}");
    assert_eq!((v.bound, v.method), (None, Method::Product));
    // A property broken only by long traces: the counterexample has 3 rounds.
    let (v, cex) = check(
        RECURSIVE,
        "not eventually (more and next next next (more and next next next more))",
    );
    assert!(!v.holds);
    assert_eq!(
        cex,
        Some((
            "C_A G_A more C_A G_A more C_A G_A more C_A".to_string(),
            Outcome::Nonterminating
        ))
    );
}

#[test]
fn centre_recursion_is_decided_exactly() {
    // Not regular: as many `C_B` after as `C_A` before. The product sees the `C_B` that
    // close each level, however deep.
    let src = "task A; task B; condition deeper;
        grammar g { start s  s -> C_A (deeper <> s) C_B }";
    let (v, _) = check(src, "always (C_B -> once G_A)");
    assert!(v.holds);
    assert_eq!(v.bound, None);
    // A `G_B` after two levels of recursion: the innermost level's `C_B G_B` is followed
    // by the middle level's `C_B` before any trace can end.
    let (v, cex) = check(
        src,
        "not eventually (G_B and once (deeper and next next next deeper))",
    );
    assert!(!v.holds);
    assert_eq!(
        cex,
        Some((
            "C_A G_A deeper C_A G_A deeper C_A G_A ¬deeper C_B G_B C_B".to_string(),
            Outcome::Nonterminating
        ))
    );
}

#[test]
fn a_parallel_string_around_recursion_gets_a_bounded_answer_that_says_so() {
    // The branch `t` nests (its configurations grow with the depth): no finite summary,
    // and the exploration does not run out of pairs.
    let src = "task A; task B; task C; condition more;
        grammar g { start s  s -> (C_A, t)  t -> C_B (more <> t) C_C }";
    let (v, cex) = check(src, "always (C_C -> once G_B)");
    assert!(v.holds, "{cex:?}");
    assert_eq!(v.bound, Some(OPTS.max_len));
    assert_eq!(
        v.method,
        Method::Exploration {
            closed: false,
            stopped: false
        }
    );
    // A violation within the bound is still a shortest counterexample of the whole
    // language: both branches must have started before the trace can end.
    let (v, cex) = check(src, "eventually G_A");
    assert!(!v.holds);
    assert_eq!(v.bound, None);
    assert_eq!(cex, Some(("C_A C_B".to_string(), Outcome::Nonterminating)));
}

#[test]
fn a_parallel_string_around_tail_recursion_is_exact_when_the_exploration_closes() {
    let src = "task A; task B; condition more;
        grammar g { start s  s -> (C_A, t)  t -> C_B (more <> t) }";
    let (v, _) = check(src, "always (G_B -> once C_B)");
    assert!(v.holds);
    assert_eq!(v.bound, None);
    assert_eq!(
        v.method,
        Method::Exploration {
            closed: true,
            stopped: false
        }
    );
}

#[test]
fn else_branches_are_verified() {
    let src = "task A; task B; condition c; grammar g { start s  s -> (c <> C_A else C_B) }";
    let (v, _) = check(src, "always (C_B -> once ¬c) and always (C_A -> once c)");
    assert!(v.holds);
    let (v, cex) = check(src, "eventually C_A");
    assert!(!v.holds);
    assert_eq!(cex, Some(("¬c C_B".to_string(), Outcome::Nonterminating)));
}

#[test]
fn a_composite_task_breaks_its_inherited_invariant_in_counterexamples() {
    let src = "task A;
        task T { control grammar inner }
        grammar inner { start s  s -> C_A }
        main T";
    let (v, cex) = check(src, "always (¬I_T -> once G_A)");
    assert!(!v.holds);
    assert_eq!(cex, Some(("C_T C_A ¬I_T".to_string(), Outcome::Failure)));
    let (v, cex) = check(
        src,
        "eventually (G_T or ¬G_T or ¬I_A) or eventually nonterminating or eventually ¬I_T",
    );
    assert!(v.holds, "{cex:?}");
}

#[test]
fn the_empty_trace_is_a_counterexample_when_main_can_do_nothing() {
    let src = "task A; grammar g { start s  s -> C_A | eps }";
    let (v, cex) = check(src, "eventually true");
    assert!(!v.holds);
    assert_eq!(cex, Some((String::new(), Outcome::Success)));
}

#[test]
fn a_formula_whose_automaton_explodes_is_refused_not_hung() {
    // Each `eventually (x and next ...)` conjunct doubles the obligations' clauses.
    let src =
        "task A; task B; condition x; grammar g { start s  s -> (x <> C_A else C_B) s | eps }";
    let (program, a) = analyse_source(src).unwrap();
    let conjunct = |i: usize| format!("eventually (x and {}C_A)", "next ".repeat(i));
    let text = (1..=14).map(conjunct).collect::<Vec<_>>().join(" and ");
    let ast = taskgram_language::compile_formula(&program, &text).unwrap();
    let f = Formula::compile(&ast, &a.language);
    match verify(&a.language, &f, &OPTS) {
        Err(taskgram_traces::verify::VerifyError::TooLarge(_)) => {}
        Ok(v) => panic!("decided without refusing: {v:?}"),
    }
}
