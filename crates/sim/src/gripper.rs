//! The gripper: which joints beyond the F/T sensor are its fingers or its jaw, and how a width
//! becomes their targets and their positions a width.
//!
//! Two kinds, found in the URDF when the robot is loaded ([`find`]):
//!
//! - **Parallel fingers**: every prismatic joint beyond the sensor link. The width is the sum
//!   of their positions (each finger's distance from the centre line, as the bundled UR5e
//!   gripper and the Panda's hand define them); a commanded width `W` sends each finger to
//!   `W / n`. Widths from `n·max(lower)` to `n·min(upper)` can be commanded.
//! - **A revolute jaw** (the SO-100's): when there are no prismatic fingers, the one revolute
//!   or continuous joint beyond the sensor link that is not on the chain to the tool and
//!   mimics no other (its `<mimic>` followers move with it). The jaw is **closed** at its
//!   limit nearer the URDF's zero (the SO-100's −0.2 rad, where its moving jaw meets the fixed
//!   one), or at 0 without limits, and opens towards the other limit. Its **reach** `r` is the
//!   distance from the jaw's axis to the tool point (on the SO-100 scenarios, the ball at the
//!   fixed jaw's tip), read from the URDF at its zero configuration; the tool is not on the
//!   jaw, so it does not change as the jaw turns. The **width** is the chord the jaw's tip
//!   point (at the reach) sweeps from closed: `W = 2·r·sin(Δθ/2)`, `Δθ` the jaw's angle from
//!   closed towards open: with the jaws meeting at the tool point when closed, the distance
//!   between the moving jaw's tip and the fixed jaw's. A commanded `W` turns the jaw to
//!   `Δθ = 2·asin(W / 2r)`; widths up to the one at the open limit (or at half a turn, if
//!   that comes first) can be commanded. A squeeze limit `F` per finger, N, becomes the torque
//!   `F·r` at the jaw's joint. An arm with more than one such joint (a hand of several
//!   revolute fingers) has no gripper for [`crate::Sim::command_gripper`].
//!
//! Either way the target moves towards the commanded one no faster than each joint's URDF
//! `<limit velocity>` (`control.rs`), and the motor's force stays within its `<limit effort>`.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{Isometry3, Vector3};
use rapier3d_urdf::urdf_rs::{JointType, Robot};

use crate::robot::ActuatedJoint;

/// A revolute jaw: its joint, its reach and which way it opens (see the module's docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Jaw {
    /// The jaw's joint, an index into the robot's movable joints.
    pub(crate) joint: usize,
    /// The distance from the jaw's axis to the tool point, m.
    pub(crate) reach_m: f64,
    /// The jaw's angle when closed, rad.
    pub(crate) closed_rad: f64,
    /// `1` when the jaw opens towards larger angles, `−1` towards smaller.
    pub(crate) opening_sign: f64,
    /// How far the jaw can open from closed, rad: to its other limit, at most half a turn.
    pub(crate) max_opening_rad: f64,
}

impl Jaw {
    /// The width at the jaw's angle `angle_rad`: `2·r·sin(Δθ/2)`, negative when the jaw is
    /// past closed.
    pub(crate) fn width_m(&self, angle_rad: f64) -> f64 {
        let opening = self.opening_sign * (angle_rad - self.closed_rad);
        2.0 * self.reach_m * (0.5 * opening).sin()
    }

    /// The jaw's angle for the width `width_m` (within [`Jaw::max_width_m`]).
    pub(crate) fn angle_rad(&self, width_m: f64) -> f64 {
        let ratio = (width_m / (2.0 * self.reach_m)).clamp(-1.0, 1.0);
        self.closed_rad + self.opening_sign * 2.0 * ratio.asin()
    }

    /// The widest the jaw opens, m.
    pub(crate) fn max_width_m(&self) -> f64 {
        2.0 * self.reach_m * (0.5 * self.max_opening_rad).sin()
    }
}

/// The robot's gripper, if it has one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Gripper {
    /// Prismatic fingers: every joint marked [`ActuatedJoint::is_finger`].
    Fingers,
    /// A revolute jaw (and its mimic followers, marked as fingers too).
    Jaw(Jaw),
}

/// Finds the gripper among `joints` (their mimics resolved) and marks its joints as fingers.
/// `beyond_sensor` is the sensor link's subtree; `zero_frames` every link's frame at the
/// URDF's zero configuration.
pub(crate) fn find(
    robot: &Robot,
    joints: &mut [ActuatedJoint],
    beyond_sensor: &BTreeSet<String>,
    zero_frames: &BTreeMap<String, Isometry3<f64>>,
    tool_link: &str,
) -> Option<Gripper> {
    let child_of = |name: &str| {
        robot
            .joints
            .iter()
            .find(|j| j.name == name)
            .map(|j| j.child.link.as_str())
    };
    let beyond = |j: &ActuatedJoint| child_of(&j.name).is_some_and(|l| beyond_sensor.contains(l));
    let mut fingers = false;
    for joint in joints.iter_mut() {
        if joint.prismatic && beyond(joint) {
            joint.is_finger = true;
            fingers = true;
        }
    }
    if fingers {
        return Some(Gripper::Fingers);
    }
    let candidate = |j: &ActuatedJoint| !j.prismatic && !j.on_tool_chain && beyond(j);
    let leaders: Vec<usize> = (0..joints.len())
        .filter(|i| candidate(&joints[*i]) && joints[*i].mimic.is_none())
        .collect();
    let [jaw] = leaders[..] else {
        return None;
    };
    let urdf_joint = robot.joints.iter().find(|j| j.name == joints[jaw].name)?;
    let child_frame = zero_frames.get(&urdf_joint.child.link)?;
    let tool_point = zero_frames.get(tool_link)?.translation.vector;
    let axis_world = (child_frame.rotation * Vector3::from(urdf_joint.axis.xyz.0)).normalize();
    let from_axis = tool_point - child_frame.translation.vector;
    let reach_m = (from_axis - axis_world * axis_world.dot(&from_axis)).norm();
    if !(reach_m.is_finite() && reach_m > 0.0) {
        return None;
    }
    let (closed_rad, opening_sign, max_opening_rad) = match joints[jaw].limits {
        Some([lower, upper]) if urdf_joint.joint_type != JointType::Continuous => {
            if lower.abs() <= upper.abs() {
                (lower, 1.0, upper - lower)
            } else {
                (upper, -1.0, upper - lower)
            }
        }
        _ => (0.0, 1.0, std::f64::consts::PI),
    };
    for (i, joint) in joints.iter_mut().enumerate() {
        if i == jaw || (candidate(joint) && joint.mimic.is_some_and(|m| m.leader == jaw)) {
            joint.is_finger = true;
        }
    }
    Some(Gripper::Jaw(Jaw {
        joint: jaw,
        reach_m,
        closed_rad,
        opening_sign,
        max_opening_rad: max_opening_rad.min(std::f64::consts::PI),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn so100_like() -> Jaw {
        Jaw {
            joint: 5,
            reach_m: 0.083,
            closed_rad: -0.2,
            opening_sign: 1.0,
            max_opening_rad: 2.2,
        }
    }

    #[test]
    fn a_jaw_width_is_the_chord_its_tip_sweeps_from_closed() {
        let jaw = so100_like();
        assert_eq!(jaw.width_m(-0.2), 0.0);
        // A quarter turn open: the tip is r·√2 from where it was.
        let quarter = -0.2 + std::f64::consts::FRAC_PI_2;
        assert!((jaw.width_m(quarter) - 0.083 * 2f64.sqrt()).abs() < 1e-12);
        assert!(jaw.width_m(-0.3) < 0.0, "past closed reads negative");
        for w in [0.0, 0.01, 0.05, 0.1, jaw.max_width_m()] {
            assert!((jaw.width_m(jaw.angle_rad(w)) - w).abs() < 1e-12, "{w}");
        }
        assert!((jaw.angle_rad(jaw.max_width_m()) - 2.0).abs() < 1e-9);
    }

    #[test]
    fn a_jaw_closed_at_its_upper_limit_opens_towards_smaller_angles() {
        let jaw = Jaw {
            closed_rad: 0.1,
            opening_sign: -1.0,
            max_opening_rad: 1.6,
            ..so100_like()
        };
        assert!(jaw.angle_rad(0.03) < 0.1);
        assert!((jaw.width_m(jaw.angle_rad(0.03)) - 0.03).abs() < 1e-12);
    }
}
