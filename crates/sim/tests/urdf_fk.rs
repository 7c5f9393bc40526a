//! Every link placed exactly as the URDF says: our loader against pinocchio's forward
//! kinematics of the same files (`tests/data/urdf/fk/make_fixtures.py` wrote the fixtures),
//! at random joint values, for the bundled UR5e and vendor arms with `continuous` joints,
//! rotated joint origins and a `mimic` finger. Robots whose links would overlap at random joints
//! are checked as copies without their collision geometry (the frames are the same).

use std::path::{Path, PathBuf};

use serde::Deserialize;
use taskgram_sim::nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use taskgram_sim::{InitialJoints, MeshCollision, RobotSpec, Sim, WorldSpec};

/// Position tolerance, m.
const POSITION_M: f64 = 1e-4;
/// Rotation tolerance, rad.
const ROTATION_RAD: f64 = 1e-4;

#[derive(Deserialize)]
struct Fixture {
    urdf: PathBuf,
    samples: Vec<Sample>,
}

#[derive(Deserialize)]
struct Sample {
    joints: std::collections::BTreeMap<String, f64>,
    links: std::collections::BTreeMap<String, [f64; 7]>,
}

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/urdf/fk")
}

fn pose(p: &[f64; 7]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(p[6], p[3], p[4], p[5])),
    )
}

/// Loads `name`'s URDF at each sample's joints and returns the number of samples, of poses
/// compared, and every disagreement with pinocchio.
fn disagreements(name: &str) -> (usize, usize, Vec<String>) {
    let dir = fixture_dir();
    let text = std::fs::read_to_string(dir.join(format!("{name}.fk.json"))).expect("fixture");
    let fixture: Fixture = serde_json::from_str(&text).expect("fixture parses");
    let mut compared = 0;
    let mut bad = Vec::new();
    for (s, sample) in fixture.samples.iter().enumerate() {
        let first_link = sample.links.keys().next().expect("links").clone();
        let mut spec = WorldSpec::with_robot(RobotSpec {
            urdf: fixture.urdf.clone(),
            collision: MeshCollision::Hull,
            fuse_fixed_links: true,
            base_position: [0.0; 3],
            base_rpy: [0.0; 3],
            initial_joints: InitialJoints::Named(sample.joints.clone()),
            posture: None,
            tool_link: first_link.clone(),
            sensor_link: first_link,
            package_paths: Vec::new(),
            srdf: None,
            tool: None,
        });
        spec.gravity = [0.0; 3];
        let sim = Sim::new(&spec, &dir).unwrap_or_else(|e| panic!("{name} loads: {e}"));
        assert_eq!(
            sim.urdf_link_names().len(),
            sample.links.len(),
            "{name}: every URDF link has a frame"
        );
        for (link, expected) in &sample.links {
            let expected = pose(expected);
            let got = sim
                .urdf_link_pose(link)
                .unwrap_or_else(|| panic!("{name}: no link `{link}`"));
            let dp = (got.translation.vector - expected.translation.vector).norm();
            let dr = got.rotation.angle_to(&expected.rotation);
            compared += 1;
            if dp > POSITION_M || dr > ROTATION_RAD {
                bad.push(format!(
                    "{name} sample {s}: link `{link}` off by {:.3} mm and {:.2e} rad",
                    dp * 1e3,
                    dr
                ));
            }
        }
    }
    (fixture.samples.len(), compared, bad)
}

fn check(name: &str) {
    let (samples, compared, bad) = disagreements(name);
    // Every link of every sample (the link count is asserted per sample above).
    assert!(
        samples >= 10 && compared >= samples * 7,
        "{name}: only {compared} poses in {samples} samples compared"
    );
    assert!(
        bad.is_empty(),
        "{} of {compared} poses disagree:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn the_bundled_ur5e_places_every_link_as_its_urdf_says() {
    check("ur5e_probe");
}

#[test]
fn the_ur5_from_ros_industrial_places_every_link_as_its_urdf_says() {
    check("ur5");
}

#[test]
fn the_kinova_with_continuous_joints_and_rotated_origins_places_every_link_as_its_urdf_says() {
    check("kinova");
}

#[test]
fn the_panda_and_its_mimic_finger_place_every_link_as_their_urdf_says() {
    check("panda");
}

#[test]
fn the_bundled_peg_and_gripper_arms_place_every_link_as_their_urdfs_say() {
    check("ur5e_peg");
    check("ur5e_gripper");
}

#[test]
fn the_vendored_xarm7_places_every_link_as_its_urdf_says() {
    check("xarm7");
}

#[test]
fn the_vendored_five_joint_so100_places_every_link_as_its_urdf_says() {
    check("so100");
}
