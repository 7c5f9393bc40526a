//! `verify`'s cost: the paper's program with ten properties, and one property of
//! the generated programs of 10, 100 and 1,000 productions beside their analysis.
//!
//! Run: `cargo bench -p taskgram-traces --bench verify`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use taskgram_language::compile_formula;
use taskgram_traces::generate::{PAPER_PROPERTIES, chain_program, chain_property};
use taskgram_traces::ltl::Formula;
use taskgram_traces::verify::{VerifyOptions, verify};
use taskgram_traces::{Language, analyse_source};

const FIG1: &str = include_str!("../../../scenarios/paper-fig1/fig1.task");

/// As `taskgram verify` runs by default (its `--max-len` and `--work-limit`).
const OPTS: VerifyOptions = VerifyOptions {
    max_len: 10,
    work_budget: taskgram_traces::enumerate::DEFAULT_WORK_BUDGET,
};

/// Every formula verified in turn; how many hold.
fn verify_all(lang: &Language, formulas: &[Formula]) -> usize {
    formulas
        .iter()
        .filter(|f| verify(lang, f, &OPTS).expect("verifies").holds)
        .count()
}

fn bench_verify(c: &mut Criterion) {
    let mut group = c.benchmark_group("verify");
    group.sample_size(20);

    // The paper's program: its two properties and eight more, parsed, bound, verified.
    let (program, a) = analyse_source(FIG1).unwrap();
    let lang = &a.language;
    let mut asts: Vec<_> = program
        .properties
        .iter()
        .map(|p| p.formula.clone())
        .collect();
    asts.extend(
        PAPER_PROPERTIES
            .iter()
            .map(|t| compile_formula(&program, t).unwrap()),
    );
    assert_eq!(asts.len(), 10);
    group.bench_function("fig1/10 properties (analysis included)", |b| {
        b.iter(|| {
            let (_, a) = analyse_source(black_box(FIG1)).unwrap();
            let formulas: Vec<Formula> = asts
                .iter()
                .map(|f| Formula::compile(f, &a.language))
                .collect();
            verify_all(&a.language, &formulas)
        })
    });
    let formulas: Vec<Formula> = asts.iter().map(|f| Formula::compile(f, lang)).collect();
    let holding = verify_all(lang, &formulas);
    assert!(
        (1..10).contains(&holding),
        "some hold, some do not: {holding}"
    );

    for n in [10, 100, 1_000] {
        let src = chain_program(n);
        let (program, a) = analyse_source(&src).unwrap();
        let f = Formula::compile(
            &compile_formula(&program, &chain_property(n)).unwrap(),
            &a.language,
        );
        let v = verify(&a.language, &f, &OPTS).unwrap();
        assert!(v.holds && v.bound.is_none(), "{n}: holds exactly");
        group.bench_with_input(BenchmarkId::new("generated/1 property", n), &f, |b, f| {
            b.iter(|| verify(black_box(&a.language), black_box(f), &OPTS).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("generated/analyse", n), &src, |b, s| {
            b.iter(|| analyse_source(black_box(s)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench_verify);
criterion_main!(benches);
