//! Issue 5, the preshape family (`scenarios/preshape/`): the paper's parallel
//! string `(C_approach, C_open_hand) C_grasp` on the gripper arm. Every
//! scenario's realized trace is a member of the predicted language and equals
//! its expectation; together they cover every outcome point of the program
//! except those listed in `NOT_YET_REALIZED` (see the family's README).

mod common;

use common::{assert_member_and_expected, run_scenario, tick_of};

const FAMILY: &str = "preshape";

const SCENARIOS: &[&str] = &[
    "nominal",
    "approach-blocked",
    "approach-unreachable",
    "grasp-missing",
    "grasp-blocked",
    "open-blocked",
    "open-jammed",
    "both-blocked",
];

/// Outcome points no scenario realizes (none: each branch fails on its own, and both do).
const NOT_YET_REALIZED: &[(&str, &str)] = &[];

#[test]
fn every_preshape_scenario_realizes_its_expected_trace_and_together_they_cover_the_program() {
    common::assert_family_covers_program(FAMILY, SCENARIOS, NOT_YET_REALIZED);
}

#[test]
fn preshape_branches_interleave_in_time() {
    let (_, report) = run_scenario(FAMILY, "nominal");
    assert_member_and_expected("nominal", &report);
    let at = |label: &str| tick_of(&report, label);
    // Both servos start in the same tick, and the hand is open while the arm
    // is still on its way: the branches' events interleave.
    assert_eq!(at("C_approach"), at("C_open_hand"));
    assert!(at("C_open_hand") < at("G_open_hand"));
    assert!(at("G_open_hand") < at("G_approach"), "{:?}", report.events);
    // The per-tick samples (what the recording logs as active tasks) show both
    // servos running in the same ticks.
    let both = report
        .stats
        .samples
        .iter()
        .filter(|s| {
            s.tasks.iter().any(|t| t == "approach") && s.tasks.iter().any(|t| t == "open_hand")
        })
        .count();
    assert!(both >= 10, "only {both} ticks with both branches running");
}

#[test]
fn each_branch_fails_on_its_own_and_both_fail_together() {
    let trace = |name: &str| {
        let (_, report) = run_scenario(FAMILY, name);
        assert_member_and_expected(name, &report);
        report.trace()
    };
    let has = |t: &[String], e: &str| t.iter().any(|x| x == e);
    // The opening fails, the approach goes on and succeeds.
    let t = trace("open-blocked");
    assert!(has(&t, "¬I_open_hand") && has(&t, "G_approach"), "{t:?}");
    // The approach fails, the opening had succeeded.
    let t = trace("approach-blocked");
    assert!(has(&t, "¬I_approach") && has(&t, "G_open_hand"), "{t:?}");
    // Both fail, the opening first.
    let t = trace("both-blocked");
    let at = |e: &str| {
        t.iter()
            .position(|x| x == e)
            .unwrap_or_else(|| panic!("{e}: {t:?}"))
    };
    assert!(at("¬I_open_hand") < at("¬I_approach"), "{t:?}");
}

#[test]
fn the_recording_shows_both_branches_running_and_commanded_in_the_same_ticks() {
    let sc = taskgram_exec::Scenario::load(&common::scenario_path(FAMILY, "nominal"))
        .expect("scenario loads");
    // What a recorder receives: per logged tick, the active tasks and the servo commands.
    let mut ticks: Vec<(u64, Vec<String>, Vec<String>)> = Vec::new();
    let mut seen = common::OnTick::new(|_: &[String], s: &taskgram_record::TickSample| {
        let commanded = s.commands.iter().map(|c| c.task.clone()).collect();
        ticks.push((s.tick, s.active_tasks.clone(), commanded));
    });
    let report =
        taskgram_exec::run(&sc, &mut seen, &Default::default()).expect("the simulation runs");
    drop(seen);
    assert_member_and_expected("nominal", &report);
    let has = |v: &[String], name: &str| v.iter().any(|t| t == name);
    let both_active: Vec<u64> = ticks
        .iter()
        .filter(|(_, active, _)| has(active, "approach") && has(active, "open_hand"))
        .map(|(tick, _, _)| *tick)
        .collect();
    assert!(
        both_active.len() >= 10,
        "only {} logged ticks with both branches active",
        both_active.len()
    );
    // In those ticks both servos send commands: the arm's and the hand's.
    let both_commanded = ticks
        .iter()
        .filter(|(_, _, cmd)| has(cmd, "approach") && has(cmd, "open_hand"))
        .count();
    assert!(
        both_commanded >= 10,
        "only {both_commanded} logged ticks with commands from both branches: {:?}",
        ticks.iter().take(5).collect::<Vec<_>>()
    );
}
