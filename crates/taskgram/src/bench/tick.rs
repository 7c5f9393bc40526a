//! `tick`: the parts of every executor tick of the figure-1 run, timed inside the real tick.
//!
//! Each tick is driven through `Run::tick_with` with the simulator's step done in its three
//! stages (`Sim::begin_step`, `Sim::step_physics_only`, `Sim::finish_step`, exactly
//! `Sim::step`), so rapier's step, the whole `Sim::step` and the executor's tick are measured
//! in the same run, per phase of the run (the running tasks).
//!
//! A tick times one of the three parts only, in turn (tick `i` of round `r` the part
//! `(i + r) mod 3`), so each measured interval holds one pair of clock reads, whichever part it
//! is: timing all three in every tick put six clock reads (about 35 ns each on the project's
//! VM) inside the executor's interval and one inside rapier's, which read as executor work.
//! The run is deterministic, so over a multiple of three rounds every tick's state is measured
//! once for each part, and the sums compare the same ticks.

use std::io::Write;
use std::time::Instant;

use taskgram_exec::{NoRecorder, Run, RunOptions};

use super::table::Table;
use super::{BenchConfig, SLIDE_TASK, Target, load, median, micros, other, write_error};
use crate::InputError;

/// The part of a tick one tick times.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Part {
    /// rapier's step (`Sim::step_physics_only`).
    Physics,
    /// The whole `Sim::step`.
    Sim,
    /// The executor's whole tick.
    Tick,
}

impl Part {
    fn of(tick: u64, round: usize) -> Self {
        match (tick + round as u64) % 3 {
            0 => Self::Physics,
            1 => Self::Sim,
            _ => Self::Tick,
        }
    }
}

/// Wall time of the parts of the ticks of one phase of the run that timed them, µs per tick.
#[derive(Default)]
struct TickTimes {
    physics: Vec<f64>,
    sim: Vec<f64>,
    tick: Vec<f64>,
    contact_ticks: usize,
    ticks: usize,
}

pub(super) fn section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<Vec<Target>, InputError> {
    let sc = load(&cfg.scenario)?;
    // A multiple of three: every tick's state timed once per part in every three rounds.
    let rounds = if cfg.quick { 3 } else { 6 };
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
        let mut phase_index = None;
        let mut last_running: Vec<String> = Vec::new();
        loop {
            // The phase is looked up only when the running tasks change: no allocation in a
            // tick's ordinary course, outside the timed parts as inside.
            let running = run.running_tasks();
            if phase_index.is_none() || running.iter().ne(last_running.iter()) {
                last_running = running.iter().map(|s| (*s).to_string()).collect();
                let phase = running.join(" ∥ ");
                phase_index = Some(match phases.iter().position(|(p, _)| *p == phase) {
                    Some(i) => i,
                    None => {
                        phases.push((phase, TickTimes::default()));
                        phases.len() - 1
                    }
                });
            }
            let part = Part::of(ticks, round);
            let mut inner = 0.0;
            let t0 = (part == Part::Tick).then(Instant::now);
            let ended = run
                .tick_with(&mut NoRecorder, &mut |sim| {
                    let t1 = (part == Part::Sim).then(Instant::now);
                    sim.begin_step();
                    let t2 = (part == Part::Physics).then(Instant::now);
                    sim.step_physics_only();
                    if let Some(t2) = t2 {
                        inner = micros(t2.elapsed());
                    }
                    sim.finish_step();
                    if let Some(t1) = t1 {
                        inner = micros(t1.elapsed());
                    }
                })
                .is_some();
            let total = t0.map_or(0.0, |t0| micros(t0.elapsed()));
            if ended {
                break;
            }
            ticks += 1;
            let t = &mut phases[phase_index.expect("set above")].1;
            match part {
                Part::Tick => t.tick.push(total),
                Part::Sim => t.sim.push(inner),
                Part::Physics => t.physics.push(inner),
            }
            if round == 0 {
                t.ticks += 1;
                if !run.sim().contacts().is_empty() {
                    t.contact_ticks += 1;
                }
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
    writeln!(out, "Timed inside each real tick: rapier's step (`Sim::step_physics_only`), `Sim::step` (+ servo update, kinematics, sensing), the executor's tick (`Run::tick`: + predicates, servos, interpreter, checker, stats). Each tick times one of the three parts, in turn from tick to tick and round to round, so each interval holds one pair of clock reads; over the rounds every tick is timed for each part alike. Sums over the ticks of the phase that timed the part; medians per tick in parentheses.\n").map_err(write_error)?;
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
    // The run's last look at the running tasks (none, as it ends) times nothing.
    phases.retain(|(_, t)| t.ticks > 0);
    for (phase, t) in &mut phases {
        let (p, s, k) = (sum(&t.physics), sum(&t.sim), sum(&t.tick));
        all = (all.0 + p, all.1 + s, all.2 + k);
        table.row([
            if phase.is_empty() {
                "(none)".to_string()
            } else {
                phase.clone()
            },
            format!("{} / {}", t.contact_ticks, t.ticks),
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
    // The same in absolute terms: what our part of a tick costs, whatever the physics costs.
    let count = |f: fn(&TickTimes) -> usize| phases.iter().map(|(_, t)| f(t)).sum::<usize>();
    let mean = |total: f64, n: usize| if n == 0 { f64::NAN } else { total / n as f64 };
    let physics = mean(all.0, count(|t| t.physics.len()));
    let sim = mean(all.1, count(|t| t.sim.len()));
    let tick = mean(all.2, count(|t| t.tick.len()));
    writeln!(
        out,
        "our part of a tick, whole run: {:.2} µs a tick (the simulator's servo update and sensing {:.2}, the executor's predicates, servos, interpreter and checks {:.2}), against rapier's step of {physics:.2} µs",
        tick - physics,
        sim - physics,
        tick - sim,
    )
    .map_err(write_error)?;
    let ratio = all.2 / all.0;
    Ok(vec![Target {
        what: "executor tick over the bare rapier step, figure 1, whole run".into(),
        measured: format!("{ratio:.3}×"),
        goal: "≤ 1.05× (issue 18)",
        met: ratio <= 1.05,
    }])
}
