//! Fixtures from URDF files (`[[world.fixtures]]`): each link with a collision becomes a fixed
//! object named after it (with the fixture's prefix), placed by the URDF's kinematics; mesh
//! links are read as mesh objects and drawn as meshes; the start-overlap check sees them; and
//! a fixture that moves, has two collisions on one link or nothing to collide is refused.

use std::path::PathBuf;

use taskgram_sim::nalgebra::{Isometry3, Translation3, UnitQuaternion};
use taskgram_sim::{
    BodyKind, FixtureSpec, ShapeKind, ShapeSpec, Sim, SimError, WorldSpec, bundled_robots_dir,
};

/// A fresh directory for this test's files.
fn tmp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskgram-fixture-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The CAD hole block of the peg-in-hole family, a closed STL in metres.
fn hole_block_stl() -> PathBuf {
    bundled_robots_dir().join("../scenarios/peg-in-hole/cad/hole_block.stl")
}

/// A jig: a plate (root, box), a post on it (cylinder, turned by its joint) and a block
/// read from an STL on a chain of two fixed joints, and a frame-only link.
fn jig_urdf(dir: &std::path::Path) -> PathBuf {
    let stl = hole_block_stl();
    let text = format!(
        r#"<robot name="jig">
  <link name="plate"><collision><origin xyz="0 0 0.01"/><geometry><box size="0.2 0.1 0.02"/></geometry></collision></link>
  <link name="post"><collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.01" length="0.1"/></geometry></collision></link>
  <link name="mount"/>
  <link name="block"><collision><geometry><mesh filename="{}"/></geometry></collision></link>
  <joint name="plate_post" type="fixed"><parent link="plate"/><child link="post"/><origin xyz="0.05 0 0.02" rpy="0 0 1.25"/></joint>
  <joint name="plate_mount" type="fixed"><parent link="plate"/><child link="mount"/><origin xyz="-0.05 0 0.02"/></joint>
  <joint name="mount_block" type="fixed"><parent link="mount"/><child link="block"/><origin xyz="0 0.01 0" rpy="0 0 0.5"/></joint>
</robot>"#,
        stl.display()
    );
    let path = dir.join("jig.urdf");
    std::fs::write(&path, text).expect("write");
    path
}

fn iso(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

#[test]
fn each_link_with_a_collision_is_an_object_named_and_placed_by_the_urdf() {
    let dir = tmp_dir("placed");
    let mut fixture = FixtureSpec::new(jig_urdf(&dir), [0.6, -0.2, 0.0]);
    fixture.name = Some("jig".into());
    fixture.rpy = [0.0, 0.0, 0.3];
    fixture.load(&dir).expect("loads");
    let names: Vec<&str> = fixture.objects().iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["jig_plate", "jig_post", "jig_block"]);
    let root = iso([0.6, -0.2, 0.0], [0.0, 0.0, 0.3]);
    let expected = [
        root * iso([0.0, 0.0, 0.01], [0.0; 3]),
        root * iso([0.05, 0.0, 0.02], [0.0, 0.0, 1.25]) * iso([0.0, 0.0, 0.05], [0.0; 3]),
        root * iso([-0.05, 0.0, 0.02], [0.0; 3]) * iso([0.0, 0.01, 0.0], [0.0, 0.0, 0.5]),
    ];
    for (o, want) in fixture.objects().iter().zip(expected) {
        let got = iso(o.position, o.rpy);
        assert!(
            (got.translation.vector - want.translation.vector).norm() < 1e-12,
            "{}: {got} vs {want}",
            o.name
        );
        assert!(got.rotation.angle_to(&want.rotation) < 1e-9, "{}", o.name);
        assert!(!o.movable);
    }
    assert!(matches!(
        fixture.objects()[1].shape,
        ShapeSpec::Cylinder { radius, height } if radius == 0.01 && height == 0.1
    ));
    let ShapeSpec::Mesh(mesh) = &fixture.objects()[2].shape else {
        panic!("the block is a mesh")
    };
    assert!(mesh.loaded().is_some(), "read once, with the fixture");

    // In a world, they are objects like any other, and recorders get the mesh's triangles.
    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.fixtures.push(fixture);
    assert_eq!(spec.all_objects().count(), 4);
    let sim = Sim::new(&spec, &dir).expect("the world builds");
    assert_eq!(
        sim.object_names(),
        ["jig_block", "jig_plate", "jig_post", "table"]
    );
    let pose = sim.object_pose("jig_post").expect("an object");
    assert!((pose.translation.vector - expected[1].translation.vector).norm() < 1e-6);
    let bodies = sim.bodies();
    let block = bodies
        .iter()
        .find(|b| b.name == "jig_block")
        .expect("drawn");
    assert_eq!(block.kind, BodyKind::Object);
    assert!(
        matches!(&block.shapes[0].shape, ShapeKind::Mesh { triangles, .. } if triangles.len() == 36),
        "{:?}",
        block.shapes
    );
}

#[test]
fn a_fixture_built_in_code_is_read_when_the_world_is_built() {
    let dir = tmp_dir("unloaded");
    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.fixtures
        .push(FixtureSpec::new(jig_urdf(&dir), [0.6, -0.2, 0.0]));
    let sim = Sim::new(&spec, &dir).expect("the world builds");
    assert!(sim.has_object("plate") && sim.has_object("block"));
}

#[test]
fn a_fixture_in_the_arm_is_a_start_overlap_with_its_object() {
    let dir = tmp_dir("overlap");
    let urdf = dir.join("cube.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="cube"><link name="cube"><collision><geometry><box size="0.06 0.06 0.06"/></geometry></collision></link></robot>"#,
    )
    .expect("write");
    let mut spec = WorldSpec::ur5e_probe_over_table();
    // The probe's tip is at about (0.40, 0.133, 0.15).
    spec.fixtures
        .push(FixtureSpec::new(&urdf, [0.40, 0.133, 0.15]));
    let err = Sim::new(&spec, &dir).expect_err("refused");
    assert!(
        matches!(&err, SimError::StartOverlap { other, other_is_object: true, .. } if other == "cube"),
        "{err}"
    );
}

#[test]
fn a_fixture_that_moves_or_has_two_collisions_on_a_link_or_none_is_refused() {
    let dir = tmp_dir("refused");
    let cases = [
        (
            r#"<robot name="r"><link name="a"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
               <link name="b"/><joint name="slide" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>"#,
            "joint `slide`: is prismatic",
        ),
        (
            r#"<robot name="r"><link name="a"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
               <collision><geometry><sphere radius="0.1"/></geometry></collision></link></robot>"#,
            "link `a`: has 2 `<collision>` elements",
        ),
        (
            r#"<robot name="r"><link name="a"/></robot>"#,
            "no link has a `<collision>`",
        ),
        (
            r#"<robot name="r"><link name="a"><collision><geometry><box size="0 0.1 0.1"/></geometry></collision></link></robot>"#,
            "link `a`: shape.box.size.0: `size` must be from",
        ),
    ];
    for (i, (text, message)) in cases.iter().enumerate() {
        let urdf = dir.join(format!("bad{i}.urdf"));
        std::fs::write(&urdf, text).expect("write");
        let mut fixture = FixtureSpec::new(&urdf, [0.5, 0.0, 0.0]);
        let err = fixture.load(&dir).expect_err("refused").to_string();
        assert!(err.contains(message), "case {i}: {err}");
    }
    // A missing file is the robot loader's error, with the path.
    let mut missing = FixtureSpec::new("nowhere.urdf", [0.0; 3]);
    let err = missing.load(&dir).expect_err("refused");
    assert!(matches!(err, SimError::UrdfRead { .. }), "{err}");
}
