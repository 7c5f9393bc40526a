//! Servo processes: each running control strategy computes, once per tick,
//! a command for the axes it owns.
//!
//! A Cartesian strategy's laws are constraint equations on the axes of its task frame
//! ([`TaskFrame`]), whose pose is read every tick (`world`, `start`: fixed; `tool`, an object:
//! as they are now). On a translation axis `r` is the tool point's coordinate along the axis;
//! on a rotation axis it is a component, in the frame's axes, of a rotation vector (axis ×
//! angle): the tool's rotation since the servo started, or from the frame's reference
//! orientation ([`reference_orientation`]) for an absolute `position`. Forces and torques are
//! what the tool applies, minus what the sensor reads the environment exert, the torque about
//! the tool point. The velocities the laws give are turned back into a world-frame twist
//! about the tool point.
//!
//! A command also says what each axis of its frame is to the controller ([`AxisRole`]): a law
//! the program gave is commanded, and the arm does those first; an implicit hold (`move_to`'s
//! orientation, `hold()`) and every axis nobody commands are held only as far as the arm can
//! besides; a `free` axis is neither. The mixer turns the roles into directions in the world
//! ([`crate::run`]'s `mixing`), the simulator solves them in that order
//! (`taskgram_sim::TwistPriority`).

use crate::eval::Sensed;
use crate::vocab::{AxisLaw, Strategy, TaskFrame, reference_orientation};
use taskgram_sim::Sim;
use taskgram_sim::nalgebra::{Isometry3, UnitQuaternion, Vector3};

/// What a servo does with one axis of its task frame, for the controller's priorities.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum AxisRole {
    /// Not this servo's axis.
    #[default]
    Unowned,
    /// A law the program gave (every `comply` axis, `move_to`'s x, y, z): done first.
    Commanded,
    /// An implicit hold (`move_to`'s orientation, `hold()`): held as far as the arm can.
    HeldIfAble,
    /// Released by `free`: neither commanded nor held.
    Free,
}

/// A command for this tick: per world axis (x, y, z, rx, ry, rz) a velocity,
/// or `None` when this servo leaves the axis alone.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Command {
    pub twist: [Option<f64>; 6],
    /// Per axis of the task frame (x, y, z, rx, ry, rz): what the servo does with it.
    pub roles: [AxisRole; 6],
    /// The task frame's axes in the world (`world_from_frame`'s rotation) this tick, in which
    /// `roles` are named; `None` for the world's.
    pub frame_axes: Option<UnitQuaternion<f64>>,
    pub joint_velocities: Option<Vec<f64>>,
    pub gripper: Option<(f64, f64)>,
}

/// A strategy instance: what it remembers from its start.
#[derive(Debug, Clone)]
pub struct Servo {
    pub strategy: Strategy,
    world_from_tool_at_start: Isometry3<f64>,
    /// An object frame's pose when the servo started: the frame of an object that has left
    /// the world since.
    world_from_object_at_start: Option<Isometry3<f64>>,
}

impl Servo {
    pub fn start(strategy: &Strategy, sensed: &Sensed, sim: &Sim) -> Servo {
        let world_from_object_at_start = match strategy {
            Strategy::Cartesian {
                frame: TaskFrame::Object(name),
                ..
            } => sim.object_pose(name),
            _ => None,
        };
        Servo {
            strategy: strategy.clone(),
            world_from_tool_at_start: sensed.world_from_tool,
            world_from_object_at_start,
        }
    }

    /// The pose of the task frame this tick (`world_from_frame`); `None` for the world frame
    /// (and for strategies without one).
    pub fn frame_pose(&self, s: &Sensed, sim: &Sim) -> Option<Isometry3<f64>> {
        let Strategy::Cartesian { frame, .. } = &self.strategy else {
            return None;
        };
        match frame {
            TaskFrame::World => None,
            TaskFrame::Tool => Some(s.world_from_tool),
            TaskFrame::Start => Some(self.world_from_tool_at_start),
            TaskFrame::Object(name) => sim
                .object_pose(name)
                .or(self.world_from_object_at_start)
                .or(Some(Isometry3::identity())),
        }
    }

    /// The rotation of the task frame this tick, in whose axes the task's goal and invariant
    /// read force, torque and velocity components; `None` for the world's.
    pub fn axes(&self, s: &Sensed, sim: &Sim) -> Option<UnitQuaternion<f64>> {
        self.frame_pose(s, sim).map(|p| p.rotation)
    }

    pub fn command(&self, s: &Sensed, sim: &Sim) -> Command {
        match &self.strategy {
            Strategy::Cartesian {
                frame,
                axes,
                held_if_able,
            } => {
                let frame_pose = self.frame_pose(s, sim);
                let mut command = self.cartesian(frame, frame_pose, axes, s);
                for (i, law) in axes.iter().enumerate() {
                    command.roles[i] = match law {
                        None => AxisRole::Unowned,
                        Some(AxisLaw::Free) => AxisRole::Free,
                        Some(_) if held_if_able[i] => AxisRole::HeldIfAble,
                        Some(_) => AxisRole::Commanded,
                    };
                }
                command.frame_axes = frame_pose.map(|p| p.rotation);
                command
            }
            Strategy::Joint {
                target,
                speed,
                gain,
            } => {
                let qd = s
                    .joint_positions
                    .iter()
                    .enumerate()
                    .map(|(i, q)| match target.get(i) {
                        Some(t) => (gain * (t - q)).clamp(-speed, *speed),
                        None => 0.0,
                    })
                    .collect();
                Command {
                    joint_velocities: Some(qd),
                    ..Command::default()
                }
            }
            Strategy::Gripper { width_m, force_n } => Command {
                gripper: Some((*width_m, *force_n)),
                ..Command::default()
            },
        }
    }

    fn cartesian(
        &self,
        frame: &TaskFrame,
        frame_pose: Option<Isometry3<f64>>,
        axes: &[Option<AxisLaw>; 6],
        s: &Sensed,
    ) -> Command {
        // Work in the task frame: its rotation and origin this tick (the world's: identity and
        // zero, which leave every number as it is).
        let rot = frame_pose.map_or_else(UnitQuaternion::identity, |p| p.rotation);
        let origin = frame_pose.map_or_else(Vector3::zeros, |p| p.translation.vector);
        let start = self.world_from_tool_at_start.translation.vector;
        let pos = rot.inverse() * (s.tool_position() - origin);
        let start_task = rot.inverse() * (start - origin);
        // The force the tool applies is minus what the environment exerts; the torque is about
        // the tool point, the point the rotations turn about.
        let applied = rot.inverse() * (-s.force_world_n);
        let applied_torque = rot.inverse() * (-s.torque_at_tool_world_nm);
        // The rotation since the start and, for absolute `position` laws, from the frame's
        // reference orientation, as rotation vectors in the frame's axes.
        let tool_rotation = s.world_from_tool.rotation;
        let turned = rot.inverse()
            * (tool_rotation * self.world_from_tool_at_start.rotation.inverse()).scaled_axis();
        let absolute_rotation = || {
            rot.inverse() * (tool_rotation * reference_orientation(&rot).inverse()).scaled_axis()
        };
        let mut lin = Vector3::zeros();
        let mut ang = Vector3::zeros();
        let mut owned = [false; 6];
        for (i, law) in axes.iter().enumerate() {
            let Some(law) = law else { continue };
            owned[i] = true;
            let v = if i < 3 {
                translation_law(law, pos[i], start_task[i], applied[i])
            } else {
                let j = i - 3;
                let absolute = matches!(
                    law,
                    AxisLaw::Position {
                        relative: false,
                        ..
                    }
                );
                let angle = if absolute {
                    absolute_rotation()[j]
                } else {
                    turned[j]
                };
                rotation_law(law, angle, applied_torque[j])
            };
            if i < 3 { lin[i] = v } else { ang[i - 3] = v }
        }
        let lin_w = rot * lin;
        let ang_w = rot * ang;
        let mut twist = [None; 6];
        match frame {
            TaskFrame::World => {
                for i in 0..6 {
                    if owned[i] {
                        twist[i] = Some(if i < 3 { lin_w[i] } else { ang_w[i - 3] });
                    }
                }
            }
            // A law in any other frame mixes world axes: it owns them all.
            TaskFrame::Tool | TaskFrame::Start | TaskFrame::Object(_) => {
                for i in 0..3 {
                    twist[i] = Some(lin_w[i]);
                    twist[i + 3] = Some(ang_w[i]);
                }
            }
        }
        Command {
            twist,
            ..Command::default()
        }
    }
}

/// A law on a translation axis: `r` the tool point's coordinate, `r0` the start's, `f` the force
/// the tool applies along the axis. m/s.
fn translation_law(law: &AxisLaw, r: f64, r0: f64, f: f64) -> f64 {
    match law {
        AxisLaw::Hold | AxisLaw::Free => 0.0,
        AxisLaw::Velocity(v) => *v,
        AxisLaw::Position {
            target,
            relative,
            gain,
            max_speed,
        } => {
            let goal = if *relative { r0 + target } else { *target };
            (gain * (goal - r)).clamp(-max_speed, *max_speed)
        }
        AxisLaw::Force {
            set,
            q,
            k,
            offset,
            max_speed,
        } => {
            let dr = r0 + offset - r;
            (q * (k * dr - (f - set))).clamp(-max_speed, *max_speed)
        }
    }
}

/// A law on a rotation axis: `angle` the component of the rotation (since the start, or from
/// the reference orientation for an absolute `position`), `torque` the torque the tool applies
/// about the axis at the tool point. rad/s.
fn rotation_law(law: &AxisLaw, angle: f64, torque: f64) -> f64 {
    match law {
        AxisLaw::Hold | AxisLaw::Free => 0.0,
        AxisLaw::Velocity(v) => *v,
        AxisLaw::Position {
            target,
            gain,
            max_speed,
            ..
        } => (gain * (target - angle)).clamp(-max_speed, *max_speed),
        AxisLaw::Force {
            set,
            q,
            k,
            offset,
            max_speed,
        } => {
            let dtheta = offset - angle;
            (q * (k * dtheta - (torque - set))).clamp(-max_speed, *max_speed)
        }
    }
}
