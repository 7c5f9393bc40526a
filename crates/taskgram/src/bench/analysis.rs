//! `analysis`: the `traces` summary, `verify` of one property and `check` on generated
//! programs of growing size; `verify` and `traces` of the paper's program as whole processes;
//! and `check` on long member traces of the bundled recursive programs.

use std::io::{self, Write};
use std::path::Path;

use taskgram_traces::{Checker, Label, Language, Membership, analyse_source, check};

use super::table::Table;
use super::{BenchConfig, Target, bundled_files, time_median, write_error};
use crate::commands::{traces, verify};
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
) -> Result<Vec<Target>, InputError> {
    let reps = if cfg.quick { 3 } else { 11 };
    generated_programs(cfg, reps, out, progress)?;
    paper_processes(cfg, reps, out, progress)?;
    bundled_long_traces(cfg, reps, out, progress)?;
    Ok(Vec::new())
}

/// `taskgram verify` (ten properties) and `taskgram traces` of the paper's program, each as
/// a whole process of this binary: what a user waits for.
fn paper_processes(
    cfg: &BenchConfig,
    reps: usize,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    let program = scenario_program(&cfg.scenario)?;
    let exe = std::env::current_exe()
        .map_err(|e| InputError::Other(format!("cannot find this binary: {e}")))?;
    let program_arg = program.display().to_string();
    let mut verify_args = vec!["verify".to_string(), program_arg.clone()];
    for p in taskgram_traces::generate::PAPER_PROPERTIES {
        verify_args.extend(["--property".to_string(), p.to_string()]);
    }
    let traces_args = vec!["traces".to_string(), program_arg.clone()];
    writeln!(
        out,
        "
## analysis: the paper's program ({program_arg}) as whole processes, median of {reps}
"
    )
    .map_err(write_error)?;
    let mut table = Table::start(out, &["command", "exit", "ms (whole process)"])?;
    for (what, args) in [
        ("`verify` of 10 properties", &verify_args),
        ("`traces`", &traces_args),
    ] {
        let _ = writeln!(progress, "[analysis] {what} of {program_arg}");
        let spawn = || std::process::Command::new(&exe).args(args).output();
        let first = spawn().map_err(|e| InputError::Other(format!("cannot run {exe:?}: {e}")))?;
        let code = first.status.code().unwrap_or(-1);
        if code == 2 || code < 0 {
            return Err(InputError::Other(format!(
                "{what} failed: {}",
                String::from_utf8_lossy(&first.stderr)
            )));
        }
        let t = time_median(reps, spawn) / 1e3;
        table.row([what.to_string(), code.to_string(), format!("{t:.1}")])?;
    }
    Ok(())
}

/// The program file a scenario runs (its `program`, relative to the scenario).
fn scenario_program(scenario: &Path) -> Result<std::path::PathBuf, InputError> {
    let text = std::fs::read_to_string(scenario)
        .map_err(|e| InputError::Other(format!("cannot read {}: {e}", scenario.display())))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e| InputError::Other(format!("{}: {e}", scenario.display())))?;
    let program = table
        .get("program")
        .and_then(toml::Value::as_str)
        .ok_or_else(|| InputError::Other(format!("{} names no program", scenario.display())))?;
    Ok(scenario.parent().unwrap_or(Path::new(".")).join(program))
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
            "`verify` of one property ms",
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
        let property = taskgram_traces::generate::chain_property(n);
        let loaded =
            crate::input::load_program_text(Path::new("generated.task"), src.clone(), false)?;
        let vcfg = verify::VerifyConfig {
            properties: vec![property.clone()],
            max_len: traces::DEFAULT_INFINITE_MAX_LEN,
            work_limit: traces::DEFAULT_WORK_LIMIT,
            format: Format::Text,
        };
        let props = verify::properties(&loaded, &vcfg, false)?;
        let verified = || verify::check(&loaded, &props, &vcfg);
        let results = verified()?;
        if !results.iter().all(|(r, _)| r.holds && r.bound.is_none()) {
            return Err(InputError::Other(format!(
                "`{property}` should hold exactly on the generated program of {n}"
            )));
        }
        let t_verify = time_median(reps, verified) / 1e3;
        table.row([
            n.to_string(),
            format!("{t_summary:.2}"),
            points.to_string(),
            format!("{t_verify:.2}"),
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
