//! The parallel gripper variant: grasp a peg, feel it in the fingers, lift it.

use std::path::Path;

use taskgram_sim::nalgebra::Vector3;
use taskgram_sim::{ObjectSpec, RobotSpec, ShapeSpec, Sim, WorldSpec};

fn gripper_over_peg() -> Sim {
    let mut spec = WorldSpec::with_robot(RobotSpec::ur5e_gripper());
    spec.objects.push(ObjectSpec::fixed_box(
        "table",
        [1.2, 1.2, 0.05],
        [0.3, 0.0, -0.025],
    ));
    let probe_home = Sim::new(&spec, Path::new("."))
        .expect("loads")
        .tool_pose()
        .translation;
    spec.objects.push(ObjectSpec {
        name: "peg".into(),
        shape: ShapeSpec::Cylinder {
            radius: 0.015,
            height: 0.06,
        },
        position: [probe_home.x, probe_home.y, 0.03],
        rpy: [0.0; 3],
        movable: true,
        mass_kg: Some(0.1),
        friction: Some(0.8),
        joint: None,
    });
    Sim::new(&spec, Path::new(".")).expect("loads")
}

fn run(sim: &mut Sim, steps: usize) {
    for _ in 0..steps {
        sim.step();
    }
}

/// Down until the fingertips are 2 cm above the table, around the peg, then still.
fn lower_around_the_peg(sim: &mut Sim) {
    sim.command_tool_twist(Vector3::new(0.0, 0.0, -0.05), Vector3::zeros());
    while sim.tool_pose().translation.z > 0.03 {
        sim.step();
        assert!(sim.time_secs() < 5.0);
    }
    sim.hold();
    run(sim, 200);
}

#[test]
fn gripper_grasps_and_lifts_a_peg() {
    let mut sim = gripper_over_peg();
    sim.command_gripper(0.06, 40.0).expect("has a gripper");
    run(&mut sim, 300);
    assert!((sim.gripper_width().expect("gripper") - 0.06).abs() < 1e-3);
    lower_around_the_peg(&mut sim);
    let squeeze_n = 20.0;
    sim.command_gripper(0.0, squeeze_n).expect("has a gripper");
    run(&mut sim, 500);
    let width = sim.gripper_width().expect("gripper");
    let contacts = sim.finger_contacts().to_vec();
    println!("width {width:.4} m, finger contacts {contacts:?}");
    assert!(
        (width - 0.03).abs() < 2e-3,
        "closed on the 30 mm peg: {width}"
    );
    assert_eq!(contacts.len(), 2, "{contacts:?}");
    for c in &contacts {
        assert_eq!(c.object, "peg");
        assert!(
            (c.normal_force_n - squeeze_n).abs() < 0.1 * squeeze_n,
            "{c:?}"
        );
    }
    assert!(
        sim.contacts().iter().any(|c| c.object == "peg"),
        "the peg is beyond the sensor too"
    );

    let peg_before = sim.object_pose("peg").expect("peg").translation.z;
    sim.command_tool_twist(Vector3::new(0.0, 0.0, 0.05), Vector3::zeros());
    run(&mut sim, 1000);
    sim.hold();
    run(&mut sim, 300);
    let lifted = sim.object_pose("peg").expect("peg").translation.z - peg_before;
    // Holding 0.1 kg: the sensor feels the peg's weight pulling down.
    let fz = sim.wrench().force_world_n.z;
    println!("lifted {lifted:.4} m, sensor fz {fz:.3} N");
    assert!((lifted - 0.05).abs() < 0.005, "peg rose {lifted} m");
    assert!(
        (fz + 0.1 * 9.81).abs() < 0.1,
        "weight of the peg on the sensor: {fz} N"
    );
}

#[test]
fn probe_robot_has_no_gripper() {
    let mut sim = Sim::new(&WorldSpec::ur5e_probe_over_table(), Path::new(".")).expect("loads");
    assert!(sim.command_gripper(0.02, 10.0).is_err());
    assert!(sim.finger_contacts().is_empty());
}

/// The bundled gripper with its fingers `each_m` from the centre line, nothing to grasp.
fn gripper_with_fingers_at(each_m: f64) -> Sim {
    let mut robot = RobotSpec::ur5e_gripper();
    let mut joints = taskgram_sim::UR5E_HOME_JOINTS.to_vec();
    joints.extend([each_m, each_m]);
    robot.initial_joints = taskgram_sim::InitialJoints::Ordered(joints);
    Sim::new(&WorldSpec::with_robot(robot), Path::new(".")).expect("loads")
}

/// The URDF's `<limit velocity>` of the bundled gripper's fingers, m/s.
const FINGER_VELOCITY_MPS: f64 = 0.1;

#[test]
fn an_open_gripper_closes_no_faster_than_its_fingers_urdf_velocity() {
    let mut sim = gripper_with_fingers_at(0.04);
    assert_eq!(sim.gripper_width_range(), Some([0.0, 0.08]));
    sim.command_gripper(0.0, 40.0).expect("has a gripper");
    let mut fastest_mps = 0.0f64;
    while sim.gripper_width().expect("gripper") > 0.001 {
        sim.step();
        let finger_speeds = &sim.joint_velocities()[6..];
        fastest_mps = finger_speeds
            .iter()
            .fold(fastest_mps, |m, v| m.max(v.abs()));
        let allowed_m = 0.04 - FINGER_VELOCITY_MPS * sim.time_secs();
        for q in &sim.joint_positions()[6..] {
            assert!(
                *q >= allowed_m - 1e-6,
                "a finger at {q} m, ahead of {allowed_m} m"
            );
        }
        assert!(
            sim.time_secs() < 2.0,
            "never closed: {:?}",
            sim.gripper_width()
        );
    }
    // Each finger travels 39.5 mm to within 0.5 mm of closed, at most 0.1 m/s.
    let least_secs = 0.0395 / FINGER_VELOCITY_MPS;
    println!(
        "closed to 1 mm at {:.3} s (no sooner than {least_secs:.3} s), fastest finger {fastest_mps:.4} m/s",
        sim.time_secs()
    );
    assert!(sim.time_secs() >= least_secs, "{}", sim.time_secs());
    assert!(
        fastest_mps < 1.02 * FINGER_VELOCITY_MPS,
        "a finger moved at {fastest_mps} m/s"
    );
}

#[test]
fn an_open_gripper_gets_to_the_commanded_width_soon_after_its_fingers_travel_time() {
    let mut sim = gripper_with_fingers_at(0.04);
    sim.command_gripper(0.01, 40.0).expect("has a gripper");
    // 35 mm a finger at 0.1 m/s: 0.35 s, and the servo's settling after it.
    run(&mut sim, 500);
    let width = sim.gripper_width().expect("gripper");
    assert!((width - 0.01).abs() < 1e-4, "width {width} m at 0.5 s");
}

#[test]
fn a_finger_squeezes_no_harder_than_its_effort_limit() {
    let mut sim = gripper_over_peg();
    sim.command_gripper(0.06, 40.0).expect("has a gripper");
    run(&mut sim, 300);
    lower_around_the_peg(&mut sim);
    let effort_n = 12.0;
    for finger in [6, 7] {
        sim.set_joint_max_effort(finger, effort_n).expect("a joint");
    }
    // Asked to squeeze with 40 N, the fingers' motors give at most their 12 N.
    sim.command_gripper(0.0, 40.0).expect("has a gripper");
    run(&mut sim, 600);
    let contacts = sim.finger_contacts().to_vec();
    assert_eq!(contacts.len(), 2, "{contacts:?}");
    for c in &contacts {
        assert!(
            (c.normal_force_n - effort_n).abs() < 0.1 * effort_n,
            "{c:?}"
        );
    }
}

#[test]
fn a_width_the_fingers_cannot_reach_is_refused() {
    let mut sim = gripper_with_fingers_at(0.02);
    let refused = sim
        .command_gripper(0.09, 10.0)
        .expect_err("wider than 2 × 40 mm");
    assert!(
        refused.to_string().contains("0.08"),
        "names the widest: {refused}"
    );
    sim.open_gripper(10.0).expect("opens as wide as it goes");
    run(&mut sim, 600);
    assert!((sim.gripper_width().expect("gripper") - 0.08).abs() < 1e-3);
}
