//! `<mimic>` joints read and obeyed: `q_follower = q_leader × multiplier + offset`, at the
//! start and while the leader moves.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use taskgram_sim::{InitialJoints, MeshCollision, RobotSpec, Sim, SimError, WorldSpec};

fn panda(initial: &[(&str, f64)]) -> Sim {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/urdf/fk");
    let spec = WorldSpec::with_robot(RobotSpec {
        urdf: PathBuf::from("panda.urdf"),
        collision: MeshCollision::Hull,
        fuse_fixed_links: true,
        base_position: [0.0; 3],
        base_rpy: [0.0; 3],
        initial_joints: InitialJoints::Named(
            initial
                .iter()
                .map(|(n, v)| ((*n).to_string(), *v))
                .collect(),
        ),
        posture: None,
        tool_link: "panda_hand_tcp".into(),
        sensor_link: "panda_hand".into(),
        package_paths: Vec::new(),
        srdf: None,
        tool: None,
    });
    Sim::new(&spec, &dir).expect("the Panda loads")
}

fn position(sim: &Sim, joint: &str) -> f64 {
    let i = sim
        .joint_names()
        .iter()
        .position(|n| n == joint)
        .expect("joint");
    sim.joint_positions()[i]
}

#[test]
fn the_pandas_second_finger_starts_where_the_first_puts_it_and_follows_the_gripper() {
    let mut sim = panda(&[("panda_joint4", -1.5), ("panda_finger_joint1", 0.01)]);
    let (f1, f2) = ("panda_finger_joint1", "panda_finger_joint2");
    assert!(
        (position(&sim, f2) - 0.01).abs() < 1e-7,
        "{}",
        position(&sim, f2)
    );
    assert!((sim.gripper_width().expect("a gripper") - 0.02).abs() < 1e-6);

    sim.command_gripper(0.07, 20.0).expect("the gripper opens");
    let mut worst: f64 = 0.0;
    for _ in 0..1500 {
        sim.step();
        worst = worst.max((position(&sim, f2) - position(&sim, f1)).abs());
    }
    let width = sim.gripper_width().expect("a gripper");
    assert!((width - 0.07).abs() < 1e-3, "width {width}");
    assert!(
        position(&sim, f1) > 0.03,
        "the first finger moved: {}",
        position(&sim, f1)
    );
    assert!(worst < 5e-4, "the fingers parted by up to {worst} m");
}

/// A two-joint arm whose second joint mimics the first with `multiplier` and `offset`.
fn mimic_arm(dir: &Path, leader: &str, multiplier: f64, offset: f64) -> Result<Sim, SimError> {
    let link = |name: &str| {
        format!(
            r#"<link name="{name}"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#
        )
    };
    let text = format!(
        r#"<?xml version="1.0"?>
<robot name="mimicking">
  {}{}{}
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0.3 0 0" rpy="1.5707963 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="2"/>
    <mimic joint="{leader}" multiplier="{multiplier}" offset="{offset}"/></joint>
</robot>
"#,
        link("base"),
        link("a"),
        link("b")
    );
    std::fs::create_dir_all(dir).expect("dir");
    std::fs::write(dir.join("mimic.urdf"), text).expect("write");
    let mut spec = WorldSpec::with_robot(RobotSpec {
        urdf: PathBuf::from("mimic.urdf"),
        collision: MeshCollision::Hull,
        fuse_fixed_links: true,
        base_position: [0.0; 3],
        base_rpy: [0.0; 3],
        initial_joints: InitialJoints::Named(BTreeMap::from([("j1".to_string(), 0.4)])),
        posture: None,
        tool_link: "b".into(),
        sensor_link: "a".into(),
        package_paths: Vec::new(),
        srdf: None,
        tool: None,
    });
    spec.gravity = [0.0, 0.0, -9.81];
    Sim::new(&spec, dir)
}

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("taskgram-sim-mimic-{name}-{}", std::process::id()))
}

#[test]
fn a_follower_obeys_multiplier_and_offset_while_its_leader_moves() {
    let mut sim = mimic_arm(&scratch("follow"), "j1", -0.5, 0.2).expect("loads");
    let follows = |sim: &Sim| {
        let q = sim.joint_positions();
        (q[0], q[1], q[1] - (-0.5 * q[0] + 0.2))
    };
    let (q1, q2, error) = follows(&sim);
    assert!(
        (q1 - 0.4).abs() < 1e-6 && error.abs() < 1e-6,
        "start {q1} {q2}"
    );
    sim.command_joint_velocities(&[-1.0, 0.0])
        .expect("two joints");
    let mut worst: f64 = 0.0;
    for _ in 0..800 {
        sim.step();
        worst = worst.max(follows(&sim).2.abs());
    }
    let (q1, q2, _) = follows(&sim);
    assert!(q1 < -0.3, "the leader moved: {q1}");
    assert!(
        worst < 2e-3,
        "the follower strayed by up to {worst} rad (now {q2})"
    );
}

#[test]
fn a_mimic_of_a_joint_that_is_not_there_is_refused() {
    let err = mimic_arm(&scratch("unknown"), "j9", 1.0, 0.0).expect_err("no joint j9");
    assert!(matches!(err, SimError::UrdfInvalid { .. }), "{err:?}");
    let message = err.to_string();
    assert!(message.contains("joint `j2`"), "{message}");
    assert!(message.contains("mimics `j9`"), "{message}");
}
