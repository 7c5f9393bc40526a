//! The `taskgram` command line: each subcommand is a function here that
//! takes a validated configuration and writes its report; `main.rs` only
//! parses arguments. The regression-suite engine is `taskgram-suite`;
//! `bench` is the measurement suite behind `taskgram bench`.

pub mod bench;
pub mod commands;
pub mod input;

pub use input::{InputError, load_program};

/// Process exit codes (spec Section 6).
pub mod exit {
    /// Success / member / matches its expectation.
    pub const OK: i32 = 0;
    /// A non-member, a mismatch, a failing scenario.
    pub const FAIL: i32 = 1;
    /// Bad input: a file that does not parse, a missing file, a bad option.
    pub const BAD_INPUT: i32 = 2;
}

/// Output format of a report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Format {
    #[default]
    Text,
    Json,
}
