//! Issue 5, the search family (`scenarios/search/`): the conditional,
//! recursive search `s -> C_step (in_hole <> C_insert) (searching <> s)` on
//! the gripper arm. Every scenario's realized trace is a member of the
//! predicted language and equals its expectation; together they cover every
//! outcome point of the program except those listed in `NOT_REALIZED` (see
//! the family's README).

mod common;

use common::{assert_member_and_expected, run_scenario};

const FAMILY: &str = "search";

const SCENARIOS: &[&str] = &[
    "found-first-step",
    "found-third-step",
    "absent",
    "shallow-dent",
    "through-hole",
];

/// Outcome points that cannot happen physically, with the reason (also in the README).
const NOT_REALIZED: &[(&str, &str)] = &[(
    "C_step",
    "a step's goal includes `elapsed > 0.5`, and its timeout is 2 s: every step ends",
)];

#[test]
fn every_search_scenario_realizes_its_expected_trace_and_together_they_cover_the_program() {
    common::assert_family_covers_program(FAMILY, SCENARIOS, NOT_REALIZED);
}

#[test]
fn the_search_recurses_until_the_area_is_left_when_there_is_no_hole() {
    let (_, report) = run_scenario(FAMILY, "absent");
    assert_member_and_expected("absent", &report);
    let steps = report.trace().iter().filter(|e| *e == "C_step").count();
    assert!(steps >= 5, "only {steps} steps: {:?}", report.trace());
    assert_eq!(report.trace().last().map(String::as_str), Some("¬I_step"));
}

#[test]
fn the_hole_found_at_the_third_step_is_entered_from_the_plate() {
    let (_, report) = run_scenario(FAMILY, "found-third-step");
    assert_member_and_expected("found-third-step", &report);
    let t = report.trace();
    // Two steps slide on the plate (not in the hole), the third drops in.
    assert_eq!(t.iter().filter(|e| *e == "C_step").count(), 3, "{t:?}");
    assert_eq!(t.iter().filter(|e| *e == "¬in_hole").count(), 2, "{t:?}");
    // It slides from the plate onto the hole: the tool point rides on the
    // plate's top (z = 0.1655) until the second step starts, has begun to sink
    // but is not yet 3 mm down (`in_hole`) when the third starts.
    let z_at = |nth: usize| {
        let t0 = report
            .events
            .iter()
            .filter(|e| e.label == "C_step")
            .nth(nth)
            .expect("three steps")
            .time_secs;
        report
            .stats
            .samples
            .iter()
            .find(|s| s.time_secs >= t0)
            .expect("a sample")
            .tool_position[2]
    };
    assert!(
        (z_at(1) - 0.1655).abs() < 0.0005,
        "second step at z = {}",
        z_at(1)
    );
    assert!(
        z_at(2) < 0.1655 - 0.0005 && z_at(2) > 0.1625,
        "third step at z = {}",
        z_at(2)
    );
    let last = report.stats.samples.last().expect("a sample");
    assert!(
        last.contacts.iter().any(|(o, _)| o == "hole_bottom"),
        "{:?}",
        last.contacts
    );
}
