//! Issue 5, the preshape family (`scenarios/preshape/`): the paper's parallel
//! string `(C_approach, C_open_hand) C_grasp` on the gripper arm. Every
//! scenario's realized trace is a member of the predicted language and equals
//! its expectation; together they cover every outcome point of the program
//! except those listed in `NOT_YET_REALIZED` (see the family's README).

mod common;

use common::{assert_member_and_expected, run_scenario};

const FAMILY: &str = "preshape";

const SCENARIOS: &[&str] = &[
    "nominal",
    "approach-blocked",
    "approach-unreachable",
    "grasp-missing",
    "grasp-blocked",
];

/// Outcome points no scenario realizes yet, with the reason (also in the README).
const NOT_YET_REALIZED: &[(&str, &str)] = &[
    (
        "¬I_open_hand",
        "nothing in this cell resists the opening fingers: the gripper body (120 mm along the \
         fingers' axis) is wider than their stroke and comes down ahead of any obstacle beside \
         them, and the `force` fault, the other way to push the hand along x, throws the \
         gripper arm off its path (a follow-up)",
    ),
    (
        "C_open_hand",
        "the fingers reach their width in about 40 ms unless something stops them: the same \
         missing obstacle as for ¬I_open_hand (a symmetric one, which `abs(fx) < 5` would not \
         see)",
    ),
];

#[test]
fn every_preshape_scenario_realizes_its_expected_trace_and_together_they_cover_the_program() {
    common::assert_family_covers_program(FAMILY, SCENARIOS, NOT_YET_REALIZED);
}

#[test]
fn preshape_branches_interleave_in_time() {
    let (_, report) = run_scenario(FAMILY, "nominal");
    assert_member_and_expected("nominal", &report);
    let at = |label: &str| {
        report
            .events
            .iter()
            .find(|e| e.label == label)
            .unwrap_or_else(|| panic!("no {label} in {:?}", report.trace()))
            .tick
    };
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
