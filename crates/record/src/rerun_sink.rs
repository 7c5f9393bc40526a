//! The rerun sink: an `.rrd` file for the rerun viewer (SDK 0.36.3).
//!
//! Entities (timelines `tick` and `sim_time`, simulated, never wall-clock):
//!
//! | path | archetype | when |
//! | --- | --- | --- |
//! | `world` | `ViewCoordinates` (right-handed, z up) | static |
//! | `world/links/<link>`, `world/objects/<object>` | `Transform3D` (world from body) | every logged tick |
//! | `…/<body>/shape_<i>` | `Transform3D` (body from shape) + `Boxes3D` / `Ellipsoids3D` / `Cylinders3D` / `Capsules3D` / `Mesh3D` (a plane is a thin box) | static |
//! | `world/tool` | `Transform3D` (world from tool) | every logged tick |
//! | `world/tool/label` | `Points3D` labelled with the active tasks | when they change |
//! | `world/tool_path` | `LineStrips3D` of the tool's positions so far | every [`TOOL_PATH_EVERY_SECS`] and at the end |
//! | `world/wrist_force` | `Arrows3D` of the world-frame force at the tool, [`FORCE_ARROW_M_PER_N`] | every logged tick |
//! | `plots/force/{x,y,z}` | `Scalars`, world-frame force in N | every logged tick |
//! | `plots/margin/<predicate>` | `Scalars`, the predicate's margin | every logged tick it is monitored |
//! | `plots/joints/<joint>` | `Scalars`, joint position in rad | every logged tick |
//! | `events` | `TextLog`, failures at level ERROR | every trace event |
//! | `active_task` | `StateChange` (the active tasks, outermost first) | when they change |
//! | `run/program`, `run/files/<name>`, `run/summary` | `TextDocument` | static / at the end |
//!
//! The blueprint (sent first in the file) opens a 3D view of `world` beside
//! the force plot, the margin plot, the active-task timeline and the event log.

use std::collections::HashMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

use rerun::blueprint::{
    Blueprint, Horizontal, Spatial3DView, StateTimelineView, TextLogView, TimeSeriesView, Vertical,
};
use rerun::{EntityPath, EntityPathPart, RecordingStream};

use crate::{
    BodyKind, EventRecord, Geometry, Pose, RecordError, Recorder, RunHeader, RunSummary, TickSample,
};

/// Length of the force arrow per newton of force.
pub const FORCE_ARROW_M_PER_N: f32 = 0.01;
/// How often, in simulated seconds, the tool's whole path is logged again.
/// Logging it every tick would cost O(ticks²).
pub const TOOL_PATH_EVERY_SECS: f64 = 0.1;
/// The timeline of simulated time.
pub const TIMELINE_SIM_TIME: &str = "sim_time";
/// The timeline of control ticks.
pub const TIMELINE_TICK: &str = "tick";

/// Records a run into a rerun `.rrd` file. See the [module docs](self).
pub struct RerunRecorder {
    path: PathBuf,
    /// `None` once finished.
    rec: Option<RecordingStream>,
    body_paths: Vec<EntityPath>,
    /// Entity paths by predicate or joint name, built once.
    margin_paths: HashMap<String, EntityPath>,
    joint_paths: Vec<EntityPath>,
    tool_path_m: Vec<[f32; 3]>,
    tool_path_logged_secs: Option<f64>,
    active_tasks: Option<Vec<String>>,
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

fn blueprint() -> Blueprint {
    Blueprint::new(Horizontal::new([
        Spatial3DView::new("Robot").with_origin("world").into(),
        Vertical::new([
            TimeSeriesView::new("Wrist force (N)")
                .with_origin("plots/force")
                .into(),
            TimeSeriesView::new("Predicate margins")
                .with_origin("plots/margin")
                .into(),
            StateTimelineView::new("Active task")
                .with_origin("active_task")
                .into(),
            TextLogView::new("Trace events")
                .with_origin("events")
                .into(),
        ])
        .into(),
    ]))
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
        Ok(RerunRecorder {
            path: path.to_owned(),
            rec: Some(rec),
            body_paths: Vec::new(),
            margin_paths: HashMap::new(),
            joint_paths: Vec::new(),
            tool_path_m: Vec::new(),
            tool_path_logged_secs: None,
            active_tasks: None,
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

    fn log_tool_path(&self) -> Result<(), RecordError> {
        let strip = rerun::LineStrips3D::new([self.tool_path_m.clone()]).with_radii([0.002]);
        self.rec()?
            .log("world/tool_path", &strip)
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
            for (i, shape) in body.shapes.iter().enumerate() {
                let shape_path = body_path.join(&path_of(&[&format!("shape_{i}")]));
                rec.log_static(shape_path.clone(), &transform(&shape.body_from_shape))
                    .map_err(err)?;
                let result = match &shape.geometry {
                    Geometry::Box { half_extents_m } => rec.log_static(
                        shape_path,
                        &rerun::Boxes3D::from_half_sizes([f32x3(*half_extents_m)])
                            .with_colors([body_color])
                            .with_fill_mode(rerun::FillMode::Solid),
                    ),
                    Geometry::Sphere { radius_m } => rec.log_static(
                        shape_path,
                        &rerun::Ellipsoids3D::from_radii([*radius_m as f32])
                            .with_colors([body_color])
                            .with_fill_mode(rerun::FillMode::Solid),
                    ),
                    Geometry::Cylinder {
                        radius_m,
                        half_height_m,
                    } => rec.log_static(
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
                        rec.log_static(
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
                    } => rec.log_static(
                        shape_path,
                        &rerun::Mesh3D::new(vertices_m.iter().map(|v| f32x3(*v)))
                            .with_triangle_indices(
                                triangles
                                    .iter()
                                    .map(|&[a, b, c]| rerun::TriangleIndices::from([a, b, c])),
                            )
                            .with_albedo_factor(body_color.0),
                    ),
                    Geometry::Plane => rec.log_static(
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
                path_of(&["run", "files", name]),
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
        self.body_paths = body_paths;
        self.joint_paths = header
            .joint_names
            .iter()
            .map(|j| path_of(&["plots", "joints", j]))
            .collect();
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
        let rec = self.rec()?.clone();
        let err = |e: rerun::RecordingStreamError| self.error(e);
        for (path, pose) in self.body_paths.iter().zip(&sample.body_poses) {
            rec.log(path.clone(), &transform(pose)).map_err(err)?;
        }
        rec.log("world/tool", &transform(&sample.tool_pose))
            .map_err(err)?;
        let tool_m = f32x3(sample.tool_pose.translation);
        let force = f32x3(sample.force_world_n);
        rec.log(
            "world/wrist_force",
            &rerun::Arrows3D::from_vectors([force.map(|f| f * FORCE_ARROW_M_PER_N)])
                .with_origins([tool_m])
                .with_colors([rerun::Color::from_rgb(230, 60, 40)]),
        )
        .map_err(err)?;
        for (axis, value) in ["x", "y", "z"].into_iter().zip(sample.force_world_n) {
            rec.log(
                path_of(&["plots", "force", axis]),
                &rerun::Scalars::single(value),
            )
            .map_err(err)?;
        }
        for (path, value) in self.joint_paths.iter().zip(&sample.joint_positions_rad) {
            rec.log(path.clone(), &rerun::Scalars::single(*value))
                .map_err(err)?;
        }
        for predicate in &sample.predicates {
            let path = self
                .margin_paths
                .entry(predicate.name.clone())
                .or_insert_with(|| path_of(&["plots", "margin", &predicate.name]))
                .clone();
            rec.log(path, &rerun::Scalars::single(predicate.margin))
                .map_err(|e| self.error(e))?;
        }
        if self.active_tasks.as_ref() != Some(&sample.active_tasks) {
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
            self.active_tasks = Some(sample.active_tasks.clone());
        }
        self.tool_path_m.push(tool_m);
        let due = self
            .tool_path_logged_secs
            .is_none_or(|t| sample.time_secs - t >= TOOL_PATH_EVERY_SECS);
        if due {
            self.log_tool_path()?;
            self.tool_path_logged_secs = Some(sample.time_secs);
        }
        Ok(())
    }

    fn finish(&mut self, summary: &RunSummary) -> Result<(), RecordError> {
        if self.rec.is_none() {
            return Ok(());
        }
        let mut result = Ok(());
        if !self.tool_path_m.is_empty() {
            result = self.log_tool_path();
        }
        let mut text = format!(
            "# Outcome: {}\n\nmember of the predicted language: {}\n\nticks: {}, simulated: {} s\n",
            summary.outcome, summary.member, summary.ticks, summary.sim_secs
        );
        if let Some(error) = &summary.error {
            text.push_str(&format!("\nstopped early: {error}\n"));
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
            });
        }
    }
}

/// Starts the rerun viewer on `path` (`rerun FILE`) if `rerun` is on the
/// PATH; otherwise explains how to install the matching viewer.
pub fn spawn_viewer(path: &Path) -> Result<std::process::Child, RecordError> {
    spawn_viewer_with_search_path(path, std::env::var_os("PATH"))
}

/// [`spawn_viewer`] with an explicit search path, so tests need not change
/// the process environment.
pub fn spawn_viewer_with_search_path(
    path: &Path,
    search_path: Option<OsString>,
) -> Result<std::process::Child, RecordError> {
    let executable = if cfg!(windows) { "rerun.exe" } else { "rerun" };
    let viewer = search_path
        .iter()
        .flat_map(std::env::split_paths)
        .map(|dir| dir.join(executable))
        .find(|candidate| candidate.is_file())
        .ok_or_else(|| RecordError::ViewerNotFound {
            path: path.display().to_string(),
        })?;
    std::process::Command::new(&viewer)
        .arg(path)
        .spawn()
        .map_err(|source| RecordError::ViewerSpawn {
            viewer: viewer.display().to_string(),
            source,
        })
}
