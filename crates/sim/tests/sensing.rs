//! The wrist sensor in the simulator: frames, torques, disturbances, noise, bias, filter;
//! and the recording view of the world.

use std::path::Path;

use taskgram_sim::nalgebra::Vector3;
use taskgram_sim::{BodyKind, SensorSpec, ShapeKind, Sim, WorldSpec};

fn sim_with(sensor: SensorSpec) -> Sim {
    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.sensor = sensor;
    Sim::new(&spec, Path::new(".")).expect("loads")
}

#[test]
fn a_push_on_the_tool_reads_as_force_and_lever_torque_in_both_frames() {
    let mut sim = sim_with(SensorSpec::default());
    sim.hold();
    sim.step();
    assert_eq!(
        sim.wrench().force_world_n,
        Vector3::zeros(),
        "free space reads zero"
    );
    let push = Vector3::new(3.0, -2.0, 0.0);
    sim.apply_tool_force(push);
    sim.step();
    let w = sim.wrench();
    let lever = sim.tool_pose().translation.vector - sim.sensor_pose().translation.vector;
    assert!(
        (w.force_world_n - push).norm() < 1e-9,
        "{:?}",
        w.force_world_n
    );
    assert!(
        (w.torque_world_nm - lever.cross(&push)).norm() < 1e-3,
        "{:?}",
        w.torque_world_nm
    );
    let rotation = sim.sensor_pose().rotation;
    assert!((rotation * w.force_sensor_n - w.force_world_n).norm() < 1e-9);
    assert!((rotation * w.torque_sensor_nm - w.torque_world_nm).norm() < 1e-9);
    // About the tool point the same push has no lever: it turns nothing there.
    assert!(
        w.torque_at_tool_world_nm.norm() < 1e-6 * w.torque_world_nm.norm(),
        "{:?}",
        w.torque_at_tool_world_nm
    );
    // The probe points down, so the sensor's z axis is the world's -z: a lateral push has no z.
    assert!(w.force_sensor_n.z.abs() < 1e-4, "{:?}", w.force_sensor_n);
    sim.step();
    assert_eq!(
        sim.wrench().force_world_n,
        Vector3::zeros(),
        "a push lasts one step"
    );
}

#[test]
fn noise_bias_and_filter_shape_the_reading() {
    let mut sim = sim_with(SensorSpec {
        lowpass_hz: None,
        noise_std_n: 0.2,
        noise_std_nm: 0.0,
        seed: 42,
        bias: [0.0, 0.0, 1.5, 0.0, 0.0, 0.0],
    });
    sim.hold();
    let mut z = Vec::new();
    for _ in 0..2000 {
        sim.step();
        z.push(sim.wrench().force_sensor_n.z);
    }
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    let std = (z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / z.len() as f64).sqrt();
    println!("free-space reading: mean {mean:.3} N, std {std:.3} N");
    assert!((mean - 1.5).abs() < 0.03 && (std - 0.2).abs() < 0.02);
    assert_eq!(sim.wrench().torque_sensor_nm, Vector3::zeros());
    sim.set_sensor_bias([0.0; 6]);
    sim.step();
    assert!(sim.wrench().force_sensor_n.z.abs() < 1.0);

    // A 5 Hz filter turns a step in force into a first-order rise (63 % after 32 ms).
    let mut sim = sim_with(SensorSpec {
        lowpass_hz: Some(5.0),
        ..SensorSpec::default()
    });
    sim.hold();
    sim.step();
    let push = Vector3::new(10.0, 0.0, 0.0);
    for _ in 0..32 {
        sim.apply_tool_force(push);
        sim.step();
    }
    let x = sim.wrench().force_world_n.x;
    assert!((x - 6.3).abs() < 0.3, "filtered reading {x}");
}

#[test]
fn recording_lists_every_link_and_object_with_its_shapes() {
    let sim = sim_with(SensorSpec::default());
    let bodies = sim.bodies();
    let names: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
    println!("{names:?}");
    assert!(names.contains(&"base_link") && names.contains(&"probe") && names.contains(&"table"));
    let probe = bodies.iter().find(|b| b.name == "probe").expect("probe");
    assert_eq!(probe.kind, BodyKind::Link);
    assert!(
        matches!(probe.shapes[0].shape, ShapeKind::Cylinder { radius, height } if (radius - 0.008).abs() < 1e-6 && (height - 0.11).abs() < 1e-6)
    );
    assert!(
        matches!(probe.shapes[1].shape, ShapeKind::Sphere { radius } if (radius - 0.01).abs() < 1e-6)
    );
    let table = bodies.iter().find(|b| b.name == "table").expect("table");
    assert_eq!(table.kind, BodyKind::Object);
    assert!(
        matches!(table.shapes[0].shape, ShapeKind::Box { size } if (size[2] - 0.05).abs() < 1e-6)
    );
    // Drawing the probe's ball where body_poses puts it lands on the tool point, 1 cm up.
    let poses = sim.body_poses();
    assert_eq!(poses.len(), bodies.len());
    let (_, world_from_probe) = poses
        .iter()
        .find(|(n, _)| n == "probe")
        .expect("probe pose");
    let ball = world_from_probe * probe.shapes[1].body_from_shape;
    let expected = sim.tool_pose().translation.vector + Vector3::new(0.0, 0.0, 0.01);
    assert!((ball.translation.vector - expected).norm() < 1e-5);
}

#[test]
fn twists_past_the_workspace_stay_bounded_at_the_singularity() {
    let mut sim = sim_with(SensorSpec::default());
    // Straight out along +x for 6 s at 20 cm/s: far past the 0.85 m reach.
    sim.command_tool_twist(Vector3::new(0.2, 0.0, 0.05), Vector3::zeros());
    let mut fastest = 0.0f64;
    for _ in 0..6000 {
        sim.step();
        fastest = sim
            .joint_velocities()
            .iter()
            .fold(fastest, |m, v| m.max(v.abs()));
    }
    let q = sim.joint_positions();
    let reach = sim.tool_pose().translation.vector.norm();
    println!("fastest joint {fastest:.3} rad/s, reach {reach:.3} m, q {q:.3?}");
    assert!(q.iter().all(|x| x.is_finite()));
    assert!(
        fastest <= std::f64::consts::PI * 1.05,
        "joint speed limit held: {fastest}"
    );
    assert!(reach > 0.8, "the arm stretched out: {reach}");
}

#[test]
fn the_tool_point_is_the_urdfs_125_mm_along_the_sensors_z() {
    let sim = sim_with(SensorSpec::default());
    let sensor_from_tool = sim.sensor_from_tool();
    assert!(
        (sensor_from_tool.translation.vector - Vector3::new(0.0, 0.0, 0.125)).norm() < 1e-12,
        "{sensor_from_tool}"
    );
    assert!(sensor_from_tool.rotation.angle() < 1e-12);
    // The transform the poses of the links give agrees with the URDF's, to f32 precision.
    let from_poses = sim.sensor_pose().inverse() * sim.tool_pose();
    assert!((from_poses.translation.vector - sensor_from_tool.translation.vector).norm() < 1e-6);
}

#[test]
fn a_sensor_bias_in_force_reaches_the_tool_point_torque_through_the_lever() {
    // A real controller shifts the sensor's output, bias included: a 2 N bias along the
    // sensor's x reads, about the tool point 125 mm out along the sensor's z, as a torque
    // `-(E - S) × f` of 0.25 N·m about the sensor's -y.
    let mut sim = sim_with(SensorSpec {
        bias: [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ..SensorSpec::default()
    });
    sim.hold();
    sim.step();
    let w = sim.wrench();
    let at_tool_in_sensor = sim.sensor_pose().rotation.inverse() * w.torque_at_tool_world_nm;
    assert!(
        (at_tool_in_sensor - Vector3::new(0.0, -0.25, 0.0)).norm() < 1e-9,
        "{at_tool_in_sensor:?}"
    );
    assert_eq!(w.torque_sensor_nm, Vector3::zeros());
}
