//! Print the generated benchmark program of N productions (`generate::chain_program`),
//! for the command lines of BENCHMARKS.md:
//! `cargo run -q -p taskgram-traces --example chain_program -- 1000 > gen1000.task`.

fn main() {
    let n = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(100);
    print!("{}", taskgram_traces::generate::chain_program(n));
}
