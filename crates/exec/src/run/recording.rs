//! The recording adapter: the run as the recording model
//! ([`taskgram_record`]) describes it (the header with the world's bodies and
//! the scenario's files, a sample per logged tick, the trace's events, the
//! summary), sent to a [`Recorder`]. A recorder that fails does not stop the
//! run: its first error is kept and reported.

use crate::eval::Sensed;
use crate::interp::{Monitored, TraceEvent};
use crate::scenario::Scenario;
use taskgram_record::{self as rec, EventKind, Recorder};
use taskgram_sim::Sim;
use taskgram_sim::nalgebra::Isometry3;

/// The run's side of the recording: what every sample needs from the header, and the
/// first error a recorder reported.
#[derive(Debug)]
pub(crate) struct Recording {
    /// The recording's bodies, in the header's order: every tick sample lists their poses.
    header_bodies: Vec<rec::Body>,
    error: Option<String>,
}

impl Recording {
    /// Writes the header.
    pub(crate) fn begin(recorder: &mut dyn Recorder, scenario: &Scenario, sim: &Sim) -> Recording {
        let header = header(scenario, sim);
        let mut r = Recording {
            header_bodies: Vec::new(),
            error: None,
        };
        r.keep(recorder.begin(&header));
        r.header_bodies = header.bodies;
        r
    }

    fn keep(&mut self, r: Result<(), rec::RecordError>) {
        if let Err(e) = r
            && self.error.is_none()
        {
            self.error = Some(e.to_string());
        }
    }

    /// The first error a recorder reported.
    pub(crate) fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    pub(crate) fn event(&mut self, recorder: &mut dyn Recorder, e: &TraceEvent) {
        let r = recorder.event(&event_record(e));
        self.keep(r);
    }

    /// A servo or the run that ran past its time limit (not an event of the trace: the
    /// trace ends nonterminating).
    pub(crate) fn timeout(
        &mut self,
        recorder: &mut dyn Recorder,
        task: Option<&str>,
        after_secs: f64,
        sim: &Sim,
    ) {
        let subject = task.unwrap_or("run").to_string();
        let e = rec::EventRecord {
            label: String::new(),
            kind: EventKind::Timeout,
            detail: format!("`{subject}` ran past its limit of {after_secs} s"),
            decided_by: String::new(),
            margin: None,
            subject,
            tick: sim.tick(),
            time_secs: sim.time_secs(),
        };
        let r = recorder.event(&e);
        self.keep(r);
    }

    /// One tick's sample: the world's poses, the wrench, the joints, what the servos
    /// commanded and what the monitors found.
    pub(crate) fn tick(
        &mut self,
        recorder: &mut dyn Recorder,
        sim: &Sim,
        sensed: &Sensed,
        commands: Vec<rec::ServoCommand>,
        monitored: &[Monitored],
        active: Vec<String>,
    ) {
        let s = sample(
            &self.header_bodies,
            sim,
            sensed,
            commands,
            monitored,
            active,
        );
        let r = recorder.tick_owned(s);
        self.keep(r);
    }

    /// Writes the summary; returns the first error any call reported.
    pub(crate) fn finish(
        mut self,
        recorder: &mut dyn Recorder,
        summary: &rec::RunSummary,
    ) -> Option<String> {
        let r = recorder.finish(summary);
        self.keep(r);
        self.error
    }
}

fn event_record(e: &TraceEvent) -> rec::EventRecord {
    rec::EventRecord {
        label: e.label.clone(),
        kind: e.kind,
        subject: e.subject.clone(),
        tick: e.tick,
        time_secs: e.time_secs,
        detail: e.detail.clone(),
        decided_by: e
            .decided_by
            .as_ref()
            .map(|d| d.predicate.clone())
            .unwrap_or_default(),
        margin: e.decided_by.as_ref().map(|d| d.margin),
    }
}

pub fn pose(p: &Isometry3<f64>) -> rec::Pose {
    let q = p.rotation.quaternion();
    rec::Pose {
        translation: p.translation.vector.into(),
        rotation_xyzw: [q.i, q.j, q.k, q.w],
    }
}

fn header(scenario: &Scenario, sim: &Sim) -> rec::RunHeader {
    use taskgram_sim::ShapeKind;
    let bodies = sim
        .bodies()
        .into_iter()
        .map(|b| rec::Body {
            color: match b.kind {
                taskgram_sim::BodyKind::Link => [0.6, 0.65, 0.75, 1.0],
                taskgram_sim::BodyKind::Object => [0.75, 0.6, 0.45, 1.0],
            },
            kind: match b.kind {
                taskgram_sim::BodyKind::Link => rec::BodyKind::Link,
                taskgram_sim::BodyKind::Object => rec::BodyKind::Object,
            },
            name: b.name,
            shapes: b
                .shapes
                .into_iter()
                .filter_map(|s| {
                    let geometry = match s.shape {
                        ShapeKind::Box { size } => rec::Geometry::Box {
                            half_extents_m: [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0],
                        },
                        ShapeKind::Sphere { radius } => rec::Geometry::Sphere { radius_m: radius },
                        ShapeKind::Cylinder { radius, height } => rec::Geometry::Cylinder {
                            radius_m: radius,
                            half_height_m: height / 2.0,
                        },
                        ShapeKind::Capsule { radius, height } => rec::Geometry::Capsule {
                            radius_m: radius,
                            half_height_m: height / 2.0,
                        },
                        ShapeKind::Mesh {
                            vertices,
                            triangles,
                        } => rec::Geometry::Mesh {
                            vertices_m: vertices,
                            triangles,
                        },
                        ShapeKind::Other(_) => return None,
                    };
                    Some(rec::Shape {
                        body_from_shape: pose(&s.body_from_shape),
                        geometry,
                    })
                })
                .collect(),
        })
        .collect();
    // Attachments are named as the scenario names its files (the scenario by its file name,
    // the program and the URDF by the paths written in it, relative to the scenario), so a
    // recording neither carries the paths of the machine it was made on nor depends on the
    // directory the run was started from.
    let scenario_name = scenario.path.file_name().map_or_else(
        || scenario.path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let mut attachments = vec![
        (scenario_name, scenario.text.clone()),
        (
            scenario.file.program.clone(),
            scenario.program_source.text.clone(),
        ),
    ];
    let world = &scenario.file.world;
    // The robot's URDF and SRDF and every fixture's URDF, so that the recording holds the
    // files the run was built from.
    let urdfs = std::iter::once(&world.robot.urdf)
        .chain(world.robot.srdf.as_ref())
        .chain(world.fixtures.iter().map(|f| &f.urdf));
    for urdf in urdfs {
        if let Ok(text) = std::fs::read_to_string(scenario.dir().join(urdf)) {
            attachments.push((urdf.display().to_string(), text));
        }
    }
    rec::RunHeader {
        scenario_name: scenario.name.clone(),
        attachments,
        program_text: scenario.program_source.text.clone(),
        dt_secs: sim.dt_secs(),
        bodies,
        joint_names: sim.joint_names(),
        tool_frame: scenario.file.world.robot.tool_link.clone(),
        sensor_frame: scenario.file.world.robot.sensor_link.clone(),
        metadata: vec![
            ("taskgram_version".into(), env!("CARGO_PKG_VERSION").into()),
            ("main".into(), scenario.program.main_name().to_string()),
        ],
        program_graph: program_graph(scenario),
    }
}

/// The program's Recursive Transition Network as the recording draws it, laid out by
/// [`taskgram_traces::rtn::layout`].
fn program_graph(scenario: &Scenario) -> rec::ProgramGraph {
    use taskgram_traces::rtn::{NodeIx, NodeKind, Rtn, layout};
    let rtn = Rtn::new(&scenario.program, &scenario.analysis);
    let position = layout::positions(&rtn);
    let task_name = |t: taskgram_language::TaskId| scenario.program.task(t).name.clone();
    let nodes = rtn
        .nodes
        .iter()
        .enumerate()
        .map(|(i, node)| {
            let task = match node.kind {
                NodeKind::Servo { task } | NodeKind::CallTask { task } => Some(task_name(task)),
                _ => None,
            };
            rec::ProgramNode {
                id: node.id.clone(),
                label: layout::caption(&rtn, NodeIx(i)),
                task,
                position: position[i],
            }
        })
        .collect();
    let edges = rtn
        .edges
        .iter()
        .map(|e| (rtn.node(e.from).id.clone(), rtn.node(e.to).id.clone()))
        .collect();
    rec::ProgramGraph { nodes, edges }
}

fn sample(
    header_bodies: &[rec::Body],
    sim: &Sim,
    s: &Sensed,
    commands: Vec<rec::ServoCommand>,
    monitored: &[Monitored],
    active: Vec<String>,
) -> rec::TickSample {
    let poses: Vec<(&str, Isometry3<f64>)> = sim.body_poses_by_name().collect();
    rec::TickSample {
        tick: s.tick,
        time_secs: s.time_secs,
        body_poses: header_bodies
            .iter()
            .map(|body| {
                // By name: a removed object is gone from the sim's list.
                poses
                    .iter()
                    .find(|(name, _)| *name == body.name.as_str())
                    .map(|(_, p)| pose(p))
            })
            .collect(),
        tool_pose: pose(&s.world_from_tool),
        force_sensor_n: s.force_sensor_n.into(),
        torque_sensor_nm: s.torque_sensor_nm.into(),
        force_world_n: s.force_world_n.into(),
        torque_world_nm: s.torque_world_nm.into(),
        joint_positions_rad: s.joint_positions.clone(),
        joint_velocities_radps: sim.joint_velocities(),
        commands,
        predicates: monitored
            .iter()
            .map(|(name, role, value, margin)| rec::PredicateSample {
                name: name.clone(),
                role: *role,
                value: *value,
                margin: *margin,
            })
            .collect(),
        active_tasks: active,
    }
}

/// A recorder that records nothing, for runs without files.
#[derive(Debug, Default)]
pub struct NoRecorder;

impl Recorder for NoRecorder {
    fn begin(&mut self, _: &rec::RunHeader) -> Result<(), rec::RecordError> {
        Ok(())
    }
    fn event(&mut self, _: &rec::EventRecord) -> Result<(), rec::RecordError> {
        Ok(())
    }
    fn tick(&mut self, _: &rec::TickSample) -> Result<(), rec::RecordError> {
        Ok(())
    }
    fn finish(&mut self, _: &rec::RunSummary) -> Result<(), rec::RecordError> {
        Ok(())
    }
}
