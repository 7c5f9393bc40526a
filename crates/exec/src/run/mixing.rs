//! Command mixing: the running servos' commands merged into one command for
//! the arm and one for the gripper. Parallel branches own disjoint axes (the
//! static check of [`crate::conflicts`]), so per axis at most one servo speaks;
//! an axis nobody commands is held.
//!
//! The servos' axis roles ([`AxisRole`]) become the twist's priorities: each commanded or free
//! axis of a task frame is a direction in the world (the frame's axis turned into the world,
//! linear or angular), the rest are held with the lowest priority
//! ([`taskgram_sim::TwistPriority`]).

use crate::servo::{AxisRole, Command};
use crate::vocab::{AXIS_NAMES, Plans};
use taskgram_language::TaskId;
use taskgram_record as rec;
use taskgram_sim::nalgebra::{UnitQuaternion, Vector3, Vector6};
use taskgram_sim::{Sim, SimError, TwistPriority};

/// This tick's merged command.
#[derive(Debug, Clone, Default)]
pub(crate) struct Mixed {
    /// Per world axis (x, y, z, rx, ry, rz): m/s and rad/s; 0 where nobody commands.
    pub twist: [f64; 6],
    /// A joint-space servo's velocities, rad/s: they replace the twist.
    pub joints: Option<Vec<f64>>,
    /// `(width m, force N)` of a gripper servo.
    pub gripper: Option<(f64, f64)>,
    /// The twist's directions: commanded first, free left alone, the rest held.
    pub priority: TwistPriority,
    /// Which task commands which axis of its frame (the commanded directions, named), for
    /// the check that the arm can do them when they change.
    pub commanded_axes: CommandedAxes,
}

/// `(task, axis of its frame)` per commanded direction: at most six, on the stack.
pub(crate) type CommandedAxes = smallvec::SmallVec<[(TaskId, usize); 6]>;

/// Merges the servos' commands per axis; later servos win an axis two command (which the
/// static check rules out between parallel branches).
pub(crate) fn mix(commands: &[(TaskId, Command)]) -> Mixed {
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
        let axes = c.frame_axes.unwrap_or_else(UnitQuaternion::identity);
        for (i, role) in c.roles.iter().enumerate() {
            let direction = || world_direction(&axes, i);
            match role {
                AxisRole::Commanded => {
                    m.priority.commanded.push(direction());
                    m.commanded_axes.push((*t, i));
                }
                AxisRole::Free => m.priority.free.push(direction()),
                AxisRole::Unowned | AxisRole::HeldIfAble => {}
            }
        }
    }
    m
}

/// What each servo commanded, for the recording: built only on the ticks that are logged.
pub(crate) fn servo_commands(
    commands: &[(TaskId, Command)],
    plans: &Plans,
) -> Vec<rec::ServoCommand> {
    commands
        .iter()
        .map(|(t, c)| {
            let axis = |i: usize| c.twist[i].unwrap_or(0.0);
            rec::ServoCommand {
                task: plans.task(*t).name.clone(),
                linear_mps: [axis(0), axis(1), axis(2)],
                angular_radps: [axis(3), axis(4), axis(5)],
            }
        })
        .collect()
}

/// Axis `i` (x, y, z, rx, ry, rz) of a frame with the world rotation `axes`, as a twist
/// direction `[linear; angular]` in the world.
fn world_direction(axes: &UnitQuaternion<f64>, i: usize) -> Vector6<f64> {
    let mut unit = Vector3::zeros();
    unit[i % 3] = 1.0;
    let d = axes * unit;
    if i < 3 {
        Vector6::new(d.x, d.y, d.z, 0.0, 0.0, 0.0)
    } else {
        Vector6::new(0.0, 0.0, 0.0, d.x, d.y, d.z)
    }
}

/// The commanded axes the arm cannot do at its configuration now, as a sentence: the task,
/// its axes and frame, how many independent tool motions they need and how many the arm's
/// joints give along them. `None` when it can do them all (or a joint servo runs).
pub(crate) fn uncontrollable(
    commands: &[(TaskId, Command)],
    mixed: &Mixed,
    plans: &Plans,
    sim: &Sim,
) -> Option<String> {
    if mixed.joints.is_some() || mixed.priority.commanded.is_empty() {
        return None;
    }
    let needed = mixed.priority.commanded.len();
    let rank = sim.twist_rank(&mixed.priority.commanded);
    if rank >= needed {
        return None;
    }
    let tasks: Vec<String> = commands
        .iter()
        .filter(|(_, c)| c.roles.contains(&AxisRole::Commanded))
        .map(|(t, c)| {
            let axes: Vec<&str> = (0..6)
                .filter(|i| c.roles[*i] == AxisRole::Commanded)
                .map(|i| AXIS_NAMES[i])
                .collect();
            let frame = if c.frame_axes.is_some() {
                "its task frame"
            } else {
                "the world frame"
            };
            format!(
                "`{}` commands {} in {frame}",
                plans.task(*t).name,
                axes.join(", ")
            )
        })
        .collect();
    Some(format!(
        "the arm cannot do what its task asks: {}, {needed} independent tool motions, but at \
         this configuration its {} joints that move the tool give only {rank} along them; \
         leave out the axes the task need not control (they are then held as far as the arm \
         can) or release one with `free`",
        tasks.join("; "),
        sim.tool_joint_count()
    ))
}

impl Mixed {
    /// Sends the command to the simulator: the joint velocities or the tool twist, then
    /// the gripper's (held open once a fault has made it let go).
    pub(crate) fn apply(&self, sim: &mut Sim, gripper_released: bool) -> Result<(), SimError> {
        match &self.joints {
            Some(q) => sim.command_joint_velocities(q)?,
            None => sim.command_tool_twist_with(
                Vector3::new(self.twist[0], self.twist[1], self.twist[2]),
                Vector3::new(self.twist[3], self.twist[4], self.twist[5]),
                &self.priority,
            ),
        }
        match (gripper_released, self.gripper) {
            (true, _) => sim.open_gripper(200.0),
            (false, Some((w, f))) => sim.command_gripper(w, f),
            (false, None) => Ok(()),
        }
    }
}
