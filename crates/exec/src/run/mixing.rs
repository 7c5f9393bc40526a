//! Command mixing: the running servos' commands merged into one command for
//! the arm and one for the gripper. Parallel branches own disjoint axes (the
//! static check of [`crate::conflicts`]), so per axis at most one servo speaks;
//! an axis nobody commands is held.

use crate::servo::Command;
use crate::vocab::Plans;
use taskgram_language::TaskId;
use taskgram_record as rec;
use taskgram_sim::nalgebra::Vector3;
use taskgram_sim::{Sim, SimError};

/// This tick's merged command.
#[derive(Debug, Clone, Default)]
pub(crate) struct Mixed {
    /// Per world axis (x, y, z, rx, ry, rz): m/s and rad/s; 0 where nobody commands.
    pub twist: [f64; 6],
    /// A joint-space servo's velocities, rad/s: they replace the twist.
    pub joints: Option<Vec<f64>>,
    /// `(width m, force N)` of a gripper servo.
    pub gripper: Option<(f64, f64)>,
    /// What each servo commanded, for the recording.
    pub servo_commands: Vec<rec::ServoCommand>,
}

/// Merges the servos' commands per axis; later servos win an axis two command (which the
/// static check rules out between parallel branches).
pub(crate) fn mix(commands: &[(TaskId, Command)], plans: &Plans) -> Mixed {
    let mut m = Mixed::default();
    for (t, c) in commands {
        for (i, v) in c.twist.iter().enumerate() {
            if let Some(v) = v {
                m.twist[i] = *v;
            }
        }
        if let Some(q) = &c.joint_velocities {
            m.joints = Some(q.clone());
        }
        if c.gripper.is_some() {
            m.gripper = c.gripper;
        }
        let axis = |i: usize| c.twist[i].unwrap_or(0.0);
        m.servo_commands.push(rec::ServoCommand {
            task: plans.task(*t).name.clone(),
            linear_mps: [axis(0), axis(1), axis(2)],
            angular_radps: [axis(3), axis(4), axis(5)],
        });
    }
    m
}

impl Mixed {
    /// Sends the command to the simulator: the joint velocities or the tool twist, then
    /// the gripper's (held open once a fault has made it let go).
    pub(crate) fn apply(&self, sim: &mut Sim, gripper_released: bool) -> Result<(), SimError> {
        match &self.joints {
            Some(q) => sim.command_joint_velocities(q)?,
            None => sim.command_tool_twist(
                Vector3::new(self.twist[0], self.twist[1], self.twist[2]),
                Vector3::new(self.twist[3], self.twist[4], self.twist[5]),
            ),
        }
        match (gripper_released, self.gripper) {
            (true, _) => sim.command_gripper(1.0, 200.0),
            (false, Some((w, f))) => sim.command_gripper(w, f),
            (false, None) => Ok(()),
        }
    }
}
