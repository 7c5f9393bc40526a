//! The servo update, once per step before the physics: the held command turned into one
//! servo target per joint and written into rapier's multibody motors (see the parent module
//! for the laws and for which solve a twist takes).

use nalgebra::{DMatrix, DVector, Isometry3, Vector6};

use crate::convert::f32_of;
use crate::gripper::Gripper;
use crate::kinematics::{
    FIXED_SOLVE_JOINTS, JointVector, TaskRows, damped_least_squares_into, integrate_twist,
    pose_error, prioritized_least_squares, prioritized_least_squares_fixed,
    saturate_joint_velocities,
};
use crate::sim::Sim;

use super::{
    ArmCommand, CARTESIAN_GAIN_PER_S, LIMIT_MARGIN, MAX_CARTESIAN_ERROR, MAX_SERVO_LEAD,
    POSTURE_GAIN_PER_S, SERVO_DAMPING_RATIO, SERVO_FREQUENCY_HZ, ServoScratch, TwistPriority,
};

impl Sim {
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
        let dt32 = f32_of(dt);
        for (joint, &(target_pos, target_vel, max_effort)) in
            self.robot.joints.iter().zip(&*targets)
        {
            if let Some(link) = mb.link_mut(joint.link_id) {
                let axis = joint.axis();
                let target_vel = f32_of(target_vel);
                if joint.hard_limits {
                    let q = link.joint.coords()[joint.coord_index()];
                    let data = &mut link.joint.data;
                    let limits = data.limits[axis as usize];
                    let margin = if joint.prismatic {
                        LIMIT_CONSTRAINT_MARGIN_M
                    } else {
                        LIMIT_CONSTRAINT_MARGIN_RAD
                    };
                    let can_act = self.control.every_limit_constraint()
                        || limit_can_act([limits.min, limits.max], q, target_vel, dt32, margin);
                    data.limit_axes.set(axis.into(), can_act);
                }
                link.joint.data.set_motor(
                    axis,
                    f32_of(target_pos),
                    target_vel,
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

/// How far inside its position limits a revolute joint must be, rad, for the servo update to
/// leave rapier's limit constraint out of the next step ([`limit_can_act`]).
pub(crate) const LIMIT_CONSTRAINT_MARGIN_RAD: f32 = 0.05;
/// The same for a prismatic joint, m.
pub(crate) const LIMIT_CONSTRAINT_MARGIN_M: f32 = 0.005;

/// Whether rapier's position-limit constraint of a joint at `q` (rapier's f32 coordinate) with
/// the motor's `target_vel` can act in the coming step of `dt` s, `margin` inside `limits`.
///
/// rapier builds that constraint in every step (an LU solve with the multibody's mass matrix,
/// and a row in every solver iteration), but it pushes only on a joint already past a limit
/// (its impulse bounds are zero otherwise), and it clamps the motor's target velocity to what
/// reaches the limit in one step. A joint more than `margin` inside both limits whose target
/// velocity moves it less than half the margin in the step is neither, in any substep, unless
/// it moves faster than `margin / (2 dt)` (25 rad/s or 2.5 m/s at 1 kHz) against its motor's
/// target: then the constraint is left out, and the step's result is the same to the bit.
/// Otherwise, and for a coordinate that is not a number, it stays.
pub(crate) fn limit_can_act(
    limits: [f32; 2],
    q: f32,
    target_vel: f32,
    dt: f32,
    margin: f32,
) -> bool {
    let [lower, upper] = limits;
    let well_inside = lower + margin <= q && q + margin <= upper;
    let slow = target_vel.abs() * dt <= 0.5 * margin;
    !(well_inside && slow)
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

#[cfg(test)]
mod tests {
    use super::{LIMIT_CONSTRAINT_MARGIN_RAD, limit_can_act};
    use crate::{RobotSpec, Sim, WorldSpec};
    use std::path::Path;

    const DT: f32 = 0.001;
    const M: f32 = LIMIT_CONSTRAINT_MARGIN_RAD;

    #[test]
    fn a_limit_can_act_near_it_past_it_or_at_speed_and_not_well_inside() {
        let limits = [-1.0, 1.0];
        assert!(!limit_can_act(limits, 0.0, 0.0, DT, M));
        assert!(
            !limit_can_act(limits, 0.9, 3.0, DT, M),
            "3 rad/s is 3 mrad a step"
        );
        assert!(limit_can_act(limits, 0.96, 0.0, DT, M), "inside the margin");
        assert!(
            limit_can_act(limits, -0.96, 0.0, DT, M),
            "the lower one too"
        );
        assert!(limit_can_act(limits, 1.2, 0.0, DT, M), "past it");
        assert!(limit_can_act(limits, 0.0, 30.0, DT, M), "a step of 30 mrad");
        assert!(limit_can_act(limits, f32::NAN, 0.0, DT, M));
        assert!(limit_can_act(limits, 0.0, f32::NAN, DT, M));
        assert!(
            limit_can_act([0.0, 0.08], 0.04, 0.0, DT, M),
            "a range under two margins"
        );
    }

    fn gripper_arm() -> Sim {
        let spec = WorldSpec::with_robot(RobotSpec::ur5e_gripper());
        Sim::new(&spec, Path::new(".")).expect("the bundled world loads")
    }

    fn elbow(sim: &Sim) -> usize {
        let names = sim.joint_names();
        names
            .iter()
            .position(|n| n == "elbow_joint")
            .expect("the UR5e has an elbow")
    }

    /// Whether rapier's joint `j` has its limit constraint this step.
    fn limit_on(sim: &Sim, j: usize) -> bool {
        let joint = &sim.robot.joints[j];
        let link = sim
            .multibody()
            .link(joint.link_id)
            .expect("the joint's link");
        link.joint.data.limit_axes.contains(joint.axis().into())
    }

    /// Joint positions after each of `steps` steps: the elbow driven at 2 rad/s towards its
    /// lower limit (the servo's soft limit stops it short), the gripper opened to its fingers'
    /// limits, then closed on nothing. With the elbow's and the fingers' limit constraints at
    /// the last step and, halfway, with the fingers open.
    fn drive_into_limits(every: bool, steps: usize) -> (Vec<Vec<f64>>, [bool; 2], [bool; 2]) {
        let mut sim = gripper_arm();
        sim.control.every_limit_constraint = every;
        let e = elbow(&sim);
        let finger = sim
            .robot
            .joints
            .iter()
            .position(|j| j.is_finger && j.hard_limits);
        let finger = finger.expect("a finger with limits");
        let mut qd = vec![0.0; sim.joint_names().len()];
        qd[e] = -2.0;
        sim.command_joint_velocities(&qd).expect("one per joint");
        sim.open_gripper(20.0).expect("it has a gripper");
        let mut out = Vec::with_capacity(steps);
        let mut open = [false; 2];
        for step in 0..steps {
            if step == steps / 2 {
                open = [limit_on(&sim, e), limit_on(&sim, finger)];
                sim.command_gripper(0.0, 20.0).expect("closes");
            }
            sim.step();
            out.push(sim.joint_positions());
        }
        (out, open, [limit_on(&sim, e), limit_on(&sim, finger)])
    }

    #[test]
    fn leaving_out_the_limits_that_cannot_act_changes_no_bit() {
        const STEPS: usize = 3000;
        let (lazy, lazy_open, lazy_end) = drive_into_limits(false, STEPS);
        let (every, every_open, every_end) = drive_into_limits(true, STEPS);
        for (step, (a, b)) in lazy.iter().zip(&every).enumerate() {
            let same = a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
            assert!(same, "step {step}: {a:?} against {b:?}");
        }
        // Both kinds were exercised: the elbow, far from its limits, without its constraint;
        // an open finger, at its limit, with it.
        assert_eq!(every_open, [true, true]);
        assert_eq!(every_end, [true, true]);
        assert_eq!(
            lazy_open,
            [false, true],
            "elbow and finger, the gripper open"
        );
        assert!(!lazy_end[0], "the elbow stopped short of its limit");
        let sim = gripper_arm();
        let [lower, _] = sim.joint_limits()[elbow(&sim)].expect("the elbow has limits");
        let last = lazy[STEPS - 1][elbow(&sim)];
        assert!(
            last > lower + f64::from(LIMIT_CONSTRAINT_MARGIN_RAD),
            "{last} against {lower}"
        );
    }
}
