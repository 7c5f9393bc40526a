//! The paper's figure 1 on the simulated arm: the seven scenarios realize
//! the seven predicted traces of equation (2), each a member of the
//! predicted language and equal to its expectation; the nominal run meets
//! the control-quality bounds; runs are deterministic.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use taskgram_exec::{NoRecorder, RunReport, Scenario, run};
use taskgram_traces::Enumerator;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-fig1")
}

fn run_file(name: &str) -> (Scenario, RunReport) {
    let sc = Scenario::load(&dir().join(name)).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    let r = run(&sc, &mut NoRecorder, &Default::default()).unwrap();
    (sc, r)
}

const SCENARIOS: [&str; 7] = [
    "nominal.toml",
    "p-obstacle.toml",
    "p-unreachable.toml",
    "q-push.toml",
    "q-no-table.toml",
    "r-block.toml",
    "r-no-wall.toml",
];

#[test]
fn seven_scenarios_realize_the_seven_predicted_traces() {
    let mut realized = BTreeSet::new();
    let mut predicted = BTreeSet::new();
    for name in SCENARIOS {
        let (sc, r) = run_file(name);
        assert!(
            r.member,
            "{name}: not a member: {:?} {:?}",
            r.trace(),
            r.defect
        );
        let e = r
            .expectation
            .as_ref()
            .expect("every figure-1 scenario states its expected trace");
        assert!(
            e.ok,
            "{name}: expected {}, got {:?} ({:?})",
            e.expected,
            r.trace(),
            r.end
        );
        realized.insert((r.trace().join(" "), r.outcome.unwrap()));
        if predicted.is_empty() {
            let lang = &sc.analysis.language;
            for (w, o) in Enumerator::new(lang, 100) {
                predicted.insert((
                    w.iter()
                        .map(|l| lang.name(*l))
                        .collect::<Vec<_>>()
                        .join(" "),
                    o,
                ));
            }
        }
    }
    assert_eq!(predicted.len(), 7);
    assert_eq!(
        realized, predicted,
        "the seven scenarios cover the predicted language exactly"
    );
}

#[test]
fn nominal_run_meets_the_control_quality_bounds() {
    let (sc, r) = run_file("nominal.toml");
    let at = |label: &str| {
        r.events
            .iter()
            .find(|e| e.label == label)
            .unwrap_or_else(|| panic!("no {label}"))
            .time_secs
    };
    // P ends within its tolerance of its target.
    let g_p = at("G_P");
    let p_end = r
        .stats
        .samples
        .iter()
        .find(|s| s.time_secs >= g_p - 1e-9)
        .unwrap();
    let target = [0.50, 0.133, 0.01];
    let err = (0..3)
        .map(|i| (p_end.tool_position[i] - target[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(err <= 0.002, "P ended {err} m from its target");
    // During R, after 0.5 s of settling: the contact force stays within 20%
    // of the 10 N set-point, and the tool never leaves the table.
    let (c_r, g_r) = (at("C_R"), at("G_R"));
    // The slide ends when the ball meets the wall: `G_R` follows once the
    // wall's filtered force has held 3 N for its dwell, while the ball
    // bounces on the wall's face.
    let meets_wall = r
        .stats
        .samples
        .iter()
        .find(|s| s.time_secs > c_r && s.contacts.iter().any(|(o, _)| o == "wall"))
        .map_or(g_r, |s| s.time_secs);
    assert!(meets_wall <= g_r, "G_R before the ball met the wall");
    let slide: Vec<_> = r
        .stats
        .samples
        .iter()
        .filter(|s| s.time_secs > c_r && s.time_secs < meets_wall)
        .collect();
    assert!(slide.len() > 1000, "R slid for {} ticks", slide.len());
    for s in &slide {
        let table = s.contacts.iter().find(|(o, _)| o == "table");
        assert!(
            table.is_some(),
            "lost contact with the table at t = {}",
            s.time_secs
        );
    }
    let settled: Vec<f64> = slide
        .iter()
        .filter(|s| s.time_secs > c_r + 0.5)
        .map(|s| s.force_world_n[2])
        .collect();
    let (lo, hi) = settled
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), f| (a.min(*f), b.max(*f)));
    assert!(
        lo >= 8.0 && hi <= 12.0,
        "sensed z force during R ranged over [{lo:.2}, {hi:.2}] N"
    );
    // The slide ends against the wall, at its face (x = 0.6 minus the ball's radius).
    let end = r
        .stats
        .samples
        .iter()
        .find(|s| s.time_secs >= g_r - 1e-9)
        .unwrap();
    assert!(
        (end.tool_position[0] - 0.59).abs() < 0.003,
        "R ended at x = {}",
        end.tool_position[0]
    );
    let _ = sc;
}

#[test]
fn same_scenario_gives_the_same_trace_and_data() {
    let (_, a) = run_file("r-block.toml");
    let (_, b) = run_file("r-block.toml");
    assert_eq!(a.events, b.events);
    assert_eq!(a.stats.samples.len(), b.stats.samples.len());
    for (x, y) in a.stats.samples.iter().zip(&b.stats.samples) {
        assert_eq!(
            x.force_world_n.map(f64::to_bits),
            y.force_world_n.map(f64::to_bits)
        );
        assert_eq!(
            x.tool_position.map(f64::to_bits),
            y.tool_position.map(f64::to_bits)
        );
    }
}
