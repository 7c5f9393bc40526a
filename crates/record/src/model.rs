//! What a recorder is told about a run. Plain data: arrays of `f64` in SI
//! units, world frame unless the name says otherwise, z up.

/// A rigid transform: `translation` in metres, `rotation_xyzw` a unit quaternion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    pub translation: [f64; 3],
    pub rotation_xyzw: [f64; 4],
}

#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    Box {
        half_extents_m: [f64; 3],
    },
    Sphere {
        radius_m: f64,
    },
    /// Axis along local z.
    Cylinder {
        radius_m: f64,
        half_height_m: f64,
    },
    /// Axis along local z.
    Capsule {
        radius_m: f64,
        half_height_m: f64,
    },
    /// A triangle mesh (or a convex hull's triangles), in the shape's frame.
    Mesh {
        vertices_m: Vec<[f64; 3]>,
        triangles: Vec<[u32; 3]>,
    },
    /// An infinite plane through the origin with normal +z.
    Plane,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// The shape's pose in its body's frame.
    pub body_from_shape: Pose,
    pub geometry: Geometry,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// A link of the robot.
    Link,
    /// A named object of the world (table, wall, peg).
    Object,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Link or object name; unique in a run.
    pub name: String,
    pub kind: BodyKind,
    pub shapes: Vec<Shape>,
    /// RGBA in 0..=1, a hint for viewers.
    pub color: [f32; 4],
}

/// Written once, before the first tick.
#[derive(Debug, Clone, PartialEq)]
pub struct RunHeader {
    /// The scenario's name (its file stem).
    pub scenario_name: String,
    /// Files that make the recording self-contained: (name, contents).
    /// At least the program (`*.task`), the scenario (`*.toml`) and the URDF.
    pub attachments: Vec<(String, String)>,
    /// The program's text, also among the attachments; kept here so that a
    /// reader can check the trace against it.
    pub program_text: String,
    pub dt_secs: f64,
    /// Bodies with their geometry; `TickSample::body_poses` follows this order.
    pub bodies: Vec<Body>,
    pub joint_names: Vec<String>,
    /// Name of the tool (end-effector) frame.
    pub tool_frame: String,
    /// Name of the wrist force/torque sensor frame.
    pub sensor_frame: String,
    /// Free-form key/value pairs (seed, taskgram version, ...).
    pub metadata: Vec<(String, String)>,
    /// The program drawn as a graph (its Recursive Transition Network), for a
    /// viewer's graph view; empty when the caller has none.
    pub program_graph: ProgramGraph,
}

/// A program as a graph a viewer can draw, laid out by the caller: plain data,
/// so that this crate needs nothing of the program's own types.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProgramGraph {
    pub nodes: Vec<ProgramNode>,
    /// `(from, to)` by node id, directed.
    pub edges: Vec<(String, String)>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ProgramNode {
    /// Unique in the graph and stable between runs of the same program.
    pub id: String,
    /// What to draw: `C_P`, `t2`, `¬I_Q`.
    pub label: String,
    /// The task whose servo runs while the program is at this node (a servo box
    /// or a composite task's call): the node is active while the task is among
    /// [`TickSample::active_tasks`].
    pub task: Option<String>,
    /// Where to draw it, in the graph view's units (x right, y down).
    pub position: [f32; 2],
}

/// Kinds of trace events (spec Section 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// `C_t`: servo of `t` started.
    Start,
    /// `G_t`: goal reached.
    Goal,
    /// `¬I_t`: invariant violated.
    InvariantBroken,
    /// `¬G_T`: composite finished its grammar without its goal.
    GoalFailed,
    /// `σ`: condition evaluated true.
    ConditionTrue,
    /// `¬σ`: condition evaluated false.
    ConditionFalse,
    /// The run was cut by a timeout; the trace ends nonterminating.
    Timeout,
}

impl EventKind {
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::Start => "start",
            EventKind::Goal => "goal",
            EventKind::InvariantBroken => "invariant_broken",
            EventKind::GoalFailed => "goal_failed",
            EventKind::ConditionTrue => "condition_true",
            EventKind::ConditionFalse => "condition_false",
            EventKind::Timeout => "timeout",
        }
    }

    /// The inverse of [`EventKind::as_str`], for reading a recording back.
    pub fn parse(name: &str) -> Option<Self> {
        [
            EventKind::Start,
            EventKind::Goal,
            EventKind::InvariantBroken,
            EventKind::GoalFailed,
            EventKind::ConditionTrue,
            EventKind::ConditionFalse,
            EventKind::Timeout,
        ]
        .into_iter()
        .find(|kind| kind.as_str() == name)
    }

    /// Failures show as errors in viewers.
    pub fn is_failure(self) -> bool {
        matches!(
            self,
            EventKind::InvariantBroken | EventKind::GoalFailed | EventKind::Timeout
        )
    }
}

/// One event of the realized trace. `label` is the event as the trace
/// language writes it (`C_P`, `¬I_Q`); a `Timeout` record is not part of
/// the trace.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRecord {
    pub label: String,
    pub kind: EventKind,
    /// The task or condition it concerns.
    pub subject: String,
    pub tick: u64,
    pub time_secs: f64,
    /// Optional human explanation (which predicate flipped, by how much).
    pub detail: String,
    /// For a goal, invariant or condition event: the sub-predicate that decided it, as the
    /// program writes it (`abs(fx) < 6`); empty for other events.
    pub decided_by: String,
    /// That sub-predicate's margin at the event, in its own units (positive when it holds);
    /// `None` when `decided_by` is empty.
    pub margin: Option<f64>,
}

/// What a servo commanded this tick.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoCommand {
    pub task: String,
    /// Commanded tool twist in the world frame.
    pub linear_mps: [f64; 3],
    pub angular_radps: [f64; 3],
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PredicateRole {
    Goal,
    Invariant,
    Condition,
}

impl PredicateRole {
    pub fn as_str(self) -> &'static str {
        match self {
            PredicateRole::Goal => "goal",
            PredicateRole::Invariant => "invariant",
            PredicateRole::Condition => "condition",
        }
    }
}

/// A monitored predicate's value this tick. `margin` is how far it is from
/// flipping, in the predicate's own units (positive when true).
#[derive(Debug, Clone, PartialEq)]
pub struct PredicateSample {
    /// `G_P`, `I_P`, or a condition's name.
    pub name: String,
    pub role: PredicateRole,
    pub value: bool,
    pub margin: f64,
}

/// The state of one control tick.
#[derive(Debug, Clone, PartialEq)]
pub struct TickSample {
    pub tick: u64,
    pub time_secs: f64,
    /// One pose per body of the header, in the same order (world frame);
    /// `None` once the body has left the world (a `remove` fault), so that
    /// the poses of the others stay matched to their names.
    pub body_poses: Vec<Option<Pose>>,
    pub tool_pose: Pose,
    /// Force and torque the environment exerts on the tool, in the sensor frame.
    pub force_sensor_n: [f64; 3],
    pub torque_sensor_nm: [f64; 3],
    /// The same wrench in the world frame.
    pub force_world_n: [f64; 3],
    pub torque_world_nm: [f64; 3],
    pub joint_positions_rad: Vec<f64>,
    pub joint_velocities_radps: Vec<f64>,
    pub commands: Vec<ServoCommand>,
    pub predicates: Vec<PredicateSample>,
    /// Tasks whose servos run now (composites included), outermost first.
    pub active_tasks: Vec<String>,
}

/// Written last.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// `success`, `failure`, `nonterminating`, or `aborted` (error, divergence, interrupt).
    pub outcome: String,
    pub member: bool,
    pub ticks: u64,
    pub sim_secs: f64,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// The program's properties checked on the realized trace (spec Section 7), in file
    /// order. Empty when the program has none or the run ended without an outcome.
    pub properties: Vec<PropertyVerdict>,
}

/// A property of the program, checked on one realized trace with its outcome.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PropertyVerdict {
    pub name: String,
    /// The formula as `taskgram verify` prints it.
    pub formula: String,
    /// Whether the realized trace satisfies it.
    pub holds: bool,
}

impl PropertyVerdict {
    /// `holds` or `violated`, as the MCAP summary and the reports write it.
    pub fn verdict(&self) -> &'static str {
        if self.holds { "holds" } else { "violated" }
    }
}
