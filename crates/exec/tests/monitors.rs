//! Monitors a real cell can trust (issue 15): oracle contact forces that behave like
//! measurements (low-passed, with a dwell), sensed mode where a sensor fault reaches every
//! monitor, `start(v)`, and events that name the part of a predicate that decided them.

use std::path::{Path, PathBuf};
use taskgram_exec::channels::ChannelBank;
use taskgram_exec::eval::{Env, PredState, Sensed, eval};
use taskgram_exec::scenario::Fault;
use taskgram_exec::vocab::{self, Cell, MonitorMode};
use taskgram_exec::{LoadOptions, NoRecorder, RunReport, Scenario, run};
use taskgram_sim::nalgebra::Vector3;
use taskgram_sim::{Sim, ToolContact, WorldSpec};
use taskgram_traces::Outcome;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/monitors")
        .join(name)
}

/// The first tick at which `task`'s goal became true and the first at which its invariant
/// broke, over 300 ticks of 1 ms in which the tool touches the table only at tick 100, with
/// `peak_n`; the world's wrist sensor is low-passed at 20 Hz.
fn one_tick_impact(fields: &str, peak_n: f64) -> (Option<u64>, Option<u64>) {
    let mut world = WorldSpec::ur5e_probe_over_table();
    world.sensor.lowpass_hz = Some(20.0);
    let text = format!("task a {{ control hold() {fields} }}\nmain a\n");
    let (program, _) = taskgram_language::compile(&text).expect("the program parses");
    let cell = Cell::of_world(&world, [], MonitorMode::Oracle);
    let plans = vocab::compile(&program, &cell).expect("the program compiles");
    let sim = Sim::new(&world, Path::new(".")).expect("the world builds");
    let mut bank = ChannelBank::new(&plans.channels, sim.dt_secs());
    let plan = &plans.tasks[0];
    let base = Sensed::read(&sim);
    let (mut goal, mut invariant) = (PredState::new(&plan.goal), PredState::new(&plan.invariant));
    let (mut reached, mut broke) = (None, None);
    for tick in 0..300u64 {
        let mut sensed = base.clone();
        sensed.tick = tick;
        sensed.time_secs = tick as f64 * sim.dt_secs();
        sensed.contacts = if tick == 100 {
            vec![ToolContact {
                object: "table".into(),
                normal_force_n: peak_n,
                normal_world: Vector3::z(),
            }]
        } else {
            Vec::new()
        };
        bank.update(&sim, &mut sensed);
        let env = Env {
            sensed: &sensed,
            sim: &sim,
            started_secs: 0.0,
            axes: None,
        };
        if reached.is_none() && eval(&plan.goal, &env, &mut goal).value {
            reached = Some(tick);
        }
        if broke.is_none() && !eval(&plan.invariant, &env, &mut invariant).value {
            broke = Some(tick);
        }
    }
    (reached, broke)
}

#[test]
fn a_one_tick_impact_100_n_above_the_threshold_neither_reaches_against_nor_breaks_not_contact() {
    let fields = "goal E against table(force = 5) invariant not contact()";
    assert_eq!(one_tick_impact(fields, 105.0), (None, None));
}

#[test]
fn with_raw_values_a_one_tick_impact_reaches_against_and_breaks_not_contact() {
    let fields = "goal E against table(force = 5, raw = true) invariant not contact(raw = true)";
    assert_eq!(one_tick_impact(fields, 105.0), (Some(100), Some(100)));
}

#[test]
fn a_dwell_of_zero_still_needs_the_filtered_force_to_reach_the_threshold() {
    // 105 N for one tick low-passed at 20 Hz is 12.4 N; the instantaneous force is 105 N,
    // so with no dwell the tick counts for a threshold under 12.4 N, not for one above.
    assert_eq!(
        one_tick_impact("goal E against table(force = 5, dwell = 0)", 105.0).0,
        Some(100)
    );
    assert_eq!(
        one_tick_impact("goal E against table(force = 15, dwell = 0)", 105.0).0,
        None
    );
}

/// Runs `settle.toml` in `mode`, with a bias fault of `bias_world_n` (world frame) on the
/// wrist sensor at 6.1 s when given.
fn settle(mode: MonitorMode, bias_world_n: Option<Vector3<f64>>) -> RunReport {
    let path = data("settle.toml");
    let options = LoadOptions {
        monitors: Some(mode),
    };
    let mut sc = Scenario::load_with(&path, options).expect("the scenario loads");
    if let Some(b) = bias_world_n {
        // The bias is in the sensor frame; the probe points down all along, so its pose at
        // the start turns the world direction into it.
        let sim = sc.build_sim().expect("the world builds");
        let f = sim.sensor_pose().rotation.inverse() * b;
        sc.file.faults.push(Fault::Bias {
            at_secs: 6.1,
            bias: [f.x, f.y, f.z, 0.0, 0.0, 0.0],
        });
    }
    run(&sc, &mut NoRecorder, &Default::default()).expect("the simulation runs")
}

fn labels(r: &RunReport) -> Vec<(String, u64)> {
    r.events.iter().map(|e| (e.label.clone(), e.tick)).collect()
}

#[test]
fn in_oracle_mode_a_sensor_bias_does_not_change_the_against_predicate() {
    // The sensor reads 3 N less pressing than there is.
    let bias = Vector3::new(0.0, 0.0, -3.0);
    let clean = settle(MonitorMode::Oracle, None);
    let biased = settle(MonitorMode::Oracle, Some(bias));
    assert_eq!(clean.outcome, Some(Outcome::Success), "{:?}", clean.trace());
    assert_eq!(labels(&clean), labels(&biased));
    let decided = |r: &RunReport| r.events.last().and_then(|e| e.decided_by.clone());
    assert_eq!(
        decided(&clean),
        decided(&biased),
        "the same force, to the bit"
    );
}

#[test]
fn in_sensed_mode_a_3_n_bias_changes_the_outcome_of_a_goal_within_3_n_of_the_set_point() {
    let bias = Vector3::new(0.0, 0.0, -3.0);
    let clean = settle(MonitorMode::Sensed, None);
    assert_eq!(clean.outcome, Some(Outcome::Success), "{:?}", clean.trace());
    let biased = settle(MonitorMode::Sensed, Some(bias));
    assert_eq!(
        biased.trace(),
        ["C_approach", "G_approach", "C_press", "G_press", "C_settle"],
        "the wrist reads about 7 N along the table's normal: `settle` never ends"
    );
    assert_eq!(biased.outcome, Some(Outcome::Nonterminating));
    assert!(biased.member);
}

#[test]
fn a_goal_relative_to_where_the_task_began_ends_a_downward_move_5_cm_below_it() {
    let sc = Scenario::load(&data("down.toml")).expect("the scenario loads");
    let r = run(&sc, &mut NoRecorder, &Default::default()).expect("the simulation runs");
    assert!(r.passed(), "{:?} {:?}", r.trace(), r.expectation);
    let samples = &r.stats.samples;
    let z0 = Sim::new(&sc.file.world, sc.dir())
        .expect("the world builds")
        .tool_pose()
        .translation
        .z;
    let goal = r.events.last().expect("G_down");
    let at = |t: f64| {
        samples
            .iter()
            .find(|s| (s.time_secs - t).abs() < 1e-9)
            .map(|s| s.tool_position[2])
            .expect("a sample of that tick")
    };
    let dt = sc.file.world.dt_secs;
    // Crossed 5 cm below the start in exactly the tick of the event.
    assert!(
        at(goal.time_secs) < z0 - 0.05,
        "{} {z0}",
        at(goal.time_secs)
    );
    assert!(at(goal.time_secs - dt) >= z0 - 0.05);
    let decided = goal.decided_by.as_ref().expect("the goal names its part");
    assert_eq!(decided.predicate, "z < start(z) - 0.05");
}

#[test]
fn an_invariant_event_names_the_sub_predicate_that_broke_and_its_margin() {
    // fig1's Q under a sideways push: `abs(fx) < 5 and abs(fy) < 5` breaks on fy.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-fig1/q-push.toml");
    let sc = Scenario::load(&path).expect("the scenario loads");
    let r = run(&sc, &mut NoRecorder, &Default::default()).expect("the simulation runs");
    let broke = r.events.last().expect("¬I_Q");
    assert_eq!(broke.label, "¬I_Q");
    let d = broke.decided_by.as_ref().expect("the part that broke");
    assert!(!d.holds);
    assert!(d.margin < 0.0);
    let (what, value, unit) = d.reading.clone().expect("what it read");
    assert!(
        d.predicate == "abs(fx) < 5" || d.predicate == "abs(fy) < 5",
        "{}",
        d.predicate
    );
    assert_eq!(what, d.predicate.trim_end_matches(" < 5"));
    assert_eq!(unit, "N");
    assert!(value >= 5.0);
    assert!(
        broke
            .detail
            .starts_with(&format!("{} broke: {what} = ", d.predicate)),
        "{}",
        broke.detail
    );
}
