//! Issue 5, the preshape family (`scenarios/preshape/`): the paper's parallel
//! string `(C_approach, C_open_hand) C_grasp` on the gripper arm. Every
//! scenario's realized trace is a member of the predicted language and equals
//! its expectation; together they cover every outcome point of the program
//! except those listed in `NOT_YET_REALIZED` (see the family's README).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use taskgram_exec::{NoRecorder, RunReport, Scenario, run};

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
fn every_preshape_scenario_realizes_its_expected_trace_and_together_they_cover_the_program() {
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
    let excused: BTreeSet<String> = NOT_YET_REALIZED
        .iter()
        .map(|(p, _)| (*p).to_string())
        .collect();
    for (p, _) in NOT_YET_REALIZED {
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
fn preshape_branches_interleave_in_time() {
    let (_, report) = run_scenario("nominal");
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
