//! `taskgram analyse FILE`: static analysis, outcome points, and what the
//! program's monitors read (sensed or oracle), with the level check of the
//! paper's Section 3.5.

use crate::Format;
use crate::commands::traces::point_examples;
use crate::input::Loaded;
use serde::Serialize;
use std::io::{self, Write};
use taskgram_exec::vocab::table::Knowledge;
use taskgram_exec::vocab::usage;
use taskgram_language::Diagnostic;

/// The warnings `analyse` adds to the analysis's: the level check (W0360).
pub fn level_warnings(loaded: &Loaded) -> Vec<Diagnostic> {
    usage::level_warnings(&loaded.program)
}

/// `taskgram analyse --format json` (`docs/schemas/analyse.schema.json`).
#[derive(Debug, Clone, Serialize)]
pub struct AnalyseJson<'a> {
    pub main: &'a str,
    pub finite: bool,
    pub outcome_points: Vec<PointJson<'a>>,
    pub diagnostics: Vec<DiagnosticJson<'a>>,
    /// Every use of a predicate, function or signal in a goal, invariant or
    /// condition, in the program's order.
    pub monitors: Vec<MonitorJson<'a>>,
}

/// One use of the vocabulary by a monitor, and what it reads.
#[derive(Debug, Clone, Serialize)]
pub struct MonitorJson<'a> {
    /// The vocabulary's row: `against`, `fz`, `OBJ.z`.
    pub name: &'static str,
    /// As the program writes it: `peg against hole_base`.
    pub written: &'a str,
    /// `sensed` (a real robot computes it) or `oracle` (the simulator's truth).
    pub reads: &'static str,
    /// For an oracle use: whether sensed mode evaluates a sensed form of it
    /// instead of refusing it.
    pub sensed_form: bool,
    /// The task or condition whose field holds it.
    pub task: &'a str,
    /// `goal`, `invariant` or `condition`.
    pub field: &'static str,
    pub line: usize,
    pub column: usize,
}

/// An outcome point with a shortest trace that ends there.
#[derive(Debug, Clone, Serialize)]
pub struct PointJson<'a> {
    pub point: String,
    pub outcome: &'static str,
    /// `false` for a point no run can reach: its trace needs an event a
    /// constant predicate rules out (a goal that is `false`, say).
    pub possible: bool,
    /// `None` when the search gave up within its bounds.
    pub example: Option<Vec<&'a str>>,
}

/// A warning (or error) of the analysis, with its place.
#[derive(Debug, Clone, Serialize)]
pub struct DiagnosticJson<'a> {
    /// `error` or `warning`.
    pub severity: &'static str,
    /// `W0204`; `taskgram explain CODE` says more.
    pub code: &'static str,
    pub message: &'a str,
    pub file: &'a str,
    /// 1-based.
    pub line: usize,
    /// 1-based, in characters.
    pub column: usize,
}

pub fn run(loaded: &Loaded, format: Format, out: &mut dyn Write) -> io::Result<()> {
    let a = &loaded.analysis;
    let lang = &a.language;
    let examples = point_examples(loaded);
    let levels = level_warnings(loaded);
    let uses = usage::uses(&loaded.program);
    match format {
        Format::Json => {
            let json = AnalyseJson {
                main: &lang.main_name,
                finite: a.facts.finite,
                outcome_points: examples
                    .iter()
                    .map(|(p, ex)| PointJson {
                        point: p.name(lang),
                        outcome: p.outcome().as_str(),
                        possible: a.is_possible(*p),
                        example: ex
                            .as_ref()
                            .map(|w| w.iter().map(|l| lang.name(*l)).collect()),
                    })
                    .collect(),
                diagnostics: a
                    .diagnostics
                    .iter()
                    .chain(&levels)
                    .map(|d| {
                        let (line, column) = loaded.source.line_col(d.span.start);
                        DiagnosticJson {
                            severity: if d.is_error() { "error" } else { "warning" },
                            code: d.code,
                            message: &d.message,
                            file: &loaded.source.name,
                            line,
                            column,
                        }
                    })
                    .collect(),
                monitors: uses
                    .iter()
                    .map(|u| {
                        let (line, column) = loaded.source.line_col(u.span.start);
                        MonitorJson {
                            name: u.name,
                            written: &u.written,
                            reads: if u.knowledge.is_oracle() {
                                "oracle"
                            } else {
                                "sensed"
                            },
                            sensed_form: matches!(u.knowledge, Knowledge::SensedForm(_)),
                            task: &u.owner,
                            field: u.field,
                            line,
                            column,
                        }
                    })
                    .collect(),
            };
            serde_json::to_writer(&mut *out, &json)?;
            writeln!(out)
        }
        Format::Text => {
            writeln!(
                out,
                "{}: main `{}`, {} language, {} outcome points, {} warnings",
                loaded.source.name,
                lang.main_name,
                if a.facts.finite { "finite" } else { "infinite" },
                examples.len(),
                a.diagnostics.len() + levels.len()
            )?;
            crate::commands::traces::write_point_table(a, &examples, out)?;
            write_monitors(loaded, &uses, out)
        }
    }
}

/// The monitors' uses, one a line: what each reads (sensed, or oracle with or without a
/// sensed form), where.
fn write_monitors(loaded: &Loaded, uses: &[usage::Use], out: &mut dyn Write) -> io::Result<()> {
    if uses.is_empty() {
        return Ok(());
    }
    let oracle = uses.iter().filter(|u| u.knowledge.is_oracle()).count();
    let refused = uses
        .iter()
        .filter(|u| matches!(u.knowledge, Knowledge::Oracle { .. }))
        .count();
    writeln!(
        out,
        "monitors: {} sensed, {oracle} oracle ({refused} of them without a sensed form: `taskgram run --sensed` refuses those)",
        uses.len() - oracle
    )?;
    let width = uses
        .iter()
        .map(|u| u.written.chars().count())
        .max()
        .unwrap_or(0);
    for u in uses {
        let (line, column) = loaded.source.line_col(u.span.start);
        let pad = " ".repeat(width - u.written.chars().count());
        writeln!(
            out,
            "  {:<20}  {}{pad}  {} {} ({line}:{column})",
            u.knowledge.as_str(),
            u.written,
            u.owner,
            u.field
        )?;
    }
    Ok(())
}
