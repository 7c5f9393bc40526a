//! The world description a scenario file embeds: objects, the robot, the sensor.
//!
//! Every struct denies unknown fields so a typo in a scenario TOML is an error, not a silently
//! ignored setting.

use serde::Deserialize;

use crate::bounds::Bounds;
use crate::fixture::FixtureSpec;
use crate::mesh::{MeshCollision, MeshSpec};

mod robot;

pub use robot::{InitialJoints, RobotSpec, ToolMountSpec, UR5E_HOME_JOINTS, bundled_robots_dir};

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
    /// Solver substeps per step (rapier's `num_solver_iterations`: each substep integrates the
    /// bodies and rebuilds the arm's mass matrix). Default: [`DEFAULT_SOLVER_ITERATIONS`].
    #[serde(default)]
    pub solver_iterations: Option<usize>,
    /// Constraint-solver iterations inside each substep (rapier's
    /// `num_internal_pgs_iterations`). Default: [`DEFAULT_ITERATIONS_PER_SUBSTEP`].
    #[serde(default)]
    pub iterations_per_substep: Option<usize>,
    /// Named static or movable bodies: the table, a wall, a peg, ...
    #[serde(default)]
    pub objects: Vec<ObjectSpec>,
    /// Fixed fixtures read from URDF files, each link an object ([`FixtureSpec`]).
    #[serde(default)]
    pub fixtures: Vec<FixtureSpec>,
    /// The robot arm.
    pub robot: RobotSpec,
    /// The wrist force/torque sensor's imperfections. Default: ideal.
    #[serde(default)]
    pub sensor: SensorSpec,
}

/// One substep per step (rapier's default is 4). Rapier rebuilds the arm's multibody mass
/// matrix and its factors at every substep, the largest part of a step; one substep with
/// [`DEFAULT_ITERATIONS_PER_SUBSTEP`] constraint iterations inside it runs the paper's figure 1
/// with 2.4 times fewer instructions than 4 substeps of one iteration, and every bundled
/// scenario realizes the same trace (BENCHMARKS.md § solver settings). More substeps also make
/// the servoed arm on a fixed table *stiffer* and its force noisier (crate docs).
pub const DEFAULT_SOLVER_ITERATIONS: usize = 1;

/// Three constraint iterations in the one substep: with one, a peg pushed into its CAD hole
/// (`scenarios/peg-in-hole/cad.toml`) stops short of its goal; with two, a nut held by 2 N·m of
/// thread friction creeps 0.7° under a 0.4 N·m twist (0.3° at 4 substeps, 0.2° at three
/// iterations).
pub const DEFAULT_ITERATIONS_PER_SUBSTEP: usize = 3;

fn default_dt_secs() -> f64 {
    0.001
}

/// A number of a spec outside its [`Bounds`] ([`WorldSpec::check`]): where it is, as the keys
/// of the scenario's `[world]` table that lead to it (array indices as numbers:
/// `["objects", "2", "position", "0"]`), and what is wrong with it.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecProblem {
    /// TOML keys from the world table down to the value.
    pub path: Vec<String>,
    /// What is wrong, with the allowed range.
    pub message: String,
}

/// The problems of the numbers of a spec, collected with their places.
#[derive(Debug, Default)]
struct Problems {
    prefix: Vec<String>,
    found: Vec<SpecProblem>,
}

impl Problems {
    fn at(&self, keys: &[&str]) -> Vec<String> {
        let mut path = self.prefix.clone();
        path.extend(keys.iter().map(|k| (*k).to_string()));
        path
    }

    fn check(&mut self, keys: &[&str], bounds: &Bounds, x: f64, unit: &str) {
        let name = keys.iter().rev().find(|k| k.parse::<usize>().is_err());
        if let Err(message) = bounds.check(name.copied().unwrap_or("value"), x, unit) {
            let path = self.at(keys);
            self.found.push(SpecProblem { path, message });
        }
    }

    /// Each element of a vector, at its index.
    fn check_each(&mut self, key: &str, bounds: &Bounds, xs: &[f64], unit: &str) {
        for (i, x) in xs.iter().enumerate() {
            self.check(&[key, &i.to_string()], bounds, *x, unit);
        }
    }

    fn nested(&mut self, keys: &[&str], f: impl FnOnce(&mut Problems)) {
        let mut inner = Problems {
            prefix: self.at(keys),
            found: Vec::new(),
        };
        f(&mut inner);
        self.found.extend(inner.found);
    }
}

impl WorldSpec {
    /// The time steps the simulator takes, s.
    pub const DT_SECS: Bounds = Bounds::closed(
        1e-5,
        0.01,
        "below 10 µs a second of simulated time takes 100 000 steps, hours of computing for a \
         long run; above 10 ms the force loops, tuned at 1 ms, go unstable on a stiff contact",
    );
    /// Each component of gravity, m/s².
    pub const GRAVITY_MPS2: Bounds = Bounds::symmetric(100.0, "ten times the Earth's");
    /// Solver substeps per step, and constraint iterations per substep.
    pub const SOLVER_ITERATIONS: std::ops::RangeInclusive<usize> = 1..=100;

    /// Every number of the world outside its bounds, with its place: the time step, gravity,
    /// the objects ([`ObjectSpec::check`]), the robot's placement, the sensor. Joint values
    /// are checked against the URDF's limits when the robot is loaded ([`crate::Sim::new`]).
    pub fn check(&self) -> Vec<SpecProblem> {
        let mut p = Problems::default();
        p.check(&["dt_secs"], &WorldSpec::DT_SECS, self.dt_secs, "s");
        p.check_each("gravity", &WorldSpec::GRAVITY_MPS2, &self.gravity, "m/s²");
        for (key, value) in [
            ("solver_iterations", self.solver_iterations),
            ("iterations_per_substep", self.iterations_per_substep),
        ] {
            if let Some(n) = value
                && !WorldSpec::SOLVER_ITERATIONS.contains(&n)
            {
                let r = WorldSpec::SOLVER_ITERATIONS;
                p.found.push(SpecProblem {
                    path: p.at(&[key]),
                    message: format!("`{key}` must be from {} to {}, not {n}", r.start(), r.end()),
                });
            }
        }
        for (i, o) in self.objects.iter().enumerate() {
            p.nested(&["objects", &i.to_string()], |p| o.check_into(p));
        }
        for (i, f) in self.fixtures.iter().enumerate() {
            let at = p.at(&["fixtures", &i.to_string()]);
            p.found.extend(f.check().into_iter().map(|mut q| {
                q.path.splice(0..0, at.iter().cloned());
                q
            }));
        }
        p.nested(&["robot"], |p| self.robot.check_into(p));
        // The filter's bounds follow the step; a step out of range is reported above.
        let dt = if WorldSpec::DT_SECS.contains(self.dt_secs) {
            self.dt_secs
        } else {
            default_dt_secs()
        };
        p.nested(&["sensor"], |p| self.sensor.check_into(p, dt));
        p.found
    }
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
    /// Its collision shape, centred on `position` (a mesh: its file's origin there).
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
    /// A joint holding a movable object to the world (a cap on its thread). Default none: the
    /// object is free.
    #[serde(default)]
    pub joint: Option<JointSpec>,
}

/// A joint holding a movable object to the world where its spec places it. In TOML:
/// `joint = { revolute = { axis = [0, 0, 1], friction_nm = 0.05, limits_rad = [-1.2, 0] } }`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum JointSpec {
    /// The object turns about one axis through its centre and does not otherwise move: a cap
    /// on a thread (the thread's pitch, a fraction of a millimetre a turn, is left out), a nut,
    /// a valve's handle.
    Revolute {
        /// The axis in the object's own frame (`[0, 0, 1]`: a cylinder's axis); any length but 0.
        axis: [f64; 3],
        /// Coulomb friction of the joint, N·m: the object does not turn while the torque about
        /// the axis is below it, and turns against it when above. Default 0.
        #[serde(default)]
        friction_nm: f64,
        /// The angles, rad, from the pose the spec gives, between which the object turns (a
        /// seated cap stops at one end); positive is a right-handed turn about `axis`.
        /// Default none: it turns without end.
        #[serde(default)]
        limits_rad: Option<[f64; 2]>,
    },
}

impl JointSpec {
    /// Each component of a joint's axis (only its direction counts).
    pub const AXIS: Bounds =
        Bounds::symmetric(1.0, "only the direction counts: a unit vector's components");
    /// A joint's Coulomb friction, N·m.
    pub const FRICTION_NM: Bounds = Bounds::closed(
        0.0,
        100.0,
        "a hand-tight bottle cap takes about 1 N·m, a car's wheel nut 100",
    );
    /// Each end of a revolute joint's range, rad.
    pub const LIMIT_RAD: Bounds = Bounds::symmetric(
        std::f64::consts::PI,
        "the solver measures a joint's angle within a half-turn either way",
    );

    fn check_into(&self, p: &mut Problems) {
        match self {
            JointSpec::Revolute {
                axis,
                friction_nm,
                limits_rad,
            } => p.nested(&["revolute"], |p| {
                p.check_each("axis", &JointSpec::AXIS, axis, "");
                if axis.iter().all(|a| JointSpec::AXIS.contains(*a))
                    && axis.iter().map(|a| a * a).sum::<f64>().sqrt() < 1e-6
                {
                    p.found.push(SpecProblem {
                        path: p.at(&["axis"]),
                        message: "`axis` must have a direction, not be [0, 0, 0]".into(),
                    });
                }
                p.check(
                    &["friction_nm"],
                    &JointSpec::FRICTION_NM,
                    *friction_nm,
                    "N·m",
                );
                if let Some(limits) = limits_rad {
                    p.check_each("limits_rad", &JointSpec::LIMIT_RAD, limits, "rad");
                    if limits.iter().all(|l| JointSpec::LIMIT_RAD.contains(*l))
                        && limits[0] > limits[1]
                    {
                        p.found.push(SpecProblem {
                            path: p.at(&["limits_rad"]),
                            message: format!(
                                "`limits_rad` must be [lower, upper], lower first, not [{}, {}]",
                                crate::bounds::number(limits[0]),
                                crate::bounds::number(limits[1])
                            ),
                        });
                    }
                }
            }),
        }
    }
}

/// Friction of objects and robot links unless a spec says otherwise.
pub const DEFAULT_FRICTION: f64 = 0.5;

impl ObjectSpec {
    /// Each coordinate of a place in the world, m.
    pub const POSITION_M: Bounds = Bounds::symmetric(
        100.0,
        "the simulator computes in f32: 100 m from the origin its resolution is 8 µm, and \
         farther out coarser than its contact tolerances",
    );
    /// Each angle of an orientation (roll, pitch, yaw), rad.
    pub const ANGLE_RAD: Bounds = Bounds::symmetric(std::f64::consts::TAU, "a turn either way");
    /// A side, radius or height of a shape, m.
    pub const SIZE_M: Bounds = Bounds::closed(
        1e-4,
        100.0,
        "below 0.1 mm the solver's contact tolerances swallow a shape",
    );
    /// The mass of a movable object, kg.
    pub const MASS_KG: Bounds = Bounds::closed(
        1e-3,
        1e3,
        "from 1 g to 1 t: beyond, the mass ratio with the arm's links defeats the contact solver",
    );
    /// A Coulomb friction coefficient.
    pub const FRICTION: Bounds = Bounds::closed(
        0.0,
        10.0,
        "real materials' coefficients are below about 2, rubber on rubber",
    );

    /// Every number of the object outside its bounds; paths are relative to the object.
    pub fn check(&self) -> Vec<SpecProblem> {
        let mut p = Problems::default();
        self.check_into(&mut p);
        p.found
    }

    fn check_into(&self, p: &mut Problems) {
        p.check_each("position", &ObjectSpec::POSITION_M, &self.position, "m");
        p.check_each("rpy", &ObjectSpec::ANGLE_RAD, &self.rpy, "rad");
        match &self.shape {
            ShapeSpec::Box { .. } | ShapeSpec::Cylinder { .. } | ShapeSpec::Sphere { .. } => {
                self.shape.check_solid_into(p);
            }
            ShapeSpec::Mesh(mesh) => p.nested(&["shape", "mesh"], |p| {
                p.check_each("scale", &MeshSpec::SCALE, &mesh.scale, "");
                if self.movable && mesh.collision == Some(MeshCollision::Trimesh) {
                    p.found.push(SpecProblem {
                        path: p.at(&["collision"]),
                        message: "`collision = \"trimesh\"` is for fixed objects: a moving \
                                  triangle mesh has no inside, and passes through other meshes \
                                  and into the table; a movable object takes `decomposition` \
                                  (the default) or `hull`"
                            .into(),
                    });
                }
            }),
        }
        if let Some(m) = self.mass_kg {
            p.check(&["mass_kg"], &ObjectSpec::MASS_KG, m, "kg");
        }
        if let Some(f) = self.friction {
            p.check(&["friction"], &ObjectSpec::FRICTION, f, "");
        }
        if let Some(joint) = &self.joint {
            if !self.movable {
                p.found.push(SpecProblem {
                    path: p.at(&["joint"]),
                    message: "a `joint` holds a movable object: this one needs `movable = true`"
                        .into(),
                });
            }
            p.nested(&["joint"], |p| joint.check_into(p));
        }
    }
}

/// A collision shape: a primitive, or a mesh from a file. In TOML:
/// `shape = { box = { size = [1, 1, 0.05] } }`, `shape = { mesh = { file = "block.stl" } }`.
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
    /// A mesh from a file, its origin at the object's `position` ([`MeshSpec`]).
    Mesh(MeshSpec),
}

impl ShapeSpec {
    /// Checks a box's, cylinder's or sphere's sizes against [`ObjectSpec::SIZE_M`] at
    /// `shape.KIND`; a mesh's checks depend on what holds it, so its owner makes them.
    fn check_solid_into(&self, p: &mut Problems) {
        let size = ObjectSpec::SIZE_M;
        match self {
            ShapeSpec::Box { size: s } => p.nested(&["shape", "box"], |p| {
                p.check_each("size", &size, s, "m");
            }),
            ShapeSpec::Cylinder { radius, height } => p.nested(&["shape", "cylinder"], |p| {
                p.check(&["radius"], &size, *radius, "m");
                p.check(&["height"], &size, *height, "m");
            }),
            ShapeSpec::Sphere { radius } => p.nested(&["shape", "sphere"], |p| {
                p.check(&["radius"], &size, *radius, "m");
            }),
            ShapeSpec::Mesh(_) => {}
        }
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

impl SensorSpec {
    /// The low-pass filter's cut-off, Hz, from 0.1 Hz to the step's Nyquist frequency
    /// `0.5 / dt_secs` (500 Hz at 1 ms): [`SensorSpec::lowpass_hz_bounds`].
    pub fn lowpass_hz_bounds(dt_secs: f64) -> Bounds {
        Bounds::closed(
            0.1,
            0.5 / dt_secs,
            "from a time constant of 1.6 s to the step's Nyquist frequency, 0.5 / dt_secs, \
             above which the filter filters nothing",
        )
    }
    /// The noise's standard deviation on each force component, N.
    pub const NOISE_STD_N: Bounds = Bounds::closed(
        0.0,
        100.0,
        "more would drown a wrist sensor's measuring range",
    );
    /// The noise's standard deviation on each torque component, N·m.
    pub const NOISE_STD_NM: Bounds = Bounds::closed(
        0.0,
        10.0,
        "more would drown a wrist sensor's measuring range",
    );
    /// Each force component of an offset, N.
    pub const BIAS_N: Bounds = Bounds::symmetric(1000.0, "wrist F/T sensors measure less");
    /// Each torque component of an offset, N·m.
    pub const BIAS_NM: Bounds = Bounds::symmetric(100.0, "wrist F/T sensors measure less");

    /// The bounds and unit of component `i` of an offset `[fx, fy, fz, tx, ty, tz]`.
    pub fn bias_bounds(i: usize) -> (Bounds, &'static str) {
        if i < 3 {
            (SensorSpec::BIAS_N, "N")
        } else {
            (SensorSpec::BIAS_NM, "N·m")
        }
    }

    fn check_into(&self, p: &mut Problems, dt_secs: f64) {
        if let Some(hz) = self.lowpass_hz {
            p.check(
                &["lowpass_hz"],
                &SensorSpec::lowpass_hz_bounds(dt_secs),
                hz,
                "Hz",
            );
        }
        p.check(
            &["noise_std_n"],
            &SensorSpec::NOISE_STD_N,
            self.noise_std_n,
            "N",
        );
        p.check(
            &["noise_std_nm"],
            &SensorSpec::NOISE_STD_NM,
            self.noise_std_nm,
            "N·m",
        );
        for (i, b) in self.bias.iter().enumerate() {
            let (bounds, unit) = SensorSpec::bias_bounds(i);
            p.check(&["bias", &i.to_string()], &bounds, *b, unit);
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
            joint: None,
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
            iterations_per_substep: None,
            objects: Vec::new(),
            fixtures: Vec::new(),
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
    fn the_bundled_world_is_within_every_bound() {
        assert_eq!(WorldSpec::ur5e_probe_over_table().check(), []);
    }

    #[test]
    fn each_number_out_of_bounds_is_reported_at_its_place_with_its_range() {
        let text = r#"
            dt_secs = 1e-12
            gravity = [0, 0, -1e308]
            [robot]
            urdf = "x.urdf"
            tool_link = "tcp"
            sensor_link = "ft_sensor"
            initial_joints = { elbow_joint = nan }
            base_rpy = [0, 0, 100]
            [sensor]
            lowpass_hz = 600
            noise_std_n = -1
            bias = [0, 0, 0, 0, 0, 1e6]
            [[objects]]
            name = "t"
            shape = { cylinder = { radius = 0.0, height = 1e9 } }
            position = [0, 0, inf]
            mass_kg = -2
            friction = 11
        "#;
        let spec: WorldSpec = toml::from_str(text).expect("parses");
        let problems: Vec<(String, String)> = spec
            .check()
            .into_iter()
            .map(|p| (p.path.join("."), p.message))
            .collect();
        let paths: Vec<&str> = problems.iter().map(|(p, _)| p.as_str()).collect();
        assert_eq!(
            paths,
            [
                "dt_secs",
                "gravity.2",
                "objects.0.position.2",
                "objects.0.shape.cylinder.radius",
                "objects.0.shape.cylinder.height",
                "objects.0.mass_kg",
                "objects.0.friction",
                "robot.base_rpy.2",
                "robot.initial_joints.elbow_joint",
                "sensor.lowpass_hz",
                "sensor.noise_std_n",
                "sensor.bias.5",
            ]
        );
        let message = |path: &str| &problems.iter().find(|(p, _)| p == path).unwrap().1;
        assert!(
            message("dt_secs")
                .starts_with("`dt_secs` must be from 1e-5 to 0.01 s, not 1e-12 (below 10 µs"),
            "{}",
            message("dt_secs")
        );
        assert!(
            message("sensor.lowpass_hz")
                .starts_with("`lowpass_hz` must be from 0.1 to 500 Hz, not 600")
        );
        assert!(
            message("sensor.bias.5").starts_with("`bias` must be from -100 to 100 N·m, not 1e6")
        );
        assert!(
            message("objects.0.mass_kg")
                .starts_with("`mass_kg` must be from 0.001 to 1000 kg, not -2")
        );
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
