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

#[test]
fn gripper_grasps_and_lifts_a_peg() {
    let mut sim = gripper_over_peg();
    sim.command_gripper(0.06, 40.0).expect("has a gripper");
    run(&mut sim, 300);
    assert!((sim.gripper_width().expect("gripper") - 0.06).abs() < 1e-3);
    // Down until the fingertips are 2 cm above the table, around the peg.
    sim.command_tool_twist(Vector3::new(0.0, 0.0, -0.05), Vector3::zeros());
    while sim.tool_pose().translation.z > 0.03 {
        sim.step();
        assert!(sim.time_secs() < 5.0);
    }
    sim.hold();
    run(&mut sim, 200);
    let squeeze_n = 20.0;
    sim.command_gripper(0.0, squeeze_n).expect("has a gripper");
    run(&mut sim, 500);
    let width = sim.gripper_width().expect("gripper");
    let contacts = sim.finger_contacts();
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
