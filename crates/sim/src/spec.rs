//! The world description a scenario file embeds: objects, the robot, the sensor.
//!
//! Every struct denies unknown fields so a typo in a scenario TOML is an error, not a silently
//! ignored setting.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

/// The whole simulated world.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// The fixed physics step. Default 1 ms.
    #[serde(default = "default_dt_secs")]
    pub dt_secs: f64,
    /// Gravity in the world frame. Default `[0, 0, -9.81]` (z up).
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// Solver iterations per step (rapier's substeps). Default: [`DEFAULT_SOLVER_ITERATIONS`].
    #[serde(default)]
    pub solver_iterations: Option<usize>,
    /// Named static or movable bodies: the table, a wall, a peg, ...
    #[serde(default)]
    pub objects: Vec<ObjectSpec>,
    /// The robot arm.
    pub robot: RobotSpec,
    /// The wrist force/torque sensor's imperfections. Default: ideal.
    #[serde(default)]
    pub sensor: SensorSpec,
}

/// Rapier's default of 4 substeps. Measured on a compliant slide at 15 N (see the crate docs),
/// more substeps make the servoed arm on a fixed table *stiffer* and its force noisier
/// (standard deviation 0.3 N at 4, 0.8 N at 8, 1.0 N at 12), and cost more.
pub const DEFAULT_SOLVER_ITERATIONS: usize = 4;

fn default_dt_secs() -> f64 {
    0.001
}

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

/// A named body of the world.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Unique name, used by queries (`distance_to("table")`) and contact reports.
    pub name: String,
    /// Its collision shape, centred on `position`.
    pub shape: ShapeSpec,
    /// Centre of the shape in the world frame, metres.
    pub position: [f64; 3],
    /// Orientation as fixed-axis roll, pitch, yaw (radians), as in URDF. Default 0.
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Whether the object is a dynamic body (a peg) rather than fixed (a table). Default false.
    #[serde(default)]
    pub movable: bool,
    /// Mass of a movable object. Default: from a density of 1000 kg/m³.
    #[serde(default)]
    pub mass_kg: Option<f64>,
    /// Coulomb friction coefficient. A contact uses the smaller of the two bodies' coefficients,
    /// so `0.0` makes the object frictionless. Default [`DEFAULT_FRICTION`].
    #[serde(default)]
    pub friction: Option<f64>,
}

/// Friction of objects and robot links unless a spec says otherwise.
pub const DEFAULT_FRICTION: f64 = 0.5;

/// A primitive collision shape. In TOML: `shape = { box = { size = [1, 1, 0.05] } }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A box with full side lengths `size` (not half-extents), metres.
    Box {
        /// Full side lengths along x, y, z.
        size: [f64; 3],
    },
    /// A cylinder along the object's z axis.
    Cylinder {
        /// Radius, metres.
        radius: f64,
        /// Full height, metres.
        height: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius, metres.
        radius: f64,
    },
}

/// The robot: which URDF, where it stands, how it starts, which links matter.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// The URDF file; relative paths are resolved against the `base_dir` given to
    /// [`crate::Sim::new`] (the scenario file's directory).
    pub urdf: PathBuf,
    /// Where the URDF's root link stands in the world. Default origin.
    #[serde(default)]
    pub base_position: [f64; 3],
    /// Orientation of the root link (roll, pitch, yaw). Default 0.
    #[serde(default)]
    pub base_rpy: [f64; 3],
    /// Starting joint positions (radians, metres): see [`InitialJoints`]. Default all zero.
    #[serde(default)]
    pub initial_joints: InitialJoints,
    /// The link whose frame is the tool pose (the TCP), e.g. `tcp`.
    pub tool_link: String,
    /// The link whose frame is the F/T sensor's measurement frame. Contacts on this link's
    /// subtree (the tool side) are what the sensor feels.
    pub sensor_link: String,
    /// Extra directories for `package://` mesh URIs, searched before `ROS_PACKAGE_PATH`
    /// (what a `--package-path` option feeds). Relative ones are resolved against `base_dir`.
    #[serde(default)]
    pub package_paths: Vec<PathBuf>,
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

impl Default for InitialJoints {
    fn default() -> Self {
        InitialJoints::Ordered(Vec::new())
    }
}

/// Imperfections of the wrist force/torque sensor. The default is an ideal sensor.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Cut-off of a first-order low-pass filter on the wrench, Hz. Default: no filter.
    #[serde(default)]
    pub lowpass_hz: Option<f64>,
    /// Standard deviation of white Gaussian noise on each force component, N. Default 0.
    #[serde(default)]
    pub noise_std_n: f64,
    /// Standard deviation of white Gaussian noise on each torque component, N·m. Default 0.
    #[serde(default)]
    pub noise_std_nm: f64,
    /// Seed of the noise generator; the same seed gives the same noise. Default 0.
    #[serde(default)]
    pub seed: u64,
    /// Constant offset `[fx, fy, fz, tx, ty, tz]` in the sensor frame (N, N·m), as an
    /// un-zeroed real sensor has. Default 0.
    #[serde(default)]
    pub bias: [f64; 6],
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
    /// The bundled UR5e with its F/T sensor and rigid probe, base at the origin, probe down.
    pub fn ur5e_probe() -> RobotSpec {
        RobotSpec {
            urdf: bundled_robots_dir().join("ur5e_probe/ur5e_probe.urdf"),
            base_position: [0.0; 3],
            base_rpy: [0.0; 3],
            initial_joints: InitialJoints::Ordered(UR5E_HOME_JOINTS.to_vec()),
            tool_link: "tcp".into(),
            sensor_link: "ft_sensor".into(),
            package_paths: Vec::new(),
        }
    }

    /// The bundled UR5e with its F/T sensor and parallel two-finger gripper.
    pub fn ur5e_gripper() -> RobotSpec {
        let mut joints = UR5E_HOME_JOINTS.to_vec();
        joints.extend([0.02, 0.02]);
        RobotSpec {
            urdf: bundled_robots_dir().join("ur5e_gripper/ur5e_gripper.urdf"),
            initial_joints: InitialJoints::Ordered(joints),
            ..RobotSpec::ur5e_probe()
        }
    }
}

impl ObjectSpec {
    /// A fixed box named `name` of full size `size` centred at `position`.
    pub fn fixed_box(name: &str, size: [f64; 3], position: [f64; 3]) -> ObjectSpec {
        ObjectSpec {
            name: name.into(),
            shape: ShapeSpec::Box { size },
            position,
            rpy: [0.0; 3],
            movable: false,
            mass_kg: None,
            friction: None,
        }
    }
}

impl WorldSpec {
    /// A world with default physics settings, no objects, and the given robot.
    pub fn with_robot(robot: RobotSpec) -> WorldSpec {
        WorldSpec {
            dt_secs: default_dt_secs(),
            gravity: default_gravity(),
            solver_iterations: None,
            objects: Vec::new(),
            robot,
            sensor: SensorSpec::default(),
        }
    }

    /// The bundled UR5e probe arm standing at the origin on a table whose top is at z = 0,
    /// probe pointing down 15 cm above it. The table (`table`, 1.2 × 1.2 × 0.05 m) spans
    /// x ∈ [-0.3, 0.9], y ∈ [-0.6, 0.6].
    pub fn ur5e_probe_over_table() -> WorldSpec {
        let mut spec = WorldSpec::with_robot(RobotSpec::ur5e_probe());
        spec.objects.push(ObjectSpec::fixed_box(
            "table",
            [1.2, 1.2, 0.05],
            [0.3, 0.0, -0.025],
        ));
        spec
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scenario_toml_deserializes_with_defaults() {
        let text = r#"
            [robot]
            urdf = "robots/ur5e_probe/ur5e_probe.urdf"
            tool_link = "tcp"
            sensor_link = "ft_sensor"
            initial_joints = { shoulder_lift_joint = -1.68 }

            [[objects]]
            name = "table"
            shape = { box = { size = [1.2, 1.2, 0.05] } }
            position = [0.3, 0.0, -0.025]

            [[objects]]
            name = "peg"
            shape = { cylinder = { radius = 0.01, height = 0.05 } }
            position = [0.4, 0.0, 0.025]
            movable = true
            mass_kg = 0.05
        "#;
        let spec: WorldSpec = toml::from_str(text).expect("valid scenario");
        assert_eq!(spec.dt_secs, 0.001);
        assert_eq!(spec.gravity, [0.0, 0.0, -9.81]);
        assert_eq!(spec.objects.len(), 2);
        assert!(spec.objects[1].movable);
        assert!(matches!(spec.robot.initial_joints, InitialJoints::Named(ref m) if m.len() == 1));
        assert_eq!(spec.sensor, SensorSpec::default());
    }

    #[test]
    fn unknown_fields_are_rejected() {
        let text = r#"
            [robot]
            urdf = "x.urdf"
            tool_link = "tcp"
            sensor_link = "ft_sensor"
            tool_lnk = "oops"
        "#;
        let err = toml::from_str::<WorldSpec>(text).unwrap_err();
        assert!(err.to_string().contains("tool_lnk"), "{err}");
    }
}
