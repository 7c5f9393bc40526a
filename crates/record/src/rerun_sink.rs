//! The rerun sink: an `.rrd` file for the rerun viewer (SDK 0.36.3).
//!
//! Entities (timelines `tick` and `sim_time`, simulated, never wall-clock):
//!
//! | path | archetype | when |
//! | --- | --- | --- |
//! | `world` | `ViewCoordinates` (right-handed, z up) | static |
//! | `world/links/<link>`, `world/objects/<object>` | `Transform3D` (world from body) | every logged tick it moved (the first always; a body that does not move, the table, has one row); a recursive `Clear` when the body leaves the world |
//! | `…/<body>/shape_<i>` | `Transform3D` (body from shape) + `Boxes3D` / `Ellipsoids3D` / `Cylinders3D` / `Capsules3D` / `Mesh3D` (a plane is a thin box) | static for links; at time 0 for objects, which a `remove` fault can clear |
//! | `world/tool` | `Transform3D` (world from tool) | every logged tick it moved |
//! | `world/tool/label` | `Points3D` labelled with the active tasks | when they change |
//! | `world/tool_path/<k>` | `LineStrips3D`: strip `k` of the tool's path, at most [`TOOL_PATH_STRIP_POINTS`] points, each strip starting where the previous ended | the open strip every [`TOOL_PATH_EVERY_SECS`], and when it is full or the run ends |
//! | `world/wrist_force` | `Arrows3D` of the world-frame force at the tool, [`FORCE_ARROW_M_PER_N`] | every logged tick |
//! | `plots/force` | `Scalars`: the world-frame force in N, three series (`SeriesLines` names `x`, `y`, `z` in red, green, blue; static) | every logged tick |
//! | `plots/margin/<predicate>` | `Scalars`, the predicate's margin | every logged tick it is monitored |
//! | `plots/joints` | `Scalars`: the joint positions in rad, one series per joint of the header, in its order (`SeriesLines` names: the joints', static) | every logged tick |
//! | `events` | `TextLog`, failures at level ERROR | every trace event |
//! | `active_task` | `StateChange` (the active tasks, outermost first) | when they change |
//! | `program_graph` | `GraphEdges` (directed) and `GraphNodes` (ids, labels, positions) of the header's [`ProgramGraph`](crate::ProgramGraph) | static |
//! | `program_graph` | `GraphNodes` colours: the labels of the active tasks' nodes in [`ACTIVE_NODE_COLOR`] | when the active tasks change |
//! | `program_graph/active` | `GraphNodes`: a dot of [`ACTIVE_NODE_COLOR`] over each active node (same id, no label); none when idle | when the active tasks change |
//! | `run/program`, `run/files/<path>`, `run/summary` | `TextDocument`; a file under the path the scenario names it by, a part per component (`run/files/../../robots/arm/arm.urdf`) | static / at the end |
//!
//! The blueprint (sent first in the file) opens a 3D view of `world` with the
//! program's graph under it, beside the force plot, the margin plot, the
//! active-task timeline and the event log.
//!
//! # Cost
//!
//! The per-tick data (transforms, the force arrow, force, joint and margin
//! scalars) is buffered and sent column-wise with
//! [`RecordingStream::send_columns`], one chunk per entity every
//! [`BATCH_ROWS`] logged ticks or [`BATCH_SECS`] of simulated time,
//! whichever comes first, and when the recording finishes. Logging row by
//! row cost a serialization, a size computation and a channel send per
//! entity per tick (see `BENCHMARKS.md`, § record). Events and changes of
//! the active task are rare and logged at once. The tool's path is cut
//! into strips so that re-logging the open strip costs at most
//! [`TOOL_PATH_STRIP_POINTS`] points, not the whole path so far.
//!
//! Every chunk costs rerun's file writer an encoding and an entry in the
//! file's footer, and each row its index columns (a row id and two times),
//! and on a 2-core machine that work slows the run beside it (BENCHMARKS.md,
//! "Recording's own work"): a shape's placement and geometry go in one call,
//! the static scene is handed on at `begin` rather than at the batcher's next
//! wall-clock tick, the force and the joints are one entity each with a
//! series per axis or joint, and a body's transform gets a row only when it
//! moved since its last row (rerun shows the latest row at every time).
//!
//! A process killed mid-run loses what is buffered (at most one batch) on
//! top of what rerun itself had not yet written; the MCAP file is the one
//! that promises to be readable up to its last chunk.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

mod blueprint;
mod columns;
mod viewer;

use blueprint::blueprint;
use columns::{Pending, Series};
use rerun::{EntityPath, EntityPathPart, RecordingStream};
pub use viewer::{spawn_viewer, spawn_viewer_with_search_path};

use crate::{
    BodyKind, EventRecord, Geometry, Pose, RecordError, Recorder, RunHeader, RunSummary, TickSample,
};

/// Length of the force arrow per newton of force.
pub const FORCE_ARROW_M_PER_N: f32 = 0.01;
/// How often, in simulated seconds, the open strip of the tool's path is
/// logged again, so that the viewer shows the path growing. Each is a chunk of
/// its own, which costs memory until the recording closes (see
/// [`BATCH_SECS`]): at 0.1 s a 600 s run grew 21 KiB per simulated second.
pub const TOOL_PATH_EVERY_SECS: f64 = 1.0;
/// Points in one strip of the tool's path; a full strip is logged a last
/// time and a new entity starts. Bounds the cost of re-logging the open strip.
pub const TOOL_PATH_STRIP_POINTS: usize = 1000;
/// Logged ticks buffered before they are sent column-wise.
pub const BATCH_ROWS: usize = 10000;
/// Simulated seconds buffered before they are sent column-wise, so that the
/// viewer of a long run at a low logging rate still gets data regularly.
/// Every chunk costs memory for as long as the recording is open (rerun's
/// encoder keeps an index entry per chunk for the file's footer): with 1 s
/// batches a 300 s run held 70 MiB and grew 176 KiB per simulated second;
/// with 10 s batches (and [`TOOL_PATH_EVERY_SECS`] at 1 s) it grows 21 KiB/s,
/// with 60 s batches 9.5 KiB/s but a larger buffer (BENCHMARKS.md, "600 s").
pub const BATCH_SECS: f64 = 10.0;
/// The timeline of simulated time.
pub const TIMELINE_SIM_TIME: &str = "sim_time";
/// The timeline of control ticks.
pub const TIMELINE_TICK: &str = "tick";
/// The force plot's series colours, x, y, z.
pub const FORCE_AXIS_COLORS: [[u8; 3]; 3] = [[220, 50, 50], [40, 160, 60], [50, 90, 220]];
/// The force plot's entity: a series per world axis.
pub const PLOT_FORCE: &str = "plots/force";
/// The joints' plot entity: a series per joint.
pub const PLOT_JOINTS: &str = "plots/joints";
/// The entity of the program's graph.
pub const PROGRAM_GRAPH: &str = "program_graph";
/// A node of the program's graph while its task runs.
pub const ACTIVE_NODE_COLOR: [u8; 3] = [255, 150, 20];
/// A node of the program's graph otherwise.
pub const IDLE_NODE_COLOR: [u8; 3] = [150, 155, 170];
/// The entity of the dots over the active nodes.
pub const PROGRAM_GRAPH_ACTIVE: &str = "program_graph/active";
/// Radius of a dot over an active node, and how far above the node's centre it
/// sits (a labelled node is drawn as its label's box), in the graph view's units.
pub const ACTIVE_DOT: (f32, f32) = (7.0, 24.0);

/// Records a run into a rerun `.rrd` file. See the [module docs](self).
pub struct RerunRecorder {
    path: PathBuf,
    /// `None` once finished.
    rec: Option<RecordingStream>,
    /// One per body of the header, then `world/tool`; built once.
    transform_paths: Vec<EntityPath>,
    /// Per body of the header: it has left the world and its entity is cleared.
    removed: Vec<bool>,
    /// Per path of `transform_paths`: the last pose it got a row for, as logged (f32).
    last_pose: Vec<Option<([f32; 3], [f32; 4])>>,
    /// Joints of the header: the number of series of `plots/joints`.
    joint_count: usize,
    /// Index into `pending.margins` by predicate name.
    margin_index: HashMap<String, usize>,
    pending: Pending,
    tool_strip_m: Vec<[f32; 3]>,
    tool_strip_index: usize,
    tool_path_logged_secs: Option<f64>,
    active_tasks: Option<Vec<String>>,
    /// Per node of the header's program graph: its id, position and the task that
    /// makes it active.
    graph_nodes: Vec<(String, [f32; 2], Option<String>)>,
    last_tick: (u64, f64),
}

impl std::fmt::Debug for RerunRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RerunRecorder")
            .field("path", &self.path)
            .field("finished", &self.rec.is_none())
            .finish_non_exhaustive()
    }
}

fn path_of(parts: &[&str]) -> EntityPath {
    // Parts are escaped, so a name with `/` or spaces stays one part.
    EntityPath::new(parts.iter().map(|p| EntityPathPart::new(*p)).collect())
}

/// `run/files/…` for an attached file, one entity part per component of its name (the path
/// the scenario wrote, relative to it: `../../robots/arm/arm.urdf`), so that the viewer lists
/// the files as a tree, not as one part with its slashes escaped. `.` and empty components
/// (`./a`, `a//b`) are left out; `..` stays a part of its own.
fn attachment_path(name: &str) -> EntityPath {
    let mut parts = vec!["run", "files"];
    parts.extend(
        name.split(['/', '\\'])
            .filter(|c| !c.is_empty() && *c != "."),
    );
    path_of(&parts)
}

fn rgb(c: [u8; 3]) -> rerun::Color {
    rerun::Color::from_rgb(c[0], c[1], c[2])
}

fn f32x3(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

fn transform(pose: &Pose) -> rerun::Transform3D {
    rerun::Transform3D::from_translation_rotation(
        f32x3(pose.translation),
        rerun::Quaternion::from_xyzw(pose.rotation_xyzw.map(|x| x as f32)),
    )
}

fn color(rgba: [f32; 4]) -> rerun::Color {
    let [r, g, b, a] = rgba.map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8);
    rerun::Color::from_unmultiplied_rgba(r, g, b, a)
}

impl RerunRecorder {
    /// Creates (or truncates) the `.rrd` file at `path`, with the blueprint
    /// as its first content. `application_id` groups recordings in the
    /// viewer (and blueprints are kept per application).
    pub fn create(path: &Path, application_id: &str) -> Result<Self, RecordError> {
        let error = |message: String| RecordError::Rerun {
            path: path.display().to_string(),
            message,
        };
        let application_id = rerun::ApplicationId::try_new(application_id)
            .map_err(|e| error(format!("invalid application id `{application_id}`: {e}")))?;
        let rec = rerun::RecordingStreamBuilder::new(application_id)
            .with_blueprint(blueprint())
            .save(path)
            .map_err(|e| error(e.to_string()))?;
        // The run's timelines are simulated (`tick`, `sim_time`). rerun would also stamp every
        // `log` call with the wall clock (`log_time`): a third index on those chunks, one the
        // views do not use, and a file that differs from run to run of the same scenario.
        rec.set_log_time_enabled(false);
        Ok(RerunRecorder {
            path: path.to_owned(),
            rec: Some(rec),
            transform_paths: Vec::new(),
            removed: Vec::new(),
            last_pose: Vec::new(),
            joint_count: 0,
            margin_index: HashMap::new(),
            pending: Pending::default(),
            tool_strip_m: Vec::new(),
            tool_strip_index: 0,
            tool_path_logged_secs: None,
            active_tasks: None,
            graph_nodes: Vec::new(),
            last_tick: (0, 0.0),
        })
    }

    fn rec(&self) -> Result<&RecordingStream, RecordError> {
        self.rec.as_ref().ok_or_else(|| RecordError::Write {
            path: self.path.display().to_string(),
            message: "the recording is already finished".to_owned(),
        })
    }

    fn error(&self, e: impl std::fmt::Display) -> RecordError {
        RecordError::Rerun {
            path: self.path.display().to_string(),
            message: e.to_string(),
        }
    }

    /// Logs the open strip of the tool's path at the current time.
    fn log_tool_strip(&self) -> Result<(), RecordError> {
        let strip = rerun::LineStrips3D::new([self.tool_strip_m.as_slice()]).with_radii([0.002]);
        self.rec()?
            .log(
                path_of(&["world", "tool_path", &self.tool_strip_index.to_string()]),
                &strip,
            )
            .map_err(|e| self.error(e))
    }

    /// The graph's structure, static; its colours follow the active tasks.
    fn log_program_graph(&mut self, graph: &crate::ProgramGraph) -> Result<(), RecordError> {
        if graph.nodes.is_empty() {
            return Ok(());
        }
        let rec = self.rec()?;
        rec.log_static(
            PROGRAM_GRAPH,
            &rerun::GraphNodes::new(graph.nodes.iter().map(|n| n.id.as_str()))
                .with_labels(graph.nodes.iter().map(|n| n.label.as_str()))
                .with_positions(graph.nodes.iter().map(|n| n.position))
                .with_show_labels(true),
        )
        .map_err(|e| self.error(e))?;
        rec.log_static(
            PROGRAM_GRAPH,
            &rerun::GraphEdges::new(graph.edges.iter().map(|(a, b)| (a.as_str(), b.as_str())))
                .with_directed_edges(),
        )
        .map_err(|e| self.error(e))?;
        self.graph_nodes = graph
            .nodes
            .iter()
            .map(|n| (n.id.clone(), n.position, n.task.clone()))
            .collect();
        Ok(())
    }

    /// The graph's nodes coloured for these active tasks, and a dot over each
    /// active one.
    fn log_active_nodes(&self, active: &[String]) -> Result<(), RecordError> {
        if self.graph_nodes.is_empty() {
            return Ok(());
        }
        let is_active: Vec<bool> = self
            .graph_nodes
            .iter()
            .map(|(_, _, t)| t.as_ref().is_some_and(|t| active.contains(t)))
            .collect();
        let colors = rerun::GraphNodes::update_fields().with_colors(is_active.iter().map(|&a| {
            rgb(if a {
                ACTIVE_NODE_COLOR
            } else {
                IDLE_NODE_COLOR
            })
        }));
        let rec = self.rec()?;
        rec.log(PROGRAM_GRAPH, &colors).map_err(|e| self.error(e))?;
        let on: Vec<&(String, [f32; 2], Option<String>)> = self
            .graph_nodes
            .iter()
            .zip(&is_active)
            .filter_map(|(n, &a)| a.then_some(n))
            .collect();
        let (radius, above) = ACTIVE_DOT;
        let dots = if on.is_empty() {
            rerun::GraphNodes::clear_fields()
        } else {
            rerun::GraphNodes::new(on.iter().map(|(id, _, _)| id.as_str()))
                .with_positions(on.iter().map(|(_, [x, y], _)| [*x, *y - above]))
                .with_colors(on.iter().map(|_| rgb(ACTIVE_NODE_COLOR)))
                .with_radii(on.iter().map(|_| radius))
                .with_show_labels(false)
        };
        rec.log(PROGRAM_GRAPH_ACTIVE, &dots)
            .map_err(|e| self.error(e))
    }

    fn set_time(&self, tick: u64, time_secs: f64) -> Result<(), RecordError> {
        let rec = self.rec()?;
        rec.set_time_sequence(TIMELINE_TICK, tick as i64);
        rec.set_duration_secs(TIMELINE_SIM_TIME, time_secs);
        Ok(())
    }
}

impl Recorder for RerunRecorder {
    fn begin(&mut self, header: &RunHeader) -> Result<(), RecordError> {
        let rec = self.rec()?.clone();
        let err = |e: rerun::RecordingStreamError| self.error(e);
        self.set_time(0, 0.0)?;
        rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(err)?;
        let mut body_paths = Vec::with_capacity(header.bodies.len());
        for body in &header.bodies {
            let group = match body.kind {
                BodyKind::Link => "links",
                BodyKind::Object => "objects",
            };
            let body_path = path_of(&["world", group, &body.name]);
            let body_color = color(body.color);
            // An object can be removed mid-run, and static data cannot be
            // cleared: its shapes are logged at time 0 instead.
            let is_static = body.kind == BodyKind::Link;
            let log_shape = |path: EntityPath, shape: &[&dyn rerun::AsComponents; 2]| {
                rec.log_with_static(path, is_static, shape)
            };
            for (i, shape) in body.shapes.iter().enumerate() {
                let shape_path = body_path.join(&path_of(&[&format!("shape_{i}")]));
                // The shape's placement and its geometry in one call: one chunk, not two.
                let placement = transform(&shape.body_from_shape);
                let log_shape = |path: EntityPath, geometry: &dyn rerun::AsComponents| {
                    log_shape(path, &[&placement as &dyn rerun::AsComponents, geometry])
                };
                let result = match &shape.geometry {
                    Geometry::Box { half_extents_m } => log_shape(
                        shape_path,
                        &rerun::Boxes3D::from_half_sizes([f32x3(*half_extents_m)])
                            .with_colors([body_color])
                            .with_fill_mode(rerun::FillMode::Solid),
                    ),
                    Geometry::Sphere { radius_m } => log_shape(
                        shape_path,
                        &rerun::Ellipsoids3D::from_radii([*radius_m as f32])
                            .with_colors([body_color])
                            .with_fill_mode(rerun::FillMode::Solid),
                    ),
                    Geometry::Cylinder {
                        radius_m,
                        half_height_m,
                    } => log_shape(
                        shape_path,
                        &rerun::Cylinders3D::from_lengths_and_radii(
                            [2.0 * *half_height_m as f32],
                            [*radius_m as f32],
                        )
                        .with_colors([body_color]),
                    ),
                    Geometry::Capsule {
                        radius_m,
                        half_height_m,
                    } => {
                        let h = *half_height_m as f32;
                        log_shape(
                            shape_path,
                            &rerun::Capsules3D::from_endpoints_and_radii(
                                [[0.0, 0.0, -h]],
                                [[0.0, 0.0, h]],
                                [*radius_m as f32],
                            )
                            .with_colors([body_color]),
                        )
                    }
                    Geometry::Mesh {
                        vertices_m,
                        triangles,
                    } => log_shape(
                        shape_path,
                        &rerun::Mesh3D::new(vertices_m.iter().map(|v| f32x3(*v)))
                            .with_triangle_indices(
                                triangles
                                    .iter()
                                    .map(|&[a, b, c]| rerun::TriangleIndices::from([a, b, c])),
                            )
                            .with_albedo_factor(body_color.0),
                    ),
                    Geometry::Plane => log_shape(
                        shape_path,
                        &rerun::Boxes3D::from_centers_and_half_sizes(
                            [[0.0, 0.0, -0.0005]],
                            [[10.0, 10.0, 0.0005]],
                        )
                        .with_colors([body_color])
                        .with_fill_mode(rerun::FillMode::Solid),
                    ),
                };
                result.map_err(err)?;
            }
            body_paths.push(body_path);
        }
        rec.log_static(
            "run/program",
            &rerun::TextDocument::new(header.program_text.clone()),
        )
        .map_err(err)?;
        for (name, contents) in &header.attachments {
            rec.log_static(
                attachment_path(name),
                &rerun::TextDocument::new(contents.clone()),
            )
            .map_err(err)?;
        }
        let mut about = format!(
            "# {}\n\ndt = {} s\n\n",
            header.scenario_name, header.dt_secs
        );
        for (key, value) in &header.metadata {
            about.push_str(&format!("- **{key}**: {value}\n"));
        }
        rec.log_static("run/about", &rerun::TextDocument::from_markdown(about))
            .map_err(err)?;
        // The arrow's colour never changes: static, once.
        rec.log_static(
            "world/wrist_force",
            &rerun::Arrows3D::update_fields().with_colors([rerun::Color::from_rgb(230, 60, 40)]),
        )
        .map_err(err)?;
        // The plots' series are named once; every row then holds one scalar per series.
        rec.log_static(
            PLOT_FORCE,
            // x, y, z in red, green and blue, as the viewer draws the world's axes.
            &rerun::SeriesLines::new()
                .with_names(["x", "y", "z"])
                .with_colors(FORCE_AXIS_COLORS.map(rgb)),
        )
        .map_err(err)?;
        if !header.joint_names.is_empty() {
            rec.log_static(
                PLOT_JOINTS,
                &rerun::SeriesLines::new()
                    .with_names(header.joint_names.iter().map(String::as_str)),
            )
            .map_err(err)?;
        }
        self.log_program_graph(&header.program_graph)?;
        self.removed = vec![false; body_paths.len()];
        let mut transform_paths = body_paths;
        transform_paths.push(path_of(&["world", "tool"]));
        self.pending.translations_m = vec![Vec::new(); transform_paths.len()];
        self.pending.rotations_xyzw = vec![Vec::new(); transform_paths.len()];
        self.pending.pose_rows = vec![Vec::new(); transform_paths.len()];
        self.last_pose = vec![None; transform_paths.len()];
        self.transform_paths = transform_paths;
        self.joint_count = header.joint_names.len();
        // Hand the static scene to the file writer now. rerun's batcher would hold it until its
        // next 200 ms (wall-clock) tick, which a run shorter than that never reaches: the scene
        // was then encoded at the run's end, while the run waited for the file.
        rec.flush_async().map_err(|e| self.error(e))?;
        Ok(())
    }

    fn event(&mut self, event: &EventRecord) -> Result<(), RecordError> {
        self.set_time(event.tick, event.time_secs)?;
        let level = if event.kind.is_failure() {
            rerun::TextLogLevel::ERROR
        } else {
            rerun::TextLogLevel::INFO
        };
        let text = if event.detail.is_empty() {
            format!("{} ({})", event.label, event.subject)
        } else {
            format!("{} ({}): {}", event.label, event.subject, event.detail)
        };
        self.rec()?
            .log("events", &rerun::TextLog::new(text).with_level(level))
            .map_err(|e| self.error(e))
    }

    fn tick(&mut self, sample: &TickSample) -> Result<(), RecordError> {
        self.set_time(sample.tick, sample.time_secs)?;
        self.last_tick = (sample.tick, sample.time_secs);
        let newly_removed = |(i, (pose, removed)): (usize, (&Option<_>, &bool))| {
            (pose.is_none() && !removed).then_some(i)
        };
        let mut removals = sample
            .body_poses
            .iter()
            .zip(&self.removed)
            .enumerate()
            .filter_map(newly_removed)
            .peekable();
        if removals.peek().is_some() {
            let removals: Vec<usize> = removals.collect();
            // Send what the body still has, so that every buffered column
            // has a row for every buffered tick; from now on it has none.
            self.send_pending()?;
            for i in removals {
                self.removed[i] = true;
                self.rec()?
                    .log(self.transform_paths[i].clone(), &rerun::Clear::recursive())
                    .map_err(|e| self.error(e))?;
            }
        }
        let p = &mut self.pending;
        let row = p.ticks.len();
        p.ticks.push(sample.tick as i64);
        p.times_secs.push(sample.time_secs);
        let poses = sample.body_poses.iter().map(Option::as_ref);
        let poses = poses.chain([Some(&sample.tool_pose)]);
        let buffers = p
            .translations_m
            .iter_mut()
            .zip(&mut p.rotations_xyzw)
            .zip(&mut p.pose_rows)
            .zip(&mut self.last_pose);
        for (pose, (((translations, rotations), rows), last)) in poses.zip(buffers) {
            if let Some(pose) = pose {
                let logged = (
                    f32x3(pose.translation),
                    pose.rotation_xyzw.map(|x| x as f32),
                );
                // Unmoved since its last row (as logged, in f32): rerun shows that row.
                if *last != Some(logged) {
                    *last = Some(logged);
                    translations.push(logged.0);
                    rotations.push(logged.1);
                    rows.push(row);
                }
            }
        }
        let tool_m = f32x3(sample.tool_pose.translation);
        p.tool_m.push(tool_m);
        p.force_world_n.extend(sample.force_world_n);
        // A row per tick of exactly one scalar per joint, whatever the sample holds.
        let joints = sample.joint_positions_rad.iter().copied();
        p.joints_rad.extend(
            joints
                .chain(std::iter::repeat(f64::NAN))
                .take(self.joint_count),
        );
        for predicate in &sample.predicates {
            let i = match self.margin_index.get(predicate.name.as_str()) {
                Some(&i) => i,
                None => {
                    p.margins.push(Series {
                        path: path_of(&["plots", "margin", &predicate.name]),
                        ticks: Vec::new(),
                        times_secs: Vec::new(),
                        values: Vec::new(),
                    });
                    let i = p.margins.len() - 1;
                    self.margin_index.insert(predicate.name.clone(), i);
                    i
                }
            };
            let series = &mut p.margins[i];
            series.ticks.push(sample.tick as i64);
            series.times_secs.push(sample.time_secs);
            series.values.push(predicate.margin);
        }
        let batch_full = p.ticks.len() >= BATCH_ROWS
            || p.times_secs
                .first()
                .is_some_and(|t0| sample.time_secs - t0 >= BATCH_SECS);
        if batch_full {
            self.send_pending()?;
        }

        if self.active_tasks.as_ref() != Some(&sample.active_tasks) {
            let rec = self.rec()?;
            let label = if sample.active_tasks.is_empty() {
                "(idle)".to_owned()
            } else {
                sample.active_tasks.join(" > ")
            };
            rec.log("active_task", &rerun::StateChange::single(label.clone()))
                .map_err(|e| self.error(e))?;
            rec.log(
                "world/tool/label",
                &rerun::Points3D::new([[0.0f32, 0.0, 0.0]])
                    .with_labels([label])
                    .with_radii([0.005]),
            )
            .map_err(|e| self.error(e))?;
            self.log_active_nodes(&sample.active_tasks)?;
            self.active_tasks = Some(sample.active_tasks.clone());
        }

        self.tool_strip_m.push(tool_m);
        let due = self
            .tool_path_logged_secs
            .is_none_or(|t| sample.time_secs - t >= TOOL_PATH_EVERY_SECS);
        let full = self.tool_strip_m.len() >= TOOL_PATH_STRIP_POINTS;
        if due || full {
            self.log_tool_strip()?;
            self.tool_path_logged_secs = Some(sample.time_secs);
        }
        if full {
            // The next strip starts where this one ended, so the path has no gap.
            self.tool_strip_index += 1;
            self.tool_strip_m.clear();
            self.tool_strip_m.push(tool_m);
        }
        Ok(())
    }

    fn finish(&mut self, summary: &RunSummary) -> Result<(), RecordError> {
        if self.rec.is_none() {
            return Ok(());
        }
        let mut result = self.send_pending();
        if !self.tool_strip_m.is_empty() {
            result = result.and(self.log_tool_strip());
        }
        let mut text = format!(
            "# Outcome: {}\n\nmember of the predicted language: {}\n\nticks: {}, simulated: {} s\n",
            summary.outcome, summary.member, summary.ticks, summary.sim_secs
        );
        if let Some(error) = &summary.error {
            text.push_str(&format!("\nstopped early: {error}\n"));
        }
        if !summary.properties.is_empty() {
            text.push_str("\n## Properties of the realized trace\n\n");
            for p in &summary.properties {
                text.push_str(&format!(
                    "- `{}`: {} — `{}`\n",
                    p.name,
                    p.verdict(),
                    p.formula
                ));
            }
        }
        let rec = self.rec.take().expect("checked above");
        let logged = rec.log("run/summary", &rerun::TextDocument::from_markdown(text));
        result = result.and(logged.map_err(|e| self.error(e)));
        // Flushing blocks until the file sink has written everything.
        let flushed = rec.flush_blocking();
        result = result.and(flushed.map_err(|e| self.error(e)));
        rec.disconnect();
        result
    }
}

impl Drop for RerunRecorder {
    fn drop(&mut self) {
        if self.rec.is_some() {
            // Nobody is left to report to; the summary says why it ended.
            let _ = self.finish(&RunSummary {
                outcome: "aborted".to_owned(),
                member: false,
                ticks: self.last_tick.0,
                sim_secs: self.last_tick.1,
                error: Some("the recorder was dropped before `finish`".to_owned()),
                properties: Vec::new(),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::attachment_path;

    #[test]
    fn an_attached_file_is_a_tree_of_its_path_components() {
        assert_eq!(
            attachment_path("../../robots/ur5e_probe/ur5e_probe.urdf").to_string(),
            "/run/files/../../robots/ur5e_probe/ur5e_probe.urdf"
        );
        assert_eq!(
            attachment_path("../../robots/ur5e_probe/ur5e_probe.urdf").len(),
            7
        );
        assert_eq!(
            attachment_path("nominal.toml").to_string(),
            "/run/files/nominal.toml"
        );
        assert_eq!(
            attachment_path("./fixture//hole.urdf").to_string(),
            "/run/files/fixture/hole.urdf"
        );
        // A name with a space stays one part (rerun escapes the space).
        assert_eq!(attachment_path("my cell.toml").len(), 3);
    }
}
