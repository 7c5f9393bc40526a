//! Control: the joint servos, and the commands that drive them (joint velocities, a tool twist
//! through damped least squares with a pose loop around it, the gripper's width and force).
//!
//! Commands are velocities, held until the next command. Once per step, before the physics,
//! `Sim::apply_commands` turns the held command into one servo target per joint: the target
//! advances by `q̇·dt`, may lead the joint by at most [`MAX_SERVO_LEAD`], and is written into
//! rapier's implicit multibody motor with stiffness `ω²` and damping `2ζω`
//! (`ω = 2π ·` [`SERVO_FREQUENCY_HZ`], `ζ =` [`SERVO_DAMPING_RATIO`]), its force capped at the
//! joint's effort limit. The commands are this room; that per-step update is `control/servo.rs`.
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

mod servo;

use nalgebra::{DMatrix, DVector, Isometry3, Vector3, Vector6};
use smallvec::SmallVec;

use crate::error::{SimError, invalid};
use crate::kinematics::damped_inverse;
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
    /// Hand rapier every joint's limit constraint in every step, as it would build them by
    /// itself, instead of only those that can act (`limit_can_act`): the reference the tests
    /// compare the results of the two with. Tests only: a build has no such switch.
    #[cfg(test)]
    pub(crate) every_limit_constraint: bool,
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
            #[cfg(test)]
            every_limit_constraint: false,
        }
    }

    /// Whether a test asked for every limit constraint (`every_limit_constraint`); never
    /// outside the tests.
    pub(crate) fn every_limit_constraint(&self) -> bool {
        #[cfg(test)]
        return self.every_limit_constraint;
        #[cfg(not(test))]
        false
    }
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
}
