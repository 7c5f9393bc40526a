//! A start configuration whose links overlap each other or a world object is refused before
//! the run, naming the pair and the depth, instead of a first-tick impulse.

use std::path::Path;

use taskgram_sim::nalgebra::Point3;
use taskgram_sim::{
    InitialJoints, ObjectSpec, RobotSpec, START_OVERLAP_TOLERANCE_M, Sim, SimError,
    UR5E_HOME_JOINTS, WorldSpec,
};

#[test]
fn a_forearm_folded_back_onto_the_arm_is_refused_with_the_links_and_the_depth() {
    // Upper arm up, elbow folded nearly shut (3.1 of its π): the forearm comes back down
    // along the upper arm and the wrist ends inside it.
    let mut spec = WorldSpec::with_robot(RobotSpec::ur5e_probe());
    spec.robot.initial_joints = InitialJoints::Ordered(vec![0.0, -1.68, 3.1, 0.0, 0.0, 0.0]);
    let err = Sim::new(&spec, Path::new(".")).expect_err("links overlap");
    let message = err.to_string();
    println!("{message}");
    let SimError::StartOverlap {
        link,
        other,
        other_is_object,
        depth_m,
        ..
    } = &err
    else {
        panic!("not an overlap: {err:?}");
    };
    assert!(!other_is_object);
    assert!(*depth_m > START_OVERLAP_TOLERANCE_M, "{depth_m}");
    let pair = [link.as_str(), other.as_str()];
    // Not joined by a joint: the elbow's two links are exempt, these two are not.
    assert!(pair.contains(&"upper_arm_link"), "{pair:?}");
    assert!(pair.iter().any(|l| l.starts_with("wrist_")), "{pair:?}");
    assert!(message.contains(&format!("`{link}`")) && message.contains(&format!("`{other}`")));
    assert!(
        message.contains(&format!("{:.1} mm", depth_m * 1e3)),
        "{message}"
    );
    assert!(message.contains("initial_joints"), "{message}");

    // The same arm at home overlaps nothing: the check is about the configuration.
    spec.robot.initial_joints = InitialJoints::Ordered(UR5E_HOME_JOINTS.to_vec());
    let sim = Sim::new(&spec, Path::new(".")).expect("home is free");
    assert!(sim.start_overlaps().is_empty());
}

#[test]
fn an_object_placed_through_a_link_is_refused_with_its_name() {
    let spec = WorldSpec::ur5e_probe_over_table();
    let sim = Sim::new(&spec, Path::new(".")).expect("the bundled world is free of overlaps");
    // The middle of the forearm's collision cylinder, as the URDF places it.
    let forearm = sim.urdf_link_pose("forearm_link").expect("forearm");
    let middle = forearm * Point3::new(-0.196, 0.0, 0.007);
    let mut spec = spec;
    spec.objects.push(ObjectSpec::fixed_box(
        "post",
        [0.04, 0.04, 0.04],
        [middle.x, middle.y, middle.z],
    ));
    let err = Sim::new(&spec, Path::new(".")).expect_err("the post goes through the forearm");
    let message = err.to_string();
    println!("{message}");
    let SimError::StartOverlap {
        other,
        other_is_object,
        depth_m,
        ..
    } = &err
    else {
        panic!("not an overlap: {err:?}");
    };
    assert_eq!(other, "post");
    assert!(other_is_object);
    assert!(
        *depth_m > 0.01,
        "a 4 cm box inside the forearm: {depth_m} m"
    );
    assert!(message.contains("move the object"), "{message}");
}
