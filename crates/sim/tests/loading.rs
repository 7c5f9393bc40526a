//! Loading URDFs: meshes through `package://`, and a clear error for each broken input.

use std::path::{Path, PathBuf};

use taskgram_sim::nalgebra::Vector3;
use taskgram_sim::{
    BodyKind, InitialJoints, MeshCollision, RobotSpec, ShapeKind, Sim, SimError, WorldSpec,
};

/// A fresh directory under the system temp dir, unique per test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "taskgram-sim-loading-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// An ASCII STL of an axis-aligned cube of side `side` centred at the origin.
fn cube_stl(side: f64) -> String {
    let h = side / 2.0;
    let v = |i: usize| {
        [
            if i & 1 == 0 { -h } else { h },
            if i & 2 == 0 { -h } else { h },
            if i & 4 == 0 { -h } else { h },
        ]
    };
    let faces = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    let mut out = String::from("solid cube\n");
    for f in faces {
        out.push_str("facet normal 0 0 0\nouter loop\n");
        for i in f {
            let p = v(i);
            out.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        out.push_str("endloop\nendfacet\n");
    }
    out.push_str("endsolid cube\n");
    out
}

/// A two-link arm whose second link's collision is `mesh_uri`.
fn urdf_with_mesh(mesh_uri: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="meshy">
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="2"/>
  </joint>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><mesh filename="{mesh_uri}"/></geometry></collision>
  </link>
  <joint name="tip_joint" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="0 0 0.2"/></joint>
  <link name="tip"/>
</robot>
"#
    )
}

fn spec_for(urdf: &Path) -> WorldSpec {
    WorldSpec::with_robot(RobotSpec {
        urdf: urdf.to_path_buf(),
        collision: MeshCollision::Hull,
        fuse_fixed_links: true,
        base_position: [0.0; 3],
        base_rpy: [0.0; 3],
        initial_joints: InitialJoints::default(),
        posture: None,
        tool_link: "tip".into(),
        sensor_link: "arm".into(),
        package_paths: Vec::new(),
        srdf: None,
        tool: None,
    })
}

#[test]
fn missing_mesh_fails_with_the_mesh_path_and_link() {
    let dir = scratch("missing");
    std::fs::write(dir.join("robot.urdf"), urdf_with_mesh("meshes/forearm.stl")).expect("write");
    let err = Sim::new(&spec_for(Path::new("robot.urdf")), &dir).expect_err("the mesh is missing");
    let text = err.to_string();
    println!("{text}");
    assert!(matches!(err, SimError::MeshNotFound { ref link_name, .. } if link_name == "arm"));
    assert!(
        text.contains(&dir.join("meshes/forearm.stl").display().to_string()),
        "{text}"
    );
    assert!(text.contains("robot.urdf"), "{text}");
}

#[test]
fn missing_package_mesh_names_the_uri_and_the_search_path() {
    let dir = scratch("missing-package");
    std::fs::write(
        dir.join("robot.urdf"),
        urdf_with_mesh("package://acme_description/meshes/arm.dae"),
    )
    .expect("write");
    let mut spec = spec_for(&dir.join("robot.urdf"));
    spec.robot.package_paths = vec![PathBuf::from("vendor")];
    let err = Sim::new(&spec, &dir).expect_err("no such package");
    let text = err.to_string();
    println!("{text}");
    assert!(
        text.contains("package://acme_description/meshes/arm.dae"),
        "{text}"
    );
    assert!(
        text.contains(&dir.join("vendor").display().to_string()),
        "{text}"
    );
}

#[test]
fn package_mesh_loads_as_a_convex_collider() {
    let dir = scratch("package");
    let meshes = dir.join("share/acme_description/meshes");
    std::fs::create_dir_all(&meshes).expect("mesh dir");
    std::fs::write(meshes.join("arm.stl"), cube_stl(0.05)).expect("write");
    std::fs::write(
        dir.join("robot.urdf"),
        urdf_with_mesh("package://acme_description/meshes/arm.stl"),
    )
    .expect("write");
    let mut spec = spec_for(&dir.join("robot.urdf"));
    spec.robot.package_paths = vec![dir.clone()];
    let sim = Sim::new(&spec, Path::new("/")).expect("loads");
    let arm = sim
        .bodies()
        .into_iter()
        .find(|b| b.name == "arm")
        .expect("arm body");
    assert_eq!(arm.kind, BodyKind::Link);
    let ShapeKind::Mesh {
        vertices,
        triangles,
    } = &arm.shapes[0].shape
    else {
        panic!("expected a mesh, got {:?}", arm.shapes);
    };
    assert_eq!(vertices.len(), 8, "the hull of a cube has its 8 corners");
    assert_eq!(triangles.len(), 12);
    assert_eq!(sim.joint_names(), ["j1"]);
}

#[test]
fn malformed_xml_names_the_file() {
    let dir = scratch("malformed");
    std::fs::write(dir.join("bad.urdf"), "<robot name=\"x\"><link name=\"a\">").expect("write");
    let err = Sim::new(&spec_for(Path::new("bad.urdf")), &dir).expect_err("not XML");
    assert!(matches!(err, SimError::UrdfParse { .. }), "{err}");
    assert!(err.to_string().contains("bad.urdf"), "{err}");
}

#[test]
fn a_xacro_source_is_refused_before_parsing_with_its_line() {
    let dir = scratch("xacro");
    let text = urdf_with_mesh("meshes/arm.stl").replacen(
        "<link name=\"tip\"/>",
        "<xacro:property name=\"r\" value=\"0.05\"/>\n  <link name=\"tip\"/>",
        1,
    );
    let line = text
        .lines()
        .position(|l| l.contains("<xacro:property"))
        .expect("the macro is in the text")
        + 1;
    std::fs::write(dir.join("arm.urdf.xacro"), text).expect("write");
    let err = Sim::new(&spec_for(Path::new("arm.urdf.xacro")), &dir).expect_err("xacro");
    let message = err.to_string();
    println!("{message}");
    assert!(
        matches!(err, SimError::UrdfXacro { line: l, .. } if l == line),
        "{err:?}"
    );
    assert!(message.contains(&format!("(line {line}")), "{message}");
    assert!(
        message.contains("expand it with xacro first (`xacro "),
        "{message}"
    );
    assert!(message.contains("arm.urdf.xacro"), "{message}");
}

#[test]
fn missing_urdf_names_the_file() {
    let dir = scratch("absent");
    let err = Sim::new(&spec_for(Path::new("absent.urdf")), &dir).expect_err("no file");
    assert!(matches!(err, SimError::UrdfRead { .. }), "{err}");
    assert!(err.to_string().contains("absent.urdf"), "{err}");
}

#[test]
fn unknown_links_and_joints_are_named() {
    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.robot.tool_link = "tool9".into();
    let err = Sim::new(&spec, Path::new(".")).expect_err("no such link");
    assert!(
        matches!(err, SimError::UnknownLink { ref link_name, role: "tool", .. } if link_name == "tool9")
    );

    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.robot.initial_joints = InitialJoints::Named([("elbow".to_string(), 1.0)].into());
    let err = Sim::new(&spec, Path::new(".")).expect_err("no such joint");
    assert!(err.to_string().contains("`elbow`"), "{err}");

    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.robot.initial_joints = InitialJoints::Ordered(vec![0.0; 3]);
    assert!(matches!(
        Sim::new(&spec, Path::new(".")),
        Err(SimError::JointCount {
            expected: 6,
            given: 3,
            ..
        })
    ));
}

#[test]
fn bundled_robots_expose_their_joints_and_frames() {
    let sim = Sim::new(&WorldSpec::ur5e_probe_over_table(), Path::new(".")).expect("loads");
    assert_eq!(
        sim.joint_names(),
        [
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint"
        ]
    );
    // The probe points straight down and its tip is 15 cm above the table.
    let tool = sim.tool_pose();
    let z_axis = tool.rotation * Vector3::z();
    assert!((z_axis.z + 1.0).abs() < 1e-5, "{z_axis}");
    assert!(
        (tool.translation.z - 0.15).abs() < 0.002,
        "{}",
        tool.translation
    );
    // The sensor frame is on the flange side of the probe: 125 mm up the probe.
    let sensor = sim.sensor_pose();
    assert!(((sensor.translation.vector - tool.translation.vector).norm() - 0.125).abs() < 1e-5);
    assert_eq!(sim.gripper_width(), None);

    let gripper = Sim::new(
        &WorldSpec::with_robot(RobotSpec::ur5e_gripper()),
        Path::new("."),
    )
    .expect("loads");
    assert_eq!(gripper.joint_names().len(), 8);
    assert!((gripper.gripper_width().expect("has a gripper") - 0.04).abs() < 1e-6);
}

/// Issue 20: `-1e308` for a joint made rapier panic on the first step (a clamp with NaN).
#[test]
fn a_start_value_beyond_a_joints_limits_is_refused_with_the_limits() {
    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.robot.initial_joints = InitialJoints::Ordered(vec![0.0, -1.68, -1e308, 0.0, 0.0, 0.0]);
    let err = Sim::new(&spec, Path::new(".")).expect_err("beyond the elbow's limits");
    assert!(
        matches!(
            err,
            SimError::JointOutOfLimits { index: 2, ref joint_name, .. } if joint_name == "elbow_joint"
        ),
        "{err:?}"
    );
    let message = err.to_string();
    assert!(
        message.ends_with(
            "joint `elbow_joint` cannot start at -1e308 rad: its limits in the URDF are -π to π rad"
        ),
        "{message}"
    );
    // The limits themselves are allowed.
    spec.robot.initial_joints =
        InitialJoints::Named([("elbow_joint".to_string(), std::f64::consts::PI)].into());
    // (the elbow at π with the shoulder at 0 folds the forearm onto the upper arm, refused as
    // an overlap, not for its limits: `start_overlaps.rs` has that case)
    match Sim::new(&spec, Path::new(".")) {
        Ok(_) | Err(SimError::StartOverlap { .. }) => {}
        Err(e) => panic!("the elbow at π is within its limits: {e}"),
    }
}

#[test]
fn a_continuous_joint_starts_from_any_angle_modulo_a_turn() {
    let dir = scratch("continuous");
    let urdf = dir.join("wheel.urdf");
    let text = urdf_with_mesh("unused.stl")
        .replace(r#"type="revolute""#, r#"type="continuous""#)
        .replace(
            r#"<collision><origin xyz="0 0 0.1"/><geometry><mesh filename="unused.stl"/></geometry></collision>"#,
            r#"<collision><origin xyz="0 0 0.1"/><geometry><box size="0.05 0.05 0.2"/></geometry></collision>"#,
        );
    std::fs::write(&urdf, text).unwrap();
    let mut spec = spec_for(&urdf);
    for (q, expected) in [
        (1.0, 1.0),
        (-3.0, -3.0),
        (1.0 + 4.0 * std::f64::consts::TAU, 1.0),
        (
            -1e308,
            (-1e308f64 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI,
        ),
    ] {
        spec.robot.initial_joints = InitialJoints::Ordered(vec![q]);
        let mut sim = Sim::new(&spec, &dir).expect("a continuous joint takes any angle");
        let got = sim.joint_positions()[0];
        assert!(
            (got - expected).abs() < 1e-5,
            "{q}: starts at {got}, not {expected}"
        );
        assert!((-std::f64::consts::PI..=std::f64::consts::PI).contains(&got));
        for _ in 0..50 {
            sim.step();
        }
        assert!(sim.joint_positions()[0].is_finite());
    }
}

#[test]
fn numbers_out_of_their_bounds_are_refused_before_rapier_sees_them() {
    type Break = fn(&mut WorldSpec);
    let cases: [(&str, Break); 6] = [
        ("dt_secs", |s| s.dt_secs = 1e-12),
        ("gravity.2", |s| s.gravity[2] = -1e308),
        ("robot.base_position.0", |s| {
            s.robot.base_position[0] = f64::NAN
        }),
        ("objects.0.shape.box.size.1", |s| {
            s.objects[0].shape = taskgram_sim::ShapeSpec::Box {
                size: [1.0, -1.0, 1.0],
            }
        }),
        ("objects.0.mass_kg", |s| s.objects[0].mass_kg = Some(0.0)),
        ("sensor.lowpass_hz", |s| s.sensor.lowpass_hz = Some(1e6)),
    ];
    for (field, break_it) in cases {
        let mut spec = WorldSpec::ur5e_probe_over_table();
        break_it(&mut spec);
        let err = Sim::new(&spec, Path::new(".")).expect_err(field);
        assert!(
            matches!(err, SimError::InvalidSpec { field: ref f, .. } if f == field),
            "{field}: {err}"
        );
    }
}

#[test]
fn a_mounted_tool_is_a_link_at_its_offset_that_collides_as_its_shape() {
    use taskgram_sim::nalgebra::{Isometry3, Translation3, UnitQuaternion};
    use taskgram_sim::{ShapeKind, ShapeSpec, ToolMountSpec};
    // A 7 mm ball 4 cm beyond the bundled probe's tool point, turned 90° about x.
    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.robot.tool = Some(ToolMountSpec {
        name: "ball".into(),
        parent: "tcp".into(),
        xyz: [0.0, 0.0, 0.04],
        rpy: [std::f64::consts::FRAC_PI_2, 0.0, 0.0],
        shape: Some(ShapeSpec::Sphere { radius: 0.007 }),
        mass_kg: None,
    });
    spec.robot.tool_link = "ball".into();
    let sim = Sim::new(&spec, Path::new(".")).expect("the tool mounts");
    let tcp = sim.urdf_link_pose("tcp").expect("tcp");
    let offset = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.04),
        UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
    );
    let expected = tcp * offset;
    let got = sim.tool_pose();
    assert!(
        (got.translation.vector - expected.translation.vector).norm() < 1e-6
            && got.rotation.angle_to(&expected.rotation) < 1e-6,
        "the tool at {got:?}, expected {expected:?}"
    );
    assert_eq!(sim.urdf_link_pose("ball"), Some(got));
    // Its ball is a collider of the robot's, drawn as the recording draws the links.
    let spheres: Vec<f64> = sim
        .bodies()
        .iter()
        .flat_map(|b| b.shapes.iter())
        .filter_map(|s| match s.shape {
            ShapeKind::Sphere { radius } => Some(radius),
            _ => None,
        })
        .collect();
    assert!(
        spheres.iter().any(|r| (r - 0.007).abs() < 1e-6),
        "no 7 mm sphere among {spheres:?}"
    );
}
