//! Control: the joint servos, and the commands that drive them (joint velocities, a tool twist
//! through damped least squares with a pose loop around it, the gripper's width and force).
//!
//! Commands are velocities, held until the next command. Once per step, before the physics,
//! `Sim::apply_commands` turns the held command into one servo target per joint: the target
//! advances by `q̇·dt`, may lead the joint by at most [`MAX_SERVO_LEAD`], and is written into
//! rapier's implicit multibody motor with stiffness `ω²` and damping `2ζω`
//! (`ω = 2π ·` [`SERVO_FREQUENCY_HZ`], `ζ =` [`SERVO_DAMPING_RATIO`]), its force capped at the
//! joint's effort limit.
//!
//! The gripper's joints (`gripper.rs`) take their targets from the gripper command instead: in
//! free motion each walks towards the position the commanded width asks of it by at most its
//! URDF velocity limit times the step, never further ahead of the joint than the servo's lag
//! at that speed, and with no velocity feed-forward, so the joint never outruns the limit and
//! an open gripper closes in no less than the distance over that velocity, as the real one.
//! A finger that touches something squeezes (its target the commanded position itself), as a
//! real gripper's force mode does once its fingers meet the part. Either way its force is
//! capped at the smaller of the command's squeeze (times the reach, for a jaw) and the
//! joint's effort limit.
//!
//! # Which solve a twist takes
//!
//! A six-joint arm asked to move every direction of the twist (nothing [`TwistPriority::free`],
//! no [`crate::RobotSpec::posture`]) takes plain damped least squares
//! ([`crate::kinematics::damped_least_squares`]): with a square Jacobian any split of the
//! directions gives the same exact solution, and this path is the one every bundled
//! scenario's trace was recorded with.
//! Every other arm and command takes the prioritized solve
//! ([`crate::kinematics::prioritized_least_squares`], after Siciliano and Slotine 1991): the
//! directions the task commands ([`TwistPriority::commanded`]) first, the ones it only holds
//! (the rest, but the free ones) as far as the null space of the first allows, and in what
//! joint motion is left a pull towards the posture, `q̇ += N·k·(q_posture − q)` with
//! `k =` [`POSTURE_GAIN_PER_S`] (the posture is the scenario's, or the start configuration).
//! A five-joint arm then does what is commanded and holds its orientation only as far as it
//! can; a seven-joint arm's elbow stays where it was instead of drifting under cyclic motion.
//! On a free direction the pose loop's reference follows the tool, so no error builds up there.

use nalgebra::{DMatrix, DVector, Isometry3, Vector3, Vector6};
use smallvec::SmallVec;

use crate::convert::f32_of;
use crate::error::{SimError, invalid};
use crate::gripper::Gripper;
use crate::kinematics::{
    FIXED_SOLVE_JOINTS, JointVector, TaskRows, damped_inverse, damped_least_squares_into,
    integrate_twist, pose_error, prioritized_least_squares, prioritized_least_squares_fixed,
    saturate_joint_velocities,
};
use crate::robot::ActuatedJoint;
use crate::sim::Sim;

/// Natural frequency of the joint position servos, Hz. Rapier's multibody motors are implicit
/// (solved inside the velocity solver), so they can be stiffer than an explicit PD at 1 kHz
/// would tolerate; 20 Hz holds the arm under its own weight with no gravity compensation
/// (test `arm_holds_its_configuration_under_gravity_with_its_motors`) while contact forces stay
/// steady (test `admittance_slide_keeps_the_normal_force_and_friction_opposes_the_motion`).
pub const SERVO_FREQUENCY_HZ: f64 = 20.0;
/// Damping ratio of the joint servos: critically damped, so a stop does not ring.
pub const SERVO_DAMPING_RATIO: f64 = 1.0;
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
/// Gain of the null-space pull towards the posture, 1/s: a joint 0.1 rad off its posture in
/// the task's null space turns back at 0.2 rad/s, a time constant of half a second, slow
/// beside the pose loop ([`CARTESIAN_GAIN_PER_S`]) so the two do not fight where the null
/// space turns.
pub const POSTURE_GAIN_PER_S: f64 = 2.0;

/// How the directions of a tool twist rank, in the world frame. Each direction is a unit
/// 6-vector `[linear; angular]` that is either linear or angular (a task frame's axis turned
/// into the world), and the directions of one list are orthogonal to each other and to the
/// other's. The directions in neither list are held, with the lowest priority.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TwistPriority {
    /// The directions the task commands: solved first.
    pub commanded: Directions,
    /// The directions the task releases: neither commanded nor held; the pose loop's
    /// reference follows the tool along them.
    pub free: Directions,
}

/// Twist directions: at most six independent ones, kept on the stack (a twist command is
/// built, mixed and sent every tick).
pub type Directions = SmallVec<[Vector6<f64>; 6]>;

impl TwistPriority {
    /// The rows of the directions, one per row (k × 6).
    fn rows(directions: &[Vector6<f64>]) -> DMatrix<f64> {
        DMatrix::from_fn(directions.len(), 6, |r, c| directions[r][c])
    }

    /// The projector onto the directions (6 × 6).
    fn projector(directions: &[Vector6<f64>]) -> nalgebra::Matrix6<f64> {
        directions.iter().map(|d| d * d.transpose()).sum()
    }
}

/// What the arm's joints (all but the fingers) are told to do, held until the next command.
#[derive(Debug, Clone)]
// One per world, replaced in place each tick: the twist's directions stay on the stack.
#[allow(clippy::large_enum_variant)]
pub(crate) enum ArmCommand {
    /// Every joint at this velocity, rad/s or m/s, in [`Sim::joint_names`] order.
    JointVelocity(Vec<f64>),
    /// The tool point at this world-frame twist; `reference` is the pose the twist has
    /// integrated to so far, which the pose loop pulls the tool towards.
    ToolTwist {
        linear_mps: Vector3<f64>,
        angular_radps: Vector3<f64>,
        reference: Isometry3<f64>,
        priority: TwistPriority,
    },
}

/// The gripper's set-point, held until the next gripper command.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GripperCommand {
    /// Distance between the fingers, m.
    pub(crate) width_m: f64,
    /// Squeeze limit per finger, N.
    pub(crate) max_force_n: f64,
}

/// The controller's state: the held commands and its settings.
#[derive(Debug, Clone)]
pub(crate) struct Controller {
    pub(crate) arm: ArmCommand,
    pub(crate) gripper: Option<GripperCommand>,
    pub(crate) gravity_compensation: bool,
    /// The configuration the null space is pulled towards, [`Sim::joint_names`] order.
    pub(crate) posture: Vec<f64>,
    /// Whether the scenario gave the posture (else it is the start configuration).
    pub(crate) posture_given: bool,
    /// Each joint's velocity limit and position limits, [`Sim::joint_names`] order: the URDF's,
    /// fixed once the robot is loaded.
    max_velocity: Vec<f64>,
    limits: Vec<Option<[f64; 2]>>,
    /// The servo update's per-joint vectors, kept between ticks.
    pub(crate) scratch: ServoScratch,
}

/// The per-joint vectors of one servo update ([`Sim::apply_commands`]), [`Sim::joint_names`]
/// order: cleared and refilled every tick, their buffers kept.
#[derive(Debug, Clone, Default)]
pub(crate) struct ServoScratch {
    q: Vec<f64>,
    qd: Vec<f64>,
    /// The gripper command's goal and effort cap for the joint, and whether it touches.
    gripper: Vec<(Option<(f64, f64)>, bool)>,
    /// Position and velocity target and effort cap.
    targets: Vec<(f64, f64, f64)>,
    /// The tool Jacobian and the plain damped least squares' joint velocities.
    jacobian: DMatrix<f64>,
    solution: DVector<f64>,
}

impl Controller {
    /// Every joint held still (zero velocity), no gripper command, gravity compensated; the
    /// posture `posture`, given by the scenario or not.
    pub(crate) fn new(
        posture: Vec<f64>,
        posture_given: bool,
        joints: &[ActuatedJoint],
    ) -> Controller {
        Controller {
            arm: ArmCommand::JointVelocity(vec![0.0; posture.len()]),
            gripper: None,
            gravity_compensation: true,
            posture,
            posture_given,
            max_velocity: joints.iter().map(|j| j.max_velocity).collect(),
            limits: joints.iter().map(|j| j.limits).collect(),
            scratch: ServoScratch::default(),
        }
    }
}

/// The next servo target of a gripper joint at `q` going to `goal` (rad or m): in free motion a
/// target that walks towards the goal by `max_velocity · dt` a step and waits for a joint that
/// lags, never more than the servo's lag at that speed ahead of it (`2ζ/ω · max_velocity`, the
/// lag of a critically damped servo following the walk), so the joint never moves faster than
/// `max_velocity`, nor overshoots when its effort cap makes it slow to start. Once the finger
/// touches something (`touching`) it squeezes: the target is the goal itself, and the force the
/// motor's cap allows, as a real gripper's force mode after its fingers meet the part.
fn gripper_target(
    target: f64,
    goal: f64,
    q: f64,
    max_velocity: f64,
    touching: bool,
    dt: f64,
) -> f64 {
    if touching {
        return goal;
    }
    let omega = 2.0 * std::f64::consts::PI * SERVO_FREQUENCY_HZ;
    let lag = 2.0 * SERVO_DAMPING_RATIO * max_velocity / omega;
    let from = target.max(q - lag).min(q + lag);
    let max_step = max_velocity * dt;
    from + (goal - from).max(-max_step).min(max_step)
}

impl Sim {
    /// Moves the tool with a world-frame twist about the tool point, held until the next
    /// command. Damped least squares turns it into joint velocities (saturated to the joint
    /// limits); a pose loop around it keeps the tool on the commanded path.
    pub fn command_tool_twist(
        &mut self,
        linear_mps_world: Vector3<f64>,
        angular_radps_world: Vector3<f64>,
    ) {
        self.command_tool_twist_with(
            linear_mps_world,
            angular_radps_world,
            &TwistPriority::default(),
        );
    }

    /// [`Sim::command_tool_twist`] with the twist's directions ranked: the commanded ones
    /// first, the held ones as far as the arm can, the free ones left to follow (see the
    /// module's *Which solve a twist takes*).
    pub fn command_tool_twist_with(
        &mut self,
        linear_mps_world: Vector3<f64>,
        angular_radps_world: Vector3<f64>,
        priority: &TwistPriority,
    ) {
        match &mut self.control.arm {
            // Held from tick to tick: updated in place, its reference kept.
            ArmCommand::ToolTwist {
                linear_mps,
                angular_radps,
                priority: held,
                ..
            } => {
                *linear_mps = linear_mps_world;
                *angular_radps = angular_radps_world;
                // Field by field: only the directions there are are copied.
                held.commanded.clone_from(&priority.commanded);
                held.free.clone_from(&priority.free);
            }
            ArmCommand::JointVelocity(_) => {
                self.control.arm = ArmCommand::ToolTwist {
                    linear_mps: linear_mps_world,
                    angular_radps: angular_radps_world,
                    reference: self.tool_pose(),
                    priority: priority.clone(),
                };
            }
        }
    }

    /// How many independent tool motions the arm has along `directions` (world, as in
    /// [`TwistPriority`]) at its configuration now: the rank of those rows of the tool
    /// Jacobian. Fewer than `directions.len()` means a task commanding them cannot be done.
    pub fn twist_rank(&self, directions: &[Vector6<f64>]) -> usize {
        let rows = TwistPriority::rows(directions) * self.tool_jacobian();
        damped_inverse(&rows).rank
    }

    /// How many joints move the tool: those on the chain from the base to the tool, fingers
    /// and `<mimic>` followers left out.
    pub fn tool_joint_count(&self) -> usize {
        self.robot.joints.iter().filter(|j| j.moves_tool()).count()
    }

    /// The configuration the controller pulls the arm's null space towards ([`Sim::joint_names`]
    /// order): the scenario's `posture`, or the start configuration.
    pub fn posture(&self) -> &[f64] {
        &self.control.posture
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
        self.control.arm = ArmCommand::JointVelocity(qd.to_vec());
        Ok(())
    }

    /// Stops and holds the tool where it is now (zero twist about the current pose). The
    /// servos keep whatever effort they are exerting, so a tool pressing on a surface keeps
    /// pressing as it did.
    pub fn hold(&mut self) {
        self.control.arm = ArmCommand::ToolTwist {
            linear_mps: Vector3::zeros(),
            angular_radps: Vector3::zeros(),
            reference: self.tool_pose(),
            priority: TwistPriority::default(),
        };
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
        self.control.gravity_compensation = on;
        let scale = if on { 0.0 } else { 1.0 };
        for body in &self.robot.robot_bodies {
            if let Some(rb) = self.world.bodies.get_mut(*body) {
                rb.set_gravity_scale(scale, true);
            }
        }
    }

    /// Opens or closes the gripper to `width_m` (between the fingers, or a revolute jaw's
    /// opening at its tip: `gripper.rs`), squeezing with at most `max_force_n` per finger.
    /// Held until the next gripper command; the fingers move towards it no faster than their
    /// URDF velocity limits. A width outside [`Sim::gripper_width_range`] is refused.
    pub fn command_gripper(&mut self, width_m: f64, max_force_n: f64) -> Result<(), SimError> {
        let Some([narrowest_m, widest_m]) = self.gripper_width_range() else {
            return Err(SimError::NoGripper);
        };
        if max_force_n.is_nan() || max_force_n < 0.0 || !width_m.is_finite() {
            return Err(invalid(
                "gripper command",
                format!("width {width_m} m, force {max_force_n} N"),
            ));
        }
        // A width the fingers cannot reach by a rounding error is not refused.
        let slack_m = 1e-9;
        if width_m < narrowest_m - slack_m || width_m > widest_m + slack_m {
            return Err(SimError::GripperWidth {
                width_m,
                narrowest_m,
                widest_m,
            });
        }
        self.control.gripper = Some(GripperCommand {
            width_m: width_m.clamp(narrowest_m, widest_m),
            max_force_n,
        });
        Ok(())
    }

    /// Opens the gripper as wide as it goes, squeezing with at most `max_force_n`: what a
    /// gripper that lets go of its load does. Refused without a gripper.
    pub fn open_gripper(&mut self, max_force_n: f64) -> Result<(), SimError> {
        let [_, widest_m] = self.gripper_width_range().ok_or(SimError::NoGripper)?;
        self.command_gripper(widest_m.min(1.0), max_force_n)
    }

    /// Where the held gripper command sends each of its joints, and the force or torque it
    /// may squeeze with: `(joint position, effort cap)`, `None` for a joint it does not drive
    /// (not a finger, a mimic follower, or no command yet).
    fn gripper_goal(&self, joint_index: usize) -> Option<(f64, f64)> {
        let command = self.control.gripper?;
        let joint = &self.robot.joints[joint_index];
        if !joint.is_finger || joint.mimic.is_some() {
            return None;
        }
        match self.robot.gripper? {
            Gripper::Jaw(jaw) => Some((
                jaw.angle_rad(command.width_m),
                command.max_force_n * jaw.reach_m,
            )),
            Gripper::Fingers => {
                let count = self.robot.joints.iter().filter(|j| j.is_finger).count();
                #[allow(clippy::cast_precision_loss)]
                let per_finger = command.width_m / count.max(1) as f64;
                Some((per_finger, command.max_force_n))
            }
        }
    }

    /// Whether gripper joint `joint_index`, or a `<mimic>` follower of it, touched anything in
    /// the last step (the contacts the fingers report, [`Sim::finger_contacts`]).
    fn finger_touches(&self, joint_index: usize) -> bool {
        let joints = &self.robot.joints;
        if !joints[joint_index].is_finger {
            return false;
        }
        self.sensors.finger_contacts.iter().any(|c| {
            joints.iter().enumerate().any(|(k, j)| {
                j.name == c.finger
                    && (k == joint_index || j.mimic.is_some_and(|m| m.leader == joint_index))
            })
        })
    }

    /// Whether the twist takes plain damped least squares: six joints move the tool, nothing
    /// is free and the scenario gave no posture (see the module's *Which solve a twist takes*).
    fn plain_dls_suffices(&self, priority: &TwistPriority) -> bool {
        priority.free.is_empty() && !self.control.posture_given && self.tool_joint_count() == 6
    }

    /// The prioritized solve of one step: the pose loop's error with the free directions
    /// dropped (the reference follows the tool there) and the commanded and held parts capped
    /// each on its own (an error the arm cannot close on a held direction does not shrink the
    /// commanded one's), then commanded before held before posture. Returns the joint
    /// velocities and the reference to keep.
    fn prioritized_twist(
        &self,
        current: &Isometry3<f64>,
        reference: Isometry3<f64>,
        feedforward: &Vector6<f64>,
        priority: &TwistPriority,
        q: &[f64],
    ) -> (Vec<f64>, Isometry3<f64>) {
        let identity = nalgebra::Matrix6::<f64>::identity();
        let keep = identity - TwistPriority::projector(&priority.free);
        let commanded = TwistPriority::projector(&priority.commanded);
        let held = keep - commanded;
        let (dp, dr) = pose_error(current, &reference);
        let error = keep * Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
        let (max_dp, max_dr) = MAX_CARTESIAN_ERROR;
        let capped = |e: Vector6<f64>| {
            let mut lin = e.fixed_rows::<3>(0).into_owned();
            let mut ang = e.fixed_rows::<3>(3).into_owned();
            if lin.norm() > max_dp {
                lin *= max_dp / lin.norm();
            }
            if ang.norm() > max_dr {
                ang *= max_dr / ang.norm();
            }
            Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
        };
        let error = capped(commanded * error) + capped(held * error);
        let mut kept = *current;
        kept.translation.vector += error.fixed_rows::<3>(0);
        kept.rotation =
            nalgebra::UnitQuaternion::from_scaled_axis(error.fixed_rows::<3>(3).into_owned())
                * current.rotation;
        let twist = keep * (feedforward + error * CARTESIAN_GAIN_PER_S);
        // Only the joints that move the tool take part in the solve (fingers, `<mimic>`
        // followers and joints off the tool chain have zero columns): smaller matrices in the
        // 1 kHz loop, the same solution. Their null space is their own, so each of them gets
        // its posture velocity unchanged, as a zero column of the whole solve would.
        let full = self.tool_jacobian_at(current);
        let columns: Vec<usize> = self
            .robot
            .joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.moves_tool())
            .map(|(c, _)| c)
            .collect();
        let to_posture: Vec<f64> = self
            .control
            .posture
            .iter()
            .zip(q)
            .map(|(p, q)| POSTURE_GAIN_PER_S * (p - q))
            .collect();
        let commanded = &priority.commanded;
        let solved: Vec<f64> = if columns.len() <= FIXED_SOLVE_JOINTS && commanded.len() <= 6 {
            // Every arm of `robots/`: the same solve on the stack.
            let mut jacobian = TaskRows::zeros();
            let mut posture = JointVector::zeros();
            for (k, &c) in columns.iter().enumerate() {
                jacobian.set_column(k, &full.fixed_view::<6, 1>(0, c));
                posture[k] = to_posture[c];
            }
            let (mut primary, mut primary_velocity) = (TaskRows::zeros(), Vector6::zeros());
            for (r, d) in commanded.iter().enumerate() {
                primary.set_row(r, &(d.transpose() * jacobian));
                primary_velocity[r] = d.dot(&twist);
            }
            let (solution, null_projector) = prioritized_least_squares_fixed(
                &primary,
                &primary_velocity,
                &(held * jacobian),
                &(held * twist),
            );
            (solution + null_projector * posture)
                .iter()
                .copied()
                .collect()
        } else {
            let jacobian = full.select_columns(columns.iter());
            let rows = TwistPriority::rows(commanded);
            let primary = &rows * &jacobian;
            let primary_velocity = &rows * twist;
            let secondary = DMatrix::from_fn(6, 6, |r, c| held[(r, c)]) * &jacobian;
            let secondary_velocity = DVector::from_iterator(6, (held * twist).iter().copied());
            let solution = prioritized_least_squares(
                &primary,
                &primary_velocity,
                &secondary,
                &secondary_velocity,
            );
            let posture =
                DVector::from_iterator(columns.len(), columns.iter().map(|&c| to_posture[c]));
            (solution.joint_velocities + solution.null_projector * posture)
                .iter()
                .copied()
                .collect()
        };
        // The joints outside the solve keep their posture velocity (see above).
        let mut qd = to_posture;
        for (&c, v) in columns.iter().zip(solved) {
            qd[c] = v;
        }
        (qd, kept)
    }

    /// Turns the held commands into servo targets and writes them into the multibody: the
    /// part of a step before the physics.
    pub(crate) fn apply_commands(&mut self) {
        // The per-joint vectors are the controller's, reused from tick to tick: no
        // allocation in the 1 kHz loop.
        let mut s = std::mem::take(&mut self.control.scratch);
        self.servo_targets(&mut s);
        self.control.scratch = s;
    }

    /// [`Sim::apply_commands`] with its per-joint vectors in `s`.
    fn servo_targets(&mut self, s: &mut ServoScratch) {
        let dt = self.dt_secs;
        let n = self.robot.joints.len();
        self.joint_positions_into(&mut s.q);
        let q = &s.q;
        let qd = &mut s.qd;
        qd.clear();
        let mut kept_reference = None;
        match &self.control.arm {
            ArmCommand::JointVelocity(v) => qd.extend_from_slice(v),
            ArmCommand::ToolTwist {
                linear_mps,
                angular_radps,
                reference,
                priority,
            } => {
                let current = self.tool_pose();
                let mut reference = integrate_twist(reference, linear_mps, angular_radps, dt);
                if self.plain_dls_suffices(priority) {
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
                    self.tool_jacobian_into(&current, &mut s.jacobian);
                    damped_least_squares_into(&s.jacobian, &twist, &mut s.solution);
                    qd.extend(s.solution.iter().copied());
                    kept_reference = Some(reference);
                } else {
                    let feedforward = Vector6::new(
                        linear_mps.x,
                        linear_mps.y,
                        linear_mps.z,
                        angular_radps.x,
                        angular_radps.y,
                        angular_radps.z,
                    );
                    let (solution, kept) =
                        self.prioritized_twist(&current, reference, &feedforward, priority, q);
                    qd.extend_from_slice(&solution);
                    kept_reference = Some(kept);
                }
            }
        }
        if let (Some(kept), ArmCommand::ToolTwist { reference, .. }) =
            (kept_reference, &mut self.control.arm)
        {
            *reference = kept;
        }
        // Fingers follow the gripper command, not the arm's.
        for (v, joint) in qd.iter_mut().zip(&self.robot.joints) {
            if joint.is_finger {
                *v = 0.0;
            }
        }
        let control = &self.control;
        saturate_joint_velocities(qd, &control.max_velocity, q, &control.limits, LIMIT_MARGIN);

        let omega = 2.0 * std::f64::consts::PI * SERVO_FREQUENCY_HZ;
        let (stiffness, damping) = (omega * omega, 2.0 * SERVO_DAMPING_RATIO * omega);
        s.gripper.clear();
        s.gripper
            .extend((0..n).map(|i| (self.gripper_goal(i), self.finger_touches(i))));
        let handle = self.robot.joint_handle;
        let Some((mb, _)) = self.world.multibody_joints.get_mut(handle) else {
            return;
        };
        let targets = &mut s.targets;
        targets.clear();
        for (i, joint) in self.robot.joints.iter_mut().enumerate() {
            let mut max_effort = joint.max_effort;
            if joint.is_finger {
                joint.target_vel = 0.0;
                let (goal, touching) = s.gripper[i];
                if let Some((goal, squeeze)) = goal {
                    joint.target_pos = gripper_target(
                        joint.target_pos,
                        goal,
                        q[i],
                        joint.max_velocity,
                        touching,
                        dt,
                    );
                    max_effort = max_effort.min(squeeze);
                }
            } else {
                joint.target_vel = qd[i];
                joint.target_pos += qd[i] * dt;
            }
            // `max`/`min`, not `clamp`: a state rapier has turned into non-numbers must reach
            // rapier's next (guarded) step, not panic here.
            joint.target_pos = joint
                .target_pos
                .max(q[i] - MAX_SERVO_LEAD)
                .min(q[i] + MAX_SERVO_LEAD);
            if let Some([lower, upper]) = joint.limits {
                joint.target_pos = joint.target_pos.clamp(lower, upper);
            }
            targets.push((joint.target_pos, joint.target_vel, max_effort));
        }
        // A `<mimic>` joint obeys its leader's target, not a command of its own.
        for i in 0..targets.len() {
            if let Some(m) = self.robot.joints[i].mimic {
                let (leader_pos, leader_vel, _) = targets[m.leader];
                targets[i].0 = m.of(leader_pos);
                targets[i].1 = leader_vel * m.multiplier;
                self.robot.joints[i].target_pos = targets[i].0;
                self.robot.joints[i].target_vel = targets[i].1;
            }
        }
        for (joint, &(target_pos, target_vel, max_effort)) in
            self.robot.joints.iter().zip(&*targets)
        {
            if let Some(link) = mb.link_mut(joint.link_id) {
                let axis = joint.axis();
                link.joint.data.set_motor(
                    axis,
                    f32_of(target_pos),
                    f32_of(target_vel),
                    f32_of(stiffness),
                    f32_of(damping),
                );
                link.joint
                    .data
                    .set_motor_max_force(axis, f32_of(max_effort.min(f64::from(f32::MAX))));
            }
        }
    }
}
