//! The arm's state as the simulator reads it off the multibody: joint positions and
//! velocities, tool and sensor poses and twist, the gripper's width, the tool Jacobian.

use nalgebra::{DMatrix, Isometry3, Vector3};
use rapier3d::dynamics::Multibody;

use super::{ActuatedJoint, LinkFrame};
use crate::convert::{vec_from_na, vec_to_na};
use crate::gripper::Gripper;
use crate::sim::Sim;

impl Sim {
    /// World pose of the tool frame (`world_from_tool`).
    pub fn tool_pose(&self) -> Isometry3<f64> {
        self.link_pose(&self.robot.tool)
    }

    /// World pose of the F/T sensor frame.
    pub fn sensor_pose(&self) -> Isometry3<f64> {
        self.link_pose(&self.robot.sensor)
    }

    /// World pose of the URDF link `link`'s frame (any link, frame-only ones included), or
    /// `None` if the URDF has no such link.
    pub fn urdf_link_pose(&self, link: &str) -> Option<Isometry3<f64>> {
        self.robot
            .link_frames
            .iter()
            .find(|(name, _)| name == link)
            .map(|(_, frame)| self.link_pose(frame))
    }

    /// The names of the URDF's links, in file order.
    pub fn urdf_link_names(&self) -> Vec<String> {
        self.robot
            .link_frames
            .iter()
            .map(|(name, _)| name.clone())
            .collect()
    }

    /// The tool frame in the F/T sensor's frame (`sensor_from_tool`), with which the sensor's
    /// torque is shifted to the tool point ([`crate::Wrench`]). When only fixed joints lie
    /// between them (the usual wrist sensor and tool), this is the URDF's constant transform;
    /// otherwise it is what the joints between them make it now.
    pub fn sensor_from_tool(&self) -> Isometry3<f64> {
        self.robot
            .sensor_from_tool
            .unwrap_or_else(|| self.sensor_pose().inverse() * self.tool_pose())
    }

    /// The tool point's linear velocity and the tool's angular velocity, world frame.
    pub fn tool_twist(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.tool_twist_at(&self.tool_pose())
    }

    /// [`Sim::tool_twist`] with the tool's pose now, [`Sim::tool_pose`], already at hand.
    pub fn tool_twist_at(&self, tool_pose: &Isometry3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let point = tool_pose.translation.vector;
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

    /// The direction the gripper's fingers move along, world frame, if there is a gripper: the
    /// first finger joint's axis; for a revolute jaw, the direction its tip point moves in as
    /// the jaw opens, at the jaw's angle now (the axis crossed with the line from the axis to
    /// the tool point).
    pub fn gripper_axis_world(&self) -> Option<Vector3<f64>> {
        let finger = self.robot.joints.iter().find(|j| j.is_finger)?;
        let frame = self.body_pose(finger.child_body) * finger.frame_in_child;
        let axis = frame.rotation * Vector3::x();
        let Some(Gripper::Jaw(jaw)) = self.robot.gripper else {
            return Some(axis);
        };
        let joint = &self.robot.joints[jaw.joint];
        let frame = self.body_pose(joint.child_body) * joint.frame_in_child;
        let axis = frame.rotation * Vector3::x();
        let radial = self.tool_pose().translation.vector - frame.translation.vector;
        let tangent = axis.cross(&radial) * jaw.opening_sign;
        Some(tangent.try_normalize(f64::EPSILON).unwrap_or(axis))
    }

    /// The gripper's opening, m, if there is a gripper: the sum of the finger joints'
    /// positions, or a revolute jaw's chord `2·r·sin(Δθ/2)` (`gripper.rs`), the same width
    /// [`Sim::command_gripper`] takes.
    pub fn gripper_width(&self) -> Option<f64> {
        let gripper = self.robot.gripper?;
        let mb = self.multibody();
        let joints = &self.robot.joints;
        match gripper {
            Gripper::Jaw(jaw) => Some(jaw.width_m(joint_position(mb, &joints[jaw.joint]))),
            Gripper::Fingers => Some(
                joints
                    .iter()
                    .filter(|j| j.is_finger)
                    .map(|j| joint_position(mb, j))
                    .sum(),
            ),
        }
    }

    /// The widths the gripper can be commanded to, `[narrowest, widest]` in m, if there is a
    /// gripper: what its joints' limits allow (`gripper.rs`).
    pub fn gripper_width_range(&self) -> Option<[f64; 2]> {
        match self.robot.gripper? {
            Gripper::Jaw(jaw) => Some([0.0, jaw.max_width_m()]),
            Gripper::Fingers => {
                let fingers: Vec<&ActuatedJoint> =
                    self.robot.joints.iter().filter(|j| j.is_finger).collect();
                #[allow(clippy::cast_precision_loss)]
                let n = fingers.len() as f64;
                let (mut lower, mut upper) = (f64::NEG_INFINITY, f64::INFINITY);
                for [l, u] in fingers.iter().filter_map(|j| j.limits) {
                    lower = lower.max(l);
                    upper = upper.min(u);
                }
                Some([(n * lower).max(0.0), n * upper])
            }
        }
    }

    /// A revolute jaw's reach, m: the distance from its axis to the tool point, the `r` of its
    /// width `2·r·sin(Δθ/2)` (`None` for prismatic fingers or no gripper).
    pub fn jaw_reach_m(&self) -> Option<f64> {
        match self.robot.gripper? {
            Gripper::Jaw(jaw) => Some(jaw.reach_m),
            Gripper::Fingers => None,
        }
    }

    /// Names of the movable joints, in URDF order: the order of every joint vector here.
    pub fn joint_names(&self) -> Vec<String> {
        self.robot.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Joint positions, rad or m.
    pub fn joint_positions(&self) -> Vec<f64> {
        let mut q = Vec::with_capacity(self.robot.joints.len());
        self.joint_positions_into(&mut q);
        q
    }

    /// [`Sim::joint_positions`] into `q`, in its own buffer.
    pub fn joint_positions_into(&self, q: &mut Vec<f64>) {
        let mb = self.multibody();
        q.clear();
        q.extend(self.robot.joints.iter().map(|j| joint_position(mb, j)));
    }

    /// Joint velocities, rad/s or m/s.
    pub fn joint_velocities(&self) -> Vec<f64> {
        self.joint_velocities_iter().collect()
    }

    /// [`Sim::joint_velocities`] one by one, without a vector.
    pub fn joint_velocities_iter(&self) -> impl Iterator<Item = f64> + '_ {
        let v = self.multibody().generalized_velocity();
        self.robot.joints.iter().map(move |j| f64::from(v[j.dof]))
    }

    /// Position limits per joint (`None` for continuous joints).
    pub fn joint_limits(&self) -> Vec<Option<[f64; 2]>> {
        self.robot.joints.iter().map(|j| j.limits).collect()
    }

    /// The 6 × n geometric Jacobian of the tool point in the world frame (linear rows first);
    /// columns follow [`Sim::joint_names`], zero for joints not between base and tool.
    pub fn tool_jacobian(&self) -> DMatrix<f64> {
        self.tool_jacobian_at(&self.tool_pose())
    }

    /// [`Sim::tool_jacobian`] with the tool's pose now, [`Sim::tool_pose`], already at hand.
    pub(crate) fn tool_jacobian_at(&self, tool_pose: &Isometry3<f64>) -> DMatrix<f64> {
        let mut jacobian = DMatrix::zeros(6, self.robot.joints.len());
        self.tool_jacobian_into(tool_pose, &mut jacobian);
        jacobian
    }

    /// [`Sim::tool_jacobian_at`] written into `jacobian`, resized to 6 × joints if it is not:
    /// the servo update keeps one matrix from tick to tick.
    pub(crate) fn tool_jacobian_into(
        &self,
        tool_pose: &Isometry3<f64>,
        jacobian: &mut DMatrix<f64>,
    ) {
        let point = tool_pose.translation.vector;
        let n = self.robot.joints.len();
        if jacobian.shape() != (6, n) {
            *jacobian = DMatrix::zeros(6, n);
        }
        // Every column is written: a joint off the chain to the tool moves it not at all.
        for (c, joint) in self.robot.joints.iter().enumerate() {
            let (linear, angular) = if !joint.on_tool_chain {
                (Vector3::zeros(), Vector3::zeros())
            } else {
                let frame = self.body_pose(joint.child_body) * joint.frame_in_child;
                let axis = frame.rotation * Vector3::x();
                if joint.prismatic {
                    (axis, Vector3::zeros())
                } else {
                    (axis.cross(&(point - frame.translation.vector)), axis)
                }
            };
            jacobian.fixed_view_mut::<3, 1>(0, c).copy_from(&linear);
            jacobian.fixed_view_mut::<3, 1>(3, c).copy_from(&angular);
        }
        // A follower moves with its leader: its column counts for the leader, and a velocity
        // asked of it would be overridden by the mimic anyway.
        for (c, joint) in self.robot.joints.iter().enumerate() {
            if let Some(m) = joint.mimic {
                let follower = jacobian.column(c).into_owned();
                let mut leader = jacobian.column_mut(m.leader);
                leader += follower * m.multiplier;
                jacobian.column_mut(c).fill(0.0);
            }
        }
    }

    pub(crate) fn multibody(&self) -> &Multibody {
        self.world
            .multibody_joints
            .get(self.robot.joint_handle)
            .map(|(mb, _)| mb)
            .expect("the robot's multibody lives as long as the Sim")
    }

    pub(crate) fn link_pose(&self, frame: &LinkFrame) -> Isometry3<f64> {
        self.body_pose(frame.body) * frame.body_from_link
    }
}

/// Joint `j`'s position in the multibody, rad or m (0 for a link the multibody lacks).
fn joint_position(mb: &Multibody, j: &ActuatedJoint) -> f64 {
    mb.link(j.link_id)
        .map_or(0.0, |l| f64::from(l.joint.coords()[j.coord_index()]))
}
