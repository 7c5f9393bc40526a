//! `taskgram verify` without the command line around it: compile a `.task` file and verify
//! its properties and the formulas given after it, printing one line per property. For
//! measuring the verification path alone (BENCHMARKS.md):
//! `cargo run --release -p taskgram-traces --example verify_file -- FILE [FORMULA]...`.

use taskgram_traces::analyse_source;
use taskgram_traces::ltl::Formula;
use taskgram_traces::verify::{VerifyOptions, verify};

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: verify_file FILE [FORMULA]...");
        std::process::exit(2);
    };
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(2)
    });
    let Ok((program, a)) = analyse_source(&text) else {
        eprintln!("{path}: the program has errors");
        std::process::exit(2)
    };
    let mut formulas: Vec<_> = program
        .properties
        .iter()
        .map(|p| p.formula.clone())
        .collect();
    for f in args {
        match taskgram_language::compile_formula(&program, &f) {
            Ok(f) => formulas.push(f),
            Err(_) => {
                eprintln!("bad formula: {f}");
                std::process::exit(2)
            }
        }
    }
    let opts = VerifyOptions {
        max_len: 10,
        work_budget: 20_000_000,
    };
    let mut all = true;
    for f in &formulas {
        let v = verify(&a.language, &Formula::compile(f, &a.language), &opts).unwrap_or_else(|e| {
            eprintln!("{f}: {e}");
            std::process::exit(2)
        });
        all &= v.holds;
        let len = v.counterexample.as_ref().map(|(w, _)| w.len());
        println!(
            "{f}: holds {} counterexample of {len:?} events, bound {:?}",
            v.holds, v.bound
        );
    }
    std::process::exit(if all { 0 } else { 1 });
}
