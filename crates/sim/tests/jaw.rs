//! The SO-100's revolute jaw as a gripper: its width is the chord `2·r·sin(Δθ/2)` its tip
//! sweeps from closed (r the distance from the jaw's axis to the tool point at the fixed
//! jaw's tip), commanded and read back the same way, reached no faster than the jaw's URDF
//! velocity, bounded by its limits.

use std::path::{Path, PathBuf};

use taskgram_sim::{Sim, WorldSpec};

fn scenario_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/so100-fig1")
}

/// The world of `scenarios/so100-fig1/nominal.toml`: the vendor's SO-100, a ball at the
/// fixed jaw's tip, the jaw joint (the sixth) at `jaw_rad`.
fn so100(jaw_rad: f64) -> Sim {
    let text = std::fs::read_to_string(scenario_dir().join("nominal.toml")).expect("reads");
    let mut file: toml::Table = toml::from_str(&text).expect("parses");
    let world = file.remove("world").expect("has a world");
    let mut spec: WorldSpec = world.try_into().expect("a world");
    let mut joints = match spec.robot.initial_joints {
        taskgram_sim::InitialJoints::Ordered(q) => q,
        taskgram_sim::InitialJoints::Named(_) => unreachable!("ordered in the scenario"),
    };
    joints[5] = jaw_rad;
    spec.robot.initial_joints = taskgram_sim::InitialJoints::Ordered(joints);
    Sim::new(&spec, &scenario_dir()).expect("loads")
}

/// The vendor URDF's jaw: closed at its lower limit, −0.2 rad, open up to 2.0 rad, 1 rad/s.
const CLOSED_RAD: f64 = -0.2;
const OPEN_RAD: f64 = 2.0;
const JAW_VELOCITY_RADPS: f64 = 1.0;
/// The jaw joint's origin and the tool point in the fixed jaw's (`gripper`'s) frame, both in
/// its x–y plane, the jaw's axis along its z: the reach is the distance between them.
const REACH_M: f64 = 0.083_006;

fn jaw_angle(sim: &Sim) -> f64 {
    sim.joint_positions()[5]
}

#[test]
fn the_jaw_reach_is_the_distance_from_its_axis_to_the_tool_point() {
    let sim = so100(0.0);
    let reach = sim.jaw_reach_m().expect("a jaw");
    let from_urdf = (0.0108f64 + 0.0202).hypot(-0.1014 + 0.0244);
    assert!((reach - from_urdf).abs() < 1e-6, "{reach} vs {from_urdf}");
    assert!((reach - REACH_M).abs() < 1e-5, "{reach}");
    let width = sim.gripper_width().expect("a gripper");
    let expected = 2.0 * reach * (0.5 * (0.0 - CLOSED_RAD)).sin();
    assert!((width - expected).abs() < 1e-6, "{width} vs {expected}");
    let [narrowest, widest] = sim.gripper_width_range().expect("a gripper");
    assert_eq!(narrowest, 0.0);
    let at_open = 2.0 * reach * (0.5 * (OPEN_RAD - CLOSED_RAD)).sin();
    assert!((widest - at_open).abs() < 1e-9, "{widest} vs {at_open}");
}

#[test]
fn the_jaw_opens_to_the_commanded_width_no_sooner_than_its_urdf_velocity_allows() {
    let mut sim = so100(CLOSED_RAD);
    let width_m = 0.06;
    let target_rad = CLOSED_RAD + 2.0 * (width_m / (2.0 * REACH_M)).asin();
    sim.command_gripper(width_m, 10.0).expect("a gripper");
    let mut fastest = 0.0f64;
    let mut reached_at = None;
    for _ in 0..1500 {
        sim.step();
        fastest = fastest.max(sim.joint_velocities()[5].abs());
        // Never further from closed than 1 rad/s since the command allows: the servo's
        // target walks at that rate and waits for the jaw (squeezing with at most 10 N at its
        // tip, 0.83 N·m, it is slow to start).
        let allowed = CLOSED_RAD + JAW_VELOCITY_RADPS * sim.time_secs();
        assert!(
            jaw_angle(&sim) <= allowed.min(target_rad + 0.02),
            "at {:.3} s the jaw is at {} rad",
            sim.time_secs(),
            jaw_angle(&sim)
        );
        if reached_at.is_none() && (sim.gripper_width().expect("a gripper") - width_m).abs() < 5e-4
        {
            reached_at = Some(sim.time_secs());
        }
    }
    let reached_at = reached_at.expect("the jaw got there");
    // 0.74 rad to turn, less the 0.006 rad that are the last 0.5 mm.
    let least_secs = (target_rad - CLOSED_RAD - 0.006) / JAW_VELOCITY_RADPS;
    assert!(
        reached_at >= least_secs,
        "{reached_at} s, before {least_secs} s"
    );
    assert!(reached_at < least_secs + 0.1, "{reached_at} s");
    assert!(fastest < 1.01 * JAW_VELOCITY_RADPS, "{fastest} rad/s");
    assert!(
        (jaw_angle(&sim) - target_rad).abs() < 1e-3,
        "{}",
        jaw_angle(&sim)
    );
    assert!((sim.gripper_width().expect("a gripper") - width_m).abs() < 1e-4);
}

#[test]
fn a_width_beyond_the_jaws_open_limit_is_refused() {
    let mut sim = so100(0.0);
    let [_, widest] = sim.gripper_width_range().expect("a gripper");
    let refused = sim
        .command_gripper(widest + 0.01, 10.0)
        .expect_err("wider than the open limit");
    assert!(refused.to_string().contains("cannot open"), "{refused}");
    sim.command_gripper(widest, 10.0)
        .expect("the widest is fine");
}
