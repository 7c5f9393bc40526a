//! `analysis`: the `traces` summary and `check` on generated programs of growing size, and
//! `check` on long member traces of the bundled recursive programs.

use std::io::{self, Write};
use std::path::Path;

use taskgram_traces::{Checker, Label, Language, Membership, analyse_source, check};

use super::table::Table;
use super::{BenchConfig, bundled_files, time_median, write_error};
use crate::commands::traces;
use crate::{Format, InputError};

/// A member trace of about `events` events, by a deterministic walk of the checker: it
/// prefers events that are not negations (those end a recursion), rotating among them, until
/// the length is reached, then prefers negations until the trace can end.
pub fn walk_trace(lang: &Language, events: usize) -> Vec<Label> {
    let mut checker = Checker::new(lang);
    let mut trace = Vec::new();
    let negated = |l: &Label| lang.name(*l).starts_with('¬');
    while trace.len() < events + 1000 {
        if trace.len() >= events && !checker.outcomes().is_empty() {
            break;
        }
        let expected = checker.expected();
        if expected.is_empty() {
            break;
        }
        let closing = trace.len() >= events;
        let preferred: Vec<Label> = expected
            .iter()
            .copied()
            .filter(|l| negated(l) == closing && !lang.name(*l).starts_with("¬I_"))
            .collect();
        let pool = if preferred.is_empty() {
            &expected
        } else {
            &preferred
        };
        let l = pool[trace.len() % pool.len()];
        if !checker.feed(l) {
            break;
        }
        trace.push(l);
    }
    trace
}

pub(super) fn section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    let reps = if cfg.quick { 3 } else { 11 };
    generated_programs(cfg, reps, out, progress)?;
    bundled_long_traces(cfg, reps, out, progress)
}

/// The generated program family of `taskgram_traces::generate`, at growing sizes.
fn generated_programs(
    cfg: &BenchConfig,
    reps: usize,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    let sizes: &[usize] = if cfg.quick {
        &[10, 100]
    } else {
        &[10, 100, 1_000]
    };
    writeln!(
        out,
        "\n## analysis: generated programs (`n_i -> C_Ti n_i+1 | (C_Ui, C_Ti) n_i+1 | (c <> C_Ui) n_i+1`), median of {reps}\n"
    )
    .map_err(write_error)?;
    let mut table = Table::start(
        out,
        &[
            "productions",
            "`traces` summary ms (analysis, listing to the limit, outcome points)",
            "outcome points",
            "`check` of a {2n}-event trace µs",
        ],
    )?;
    for &n in sizes {
        let _ = writeln!(progress, "[analysis] generated program of {n} productions");
        let src = taskgram_traces::generate::chain_program(n);
        let tcfg = traces::TracesConfig {
            max_len: None,
            limit: traces::DEFAULT_LIMIT,
            work_limit: traces::DEFAULT_WORK_LIMIT,
            format: Format::Text,
        };
        let summary = || -> Result<usize, InputError> {
            let loaded =
                crate::input::load_program_text(Path::new("generated.task"), src.clone(), false)?;
            traces::run(&loaded, &tcfg, &mut io::sink(), &mut io::sink()).map_err(write_error)?;
            Ok(loaded.analysis.points.len())
        };
        let points = summary()?;
        let t_summary = time_median(reps, &summary) / 1e3;
        let (_, a) =
            analyse_source(&src).map_err(|_| InputError::Other("generated program".into()))?;
        let trace: Vec<Option<Label>> = (0..n)
            .flat_map(|i| [format!("C_T{i}"), format!("G_T{i}")])
            .map(|e| a.language.label(&e))
            .collect();
        if !matches!(check(&a.language, &trace), Membership::Member(_)) {
            return Err(InputError::Other(format!(
                "generated trace of {n} is not a member"
            )));
        }
        let t_check = time_median(reps, || check(&a.language, &trace));
        table.row([
            n.to_string(),
            format!("{t_summary:.2}"),
            points.to_string(),
            format!("{t_check:.1}"),
        ])?;
    }
    Ok(())
}

/// `check` on member traces of 100, 1,000 (and 10,000) events of every bundled program whose
/// language is infinite.
fn bundled_long_traces(
    cfg: &BenchConfig,
    reps: usize,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    let lengths: &[usize] = if cfg.quick {
        &[100, 1_000]
    } else {
        &[100, 1_000, 10_000]
    };
    let mut files = bundled_files(&cfg.programs_dir, "task");
    files.sort();
    writeln!(
        out,
        "\n## analysis: `check` on long traces of the bundled programs ({}), median of {reps}\n",
        cfg.programs_dir.display()
    )
    .map_err(write_error)?;
    let mut table = Table::start(
        out,
        &[
            "program",
            "events",
            "`check` µs",
            "ns per event",
            "growth for ×10 events",
        ],
    )?;
    let mut finite = Vec::new();
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else {
            continue;
        };
        let Ok((_, a)) = analyse_source(&text) else {
            continue;
        };
        let name = f
            .strip_prefix(&cfg.programs_dir)
            .unwrap_or(f)
            .display()
            .to_string();
        if a.facts.finite {
            finite.push(name);
            continue;
        }
        let _ = writeln!(progress, "[analysis] {name}: long traces");
        let mut prev: Option<f64> = None;
        for &len in lengths {
            let trace: Vec<Option<Label>> =
                walk_trace(&a.language, len).into_iter().map(Some).collect();
            if !matches!(check(&a.language, &trace), Membership::Member(_)) {
                return Err(InputError::Other(format!(
                    "{name}: the walked trace of {len} events is not a member"
                )));
            }
            let t = time_median(reps, || check(&a.language, &trace));
            table.row([
                name.clone(),
                trace.len().to_string(),
                format!("{t:.1}"),
                format!("{:.0}", t * 1e3 / trace.len() as f64),
                prev.map_or("-".into(), |p| format!("×{:.1}", t / p)),
            ])?;
            prev = Some(t);
        }
    }
    if !finite.is_empty() {
        writeln!(
            out,
            "\nfinite languages (no long traces to check): {}",
            finite.join(", ")
        )
        .map_err(write_error)?;
    }
    Ok(())
}
