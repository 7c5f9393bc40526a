//! The trace machine's derivation sets on one program, for BENCHMARKS.md:
//!
//! `cargo run --release -p taskgram-traces --example derivation_sets -- FILE [OPTION]...`
//!
//! - `--bounds 4,5,10`: list the language at each bound, printing the traces listed, the
//!   work units spent, whether the budget ran out and the wall time;
//! - `--budget N`: the work budget of those listings (default `DEFAULT_WORK_BUDGET`;
//!   `none` for no budget);
//! - `--profile N`: walk the trie of member prefixes of at most `N` events with the
//!   machine itself and print, per prefix length, how many prefixes there are and how large
//!   their configuration sets are (what the work grows with);
//! - `--check TRACE_FILE`: check the trace written in the file (events separated by
//!   whitespace), printing the outcome and the time (for instruction counts of `check`);
//! - `--command N`: the summary line `taskgram traces FILE --max-len N` prints with the
//!   default limits, computed as it does (one listing per outcome sharing one work limit);
//! - `--dump TRACE`: the configuration sets after each prefix of `TRACE`, written out.

use std::time::Instant;
use taskgram_traces::Outcome;
use taskgram_traces::enumerate::{DEFAULT_WORK_BUDGET, complete_bound};
use taskgram_traces::machine::{Checker, Machine};
use taskgram_traces::{Enumerator, Language, analyse_source};

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!(
            "usage: derivation_sets FILE [--bounds 4,5] [--budget N|none] [--profile N] [--check TRACE_FILE]"
        );
        std::process::exit(2);
    };
    let text = read(&path);
    let Ok((_, a)) = analyse_source(&text) else {
        eprintln!("{path}: the program has errors");
        std::process::exit(2)
    };
    let lang = &a.language;
    let mut budget = DEFAULT_WORK_BUDGET;
    let mut bounds = Vec::new();
    while let Some(flag) = args.next() {
        let value = args.next().unwrap_or_else(|| {
            eprintln!("{flag} needs a value");
            std::process::exit(2)
        });
        match flag.as_str() {
            "--budget" if value == "none" => budget = u64::MAX,
            "--budget" => budget = number(&value) as u64,
            "--bounds" => bounds = value.split(',').map(number).collect(),
            "--profile" => profile(lang, number(&value)),
            "--check" => check(lang, &read(&value)),
            "--dump" => dump(lang, &value),
            "--command" => command(lang, number(&value), budget),
            _ => {
                eprintln!("unknown option {flag}");
                std::process::exit(2)
            }
        }
    }
    for bound in bounds {
        let started = Instant::now();
        let mut e = Enumerator::with_budget(lang, bound, budget);
        let traces = e.by_ref().count();
        println!(
            "bound {bound}: {traces} traces, {} work units, {}, {:.3} s",
            e.work(),
            if e.exhausted() {
                "budget exhausted"
            } else {
                "complete"
            },
            started.elapsed().as_secs_f64()
        );
    }
}

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(2)
    })
}

fn number(s: &str) -> usize {
    s.trim().parse().unwrap_or_else(|_| {
        eprintln!("not a number: {s}");
        std::process::exit(2)
    })
}

/// The enumeration's walk, done here with the machine's public steps so that the set of
/// every prefix can be measured.
fn profile(lang: &Language, max_len: usize) {
    let started = Instant::now();
    let mut m = Machine::new(lang);
    // Per prefix length: prefixes, the sum and the largest of their set sizes.
    let mut rows = vec![(0usize, 0usize, 0usize); max_len + 1];
    let mut stack = vec![(0usize, m.initial())];
    while let Some((len, confs)) = stack.pop() {
        let row = &mut rows[len];
        row.0 += 1;
        row.1 += confs.len();
        row.2 = row.2.max(confs.len());
        if len == max_len {
            continue;
        }
        let mut next = Vec::new();
        for c in &confs {
            m.expected(*c, &mut next);
        }
        next.sort();
        next.dedup();
        for l in next {
            let mut succ = Vec::new();
            for &c in &confs {
                m.step(c, l, &mut succ);
            }
            succ.sort_unstable();
            succ.dedup();
            if !succ.is_empty() {
                stack.push((len + 1, succ));
            }
        }
    }
    println!("length  prefixes  configurations (sum)  largest set");
    for (len, (prefixes, sum, largest)) in rows.iter().enumerate() {
        println!("{len:>6}  {prefixes:>8}  {sum:>20}  {largest:>11}");
    }
    println!(
        "arena: {} configurations, {} work units, {:.3} s",
        m.size(),
        m.work(),
        started.elapsed().as_secs_f64()
    );
}

fn check(lang: &Language, trace: &str) {
    let started = Instant::now();
    let mut checker = Checker::new(lang);
    let mut fed = 0;
    for event in trace.split_whitespace() {
        let Some(l) = lang.label(event) else {
            println!("unknown event {event} after {fed} events");
            return;
        };
        if !checker.feed(l) {
            println!("not a member: {event} after {fed} events");
            return;
        }
        fed += 1;
    }
    println!(
        "{fed} events, outcomes {:?}, arena {} configurations, {:.3} ms",
        checker.outcomes(),
        checker.arena_size(),
        started.elapsed().as_secs_f64() * 1e3
    );
}

/// The configuration sets after each prefix of `trace`, written out.
fn dump(lang: &Language, trace: &str) {
    let mut m = Machine::new(lang);
    let mut confs = m.initial();
    let mut word = Vec::new();
    for event in std::iter::once("").chain(trace.split_whitespace()) {
        if !event.is_empty() {
            let l = lang.label(event).expect("a known event");
            let mut succ = Vec::new();
            for &c in &confs {
                m.step(c, l, &mut succ);
            }
            succ.sort_unstable();
            succ.dedup();
            confs = succ;
            word.push(event);
        }
        println!("after [{}]: {} configurations", word.join(" "), confs.len());
        for c in &confs {
            println!("  {}", m.describe(*c));
        }
    }
}

/// What `taskgram traces` (crates/taskgram/src/commands/traces.rs) says at the end of the
/// listing of an infinite language, with its default `--limit` of 100,000 traces.
fn command(lang: &Language, bound: usize, work_limit: u64) {
    let started = Instant::now();
    let limit = 100_000;
    let (mut count, mut limit_hit, mut exhausted, mut left, mut work) =
        (0, false, false, work_limit, 0);
    for outcome in Outcome::ALL {
        let mut e = Enumerator::with_budget(lang, bound, left);
        for (_, o) in e.by_ref() {
            if o != outcome {
                continue;
            }
            if count == limit {
                limit_hit = true;
                break;
            }
            count += 1;
        }
        exhausted = e.exhausted();
        work += e.work();
        left = left.saturating_sub(e.work());
        if limit_hit || exhausted {
            break;
        }
    }
    if exhausted {
        println!(
            "{count} traces listed: stopped at the work limit ({work_limit}), so members of at most {bound} events may be missing"
        );
        match complete_bound(lang, bound.saturating_sub(1), work_limit) {
            Some(k) => println!(
                "the traces of at most {k} events can be listed whole within the limit: --max-len {k}"
            ),
            None => println!("not even the shortest traces can be listed within the limit"),
        }
    } else if limit_hit {
        println!(
            "{count} traces listed: truncated at the limit of {limit} (raise it with --limit)"
        );
    } else {
        println!(
            "{count} traces of at most {bound} events: the language has longer ones (raise --max-len)"
        );
    }
    println!(
        "({work} work units in the listing, {:.3} s)",
        started.elapsed().as_secs_f64()
    );
}
