//! `tick`: the parts of every executor tick of the figure-1 run, timed inside the real tick.
//!
//! Each tick is driven through `Run::tick_with` with the simulator's step done in its three
//! stages (`Sim::begin_step`, `Sim::step_physics_only`, `Sim::finish_step`, exactly
//! `Sim::step`), so rapier's step, the whole `Sim::step` and the executor's tick are measured
//! from the same state, per phase of the run (the running tasks).

use std::io::Write;
use std::time::{Duration, Instant};

use taskgram_exec::{NoRecorder, Run, RunOptions};

use super::table::Table;
use super::{BenchConfig, SLIDE_TASK, Target, load, median, micros, other, write_error};
use crate::InputError;

/// Wall time of the parts of every tick of one phase of the run, µs per tick.
#[derive(Default)]
struct TickTimes {
    physics: Vec<f64>,
    sim: Vec<f64>,
    tick: Vec<f64>,
    contact_ticks: usize,
}

pub(super) fn section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<Vec<Target>, InputError> {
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
            // As `taskgram run` runs it without a sink: no tick logged, no samples kept.
            RunOptions {
                log_every: 0,
                stop: None,
                keep_samples: false,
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
    .map_err(write_error)?;
    writeln!(out, "Timed inside each real tick: rapier's step (`Sim::step_physics_only`), `Sim::step` (+ servo update, kinematics, sensing), the executor's tick (`Run::tick`: + predicates, servos, interpreter, checker, stats). Sums over all ticks of the phase in all rounds; medians per tick in parentheses.\n").map_err(write_error)?;
    let mut table = Table::start(
        out,
        &[
            "phase (running tasks)",
            "ticks in contact / ticks",
            "rapier ms (µs/tick)",
            "`Sim::step` ms (µs/tick)",
            "executor tick ms (µs/tick)",
            "`Sim::step` / rapier",
            "executor / rapier",
        ],
    )?;
    let sum = |xs: &[f64]| xs.iter().sum::<f64>();
    let mut all = (0.0, 0.0, 0.0);
    for (phase, t) in &mut phases {
        let (p, s, k) = (sum(&t.physics), sum(&t.sim), sum(&t.tick));
        all = (all.0 + p, all.1 + s, all.2 + k);
        let n = t.tick.len();
        table.row([
            if phase.is_empty() {
                "(none)".to_string()
            } else {
                phase.clone()
            },
            format!("{} / {n}", t.contact_ticks),
            format!("{:.1} ({:.1})", p / 1e3, median(&mut t.physics)),
            format!("{:.1} ({:.1})", s / 1e3, median(&mut t.sim)),
            format!("{:.1} ({:.1})", k / 1e3, median(&mut t.tick)),
            format!("{:.3}", s / p),
            format!("{:.3}", k / p),
        ])?;
    }
    table.row([
        "whole run".to_string(),
        String::new(),
        format!("{:.1}", all.0 / 1e3),
        format!("{:.1}", all.1 / 1e3),
        format!("{:.1}", all.2 / 1e3),
        format!("{:.3}", all.1 / all.0),
        format!("{:.3}", all.2 / all.0),
    ])?;
    if let Some((_, t)) = phases.iter().find(|(p, _)| p == SLIDE_TASK) {
        writeln!(
            out,
            "\nexecutor overhead over the bare rapier step during C_{SLIDE_TASK}: {:+.1} %, whole run {:+.1} % (target: at most +5 %)",
            (sum(&t.tick) / sum(&t.physics) - 1.0) * 100.0,
            (all.2 / all.0 - 1.0) * 100.0
        )
        .map_err(write_error)?;
    }
    let ratio = all.2 / all.0;
    Ok(vec![Target {
        what: "executor tick over the bare rapier step, figure 1, whole run".into(),
        measured: format!("{ratio:.3}×"),
        goal: "≤ 1.05× (issue 18)",
        met: ratio <= 1.05,
    }])
}
