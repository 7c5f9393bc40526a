//! A seven-joint arm under cyclic tool motion: the Panda's null space is pulled to a posture,
//! so no joint drifts when the tool goes round the same square again and again, and a posture
//! the scenario gives is where the elbow goes.

use std::path::Path;

use taskgram_sim::nalgebra::Vector3;
use taskgram_sim::{RobotSpec, Sim, WorldSpec};

/// The Panda's "ready" configuration, fingers 2 cm apart.
const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

fn panda_spec() -> WorldSpec {
    let robot: RobotSpec = toml::from_str(&format!(
        "urdf = \"panda.urdf\"\n\
         tool_link = \"panda_hand_tcp\"\n\
         sensor_link = \"panda_hand\"\n\
         initial_joints = {:?}\n",
        READY.iter().chain(&[0.02, 0.02]).collect::<Vec<_>>()
    ))
    .expect("the robot spec parses");
    WorldSpec::with_robot(robot)
}

fn panda(spec: &WorldSpec) -> Sim {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/urdf/fk");
    Sim::new(spec, &dir).expect("the Panda loads")
}

/// Drives the tool `laps` times round a square of side `side_m` in the horizontal plane at
/// `speed_mps`, position-controlled by the twist's pose loop, then lets it settle.
fn go_round_a_square(sim: &mut Sim, laps: usize, side_m: f64, speed_mps: f64) {
    let side_ticks = (side_m / speed_mps / sim.dt_secs()).round() as usize;
    let edges = [
        Vector3::new(speed_mps, 0.0, 0.0),
        Vector3::new(0.0, speed_mps, 0.0),
        Vector3::new(-speed_mps, 0.0, 0.0),
        Vector3::new(0.0, -speed_mps, 0.0),
    ];
    for _ in 0..laps {
        for v in edges {
            sim.command_tool_twist(v, Vector3::zeros());
            for _ in 0..side_ticks {
                sim.step();
            }
        }
    }
    sim.command_tool_twist(Vector3::zeros(), Vector3::zeros());
    for _ in 0..1000 {
        sim.step();
    }
}

fn worst_arm_joint_change(before: &[f64], after: &[f64]) -> f64 {
    before
        .iter()
        .zip(after)
        .take(7)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

#[test]
fn no_joint_drifts_when_the_tool_goes_six_times_round_a_square() {
    let mut sim = panda(&panda_spec());
    let q0 = sim.joint_positions();
    let tool0 = sim.tool_pose();
    go_round_a_square(&mut sim, 6, 0.10, 0.10);
    let q = sim.joint_positions();
    let drift = worst_arm_joint_change(&q0, &q);
    let back = (sim.tool_pose().translation.vector - tool0.translation.vector).norm();
    println!("worst joint drift after six laps: {drift:.4} rad; tool {back:.5} m from its start");
    assert!(back < 0.002, "the tool came back to its start: {back} m");
    assert!(
        drift < 0.05,
        "a joint drifted {drift} rad: {:?} → {:?}",
        &q0[..7],
        &q[..7]
    );
}

/// Holds the tool for `secs` and returns the joint positions.
fn hold_for(sim: &mut Sim, secs: f64) -> Vec<f64> {
    sim.hold();
    let ticks = (secs / sim.dt_secs()).round() as usize;
    for _ in 0..ticks {
        sim.step();
    }
    sim.joint_positions()
}

#[test]
fn the_elbow_goes_to_the_posture_the_scenario_gives_while_the_tool_stays() {
    // The elbow swung away from "ready" by a posture that turns the upper arm (joint 3): the
    // tool stays, the elbow goes as far towards it as the null space allows.
    let mut spec = panda_spec();
    let mut swung = READY.to_vec();
    swung[2] = 0.5;
    swung.extend([0.02, 0.02]);
    spec.robot.posture = Some(swung.clone());
    let mut sim = panda(&spec);
    assert_eq!(sim.posture(), &swung[..]);
    let tool0 = sim.tool_pose();
    let away = hold_for(&mut sim, 4.0);
    let moved = (sim.tool_pose().translation.vector - tool0.translation.vector).norm();
    let turned = (sim.tool_pose().rotation * tool0.rotation.inverse()).angle();
    println!(
        "joint 3 went to {:.3} rad; the tool moved {moved:.5} m, turned {turned:.5} rad",
        away[2]
    );
    // The nearest configuration with the same tool pose shares the change among the joints.
    let distance = |q: &[f64]| {
        q.iter()
            .zip(&swung)
            .take(7)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    assert!(away[2] > 0.05, "the elbow did not swing: {:?}", &away[..7]);
    assert!(
        distance(&away) < distance(&READY) - 0.05,
        "no nearer the posture: {:?}",
        &away[..7]
    );
    assert!(
        moved < 0.001 && turned < 0.005,
        "the tool moved {moved} m, turned {turned} rad"
    );

    // From there, with "ready" as the posture (the same tool pose, so reachable exactly in the
    // null space), the arm goes back to "ready".
    let mut spec = panda_spec();
    let mut start: Vec<f64> = away[..7].to_vec();
    start.extend([0.02, 0.02]);
    spec.robot.initial_joints = taskgram_sim::InitialJoints::Ordered(start);
    let mut ready = READY.to_vec();
    ready.extend([0.02, 0.02]);
    spec.robot.posture = Some(ready);
    let mut sim = panda(&spec);
    let back = hold_for(&mut sim, 4.0);
    let off = worst_arm_joint_change(&READY, &back);
    println!("back at ready within {off:.4} rad");
    assert!(off < 0.01, "{:?} is not ready", &back[..7]);
}

#[test]
fn a_posture_of_the_wrong_length_is_refused() {
    let mut spec = panda_spec();
    spec.robot.posture = Some(READY.to_vec());
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/urdf/fk");
    let err = Sim::new(&spec, &dir).expect_err("seven values for nine joints");
    assert_eq!(
        err.to_string(),
        "expected 9 joint values (robot.posture), got 7"
    );
}
