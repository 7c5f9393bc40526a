//! The simulator: a rapier world holding one URDF robot and named objects.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, Isometry3, Vector3, Vector6};
use rapier3d::dynamics::{
    CoefficientCombineRule, JointAxis, Multibody, MultibodyJointHandle, RigidBodyBuilder,
    RigidBodyHandle,
};
use rapier3d::geometry::{ColliderBuilder, ColliderHandle, SharedShape};
use rapier3d::na::DVector;
use rapier3d::parry::query::{self, ShapeCastOptions};
use rapier3d::pipeline::PhysicsWorld;
use rapier3d_urdf::urdf_rs::JointType;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};

use crate::convert::{iso_from_xyz_rpy, pose_from_na, pose_to_na, vec_from_na, vec_to_na};
use crate::error::SimError;
use crate::geometry::{BodyGeometry, BodyKind, describe};
use crate::kinematics::{
    damped_least_squares, integrate_twist, pose_error, saturate_joint_velocities,
};
use crate::sensing::{FingerContact, SensorModel, ToolContact, Wrench};
use crate::spec::{
    DEFAULT_FRICTION, DEFAULT_SOLVER_ITERATIONS, InitialJoints, ObjectSpec, ShapeSpec, WorldSpec,
};
use crate::urdf;

/// Natural frequency of the joint position servos, Hz. Rapier's multibody motors are implicit
/// (solved inside the velocity solver), so they can be stiffer than an explicit PD at 1 kHz
/// would tolerate; 20 Hz holds the arm under its own weight with no gravity compensation
/// (test `arm_holds_its_configuration_under_gravity_with_its_motors`) while contact forces stay
/// steady (test `admittance_slide_keeps_the_normal_force_and_friction_opposes_the_motion`).
pub const SERVO_FREQUENCY_HZ: f64 = 20.0;
/// Natural frequency of contacts between two dynamic bodies (fingers and a grasped peg), Hz.
pub const DYNAMIC_CONTACT_FREQUENCY_HZ: f64 = 120.0;
/// Damping ratio of the joint servos: critically damped, so a stop does not ring.
pub const SERVO_DAMPING_RATIO: f64 = 1.0;
/// Reflected rotor inertia added to every joint, kg·m² (or kg). Real geared joints have it, and
/// it keeps the light wrist links from dominating the stiffness of the solve.
pub const JOINT_ARMATURE: f64 = 0.05;
/// How far a joint's servo target may run ahead of the joint, rad or m. Bounds the force a
/// blocked joint builds up (no wind-up when pushing on a table) to the effort limit anyway.
pub const MAX_SERVO_LEAD: f64 = 0.05;
/// Gain of the Cartesian pose loop closed around the twist command, 1/s. It removes the drift
/// of integrating joint velocities, so a commanded line stays a line.
pub const CARTESIAN_GAIN_PER_S: f64 = 20.0;
/// Largest pose error the Cartesian loop keeps (m, rad); beyond it the reference is pulled
/// back towards the tool, so a blocked tool does not accumulate an ever larger push.
pub const MAX_CARTESIAN_ERROR: (f64, f64) = (0.01, 0.05);
/// Joints stop moving towards a position limit closer than this, rad or m.
pub const LIMIT_MARGIN: f64 = 0.01;
/// Velocity limit used when the URDF gives none, rad/s or m/s.
pub const DEFAULT_MAX_VELOCITY: f64 = 1.0;

/// A movable joint of the robot (revolute, continuous or prismatic).
#[derive(Debug, Clone)]
struct ActuatedJoint {
    name: String,
    link_id: usize,
    dof: usize,
    prismatic: bool,
    limits: Option<[f64; 2]>,
    max_velocity: f64,
    max_effort: f64,
    child_body: RigidBodyHandle,
    /// The joint frame in the child body's frame; its x axis is the joint axis.
    frame_in_child: Isometry3<f64>,
    on_tool_chain: bool,
    is_finger: bool,
    target_pos: f64,
    target_vel: f64,
}

impl ActuatedJoint {
    fn axis(&self) -> JointAxis {
        if self.prismatic {
            JointAxis::LinX
        } else {
            JointAxis::AngX
        }
    }

    fn coord_index(&self) -> usize {
        if self.prismatic { 0 } else { 3 }
    }
}

/// Where a URDF link's frame is: a rapier body and the link's pose in that body's frame.
#[derive(Debug, Clone)]
struct LinkFrame {
    body: RigidBodyHandle,
    body_from_link: Isometry3<f64>,
}

#[derive(Debug)]
struct RobotModel {
    urdf_path: PathBuf,
    joint_handle: MultibodyJointHandle,
    joints: Vec<ActuatedJoint>,
    /// Every link with a rapier body, by URDF name, in URDF order.
    link_bodies: Vec<(String, RigidBodyHandle)>,
    tool: LinkFrame,
    sensor: LinkFrame,
    /// Colliders on the tool side of the sensor, in a fixed order.
    tool_colliders: Vec<ColliderHandle>,
    tool_collider_set: HashSet<ColliderHandle>,
    robot_bodies: Vec<RigidBodyHandle>,
}

#[derive(Debug)]
struct ObjectEntry {
    spec: ObjectSpec,
    body: RigidBodyHandle,
    collider: ColliderHandle,
}

#[derive(Debug, Clone)]
enum Command {
    JointVelocity(Vec<f64>),
    ToolTwist {
        linear_mps: Vector3<f64>,
        angular_radps: Vector3<f64>,
        reference: Isometry3<f64>,
    },
}

/// A simulated robot arm in a world of named objects. See the crate docs for an example.
pub struct Sim {
    world: PhysicsWorld,
    dt_secs: f64,
    tick: u64,
    robot: RobotModel,
    objects: BTreeMap<String, ObjectEntry>,
    collider_names: HashMap<ColliderHandle, String>,
    sensor: SensorModel,
    command: Command,
    gripper_command: Option<(f64, f64)>,
    tool_force_world_n: Vector3<f64>,
    gravity_compensation: bool,
    wrench: Wrench,
    contacts: Vec<ToolContact>,
    finger_contacts: Vec<FingerContact>,
}

impl std::fmt::Debug for Sim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sim")
            .field("tick", &self.tick)
            .field("dt_secs", &self.dt_secs)
            .field("urdf", &self.robot.urdf_path)
            .field("objects", &self.objects.keys().collect::<Vec<_>>())
            .finish_non_exhaustive()
    }
}

fn invalid(field: impl Into<String>, message: impl Into<String>) -> SimError {
    SimError::InvalidSpec {
        field: field.into(),
        message: message.into(),
    }
}

#[allow(clippy::cast_possible_truncation)]
fn f32_of(x: f64) -> f32 {
    x as f32
}

impl Sim {
    /// Builds the world: loads the robot's URDF (relative paths against `base_dir`), places it,
    /// sets its initial joints, and adds the objects.
    pub fn new(spec: &WorldSpec, base_dir: &Path) -> Result<Sim, SimError> {
        // Every number within its bounds before rapier sees any (a scenario loader reports
        // them all, with their places, before it gets here).
        if let Some(p) = spec.check().into_iter().next() {
            return Err(invalid(p.path.join("."), p.message));
        }
        let iterations = spec.solver_iterations.unwrap_or(DEFAULT_SOLVER_ITERATIONS);
        let mut world = PhysicsWorld::new();
        world.gravity = vec_from_na(&Vector3::from(spec.gravity));
        world.integration_parameters.dt = f32_of(spec.dt_secs);
        world.integration_parameters.num_solver_iterations = iterations;
        // Rapier's contact springs scale with the bodies' masses; between two light dynamic
        // bodies (a 50 g finger and a 100 g peg) its default 30 Hz lets a 20 N grasp sink 5 mm
        // into the peg. 120 Hz keeps it under 0.5 mm; contacts with fixed bodies keep rapier's
        // stiffer default.
        world
            .integration_parameters
            .contact_softness
            .natural_frequency = f32_of(DYNAMIC_CONTACT_FREQUENCY_HZ);

        // Rapier recycles a contact pair's points while the pair's relative pose has moved less
        // than 5 cm (at a length unit of 1 m) since its last full update: a quasi-static game
        // speed-up that leaves contacts stale by centimetres. A peg sliding into a hole with
        // 0.5 mm of clearance then stops on the points it had with the rim before it entered.
        world.integration_parameters.contact_recycling = false;
        let mut collider_names = HashMap::new();
        let robot = load_robot(&mut world, spec, base_dir, &mut collider_names)?;
        let mut sim = Sim {
            world,
            dt_secs: spec.dt_secs,
            tick: 0,
            robot,
            objects: BTreeMap::new(),
            collider_names,
            sensor: SensorModel::new(&spec.sensor, spec.dt_secs),
            command: Command::JointVelocity(Vec::new()),
            gripper_command: None,
            tool_force_world_n: Vector3::zeros(),
            gravity_compensation: true,
            wrench: Wrench::default(),
            contacts: Vec::new(),
            finger_contacts: Vec::new(),
        };
        sim.command = Command::JointVelocity(vec![0.0; sim.robot.joints.len()]);
        sim.set_gravity_compensation(true);
        for object in &spec.objects {
            sim.add_object(object)?;
        }
        sim.refresh_queries();
        Ok(sim)
    }

    // ----- time -----

    /// Advances the world by one fixed step, then updates every sensor reading.
    pub fn step(&mut self) {
        self.begin_step();
        self.world.step();
        self.finish_step();
    }

    /// The part of [`Sim::step`] before rapier's step: the servo update and the tool force.
    ///
    /// Only for benchmarks that time rapier's step inside a real tick: `begin_step`,
    /// [`Sim::step_physics_only`], [`Sim::finish_step`] is exactly [`Sim::step`].
    #[doc(hidden)]
    pub fn begin_step(&mut self) {
        self.apply_commands();
        let force = self.tool_force_world_n;
        if force != Vector3::zeros() {
            let point = self.tool_pose().translation.vector;
            if let Some(rb) = self.world.bodies.get_mut(self.robot.tool.body) {
                rb.add_force_at_point(vec_from_na(&force), vec_from_na(&point), true);
            }
        }
    }

    /// The part of [`Sim::step`] after rapier's step: the tick and every sensor reading.
    /// See [`Sim::begin_step`].
    #[doc(hidden)]
    pub fn finish_step(&mut self) {
        if let Some(rb) = self.world.bodies.get_mut(self.robot.tool.body) {
            rb.reset_forces(false);
        }
        self.tick += 1;
        let force = self.tool_force_world_n;
        self.update_sensors(force);
        self.tool_force_world_n = Vector3::zeros();
    }

    /// Advances the physics alone by one step: no servo update, no sensing, no tick.
    ///
    /// Only for measuring what [`Sim::step`]'s control and sensing cost on top of rapier
    /// (`benches/step.rs`); a simulation driven this way has stale readings.
    #[doc(hidden)]
    pub fn step_physics_only(&mut self) {
        self.world.step();
    }

    /// Steps taken since construction.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Simulated time, `tick × dt`, s.
    #[allow(clippy::cast_precision_loss)]
    pub fn time_secs(&self) -> f64 {
        self.tick as f64 * self.dt_secs
    }

    /// The fixed step, s.
    pub fn dt_secs(&self) -> f64 {
        self.dt_secs
    }

    // ----- commands -----

    /// Moves the tool with a world-frame twist about the tool point, held until the next
    /// command. Damped least squares turns it into joint velocities (saturated to the joint
    /// limits); a pose loop around it keeps the tool on the commanded path.
    pub fn command_tool_twist(
        &mut self,
        linear_mps_world: Vector3<f64>,
        angular_radps_world: Vector3<f64>,
    ) {
        let reference = match &self.command {
            Command::ToolTwist { reference, .. } => *reference,
            Command::JointVelocity(_) => self.tool_pose(),
        };
        self.command = Command::ToolTwist {
            linear_mps: linear_mps_world,
            angular_radps: angular_radps_world,
            reference,
        };
    }

    /// Drives every joint at the given velocity (rad/s or m/s, [`Sim::joint_names`] order),
    /// saturated to its limits, until the next command.
    pub fn command_joint_velocities(&mut self, qd: &[f64]) -> Result<(), SimError> {
        if qd.len() != self.robot.joints.len() {
            return Err(SimError::JointCount {
                what: "joint velocity command",
                expected: self.robot.joints.len(),
                given: qd.len(),
            });
        }
        self.command = Command::JointVelocity(qd.to_vec());
        Ok(())
    }

    /// Stops and holds the tool where it is now (zero twist about the current pose). The
    /// servos keep whatever effort they are exerting, so a tool pressing on a surface keeps
    /// pressing as it did.
    pub fn hold(&mut self) {
        self.command = Command::ToolTwist {
            linear_mps: Vector3::zeros(),
            angular_radps: Vector3::zeros(),
            reference: self.tool_pose(),
        };
    }

    /// Pushes on the tool point with a world-frame force during the next step only (a
    /// disturbance, a hand pushing the tool). The F/T sensor feels it like any contact.
    pub fn apply_tool_force(&mut self, force_world_n: Vector3<f64>) {
        self.tool_force_world_n += force_world_n;
    }

    /// Limits the effort one joint's servo may exert (N·m or N), e.g. to press with a known
    /// torque. [`Sim::joint_max_efforts`] gives the URDF limits to restore.
    pub fn set_joint_max_effort(
        &mut self,
        joint_index: usize,
        max_effort: f64,
    ) -> Result<(), SimError> {
        let count = self.robot.joints.len();
        let joint = self
            .robot
            .joints
            .get_mut(joint_index)
            .ok_or(SimError::JointIndex {
                index: joint_index,
                count,
            })?;
        if max_effort.is_nan() || max_effort < 0.0 {
            return Err(invalid(
                "max_effort",
                format!("must be ≥ 0, got {max_effort}"),
            ));
        }
        joint.max_effort = max_effort;
        Ok(())
    }

    /// The current effort limit of every joint (URDF `limit effort` unless changed).
    pub fn joint_max_efforts(&self) -> Vec<f64> {
        self.robot.joints.iter().map(|j| j.max_effort).collect()
    }

    /// Turns the controller's model-based gravity compensation on or off (default on). With it
    /// the links behave as if a perfect feed-forward torque cancelled their weight, as on a real
    /// arm controller; without it the servos alone hold the arm up, with a small sag.
    pub fn set_gravity_compensation(&mut self, on: bool) {
        self.gravity_compensation = on;
        let scale = if on { 0.0 } else { 1.0 };
        for body in &self.robot.robot_bodies {
            if let Some(rb) = self.world.bodies.get_mut(*body) {
                rb.set_gravity_scale(scale, true);
            }
        }
    }

    /// Replaces the sensor's constant offset `[fx, fy, fz, tx, ty, tz]` (sensor frame).
    pub fn set_sensor_bias(&mut self, bias: [f64; 6]) {
        self.sensor.bias = bias;
    }

    /// Opens or closes the parallel gripper to `width_m` between the fingers, squeezing with at
    /// most `max_force_n` per finger. Held until the next gripper command.
    pub fn command_gripper(&mut self, width_m: f64, max_force_n: f64) -> Result<(), SimError> {
        if !self.robot.joints.iter().any(|j| j.is_finger) {
            return Err(SimError::NoGripper);
        }
        if max_force_n.is_nan() || max_force_n < 0.0 || !width_m.is_finite() {
            return Err(invalid(
                "gripper command",
                format!("width {width_m} m, force {max_force_n} N"),
            ));
        }
        self.gripper_command = Some((width_m, max_force_n));
        Ok(())
    }

    // ----- state -----

    /// World pose of the tool frame (`world_from_tool`).
    pub fn tool_pose(&self) -> Isometry3<f64> {
        self.link_pose(&self.robot.tool)
    }

    /// World pose of the F/T sensor frame.
    pub fn sensor_pose(&self) -> Isometry3<f64> {
        self.link_pose(&self.robot.sensor)
    }

    /// The tool point's linear velocity and the tool's angular velocity, world frame.
    pub fn tool_twist(&self) -> (Vector3<f64>, Vector3<f64>) {
        let point = self.tool_pose().translation.vector;
        self.world.bodies.get(self.robot.tool.body).map_or(
            (Vector3::zeros(), Vector3::zeros()),
            |rb| {
                (
                    vec_to_na(rb.velocity_at_point(vec_from_na(&point))),
                    vec_to_na(rb.angvel()),
                )
            },
        )
    }

    /// The wrist F/T reading after the last step (filtered, noisy and biased as configured).
    pub fn wrench(&self) -> Wrench {
        self.wrench
    }

    /// What touches the tool (the links beyond the sensor) after the last step, one entry per
    /// object, sorted by name.
    pub fn contacts(&self) -> Vec<ToolContact> {
        self.contacts.clone()
    }

    /// What touches each gripper finger after the last step (empty without a gripper).
    pub fn finger_contacts(&self) -> Vec<FingerContact> {
        self.finger_contacts.clone()
    }

    /// The distance between the fingers (sum of the finger joint positions), if there is a gripper.
    pub fn gripper_width(&self) -> Option<f64> {
        let q = self.joint_positions();
        let fingers: Vec<f64> = self
            .robot
            .joints
            .iter()
            .zip(&q)
            .filter(|(j, _)| j.is_finger)
            .map(|(_, q)| *q)
            .collect();
        (!fingers.is_empty()).then(|| fingers.iter().sum())
    }

    /// Names of the movable joints, in URDF order: the order of every joint vector here.
    pub fn joint_names(&self) -> Vec<String> {
        self.robot.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Joint positions, rad or m.
    pub fn joint_positions(&self) -> Vec<f64> {
        let mb = self.multibody();
        self.robot
            .joints
            .iter()
            .map(|j| {
                mb.link(j.link_id)
                    .map_or(0.0, |l| f64::from(l.joint.coords()[j.coord_index()]))
            })
            .collect()
    }

    /// Joint velocities, rad/s or m/s.
    pub fn joint_velocities(&self) -> Vec<f64> {
        let v = self.multibody().generalized_velocity();
        self.robot
            .joints
            .iter()
            .map(|j| f64::from(v[j.dof]))
            .collect()
    }

    /// Position limits per joint (`None` for continuous joints).
    pub fn joint_limits(&self) -> Vec<Option<[f64; 2]>> {
        self.robot.joints.iter().map(|j| j.limits).collect()
    }

    /// The 6 × n geometric Jacobian of the tool point in the world frame (linear rows first);
    /// columns follow [`Sim::joint_names`], zero for joints not between base and tool.
    pub fn tool_jacobian(&self) -> DMatrix<f64> {
        let point = self.tool_pose().translation.vector;
        let mut jacobian = DMatrix::zeros(6, self.robot.joints.len());
        for (c, joint) in self.robot.joints.iter().enumerate() {
            if !joint.on_tool_chain {
                continue;
            }
            let frame = self.body_pose(joint.child_body) * joint.frame_in_child;
            let axis = frame.rotation * Vector3::x();
            let (linear, angular) = if joint.prismatic {
                (axis, Vector3::zeros())
            } else {
                (axis.cross(&(point - frame.translation.vector)), axis)
            };
            jacobian.fixed_view_mut::<3, 1>(0, c).copy_from(&linear);
            jacobian.fixed_view_mut::<3, 1>(3, c).copy_from(&angular);
        }
        jacobian
    }

    // ----- objects -----

    /// Whether an object of that name is in the world.
    pub fn has_object(&self, name: &str) -> bool {
        self.objects.contains_key(name)
    }

    /// Names of the objects, sorted.
    pub fn object_names(&self) -> Vec<String> {
        self.objects.keys().cloned().collect()
    }

    /// The spec an object was added with (its position is where it was added, not where it is).
    pub fn object_spec(&self, name: &str) -> Option<&ObjectSpec> {
        self.objects.get(name).map(|o| &o.spec)
    }

    /// World pose of an object's centre.
    pub fn object_pose(&self, name: &str) -> Option<Isometry3<f64>> {
        self.objects.get(name).map(|o| self.body_pose(o.body))
    }

    /// Adds an object; its name must be new.
    pub fn add_object(&mut self, spec: &ObjectSpec) -> Result<(), SimError> {
        if self.objects.contains_key(&spec.name) {
            return Err(SimError::DuplicateObject {
                object: spec.name.clone(),
            });
        }
        if let Some(p) = spec.check().into_iter().next() {
            let field = format!("objects[{}].{}", spec.name, p.path.join("."));
            return Err(invalid(field, p.message));
        }
        let shape = match spec.shape {
            ShapeSpec::Box { size } => SharedShape::cuboid(
                f32_of(size[0] / 2.0),
                f32_of(size[1] / 2.0),
                f32_of(size[2] / 2.0),
            ),
            ShapeSpec::Cylinder { radius, height } => {
                SharedShape::cylinder(f32_of(height / 2.0), f32_of(radius))
            }
            ShapeSpec::Sphere { radius } => SharedShape::ball(f32_of(radius)),
        };
        let friction = spec.friction.unwrap_or(DEFAULT_FRICTION);
        let pose = pose_from_na(&iso_from_xyz_rpy(spec.position, spec.rpy));
        let builder = if spec.movable {
            RigidBodyBuilder::dynamic().can_sleep(false)
        } else {
            RigidBodyBuilder::fixed()
        };
        let body = self.world.bodies.insert(builder.pose(pose));
        let mut collider = ColliderBuilder::new(shape)
            .friction(f32_of(friction))
            .friction_combine_rule(CoefficientCombineRule::Min);
        if matches!(spec.shape, ShapeSpec::Cylinder { .. }) {
            // Rapier's cylinder axis is y; the spec's is the object's z.
            collider = collider.rotation(rapier3d::math::Vector::X * std::f32::consts::FRAC_PI_2);
        }
        match spec.mass_kg {
            Some(m) => collider = collider.mass(f32_of(m)),
            None => collider = collider.density(1000.0),
        }
        let collider =
            self.world
                .colliders
                .insert_with_parent(collider, body, &mut self.world.bodies);
        self.collider_names.insert(collider, spec.name.clone());
        self.objects.insert(
            spec.name.clone(),
            ObjectEntry {
                spec: spec.clone(),
                body,
                collider,
            },
        );
        self.refresh_queries();
        Ok(())
    }

    /// Removes an object from the world.
    pub fn remove_object(&mut self, name: &str) -> Result<(), SimError> {
        let entry = self
            .objects
            .remove(name)
            .ok_or_else(|| SimError::UnknownObject {
                object: name.into(),
            })?;
        self.collider_names.remove(&entry.collider);
        self.world.remove_body_with_colliders(entry.body, true);
        self.refresh_queries();
        Ok(())
    }

    /// Teleports an object (and stops it, if movable).
    pub fn move_object(
        &mut self,
        name: &str,
        position: [f64; 3],
        rpy: [f64; 3],
    ) -> Result<(), SimError> {
        let entry = self
            .objects
            .get(name)
            .ok_or_else(|| SimError::UnknownObject {
                object: name.into(),
            })?;
        let place = [
            ("position", position, ObjectSpec::POSITION_M, "m"),
            ("rpy", rpy, ObjectSpec::ANGLE_RAD, "rad"),
        ];
        for (key, xs, bounds, unit) in place {
            if let Some(m) = xs.iter().find_map(|x| bounds.check(key, *x, unit).err()) {
                return Err(invalid(format!("objects[{name}].{key}"), m));
            }
        }
        if let Some(rb) = self.world.bodies.get_mut(entry.body) {
            rb.set_position(pose_from_na(&iso_from_xyz_rpy(position, rpy)), true);
            rb.set_linvel(rapier3d::math::Vector::ZERO, true);
            rb.set_angvel(rapier3d::math::Vector::ZERO, true);
        }
        self.refresh_queries();
        Ok(())
    }

    // ----- geometry queries -----

    /// Smallest distance between the tool (every collider beyond the sensor) and an object, m;
    /// 0 when touching or overlapping.
    pub fn distance_to(&self, object: &str) -> Result<f64, SimError> {
        let target = self.object_collider(object)?;
        Ok(self
            .tool_distances(target)
            .into_iter()
            .map(|(_, d)| d)
            .fold(f64::INFINITY, f64::min))
    }

    /// Whether the tool can translate straight towards `object` without touching anything else
    /// first: the tool's colliders are swept along the line from the tool's nearest point to the
    /// object's nearest point, and any other object hit before the target blocks the path.
    /// Robot links are not obstacles (the arm is assumed to follow the tool).
    pub fn path_clear(&self, object: &str) -> Result<bool, SimError> {
        let target = self.object_collider(object)?;
        let Some(target_co) = self.world.colliders.get(target) else {
            return Err(SimError::UnknownObject {
                object: object.into(),
            });
        };
        // The direction of travel: between the closest points of the nearest tool collider.
        let mut best: Option<(f64, Vector3<f64>)> = None;
        for &tool in &self.robot.tool_colliders {
            let Some(co) = self.world.colliders.get(tool) else {
                continue;
            };
            if let Ok(query::ClosestPoints::WithinMargin(p1, p2)) = query::closest_points(
                co.position(),
                co.shape(),
                target_co.position(),
                target_co.shape(),
                f32::MAX,
            ) {
                let delta = vec_to_na(p2) - vec_to_na(p1);
                if best.is_none_or(|(d, _)| delta.norm() < d) {
                    best = Some((delta.norm(), delta));
                }
            } else {
                // Already touching (or overlapping) the target: nothing can be in between.
                return Ok(true);
            }
        }
        let Some((distance, delta)) = best else {
            return Ok(true);
        };
        if distance < 1e-9 {
            return Ok(true);
        }
        let velocity = vec_from_na(&(delta / distance));
        let options = ShapeCastOptions {
            max_time_of_impact: f32_of(distance),
            target_distance: 0.0,
            // A tool resting on the table may still slide along it towards the target.
            stop_at_penetration: false,
            compute_impact_geometry_on_penetration: false,
        };
        for &tool in &self.robot.tool_colliders {
            let Some(co) = self.world.colliders.get(tool) else {
                continue;
            };
            for entry in self.objects.values() {
                if entry.collider == target {
                    continue;
                }
                let Some(other) = self.world.colliders.get(entry.collider) else {
                    continue;
                };
                let hit = query::cast_shapes(
                    co.position(),
                    velocity,
                    co.shape(),
                    other.position(),
                    rapier3d::math::Vector::ZERO,
                    other.shape(),
                    options,
                );
                if let Ok(Some(hit)) = hit
                    && f64::from(hit.time_of_impact) < distance
                {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    // ----- recording -----

    /// Every robot link with a body and every object, with its collision shapes.
    pub fn bodies(&self) -> Vec<BodyGeometry> {
        let mut out = Vec::new();
        let mut push = |name: &str, kind: BodyKind, body: RigidBodyHandle| {
            let mut shapes = Vec::new();
            if let Some(rb) = self.world.bodies.get(body) {
                for co in rb.colliders() {
                    if let Some(c) = self.world.colliders.get(*co) {
                        let local = c.position_wrt_parent().copied().unwrap_or(*c.position());
                        describe(c.shape(), pose_to_na(&local), &mut shapes);
                    }
                }
            }
            out.push(BodyGeometry {
                name: name.to_string(),
                kind,
                shapes,
            });
        };
        for (name, body) in &self.robot.link_bodies {
            push(name, BodyKind::Link, *body);
        }
        for (name, entry) in &self.objects {
            push(name, BodyKind::Object, entry.body);
        }
        out
    }

    /// The world pose of every body of [`Sim::bodies`], in the same order.
    pub fn body_poses(&self) -> Vec<(String, Isometry3<f64>)> {
        self.robot
            .link_bodies
            .iter()
            .map(|(name, body)| (name.clone(), self.body_pose(*body)))
            .chain(
                self.objects
                    .iter()
                    .map(|(name, o)| (name.clone(), self.body_pose(o.body))),
            )
            .collect()
    }

    // ----- internals -----

    fn multibody(&self) -> &Multibody {
        self.world
            .multibody_joints
            .get(self.robot.joint_handle)
            .map(|(mb, _)| mb)
            .expect("the robot's multibody lives as long as the Sim")
    }

    fn body_pose(&self, body: RigidBodyHandle) -> Isometry3<f64> {
        self.world
            .bodies
            .get(body)
            .map_or_else(Isometry3::identity, |rb| pose_to_na(rb.position()))
    }

    fn link_pose(&self, frame: &LinkFrame) -> Isometry3<f64> {
        self.body_pose(frame.body) * frame.body_from_link
    }

    fn object_collider(&self, object: &str) -> Result<ColliderHandle, SimError> {
        self.objects
            .get(object)
            .map(|o| o.collider)
            .ok_or_else(|| SimError::UnknownObject {
                object: object.into(),
            })
    }

    fn tool_distances(&self, target: ColliderHandle) -> Vec<(ColliderHandle, f64)> {
        let Some(target_co) = self.world.colliders.get(target) else {
            return Vec::new();
        };
        self.robot
            .tool_colliders
            .iter()
            .filter_map(|&h| {
                let co = self.world.colliders.get(h)?;
                let d = query::distance(
                    co.position(),
                    co.shape(),
                    target_co.position(),
                    target_co.shape(),
                )
                .ok()?;
                Some((h, f64::from(d.distance)))
            })
            .collect()
    }

    /// Collider poses and the query structures follow body edits only at the next step;
    /// queries right after an edit must already see it.
    ///
    /// A zero-length step is rapier's way to apply edits and refresh collision detection
    /// without advancing time (the separate collision pipeline corrupts the island state).
    fn refresh_queries(&mut self) {
        let dt = self.world.integration_parameters.dt;
        self.world.integration_parameters.dt = 0.0;
        self.world.step();
        self.world.integration_parameters.dt = dt;
    }

    /// Turns the current command into servo targets and writes them into the multibody.
    fn apply_commands(&mut self) {
        let dt = self.dt_secs;
        let q = self.joint_positions();
        let n = self.robot.joints.len();
        let mut qd = match &mut self.command {
            Command::JointVelocity(v) => v.clone(),
            Command::ToolTwist { .. } => vec![0.0; n],
        };
        if let Command::ToolTwist {
            linear_mps,
            angular_radps,
            reference,
        } = self.command.clone()
        {
            let current = self.tool_pose();
            let mut reference = integrate_twist(&reference, &linear_mps, &angular_radps, dt);
            let (mut dp, mut dr) = pose_error(&current, &reference);
            let (max_dp, max_dr) = MAX_CARTESIAN_ERROR;
            if dp.norm() > max_dp {
                dp *= max_dp / dp.norm();
                reference.translation.vector = current.translation.vector + dp;
            }
            if dr.norm() > max_dr {
                dr *= max_dr / dr.norm();
                reference.rotation =
                    nalgebra::UnitQuaternion::from_scaled_axis(dr) * current.rotation;
            }
            let twist = Vector6::new(
                linear_mps.x + CARTESIAN_GAIN_PER_S * dp.x,
                linear_mps.y + CARTESIAN_GAIN_PER_S * dp.y,
                linear_mps.z + CARTESIAN_GAIN_PER_S * dp.z,
                angular_radps.x + CARTESIAN_GAIN_PER_S * dr.x,
                angular_radps.y + CARTESIAN_GAIN_PER_S * dr.y,
                angular_radps.z + CARTESIAN_GAIN_PER_S * dr.z,
            );
            let solution = damped_least_squares(&self.tool_jacobian(), &twist);
            qd = solution.iter().copied().collect();
            self.command = Command::ToolTwist {
                linear_mps,
                angular_radps,
                reference,
            };
        }
        let max_velocity: Vec<f64> = self.robot.joints.iter().map(|j| j.max_velocity).collect();
        let limits = self.joint_limits();
        // Fingers follow the gripper command, not the arm's.
        for (v, joint) in qd.iter_mut().zip(&self.robot.joints) {
            if joint.is_finger {
                *v = 0.0;
            }
        }
        saturate_joint_velocities(&mut qd, &max_velocity, &q, &limits, LIMIT_MARGIN);

        let omega = 2.0 * std::f64::consts::PI * SERVO_FREQUENCY_HZ;
        let (stiffness, damping) = (omega * omega, 2.0 * SERVO_DAMPING_RATIO * omega);
        let gripper = self.gripper_command;
        let finger_count = self
            .robot
            .joints
            .iter()
            .filter(|j| j.is_finger)
            .count()
            .max(1);
        let handle = self.robot.joint_handle;
        let Some((mb, _)) = self.world.multibody_joints.get_mut(handle) else {
            return;
        };
        for (i, joint) in self.robot.joints.iter_mut().enumerate() {
            let mut max_effort = joint.max_effort;
            if joint.is_finger {
                if let Some((width, force)) = gripper {
                    #[allow(clippy::cast_precision_loss)]
                    let per_finger = width / finger_count as f64;
                    joint.target_pos = per_finger;
                    max_effort = max_effort.min(force);
                }
                joint.target_vel = 0.0;
            } else {
                joint.target_vel = qd[i];
                joint.target_pos += qd[i] * dt;
            }
            joint.target_pos = joint
                .target_pos
                .clamp(q[i] - MAX_SERVO_LEAD, q[i] + MAX_SERVO_LEAD);
            if let Some([lower, upper]) = joint.limits {
                joint.target_pos = joint.target_pos.clamp(lower, upper);
            }
            if let Some(link) = mb.link_mut(joint.link_id) {
                let axis = joint.axis();
                link.joint.data.set_motor(
                    axis,
                    f32_of(joint.target_pos),
                    f32_of(joint.target_vel),
                    f32_of(stiffness),
                    f32_of(damping),
                );
                link.joint
                    .data
                    .set_motor_max_force(axis, f32_of(max_effort.min(f64::from(f32::MAX))));
            }
        }
    }

    /// Reads contact impulses on the tool side of the sensor and updates wrench and contacts.
    fn update_sensors(&mut self, applied_force_world_n: Vector3<f64>) {
        let inv_dt = 1.0 / self.dt_secs;
        let sensor_pose = self.sensor_pose();
        let origin = sensor_pose.translation.vector;
        let mut force = applied_force_world_n;
        let mut torque =
            (self.tool_pose().translation.vector - origin).cross(&applied_force_world_n);
        // Keyed by borrowed names: no allocation per contact point in the 1 kHz loop.
        let mut per_object: BTreeMap<&str, (f64, Vector3<f64>)> = BTreeMap::new();
        for &tool in &self.robot.tool_colliders {
            for_each_contact(
                &self.world,
                tool,
                &self.robot.tool_collider_set,
                |other, impulse_on_tool, normal_impulse, normal_into_tool, point| {
                    let f = impulse_on_tool * inv_dt;
                    force += f;
                    torque += (point - origin).cross(&f);
                    let name = self.collider_names.get(&other).map_or("?", String::as_str);
                    let entry = per_object.entry(name).or_insert((0.0, Vector3::zeros()));
                    entry.0 += normal_impulse * inv_dt;
                    entry.1 += normal_into_tool * normal_impulse;
                },
            );
        }
        self.contacts = per_object
            .into_iter()
            .filter(|(_, (f, _))| *f > 0.0)
            .map(|(object, (normal_force_n, weighted))| ToolContact {
                object: object.to_string(),
                normal_force_n,
                normal_world: weighted.try_normalize(1e-12).unwrap_or_else(Vector3::zeros),
            })
            .collect();

        let to_sensor = sensor_pose.rotation.inverse();
        let f_s = to_sensor * force;
        let t_s = to_sensor * torque;
        let measured = self
            .sensor
            .measure(Vector6::new(f_s.x, f_s.y, f_s.z, t_s.x, t_s.y, t_s.z));
        self.wrench = Wrench::from_sensor(
            &sensor_pose,
            measured.fixed_rows::<3>(0).into_owned(),
            measured.fixed_rows::<3>(3).into_owned(),
        );

        let mut fingers = Vec::new();
        for joint in self.robot.joints.iter().filter(|j| j.is_finger) {
            let Some(rb) = self.world.bodies.get(joint.child_body) else {
                continue;
            };
            let own: HashSet<ColliderHandle> = rb.colliders().iter().copied().collect();
            let mut per_object: BTreeMap<&str, f64> = BTreeMap::new();
            // The body's collider list, not the set: sums in a fixed order stay bit-identical.
            for &c in rb.colliders() {
                for_each_contact(&self.world, c, &own, |other, _, normal_impulse, _, _| {
                    let name = self.collider_names.get(&other).map_or("?", String::as_str);
                    *per_object.entry(name).or_insert(0.0) += normal_impulse * inv_dt;
                });
            }
            fingers.extend(per_object.into_iter().filter(|(_, f)| *f > 0.0).map(
                |(object, normal_force_n)| FingerContact {
                    finger: joint.name.clone(),
                    object: object.to_string(),
                    normal_force_n,
                },
            ));
        }
        self.finger_contacts = fingers;
    }
}

/// Calls `f(other_collider, impulse_on_ours, normal_impulse, normal_into_ours, point)` for every
/// solver contact point between `ours` and a collider outside `exclude`, world frame.
///
/// Rapier applies `-normal × impulse` to the pair's first collider (its `force_dir1`) and the
/// friction impulse in a tangent basis it derives from that direction alone; the basis is
/// rebuilt here as the solver builds it, so the sum is the impulse the solver applied.
fn for_each_contact(
    world: &PhysicsWorld,
    ours: ColliderHandle,
    exclude: &HashSet<ColliderHandle>,
    mut f: impl FnMut(ColliderHandle, Vector3<f64>, f64, Vector3<f64>, Vector3<f64>),
) {
    for pair in world.narrow_phase.contact_pairs_with(ours) {
        let ours_is_first = pair.collider1 == ours;
        let other = if ours_is_first {
            pair.collider2
        } else {
            pair.collider1
        };
        if exclude.contains(&other) {
            continue;
        }
        for manifold in pair.solver_manifolds() {
            let normal = vec_to_na(manifold.data.normal);
            let force_dir1 = -normal;
            let [t1, t2] = friction_basis(&force_dir1);
            for contact in &manifold.data.solver_contacts {
                let index = contact.contact_indices()[0] as usize;
                let Some(point) = manifold.points.get(index) else {
                    continue;
                };
                let normal_impulse = f64::from(point.data.impulse);
                let tangent = point.data.tangent_impulse;
                let on_first = force_dir1 * normal_impulse
                    + t1 * f64::from(tangent[0])
                    + t2 * f64::from(tangent[1]);
                let (on_ours, into_ours) = if ours_is_first {
                    (on_first, force_dir1)
                } else {
                    (-on_first, normal)
                };
                let (p1, p2) = manifold
                    .data
                    .solver_contact_world_points(contact, &world.bodies);
                let p = (vec_to_na(p1) + vec_to_na(p2)) / 2.0;
                f(other, on_ours, normal_impulse, into_ours, p);
            }
        }
    }
}

/// The friction basis of rapier 0.36's contact solver (`compute_tangent_contact_directions`):
/// `t1` is the second vector of Pixar's branchless orthonormal basis of the force direction
/// (rapier's `orthonormal_vector`), `t2 = d × t1`. A test checks friction opposes sliding.
fn friction_basis(d: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let sign = 1f64.copysign(d.z);
    let a = -1.0 / (sign + d.z);
    let b = d.x * d.y * a;
    let t1 = Vector3::new(b, sign + d.y * d.y * a, -d.y);
    [t1, d.cross(&t1)]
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

/// Loads the URDF into `world` as a multibody and gathers everything the Sim needs about it.
fn load_robot(
    world: &mut PhysicsWorld,
    spec: &WorldSpec,
    base_dir: &Path,
    collider_names: &mut HashMap<ColliderHandle, String>,
) -> Result<RobotModel, SimError> {
    let rs = &spec.robot;
    let resolved = urdf::load(&rs.urdf, base_dir, &rs.package_paths)?;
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
        mesh_converter: Some(urdf::MESH_CONVERTER),
        shift: pose_from_na(&base_pose),
        collider_blueprint: ColliderBuilder::default()
            .density(0.0)
            .friction(f32_of(DEFAULT_FRICTION))
            .friction_combine_rule(CoefficientCombineRule::Min),
        rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
        ..UrdfLoaderOptions::default()
    };
    // Mesh filenames are absolute after resolution, so the mesh directory is irrelevant.
    let urdf_robot = UrdfRobot::from_robot(robot, options, Path::new(""));
    let link_names: Vec<String> = urdf_robot
        .links
        .iter()
        .map(|l| robot.links[l.urdf_link_index].name.clone())
        .collect();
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
    let tool = frame_of(&rs.tool_link).ok_or_else(|| missing(&rs.tool_link, "tool"))?;
    let sensor = frame_of(&rs.sensor_link).ok_or_else(|| missing(&rs.sensor_link, "sensor"))?;

    let mut tool_colliders = Vec::new();
    for (name, link) in link_names.iter().zip(&handles.links) {
        for co in &link.colliders {
            collider_names.insert(co.handle, name.clone());
            if beyond_sensor.contains(name) {
                tool_colliders.push(co.handle);
            }
        }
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
        let limit = &joint.limit;
        let limits = (joint.joint_type != JointType::Continuous && limit.upper > limit.lower)
            .then_some([limit.lower, limit.upper]);
        joints.push(ActuatedJoint {
            name: joint.name.clone(),
            link_id,
            dof: link.assembly_id(),
            prismatic,
            limits,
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
            is_finger: prismatic && beyond_sensor.contains(&joint.child.link),
            target_pos: 0.0,
            target_vel: 0.0,
        });
    }
    let joint_handle =
        joint_handle.ok_or_else(|| invalid("robot.urdf", "the robot has no movable joint"))?;

    // Initial configuration.
    let initial: Vec<f64> = match &rs.initial_joints {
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
                        path: path.clone(),
                        joint_name: name.clone(),
                    }
                })?;
                q[i] = *value;
            }
            q
        }
    };
    let initial = initial_within_limits(&path, &joints, initial)?;
    let Some((mb, _)) = world.multibody_joints.get_mut(joint_handle) else {
        return Err(invalid(
            "robot.urdf",
            "the robot's joints did not form a multibody",
        ));
    };
    // The root was inserted as a free body and is fixed now: this drops its six free DOFs and
    // renumbers the joints' DOFs, so read them only afterwards.
    mb.forward_kinematics(&world.bodies, true);
    for joint in &mut joints {
        joint.dof = mb
            .link(joint.link_id)
            .map_or(joint.dof, |l| l.assembly_id());
    }
    let mut displacement = DVector::zeros(mb.ndofs());
    for (joint, q) in joints.iter_mut().zip(&initial) {
        displacement[joint.dof] = f32_of(*q);
        joint.target_pos = *q;
    }
    for j in &joints {
        mb.armature_mut()[j.dof] = f32_of(JOINT_ARMATURE);
    }
    mb.apply_displacements(displacement.as_slice());
    mb.forward_kinematics(&world.bodies, true);
    mb.update_rigid_bodies(&mut world.bodies, true);

    let robot_bodies: Vec<RigidBodyHandle> = handles.links.iter().map(|l| l.body).collect();
    Ok(RobotModel {
        urdf_path: path,
        joint_handle,
        joints,
        link_bodies: link_names
            .into_iter()
            .zip(handles.links.iter().map(|l| l.body))
            .collect(),
        tool,
        sensor,
        tool_collider_set: tool_colliders.iter().copied().collect(),
        tool_colliders,
        robot_bodies,
    })
}
