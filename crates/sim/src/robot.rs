//! The robot model: the URDF as a rapier multibody, its movable joints and link frames; what
//! can be read of it (joint state, tool and sensor poses, the tool Jacobian) is `robot/state.rs`.
//!
//! [`RobotModel::load`] turns the parsed URDF (`urdf.rs`) into bodies, colliders and one
//! multibody with a fixed root, places it at the spec's base pose and sets its initial joints.
//! Joint vectors everywhere follow [`Sim::joint_names`]: the URDF's revolute, continuous and
//! prismatic joints in file order.

mod state;

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

use nalgebra::Isometry3;
use rapier3d::dynamics::{
    CoefficientCombineRule, JointAxis, MultibodyJointHandle, RigidBodyBuilder, RigidBodyHandle,
};
use rapier3d::geometry::{ColliderBuilder, ColliderHandle};
use rapier3d::na::DVector;
use rapier3d::pipeline::PhysicsWorld;
use rapier3d_urdf::urdf_rs::JointType;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions};

use crate::convert::{f32_of, iso_from_xyz_rpy, pose_from_na, pose_to_na};
use crate::error::{SimError, invalid};
use crate::gripper::{self, Gripper};
use crate::spec::{DEFAULT_FRICTION, InitialJoints, ObjectSpec, WorldSpec};
use crate::{fuse, urdf};

/// Reflected rotor inertia added to every joint, kg·m² (or kg). Real geared joints have it, and
/// it keeps the light wrist links from dominating the stiffness of the solve.
pub const JOINT_ARMATURE: f64 = 0.05;
/// Velocity limit used when the URDF gives none, rad/s or m/s.
pub const DEFAULT_MAX_VELOCITY: f64 = 1.0;

/// A movable joint of the robot (revolute, continuous or prismatic).
#[derive(Debug, Clone)]
pub(crate) struct ActuatedJoint {
    pub(crate) name: String,
    pub(crate) link_id: usize,
    pub(crate) dof: usize,
    pub(crate) prismatic: bool,
    pub(crate) limits: Option<[f64; 2]>,
    /// rapier's joint has position limits (the URDF loader gave it `limits`): the servo update
    /// hands rapier their constraint only in the steps it can act in
    /// ([`crate::control`]'s `limit_can_act`).
    pub(crate) hard_limits: bool,
    pub(crate) max_velocity: f64,
    pub(crate) max_effort: f64,
    pub(crate) child_body: RigidBodyHandle,
    /// The joint frame in the child body's frame; its x axis is the joint axis.
    pub(crate) frame_in_child: Isometry3<f64>,
    pub(crate) on_tool_chain: bool,
    /// A joint of the gripper (`gripper.rs`): a prismatic finger, or a revolute jaw and its
    /// mimic followers. The gripper command drives it, not the arm's.
    pub(crate) is_finger: bool,
    /// The URDF's `<mimic>`: this joint follows another (`q = leader × multiplier + offset`).
    pub(crate) mimic: Option<Mimic>,
    pub(crate) target_pos: f64,
    pub(crate) target_vel: f64,
}

impl ActuatedJoint {
    pub(crate) fn axis(&self) -> JointAxis {
        Self::axis_of(self.prismatic)
    }

    /// The axis rapier's joint moves along: x, linear for a prismatic joint, angular otherwise.
    fn axis_of(prismatic: bool) -> JointAxis {
        if prismatic {
            JointAxis::LinX
        } else {
            JointAxis::AngX
        }
    }

    /// Whether the joint moves the tool in the arm's solve: on the chain to the tool, not a
    /// finger, not a `<mimic>` follower.
    pub(crate) fn moves_tool(&self) -> bool {
        self.on_tool_chain && !self.is_finger && self.mimic.is_none()
    }

    pub(crate) fn coord_index(&self) -> usize {
        if self.prismatic { 0 } else { 3 }
    }
}

/// A `<mimic joint="…" multiplier="…" offset="…">`, resolved to the leader's index.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Mimic {
    /// The followed joint, an index into the robot's movable joints.
    pub(crate) leader: usize,
    pub(crate) multiplier: f64,
    pub(crate) offset: f64,
}

impl Mimic {
    pub(crate) fn of(&self, leader_value: f64) -> f64 {
        leader_value * self.multiplier + self.offset
    }
}

/// Where a URDF link's frame is: a rapier body and the link's pose in that body's frame.
#[derive(Debug, Clone)]
pub(crate) struct LinkFrame {
    pub(crate) body: RigidBodyHandle,
    pub(crate) body_from_link: Isometry3<f64>,
}

/// A link of the URDF as written that has a body there: where it is and its colliders.
#[derive(Debug, Clone)]
pub(crate) struct LinkBody {
    pub(crate) name: String,
    pub(crate) frame: LinkFrame,
    pub(crate) colliders: Vec<ColliderHandle>,
}

/// The robot as the simulator holds it.
#[derive(Debug)]
pub(crate) struct RobotModel {
    pub(crate) urdf_path: PathBuf,
    pub(crate) joint_handle: MultibodyJointHandle,
    pub(crate) joints: Vec<ActuatedJoint>,
    /// Every link the converter makes a body of in the URDF as written (it has collision,
    /// visual or inertia), in URDF order, with its colliders: with fused fixed links several
    /// share a rapier body, each at its own frame on it.
    pub(crate) link_bodies: Vec<LinkBody>,
    /// The pairs of [`RobotModel::link_bodies`] indices joined by a joint in the URDF as
    /// written, both ways round: the neighbours the start-overlap check leaves alone.
    pub(crate) link_neighbours: HashSet<(usize, usize)>,
    /// Every URDF link's frame, frame-only links included, in URDF order.
    pub(crate) link_frames: Vec<(String, LinkFrame)>,
    pub(crate) tool: LinkFrame,
    pub(crate) sensor: LinkFrame,
    /// The URDF's transform from the sensor frame to the tool frame, when only fixed joints lie
    /// between them.
    pub(crate) sensor_from_tool: Option<Isometry3<f64>>,
    /// Colliders on the tool side of the sensor, in a fixed order.
    pub(crate) tool_colliders: Vec<ColliderHandle>,
    pub(crate) robot_bodies: Vec<RigidBodyHandle>,
    /// The gripper found beyond the sensor (`gripper.rs`), if any.
    pub(crate) gripper: Option<Gripper>,
}

impl RobotModel {
    /// Loads the URDF into `world` as a multibody and gathers everything the Sim needs about
    /// it; names every collider in `collider_names` after its link.
    pub(crate) fn load(
        world: &mut PhysicsWorld,
        spec: &WorldSpec,
        base_dir: &Path,
        collider_names: &mut crate::sim::ColliderNames,
    ) -> Result<RobotModel, SimError> {
        let rs = &spec.robot;
        let resolved = urdf::load(
            &rs.urdf,
            base_dir,
            &rs.package_paths,
            rs.collision,
            rs.tool.as_ref(),
        )?;
        let path = resolved.path.clone();
        let robot = &resolved.robot;
        for (name, role) in [(&rs.tool_link, "tool"), (&rs.sensor_link, "sensor")] {
            if !robot.links.iter().any(|l| &l.name == name) {
                return Err(SimError::UnknownLink {
                    path: path.clone(),
                    link_name: name.clone(),
                    role,
                });
            }
        }
        let tool_chain = urdf::chain_to(robot, &rs.tool_link);
        if !tool_chain.contains(&rs.sensor_link) {
            return Err(SimError::SensorNotOnToolChain {
                path,
                sensor_link: rs.sensor_link.clone(),
                tool_link: rs.tool_link.clone(),
            });
        }
        let beyond_sensor = urdf::subtree(robot, &rs.sensor_link);
        let zero_frames = urdf::zero_config_frames(robot);
        let clusters = urdf::fixed_clusters(robot);

        let base_pose = iso_from_xyz_rpy(rs.base_position, rs.base_rpy);
        let options = UrdfLoaderOptions {
            make_roots_fixed: true,
            mesh_converter: Some(rs.collision.converter()),
            shift: pose_from_na(&base_pose),
            collider_blueprint: ColliderBuilder::default()
                .density(0.0)
                .friction(f32_of(DEFAULT_FRICTION))
                .friction_combine_rule(CoefficientCombineRule::Min)
                .active_hooks(crate::speculative::HOOKS),
            rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
            ..UrdfLoaderOptions::default()
        };
        let fuse::Converted {
            robot: mut urdf_robot,
            collider_owners,
            own_links,
            own_neighbours,
        } = fuse::convert(robot, options, rs.fuse_fixed_links, &zero_frames);
        let link_names: Vec<String> = urdf_robot
            .links
            .iter()
            .map(|l| robot.links[l.urdf_link_index].name.clone())
            .collect();
        // Every body where the URDF puts its link with all joints at zero. The converter
        // places bodies by walking its joints from the roots, but when it squeezes away an
        // empty root link (`base`, `world`) it drops that link's fixed joint too, and its
        // child then stands at the base pose, not at the joint's origin: the Kinova's
        // `base` → `j2s6s200_link_base` joint turns a quarter turn about z, and without this
        // every link of that arm was a quarter turn about the base off (its end effector
        // 0.2–0.4 m away from where the URDF puts it). The joints' own frames are relative,
        // so only these start poses needed fixing.
        for (link, name) in urdf_robot.links.iter_mut().zip(&link_names) {
            if let Some(zero) = zero_frames.get(name) {
                link.body
                    .set_position(pose_from_na(&(base_pose * zero)), false);
            }
        }
        let joint_sources: Vec<usize> = urdf_robot
            .joints
            .iter()
            .map(|j| j.source_urdf_joint_index())
            .collect();
        let handles = urdf_robot.insert_using_multibody_joints(
            &mut world.bodies,
            &mut world.colliders,
            &mut world.multibody_joints,
            UrdfMultibodyOptions::empty(),
        );

        let body_of: BTreeMap<&str, RigidBodyHandle> = link_names
            .iter()
            .map(String::as_str)
            .zip(handles.links.iter().map(|l| l.body))
            .collect();
        let frame_of = |link: &str| -> Option<LinkFrame> {
            if let Some(body) = body_of.get(link) {
                return Some(LinkFrame {
                    body: *body,
                    body_from_link: Isometry3::identity(),
                });
            }
            // A frame-only link merged away: place it relative to a body welded to it.
            let cluster = clusters.get(link)?;
            let (anchor, body) = body_of
                .iter()
                .find(|(name, _)| clusters.get(**name) == Some(cluster))?;
            let body_from_link = zero_frames.get(*anchor)?.inverse() * zero_frames.get(link)?;
            Some(LinkFrame {
                body: *body,
                body_from_link,
            })
        };
        let missing = |link: &str, role: &'static str| SimError::UnknownLink {
            path: path.clone(),
            link_name: format!("{link} (frame-only link with no body to attach to)"),
            role,
        };
        let link_frames: Vec<(String, LinkFrame)> = robot
            .links
            .iter()
            .filter_map(|l| Some((l.name.clone(), frame_of(&l.name)?)))
            .collect();
        let tool = frame_of(&rs.tool_link).ok_or_else(|| missing(&rs.tool_link, "tool"))?;
        let sensor = frame_of(&rs.sensor_link).ok_or_else(|| missing(&rs.sensor_link, "sensor"))?;
        let sensor_from_tool = (clusters.get(&rs.sensor_link) == clusters.get(&rs.tool_link))
            .then(|| {
                Some(zero_frames.get(&rs.sensor_link)?.inverse() * zero_frames.get(&rs.tool_link)?)
            })
            .flatten();

        let mut tool_colliders = Vec::new();
        let mut colliders_of: BTreeMap<&str, Vec<ColliderHandle>> = BTreeMap::new();
        for (link, owners) in handles.links.iter().zip(&collider_owners) {
            for (co, owner) in link.colliders.iter().zip(owners) {
                collider_names.insert(co.handle, owner.clone());
                colliders_of.entry(owner).or_default().push(co.handle);
                if beyond_sensor.contains(owner) {
                    tool_colliders.push(co.handle);
                }
            }
        }
        let mut link_bodies = Vec::new();
        for name in &own_links {
            let frame = frame_of(name).ok_or_else(|| missing(name, "link"))?;
            link_bodies.push(LinkBody {
                name: name.clone(),
                frame,
                colliders: colliders_of.remove(name.as_str()).unwrap_or_default(),
            });
        }

        let mut joint_handle = None;
        let mut joints = Vec::new();
        for (urdf_index, joint) in robot.joints.iter().enumerate() {
            let prismatic = match joint.joint_type {
                JointType::Revolute | JointType::Continuous => false,
                JointType::Prismatic => true,
                _ => continue,
            };
            let Some(k) = joint_sources.iter().position(|s| *s == urdf_index) else {
                continue;
            };
            let Some(handle) = handles.joints[k].joint else {
                continue;
            };
            let Some((mb, link_id)) = world.multibody_joints.get(handle) else {
                continue;
            };
            let Some(link) = mb.link(link_id) else {
                continue;
            };
            joint_handle.get_or_insert(handle);
            let axis = ActuatedJoint::axis_of(prismatic);
            let hard_limits = link.joint.data.limit_axes.contains(axis.into());
            let limit = &joint.limit;
            let limits = (joint.joint_type != JointType::Continuous && limit.upper > limit.lower)
                .then_some([limit.lower, limit.upper]);
            joints.push(ActuatedJoint {
                name: joint.name.clone(),
                link_id,
                dof: link.assembly_id(),
                prismatic,
                limits,
                hard_limits,
                max_velocity: if limit.velocity > 0.0 {
                    limit.velocity
                } else {
                    DEFAULT_MAX_VELOCITY
                },
                max_effort: if limit.effort > 0.0 {
                    limit.effort
                } else {
                    f64::from(f32::MAX)
                },
                child_body: handles.joints[k].link2,
                frame_in_child: pose_to_na(&link.joint.data.local_frame2),
                on_tool_chain: tool_chain.contains(&joint.child.link),
                is_finger: false,
                mimic: None,
                target_pos: 0.0,
                target_vel: 0.0,
            });
        }
        let joint_handle =
            joint_handle.ok_or_else(|| invalid("robot.urdf", "the robot has no movable joint"))?;
        resolve_mimics(&path, robot, &mut joints)?;
        let gripper = gripper::find(
            robot,
            &mut joints,
            &beyond_sensor,
            &zero_frames,
            &rs.tool_link,
        );

        let initial = initial_positions(&rs.initial_joints, &joints, &path)?;
        let mut initial = initial_within_limits(&path, &joints, initial)?;
        for (i, joint) in joints.iter().enumerate() {
            if let Some(m) = joint.mimic {
                initial[i] = m.of(initial[m.leader]);
            }
        }
        set_initial_configuration(world, joint_handle, &mut joints, &initial)?;

        let robot_bodies: Vec<RigidBodyHandle> = handles.links.iter().map(|l| l.body).collect();
        Ok(RobotModel {
            urdf_path: path,
            joint_handle,
            joints,
            link_bodies,
            link_neighbours: own_neighbours,
            link_frames,
            tool,
            sensor,
            sensor_from_tool,
            tool_colliders,
            robot_bodies,
            gripper,
        })
    }
}

/// Reads every `<mimic>` of the URDF into the joint that carries it. A mimic of a joint that
/// is not movable, or of a joint that itself mimics another, is refused: rapier has no such
/// constraint, and the servo that makes a follower obey takes its target from a free joint.
fn resolve_mimics(
    path: &Path,
    robot: &rapier3d_urdf::urdf_rs::Robot,
    joints: &mut [ActuatedJoint],
) -> Result<(), SimError> {
    for joint in &robot.joints {
        let Some(mimic) = &joint.mimic else {
            continue;
        };
        let Some(follower) = joints.iter().position(|j| j.name == joint.name) else {
            continue;
        };
        let element = format!("joint `{}`", joint.name);
        let refuse = |message: String| SimError::UrdfInvalid {
            path: path.to_path_buf(),
            element: element.clone(),
            message,
        };
        let Some(leader) = joints.iter().position(|j| j.name == mimic.joint) else {
            return Err(refuse(format!(
                "mimics `{}`, which is not a movable joint of the robot",
                mimic.joint
            )));
        };
        let multiplier = mimic.multiplier.unwrap_or(1.0);
        let offset = mimic.offset.unwrap_or(0.0);
        if leader == follower || !multiplier.is_finite() || !offset.is_finite() {
            return Err(refuse(format!(
                "has an impossible mimic (joint `{}`, multiplier {multiplier}, offset {offset})",
                mimic.joint
            )));
        }
        joints[follower].mimic = Some(Mimic {
            leader,
            multiplier,
            offset,
        });
    }
    for joint in joints.iter() {
        if let Some(m) = joint.mimic
            && joints[m.leader].mimic.is_some()
        {
            return Err(SimError::UrdfInvalid {
                path: path.to_path_buf(),
                element: format!("joint `{}`", joint.name),
                message: format!(
                    "mimics `{}`, which itself mimics another joint; mimic a free joint",
                    joints[m.leader].name
                ),
            });
        }
    }
    Ok(())
}

/// The initial joint positions the spec asks for, in `joints` order (zero where not named).
fn initial_positions(
    initial: &InitialJoints,
    joints: &[ActuatedJoint],
    path: &Path,
) -> Result<Vec<f64>, SimError> {
    let q = match initial {
        InitialJoints::Ordered(v) if v.is_empty() => vec![0.0; joints.len()],
        InitialJoints::Ordered(v) if v.len() == joints.len() => v.clone(),
        InitialJoints::Ordered(v) => {
            return Err(SimError::JointCount {
                what: "robot.initial_joints",
                expected: joints.len(),
                given: v.len(),
            });
        }
        InitialJoints::Named(map) => {
            let mut q = vec![0.0; joints.len()];
            for (name, value) in map {
                let i = joints.iter().position(|j| &j.name == name).ok_or_else(|| {
                    SimError::UnknownJoint {
                        path: path.to_path_buf(),
                        joint_name: name.clone(),
                    }
                })?;
                q[i] = *value;
            }
            q
        }
    };
    Ok(q)
}

/// The start configuration against the URDF: a value beyond a joint's limits is refused (rapier
/// would start the servo from it and fail); a joint without limits (`continuous`) takes any
/// angle, beyond half a turn modulo a turn (the same pose, in range of rapier's `f32`); a
/// prismatic joint without limits stays within the world's extent.
fn initial_within_limits(
    path: &Path,
    joints: &[ActuatedJoint],
    mut initial: Vec<f64>,
) -> Result<Vec<f64>, SimError> {
    use std::f64::consts::{PI, TAU};
    for (i, (joint, q)) in joints.iter().zip(&mut initial).enumerate() {
        let unit = if joint.prismatic { "m" } else { "rad" };
        let [lower, upper] = match joint.limits {
            Some(limits) => limits,
            None if !joint.prismatic => {
                if !(-PI..=PI).contains(q) {
                    *q = (*q + PI).rem_euclid(TAU) - PI;
                }
                continue;
            }
            None => [ObjectSpec::POSITION_M.min, ObjectSpec::POSITION_M.max],
        };
        if !(lower..=upper).contains(q) {
            return Err(SimError::JointOutOfLimits {
                path: path.to_path_buf(),
                joint_name: joint.name.clone(),
                index: i,
                value: *q,
                lower,
                upper,
                unit,
            });
        }
    }
    Ok(initial)
}

/// Numbers the joints' DOFs of the (now fixed-root) multibody, gives every joint its armature
/// and moves the arm to `initial`, servo targets included.
fn set_initial_configuration(
    world: &mut PhysicsWorld,
    joint_handle: MultibodyJointHandle,
    joints: &mut [ActuatedJoint],
    initial: &[f64],
) -> Result<(), SimError> {
    let Some((mb, _)) = world.multibody_joints.get_mut(joint_handle) else {
        return Err(invalid(
            "robot.urdf",
            "the robot's joints did not form a multibody",
        ));
    };
    // The root was inserted as a free body and is fixed now: this drops its six free DOFs and
    // renumbers the joints' DOFs, so read them only afterwards.
    mb.forward_kinematics(&world.bodies, true);
    for joint in joints.iter_mut() {
        joint.dof = mb
            .link(joint.link_id)
            .map_or(joint.dof, |l| l.assembly_id());
    }
    let mut displacement = DVector::zeros(mb.ndofs());
    for (joint, q) in joints.iter_mut().zip(initial) {
        displacement[joint.dof] = f32_of(*q);
        joint.target_pos = *q;
    }
    for j in joints.iter() {
        mb.armature_mut()[j.dof] = f32_of(JOINT_ARMATURE);
    }
    mb.apply_displacements(displacement.as_slice());
    mb.forward_kinematics(&world.bodies, true);
    mb.update_rigid_bodies(&mut world.bodies, true);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::set_initial_configuration;
    use crate::{Sim, SimError, WorldSpec};
    use std::path::Path;

    /// The issue's `initial_joints = [0.0, -1.68, -1e308, …]`, with the range check of
    /// `initial_within_limits` bypassed: the configuration is set the way loading sets it.
    /// At four substeps per step, with every joint's limit constraint built as rapier builds
    /// them by itself, rapier panics in the first (its motors clamp their target velocities to
    /// bounds that have become non-numbers); at the default one substep it turns the state into
    /// non-numbers instead, which a run reports as a divergence. (The servo update leaves out
    /// the limit constraints that cannot act, `control::servo::limit_can_act`, and with them
    /// that clamp: then rapier does not panic here either.)
    fn arm_started_at_minus_1e308() -> Sim {
        let mut sim = arm_started_at_minus_1e308_with(Some(4));
        sim.control.every_limit_constraint = true;
        sim
    }

    fn arm_started_at_minus_1e308_with(substeps: Option<usize>) -> Sim {
        let mut spec = WorldSpec::ur5e_probe_over_table();
        spec.solver_iterations = substeps;
        let mut sim = Sim::new(&spec, Path::new(".")).expect("the bundled world loads");
        let mut q = sim.joint_positions();
        q[2] = -1e308;
        let handle = sim.robot.joint_handle;
        set_initial_configuration(&mut sim.world, handle, &mut sim.robot.joints, &q)
            .expect("the multibody is there");
        sim
    }

    #[test]
    fn the_absurd_start_still_panics_rapier_unguarded() {
        // The regression case is real: without the guard, rapier's first step panics.
        let mut sim = arm_started_at_minus_1e308();
        let stepped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| sim.step()));
        assert!(stepped.is_err(), "rapier no longer panics on this input");
    }

    #[test]
    fn at_the_default_substeps_the_absurd_start_breaks_the_state_without_a_panic() {
        // What reaches the next steps is not a number: the servo update must pass it on
        // (a run's divergence check ends the run), not panic on it.
        let mut sim = arm_started_at_minus_1e308_with(None);
        for _ in 0..5 {
            let _ = sim.try_step();
        }
        assert!(
            sim.joint_positions().iter().any(|q| !q.is_finite()),
            "the state stayed finite: {:?}",
            sim.joint_positions()
        );
    }

    #[test]
    fn a_panic_inside_rapier_is_an_error_of_the_step_and_the_world_stops() {
        let mut sim = arm_started_at_minus_1e308();
        let err = sim.try_step().expect_err("rapier panics on the first step");
        let SimError::PhysicsPanic { tick, message, .. } = &err else {
            panic!("not a physics panic: {err}");
        };
        assert_eq!(*tick, 1);
        assert!(message.contains(" (at "), "no source place: {message}");
        assert!(
            err.to_string()
                .starts_with("the physics engine failed at tick 1")
        );
        // The world is lost: no further step, the same error again, time stands still.
        assert_eq!(sim.tick(), 0);
        let again = sim.try_step().expect_err("still failed");
        assert_eq!(again.to_string(), err.to_string());
        assert_eq!(sim.tick(), 0);
    }

    #[test]
    fn the_jacobian_written_into_a_kept_matrix_is_the_fresh_one() {
        // The servo update keeps one matrix from tick to tick: what the last tick (or a matrix
        // of another shape) left in it must not leak into this tick's Jacobian.
        let spec = WorldSpec::ur5e_probe_over_table();
        let mut sim = Sim::new(&spec, Path::new(".")).expect("the bundled world loads");
        let mut kept = nalgebra::DMatrix::from_element(3, 9, 7.0);
        for posture in [
            [0.0, -1.68, 2.17, -2.06, -1.57, 0.0],
            [0.4, -1.2, 1.6, -1.9, -1.2, 0.8],
        ] {
            let handle = sim.robot.joint_handle;
            set_initial_configuration(&mut sim.world, handle, &mut sim.robot.joints, &posture)
                .expect("the multibody is there");
            sim.refresh_queries();
            let pose = sim.tool_pose();
            sim.tool_jacobian_into(&pose, &mut kept);
            let fresh = sim.tool_jacobian_at(&pose);
            assert_eq!(kept.shape(), (6, 6));
            assert_eq!(kept, fresh);
            assert!(fresh.norm() > 0.1, "a real Jacobian, not zeros: {fresh}");
        }
    }
}
