//! The robot in a world description: its URDF, where it stands and starts, the links that
//! matter, a tool mounted on it, and the bundled UR5e variants.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{ObjectSpec, Problems, ShapeSpec, SpecProblem};
use crate::bounds::Bounds;
use crate::mesh::MeshCollision;

/// The robot: which URDF, where it stands, how it starts, which links matter.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// The URDF file; relative paths are resolved against the `base_dir` given to
    /// [`crate::Sim::new`] (the scenario file's directory).
    pub urdf: PathBuf,
    /// The collider each `<mesh>` of a link's `<collision>` becomes: `hull` (the default),
    /// `mesh` (the triangles as loaded) or `decomposition` (convex pieces), as for a mesh
    /// object ([`MeshCollision`]); what each costs is in `docs/scenarios.md`.
    #[serde(default = "default_robot_collision")]
    pub collision: MeshCollision,
    /// Whether links joined to their parent by a `fixed` joint are fused into it as one rigid
    /// body before the URDF becomes a multibody (MuJoCo's `fusestatic`): the same rigid body with
    /// fewer multibody links to compute. Default `true`; `false` keeps every link with
    /// collision, visual or mass a body of its own, for comparison or for a user who needs the
    /// separate bodies. The crate's documentation (*Robot model*) says what changes.
    #[serde(default = "default_fuse_fixed_links")]
    pub fuse_fixed_links: bool,
    /// Where the URDF's root link stands in the world. Default origin.
    #[serde(default)]
    pub base_position: [f64; 3],
    /// Orientation of the root link (roll, pitch, yaw). Default 0.
    #[serde(default)]
    pub base_rpy: [f64; 3],
    /// Starting joint positions (radians, metres): see [`InitialJoints`]. Default all zero.
    #[serde(default)]
    pub initial_joints: InitialJoints,
    /// The configuration the controller pulls the arm's redundant joint motions towards
    /// (radians, metres): one value per movable joint in [`crate::Sim::joint_names`] order, as
    /// an ordered `initial_joints` lists them, fingers included (their values are not used:
    /// the gripper command moves them). Only joint motions that leave the tool's task alone
    /// are used for it (a seven-joint arm's elbow). Default: the start configuration.
    #[serde(default)]
    pub posture: Option<Vec<f64>>,
    /// The link whose frame is the tool pose (the TCP), e.g. `tcp`.
    pub tool_link: String,
    /// The link whose frame is the F/T sensor's measurement frame. Contacts on this link's
    /// subtree (the tool side) are what the sensor feels.
    pub sensor_link: String,
    /// Extra directories for `package://` mesh URIs, searched before `ROS_PACKAGE_PATH`
    /// (what a `--package-path` option feeds). Relative ones are resolved against `base_dir`.
    #[serde(default)]
    pub package_paths: Vec<PathBuf>,
    /// The robot's SRDF (MoveIt's semantic description, e.g. the vendor's `panda.srdf`); relative
    /// paths are resolved as `urdf` is. Its `<disable_collisions>` link pairs are never tested
    /// for contact (`crate::srdf`). Default none: every pair of links not joined by a joint is.
    #[serde(default)]
    pub srdf: Option<PathBuf>,
    /// A tool mounted on one of the URDF's links, the vendor's file left as it is: a probe
    /// tip on a flange, a TCP at a jaw's tip. Default: none.
    #[serde(default)]
    pub tool: Option<ToolMountSpec>,
}

/// `[world.robot.tool]`: a link added to the robot, joined rigidly to `parent` at `xyz` and
/// `rpy` (the parent's frame), that `tool_link` (and `sensor_link`) can name. With a `shape`
/// it collides (a probe's ball, a pin); without one it is a frame only (a TCP).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToolMountSpec {
    /// The new link's name; it must not be a link of the URDF. Default `tool`.
    #[serde(default = "default_tool_name")]
    pub name: String,
    /// The URDF link it is mounted on.
    pub parent: String,
    /// Where the tool's frame is in the parent's frame, m. Default the parent's origin.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// The tool frame's orientation in the parent's (roll, pitch, yaw), rad. Default 0.
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Its collision shape, centred on the tool's frame: a box, cylinder (along the frame's
    /// z) or sphere, as an object's. Default none: a frame only.
    #[serde(default)]
    pub shape: Option<ShapeSpec>,
    /// Its mass, kg; with a shape only. Default [`ToolMountSpec::DEFAULT_MASS_KG`].
    #[serde(default)]
    pub mass_kg: Option<f64>,
}

fn default_tool_name() -> String {
    "tool".into()
}

impl ToolMountSpec {
    /// A probe's mass when none is given, kg: a small steel tip.
    pub const DEFAULT_MASS_KG: f64 = 0.02;

    fn check_into(&self, p: &mut Problems) {
        p.check_each("xyz", &ToolMountSpec::OFFSET_M, &self.xyz, "m");
        p.check_each("rpy", &ObjectSpec::ANGLE_RAD, &self.rpy, "rad");
        match &self.shape {
            None => {
                if self.mass_kg.is_some() {
                    p.found.push(SpecProblem {
                        path: p.at(&["mass_kg"]),
                        message: "`mass_kg` is for a tool with a `shape`: a frame has no mass"
                            .into(),
                    });
                }
            }
            Some(
                shape @ (ShapeSpec::Box { .. }
                | ShapeSpec::Cylinder { .. }
                | ShapeSpec::Sphere { .. }),
            ) => shape.check_solid_into(p),
            Some(ShapeSpec::Mesh(_)) => p.found.push(SpecProblem {
                path: p.at(&["shape", "mesh"]),
                message: "a mounted tool's `shape` is a box, a cylinder or a sphere; a tool \
                          from a mesh belongs in the URDF"
                    .into(),
            }),
        }
        if let Some(m) = self.mass_kg {
            p.check(&["mass_kg"], &ObjectSpec::MASS_KG, m, "kg");
        }
    }

    /// How far from its parent's origin a tool may be mounted, m.
    pub const OFFSET_M: Bounds = Bounds::symmetric(2.0, "a tool longer than an arm's reach");
}

/// A convex hull per mesh: what the contact solver handles fastest, and vendors' collision
/// meshes are (nearly) convex per link part.
fn default_robot_collision() -> MeshCollision {
    MeshCollision::Hull
}

fn default_fuse_fixed_links() -> bool {
    true
}

/// Starting joint positions, either in [`crate::Sim::joint_names`] order or by name.
///
/// In TOML either `initial_joints = [0.0, -1.68, ...]` or
/// `initial_joints = { shoulder_lift_joint = -1.68, elbow_joint = 2.17 }` (joints not named
/// start at 0). An empty list means all zero.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum InitialJoints {
    /// One value per movable joint, in [`crate::Sim::joint_names`] order.
    Ordered(Vec<f64>),
    /// Values by joint name.
    Named(BTreeMap<String, f64>),
}

impl RobotSpec {
    pub(super) fn check_into(&self, p: &mut Problems) {
        p.check_each(
            "base_position",
            &ObjectSpec::POSITION_M,
            &self.base_position,
            "m",
        );
        p.check_each("base_rpy", &ObjectSpec::ANGLE_RAD, &self.base_rpy, "rad");
        // Finite here; within the joints' limits once the URDF says what they are.
        let finite = |name: String, q: f64, p: &mut Problems| {
            if !q.is_finite() {
                p.found.push(SpecProblem {
                    path: p.at(&["initial_joints", &name]),
                    message: format!(
                        "`initial_joints` must be finite numbers, not {}",
                        crate::bounds::number(q)
                    ),
                });
            }
        };
        match &self.initial_joints {
            InitialJoints::Ordered(v) => {
                for (i, q) in v.iter().enumerate() {
                    finite(i.to_string(), *q, p);
                }
            }
            InitialJoints::Named(m) => {
                for (name, q) in m {
                    finite(name.clone(), *q, p);
                }
            }
        }
        // Its length once the URDF says how many joints there are.
        for (i, q) in self.posture.iter().flatten().enumerate() {
            if !q.is_finite() {
                p.found.push(SpecProblem {
                    path: p.at(&["posture", &i.to_string()]),
                    message: format!(
                        "`posture` must be finite numbers, not {}",
                        crate::bounds::number(*q)
                    ),
                });
            }
        }
        if let Some(tool) = &self.tool {
            p.nested(&["tool"], |p| tool.check_into(p));
        }
    }
}

impl Default for InitialJoints {
    fn default() -> Self {
        InitialJoints::Ordered(Vec::new())
    }
}

/// The directory holding the bundled robot descriptions (`robots/` at the repository root).
///
/// Known at compile time, so it only helps code built from this repository (tests, examples,
/// the `taskgram` binary run from a checkout).
pub fn bundled_robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

/// The default joint configuration of the bundled UR5e variants: the probe points straight
/// down with its tip at about (0.40, 0.133, 0.15) m in the base frame.
pub const UR5E_HOME_JOINTS: [f64; 6] =
    [0.0, -1.68, 2.17, -2.0608, -std::f64::consts::FRAC_PI_2, 0.0];

impl RobotSpec {
    /// The bundled UR5e with its F/T sensor and rigid probe, base at the origin, probe down, and
    /// its SRDF (the link pairs Universal Robots' own SRDF never tests).
    pub fn ur5e_probe() -> RobotSpec {
        RobotSpec {
            urdf: bundled_robots_dir().join("ur5e_probe/ur5e_probe.urdf"),
            collision: default_robot_collision(),
            fuse_fixed_links: default_fuse_fixed_links(),
            base_position: [0.0; 3],
            base_rpy: [0.0; 3],
            initial_joints: InitialJoints::Ordered(UR5E_HOME_JOINTS.to_vec()),
            posture: None,
            tool_link: "tcp".into(),
            sensor_link: "ft_sensor".into(),
            package_paths: Vec::new(),
            srdf: Some(bundled_robots_dir().join("ur5e_probe/ur5e_probe.srdf")),
            tool: None,
        }
    }

    /// The bundled UR5e with its F/T sensor and parallel two-finger gripper.
    pub fn ur5e_gripper() -> RobotSpec {
        let mut joints = UR5E_HOME_JOINTS.to_vec();
        joints.extend([0.02, 0.02]);
        RobotSpec {
            urdf: bundled_robots_dir().join("ur5e_gripper/ur5e_gripper.urdf"),
            srdf: Some(bundled_robots_dir().join("ur5e_gripper/ur5e_gripper.srdf")),
            initial_joints: InitialJoints::Ordered(joints),
            ..RobotSpec::ur5e_probe()
        }
    }
}
