//! `taskgram verify FILE [--property F]… [--max-len N] [--format json]`: check properties
//! (spec Section 7) over every trace of the program, with a shortest counterexample for
//! each one that does not hold.

use crate::Format;
use crate::input::{InputError, Loaded, program_error};
use serde::Serialize;
use std::io::{self, Write};
use std::path::Path;
use taskgram_language::{Source, ast};
use taskgram_traces::OutcomePoint;
use taskgram_traces::ltl::Formula;
use taskgram_traces::verify::{Method, Verdict, VerifyOptions, verify};

pub const VERIFY_HELP: &str = "\
A property is a formula of linear temporal logic over finite traces (LTLf) with past
operators, checked against every trace the program can produce (spec Section 7). Write
them in the .task file:

  property slide_after_touch = always (C_R -> once G_Q);
  property q_fails_cleanly   = always (¬I_Q -> failure);

or give them with --property. Formulas:
  C_P  G_P  ¬I_Q  ¬G_T  σ  ¬σ      an event of the program at this position (¬ or ! touching the name)
  success  failure  nonterminating  the trace ends here, with this outcome
  true  false  not φ  φ and ψ  φ or ψ  φ -> ψ
  next φ        φ at the next event (there must be one)
  always φ      φ from here on        eventually φ   φ here or later
  once φ        φ here or before      historically φ φ here and at every event before
  φ until ψ     ψ later, φ until then  φ since ψ     ψ before, φ ever since
The whole trace satisfies a formula when it holds at the first event.

The answer is exact for a finite language, and for recursion without a parallel string
around it (the grammar's product with the formula's automaton); otherwise every trace of
at most --max-len events is checked (default 10), and the output says so. A property that
does not hold gets a shortest trace that breaks it, with its outcome.

Examples:
  taskgram verify scenarios/paper-fig1/fig1.task
  taskgram verify scenarios/paper-fig1/fig1.task --property \"eventually success\"
  taskgram verify scenarios/paper-fig1/fig1.task --property \"always (C_R -> once G_Q)\" --format json

Exit status: 0 when every property holds, 1 when one does not, 2 bad input.";

/// The configuration of one `taskgram verify`.
#[derive(Debug, Clone)]
pub struct VerifyConfig {
    /// Formulas given on the command line, checked after the file's properties.
    pub properties: Vec<String>,
    /// How far to look when the answer cannot be exact.
    pub max_len: usize,
    /// Work the exploration may do, in the units of `Machine::with_budget`.
    pub work_limit: u64,
    pub format: Format,
}

/// `taskgram verify --format json`: `{"properties": [...]}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    pub properties: Vec<PropertyResult>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PropertyResult {
    /// The property's name in the file; `None` for one given with `--property`.
    pub name: Option<String>,
    /// The formula, printed with the fewest parentheses and `¬` for negated labels.
    pub formula: String,
    pub holds: bool,
    pub counterexample: Option<Counterexample>,
    /// `None` when the answer covers the whole language; else the length up to which every
    /// trace was checked.
    pub bound: Option<usize>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Counterexample {
    pub events: Vec<String>,
    pub outcome: String,
}

/// A property to check: from the file (named) or the command line.
#[derive(Debug, Clone)]
pub struct Property {
    pub name: Option<String>,
    pub formula: ast::Formula,
}

/// The file's properties, then those of the command line, each parsed and checked against
/// the program (errors point into the argument, named `--property N`).
pub fn properties(
    loaded: &Loaded,
    cfg: &VerifyConfig,
    color: bool,
) -> Result<Vec<Property>, InputError> {
    let mut out: Vec<Property> = loaded
        .program
        .properties
        .iter()
        .map(|p| Property {
            name: Some(p.name.clone()),
            formula: p.formula.clone(),
        })
        .collect();
    for (i, text) in cfg.properties.iter().enumerate() {
        let name = format!("--property {}", i + 1);
        match taskgram_language::compile_formula(&loaded.program, text) {
            Ok(formula) => out.push(Property {
                name: None,
                formula,
            }),
            Err(diags) => {
                let source = Source::new(name.clone(), text.clone());
                return Err(program_error(Path::new(&name), &source, &diags, color));
            }
        }
    }
    if out.is_empty() {
        return Err(InputError::Other(format!(
            "`{}` has no property to verify: add `property NAME = FORMULA;` to it, or give --property FORMULA",
            loaded.source.name
        )));
    }
    Ok(out)
}

/// Verify every property; the report, in order.
pub fn check(
    loaded: &Loaded,
    properties: &[Property],
    cfg: &VerifyConfig,
) -> Result<Vec<(PropertyResult, Verdict)>, InputError> {
    let lang = &loaded.analysis.language;
    let opts = VerifyOptions {
        max_len: cfg.max_len,
        work_budget: cfg.work_limit,
    };
    properties
        .iter()
        .map(|p| {
            let formula = Formula::compile(&p.formula, lang);
            let verdict = verify(lang, &formula, &opts)
                .map_err(|e| InputError::Other(format!("cannot verify `{}`: {e}", p.formula)))?;
            let result = PropertyResult {
                name: p.name.clone(),
                formula: p.formula.to_string(),
                holds: verdict.holds,
                counterexample: verdict
                    .counterexample
                    .as_ref()
                    .map(|(w, o)| Counterexample {
                        events: w.iter().map(|l| lang.name(*l).to_string()).collect(),
                        outcome: o.as_str().to_string(),
                    }),
                bound: verdict.bound,
            };
            Ok((result, verdict))
        })
        .collect()
}

/// Verify and print; returns whether every property holds.
pub fn run(
    loaded: &Loaded,
    cfg: &VerifyConfig,
    color: bool,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<bool, InputError> {
    let props = properties(loaded, cfg, color)?;
    let results = check(loaded, &props, cfg)?;
    let io = |e: io::Error| InputError::Other(format!("writing output: {e}"));
    let all_hold = results.iter().all(|(r, _)| r.holds);
    match cfg.format {
        Format::Json => {
            let report = Report {
                properties: results.iter().map(|(r, _)| r.clone()).collect(),
            };
            let text = serde_json::to_string(&report)
                .map_err(|e| InputError::Other(format!("writing JSON: {e}")))?;
            writeln!(out, "{text}").map_err(io)?;
        }
        Format::Text => write_text(loaded, &results, cfg, out).map_err(io)?,
    }
    for (i, (r, v)) in results.iter().enumerate() {
        if let Some(n) = r.bound {
            let stopped = matches!(v.method, Method::Exploration { stopped: true, .. });
            writeln!(
                err,
                "note: {} was checked on the traces of at most {n} events only{}",
                title(r, i, &results),
                if stopped {
                    " (the exploration reached its work limit)"
                } else {
                    ""
                }
            )
            .map_err(io)?;
        }
    }
    Ok(all_hold)
}

/// `property `name``, or `--property N` for the N-th one of the command line.
fn title(r: &PropertyResult, i: usize, all: &[(PropertyResult, Verdict)]) -> String {
    match &r.name {
        Some(n) => format!("property `{n}`"),
        None => {
            let named = all.iter().filter(|(x, _)| x.name.is_some()).count();
            format!("--property {}", i + 1 - named)
        }
    }
}

fn write_text(
    loaded: &Loaded,
    results: &[(PropertyResult, Verdict)],
    cfg: &VerifyConfig,
    out: &mut dyn Write,
) -> io::Result<()> {
    let a = &loaded.analysis;
    let lang = &a.language;
    writeln!(
        out,
        "{}: main `{}`, {} language, {} propert{}",
        loaded.source.name,
        lang.main_name,
        if a.facts.finite { "finite" } else { "infinite" },
        results.len(),
        if results.len() == 1 { "y" } else { "ies" }
    )?;
    for (i, (r, v)) in results.iter().enumerate() {
        writeln!(out, "\n{}: {}", title(r, i, results), r.formula)?;
        match (&v.counterexample, r.bound) {
            (None, None) => writeln!(out, "  holds: every trace of the program satisfies it")?,
            (None, Some(n)) => {
                let why = match v.method {
                    Method::Exploration { stopped: true, .. } => format!(
                        "the exploration reached its work limit ({}); raise --work-limit",
                        cfg.work_limit
                    ),
                    _ => "a parallel string has recursion inside, so the language is \
                          explored up to a length; raise --max-len"
                        .to_string(),
                };
                writeln!(
                    out,
                    "  holds for every trace of at most {n} events; longer ones were not checked ({why})"
                )?;
            }
            (Some((w, o)), _) => {
                writeln!(
                    out,
                    "  does not hold: a shortest counterexample ({} event{}):",
                    w.len(),
                    if w.len() == 1 { "" } else { "s" }
                )?;
                let events: Vec<&str> = w.iter().map(|l| lang.name(*l)).collect();
                writeln!(
                    out,
                    "    {}",
                    if events.is_empty() {
                        "ε".to_string()
                    } else {
                        events.join(" ")
                    }
                )?;
                writeln!(
                    out,
                    "  outcome {o} (outcome point {})",
                    OutcomePoint::of_trace(lang, w, *o).name(lang)
                )?;
            }
        }
    }
    let holding = results.iter().filter(|(r, _)| r.holds).count();
    writeln!(
        out,
        "\n{holding} of {} propert{} hold{}",
        results.len(),
        if results.len() == 1 { "y" } else { "ies" },
        if holding == 1 { "s" } else { "" }
    )
}
