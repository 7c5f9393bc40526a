//! Every bundled arm loaded from a bundled scenario's world twice, with fixed links fused and
//! without, and compared as rapier and the simulator's readers hold them: the same moving mass,
//! centre and inertia, the same link, tool and sensor frames at random joints, the same bodies
//! for the recording, the same start-overlap verdict, the same wrench in a contact, and fewer
//! multibody links.
//!
//! Rapier computes in f32, so "the same" is to a few of its ulps, not to f64's: a fused body's
//! mass is one f32 sum, the unfused bodies' several.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Vector3};
use rapier3d::dynamics::RigidBodyHandle;

use crate::convert::{rot_to_na, vec_to_na};
use crate::{Sim, SimError, WorldSpec};

/// One bundled scenario per bundled arm (the probe, gripper and peg UR5e, the Panda, the
/// xArm7, the UR5 and the SO-100 with its mounted tool).
const SCENARIOS: [&str; 7] = [
    "paper-fig1/nominal.toml",
    "peg-in-hole/nominal.toml",
    "tilted-peg/hole-off.toml",
    "vendor-fig1/panda-nominal.toml",
    "vendor-fig1/xarm7-nominal.toml",
    "vendor-fig1/ur5-nominal.toml",
    "so100-fig1/nominal.toml",
];

/// Relative tolerance of a mass, a centre or an inertia summed from rapier's f32 values (seen:
/// 5e-9).
const F32_RELATIVE: f64 = f32::EPSILON as f64;
/// Relative tolerance of one body's inertia, which rapier keeps as f32 principal moments and
/// axes.
const INERTIA_RELATIVE: f64 = 1e-5;
/// Position tolerance of a frame: rapier's forward kinematics in f32 reaches a fused link
/// through its body's pose and an f64 offset, an unfused one through f32 fixed joints (seen:
/// 2e-7 m on the Panda and the UR5, 7e-8 m on the UR5e), m.
const POSITION_M: f64 = 1e-6;
/// Rotation tolerance, rad (seen: 1.6e-7 rad).
const ROTATION_RAD: f64 = 1e-6;

fn scenario_path(scenario: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(scenario)
}

/// The `[world]` of a bundled scenario, with `fuse_fixed_links` set, and the directory its
/// paths are relative to.
fn world(scenario: &str, fuse: bool) -> (WorldSpec, PathBuf) {
    let path = scenario_path(scenario);
    let text = std::fs::read_to_string(&path).expect("bundled scenario");
    let mut table: toml::Table = toml::from_str(&text).expect("scenario parses");
    let world = table.remove("world").expect("scenario has a world");
    let mut spec: WorldSpec = world.try_into().expect("world parses");
    spec.robot.fuse_fixed_links = fuse;
    let dir = path.parent().expect("scenario dir").to_path_buf();
    (spec, dir)
}

fn load(scenario: &str, fuse: bool) -> Sim {
    let (spec, dir) = world(scenario, fuse);
    Sim::new(&spec, &dir).unwrap_or_else(|e| panic!("{scenario} (fuse {fuse}) loads: {e}"))
}

/// Whether multibody link `id` is welded to the root: only joints without a degree of freedom
/// between them, so its mass never moves (a fused model puts it into the fixed root).
fn welded_to_root(sim: &Sim, id: usize) -> bool {
    let mb = sim.multibody();
    let mut id = id;
    while let Some(link) = mb.link(id) {
        let Some(parent) = link.parent_id() else {
            return true;
        };
        if link.joint.ndofs() > 0 {
            return false;
        }
        id = parent;
    }
    true
}

/// A body's mass, its centre of mass and its inertia about that centre, world frame, as rapier
/// holds them.
fn body_mass(sim: &Sim, body: RigidBodyHandle) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let rb = &sim.world.bodies[body];
    let local = &rb.mass_properties().local_mprops;
    let m = local.reconstruct_inertia_matrix();
    let in_body = Matrix3::from_fn(|r, c| f64::from(m.col(c)[r]));
    let rotation = rot_to_na(*rb.rotation()).to_rotation_matrix();
    (
        f64::from(rb.mass()),
        vec_to_na(rb.center_of_mass()),
        rotation.matrix() * in_body * rotation.matrix().transpose(),
    )
}

/// The total mass of `parts`, their centre of mass and their inertia about it (parallel axes).
fn combined(parts: &[(f64, Vector3<f64>, Matrix3<f64>)]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let mass: f64 = parts.iter().map(|(m, _, _)| m).sum();
    let centre = parts.iter().map(|(m, c, _)| c * *m).sum::<Vector3<f64>>() / mass;
    let inertia = parts
        .iter()
        .map(|(m, c, i)| {
            let d = c - centre;
            i + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m
        })
        .sum();
    (mass, centre, inertia)
}

/// The moving links' total mass, centre of mass and inertia about it (world frame).
fn moving_mass(sim: &Sim) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let mb = sim.multibody();
    let parts: Vec<_> = mb
        .links()
        .enumerate()
        .filter(|(id, link)| {
            sim.world.bodies[link.rigid_body_handle()].is_dynamic() && !welded_to_root(sim, *id)
        })
        .map(|(_, link)| body_mass(sim, link.rigid_body_handle()))
        .collect();
    combined(&parts)
}

fn pose_gap(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        a.rotation.angle_to(&b.rotation),
    )
}

#[test]
fn fusing_keeps_the_moving_mass_its_centre_and_its_inertia() {
    for scenario in SCENARIOS {
        let (m0, c0, i0) = moving_mass(&load(scenario, false));
        let (m1, c1, i1) = moving_mass(&load(scenario, true));
        println!("{scenario}: {m0} kg at {c0:?}; fused {m1} kg at {c1:?}");
        assert!(
            (m1 - m0).abs() <= F32_RELATIVE * m0,
            "{scenario}: {m1} kg, not {m0}"
        );
        // The centre relative to the arm's size (its distance from the origin, about a metre).
        assert!(
            (c1 - c0).norm() <= F32_RELATIVE * c0.norm().max(1.0),
            "{scenario}: centre {c1:?}, not {c0:?}"
        );
        assert!(
            (i1 - i0).norm() <= F32_RELATIVE * i0.norm(),
            "{scenario}: inertia {i1}, not {i0}"
        );
    }
}

#[test]
fn each_fused_body_is_the_rigid_body_its_links_made_unfused() {
    for scenario in SCENARIOS {
        let (unfused, fused) = (load(scenario, false), load(scenario, true));
        for link in fused.multibody().links() {
            let body = link.rigid_body_handle();
            if !fused.world.bodies[body].is_dynamic() {
                continue;
            }
            let on_it: Vec<&str> = fused
                .robot
                .link_bodies
                .iter()
                .filter(|l| l.frame.body == body)
                .map(|l| l.name.as_str())
                .collect();
            let parts: Vec<_> = unfused
                .robot
                .link_bodies
                .iter()
                .filter(|l| on_it.contains(&l.name.as_str()))
                .map(|l| body_mass(&unfused, l.frame.body))
                .collect();
            let (m0, c0, i0) = combined(&parts);
            let (m1, c1, i1) = body_mass(&fused, body);
            let what = format!("{scenario}: the body of {on_it:?}");
            println!(
                "{what}: {m0} kg, fused {m1} kg; inertia off by {:.1e}",
                (i1 - i0).norm() / i0.norm()
            );
            assert!(
                (m1 - m0).abs() <= F32_RELATIVE * m0,
                "{what}: {m1} kg, not {m0}"
            );
            assert!(
                (c1 - c0).norm() <= POSITION_M,
                "{what}: centre {c1:?}, not {c0:?}"
            );
            assert!(
                (i1 - i0).norm() <= INERTIA_RELATIVE * i0.norm(),
                "{what}: inertia {i1}, not {i0}"
            );
        }
    }
}

/// A seeded generator of joint values within `limits` (continuous joints within a turn).
fn random_joints(seed: &mut u64, limits: &[Option<[f64; 2]>]) -> Vec<f64> {
    limits
        .iter()
        .map(|limit| {
            *seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            #[allow(clippy::cast_precision_loss)]
            let u = (*seed >> 11) as f64 / (1u64 << 53) as f64;
            let [lower, upper] = limit.unwrap_or([-std::f64::consts::PI, std::f64::consts::PI]);
            lower + u * (upper - lower)
        })
        .collect()
}

#[test]
fn every_link_and_the_tool_and_sensor_stay_where_they_were_at_random_joints() {
    let mut seed = 18;
    for scenario in SCENARIOS {
        let limits = load(scenario, false).joint_limits();
        let mut compared = 0;
        let mut worst = (0.0f64, 0.0f64);
        for _ in 0..30 {
            let q = random_joints(&mut seed, &limits);
            let at = |fuse| {
                let (mut spec, dir) = world(scenario, fuse);
                spec.robot.initial_joints = crate::InitialJoints::Ordered(q.clone());
                Sim::new(&spec, &dir)
            };
            let (unfused, fused) = match (at(false), at(true)) {
                (Ok(u), Ok(f)) => (u, f),
                (Err(SimError::StartOverlap { .. }), Err(SimError::StartOverlap { .. })) => {
                    continue;
                }
                (u, f) => panic!(
                    "{scenario} at {q:?}: unfused {:?}, fused {:?}",
                    u.err().map(|e| e.to_string()),
                    f.err().map(|e| e.to_string())
                ),
            };
            compared += 1;
            let mut frames = vec![
                ("tool".to_string(), unfused.tool_pose(), fused.tool_pose()),
                ("sensor".into(), unfused.sensor_pose(), fused.sensor_pose()),
                (
                    "sensor_from_tool".into(),
                    unfused.sensor_from_tool(),
                    fused.sensor_from_tool(),
                ),
            ];
            assert_eq!(unfused.urdf_link_names(), fused.urdf_link_names());
            for link in unfused.urdf_link_names() {
                let pose = |sim: &Sim| sim.urdf_link_pose(&link).expect("a link of the URDF");
                frames.push((link.clone(), pose(&unfused), pose(&fused)));
            }
            for (what, a, b) in frames {
                let (dp, dr) = pose_gap(&a, &b);
                worst = (worst.0.max(dp), worst.1.max(dr));
                assert!(
                    dp <= POSITION_M && dr <= ROTATION_RAD,
                    "{scenario} at {q:?}: {what} moved {dp:.2e} m, {dr:.2e} rad"
                );
            }
        }
        println!(
            "{scenario}: {compared} configurations, at most {:.1e} m and {:.1e} rad apart",
            worst.0, worst.1
        );
        assert!(
            compared >= 3,
            "{scenario}: only {compared} configurations loaded"
        );
    }
}

#[test]
fn the_recording_draws_the_same_links_with_the_same_shapes_where_they_were() {
    for scenario in SCENARIOS {
        let (unfused, fused) = (load(scenario, false), load(scenario, true));
        let (a, b) = (unfused.bodies(), fused.bodies());
        let names = |bodies: &[crate::BodyGeometry]| -> Vec<String> {
            bodies.iter().map(|b| b.name.clone()).collect()
        };
        assert_eq!(names(&a), names(&b), "{scenario}");
        for (a, b) in a.iter().zip(&b) {
            assert_eq!(a.kind, b.kind, "{scenario}: {}", a.name);
            assert_eq!(a.shapes.len(), b.shapes.len(), "{scenario}: {}", a.name);
            for (sa, sb) in a.shapes.iter().zip(&b.shapes) {
                assert_eq!(sa.shape, sb.shape, "{scenario}: {}", a.name);
                let (dp, dr) = pose_gap(&sa.body_from_shape, &sb.body_from_shape);
                assert!(
                    dp <= POSITION_M && dr <= ROTATION_RAD,
                    "{scenario}: a shape of {} moved {dp:.2e} m, {dr:.2e} rad",
                    a.name
                );
            }
        }
        for ((name, a), (_, b)) in unfused.body_poses().iter().zip(&fused.body_poses()) {
            let (dp, dr) = pose_gap(a, b);
            assert!(
                dp <= POSITION_M && dr <= ROTATION_RAD,
                "{scenario}: {name} drawn {dp:.2e} m, {dr:.2e} rad away"
            );
        }
    }
}

#[test]
fn the_start_overlap_check_names_the_same_links_fused_or_not() {
    // The UR5e's forearm folded into its base: an overlap of links of the file either way.
    let at = |fuse| {
        let (mut spec, dir) = world("paper-fig1/nominal.toml", fuse);
        spec.robot.initial_joints = crate::InitialJoints::Ordered(vec![
            0.0,
            -1.68,
            3.1,
            -2.0608,
            -std::f64::consts::FRAC_PI_2,
            0.0,
        ]);
        Sim::new(&spec, &dir).map(|_| ()).map_err(|e| e.to_string())
    };
    let unfused = at(false).expect_err("the folded arm overlaps itself");
    assert_eq!(at(true).expect_err("and fused"), unfused);
}

#[test]
fn fusing_drops_the_links_on_fixed_joints_from_the_multibody() {
    let mut counts = Vec::new();
    for scenario in SCENARIOS {
        let links = |fuse| load(scenario, fuse).multibody().num_links();
        counts.push((scenario, links(false), links(true)));
    }
    println!("{counts:?}");
    assert_eq!(
        counts,
        [
            ("paper-fig1/nominal.toml", 9, 7),
            ("peg-in-hole/nominal.toml", 11, 9),
            ("tilted-peg/hole-off.toml", 9, 7),
            ("vendor-fig1/panda-nominal.toml", 11, 10),
            ("vendor-fig1/xarm7-nominal.toml", 8, 8),
            ("vendor-fig1/ur5-nominal.toml", 9, 7),
            ("so100-fig1/nominal.toml", 8, 7),
        ]
    );
}

#[test]
fn pressing_on_the_table_reads_the_same_wrench_fused_or_not() {
    let press = |fuse| {
        let mut sim = load("paper-fig1/nominal.toml", fuse);
        sim.command_tool_twist(Vector3::new(0.0, 0.0, -0.1), Vector3::zeros());
        let mut steps = 0;
        while sim.contacts().is_empty() {
            sim.step();
            steps += 1;
            assert!(steps < 5000, "the probe never reached the table");
        }
        // Keep pushing into it, then read the settled wrench.
        sim.command_tool_twist(Vector3::new(0.0, 0.0, -0.002), Vector3::zeros());
        for _ in 0..300 {
            sim.step();
        }
        let contacts: Vec<String> = sim.contacts().iter().map(|c| c.object.clone()).collect();
        (steps, sim.wrench(), contacts)
    };
    let (steps0, w0, c0) = press(false);
    let (steps1, w1, c1) = press(true);
    println!("unfused: contact after {steps0} steps, {w0:?}\nfused: after {steps1}, {w1:?}");
    assert_eq!(
        steps0, steps1,
        "the probe reached the table at another step"
    );
    assert_eq!(c0, c1);
    assert!(w0.force_world_n.norm() > 1.0, "not pressing: {w0:?}");
    let df = (w1.force_world_n - w0.force_world_n).norm();
    let dt = (w1.torque_world_nm - w0.torque_world_nm).norm();
    assert!(df < 1e-3 * w0.force_world_n.norm(), "force off by {df} N");
    // The torque about the sensor, of a force applied about 0.1 m below it.
    assert!(
        dt < 1e-4 * w0.force_world_n.norm(),
        "torque off by {dt} N·m"
    );
}

/// Rapier leaves out contacts between the bodies a joint joins, and a body never touches
/// itself: a fused link's colliders on its target's body therefore no longer touch the target's
/// links, nor the links joined to the target. This lists, for every arm, the pairs of links
/// (by their own names) that could touch unfused and cannot fused; fusion never lets a pair
/// touch that could not before.
#[test]
fn fusing_only_turns_off_contacts_of_a_fused_link_with_its_new_neighbours() {
    let mut lost = Vec::new();
    for scenario in SCENARIOS {
        let sim = load(scenario, true);
        let mb = sim.multibody();
        let mut joined = std::collections::HashSet::new();
        for link in mb.links() {
            if let Some(parent) = link.parent_id().and_then(|p| mb.link(p)) {
                joined.insert((link.rigid_body_handle(), parent.rigid_body_handle()));
                joined.insert((parent.rigid_body_handle(), link.rigid_body_handle()));
            }
        }
        let links = &sim.robot.link_bodies;
        for (i, a) in links.iter().enumerate() {
            for (j, b) in links.iter().enumerate().skip(i + 1) {
                if a.colliders.is_empty() || b.colliders.is_empty() {
                    continue;
                }
                let unfused = !sim.robot.link_neighbours.contains(&(i, j));
                let (body_a, body_b) = (a.frame.body, b.frame.body);
                let fused = body_a != body_b && !joined.contains(&(body_a, body_b));
                assert!(
                    unfused || !fused,
                    "{scenario}: {} and {} touch only fused",
                    a.name,
                    b.name
                );
                if unfused && !fused {
                    lost.push(format!(
                        "{} {}–{}",
                        &scenario[..scenario.find('/').unwrap_or(0)],
                        a.name,
                        b.name
                    ));
                }
            }
        }
    }
    assert_eq!(
        lost,
        [
            "paper-fig1 wrist_2_link–ft_sensor_body",
            "paper-fig1 wrist_2_link–probe",
            "paper-fig1 wrist_3_link–probe",
            "peg-in-hole wrist_2_link–ft_sensor_body",
            "peg-in-hole wrist_2_link–gripper_body",
            "peg-in-hole wrist_3_link–gripper_body",
            "peg-in-hole wrist_3_link–finger_left",
            "peg-in-hole wrist_3_link–finger_right",
            "peg-in-hole ft_sensor_body–finger_left",
            "peg-in-hole ft_sensor_body–finger_right",
            "tilted-peg wrist_2_link–ft_sensor_body",
            "tilted-peg wrist_2_link–peg",
            "tilted-peg wrist_3_link–peg",
            "vendor-fig1 panda_link6–panda_hand",
            "vendor-fig1 panda_link7–panda_leftfinger",
            "vendor-fig1 panda_link7–panda_rightfinger",
            "vendor-fig1 wrist_2_link–ee_link",
            "vendor-fig1 wrist_2_link–tool",
            "vendor-fig1 ee_link–tool",
            "so100-fig1 wrist–tool",
        ]
    );
}

#[test]
fn fusion_is_on_unless_the_scenario_turns_it_off() {
    let robot = |extra: &str| -> crate::RobotSpec {
        toml::from_str(&format!(
            "urdf = \"r.urdf\"\ntool_link = \"tcp\"\nsensor_link = \"ft\"\n{extra}"
        ))
        .expect("a robot table")
    };
    assert!(robot("").fuse_fixed_links);
    assert!(!robot("fuse_fixed_links = false").fuse_fixed_links);
    assert!(crate::RobotSpec::ur5e_probe().fuse_fixed_links);
}
