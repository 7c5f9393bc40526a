//! The conditional's else branch on the real simulator (`scenarios/examples/`): the
//! search `s -> C_step (in_hole <> C_insert else s)` takes the `in_hole` branch when the
//! hole is under the tool at the first step, and the else branch (another step) while the
//! tool slides on the plate. Each realized trace is a member of the predicted language and
//! equals the scenario's expectation.

mod common;

use common::{assert_member_and_expected, run_scenario};

const FAMILY: &str = "examples";

#[test]
fn the_hole_at_the_first_step_takes_the_in_hole_branch() {
    let (_, report) = run_scenario(FAMILY, "search-else-first");
    assert_member_and_expected("search-else-first", &report);
    assert_eq!(
        report.trace(),
        ["C_step", "G_step", "in_hole", "C_insert", "G_insert"]
    );
}

#[test]
fn sliding_on_the_plate_takes_the_else_branch_until_the_hole() {
    let (_, report) = run_scenario(FAMILY, "search-else-third");
    assert_member_and_expected("search-else-third", &report);
    let t = report.trace();
    // The else branch ran twice: after each `¬in_hole` the next event starts a step.
    let after_false: Vec<&str> = t
        .windows(2)
        .filter(|w| w[0] == "¬in_hole")
        .map(|w| w[1].as_str())
        .collect();
    assert_eq!(after_false, ["C_step", "C_step"], "{t:?}");
    assert_eq!(t.last().map(String::as_str), Some("G_insert"), "{t:?}");
}
