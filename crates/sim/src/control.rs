//! Control: the joint servos, and the commands that drive them (joint velocities, a tool twist
//! through damped least squares with a pose loop around it, the gripper's width and force).
//!
//! Commands are velocities, held until the next command. Once per step, before the physics,
//! `Sim::apply_commands` turns the held command into one servo target per joint: the target
//! advances by `q̇·dt`, may lead the joint by at most [`MAX_SERVO_LEAD`], and is written into
//! rapier's implicit multibody motor with stiffness `ω²` and damping `2ζω`
//! (`ω = 2π ·` [`SERVO_FREQUENCY_HZ`], `ζ =` [`SERVO_DAMPING_RATIO`]), its force capped at the
//! joint's effort limit.

use nalgebra::{Isometry3, Vector3, Vector6};

use crate::convert::f32_of;
use crate::error::{SimError, invalid};
use crate::kinematics::{
    damped_least_squares, integrate_twist, pose_error, saturate_joint_velocities,
};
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

/// What the arm's joints (all but the fingers) are told to do, held until the next command.
#[derive(Debug, Clone)]
pub(crate) enum ArmCommand {
    /// Every joint at this velocity, rad/s or m/s, in [`Sim::joint_names`] order.
    JointVelocity(Vec<f64>),
    /// The tool point at this world-frame twist; `reference` is the pose the twist has
    /// integrated to so far, which the pose loop pulls the tool towards.
    ToolTwist {
        linear_mps: Vector3<f64>,
        angular_radps: Vector3<f64>,
        reference: Isometry3<f64>,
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
}

impl Controller {
    /// Every joint held still (zero velocity), no gripper command, gravity compensated.
    pub(crate) fn new(joint_count: usize) -> Controller {
        Controller {
            arm: ArmCommand::JointVelocity(vec![0.0; joint_count]),
            gripper: None,
            gravity_compensation: true,
        }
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
        let reference = match &self.control.arm {
            ArmCommand::ToolTwist { reference, .. } => *reference,
            ArmCommand::JointVelocity(_) => self.tool_pose(),
        };
        self.control.arm = ArmCommand::ToolTwist {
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
        self.control.gripper = Some(GripperCommand {
            width_m,
            max_force_n,
        });
        Ok(())
    }

    /// Turns the held commands into servo targets and writes them into the multibody: the
    /// part of a step before the physics.
    pub(crate) fn apply_commands(&mut self) {
        let dt = self.dt_secs;
        let q = self.joint_positions();
        let n = self.robot.joints.len();
        let mut qd = match &self.control.arm {
            ArmCommand::JointVelocity(v) => v.clone(),
            ArmCommand::ToolTwist { .. } => vec![0.0; n],
        };
        if let ArmCommand::ToolTwist {
            linear_mps,
            angular_radps,
            reference,
        } = self.control.arm.clone()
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
            self.control.arm = ArmCommand::ToolTwist {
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
        let gripper = self.control.gripper;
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
        let mut targets = Vec::with_capacity(n);
        for (i, joint) in self.robot.joints.iter_mut().enumerate() {
            let mut max_effort = joint.max_effort;
            if joint.is_finger {
                if let Some(GripperCommand {
                    width_m,
                    max_force_n,
                }) = gripper
                {
                    #[allow(clippy::cast_precision_loss)]
                    let per_finger = width_m / finger_count as f64;
                    joint.target_pos = per_finger;
                    max_effort = max_effort.min(max_force_n);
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
        for (joint, (target_pos, target_vel, max_effort)) in self.robot.joints.iter().zip(targets) {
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
