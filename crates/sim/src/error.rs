//! The one error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong when building or querying a [`crate::Sim`].
///
/// Loading errors name the file (`path`) and the URDF element they are about, so a user
/// holding a vendor's URDF can find the offending line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The URDF file could not be read at all.
    #[error("cannot read URDF file {}: {source}", path.display())]
    UrdfRead {
        /// The URDF file, as resolved.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The URDF file is not well-formed XML or not a valid URDF robot.
    #[error("malformed URDF {}: {message}", path.display())]
    UrdfParse {
        /// The URDF file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// The file still holds xacro macros or substitutions (`<xacro:…>`, `${…}`, `$(…)`): it is a
    /// xacro source, not a URDF. Refused before parsing, since urdf-rs would either fail with an
    /// unrelated message or read `${radius}` as nothing.
    #[error(
        "`{}` uses xacro (line {line}, column {column}: `{construct}`): expand it with xacro first (`xacro {} > robot.urdf`)",
        path.display(),
        path.display()
    )]
    UrdfXacro {
        /// The URDF file.
        path: PathBuf,
        /// 1-based line of the first xacro construct.
        line: usize,
        /// 1-based column (in characters) of it.
        column: usize,
        /// What was found there, e.g. `<xacro:include` or `${`.
        construct: String,
    },
    /// The URDF parses but is not a robot the simulator can build: links in a cycle, a link
    /// with two parent joints, a mass or inertia that is negative, zero or not finite.
    #[error("{}: {element}: {message}", path.display())]
    UrdfInvalid {
        /// The URDF file.
        path: PathBuf,
        /// The element at fault, as the user would search for it: ``link `arm` ``,
        /// ``joint `j3` ``.
        element: String,
        /// What is wrong with it.
        message: String,
    },
    /// The robot's SRDF (`[world.robot] srdf`) cannot be read, is not well-formed, or names a
    /// link the URDF does not have.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Srdf {
        /// The SRDF file, as resolved.
        path: PathBuf,
        /// 1-based line of the element at fault (0 when the file cannot be read).
        line: u32,
        /// 1-based column of it.
        column: u32,
        /// What is wrong.
        message: String,
    },
    /// A `<mesh filename=...>` of a link's `<collision>` names a file that does not exist.
    #[error(
        "{}: link `{link_name}`: mesh `{uri}` not found at {} (searched: {searched})",
        path.display(),
        mesh_path.display()
    )]
    MeshNotFound {
        /// The URDF file.
        path: PathBuf,
        /// The link whose collision element references the mesh.
        link_name: String,
        /// The `filename` attribute as written in the URDF.
        uri: String,
        /// The first place the mesh was looked for.
        mesh_path: PathBuf,
        /// Every directory the `package://` lookup tried, `:`-separated.
        searched: String,
    },
    /// A mesh file exists but could not be turned into a convex collider.
    #[error("{}: link `{link_name}`: cannot load mesh {}: {message}", path.display(), mesh_path.display())]
    MeshLoad {
        /// The URDF file.
        path: PathBuf,
        /// The link whose collision element references the mesh.
        link_name: String,
        /// The mesh file.
        mesh_path: PathBuf,
        /// Why it failed (unsupported format, empty or degenerate mesh, ...).
        message: String,
    },
    /// A mesh object's file is missing, unreadable, or not the surface of a solid
    /// ([`crate::MeshSpec`]).
    #[error("object `{object}`: cannot use mesh `{}` ({}): {message}", file.display(), mesh_path.display())]
    ObjectMesh {
        /// The object.
        object: String,
        /// The `file` as the spec gives it.
        file: PathBuf,
        /// Where it was looked for.
        mesh_path: PathBuf,
        /// What is wrong: no such file, not a mesh, no triangles, not closed, ...
        message: String,
    },
    /// `[world.robot.tool]` cannot be mounted: its parent is not a link of the URDF, or its
    /// name is one already. `key` is the setting at fault (`parent`, `name`).
    #[error("{message} (the URDF is {})", path.display())]
    ToolMount {
        /// The URDF file.
        path: PathBuf,
        key: &'static str,
        message: String,
    },
    /// A link named in the robot spec (tool, sensor) does not exist in the URDF.
    #[error("{}: no link named `{link_name}` (needed as the {role} link)", path.display())]
    UnknownLink {
        /// The URDF file.
        path: PathBuf,
        /// The name that was asked for.
        link_name: String,
        /// What the link was wanted for: `tool` or `sensor`.
        role: &'static str,
    },
    /// A joint name (in the initial configuration, or a command) is not a movable joint of the robot.
    #[error("{}: no movable joint named `{joint_name}`", path.display())]
    UnknownJoint {
        /// The URDF file.
        path: PathBuf,
        /// The name that was asked for.
        joint_name: String,
    },
    /// A joint's start value is outside the joint's limits in the URDF.
    #[error(
        "{}: joint `{joint_name}` cannot start at {} {unit}: its limits in the URDF are {} to {} {unit}",
        path.display(),
        crate::bounds::number(*value),
        crate::bounds::number(*lower),
        crate::bounds::number(*upper)
    )]
    JointOutOfLimits {
        /// The URDF file.
        path: PathBuf,
        /// The joint.
        joint_name: String,
        /// Its index in [`crate::Sim::joint_names`].
        index: usize,
        /// The value asked for.
        value: f64,
        /// The URDF's lower limit.
        lower: f64,
        /// The URDF's upper limit.
        upper: f64,
        /// `rad` or `m`.
        unit: &'static str,
    },
    /// The F/T sensor link is not on the chain from the base to the tool link.
    #[error(
        "{}: sensor link `{sensor_link}` is not between the base and the tool link `{tool_link}`",
        path.display()
    )]
    SensorNotOnToolChain {
        /// The URDF file.
        path: PathBuf,
        /// The sensor link of the spec.
        sensor_link: String,
        /// The tool link of the spec.
        tool_link: String,
    },
    /// A list of joint values has the wrong length.
    #[error("expected {expected} joint values ({what}), got {given}")]
    JointCount {
        /// What the values were for.
        what: &'static str,
        /// How many joints there are.
        expected: usize,
        /// How many values were given.
        given: usize,
    },
    /// A joint index past the end of [`crate::Sim::joint_names`].
    #[error("joint index {index} out of range: the robot has {count} movable joints")]
    JointIndex {
        /// The index given.
        index: usize,
        /// How many movable joints there are.
        count: usize,
    },
    /// No object of that name is in the world.
    #[error("no object named `{object}` in the world")]
    UnknownObject {
        /// The name that was asked for.
        object: String,
    },
    /// An object of that name is already in the world.
    #[error("an object named `{object}` is already in the world")]
    DuplicateObject {
        /// The name of the new object.
        object: String,
    },
    /// A number in the spec is out of range (non-positive size, mass, step, ...).
    #[error("invalid {field}: {message}")]
    InvalidSpec {
        /// Which field, e.g. `objects[table].shape.size`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// Rapier panicked inside a step (see [`crate::Sim::try_step`]): the world is lost, the
    /// run ends here.
    #[error(
        "the physics engine failed at tick {tick} (t = {time_secs:.3} s): rapier panicked: {message}"
    )]
    PhysicsPanic {
        /// The tick the failed step would have ended.
        tick: u64,
        /// Its simulated time, s.
        time_secs: f64,
        /// Rapier's panic message and the place in its source.
        message: String,
    },
    /// In the start configuration two robot links not joined by a joint, or a link and a world
    /// object, overlap (see [`crate::Sim::start_overlaps`]): rapier would push them apart at
    /// the first step with an impulse. `link`/`other` is the deepest pair.
    #[error(
        "at the start, link `{link}` and {} `{other}` overlap by {:.1} mm{}: {}",
        if *other_is_object { "object" } else { "link" },
        depth_m * 1e3,
        if others.is_empty() { String::new() } else { format!(" (and {})", others.join(", ")) },
        if *other_is_object {
            "move the object or change the robot's initial_joints"
        } else {
            "change the robot's initial_joints"
        }
    )]
    StartOverlap {
        /// The robot link of the deepest overlap.
        link: String,
        /// The other link, or the object.
        other: String,
        /// Whether `other` is a world object.
        other_is_object: bool,
        /// How deep they interpenetrate, m.
        depth_m: f64,
        /// The other overlaps, shallower, already worded.
        others: Vec<String>,
    },
    /// A gripper command was given to a robot without a gripper.
    #[error(
        "the robot has no gripper (no prismatic finger, nor one revolute jaw off the tool's chain, beyond the F/T sensor)"
    )]
    NoGripper,
    /// A gripper command for a width its fingers or jaw cannot reach.
    #[error(
        "the gripper cannot open to {width_m} m: its joints' limits allow {narrowest_m} to {widest_m} m"
    )]
    GripperWidth {
        width_m: f64,
        narrowest_m: f64,
        widest_m: f64,
    },
}

/// A [`SimError::InvalidSpec`] about `field`.
pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> SimError {
    SimError::InvalidSpec {
        field: field.into(),
        message: message.into(),
    }
}
