//! Membership and analysis cost: `check` on traces of 100, 1,000 and 10,000
//! events of recursive programs, and analysis plus membership on generated
//! programs of 10, 100 and 1,000 productions.
//!
//! Run: `cargo bench -p taskgram-traces --bench membership`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use taskgram_traces::{Membership, analyse_source, check};

/// Tail recursion: `s -> C_A (more <> s)`, the trace repeats `C_A G_A more`.
const TAIL: &str = "task A; condition more; grammar g { start s  s -> C_A (more <> s) }";
/// Centre recursion with a parallel string and a composite: the stack of the
/// derivation grows with the trace.
const CENTRE: &str = "task A; task B; task C; condition more;
task T { control grammar inner }
grammar inner { start i  i -> (C_A, C_B) }
grammar g { start s  s -> C_T (more <> s) C_C }
main g";

fn tail_trace(events: usize) -> String {
    let mut t = Vec::new();
    while t.len() + 3 <= events {
        t.extend(["C_A", "G_A", "more"]);
    }
    t.extend(["C_A", "G_A", "¬more"]);
    t.join(" ")
}

fn centre_trace(events: usize) -> String {
    let unit = ["C_T", "C_A", "C_B", "G_B", "G_A", "G_T", "more"];
    let mut t = Vec::new();
    let mut depth = 0;
    while t.len() + unit.len() + 2 * depth + 8 <= events {
        t.extend(unit);
        depth += 1;
    }
    t.extend(["C_T", "C_A", "G_A", "C_B", "G_B", "G_T", "¬more"]);
    for _ in 0..depth + 1 {
        t.extend(["C_C", "G_C"]);
    }
    t.join(" ")
}

fn generated_trace(n: usize) -> String {
    (0..n)
        .map(|i| format!("C_T{i} G_T{i}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn bench_membership(c: &mut Criterion) {
    let mut group = c.benchmark_group("check");
    for (name, src, make) in [
        ("tail", TAIL, tail_trace as fn(usize) -> String),
        ("centre", CENTRE, centre_trace),
    ] {
        let (_, a) = analyse_source(src).unwrap();
        for events in [100, 1_000, 10_000] {
            let trace: Vec<_> = a
                .parse_trace(&make(events))
                .into_iter()
                .map(|(_, l)| l)
                .collect();
            assert!(
                matches!(check(&a.language, &trace), Membership::Member(_)),
                "{name} {events}"
            );
            group.throughput(Throughput::Elements(trace.len() as u64));
            group.bench_with_input(BenchmarkId::new(name, trace.len()), &trace, |b, t| {
                b.iter(|| check(black_box(&a.language), black_box(t)))
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("program");
    group.sample_size(10);
    for n in [10, 100, 1_000] {
        let src = taskgram_traces::generate::chain_program(n);
        group.bench_with_input(BenchmarkId::new("analyse", n), &src, |b, s| {
            b.iter(|| analyse_source(black_box(s)).unwrap())
        });
        let (_, a) = analyse_source(&src).unwrap();
        let trace: Vec<_> = a
            .parse_trace(&generated_trace(n))
            .into_iter()
            .map(|(_, l)| l)
            .collect();
        assert!(matches!(check(&a.language, &trace), Membership::Member(_)));
        group.bench_with_input(BenchmarkId::new("check", n), &trace, |b, t| {
            b.iter(|| check(black_box(&a.language), black_box(t)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_membership);
criterion_main!(benches);
