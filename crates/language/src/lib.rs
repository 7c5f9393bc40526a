//! The task language of taskgram: lexing, parsing (with spans on every node
//! and error recovery), name resolution into a [`Program`], and diagnostics
//! rendered with file, line, column, the source line and a caret. Properties
//! (`property NAME = FORMULA;`, spec Section 7) are parsed here too, and so is
//! a formula given on its own ([`compile_formula`]).
//!
//! This crate knows nothing of robots, simulation or the file system: it
//! turns source text into a program or a list of diagnostics.

pub mod ast;
pub mod codes;
pub mod diagnostic;
pub mod lexer;
pub mod parser;
pub mod program;
pub mod resolve;
pub mod span;

pub use diagnostic::{Diagnostic, Severity, render_all};
pub use program::*;
pub use span::{Source, Span};

/// Parse and resolve a source text. On success the program comes with any
/// warnings; on failure every error (and warning) found.
pub fn compile(text: &str) -> Result<(Program, Vec<Diagnostic>), Vec<Diagnostic>> {
    let (program, diags) = compile_partial(text);
    match program {
        Some(p) if !diags.iter().any(Diagnostic::is_error) => Ok((p, diags)),
        _ => Err(diags),
    }
}

/// Parse and resolve, keeping the program even when there are errors (with
/// the references that failed left out), so that later passes can report
/// more errors in the same run.
pub fn compile_partial(text: &str) -> (Option<Program>, Vec<Diagnostic>) {
    let (file, mut diags) = parser::parse(text);
    let syntax_errors = !diags.is_empty();
    let (program, more) = resolve::resolve(&file);
    // After a syntax error whole items may be missing; "no main" would only
    // repeat it.
    diags.extend(
        more.into_iter()
            .filter(|d| !(syntax_errors && d.code == "E0131")),
    );
    (program, diags)
}

/// Parse a formula given on its own (a `--property` argument) and check its labels
/// against the program's events. Diagnostics point into `text`.
pub fn compile_formula(program: &Program, text: &str) -> Result<ast::Formula, Vec<Diagnostic>> {
    let (formula, diags) = parser::parse_formula(text);
    let Some(formula) = formula else {
        return Err(diags);
    };
    let errors = resolve::check_labels(&formula, &program.event_labels());
    if errors.is_empty() {
        Ok(formula)
    } else {
        Err(errors)
    }
}
