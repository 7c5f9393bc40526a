//! `taskgram bench`: the end-to-end figures of `BENCHMARKS.md`, measured side by side in one
//! run and printed as tables.
//!
//! - `tick`: the bare rapier step of the figure-1 world against `Sim::step` (servo update,
//!   kinematics, sensing) and against the executor's whole tick, from the same state in the
//!   compliant slide C_R (tool on the table), in alternating batches.
//! - `record`: the whole run with MCAP and rerun recording off and on, alternating runs.
//! - `solver`: the real-time factor at the scenario's step for several solver iteration
//!   counts, with the contact quality during C_R (normal force mean and noise).
//! - `analysis`: the `traces` summary and `check` on generated programs of growing size, and
//!   `check` on traces of 100, 1,000 and 10,000 events of the bundled recursive programs.
//! - `memory`: the peak resident memory of a 60-simulated-second run of the figure-1 world
//!   with and without recording, each in a child process.
//!
//! Wall-clock time is measured here only; nothing the runs compute depends on it.

use crate::commands::{run as run_cmd, traces};
use crate::{Format, InputError};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use taskgram_exec::{NoRecorder, Run, RunOptions, Scenario};
use taskgram_record::{Fanout, Recorder};
use taskgram_traces::{Checker, Label, Language, Membership, analyse_source, check};

/// The sections, in the order they run.
pub const SECTIONS: [&str; 5] = ["tick", "record", "solver", "analysis", "memory"];

#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// The figure-1 scenario (its world, its program, its task `R`).
    pub scenario: PathBuf,
    /// Directory of the bundled scenarios, searched for recursive programs.
    pub programs_dir: PathBuf,
    /// Sections to run; empty: all.
    pub only: Vec<String>,
    /// Small sizes and single runs: checks that the suite works, measures little.
    pub quick: bool,
}

/// The task of figure 1 whose ticks the `tick` section measures (the compliant slide).
const SLIDE_TASK: &str = "R";

fn other(e: impl std::fmt::Display) -> InputError {
    InputError::Other(e.to_string())
}

fn median(xs: &mut [f64]) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

fn micros(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

/// Runs the suite, tables to `out`, progress to `progress`.
pub fn run(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    for s in &cfg.only {
        if !SECTIONS.contains(&s.as_str()) {
            return Err(InputError::Other(format!(
                "unknown bench section `{s}` (sections: {})",
                SECTIONS.join(", ")
            )));
        }
    }
    let wanted = |s: &str| cfg.only.is_empty() || cfg.only.iter().any(|o| o == s);
    let io = |e: io::Error| InputError::Other(format!("writing output: {e}"));
    writeln!(
        out,
        "taskgram bench{}: {} ({} build), {} CPUs, load average {}",
        if cfg.quick { " --quick" } else { "" },
        cfg.scenario.display(),
        if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        },
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        load_average()
    )
    .map_err(io)?;
    type Section = fn(&BenchConfig, &mut dyn Write, &mut dyn Write) -> Result<(), InputError>;
    let sections: [(&str, Section); 5] = [
        ("tick", tick_section),
        ("record", record_section),
        ("solver", solver_section),
        ("analysis", analysis_section),
        ("memory", memory_section),
    ];
    for (name, section) in sections {
        if wanted(name) {
            section(cfg, out, progress)?;
            out.flush().map_err(io)?;
        }
    }
    writeln!(out, "\nload average at the end: {}", load_average()).map_err(io)?;
    Ok(())
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn load(path: &Path) -> Result<Scenario, InputError> {
    Scenario::load(path).map_err(|e| InputError::Other(format!("{}: {e}", path.display())))
}

// ----- tick -----

/// Wall time of the parts of every tick of one phase of the run, µs per tick.
#[derive(Default)]
struct TickTimes {
    physics: Vec<f64>,
    sim: Vec<f64>,
    tick: Vec<f64>,
    contact_ticks: usize,
}

fn tick_section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    let io = |e: io::Error| InputError::Other(format!("writing output: {e}"));
    let sc = load(&cfg.scenario)?;
    let rounds = if cfg.quick { 1 } else { 5 };
    // Per phase (the running tasks' names), the parts of each tick, over all rounds.
    let mut phases: Vec<(String, TickTimes)> = Vec::new();
    let mut first = None;
    for round in 0..rounds {
        let _ = writeln!(
            progress,
            "[tick] round {}/{rounds}: {}",
            round + 1,
            sc.path.display()
        );
        let sim = sc.build_sim().map_err(other)?;
        let mut run = Run::start(
            &sc,
            sim,
            &mut NoRecorder,
            RunOptions {
                log_every: 0,
                stop: None,
                keep_samples: true,
            },
        );
        let mut ticks = 0u64;
        loop {
            let phase = run.running_tasks().join(" ∥ ");
            let mut physics = Duration::ZERO;
            let mut sim_total = Duration::ZERO;
            let t0 = Instant::now();
            let ended = run
                .tick_with(&mut NoRecorder, &mut |sim| {
                    let t1 = Instant::now();
                    sim.begin_step();
                    let t2 = Instant::now();
                    sim.step_physics_only();
                    physics = t2.elapsed();
                    sim.finish_step();
                    sim_total = t1.elapsed();
                })
                .is_some();
            let total = t0.elapsed();
            if ended {
                break;
            }
            ticks += 1;
            let i = match phases.iter().position(|(p, _)| *p == phase) {
                Some(i) => i,
                None => {
                    phases.push((phase, TickTimes::default()));
                    phases.len() - 1
                }
            };
            let t = &mut phases[i].1;
            t.physics.push(micros(physics));
            t.sim.push(micros(sim_total));
            t.tick.push(micros(total));
            if !run.sim().contacts().is_empty() {
                t.contact_ticks += 1;
            }
        }
        first.get_or_insert((
            ticks,
            run.events()
                .iter()
                .map(|e| e.label.clone())
                .collect::<Vec<_>>(),
        ));
    }
    let (ticks, trace) = first.unwrap_or_default();
    writeln!(
        out,
        "\n## tick: the parts of every executor tick of {} ({ticks} ticks, trace {}, {rounds} rounds)\n",
        sc.path.display(),
        trace.join(" ")
    )
    .map_err(io)?;
    writeln!(out, "Timed inside each real tick: rapier's step (`Sim::step_physics_only`), `Sim::step` (+ servo update, kinematics, sensing), the executor's tick (`Run::tick`: + predicates, servos, interpreter, checker, stats). Sums over all ticks of the phase in all rounds; medians per tick in parentheses.\n").map_err(io)?;
    writeln!(out, "| phase (running tasks) | ticks in contact / ticks | rapier ms (µs/tick) | `Sim::step` ms (µs/tick) | executor tick ms (µs/tick) | `Sim::step` / rapier | executor / rapier |").map_err(io)?;
    writeln!(out, "| --- | --- | --- | --- | --- | --- | --- |").map_err(io)?;
    let mut all = (0.0, 0.0, 0.0);
    for (phase, t) in &mut phases {
        let sum = |xs: &[f64]| xs.iter().sum::<f64>();
        let (p, s, k) = (sum(&t.physics), sum(&t.sim), sum(&t.tick));
        all = (all.0 + p, all.1 + s, all.2 + k);
        let n = t.tick.len();
        writeln!(
            out,
            "| {} | {} / {n} | {:.1} ({:.1}) | {:.1} ({:.1}) | {:.1} ({:.1}) | {:.3} | {:.3} |",
            if phase.is_empty() {
                "(none)"
            } else {
                phase.as_str()
            },
            t.contact_ticks,
            p / 1e3,
            median(&mut t.physics),
            s / 1e3,
            median(&mut t.sim),
            k / 1e3,
            median(&mut t.tick),
            s / p,
            k / p
        )
        .map_err(io)?;
    }
    writeln!(
        out,
        "| whole run | | {:.1} | {:.1} | {:.1} | {:.3} | {:.3} |",
        all.0 / 1e3,
        all.1 / 1e3,
        all.2 / 1e3,
        all.1 / all.0,
        all.2 / all.0
    )
    .map_err(io)?;
    if let Some((_, t)) = phases.iter().find(|(p, _)| p == SLIDE_TASK) {
        let sum = |xs: &[f64]| xs.iter().sum::<f64>();
        writeln!(
            out,
            "\nexecutor overhead over the bare rapier step during C_{SLIDE_TASK}: {:+.1} % (target under 10 %)",
            (sum(&t.tick) / sum(&t.physics) - 1.0) * 100.0
        )
        .map_err(io)?;
    }
    Ok(())
}

// ----- record -----

struct TimedRun {
    wall_secs: f64,
    sim_secs: f64,
    report: taskgram_exec::RunReport,
}

fn timed_run(
    sc: &Scenario,
    recorder: &mut dyn Recorder,
    log_every: u64,
    keep_samples: bool,
) -> Result<TimedRun, InputError> {
    let sim = sc.build_sim().map_err(other)?;
    let opts = RunOptions {
        log_every,
        stop: None,
        keep_samples,
    };
    let f = run_cmd::execute(sc, sim, recorder, &opts);
    Ok(TimedRun {
        wall_secs: f.wall_secs,
        sim_secs: f.report.sim_secs,
        report: f.report,
    })
}

fn scratch_dir() -> Result<PathBuf, InputError> {
    let dir = std::env::temp_dir().join(format!("taskgram-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .map_err(|e| InputError::Other(format!("{}: {e}", dir.display())))?;
    Ok(dir)
}

fn record_section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    let io = |e: io::Error| InputError::Other(format!("writing output: {e}"));
    let sc = load(&cfg.scenario)?;
    let dir = scratch_dir()?;
    let rounds = if cfg.quick { 1 } else { 5 };
    let variants: [(&str, Option<u64>); 3] = [
        ("off", None),
        ("`--mcap --rrd --log-every 10`", Some(10)),
        ("`--mcap --rrd --log-every 1`", Some(1)),
    ];
    let mut walls = vec![Vec::new(); variants.len()];
    let mut sizes = vec![(0u64, 0u64); variants.len()];
    let mut sim_secs = 0.0;
    for round in 0..rounds {
        for (v, (name, log_every)) in variants.iter().enumerate() {
            let _ = writeln!(progress, "[record] round {}/{rounds}: {name}", round + 1);
            let r = match log_every {
                // As `taskgram run` without a sink: no tick is logged.
                None => timed_run(&sc, &mut Fanout::default(), 0, false)?,
                Some(n) => {
                    let rc = run_cmd::RunConfig {
                        scenario: sc.path.clone(),
                        format: Format::Json,
                        mcap: Some(dir.join("bench.mcap")),
                        rrd: Some(dir.join("bench.rrd")),
                        spawn: false,
                        log_every: *n,
                    };
                    let mut fan = run_cmd::recorders(&rc)?;
                    let r = timed_run(&sc, &mut fan, *n, false)?;
                    drop(fan);
                    let size = |p: &Path| std::fs::metadata(p).map_or(0, |m| m.len());
                    sizes[v] = (size(&dir.join("bench.mcap")), size(&dir.join("bench.rrd")));
                    r
                }
            };
            sim_secs = r.sim_secs;
            walls[v].push(r.wall_secs);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    writeln!(
        out,
        "\n## record: the whole run, recording off and on ({sim_secs:.3} s simulated, {rounds} alternating rounds)\n"
    )
    .map_err(io)?;
    writeln!(
        out,
        "| recording | wall s (median) | real-time factor | ratio to off | MCAP | .rrd |"
    )
    .map_err(io)?;
    writeln!(out, "| --- | --- | --- | --- | --- | --- |").map_err(io)?;
    let base = median(&mut walls[0].clone());
    for (v, (name, _)) in variants.iter().enumerate() {
        let w = median(&mut walls[v]);
        let (m, r) = sizes[v];
        let kib = |b: u64| {
            if b == 0 {
                "-".to_string()
            } else {
                format!("{} KiB", b / 1024)
            }
        };
        writeln!(
            out,
            "| {name} | {w:.3} | {:.1}× | {:.2} | {} | {} |",
            sim_secs / w,
            w / base,
            kib(m),
            kib(r)
        )
        .map_err(io)?;
    }
    writeln!(out, "\ntarget: recording on at most 1.2× off").map_err(io)?;
    Ok(())
}

// ----- solver -----

/// The scenario's text with `solver_iterations` set in its `[world]` table.
fn with_solver_iterations(text: &str, n: usize) -> Result<String, InputError> {
    let mut lines: Vec<String> = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("solver_iterations"))
        .map(str::to_string)
        .collect();
    let at = lines
        .iter()
        .position(|l| l.trim() == "[world]")
        .ok_or_else(|| InputError::Other("the scenario has no [world] table".into()))?;
    lines.insert(at + 1, format!("solver_iterations = {n}"));
    Ok(lines.join("\n") + "\n")
}

/// Normal force during the slide, from the run's per-tick samples: (mean, standard
/// deviation, peak-to-peak) of the z force, and the mean height of the tool point, after
/// the first `skip_secs` of the slide.
fn slide_force(r: &taskgram_exec::RunReport, skip_secs: f64) -> Option<(f64, f64, f64, f64)> {
    let start = r
        .stats
        .samples
        .iter()
        .find(|s| s.tasks.iter().any(|t| t == SLIDE_TASK))?
        .time_secs;
    let slide: Vec<&taskgram_exec::run::StatSample> = r
        .stats
        .samples
        .iter()
        .filter(|s| s.time_secs >= start + skip_secs && s.tasks.iter().any(|t| t == SLIDE_TASK))
        .collect();
    let fz: Vec<f64> = slide.iter().map(|s| s.force_world_n[2]).collect();
    let z = slide.iter().map(|s| s.tool_position[2]).sum::<f64>() / slide.len().max(1) as f64;
    if fz.is_empty() {
        return None;
    }
    let n = fz.len() as f64;
    let mean = fz.iter().sum::<f64>() / n;
    let var = fz.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / n;
    let lo = fz.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = fz.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some((mean, var.sqrt(), hi - lo, z))
}

fn solver_section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    let io = |e: io::Error| InputError::Other(format!("writing output: {e}"));
    let base = load(&cfg.scenario)?;
    let iterations: &[usize] = if cfg.quick { &[4] } else { &[1, 2, 4, 8, 12] };
    let rounds = if cfg.quick { 1 } else { 3 };
    let mut scenarios = Vec::new();
    for &n in iterations {
        let text = with_solver_iterations(&base.text, n)?;
        let sc = Scenario::from_text(&base.path, text)
            .map_err(|e| InputError::Other(format!("{}: {e}", base.path.display())))?;
        scenarios.push((n, sc));
    }
    let mut walls = vec![Vec::new(); scenarios.len()];
    let mut reports = Vec::new();
    for round in 0..rounds {
        for (i, (n, sc)) in scenarios.iter().enumerate() {
            let _ = writeln!(
                progress,
                "[solver] round {}/{rounds}: {n} iterations",
                round + 1
            );
            let r = timed_run(sc, &mut NoRecorder, 0, true)?;
            walls[i].push(r.wall_secs);
            if round == 0 {
                reports.push((r.sim_secs, r.report));
            }
        }
    }
    // Every bundled scenario at each setting: which still meet their expectation.
    let mut files: Vec<PathBuf> = bundled_files(&cfg.programs_dir, "toml");
    files.sort();
    if cfg.quick {
        files.truncate(2);
    }
    let mut bundled = Vec::new();
    for &n in iterations {
        let _ = writeln!(
            progress,
            "[solver] {} bundled scenarios at {n} iterations",
            files.len()
        );
        let (mut passed, mut failed) = (0usize, Vec::new());
        for f in &files {
            let Ok(sc) = Scenario::load(f) else { continue };
            let Ok(text) = with_solver_iterations(&sc.text, n) else {
                continue;
            };
            let Ok(sc) = Scenario::from_text(f, text) else {
                continue;
            };
            let r = timed_run(&sc, &mut NoRecorder, 0, false)?;
            if r.report.passed() {
                passed += 1;
            } else {
                failed.push(
                    f.strip_prefix(&cfg.programs_dir)
                        .unwrap_or(f)
                        .display()
                        .to_string(),
                );
            }
        }
        bundled.push((passed, failed));
    }
    writeln!(
        out,
        "\n## solver: real-time factor and contact quality by solver iterations ({}, dt = {} s, no recording, {rounds} alternating rounds)\n",
        base.path.display(),
        base.file.world.dt_secs
    )
    .map_err(io)?;
    writeln!(
        out,
        "| solver iterations | trace | expected | sim s | wall s (median) | real-time factor | C_{SLIDE_TASK} fz mean N | fz std N | fz peak-to-peak N | tool z mm | bundled scenarios passing |"
    )
    .map_err(io)?;
    writeln!(
        out,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    )
    .map_err(io)?;
    for (i, (n, _)) in scenarios.iter().enumerate() {
        let w = median(&mut walls[i]);
        let (sim_secs, r) = &reports[i];
        let ok = r.expectation.as_ref().is_some_and(|e| e.ok);
        let force = slide_force(r, 0.5)
            .map(|(m, s, p, z)| format!("{m:.2} | {s:.3} | {p:.2} | {:.3}", z * 1e3))
            .unwrap_or_else(|| "- | - | - | -".into());
        let (passed, failed) = &bundled[i];
        writeln!(
            out,
            "| {n}{} | {} | {} | {sim_secs:.3} | {w:.3} | {:.1}× | {force} | {passed}/{}{} |",
            if *n == taskgram_exec::DEFAULT_SOLVER_ITERATIONS {
                " (default)"
            } else {
                ""
            },
            r.trace().join(" "),
            if ok { "met" } else { "missed" },
            sim_secs / w,
            passed + failed.len(),
            if failed.is_empty() {
                String::new()
            } else {
                format!(" (failing: {})", failed.join(", "))
            }
        )
        .map_err(io)?;
    }
    writeln!(
        out,
        "\ntarget: at least 20× real time at the default; force and tool height (z of the tool point; the table top is z = 0) after the first 0.5 s of C_{SLIDE_TASK}; bundled scenarios: every scenario under {} run once at each setting",
        cfg.programs_dir.display()
    )
    .map_err(io)?;
    Ok(())
}

// ----- analysis -----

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

fn time_median<T>(reps: usize, mut f: impl FnMut() -> T) -> f64 {
    let mut xs: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(f());
            micros(t.elapsed())
        })
        .collect();
    median(&mut xs)
}

fn analysis_section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    let io = |e: io::Error| InputError::Other(format!("writing output: {e}"));
    let sizes: &[usize] = if cfg.quick {
        &[10, 100]
    } else {
        &[10, 100, 1_000]
    };
    let reps = if cfg.quick { 3 } else { 11 };
    writeln!(
        out,
        "\n## analysis: generated programs (`n_i -> C_Ti n_i+1 | (C_Ui, C_Ti) n_i+1 | (c <> C_Ui) n_i+1`), median of {reps}\n"
    )
    .map_err(io)?;
    writeln!(out, "| productions | `traces` summary ms (analysis, listing to the limit, outcome points) | outcome points | `check` of a {{2n}}-event trace µs |").map_err(io)?;
    writeln!(out, "| --- | --- | --- | --- |").map_err(io)?;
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
            traces::run(&loaded, &tcfg, &mut io::sink(), &mut io::sink()).map_err(io)?;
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
        writeln!(out, "| {n} | {t_summary:.2} | {points} | {t_check:.1} |").map_err(io)?;
    }

    // The bundled programs: check on long traces of the recursive ones.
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
    .map_err(io)?;
    writeln!(
        out,
        "| program | events | `check` µs | ns per event | growth for ×10 events |"
    )
    .map_err(io)?;
    writeln!(out, "| --- | --- | --- | --- | --- |").map_err(io)?;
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
            writeln!(
                out,
                "| {name} | {} | {t:.1} | {:.0} | {} |",
                trace.len(),
                t * 1e3 / trace.len() as f64,
                prev.map_or("-".into(), |p| format!("×{:.1}", t / p))
            )
            .map_err(io)?;
            prev = Some(t);
        }
    }
    if !finite.is_empty() {
        writeln!(
            out,
            "\nfinite languages (no long traces to check): {}",
            finite.join(", ")
        )
        .map_err(io)?;
    }
    Ok(())
}

/// Files under `dir` (recursively) with extension `ext`.
fn bundled_files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(bundled_files(&p, ext));
        } else if p.extension().is_some_and(|x| x == ext) {
            out.push(p);
        }
    }
    out
}

// ----- memory -----

/// A program that holds the probe pressed on the figure-1 table until the run's limit.
const HOLD_PROGRAM: &str = "\
task P {
    control   move_to(target = [0.50, 0.133, 0.01], gain = 3, max_speed = 0.15)
    goal      at(target = [0.50, 0.133, 0.01], tol = 0.002)
    invariant not contact()
    timeout   4
}
task Q {
    control   comply(x = force(0), y = force(0), z = force(-10, q = 0.0005, max_speed = 0.005))
    goal      E against table(force = 5, dwell = 0.05)
    invariant abs(fx) < 5 and abs(fy) < 5
    timeout   5
}
task H {
    // press on the table at 10 N; the goal never holds: the run ends at its limit
    control   comply(x = force(0), y = force(0), z = force(-10, q = 0.0002, max_speed = 0.01))
    goal      E against wall(force = 3)
    invariant abs(fx) < 20 and abs(fy) < 20
}
grammar hold {
    start h
    h -> C_P C_Q C_H
}
";

/// The figure-1 scenario with `HOLD_PROGRAM` and a run limit of `secs`, its robot path made
/// absolute so the text can live in a scratch directory.
fn hold_scenario(base: &Scenario, program: &Path, secs: f64) -> Result<String, InputError> {
    let urdf = base.dir().join(&base.file.world.robot.urdf);
    let urdf = urdf
        .canonicalize()
        .map_err(|e| InputError::Other(format!("{}: {e}", urdf.display())))?;
    let mut text = String::new();
    for line in base.text.lines() {
        let t = line.trim_start();
        if t.starts_with("[expect]") {
            break;
        }
        if t.starts_with("program") {
            text.push_str(&format!("program = {:?}\n", program.display().to_string()));
        } else if t.starts_with("max_sim_secs") {
            text.push_str(&format!("max_sim_secs = {secs}\n"));
        } else if t.starts_with("urdf") {
            text.push_str(&format!("urdf = {:?}\n", urdf.display().to_string()));
        } else {
            text.push_str(line);
            text.push('\n');
        }
    }
    Ok(text)
}

/// This process's peak resident set (`VmHWM`), KiB; Linux only.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The child of the `memory` section: runs the hold scenario (recording to `dir` when
/// `log_every` is given) and prints `ticks sim_secs peak_kib mcap_bytes rrd_bytes`.
pub fn memory_child(
    scenario: &Path,
    dir: &Path,
    secs: f64,
    log_every: Option<u64>,
    out: &mut dyn Write,
) -> Result<(), InputError> {
    let base = load(scenario)?;
    let program = dir.join("hold.task");
    std::fs::write(&program, HOLD_PROGRAM).map_err(other)?;
    let path = dir.join("hold.toml");
    let text = hold_scenario(&base, &program, secs)?;
    std::fs::write(&path, &text).map_err(other)?;
    let sc = load(&path)?;
    let (mcap, rrd) = (dir.join("hold.mcap"), dir.join("hold.rrd"));
    let r = match log_every {
        None => timed_run(&sc, &mut NoRecorder, 0, false)?,
        Some(n) => {
            let rc = run_cmd::RunConfig {
                scenario: path.clone(),
                format: Format::Json,
                mcap: Some(mcap.clone()),
                rrd: Some(rrd.clone()),
                spawn: false,
                log_every: n,
            };
            let mut fan = run_cmd::recorders(&rc)?;
            let r = timed_run(&sc, &mut fan, n, false)?;
            drop(fan);
            r
        }
    };
    let size = |p: &Path| std::fs::metadata(p).map_or(0, |m| m.len());
    writeln!(
        out,
        "{} {} {} {} {} {}",
        r.report.ticks,
        r.sim_secs,
        peak_rss_kib().unwrap_or(0),
        size(&mcap),
        size(&rrd),
        r.report.trace().join(",")
    )
    .map_err(other)?;
    Ok(())
}

fn memory_section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    let io = |e: io::Error| InputError::Other(format!("writing output: {e}"));
    let secs = if cfg.quick { 2.0 } else { 60.0 };
    let exe = std::env::current_exe().map_err(other)?;
    let dir = scratch_dir()?;
    writeln!(
        out,
        "\n## memory: peak resident memory of a {secs}-simulated-second run (figure-1 world, P, Q, then pressing on the table until the limit), one child process each\n"
    )
    .map_err(io)?;
    writeln!(
        out,
        "| recording | ticks | peak RSS MiB | MCAP | .rrd | trace |"
    )
    .map_err(io)?;
    writeln!(out, "| --- | --- | --- | --- | --- | --- |").map_err(io)?;
    for (name, log_every) in [
        ("off", None),
        ("`--mcap --rrd --log-every 10`", Some(10)),
        ("`--mcap --rrd --log-every 1`", Some(1)),
    ] {
        let _ = writeln!(progress, "[memory] {secs} s run, recording {name}");
        let mut cmd = std::process::Command::new(&exe);
        cmd.arg("bench")
            .arg("--memory-child")
            .arg(&dir)
            .arg("--memory-secs")
            .arg(secs.to_string())
            .arg("--scenario")
            .arg(&cfg.scenario);
        if let Some(n) = log_every {
            cmd.arg("--memory-log-every").arg(n.to_string());
        }
        let o = cmd.output().map_err(other)?;
        if !o.status.success() {
            let _ = std::fs::remove_dir_all(&dir);
            return Err(InputError::Other(format!(
                "the memory child failed: {}",
                String::from_utf8_lossy(&o.stderr)
            )));
        }
        let line = String::from_utf8_lossy(&o.stdout).trim().to_string();
        let f: Vec<&str> = line.split_whitespace().collect();
        let num = |i: usize| {
            f.get(i)
                .and_then(|x| x.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
        };
        let kib = |b: f64| {
            if b > 0.0 {
                format!("{:.0} KiB", b / 1024.0)
            } else {
                "-".into()
            }
        };
        writeln!(
            out,
            "| {name} | {} | {:.1} | {} | {} | {} |",
            num(0),
            num(2) / 1024.0,
            kib(num(3)),
            kib(num(4)),
            f.get(5).copied().unwrap_or("").replace(',', " ")
        )
        .map_err(io)?;
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
