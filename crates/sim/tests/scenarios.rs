//! The acceptance tests, run against the real simulator with the bundled UR5e.

use std::path::Path;

use taskgram_sim::nalgebra::Vector3;
use taskgram_sim::{ObjectSpec, ShapeSpec, Sim, WorldSpec};

fn sim(spec: &WorldSpec) -> Sim {
    Sim::new(spec, Path::new(".")).expect("the bundled world loads")
}

fn run(sim: &mut Sim, steps: usize) {
    for _ in 0..steps {
        sim.step();
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn arm_holds_its_configuration_under_gravity_with_its_motors() {
    let mut sim = sim(&WorldSpec::ur5e_probe_over_table());
    // No feed-forward: the servos alone carry the arm's weight.
    sim.set_gravity_compensation(false);
    let q0 = sim.joint_positions();
    let tool0 = sim.tool_pose().translation.vector;
    sim.hold();
    run(&mut sim, 2000);
    let drift_rad = max_abs_diff(&q0, &sim.joint_positions());
    let drift_m = (sim.tool_pose().translation.vector - tool0).norm();
    let speed = sim
        .joint_velocities()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    println!(
        "after 2 s: joint drift {drift_rad:.2e} rad, tool drift {drift_m:.2e} m, max joint speed {speed:.2e}"
    );
    assert!(drift_rad < 2e-3, "joints drifted {drift_rad} rad");
    assert!(drift_m < 1e-3, "tool drifted {drift_m} m");
    assert!(speed < 1e-3, "still moving at {speed} rad/s");
}

#[test]
fn cartesian_velocity_moves_the_tool_along_the_commanded_direction() {
    let mut sim = sim(&WorldSpec::ur5e_probe_over_table());
    let start = sim.tool_pose();
    let v = Vector3::new(0.04, -0.03, -0.05);
    sim.command_tool_twist(v, Vector3::zeros());
    run(&mut sim, 1500);
    let moved = sim.tool_pose().translation.vector - start.translation.vector;
    let expected = v * sim.time_secs();
    let error = (moved - expected).norm() / expected.norm();
    let angle_deg = moved.angle(&v).to_degrees();
    let rotation_deg = sim
        .tool_pose()
        .rotation
        .angle_to(&start.rotation)
        .to_degrees();
    let (measured_v, _) = sim.tool_twist();
    println!(
        "moved {:?} expected {:?}: error {:.2}%, direction off by {angle_deg:.3} deg, \
         orientation drift {rotation_deg:.4} deg, final speed {:?}",
        moved.as_slice(),
        expected.as_slice(),
        100.0 * error,
        measured_v.as_slice()
    );
    assert!(error < 0.03, "displacement off by {:.1}%", 100.0 * error);
    assert!(angle_deg < 1.0);
    assert!(rotation_deg < 0.5);
    assert!(
        (measured_v - v).norm() / v.norm() < 0.03,
        "tool twist {measured_v:?}"
    );
}

#[test]
fn pressing_with_a_known_joint_effort_reads_back_the_matching_normal_force() {
    let mut spec = WorldSpec::ur5e_probe_over_table();
    // Frictionless, so the contact force is purely normal and statics pins it down exactly.
    spec.objects[0].friction = Some(0.0);
    let mut sim = sim(&spec);
    // Bring the probe, still vertical, to 5 mm above the table.
    sim.command_tool_twist(Vector3::new(0.0, 0.0, -0.1), Vector3::zeros());
    while sim.tool_pose().translation.z > 0.005 {
        sim.step();
    }
    sim.hold();
    run(&mut sim, 200);
    let names = sim.joint_names();
    let elbow = names
        .iter()
        .position(|n| n == "elbow_joint")
        .expect("elbow");
    let effort_nm = 8.0;
    sim.set_joint_max_effort(elbow, effort_nm)
        .expect("valid joint");
    let jz = sim.tool_jacobian()[(2, elbow)];
    // Press with the elbow alone, its servo saturated at the effort limit; the others hold.
    let mut qd = vec![0.0; names.len()];
    qd[elbow] = -0.05 * jz.signum();
    sim.command_joint_velocities(&qd).expect("right length");
    run(&mut sim, 1500);
    assert!(!sim.contacts().is_empty(), "the probe reached the table");
    let mut forces = Vec::new();
    for _ in 0..500 {
        sim.step();
        forces.push(sim.wrench().force_world_n);
    }
    let mean = forces.iter().sum::<Vector3<f64>>() / forces.len() as f64;
    let spread = forces
        .iter()
        .map(|f| (f.z - mean.z).abs())
        .fold(0.0, f64::max);
    // Statics: the elbow's torque balances the contact force through its Jacobian column.
    let expected_n = effort_nm / sim.tool_jacobian()[(2, elbow)].abs();
    let contact = &sim.contacts()[0];
    println!(
        "elbow effort {effort_nm} N·m, lever {:.4} m: expected {expected_n:.2} N, read {:?} N \
         (spread {spread:.3} N), contact {} {:.2} N",
        sim.tool_jacobian()[(2, elbow)].abs(),
        mean.as_slice(),
        contact.object,
        contact.normal_force_n
    );
    assert_eq!(contact.object, "table");
    assert!(
        (mean.z - expected_n).abs() / expected_n < 0.10,
        "read {} N, expected {expected_n} N",
        mean.z
    );
    assert!(
        mean.xy().norm() < 0.05 * expected_n,
        "tangential force {:?}",
        mean.xy()
    );
    assert!(
        spread < 0.05 * expected_n,
        "reading not settled: spread {spread} N"
    );
    assert!((contact.normal_force_n - mean.z).abs() < 0.02 * expected_n);
}

#[test]
fn path_check_is_blocked_by_a_box_between_tool_and_table() {
    let mut sim = sim(&WorldSpec::ur5e_probe_over_table());
    assert!(sim.path_clear("table").expect("table exists"));
    let tool = sim.tool_pose().translation.vector;
    let mut blocker = ObjectSpec::fixed_box("box", [0.08, 0.08, 0.02], [tool.x, tool.y, 0.06]);
    sim.add_object(&blocker).expect("new object");
    assert!(
        !sim.path_clear("table").expect("table exists"),
        "the box is in the way"
    );
    assert!(
        sim.path_clear("box").expect("box exists"),
        "nothing between tool and box"
    );
    // Beside the path it does not matter.
    blocker.position = [tool.x + 0.2, tool.y, 0.06];
    sim.move_object("box", blocker.position, [0.0; 3])
        .expect("box exists");
    assert!(sim.path_clear("table").expect("table exists"));
    sim.remove_object("box").expect("box exists");
    assert!(sim.path_clear("table").expect("table exists"));
    assert!(sim.path_clear("nothing").is_err());
    let d = sim.distance_to("table").expect("table exists");
    println!("tool to table: {d:.4} m");
    assert!(
        (d - tool.z).abs() < 1e-3,
        "distance {d} vs tool height {}",
        tool.z
    );
}

#[test]
fn same_commands_give_bit_identical_states() {
    let run_once = || {
        let mut sim = sim(&WorldSpec::ur5e_probe_over_table());
        let mut trace = Vec::new();
        for step in 0..2000u32 {
            match step {
                0 => sim.command_tool_twist(Vector3::new(0.0, 0.0, -0.1), Vector3::zeros()),
                1500 => sim.command_tool_twist(
                    Vector3::new(0.05, 0.0, -0.01),
                    Vector3::new(0.0, 0.0, 0.2),
                ),
                1800 => sim.hold(),
                _ => {}
            }
            if step % 97 == 0 {
                sim.apply_tool_force(Vector3::new(1.0, -2.0, 0.5));
            }
            sim.step();
            let w = sim.wrench();
            trace.push((
                sim.joint_positions(),
                sim.joint_velocities(),
                w.force_world_n,
                w.torque_world_nm,
            ));
        }
        assert!(
            !sim.contacts().is_empty(),
            "the run includes contact with the table"
        );
        (trace, sim.body_poses())
    };
    let (a, poses_a) = run_once();
    let (b, poses_b) = run_once();
    assert_eq!(a.len(), 2000);
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(x == y, "states differ at step {i}");
    }
    assert_eq!(poses_a, poses_b);
}

#[test]
fn admittance_slide_keeps_the_normal_force_and_friction_opposes_the_motion() {
    let mut sim = sim(&WorldSpec::ur5e_probe_over_table());
    // Guarded move down, slowly enough for a small impact.
    sim.command_tool_twist(Vector3::new(0.0, 0.0, -0.02), Vector3::zeros());
    while sim.contacts().is_empty() {
        sim.step();
        assert!(sim.time_secs() < 10.0, "never touched the table");
    }
    let impact_n = sim.wrench().force_world_n.z;
    // Then an admittance loop: vertical speed proportional to the force error, 2 cm/s along x.
    let (setpoint_n, gain) = (15.0, 2e-4);
    let mut readings = Vec::new();
    for i in 0..3000 {
        let force = sim.wrench().force_world_n;
        let vz = (gain * (force.z - setpoint_n)).clamp(-0.02, 0.02);
        let vx = if i >= 500 { 0.02 } else { 0.0 };
        sim.command_tool_twist(Vector3::new(vx, 0.0, vz), Vector3::zeros());
        sim.step();
        if i >= 1000 {
            readings.push(sim.wrench().force_world_n);
        }
    }
    let n = readings.len() as f64;
    let mean = readings.iter().sum::<Vector3<f64>>() / n;
    let (lo, hi) = readings.iter().fold((f64::MAX, f64::MIN), |(lo, hi), f| {
        (lo.min(f.z), hi.max(f.z))
    });
    println!(
        "impact {impact_n:.1} N; sliding: fz {:.2} N in [{lo:.2}, {hi:.2}], fx {:.2} N, fy {:.2} N",
        mean.z, mean.x, mean.y
    );
    assert!((mean.z - setpoint_n).abs() < 0.05 * setpoint_n);
    assert!(
        lo > 0.8 * setpoint_n && hi < 1.2 * setpoint_n,
        "force left ±20%: [{lo}, {hi}]"
    );
    // Sliding along +x on μ = 0.5: friction pulls the tool back along -x at μ·N.
    assert!(
        (mean.x + 0.5 * mean.z).abs() < 0.05 * mean.z,
        "friction {mean:?}"
    );
    assert!(mean.y.abs() < 0.05 * mean.z);
    let contact = &sim.contacts()[0];
    assert_eq!(contact.object, "table");
    assert!(contact.normal_world.z > 0.99);
}

#[test]
fn a_cube_falls_when_its_support_moves_from_under_it() {
    // Contacts are recomputed every step: rapier's contact recycling (points
    // kept while a pair moves less than 5 cm) left a cube standing on a ledge
    // moved 4.5 cm from under it, and a peg stopped on a rim it had passed.
    let mut spec = WorldSpec::ur5e_probe_over_table();
    spec.objects.push(ObjectSpec::fixed_box(
        "ledge",
        [0.04, 0.04, 0.02],
        [-0.5, 0.5, 0.3],
    ));
    spec.objects.push(ObjectSpec {
        name: "cube".into(),
        shape: ShapeSpec::Box {
            size: [0.04, 0.04, 0.04],
        },
        position: [-0.5, 0.5, 0.331],
        rpy: [0.0; 3],
        movable: true,
        mass_kg: Some(0.2),
        friction: Some(0.5),
        joint: None,
    });
    let mut sim = sim(&spec);
    run(&mut sim, 300);
    let rest = sim.object_pose("cube").unwrap().translation.z;
    assert!((rest - 0.33).abs() < 0.001, "the cube rests at z = {rest}");
    sim.move_object("ledge", [-0.5, 0.545, 0.3], [0.0; 3])
        .unwrap();
    run(&mut sim, 200);
    let z = sim.object_pose("cube").unwrap().translation.z;
    assert!(
        z < rest - 0.05,
        "0.2 s after the ledge moved away the cube is at z = {z}"
    );
}

#[test]
fn a_push_that_has_ended_leaves_no_torque_behind() {
    // Two arms holding their pose; one is pushed 12 N sideways at the tool point for 0.3 s.
    // A second after the push, the servos have it back where the unpushed one is: nothing of
    // the push acts on it any more (rapier keeps a force's torque about the body's centre of
    // mass until it is reset on its own, so a push that left it would keep twisting the wrist).
    let mut pushed = sim(&WorldSpec::ur5e_probe_over_table());
    let mut still = sim(&WorldSpec::ur5e_probe_over_table());
    pushed.hold();
    still.hold();
    for step in 0..1300 {
        if step < 300 {
            pushed.apply_tool_force(Vector3::new(0.0, 12.0, 0.0));
        }
        pushed.step();
        still.step();
    }
    let apart_m =
        (pushed.tool_pose().translation.vector - still.tool_pose().translation.vector).norm();
    let turned_rad = pushed
        .tool_pose()
        .rotation
        .angle_to(&still.tool_pose().rotation);
    assert!(
        apart_m < 1e-4 && turned_rad < 1e-3,
        "a second after the push the tool is {:.3} mm and {:.3} mrad from the unpushed one",
        apart_m * 1e3,
        turned_rad * 1e3
    );
}

#[test]
fn a_15_n_push_of_30_ms_moves_a_position_controlled_tool_less_than_a_millimetre() {
    // Industrial arms hold position under a short knock (issue 19's figure: a 15 N push for
    // 30 ms moves the tool less than 1 mm). Two arms on the same commanded path, holding and
    // then moving at 5 cm/s; one is pushed along each world axis in turn, and the largest
    // distance between the two tools is what the push moved it.
    for (moving, axis) in [(false, 0), (false, 1), (false, 2), (true, 1)] {
        let mut pushed = sim(&WorldSpec::ur5e_probe_over_table());
        let mut twin = sim(&WorldSpec::ur5e_probe_over_table());
        let velocity = if moving {
            Vector3::new(0.05, 0.0, 0.0)
        } else {
            Vector3::zeros()
        };
        for s in [&mut pushed, &mut twin] {
            s.command_tool_twist(velocity, Vector3::zeros());
        }
        let mut push = Vector3::zeros();
        push[axis] = 15.0;
        let mut worst_m = 0.0f64;
        for step in 0..600 {
            if (100..130).contains(&step) {
                pushed.apply_tool_force(push);
            }
            pushed.step();
            twin.step();
            let apart = (pushed.tool_pose().translation.vector
                - twin.tool_pose().translation.vector)
                .norm();
            worst_m = worst_m.max(apart);
        }
        println!(
            "push along axis {axis}, moving {moving}: the tool moved {:.3} mm",
            worst_m * 1e3
        );
        assert!(
            worst_m > 1e-5,
            "the push must act on the simulation at all (moved {worst_m} m)"
        );
        assert!(
            worst_m < 1e-3,
            "a 15 N, 30 ms push along axis {axis} (moving: {moving}) moved the tool {:.3} mm",
            worst_m * 1e3
        );
    }
}
