//! Issue 5, the search family (`scenarios/search/`): the conditional,
//! recursive search `s -> C_step (in_hole <> C_insert) (searching <> s)` on
//! the gripper arm. Every scenario's realized trace is a member of the
//! predicted language and equals its expectation; together they cover every
//! outcome point of the program except those listed in `NOT_REALIZED` (see
//! the family's README).

mod common;

use common::{assert_member_and_expected, run_scenario};

const FAMILY: &str = "search";

const SCENARIOS: &[&str] = &["found-first-step", "absent", "shallow-dent", "through-hole"];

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
