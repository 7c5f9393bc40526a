//! Objects held to the world by a revolute joint (`joint = { revolute = … }`): a cap on a
//! thread. A torque below the joint's friction does not turn it, one above does, and it stops
//! at its limit; without a limit it turns on. Its angle is read about the joint's axis.

use std::path::Path;

use taskgram_sim::nalgebra::Vector3;
use taskgram_sim::{JointSpec, ObjectSpec, RobotSpec, ShapeSpec, Sim, WorldSpec};

/// A cap 30 mm across standing 30 cm beside the arm's base, held by a revolute joint about
/// its vertical axis with 0.05 N·m of friction.
fn cap(limits_rad: Option<[f64; 2]>) -> Sim {
    let mut spec = WorldSpec::with_robot(RobotSpec::ur5e_gripper());
    spec.objects.push(ObjectSpec {
        name: "cap".into(),
        shape: ShapeSpec::Cylinder {
            radius: 0.015,
            height: 0.02,
        },
        position: [-0.3, 0.3, 0.1],
        rpy: [0.0; 3],
        movable: true,
        mass_kg: Some(0.1),
        friction: None,
        joint: Some(JointSpec::Revolute {
            axis: [0.0, 0.0, 1.0],
            friction_nm: 0.05,
            limits_rad,
        }),
    });
    Sim::new(&spec, Path::new(".")).expect("loads")
}

/// Twists the cap about world z with `torque_nm` for `steps` steps, and returns how far it
/// turned, unwrapped (the joint's angle is read in (−π, π], and a cap twisted above its
/// friction spins many turns).
fn twist(sim: &mut Sim, torque_nm: f64, steps: usize) -> f64 {
    let mut turned = 0.0;
    let mut last = angle(sim);
    for _ in 0..steps {
        sim.apply_object_torque("cap", Vector3::new(0.0, 0.0, torque_nm))
            .expect("the cap is there");
        sim.step();
        let now = angle(sim);
        let step = now - last;
        turned += step - std::f64::consts::TAU * (step / std::f64::consts::TAU).round();
        last = now;
    }
    turned
}

fn angle(sim: &Sim) -> f64 {
    sim.object_joint_angle("cap").expect("the cap has a joint")
}

#[test]
fn a_torque_below_the_joints_friction_does_not_turn_it() {
    let mut sim = cap(None);
    twist(&mut sim, 0.03, 500);
    assert!(angle(&sim).abs() < 1e-3, "turned {} rad", angle(&sim));
    // Held on its joint: it neither falls nor drifts.
    let at = sim.object_pose("cap").unwrap().translation.vector;
    assert!(
        (at - Vector3::new(-0.3, 0.3, 0.1)).norm() < 1e-3,
        "it moved to {at:?}"
    );
}

#[test]
fn a_torque_above_the_friction_turns_it_both_ways() {
    let mut sim = cap(None);
    let turned = twist(&mut sim, 0.06, 300);
    assert!(turned > 0.05, "turned {turned} rad");
    // Stops within a few steps once the twist ends: the friction brakes it.
    twist(&mut sim, 0.0, 100);
    let coasted = twist(&mut sim, 0.0, 200);
    assert!(coasted.abs() < 1e-4, "coasted {coasted} rad");
    let back = twist(&mut sim, -0.08, 300);
    assert!(back < -0.05, "turned back by {back} rad");
}

#[test]
fn it_stops_at_its_limit_and_without_one_turns_past_it() {
    let mut limited = cap(Some([0.0, 1.0]));
    let mut free = cap(None);
    for sim in [&mut limited, &mut free] {
        twist(sim, 0.2, 1500);
    }
    let seated = angle(&limited);
    assert!((seated - 1.0).abs() < 0.02, "stopped at {seated} rad");
    // Twisted on, it stays seated; the free one has gone on past the limit.
    twist(&mut limited, 0.2, 500);
    assert!((angle(&limited) - 1.0).abs() < 0.02);
    assert!(
        angle(&free).abs() > 1.0 || angle(&free) < 0.0,
        "the free cap is at {} rad",
        angle(&free)
    );
    // The other limit holds against a twist the other way.
    twist(&mut limited, -0.2, 2500);
    assert!(
        angle(&limited).abs() < 0.02,
        "stopped at {} rad",
        angle(&limited)
    );
}

#[test]
fn an_object_without_a_joint_has_no_joint_angle() {
    let mut spec = WorldSpec::with_robot(RobotSpec::ur5e_gripper());
    spec.objects.push(ObjectSpec::fixed_box(
        "table",
        [1.2, 1.2, 0.05],
        [0.3, 0.0, -0.025],
    ));
    let sim = Sim::new(&spec, Path::new(".")).expect("loads");
    assert_eq!(sim.object_joint_angle("table"), None);
    assert_eq!(sim.object_joint_angle("nothing"), None);
}

#[test]
fn a_removed_cap_takes_its_joint_and_a_moved_one_its_anchor() {
    let mut sim = cap(Some([0.0, 1.0]));
    sim.move_object("cap", [-0.3, 0.35, 0.1], [0.0; 3]).unwrap();
    twist(&mut sim, 0.0, 200);
    let at = sim.object_pose("cap").unwrap().translation.vector;
    assert!((at - Vector3::new(-0.3, 0.35, 0.1)).norm() < 1e-3, "{at:?}");
    sim.remove_object("cap").unwrap();
    twist_nothing(&mut sim, 10);
    assert_eq!(sim.object_joint_angle("cap"), None);
}

fn twist_nothing(sim: &mut Sim, steps: usize) {
    for _ in 0..steps {
        sim.step();
    }
}

#[test]
fn a_joint_on_a_fixed_object_or_out_of_bounds_is_refused_at_its_place() {
    let text = r#"
        [robot]
        urdf = "x.urdf"
        tool_link = "tcp"
        sensor_link = "ft_sensor"
        [[objects]]
        name = "cap"
        shape = { cylinder = { radius = 0.015, height = 0.02 } }
        position = [0, 0, 0.1]
        joint = { revolute = { axis = [0, 0, 0], friction_nm = -1, limits_rad = [1, 0] } }
        [[objects]]
        name = "nut"
        shape = { cylinder = { radius = 0.015, height = 0.02 } }
        position = [0, 0, 0.1]
        movable = true
        joint = { revolute = { axis = [0, 0, 2], limits_rad = [0, 4] } }
    "#;
    let spec: WorldSpec = toml::from_str(text).expect("parses");
    let problems: Vec<(String, String)> = spec
        .check()
        .into_iter()
        .map(|p| (p.path.join("."), p.message))
        .collect();
    let paths: Vec<&str> = problems.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(
        paths,
        [
            "objects.0.joint",
            "objects.0.joint.revolute.axis",
            "objects.0.joint.revolute.friction_nm",
            "objects.0.joint.revolute.limits_rad",
            "objects.1.joint.revolute.axis.2",
            "objects.1.joint.revolute.limits_rad.1",
        ]
    );
    let message = |path: &str| &problems.iter().find(|(p, _)| p == path).unwrap().1;
    assert!(message("objects.0.joint").contains("movable = true"));
    // The messages state the spec's own bounds (from 0 to 100 N·m; from -π to π rad).
    let friction = format!(
        "`friction_nm` must be {}, not -1",
        JointSpec::FRICTION_NM.describe("N·m")
    );
    assert!(
        message("objects.0.joint.revolute.friction_nm").starts_with(&friction),
        "{} (expected it to start with {friction})",
        message("objects.0.joint.revolute.friction_nm")
    );
    let limit = format!(
        "`limits_rad` must be {}, not 4",
        JointSpec::LIMIT_RAD.describe("rad")
    );
    assert!(
        message("objects.1.joint.revolute.limits_rad.1").starts_with(&limit),
        "{} (expected it to start with {limit})",
        message("objects.1.joint.revolute.limits_rad.1")
    );
}
