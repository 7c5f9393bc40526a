//! A simulated robot arm for taskgram: a URDF robot in a rapier3d world of named surfaces,
//! with joint servos, a wrist force/torque sensor, kinematics and geometry queries.
//!
//! This crate is the plant the executor acts on. It knows nothing about grammars; the only
//! files it reads are the URDF, the meshes the URDF references and the
//! objects' mesh files ([`MeshSpec`]).
//!
//! # Example
//!
//! ```no_run
//! use taskgram_sim::{nalgebra::Vector3, Sim, WorldSpec};
//!
//! let spec = WorldSpec::ur5e_probe_over_table(); // probe 15 cm above a table at z = 0
//! let mut sim = Sim::new(&spec, std::path::Path::new("."))?;
//! sim.command_tool_twist(Vector3::new(0.0, 0.0, -0.05), Vector3::zeros()); // down, 5 cm/s
//! while sim.wrench().force_world_n.z < 10.0 && sim.time_secs() < 5.0 {
//!     sim.step();
//! }
//! sim.hold();
//! println!("touching {:?} at {}", sim.contacts(), sim.tool_pose().translation);
//! # Ok::<(), taskgram_sim::SimError>(())
//! ```
//!
//! # Conventions
//!
//! - Public math is nalgebra `f64` (re-exported as [`nalgebra`]); rapier runs in `f32` inside.
//!   SI units, radians, z up, right-handed; poses are `world_from_x`.
//! - Joint vectors (positions, velocities, commands, Jacobian columns) follow
//!   [`Sim::joint_names`]: the URDF's revolute, continuous and prismatic joints in file order.
//! - [`Wrench`] is what the environment exerts on the tool side of the sensor: pressing down on
//!   a table reads `+z` in the world frame. It is computed from the contact impulses rapier
//!   applied, during the last step, to every collider on the links at and beyond
//!   [`RobotSpec::sensor_link`], divided by the step, plus any [`Sim::apply_tool_force`]. The
//!   sensor's torques are about the sensor origin; [`Wrench::torque_at_tool_world_nm`] is the
//!   torque about the tool point, shifted with the URDF's sensor-to-tool transform
//!   ([`Sim::sensor_from_tool`]). The tool's own weight is not in it (an ideally compensated
//!   sensor). [`Wrench`] states these conventions in full.
//!
//! # Robot model
//!
//! The URDF becomes a rapier multibody (reduced coordinates) with a fixed root, loaded by
//! `rapier3d-urdf`. Contacts between links joined by a joint are off; other self-contacts are
//! on. Meshes (`package://`, `file://`, relative or absolute; STL, COLLADA, OBJ) become convex
//! hulls. `package://NAME/...` is looked up in [`RobotSpec::package_paths`], then
//! `ROS_PACKAGE_PATH`, then the URDF file's ancestor directories, as `DIR/NAME`,
//! `DIR/share/NAME`, or `DIR` itself when it is named `NAME`. URDF links without geometry or mass
//! (`tool0`, `ft_sensor`) are merged into a neighbour by the converter; their frames are still
//! available for the tool and sensor links.
//!
//! Links joined to their parent by a `fixed` joint are fused into it first
//! ([`RobotSpec::fuse_fixed_links`], on by default; MuJoCo's `fusestatic`). A link that cannot
//! move relative to its parent is one rigid body with it, so nothing physical changes: its mass
//! is added to the parent's, at the combined centre of mass, with the inertia about that centre
//! by the parallel-axis theorem; its colliders move onto the parent's body where they were; and
//! chains of fixed links end in the nearest link with a moving joint (or the fixed root). What
//! it saves is a multibody link without a degree of freedom, whose share of the mass matrix, its
//! factorisation and the forward kinematics rapier computes at every step: the UR5e with its
//! sensor and probe has 7 multibody links instead of 9, and the paper's figure 1 runs with 12 %
//! fewer instructions (BENCHMARKS.md § fused fixed links). Everything named keeps the file's
//! names and frames: every collider is named after its own link (contact reports, the sensor's
//! tool side, the start-overlap check, which still leaves alone only links the file joins by a
//! joint), [`Sim::bodies`] and [`Sim::body_poses`] list every link with its own shapes at its
//! own frame, and every link's frame is where it was. Two things do change. Rapier leaves out
//! contacts between bodies a joint joins, so a fused link no longer touches its new body's
//! joint neighbours (the probe and the UR5e's `wrist_2_link`, the Panda's hand and
//! `panda_link6`), nor the link it is fused into (parts welded together that touch were only
//! ever a source of spurious contact forces). And rapier3d-urdf ignores an `<inertial>`'s `rpy`,
//! which the merge applies: a fused body whose parts have rotated inertials gets the inertia the
//! file describes. `fuse_fixed_links = false` keeps every link with collision, visual or mass a
//! body of its own.
//!
//! # Control and solver settings, and why
//!
//! - Every joint has a position servo (rapier's implicit multibody motor,
//!   acceleration-based): natural frequency [`SERVO_FREQUENCY_HZ`] and damping ratio
//!   [`SERVO_DAMPING_RATIO`], effort limited by the URDF's `limit effort` (see
//!   [`Sim::set_joint_max_effort`]), with [`JOINT_ARMATURE`] of reflected rotor inertia.
//!   Implicit motors are unconditionally stable, so the servos can be stiff at 1 ms.
//!   Stiffness under a knock, issue 19's figure for an industrial arm (a 15 N push of 30 ms at
//!   the tool moves it less than 1 mm): the bundled UR5e, holding or moving, moves 0.59–0.92 mm
//!   depending on the push's direction (test
//!   `a_15_n_push_of_30_ms_moves_a_position_controlled_tool_less_than_a_millimetre`). Being
//!   acceleration-based, the servos' torque stiffness scales with the links' inertia, so a
//!   lighter arm gives more: the vendor Panda (`robots/vendor`) moves 2.3 mm under the same
//!   push along y.
//! - Commands are velocities. Each step the servo target advances by `q̇·dt`, and the target may
//!   lead the joint by at most [`MAX_SERVO_LEAD`]: a blocked joint saturates at its effort limit
//!   instead of winding up. Tool twists go through damped least squares
//!   ([`kinematics::damped_least_squares`]) with a pose loop of gain [`CARTESIAN_GAIN_PER_S`]
//!   around them; the loop's error is capped ([`MAX_CARTESIAN_ERROR`]) for the same reason.
//!   That is for six joints that move the tool; an arm with fewer or more, a twist with free
//!   directions, or a scenario with a [`RobotSpec::posture`], takes the prioritized solve
//!   ([`kinematics::prioritized_least_squares`], after Siciliano and Slotine 1991): the
//!   directions the task commands ([`TwistPriority`]) first, the held ones as far as the first
//!   leaves room, then a pull of gain [`POSTURE_GAIN_PER_S`] towards the posture in the null
//!   space left over (the seven-joint Panda's elbow does not drift under cyclic motion,
//!   `tests/redundancy.rs`).
//! - Gravity compensation is on by default ([`Sim::set_gravity_compensation`]): the links
//!   do not feel their weight, as if the controller fed the exact gravity torque forward. Objects
//!   and payloads do feel gravity.
//! - The solver takes [`DEFAULT_SOLVER_ITERATIONS`] substep per 1 ms step, with
//!   [`DEFAULT_ITERATIONS_PER_SUBSTEP`] constraint iterations inside it, and rapier's default
//!   contact softness (`[world] solver_iterations` and `iterations_per_substep` change them).
//!   Chosen by measurement (BENCHMARKS.md § solver settings): rapier rebuilds the arm's
//!   multibody mass matrix and its factors at every substep, which was most of a step at its
//!   default of four substeps; one substep runs the paper's figure 1 with 2.4 times fewer
//!   instructions and the seven-joint Panda's with 1.9 times fewer, and every bundled scenario
//!   realizes the same trace as at four. The arm's 20 Hz servos and the contacts are resolved at
//!   1 ms either way; more substeps make the servoed arm on a fixed table *stiffer* and its
//!   force noisier (figure 1's admittance slide at a 10 N set-point, from 0.5 s in until it
//!   nears the wall: standard deviation 0.045 N and peak-to-peak 0.22 N at one substep of
//!   three iterations, 0.24 N and 1.34 N at four of one); softer contacts (10–30 Hz) were
//!   noisier too.
//!   Contacts between two dynamic bodies are stiffer than rapier's default
//!   ([`DYNAMIC_CONTACT_FREQUENCY_HZ`]) so a 20 N grasp squeezes a light peg by under 0.5 mm
//!   instead of 5 mm. Sleeping is off for every robot link and movable object.
//! - Force control wants a gentle loop: the arm on a fixed table is stiff (the force builds at
//!   about 1e6 N/m), so an admittance gain around 2e-4 (m/s)/N is stable and 2e-3 is not. A tool
//!   arriving at 1 cm/s reads an impact peak of about 70 N in its first contact step, 220 N at
//!   2 cm/s (the arm's momentum stopped within 1 ms); a guarded move should expect it, or
//!   filter ([`SensorSpec::lowpass_hz`]).
//! - The gripper ([`Sim::command_gripper`]): prismatic fingers beyond the sensor link, or one
//!   revolute jaw there off the tool's chain, whose width is the chord `2·r·sin(Δθ/2)` its tip
//!   sweeps from closed (`r` the distance from its axis to the tool point,
//!   [`Sim::jaw_reach_m`]). Its targets walk towards the command no faster than each joint's
//!   URDF `<limit velocity>`, so a gripper closes at its real speed; the squeeze is capped at
//!   the command's force and the joint's `<limit effort>`.
//! - Friction: a contact uses the smaller coefficient of its two bodies; links and objects
//!   default to [`DEFAULT_FRICTION`].
//!
//! # Code map
//!
//! `sim.rs` holds the [`Sim`] and its step; the rest of its methods live with their concern:
//! `robot.rs` (the URDF as a multibody, joint state, tool pose, Jacobian; loading through
//! `urdf.rs`, fixed links fused by `fuse.rs`), `control.rs` (servos, joint and tool-twist
//! commands, the gripper's targets), `gripper.rs` (which joints are the gripper, prismatic
//! fingers or a revolute jaw, and its width), `srdf.rs` (the SRDF's disabled link pairs),
//! `world.rs`
//! (objects, distance and path queries), `sensing.rs` (the F/T sensor and contact reports),
//! `geometry.rs` (the shapes of every body for recorders). [`kinematics`] holds the pure
//! functions they share.
//!
//! # Features
//!
//! - `bench`: [`Sim::step`] in its stages (`Sim::begin_step`, `Sim::step_physics_only`,
//!   `Sim::finish_step`), for benchmarks that time rapier's step inside a real step
//!   (`taskgram bench`, `cargo bench -p taskgram-sim --features bench --bench step`).
//!
//! # Determinism
//!
//! rapier runs single-threaded (no `parallel` feature), the step is fixed, sensor noise comes
//! from a seeded generator of this crate, and no map iteration order reaches the physics: the
//! same spec and the same command sequence give bit-identical states on the same build and
//! machine. (Across CPUs, rapier's `enhanced-determinism` feature would be needed.)

pub mod bounds;
mod control;
mod convert;
mod error;
mod fixture;
mod fuse;
mod geometry;
mod gripper;
mod guard;
pub mod kinematics;
mod mesh;
mod nominal;
mod overlap;
mod robot;
mod sensing;
mod sim;
mod spec;
mod speculative;
pub mod srdf;
mod urdf;
mod world;

pub use bounds::Bounds;
pub use control::{
    CARTESIAN_GAIN_PER_S, Directions, LIMIT_MARGIN, MAX_CARTESIAN_ERROR, MAX_SERVO_LEAD,
    POSTURE_GAIN_PER_S, SERVO_DAMPING_RATIO, SERVO_FREQUENCY_HZ, TwistPriority,
};
pub use error::SimError;
pub use fixture::FixtureSpec;
pub use geometry::{BodyGeometry, BodyKind, ShapeGeometry, ShapeKind};
pub use mesh::{MeshCollision, MeshData, MeshSpec};
pub use nalgebra;
pub use nominal::SurfacePoint;
pub use overlap::{START_OVERLAP_TOLERANCE_M, StartOverlap};
pub use robot::{DEFAULT_MAX_VELOCITY, JOINT_ARMATURE};
pub use sensing::{FingerContact, ObjectContact, ToolContact, Wrench};
pub use sim::{DYNAMIC_CONTACT_FREQUENCY_HZ, Sim};
pub use spec::{
    DEFAULT_FRICTION, DEFAULT_ITERATIONS_PER_SUBSTEP, DEFAULT_SOLVER_ITERATIONS, InitialJoints,
    JointSpec, ObjectSpec, RobotSpec, SensorSpec, ShapeSpec, SpecProblem, ToolMountSpec,
    UR5E_HOME_JOINTS, WorldSpec, bundled_robots_dir,
};
