//! Servo processes: each running control strategy computes, once per tick,
//! a command for the axes it owns.

use crate::eval::Sensed;
use crate::vocab::{AxisLaw, Strategy, TaskFrame};
use taskgram_sim::nalgebra::{Isometry3, Vector3};

/// A command for this tick: per world axis (x, y, z, rx, ry, rz) a velocity,
/// or `None` when this servo leaves the axis alone.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Command {
    pub twist: [Option<f64>; 6],
    pub joint_velocities: Option<Vec<f64>>,
    pub gripper: Option<(f64, f64)>,
}

/// A strategy instance: what it remembers from its start.
#[derive(Debug, Clone)]
pub struct Servo {
    pub strategy: Strategy,
    world_from_tool_at_start: Isometry3<f64>,
}

impl Servo {
    pub fn start(strategy: &Strategy, sensed: &Sensed) -> Servo {
        Servo {
            strategy: strategy.clone(),
            world_from_tool_at_start: sensed.world_from_tool,
        }
    }

    pub fn command(&self, s: &Sensed) -> Command {
        match &self.strategy {
            Strategy::Cartesian { frame, axes } => self.cartesian(*frame, axes, s),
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

    fn cartesian(&self, frame: TaskFrame, axes: &[Option<AxisLaw>; 6], s: &Sensed) -> Command {
        // Work in the task frame: its rotation is the world's, or the tool's
        // at the start of the servo (a fixed frame, so laws do not chase a
        // rotating tool).
        let rot = match frame {
            TaskFrame::World => taskgram_sim::nalgebra::UnitQuaternion::identity(),
            TaskFrame::Tool => self.world_from_tool_at_start.rotation,
        };
        let start = self.world_from_tool_at_start.translation.vector;
        let pos = rot.inverse() * s.tool_position();
        let start_task = rot.inverse() * start;
        // The force the tool applies is minus what the environment exerts.
        let applied = rot.inverse() * (-s.force_world_n);
        let applied_torque = rot.inverse() * (-s.torque_world_nm);
        let mut lin = Vector3::zeros();
        let mut ang = Vector3::zeros();
        let mut owned = [false; 6];
        for (i, law) in axes.iter().enumerate() {
            let Some(law) = law else { continue };
            owned[i] = true;
            let (r, r0, f) = if i < 3 {
                (pos[i], start_task[i], applied[i])
            } else {
                (0.0, 0.0, applied_torque[i - 3])
            };
            let v = match law {
                AxisLaw::Hold => 0.0,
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
                    set_n,
                    q,
                    k,
                    offset,
                    max_speed,
                } => {
                    let dr = r0 + offset - r;
                    (q * (k * dr - (f - set_n))).clamp(-max_speed, *max_speed)
                }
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
            // A tool-frame law mixes world axes: it owns them all.
            TaskFrame::Tool => {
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
