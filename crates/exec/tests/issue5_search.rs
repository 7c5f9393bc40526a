//! Issue 5, the search family (`scenarios/search/`): the conditional,
//! recursive search `s -> C_step (in_hole <> C_insert) (searching <> s)` on
//! the gripper arm. Every scenario's realized trace is a member of the
//! predicted language and equals its expectation; together they cover every
//! outcome point of the program except those listed in `NOT_REALIZED` (see
//! the family's README).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use taskgram_exec::{NoRecorder, RunReport, Scenario, run};

const FAMILY: &str = "search";

const SCENARIOS: &[&str] = &["found-first-step", "absent", "shallow-dent", "through-hole"];

/// Outcome points that cannot happen physically, with the reason (also in the README).
const NOT_REALIZED: &[(&str, &str)] = &[(
    "C_step",
    "a step's goal includes `elapsed > 0.5`, and its timeout is 2 s: every step ends",
)];

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(FAMILY)
        .join(format!("{name}.toml"))
}

fn run_scenario(name: &str) -> (Scenario, RunReport) {
    let sc = Scenario::load(&scenario_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let report = run(&sc, &mut NoRecorder, &Default::default()).expect("the simulation runs");
    (sc, report)
}

fn assert_member_and_expected(name: &str, report: &RunReport) {
    assert!(
        report.member,
        "{name}: {:?} is not a member: {:?}",
        report.trace(),
        report.defect
    );
    let e = report
        .expectation
        .as_ref()
        .expect("every scenario has an expectation");
    assert!(
        e.ok,
        "{name}: expected {}, got {:?}",
        e.expected,
        report.trace()
    );
}

#[test]
fn every_search_scenario_realizes_its_expected_trace_and_together_they_cover_the_program() {
    let mut realized = BTreeSet::new();
    let mut predicted = BTreeSet::new();
    for name in SCENARIOS {
        let (sc, report) = run_scenario(name);
        assert_member_and_expected(name, &report);
        realized.insert(report.point.clone().expect("an outcome point"));
        predicted.extend(
            sc.analysis
                .points
                .iter()
                .map(|p| p.name(&sc.analysis.language)),
        );
    }
    let excused: BTreeSet<String> = NOT_REALIZED.iter().map(|(p, _)| (*p).to_string()).collect();
    for (p, _) in NOT_REALIZED {
        assert!(
            predicted.contains(*p),
            "`{p}` is not a point of the program"
        );
        assert!(
            !realized.contains(*p),
            "`{p}` is realized now: drop it from the list"
        );
    }
    let missing: Vec<&String> = predicted
        .iter()
        .filter(|p| !realized.contains(*p) && !excused.contains(*p))
        .collect();
    assert!(
        missing.is_empty(),
        "outcome points no scenario realizes: {missing:?}"
    );
}

#[test]
fn the_search_recurses_until_the_area_is_left_when_there_is_no_hole() {
    let (_, report) = run_scenario("absent");
    assert_member_and_expected("absent", &report);
    let steps = report.trace().iter().filter(|e| *e == "C_step").count();
    assert!(steps >= 5, "only {steps} steps: {:?}", report.trace());
    assert_eq!(report.trace().last().map(String::as_str), Some("¬I_step"));
}
